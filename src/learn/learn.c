/* learn: data set, split, balancing, grid search, metrics and outputs of the
 * forest stage (see learn.h and docs/forest.md). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <gsl/gsl_rng.h>

#include "learn.h"
#include "rng.h"

/* Display units of the text table and the macros (files keep SI). */
#define KG_TO_NG 1e12 /* 1 kg = 1e12 ng */
#define M_TO_UM 1e6   /* 1 m = 1e6 um */
#define TO_PERCENT 100.0

/* ------------------------------------------------------------ the schema */

#define OFF(field) offsetof(learn_conf, field)
static const conf_key learn_keys[] = {
    {"", "seed", CONF_INT, "1", "20240531", 0, 4294967295.0, NULL, OFF(seed),
     "run seed of the train/test split, the class balancing, the folds and every tree"},
    {"data", "features", CONF_STR, "",
     "porosity0,thickness0,mass0,proj_kind,r_sigma,proj_mass,proj_count,speed,angle,ke", 0, 0,
     NULL, OFF(features),
     "comma-separated record columns used as features (inputs only; paper section 4: pile "
     "porosity, thickness, mass, projectile kind, R_sigma, mass, monomer count, speed, angle, KE)"},
    {"data", "test_fraction", CONF_REAL, "1", "0.2", 0.01, 0.9, NULL, OFF(test_fraction),
     "share of the rows held out as the test part (paper: 80/20 split)"},
    {"data", "min_rows", CONF_INT, "1", "10", 2, 1e9, NULL, OFF(min_rows),
     "fewest training rows any of the five models may have; fewer stops with an error"},
    {"balance", "method", CONF_STR, "", "undersample", 0, 0, "undersample|none", OFF(balance),
     "class balancing of the gain/loss classifier's training rows: undersample the majority "
     "class to the minority's size, or none (paper: the data were balanced before training)"},
    {"forest", "criterion", CONF_STR, "", "gini", 0, 0, "gini|entropy", OFF(criterion),
     "split criterion of the classifier (regressors use squared error)"},
    {"forest", "bootstrap", CONF_BOOL, "", "true", 0, 1, NULL, OFF(bootstrap),
     "grow each tree on a bootstrap sample of the training rows (Breiman 2001)"},
    {"grid", "folds", CONF_INT, "1", "5", 2, 20, NULL, OFF(folds),
     "k of the k-fold cross-validation on the training part"},
    {"grid", "n_trees", CONF_STR, "", "100", 0, 0, NULL, OFF(grid_n_trees),
     "comma list of forest sizes to try"},
    {"grid", "max_depth", CONF_STR, "", "0,12", 0, 0, NULL, OFF(grid_max_depth),
     "comma list of depth limits to try (0 = unlimited)"},
    {"grid", "min_leaf", CONF_STR, "", "1,4", 0, 0, NULL, OFF(grid_min_leaf),
     "comma list of minimum rows per leaf to try"},
    {"grid", "max_features", CONF_STR, "", "3,0", 0, 0, NULL, OFF(grid_max_features),
     "comma list of features tried per split (0 = all)"},
    {"learning", "sizes", CONF_STR, "", "10,20,40,60,80,100", 0, 0, NULL, OFF(learning_sizes),
     "comma list of training-set sizes of the learning curve, in % of the training rows"},
    {"learning", "repeats", CONF_INT, "1", "5", 0, 1000, NULL, OFF(learning_repeats),
     "random subsets per size (0: no learning curve); each its own stream"},
    {"learning", "target_accuracy", CONF_REAL, "1", "0.88", 0.5, 1, NULL,
     OFF(learning_target),
     "the accuracy the extrapolated curve is asked to reach (the paper's classifier: 88 %)"},
};
#undef OFF

const conf_schema learn_schema = {
    "forest",
    "dustrim-forest: learns the collision outcomes (outcomes.h5) with random forests: a "
    "gain/loss classifier, mass-change regressors per class, thickness and porosity "
    "regressors (paper section 4).",
    learn_keys, sizeof learn_keys / sizeof learn_keys[0]};

/* Record columns that describe a collision before it happens. */
static const char *const input_columns[] = {"porosity0", "thickness0", "mass0",    "proj_kind",
                                            "r_sigma",   "proj_mass",  "proj_count", "speed",
                                            "angle",     "ke",         "impact_x", "impact_y",
                                            "pile_count"};
#define N_INPUT_COLUMNS (sizeof input_columns / sizeof input_columns[0])

/* ----------------------------------------------------------------- setup */

int learn_parse_features(const char *list, learn_featset *fs, err_t *e)
{
    fs->F = 0;
    ERR_TRY(conf_list_check(list, NULL, e));
    char buf[CONF_STR_MAX];
    snprintf(buf, sizeof buf, "%s", list);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ') tok++;
        char *end = tok + strlen(tok);
        while (end > tok && end[-1] == ' ') *--end = '\0';
        int ok = 0;
        for (size_t i = 0; i < N_INPUT_COLUMNS; i++) ok |= strcmp(tok, input_columns[i]) == 0;
        if (!ok) {
            char names[512] = "";
            for (size_t i = 0; i < N_INPUT_COLUMNS; i++) {
                strcat(names, input_columns[i]);
                if (i + 1 < N_INPUT_COLUMNS) strcat(names, ",");
            }
            return err_set(e, ERR_INPUT, "'%s' is not an input column of the record (one of %s)",
                           tok, names);
        }
        const record_column *c = record_find(tok);
        if (c == NULL) return err_set(e, ERR_INPUT, "'%s' is not a record column", tok);
        for (size_t f = 0; f < fs->F; f++)
            if (fs->col[f] == c) return err_set(e, ERR_INPUT, "'%s' appears twice", tok);
        if (fs->F == LEARN_MAX_FEATURES)
            return err_set(e, ERR_INPUT, "more than %d features", LEARN_MAX_FEATURES);
        fs->col[fs->F++] = c;
    }
    if (fs->F == 0) return err_set(e, ERR_INPUT, "no features");
    return ERR_OK;
}

