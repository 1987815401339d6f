#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_multifit.h>

#include "cost.h"

#define COST_LN10 2.302585092994046 /* ln 10 */
/* Relative singular-value cut of the least squares: a degenerate column
 * (one projectile size, one t_end in the records) gets coefficient 0. */
#define COST_TSVD_TOL 1e-10
#define COST_PATH_MAX 4096

#define MK(key, field, doc) \
    {"cost", key, CONF_REAL, "1", NULL, -1e300, 1e300, NULL, offsetof(cost_model, field), doc}

static const conf_key cost_keys[] = {
    MK("a", a, "work factor: log10 cpu_s = a + b log10 particle_steps"),
    MK("b", b, "work factor slope"),
    MK("s_work", s_work, "dex, residual scatter of the work factor"),
    MK("beta0", beta[0], "reach factor: log10(W / W0), constant"),
    MK("beta1", beta[1], "reach factor: coefficient of log10 KE"),
    MK("beta2", beta[2], "reach factor: coefficient of (log10 KE)^2"),
    MK("beta3", beta[3], "reach factor: coefficient of log10 projectile monomers"),
    MK("beta4", beta[4], "reach factor: coefficient of log10 pile grains"),
    MK("beta5", beta[5], "reach factor: coefficient of log10(run.t_end / 1 s)"),
    MK("s_reach", s_reach, "dex, residual scatter of the reach factor"),
    {"cost", "nfit", CONF_INT, "1", NULL, 0, 1e12, NULL, offsetof(cost_model, nfit),
     "records fitted"},
    {"cost", "nheld", CONF_INT, "1", NULL, 0, 1e12, NULL, offsetof(cost_model, nheld),
     "records held out (every 4th by index)"},
    MK("held_rms", held_rms, "dex, rms of log10(predicted / measured) CPU on the held-out records"),
    MK("held_total", held_total, "sum predicted / sum measured CPU - 1 on the held-out records"),
    MK("fit_cpu_s", fit_cpu_s, "s, total CPU of the fitted records"),
    MK("log_w0_min", log_w0_min, "smallest log10 nominal work fitted"),
    MK("log_w0_max", log_w0_max, "largest log10 nominal work fitted"),
    {"cost", "trained_on", CONF_STR, "", NULL, 0, 0, NULL, offsetof(cost_model, trained_on),
     "the runs whose records were fitted"},
};

conf_schema cost_schema(void)
{
    conf_schema s = {"cost",
                     "Written by `dustrim-cost --fit`, read by `dustrim-cost` (plan, estimate): "
                     "the per-collision CPU cost model (src/campaign/cost.h, docs/pipeline.md).",
                     cost_keys, sizeof cost_keys / sizeof cost_keys[0]};
    return s;
}

int cost_load(const char *path, cost_model *M, err_t *e)
{
    conf_schema s = cost_schema();
    memset(M, 0, sizeof *M);
    return conf_load(&s, path, M, e);
}

int cost_save(const char *path, const cost_model *M, err_t *e)
{
    conf_schema s = cost_schema();
    char *text = conf_canonical(&s, M);
    if (text == NULL) return err_set(e, ERR_RUNTIME, "out of memory for the cost model");
    char tmp[COST_PATH_MAX + 8];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    int ok = f != NULL;
    if (ok) {
        ok = fprintf(f, "# dustrim cost model (src/campaign/cost.h); written by dustrim-cost --fit\n%s",
                     text) > 0;
        ok = (fclose(f) == 0) && ok;
    }
    free(text);
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return err_set(e, ERR_RUNTIME, "%s: cannot write the cost model", path);
    }
    return ERR_OK;
}

int cost_active(const collide_params *P)
{
    return P->freeze || P->drop_radius > 0 || P->quiet_ke > 0;
}

static double cost_sphere_mass(double r, double rho) { return 4.0 / 3.0 * M_PI * r * r * r * rho; }

