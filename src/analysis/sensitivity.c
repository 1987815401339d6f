#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "rng.h"
#include "sensitivity.h"

#define SENSITIVITY_STAGE "sensitivity"   /* the bootstrap streams' stage name */

void sensitivity_init(sensitivity_runs *R) { memset(R, 0, sizeof *R); }

void sensitivity_free(sensitivity_runs *R)
{
    free(R->rec);
    free(R->weight);
    sensitivity_init(R);
}

/* ---- the file --------------------------------------------------------------- */

int sensitivity_write(const char *path, const sensitivity_runs *R, const h5io_prov *prov,
                      err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_create(&f, path, SENSITIVITY_SCHEMA, SENSITIVITY_VERSION, prov, e));
    size_t dims[1] = {R->ncases};
    int st = h5io_attr_i64(&f, "/", "variants", (int64_t)R->nvar, e);
    if (!st) st = h5io_attr_i64(&f, "/", "cases", (int64_t)R->ncases, e);
    for (size_t v = 0; !st && v < R->nvar; v++) {
        char a[64];
        snprintf(a, sizeof a, "variant_%zu_name", v + 1);
        st = h5io_attr_str(&f, "/", a, R->name[v], e);
        snprintf(a, sizeof a, "variant_%zu_sets", v + 1);
        if (!st) st = h5io_attr_str(&f, "/", a, R->sets[v], e);
    }
    if (!st) st = record_write(&f, R->rec, (1 + R->nvar) * R->ncases, e);
    if (!st)
        st = h5io_write(&f, "/case_weight", H5IO_F64, 1, dims, R->weight, "1",
                        "campaign probability each reference case stands for (sums to 1); the "
                        "collisions table holds the base runs of every case, then each "
                        "variant's", e);
    if (st) {
        h5io_abort(&f);
        return st;
    }
    return h5io_commit(&f, e);
}

int sensitivity_read(const char *path, sensitivity_runs *R, err_t *e)
{
    sensitivity_init(R);
    h5io_file f;
    ERR_TRY(h5io_open(&f, path, SENSITIVITY_SCHEMA, SENSITIVITY_VERSION, e));
    int64_t nv = 0, nc = 0;
    size_t n = 0, dims[1] = {0};
    int st = h5io_get_attr_i64(&f, "/", "variants", &nv, e);
    if (!st) st = h5io_get_attr_i64(&f, "/", "cases", &nc, e);
    if (!st && (nv < 0 || nv > SENSITIVITY_MAX_VARIANTS || nc < 0))
        st = err_set(e, ERR_INPUT, "%s: %lld variants of %lld cases (at most %d variants)", path,
                     (long long)nv, (long long)nc, SENSITIVITY_MAX_VARIANTS);
    for (int64_t v = 0; !st && v < nv; v++) {
        char a[64];
        snprintf(a, sizeof a, "variant_%lld_name", (long long)v + 1);
        st = h5io_get_attr_str(&f, "/", a, R->name[v], sizeof R->name[v], e);
        snprintf(a, sizeof a, "variant_%lld_sets", (long long)v + 1);
        if (!st) st = h5io_get_attr_str(&f, "/", a, R->sets[v], sizeof R->sets[v], e);
    }
    if (!st) st = record_read(&f, &R->rec, &n, e);
    if (!st) st = h5io_read(&f, "/case_weight", H5IO_F64, 1, dims, (void **)&R->weight, "1", e);
    h5io_close(&f);
    if (!st && (n != (size_t)(1 + nv) * (size_t)nc || dims[0] != (size_t)nc))
        st = err_set(e, ERR_INPUT, "%s: %zu runs and %zu case weights for %lld cases x %lld runs",
                     path, n, dims[0], (long long)nc, (long long)(1 + nv));
    for (size_t i = 0; !st && i < (size_t)nc; i++)
        if (!(R->weight[i] > 0 && isfinite(R->weight[i])))
            st = err_set(e, ERR_INPUT, "%s: case %zu: weight %g is not positive", path, i,
                         R->weight[i]);
    if (st) {
        sensitivity_free(R);
        return st;
    }
    R->nvar = (size_t)nv;
    R->ncases = (size_t)nc;
    return ERR_OK;
}

