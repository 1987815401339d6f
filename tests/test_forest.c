/* forest: CART trees and random forests against known answers: a step
 * function recovered exactly, error falling with the number of trees, a
 * smooth function's R^2, separable classes, save/load, thread-count
 * independence, importances, and every error path. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "check.h"
#include "forest.h"
#include "h5io.h"
#include "rng.h"

static forest_params reg_params(long trees, long mtry, int boot)
{
    forest_params p = {FOREST_REGRESSOR, FOREST_SQUARED, trees, 0, 1, mtry, boot, 1};
    return p;
}

/* The step function of test 1: 1 below 0.3, 3 up to 0.7, -2 above. */
static double step(double x) { return x < 0.3 ? 1.0 : x < 0.7 ? 3.0 : -2.0; }

/* Smooth target of the regression test. */
static double smooth(const double *x) { return sin(3.0 * x[0]) + 0.5 * x[1] * x[1]; }

static double mse_vs(const forest_model *m, const double *X, const double *truth, size_t n)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        double d = forest_predict(m, X + i * m->n_features) - truth[i];
        s += d * d;
    }
    return s / (double)n;
}

static void set_meta(forest_model *m)
{
    snprintf(m->features, sizeof m->features, "a,b,c,d,e");
    snprintf(m->feature_units, sizeof m->feature_units, "m,m,1,1,J");
    snprintf(m->target, sizeof m->target, "y");
    snprintf(m->target_units, sizeof m->target_units, "kg");
}

static int write_model(const forest_model *m, const char *path, err_t *e)
{
    h5io_prov prov = {"test_forest", "0000000000000000", "", m->seed, ""};
    h5io_file f;
    ERR_TRY(h5io_create(&f, path, FOREST_SCHEMA, FOREST_SCHEMA_VERSION, &prov, e));
    int st = h5io_group(&f, "/models", "models", e);
    if (st == ERR_OK) st = forest_write(&f, m, e);
    if (st == ERR_OK) return h5io_commit(&f, e);
    h5io_abort(&f);
    return st;
}

static int same_files(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb) same = 0;
        if (ca == EOF || cb == EOF) break;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return same;
}

