#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "claims.h"
#include "rng.h"
#include "texnum.h"

#define CLAIMS_STAGE "claims"

/* ---- statistics over a sample ------------------------------------------- */

/* Weighted mean of f(row) over the rows where f is finite. */
static double claims_wmean(const claims_sample *s, double (*f)(const record_t *))
{
    double sw = 0, swy = 0;
    for (size_t i = 0; i < s->n; i++) {
        double y = f(s->row[i]);
        if (!isfinite(y)) continue;
        sw += s->w[i];
        swy += s->w[i] * y;
    }
    return sw > 0 ? swy / sw : NAN;
}

static double f_dthick(const record_t *r) { return stats_thickness_change_pct(r); }
static double f_abs_dthick(const record_t *r) { return fabs(stats_thickness_change_pct(r)); }
static double f_dpor(const record_t *r) { return stats_porosity_change(r); }
static double f_por_up(const record_t *r)
{
    double d = stats_porosity_change(r);
    return isfinite(d) ? d > 0 : NAN;
}
static double f_height_up(const record_t *r)
{
    double d = stats_thickness_change_pct(r);
    return isfinite(d) ? d > 0 : NAN;
}
static double f_any_lost(const record_t *r) { return r->lost_pile > 0; }
static double f_size_ratio(const record_t *r)
{
    return r->lost_pile > 0 && r->mean_r_kept > 0 ? r->mean_r_lost / r->mean_r_kept : NAN;
}

static double s_abs_dthick(const claims_sample *s) { return claims_wmean(s, f_abs_dthick); }
static double s_dthick(const claims_sample *s) { return claims_wmean(s, f_dthick); }
static double s_dpor(const claims_sample *s) { return claims_wmean(s, f_dpor); }
static double s_por_up(const claims_sample *s) { return claims_wmean(s, f_por_up); }
static double s_height_up(const claims_sample *s) { return claims_wmean(s, f_height_up); }
static double s_any_lost(const claims_sample *s) { return claims_wmean(s, f_any_lost); }
static double s_size_ratio(const claims_sample *s) { return claims_wmean(s, f_size_ratio); }

/* Weighted least-squares slope of the thickness change (%) against the
 * incidence angle (deg). */
static double s_angle_slope(const claims_sample *s)
{
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < s->n; i++) {
        double y = stats_thickness_change_pct(s->row[i]);
        if (!isfinite(y)) continue;
        double x = s->row[i]->angle * 180 / M_PI, w = s->w[i];
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    double d = sw * sxx - sx * sx;
    return sw > 0 && d > 0 ? (sw * sxy - sx * sy) / d : NAN;
}

/* Mean pile grains lost by aggregate projectiles minus by monomers. */
static double s_agg_minus_mono(const claims_sample *s)
{
    double sw[2] = {0, 0}, swy[2] = {0, 0};
    for (size_t i = 0; i < s->n; i++) {
        int agg = s->row[i]->proj_kind != 0;
        sw[agg] += s->w[i];
        swy[agg] += s->w[i] * (double)s->row[i]->lost_pile;
    }
    return sw[0] > 0 && sw[1] > 0 ? swy[1] / sw[1] - swy[0] / sw[0] : NAN;
}

/* The KE where the mean displaced fraction overtakes the mean lost one, on
 * the stats bins, as dustrim-stats' summary defines it (stats.h). */
static double s_crossover(const claims_sample *s)
{
    size_t n = s->n;
    double *x = malloc((n ? n : 1) * 4 * sizeof *x);
    if (!x) return NAN;
    double *yd = x + n, *yl = yd + n, *w = yl + n;
    for (size_t i = 0; i < n; i++) {
        const record_t *r = s->row[i];
        x[i] = r->ke;
        yd[i] = r->pile_count > 0 ? (double)r->displaced_pile / (double)r->pile_count : NAN;
        yl[i] = r->pile_count > 0 ? (double)r->lost_pile / (double)r->pile_count : NAN;
        w[i] = s->w[i];
    }
    double v = stats_crossover(s->p, x, yd, yl, w, n);
    free(x);
    return v;
}

/* ---- the paper's claims (its section 3 and conclusions) ---------------------- */

