/* grow: the rim-growth Monte Carlo (see grow.h and docs/growth.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "h5io.h"
#include "rng.h"

#define K(sec, key, type, unit, def, lo, hi, ch, field, doc) \
    {sec, key, type, unit, def, lo, hi, ch, offsetof(grow_params, field), doc}

static const conf_key grow_keys[] = {
    K("run", "seed", CONF_INT, "1", "1", 0, 4294967295.0, NULL, seed,
      "run seed; realisation k of alpha i draws from rng_stream(seed, \"grow\", 1000 i + k)"),
    K("run", "alphas", CONF_STR, "", "1e-6,1e-5,1e-4,1e-3,1e-2,1e-1", 0, 0, NULL, alphas,
      "comma-separated turbulence strengths alpha (the paper's 1e-6 ... 1e-1), each in "
      "(0, 1], at most 32"),
    K("run", "realisations", CONF_INT, "1", "4", 1, 999, NULL, realisations,
      "independent realisations per alpha"),
    K("run", "collisions", CONF_INT, "1", "2000", 1, 100000000, NULL, collisions,
      "collisions per realisation (a realisation also stops at t_max or when no dust is left)"),
    K("run", "t_max", CONF_REAL, "s", "0", 0, 1e20, NULL, t_max,
      "time limit per realisation; 0 for none"),
    K("disk", "r_au", CONF_REAL, "AU", "1", 0.01, 1000, NULL, disk.r_au,
      "heliocentric distance (which one the paper used is open: physics.md sec. 6)"),
    K("disk", "sigma_1au", CONF_REAL, "kg/m^2", "17000", 1e-3, 1e8, NULL, disk.sigma_1au,
      "gas surface density at 1 AU (MMSN, Hayashi 1981: 1700 g/cm^2)"),
    K("disk", "sigma_slope", CONF_REAL, "1", "1.5", -5, 5, NULL, disk.sigma_slope,
      "p in Sigma ~ r^-p (MMSN: 1.5)"),
    K("disk", "temp_1au", CONF_REAL, "K", "280", 1, 1e5, NULL, disk.temp_1au,
      "midplane temperature at 1 AU (MMSN: 280 K)"),
    K("disk", "temp_slope", CONF_REAL, "1", "0.5", -5, 5, NULL, disk.temp_slope,
      "q in T ~ r^-q (MMSN: 0.5)"),
    K("disk", "mu", CONF_REAL, "1", "2.34", 0.5, 100, NULL, disk.mu, "mean molecular weight"),
    K("disk", "sigma_mol", CONF_REAL, "m^2", "2e-19", 1e-22, 1e-15, NULL, disk.sigma_mol,
      "H2 collision cross-section for the mean free path (2e-15 cm^2)"),
    K("disk", "dust_to_gas", CONF_REAL, "1", "0.01", 1e-8, 100, NULL, dust_to_gas,
      "dust-to-gas mass ratio; sets the volume V of the simulated region"),
    K("turb", "velocity", CONF_STR, "", "paper", 0, 0, "paper|ormel_cuzzi", velocity,
      "relative-velocity formula: paper = V_g Re^1/4 (St_1 - St_2); ormel_cuzzi = Ormel & "
      "Cuzzi 2007 eq. 16, all regimes"),
    K("turb", "vg_factor", CONF_REAL, "1", "1", 0.1, 10, NULL, vg_factor,
      "V_g = sqrt(vg_factor alpha) c_s: 1 the usual convention, 1.5 in some codes"),
    K("turb", "brownian", CONF_BOOL, "", "false", 0, 1, NULL, brownian,
      "add the Brownian relative speed in quadrature"),
    K("chondrule", "radius", CONF_REAL, "m", "5e-4", 1e-6, 1e-1, NULL, ch_radius,
      "chondrule radius R_ch (paper: 500 um)"),
    K("chondrule", "density", CONF_REAL, "kg/m^3", "3300", 100, 20000, NULL, ch_density,
      "chondrule material density (3300: olivine-rich; reproduces physics.md's speeds)"),
    K("dust", "count", CONF_INT, "1", "20000", 1, 100000000, NULL, count,
      "particles in the dust population"),
    K("dust", "r_min", CONF_REAL, "m", "4.7e-7", 1e-9, 1e-2, NULL, r_min,
      "smallest target radius of the power law (paper: 0.47 um)"),
    K("dust", "r_max", CONF_REAL, "m", "5.1e-5", 1e-9, 1e-2, NULL, r_max,
      "largest target radius of the power law (paper: 51 um)"),
    K("dust", "slope", CONF_REAL, "1", "3.5", 0, 10, NULL, slope,
      "q in n(r) dr ~ r^-q dr (Mathis et al. 1977: 3.5)"),
    K("dust", "ke", CONF_STR, "", "projectile", 0, 0, "projectile|reduced", ke_mode,
      "collision energy: projectile = 1/2 m_d v^2 (the paper's KE), reduced = 1/2 mu v^2"),
    K("rim", "grain_density", CONF_REAL, "kg/m^3", "1000", 100, 20000, NULL, grain_density,
      "density of the rim's grains (ice, physics.md sec. 2)"),
    K("rim", "porosity0", CONF_REAL, "1", "0.9", 0, 0.999, NULL, porosity0,
      "porosity of the first rim layer (hit-and-stick deposits, paper's piles 0.73-0.98)"),
    K("rim", "porosity_min", CONF_REAL, "1", "0.5", 0, 0.999, NULL, porosity_min,
      "lower clip of the rim porosity"),
    K("rim", "porosity_max", CONF_REAL, "1", "0.98", 0, 0.999, NULL, porosity_max,
      "upper clip of the rim porosity (paper's most porous pile)"),
    K("rim", "pile_radius", CONF_REAL, "m", "5e-5", 1e-7, 1e-2, NULL, pile_radius,
      "radius of the pile one collision acts on (paper: 50 um)"),
    K("rim", "model", CONF_STR, "", "paper", 0, 0, "paper|shell", rim_model,
      "how a pile's predicted porosity change maps onto the rim: paper = the whole change "
      "(the rim answers as the pile did), shell = its share of the surface, "
      "pile_radius^2 / (4 R_ch^2) (docs/growth.md)"),
    K("rim", "angle_min", CONF_REAL, "rad", "0", 0, 1.5707963267948966, NULL, angle_min,
      "smallest incidence angle from the normal"),
    K("rim", "angle_max", CONF_REAL, "rad", "0.5235987755982988", 0, 1.5707963267948966, NULL,
      angle_max, "largest incidence angle (paper's campaign: 30 degrees)"),
    K("predictor", "name", CONF_STR, "", "constant", 0, 0, NULL, predictor,
      "collision-outcome predictor (src/learn/predict.h table; 'forest' once it exists); "
      "--predictor overrides"),
    K("predictor", "dmass", CONF_REAL, "kg", "1e-12", -1e-6, 1e-6, NULL, const_dmass,
      "constant predictor: rim mass change per collision (1e-12 kg = 1 ng)"),
    K("predictor", "dthickness", CONF_REAL, "m", "0", -1e-3, 1e-3, NULL, const_dthickness,
      "constant predictor: pile thickness change per collision (not applied: the shell "
      "fixes the thickness from mass and porosity)"),
    K("predictor", "dporosity", CONF_REAL, "1", "0", -1, 1, NULL, const_dporosity,
      "constant predictor: pile porosity change per collision"),
    K("tables", "velocity_points", CONF_INT, "1", "60", 2, 10000, NULL, velocity_points,
      "dust radii (log-spaced over [r_min, r_max]) in growth-velocity.dat"),
};
#undef K

const conf_schema grow_schema = {
    "grow", "dustrim-grow: the rim-growth Monte Carlo (grow.conf).", grow_keys,
    sizeof grow_keys / sizeof grow_keys[0]};

/* The paper's reading: the rim state that the next impact meets is the
 * state the pile was left in, so the rim takes the whole predicted change
 * (the paper ties its growth pattern to "the reduced porosity of the rimmed
 * chondrule", which a 1/400 share could not produce). */