int cost_features_of(const collide_params *P, const material_t *mat, const piles_t *piles,
                     const projectiles_t *proj, const record_t *rec, cost_features *f,
                     err_t *e)
{
    if (rec->pile < 0 || (size_t)rec->pile >= piles->npiles || rec->projectile < 0 ||
        (size_t)rec->projectile >= proj->nproj)
        return err_set(e, ERR_INPUT, "collision %lld: pile %lld or projectile %lld not in the "
                       "libraries", (long long)rec->index, (long long)rec->pile,
                       (long long)rec->projectile);
    size_t k = (size_t)rec->pile, j = (size_t)rec->projectile;
    double rmin = INFINITY;
    for (int64_t g = 0; g < piles->count[k]; g++)
        if (piles->radius[piles->offset[k] + g] < rmin) rmin = piles->radius[piles->offset[k] + g];
    for (int64_t g = 0; g < proj->count[j]; g++)
        if (proj->radius[proj->offset[j] + g] < rmin) rmin = proj->radius[proj->offset[j] + g];
    contact_model cm;
    /* speed.stiffness < 1 softens only as far as the overlap rule allows
     * (collide.c); the estimate takes the unsoftened modulus, the shorter
     * timestep, so it errs on the expensive side. */
    ERR_TRY(collide_model(P, mat, 1.0, &cm, e));
    double dt = collide_timestep(P, &cm, rmin, cost_sphere_mass(rmin, mat->rho), rec->speed);
    double n = (double)(piles->count[k] + proj->count[j]);
    if (!(dt > 0) || !(rec->ke > 0))
        return err_set(e, ERR_INPUT, "collision %lld: no timestep or impact energy",
                       (long long)rec->index);
    f->log_ke = log10(rec->ke);
    f->log_nproj = log10((double)proj->count[j]);
    f->log_npile = log10((double)piles->count[k]);
    f->log_tend = log10(P->t_end);
    f->log_w0 = log10(n * P->t_end / dt);
    f->active = cost_active(P);
    return ERR_OK;
}

static void cost_reach_row(const cost_features *f, double *x)
{
    x[0] = 1.0;
    x[1] = f->log_ke;
    x[2] = f->log_ke * f->log_ke;
    x[3] = f->log_nproj;
    x[4] = f->log_npile;
    x[5] = f->log_tend;
}

/* log10 of the predicted work and the scatter of the reach (dex). */
static double cost_log_work(const cost_model *M, const cost_features *f)
{
    if (!f->active) return f->log_w0;
    double x[COST_NB], r = 0.0;
    cost_reach_row(f, x);
    for (int c = 0; c < COST_NB; c++) r += M->beta[c] * x[c];
    return f->log_w0 + (r < 0.0 ? r : 0.0);  /* at most every grain, every step */
}

void cost_predict(const cost_model *M, const cost_features *f, double *mean, double *var)
{
    double mu = M->a + M->b * cost_log_work(M, f);
    double s2 = M->s_work * M->s_work + (f->active ? M->b * M->b * M->s_reach * M->s_reach : 0.0);
    double sn2 = s2 * COST_LN10 * COST_LN10;
    *mean = pow(10.0, mu) * exp(0.5 * sn2);
    *var = *mean * *mean * expm1(sn2);
}

static int cost_held(const cost_sample *s) { return s->index % COST_HOLD == COST_HOLD - 1; }

/* Least squares y = X c on the selected rows; *sd the residual rms. */
static int cost_lsq(size_t nrow, size_t ncol, const double *X, const double *y, double *c,
                    double *sd, const char *what, err_t *e)
{
    if (nrow < ncol + 2)
        return err_set(e, ERR_INPUT, "cost fit: %s: %zu records, need at least %zu", what, nrow,
                       ncol + 2);
    gsl_matrix *gx = gsl_matrix_alloc(nrow, ncol), *cov = gsl_matrix_alloc(ncol, ncol);
    gsl_vector *gy = gsl_vector_alloc(nrow), *gc = gsl_vector_alloc(ncol);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc(nrow, ncol);
    int st = ERR_OK;
    if (!gx || !cov || !gy || !gc || !w) {
        st = err_set(e, ERR_RUNTIME, "cost fit: out of memory");
    } else {
        for (size_t i = 0; i < nrow; i++) {
            gsl_vector_set(gy, i, y[i]);
            for (size_t j = 0; j < ncol; j++) gsl_matrix_set(gx, i, j, X[i * ncol + j]);
        }
        double chisq;
        size_t rank;
        if (gsl_multifit_linear_tsvd(gx, gy, COST_TSVD_TOL, gc, cov, &chisq, &rank, w) != 0) {
            st = err_set(e, ERR_RUNTIME, "cost fit: %s: least squares failed", what);
        } else {
            for (size_t j = 0; j < ncol; j++) c[j] = gsl_vector_get(gc, j);
            *sd = sqrt(chisq / (double)(nrow - rank));
        }
    }
    gsl_multifit_linear_free(w);
    gsl_matrix_free(gx);
    gsl_matrix_free(cov);
    gsl_vector_free(gy);
    gsl_vector_free(gc);
    return st;
}

