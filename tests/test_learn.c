/* learn: the forest stage's protocol: metrics against hand-computed values,
 * split / balance / folds, grid search picking the known-best setting, the
 * data set from collision records, config parsing, a whole run on a small
 * synthetic campaign, and the error paths. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_rng.h>

#include "check.h"
#include "lcurve.h"
#include "learn.h"
#include "rng.h"

#define DEFAULT_FEATURES \
    "porosity0,thickness0,mass0,proj_kind,r_sigma,proj_mass,proj_count,speed,angle,ke"

/* A small campaign with a learnable rule: gain below 1e-10 J of KE. */
static void fake_records(record_t *rows, size_t n, gsl_rng *r)
{
    for (size_t i = 0; i < n; i++) {
        record_t *o = &rows[i];
        memset(o, 0, sizeof *o);
        o->index = (int64_t)i;
        o->stratum = -1;  /* an unstratified draw: weight 1 in every population */
        o->w_log = o->w_uniform = 1;
        o->pile_count = 500; /* the reader checks it (record_check) */
        o->porosity0 = 0.73 + 0.25 * gsl_rng_uniform(r);
        o->thickness0 = 10e-6 + 108e-6 * gsl_rng_uniform(r);
        o->mass0 = 1e-10 * gsl_rng_uniform(r);
        o->proj_kind = (int64_t)gsl_rng_uniform_int(r, 4);
        o->r_sigma = 1e-6 * (1 + 50 * gsl_rng_uniform(r));
        o->proj_count = 1 + (int64_t)gsl_rng_uniform_int(r, 100);
        o->proj_mass = 1e-15 * (double)o->proj_count;
        o->speed = pow(10, -2 + 4 * gsl_rng_uniform(r));
        o->angle = 0.5 * gsl_rng_uniform(r);
        o->ke = 0.5 * o->proj_mass * o->speed * o->speed;
        int gain = o->ke < 1e-13;
        o->dmass = gain ? 0.8 * o->proj_mass : -0.1 * o->mass0 * log10(o->ke / 1e-13);
        o->thickness1 = o->thickness0 * (1 - 0.01 * log10(1 + o->ke / 1e-14));
        o->porosity1 = o->porosity0 - 0.01 * (o->ke > 1e-12);
        o->mass1 = o->mass0 + o->dmass;
        o->status = i % 17 == 5; /* a few failed collisions */
    }
}

static const char *tmp_path(const char *dir, const char *name)
{
    static char buf[4][256];
    static int k = 0;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", dir, name);
    return buf[k];
}