int learn_parse_list(const char *text, long min, long max, learn_list *l, err_t *e)
{
    l->n = 0;
    ERR_TRY(conf_list_check(text, NULL, e));
    const char *p = text;
    while (1) {
        while (*p == ' ') p++;
        char *end;
        errno = 0;
        long v = strtol(p, &end, 10);
        if (end == p || errno == ERANGE)
            return err_set(e, ERR_INPUT, "'%s' is not a comma list of integers", text);
        while (*end == ' ') end++;
        if (*end != ',' && *end != '\0')
            return err_set(e, ERR_INPUT, "'%s' is not a comma list of integers", text);
        if (v < min || v > max)
            return err_set(e, ERR_INPUT, "%ld is outside the allowed range [%ld, %ld]", v, min, max);
        if (l->n == LEARN_LIST_MAX)
            return err_set(e, ERR_INPUT, "more than %d values", LEARN_LIST_MAX);
        for (size_t i = 0; i < l->n; i++)
            if (l->v[i] == v) return err_set(e, ERR_INPUT, "%ld appears twice", v);
        l->v[l->n++] = v;
        if (*end == '\0') break;
        p = end + 1;
    }
    return ERR_OK;
}

/* Bounds of the grid values: trees and depth are capped far above any useful
 * forest to catch typos (a depth of 64 already allows 2^64 leaves). */
#define GRID_MAX_TREES 10000
#define GRID_MAX_DEPTH 64
#define GRID_MAX_LEAF 100000

int learn_setup_make(const learn_conf *c, const char *src, learn_setup *s, err_t *e)
{
    memset(s, 0, sizeof *s);
    s->c = *c;
    int st;
    if ((st = learn_parse_features(c->features, &s->fs, e))) {
        err_prefix(e, "%s: data.features: ", src);
        return st;
    }
    struct {
        const char *key, *text;
        long min, max;
        learn_list *l;
    } lists[] = {
        {"grid.n_trees", c->grid_n_trees, 1, GRID_MAX_TREES, &s->grid.n_trees},
        {"grid.max_depth", c->grid_max_depth, 0, GRID_MAX_DEPTH, &s->grid.max_depth},
        {"grid.min_leaf", c->grid_min_leaf, 1, GRID_MAX_LEAF, &s->grid.min_leaf},
        {"grid.max_features", c->grid_max_features, 0, (long)s->fs.F, &s->grid.max_features},
        {"learning.sizes", c->learning_sizes, 1, 100, &s->sizes},
    };
    for (size_t i = 0; i < sizeof lists / sizeof lists[0]; i++)
        if ((st = learn_parse_list(lists[i].text, lists[i].min, lists[i].max, lists[i].l, e))) {
            err_prefix(e, "%s: %s: ", src, lists[i].key);
            return st;
        }
    size_t n = s->grid.n_trees.n * s->grid.max_depth.n * s->grid.min_leaf.n *
               s->grid.max_features.n;
    if (n > LEARN_GRID_MAX)
        return err_set(e, ERR_INPUT, "%s: grid: %zu settings, at most %d", src, n, LEARN_GRID_MAX);
    s->criterion = forest_criterion_parse(c->criterion);
    s->balance = strcmp(c->balance, "undersample") == 0;
    return ERR_OK;
}

/* -------------------------------------------------------------- data set */

void learn_data_free(learn_data *d)
{
    free(d->X);
    free(d->dmass);
    free(d->dthick);
    free(d->dporo);
    free(d->index);
    memset(d, 0, sizeof *d);
}

int learn_data_from_records(const record_t *rows, size_t n, const learn_featset *fs,
                            learn_data *d, err_t *e)
{
    memset(d, 0, sizeof *d);
    size_t keep = 0;
    for (size_t i = 0; i < n; i++) keep += rows[i].status == 0;
    if (keep == 0)
        return err_set(e, ERR_INPUT, "no collision with status 0 among %zu rows", n);
    const size_t F = fs->F;
    d->X = err_malloc(e, keep * F, sizeof *d->X, "features");
    d->dmass = err_malloc(e, keep, sizeof *d->dmass, "targets");
    d->dthick = err_malloc(e, keep, sizeof *d->dthick, "targets");
    d->dporo = err_malloc(e, keep, sizeof *d->dporo, "targets");
    d->index = err_malloc(e, keep, sizeof *d->index, "indices");
    if (!d->X || !d->dmass || !d->dthick || !d->dporo || !d->index) {
        learn_data_free(d);
        return ERR_RUNTIME;
    }
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        const record_t *r = &rows[i];
        if (r->status != 0) continue;
        for (size_t f = 0; f < F; f++) {
            double v = record_get(r, fs->col[f]);
            if (!isfinite(v)) {
                learn_data_free(d);
                return err_set(e, ERR_INPUT, "collision %lld: %s is not finite",
                               (long long)r->index, fs->col[f]->name);
            }
            d->X[k * F + f] = v;
        }
        d->dmass[k] = r->dmass;
        d->dthick[k] = r->thickness1 - r->thickness0;
        d->dporo[k] = r->porosity1 - r->porosity0;
        d->index[k] = r->index;
        if (!isfinite(d->dmass[k]) || !isfinite(d->dthick[k]) || !isfinite(d->dporo[k])) {
            long long idx = (long long)r->index;
            learn_data_free(d);
            return err_set(e, ERR_INPUT, "collision %lld: a target (dmass, thickness or porosity "
                           "change) is not finite", idx);
        }
        k++;
    }
    d->n = keep;
    d->F = F;
    d->n_read = n;
    return ERR_OK;
}