int main(void)
{
    err_t e = {0};
    gsl_rng *r = rng_stream(1, "test-forest", 0, &e);

    /* 1. A single unbootstrapped tree recovers a step function exactly:
     * two splits, five nodes, thresholds at the midpoints of the gaps. */
    {
        enum { N = 100 };
        double X[N], y[N];
        for (int i = 0; i < N; i++) {
            X[i] = (i + 0.5) / N;
            y[i] = step(X[i]);
        }
        forest_params p = reg_params(1, 0, 0);
        forest_model m;
        int st = forest_train(&m, "step", &p, X, y, N, 1, 3, &e);
        CHECK(st == ERR_OK, "step: trains (%s)", e.msg);
        CHECK(m.trees[0].n_nodes == 5, "step: 2 splits, 5 nodes (got %zu)", m.trees[0].n_nodes);
        int exact = 1;
        for (int i = 0; i < N; i++) exact &= forest_predict(&m, &X[i]) == y[i];
        double probe[] = {0.0, 0.2999, 0.31, 0.6949, 0.7051, 1.5, -3};
        for (size_t i = 0; i < sizeof probe / sizeof probe[0]; i++)
            exact &= forest_predict(&m, &probe[i]) == step(probe[i]);
        CHECK(exact, "step: every training point and probe predicted exactly");
        /* grid points 0.005, 0.015, ...: the gaps are (0.295, 0.305) and (0.695, 0.705) */
        double t0 = m.trees[0].threshold[0], t1 = -1;
        for (size_t i = 1; i < m.trees[0].n_nodes; i++)
            if (m.trees[0].feature[i] >= 0) t1 = m.trees[0].threshold[i];
        CHECK(fabs(fmin(t0, t1) - 0.3) < 1e-12 && fabs(fmax(t0, t1) - 0.7) < 1e-12,
              "step: thresholds at the gap midpoints 0.3 and 0.7 (got %.15g, %.15g)", t0, t1);
        CHECK(m.importance[0] == 1.0, "step: the only feature has importance 1");
        forest_free(&m);
    }

    /* 2. On noisy data a forest's test error falls with the number of trees. */
    enum { NT = 600, F2 = 5 };
    double *X = malloc(NT * F2 * sizeof *X), *y = malloc(NT * sizeof *y);
    double *Xt = malloc(NT * F2 * sizeof *Xt), *yt = malloc(NT * sizeof *yt);
    for (int i = 0; i < NT; i++) {
        for (int f = 0; f < F2; f++) {
            X[i * F2 + f] = gsl_rng_uniform(r);
            Xt[i * F2 + f] = gsl_rng_uniform(r);
        }
        y[i] = smooth(X + i * F2) + gsl_ran_gaussian(r, 0.3);
        yt[i] = smooth(Xt + i * F2);
    }
    {
        long sizes[] = {1, 10, 60};
        double mse[3];
        for (int k = 0; k < 3; k++) {
            forest_params p = reg_params(sizes[k], 2, 1);
            forest_model m;
            forest_train(&m, "noisy", &p, X, y, NT, F2, 11, &e);
            mse[k] = mse_vs(&m, Xt, yt, NT);
            forest_free(&m);
        }
        CHECK(mse[1] < 0.7 * mse[0] && mse[2] < mse[1],
              "noisy: test MSE falls with trees: 1 -> %.4f, 10 -> %.4f, 60 -> %.4f", mse[0],
              mse[1], mse[2]);
    }

    /* 3. A smooth function without noise: R^2 >= 0.98 on new points with
     * 1500 training rows (we state this bound; measured 0.99+). */
    {
        enum { NS = 1500 };
        double *Xs = malloc(NS * 2 * sizeof *Xs), *ys = malloc(NS * sizeof *ys);
        for (int i = 0; i < NS; i++) {
            Xs[2 * i] = gsl_rng_uniform(r);
            Xs[2 * i + 1] = gsl_rng_uniform(r);
            ys[i] = smooth(Xs + 2 * i);
        }
        forest_params p = reg_params(50, 0, 1);
        forest_model m;
        forest_train(&m, "smooth", &p, Xs, ys, NS, 2, 5, &e);
        double sse = 0, sst = 0, mean = 0;
        double xt[2 * 400], tt[400];
        for (int i = 0; i < 400; i++) {
            xt[2 * i] = gsl_rng_uniform(r);
            xt[2 * i + 1] = gsl_rng_uniform(r);
            tt[i] = smooth(xt + 2 * i);
            mean += tt[i] / 400;
        }
        for (int i = 0; i < 400; i++) {
            double d = forest_predict(&m, xt + 2 * i) - tt[i];
            sse += d * d;
            sst += (tt[i] - mean) * (tt[i] - mean);
        }
        CHECK(1 - sse / sst >= 0.98, "smooth: R^2 = %.4f >= 0.98", 1 - sse / sst);
        forest_free(&m);
        free(Xs);
        free(ys);
    }

    /* 4. Separable classes (x0 + x1 > 1 with a margin of 0.1, plus a noise
     * feature): 100 % on new points, with Gini and with entropy. */
    {
        enum { NC = 1500, F4 = 3 };
        double *Xc = malloc(NC * F4 * sizeof *Xc), *yc = malloc(NC * sizeof *yc);
        double *Xv = malloc(NC * F4 * sizeof *Xv), *yv = malloc(NC * sizeof *yv);
        for (int set = 0; set < 2; set++) {
            double *XX = set ? Xv : Xc, *yy = set ? yv : yc;
            for (int i = 0; i < NC; i++) {
                double a, b;
                do {
                    a = gsl_rng_uniform(r);
                    b = gsl_rng_uniform(r);
                } while (fabs(a + b - 1) < 0.1);
                XX[i * F4] = a;
                XX[i * F4 + 1] = b;
                XX[i * F4 + 2] = gsl_rng_uniform(r);
                yy[i] = a + b > 1;
            }
        }
        for (int crit = FOREST_GINI; crit <= FOREST_ENTROPY; crit++) {
            forest_params p = {FOREST_CLASSIFIER, crit, 50, 0, 1, 2, 1, 2};
            forest_model m;
            int st = forest_train(&m, "sep", &p, Xc, yc, NC, F4, 9, &e);
            int ok = 0;
            for (int i = 0; i < NC; i++) ok += forest_predict(&m, Xv + i * F4) == yv[i];
            CHECK(st == ERR_OK && ok == NC, "separable (%s): %d of %d new points right",
                  forest_criterion_name(crit), ok, NC);
            double pr[2];
            forest_predict_proba(&m, Xv, pr);
            CHECK(fabs(pr[0] + pr[1] - 1) < 1e-12, "class fractions sum to 1");
            CHECK(m.importance[2] < 0.1 && m.importance[0] > 0.3 && m.importance[1] > 0.3,
                  "importances: x0 %.3f, x1 %.3f, noise %.3f", m.importance[0], m.importance[1],
                  m.importance[2]);
            forest_free(&m);
        }
        free(Xc);
        free(yc);
        free(Xv);
        free(yv);
    }

    /* 5. Save / load round trip predicts identically (regressor and
     * classifier probabilities); 6. the same seed gives a byte-identical
     * file on 1 and 2 threads; another seed gives another model. */
    char dir[] = "/tmp/dustrim-test-forest-XXXXXX";
    CHECK(mkdtemp(dir) != NULL, "temporary folder");
    char p1[128], p2[128], p3[128], pc[128];
    snprintf(p1, sizeof p1, "%s/t1.h5", dir);
    snprintf(p2, sizeof p2, "%s/t2.h5", dir);
    snprintf(p3, sizeof p3, "%s/t3.h5", dir);
    snprintf(pc, sizeof pc, "%s/c.h5", dir);
    {
        forest_params p = reg_params(24, 2, 1);
        p.min_leaf = 2;
        forest_model m1, m2, m3, back;
        omp_set_num_threads(1);
        forest_train(&m1, "rt", &p, X, y, NT, F2, 42, &e);
        omp_set_num_threads(2);
        forest_train(&m2, "rt", &p, X, y, NT, F2, 42, &e);
        forest_train(&m3, "rt", &p, X, y, NT, F2, 43, &e);
        set_meta(&m1);
        set_meta(&m2);
        set_meta(&m3);
        int st = write_model(&m1, p1, &e);
        st |= write_model(&m2, p2, &e);
        st |= write_model(&m3, p3, &e);
        CHECK(st == ERR_OK, "models written (%s)", e.msg);
        CHECK(same_files(p1, p2), "same seed, 1 and 2 threads: byte-identical files");
        CHECK(!same_files(p1, p3), "another seed: another file");
        st = forest_load(p1, "rt", &back, &e);
        CHECK(st == ERR_OK, "load (%s)", e.msg);
        int same = back.p.n_trees == 24 && back.p.min_leaf == 2 && back.p.max_features == 2 &&
                   back.n_features == F2 && back.seed == 42 && !strcmp(back.target_units, "kg");
        for (int i = 0; i < NT; i++)
            same &= forest_predict(&back, Xt + i * F2) == forest_predict(&m1, Xt + i * F2);
        for (int f = 0; f < F2; f++) same &= back.importance[f] == m1.importance[f];
        CHECK(same, "round trip: parameters, importances and %d predictions identical", NT);
        /* The training domain: each feature's range over the rows, saved and
         * read back, and forest_outside flags a row beyond it by feature. */
        int dom = 1;
        for (int f = 0; f < F2; f++) {
            double lo = X[f], hi = X[f];
            for (int i = 1; i < NT; i++) lo = fmin(lo, X[i * F2 + f]), hi = fmax(hi, X[i * F2 + f]);
            dom &= back.x_min[f] == lo && back.x_max[f] == hi && m1.x_min[f] == lo;
        }
        CHECK(dom, "x_min / x_max: the training rows' range of every feature, after the round trip");
        double xo[F2];
        memcpy(xo, X, sizeof xo);
        CHECK(forest_outside(&back, xo) == 0, "a training row is inside the domain");
        xo[2] = back.x_max[2] + 1;
        xo[0] = back.x_min[0] - 1;
        CHECK(forest_outside(&back, xo) == ((1u << 2) | 1u), "beyond the range in features 0 and 2: "
              "bits 0 and 2 (got %#llx)", (unsigned long long)forest_outside(&back, xo));
        xo[1] = NAN;
        CHECK(forest_outside(&back, xo) & (1u << 1), "a NaN feature is outside");
        CHECK(forest_feature_index(&back, "d") == 3 && forest_feature_index(&back, "x") == -1 &&
              forest_feature_index(&back, "") == -1, "feature lookup by name");
        forest_free(&back);
        forest_free(&m1);
        forest_free(&m2);
        forest_free(&m3);
    }
    {
        double yc[NT];
        for (int i = 0; i < NT; i++) yc[i] = y[i] > 0.3; /* noisy classes: deep trees */
        forest_params p = {FOREST_CLASSIFIER, FOREST_ENTROPY, 10, 6, 3, 0, 1, 2};
        forest_model m, back;
        forest_train(&m, "cls", &p, X, yc, NT, F2, 1, &e);
        write_model(&m, pc, &e);
        int st = forest_load(pc, "cls", &back, &e);
        int same = st == ERR_OK && back.p.task == FOREST_CLASSIFIER &&
                   back.p.criterion == FOREST_ENTROPY && back.p.max_depth == 6;
        for (int i = 0; i < NT && same; i++) {
            double a[2], b[2];
            forest_predict_proba(&m, Xt + i * F2, a);
            forest_predict_proba(&back, Xt + i * F2, b);
            same &= a[0] == b[0] && a[1] == b[1];
        }
        CHECK(same, "classifier round trip: identical class fractions");
        long deepest = 0;
        for (long t = 0; t < m.p.n_trees; t++) {
            /* depth of every node by a walk: children come after parents */
            const forest_tree *tr = &m.trees[t];
            long *depth = calloc(tr->n_nodes, sizeof *depth);
            for (size_t i = 0; i < tr->n_nodes; i++)
                if (tr->feature[i] >= 0) {
                    depth[tr->left[i]] = depth[i] + 1;
                    depth[tr->right[i]] = depth[i] + 1;
                }
            for (size_t i = 0; i < tr->n_nodes; i++)
                if (depth[i] > deepest) deepest = depth[i];
            free(depth);
        }
        CHECK(deepest == 6, "max_depth 6 reached and respected (deepest leaf %ld)", deepest);
        forest_free(&back);
        forest_free(&m);
    }
    /* min_leaf: no leaf holds fewer (bootstrap-weighted) rows; checked via
     * an unbootstrapped tree where leaf sizes are exact. */
    {
        forest_params p = reg_params(1, 0, 0);
        p.min_leaf = 25;
        forest_model m;
        forest_train(&m, "leaf", &p, X, y, NT, F2, 1, &e);
        const forest_tree *tr = &m.trees[0];
        int *cnt = calloc(tr->n_nodes, sizeof *cnt);
        for (int i = 0; i < NT; i++) {
            int32_t k = 0;
            while (tr->feature[k] >= 0)
                k = X[i * F2 + tr->feature[k]] <= tr->threshold[k] ? tr->left[k] : tr->right[k];
            cnt[k]++;
        }
        int ok = 1;
        for (size_t i = 0; i < tr->n_nodes; i++)
            if (tr->feature[i] < 0) ok &= cnt[i] >= 25;
        CHECK(ok && tr->n_nodes > 1, "min_leaf 25: every leaf holds >= 25 rows (%zu nodes)",
              tr->n_nodes);
        free(cnt);
        forest_free(&m);
    }

    /* 7. Error paths. */
    {
        forest_model m;
        forest_params p = reg_params(5, 0, 1);
        err_clear(&e);
        CHECK(forest_train(&m, "x", &p, X, y, 0, F2, 1, &e) == ERR_INPUT &&
              strstr(e.msg, "no training rows"), "empty data: %s", e.msg);
        double one[NT];
        for (int i = 0; i < NT; i++) one[i] = 1;
        forest_params pc2 = {FOREST_CLASSIFIER, FOREST_GINI, 5, 0, 1, 0, 1, 2};
        err_clear(&e);
        CHECK(forest_train(&m, "x", &pc2, X, one, NT, F2, 1, &e) == ERR_INPUT &&
              strstr(e.msg, "single class"), "single class: %s", e.msg);
        one[3] = 2;
        err_clear(&e);
        CHECK(forest_train(&m, "x", &pc2, X, one, NT, F2, 1, &e) == ERR_INPUT &&
              strstr(e.msg, "outside 0..1"), "class out of range: %s", e.msg);
        double bad = X[7];
        X[7] = NAN;
        err_clear(&e);
        CHECK(forest_train(&m, "x", &p, X, y, NT, F2, 1, &e) == ERR_INPUT &&
              strstr(e.msg, "not finite"), "NaN feature: %s", e.msg);
        X[7] = bad;
        struct { forest_params p; const char *want; } bp[] = {
            {{FOREST_REGRESSOR, FOREST_SQUARED, 0, 0, 1, 0, 1, 1}, "n_trees"},
            {{FOREST_REGRESSOR, FOREST_SQUARED, 5, -1, 1, 0, 1, 1}, "max_depth"},
            {{FOREST_REGRESSOR, FOREST_SQUARED, 5, 0, 0, 0, 1, 1}, "min_leaf"},
            {{FOREST_REGRESSOR, FOREST_SQUARED, 5, 0, 1, 6, 1, 1}, "max_features"},
            {{FOREST_REGRESSOR, FOREST_GINI, 5, 0, 1, 0, 1, 1}, "criterion"},
            {{FOREST_CLASSIFIER, FOREST_SQUARED, 5, 0, 1, 0, 1, 2}, "criterion"},
            {{FOREST_CLASSIFIER, FOREST_GINI, 5, 0, 1, 0, 1, 1}, "n_classes"},
        };
        for (size_t i = 0; i < sizeof bp / sizeof bp[0]; i++) {
            err_clear(&e);
            CHECK(forest_train(&m, "x", &bp[i].p, X, y, NT, F2, 1, &e) == ERR_INPUT &&
                  strstr(e.msg, bp[i].want), "bad parameter %s: %s", bp[i].want, e.msg);
        }
        err_clear(&e);
        CHECK(forest_load("/nonexistent/forest.h5", "rt", &m, &e) == ERR_INPUT &&
              strstr(e.msg, "cannot read"), "missing file: %s", e.msg);
        err_clear(&e);
        CHECK(forest_load(p1, "nope", &m, &e) == ERR_INPUT && strstr(e.msg, "no model 'nope'"),
              "missing model: %s", e.msg);
        /* a foreign dustrim file */
        char pf[128];
        snprintf(pf, sizeof pf, "%s/foreign.h5", dir);
        h5io_prov prov = {"test", "0000000000000000", "", 1, ""};
        h5io_file f;
        h5io_create(&f, pf, "dustrim-piles", 1, &prov, &e);
        h5io_commit(&f, &e);
        err_clear(&e);
        CHECK(forest_load(pf, "rt", &m, &e) == ERR_INPUT && strstr(e.msg, "'dustrim-piles'"),
              "foreign file: %s", e.msg);
        /* a damaged model: a child pointing back to the root */
        forest_params p1p = reg_params(1, 0, 0);
        forest_model dm;
        double xs[4] = {0, 1, 2, 3}, ys[4] = {0, 0, 1, 1};
        forest_train(&dm, "bad", &p1p, xs, ys, 4, 1, 1, &e);
        dm.trees[0].left[0] = 0;
        char pd[128];
        snprintf(pd, sizeof pd, "%s/damaged.h5", dir);
        write_model(&dm, pd, &e);
        err_clear(&e);
        CHECK(forest_load(pd, "bad", &m, &e) == ERR_INPUT && strstr(e.msg, "invalid links"),
              "damaged tree: %s", e.msg);
        forest_free(&dm);
        unlink(pf);
        unlink(pd);
    }
    unlink(p1);
    unlink(p2);
    unlink(p3);
    unlink(pc);
    rmdir(dir);
    free(X);
    free(y);
    free(Xt);
    free(yt);
    gsl_rng_free(r);
    CHECK_DONE();
}
