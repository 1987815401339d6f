/* learn: the forest stage's protocol around the trees (paper section 4).
 *
 *  - data set: the collision records of outcomes.h5 with status == 0; the
 *    features are record columns named in config; the targets are the rim
 *    mass change dmass, its class (gain: dmass > 0, loss: dmass <= 0), and the
 *    changes in thickness and porosity;
 *  - an 80/20 train/test split with a fixed seed (rng stream "forest-split");
 *  - class balancing of the classifier's training rows by undersampling the
 *    majority class (rng stream "forest-balance");
 *  - k-fold cross-validation folds over the training rows (stream
 *    "forest-cv") and a grid search over the hyperparameters, on the
 *    training rows only;
 *  - metrics on the test rows: accuracy and confusion matrix; MAE, RMSE, R^2,
 *    the largest change; impurity-decrease feature importances;
 *  - outputs: forest.h5 (models, split, metrics), a text table and LaTeX
 *    macros (docs/forest.md lists the names).
 */
#ifndef DUSTRIM_LEARN_H
#define DUSTRIM_LEARN_H

#include <stddef.h>
#include <stdint.h>

#include "conf.h"
#include "err.h"
#include "forest.h"
#include "h5io.h"
#include "record.h"

#define LEARN_OUTCOMES_SCHEMA "dustrim-outcomes"
#define LEARN_OUTCOMES_VERSION 1
#define LEARN_MAX_FEATURES 16  /* the record has 13 input columns */
#define LEARN_LIST_MAX 16      /* values per grid key */
#define LEARN_GRID_MAX 256     /* settings in one grid (product of the lists) */
#define LEARN_NMODELS 5

/* forest.conf, as parsed (learn_schema). */
typedef struct {
    long seed;                          /* 1, run seed of the split, balance, folds and trees */
    char features[CONF_STR_MAX];        /* comma-separated record columns used as features */
    double test_fraction;               /* 1, share of the rows held out for testing */
    long min_rows;                      /* 1, fewest rows any model may train on */
    char balance[CONF_STR_MAX];         /* "undersample" or "none" */
    char criterion[CONF_STR_MAX];       /* classifier criterion: "gini" or "entropy" */
    int bootstrap;                      /* 0/1, bootstrap rows per tree */
    long folds;                         /* 1, k of the k-fold cross-validation */
    char grid_n_trees[CONF_STR_MAX];    /* comma list, 1 */
    char grid_max_depth[CONF_STR_MAX];  /* comma list, 1 (0 = unlimited) */
    char grid_min_leaf[CONF_STR_MAX];   /* comma list, 1 */
    char grid_max_features[CONF_STR_MAX]; /* comma list, 1 (0 = all) */
    char learning_sizes[CONF_STR_MAX];  /* comma list, % of the training rows */
    long learning_repeats;              /* 1, subsets per size (0: no curve) */
    double learning_target;             /* 1, accuracy the extrapolation is asked about */
} learn_conf;

extern const conf_schema learn_schema;

typedef struct {
    long v[LEARN_LIST_MAX];
    size_t n;
} learn_list;

typedef struct {
    learn_list n_trees, max_depth, min_leaf, max_features;
} learn_grid;

typedef struct {
    size_t F;                                    /* 1, number of features */
    const record_column *col[LEARN_MAX_FEATURES]; /* the record column of each feature */
} learn_featset;

/* The validated setup derived from a learn_conf. */
typedef struct {
    learn_conf c;
    learn_featset fs;
    learn_grid grid;
    learn_list sizes;  /* % of the training rows, the learning curve's sizes */
    int criterion;  /* forest_criterion of the classifier */
    int balance;    /* 1 undersample, 0 none */
} learn_setup;

/* Parse the lists of c (feature names, grid values) into s; errors are
 * ERR_INPUT "<src>: section.key: what is wrong" (src names the config). */
int learn_setup_make(const learn_conf *c, const char *src, learn_setup *s, err_t *e);

/* Parse "a,b,c" of record input column names (ERR_INPUT for an unknown name,
 * an outcome column, a duplicate, or more than LEARN_MAX_FEATURES). */
int learn_parse_features(const char *list, learn_featset *fs, err_t *e);

/* Parse "1,2,3" of integers within [min, max] (ERR_INPUT otherwise). */
int learn_parse_list(const char *text, long min, long max, learn_list *l, err_t *e);

/* The data set. */
typedef struct {
    size_t n, F;        /* 1, rows kept, features */
    size_t n_read;      /* 1, rows in the file */
    double *X;          /* feature units, n x F row-major */
    double *dmass;      /* kg, mass1 - mass0 */
    double *dthick;     /* m, thickness1 - thickness0 */
    double *dporo;      /* 1, porosity1 - porosity0 */
    int64_t *index;     /* 1, collision index of each row */
    char synthetic[CONF_STR_MAX]; /* the outcomes file's "synthetic" label, "" for real data */
} learn_data;

void learn_data_free(learn_data *d);

/* Rows with status == 0 become the data set (ERR_INPUT when none remain, or
 * a kept row holds a non-finite feature or target). */
int learn_data_from_records(const record_t *rows, size_t n, const learn_featset *fs,
                            learn_data *d, err_t *e);