/* ---- the survival rule ------------------------------------------------------ */

void sensitivity_apply(const stats_params *p, const claims_row *r, double d, double dlo,
                       double dhi, int log_scale, claims_row *out)
{
    *out = *r;
    double x = r->ours, lo = r->lo, hi = r->hi;
    if (log_scale) {   /* an energy: the interval and the shift in ln */
        x = x > 0 ? log(x) : NAN;
        lo = lo > 0 ? log(lo) : NAN;
        hi = hi > 0 ? log(hi) : NAN;
    }
    double y = x + d;
    double ylo = y - hypot(x - lo, d - dlo), yhi = y + hypot(hi - x, dhi - d);
    if (log_scale) {
        y = exp(y);
        ylo = exp(ylo);
        yhi = exp(yhi);
    } else if (r->def->share) {   /* a share stays a share (NaN stays NaN: fmax drops it) */
        y = isnan(y) ? y : fmin(1, fmax(0, y));
        ylo = isnan(ylo) ? ylo : fmin(1, fmax(0, ylo));
        yhi = isnan(yhi) ? yhi : fmin(1, fmax(0, yhi));
    }
    out->ours = y;
    out->lo = ylo;
    out->hi = yhi;
    claims_judge(p, out);
}

sensitivity_fate sensitivity_classify(const stats_params *p, const claims_row *r, double d,
                                      double dlo, double dhi, int log_scale, claims_row *moved,
                                      const char **point_verdict)
{
    sensitivity_apply(p, r, d, dlo, dhi, log_scale, moved);
    claims_row pt;   /* the shift alone: the interval moved, not widened */
    sensitivity_apply(p, r, d, d, d, log_scale, &pt);
    *point_verdict = pt.verdict;
    if (strcmp(moved->verdict, r->verdict) == 0) return SENSITIVITY_HOLDS;
    return strcmp(pt.verdict, r->verdict) != 0 ? SENSITIVITY_FLIPS : SENSITIVITY_UNSURE;
}

static int sensitivity_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The shift of a statistic from base value b to variant value v: NaN when
 * either is undefined (or not positive, for an energy). */
static double sensitivity_delta(double b, double v, int log_scale)
{
    if (!isfinite(b) || !isfinite(v)) return NAN;
    if (log_scale) return b > 0 && v > 0 ? log(v / b) : NAN;
    return v - b;
}

