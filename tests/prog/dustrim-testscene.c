/* dustrim-testscene: write a synthetic collision file (collision.h5, schema
 * dustrim-collision v1, docs/data.md) for the renderer's tests and demos
 * while the collision engine is being built.
 *
 * The scene is built, not simulated: a porous pile grown by ballistic
 * deposition of polydisperse spheres onto the chondrule cap inside the pile
 * radius, a particle-cluster (BPCA) aggregate aimed at it, and a kinematic
 * "impact" after the first contact: the projectile sinks into the pile and
 * flattens, grains near the impact point are pushed away from it and relax
 * exponentially (displaced), the upper ones close to it fly off ballistically
 * (lost), a few projectile monomers bounce.  No forces, no energy budget: the
 * numbers only have to look like a collision, at the right sizes.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "cli.h"
#include "conf.h"
#include "h5io.h"
#include "record.h"
#include "rng.h"
#include "snap.h"

#define PROG "dustrim-testscene"

/* Sinking-in depth of the projectile, as a fraction of its bounding radius
 * (chosen by eye: a visible crater). */
#define TS_SINK_FRACTION 2.5
/* ... but at most this fraction of the pile's top height (thin piles). */
#define TS_SINK_MAX 0.6
/* Largest approach of a grain towards its support, in contact distances. */
#define TS_APPROACH_MAX 0.3
/* Height quantile of the pile grains taken as its surface height. */
#define TS_SURFACE_QUANTILE 0.9
/* Flattening of the projectile along the impact direction at the end. */
#define TS_FLATTEN 0.5
/* Radius of the compacted zone around the impact axis, in projectile
 * bounding radii; grains within TS_EJECT_RADIUS of it and above
 * TS_EJECT_HEIGHT of the pile's top height may be knocked out. */
#define TS_CRATER_RADII 3.5
#define TS_EJECT_RADIUS 0.4
#define TS_EJECT_HEIGHT 0.6
/* Share of crater grains in the upper half of the pile that fly off, and of
 * projectile monomers that bounce. */
#define TS_EJECT_SHARE 0.3
#define TS_BOUNCE_SHARE 0.08
/* Attempts per deposited grain / monomer before giving up on it. */
#define TS_MAX_TRIES 1000

typedef struct {
    long seed;                 /* 1 */
    long n_pile;               /* 1 */
    double r_min, r_max;       /* m, log-uniform pile grain radii */
    double pile_radius;        /* m */
    double chondrule_radius;   /* m */
    double density;            /* kg/m^3 */
    long proj_monomers;        /* 1 */
    double proj_radius;        /* m, projectile monomer radius */
    double speed;              /* m/s */
    double angle;              /* rad from the pile axis */
    double impact_x;           /* m, aim offset on the pile top */
    double t_end;              /* s */
    double relax_time;         /* s */
    double eject_speed;        /* m/s */
    long sequence;             /* 1, extra frames seq_NNN for an animation */
} ts_conf;

#define K(sec, key, type, unit, def, lo, hi, field, doc) \
    {sec, key, type, unit, def, lo, hi, NULL, offsetof(ts_conf, field), doc}
