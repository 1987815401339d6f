/* aggregate: monomer and ballistic aggregate builders (see aggregate.h). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>

#include "aggregate.h"
#include "unionfind.h"
#include "projectiles.h"

/* Ballistic shots that miss are repeated with a new line; a builder gives up
 * after this many misses in a row (for clusters aimed at a disk of the sum of
 * their extents the hit rate is tens of per cent, so this is never reached
 * unless something is broken). */
#define AGGREGATE_MAX_MISSES 1000000L

static const aggregate_builder aggregate_table[] = {
    {"monomer", PROJ_MONOMER, "one sphere of the target radius", aggregate_monomer},
    {"bpca", PROJ_BPCA,
     "ballistic particle-cluster aggregation: monomers on random straight lines stick at first "
     "contact (Mukai et al. 1992); D -> 3",
     aggregate_bpca},
    {"bcca", PROJ_BCCA,
     "ballistic cluster-cluster aggregation: clusters of (nearly) equal monomer count collide "
     "pairwise on random straight lines and stick at first contact (Mukai et al. 1992); D ~ 1.9",
     aggregate_bcca},
    {"bam1", PROJ_COMPACT,
     "ballistic aggregation with one migration (BAM1, Shen, Draine & Johnson 2008): after first "
     "contact the monomer rolls over the one it hit until it touches a second",
     aggregate_bam1},
};

const aggregate_builder *aggregate_builders(size_t *n)
{
    *n = sizeof aggregate_table / sizeof aggregate_table[0];
    return aggregate_table;
}

const aggregate_builder *aggregate_find(const char *name)
{
    size_t n;
    const aggregate_builder *b = aggregate_builders(&n);
    for (size_t i = 0; i < n; i++)
        if (strcmp(b[i].name, name) == 0) return &b[i];
    return NULL;
}

void aggregate_init(aggregate_t *a) { memset(a, 0, sizeof *a); }

void aggregate_free(aggregate_t *a)
{
    free(a->pos);
    free(a->radius);
    aggregate_init(a);
}

static int aggregate_reserve(aggregate_t *a, size_t n, err_t *e)
{
    if (n <= a->cap) return ERR_OK;
    size_t cap = a->cap ? a->cap : 8;
    while (cap < n) cap *= 2;
    double *p = realloc(a->pos, 3 * cap * sizeof *p);
    if (!p) return err_set(e, ERR_RUNTIME, "out of memory for an aggregate of %zu monomers", n);
    a->pos = p;
    double *r = realloc(a->radius, cap * sizeof *r);
    if (!r) return err_set(e, ERR_RUNTIME, "out of memory for an aggregate of %zu monomers", n);
    a->radius = r;
    a->cap = cap;
    return ERR_OK;
}

static int aggregate_push(aggregate_t *a, const double x[3], double r, err_t *e)
{
    ERR_TRY(aggregate_reserve(a, a->n + 1, e));
    memcpy(a->pos + 3 * a->n, x, 3 * sizeof(double));
    a->radius[a->n++] = r;
    return ERR_OK;
}

double aggregate_draw_radius(const aggregate_params *p, gsl_rng *r)
{
    double u = gsl_rng_uniform(r);
    if (p->r_max <= p->r_min) return p->r_min;
    if (fabs(p->slope - 1.0) < 1e-12) return p->r_min * pow(p->r_max / p->r_min, u);
    double k = 1.0 - p->slope;
    double lo = pow(p->r_min, k), hi = pow(p->r_max, k);
    return pow(lo + u * (hi - lo), 1.0 / k);
}

double aggregate_mass(const aggregate_t *a, double rho)
{
    double v = 0.0;
    for (size_t i = 0; i < a->n; i++) v += a->radius[i] * a->radius[i] * a->radius[i];
    return 4.0 / 3.0 * M_PI * rho * v;
}

void aggregate_centre(const aggregate_t *a, double c[3])
{
    double w = 0.0;
    c[0] = c[1] = c[2] = 0.0;
    for (size_t i = 0; i < a->n; i++) {
        double m = a->radius[i] * a->radius[i] * a->radius[i];
        for (int k = 0; k < 3; k++) c[k] += m * a->pos[3 * i + k];
        w += m;
    }
    if (w > 0.0)
        for (int k = 0; k < 3; k++) c[k] /= w;
}