int sensitivity_evaluate(const stats_params *p, const claims_row *rows, size_t nrows,
                         const sensitivity_runs *R, sensitivity_cell *out, err_t *e)
{
    size_t n = R->ncases, nb = (size_t)p->claims_bootstrap;
    const record_t **sb = malloc((n ? n : 1) * sizeof *sb), **sv = malloc((n ? n : 1) * sizeof *sv);
    const record_t **rb = malloc((n ? n : 1) * sizeof *rb), **rv = malloc((n ? n : 1) * sizeof *rv);
    double *w = malloc((n ? n : 1) * sizeof *w), *wr = malloc((n ? n : 1) * sizeof *wr);
    double *boot = malloc(nb * sizeof *boot);
    int st = ERR_OK;
    if (!sb || !sv || !rb || !rv || !w || !wr || !boot) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the sensitivity bootstrap");
        goto out;
    }
    for (size_t k = 0; k < nrows; k++) {
        const claims_def *d;
        const claims_reading *rd;
        claims_row_which(k, &d, &rd);
        int logs = claims_log_scale(d);
        for (size_t v = 0; v < R->nvar; v++) {
            sensitivity_cell *c = &out[k * R->nvar + v];
            memset(c, 0, sizeof *c);
            c->row = rows[k];
            c->log_scale = logs;
            c->base = c->var = c->shift = c->shift_lo = c->shift_hi = NAN;
            c->fate = SENSITIVITY_UNMEASURED;
            const record_t *base = R->rec, *var = R->rec + (v + 1) * n;
            size_t m = 0;
            for (size_t i = 0; i < n; i++) {
                if (base[i].status != 0 || var[i].status != 0) continue;
                if (!(base[i].ke >= d->ke_lo && base[i].ke < d->ke_hi)) continue;
                sb[m] = &base[i];
                sv[m] = &var[i];
                w[m++] = R->weight[i];
            }
            c->m = m;
            if (m < (size_t)p->claims_sens_min_n) {
                c->why = "too few reference cases in the range";
                continue;
            }
            c->base = claims_stat_on(p, d, rd, sb, w, m);
            c->var = claims_stat_on(p, d, rd, sv, w, m);
            c->shift = sensitivity_delta(c->base, c->var, logs);
            if (!isfinite(c->shift)) {
                c->why = "statistic undefined on the reference cases";
                continue;
            }
            /* Paired resamples: case j's base and variant runs go together;
             * each (row, variant) its own stream. */
            gsl_rng *g = rng_stream((uint64_t)p->claims_seed, SENSITIVITY_STAGE,
                                    k + (size_t)CLAIMS_MAX * v, e);
            if (!g) {
                st = e->code;
                goto out;
            }
            size_t good = 0;
            for (size_t b = 0; b < nb; b++) {
                for (size_t i = 0; i < m; i++) {
                    size_t j = (size_t)gsl_rng_uniform_int(g, m);
                    rb[i] = sb[j];
                    rv[i] = sv[j];
                    wr[i] = w[j];
                }
                double x = sensitivity_delta(claims_stat_on(p, d, rd, rb, wr, m),
                                             claims_stat_on(p, d, rd, rv, wr, m), logs);
                if (isfinite(x)) boot[good++] = x;
            }
            gsl_rng_free(g);
            if (2 * good <= nb) {
                c->why = "statistic undefined in most resamples";
                continue;
            }
            qsort(boot, good, sizeof *boot, sensitivity_cmp);
            c->shift_lo = boot[(size_t)floor(0.025 * (double)(good - 1))];
            c->shift_hi = boot[(size_t)ceil(0.975 * (double)(good - 1))];
            c->fate = sensitivity_classify(p, &rows[k], c->shift, c->shift_lo, c->shift_hi, logs,
                                           &c->row, &c->point_verdict);
            c->why = NULL;
        }
    }
out:
    free(sb);
    free(sv);
    free(rb);
    free(rv);
    free(w);
    free(wr);
    free(boot);
    return st;
}

const char *sensitivity_word(const sensitivity_cell *c, char *buf, size_t n)
{
    if (c->fate == SENSITIVITY_HOLDS) snprintf(buf, n, "holds");
    else if (c->fate == SENSITIVITY_FLIPS) snprintf(buf, n, "flips:%s", c->row.verdict);
    else if (c->fate == SENSITIVITY_UNSURE) snprintf(buf, n, "unsure:%s", c->row.verdict);
    else snprintf(buf, n, "unmeasured");
    return buf;
}

/* ---- outputs ------------------------------------------------------------------ */

static void sensitivity_put(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, " %.6g", v);
    else if (isinf(v)) fprintf(f, " %sinf", v < 0 ? "-" : "");
    else fprintf(f, " NaN");
}

