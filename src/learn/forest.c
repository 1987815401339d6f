/* forest: CART trees and random forests (see forest.h for the method). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "forest.h"
#include "rng.h"

/* ------------------------------------------------------------------ names */

static const char *const criterion_names[] = {"gini", "entropy", "squared_error"};
static const char *const task_names[] = {"classifier", "regressor"};

const char *forest_criterion_name(int c)
{
    return (c >= 0 && c <= FOREST_SQUARED) ? criterion_names[c] : "unknown";
}

int forest_criterion_parse(const char *s)
{
    for (int c = 0; c <= FOREST_SQUARED; c++)
        if (strcmp(s, criterion_names[c]) == 0) return c;
    return -1;
}

const char *forest_task_name(int t)
{
    return (t == FOREST_CLASSIFIER || t == FOREST_REGRESSOR) ? task_names[t] : "unknown";
}

/* ------------------------------------------------------------ life cycle */

void forest_init(forest_model *m) { memset(m, 0, sizeof *m); }

static void tree_free(forest_tree *t)
{
    free(t->feature);
    free(t->threshold);
    free(t->left);
    free(t->right);
    free(t->value);
    memset(t, 0, sizeof *t);
}

void forest_free(forest_model *m)
{
    if (m->trees)
        for (long t = 0; t < m->p.n_trees; t++) tree_free(&m->trees[t]);
    free(m->trees);
    free(m->importance);
    free(m->x_min);
    free(m->x_max);
    forest_init(m);
}

uint64_t forest_outside(const forest_model *m, const double *x)
{
    uint64_t out = 0;
    for (size_t k = 0; k < m->n_features; k++)
        if (!(x[k] >= m->x_min[k] && x[k] <= m->x_max[k])) out |= 1ULL << (k < 63 ? k : 63);
    return out;
}

int forest_check_params(const forest_params *p, size_t F, err_t *e)
{
    if (p->task != FOREST_CLASSIFIER && p->task != FOREST_REGRESSOR)
        return err_set(e, ERR_INPUT, "task: unknown task code %d", p->task);
    if (p->task == FOREST_CLASSIFIER && p->criterion != FOREST_GINI &&
        p->criterion != FOREST_ENTROPY)
        return err_set(e, ERR_INPUT, "criterion: a classifier takes gini or entropy, not %s",
                       forest_criterion_name(p->criterion));
    if (p->task == FOREST_REGRESSOR && p->criterion != FOREST_SQUARED)
        return err_set(e, ERR_INPUT, "criterion: a regressor takes squared_error, not %s",
                       forest_criterion_name(p->criterion));
    if (p->n_trees < 1) return err_set(e, ERR_INPUT, "n_trees: %ld, need >= 1", p->n_trees);
    if (p->max_depth < 0)
        return err_set(e, ERR_INPUT, "max_depth: %ld, need >= 0 (0 = unlimited)", p->max_depth);
    if (p->min_leaf < 1) return err_set(e, ERR_INPUT, "min_leaf: %ld, need >= 1", p->min_leaf);
    if (p->max_features < 0 || (size_t)p->max_features > F)
        return err_set(e, ERR_INPUT, "max_features: %ld, need 0 (all) .. %zu", p->max_features, F);
    if (p->task == FOREST_CLASSIFIER && (p->n_classes < 2 || p->n_classes > FOREST_MAX_CLASSES))
        return err_set(e, ERR_INPUT, "n_classes: %ld, need 2 .. %d", p->n_classes,
                       FOREST_MAX_CLASSES);
    if (F == 0 || F > INT32_MAX) return err_set(e, ERR_INPUT, "no features");
    return ERR_OK;
}

/* --------------------------------------------------------------- training */

typedef struct {
    double v;
    int32_t r;
} keyed;

static int keyed_cmp(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    if (x->v < y->v) return -1;
    if (x->v > y->v) return 1;
    return (x->r > y->r) - (x->r < y->r);
}

/* Read-only data shared by the trees of one forest. */
typedef struct {
    const forest_params *p;
    size_t n, F, K;        /* rows, features, outputs per node */
    const double *Xc;      /* F x n column-major copy of X */
    const double *y;       /* n targets */
    const int32_t *sorted; /* F x n: rows in increasing order of each feature */
    double center;         /* mean target (regression), subtracted in the split scores */
    uint64_t seed;
    const char *stage;     /* "forest-<name>" */
} fit_ctx;

typedef struct {
    size_t a, b;     /* slot range in every order */
    long depth;      /* 0 at the root */
    int32_t parent;  /* node index, -1 for the root */
    int is_left;
} pending;

/* One slot in a feature's sorted order: the feature value and the target
 * travel with the slot, so the split scan reads memory sequentially. */
typedef struct {
    double x;   /* feature value (feature units) */
    double y;   /* centred target (regressor) or class index (classifier) */
    int32_t s;  /* slot id */
} slotval;

