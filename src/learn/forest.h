/* forest: CART decision trees and random forests, with HDF5 save and load.
 *
 * Trees follow Breiman et al. (1984), "Classification and Regression Trees":
 * binary axis-aligned splits "x[f] <= threshold", chosen to maximise the
 * impurity decrease (Gini index or entropy for classes, squared error for
 * regression).  Forests follow Breiman (2001), "Random Forests": every tree
 * grows on a bootstrap sample of the rows and tries max_features randomly
 * drawn features at every split; the forest averages the trees' leaf values
 * (regression) or class fractions (classification, soft vote).
 *
 * Split search uses per-feature presorted row orders: the data are sorted once
 * per forest, every tree derives its sorted orders in linear time from them,
 * and a node's rows stay contiguous and sorted in every feature's order when a
 * split partitions them (stable partition).  Each node then costs
 * O(rows x features) and no sorting happens below the root.
 *
 * Randomness: tree t of model NAME draws from rng_stream(seed, "forest-NAME",
 * t) (bootstrap rows, then feature draws in node order), so a model depends on
 * (data, parameters, seed, name) only.  Trees train in parallel (OpenMP) and
 * are stored in tree order: the same seed gives the same model for any thread
 * count.
 *
 * File layout (schema dustrim-forest v1, docs/forest.md): one group per model
 * under /models/NAME with the hyperparameters and descriptions as attributes,
 * and flat node tables over all trees (tree t owns nodes
 * tree_offset[t] .. tree_offset[t]+tree_count[t]-1, child indices are local to
 * the tree).
 */
#ifndef DUSTRIM_FOREST_H
#define DUSTRIM_FOREST_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "h5io.h"

#define FOREST_SCHEMA "dustrim-forest"
#define FOREST_SCHEMA_VERSION 2
#define FOREST_NAME_MAX 64
#define FOREST_TEXT_MAX 1024
/* Classes a classifier may have: the pipeline uses 2 (loss, gain); the split
 * search keeps per-class counts on the stack, so the bound is a small array. */
#define FOREST_MAX_CLASSES 16

typedef enum { FOREST_CLASSIFIER = 0, FOREST_REGRESSOR = 1 } forest_task;
typedef enum { FOREST_GINI = 0, FOREST_ENTROPY = 1, FOREST_SQUARED = 2 } forest_criterion;

typedef struct {
    int task;           /* forest_task */
    int criterion;      /* forest_criterion; FOREST_SQUARED for regressors */
    long n_trees;       /* 1, trees in the forest (>= 1) */
    long max_depth;     /* 1, deepest split level; 0 = grow until pure or min_leaf */
    long min_leaf;      /* 1, fewest (bootstrap-weighted) rows a leaf may hold (>= 1) */
    long max_features;  /* 1, features tried per split; 0 = all */
    int bootstrap;      /* 0/1, draw each tree's rows with replacement (n of n) */
    long n_classes;     /* 1, classifier: classes 0 .. n_classes-1; regressor: 1 */
} forest_params;

typedef struct {
    size_t n_nodes;     /* 1 */
    int32_t *feature;   /* 1, split feature index, -1 for a leaf */
    double *threshold;  /* units of the split feature: go left when x <= threshold */
    int32_t *left;      /* 1, left child (tree-local index), -1 for a leaf */
    int32_t *right;     /* 1, right child, -1 for a leaf */
    double *value;      /* target units (regression) or 1 (class fractions): n_nodes x n_out */
} forest_tree;

typedef struct {
    char name[FOREST_NAME_MAX];          /* model name, e.g. "gain_loss" */
    forest_params p;
    size_t n_features;                   /* 1 */
    size_t n_out;                        /* 1: regression; n_classes: classification */
    uint64_t seed;                       /* run seed the trees were drawn from */
    size_t n_train;                      /* 1, rows the model was trained on */
    forest_tree *trees;                  /* p.n_trees trees */
    double *importance;                  /* 1, n_features: mean impurity decrease, sums to 1 */
    double *x_min, *x_max;               /* feature units, n_features: the training rows' range */
    /* Metadata the caller sets (saved and loaded; not used by the trees). */
    char features[FOREST_TEXT_MAX];      /* comma-separated feature names, in column order */
    char feature_units[FOREST_TEXT_MAX]; /* comma-separated units of the features */
    char target[FOREST_NAME_MAX];        /* target name, e.g. "dmass" or "gain" */
    char target_units[FOREST_NAME_MAX];  /* units of the target ("1" for classes) */
    char description[FOREST_TEXT_MAX];   /* one sentence: what the model predicts */
} forest_model;

void forest_init(forest_model *m);
void forest_free(forest_model *m);

/* Check the parameters against a data set of F features (ERR_INPUT with a
 * message naming the parameter). */
int forest_check_params(const forest_params *p, size_t F, err_t *e);

/* Train m on n rows of F features (X row-major n x F, feature units) and
 * targets y (target units, or class index 0..n_classes-1 as a double).
 * name selects the random stream family "forest-<name>".  Fails with ERR_INPUT
 * on no rows, a non-finite value, a class index out of range, or a classifier
 * whose rows hold a single class. */
int forest_train(forest_model *m, const char *name, const forest_params *p, const double *X,
                 const double *y, size_t n, size_t F, uint64_t seed, err_t *e);

/* Prediction for one row x (n_features values).  Regressor: the mean of the
 * trees' leaf values.  Classifier: the class with the largest mean fraction
 * (lowest index on a tie), as a double. */
double forest_predict(const forest_model *m, const double *x);

/* Whether x lies inside the training rows' range in every feature: 0 when
 * it does, else a bit mask of the features outside (bit k: feature k, for
 * k < 63; bit 63 stands for any feature beyond). */
uint64_t forest_outside(const forest_model *m, const double *x);

/* Classifier: the mean class fractions over the trees into proba[n_out]
 * (regressor: proba[0] = the prediction). */
void forest_predict_proba(const forest_model *m, const double *x, double *proba);

/* Predictions for n rows (row-major n x n_features) into out[n]; rows in
 * parallel. */
void forest_predict_many(const forest_model *m, const double *X, size_t n, double *out);

/* Index of a feature by name in m->features, or -1. */
int forest_feature_index(const forest_model *m, const char *name);

/* Write m as the group /models/<m->name> (the /models group must exist). */
int forest_write(h5io_file *f, const forest_model *m, err_t *e);

/* Read the model /models/<name> from an open dustrim-forest file. */
int forest_read(h5io_file *f, const char *name, forest_model *m, err_t *e);

/* Open path (schema dustrim-forest v1), read model name, close. */
int forest_load(const char *path, const char *name, forest_model *m, err_t *e);

/* Names of the criteria and tasks ("gini", "entropy", "squared_error";
 * "classifier", "regressor"); parse returns -1 for an unknown word. */
const char *forest_criterion_name(int c);
int forest_criterion_parse(const char *s);
const char *forest_task_name(int t);

#endif