const claims_def claims_defs[] = {
    {"LittleChange", "Sec. 3 / conclusions", "below 1e-12 J the rim hardly changes",
     "mean |thickness change|", "%", 0, 1e-12, CLAIMS_BELOW, 1.0, s_abs_dthick},
    {"CompactHeight", "Sec. 3", "1e-12 to 1e-10 J compacts the rim: its height falls",
     "mean thickness change", "%", 1e-12, 1e-10, CLAIMS_BELOW, 0.0, s_dthick},
    {"CompactPorosity", "Sec. 3", "1e-12 to 1e-10 J compacts the rim: its porosity falls",
     "mean porosity change", "1", 1e-12, 1e-10, CLAIMS_BELOW, 0.0, s_dpor},
    {"Disruption", "Sec. 3", "above 1e-8 J impacts disrupt the rim and expel grains",
     "share of impacts losing pile grains", "1", 1e-8, INFINITY, CLAIMS_ABOVE, 0.5, s_any_lost},
    {"CrushHeight", "Sec. 3", "above 2e-8 J more than 80 % of the rim height is lost",
     "mean thickness change", "%", 2e-8, INFINITY, CLAIMS_BELOW, -80.0, s_dthick},
    {"Crossover", "Sec. 3", "displaced grains outnumber lost ones above 5e-9 J",
     "KE where the displaced fraction overtakes the lost one", "J", 0, INFINITY, CLAIMS_EQUAL,
     5e-9, s_crossover},
    {"LostLarger", "Sec. 3", "the grains lost are the larger ones (above 1e-11 J)",
     "mean r_lost / r_kept", "1", 1e-11, INFINITY, CLAIMS_ABOVE, 1.0, s_size_ratio},
    {"HeadOnCrush", "Sec. 3, Fig. 11", "head-on impacts crush most (above 1e-11 J)",
     "slope of thickness change against incidence angle", "%/deg", 1e-11, INFINITY,
     CLAIMS_ABOVE, 0.0, s_angle_slope},
    {"PorosityUp", "Sec. 3", "31 % of impacts above 1e-11 J raise the porosity",
     "share of impacts raising porosity", "1", 1e-11, INFINITY, CLAIMS_EQUAL, 0.31, s_por_up},
    {"HeightUp", "Sec. 3", "3 % of impacts above 1e-11 J raise the height",
     "share of impacts raising thickness", "1", 1e-11, INFINITY, CLAIMS_EQUAL, 0.03,
     s_height_up},
    {"AggregatesMore", "Sec. 3, Fig. 5", "below 1e-10 J aggregates remove more grains than "
     "monomers", "mean lost grains, aggregates minus monomers", "1", 0, 1e-10, CLAIMS_ABOVE, 0.0,
     s_agg_minus_mono},
};
const size_t claims_ndefs = sizeof claims_defs / sizeof claims_defs[0];

/* ---- bootstrap and verdict ---------------------------------------------------- */

static int claims_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void claims_verdict(const stats_params *p, claims_row *r)
{
    const claims_def *d = r->def;
    r->n_needed = NAN;
    int defined = isfinite(r->ours) && isfinite(r->lo) && isfinite(r->hi);
    if (r->n < (size_t)p->claims_min_n || !defined) {
        r->verdict = "untestable";
        r->n_needed = (double)p->claims_min_n;
        return;
    }
    int yes, no;
    if (d->test == CLAIMS_EQUAL) {
        yes = r->lo <= d->paper && d->paper <= r->hi;
        no = !yes;
    } else if (d->test == CLAIMS_ABOVE) {
        yes = r->lo > d->paper;
        no = r->hi < d->paper;
    } else {
        yes = r->hi < d->paper;
        no = r->lo > d->paper;
    }
    r->verdict = yes ? "agrees" : no ? "disagrees" : "untestable";
    if (!yes && !no) {
        /* The interval would shrink as 1/sqrt(n): enough collisions to put
         * the bound outside a half-width of |ours - bound|. */
        double half = 0.5 * (r->hi - r->lo), gap = fabs(r->ours - d->paper);
        r->n_needed = gap > 0 ? ceil((double)r->n * (half / gap) * (half / gap)) : INFINITY;
    }
}