/* Per-tree workspace. */
typedef struct {
    size_t ns;              /* slots (bootstrap draws) */
    int32_t *slot_row;      /* ns: row of each slot */
    slotval *order;         /* F x ns: slots sorted by feature, node ranges contiguous */
    slotval *tmp;           /* ns */
    unsigned char *goes_left; /* ns */
    int32_t *perm;          /* F: feature draw order */
    pending *stack;
    size_t cap;             /* node capacity of t */
    forest_tree *t;
    double *imp;            /* F importance sums of this tree */
} tree_ws;

static int tree_add_node(tree_ws *w, size_t K, err_t *e)
{
    forest_tree *t = w->t;
    if (t->n_nodes == w->cap) {
        /* doubling growth from a small first block (any size works) */
        size_t cap = w->cap ? 2 * w->cap : 64;
        int32_t *f = realloc(t->feature, cap * sizeof *f);
        if (f) t->feature = f;
        double *th = realloc(t->threshold, cap * sizeof *th);
        if (th) t->threshold = th;
        int32_t *l = realloc(t->left, cap * sizeof *l);
        if (l) t->left = l;
        int32_t *r = realloc(t->right, cap * sizeof *r);
        if (r) t->right = r;
        double *v = realloc(t->value, cap * K * sizeof *v);
        if (v) t->value = v;
        if (!f || !th || !l || !r || !v)
            return err_set(e, ERR_RUNTIME, "out of memory growing a tree (%zu nodes)", cap);
        w->cap = cap;
    }
    size_t i = t->n_nodes++;
    t->feature[i] = -1;
    t->threshold[i] = 0;
    t->left[i] = -1;
    t->right[i] = -1;
    return ERR_OK;
}

/* n * ln n, 0 for n = 0 (entropy proxies). */
static double nlogn(double n) { return n > 0 ? n * log(n) : 0.0; }

/* Best split of node [a, b) over the features drawn; returns 1 when one was
 * found (feature *bf, last left position *bi, proxy score *bs). */
static int find_split(const fit_ctx *c, tree_ws *w, gsl_rng *rng, size_t a, size_t b,
                      const double *ct, double st, int32_t *bf, size_t *bi, double *bs)
{
    const forest_params *p = c->p;
    const size_t F = c->F, K = c->K, nt = b - a;
    const size_t minl = (size_t)p->min_leaf;
    const long mtry = p->max_features > 0 ? p->max_features : (long)F;
    int found = 0;
    double best = -INFINITY;
    long tried = 0;
    for (size_t j = 0; j < F && tried < mtry; j++) {
        /* Partial Fisher-Yates: feature j of this node's random order. */
        size_t k = j + gsl_rng_uniform_int(rng, F - j);
        int32_t sw = w->perm[j];
        w->perm[j] = w->perm[k];
        w->perm[k] = sw;
        const int32_t f = w->perm[j];
        const slotval *ord = w->order + (size_t)f * w->ns;
        if (ord[a].x == ord[b - 1].x) continue; /* constant in this node */
        tried++;
        if (p->task == FOREST_REGRESSOR) {
            double sl = 0;
            for (size_t i = a; i + 1 < b; i++) {
                sl += ord[i].y;
                size_t nl = i - a + 1, nr = nt - nl;
                if (nr < minl) break;
                if (nl < minl || ord[i].x == ord[i + 1].x) continue;
                double sr = st - sl;
                double score = sl * sl / (double)nl + sr * sr / (double)nr;
                if (score > best) {
                    best = score;
                    *bf = f;
                    *bi = i;
                    found = 1;
                }
            }
        } else {
            double cl[FOREST_MAX_CLASSES] = {0};
            for (size_t i = a; i + 1 < b; i++) {
                cl[(int)ord[i].y] += 1;
                size_t nl = i - a + 1, nr = nt - nl;
                if (nr < minl) break;
                if (nl < minl || ord[i].x == ord[i + 1].x) continue;
                double score = 0;
                if (p->criterion == FOREST_GINI) {
                    double ql = 0, qr = 0;
                    for (size_t q = 0; q < K; q++) {
                        double r = ct[q] - cl[q];
                        ql += cl[q] * cl[q];
                        qr += r * r;
                    }
                    score = ql / (double)nl + qr / (double)nr;
                } else {
                    /* -(nl H_l + nr H_r) with n H = n ln n - sum c ln c. */
                    double hl = nlogn((double)nl), hr = nlogn((double)nr);
                    for (size_t q = 0; q < K; q++) {
                        hl -= nlogn(cl[q]);
                        hr -= nlogn(ct[q] - cl[q]);
                    }
                    score = -(hl + hr);
                }
                if (score > best) {
                    best = score;
                    *bf = f;
                    *bi = i;
                    found = 1;
                }
            }
        }
    }
    *bs = best;
    return found;
}