int learn_read_outcomes(const char *path, const learn_featset *fs, learn_data *d, char hash[17],
                        err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_open(&f, path, LEARN_OUTCOMES_SCHEMA, LEARN_OUTCOMES_VERSION, e));
    char buf[64] = "";
    err_t tmp = {0};
    if (h5io_get_attr_str(&f, "/", "config_hash", buf, sizeof buf, &tmp) != ERR_OK)
        snprintf(buf, sizeof buf, "unknown");
    snprintf(hash, 17, "%s", buf);
    char synth[CONF_STR_MAX] = "";
    err_clear(&tmp);
    if (h5io_get_attr_str(&f, "/", "synthetic", synth, sizeof synth, &tmp) != ERR_OK) synth[0] = 0;
    record_t *rows = NULL;
    size_t n = 0;
    int st = record_read(&f, &rows, &n, e);
    h5io_close(&f);
    if (st == ERR_OK) st = record_check(path, rows, n, e);
    if (st) {
        free(rows);
        return st;
    }
    st = learn_data_from_records(rows, n, fs, d, e);
    free(rows);
    if (st) err_prefix(e, "%s: ", path);
    else snprintf(d->synthetic, sizeof d->synthetic, "%s", synth);
    return st;
}

/* ------------------------------------------------- split, balance, folds */

/* Fisher-Yates shuffle of 0..n-1 into perm from stream (seed, stage, 0). */
static int shuffled(size_t n, uint64_t seed, const char *stage, size_t *perm, err_t *e)
{
    gsl_rng *r = rng_stream(seed, stage, 0, e);
    if (r == NULL) return e->code;
    for (size_t i = 0; i < n; i++) perm[i] = i;
    for (size_t i = n; i > 1; i--) {
        size_t j = gsl_rng_uniform_int(r, i);
        size_t t = perm[i - 1];
        perm[i - 1] = perm[j];
        perm[j] = t;
    }
    gsl_rng_free(r);
    return ERR_OK;
}

int learn_split(size_t n, double test_fraction, uint64_t seed, unsigned char *is_test, err_t *e)
{
    size_t nt = (size_t)llround(test_fraction * (double)n);
    if (nt < 1 || nt >= n)
        return err_set(e, ERR_INPUT, "%zu rows cannot be split %g test / %g train with at least "
                       "one row on each side", n, test_fraction, 1 - test_fraction);
    size_t *perm = err_malloc(e, n, sizeof *perm, "split");
    if (perm == NULL) return e->code;
    int st = shuffled(n, seed, "forest-split", perm, e);
    if (st == ERR_OK) {
        memset(is_test, 0, n);
        for (size_t i = 0; i < nt; i++) is_test[perm[i]] = 1;
    }
    free(perm);
    return st;
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return (x > y) - (x < y);
}

int learn_balance(const size_t *idx, const int *cls, size_t n, uint64_t seed, size_t *out,
                  size_t *nout, err_t *e)
{
    size_t n1 = 0;
    for (size_t i = 0; i < n; i++) n1 += cls[i] == 1;
    size_t n0 = n - n1;
    if (n0 == 0 || n1 == 0)
        return err_set(e, ERR_INPUT, "cannot balance: the rows hold a single class (%zu loss, "
                       "%zu gain)", n0, n1);
    int major = n1 > n0;
    size_t nmin = major ? n0 : n1, nmaj = n - nmin;
    size_t *maj = err_malloc(e, nmaj, sizeof *maj, "balance");
    size_t *perm = err_malloc(e, nmaj, sizeof *perm, "balance");
    int st = ERR_OK;
    if (!maj || !perm) {
        st = ERR_RUNTIME;
        goto done;
    }
    size_t m = 0, o = 0;
    for (size_t i = 0; i < n; i++) {
        if (cls[i] == major) maj[m++] = i;
        else out[o++] = i;
    }
    ERR_TRY_GOTO(st, shuffled(nmaj, seed, "forest-balance", perm, e), done);
    for (size_t i = 0; i < nmin; i++) out[o++] = maj[perm[i]];
    qsort(out, o, sizeof *out, cmp_size);
    for (size_t i = 0; i < o; i++) out[i] = idx[out[i]];
    *nout = o;
done:
    free(maj);
    free(perm);
    return st;
}

int learn_folds(size_t n, long k, uint64_t seed, int *fold, err_t *e)
{
    if (k < 2 || (size_t)k > n)
        return err_set(e, ERR_INPUT, "%zu rows cannot make %ld folds", n, k);
    size_t *perm = err_malloc(e, n, sizeof *perm, "folds");
    if (perm == NULL) return e->code;
    int st = shuffled(n, seed, "forest-cv", perm, e);
    if (st == ERR_OK)
        for (size_t i = 0; i < n; i++) fold[perm[i]] = (int)(i % (size_t)k);
    free(perm);
    return st;
}

/* --------------------------------------------------------------- metrics */

double learn_accuracy(const double *y, const double *yhat, size_t n)
{
    if (n == 0) return NAN;
    size_t ok = 0;
    for (size_t i = 0; i < n; i++) ok += y[i] == yhat[i];
    return (double)ok / (double)n;
}

void learn_confusion(const double *y, const double *yhat, size_t n, long K, long *cm)
{
    for (long i = 0; i < K * K; i++) cm[i] = 0;
    for (size_t i = 0; i < n; i++) {
        long t = (long)y[i], p = (long)yhat[i];
        if (t >= 0 && t < K && p >= 0 && p < K) cm[t * K + p]++;
    }
}

int learn_regression_metrics(const double *y, const double *yhat, size_t n, learn_reg_metrics *m,
                             err_t *e)
{
    memset(m, 0, sizeof *m);
    if (n == 0) return err_set(e, ERR_INPUT, "regression metrics of no rows");
    double mean = 0;
    for (size_t i = 0; i < n; i++) mean += y[i];
    mean /= (double)n;
    double sae = 0, sse = 0, sst = 0;
    for (size_t i = 0; i < n; i++) {
        double r = y[i] - yhat[i], dv = y[i] - mean;
        sae += fabs(r);
        sse += r * r;
        sst += dv * dv;
        if (fabs(y[i]) > m->max_abs_y) m->max_abs_y = fabs(y[i]);
        if (fabs(r) > m->max_abs_err) m->max_abs_err = fabs(r);
    }
    m->n = n;
    m->mae = sae / (double)n;
    m->rmse = sqrt(sse / (double)n);
    m->r2 = sst > 0 ? 1 - sse / sst : (sse == 0 ? 1.0 : 0.0);
    return ERR_OK;
}

