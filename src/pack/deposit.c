#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "contact.h"
#include "deposit.h"
#include "rng.h"

/* Column width as a multiple of the smallest radius: a typical (small)
 * falling grain then scans 2x2 to 3x3 columns. */
#define DEPOSIT_CELL_PER_RMIN 2.0
/* At most this many columns per side (memory bound for tiny r_min). */
#define DEPOSIT_MAX_COLUMNS 2048
/* Relative slack for "already touching" tests (round-off of contact
 * placement is ~1e-16; anything below this is a contact, not a gap). */
#define DEPOSIT_TOUCH_TOL 1e-12
/* Angle (rad) below which a root of a touching contact is the start itself
 * (round-off of the root is ~1e-8 rad for a tolerance of 1e-12 in D^2). */
#define DEPOSIT_ROOT_EPS 1e-6
/* Samples along an arc to find where it leaves the pile cylinder, then
 * bisection steps (2^-60 of the step: round-off). */
#define DEPOSIT_WALL_SAMPLES 64
#define DEPOSIT_WALL_BISECT 60
/* Tries to land one monomer or sub-cluster on a cluster before giving up
 * (each try hits with probability above ~1/4 for the offset disk used). */
#define DEPOSIT_CLUSTER_TRIES 10000
/* Tries to draw an aggregate narrower than the pile. */
#define DEPOSIT_WIDE_TRIES 100
/* Quick thickness checks while a pile grows call rim_measure with one
 * porosity sample in a hair-thin core cylinder: the thickness does not depend
 * on either, and the porosity grid (the expensive part) then stays tiny. */
#define DEPOSIT_QUICK_SAMPLES 1
#define DEPOSIT_QUICK_CORE 1e-4

/* What stopped a fall or a roll. */
enum { HIT_NONE = -3, HIT_WALL = -2, HIT_SURFACE = -1 };

static int dep_bpd(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e);
static int dep_bam1(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e);
static int dep_bam2(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e);
static int dep_aggregate(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e);
static int dep_fluffy(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e);

const deposit_method deposit_methods[DEPOSIT_NMETHODS] = {
    {"bpd", "ballistic hit-and-stick deposition of monomers (very porous)", dep_bpd},
    {"bam1", "ballistic deposition with rolling over the hit grain to a second contact "
             "(Shen, Draine & Johnson 2008)", dep_bam1},
    {"bam2", "as bam1, then rolling over the two grains to a third contact "
             "(Shen, Draine & Johnson 2008; densest)", dep_bam2},
    {"aggregate", "hit-and-stick deposition of small particle-cluster aggregates (BPCA) "
                  "built on the fly (Xiang et al. 2019)", dep_aggregate},
    {"fluffy", "hit-and-stick deposition of cluster-cluster aggregates (BCCA, fractal "
               "dimension ~2; most porous)", dep_fluffy},
};

int deposit_method_find(const char *name)
{
    for (int i = 0; i < DEPOSIT_NMETHODS; i++)
        if (strcmp(deposit_methods[i].name, name) == 0) return i;
    return -1;
}

void deposit_method_codes(char *buf, size_t n)
{
    size_t len = 0;
    buf[0] = '\0';
    for (int i = 0; i < DEPOSIT_NMETHODS && len < n; i++)
        len += (size_t)snprintf(buf + len, n - len, "%s%d %s", i ? ", " : "", i,
                                deposit_methods[i].name);
}

int deposit_check(const deposit_params *p, err_t *e)
{
    if (!(p->r_min < p->r_max))
        return err_set(e, ERR_INPUT, "grains.r_min: %g m must be below grains.r_max %g m",
                       p->r_min, p->r_max);
    if (!(p->pile_radius < p->chondrule_radius))
        return err_set(e, ERR_INPUT, "geometry.pile_radius: %g m must be below the chondrule "
                       "radius %g m", p->pile_radius, p->chondrule_radius);
    if (!(p->r_max < 0.5 * p->pile_radius))
        return err_set(e, ERR_INPUT, "grains.r_max: %g m must be below half the pile radius",
                       p->r_max);
    return ERR_OK;
}

/* ---------------------------------------------------------------- sizes */

/* n(r) ~ r^-q: CDF F(r) = (a^(1-q) - r^(1-q)) / (a^(1-q) - b^(1-q)) for q != 1
 * (q = 1: logarithmic). */
double deposit_radius_cdf(const deposit_params *p, double r)
{
    double a = p->r_min, b = p->r_max, q = p->slope;
    if (r <= a) return 0;
    if (r >= b) return 1;
    if (fabs(q - 1) < 1e-12) return log(r / a) / log(b / a);
    double s = 1 - q;
    return (pow(a, s) - pow(r, s)) / (pow(a, s) - pow(b, s));
}