static const conf_key ts_keys[] = {
    K("testscene", "seed", CONF_INT, "1", "1", 0, 2147483647, seed, "run seed of the synthetic scene"),
    K("testscene", "n_pile", CONF_INT, "1", "3000", 1, 200000, n_pile, "pile grains"),
    K("testscene", "r_min", CONF_REAL, "m", "0.5e-6", 1e-8, 1e-4, r_min,
      "smallest pile grain radius (paper: monomers 0.5-10 um)"),
    K("testscene", "r_max", CONF_REAL, "m", "2.5e-6", 1e-8, 1e-4, r_max,
      "largest pile grain radius; radii are log-uniform in [r_min, r_max]"),
    K("testscene", "pile_radius", CONF_REAL, "m", "50e-6", 1e-6, 1e-3, pile_radius,
      "radius of the pile's footprint (paper: 50 um)"),
    K("testscene", "chondrule_radius", CONF_REAL, "m", "500e-6", 1e-5, 1e-2, chondrule_radius,
      "chondrule radius R_ch (paper: 500 um)"),
    K("testscene", "density", CONF_REAL, "kg/m^3", "1000", 100, 10000, density,
      "grain material density (physics.md: ice, 1000 kg/m^3)"),
    K("testscene", "proj_monomers", CONF_INT, "1", "150", 1, 100000, proj_monomers,
      "monomers in the projectile aggregate"),
    K("testscene", "proj_radius", CONF_REAL, "m", "1.2e-6", 1e-8, 1e-4, proj_radius,
      "projectile monomer radius"),
    K("testscene", "speed", CONF_REAL, "m/s", "20", 1e-3, 1e3, speed, "impact speed"),
    K("testscene", "angle", CONF_REAL, "rad", "0.2", 0, 1.5, angle,
      "incidence angle from the pile axis (paper: 0-30 deg), tilted towards +x"),
    K("testscene", "impact_x", CONF_REAL, "m", "0", -1e-3, 1e-3, impact_x,
      "x of the aim point on the pile axis plane"),
    K("testscene", "t_end", CONF_REAL, "s", "5e-6", 1e-9, 1, t_end,
      "time of the end frame (paper: runs stopped after 5 us)"),
    K("testscene", "relax_time", CONF_REAL, "s", "0.6e-6", 1e-10, 1, relax_time,
      "e-folding time of the grains' settling after contact; the mid frame is one such time "
      "after first contact"),
    K("testscene", "eject_speed", CONF_REAL, "m/s", "8", 0, 1e3, eject_speed,
      "speed of grains knocked out of the pile"),
    K("testscene", "sequence", CONF_INT, "1", "24", 0, 1000, sequence,
      "extra frames seq_000... for animations at t_end (k/(n-1))^2, dense early (0: none)"),
};
static const conf_schema ts_schema = {"testscene",
                                      "dustrim-testscene: a synthetic collision file for the "
                                      "renderer's tests and demos",
                                      ts_keys, sizeof ts_keys / sizeof ts_keys[0]};

typedef struct {
    const ts_conf *c;
    size_t n, np;              /* all grains, pile grains */
    double *r, *m;             /* m, kg */
    int64_t *origin;           /* 1 */
    double *p0;                /* m, initial positions */
    double *pc;                /* m, positions at first contact */
    double *disp;              /* m, displacement after contact (relaxing), n x 3 */
    double *vej;               /* m/s, ballistic velocity of ejected grains (0 otherwise), n x 3 */
    double *tej;               /* s, ejection start */
    size_t *support;           /* 1, the grain a pile grain landed on (SIZE_MAX: the surface) */
    double u[3];               /* 1, impact direction */
    double t_c;                /* s, first contact */
    double contact[3];         /* m, first contact point */
    double proj_mass;          /* kg */
} scene;

static double urand(gsl_rng *g, double a, double b) { return a + (b - a) * gsl_rng_uniform(g); }

static void unit_random(gsl_rng *g, double d[3])
{
    double z = urand(g, -1, 1), ph = urand(g, 0, 2 * M_PI), s = sqrt(1 - z * z);
    d[0] = s * cos(ph);
    d[1] = s * sin(ph);
    d[2] = z;
}

/* Height of a grain centre of radius r resting on the chondrule at (x, y). */
static double surface_z(double R, double x, double y, double r)
{
    return -R + sqrt((R + r) * (R + r) - x * x - y * y);
}

/* Ballistic deposition: each grain falls along -z at a random (x, y) in the
 * footprint and stops at its first contact (a grain or the surface).
 * Column grid of cell 2 r_max holds the grains by (x, y). */