int sensitivity_write_table(const claims_row *rows, size_t nrows, const sensitivity_runs *R,
                            const sensitivity_cell *cells, long min_n, const char *label,
                            const char *path, err_t *e)
{
    FILE *f;
    ofile_t of;
    ERR_TRY(stats_text_open(&of, path, &f, e));
    fprintf(f, "# %s\n# the claims under each model variant (docs/analysis.md, \"Model "
               "sensitivity\"); %zu reference cases, at least %ld in a claim's range\n",
            label, R->ncases, min_n);
    for (size_t v = 0; v < R->nvar; v++) fprintf(f, "# variant %s: %s\n", R->name[v], R->sets[v]);
    fprintf(f, "# 1 id  2 variant  3 m (reference cases measured)  4 base (statistic on their "
               "base runs)  5 var (on the variant's)  6 shift (var - base; ln(var / base) for "
               "an energy)  7 shift_lo95  8 shift_hi95  9 ours (the campaign's, moved)  10 lo95  "
               "11 hi95  12 verdict (moved)  13 base verdict  14 fate (holds, flips:<verdict>, "
               "unsure:<verdict>, unmeasured)  15 verdict moved by the shift alone\n");
    for (size_t k = 0; k < nrows; k++)
        for (size_t v = 0; v < R->nvar; v++) {
            const sensitivity_cell *c = &cells[k * R->nvar + v];
            char w[64];
            fprintf(f, "%s %s %zu", rows[k].id, R->name[v], c->m);
            sensitivity_put(f, c->base);
            sensitivity_put(f, c->var);
            sensitivity_put(f, c->shift);
            sensitivity_put(f, c->shift_lo);
            sensitivity_put(f, c->shift_hi);
            int moved = c->fate != SENSITIVITY_UNMEASURED;
            sensitivity_put(f, moved ? c->row.ours : NAN);
            sensitivity_put(f, moved ? c->row.lo : NAN);
            sensitivity_put(f, moved ? c->row.hi : NAN);
            fprintf(f, " %s %s %s %s\n", moved ? c->row.verdict : "-", rows[k].verdict,
                    sensitivity_word(c, w, sizeof w), moved ? c->point_verdict : "-");
        }
    return stats_text_commit(&of, e);
}

/* Text into LaTeX (\texttt-safe): _, %, &, #, $ escaped. */
static void sensitivity_tex_text(FILE *f, const char *t)
{
    for (; *t; t++) {
        if (*t == '_' || *t == '%' || *t == '&' || *t == '#' || *t == '$') fputc('\\', f);
        fputc(*t, f);
    }
}

/* A cell of the paper's table (legend in its caption: holds, ->a/d/u, n/m). */
static const char *sensitivity_tex_cell(const sensitivity_cell *c)
{
    if (c->fate == SENSITIVITY_HOLDS) return "{\\scriptsize holds}";
    if (c->fate == SENSITIVITY_UNMEASURED) return "{\\scriptsize n/m}";
    if (c->fate == SENSITIVITY_UNSURE)
        return c->row.verdict[0] == 'a'   ? "{\\scriptsize ($\\to$a)}"
               : c->row.verdict[0] == 'd' ? "{\\scriptsize ($\\to$d)}"
                                          : "{\\scriptsize ($\\to$u)}";
    return c->row.verdict[0] == 'a'   ? "{\\scriptsize $\\to$a}"
           : c->row.verdict[0] == 'd' ? "{\\scriptsize $\\to$d}"
                                      : "{\\scriptsize $\\to$u}";
}

