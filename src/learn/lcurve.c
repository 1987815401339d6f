#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "lcurve.h"
#include "ofile.h"
#include "rng.h"
#include "texnum.h"

#define LCURVE_STREAM "forest-learning"
#define LCURVE_PER_SIZE 1000 /* stream index 1000 q + r: room for 1000 repeats per size */

/* The training matrix of rows idx[0..n) with feature drop (-1: none) left
 * out, into X (n x F') and the targets y. */
static size_t lcurve_gather(const learn_data *d, const size_t *idx, size_t n, long drop,
                            int target_class, double *X, double *y)
{
    size_t F = d->F, G = drop >= 0 ? F - 1 : F;
    for (size_t i = 0; i < n; i++) {
        size_t c = 0;
        for (size_t f = 0; f < F; f++)
            if ((long)f != drop) X[i * G + c++] = d->X[idx[i] * F + f];
        y[i] = target_class ? (d->dmass[idx[i]] > 0) : d->dmass[idx[i]];
    }
    return G;
}

/* Train on rows tr (n), score on rows te (nt): accuracy for the classifier,
 * MAE for a regressor; NaN when a side is too small or the classes are not
 * both present. */
static double lcurve_score(const learn_data *d, const forest_params *fp, const size_t *tr,
                           size_t n, const size_t *te, size_t nt, long drop, int cls,
                           uint64_t seed, double *X, double *y, double *pred, double *yt,
                           err_t *e)
{
    if (n < 2 || nt < 1) return NAN;
    forest_params p = *fp;
    size_t G = lcurve_gather(d, tr, n, drop, cls, X, y);
    if (p.max_features > (long)G) p.max_features = (long)G;
    forest_model m;
    forest_init(&m);
    err_t quiet = {0};
    if (forest_train(&m, "learning", &p, X, y, n, G, seed, &quiet) != ERR_OK) {
        forest_free(&m);
        return NAN;  /* a subset of one class, say: no point at this size */
    }
    lcurve_gather(d, te, nt, drop, cls, X, yt);
    forest_predict_many(&m, X, nt, pred);
    forest_free(&m);
    if (cls) return learn_accuracy(yt, pred, nt);
    learn_reg_metrics r;
    return learn_regression_metrics(yt, pred, nt, &r, e) == ERR_OK ? r.mae : NAN;
}

static void lcurve_meansd(const double *x, size_t n, double *mean, double *sd)
{
    double s = 0, ss = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i])) s += x[i], k++;
    *mean = k ? s / (double)k : NAN;
    for (size_t i = 0; i < n; i++)
        if (isfinite(x[i])) ss += (x[i] - *mean) * (x[i] - *mean);
    *sd = k > 1 ? sqrt(ss / (double)(k - 1)) : (k ? 0 : NAN);
}