int cost_fit(const cost_sample *s, size_t n, cost_model *M, err_t *e)
{
    char keep_name[CONF_STR_MAX];
    memcpy(keep_name, M->trained_on, sizeof keep_name);
    memset(M, 0, sizeof *M);
    memcpy(M->trained_on, keep_name, sizeof keep_name);
    double *X = err_malloc(e, n ? n : 1, COST_NB * sizeof(double), "cost fit rows");
    double *y = err_malloc(e, n ? n : 1, sizeof(double), "cost fit values");
    int st = ERR_OK;
    if (X == NULL || y == NULL) {
        st = e->code;
        goto out;
    }
    /* Work factor: every fitted record. */
    size_t m = 0;
    M->log_w0_min = INFINITY;
    M->log_w0_max = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (cost_held(&s[i]) || !(s[i].cpu_s > 0) || !(s[i].particle_steps > 0)) continue;
        X[2 * m] = 1.0;
        X[2 * m + 1] = log10(s[i].particle_steps);
        y[m] = log10(s[i].cpu_s);
        M->fit_cpu_s += s[i].cpu_s;
        if (s[i].f.log_w0 < M->log_w0_min) M->log_w0_min = s[i].f.log_w0;
        if (s[i].f.log_w0 > M->log_w0_max) M->log_w0_max = s[i].f.log_w0;
        m++;
    }
    M->nfit = (long)m;
    double ab[2] = {0.0, 0.0};
    ERR_TRY_GOTO(st, cost_lsq(m, 2, X, y, ab, &M->s_work, "work factor", e), out);
    M->a = ab[0];
    M->b = ab[1];
    /* Reach factor: the fitted records of active-set runs. */
    m = 0;
    for (size_t i = 0; i < n; i++) {
        if (cost_held(&s[i]) || !s[i].f.active || !(s[i].particle_steps > 0)) continue;
        cost_reach_row(&s[i].f, &X[COST_NB * m]);
        y[m] = log10(s[i].particle_steps) - s[i].f.log_w0;
        m++;
    }
    if (m > 0) ERR_TRY_GOTO(st, cost_lsq(m, COST_NB, X, y, M->beta, &M->s_reach, "reach factor", e),
                            out);
    /* Held-out score. */
    double sq = 0.0, pred = 0.0, meas = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!cost_held(&s[i]) || !(s[i].cpu_s > 0)) continue;
        double mean, var;
        cost_predict(M, &s[i].f, &mean, &var);
        double d = log10(mean) - log10(s[i].cpu_s);
        sq += d * d;
        pred += mean;
        meas += s[i].cpu_s;
        M->nheld++;
    }
    if (M->nheld == 0) {
        st = err_set(e, ERR_INPUT, "cost fit: no held-out records (need indices %% %d == %d)",
                     COST_HOLD, COST_HOLD - 1);
        goto out;
    }
    M->held_rms = sqrt(sq / (double)M->nheld);
    M->held_total = pred / meas - 1.0;
out:
    free(X);
    free(y);
    return st;
}

typedef struct {
    double cost;
    size_t j;
} cost_item;

static int cost_cmp_desc(const void *a, const void *b)
{
    const cost_item *x = a, *y = b;
    if (x->cost != y->cost) return x->cost > y->cost ? -1 : 1;
    return x->j < y->j ? -1 : (x->j > y->j);
}

int cost_lpt(const double *cost, size_t n, long k, long *shard_of, double *load, err_t *e)
{
    if (k < 1) return err_set(e, ERR_INPUT, "cost_lpt: %ld shards", k);
    cost_item *it = err_malloc(e, n ? n : 1, sizeof *it, "shard plan");
    if (it == NULL) return e->code;
    for (size_t j = 0; j < n; j++) it[j] = (cost_item){cost[j], j};
    qsort(it, n, sizeof *it, cost_cmp_desc);
    for (long s = 0; s < k; s++) load[s] = 0.0;
    for (size_t q = 0; q < n; q++) {
        long best = 0;
        for (long s = 1; s < k; s++)
            if (load[s] < load[best]) best = s;
        shard_of[it[q].j] = best;
        load[best] += it[q].cost;
    }
    free(it);
    return ERR_OK;
}

void cost_interleave(const double *cost, size_t n, long k, long *shard_of, double *load)
{
    for (long s = 0; s < k; s++) load[s] = 0.0;
    for (size_t j = 0; j < n; j++) {
        shard_of[j] = (long)(j % (size_t)k);
        load[shard_of[j]] += cost[j];
    }
}

double cost_makespan(const double *load, long k, long p)
{
    if (p < 1) p = 1;
    if (p > k) p = k;
    double *free_at = calloc((size_t)(p > 0 ? p : 1), sizeof *free_at);
    if (free_at == NULL) return NAN;
    double end = 0.0;
    for (long s = 0; s < k; s++) {
        long c = 0;
        for (long q = 1; q < p; q++)
            if (free_at[q] < free_at[c]) c = q;
        free_at[c] += load[s];
        if (free_at[c] > end) end = free_at[c];
    }
    free(free_at);
    return end;
}