static int forest_fit_tree(const fit_ctx *c, long tree, forest_tree *out, double *imp, err_t *e)
{
    const forest_params *p = c->p;
    const size_t n = c->n, F = c->F, K = c->K;
    int st = ERR_OK;
    tree_ws w;
    memset(&w, 0, sizeof w);
    memset(out, 0, sizeof *out);
    w.t = out;
    w.imp = imp;
    gsl_rng *rng = rng_stream(c->seed, c->stage, (uint64_t)tree, e);
    int32_t *count = calloc(n, sizeof *count), *first = malloc(n * sizeof *first);
    if (rng == NULL || count == NULL || first == NULL) {
        st = rng ? err_set(e, ERR_RUNTIME, "out of memory (bootstrap counts)") : e->code;
        goto done;
    }
    if (p->bootstrap)
        for (size_t i = 0; i < n; i++) count[gsl_rng_uniform_int(rng, n)]++;
    else
        for (size_t i = 0; i < n; i++) count[i] = 1;
    w.ns = n;
    w.slot_row = malloc(n * sizeof *w.slot_row);
    w.order = malloc(F * n * sizeof *w.order);
    w.tmp = malloc(n * sizeof *w.tmp);
    w.goes_left = malloc(n);
    w.perm = malloc(F * sizeof *w.perm);
    w.stack = malloc((n + 2) * sizeof *w.stack);
    if (!w.slot_row || !w.order || !w.tmp || !w.goes_left || !w.perm ||
        !w.stack) {
        st = err_set(e, ERR_RUNTIME, "out of memory (tree workspace, %zu rows)", n);
        goto done;
    }
    /* Slots in row order; each feature's slot order from the forest's sort. */
    size_t s = 0;
    for (size_t r = 0; r < n; r++) {
        first[r] = (int32_t)s;
        for (int32_t k = 0; k < count[r]; k++, s++) w.slot_row[s] = (int32_t)r;
    }
    for (size_t f = 0; f < F; f++) {
        slotval *ord = w.order + f * n;
        const int32_t *srt = c->sorted + f * n;
        const double *xf = c->Xc + f * n;
        size_t o = 0;
        for (size_t i = 0; i < n; i++) {
            int32_t r = srt[i];
            double yv = p->task == FOREST_CLASSIFIER ? c->y[r] : c->y[r] - c->center;
            for (int32_t k = 0; k < count[r]; k++) ord[o++] = (slotval){xf[r], yv, first[r] + k};
        }
    }
    for (size_t f = 0; f < F; f++) w.perm[f] = (int32_t)f;

    size_t top = 0;
    w.stack[top++] = (pending){0, n, 0, -1, 0};
    while (top > 0) {
        pending nd = w.stack[--top];
        ERR_TRY_GOTO(st, tree_add_node(&w, K, e), done);
        int32_t id = (int32_t)(out->n_nodes - 1);
        if (nd.parent >= 0) {
            if (nd.is_left) out->left[nd.parent] = id;
            else out->right[nd.parent] = id;
        }
        /* Node statistics over its slots (order of feature 0). */
        const slotval *ord0 = w.order;
        const size_t nt = nd.b - nd.a;
        double ct[FOREST_MAX_CLASSES] = {0}, sum = 0, sc = 0, ymin = INFINITY, ymax = -INFINITY;
        for (size_t i = nd.a; i < nd.b; i++) {
            double yv = c->y[w.slot_row[ord0[i].s]];
            if (p->task == FOREST_CLASSIFIER) {
                ct[(int)ord0[i].y] += 1;
            } else {
                sum += yv;
                sc += ord0[i].y;
            }
            if (yv < ymin) ymin = yv;
            if (yv > ymax) ymax = yv;
        }
        double *val = out->value + (size_t)id * K;
        if (p->task == FOREST_CLASSIFIER)
            for (size_t q = 0; q < K; q++) val[q] = ct[q] / (double)nt;
        else
            val[0] = sum / (double)nt;
        int leaf = ymin == ymax || nt < 2 * (size_t)p->min_leaf ||
                   (p->max_depth > 0 && nd.depth >= p->max_depth);
        int32_t bf = -1;
        size_t bi = 0;
        double bs = 0;
        if (!leaf && !find_split(c, &w, rng, nd.a, nd.b, ct, sc, &bf, &bi, &bs)) leaf = 1;
        if (leaf) continue;
        /* Impurity decrease (in units of rows x impurity) for the importances. */
        double parent = 0;
        if (p->task == FOREST_REGRESSOR) {
            parent = sc * sc / (double)nt;
            imp[bf] += bs - parent;
        } else if (p->criterion == FOREST_GINI) {
            for (size_t q = 0; q < K; q++) parent += ct[q] * ct[q];
            imp[bf] += bs - parent / (double)nt;
        } else {
            parent = nlogn((double)nt);
            for (size_t q = 0; q < K; q++) parent -= nlogn(ct[q]);
            imp[bf] += parent + bs;
        }
        const slotval *ordf = w.order + (size_t)bf * n;
        double xl = ordf[bi].x, xr = ordf[bi + 1].x;
        double thr = xl / 2.0 + xr / 2.0;
        if (thr >= xr || !isfinite(thr)) thr = xl;
        out->feature[id] = bf;
        out->threshold[id] = thr;
        for (size_t i = nd.a; i < nd.b; i++) w.goes_left[ordf[i].s] = i <= bi;
        /* Stable partition of every other feature's order. */
        for (size_t g = 0; g < F; g++) {
            if ((int32_t)g == bf) continue;
            slotval *og = w.order + g * n;
            size_t l = nd.a, r = 0;
            for (size_t i = nd.a; i < nd.b; i++) {
                if (w.goes_left[og[i].s]) og[l++] = og[i];
                else w.tmp[r++] = og[i];
            }
            memcpy(og + l, w.tmp, r * sizeof *og);
        }
        size_t mid = bi + 1;
        w.stack[top++] = (pending){mid, nd.b, nd.depth + 1, id, 0};
        w.stack[top++] = (pending){nd.a, mid, nd.depth + 1, id, 1};
    }
done:
    if (rng) gsl_rng_free(rng);
    free(count);
    free(first);
    free(w.slot_row);
    free(w.order);
    free(w.tmp);
    free(w.goes_left);
    free(w.perm);
    free(w.stack);
    if (st) tree_free(out);
    return st;
}