/* Read path (schema dustrim-outcomes v1) into d; hash receives the file's
 * config_hash (for provenance), d->synthetic its "synthetic" root attribute
 * when there is one (synthetic input is labelled in every output). */
int learn_read_outcomes(const char *path, const learn_featset *fs, learn_data *d,
                        char hash[17], err_t *e);

/* Mark round(test_fraction n) rows as test rows, drawn without replacement
 * from rng_stream(seed, "forest-split", 0). Needs >= 1 row on each side. */
int learn_split(size_t n, double test_fraction, uint64_t seed, unsigned char *is_test, err_t *e);

/* Undersampling: among the rows idx[0..n) with classes cls[i] in {0,1}, keep
 * every row of the minority class and as many rows, drawn without
 * replacement (stream "forest-balance"), of the majority class; out[] (n
 * entries available) receives the kept rows in increasing order of position.
 * ERR_INPUT when a class is absent. */
int learn_balance(const size_t *idx, const int *cls, size_t n, uint64_t seed, size_t *out,
                  size_t *nout, err_t *e);

/* Fold of each of n rows: a shuffle (stream "forest-cv") dealt round-robin
 * into k folds (sizes differ by at most one). Needs n >= k >= 2. */
int learn_folds(size_t n, long k, uint64_t seed, int *fold, err_t *e);

/* Metrics.  Confusion matrix cm[K*K]: row = true class, column = predicted. */
double learn_accuracy(const double *y, const double *yhat, size_t n);
void learn_confusion(const double *y, const double *yhat, size_t n, long K, long *cm);

typedef struct {
    size_t n;           /* 1, rows */
    double mae;         /* target units, mean |y - yhat| */
    double rmse;        /* target units, sqrt(mean (y - yhat)^2) */
    double r2;          /* 1, 1 - SS_res / SS_tot (1 or 0 when SS_tot = 0) */
    double max_abs_y;   /* target units, largest |y| (the largest change) */
    double max_abs_err; /* target units, largest |y - yhat| */
} learn_reg_metrics;

int learn_regression_metrics(const double *y, const double *yhat, size_t n, learn_reg_metrics *m,
                             err_t *e);

/* Grid search: every setting of g on top of base, scored by k-fold
 * cross-validation over the n rows (fold[i] in 0..k-1): accuracy for a
 * classifier, minus the mean squared error for a regressor; the mean over
 * the folds and its standard deviation (ddof 0).  best: the largest mean
 * score, the first setting on a tie (settings ordered n_trees, max_depth,
 * min_leaf, max_features, the last varying fastest). */
typedef struct {
    size_t n_settings;
    forest_params set[LEARN_GRID_MAX];
    double mean[LEARN_GRID_MAX];  /* 1 (accuracy) or -(target units)^2 */
    double sd[LEARN_GRID_MAX];    /* same units */
    size_t best;
} learn_cv;

int learn_grid_search(const learn_grid *g, const forest_params *base, const double *X,
                      const double *y, size_t n, size_t F, const int *fold, long k, uint64_t seed,
                      const char *name, learn_cv *cv, err_t *e);

/* Feature vector of a record for model m (m->features names record columns).
 * For the growth stage: fill a record_t with the pile state and the
 * projectile, then call this and forest_predict. */
int learn_x_from_record(const forest_model *m, const record_t *r, double *x, err_t *e);

/* The whole protocol on a data set. */
typedef struct {
    forest_model model;
    learn_cv cv;
    int classifier;            /* 1 for gain_loss */
    size_t n_train, n_test;    /* 1 */
    double accuracy;           /* 1 (classifier) */
    long confusion[4];         /* 1, [true loss: pred loss, pred gain; true gain: ...] */
    learn_reg_metrics reg;     /* target units (regressors) */
    double cv_time_s;          /* s, wall time of the grid search (not stored in files) */
    double fit_time_s;         /* s, wall time of the final fit (not stored in files) */
} learn_result;

typedef struct {
    learn_result r[LEARN_NMODELS];
    unsigned char *is_test;    /* n: 1 for a test row */
    unsigned char *balanced;   /* n: 1 for a row of the classifier's training set */
    int *fold;                 /* n: CV fold of a training row, -1 for a test row */
    size_t n, n_train, n_test, n_balanced; /* 1 */
} learn_report;

void learn_report_free(learn_report *r);

/* Names of the models in their fixed order: gain_loss, dmass_gain,
 * dmass_loss, dthickness, dporosity. */
const char *learn_model_name(size_t k);

int learn_run(const learn_setup *s, const learn_data *d, learn_report *rep, err_t *e);

/* Outputs (each written to <path>.tmp and renamed). */
int learn_write_h5(const char *path, const learn_setup *s, const learn_data *d,
                   const learn_report *rep, const h5io_prov *prov, err_t *e);
int learn_write_metrics(const char *path, const learn_setup *s, const learn_data *d,
                        const learn_report *rep, err_t *e);
int learn_write_macros(const char *path, const learn_setup *s, const learn_data *d,
                       const learn_report *rep, err_t *e);
/* CSV for the scikit-learn comparison: header comments with the protocol
 * settings, then one row per data row: index, features, targets, is_test,
 * fold, balanced. */
int learn_write_csv(const char *path, const learn_setup *s, const learn_data *d,
                    const learn_report *rep, err_t *e);

#endif