int lcurve_run(const learn_setup *s, const learn_data *d, const learn_report *rep,
               lcurve_result *out, err_t *e)
{
    memset(out, 0, sizeof *out);
    out->F = d->F;
    const size_t n = d->n, R = (size_t)s->c.learning_repeats;
    const uint64_t seed = (uint64_t)s->c.seed;
    size_t *tr = malloc((n ? n : 1) * sizeof *tr), *te = malloc((n ? n : 1) * sizeof *te);
    size_t *sub = malloc((n ? n : 1) * sizeof *sub), *bal = malloc((n ? n : 1) * sizeof *bal);
    size_t *cl = malloc((n ? n : 1) * sizeof *cl);
    int *cls = malloc((n ? n : 1) * sizeof *cls);
    double *X = malloc((n ? n : 1) * d->F * sizeof *X), *y = malloc((n ? n : 1) * sizeof *y);
    double *pred = malloc((n ? n : 1) * sizeof *pred), *yt = malloc((n ? n : 1) * sizeof *yt);
    double *acc = malloc((R ? R : 1) * 3 * sizeof *acc);
    int st = ERR_OK;
    if (!tr || !te || !sub || !bal || !cl || !cls || !X || !y || !pred || !yt || !acc) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the learning curve (%zu rows)", n);
        goto done;
    }
    size_t ntr = 0, nte = 0, ntg = 0, ntl = 0;
    size_t *teg = cl, *tel;  /* test rows of each class (share one buffer) */
    for (size_t i = 0; i < n; i++) {
        if (rep->is_test[i]) te[nte++] = i;
        else tr[ntr++] = i;
    }
    for (size_t i = 0; i < nte; i++)
        if (d->dmass[te[i]] > 0) teg[ntg++] = te[i];
    tel = teg + ntg;
    for (size_t i = 0; i < nte; i++)
        if (!(d->dmass[te[i]] > 0)) tel[ntl++] = te[i];
    const forest_params *pc = &rep->r[0].cv.set[rep->r[0].cv.best];
    const forest_params *pg = &rep->r[1].cv.set[rep->r[1].cv.best];
    const forest_params *pl = &rep->r[2].cv.set[rep->r[2].cv.best];
    double *mg = acc + R, *ml = acc + 2 * R;
    gsl_rng *g = NULL;
    for (size_t q = 0; q < s->sizes.n && R > 0; q++) {
        lcurve_point *pt = &out->pt[out->n++];
        pt->pct = s->sizes.v[q];
        size_t k = (size_t)lround((double)pt->pct / 100.0 * (double)ntr);
        if (k < 2) k = ntr < 2 ? ntr : 2;
        pt->n_rows = k;
        size_t nbal_sum = 0, nbal_n = 0;
        for (size_t r = 0; r < R; r++) {
            g = rng_stream(seed, LCURVE_STREAM, (uint64_t)(LCURVE_PER_SIZE * (size_t)pt->pct + r), e);
            if (!g) {
                st = e->code;
                goto done;
            }
            gsl_ran_choose(g, sub, k, tr, ntr, sizeof *tr);  /* keeps the rows' order */
            gsl_rng_free(g);
            g = NULL;
            /* The classifier on the subset, balanced as the stage's own. */
            size_t nb = k;
            memcpy(bal, sub, k * sizeof *sub);
            if (s->balance) {
                for (size_t i = 0; i < k; i++) cls[i] = d->dmass[sub[i]] > 0;
                err_t quiet = {0};
                if (learn_balance(sub, cls, k, seed + r + 1, bal, &nb, &quiet) != ERR_OK) nb = 0;
            }
            acc[r] = nb ? lcurve_score(d, pc, bal, nb, te, nte, -1, 1, seed, X, y, pred, yt, e)
                        : NAN;
            if (nb) nbal_sum += nb, nbal_n++;
            size_t ng = 0, nl = 0;
            for (size_t i = 0; i < k; i++)
                if (d->dmass[sub[i]] > 0) bal[ng++] = sub[i];
            mg[r] = lcurve_score(d, pg, bal, ng, teg, ntg, -1, 0, seed, X, y, pred, yt, e);
            for (size_t i = 0; i < k; i++)
                if (!(d->dmass[sub[i]] > 0)) bal[nl++] = sub[i];
            ml[r] = lcurve_score(d, pl, bal, nl, tel, ntl, -1, 0, seed, X, y, pred, yt, e);
        }
        pt->n_train = nbal_n ? nbal_sum / nbal_n : 0;
        lcurve_meansd(acc, R, &pt->acc_mean, &pt->acc_sd);
        lcurve_meansd(mg, R, &pt->mae_gain_mean, &pt->mae_gain_sd);
        lcurve_meansd(ml, R, &pt->mae_loss_mean, &pt->mae_loss_sd);
    }
    /* acc = a - b / sqrt(n), least squares over the populated points. */
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    size_t m = 0;
    for (size_t q = 0; q < out->n; q++) {
        const lcurve_point *pt = &out->pt[q];
        if (!isfinite(pt->acc_mean) || pt->n_train == 0) continue;
        double x = 1 / sqrt((double)pt->n_train);
        sx += x, sy += pt->acc_mean, sxx += x * x, sxy += x * pt->acc_mean, m++;
    }
    double den = (double)m * sxx - sx * sx;
    out->a = out->b = out->n_target = NAN;
    if (m >= 2 && den > 0) {
        double slope = ((double)m * sxy - sx * sy) / den;
        out->b = -slope;
        out->a = (sy - slope * sx) / (double)m;
        double t = s->c.learning_target;
        out->n_target = out->b > 0 && out->a > t ? pow(out->b / (out->a - t), 2) : INFINITY;
    }
    /* Diagnostics at the full training size. */
    size_t nb = 0;
    for (size_t i = 0; i < n; i++)
        if (!rep->is_test[i] && rep->balanced[i]) bal[nb++] = i;
    out->acc_unbalanced = lcurve_score(d, pc, tr, ntr, te, nte, -1, 1, seed, X, y, pred, yt, e);
    for (size_t f = 0; f < d->F && f < LEARN_MAX_FEATURES; f++)
        out->acc_without[f] = d->F > 1 ? lcurve_score(d, pc, bal, nb, te, nte, (long)f, 1, seed, X,
                                                      y, pred, yt, e)
                                       : NAN;