double deposit_radius(const deposit_params *p, gsl_rng *rng)
{
    double a = p->r_min, b = p->r_max, q = p->slope, u = gsl_rng_uniform(rng);
    if (fabs(q - 1) < 1e-12) return a * pow(b / a, u);
    double s = 1 - q;
    double r = pow(pow(a, s) - u * (pow(a, s) - pow(b, s)), 1 / s);
    return r < a ? a : (r > b ? b : r);
}

static double dep_mass(const deposit_params *p, double r)
{
    return p->density * 4.0 / 3.0 * M_PI * r * r * r;
}

/* Uniform point in the disk of radius R: two draws, no rejection. */
static void dep_disk(gsl_rng *rng, double R, double *x, double *y)
{
    double rho = R * sqrt(gsl_rng_uniform(rng)), phi = 2 * M_PI * gsl_rng_uniform(rng);
    *x = rho * cos(phi);
    *y = rho * sin(phi);
}

/* Uniform direction on the unit sphere. */
static void dep_direction(gsl_rng *rng, double k[3])
{
    double z = 2 * gsl_rng_uniform(rng) - 1, phi = 2 * M_PI * gsl_rng_uniform(rng);
    double s = sqrt(1 - z * z);
    k[0] = s * cos(phi);
    k[1] = s * sin(phi);
    k[2] = z;
}

/* ---------------------------------------------------------------- grid */

int deposit_pile_init(deposit_pile *pile, const deposit_params *p, err_t *e)
{
    memset(pile, 0, sizeof *pile);
    /* Centres stay inside the cylinder; footprints reach r_max beyond it. */
    double half = p->pile_radius + p->r_max;
    pile->cell = fmax(DEPOSIT_CELL_PER_RMIN * p->r_min, 2 * half / DEPOSIT_MAX_COLUMNS);
    pile->nc = (int)ceil(2 * half / pile->cell) + 1;
    pile->x0 = -half;
    size_t nc2 = (size_t)pile->nc * (size_t)pile->nc;
    pile->col = calloc(nc2, sizeof *pile->col);
    pile->ncol = calloc(nc2, sizeof *pile->ncol);
    pile->capcol = calloc(nc2, sizeof *pile->capcol);
    if (!pile->col || !pile->ncol || !pile->capcol) {
        deposit_pile_free(pile);
        return err_set(e, ERR_RUNTIME, "out of memory for the deposition grid (%zu columns)", nc2);
    }
    return ERR_OK;
}

void deposit_pile_free(deposit_pile *pile)
{
    if (pile->col) {
        size_t nc2 = (size_t)pile->nc * (size_t)pile->nc;
        for (size_t c = 0; c < nc2; c++) free(pile->col[c]);
    }
    free(pile->col);
    free(pile->ncol);
    free(pile->capcol);
    free(pile->pos);
    free(pile->r);
    free(pile->m);
    free(pile->mark);
    free(pile->qbuf);
    free(pile->sbuf);
    memset(pile, 0, sizeof *pile);
}

static int dep_cidx(const deposit_pile *pile, double x)
{
    int i = (int)floor((x - pile->x0) / pile->cell);
    return i < 0 ? 0 : (i >= pile->nc ? pile->nc - 1 : i);
}

/* Column ranges covering [x-h, x+h] x [y-h, y+h]. */
static void dep_box(const deposit_pile *pile, double x, double y, double h, int *i0, int *i1,
                    int *j0, int *j1)
{
    *i0 = dep_cidx(pile, x - h);
    *i1 = dep_cidx(pile, x + h);
    *j0 = dep_cidx(pile, y - h);
    *j1 = dep_cidx(pile, y + h);
}

