/* mlclaims: the learning and growth sections' claims (definitions in
 * mlclaims.h and docs/analysis.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "mlclaims.h"
#include "rng.h"

#define MLCLAIMS_STAGE "mlclaims"
/* Relative slack when a run's alpha is compared with a claim's bound (the
 * alphas are written as decimal numbers in grow.conf). */
#define MLCLAIMS_ALPHA_SLACK 1e-6

/* ---- statistics ----------------------------------------------------------- */

static double s_accuracy(const mlclaims_input *in, const size_t *pick, size_t m)
{
    double k = 0;
    for (size_t i = 0; i < m; i++) k += in->correct[pick[i]];
    return m ? k / (double)m : NAN;
}

/* Mean absolute error (power 1) or root mean square error (power 2). */
static double mlclaims_err(const double *y, const double *yhat, const size_t *pick, size_t m,
                           int power)
{
    if (m == 0) return NAN;
    double s = 0;
    for (size_t i = 0; i < m; i++) {
        double d = yhat[pick[i]] - y[pick[i]];
        s += power == 1 ? fabs(d) : d * d;
    }
    return power == 1 ? s / (double)m : sqrt(s / (double)m);
}

static double mlclaims_max(const double *y, const size_t *pick, size_t m)
{
    double v = m ? 0 : NAN;
    for (size_t i = 0; i < m; i++) v = fmax(v, fabs(y[pick[i]]));
    return v;
}

static double s_gain_mae(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_err(in->gain_y, in->gain_yhat, pick, m, 1);
}
static double s_gain_rmse(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_err(in->gain_y, in->gain_yhat, pick, m, 2);
}
static double s_loss_mae(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_err(in->loss_y, in->loss_yhat, pick, m, 1);
}
static double s_loss_rmse(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_err(in->loss_y, in->loss_yhat, pick, m, 2);
}
static double s_gain_max(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_max(in->gain_y, pick, m);
}
static double s_loss_max(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_max(in->loss_y, pick, m);
}

/* Rank of the impact energy among the classifier's features (1: the most
 * important; ties share the better rank). */
static double s_ke_rank(const mlclaims_input *in, const size_t *pick, size_t m)
{
    (void)pick;
    (void)m;
    for (size_t f = 0; f < in->n_features; f++) {
        if (strcmp(in->feature[f], "ke") != 0) continue;
        size_t above = 0;
        for (size_t g = 0; g < in->n_features; g++) above += in->importance[g] > in->importance[f];
        return (double)(above + 1);
    }
    return NAN;
}

static int mlclaims_in(double alpha, double lo, double hi)
{
    return alpha >= lo * (1 - MLCLAIMS_ALPHA_SLACK) && alpha <= hi * (1 + MLCLAIMS_ALPHA_SLACK);
}

/* Mean of v over the picked runs whose alpha lies in [lo, hi]. */
static double mlclaims_run_mean(const mlclaims_input *in, const double *v, const size_t *pick,
                                size_t m, double lo, double hi)
{
    double s = 0;
    size_t k = 0;
    for (size_t i = 0; i < m; i++) {
        if (!mlclaims_in(in->alpha[pick[i]], lo, hi)) continue;
        s += v[pick[i]];
        k++;
    }
    return k ? s / (double)k : NAN;
}

/* The paper's alpha groups (sec. 4 and conclusions). */
#define LOW_LO 0
#define LOW_HI 1e-5
#define MID 1e-3
#define HIGH_LO 1e-2

static double s_growth_low(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_run_mean(in, in->rate, pick, m, LOW_LO, LOW_HI);
}
static double s_stall_mid(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_run_mean(in, in->late_rate, pick, m, MID, MID);
}
static double s_none_high(const mlclaims_input *in, const size_t *pick, size_t m)
{
    double hi = mlclaims_run_mean(in, in->final_mass, pick, m, HIGH_LO, INFINITY);
    double lo = mlclaims_run_mean(in, in->final_mass, pick, m, LOW_LO, LOW_HI);
    return lo > 0 ? hi / lo : NAN;
}

/* Rank correlation (Spearman; ties share their mean rank) between log alpha
 * and the final rim mass over the picked runs; NaN where either is constant. */