void aggregate_recentre(aggregate_t *a)
{
    double c[3];
    aggregate_centre(a, c);
    for (size_t i = 0; i < a->n; i++)
        for (int k = 0; k < 3; k++) a->pos[3 * i + k] -= c[k];
}

double aggregate_gyration(const aggregate_t *a, int self)
{
    double c[3], s = 0.0, w = 0.0;
    aggregate_centre(a, c);
    for (size_t i = 0; i < a->n; i++) {
        double r = a->radius[i], m = r * r * r, d2 = 0.0;
        for (int k = 0; k < 3; k++) d2 += (a->pos[3 * i + k] - c[k]) * (a->pos[3 * i + k] - c[k]);
        /* a solid sphere's own moment: (3/5) r^2 per unit mass */
        s += m * (d2 + (self ? 0.6 * r * r : 0.0));
        w += m;
    }
    return w > 0.0 ? sqrt(s / w) : 0.0;
}

int aggregate_check(const aggregate_t *a, double *max_overlap, long *contacts, int *connected,
                    err_t *e)
{
    size_t n = a->n;
    *max_overlap = -INFINITY;
    *contacts = 0;
    *connected = 1;
    if (n < 2) return ERR_OK;
    unionfind_t uf;
    ERR_TRY(unionfind_init(&uf, n, "the contact graph", e));
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            const double *p = a->pos + 3 * i, *q = a->pos + 3 * j;
            double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
            double s = a->radius[i] + a->radius[j];
            if (fabs(dx) > 2.0 * s || fabs(dy) > 2.0 * s || fabs(dz) > 2.0 * s) continue;
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            double ov = (s - d) / s;
            if (ov > *max_overlap) *max_overlap = ov;
            if (ov >= -AGGREGATE_CONTACT_RTOL) {
                (*contacts)++;
                unionfind_union(&uf, i, j);
            }
        }
    *connected = uf.groups == 1;
    unionfind_free(&uf);
    return ERR_OK;
}

/* Orthonormal e1, e2 perpendicular to the unit vector d. */
static void aggregate_basis(const double d[3], double e1[3], double e2[3])
{
    double ax[3] = {0, 0, 0};
    int m = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(d[i]) < fabs(d[m])) m = i;
    ax[m] = 1.0;
    e1[0] = d[1] * ax[2] - d[2] * ax[1];
    e1[1] = d[2] * ax[0] - d[0] * ax[2];
    e1[2] = d[0] * ax[1] - d[1] * ax[0];
    double l = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int i = 0; i < 3; i++) e1[i] /= l;
    e2[0] = d[1] * e1[2] - d[2] * e1[1];
    e2[1] = d[2] * e1[0] - d[0] * e1[2];
    e2[2] = d[0] * e1[1] - d[1] * e1[0];
}

static double aggregate_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Largest |x| + r about the origin (m). */
static double aggregate_extent(const double *pos, const double *rad, size_t n)
{
    double ext = 0.0;
    for (size_t i = 0; i < n; i++) ext = fmax(ext, sqrt(aggregate_dot(pos + 3 * i, pos + 3 * i)) + rad[i]);
    return ext;
}

/* Ballistic shot: cluster B (positions pb about its reference point) travels
 * along a random direction d on a line whose lateral offset from A's origin
 * is uniform in the disk of radius ext(A) + ext(B).  On a hit, shift is the
 * translation that puts B at first contact and ia / ib the touching pair. */