int deposit_add(const deposit_params *p, deposit_pile *pile, const double *x, double r,
                err_t *e)
{
    if ((long)pile->n >= p->max_grains)
        return err_set(e, ERR_RUNTIME, "pile needs more than limits.max_grains = %ld grains",
                       p->max_grains);
    if (pile->n == pile->cap) {
        size_t cap = pile->cap ? 2 * pile->cap : 1024;
        double *np = realloc(pile->pos, 3 * cap * sizeof *np);
        if (np) pile->pos = np;
        double *nr = realloc(pile->r, cap * sizeof *nr);
        if (nr) pile->r = nr;
        double *nm = realloc(pile->m, cap * sizeof *nm);
        if (nm) pile->m = nm;
        uint32_t *mk = realloc(pile->mark, cap * sizeof *mk);
        if (mk) pile->mark = mk;
        if (!np || !nr || !nm || !mk) return err_set(e, ERR_RUNTIME, "out of memory for grains");
        pile->cap = cap;
    }
    size_t i = pile->n++;
    memcpy(pile->pos + 3 * i, x, 3 * sizeof *x);
    pile->r[i] = r;
    pile->m[i] = dep_mass(p, r);
    pile->mark[i] = 0;
    int i0, i1, j0, j1;
    dep_box(pile, x[0], x[1], r, &i0, &i1, &j0, &j1);
    for (int j = j0; j <= j1; j++)
        for (int k = i0; k <= i1; k++) {
            size_t c = (size_t)j * (size_t)pile->nc + (size_t)k;
            if (pile->ncol[c] == pile->capcol[c]) {
                uint32_t cap = pile->capcol[c] ? 2 * pile->capcol[c] : 8;
                uint32_t *q = realloc(pile->col[c], cap * sizeof *q);
                if (!q) return err_set(e, ERR_RUNTIME, "out of memory for grid columns");
                pile->col[c] = q;
                pile->capcol[c] = cap;
            }
            pile->col[c][pile->ncol[c]++] = (uint32_t)i;
        }
    return ERR_OK;
}

/* Start a new query: grains are visited at most once per stamp. */
static void dep_new_query(deposit_pile *pile)
{
    if (++pile->stamp == 0) {  /* wrapped: clear the marks */
        memset(pile->mark, 0, pile->n * sizeof *pile->mark);
        pile->stamp = 1;
    }
}

/* ---------------------------------------------------------------- fall */

/* Height at which a sphere of radius r falling along -z through (x, y) from
 * z_from first touches grain or surface.  excl: up to two grains that are
 * ignored (the grain it just left).  Returns the height and the hit
 * (grain index or HIT_SURFACE). */
static double dep_fall(const deposit_params *p, deposit_pile *pile, double x, double y,
                       double r, double z_from, long excl, long *hit)
{
    const double R = p->chondrule_radius;
    /* Chondrule surface: |(x, y, z) - (0, 0, -R)| = R + r. */
    double best = -R + sqrt((R + r) * (R + r) - (x * x + y * y));
    *hit = HIT_SURFACE;
    if (best > z_from) best = z_from;
    dep_new_query(pile);
    int i0, i1, j0, j1;
    dep_box(pile, x, y, r, &i0, &i1, &j0, &j1);
    for (int j = j0; j <= j1; j++)
        for (int k = i0; k <= i1; k++) {
            size_t c = (size_t)j * (size_t)pile->nc + (size_t)k;
            for (uint32_t t = 0; t < pile->ncol[c]; t++) {
                uint32_t g = pile->col[c][t];
                if (pile->mark[g] == pile->stamp) continue;
                pile->mark[g] = pile->stamp;
                if ((long)g == excl) continue;
                const double *q = pile->pos + 3 * g;
                double D = r + pile->r[g], dx = x - q[0], dy = y - q[1];
                double h2 = dx * dx + dy * dy;
                if (h2 >= D * D) continue;
                double s = sqrt(D * D - h2), zc = q[2] + s;
                if (zc > z_from + DEPOSIT_TOUCH_TOL * D) {
                    /* Entirely above the start: not in the way.  Otherwise the
                     * start already touches it: contact where we are. */
                    if (q[2] - s >= z_from) continue;
                    zc = z_from;
                }
                if (zc > z_from) zc = z_from;
                if (zc > best || (zc == best && *hit != HIT_SURFACE && (long)g < *hit)) {
                    best = zc;
                    *hit = (long)g;
                }
            }
        }
    return best;
}

/* ---------------------------------------------------------------- roll */

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* An arc p(phi) = m + rho (cos phi e1 + sin phi e2), phi in [0, phi_end]. */
typedef struct {
    double m[3], rho, e1[3], e2[3], phi_end;
} dep_arc;

static void dep_arc_at(const dep_arc *a, double phi, double *out)
{
    double c = cos(phi), s = sin(phi);
    for (int d = 0; d < 3; d++) out[d] = a->m[d] + a->rho * (c * a->e1[d] + s * a->e2[d]);
}

/* First phi in [0, arc end] where the moving sphere, whose centre follows the
 * arc, comes to distance D of centre q (-1 when never).  Solves
 * |m - q|^2 + rho^2 + beta cos phi + alpha sin phi = D^2 exactly. */