static double grow_share_paper(const grow_params *p)
{
    (void)p;
    return 1.0;
}

/* The area-averaged reading: one impact changes its pile's patch, a share
 * r_pile^2 / (4 R_ch^2) of the surface; the rim's mean porosity moves by that
 * share of the pile's change. */
static double grow_share_shell(const grow_params *p)
{
    return p->pile_radius * p->pile_radius / (4.0 * p->ch_radius * p->ch_radius);
}

const grow_rim_model grow_rim_models[] = {
    {"paper", "the rim takes the pile's whole predicted porosity change (the paper's reading)",
     grow_share_paper},
    {"shell", "the rim's mean porosity takes the pile's share of the surface, "
              "r_pile^2 / (4 R_ch^2), of the change", grow_share_shell},
};
const size_t grow_rim_nmodels = sizeof grow_rim_models / sizeof grow_rim_models[0];

int grow_setup(grow_params *p, err_t *e)
{
    p->porosity_share = NAN;
    for (size_t k = 0; k < grow_rim_nmodels; k++)
        if (strcmp(p->rim_model, grow_rim_models[k].name) == 0)
            p->porosity_share = grow_rim_models[k].porosity_share(p);
    if (!(p->porosity_share >= 0))
        return err_set(e, ERR_INPUT, "rim.model: unknown model '%s'", p->rim_model);
    char buf[CONF_STR_MAX];
    snprintf(buf, sizeof buf, "%s", p->alphas);
    ERR_TRY(conf_list_check(p->alphas, "run.alphas", e));
    p->nalpha = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ' || *tok == '\t') tok++;
        char *end;
        errno = 0;
        double a = strtod(tok, &end);
        while (*end == ' ' || *end == '\t') end++;
        if (end == tok || *end || errno == ERANGE || !isfinite(a) || a <= 0 || a > 1 ||
            strpbrk(tok, "xX"))  /* decimal only, as every number of a config */
            return err_set(e, ERR_INPUT, "run.alphas: '%s' is not a number in (0, 1]", tok);
        if (p->nalpha == GROW_MAX_ALPHA)
            return err_set(e, ERR_INPUT, "run.alphas: more than %d values", GROW_MAX_ALPHA);
        p->alpha[p->nalpha++] = a;
    }
    if (p->nalpha == 0) return err_set(e, ERR_INPUT, "run.alphas: empty list");
    if (!(p->r_min < p->r_max))
        return err_set(e, ERR_INPUT, "dust.r_min: %g must be below dust.r_max %g", p->r_min,
                       p->r_max);
    if (!(p->porosity_min <= p->porosity0 && p->porosity0 <= p->porosity_max))
        return err_set(e, ERR_INPUT, "rim.porosity0: %g is outside [porosity_min, porosity_max]",
                       p->porosity0);
    if (!(p->angle_min <= p->angle_max))
        return err_set(e, ERR_INPUT, "rim.angle_min: above rim.angle_max");
    if (turb_find(p->velocity) == NULL)
        return err_set(e, ERR_INPUT, "turb.velocity: '%s' is not one of %s", p->velocity,
                       turb_names());
    if (predict_find(p->predictor) == NULL) {
        char names[256];
        predict_names(names, sizeof names);
        return err_set(e, ERR_INPUT, "predictor.name: '%s' is not one of %s", p->predictor,
                       names);
    }
    return ERR_OK;
}