void sensitivity_write_macros(const claims_row *rows, size_t nrows, const sensitivity_runs *R,
                              const sensitivity_cell *cells, long min_n, FILE *f)
{
    size_t nv = R ? R->nvar : 0;
    size_t ncell = nrows * nv;
    const char **name = calloc(nv + 1, sizeof *name), **doc = calloc(nv + 1, sizeof *doc);
    const char **tex = calloc(ncell + 1, sizeof *tex);
    char **word = calloc(ncell + 1, sizeof *word);
    int ok = name && doc && tex && word;
    for (size_t i = 0; ok && i < ncell; i++) {
        char w[64];
        tex[i] = sensitivity_tex_cell(&cells[i]);
        ok = (word[i] = strdup(sensitivity_word(&cells[i], w, sizeof w))) != NULL;
    }
    for (size_t v = 0; ok && v < nv; v++) {
        name[v] = R->name[v];
        doc[v] = R->sets[v];
    }
    claims_cols x = {nv, name, doc, (const char *const *)word, tex};
    claims_write_macros_cols(rows, nrows, "Claims", ok && nv ? &x : NULL, f);
    fprintf(f, "\\newcommand{\\SensitivityNVariants}{%zu}\n", nv);
    fprintf(f, "\\newcommand{\\SensitivityNCases}{%zu}\n", R ? R->ncases : (size_t)0);
    fprintf(f, "\\newcommand{\\SensitivityMinCases}{%ld}\n", min_n);
    fprintf(f, "\\newcommand{\\SensitivityTableSpec}{");
    for (size_t v = 0; v < nv; v++) fprintf(f, "c");
    fprintf(f, "}\n\\newcommand{\\SensitivityTableHead}{");
    for (size_t v = 0; v < nv; v++) {
        fprintf(f, " & \\rotatebox{90}{\\scriptsize\\texttt{");
        sensitivity_tex_text(f, R->name[v]);
        fprintf(f, "}}");
    }
    fprintf(f, "}\n\\newcommand{\\SensitivityVariantList}{");
    for (size_t v = 0; v < nv; v++) {
        fprintf(f, "%s\\texttt{", v == 0 ? "" : v + 1 == nv ? (nv > 2 ? ", and " : " and ") : ", ");
        sensitivity_tex_text(f, R->name[v]);
        fprintf(f, "} (\\texttt{");
        sensitivity_tex_text(f, R->sets[v]);
        fprintf(f, "})");
    }
    fprintf(f, "%s}\n", nv ? "" : "none");
    /* Per variant, over the claims under their default reading. */
    size_t nclaims = 0, hold_all = 0, any_flip = 0, any_unsure = 0;
    for (size_t k = 0; k < nrows; k++) {
        if (rows[k].reading->name[0]) continue;
        nclaims++;
        int all = nv > 0, flip = 0, unsure = 0;
        for (size_t v = 0; v < nv; v++) {
            all &= cells[k * nv + v].fate == SENSITIVITY_HOLDS;
            flip |= cells[k * nv + v].fate == SENSITIVITY_FLIPS;
            unsure |= cells[k * nv + v].fate == SENSITIVITY_UNSURE;
        }
        hold_all += all;
        any_flip += flip;
        any_unsure += unsure;
    }
    fprintf(f, "\\newcommand{\\SensitivityNClaims}{%zu}\n", nclaims);
    fprintf(f, "\\newcommand{\\SensitivityHoldAll}{%zu}\n", hold_all);
    fprintf(f, "\\newcommand{\\SensitivityFlipAny}{%zu}\n", any_flip);
    fprintf(f, "\\newcommand{\\SensitivityUnsureAny}{%zu}\n", any_unsure);
    fprintf(f, "\\newcommand{\\SensitivitySummary}{");
    for (size_t v = 0; v < nv; v++) {
        size_t h = 0, fl = 0, un = 0, u = 0;
        for (size_t k = 0; k < nrows; k++) {
            if (rows[k].reading->name[0]) continue;
            sensitivity_fate t = cells[k * nv + v].fate;
            h += t == SENSITIVITY_HOLDS;
            fl += t == SENSITIVITY_FLIPS;
            un += t == SENSITIVITY_UNSURE;
            u += t == SENSITIVITY_UNMEASURED;
        }
        fprintf(f, "%s\\texttt{", v ? "; " : "");
        sensitivity_tex_text(f, R->name[v]);
        fprintf(f, "}: %zu hold, %zu flip, %zu unsure, %zu not measurable", h, fl, un, u);
    }
    fprintf(f, "%s}\n", nv ? "" : "no model variant was run");
    /* The claims that flip, with the variants and the verdicts they flip to. */
    fprintf(f, "\\newcommand{\\SensitivityFlipList}{");
    int first = 1;
    for (size_t k = 0; k < nrows; k++) {
        if (rows[k].reading->name[0]) continue;
        int any = 0;
        for (size_t v = 0; v < nv; v++) {
            const sensitivity_cell *c = &cells[k * nv + v];
            if (c->fate != SENSITIVITY_FLIPS) continue;
            if (!any) {
                fprintf(f, "%s\\texttt{%s} (", first ? "" : "; ", rows[k].id);
                first = 0;
            } else fprintf(f, ", ");
            fprintf(f, "\\texttt{");
            sensitivity_tex_text(f, R->name[v]);
            fprintf(f, "}: %s to %s", rows[k].verdict, c->row.verdict);
            any = 1;
        }
        if (any) fprintf(f, ")");
    }
    fprintf(f, "%s}\n", first ? "none" : "");
    for (size_t i = 0; word && i < ncell; i++) free(word[i]);
    free(word);
    free(tex);
    free(name);
    free(doc);
}