static double dep_arc_contact(const dep_arc *a, const double *q, double D)
{
    double w[3] = {a->m[0] - q[0], a->m[1] - q[1], a->m[2] - q[2]};
    double w2 = dot3(w, w);
    if (sqrt(w2) > a->rho + D) return -1;
    double alpha = 2 * a->rho * dot3(w, a->e2), beta = 2 * a->rho * dot3(w, a->e1);
    double gamma = D * D - w2 - a->rho * a->rho;
    double f0 = beta - gamma;  /* distance^2 - D^2 at phi = 0 */
    int touching = f0 <= DEPOSIT_TOUCH_TOL * D * D;
    if (touching && alpha < 0) return 0;  /* touching and moving inwards: contact now */
    double amp = sqrt(alpha * alpha + beta * beta);
    if (amp == 0 || fabs(gamma) > amp) return -1;
    double psi = atan2(alpha, beta), del = acos(gamma / amp), first = -1;
    for (int sgn = -1; sgn <= 1; sgn += 2) {
        double phi = fmod(psi + sgn * del, 2 * M_PI);
        if (phi < 0) phi += 2 * M_PI;
        /* Touching and moving away: the root at the start is not a contact. */
        if (touching && (phi < DEPOSIT_ROOT_EPS || phi > 2 * M_PI - DEPOSIT_ROOT_EPS)) continue;
        if (first < 0 || phi < first) first = phi;
    }
    if (first < 0) return -1;
    return first <= a->phi_end ? first : -1;
}

/* First phi where the arc leaves the pile cylinder (-1 when it does not). */
static double dep_arc_wall(const dep_arc *a, double Rp)
{
    double prev = 0, x[3];
    for (int k = 1; k <= DEPOSIT_WALL_SAMPLES; k++) {
        double phi = a->phi_end * k / DEPOSIT_WALL_SAMPLES;
        dep_arc_at(a, phi, x);
        if (x[0] * x[0] + x[1] * x[1] > Rp * Rp) {
            double lo = prev, hi = phi;
            for (int it = 0; it < DEPOSIT_WALL_BISECT; it++) {
                double mid = 0.5 * (lo + hi);
                dep_arc_at(a, mid, x);
                if (x[0] * x[0] + x[1] * x[1] > Rp * Rp) hi = mid;
                else lo = mid;
            }
            return lo;
        }
        prev = phi;
    }
    return -1;
}

/* Roll a sphere of radius r along the arc; stop at the first contact with a
 * grain other than ex1/ex2, the surface (unless excluded: HIT_SURFACE in
 * ex1/ex2) or the pile cylinder.  Returns the stopping angle; *hit is the
 * grain, HIT_SURFACE, HIT_WALL or HIT_NONE (reached the arc's end). */
static double dep_roll(const deposit_params *p, deposit_pile *pile, const dep_arc *a, double r,
                       long ex1, long ex2, long *hit)
{
    const double R = p->chondrule_radius;
    double best = a->phi_end;
    *hit = HIT_NONE;
    if (ex1 != HIT_SURFACE && ex2 != HIT_SURFACE) {
        double c[3] = {0, 0, -R}, phi = dep_arc_contact(a, c, R + r);
        if (phi >= 0 && phi <= best) {
            best = phi;
            *hit = HIT_SURFACE;
        }
    }
    dep_new_query(pile);
    int i0, i1, j0, j1;
    dep_box(pile, a->m[0], a->m[1], a->rho + r, &i0, &i1, &j0, &j1);
    double zlo = a->m[2] - a->rho - r, zhi = a->m[2] + a->rho + r;
    for (int j = j0; j <= j1; j++)
        for (int k = i0; k <= i1; k++) {
            size_t cidx = (size_t)j * (size_t)pile->nc + (size_t)k;
            for (uint32_t t = 0; t < pile->ncol[cidx]; t++) {
                uint32_t g = pile->col[cidx][t];
                if (pile->mark[g] == pile->stamp) continue;
                pile->mark[g] = pile->stamp;
                if ((long)g == ex1 || (long)g == ex2) continue;
                const double *q = pile->pos + 3 * g;
                if (q[2] + pile->r[g] < zlo || q[2] - pile->r[g] > zhi) continue;
                double phi = dep_arc_contact(a, q, r + pile->r[g]);
                if (phi < 0) continue;
                if (phi < best || (phi == best && *hit >= 0 && (long)g < *hit)) {
                    best = phi;
                    *hit = (long)g;
                }
            }
        }
    dep_arc a2 = *a;
    a2.phi_end = best;
    double w = dep_arc_wall(&a2, p->pile_radius);
    if (w >= 0) {
        best = w;
        *hit = HIT_WALL;
    }
    return best;
}