static int aggregate_shoot(const aggregate_t *A, const double *pb, const double *rb, size_t nb,
                           gsl_rng *r, double shift[3], double dir[3], size_t *ia, size_t *ib,
                           err_t *e)
{
    size_t na = A->n;
    double *w = err_malloc(e, 3 * (na + nb), sizeof *w, "the ballistic scratch");
    if (!w) return ERR_RUNTIME;
    double *ua = w, *va = w + na, *wa = w + 2 * na;
    double *ub = w + 3 * na, *vb = ub + nb, *wb = vb + nb;
    double reach = aggregate_extent(A->pos, A->radius, na) + aggregate_extent(pb, rb, nb);
    for (long miss = 0; miss < AGGREGATE_MAX_MISSES; miss++) {
        double d[3], e1[3], e2[3];
        gsl_ran_dir_3d(r, &d[0], &d[1], &d[2]);
        aggregate_basis(d, e1, e2);
        double rho = reach * sqrt(gsl_rng_uniform(r));
        double phi = 2.0 * M_PI * gsl_rng_uniform(r);
        double o1 = rho * cos(phi), o2 = rho * sin(phi);
        for (size_t i = 0; i < na; i++) {
            const double *p = A->pos + 3 * i;
            ua[i] = aggregate_dot(p, e1);
            va[i] = aggregate_dot(p, e2);
            wa[i] = aggregate_dot(p, d);
        }
        for (size_t j = 0; j < nb; j++) {
            const double *p = pb + 3 * j;
            ub[j] = aggregate_dot(p, e1) + o1;
            vb[j] = aggregate_dot(p, e2) + o2;
            wb[j] = aggregate_dot(p, d);
        }
        /* B moves by t d from t = -inf; pair (i, j) at lateral distance
         * rho_ij < s_ij first touches at t = wa_i - wb_j - sqrt(s^2 - rho^2). */
        double tmin = INFINITY;
        size_t bi = 0, bj = 0;
        for (size_t j = 0; j < nb; j++)
            for (size_t i = 0; i < na; i++) {
                double s = A->radius[i] + rb[j];
                double du = ua[i] - ub[j];
                if (fabs(du) >= s) continue;
                double dv = va[i] - vb[j];
                double l2 = du * du + dv * dv;
                if (l2 >= s * s) continue;
                double t = wa[i] - wb[j] - sqrt(s * s - l2);
                if (t < tmin) {
                    tmin = t;
                    bi = i;
                    bj = j;
                }
            }
        if (isfinite(tmin)) {
            for (int k = 0; k < 3; k++) {
                shift[k] = o1 * e1[k] + o2 * e2[k] + tmin * d[k];
                dir[k] = d[k];
            }
            *ia = bi;
            *ib = bj;
            free(w);
            return ERR_OK;
        }
    }
    free(w);
    return err_set(e, ERR_RUNTIME, "aggregate: %ld ballistic shots in a row missed a cluster of %zu",
                   AGGREGATE_MAX_MISSES, na);
}

int aggregate_monomer(const aggregate_params *p, aggregate_target t, gsl_rng *r,
                      aggregate_t *out, err_t *e)
{
    (void)p;
    (void)r;
    out->n = 0;
    if (!(t.radius > 0.0)) return err_set(e, ERR_INPUT, "monomer: radius %g is not positive", t.radius);
    double o[3] = {0, 0, 0};
    return aggregate_push(out, o, t.radius, e);
}

/* Roll the new monomer (centre x, radius rn) over sphere ia of A, starting
 * from first contact, in the direction d it travelled, until it touches a
 * second sphere (BAM1).  The centre moves on the circle of radius
 * s = r_ia + rn about c = A[ia] in the plane of (x - c) and d, from angle 0
 * to the angle of d itself; sphere j is met at the first root of
 * |c + s (cos f e1 + sin f e2) - c_j| = r_j + rn.  Without a second contact
 * on that path the monomer stays where it first touched. */