/* ----------------------------------------------------------- grid search */

static double cv_score(const forest_params *p, const double *y, const double *yhat, size_t n)
{
    if (p->task == FOREST_CLASSIFIER) return learn_accuracy(y, yhat, n);
    double s = 0;
    for (size_t i = 0; i < n; i++) s += (y[i] - yhat[i]) * (y[i] - yhat[i]);
    return -s / (double)n;
}

int learn_grid_search(const learn_grid *g, const forest_params *base, const double *X,
                      const double *y, size_t n, size_t F, const int *fold, long k, uint64_t seed,
                      const char *name, learn_cv *cv, err_t *e)
{
    memset(cv, 0, sizeof *cv);
    size_t S = g->n_trees.n * g->max_depth.n * g->min_leaf.n * g->max_features.n;
    if (S == 0 || S > LEARN_GRID_MAX)
        return err_set(e, ERR_INPUT, "model %s: grid of %zu settings (1..%d)", name, S,
                       LEARN_GRID_MAX);
    for (size_t i = 0; i < n; i++)
        if (fold[i] < 0 || fold[i] >= k)
            return err_set(e, ERR_INPUT, "model %s: row %zu in fold %d of %ld", name, i, fold[i], k);
    int st = ERR_OK;
    double *Xt = malloc(n * F * sizeof *Xt), *yt = malloc(n * sizeof *yt);
    double *Xv = malloc(n * F * sizeof *Xv), *yv = malloc(n * sizeof *yv);
    double *pv = malloc(n * sizeof *pv), *score = malloc((size_t)k * sizeof *score);
    if (!Xt || !yt || !Xv || !yv || !pv || !score) {
        st = err_set(e, ERR_RUNTIME, "out of memory in the grid search of %s", name);
        goto done;
    }
    size_t s = 0;
    for (size_t a = 0; a < g->n_trees.n; a++)
        for (size_t b = 0; b < g->max_depth.n; b++)
            for (size_t c = 0; c < g->min_leaf.n; c++)
                for (size_t d = 0; d < g->max_features.n; d++, s++) {
                    forest_params p = *base;
                    p.n_trees = g->n_trees.v[a];
                    p.max_depth = g->max_depth.v[b];
                    p.min_leaf = g->min_leaf.v[c];
                    p.max_features = g->max_features.v[d];
                    cv->set[s] = p;
                }
    cv->n_settings = S;
    for (s = 0; s < S; s++) {
        for (long q = 0; q < k; q++) {
            size_t nt = 0, nv = 0;
            for (size_t i = 0; i < n; i++) {
                if (fold[i] == q) {
                    memcpy(Xv + nv * F, X + i * F, F * sizeof *X);
                    yv[nv++] = y[i];
                } else {
                    memcpy(Xt + nt * F, X + i * F, F * sizeof *X);
                    yt[nt++] = y[i];
                }
            }
            if (nt == 0 || nv == 0) {
                st = err_set(e, ERR_INPUT, "model %s: fold %ld of %ld is empty or holds every row "
                             "(%zu rows): use fewer folds", name, q, k, n);
                goto done;
            }
            forest_model m;
            if ((st = forest_train(&m, name, &cv->set[s], Xt, yt, nt, F, seed, e))) {
                err_prefix(e, "cross-validation fold %ld: ", q);
                goto done;
            }
            forest_predict_many(&m, Xv, nv, pv);
            forest_free(&m);
            score[q] = cv_score(&cv->set[s], yv, pv, nv);
        }
        double mu = 0, var = 0;
        for (long q = 0; q < k; q++) mu += score[q];
        mu /= (double)k;
        for (long q = 0; q < k; q++) var += (score[q] - mu) * (score[q] - mu);
        cv->mean[s] = mu;
        cv->sd[s] = sqrt(var / (double)k);
        if (s == 0 || mu > cv->mean[cv->best]) cv->best = s;
    }
done:
    free(Xt);
    free(yt);
    free(Xv);
    free(yv);
    free(pv);
    free(score);
    return st;
}

int learn_x_from_record(const forest_model *m, const record_t *r, double *x, err_t *e)
{
    char buf[FOREST_TEXT_MAX];
    snprintf(buf, sizeof buf, "%s", m->features);
    size_t f = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        const record_column *c = record_find(tok);
        if (c == NULL)
            return err_set(e, ERR_INPUT, "model %s: feature '%s' is not a record column", m->name,
                           tok);
        if (f == m->n_features)
            return err_set(e, ERR_INPUT, "model %s: more feature names than %zu features",
                           m->name, m->n_features);
        x[f++] = record_get(r, c);
    }
    if (f != m->n_features)
        return err_set(e, ERR_INPUT, "model %s: %zu feature names for %zu features", m->name, f,
                       m->n_features);
    return ERR_OK;
}

/* ---------------------------------------------------------- the protocol */

enum { ROWS_BALANCED, ROWS_GAIN, ROWS_LOSS, ROWS_ALL };
enum { TARGET_CLASS, TARGET_DMASS, TARGET_DTHICK, TARGET_DPORO };