/* Centre and contact distance of contact partner k (grain or surface). */
static void dep_partner(const deposit_params *p, const deposit_pile *pile, long k, double r,
                        double c[3], double *D)
{
    if (k == HIT_SURFACE) {
        c[0] = c[1] = 0;
        c[2] = -p->chondrule_radius;
        *D = p->chondrule_radius + r;
    } else {
        memcpy(c, pile->pos + 3 * k, 3 * sizeof *c);
        *D = r + pile->r[k];
    }
}

/* Roll on the two partners A and B (circle keeping both contacts), downhill,
 * until a third contact, the wall or the circle's lowest point. */
static void dep_roll2(const deposit_params *p, deposit_pile *pile, double *x, double r, long A,
                      long B)
{
    double a[3], b[3], DA, DB;
    dep_partner(p, pile, A, r, a, &DA);
    dep_partner(p, pile, B, r, b, &DB);
    double n[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, dn = sqrt(dot3(n, n));
    if (dn == 0) return;
    for (int d = 0; d < 3; d++) n[d] /= dn;
    double xa[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]}, t = dot3(xa, n);
    dep_arc arc;
    for (int d = 0; d < 3; d++) {
        arc.m[d] = a[d] + t * n[d];
        arc.e1[d] = x[d] - arc.m[d];
    }
    arc.rho = sqrt(dot3(arc.e1, arc.e1));
    if (arc.rho <= DEPOSIT_TOUCH_TOL * DA) return;  /* on the axis: nowhere to roll */
    for (int d = 0; d < 3; d++) arc.e1[d] /= arc.rho;
    arc.e2[0] = n[1] * arc.e1[2] - n[2] * arc.e1[1];
    arc.e2[1] = n[2] * arc.e1[0] - n[0] * arc.e1[2];
    arc.e2[2] = n[0] * arc.e1[1] - n[1] * arc.e1[0];
    if (arc.e2[2] > 0)
        for (int d = 0; d < 3; d++) arc.e2[d] = -arc.e2[d];
    /* No downhill direction (circle horizontal) or already at the bottom. */
    if (arc.e2[2] > -DEPOSIT_TOUCH_TOL) return;
    arc.phi_end = atan2(arc.e2[2], arc.e1[2]) + M_PI;
    long hit;
    double phi = dep_roll(p, pile, &arc, r, A, B, &hit);
    dep_arc_at(&arc, phi, x);
}

/* Fall from above at (x, y), then (migrate > 0) roll: migrate = 1 stops at a
 * second contact, 2 rolls on to a third.  x receives the resting centre. */
static void dep_monomer_path(const deposit_params *p, deposit_pile *pile, gsl_rng *rng,
                             double r, int migrate, double *x)
{
    long A;
    x[2] = dep_fall(p, pile, x[0], x[1], r, HUGE_VAL, HIT_NONE, &A);
    if (migrate == 0 || A == HIT_SURFACE) return;
    pile->rolls++;
    /* Roll on A in the vertical plane through A's centre and x, from the
     * contact point down to A's equator. */
    double a[3], D;
    dep_partner(p, pile, A, r, a, &D);
    double d[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
    double dl = sqrt(dot3(d, d)), h = sqrt(d[0] * d[0] + d[1] * d[1]);
    double u[2];
    if (h <= DEPOSIT_TOUCH_TOL * D) {  /* balanced on top: random downhill azimuth */
        double phi = 2 * M_PI * gsl_rng_uniform(rng);
        u[0] = cos(phi);
        u[1] = sin(phi);
    } else {
        u[0] = d[0] / h;
        u[1] = d[1] / h;
    }
    double st = h / dl, ct = d[2] / dl;  /* sin, cos of the polar angle */
    dep_arc arc;
    memcpy(arc.m, a, sizeof a);
    arc.rho = D;
    arc.e1[0] = st * u[0];
    arc.e1[1] = st * u[1];
    arc.e1[2] = ct;
    arc.e2[0] = ct * u[0];
    arc.e2[1] = ct * u[1];
    arc.e2[2] = -st;
    arc.phi_end = 0.5 * M_PI - atan2(st, ct);
    if (arc.phi_end < 0) arc.phi_end = 0;
    long B;
    double phi = dep_roll(p, pile, &arc, r, A, HIT_NONE, &B);
    dep_arc_at(&arc, phi, x);
    /* Equator (B == HIT_NONE) or cylinder wall: it stays, touching A. */
    if (B >= 0 || B == HIT_SURFACE) {
        pile->second++;
        if (migrate == 2) dep_roll2(p, pile, x, r, A, B);
    }
}

int deposit_monomer_at(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, int method,
                       double r, double x0, double y0, double *x, err_t *e)
{
    if (method < DEPOSIT_BPD || method > DEPOSIT_BAM2)
        return err_set(e, ERR_INPUT, "deposit: method %d does not deposit monomers", method);
    x[0] = x0;
    x[1] = y0;
    dep_monomer_path(p, pile, rng, r, method - DEPOSIT_BPD, x);
    return deposit_add(p, pile, x, r, e);
}

static int dep_monomer(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, int migrate,
                       err_t *e)
{
    double r = deposit_radius(p, rng), x[3];
    dep_disk(rng, p->pile_radius, &x[0], &x[1]);
    dep_monomer_path(p, pile, rng, r, migrate, x);
    return deposit_add(p, pile, x, r, e);
}

static int dep_bpd(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e)
{
    return dep_monomer(p, pile, rng, 0, e);
}

static int dep_bam1(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e)
{
    return dep_monomer(p, pile, rng, 1, e);
}

static int dep_bam2(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e)
{
    return dep_monomer(p, pile, rng, 2, e);
}

/* ---------------------------------------------------------------- clusters */

/* Shift monomers [0, n) so that their centre of mass is at the origin. */
static void dep_recentre(double *q, const double *s, size_t n)
{
    double c[3] = {0, 0, 0}, mt = 0;
    for (size_t i = 0; i < n; i++) {
        double w = s[i] * s[i] * s[i];
        mt += w;
        for (int d = 0; d < 3; d++) c[d] += w * q[3 * i + d];
    }
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < 3; d++) q[3 * i + d] -= c[d] / mt;
}