static void aggregate_roll(const aggregate_t *A, size_t ia, double rn, const double d[3],
                           double x[3])
{
    const double *c = A->pos + 3 * ia;
    double s = A->radius[ia] + rn;
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) e1[k] = (x[k] - c[k]) / s;
    double l = sqrt(aggregate_dot(e1, e1));
    for (int k = 0; k < 3; k++) e1[k] /= l;
    double dn = aggregate_dot(d, e1);
    for (int k = 0; k < 3; k++) e2[k] = d[k] - dn * e1[k];
    double tl = sqrt(aggregate_dot(e2, e2));
    /* head-on (d along -e1): no rolling direction */
    if (tl < 1e-12) return;
    for (int k = 0; k < 3; k++) e2[k] /= tl;
    double fend = atan2(tl, dn);
    /* Already touching a second sphere at first contact: nothing to do. */
    for (size_t j = 0; j < A->n; j++) {
        if (j == ia) continue;
        const double *q = A->pos + 3 * j;
        double sj = A->radius[j] + rn;
        double dx = x[0] - q[0], dy = x[1] - q[1], dz = x[2] - q[2];
        if (sqrt(dx * dx + dy * dy + dz * dz) <= sj * (1.0 + AGGREGATE_CONTACT_RTOL)) return;
    }
    double fbest = INFINITY;
    for (size_t j = 0; j < A->n; j++) {
        if (j == ia) continue;
        const double *cj = A->pos + 3 * j;
        double q[3] = {c[0] - cj[0], c[1] - cj[1], c[2] - cj[2]};
        double sj = A->radius[j] + rn;
        double q2 = aggregate_dot(q, q);
        /* quick reject: the path stays within s of c */
        if (sqrt(q2) > s + sj) continue;
        double ca = 2.0 * s * aggregate_dot(q, e1), cb = 2.0 * s * aggregate_dot(q, e2);
        double cc = sj * sj - q2 - s * s;
        double R = hypot(ca, cb);
        if (R == 0.0 || fabs(cc) > R) continue;
        double al = atan2(cb, ca), be = acos(cc / R);
        double roots[2] = {al - be, al + be};
        for (int k = 0; k < 2; k++) {
            double f = fmod(roots[k], 2.0 * M_PI);
            if (f < 0.0) f += 2.0 * M_PI;
            if (f > 0.0 && f < fbest) fbest = f;
        }
    }
    if (fbest > fend) return;
    for (int k = 0; k < 3; k++) x[k] = c[k] + s * (cos(fbest) * e1[k] + sin(fbest) * e2[k]);
}

/* Particle-cluster growth shared by bpca and bam1. */
static int aggregate_grow(const aggregate_params *p, aggregate_target t, gsl_rng *r, int migrate,
                          aggregate_t *out, err_t *e)
{
    out->n = 0;
    if (t.n < 1) return err_set(e, ERR_INPUT, "aggregate: monomer count %ld is below 1", t.n);
    ERR_TRY(aggregate_reserve(out, (size_t)t.n, e));
    double o[3] = {0, 0, 0};
    ERR_TRY(aggregate_push(out, o, aggregate_draw_radius(p, r), e));
    for (long k = 1; k < t.n; k++) {
        double rn = aggregate_draw_radius(p, r);
        double shift[3] = {0, 0, 0}, d[3] = {0, 0, 0};
        size_t ia = 0, ib = 0;
        ERR_TRY(aggregate_shoot(out, o, &rn, 1, r, shift, d, &ia, &ib, e));
        if (migrate) aggregate_roll(out, ia, rn, d, shift);
        ERR_TRY(aggregate_push(out, shift, rn, e));
        aggregate_recentre(out);
    }
    return ERR_OK;
}

int aggregate_bpca(const aggregate_params *p, aggregate_target t, gsl_rng *r, aggregate_t *out,
                   err_t *e)
{
    return aggregate_grow(p, t, r, 0, out, e);
}

int aggregate_bam1(const aggregate_params *p, aggregate_target t, gsl_rng *r, aggregate_t *out,
                   err_t *e)
{
    return aggregate_grow(p, t, r, 1, out, e);
}

/* A uniformly random rotation matrix (normalised Gaussian quaternion). */
static void aggregate_random_rotation(gsl_rng *r, double m[9])
{
    double q[4], l = 0.0;
    do {
        l = 0.0;
        for (int k = 0; k < 4; k++) {
            q[k] = gsl_ran_gaussian(r, 1.0);
            l += q[k] * q[k];
        }
    } while (l < 1e-20);
    l = sqrt(l);
    double w = q[0] / l, x = q[1] / l, y = q[2] / l, z = q[3] / l;
    m[0] = 1 - 2 * (y * y + z * z);
    m[1] = 2 * (x * y - z * w);
    m[2] = 2 * (x * z + y * w);
    m[3] = 2 * (x * y + z * w);
    m[4] = 1 - 2 * (x * x + z * z);
    m[5] = 2 * (y * z - x * w);
    m[6] = 2 * (x * z - y * w);
    m[7] = 2 * (y * z + x * w);
    m[8] = 1 - 2 * (x * x + y * y);
}

typedef struct {
    size_t n;     /* 1, monomers in the cluster */
    size_t slot;  /* 1, position in the current list (tie-break) */
} aggregate_key;