/* ------------------------------------------------------------------------ */
/* The library, sorted by R_sigma. */

typedef struct {
    double r_sigma;  /* m */
    int64_t index;   /* 1, row in the file */
} grow_sortrow;

static int grow_cmp_rs(const void *a, const void *b)
{
    const grow_sortrow *x = a, *y = b;
    if (x->r_sigma != y->r_sigma) return x->r_sigma < y->r_sigma ? -1 : 1;
    return (x->index > y->index) - (x->index < y->index);  /* ties: file order */
}

void grow_library_free(grow_library *L)
{
    free(L->mass);
    free(L->r_sigma);
    free(L->stokes);
    free(L->kind);
    free(L->count);
    free(L->index);
    memset(L, 0, sizeof *L);
}

int grow_library_init(grow_library *L, const projectiles_t *p, const disk_state *d, err_t *e)
{
    memset(L, 0, sizeof *L);
    if (p->nproj == 0) return err_set(e, ERR_INPUT, "the projectile library is empty");
    size_t n = p->nproj;
    for (size_t k = 0; k < n; k++)
        if (!(p->mass[k] > 0 && p->r_sigma[k] > 0))
            return err_set(e, ERR_INPUT, "projectile %zu: mass and r_sigma must be positive", k);
    L->n = n;
    L->mass = err_malloc(e, n, sizeof(double), "library masses");
    L->r_sigma = err_malloc(e, n, sizeof(double), "library radii");
    L->stokes = err_malloc(e, n, sizeof(double), "library Stokes numbers");
    L->kind = err_malloc(e, n, sizeof(int64_t), "library kinds");
    L->count = err_malloc(e, n, sizeof(int64_t), "library counts");
    L->index = err_malloc(e, n, sizeof(int64_t), "library order");
    if (!L->mass || !L->r_sigma || !L->stokes || !L->kind || !L->count || !L->index) {
        grow_library_free(L);
        return ERR_RUNTIME;
    }
    grow_sortrow *rows = err_malloc(e, n, sizeof *rows, "library sort");
    if (rows == NULL) {
        grow_library_free(L);
        return ERR_RUNTIME;
    }
    for (size_t k = 0; k < n; k++) rows[k] = (grow_sortrow){p->r_sigma[k], (int64_t)k};
    qsort(rows, n, sizeof *rows, grow_cmp_rs);
    for (size_t k = 0; k < n; k++) L->index[k] = rows[k].index;
    free(rows);
    for (size_t j = 0; j < n; j++) {
        size_t k = (size_t)L->index[j];
        L->mass[j] = p->mass[k];
        L->r_sigma[j] = p->r_sigma[k];
        L->kind[j] = p->kind[k];
        L->count[j] = p->count[k];
        L->stokes[j] = disk_stokes(d, p->mass[k], M_PI * p->r_sigma[k] * p->r_sigma[k]);
    }
    return ERR_OK;
}

size_t grow_nearest(const grow_library *L, double r)
{
    size_t lo = 0, hi = L->n;  /* first row with r_sigma >= r */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (L->r_sigma[mid] < r) lo = mid + 1;
        else hi = mid;
    }
    if (lo == 0) return 0;
    if (lo == L->n) return L->n - 1;
    double below = log(r / L->r_sigma[lo - 1]), above = log(L->r_sigma[lo] / r);
    return above < below ? lo : lo - 1;
}

void grow_population(const grow_library *L, const grow_params *p, gsl_rng *r, long *per)
{
    /* Inverse CDF of n(r) ~ r^-q on [r_min, r_max]: with s = 1 - q,
     * r = (r_min^s + u (r_max^s - r_min^s))^(1/s), and log-uniform for q = 1. */
    double s = 1.0 - p->slope;
    double a = pow(p->r_min, s), b = pow(p->r_max, s);
    for (long i = 0; i < p->count; i++) {
        double u = gsl_rng_uniform(r), x;
        if (fabs(s) < 1e-12) x = p->r_min * pow(p->r_max / p->r_min, u);
        else x = pow(a + u * (b - a), 1.0 / s);
        per[grow_nearest(L, x)]++;
    }
}

size_t grow_select(const double *w, size_t n, double total, double u)
{
    double target = u * total, acc = 0.0;
    size_t last = n;
    for (size_t j = 0; j < n; j++) {
        if (w[j] <= 0) continue;
        acc += w[j];
        last = j;
        if (target < acc) return j;
    }
    return last;  /* round-off at the top end: the last row with a positive rate */
}

double grow_radius(const grow_params *p, double m, double phi)
{
    double r3 = p->ch_radius * p->ch_radius * p->ch_radius;
    double vshell = m / (p->grain_density * (1.0 - phi));  /* uniform shell of porosity phi */
    return cbrt(r3 + 3.0 * vshell / (4.0 * M_PI));
}

/* ------------------------------------------------------------------------ */
/* One realisation. */

void grow_series_free(grow_series *s)
{
    free(s->time);
    free(s->rim_mass);
    free(s->thickness);
    free(s->porosity);
    free(s->dust_radius);
    free(s->dust_mass);
    free(s->ke);
    free(s->speed);
    free(s->angle);
    free(s->dmass);
    free(s->dmass_pred);
    free(s->stokes);
    free(s->projectile);
    free(s->gain);
    free(s->clip);
    free(s->outside_mask);
    memset(s, 0, sizeof *s);
}