static double dep_bound(const double *q, const double *s, size_t n)
{
    double b = 0;
    for (size_t i = 0; i < n; i++) {
        double l = sqrt(dot3(q + 3 * i, q + 3 * i)) + s[i];
        if (l > b) b = l;
    }
    return b;
}

/* Ballistic hit-and-stick of cluster Q (rows nP .. nP+nQ-1, centred) onto
 * cluster P (rows 0 .. nP-1, centred): Q comes from a random direction with a
 * random offset in the disk of radius bound(P) + bound(Q) and stops at first
 * contact; misses are retried. */
static int dep_collide(double *q, double *s, size_t nP, size_t nQ, gsl_rng *rng, err_t *e)
{
    double bP = dep_bound(q, s, nP), bQ = dep_bound(q + 3 * nP, s + nP, nQ);
    double L = 2 * (bP + bQ);  /* start distance: clear of P */
    for (int tr = 0; tr < DEPOSIT_CLUSTER_TRIES; tr++) {
        double k[3], o1[3], o2[3], ox, oy;
        dep_direction(rng, k);
        dep_disk(rng, bP + bQ, &ox, &oy);
        /* Orthonormal pair perpendicular to k. */
        double ref[3] = {fabs(k[0]) < 0.9 ? 1 : 0, fabs(k[0]) < 0.9 ? 0 : 1, 0};
        o1[0] = k[1] * ref[2] - k[2] * ref[1];
        o1[1] = k[2] * ref[0] - k[0] * ref[2];
        o1[2] = k[0] * ref[1] - k[1] * ref[0];
        double l = sqrt(dot3(o1, o1));
        for (int d = 0; d < 3; d++) o1[d] /= l;
        o2[0] = k[1] * o1[2] - k[2] * o1[1];
        o2[1] = k[2] * o1[0] - k[0] * o1[2];
        o2[2] = k[0] * o1[1] - k[1] * o1[0];
        double start[3];
        for (int d = 0; d < 3; d++) start[d] = ox * o1[d] + oy * o2[d] - L * k[d];
        double smin = HUGE_VAL;
        for (size_t i = nP; i < nP + nQ; i++) {
            double qi[3] = {q[3 * i] + start[0], q[3 * i + 1] + start[1], q[3 * i + 2] + start[2]};
            for (size_t j = 0; j < nP; j++) {
                double w[3] = {qi[0] - q[3 * j], qi[1] - q[3 * j + 1], qi[2] - q[3 * j + 2]};
                double D = s[i] + s[j], b = dot3(w, k), c = dot3(w, w) - D * D;
                double disc = b * b - c;
                if (disc < 0) continue;
                double t = -b - sqrt(disc);
                if (t < smin) smin = t;
            }
        }
        if (smin == HUGE_VAL) continue;
        for (size_t i = nP; i < nP + nQ; i++)
            for (int d = 0; d < 3; d++) q[3 * i + d] += start[d] + smin * k[d];
        dep_recentre(q, s, nP + nQ);
        return ERR_OK;
    }
    return err_set(e, ERR_RUNTIME, "aggregate: no hit after %d tries", DEPOSIT_CLUSTER_TRIES);
}