int main(void)
{
    err_t e = {0};
    gsl_rng *r = rng_stream(3, "test-learn", 0, &e);

    /* 1. Metrics against hand-computed values. */
    {
        double y[] = {1, 2, 3, 4}, yh[] = {1, 3, 2, 6};
        learn_reg_metrics m;
        CHECK(learn_regression_metrics(y, yh, 4, &m, &e) == ERR_OK, "regression metrics");
        CHECK_CLOSE(m.mae, 1.0, 1e-15, 0, "MAE (0+1+1+2)/4");
        CHECK_CLOSE(m.rmse, sqrt(1.5), 1e-15, 0, "RMSE sqrt((0+1+1+4)/4)");
        CHECK_CLOSE(m.r2, -0.2, 1e-14, 0, "R^2 = 1 - 6/5");
        CHECK(m.max_abs_y == 4 && m.max_abs_err == 2, "largest change 4, largest error 2");
        double c[] = {5, 5}, ch[] = {5, 5};
        learn_regression_metrics(c, ch, 2, &m, &e);
        CHECK(m.r2 == 1.0, "R^2 of a perfect fit to a constant is 1");
        double yc[] = {0, 1, 1, 0, 1}, pc[] = {0, 1, 0, 0, 0};
        CHECK_CLOSE(learn_accuracy(yc, pc, 5), 0.6, 1e-15, 0, "accuracy 3/5");
        long cm[4];
        learn_confusion(yc, pc, 5, 2, cm);
        CHECK(cm[0] == 2 && cm[1] == 0 && cm[2] == 2 && cm[3] == 1,
              "confusion [[2,0],[2,1]] (got [[%ld,%ld],[%ld,%ld]])", cm[0], cm[1], cm[2], cm[3]);
        err_clear(&e);
        CHECK(learn_regression_metrics(y, yh, 0, &m, &e) == ERR_INPUT, "metrics of no rows: %s",
              e.msg);
    }

    /* 2. Split, balance, folds. */
    {
        unsigned char t1[100], t2[100], t3[100];
        learn_split(100, 0.2, 7, t1, &e);
        learn_split(100, 0.2, 7, t2, &e);
        learn_split(100, 0.2, 8, t3, &e);
        int n1 = 0;
        for (int i = 0; i < 100; i++) n1 += t1[i];
        CHECK(n1 == 20, "80/20 split of 100 rows: 20 test rows (got %d)", n1);
        CHECK(!memcmp(t1, t2, 100) && memcmp(t1, t3, 100), "split fixed by the seed");
        err_clear(&e);
        CHECK(learn_split(3, 0.1, 7, t1, &e) == ERR_INPUT, "too few rows to split: %s", e.msg);

        size_t idx[100], out[100], nout = 0;
        int cls[100];
        for (int i = 0; i < 100; i++) {
            idx[i] = 1000 + 2 * (size_t)i;
            cls[i] = i % 10 >= 3; /* 30 loss, 70 gain */
        }
        CHECK(learn_balance(idx, cls, 100, 5, out, &nout, &e) == ERR_OK && nout == 60,
              "undersampling 30/70 keeps 60 rows (got %zu)", nout);
        int n0 = 0, sorted = 1, all0 = 1;
        for (size_t i = 0; i < nout; i++) {
            size_t pos = (out[i] - 1000) / 2;
            n0 += cls[pos] == 0;
            if (i > 0 && out[i] <= out[i - 1]) sorted = 0;
        }
        for (int i = 0; i < 100; i++)
            if (cls[i] == 0) {
                int found = 0;
                for (size_t j = 0; j < nout; j++) found |= out[j] == idx[i];
                all0 &= found;
            }
        CHECK(n0 == 30 && sorted && all0, "30 of each class, every minority row kept, in order");
        for (int i = 0; i < 100; i++) cls[i] = 1;
        err_clear(&e);
        CHECK(learn_balance(idx, cls, 100, 5, out, &nout, &e) == ERR_INPUT &&
              strstr(e.msg, "single class"), "balancing a single class: %s", e.msg);

        int fold[23], size[5] = {0};
        learn_folds(23, 5, 1, fold, &e);
        for (int i = 0; i < 23; i++) size[fold[i]]++;
        CHECK(size[0] == 5 && size[1] == 5 && size[2] == 5 && size[3] == 4 && size[4] == 4,
              "23 rows in 5 folds: 5,5,5,4,4");
        err_clear(&e);
        CHECK(learn_folds(3, 5, 1, fold, &e) == ERR_INPUT, "more folds than rows: %s", e.msg);
    }

    /* 3. Grid search picks the known-best setting.  A four-level staircase
     * needs depth 2: depth 1 cannot fit it, depth 4 fits it no better (a tie,
     * won by the earlier setting); min_leaf 150 of 400 rows cannot either. */
    {
        enum { N = 400 };
        double X[N], y[N];
        int fold[N];
        for (int i = 0; i < N; i++) {
            X[i] = gsl_rng_uniform(r);
            y[i] = floor(4 * X[i]);
        }
        learn_folds(N, 4, 1, fold, &e);
        learn_grid g = {{{1}, 1}, {{1, 2, 4}, 3}, {{150, 1}, 2}, {{0}, 1}};
        forest_params base = {FOREST_REGRESSOR, FOREST_SQUARED, 1, 0, 1, 0, 0, 1};
        learn_cv cv;
        int st = learn_grid_search(&g, &base, X, y, N, 1, fold, 4, 1, "grid", &cv, &e);
        CHECK(st == ERR_OK && cv.n_settings == 6, "grid of 6 settings (%s)", e.msg);
        const forest_params *b = &cv.set[cv.best];
        CHECK(b->max_depth == 2 && b->min_leaf == 1,
              "best: depth 2, leaf 1 (got depth %ld, leaf %ld)", b->max_depth, b->min_leaf);
        CHECK(cv.mean[1] < cv.mean[cv.best] - 0.05 && cv.mean[0] < cv.mean[cv.best],
              "depth 1 scores worse: %.4g vs %.4g", cv.mean[1], cv.mean[cv.best]);
        CHECK(cv.mean[5] == cv.mean[cv.best], "depth 4 ties with depth 2 (%.4g)", cv.mean[5]);
        /* classifier: separable by x > 0.5; min_leaf 300 of 400 forbids the split */
        for (int i = 0; i < N; i++) y[i] = X[i] > 0.5;
        learn_grid gc = {{{5}, 1}, {{0}, 1}, {{300, 2}, 2}, {{0}, 1}};
        forest_params bc = {FOREST_CLASSIFIER, FOREST_GINI, 1, 0, 1, 0, 1, 2};
        st = learn_grid_search(&gc, &bc, X, y, N, 1, fold, 4, 1, "gridc", &cv, &e);
        CHECK(st == ERR_OK && cv.best == 1 && cv.mean[1] > 0.97 && cv.mean[0] < 0.7,
              "classifier grid: picks min_leaf 2 (accuracy %.3f vs %.3f), sd %.3g", cv.mean[1],
              cv.mean[0], cv.sd[1]);
    }

    /* 4. Config: feature lists, grid lists, setup. */
    {
        learn_featset fs;
        CHECK(learn_parse_features(DEFAULT_FEATURES, &fs, &e) == ERR_OK && fs.F == 10 &&
              !strcmp(fs.col[9]->name, "ke"), "the paper's ten features");
        const char *bad[][2] = {{"porosity0,dmass", "'dmass' is not an input column"},
                                {"speed, speed", "'speed' appears twice"},
                                {"nonsense", "'nonsense' is not an input column"},
                                /* an empty entry was dropped by strtok; now refused */
                                {"", "empty entry in the comma list"},
                                {"porosity0,,ke", "empty entry in the comma list"}};
        for (size_t i = 0; i < 5; i++) {
            err_clear(&e);
            CHECK(learn_parse_features(bad[i][0], &fs, &e) == ERR_INPUT &&
                  strstr(e.msg, bad[i][1]), "features '%s': %s", bad[i][0], e.msg);
        }
        learn_list l;
        CHECK(learn_parse_list("0, 12,3", 0, 20, &l, &e) == ERR_OK && l.n == 3 && l.v[1] == 12,
              "list '0, 12,3'");
        const char *badl[][2] = {{"1,x", "not a comma list"}, {"1,,2", "empty entry"},
                                 {"50", "outside the allowed range"}, {"2,2", "appears twice"},
                                 {"", "empty entry"}};
        for (size_t i = 0; i < 5; i++) {
            err_clear(&e);
            CHECK(learn_parse_list(badl[i][0], 0, 20, &l, &e) == ERR_INPUT &&
                  strstr(e.msg, badl[i][1]), "list '%s': %s", badl[i][0], e.msg);
        }
        learn_conf c;
        conf_defaults(&learn_schema, &c, &e);
        learn_setup s;
        CHECK(learn_setup_make(&c, "x.conf", &s, &e) == ERR_OK && s.fs.F == 10 && s.balance == 1,
              "defaults make a setup");
        conf_set(&learn_schema, &c, "grid.max_features=3,11", &e);
        err_clear(&e);
        CHECK(learn_setup_make(&c, "x.conf", &s, &e) == ERR_INPUT &&
              strstr(e.msg, "x.conf: grid.max_features: 11 is outside"),
              "max_features above the feature count: %s", e.msg);
        conf_defaults(&learn_schema, &c, &e);
        conf_set(&learn_schema, &c, "features=speed,angle", &e);
        conf_set(&learn_schema, &c, "grid.max_features=3", &e);
        err_clear(&e);
        CHECK(learn_setup_make(&c, "x.conf", &s, &e) == ERR_INPUT &&
              strstr(e.msg, "grid.max_features: 3 is outside the allowed range [0, 2]"),
              "max_features checked against the chosen features: %s", e.msg);
        err_clear(&e);
        CHECK(conf_set(&learn_schema, &c, "balance.method=oversample", &e) == ERR_INPUT,
              "unknown balance method: %s", e.msg);
    }

    /* 5. Records to data set; the feature vector of one record. */
    enum { NR = 500 };
    record_t *rows = calloc(NR, sizeof *rows);
    fake_records(rows, NR, r);
    learn_featset fs;
    learn_parse_features(DEFAULT_FEATURES, &fs, &e);
    learn_data d;
    {
        int st = learn_data_from_records(rows, NR, &fs, &d, &e);
        size_t want = 0;
        for (int i = 0; i < NR; i++) want += rows[i].status == 0;
        CHECK(st == ERR_OK && d.n == want && d.n_read == NR && d.F == 10,
              "status != 0 rows dropped: %zu of %d kept", d.n, NR);
        CHECK(d.X[0 * 10 + 9] == rows[0].ke && d.dthick[0] == rows[0].thickness1 - rows[0].thickness0,
              "features and targets in place");
        record_t bad[2];
        memcpy(bad, rows, sizeof bad);
        bad[0].status = bad[1].status = 3;
        learn_data d2;
        err_clear(&e);
        CHECK(learn_data_from_records(bad, 2, &fs, &d2, &e) == ERR_INPUT &&
              strstr(e.msg, "no collision with status 0"), "all rows failed: %s", e.msg);
        bad[0].status = 0;
        bad[0].speed = NAN;
        err_clear(&e);
        CHECK(learn_data_from_records(bad, 2, &fs, &d2, &e) == ERR_INPUT &&
              strstr(e.msg, "speed is not finite"), "NaN feature: %s", e.msg);
        err_clear(&e);
        CHECK(learn_data_from_records(rows, 0, &fs, &d2, &e) == ERR_INPUT, "empty data: %s",
              e.msg);
    }

    /* 6. A whole run on the small campaign. */
    char dir[] = "/tmp/dustrim-test-learn-XXXXXX";
    mkdtemp(dir);
    {
        learn_conf c;
        conf_defaults(&learn_schema, &c, &e);
        conf_set(&learn_schema, &c, "grid.n_trees=20", &e);
        conf_set(&learn_schema, &c, "grid.max_depth=0", &e);
        conf_set(&learn_schema, &c, "grid.min_leaf=1,3", &e);
        conf_set(&learn_schema, &c, "grid.max_features=0", &e);
        conf_set(&learn_schema, &c, "grid.folds=3", &e);
        learn_setup s;
        learn_setup_make(&c, "test", &s, &e);
        learn_report rep;
        err_clear(&e);
        int st = learn_run(&s, &d, &rep, &e);
        CHECK(st == ERR_OK, "learn_run (%s)", e.msg);
        size_t ntr0 = 0, ntr1 = 0;
        for (size_t i = 0; i < d.n; i++)
            if (!rep.is_test[i]) *(d.dmass[i] > 0 ? &ntr1 : &ntr0) += 1;
        size_t nmin = ntr0 < ntr1 ? ntr0 : ntr1;
        CHECK(rep.n_train + rep.n_test == d.n && rep.n_test == (size_t)llround(0.2 * d.n),
              "80/20: %zu train, %zu test", rep.n_train, rep.n_test);
        CHECK(rep.n_balanced == 2 * nmin && rep.r[0].n_train == rep.n_balanced,
              "classifier trains on 2 x %zu balanced rows", nmin);
        CHECK(rep.r[1].n_train == ntr1 && rep.r[2].n_train == ntr0 &&
              rep.r[3].n_train == rep.n_train, "per-class regressors train on their class");
        CHECK(rep.r[0].accuracy > 0.9, "classifier accuracy %.3f > 0.9 on a sharp rule",
              rep.r[0].accuracy);
        CHECK(rep.r[1].reg.r2 > 0.8 && rep.r[3].reg.r2 > 0.8, "gain R^2 %.3f, thickness R^2 %.3f",
              rep.r[1].reg.r2, rep.r[3].reg.r2);
        long tot = 0;
        for (int q = 0; q < 4; q++) tot += rep.r[0].confusion[q];
        CHECK(tot == (long)rep.n_test, "confusion matrix counts every test row");
        int folds_ok = 1;
        for (size_t i = 0; i < d.n; i++)
            folds_ok &= rep.is_test[i] ? rep.fold[i] == -1 : (rep.fold[i] >= 0 && rep.fold[i] < 3);
        CHECK(folds_ok, "folds on training rows only");
        /* outputs */
        h5io_prov prov = {"test_learn", "0000000000000000", "", 1, ""};
        const char *ph = tmp_path(dir, "forest.h5"), *pm = tmp_path(dir, "m.dat"),
                   *px = tmp_path(dir, "m.tex");
        st = learn_write_h5(ph, &s, &d, &rep, &prov, &e);
        st |= learn_write_metrics(pm, &s, &d, &rep, &e);
        st |= learn_write_macros(px, &s, &d, &rep, &e);
        CHECK(st == ERR_OK, "outputs written (%s)", e.msg);
        forest_model m;
        st = forest_load(ph, "dmass_gain", &m, &e);
        CHECK(st == ERR_OK && !strcmp(m.target_units, "kg") && m.n_features == 10,
              "dmass_gain loads back (%s)", e.msg);
        double x[10];
        CHECK(learn_x_from_record(&m, &rows[0], x, &e) == ERR_OK && x[0] == rows[0].porosity0 &&
              x[9] == rows[0].ke, "feature vector of a record in the model's order");
        /* the loaded model predicts what the trained one did */
        CHECK(forest_predict(&m, x) == forest_predict(&rep.r[1].model, x),
              "loaded model predicts as trained");
        forest_free(&m);
        FILE *f = fopen(px, "r");
        char line[256];
        int acc = 0;
        while (f && fgets(line, sizeof line, f)) {
            char want[64];
            snprintf(want, sizeof want, "\\newcommand{\\ForestAccuracy}{%.1f}",
                     100 * rep.r[0].accuracy);
            acc |= strstr(line, want) != NULL;
        }
        if (f) fclose(f);
        CHECK(acc, "macros hold \\ForestAccuracy");
        f = fopen(px, "r");
        int real = 0;
        while (f && fgets(line, sizeof line, f)) real |= strstr(line, "ForestSynthetic}{0}") != NULL;
        if (f) fclose(f);
        CHECK(real, "records without a synthetic label: \\ForestSynthetic is 0");
        CHECK(access(tmp_path(dir, "m.dat.tmp"), F_OK) != 0, "no temporary file left");

        /* The learning curve on the sharp rule: accuracy rises with the
         * training rows and ends near the full model's; removing KE, the
         * rule's only feature besides speed and mass, costs accuracy; the
         * curve is reproducible and written out. */
        lcurve_result lc, lc2;
        CHECK(lcurve_run(&s, &d, &rep, &lc, &e) == ERR_OK && lc.n == 6, "learning curve (%s)",
              e.msg);
        CHECK(lc.pt[0].pct == 10 && lc.pt[5].pct == 100 && lc.pt[5].n_rows == rep.n_train &&
                  lc.pt[0].n_rows < lc.pt[1].n_rows,
              "sizes 10 .. 100 %% of the %zu training rows", rep.n_train);
        CHECK(lc.pt[5].acc_mean > lc.pt[0].acc_mean && lc.pt[5].acc_mean > 0.85,
              "accuracy %.3f at 10 %% -> %.3f at 100 %%", lc.pt[0].acc_mean, lc.pt[5].acc_mean);
        CHECK(isfinite(lc.a) && lc.a > 0.85 && lc.a <= 1.1 && lc.b > 0,
              "fit a - b / sqrt(n): a %.3f, b %.3f", lc.a, lc.b);
        int diag = lc.acc_unbalanced >= 0 && lc.acc_unbalanced <= 1;
        for (size_t k = 0; k < s.fs.F; k++) diag &= lc.acc_without[k] >= 0 && lc.acc_without[k] <= 1;
        CHECK(diag && lc.acc_without[0] > 0.85,
              "diagnostics: unbalanced %.3f; without porosity0 (not in the rule) still %.3f",
              lc.acc_unbalanced, lc.acc_without[0]);
        CHECK(lcurve_run(&s, &d, &rep, &lc2, &e) == ERR_OK &&
                  memcmp(&lc, &lc2, sizeof lc) == 0, "the curve twice: bit for bit");
        CHECK(lcurve_write_table(tmp_path(dir, "l.dat"), &s, &lc, &e) == ERR_OK &&
                  lcurve_write_macros(tmp_path(dir, "l.tex"), &s, &lc, &e) == ERR_OK &&
                  access(tmp_path(dir, "l.dat.tmp"), F_OK) != 0,
              "table and macros written, no temporary left");
        learn_report_free(&rep);

        /* errors: too few rows for a model; a folder that does not exist */
        conf_set(&learn_schema, &c, "data.min_rows=100000", &e);
        learn_setup_make(&c, "test", &s, &e);
        err_clear(&e);
        CHECK(learn_run(&s, &d, &rep, &e) == ERR_INPUT && strstr(e.msg, "data.min_rows"),
              "too few rows: %s", e.msg);
        /* single class: every row a gain */
        learn_data one = d;
        double *dm = malloc(d.n * sizeof *dm);
        for (size_t i = 0; i < d.n; i++) dm[i] = 1e-15;
        one.dmass = dm;
        conf_set(&learn_schema, &c, "data.min_rows=2", &e);
        learn_setup_make(&c, "test", &s, &e);
        err_clear(&e);
        CHECK(learn_run(&s, &one, &rep, &e) == ERR_INPUT && strstr(e.msg, "single class"),
              "single class: %s", e.msg);
        free(dm);
    }

    /* 7. Reading outcomes files: missing, foreign, the right one. */
    {
        learn_data d3;
        char hash[17];
        err_clear(&e);
        CHECK(learn_read_outcomes("/nonexistent/outcomes.h5", &fs, &d3, hash, &e) == ERR_INPUT &&
              strstr(e.msg, "cannot read"), "missing outcomes: %s", e.msg);
        h5io_prov prov = {"test", "0123456789abcdef", "", 1, ""};
        h5io_file f;
        const char *pf = tmp_path(dir, "foreign.h5"), *po = tmp_path(dir, "outcomes.h5");
        h5io_create(&f, pf, "dustrim-shard", 1, &prov, &e);
        record_write(&f, rows, NR, &e);
        h5io_commit(&f, &e);
        err_clear(&e);
        CHECK(learn_read_outcomes(pf, &fs, &d3, hash, &e) == ERR_INPUT &&
              strstr(e.msg, "holds a 'dustrim-shard' file"), "foreign file: %s", e.msg);
        h5io_create(&f, po, "dustrim-outcomes", 1, &prov, &e);
        record_write(&f, rows, NR, &e);
        h5io_commit(&f, &e);
        err_clear(&e);
        int st = learn_read_outcomes(po, &fs, &d3, hash, &e);
        CHECK(st == ERR_OK && d3.n == d.n && !strcmp(hash, "0123456789abcdef"),
              "outcomes file read, its config hash kept (%s)", e.msg);
        if (st == ERR_OK) learn_data_free(&d3);
        unlink(pf);
        unlink(po);
    }
    unlink(tmp_path(dir, "forest.h5"));
    unlink(tmp_path(dir, "m.dat"));
    unlink(tmp_path(dir, "m.tex"));
    rmdir(dir);
    learn_data_free(&d);
    free(rows);
    gsl_rng_free(r);
    CHECK_DONE();
}