int forest_train(forest_model *m, const char *name, const forest_params *p, const double *X,
                 const double *y, size_t n, size_t F, uint64_t seed, err_t *e)
{
    forest_init(m);
    ERR_TRY(forest_check_params(p, F, e));
    if (n == 0) return err_set(e, ERR_INPUT, "model %s: no training rows", name);
    if (n > INT32_MAX) return err_set(e, ERR_INPUT, "model %s: too many rows (%zu)", name, n);
    if (strlen(name) >= FOREST_NAME_MAX)
        return err_set(e, ERR_INPUT, "model name '%s' longer than %d characters", name,
                       FOREST_NAME_MAX - 1);
    size_t seen[FOREST_MAX_CLASSES] = {0};
    double ysum = 0;
    for (size_t i = 0; i < n; i++) {
        for (size_t f = 0; f < F; f++)
            if (!isfinite(X[i * F + f]))
                return err_set(e, ERR_INPUT, "model %s: row %zu feature %zu is not finite", name,
                               i, f);
        if (!isfinite(y[i]))
            return err_set(e, ERR_INPUT, "model %s: target of row %zu is not finite", name, i);
        if (p->task == FOREST_CLASSIFIER) {
            if (y[i] < 0 || y[i] >= (double)p->n_classes || y[i] != floor(y[i]))
                return err_set(e, ERR_INPUT, "model %s: row %zu: class %g outside 0..%ld", name,
                               i, y[i], p->n_classes - 1);
            seen[(size_t)y[i]]++;
        }
        ysum += y[i];
    }
    if (p->task == FOREST_CLASSIFIER) {
        int classes = 0;
        for (long q = 0; q < p->n_classes; q++) classes += seen[q] > 0;
        if (classes < 2)
            return err_set(e, ERR_INPUT, "model %s: the training rows hold a single class", name);
    }
    snprintf(m->name, sizeof m->name, "%s", name);
    m->p = *p;
    if (p->task == FOREST_REGRESSOR) m->p.n_classes = 1;
    m->n_features = F;
    m->n_out = p->task == FOREST_CLASSIFIER ? (size_t)p->n_classes : 1;
    m->seed = seed;
    m->n_train = n;
    /* The training domain: where the model has seen data (forest_outside). */
    m->x_min = malloc(F * sizeof *m->x_min);
    m->x_max = malloc(F * sizeof *m->x_max);
    if (!m->x_min || !m->x_max) return err_set(e, ERR_RUNTIME, "out of memory for model %s", name);
    for (size_t k = 0; k < F; k++) {
        m->x_min[k] = m->x_max[k] = X[k];
        for (size_t i = 1; i < n; i++) {
            m->x_min[k] = fmin(m->x_min[k], X[i * F + k]);
            m->x_max[k] = fmax(m->x_max[k], X[i * F + k]);
        }
    }

    int st = ERR_OK;
    const long T = p->n_trees;
    double *Xc = malloc(F * n * sizeof *Xc);
    int32_t *sorted = malloc(F * n * sizeof *sorted);
    keyed *kv = malloc(n * sizeof *kv);
    double *imp = calloc((size_t)T * F, sizeof *imp);
    int *tst = calloc((size_t)T, sizeof *tst);
    err_t *terr = calloc((size_t)T, sizeof *terr);
    m->trees = calloc((size_t)T, sizeof *m->trees);
    m->importance = calloc(F, sizeof *m->importance);
    if (!Xc || !sorted || !kv || !imp || !tst || !terr || !m->trees || !m->importance) {
        st = err_set(e, ERR_RUNTIME, "out of memory training %s (%zu rows)", name, n);
        goto done;
    }
    for (size_t f = 0; f < F; f++) {
        for (size_t i = 0; i < n; i++) {
            Xc[f * n + i] = X[i * F + f];
            kv[i] = (keyed){X[i * F + f], (int32_t)i};
        }
        qsort(kv, n, sizeof *kv, keyed_cmp);
        for (size_t i = 0; i < n; i++) sorted[f * n + i] = kv[i].r;
    }
    char stage[FOREST_NAME_MAX + 16];
    snprintf(stage, sizeof stage, "forest-%s", name);
    fit_ctx c = {&m->p, n, F, m->n_out, Xc, y, sorted,
                 p->task == FOREST_REGRESSOR ? ysum / (double)n : 0.0, seed, stage};
#pragma omp parallel for schedule(dynamic, 1)
    for (long t = 0; t < T; t++)
        tst[t] = forest_fit_tree(&c, t, &m->trees[t], imp + (size_t)t * F, &terr[t]);
    for (long t = 0; t < T; t++)
        if (tst[t]) {
            *e = terr[t];
            st = tst[t];
            goto done;
        }
    /* Importances: each tree's decreases normalised to 1, averaged in tree
     * order, normalised again. */
    for (long t = 0; t < T; t++) {
        double tot = 0;
        for (size_t f = 0; f < F; f++) tot += imp[(size_t)t * F + f];
        if (tot > 0)
            for (size_t f = 0; f < F; f++) m->importance[f] += imp[(size_t)t * F + f] / tot;
    }
    double tot = 0;
    for (size_t f = 0; f < F; f++) tot += m->importance[f];
    if (tot > 0)
        for (size_t f = 0; f < F; f++) m->importance[f] /= tot;
done:
    free(Xc);
    free(sorted);
    free(kv);
    free(imp);
    free(tst);
    free(terr);
    if (st) forest_free(m);
    return st;
}