static double s_alpha_order(const mlclaims_input *in, const size_t *pick, size_t m)
{
    if (m < 2) return NAN;
    double sa = 0, sf = 0, saa = 0, sff = 0, saf = 0;
    for (size_t i = 0; i < m; i++) {
        double ra = 1, rf = 1;   /* 1 + number below + half the ties (itself included) */
        for (size_t j = 0; j < m; j++) {
            double a = in->alpha[pick[j]], ai = in->alpha[pick[i]];
            double f = in->final_mass[pick[j]], fi = in->final_mass[pick[i]];
            ra += (a < ai) + 0.5 * (a == ai) - 0.5 * (j == i);
            rf += (f < fi) + 0.5 * (f == fi) - 0.5 * (j == i);
        }
        sa += ra;
        sf += rf;
        saa += ra * ra;
        sff += rf * rf;
        saf += ra * rf;
    }
    double dm = (double)m, va = saa - sa * sa / dm, vf = sff - sf * sf / dm;
    return va > 0 && vf > 0 ? (saf - sa * sf / dm) / sqrt(va * vf) : NAN;
}

#define EROSION_LO 1e-4
static double s_erosion_mid(const mlclaims_input *in, const size_t *pick, size_t m)
{
    return mlclaims_run_mean(in, in->late_rate, pick, m, EROSION_LO, MID);
}

/* ---- the claims (the paper's sec. 4 and conclusions) ------------------------- */

#define ML(id, where, text, stat_text, units, test, paper)                                       \
    {id, where, text, stat_text, units, 0, INFINITY, test, paper, NULL, 0, 0, NULL}
#define MASS_BOUND 0, 0, 1
const mlclaims_def mlclaims_defs[] = {
    {ML("ForestAccuracy", "Sec. 4", "the gain/loss classifier is right in 88 % of the test rows",
        "share of test rows classified right", "1", CLAIMS_EQUAL, 0.88),
     MLCLAIMS_CLS, s_accuracy, 0, 0, 0},
    {ML("GainMAE", "Sec. 4", "the mass-gain regressor's mean absolute error is 0.5 ng",
        "MAE on the gain test rows", "ng", CLAIMS_EQUAL, 0.5), MLCLAIMS_GAIN, s_gain_mae, 0, 0, 0},
    {ML("GainRMSE", "Sec. 4", "the mass-gain regressor's RMSE is 1.1 ng",
        "RMSE on the gain test rows", "ng", CLAIMS_EQUAL, 1.1), MLCLAIMS_GAIN, s_gain_rmse, 0, 0, 0},
    {ML("LossMAE", "Sec. 4", "the mass-loss regressor's mean absolute error is 2.2 ng",
        "MAE on the loss test rows", "ng", CLAIMS_EQUAL, 2.2), MLCLAIMS_LOSS, s_loss_mae, 0, 0, 0},
    {ML("LossRMSE", "Sec. 4", "the mass-loss regressor's RMSE is 3.4 ng",
        "RMSE on the loss test rows", "ng", CLAIMS_EQUAL, 3.4), MLCLAIMS_LOSS, s_loss_rmse, 0, 0, 0},
    {ML("GainMax", "Sec. 4", "the largest mass gain among the test rows is 20.8 ng",
        "largest |dmass| of the gain test rows", "ng", CLAIMS_EQUAL, 20.8), MLCLAIMS_GAIN,
     s_gain_max, MASS_BOUND},
    {ML("LossMax", "Sec. 4", "the largest mass loss among the test rows is 80.6 ng",
        "largest |dmass| of the loss test rows", "ng", CLAIMS_EQUAL, 80.6), MLCLAIMS_LOSS,
     s_loss_max, 0, 0, 0},
    {ML("KEFirst", "Conclusions", "outcomes are most readily characterised by the impact energy",
        "rank of ke among the classifier's feature importances", "1", CLAIMS_EQUAL, 1),
     MLCLAIMS_MODEL, s_ke_rank, 0, 0, 0},
    {ML("GrowthLowAlpha", "Sec. 4, conclusions", "rims grow steadily for alpha <= 1e-5",
        "mean rim mass gained per collision, runs with alpha <= 1e-5", "ng", CLAIMS_ABOVE, 0),
     MLCLAIMS_RUNS, s_growth_low, LOW_LO, LOW_HI, 0},
    {ML("StallMidAlpha", "Sec. 4", "at alpha = 1e-3 growth halts (the rim mass fluctuates)",
        "mean rim mass change per collision in the second half, runs with alpha = 1e-3", "ng",
        CLAIMS_EQUAL, 0), MLCLAIMS_RUNS, s_stall_mid, MID, MID, 0},
    {ML("NoRimHighAlpha", "Sec. 4, conclusions", "for alpha >= 1e-2 no rim grows",
        "final rim mass at alpha >= 1e-2 over that at alpha <= 1e-5", "1", CLAIMS_BELOW, 0.1),
     MLCLAIMS_RUNS, s_none_high, HIGH_LO, INFINITY, 0},
    {ML("WeakTurbulenceMore", "Sec. 4", "weaker turbulence gives more rim growth",
        "rank correlation of the final rim mass with alpha over the runs", "1", CLAIMS_BELOW, 0),
     MLCLAIMS_RUNS, s_alpha_order, 0, INFINITY, 0},
    {ML("ErosionMidAlpha", "Conclusions, abstract",
        "rims are eroded at alpha = 1e-4 and 1e-3 (sec. 4: they still grow at 1e-4)",
        "mean rim mass change per collision in the second half, runs with alpha 1e-4 to 1e-3",
        "ng", CLAIMS_BELOW, 0), MLCLAIMS_RUNS, s_erosion_mid, EROSION_LO, MID, 0},
};
#undef ML
#undef MASS_BOUND
const size_t mlclaims_ndefs = sizeof mlclaims_defs / sizeof mlclaims_defs[0];