int claims_evaluate(const stats_params *p, const record_t *rows, size_t n, claims_row *out,
                    err_t *e)
{
    const record_t **sel = malloc((n ? n : 1) * sizeof *sel);
    const record_t **res = malloc((n ? n : 1) * sizeof *res);
    double *w = malloc((n ? n : 1) * sizeof *w), *wr = malloc((n ? n : 1) * sizeof *wr);
    double *boot = malloc((size_t)p->claims_bootstrap * sizeof *boot);
    int st = ERR_OK;
    if (!sel || !res || !w || !wr || !boot) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the claims' bootstrap");
        goto out;
    }
    for (size_t c = 0; c < claims_ndefs && st == ERR_OK; c++) {
        const claims_def *d = &claims_defs[c];
        claims_row *r = &out[c];
        memset(r, 0, sizeof *r);
        r->def = d;
        size_t m = 0;
        double sw = 0, sw2 = 0;
        for (size_t i = 0; i < n; i++) {
            const record_t *x = &rows[i];
            if (x->status != 0 || !(x->ke >= d->ke_lo && x->ke < d->ke_hi)) continue;
            double wi = stats_row_weight(p, x);
            if (!(wi > 0 && isfinite(wi))) {
                st = err_set(e, ERR_INPUT, "collision %lld: design weight %g is not positive",
                             (long long)x->index, wi);
                goto out;
            }
            sel[m] = x;
            w[m++] = wi;
            sw += wi;
            sw2 += wi * wi;
        }
        r->n = m;
        r->n_eff = sw2 > 0 ? sw * sw / sw2 : 0;
        claims_sample s = {sel, w, m, p};
        r->ours = m ? d->stat(&s) : NAN;
        r->lo = r->hi = NAN;
        if (m > 0) {
            /* Each claim its own stream: adding a claim changes no other. */
            gsl_rng *g = rng_stream((uint64_t)p->claims_seed, CLAIMS_STAGE, c, e);
            if (!g) {
                st = e->code;
                goto out;
            }
            size_t nb = 0;
            for (long b = 0; b < p->claims_bootstrap; b++) {
                for (size_t i = 0; i < m; i++) {
                    size_t k = (size_t)gsl_rng_uniform_int(g, m);
                    res[i] = sel[k];
                    wr[i] = w[k];
                }
                claims_sample t = {res, wr, m, p};
                double v = d->stat(&t);
                if (isfinite(v)) boot[nb++] = v;
            }
            gsl_rng_free(g);
            /* An interval only where most resamples define the statistic. */
            if (2 * nb > (size_t)p->claims_bootstrap) {
                qsort(boot, nb, sizeof *boot, claims_cmp);
                r->lo = boot[(size_t)floor(0.025 * (double)(nb - 1))];
                r->hi = boot[(size_t)ceil(0.975 * (double)(nb - 1))];
            }
        }
        claims_verdict(p, r);
    }
out:
    free(sel);
    free(res);
    free(w);
    free(wr);
    free(boot);
    return st;
}

/* ---- outputs -------------------------------------------------------------------- */

static void claims_put(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, " %.6g", v);
    else if (isinf(v)) fprintf(f, " inf");
    else fprintf(f, " NaN");
}

static const char *claims_test_name(claims_test t)
{
    return t == CLAIMS_EQUAL ? "equal" : t == CLAIMS_ABOVE ? "above" : "below";
}