static int grow_series_alloc(grow_series *s, size_t cap, err_t *e)
{
    double **dv[] = {&s->time, &s->rim_mass, &s->thickness, &s->porosity, &s->dust_radius,
                     &s->dust_mass, &s->ke, &s->speed, &s->angle, &s->dmass, &s->dmass_pred,
                     &s->stokes};
    for (size_t i = 0; i < sizeof dv / sizeof dv[0]; i++)
        if ((*dv[i] = err_malloc(e, cap, sizeof(double), "growth series")) == NULL)
            return ERR_RUNTIME;
    if ((s->projectile = err_malloc(e, cap, sizeof(int64_t), "growth series")) == NULL ||
        (s->gain = err_malloc(e, cap, sizeof(int32_t), "growth series")) == NULL ||
        (s->clip = err_malloc(e, cap, sizeof(int32_t), "growth series")) == NULL ||
        (s->outside_mask = err_malloc(e, cap, sizeof(int64_t), "growth series")) == NULL)
        return ERR_RUNTIME;
    s->cap = cap;
    return ERR_OK;
}

int grow_run(const grow_ctx *c, size_t ia, long k, grow_series *s, err_t *e)
{
    const grow_params *p = c->p;
    const grow_library *L = c->lib;
    const disk_state *d = c->disk;
    memset(s, 0, sizeof *s);
    s->alpha = p->alpha[ia];
    s->realisation = k;
    uint64_t stream = (uint64_t)ia * 1000u + (uint64_t)k;
    s->seed = rng_stream_seed((uint64_t)p->seed, "grow", stream);
    turb_env env;
    ERR_TRY(turb_env_init(&env, d, s->alpha, p->vg_factor, p->brownian, e));
    int st = ERR_OK;
    long *per = NULL;
    double *w = NULL;
    gsl_rng *r = rng_stream((uint64_t)p->seed, "grow", stream, e);
    if (r == NULL) return ERR_RUNTIME;
    ERR_TRY_GOTO(st, grow_series_alloc(s, (size_t)p->collisions, e), done);
    per = calloc(L->n, sizeof *per);
    w = calloc(L->n, sizeof *w);
    if (!per || !w) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the dust population");
        goto done;
    }
    grow_population(L, p, r, per);
    double mdust = 0.0;
    for (size_t j = 0; j < L->n; j++) mdust += (double)per[j] * L->mass[j];
    double volume = mdust / (p->dust_to_gas * d->rho_g);  /* V holding the dust at f_dg rho_g */
    double m_ch = 4.0 / 3.0 * M_PI * pow(p->ch_radius, 3) * p->ch_density;
    double f_patch = p->pile_radius * p->pile_radius / (4.0 * p->ch_radius * p->ch_radius);
    double m_rim = 0.0, phi = p->porosity0, R = p->ch_radius, t = 0.0;
    s->stop = GROW_STOP_COUNT;
    for (long i = 0; i < p->collisions; i++) {
        double M = m_ch + m_rim;
        double st_ch = disk_stokes(d, M, M_PI * R * R);
        double total = 0.0;
        for (size_t j = 0; j < L->n; j++) {
            if (per[j] == 0) {
                w[j] = 0.0;
                continue;
            }
            double v = turb_speed(c->formula, &env, st_ch, L->stokes[j], M, L->mass[j]);
            double rr = R + L->r_sigma[j];
            w[j] = (double)per[j] * M_PI * rr * rr * v / volume;  /* n_j C_j, paper eq. */
            total += w[j];
        }
        if (!(total > 0)) {
            s->stop = GROW_STOP_EMPTY;
            break;
        }
        double dt = -log(gsl_rng_uniform_pos(r)) / total;  /* Gillespie 1977 */
        if (p->t_max > 0 && t + dt > p->t_max) {
            s->stop = GROW_STOP_TIME;
            break;
        }
        t += dt;
        size_t j = grow_select(w, L->n, total, gsl_rng_uniform(r));
        double v = turb_speed(c->formula, &env, st_ch, L->stokes[j], M, L->mass[j]);
        double angle = p->angle_min + (p->angle_max - p->angle_min) * gsl_rng_uniform(r);
        double mk = strcmp(p->ke_mode, "reduced") == 0 ? M * L->mass[j] / (M + L->mass[j])
                                                       : L->mass[j];
        predict_features f = {
            .porosity = phi, .thickness = R - p->ch_radius, .mass = f_patch * m_rim,
            .proj_kind = L->kind[j], .r_sigma = L->r_sigma[j], .proj_mass = L->mass[j],
            .proj_count = L->count[j], .speed = v, .angle = angle, .ke = record_ke(mk, v)};
        predict_outcome o;
        ERR_TRY_GOTO(st, predict_eval(c->pred, &f, &o, e), done);
        double dm = o.dmass;
        int clip = 0;
        if (m_rim + dm < 0) {  /* the rim cannot lose more than it has */
            dm = -m_rim;
            clip = 1;
            s->clipped++;
        }
        m_rim = (m_rim + dm > 0) ? m_rim + dm : 0.0;
        /* The rim model's share of the pile's porosity change (rim.model). */
        phi = fmin(fmax(phi + p->porosity_share * o.dporosity, p->porosity_min), p->porosity_max);
        R = grow_radius(p, m_rim, phi);
        if (o.gain && per[j] > 0) per[j]--;  /* a particle that sticks leaves the population */
        size_t n = s->n++;
        s->time[n] = t;
        s->rim_mass[n] = m_rim;
        s->thickness[n] = R - p->ch_radius;
        s->porosity[n] = phi;
        s->dust_radius[n] = L->r_sigma[j];
        s->dust_mass[n] = L->mass[j];
        s->ke[n] = f.ke;
        s->speed[n] = v;
        s->angle[n] = angle;
        s->dmass[n] = dm;
        s->dmass_pred[n] = o.dmass;
        s->stokes[n] = st_ch;
        s->projectile[n] = L->index[j];
        s->gain[n] = o.gain;
        s->clip[n] = clip;
        s->outside_mask[n] = (int64_t)o.outside;
        s->outside += o.outside != 0;
    }