static int build_pile(scene *s, gsl_rng *g, err_t *e)
{
    const ts_conf *c = s->c;
    double cell = 2 * c->r_max, lo = -c->pile_radius - cell;
    int nc = (int)ceil(2 * (c->pile_radius + cell) / cell) + 1;
    size_t *head = err_malloc(e, (size_t)nc * nc, sizeof *head, "pile columns");
    size_t *next = err_malloc(e, s->np, sizeof *next, "pile column links");
    if (!head || !next) {
        free(head);
        free(next);
        return ERR_RUNTIME;
    }
    for (size_t k = 0; k < (size_t)nc * nc; k++) head[k] = SIZE_MAX;
    double lr = log(c->r_min), hr = log(c->r_max);
    for (size_t i = 0; i < s->np; i++) {
        double r = exp(urand(g, lr, hr < lr ? lr : hr)), x, y;
        do {
            x = urand(g, -c->pile_radius, c->pile_radius);
            y = urand(g, -c->pile_radius, c->pile_radius);
        } while (x * x + y * y > c->pile_radius * c->pile_radius);
        double z = surface_z(c->chondrule_radius, x, y, r);
        size_t sup = SIZE_MAX;
        int cx = (int)((x - lo) / cell), cy = (int)((y - lo) / cell);
        for (int ax = cx - 1; ax <= cx + 1; ax++)
            for (int ay = cy - 1; ay <= cy + 1; ay++) {
                if (ax < 0 || ay < 0 || ax >= nc || ay >= nc) continue;
                for (size_t j = head[(size_t)ax * nc + ay]; j != SIZE_MAX; j = next[j]) {
                    double dx = x - s->p0[3 * j], dy = y - s->p0[3 * j + 1], rr = r + s->r[j];
                    double h2 = dx * dx + dy * dy;
                    if (h2 >= rr * rr) continue;
                    double zj = s->p0[3 * j + 2] + sqrt(rr * rr - h2);
                    if (zj > z) z = zj, sup = j;
                }
            }
        s->r[i] = r;
        s->p0[3 * i] = x;
        s->p0[3 * i + 1] = y;
        s->p0[3 * i + 2] = z;
        s->support[i] = sup;
        size_t key = (size_t)cx * nc + cy;
        next[i] = head[key];
        head[key] = i;
    }
    free(head);
    free(next);
    return ERR_OK;
}

/* First s >= 0 at which a sphere at o + s*d (radius sum rr) touches q; INFINITY if never. */
static double ray_hit(const double o[3], const double d[3], const double q[3], double rr)
{
    double w[3] = {o[0] - q[0], o[1] - q[1], o[2] - q[2]};
    double b = w[0] * d[0] + w[1] * d[1] + w[2] * d[2];
    double cc = w[0] * w[0] + w[1] * w[1] + w[2] * w[2] - rr * rr;
    double disc = b * b - cc;
    if (disc < 0) return INFINITY;
    double sh = -b - sqrt(disc);
    return sh >= 0 ? sh : INFINITY;
}

/* Particle-cluster aggregate: monomers arrive one by one on straight lines
 * from random directions with random offsets and stick where they first
 * touch.  Positions relative to the centre of mass; returns the bounding
 * radius. */
static int build_projectile(scene *s, gsl_rng *g, double *rb, err_t *e)
{
    size_t m = s->n - s->np;
    double *q = s->p0 + 3 * s->np, r = s->c->proj_radius, rad = r;
    memset(q, 0, 3 * sizeof *q);
    for (size_t i = 1; i < m; i++) {
        int placed = 0;
        for (int t = 0; t < TS_MAX_TRIES && !placed; t++) {
            double d[3], b[3], o[3];
            unit_random(g, d);
            unit_random(g, b);
            double bd = b[0] * d[0] + b[1] * d[1] + b[2] * d[2], bn = 0;
            for (int k = 0; k < 3; k++) b[k] -= bd * d[k], bn += b[k] * b[k];
            bn = sqrt(bn);
            double off = urand(g, 0, rad + r) / (bn > 0 ? bn : 1);
            for (int k = 0; k < 3; k++) {
                o[k] = b[k] * off + d[k] * (rad + 3 * r);
                d[k] = -d[k];
            }
            double best = INFINITY;
            for (size_t j = 0; j < i; j++) {
                double sh = ray_hit(o, d, q + 3 * j, 2 * r);
                if (sh < best) best = sh;
            }
            if (!isfinite(best)) continue;
            for (int k = 0; k < 3; k++) q[3 * i + k] = o[k] + best * d[k];
            double dn = sqrt(q[3 * i] * q[3 * i] + q[3 * i + 1] * q[3 * i + 1] +
                             q[3 * i + 2] * q[3 * i + 2]) + r;
            if (dn > rad) rad = dn;
            placed = 1;
        }
        if (!placed) return err_set(e, ERR_RUNTIME, "projectile: monomer %zu found no place", i);
    }
    double com[3] = {0, 0, 0};
    for (size_t i = 0; i < m; i++)
        for (int k = 0; k < 3; k++) com[k] += q[3 * i + k] / m;
    *rb = 0;
    for (size_t i = 0; i < m; i++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) {
            q[3 * i + k] -= com[k];
            d2 += q[3 * i + k] * q[3 * i + k];
        }
        if (sqrt(d2) + r > *rb) *rb = sqrt(d2) + r;
    }
    return ERR_OK;
}