static int aggregate_key_cmp(const void *a, const void *b)
{
    const aggregate_key *u = a, *v = b;
    if (u->n != v->n) return u->n < v->n ? -1 : 1;
    return u->slot < v->slot ? -1 : (u->slot > v->slot);
}

/* Stick cluster B (centred) onto cluster A (centred) by one ballistic shot
 * after a random rotation of B; A is recentred. */
static int aggregate_merge(aggregate_t *A, const aggregate_t *B, gsl_rng *r, err_t *e)
{
    double m[9];
    aggregate_random_rotation(r, m);
    double *pb = err_malloc(e, 3 * B->n, sizeof *pb, "a rotated cluster");
    if (!pb) return ERR_RUNTIME;
    for (size_t j = 0; j < B->n; j++) {
        const double *q = B->pos + 3 * j;
        for (int k = 0; k < 3; k++) pb[3 * j + k] = m[3 * k] * q[0] + m[3 * k + 1] * q[1] + m[3 * k + 2] * q[2];
    }
    double shift[3] = {0, 0, 0}, d[3] = {0, 0, 0};
    size_t ia = 0, ib = 0;
    int st = aggregate_shoot(A, pb, B->radius, B->n, r, shift, d, &ia, &ib, e);
    if (st == ERR_OK) st = aggregate_reserve(A, A->n + B->n, e);
    if (st == ERR_OK) {
        for (size_t j = 0; j < B->n; j++) {
            double x[3] = {pb[3 * j] + shift[0], pb[3 * j + 1] + shift[1], pb[3 * j + 2] + shift[2]};
            memcpy(A->pos + 3 * (A->n + j), x, sizeof x);
            A->radius[A->n + j] = B->radius[j];
        }
        A->n += B->n;
        aggregate_recentre(A);
    }
    free(pb);
    return st;
}

int aggregate_bcca(const aggregate_params *p, aggregate_target t, gsl_rng *r, aggregate_t *out,
                   err_t *e)
{
    out->n = 0;
    if (t.n < 1) return err_set(e, ERR_INPUT, "aggregate: monomer count %ld is below 1", t.n);
    size_t m = (size_t)t.n;
    aggregate_t *c = err_malloc(e, m, sizeof *c, "the cluster list");
    aggregate_t *next = err_malloc(e, m, sizeof *next, "the cluster list");
    aggregate_key *key = err_malloc(e, m, sizeof *key, "the cluster order");
    int st = ERR_OK;
    if (!c || !next || !key) {
        free(c);
        free(next);
        free(key);
        return ERR_RUNTIME;
    }
    for (size_t i = 0; i < m; i++) {
        aggregate_init(&c[i]);
        double o[3] = {0, 0, 0};
        if (st == ERR_OK) st = aggregate_push(&c[i], o, aggregate_draw_radius(p, r), e);
    }
    /* Hierarchical rounds: sort by monomer count, pair neighbours (0,1),
     * (2,3), ...; an odd one out waits for the next round.  With 2^k
     * monomers this is the classic BCCA of equal clusters. */
    while (st == ERR_OK && m > 1) {
        for (size_t i = 0; i < m; i++) key[i] = (aggregate_key){c[i].n, i};
        qsort(key, m, sizeof *key, aggregate_key_cmp);
        size_t mn = 0;
        for (size_t k = 0; k + 1 < m && st == ERR_OK; k += 2) {
            aggregate_t *A = &c[key[k + 1].slot], *B = &c[key[k].slot];
            st = aggregate_merge(A, B, r, e);
            next[mn++] = *A;
            aggregate_free(B);
            aggregate_init(A);
        }
        if (m % 2 == 1) {
            next[mn++] = c[key[m - 1].slot];
            aggregate_init(&c[key[m - 1].slot]);
        }
        for (size_t i = 0; i < m; i++) aggregate_free(&c[i]);
        memcpy(c, next, mn * sizeof *c);
        m = mn;
    }
    if (st == ERR_OK) {
        aggregate_free(out);
        *out = c[0];
        aggregate_recentre(out);
    } else {
        for (size_t i = 0; i < m; i++) aggregate_free(&c[i]);
    }
    free(c);
    free(next);
    free(key);
    return st;
}