/* ------------------------------------------------------------- prediction */

static const double *tree_leaf(const forest_tree *t, const double *x, size_t K)
{
    int32_t i = 0;
    while (t->feature[i] >= 0) i = x[t->feature[i]] <= t->threshold[i] ? t->left[i] : t->right[i];
    return t->value + (size_t)i * K;
}

void forest_predict_proba(const forest_model *m, const double *x, double *proba)
{
    const size_t K = m->n_out;
    for (size_t q = 0; q < K; q++) proba[q] = 0;
    for (long t = 0; t < m->p.n_trees; t++) {
        const double *v = tree_leaf(&m->trees[t], x, K);
        for (size_t q = 0; q < K; q++) proba[q] += v[q];
    }
    for (size_t q = 0; q < K; q++) proba[q] /= (double)m->p.n_trees;
}

double forest_predict(const forest_model *m, const double *x)
{
    double pr[FOREST_MAX_CLASSES];
    forest_predict_proba(m, x, pr);
    if (m->p.task == FOREST_REGRESSOR) return pr[0];
    size_t best = 0;
    for (size_t q = 1; q < m->n_out; q++)
        if (pr[q] > pr[best]) best = q;
    return (double)best;
}

void forest_predict_many(const forest_model *m, const double *X, size_t n, double *out)
{
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) out[i] = forest_predict(m, X + i * m->n_features);
}

int forest_feature_index(const forest_model *m, const char *name)
{
    const char *p = m->features;
    size_t len = strlen(name);
    for (int i = 0; *p; i++) {
        const char *end = strchr(p, ',');
        size_t l = end ? (size_t)(end - p) : strlen(p);
        if (l == len && strncmp(p, name, len) == 0) return i;
        if (!end) break;
        p = end + 1;
    }
    return -1;
}

/* -------------------------------------------------------------------- I/O */