done:
    free(per);
    free(w);
    gsl_rng_free(r);
    return st;
}

int grow_run_all(const grow_ctx *c, grow_series *runs, err_t *e)
{
    long nr = (long)c->p->nalpha * c->p->realisations;
    int *status = calloc((size_t)nr, sizeof *status);
    err_t *errs = calloc((size_t)nr, sizeof *errs);
    if (!status || !errs) {
        free(status);
        free(errs);
        return err_set(e, ERR_RUNTIME, "out of memory for the run table");
    }
#pragma omp parallel for schedule(dynamic, 1)
    for (long i = 0; i < nr; i++) {
        status[i] = grow_run(c, (size_t)(i / c->p->realisations), i % c->p->realisations,
                             &runs[i], &errs[i]);
        if (c->progress) {
#pragma omp critical(grow_progress)
            progress_step(c->progress, c->progress->done + 1);
        }
    }
    int st = ERR_OK;
    for (long i = 0; i < nr && st == ERR_OK; i++)  /* the first failure in run order */
        if (status[i] != ERR_OK) {
            st = status[i];
            *e = errs[i];
        }
    free(status);
    free(errs);
    return st;
}

/* ------------------------------------------------------------------------ */
/* growth.h5 */

typedef struct {
    const char *name;
    h5io_type type;
    size_t offset;  /* offsetof(grow_series, pointer) */
    const char *units, *description;
} grow_column;

static const grow_column grow_columns[] = {
    {"time", H5IO_F64, offsetof(grow_series, time), "s", "time of the collision"},
    {"rim_mass", H5IO_F64, offsetof(grow_series, rim_mass), "kg", "rim mass after"},
    {"thickness", H5IO_F64, offsetof(grow_series, thickness), "m",
     "rim thickness after (uniform shell)"},
    {"porosity", H5IO_F64, offsetof(grow_series, porosity), "1", "rim porosity after"},
    {"dust_radius", H5IO_F64, offsetof(grow_series, dust_radius), "m",
     "R_sigma of the dust partner"},
    {"dust_mass", H5IO_F64, offsetof(grow_series, dust_mass), "kg", "mass of the dust partner"},
    {"ke", H5IO_F64, offsetof(grow_series, ke), "J", "collision kinetic energy"},
    {"speed", H5IO_F64, offsetof(grow_series, speed), "m/s", "relative speed"},
    {"angle", H5IO_F64, offsetof(grow_series, angle), "rad", "incidence angle from the normal"},
    {"dmass", H5IO_F64, offsetof(grow_series, dmass), "kg",
     "rim mass change applied (after the clip at zero)"},
    {"dmass_predicted", H5IO_F64, offsetof(grow_series, dmass_pred), "kg",
     "rim mass change the predictor gave (before the clip)"},
    {"stokes", H5IO_F64, offsetof(grow_series, stokes), "1",
     "Stokes number of the rimmed chondrule before the collision"},
    {"projectile", H5IO_I64, offsetof(grow_series, projectile), "1",
     "row of the partner in projectiles.h5"},
    {"gain", H5IO_I32, offsetof(grow_series, gain), "1", "1 if the predictor said gain"},
    {"clipped", H5IO_I32, offsetof(grow_series, clip), "1",
     "1 if the predicted loss exceeded the rim mass and was clipped"},
    {"outside", H5IO_I64, offsetof(grow_series, outside_mask), "1",
     "features outside the forest's training range: bit k for feature k of the classifier's "
     "features attribute, 0 inside"},
};
#define GROW_NCOL (sizeof grow_columns / sizeof grow_columns[0])

static size_t grow_tsize(h5io_type t)
{
    return t == H5IO_F64 ? sizeof(double) : t == H5IO_I64 ? sizeof(int64_t) : sizeof(int32_t);
}