/* ---- diagnosis ------------------------------------------------------------------ */

/* The features the impact energy is computed from, KE = m v^2 / 2
 * (record_ke): a forest may split on them instead of on the energy. */
static const char *const mlclaims_ke_factors[] = {"speed", "proj_mass"};

/* The name of the classifier's most important feature (NULL: none). */
static const char *mlclaims_top_feature(const mlclaims_input *in)
{
    size_t top = 0;
    for (size_t f = 1; f < in->n_features; f++)
        if (in->importance[f] > in->importance[top]) top = f;
    return in->n_features ? in->feature[top] : NULL;
}

static int mlclaims_is_factor(const char *name)
{
    for (size_t k = 0; name && k < sizeof mlclaims_ke_factors / sizeof *mlclaims_ke_factors; k++)
        if (strcmp(name, mlclaims_ke_factors[k]) == 0) return 1;
    return 0;
}

static void mlclaims_diagnose(const stats_params *p, const mlclaims_input *in, claims_row *out)
{
    for (size_t c = 0; c < mlclaims_ndefs; c++) {
        const mlclaims_def *d = &mlclaims_defs[c];
        claims_row *r = &out[c];
        r->t_sim = r->t_paper = r->outside = NAN;
        r->law_ours = r->law_lo = r->law_hi = r->law_n_eff = NAN;
        r->res_ours = r->res_lo = r->res_hi = r->res_threshold = NAN;
        if (d->sample == MLCLAIMS_RUNS && in->run_collisions && in->run_outside) {
            double nc = 0, no = 0;
            for (size_t i = 0; i < in->n_runs; i++)
                if (mlclaims_in(in->alpha[i], d->alpha_lo, d->alpha_hi)) {
                    nc += in->run_collisions[i];
                    no += in->run_outside[i];
                }
            r->outside = nc > 0 ? no / nc : NAN;
        }
    }
    claims_diagnose(p, out, mlclaims_ndefs);   /* agrees, few, undefined, straddles, stands */
    for (size_t c = 0; c < mlclaims_ndefs; c++) {
        const mlclaims_def *d = &mlclaims_defs[c];
        claims_row *r = &out[c];
        if (d->mass_bound && r->verdict[0] == 'd')
            r->note = "Among all \\MLClaimsRows{} impacts of the campaign, not only the test "
                      "rows, the largest gain is \\MLClaimsGainMaxAllNg~ng.";
        if (strcmp(r->reason, "stands") != 0) continue;
        if (d->sample == MLCLAIMS_RUNS) {
            if (r->outside > p->claims_max_outside) r->reason = "domain";
        } else if (d->mass_bound && in->proj_mass_max < d->def.paper) {
            r->reason = "library";
        } else if (d->sample == MLCLAIMS_MODEL && mlclaims_is_factor(mlclaims_top_feature(in))) {
            r->reason = "proxy";
            r->note = "The classifier ranks \\texttt{\\MLClaimsTopFeature} first (importance "
                      "\\MLClaimsTopImportance, the impact energy \\MLClaimsKEImportance).";
        } else if (in->n_rows < (size_t)p->claims_paper_collisions) {
            r->reason = "size";
        }
    }
}

