/* mlclaims: the claims of the paper's learning section (sec. 4) and its
 * conclusions, tested on the forest stage's models and the growth stage's
 * runs (issue 13; docs/analysis.md, "Claims of the learning and growth
 * sections").  The rows, verdicts, table and macros are those of claims.h;
 * what differs is the sample a statistic resamples: the classifier's test
 * rows, the regressors' test rows of their class, or the growth runs.
 *
 * Inputs are plain arrays, so that the statistics can be tested on known
 * answers; dustrim-mlclaims fills them from outcomes.h5, forest.h5 and
 * growth.h5. */
#ifndef DUSTRIM_MLCLAIMS_H
#define DUSTRIM_MLCLAIMS_H

#include <stddef.h>

#include "claims.h"
#include "err.h"
#include "stats.h"

typedef struct {
    /* the gain/loss classifier on its test rows */
    size_t n_cls;                 /* 1, test rows */
    const unsigned char *correct; /* 1, n_cls: 1 where the predicted class is the true one */
    /* the mass-change regressors on the test rows of their true class */
    size_t n_gain, n_loss;        /* 1 */
    const double *gain_y, *gain_yhat; /* ng, n_gain: measured and predicted dmass */
    const double *loss_y, *loss_yhat; /* ng, n_loss */
    /* the classifier's feature importances */
    size_t n_features;            /* 1 */
    const char *const *feature;   /* n_features names (record columns) */
    const double *importance;     /* 1, n_features, sum 1 */
    size_t n_train;               /* 1, the classifier's training rows */
    /* the growth runs (one realisation of one alpha each) */
    size_t n_runs;                /* 1 */
    const double *alpha;          /* 1, n_runs */
    const double *rate;           /* ng, n_runs: final rim mass / collisions */
    const double *late_rate;      /* ng, n_runs: rim mass change per collision, second half */
    const double *final_mass;     /* ng, n_runs */
    /* the diagnosis of a disagreeing row (claims_reasons) */
    size_t n_rows;                /* 1, impacts of the outcome table (the forests' data) */
    double proj_mass_max;         /* ng, the heaviest projectile among them */
    double gain_max_all;          /* ng, the largest mass gain among them (all rows, not only
                                     the test rows) */
    const double *run_collisions; /* 1, n_runs: collisions of each run (NULL: unknown) */
    const double *run_outside;    /* 1, n_runs: of those, forest queries outside the training
                                     range */
} mlclaims_input;

/* Which sample a claim's statistic resamples. */
typedef enum { MLCLAIMS_CLS, MLCLAIMS_GAIN, MLCLAIMS_LOSS, MLCLAIMS_MODEL, MLCLAIMS_RUNS }
    mlclaims_sample;

/* A statistic of the rows pick[0..m-1] of its sample (indices may repeat:
 * a bootstrap resample); NaN where undefined. */
typedef double (*mlclaims_stat)(const mlclaims_input *in, const size_t *pick, size_t m);

typedef struct {
    claims_def def;               /* id, where, text, statistic, units, test, paper (KE range
                                     and stat unused) */
    mlclaims_sample sample;
    mlclaims_stat stat;
    double alpha_lo, alpha_hi;    /* 1, MLCLAIMS_RUNS: the runs the claim is about (its n) */
    int mass_bound;               /* 1: the statistic cannot exceed the heaviest projectile's
                                     mass (a gain is at most the whole projectile) */
} mlclaims_def;

extern const mlclaims_def mlclaims_defs[];
extern const size_t mlclaims_ndefs;

/* Evaluate every claim (out has mlclaims_ndefs rows): value on the whole
 * sample, 95 % bootstrap interval (p's claims.bootstrap resamples, stream
 * claims.seed / "mlclaims" / claim; the classifier's accuracy, a share of
 * right answers, takes the Wilson score interval instead), n the sample's
 * size, verdict by
 * claims_judge.  A statistic of the trained model itself (MLCLAIMS_MODEL:
 * the importance order) has no sampling spread: lo = hi = the value, n the
 * classifier's training rows.
 * Diagnosis (claims.h's reasons): agrees, few, undefined and straddles as
 * claims_diagnose; a disagreeing growth row is "domain" when more than
 * claims.max_outside of its runs' forest queries left the training range
 * (its share in the row's outside), a learning row "library" when its
 * statistic is bounded by a projectile lighter than the paper's value, the
 * impact energy's rank "proxy" when a factor of the energy (speed,
 * proj_mass) has the largest importance, else
 * "size" when the outcome table holds fewer than claims.paper_collisions
 * impacts; anything else "stands". */
int mlclaims_evaluate(const stats_params *p, const mlclaims_input *in, claims_row *out,
                      err_t *e);

#endif