int grow_write(const char *path, const grow_ctx *c, const grow_series *runs, size_t nruns,
               const h5io_prov *prov, err_t *e)
{
    size_t total = 0;
    for (size_t i = 0; i < nruns; i++) total += runs[i].n;
    int st = ERR_OK;
    h5io_file f;
    void *buf = NULL;
    int64_t *iv = NULL;
    double *dv = NULL;
    ERR_TRY(h5io_create(&f, path, GROW_SCHEMA, GROW_SCHEMA_VERSION, prov, e));
    buf = malloc((total ? total : 1) * sizeof(double));
    iv = malloc((nruns ? nruns : 1) * sizeof(int64_t));
    dv = malloc((nruns ? nruns : 1) * sizeof(double));
    if (!buf || !iv || !dv) {
        st = err_set(e, ERR_RUNTIME, "out of memory writing %s", path);
        goto fail;
    }
    const grow_params *p = c->p;
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "chondrule_radius", p->ch_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "chondrule_density", p->ch_density, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "predictor", p->predictor, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "velocity", p->velocity, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "rim_model", p->rim_model, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "gas_density", c->disk->rho_g, e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/runs", "one row per (alpha, realisation), alpha-major", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/series", "all collisions of all runs, run after run; "
                                               "run i owns rows offset[i] .. offset[i]+count[i]-1",
                                e), fail);
    size_t dims[1] = {nruns};
    for (size_t i = 0; i < nruns; i++) dv[i] = runs[i].alpha;
    ERR_TRY_GOTO(st, h5io_write(&f, "/runs/alpha", H5IO_F64, 1, dims, dv, "1",
                                "turbulence strength", e), fail);
    struct { const char *name, *desc; } ic[] = {
        {"realisation", "realisation index within its alpha"},
        {"seed", "the realisation's stream seed (rng_stream_seed(seed, \"grow\", 1000 i + k))"},
        {"offset", "first row in /series"},
        {"count", "collisions done"},
        {"stop", "why it stopped: 0 collision count reached, 1 time limit, 2 no dust left"},
        {"clipped", "collisions whose predicted loss was clipped at zero rim mass"},
        {"outside", "collisions whose features left the forest's training range"},
    };
    size_t off = 0;
    for (size_t q = 0; q < sizeof ic / sizeof ic[0]; q++) {
        off = 0;
        for (size_t i = 0; i < nruns; i++) {
            const grow_series *s = &runs[i];
            int64_t v = q == 0 ? s->realisation : q == 1 ? (int64_t)s->seed
                      : q == 2 ? (int64_t)off : q == 3 ? (int64_t)s->n
                      : q == 4 ? s->stop : q == 5 ? s->clipped : s->outside;
            iv[i] = v;
            off += s->n;
        }
        char name[64];
        snprintf(name, sizeof name, "/runs/%s", ic[q].name);
        ERR_TRY_GOTO(st, h5io_write(&f, name, H5IO_I64, 1, dims, iv, "1", ic[q].desc, e), fail);
    }
    /* collision number: 1-based within its run */
    int64_t *col = buf;
    off = 0;
    for (size_t i = 0; i < nruns; i++)
        for (size_t n = 0; n < runs[i].n; n++) col[off++] = (int64_t)n + 1;
    dims[0] = total;
    ERR_TRY_GOTO(st, h5io_write(&f, "/series/collision", H5IO_I64, 1, dims, col, "1",
                                "collision number within the run, from 1", e), fail);
    for (size_t q = 0; q < GROW_NCOL; q++) {
        const grow_column *gc = &grow_columns[q];
        size_t sz = grow_tsize(gc->type);
        off = 0;
        for (size_t i = 0; i < nruns; i++) {
            const void *src = *(void *const *)((const char *)&runs[i] + gc->offset);
            if (runs[i].n) memcpy((char *)buf + off * sz, src, runs[i].n * sz);
            off += runs[i].n;
        }
        char name[64];
        snprintf(name, sizeof name, "/series/%s", gc->name);
        ERR_TRY_GOTO(st, h5io_write(&f, name, gc->type, 1, dims, buf, gc->units,
                                    gc->description, e), fail);
    }
    free(buf);
    free(iv);
    free(dv);
    return h5io_commit(&f, e);
fail:
    free(buf);
    free(iv);
    free(dv);
    h5io_abort(&f);
    return st;
}

/* ------------------------------------------------------------------------ */
/* Tables */

#define GROW_NG 1e12    /* ng per kg (display unit of the tables) */
#define GROW_UM 1e6     /* um per m */
#define GROW_CMS 100.0  /* cm/s per m/s */

typedef struct {
    FILE *f;                /* stream on the output's temporary */
    ofile_t out;            /* locked unique temporary (src/core/ofile.h) */
} grow_table;

static int grow_table_open(grow_table *t, const char *dir, const char *name, err_t *e)
{
    char path[OFILE_PATH_MAX];
    if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path)
        return err_set(e, ERR_INPUT, "%s: path too long", dir);
    ERR_TRY(ofile_open(&t->out, path, e));
    t->f = t->out.fp;
    return ERR_OK;
}

static int grow_table_close(grow_table *t, err_t *e) { return ofile_commit(&t->out, e); }

/* Mean and sample standard deviation of x[0..n-1]; NaN when n = 0. */
static void grow_meansd(const double *x, size_t n, double *mean, double *sd)
{
    if (n == 0) {
        *mean = *sd = NAN;
        return;
    }
    double s = 0;
    for (size_t i = 0; i < n; i++) s += x[i];
    double m = s / (double)n, v = 0;
    for (size_t i = 0; i < n; i++) v += (x[i] - m) * (x[i] - m);
    *mean = m;
    *sd = n > 1 ? sqrt(v / (double)(n - 1)) : 0.0;
}

static void grow_put(FILE *f, double x)
{
    if (isfinite(x)) fprintf(f, " %.8g", x);
    else fprintf(f, " nan");
}