done:
    free(tr);
    free(te);
    free(sub);
    free(bal);
    free(cl);
    free(cls);
    free(X);
    free(y);
    free(pred);
    free(yt);
    free(acc);
    return st;
}

static void lcurve_put(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, " %.6g", v);
    else fprintf(f, " nan");
}

int lcurve_write_table(const char *path, const learn_setup *s, const lcurve_result *r,
                       err_t *e)
{
    ofile_t of;
    ERR_TRY(ofile_open(&of, path, e));
    FILE *f = of.fp;
    fprintf(f, "# dustrim-forest: learning curve, %ld random subsets per size of the training "
               "rows, scored on the fixed test rows (docs/forest.md)\n", s->c.learning_repeats);
    fprintf(f, "# fit acc(n) = a - b / sqrt(n), a b rows_for_target: %.6g %.6g %.6g (target "
               "accuracy %.3g)\n", r->a, r->b, r->n_target, s->c.learning_target);
    fprintf(f, "# full size: accuracy without class balancing %.6g; without each feature:",
            r->acc_unbalanced);
    for (size_t k = 0; k < s->fs.F; k++)
        fprintf(f, " %s %.4g", s->fs.col[k]->name, r->acc_without[k]);
    fprintf(f, "\npct rows n_train acc_mean acc_sd mae_gain_kg mae_gain_sd mae_loss_kg "
               "mae_loss_sd\n");
    for (size_t q = 0; q < r->n; q++) {
        const lcurve_point *p = &r->pt[q];
        fprintf(f, "%ld %zu %zu", p->pct, p->n_rows, p->n_train);
        lcurve_put(f, p->acc_mean);
        lcurve_put(f, p->acc_sd);
        lcurve_put(f, p->mae_gain_mean);
        lcurve_put(f, p->mae_gain_sd);
        lcurve_put(f, p->mae_loss_mean);
        lcurve_put(f, p->mae_loss_sd);
        fprintf(f, "\n");
    }
    return ofile_commit(&of, e);
}

int lcurve_write_macros(const char *path, const learn_setup *s, const lcurve_result *r,
                        err_t *e)
{
    ofile_t of;
    ERR_TRY(ofile_open(&of, path, e));
    FILE *f = of.fp;
    fprintf(f, "%% dustrim-forest: the learning curve (docs/forest.md)\n");
    fprintf(f, "\\newcommand{\\LearnRepeats}{%ld}\n", s->c.learning_repeats);
    texnum_macro_fmt(f, "LearnAsymptotePct", "%.1f", 100 * r->a);
    fprintf(f, "\\newcommand{\\LearnTargetPct}{%.0f}\n", 100 * s->c.learning_target);
    if (isfinite(r->n_target)) fprintf(f, "\\newcommand{\\LearnRowsForTarget}{%.0f}\n", r->n_target);
    else fprintf(f, "\\newcommand{\\LearnRowsForTarget}{no finite number}\n");
    texnum_macro_fmt(f, "LearnAccUnbalancedPct", "%.1f", 100 * r->acc_unbalanced);
    /* The feature whose removal costs the most accuracy. */
    size_t best = 0;
    for (size_t k = 1; k < s->fs.F; k++)
        if (r->acc_without[k] < r->acc_without[best]) best = k;
    fprintf(f, "\\newcommand{\\LearnKeyFeature}{\\texttt{");
    for (const char *c = s->fs.col[best]->name; *c; c++) {
        if (*c == '_') fputc('\\', f);
        fputc(*c, f);
    }
    fprintf(f, "}}\n");
    texnum_macro_fmt(f, "LearnAccWithoutKeyPct", "%.1f", 100 * r->acc_without[best]);
    return ofile_commit(&of, e);
}