int claims_write_table(const claims_row *r, size_t n, const char *label, const char *path,
                       err_t *e)
{
    FILE *f;
    ofile_t of;
    ERR_TRY(stats_text_open(&of, path, &f, e));
    fprintf(f, "# %s\n# the paper's claims, tested (docs/analysis.md, \"Claims\")\n", label);
    fprintf(f, "# 1 id  2 ke_lo (J)  3 ke_hi (J)  4 n  5 n_eff  6 ours  7 lo95  8 hi95  "
               "9 paper  10 test (equal: paper inside our interval; above/below: our interval "
               "beyond the paper's bound)  11 verdict  12 n_needed\n");
    for (size_t c = 0; c < n; c++)
        fprintf(f, "# %s: %s (%s); %s, in %s\n", r[c].def->id, r[c].def->text, r[c].def->where,
                r[c].def->statistic, r[c].def->units);
    for (size_t c = 0; c < n; c++) {
        fprintf(f, "%s", r[c].def->id);
        claims_put(f, r[c].def->ke_lo);
        claims_put(f, r[c].def->ke_hi);
        fprintf(f, " %zu", r[c].n);
        claims_put(f, r[c].n_eff);
        claims_put(f, r[c].ours);
        claims_put(f, r[c].lo);
        claims_put(f, r[c].hi);
        claims_put(f, r[c].def->paper);
        fprintf(f, " %s %s", claims_test_name(r[c].def->test), r[c].verdict);
        claims_put(f, r[c].n_needed);
        fprintf(f, "\n");
    }
    return stats_text_commit(&of, e);
}

/* A number as LaTeX text: three significant digits, powers of ten in math. */
static const texnum_style claims_tex_style = {"%.3g", 1e-3, 1e4, "%.2g", 0, 1, "n/a"};
static void claims_tex_num(FILE *f, double v)
{
    char b[TEXNUM_MAX];
    texnum_format(b, sizeof b, v, &claims_tex_style);
    fputs(b, f);
}

/* Text into LaTeX: %, &, _ and # escaped. */
static void claims_tex_text(FILE *f, const char *t)
{
    for (; *t; t++) {
        if (*t == '%' || *t == '&' || *t == '_' || *t == '#') fputc('\\', f);
        fputc(*t, f);
    }
}

static void claims_tex_macro(FILE *f, const char *id, const char *what, double v)
{
    char name[64];
    snprintf(name, sizeof name, "Claim%s%s", id, what);
    texnum_macro(f, name, v, &claims_tex_style);
}

void claims_write_macros(const claims_row *r, size_t n, FILE *f)
{
    size_t agree = 0, disagree = 0, untest = 0;
    for (size_t c = 0; c < n; c++) {
        const char *id = r[c].def->id;
        claims_tex_macro(f, id, "Ours", r[c].ours);
        claims_tex_macro(f, id, "Lo", r[c].lo);
        claims_tex_macro(f, id, "Hi", r[c].hi);
        fprintf(f, "\\newcommand{\\Claim%sN}{%zu}\n", id, r[c].n);
        fprintf(f, "\\newcommand{\\Claim%sVerdict}{%s}\n", id, r[c].verdict);
        agree += r[c].verdict[0] == 'a';
        disagree += r[c].verdict[0] == 'd';
        untest += r[c].verdict[0] == 'u';
    }
    fprintf(f, "\\newcommand{\\ClaimsAgree}{%zu}\n\\newcommand{\\ClaimsDisagree}{%zu}\n"
               "\\newcommand{\\ClaimsUntestable}{%zu}\n", agree, disagree, untest);
    /* The body of the paper's claims table: claim, range, n, ours [interval],
     * paper, verdict. */
    fprintf(f, "\\newcommand{\\ClaimsTableRows}{%%\n");
    for (size_t c = 0; c < n; c++) {
        const claims_def *d = r[c].def;
        claims_tex_text(f, d->text);
        fprintf(f, " & ");
        claims_tex_text(f, d->units);
        fprintf(f, " & %zu & ", r[c].n);
        claims_tex_num(f, r[c].ours);
        fprintf(f, " [");
        claims_tex_num(f, r[c].lo);
        fprintf(f, ", ");
        claims_tex_num(f, r[c].hi);
        fprintf(f, "] & %s", d->test == CLAIMS_EQUAL ? "" : d->test == CLAIMS_ABOVE ? "$>$ " : "$<$ ");
        claims_tex_num(f, d->paper);
        fprintf(f, " & %s", r[c].verdict);
        if (isfinite(r[c].n_needed) && r[c].verdict[0] == 'u')
            fprintf(f, "\\newline (n $\\approx$ %.0f)", r[c].n_needed);
        fprintf(f, " \\\\\n");
    }
    fprintf(f, "}\n");
}