static int grow_cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int grow_mechanism(const grow_series *runs, size_t nruns, double alpha, grow_mech *m, err_t *e)
{
    memset(m, 0, sizeof *m);
    m->alpha = alpha;
    size_t nc = 0;
    for (size_t i = 0; i < nruns; i++)
        if (runs[i].alpha == alpha) nc += runs[i].n;
    double *ke = malloc((nc ? nc : 1) * sizeof *ke);
    if (!ke) return err_set(e, ERR_RUNTIME, "out of memory for the growth mechanism table");
    double sv = 0, sg = 0, sl = 0, sa = 0, sp = 0;
    size_t ng = 0, nl = 0, nclip = 0, nout = 0, k = 0;
    for (size_t i = 0; i < nruns; i++) {
        const grow_series *s = &runs[i];
        if (s->alpha != alpha) continue;
        m->runs++;
        for (size_t n = 0; n < s->n; n++) {
            sv += s->speed[n];
            ke[k++] = s->ke[n];
            if (s->gain[n]) {
                sg += s->dmass_pred[n];
                ng++;
            } else {
                sl += s->dmass_pred[n];
                nl++;
            }
            sa += s->dmass[n];
            sp += s->porosity[n];
            nclip += s->clip[n] != 0;
            nout += s->outside_mask[n] != 0;
        }
    }
    m->collisions = nc;
    double dn = (double)nc;
    m->speed_mean = nc ? sv / dn : NAN;
    m->loss_share = nc ? (double)nl / dn : NAN;
    m->gain_mean = ng ? sg / (double)ng : NAN;
    m->loss_mean = nl ? sl / (double)nl : NAN;
    m->net_mean = nc ? (sg + sl) / dn : NAN;
    m->applied_mean = nc ? sa / dn : NAN;
    m->clipped_share = nc ? (double)nclip / dn : NAN;
    m->outside_share = nc ? (double)nout / dn : NAN;
    m->porosity_mean = nc ? sp / dn : NAN;
    m->ke_median = NAN;
    if (nc) {
        qsort(ke, nc, sizeof *ke, grow_cmp_d);
        m->ke_median = nc % 2 ? ke[nc / 2] : 0.5 * (ke[nc / 2 - 1] + ke[nc / 2]);
    }
    free(ke);
    return ERR_OK;
}