int forest_write(h5io_file *f, const forest_model *m, err_t *e)
{
    char g[FOREST_NAME_MAX + 16], path[FOREST_NAME_MAX + 64];
    snprintf(g, sizeof g, "/models/%s", m->name);
    ERR_TRY(h5io_group(f, g, m->description[0] ? m->description : "a random forest", e));
    ERR_TRY(h5io_attr_str(f, g, "task", forest_task_name(m->p.task), e));
    ERR_TRY(h5io_attr_str(f, g, "criterion", forest_criterion_name(m->p.criterion), e));
    ERR_TRY(h5io_attr_i64(f, g, "n_trees", m->p.n_trees, e));
    ERR_TRY(h5io_attr_i64(f, g, "max_depth", m->p.max_depth, e));
    ERR_TRY(h5io_attr_i64(f, g, "min_leaf", m->p.min_leaf, e));
    ERR_TRY(h5io_attr_i64(f, g, "max_features", m->p.max_features, e));
    ERR_TRY(h5io_attr_i64(f, g, "bootstrap", m->p.bootstrap, e));
    ERR_TRY(h5io_attr_i64(f, g, "n_classes", m->p.n_classes, e));
    ERR_TRY(h5io_attr_i64(f, g, "n_features", (int64_t)m->n_features, e));
    ERR_TRY(h5io_attr_i64(f, g, "n_out", (int64_t)m->n_out, e));
    ERR_TRY(h5io_attr_i64(f, g, "n_train", (int64_t)m->n_train, e));
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)m->seed);
    ERR_TRY(h5io_attr_str(f, g, "seed", seed, e));
    ERR_TRY(h5io_attr_str(f, g, "features", m->features, e));
    ERR_TRY(h5io_attr_str(f, g, "feature_units", m->feature_units, e));
    ERR_TRY(h5io_attr_str(f, g, "target", m->target, e));
    ERR_TRY(h5io_attr_str(f, g, "target_units", m->target_units, e));

    const size_t T = (size_t)m->p.n_trees, K = m->n_out;
    size_t N = 0;
    for (size_t t = 0; t < T; t++) N += m->trees[t].n_nodes;
    int64_t *off = malloc(T * sizeof *off), *cnt = malloc(T * sizeof *cnt);
    int32_t *feat = malloc((N ? N : 1) * sizeof *feat), *lft = malloc((N ? N : 1) * sizeof *lft),
            *rgt = malloc((N ? N : 1) * sizeof *rgt);
    double *thr = malloc((N ? N : 1) * sizeof *thr), *val = malloc((N ? N : 1) * K * sizeof *val);
    int st = ERR_OK;
    if (!off || !cnt || !feat || !lft || !rgt || !thr || !val) {
        st = err_set(e, ERR_RUNTIME, "out of memory writing model %s", m->name);
        goto done;
    }
    size_t o = 0;
    for (size_t t = 0; t < T; t++) {
        const forest_tree *tr = &m->trees[t];
        off[t] = (int64_t)o;
        cnt[t] = (int64_t)tr->n_nodes;
        memcpy(feat + o, tr->feature, tr->n_nodes * sizeof *feat);
        memcpy(lft + o, tr->left, tr->n_nodes * sizeof *lft);
        memcpy(rgt + o, tr->right, tr->n_nodes * sizeof *rgt);
        memcpy(thr + o, tr->threshold, tr->n_nodes * sizeof *thr);
        memcpy(val + o * K, tr->value, tr->n_nodes * K * sizeof *val);
        o += tr->n_nodes;
    }
    size_t d1[1] = {T}, dn[1] = {N}, dv[2] = {N, K}, df[1] = {m->n_features};
    const char *vunits = m->p.task == FOREST_CLASSIFIER ? "1" : m->target_units;
    snprintf(path, sizeof path, "%s/tree_offset", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_I64, 1, d1, off, "1", "first node row of each tree", e), done);
    snprintf(path, sizeof path, "%s/tree_count", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_I64, 1, d1, cnt, "1", "nodes of each tree", e), done);
    snprintf(path, sizeof path, "%s/feature", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_I32, 1, dn, feat, "1",
                                "split feature (column of the features attribute), -1 for a leaf", e),
                 done);
    snprintf(path, sizeof path, "%s/threshold", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_F64, 1, dn, thr, "units of the split feature",
                                "go to the left child when x[feature] <= threshold (units in the "
                                "feature_units attribute); 0 for a leaf", e),
                 done);
    snprintf(path, sizeof path, "%s/left", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_I32, 1, dn, lft, "1",
                                "left child, node index within the tree, -1 for a leaf", e), done);
    snprintf(path, sizeof path, "%s/right", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_I32, 1, dn, rgt, "1",
                                "right child, node index within the tree, -1 for a leaf", e), done);
    snprintf(path, sizeof path, "%s/value", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_F64, 2, dv, val, vunits,
                                m->p.task == FOREST_CLASSIFIER
                                    ? "fraction of the node's training rows in each class"
                                    : "mean target of the node's training rows", e),
                 done);
    snprintf(path, sizeof path, "%s/importance", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_F64, 1, df, m->importance, "1",
                                "mean impurity decrease per feature, normalised to sum 1", e),
                 done);
    snprintf(path, sizeof path, "%s/x_min", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_F64, 1, df, m->x_min, "feature_units",
                                "smallest value of each feature over the training rows", e),
                 done);
    snprintf(path, sizeof path, "%s/x_max", g);
    ERR_TRY_GOTO(st, h5io_write(f, path, H5IO_F64, 1, df, m->x_max, "feature_units",
                                "largest value of each feature over the training rows", e),
                 done);
done:
    free(off);
    free(cnt);
    free(feat);
    free(lft);
    free(rgt);
    free(thr);
    free(val);
    return st;
}

static int read_i64(h5io_file *f, const char *g, const char *name, int64_t lo, int64_t hi,
                    int64_t *v, err_t *e)
{
    ERR_TRY(h5io_get_attr_i64(f, g, name, v, e));
    if (*v < lo || *v > hi)
        return err_set(e, ERR_INPUT, "%s: %s: attribute %s = %lld outside %lld..%lld", f->path, g,
                       name, (long long)*v, (long long)lo, (long long)hi);
    return ERR_OK;
}