/* State at time t: positions (and velocities) of every grain. */
static void state_at(const scene *s, double t, double *pos, double *vel)
{
    double sc = t > s->t_c ? 1 - exp(-(t - s->t_c) / s->c->relax_time) : 0;
    double dsc = t > s->t_c ? exp(-(t - s->t_c) / s->c->relax_time) / s->c->relax_time : 0;
    for (size_t i = 0; i < s->n; i++) {
        for (int k = 0; k < 3; k++) {
            size_t a = 3 * i + k;
            double p, v;
            if (t <= s->t_c && s->origin[i]) {  /* projectile in flight */
                p = s->pc[a] - (s->t_c - t) * s->c->speed * s->u[k];
                v = s->c->speed * s->u[k];
            } else {
                p = s->pc[a] + sc * s->disp[a];
                v = dsc * s->disp[a];
            }
            if (t > s->tej[i]) {
                p += (t - s->tej[i]) * s->vej[a];
                v += s->vej[a];
            }
            pos[a] = p;
            vel[a] = v;
        }
    }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double grain_height(const scene *s, size_t i)
{
    const double *p = s->pc + 3 * i;
    double R = s->c->chondrule_radius;
    return sqrt(p[0] * p[0] + p[1] * p[1] + (p[2] + R) * (p[2] + R)) - R;
}

/* Target downward move of pile grain i: largest on the impact axis and at
 * the top, smooth, zero beyond the crater radius. */
static double target_fall(const scene *s, size_t i, double sink, double crater, double top)
{
    double rho = hypot(s->pc[3 * i] - s->contact[0], s->pc[3 * i + 1] - s->contact[1]);
    if (rho >= crater) return 0;
    return sink * pow(1 - rho / crater, 2) * grain_height(s, i) / top;
}

static int build(scene *s, err_t *e)
{
    const ts_conf *c = s->c;
    gsl_rng *g = rng_stream((uint64_t)c->seed, "testscene", 0, e);
    if (!g) return ERR_RUNTIME;
    int st;
    double rb = 0;
    ERR_TRY_GOTO(st, build_pile(s, g, e), done);
    ERR_TRY_GOTO(st, build_projectile(s, g, &rb, e), done);
    for (size_t i = 0; i < s->n; i++) {
        s->origin[i] = i >= s->np;
        if (s->origin[i]) s->r[i] = c->proj_radius;
        s->m[i] = c->density * 4.0 / 3.0 * M_PI * pow(s->r[i], 3);
        s->tej[i] = INFINITY;
    }
    s->u[0] = sin(c->angle);
    s->u[1] = 0;
    s->u[2] = -cos(c->angle);
    /* aim: the line through (impact_x, 0, top) along u; start well above */
    double top = 0;
    for (size_t i = 0; i < s->np; i++)
        if (s->p0[3 * i + 2] + s->r[i] > top) top = s->p0[3 * i + 2] + s->r[i];
    double back = top + 2 * rb, aim[3] = {c->impact_x, 0, top}, start[3];
    for (int k = 0; k < 3; k++) start[k] = aim[k] - back * s->u[k];
    /* travel to the first contact (pile grain or surface) */
    double best = INFINITY;
    size_t bi = 0, bj = 0;
    for (size_t i = s->np; i < s->n; i++) {
        double o[3];
        for (int k = 0; k < 3; k++) o[k] = start[k] + s->p0[3 * i + k];
        for (size_t j = 0; j < s->np; j++) {
            double sh = ray_hit(o, s->u, s->p0 + 3 * j, s->r[i] + s->r[j]);
            if (sh < best) best = sh, bi = i, bj = j;
        }
        double cch[3] = {0, 0, -c->chondrule_radius};
        double sh = ray_hit(o, s->u, cch, c->chondrule_radius + s->r[i]);
        if (sh < best) best = sh, bi = i, bj = SIZE_MAX;
    }
    if (!isfinite(best)) {
        st = err_set(e, ERR_INPUT, "the projectile misses the pile and the chondrule");
        goto done;
    }
    /* initial gap: a quarter of the projectile's radius before contact */
    double gap = 0.25 * rb;
    memcpy(s->pc, s->p0, s->n * 3 * sizeof *s->pc);
    for (size_t i = s->np; i < s->n; i++)
        for (int k = 0; k < 3; k++) {
            s->pc[3 * i + k] = start[k] + s->p0[3 * i + k] + best * s->u[k];
            s->p0[3 * i + k] = s->pc[3 * i + k] - gap * s->u[k];
        }
    s->t_c = gap / c->speed;
    for (int k = 0; k < 3; k++)
        s->contact[k] = bj == SIZE_MAX ? s->pc[3 * bi + k]
                                       : 0.5 * (s->pc[3 * bi + k] + s->p0[3 * bj + k]);
    /* the kinematic impact */
    /* the compaction scales with the typical surface height, not the tallest column */
    double *hs = malloc(s->np * sizeof *hs);
    if (!hs) {
        st = err_set(e, ERR_RUNTIME, "out of memory (heights)");
        goto done;
    }
    for (size_t i = 0; i < s->np; i++) hs[i] = grain_height(s, i);
    qsort(hs, s->np, sizeof *hs, cmp_double);
    top = hs[(size_t)(TS_SURFACE_QUANTILE * (s->np - 1))];
    free(hs);
    double sink = fmin(TS_SINK_FRACTION * rb, TS_SINK_MAX * top), crater = TS_CRATER_RADII * rb;
    double pcom[3] = {0, 0, 0};
    for (size_t i = s->np; i < s->n; i++)
        for (int k = 0; k < 3; k++) pcom[k] += s->pc[3 * i + k] / (double)(s->n - s->np);
    for (size_t i = 0; i < s->n; i++) {
        double *d = s->disp + 3 * i, w[3], dist = 0;
        for (int k = 0; k < 3; k++) {
            w[k] = s->pc[3 * i + k] - s->contact[k];
            dist += w[k] * w[k];
        }
        dist = sqrt(dist);
        if (s->origin[i]) {
            /* sink along u and flatten towards the projectile's centre plane */
            double along = 0;
            for (int k = 0; k < 3; k++) along += (s->pc[3 * i + k] - pcom[k]) * s->u[k];
            /* ride down with the compacted surface under it, flattened */
            double hp = sqrt(s->pc[3 * i] * s->pc[3 * i] + s->pc[3 * i + 1] * s->pc[3 * i + 1] +
                             pow(s->pc[3 * i + 2] + c->chondrule_radius, 2)) - c->chondrule_radius;
            double fall = sink * pow(fmax(0, 1 - hypot(w[0], w[1]) / crater), 2) * fmin(hp / top, 1);
            for (int k = 0; k < 3; k++) d[k] = -TS_FLATTEN * along * s->u[k];
            d[2] -= fall;
            if (gsl_rng_uniform(g) < TS_BOUNCE_SHARE && along < 0) {
                double up[3];
                unit_random(g, up);
                up[2] = fabs(up[2]) + 1;
                double nn = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
                for (int k = 0; k < 3; k++) s->vej[3 * i + k] = c->eject_speed * up[k] / nn;
                s->tej[i] = s->t_c + c->relax_time;
            }
            continue;
        }
        /* compaction: every grain of a column sinks in proportion to its
         * height, so supports close up instead of opening; smooth in rho */
        /* compaction along the support tree of the deposition: a grain
         * moves with the grain it rests on plus its own approach towards it
         * (at most TS_APPROACH_MAX of the contact distance), so contacts
         * close instead of opening; the approaches add up along a chain to
         * the target fall of the grain. */
        size_t sp = s->support[i];
        double fall = target_fall(s, i, sink, crater, top);
        if (sp != SIZE_MAX) {
            if (isfinite(s->tej[sp])) {  /* its support is knocked out: it goes along */
                memcpy(s->vej + 3 * i, s->vej + 3 * sp, 3 * sizeof *s->vej);
                s->tej[i] = s->tej[sp];
                continue;
            }
            double to[3], tn = 0;
            for (int k = 0; k < 3; k++) {
                to[k] = s->pc[3 * sp + k] - s->pc[3 * i + k];
                tn += to[k] * to[k];
            }
            tn = sqrt(tn);
            double step = fmin(fmax(fall - target_fall(s, sp, sink, crater, top), 0),
                               TS_APPROACH_MAX * tn);
            for (int k = 0; k < 3; k++) d[k] = s->disp[3 * sp + k] + step * to[k] / tn;
        }
        double rho = hypot(w[0], w[1]), height = grain_height(s, i);
        if (rho < TS_EJECT_RADIUS * crater && height > TS_EJECT_HEIGHT * top &&
            gsl_rng_uniform(g) < TS_EJECT_SHARE) {
            double dir[3] = {w[0], w[1], fabs(w[2]) + 0.5 * dist}, nn = 0;
            for (int k = 0; k < 3; k++) nn += dir[k] * dir[k];
            nn = sqrt(nn);
            for (int k = 0; k < 3; k++) {
                s->vej[3 * i + k] = c->eject_speed * dir[k] / (nn > 0 ? nn : 1) * urand(g, 0.3, 1);
                d[k] = 0;
            }
            s->tej[i] = s->t_c + dist / c->speed;
        }
    }
    s->proj_mass = 0;
    for (size_t i = s->np; i < s->n; i++) s->proj_mass += s->m[i];
    st = ERR_OK;
done:
    gsl_rng_free(g);
    return st;
}

static int write_frame(h5io_file *f, const scene *s, const char *group, double t, int with_time,
                       double *pos, double *vel, err_t *e)
{
    char path[128];
    size_t dims[2] = {s->n, 3};
    state_at(s, t, pos, vel);
    ERR_TRY(h5io_group(f, group, "grain states at one time", e));
    snprintf(path, sizeof path, "%s/position", group);
    ERR_TRY(h5io_write(f, path, H5IO_F64, 2, dims, pos, "m", "grain centres", e));
    snprintf(path, sizeof path, "%s/velocity", group);
    ERR_TRY(h5io_write(f, path, H5IO_F64, 2, dims, vel, "m/s", "grain velocities", e));
    if (with_time) ERR_TRY(h5io_attr_f64(f, group, "time", t, e));
    return ERR_OK;
}

static int write_file(const scene *s, const char *out, const h5io_prov *prov, err_t *e)
{
    const ts_conf *c = s->c;
    h5io_file f;
    ERR_TRY(h5io_create(&f, out, SNAP_SCHEMA, SNAP_SCHEMA_VERSION, prov, e));
    double *pos = err_malloc(e, s->n, 3 * sizeof *pos, "positions");
    double *vel = err_malloc(e, s->n, 3 * sizeof *vel, "velocities");
    double *zero = err_malloc(e, s->n, 3 * sizeof *zero, "spins");
    int st = ERR_RUNTIME;
    if (!pos || !vel || !zero) goto fail;
    size_t n1[1] = {s->n}, n3[2] = {s->n, 3};
    ERR_TRY_GOTO(st, h5io_group(&f, "/grains", "per-grain constants", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/radius", H5IO_F64, 1, n1, s->r, "m", "grain radius", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/mass", H5IO_F64, 1, n1, s->m, "kg", "grain mass", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/origin", H5IO_I64, 1, n1, s->origin, "1",
                                "0 pile grain, 1 projectile monomer", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/initial_position", H5IO_F64, 2, n3, s->p0, "m",
                                "grain centres at t = 0", e), fail);
    ERR_TRY_GOTO(st, write_frame(&f, s, "/final", c->t_end, 0, pos, vel, e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/final/omega", H5IO_F64, 2, n3, zero, "rad/s",
                                "grain spins (the synthetic scene has none)", e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/frames", "kept frames", e), fail);
    ERR_TRY_GOTO(st, write_frame(&f, s, "/frames/first_contact", s->t_c, 1, pos, vel, e), fail);
    ERR_TRY_GOTO(st, write_frame(&f, s, "/frames/mid", s->t_c + c->relax_time, 1, pos, vel, e), fail);
    ERR_TRY_GOTO(st, write_frame(&f, s, "/frames/end", c->t_end, 1, pos, vel, e), fail);
    for (long k = 0; k < c->sequence; k++) {
        char g[64];
        snprintf(g, sizeof g, "/frames/seq_%03ld", k);
        /* quadratic time grid: most frames while the grains still move */
        double q = c->sequence > 1 ? (double)k / (c->sequence - 1) : 1;
        double t = c->t_end * q * q;
        ERR_TRY_GOTO(st, write_frame(&f, s, g, t, 1, pos, vel, e), fail);
    }
    /* diagnostics: translational kinetic energy on a time grid */
    enum { NDIAG = 51 };
    double tt[NDIAG], ek[NDIAG];
    for (int k = 0; k < NDIAG; k++) {
        tt[k] = c->t_end * k / (NDIAG - 1);
        state_at(s, tt[k], pos, vel);
        ek[k] = 0;
        for (size_t i = 0; i < s->n; i++)
            ek[k] += 0.5 * s->m[i] * (vel[3 * i] * vel[3 * i] + vel[3 * i + 1] * vel[3 * i + 1] +
                                      vel[3 * i + 2] * vel[3 * i + 2]);
    }
    size_t nd[1] = {NDIAG};
    ERR_TRY_GOTO(st, h5io_group(&f, "/diagnostics", "time series (synthetic scene: time and "
                                "ekin_trans only)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/diagnostics/time", H5IO_F64, 1, nd, tt, "s", "time", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/diagnostics/ekin_trans", H5IO_F64, 1, nd, ek, "J",
                                "translational kinetic energy", e), fail);
    record_t rec;
    memset(&rec, 0, sizeof rec);
    rec.proj_kind = 1;
    rec.proj_count = (int64_t)(s->n - s->np);
    rec.proj_mass = s->proj_mass;
    rec.r_sigma = NAN;
    rec.speed = c->speed;
    rec.angle = c->angle;
    rec.impact_x = c->impact_x;
    rec.ke = 0.5 * s->proj_mass * c->speed * c->speed;
    rec.seed = (int64_t)rng_stream_seed((uint64_t)c->seed, "testscene", 0);
    rec.pile_count = (int64_t)s->np;
    rec.thickness0 = rec.porosity0 = rec.mass0 = NAN;
    rec.range_displaced = rec.range_lost = rec.thickness1 = rec.porosity1 = NAN;
    rec.mass1 = rec.dmass = rec.mean_r_lost = rec.mean_r_kept = rec.energy_error = NAN;
    rec.displaced_pile = rec.lost_pile = rec.displaced_proj = rec.lost_proj = rec.fate = -1;
    rec.loose_pile = -1;
    rec.lost_pile_isolated = rec.displaced_pile_cluster = rec.displaced_pile_radial = -1;
    rec.thickness1_pile = rec.porosity1_pile = NAN;
    ERR_TRY_GOTO(st, record_write(&f, &rec, 1, e), fail);
    struct { const char *k; double v; } fa[] = {
        {"speed", c->speed}, {"angle", c->angle}, {"impact_x", c->impact_x}, {"impact_y", 0},
        {"first_contact_x", s->contact[0]}, {"first_contact_y", s->contact[1]},
        {"first_contact_z", s->contact[2]}, {"chondrule_radius", c->chondrule_radius},
        {"pile_radius", c->pile_radius}, {"wall_s", 0}, {"particle_steps", 0}};
    for (size_t k = 0; k < sizeof fa / sizeof fa[0]; k++)
        ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", fa[k].k, fa[k].v, e), fail);
    struct { const char *k; int64_t v; } ia[] = {{"pile", 0}, {"projectile", 0}, {"steps", 0},
                                                 {"status", 0}};
    for (size_t k = 0; k < sizeof ia / sizeof ia[0]; k++)
        ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", ia[k].k, ia[k].v, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "synthetic",
                                   "kinematic test scene from dustrim-testscene, not a simulation", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_commit(&f, e), fail);
    free(pos);
    free(vel);
    free(zero);
    return ERR_OK;
fail:
    h5io_abort(&f);
    free(pos);
    free(vel);
    free(zero);
    return st ? st : ERR_RUNTIME;
}

static void usage(FILE *o)
{
    fprintf(o, "usage: " PROG " [--config FILE] [--set key=value]... -o OUT.h5\n"
               "       " PROG " --config-doc | --help\n"
               "Writes a synthetic collision file (schema dustrim-collision v1): a ballistic-\n"
               "deposition pile, a BPCA projectile and a kinematic impact, for render tests.\n");
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *conf_path = NULL, *out = NULL;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
    int act = CLI_RUN;
    const cli_opt opts[] = {
        CLI_COMMON_ROWS(&act, &conf_path, &sets),
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        {"-o", CLI_STR, &out, .required = "no output file (-o OUT.h5)"},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(stdout);
    if (act == CLI_DOC) conf_doc_markdown(&ts_schema, stdout);
    if (act != CLI_RUN) return 0;
    ts_conf c;
    if (cli_config(&ts_schema, conf_path, &sets, &c, &e)) return cli_fail(PROG, &e);
    if (c.r_max < c.r_min) {
        err_set(&e, ERR_INPUT, "%s: testscene.r_max: %g is below r_min %g",
                conf_path ? conf_path : "(defaults or --set)", c.r_max, c.r_min);
        return cli_fail(PROG, &e);
    }
    scene s = {0};
    s.c = &c;
    s.np = (size_t)c.n_pile;
    s.n = s.np + (size_t)c.proj_monomers;
    s.r = err_malloc(&e, s.n, sizeof *s.r, "radii");
    s.m = err_malloc(&e, s.n, sizeof *s.m, "masses");
    s.origin = err_malloc(&e, s.n, sizeof *s.origin, "origins");
    s.p0 = err_malloc(&e, s.n, 3 * sizeof *s.p0, "positions");
    s.pc = err_malloc(&e, s.n, 3 * sizeof *s.pc, "positions");
    s.disp = err_malloc(&e, s.n, 3 * sizeof *s.disp, "displacements");
    s.vej = err_malloc(&e, s.n, 3 * sizeof *s.vej, "ejection velocities");
    s.tej = err_malloc(&e, s.n, sizeof *s.tej, "ejection times");
    s.support = err_malloc(&e, s.n, sizeof *s.support, "supports");
    int st = e.code;
    if (!st) st = build(&s, &e);
    if (!st) {
        char hash[17];
        conf_hash_hex(&ts_schema, &c, hash);
        char *text = conf_canonical(&ts_schema, &c);
        h5io_prov prov = {PROG, hash, text, (uint64_t)c.seed, NULL};
        st = write_file(&s, out, &prov, &e);
        free(text);
    }
    free(s.r);
    free(s.m);
    free(s.origin);
    free(s.p0);
    free(s.pc);
    free(s.disp);
    free(s.vej);
    free(s.tej);
    free(s.support);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