int grow_tables(const char *dir, const grow_ctx *c, const grow_series *runs, size_t nruns,
                err_t *e)
{
    const grow_params *p = c->p;
    size_t R = (size_t)p->realisations, na = p->nalpha;
    (void)nruns;
    size_t nmax = 0;
    for (size_t i = 0; i < na * R; i++)
        if (runs[i].n > nmax) nmax = runs[i].n;
    double *x = malloc((R ? R : 1) * sizeof *x);
    if (!x) return err_set(e, ERR_RUNTIME, "out of memory for the tables");
    int st = ERR_OK;
    grow_table t;

    /* growth-mass.dat: mean and spread of the rim mass after collision n. */
    ERR_TRY_GOTO(st, grow_table_open(&t, dir, "growth-mass.dat", e), out);
    fprintf(t.f, "# dustrim-grow: rim mass (ng) after collision n, mean and sample standard\n"
                 "# deviation over the realisations that reached n; one column pair per alpha.\n"
                 "# predictor %s, velocity %s\ncollision", p->predictor, p->velocity);
    for (size_t a = 0; a < na; a++) fprintf(t.f, " %g %g_sd", p->alpha[a], p->alpha[a]);
    fprintf(t.f, "\n0");
    for (size_t a = 0; a < na; a++) fprintf(t.f, " 0 0");
    fprintf(t.f, "\n");
    for (size_t n = 0; n < nmax; n++) {
        fprintf(t.f, "%zu", n + 1);
        for (size_t a = 0; a < na; a++) {
            size_t m = 0;
            for (size_t k = 0; k < R; k++)
                if (runs[a * R + k].n > n) x[m++] = runs[a * R + k].rim_mass[n] * GROW_NG;
            double mean, sd;
            grow_meansd(x, m, &mean, &sd);
            grow_put(t.f, mean);
            grow_put(t.f, sd);
        }
        fprintf(t.f, "\n");
    }
    ERR_TRY_GOTO(st, grow_table_close(&t, e), out);

    /* growth-rate.dat: mean mass change per collision in ten bins. */
    ERR_TRY_GOTO(st, grow_table_open(&t, dir, "growth-rate.dat", e), out);
    fprintf(t.f, "# dustrim-grow: mean rim mass change per collision (ng) in %d equal bins of\n"
                 "# each realisation's collision sequence; mean and sd over realisations.\nalpha",
            GROW_RATE_BINS);
    for (int b = 0; b < GROW_RATE_BINS; b++) fprintf(t.f, " bin%d bin%d_sd", b + 1, b + 1);
    fprintf(t.f, "\n");
    for (size_t a = 0; a < na; a++) {
        fprintf(t.f, "%g", p->alpha[a]);
        for (int b = 0; b < GROW_RATE_BINS; b++) {
            size_t m = 0;
            for (size_t k = 0; k < R; k++) {
                const grow_series *s = &runs[a * R + k];
                size_t lo = (size_t)b * s->n / GROW_RATE_BINS;
                size_t hi = (size_t)(b + 1) * s->n / GROW_RATE_BINS;
                if (hi <= lo) continue;
                double m0 = lo ? s->rim_mass[lo - 1] : 0.0;
                x[m++] = (s->rim_mass[hi - 1] - m0) / (double)(hi - lo) * GROW_NG;
            }
            double mean, sd;
            grow_meansd(x, m, &mean, &sd);
            grow_put(t.f, mean);
            grow_put(t.f, sd);
        }
        fprintf(t.f, "\n");
    }
    ERR_TRY_GOTO(st, grow_table_close(&t, e), out);

    /* growth-velocity.dat: bare chondrule vs a compact dust sphere of radius r. */
    ERR_TRY_GOTO(st, grow_table_open(&t, dir, "growth-velocity.dat", e), out);
    fprintf(t.f, "# dustrim-grow: relative speed (cm/s) of the bare chondrule (R = %g m, "
                 "rho = %g kg/m^3)\n# and a compact dust sphere of radius r (rho = %g kg/m^3) "
                 "at r = %g AU, V_g = sqrt(%g alpha) c_s%s;\n"
                 "# columns paper_ALPHA (paper's formula) and oc07_ALPHA (Ormel & Cuzzi 2007).\n"
                 "r_um",
            p->ch_radius, p->ch_density, p->grain_density, p->disk.r_au, p->vg_factor,
            p->brownian ? ", Brownian added" : "");
    for (size_t a = 0; a < na; a++) fprintf(t.f, " paper_%g oc07_%g", p->alpha[a], p->alpha[a]);
    fprintf(t.f, "\n");
    {
        double mch = 4.0 / 3.0 * M_PI * pow(p->ch_radius, 3) * p->ch_density;
        double stch = disk_stokes(c->disk, mch, M_PI * p->ch_radius * p->ch_radius);
        const turb_formula *fp = turb_find("paper"), *fo = turb_find("ormel_cuzzi");
        for (long i = 0; i < p->velocity_points; i++) {
            double r = p->r_min * pow(p->r_max / p->r_min, (double)i / (p->velocity_points - 1));
            double md = 4.0 / 3.0 * M_PI * r * r * r * p->grain_density;
            double std_ = disk_stokes(c->disk, md, M_PI * r * r);
            fprintf(t.f, "%.6g", r * GROW_UM);
            for (size_t a = 0; a < na; a++) {
                turb_env env;
                ERR_TRY_GOTO(st, turb_env_init(&env, c->disk, p->alpha[a], p->vg_factor,
                                               p->brownian, e), vout);
                grow_put(t.f, turb_speed(fp, &env, stch, std_, mch, md) * GROW_CMS);
                grow_put(t.f, turb_speed(fo, &env, stch, std_, mch, md) * GROW_CMS);
            }
            fprintf(t.f, "\n");
        }
    }
vout:
    if (st != ERR_OK) {
        ofile_abort(&t.out);
        goto out;
    }
    ERR_TRY_GOTO(st, grow_table_close(&t, e), out);

    /* growth-time.dat: rim mass against time, every run. */
    ERR_TRY_GOTO(st, grow_table_open(&t, dir, "growth-time.dat", e), out);
    fprintf(t.f, "# dustrim-grow: rim mass against time; one block per run (alpha-major), "
                 "blocks separated by two blank lines\n# alpha realisation collision time_s "
                 "rim_mass_ng thickness_um porosity\n");
    for (size_t i = 0; i < na * R; i++) {
        const grow_series *s = &runs[i];
        if (i) fprintf(t.f, "\n\n");
        for (size_t n = 0; n < s->n; n++)
            fprintf(t.f, "%g %ld %zu %.8g %.8g %.6g %.6g\n", s->alpha, s->realisation, n + 1,
                    s->time[n], s->rim_mass[n] * GROW_NG, s->thickness[n] * GROW_UM,
                    s->porosity[n]);
    }
    ERR_TRY_GOTO(st, grow_table_close(&t, e), out);

    /* growth-domain.dat: how often the predictor was asked outside the
     * range it was trained on (rim thickness and mass of a thin rim, most
     * often), per alpha over all realisations. */
    ERR_TRY_GOTO(st, grow_table_open(&t, dir, "growth-domain.dat", e), out);
    fprintf(t.f, "# dustrim-grow: forest queries outside the training range (any feature), per "
                 "alpha over all realisations; rim model %s\n"
                 "alpha collisions outside share_outside\n", p->rim_model);
    for (size_t ia = 0; ia < na; ia++) {
        size_t nc = 0, no = 0;
        for (size_t k = 0; k < R; k++) {
            nc += runs[ia * R + k].n;
            no += (size_t)runs[ia * R + k].outside;
        }
        fprintf(t.f, "%g %zu %zu", p->alpha[ia], nc, no);
        grow_put(t.f, nc ? (double)no / (double)nc : NAN);
        fprintf(t.f, "\n");
    }
    ERR_TRY_GOTO(st, grow_table_close(&t, e), out);

    /* growth-mechanism.dat: what the predictor made of each alpha's impacts
     * (grow_mechanism), the table behind figures/growth-mechanism.gp. */
    ERR_TRY_GOTO(st, grow_table_open(&t, dir, "growth-mechanism.dat", e), out);
    fprintf(t.f, "# dustrim-grow: the predictor's verdicts per alpha over all realisations "
                 "(docs/growth.md, \"What drives growth and erosion\"); predictor %s, rim "
                 "model %s, velocity %s\n# masses in ng (predicted, before the clip at zero "
                 "rim mass, except applied); speed in m/s; ke in J\n"
                 "alpha runs collisions speed_mean ke_median loss_share gain_mean loss_mean "
                 "net_mean applied_mean clipped_share outside_share porosity_mean\n",
            p->predictor, p->rim_model, p->velocity);
    for (size_t ia = 0; ia < na; ia++) {
        grow_mech m;
        ERR_TRY_GOTO(st, grow_mechanism(runs, na * R, p->alpha[ia], &m, e), mout);
        fprintf(t.f, "%g %zu %zu", m.alpha, m.runs, m.collisions);
        double v[] = {m.speed_mean, m.ke_median, m.loss_share, m.gain_mean * GROW_NG,
                      m.loss_mean * GROW_NG, m.net_mean * GROW_NG, m.applied_mean * GROW_NG,
                      m.clipped_share, m.outside_share, m.porosity_mean};
        for (size_t q = 0; q < sizeof v / sizeof v[0]; q++) grow_put(t.f, v[q]);
        fprintf(t.f, "\n");
    }
mout:
    if (st != ERR_OK) {
        ofile_abort(&t.out);
        goto out;
    }
    ERR_TRY_GOTO(st, grow_table_close(&t, e), out);
out:
    free(x);
    return st;
}