/* The five models of the stage (paper section 4 and issue 5). */
static const struct {
    const char *name, *target, *units, *doc;
    int task, rows, target_kind;
} models[LEARN_NMODELS] = {
    {"gain_loss", "gain", "1",
     "classifier: 1 if the rim gains mass (dmass > 0), 0 if it loses or keeps it (dmass <= 0); "
     "trained on class-balanced rows", FOREST_CLASSIFIER, ROWS_BALANCED, TARGET_CLASS},
    {"dmass_gain", "dmass", "kg", "regressor: rim mass change of collisions that gain mass",
     FOREST_REGRESSOR, ROWS_GAIN, TARGET_DMASS},
    {"dmass_loss", "dmass", "kg",
     "regressor: rim mass change of collisions that lose (or keep) mass", FOREST_REGRESSOR,
     ROWS_LOSS, TARGET_DMASS},
    {"dthickness", "thickness1-thickness0", "m", "regressor: change of the rim thickness",
     FOREST_REGRESSOR, ROWS_ALL, TARGET_DTHICK},
    {"dporosity", "porosity1-porosity0", "1", "regressor: change of the rim porosity",
     FOREST_REGRESSOR, ROWS_ALL, TARGET_DPORO},
};

const char *learn_model_name(size_t k) { return k < LEARN_NMODELS ? models[k].name : NULL; }

void learn_report_free(learn_report *r)
{
    for (size_t k = 0; k < LEARN_NMODELS; k++) forest_free(&r->r[k].model);
    free(r->is_test);
    free(r->balanced);
    free(r->fold);
    memset(r, 0, sizeof *r);
}

static double wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double target_of(const learn_data *d, int kind, size_t i)
{
    switch (kind) {
    case TARGET_CLASS: return d->dmass[i] > 0 ? 1.0 : 0.0;
    case TARGET_DMASS: return d->dmass[i];
    case TARGET_DTHICK: return d->dthick[i];
    default: return d->dporo[i];
    }
}

static int row_in(const learn_data *d, const learn_report *rep, int rows, size_t i, int test)
{
    if (rows == ROWS_BALANCED) return test ? 1 : rep->balanced[i];
    if (rows == ROWS_GAIN) return d->dmass[i] > 0;
    if (rows == ROWS_LOSS) return d->dmass[i] <= 0;
    return 1;
}

static void join_features(const learn_featset *fs, char *names, char *units, size_t n)
{
    names[0] = units[0] = '\0';
    for (size_t f = 0; f < fs->F; f++) {
        size_t ln = strlen(names), lu = strlen(units);
        snprintf(names + ln, n - ln, "%s%s", f ? "," : "", fs->col[f]->name);
        snprintf(units + lu, n - lu, "%s%s", f ? "," : "", fs->col[f]->units);
    }
}

int learn_run(const learn_setup *s, const learn_data *d, learn_report *rep, err_t *e)
{
    memset(rep, 0, sizeof *rep);
    const size_t n = d->n, F = d->F;
    const uint64_t seed = (uint64_t)s->c.seed;
    int st = ERR_OK;
    double *X = NULL, *y = NULL, *pred = NULL, *ytest = NULL;
    int *fold = NULL, *cls = NULL;
    size_t *tr = NULL, *bal = NULL;
    rep->n = n;
    rep->is_test = calloc(n ? n : 1, 1);
    rep->balanced = calloc(n ? n : 1, 1);
    rep->fold = calloc(n ? n : 1, sizeof *rep->fold);
    X = malloc((n ? n : 1) * F * sizeof *X);
    y = malloc((n ? n : 1) * sizeof *y);
    pred = malloc((n ? n : 1) * sizeof *pred);
    ytest = malloc((n ? n : 1) * sizeof *ytest);
    fold = malloc((n ? n : 1) * sizeof *fold);
    cls = malloc((n ? n : 1) * sizeof *cls);
    tr = malloc((n ? n : 1) * sizeof *tr);
    bal = malloc((n ? n : 1) * sizeof *bal);
    if (!rep->is_test || !rep->balanced || !rep->fold || !X || !y || !pred || !ytest || !fold ||
        !cls || !tr || !bal) {
        st = err_set(e, ERR_RUNTIME, "out of memory (%zu rows)", n);
        goto done;
    }
    ERR_TRY_GOTO(st, learn_split(n, s->c.test_fraction, seed, rep->is_test, e), done);
    size_t ntr = 0;
    for (size_t i = 0; i < n; i++) {
        rep->fold[i] = -1;
        if (!rep->is_test[i]) tr[ntr++] = i;
    }
    rep->n_train = ntr;
    rep->n_test = n - ntr;
    ERR_TRY_GOTO(st, learn_folds(ntr, s->c.folds, seed, fold, e), done);
    for (size_t i = 0; i < ntr; i++) {
        rep->fold[tr[i]] = fold[i];
        cls[i] = d->dmass[tr[i]] > 0;
    }
    if (s->balance) {
        size_t nb = 0;
        if ((st = learn_balance(tr, cls, ntr, seed, bal, &nb, e))) {
            err_prefix(e, "gain_loss training rows: ");
            goto done;
        }
        for (size_t i = 0; i < nb; i++) rep->balanced[bal[i]] = 1;
        rep->n_balanced = nb;
    } else {
        for (size_t i = 0; i < ntr; i++) rep->balanced[tr[i]] = 1;
        rep->n_balanced = ntr;
    }
    char names[FOREST_TEXT_MAX], units[FOREST_TEXT_MAX];
    join_features(&s->fs, names, units, sizeof names);
    for (size_t k = 0; k < LEARN_NMODELS; k++) {
        learn_result *res = &rep->r[k];
        res->classifier = models[k].task == FOREST_CLASSIFIER;
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            if (rep->is_test[i] || !row_in(d, rep, models[k].rows, i, 0)) continue;
            memcpy(X + m * F, d->X + i * F, F * sizeof *X);
            y[m] = target_of(d, models[k].target_kind, i);
            fold[m++] = rep->fold[i];
        }
        if (m < (size_t)s->c.min_rows) {
            st = err_set(e, ERR_INPUT, "model %s: %zu training rows, fewer than data.min_rows = %ld",
                         models[k].name, m, s->c.min_rows);
            goto done;
        }
        forest_params base = {models[k].task,
                              res->classifier ? s->criterion : FOREST_SQUARED,
                              1, 0, 1, 0, s->c.bootstrap, res->classifier ? 2 : 1};
        double t0 = wall_s();
        if ((st = learn_grid_search(&s->grid, &base, X, y, m, F, fold, s->c.folds, seed,
                                    models[k].name, &res->cv, e))) {
            err_prefix(e, "model %s: ", models[k].name);
            goto done;
        }
        double t1 = wall_s();
        if ((st = forest_train(&res->model, models[k].name, &res->cv.set[res->cv.best], X, y, m, F,
                               seed, e)))
            goto done;
        res->cv_time_s = t1 - t0;
        res->fit_time_s = wall_s() - t1;
        forest_model *fm = &res->model;
        snprintf(fm->features, sizeof fm->features, "%s", names);
        snprintf(fm->feature_units, sizeof fm->feature_units, "%s", units);
        snprintf(fm->target, sizeof fm->target, "%s", models[k].target);
        snprintf(fm->target_units, sizeof fm->target_units, "%s", models[k].units);
        snprintf(fm->description, sizeof fm->description, "%s", models[k].doc);
        res->n_train = m;
        /* Test rows. */
        size_t nt = 0;
        for (size_t i = 0; i < n; i++) {
            if (!rep->is_test[i] || !row_in(d, rep, models[k].rows, i, 1)) continue;
            memcpy(X + nt * F, d->X + i * F, F * sizeof *X);
            ytest[nt++] = target_of(d, models[k].target_kind, i);
        }
        res->n_test = nt;
        if (nt == 0) {
            st = err_set(e, ERR_INPUT, "model %s: no test rows (more data or a larger "
                         "data.test_fraction)", models[k].name);
            goto done;
        }
        forest_predict_many(fm, X, nt, pred);
        if (res->classifier) {
            res->accuracy = learn_accuracy(ytest, pred, nt);
            learn_confusion(ytest, pred, nt, 2, res->confusion);
        } else {
            ERR_TRY_GOTO(st, learn_regression_metrics(ytest, pred, nt, &res->reg, e), done);
        }
    }