int forest_read(h5io_file *f, const char *name, forest_model *m, err_t *e)
{
    forest_init(m);
    char g[FOREST_NAME_MAX + 16], path[FOREST_NAME_MAX + 64], buf[64];
    if (strlen(name) >= FOREST_NAME_MAX)
        return err_set(e, ERR_INPUT, "model name '%s' too long", name);
    snprintf(g, sizeof g, "/models/%s", name);
    if (!h5io_exists(f, g)) return err_set(e, ERR_INPUT, "%s: no model '%s'", f->path, name);
    snprintf(m->name, sizeof m->name, "%s", name);
    int64_t v;
    ERR_TRY(h5io_get_attr_str(f, g, "task", buf, sizeof buf, e));
    m->p.task = strcmp(buf, "classifier") == 0 ? FOREST_CLASSIFIER
                : strcmp(buf, "regressor") == 0 ? FOREST_REGRESSOR : -1;
    if (m->p.task < 0) return err_set(e, ERR_INPUT, "%s: %s: unknown task '%s'", f->path, g, buf);
    ERR_TRY(h5io_get_attr_str(f, g, "criterion", buf, sizeof buf, e));
    m->p.criterion = forest_criterion_parse(buf);
    if (m->p.criterion < 0)
        return err_set(e, ERR_INPUT, "%s: %s: unknown criterion '%s'", f->path, g, buf);
    ERR_TRY(read_i64(f, g, "n_trees", 1, INT32_MAX, &v, e));
    m->p.n_trees = (long)v;
    ERR_TRY(read_i64(f, g, "max_depth", 0, INT32_MAX, &v, e));
    m->p.max_depth = (long)v;
    ERR_TRY(read_i64(f, g, "min_leaf", 1, INT32_MAX, &v, e));
    m->p.min_leaf = (long)v;
    ERR_TRY(read_i64(f, g, "bootstrap", 0, 1, &v, e));
    m->p.bootstrap = (int)v;
    ERR_TRY(read_i64(f, g, "n_classes", 1, FOREST_MAX_CLASSES, &v, e));
    m->p.n_classes = (long)v;
    ERR_TRY(read_i64(f, g, "n_features", 1, INT32_MAX, &v, e));
    m->n_features = (size_t)v;
    ERR_TRY(read_i64(f, g, "max_features", 0, (int64_t)m->n_features, &v, e));
    m->p.max_features = (long)v;
    ERR_TRY(read_i64(f, g, "n_out", 1, FOREST_MAX_CLASSES, &v, e));
    m->n_out = (size_t)v;
    if (m->n_out != (m->p.task == FOREST_CLASSIFIER ? (size_t)m->p.n_classes : 1))
        return err_set(e, ERR_INPUT, "%s: %s: n_out %zu does not fit the task", f->path, g,
                       m->n_out);
    ERR_TRY(read_i64(f, g, "n_train", 0, INT64_MAX, &v, e));
    m->n_train = (size_t)v;
    ERR_TRY(h5io_get_attr_str(f, g, "seed", buf, sizeof buf, e));
    m->seed = strtoull(buf, NULL, 10);
    ERR_TRY(h5io_get_attr_str(f, g, "features", m->features, sizeof m->features, e));
    ERR_TRY(h5io_get_attr_str(f, g, "feature_units", m->feature_units, sizeof m->feature_units, e));
    ERR_TRY(h5io_get_attr_str(f, g, "target", m->target, sizeof m->target, e));
    ERR_TRY(h5io_get_attr_str(f, g, "target_units", m->target_units, sizeof m->target_units, e));
    ERR_TRY(h5io_get_attr_str(f, g, "description", m->description, sizeof m->description, e));

    const size_t T = (size_t)m->p.n_trees, K = m->n_out;
    int64_t *off = NULL, *cnt = NULL;
    int32_t *feat = NULL, *lft = NULL, *rgt = NULL;
    double *thr = NULL, *val = NULL, *imp = NULL;
    size_t d[2], N = 0;
    int st = ERR_OK;
#define RD(nm, type, rank, ptr, units)                                                   \
    do {                                                                                 \
        snprintf(path, sizeof path, "%s/%s", g, nm);                                     \
        ERR_TRY_GOTO(st, h5io_read(f, path, type, rank, d, (void **)&(ptr), units, e), done); \
    } while (0)
#define NEED(cond, ...)                                                          \
    do {                                                                         \
        if (!(cond)) {                                                           \
            st = err_set(e, ERR_INPUT, __VA_ARGS__);                             \
            goto done;                                                           \
        }                                                                        \
    } while (0)
    RD("tree_offset", H5IO_I64, 1, off, "1");
    NEED(d[0] == T, "%s: %s/tree_offset: %zu rows, %zu trees", f->path, g, d[0], T);
    RD("tree_count", H5IO_I64, 1, cnt, "1");
    NEED(d[0] == T, "%s: %s/tree_count: %zu rows, %zu trees", f->path, g, d[0], T);
    RD("feature", H5IO_I32, 1, feat, "1");
    N = d[0];
    RD("threshold", H5IO_F64, 1, thr, NULL);
    NEED(d[0] == N, "%s: %s: threshold rows differ from feature", f->path, g);
    RD("left", H5IO_I32, 1, lft, "1");
    NEED(d[0] == N, "%s: %s: left rows differ from feature", f->path, g);
    RD("right", H5IO_I32, 1, rgt, "1");
    NEED(d[0] == N, "%s: %s: right rows differ from feature", f->path, g);
    RD("value", H5IO_F64, 2, val, NULL);
    NEED(d[0] == N && d[1] == K, "%s: %s: value is not %zu x %zu", f->path, g, N, K);
    RD("importance", H5IO_F64, 1, imp, "1");
    NEED(d[0] == m->n_features, "%s: %s: importance has %zu rows", f->path, g, d[0]);
    RD("x_min", H5IO_F64, 1, m->x_min, "feature_units");
    NEED(d[0] == m->n_features, "%s: %s: x_min has %zu rows", f->path, g, d[0]);
    RD("x_max", H5IO_F64, 1, m->x_max, "feature_units");
    NEED(d[0] == m->n_features, "%s: %s: x_max has %zu rows", f->path, g, d[0]);
    /* Values (issue 16): every number a prediction or the domain check uses
     * is finite, and each feature's range is ordered. */
    for (size_t q = 0; q < N; q++) {
        NEED(feat[q] < 0 || isfinite(thr[q]), "%s: %s/threshold row %zu: %g is not a finite number",
             f->path, g, q, thr[q]);
        for (size_t c = 0; c < K; c++)
            NEED(isfinite(val[q * K + c]), "%s: %s/value row %zu: %g is not a finite number",
                 f->path, g, q, val[q * K + c]);
    }
    for (size_t q = 0; q < m->n_features; q++) {
        NEED(isfinite(imp[q]), "%s: %s/importance row %zu: %g is not a finite number", f->path, g,
             q, imp[q]);
        NEED(isfinite(m->x_min[q]) && isfinite(m->x_max[q]) && m->x_min[q] <= m->x_max[q],
             "%s: %s/x_min, x_max row %zu: [%g, %g] is not a finite range", f->path, g, q,
             m->x_min[q], m->x_max[q]);
    }
    m->trees = calloc(T, sizeof *m->trees);
    NEED(m->trees != NULL, "out of memory reading %s", name);
    m->importance = imp;
    imp = NULL;
    for (size_t t = 0; t < T; t++) {
        size_t o = (size_t)off[t], c = (size_t)cnt[t];
        NEED(off[t] >= 0 && cnt[t] >= 1 && o + c <= N, "%s: %s: tree %zu rows outside the table",
             f->path, g, t);
        forest_tree *tr = &m->trees[t];
        tr->n_nodes = c;
        tr->feature = malloc(c * sizeof *tr->feature);
        tr->left = malloc(c * sizeof *tr->left);
        tr->right = malloc(c * sizeof *tr->right);
        tr->threshold = malloc(c * sizeof *tr->threshold);
        tr->value = malloc(c * K * sizeof *tr->value);
        NEED(tr->feature && tr->left && tr->right && tr->threshold && tr->value,
             "out of memory reading %s", name);
        memcpy(tr->feature, feat + o, c * sizeof *feat);
        memcpy(tr->left, lft + o, c * sizeof *lft);
        memcpy(tr->right, rgt + o, c * sizeof *rgt);
        memcpy(tr->threshold, thr + o, c * sizeof *thr);
        memcpy(tr->value, val + o * K, c * K * sizeof *val);
        /* Children come after their parent (preorder), so no walk can loop. */
        for (size_t i = 0; i < c; i++) {
            int32_t fi = tr->feature[i], l = tr->left[i], r = tr->right[i];
            int ok = fi < 0 ? (fi == -1 && l == -1 && r == -1)
                            : ((size_t)fi < m->n_features && l > (int32_t)i && r > (int32_t)i &&
                               (size_t)l < c && (size_t)r < c);
            NEED(ok, "%s: %s: tree %zu node %zu has invalid links", f->path, g, t, i);
        }
    }
#undef RD
#undef NEED
done:
    free(off);
    free(cnt);
    free(feat);
    free(lft);
    free(rgt);
    free(thr);
    free(val);
    free(imp);
    if (st) forest_free(m);
    return st;
}

int forest_load(const char *path, const char *name, forest_model *m, err_t *e)
{
    h5io_file f;
    forest_init(m);
    ERR_TRY(h5io_open(&f, path, FOREST_SCHEMA, FOREST_SCHEMA_VERSION, e));
    int st = forest_read(&f, name, m, e);
    h5io_close(&f);
    return st;
}
