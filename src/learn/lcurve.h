/* lcurve: the forest stage's learning curve (issue 13): how the classifier's
 * accuracy and the mass regressors' errors grow with the number of training
 * collisions, and whether the count, the class balance or the features
 * limit them.
 *
 * For each size q (% of the training rows, learning.sizes) and repeat r
 * (learning.repeats), a random subset of the training rows (without
 * replacement, rng_stream(seed, "forest-learning", 1000 q + r)) trains the
 * classifier (class-balanced when data.balance says so) and the gain and
 * loss mass regressors with the hyperparameters the grid search chose on the
 * whole training set; each is scored on the fixed test rows.  The curve is
 * then extrapolated with acc(n) = a - b / sqrt(n) (least squares over the
 * sizes' mean accuracies), giving the asymptote a and the training size that
 * would reach learning.target_accuracy.  Two diagnostics at the full size:
 * the classifier without balancing, and without each feature in turn. */
#ifndef DUSTRIM_LCURVE_H
#define DUSTRIM_LCURVE_H

#include <stddef.h>

#include "learn.h"

typedef struct {
    long pct;                 /* 1, % of the training rows */
    size_t n_train;           /* 1, classifier training rows (after balancing) */
    size_t n_rows;            /* 1, training rows drawn */
    double acc_mean, acc_sd;  /* 1, test accuracy over the repeats */
    double mae_gain_mean, mae_gain_sd; /* kg, test MAE of dmass_gain */
    double mae_loss_mean, mae_loss_sd; /* kg, test MAE of dmass_loss */
} lcurve_point;

typedef struct {
    size_t n;                          /* 1, points (sizes) */
    lcurve_point pt[LEARN_LIST_MAX];
    double a, b;                       /* 1, 1 sqrt(rows): acc(n) = a - b / sqrt(n) */
    double n_target;                   /* 1, rows for learning.target_accuracy (inf: never) */
    double acc_unbalanced;             /* 1, full size without class balancing */
    double acc_without[LEARN_MAX_FEATURES]; /* 1, full size without feature k */
    size_t F;                          /* 1 */
} lcurve_result;

/* Run the curve (rep: learn_run's split and chosen hyperparameters). */
int lcurve_run(const learn_setup *s, const learn_data *d, const learn_report *rep,
               lcurve_result *out, err_t *e);

/* tables/forest-learning.dat and the LaTeX macros (each via tmp + rename). */
int lcurve_write_table(const char *path, const learn_setup *s, const lcurve_result *r,
                       err_t *e);
int lcurve_write_macros(const char *path, const learn_setup *s, const lcurve_result *r,
                        err_t *e);

#endif