/* BPCA of n monomers: monomers one by one onto the growing cluster. */
static int dep_bpca(const deposit_params *p, double *q, double *s, size_t n, gsl_rng *rng,
                    err_t *e)
{
    for (size_t i = 0; i < n; i++) {
        s[i] = deposit_radius(p, rng);
        q[3 * i] = q[3 * i + 1] = q[3 * i + 2] = 0;
        if (i > 0) ERR_TRY(dep_collide(q, s, i, 1, rng, e));
    }
    return ERR_OK;
}

/* BCCA of n monomers: two clusters of floor(n/2) and ceil(n/2), recursively. */
static int dep_bcca(const deposit_params *p, double *q, double *s, size_t n, gsl_rng *rng,
                    err_t *e)
{
    if (n == 1) {
        s[0] = deposit_radius(p, rng);
        q[0] = q[1] = q[2] = 0;
        return ERR_OK;
    }
    size_t h = n / 2;
    ERR_TRY(dep_bcca(p, q, s, h, rng, e));
    ERR_TRY(dep_bcca(p, q + 3 * h, s + h, n - h, rng, e));
    return dep_collide(q, s, h, n - h, rng, e);
}

/* Drop a rigid cluster (offsets q from its centre of mass, radii s) with its
 * centre of mass at (X, Y): it stops at the highest first contact of any
 * monomer. */
static int dep_cluster_drop(const deposit_params *p, deposit_pile *pile, gsl_rng *rng,
                            size_t n, err_t *e)
{
    double *q = pile->qbuf, *s = pile->sbuf, ext = 0;
    for (size_t i = 0; i < n; i++) {
        double l = hypot(q[3 * i], q[3 * i + 1]);
        if (l > ext) ext = l;
    }
    double X, Y, Z = -HUGE_VAL;
    dep_disk(rng, p->pile_radius - ext, &X, &Y);
    for (size_t i = 0; i < n; i++) {
        long hit;
        double zc = dep_fall(p, pile, X + q[3 * i], Y + q[3 * i + 1], s[i], HUGE_VAL, HIT_NONE,
                             &hit);
        if (zc - q[3 * i + 2] > Z) Z = zc - q[3 * i + 2];
    }
    for (size_t i = 0; i < n; i++) {
        double x[3] = {X + q[3 * i], Y + q[3 * i + 1], Z + q[3 * i + 2]};
        ERR_TRY(deposit_add(p, pile, x, s[i], e));
    }
    return ERR_OK;
}

static int dep_cluster(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, size_t n,
                       int bcca, err_t *e)
{
    if (pile->qcap < n) {
        double *nq = realloc(pile->qbuf, 3 * n * sizeof *nq);
        if (nq) pile->qbuf = nq;
        double *ns = realloc(pile->sbuf, n * sizeof *ns);
        if (ns) pile->sbuf = ns;
        if (!nq || !ns) return err_set(e, ERR_RUNTIME, "out of memory for an aggregate");
        pile->qcap = n;
    }
    for (int tr = 0;; tr++) {
        if (bcca) ERR_TRY(dep_bcca(p, pile->qbuf, pile->sbuf, n, rng, e));
        else ERR_TRY(dep_bpca(p, pile->qbuf, pile->sbuf, n, rng, e));
        double ext = 0;
        for (size_t i = 0; i < n; i++) {
            double l = hypot(pile->qbuf[3 * i], pile->qbuf[3 * i + 1]);
            if (l > ext) ext = l;
        }
        if (ext < p->pile_radius) break;
        if (tr + 1 >= DEPOSIT_WIDE_TRIES)
            return err_set(e, ERR_INPUT, "aggregates of %zu monomers are wider than the pile "
                           "(%g m): use fewer monomers", n, p->pile_radius);
    }
    return dep_cluster_drop(p, pile, rng, n, e);
}

static int dep_aggregate(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e)
{
    return dep_cluster(p, pile, rng, (size_t)p->agg_monomers, 0, e);
}

static int dep_fluffy(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, err_t *e)
{
    return dep_cluster(p, pile, rng, (size_t)p->fluffy_monomers, 1, e);
}

/* ---------------------------------------------------------------- build */