done:
    free(X);
    free(y);
    free(pred);
    free(ytest);
    free(fold);
    free(cls);
    free(tr);
    free(bal);
    if (st) learn_report_free(rep);
    return st;
}

/* --------------------------------------------------------------- outputs */

static int write_scalar(h5io_file *f, const char *g, const char *name, double v, const char *units,
                        const char *doc, err_t *e)
{
    char path[256];
    snprintf(path, sizeof path, "%s/%s", g, name);
    size_t d[1] = {1};
    return h5io_write(f, path, H5IO_F64, 1, d, &v, units, doc, e);
}

static int write_model_extras(h5io_file *f, const learn_setup *s, const learn_result *r, err_t *e)
{
    char g[128], path[256];
    snprintf(g, sizeof g, "/models/%s/metrics", r->model.name);
    ERR_TRY(h5io_group(f, g, "metrics on the test part", e));
    ERR_TRY(write_scalar(f, g, "n_train", (double)r->n_train, "1", "training rows", e));
    ERR_TRY(write_scalar(f, g, "n_test", (double)r->n_test, "1", "test rows", e));
    const char *u = r->model.target_units;
    if (r->classifier) {
        ERR_TRY(write_scalar(f, g, "accuracy", r->accuracy, "1", "share of test rows classified "
                             "correctly", e));
        int64_t cm[4];
        for (int i = 0; i < 4; i++) cm[i] = r->confusion[i];
        size_t d2[2] = {2, 2};
        snprintf(path, sizeof path, "%s/confusion", g);
        ERR_TRY(h5io_write(f, path, H5IO_I64, 2, d2, cm, "1",
                           "test rows by true class (row: 0 loss, 1 gain) and predicted class "
                           "(column)", e));
    } else {
        ERR_TRY(write_scalar(f, g, "mae", r->reg.mae, u, "mean absolute error", e));
        ERR_TRY(write_scalar(f, g, "rmse", r->reg.rmse, u, "root mean squared error", e));
        ERR_TRY(write_scalar(f, g, "r2", r->reg.r2, "1", "coefficient of determination", e));
        ERR_TRY(write_scalar(f, g, "max_abs_target", r->reg.max_abs_y, u,
                             "largest |target| among the test rows (the largest change)", e));
        ERR_TRY(write_scalar(f, g, "max_abs_error", r->reg.max_abs_err, u,
                             "largest |error| among the test rows", e));
    }
    snprintf(g, sizeof g, "/models/%s/cv", r->model.name);
    ERR_TRY(h5io_group(f, g, "grid search by k-fold cross-validation on the training part", e));
    char units2[80];
    snprintf(units2, sizeof units2, "%s^2", u);
    const char *su = r->classifier ? "1" : units2;
    ERR_TRY(h5io_attr_str(f, g, "scoring", r->classifier ? "accuracy" : "negative mean squared "
                          "error", e));
    ERR_TRY(h5io_attr_i64(f, g, "folds", s->c.folds, e));
    ERR_TRY(h5io_attr_i64(f, g, "best", (int64_t)r->cv.best, e));
    const size_t S = r->cv.n_settings;
    int64_t col[LEARN_GRID_MAX];
    size_t d1[1] = {S};
    const char *pn[4] = {"n_trees", "max_depth", "min_leaf", "max_features"};
    for (int c = 0; c < 4; c++) {
        for (size_t i = 0; i < S; i++) {
            const forest_params *p = &r->cv.set[i];
            col[i] = c == 0 ? p->n_trees : c == 1 ? p->max_depth : c == 2 ? p->min_leaf
                                                                          : p->max_features;
        }
        snprintf(path, sizeof path, "%s/%s", g, pn[c]);
        ERR_TRY(h5io_write(f, path, H5IO_I64, 1, d1, col, "1", "hyperparameter of each setting", e));
    }
    snprintf(path, sizeof path, "%s/mean_score", g);
    ERR_TRY(h5io_write(f, path, H5IO_F64, 1, d1, r->cv.mean, su, "mean score over the folds", e));
    snprintf(path, sizeof path, "%s/sd_score", g);
    return h5io_write(f, path, H5IO_F64, 1, d1, r->cv.sd, su,
                      "standard deviation of the score over the folds (ddof 0)", e);
}