/* ---- evaluation --------------------------------------------------------------- */

static size_t mlclaims_size(const mlclaims_input *in, mlclaims_sample s)
{
    switch (s) {
    case MLCLAIMS_CLS: return in->n_cls;
    case MLCLAIMS_GAIN: return in->n_gain;
    case MLCLAIMS_LOSS: return in->n_loss;
    case MLCLAIMS_MODEL: return 0;
    default: return in->n_runs;
    }
}

static int mlclaims_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int mlclaims_evaluate(const stats_params *p, const mlclaims_input *in, claims_row *out,
                      err_t *e)
{
    size_t nmax = in->n_cls;
    if (in->n_gain > nmax) nmax = in->n_gain;
    if (in->n_loss > nmax) nmax = in->n_loss;
    if (in->n_runs > nmax) nmax = in->n_runs;
    size_t *all = malloc((nmax ? nmax : 1) * sizeof *all);
    size_t *res = malloc((nmax ? nmax : 1) * sizeof *res);
    double *boot = malloc((size_t)p->claims_bootstrap * sizeof *boot);
    int st = ERR_OK;
    if (!all || !res || !boot) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the learning claims' bootstrap");
        goto out;
    }
    for (size_t i = 0; i < nmax; i++) all[i] = i;
    for (size_t c = 0; c < mlclaims_ndefs && st == ERR_OK; c++) {
        const mlclaims_def *d = &mlclaims_defs[c];
        claims_row *r = &out[c];
        memset(r, 0, sizeof *r);
        r->def = &d->def;
        r->reading = &claims_readings[0];
        snprintf(r->id, sizeof r->id, "%s", d->def.id);
        size_t m = mlclaims_size(in, d->sample);
        r->ours = d->stat(in, all, m);
        r->lo = r->hi = NAN;
        if (d->sample == MLCLAIMS_MODEL) {
            /* the trained model is fixed: no sampling spread */
            r->n = in->n_train;
            r->n_eff = (double)in->n_train;
            r->lo = r->hi = r->ours;
            claims_judge(p, r);
            continue;
        }
        if (d->sample == MLCLAIMS_RUNS) {
            for (size_t i = 0; i < m; i++) r->n += mlclaims_in(in->alpha[i], d->alpha_lo,
                                                               d->alpha_hi);
        } else {
            r->n = m;
        }
        r->n_eff = (double)r->n;
        if (d->sample == MLCLAIMS_CLS && m > 0) {
            /* A share of right answers: the Wilson score interval, which
             * stays honest where every test row (or none) is right; the
             * percentile bootstrap would shrink to a point there. */
            claims_wilson(r->ours, (double)m, &r->lo, &r->hi);
        } else if (m > 0) {
            gsl_rng *g = rng_stream((uint64_t)p->claims_seed, MLCLAIMS_STAGE, c, e);
            if (!g) {
                st = e->code;
                goto out;
            }
            size_t nb = 0;
            for (long b = 0; b < p->claims_bootstrap; b++) {
                for (size_t i = 0; i < m; i++) res[i] = (size_t)gsl_rng_uniform_int(g, m);
                double v = d->stat(in, res, m);
                if (isfinite(v)) boot[nb++] = v;
            }
            gsl_rng_free(g);
            if (2 * nb > (size_t)p->claims_bootstrap) {
                qsort(boot, nb, sizeof *boot, mlclaims_cmp);
                r->lo = boot[(size_t)floor(0.025 * (double)(nb - 1))];
                r->hi = boot[(size_t)ceil(0.975 * (double)(nb - 1))];
            }
        }
        claims_judge(p, r);
    }
    if (st == ERR_OK) mlclaims_diagnose(p, in, out);
out:
    free(all);
    free(res);
    free(boot);
    return st;
}