int deposit_units(const deposit_params *p, int method, size_t nunits, gsl_rng *rng,
                  deposit_pile *pile, err_t *e)
{
    if (method < 0 || method >= DEPOSIT_NMETHODS)
        return err_set(e, ERR_INPUT, "deposit: unknown method code %d", method);
    for (size_t u = 0; u < nunits; u++) {
        ERR_TRY(deposit_methods[method].unit(p, pile, rng, e));
        pile->units++;
    }
    return ERR_OK;
}

int deposit_build(const deposit_params *p, int method, double target, gsl_rng *rng,
                  deposit_pile *pile, rim_state *out, err_t *e)
{
    rim_geom quick = p->rim;
    quick.samples = DEPOSIT_QUICK_SAMPLES;
    quick.core_fraction = DEPOSIT_QUICK_CORE;
    size_t batch = 1;
    for (;;) {
        ERR_TRY(deposit_units(p, method, batch, rng, pile, e));
        rim_state st;
        ERR_TRY(rim_measure(&quick, pile->pos, pile->r, pile->m, NULL, pile->n, &st, e));
        if (st.thickness >= target) break;
        /* Thickness grows about linearly with the units: aim at half the
         * estimated remainder, so the target is approached from below and
         * the last steps are single units. */
        double need = st.thickness > 0 ? (double)pile->units * target / st.thickness
                                       : 2.0 * (double)pile->units;
        double rest = 0.5 * (need - (double)pile->units);
        if (rest > (double)pile->units) rest = (double)pile->units;
        batch = rest < 1 ? 1 : (size_t)rest;
    }
    return rim_measure(&p->rim, pile->pos, pile->r, pile->m, NULL, pile->n, out, e);
}

int deposit_test_pile(piles_t *pl, size_t n, double rmin, double rmax, double pile_radius,
                      double rch, const material_t *mat, uint64_t seed, err_t *e)
{
    contact_model cm;
    ERR_TRY(contact_setup(&cm, mat, "paper", 0.1, 1.0, e));
    double *pos = malloc(3 * n * sizeof *pos), *r = malloc(n * sizeof *r), *m = malloc(n * sizeof *m);
    gsl_rng *g = rng_stream(seed, "bpd-pile", 0, e);
    int st = ERR_OK;
    if (!pos || !r || !m || !g) {
        st = g ? err_set(e, ERR_RUNTIME, "out of memory") : (e->code ? e->code : ERR_RUNTIME);
        goto out;
    }
    /* power law n(r) ~ r^-3.5 by inversion of its cumulative distribution */
    const double q = -2.5;
    double a = pow(rmin, q), b = pow(rmax, q);
    for (size_t i = 0; i < n; i++) {
        double ri = pow(a + gsl_rng_uniform(g) * (b - a), 1.0 / q);
        double rho_ = pile_radius * sqrt(gsl_rng_uniform(g)), ph = 2 * M_PI * gsl_rng_uniform(g);
        double x = rho_ * cos(ph), y = rho_ * sin(ph);
        double rw = ri * rch / (ri + rch);
        double dw = contact_delta_eq(&cm, rw);
        double zs = sqrt(pow(rch + ri - dw, 2) - x * x - y * y) - rch;
        double z = zs;
        for (size_t j = 0; j < i; j++) {
            double dd = ri + r[j] - contact_delta_eq(&cm, ri * r[j] / (ri + r[j]));
            double ex = x - pos[3 * j], ey = y - pos[3 * j + 1], h2 = ex * ex + ey * ey;
            if (h2 >= dd * dd) continue;
            double zc = pos[3 * j + 2] + sqrt(dd * dd - h2);
            if (zc > z) z = zc;
        }
        pos[3 * i] = x, pos[3 * i + 1] = y, pos[3 * i + 2] = z;
        r[i] = ri;
        m[i] = 4.0 / 3.0 * M_PI * ri * ri * ri * mat->rho;
    }
    rim_geom geo = {rch, pile_radius, 0.95, 0.5, 1 << 14};
    rim_state rs;
    ERR_TRY_GOTO(st, rim_measure(&geo, pos, r, m, NULL, n, &rs, e), out);
    pl->chondrule_radius = rch;
    pl->pile_radius = pile_radius;
    pl->density = mat->rho;
    ERR_TRY_GOTO(st, piles_append(pl, pos, r, m, n, 0, (int64_t)seed, rs.porosity, rs.thickness,
                                  rs.mass, e), out);
out:
    if (g) gsl_rng_free(g);
    free(pos), free(r), free(m);
    return st;
}