int learn_write_h5(const char *path, const learn_setup *s, const learn_data *d,
                   const learn_report *rep, const h5io_prov *prov, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_create(&f, path, FOREST_SCHEMA, FOREST_SCHEMA_VERSION, prov, e));
    int st = ERR_OK;
    char names[FOREST_TEXT_MAX], units[FOREST_TEXT_MAX];
    join_features(&s->fs, names, units, sizeof names);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "features", names, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "feature_units", units, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "balance", s->c.balance, e), fail);
    if (d->synthetic[0])
        ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "synthetic", d->synthetic, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_read", (int64_t)d->n_read, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_rows", (int64_t)rep->n, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_train", (int64_t)rep->n_train, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_test", (int64_t)rep->n_test, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_balanced", (int64_t)rep->n_balanced, e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/split", "the rows used (status == 0), the train/test split, "
                                "the folds and the balanced classifier rows", e), fail);
    size_t dn[1] = {rep->n};
    ERR_TRY_GOTO(st, h5io_write(&f, "/split/index", H5IO_I64, 1, dn, d->index, "1",
                                "collision index of each row", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/split/is_test", H5IO_U8, 1, dn, rep->is_test, "1",
                                "1 for a row of the test part", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/split/fold", H5IO_I32, 1, dn, rep->fold, "1",
                                "cross-validation fold of a training row, -1 for a test row", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/split/balanced", H5IO_U8, 1, dn, rep->balanced, "1",
                                "1 for a row of the classifier's (class-balanced) training set", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/models", "the trained forests, one group each", e), fail);
    for (size_t k = 0; k < LEARN_NMODELS; k++) {
        ERR_TRY_GOTO(st, forest_write(&f, &rep->r[k].model, e), fail);
        ERR_TRY_GOTO(st, write_model_extras(&f, s, &rep->r[k], e), fail);
    }
    return h5io_commit(&f, e);
fail:
    h5io_abort(&f);
    return st;
}

/* Text outputs go through a locked unique temporary (src/core/ofile.h). */
static int text_open(const char *path, FILE **fp, ofile_t *o, err_t *e)
{
    ERR_TRY(ofile_open(o, path, e));
    *fp = o->fp;
    return ERR_OK;
}

static int text_commit(ofile_t *o, err_t *e) { return ofile_commit(o, e); }

/* Display scale and unit of a model's target in tables and macros. */
static double disp_scale(size_t k, const char **unit)
{
    if (models[k].target_kind == TARGET_DMASS) {
        *unit = "ng";
        return KG_TO_NG;
    }
    if (models[k].target_kind == TARGET_DTHICK) {
        *unit = "um";
        return M_TO_UM;
    }
    *unit = "1";
    return 1.0;
}

int learn_write_metrics(const char *path, const learn_setup *s, const learn_data *d,
                        const learn_report *rep, err_t *e)
{
    FILE *fp;
    ofile_t tmp;
    ERR_TRY(text_open(path, &fp, &tmp, e));
    if (d->synthetic[0]) fprintf(fp, "# SYNTHETIC DATA: %s\n", d->synthetic);
    fprintf(fp, "# dustrim-forest: metrics on the test part (%zu of %zu rows; classifier trained "
            "on %zu balanced rows)\n# model metric value units\n", rep->n_test, rep->n,
            rep->n_balanced);
    for (size_t k = 0; k < LEARN_NMODELS; k++) {
        const learn_result *r = &rep->r[k];
        const char *nm = models[k].name, *u;
        double sc = disp_scale(k, &u);
        const forest_params *b = &r->cv.set[r->cv.best];
        fprintf(fp, "%s n_train %zu 1\n%s n_test %zu 1\n", nm, r->n_train, nm, r->n_test);
        fprintf(fp, "%s n_trees %ld 1\n%s max_depth %ld 1\n%s min_leaf %ld 1\n%s max_features %ld 1\n",
                nm, b->n_trees, nm, b->max_depth, nm, b->min_leaf, nm, b->max_features);
        if (r->classifier) {
            fprintf(fp, "%s accuracy %.6f 1\n", nm, r->accuracy);
            fprintf(fp, "%s cv_accuracy_mean %.6f 1\n%s cv_accuracy_sd %.6f 1\n", nm,
                    r->cv.mean[r->cv.best], nm, r->cv.sd[r->cv.best]);
            fprintf(fp, "%s loss_as_loss %ld 1\n%s loss_as_gain %ld 1\n%s gain_as_loss %ld 1\n"
                    "%s gain_as_gain %ld 1\n", nm, r->confusion[0], nm, r->confusion[1], nm,
                    r->confusion[2], nm, r->confusion[3]);
        } else {
            fprintf(fp, "%s mae %.6g %s\n%s rmse %.6g %s\n%s r2 %.6f 1\n%s max_change %.6g %s\n"
                    "%s max_error %.6g %s\n",
                    nm, r->reg.mae * sc, u, nm, r->reg.rmse * sc, u, nm, r->reg.r2, nm,
                    r->reg.max_abs_y * sc, u, nm, r->reg.max_abs_err * sc, u);
            fprintf(fp, "%s cv_rmse %.6g %s\n", nm, sqrt(-r->cv.mean[r->cv.best]) * sc, u);
        }
    }
    fprintf(fp, "\n\n# feature importances (mean impurity decrease, sums to 1 per model)\n"
            "# feature");
    for (size_t k = 0; k < LEARN_NMODELS; k++) fprintf(fp, " %s", models[k].name);
    fprintf(fp, "\n");
    for (size_t f = 0; f < s->fs.F; f++) {
        fprintf(fp, "%s", s->fs.col[f]->name);
        for (size_t k = 0; k < LEARN_NMODELS; k++)
            fprintf(fp, " %.6f", rep->r[k].model.importance[f]);
        fprintf(fp, "\n");
    }
    return text_commit(&tmp, e);
}

/* LaTeX-safe copy of a column name (underscores escaped). */
static void tex_name(const char *in, char *out, size_t n)
{
    size_t o = 0;
    for (; *in && o + 3 < n; in++) {
        if (*in == '_') out[o++] = '\\';
        out[o++] = *in;
    }
    out[o] = '\0';
}

int learn_write_macros(const char *path, const learn_setup *s, const learn_data *d,
                       const learn_report *rep, err_t *e)
{
    FILE *fp;
    ofile_t tmp;
    ERR_TRY(text_open(path, &fp, &tmp, e));
    fprintf(fp, "%% dustrim-forest: numbers of the forest stage (docs/forest.md lists them)\n");
    if (d->synthetic[0]) fprintf(fp, "%% SYNTHETIC DATA: %s\n", d->synthetic);
    fprintf(fp, "\\newcommand{\\ForestSynthetic}{%d}\n", d->synthetic[0] ? 1 : 0);
    const learn_result *c = &rep->r[0];
    fprintf(fp, "\\newcommand{\\ForestRows}{%zu}\n", rep->n);
    fprintf(fp, "\\newcommand{\\ForestTrainRows}{%zu}\n", rep->n_train);
    fprintf(fp, "\\newcommand{\\ForestTestRows}{%zu}\n", rep->n_test);
    fprintf(fp, "\\newcommand{\\ForestBalancedRows}{%zu}\n", rep->n_balanced);
    fprintf(fp, "\\newcommand{\\ForestFolds}{%ld}\n", s->c.folds);
    fprintf(fp, "\\newcommand{\\ForestAccuracy}{%.1f}\n", c->accuracy * TO_PERCENT);
    fprintf(fp, "\\newcommand{\\ForestCVAccuracy}{%.1f}\n", c->cv.mean[c->cv.best] * TO_PERCENT);
    fprintf(fp, "\\newcommand{\\ForestCVAccuracySd}{%.1f}\n", c->cv.sd[c->cv.best] * TO_PERCENT);
    fprintf(fp, "\\newcommand{\\ForestLossAsLoss}{%ld}\n", c->confusion[0]);
    fprintf(fp, "\\newcommand{\\ForestLossAsGain}{%ld}\n", c->confusion[1]);
    fprintf(fp, "\\newcommand{\\ForestGainAsLoss}{%ld}\n", c->confusion[2]);
    fprintf(fp, "\\newcommand{\\ForestGainAsGain}{%ld}\n", c->confusion[3]);
    static const char *const stem[LEARN_NMODELS] = {"", "Gain", "Loss", "Thickness", "Porosity"};
    for (size_t k = 1; k < LEARN_NMODELS; k++) {
        const learn_result *r = &rep->r[k];
        const char *u;
        double sc = disp_scale(k, &u);
        const char *fmt = models[k].target_kind == TARGET_DPORO ? "%.4f" : "%.2f";
        char num[64];
        fprintf(fp, "\\newcommand{\\Forest%sRows}{%zu}\n", stem[k], r->n_train + r->n_test);
        fprintf(fp, "\\newcommand{\\Forest%sTestRows}{%zu}\n", stem[k], r->n_test);
        snprintf(num, sizeof num, fmt, r->reg.mae * sc);
        fprintf(fp, "\\newcommand{\\Forest%sMAE}{%s}\n", stem[k], num);
        snprintf(num, sizeof num, fmt, r->reg.rmse * sc);
        fprintf(fp, "\\newcommand{\\Forest%sRMSE}{%s}\n", stem[k], num);
        fprintf(fp, "\\newcommand{\\Forest%sRsq}{%.3f}\n", stem[k], r->reg.r2);
        snprintf(num, sizeof num, fmt, r->reg.max_abs_y * sc);
        fprintf(fp, "\\newcommand{\\Forest%sMax}{%s}\n", stem[k], num);
    }
    size_t top = 0;
    for (size_t f = 1; f < s->fs.F; f++)
        if (c->model.importance[f] > c->model.importance[top]) top = f;
    char tn[128];
    tex_name(s->fs.col[top]->name, tn, sizeof tn);
    fprintf(fp, "\\newcommand{\\ForestTopFeature}{%s}\n", tn);
    fprintf(fp, "\\newcommand{\\ForestTopImportance}{%.2f}\n", c->model.importance[top]);
    return text_commit(&tmp, e);
}

int learn_write_csv(const char *path, const learn_setup *s, const learn_data *d,
                    const learn_report *rep, err_t *e)
{
    FILE *fp;
    ofile_t tmp;
    ERR_TRY(text_open(path, &fp, &tmp, e));
    fprintf(fp, "# dustrim-forest export for the scikit-learn comparison\n");
    fprintf(fp, "# seed = %ld\n# criterion = %s\n# bootstrap = %d\n# folds = %ld\n", s->c.seed,
            s->c.criterion, s->c.bootstrap, s->c.folds);
    fprintf(fp, "# grid.n_trees = %s\n# grid.max_depth = %s\n# grid.min_leaf = %s\n"
            "# grid.max_features = %s\n", s->c.grid_n_trees, s->c.grid_max_depth,
            s->c.grid_min_leaf, s->c.grid_max_features);
    fprintf(fp, "index");
    for (size_t f = 0; f < d->F; f++) fprintf(fp, ",%s", s->fs.col[f]->name);
    fprintf(fp, ",dmass,dthickness,dporosity,is_test,fold,balanced\n");
    for (size_t i = 0; i < d->n; i++) {
        fprintf(fp, "%lld", (long long)d->index[i]);
        for (size_t f = 0; f < d->F; f++) fprintf(fp, ",%.17g", d->X[i * d->F + f]);
        fprintf(fp, ",%.17g,%.17g,%.17g,%d,%d,%d\n", d->dmass[i], d->dthick[i], d->dporo[i],
                rep->is_test[i], rep->fold[i], rep->balanced[i]);
    }
    return text_commit(&tmp, e);
}
