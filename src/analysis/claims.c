#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_rng.h>

#include "claims.h"
#include "rng.h"
#include "texnum.h"

#define CLAIMS_STAGE "claims"

/* ---- readings ----------------------------------------------------------- */

static double rd_lost(const record_t *r) { return (double)r->lost_pile; }
static double rd_displaced(const record_t *r) { return (double)r->displaced_pile; }
static double rd_thickness1(const record_t *r) { return r->thickness1; }
static double rd_porosity1(const record_t *r) { return r->porosity1; }
static double rd_lost_isolated(const record_t *r) { return (double)r->lost_pile_isolated; }
static double rd_displaced_literal(const record_t *r)
{
    return (double)(r->displaced_pile + r->displaced_pile_cluster);
}
static double rd_displaced_radial(const record_t *r) { return (double)r->displaced_pile_radial; }
static double rd_thickness1_pile(const record_t *r) { return r->thickness1_pile; }
static double rd_porosity1_pile(const record_t *r) { return r->porosity1_pile; }

/* docs/outcomes.md argues each reading from the paper's words; the first is
 * the default (the records' default columns). */
const claims_reading claims_readings[] = {
    {"", "default", "lost: no chain of contacts to the surface (detached clusters lost); "
     "displaced: moved by more than 1 % of the distance to the centre; rim after: every kept "
     "grain, the projectile's too; crossover of the mean fractions", 0,
     rd_lost, rd_displaced, rd_thickness1, rd_porosity1, 0},
    {"LostIsolated", "lost: touching nothing",
     "lost only when a grain touches neither the surface nor any grain (the words read "
     "literally); grains of detached clusters stay, displaced if they moved",
     CLAIMS_USES_LOST, rd_lost_isolated, rd_displaced_literal, rd_thickness1, rd_porosity1, 0},
    {"Radial", "displaced: radial change",
     "displaced when the distance to the chondrule centre changes by more than 1 % of it",
     CLAIMS_USES_DISPLACED, rd_lost, rd_displaced_radial, rd_thickness1, rd_porosity1, 0},
    {"PileOnly", "rim without projectile",
     "the rim after of the kept pile grains alone (height and porosity without the "
     "projectile's grains)", CLAIMS_USES_RIM, rd_lost, rd_displaced, rd_thickness1_pile,
     rd_porosity1_pile, 0},
    {"Counts", "crossover in counts",
     "the crossover of the mean numbers of displaced and lost grains (the text's \"average "
     "number\") instead of the mean fractions (Fig. 3's axis)", CLAIMS_USES_CROSSOVER, rd_lost,
     rd_displaced, rd_thickness1, rd_porosity1, 1},
};
const size_t claims_nreadings = sizeof claims_readings / sizeof claims_readings[0];

/* ---- statistics over a sample ------------------------------------------- */

typedef double (*claims_f)(const claims_reading *rd, const record_t *r);

/* Weighted mean of f(row) over the rows where f is finite. */
static double claims_wmean(const claims_sample *s, claims_f f)
{
    double sw = 0, swy = 0;
    for (size_t i = 0; i < s->n; i++) {
        double y = f(s->rd, s->row[i]);
        if (!isfinite(y)) continue;
        sw += s->w[i];
        swy += s->w[i] * y;
    }
    return sw > 0 ? swy / sw : NAN;
}

/* %, 100 (t1 - t0) / t0 and phi1 - phi0 under the reading (stats.h's
 * stats_thickness_change_pct and stats_porosity_change for the default). */
static double claims_dthick(const claims_reading *rd, const record_t *r)
{
    return r->thickness0 > 0 ? 100 * (rd->thickness1(r) - r->thickness0) / r->thickness0 : NAN;
}
static double claims_dpor(const claims_reading *rd, const record_t *r)
{
    return rd->porosity1(r) - r->porosity0;
}

static double f_dthick(const claims_reading *rd, const record_t *r) { return claims_dthick(rd, r); }
static double f_abs_dthick(const claims_reading *rd, const record_t *r)
{
    return fabs(claims_dthick(rd, r));
}
static double f_dpor(const claims_reading *rd, const record_t *r) { return claims_dpor(rd, r); }
static double f_por_up(const claims_reading *rd, const record_t *r)
{
    double d = claims_dpor(rd, r);
    return isfinite(d) ? d > 0 : NAN;
}
/* The weighted share of impacts whose rim height rises by more than min_pct
 * percent under the sample's reading. */
static double claims_share_rise(const claims_sample *s, double min_pct)
{
    double sw = 0, swy = 0;
    for (size_t i = 0; i < s->n; i++) {
        double d = claims_dthick(s->rd, s->row[i]);
        if (!isfinite(d)) continue;
        sw += s->w[i];
        swy += s->w[i] * (d > min_pct);
    }
    return sw > 0 ? swy / sw : NAN;
}

static double f_any_lost(const claims_reading *rd, const record_t *r) { return rd->lost(r) > 0; }
static double f_size_ratio(const claims_reading *rd, const record_t *r)
{
    (void)rd;   /* the mean radius is recorded for the default reading's lost grains */
    return r->lost_pile > 0 && r->mean_r_kept > 0 ? r->mean_r_lost / r->mean_r_kept : NAN;
}

static double s_abs_dthick(const claims_sample *s) { return claims_wmean(s, f_abs_dthick); }
static double s_dthick(const claims_sample *s) { return claims_wmean(s, f_dthick); }
static double s_dpor(const claims_sample *s) { return claims_wmean(s, f_dpor); }
static double s_por_up(const claims_sample *s) { return claims_wmean(s, f_por_up); }
static double s_height_up(const claims_sample *s) { return claims_share_rise(s, 0.0); }
static double s_any_lost(const claims_sample *s) { return claims_wmean(s, f_any_lost); }
/* HeightUp's share counting only rises beyond claims.height_resolution. */
static double s_height_up_resolved(const claims_sample *s)
{
    return claims_share_rise(s, 100 * s->p->claims_height_resolution);
}
static double s_size_ratio(const claims_sample *s) { return claims_wmean(s, f_size_ratio); }

/* Weighted least-squares slope of the thickness change (%) against the
 * incidence angle (deg). */
static double s_angle_slope(const claims_sample *s)
{
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < s->n; i++) {
        double y = claims_dthick(s->rd, s->row[i]);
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
        swy[agg] += s->w[i] * s->rd->lost(s->row[i]);
    }
    return sw[0] > 0 && sw[1] > 0 ? swy[1] / sw[1] - swy[0] / sw[0] : NAN;
}

/* The KE where the mean displaced quantity overtakes the lost one, on the
 * stats bins, as dustrim-stats' summary defines it (stats.h): fractions of
 * the pile's grains, or counts under the "Counts" reading. */
static double s_crossover(const claims_sample *s)
{
    size_t n = s->n;
    double *x = malloc((n ? n : 1) * 4 * sizeof *x);
    if (!x) return NAN;
    double *yd = x + n, *yl = yd + n, *w = yl + n;
    for (size_t i = 0; i < n; i++) {
        const record_t *r = s->row[i];
        double scale = s->rd->crossover_counts ? 1.0 : (double)r->pile_count;
        x[i] = r->ke;
        yd[i] = r->pile_count > 0 ? s->rd->displaced(r) / scale : NAN;
        yl[i] = r->pile_count > 0 ? s->rd->lost(r) / scale : NAN;
        w[i] = s->w[i];
    }
    double v = stats_crossover(s->p, x, yd, yl, w, n);
    free(x);
    return v;
}

/* ---- the paper's claims (its section 3 and conclusions) ---------------------- */

const claims_def claims_defs[] = {
    {"LittleChange", "Sec. 3 / conclusions", "below 1e-12 J the rim hardly changes",
     "mean |thickness change|", "%", 0, 1e-12, CLAIMS_BELOW, 1.0, s_abs_dthick,
     CLAIMS_USES_RIM, 0, NULL},
    {"CompactHeight", "Sec. 3", "1e-12 to 1e-10 J compacts the rim: its height falls",
     "mean thickness change", "%", 1e-12, 1e-10, CLAIMS_BELOW, 0.0, s_dthick, CLAIMS_USES_RIM, 0, NULL},
    {"CompactPorosity", "Sec. 3", "1e-12 to 1e-10 J compacts the rim: its porosity falls",
     "mean porosity change", "1", 1e-12, 1e-10, CLAIMS_BELOW, 0.0, s_dpor, CLAIMS_USES_RIM, 0, NULL},
    {"Disruption", "Sec. 3", "above 1e-8 J impacts disrupt the rim and expel grains",
     "share of impacts losing pile grains", "1", 1e-8, INFINITY, CLAIMS_ABOVE, 0.5, s_any_lost,
     CLAIMS_USES_LOST, 1, NULL},
    {"CrushHeight", "Sec. 3", "above 2e-8 J more than 80 % of the rim height is lost",
     "mean thickness change", "%", 2e-8, INFINITY, CLAIMS_BELOW, -80.0, s_dthick,
     CLAIMS_USES_RIM, 0, NULL},
    {"Crossover", "Sec. 3", "displaced grains outnumber lost ones above 5e-9 J",
     "KE where the displaced fraction overtakes the lost one", "J", 0, INFINITY, CLAIMS_EQUAL,
     5e-9, s_crossover, CLAIMS_USES_LOST | CLAIMS_USES_DISPLACED | CLAIMS_USES_CROSSOVER, 0, NULL},
    {"LostLarger", "Sec. 3", "the grains lost are the larger ones (above 1e-11 J)",
     "mean r_lost / r_kept", "1", 1e-11, INFINITY, CLAIMS_ABOVE, 1.0, s_size_ratio, 0, 0, NULL},
    {"HeadOnCrush", "Sec. 3, Fig. 11", "head-on impacts crush most (above 1e-11 J)",
     "slope of thickness change against incidence angle", "%/deg", 1e-11, INFINITY,
     CLAIMS_ABOVE, 0.0, s_angle_slope, CLAIMS_USES_RIM, 0, NULL},
    {"PorosityUp", "Sec. 3", "31 % of impacts above 1e-11 J raise the porosity",
     "share of impacts raising porosity", "1", 1e-11, INFINITY, CLAIMS_EQUAL, 0.31, s_por_up,
     CLAIMS_USES_RIM, 1, NULL},
    {"HeightUp", "Sec. 3", "3 % of impacts above 1e-11 J raise the height",
     "share of impacts raising thickness", "1", 1e-11, INFINITY, CLAIMS_EQUAL, 0.03,
     s_height_up, CLAIMS_USES_RIM, 1, s_height_up_resolved},
    {"AggregatesMore", "Sec. 3, Fig. 5", "below 1e-10 J aggregates remove more grains than "
     "monomers", "mean lost grains, aggregates minus monomers", "1", 0, 1e-10, CLAIMS_ABOVE, 0.0,
     s_agg_minus_mono, CLAIMS_USES_LOST, 0, NULL},
};
const size_t claims_ndefs = sizeof claims_defs / sizeof claims_defs[0];

/* Row k of claims_evaluate's output: its claim and reading (k <
 * claims_nrows()); the bootstrap stream of a row is its claim's index for
 * the default reading (as before readings existed) and claim + CLAIMS_MAX *
 * reading otherwise, so that adding a reading changes no other row. */
static void claims_row_of(size_t k, size_t *c, size_t *rd)
{
    if (k < claims_ndefs) {
        *c = k;
        *rd = 0;
        return;
    }
    k -= claims_ndefs;
    for (size_t i = 0; i < claims_ndefs; i++)
        for (size_t j = 1; j < claims_nreadings; j++)
            if (claims_readings[j].concerns & claims_defs[i].uses) {
                if (k-- == 0) {
                    *c = i;
                    *rd = j;
                    return;
                }
            }
    *c = *rd = 0;   /* not reached for k < claims_nrows() */
}

void claims_row_which(size_t k, const claims_def **d, const claims_reading **rd)
{
    size_t c, ri;
    claims_row_of(k, &c, &ri);
    *d = &claims_defs[c];
    *rd = &claims_readings[ri];
}

double claims_stat_on(const stats_params *p, const claims_def *d, const claims_reading *rd,
                      const record_t *const *row, const double *w, size_t n)
{
    claims_sample s = {row, w, n, p, rd};
    return n ? d->stat(&s) : NAN;
}

int claims_log_scale(const claims_def *d) { return strcmp(d->units, "J") == 0; }

size_t claims_nrows(void)
{
    size_t n = claims_ndefs;
    for (size_t i = 0; i < claims_ndefs; i++)
        for (size_t j = 1; j < claims_nreadings; j++)
            n += (claims_readings[j].concerns & claims_defs[i].uses) != 0;
    return n;
}

/* ---- bootstrap and verdict ---------------------------------------------------- */

void claims_wilson(double p, double n, double *lo, double *hi)
{
    if (!(n > 0) || !isfinite(p)) {
        *lo = *hi = NAN;
        return;
    }
    double z = gsl_cdf_ugaussian_Pinv(0.975), z2n = z * z / n;
    double mid = (p + z2n / 2) / (1 + z2n);
    double half = z / (1 + z2n) * sqrt(p * (1 - p) / n + z2n / (4 * n));
    *lo = fmax(0, mid - half);
    *hi = fmin(1, mid + half);
}

static int claims_cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void claims_judge(const stats_params *p, claims_row *r)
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

/* Every row's statistic, interval and verdict under p's population. */
static int claims_eval_rows(const stats_params *p, const record_t *rows, size_t n,
                            claims_row *out, int resolved, err_t *e)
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
    const size_t nrows = claims_nrows();
    if (nrows > CLAIMS_MAX) {
        st = err_set(e, ERR_RUNTIME, "claims: %zu rows exceed CLAIMS_MAX %d", nrows, CLAIMS_MAX);
        goto out;
    }
    for (size_t row = 0; row < nrows && st == ERR_OK; row++) {
        size_t c, ri;
        claims_row_of(row, &c, &ri);
        const claims_def *d = &claims_defs[c];
        const claims_reading *rd = &claims_readings[ri];
        claims_row *r = &out[row];
        memset(r, 0, sizeof *r);
        r->def = d;
        r->reading = rd;
        snprintf(r->id, sizeof r->id, "%s%s", d->id, rd->name);
        /* resolved: the statistic counting only changes beyond the
         * resolution, for the claims that have one */
        claims_stat stat = resolved ? d->stat_resolved : d->stat;
        if (!stat) continue;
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
        claims_sample s = {sel, w, m, p, rd};
        r->ours = m ? stat(&s) : NAN;
        r->lo = r->hi = NAN;
        if (m > 0) {
            /* Each claim its own stream: adding a claim changes no other. */
            gsl_rng *g = rng_stream((uint64_t)p->claims_seed, CLAIMS_STAGE,
                                    c + (size_t)CLAIMS_MAX * ri, e);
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
                claims_sample t = {res, wr, m, p, rd};
                double v = stat(&t);
                if (isfinite(v)) boot[nb++] = v;
            }
            gsl_rng_free(g);
            /* An interval only where most resamples define the statistic;
             * a share's is Wilson's on n_eff (the bootstrap's shrinks to a
             * point when every impact, or none, counts). */
            if (d->share) {
                claims_wilson(r->ours, r->n_eff, &r->lo, &r->hi);
            } else if (2 * nb > (size_t)p->claims_bootstrap) {
                qsort(boot, nb, sizeof *boot, claims_cmp);
                r->lo = boot[(size_t)floor(0.025 * (double)(nb - 1))];
                r->hi = boot[(size_t)ceil(0.975 * (double)(nb - 1))];
            }
        }
        claims_judge(p, r);
    }
out:
    free(sel);
    free(res);
    free(w);
    free(wr);
    free(boot);
    return st;
}

/* ---- diagnosis ---------------------------------------------------------------- */

const claims_reason claims_reasons[] = {
    {"agrees", "the claim agrees: nothing to explain"},
    {"few", "untestable: the range holds fewer collisions (or test rows, or runs) than "
     "claims.min_n"},
    {"undefined", "untestable: the statistic or its interval is not defined on this run"},
    {"straddles", "untestable: the interval contains the paper's bound; n_needed collisions "
     "would decide it"},
    {"reading", "disagrees under the default reading but agrees under another reading of the "
     "paper's definitions (docs/outcomes.md): the verdict rests on the definition"},
    {"population", "disagrees for the population of population.law but agrees weighted to the "
     "other speed law: the speed law decides it (docs/campaign.md)"},
    {"resolution", "the share of impacts raising the height disagrees, but agrees when rises "
     "smaller than claims.height_resolution of the height (on a 50 um rim the radius of the "
     "smallest grains) are not counted as raised"},
    {"reading_resolution", "agrees only under another reading and counting only rises beyond "
     "claims.height_resolution, both together"},
    {"duration", "the campaign's impacts were followed for less than claims.paper_t_end: the "
     "rims are judged before they settle"},
    {"size", "learning claims: the forests learnt from fewer impacts than the paper's "
     "claims.paper_collisions"},
    {"proxy", "the impact energy's rank: a factor of it (the speed or the projectile's mass, "
     "KE = m v^2 / 2) ranks first instead, so the forest splits on the factor"},
    {"library", "learning claims: no impact of the campaign could reach the paper's value "
     "(the largest projectile is lighter than the paper's largest gain)"},
    {"domain", "growth claims: the runs queried the forest outside its training range more "
     "often than claims.max_outside (docs/growth.md)"},
    {"stands", "none of the checks explains it: the disagreement holds under every reading, "
     "both speed laws and the paper's simulated time"},
};
const size_t claims_nreasons = sizeof claims_reasons / sizeof claims_reasons[0];

const claims_reason *claims_reason_find(const char *code)
{
    for (size_t k = 0; code && k < claims_nreasons; k++)
        if (strcmp(claims_reasons[k].code, code) == 0) return &claims_reasons[k];
    return NULL;
}

/* Does another reading of row c's claim agree counting only rises beyond
 * the resolution? */
static int claims_other_res_agrees(const claims_row *r, size_t n, size_t c)
{
    for (size_t k = 0; k < n; k++)
        if (k != c && r[k].def == r[c].def && r[k].res_verdict && r[k].res_verdict[0] == 'a')
            return 1;
    return 0;
}

void claims_diagnose(const stats_params *p, claims_row *r, size_t n)
{
    for (size_t c = 0; c < n; c++) {
        claims_row *x = &r[c];
        x->agrees_under = NULL;
        for (size_t k = 0; k < n; k++)
            if (k != c && r[k].def == x->def && r[k].verdict[0] == 'a') {
                x->agrees_under = r[k].reading->name[0] ? r[k].reading->name : "default";
                break;
            }
        if (x->verdict[0] == 'a') x->reason = "agrees";
        else if (x->verdict[0] == 'u')
            x->reason = x->n < (size_t)p->claims_min_n ? "few"
                        : isfinite(x->ours) && isfinite(x->lo) && isfinite(x->hi) ? "straddles"
                                                                                   : "undefined";
        else if (x->agrees_under) x->reason = "reading";
        else if (x->law_verdict && x->law_verdict[0] == 'a') x->reason = "population";
        else if (x->res_verdict && x->res_verdict[0] == 'a') x->reason = "resolution";
        else if (claims_other_res_agrees(r, n, c)) x->reason = "reading_resolution";
        else if (x->t_sim < x->t_paper) x->reason = "duration";
        else x->reason = "stands";
    }
}

int claims_evaluate(const stats_params *p, const record_t *rows, size_t n, claims_row *out,
                    err_t *e)
{
    ERR_TRY(claims_eval_rows(p, rows, n, out, 0, e));
    const size_t nrows = claims_nrows();
    /* the campaign's simulated time: its longest impact (runs end earlier only
     * through the quiet stop, docs/engine.md) */
    double t_sim = NAN;
    for (size_t i = 0; i < n; i++)
        if (rows[i].status == 0 && !(rows[i].t_stop <= t_sim)) t_sim = rows[i].t_stop;
    const char *other = strcmp(p->population, "log") == 0       ? "uniform"
                        : strcmp(p->population, "uniform") == 0 ? "log"
                                                                : NULL;
    claims_row *alt = malloc(2 * nrows * sizeof *alt), *res = alt + nrows;
    if (!alt) return err_set(e, ERR_RUNTIME, "out of memory for the claims' diagnosis");
    int st = claims_eval_rows(p, rows, n, res, 1, e);
    if (st == ERR_OK && other) {
        stats_params q = *p;
        snprintf(q.population, sizeof q.population, "%s", other);
        st = claims_eval_rows(&q, rows, n, alt, 0, e);
    }
    if (st != ERR_OK) {
        free(alt);
        return st;
    }
    for (size_t k = 0; k < nrows; k++) {
        claims_row *r = &out[k];
        r->t_sim = t_sim;
        r->t_paper = p->claims_paper_t_end;
        r->outside = NAN;
        r->law = other;
        r->law_ours = other ? alt[k].ours : NAN;
        r->law_lo = other ? alt[k].lo : NAN;
        r->law_hi = other ? alt[k].hi : NAN;
        r->law_n_eff = other ? alt[k].n_eff : NAN;
        r->law_verdict = other ? alt[k].verdict : NULL;
        int has = r->def->stat_resolved != NULL;
        r->res_ours = has ? res[k].ours : NAN;
        r->res_lo = has ? res[k].lo : NAN;
        r->res_hi = has ? res[k].hi : NAN;
        r->res_verdict = has ? res[k].verdict : NULL;
        r->res_threshold = has ? p->claims_height_resolution : NAN;
    }
    free(alt);
    claims_diagnose(p, out, nrows);
    return ERR_OK;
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
    return claims_write_table_cols(r, n, label, path, NULL, e);
}

int claims_write_table_cols(const claims_row *r, size_t n, const char *label, const char *path,
                            const claims_cols *x, err_t *e)
{
    FILE *f;
    ofile_t of;
    ERR_TRY(stats_text_open(&of, path, &f, e));
    fprintf(f, "# %s\n# the paper's claims, tested (docs/analysis.md, \"Claims\")\n", label);
    fprintf(f, "# 1 id  2 ke_lo (J)  3 ke_hi (J)  4 n  5 n_eff  6 ours  7 lo95  8 hi95  "
               "9 paper  10 test (equal: paper inside our interval; above/below: our interval "
               "beyond the paper's bound)  11 verdict  12 n_needed  13 reading "
               "(docs/outcomes.md)  14 reason (below)  15 law (the other speed law, - none)  "
               "16 law_ours  17 law_lo95  18 law_hi95  19 law_n_eff  20 law_verdict  "
               "21 agrees_under (another reading that agrees, - none)  22 t_sim (s, longest "
               "simulated impact)  23 outside (share of forest queries outside the training "
               "range, growth claims)  24 res_ours (counting only rises beyond claims.height_resolution)  "
               "25 res_lo95  26 res_hi95  27 res_verdict (- none)\n");
    for (size_t j = 0; x && j < x->ncol; j++)
        fprintf(f, "# %zu %s: %s\n", CLAIMS_NCOL + 1 + j, x->name[j], x->doc[j]);
    int alt = 0;
    for (size_t c = 0; c < n; c++) {
        alt |= r[c].reading->name[0] != 0;
        if (!r[c].reading->name[0])
            fprintf(f, "# %s: %s (%s); %s, in %s\n", r[c].def->id, r[c].def->text,
                    r[c].def->where, r[c].def->statistic, r[c].def->units);
    }
    for (size_t k = 0; alt && k < claims_nreadings; k++)
        fprintf(f, "# reading %s: %s\n", k ? claims_readings[k].name : "default",
                claims_readings[k].doc);
    for (size_t k = 0; k < claims_nreasons; k++)
        fprintf(f, "# reason %s: %s\n", claims_reasons[k].code, claims_reasons[k].doc);
    for (size_t c = 0; c < n; c++) {
        fprintf(f, "%s", r[c].id);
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
        fprintf(f, " %s", r[c].reading->name[0] ? r[c].reading->name : "default");
        fprintf(f, " %s %s", r[c].reason ? r[c].reason : "-", r[c].law ? r[c].law : "-");
        claims_put(f, r[c].law_ours);
        claims_put(f, r[c].law_lo);
        claims_put(f, r[c].law_hi);
        claims_put(f, r[c].law_n_eff);
        fprintf(f, " %s %s", r[c].law_verdict ? r[c].law_verdict : "-",
                r[c].agrees_under ? r[c].agrees_under : "-");
        claims_put(f, r[c].t_sim);
        claims_put(f, r[c].outside);
        claims_put(f, r[c].res_ours);
        claims_put(f, r[c].res_lo);
        claims_put(f, r[c].res_hi);
        fprintf(f, " %s", r[c].res_verdict ? r[c].res_verdict : "-");
        for (size_t j = 0; x && j < x->ncol; j++) fprintf(f, " %s", x->cell[c * x->ncol + j]);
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

/* The paragraph of one disagreeing claim (docs/outcomes.md, "Why a claim
 * disagrees"): its numbers, each check's evidence, and the sentence of its
 * reason.  Every number is a macro of this file (or, for the learning
 * claims' "size" and "library", of dustrim-mlclaims' own macros). */
static void claims_why_one(const claims_row *r, size_t n, size_t c, const char *set, FILE *f)
{
    const claims_row *x = &r[c];
    const claims_def *d = x->def;
    const char *verb[] = {"agrees", "disagrees", "cannot be tested"};
    fprintf(f, "\\paragraph{%c", toupper((unsigned char)d->text[0]));
    claims_tex_text(f, d->text + 1);
    fprintf(f, ".} This run gives \\Claim%sOurs{} [\\Claim%sLo, \\Claim%sHi]", x->id, x->id,
            x->id);
    if (strcmp(d->units, "1") != 0) {
        fprintf(f, " ");
        claims_tex_text(f, d->units);
    }
    fprintf(f, " ($n = \\Claim%sN$); the specification's %s ", x->id,
            d->test == CLAIMS_EQUAL ? "value is" : d->test == CLAIMS_ABOVE ? "bound is $>$"
                                                                           : "bound is $<$");
    claims_tex_num(f, d->paper);
    fprintf(f, ".");
    for (size_t k = 0; k < n; k++) {
        if (r[k].def != d || k == c || !r[k].reading->name[0]) continue;
        const char *v = r[k].verdict;
        fprintf(f, " Read with \\emph{");
        claims_tex_text(f, r[k].reading->label);
        fprintf(f, "} it is \\Claim%sOurs{} [\\Claim%sLo, \\Claim%sHi] and %s", r[k].id, r[k].id,
                r[k].id, v[0] == 'a' ? verb[0] : v[0] == 'd' ? verb[1] : verb[2]);
        if (r[k].res_verdict) {
            const char *u = r[k].res_verdict;
            fprintf(f, "; without rises of less than \\%sHeightResolutionPct\\,\\%% of the "
                       "height, \\Claim%sResOurs{} [\\Claim%sResLo, \\Claim%sResHi], and %s",
                    set, r[k].id, r[k].id, r[k].id,
                    u[0] == 'a' ? verb[0] : u[0] == 'd' ? verb[1] : verb[2]);
        }
        fprintf(f, ".");
    }
    if (x->law) {
        const char *v = x->law_verdict;
        fprintf(f, " Weighted to %s speeds it is \\Claim%sLawOurs{} [\\Claim%sLawLo, "
                   "\\Claim%sLawHi] (effective sample \\Claim%sLawNEff) and %s.",
                strcmp(x->law, "log") == 0 ? "log-uniform" : x->law, x->id, x->id, x->id, x->id,
                v[0] == 'a' ? verb[0] : v[0] == 'd' ? verb[1] : verb[2]);
    }
    if (x->res_verdict) {
        const char *v = x->res_verdict;
        fprintf(f, " Counting only rises of more than \\%sHeightResolutionPct\\,\\%% of the "
                   "height (less than a grain on a typical rim), it is \\Claim%sResOurs{} [\\Claim%sResLo, "
                   "\\Claim%sResHi] and %s.", set, x->id, x->id, x->id,
                v[0] == 'a' ? verb[0] : v[0] == 'd' ? verb[1] : verb[2]);
    }
    if (isfinite(x->outside))
        fprintf(f, " Of the forest queries of these runs, \\Claim%sOutsidePct\\,\\%% lay outside "
                   "the forest's training range.", x->id);
    if (x->note) fprintf(f, " %s", x->note);
    const char *why = x->reason ? x->reason : "";
    if (strcmp(why, "reading") == 0)
        fprintf(f, " The verdict therefore rests on which definition the specification meant.");
    else if (strcmp(why, "population") == 0)
        fprintf(f, " The speed law of the population, which the specification does not state, "
                   "decides the verdict.");
    else if (strcmp(why, "resolution") == 0)
        fprintf(f, " Most of the rises are smaller than a grain: the verdict rests on whether "
                   "the specification counted such a rise as a raised height.");
    else if (strcmp(why, "reading_resolution") == 0)
        fprintf(f, " Only the two together remove the difference: the verdict rests on the "
                   "definitions, which grains make the rim after and how large a rise counts.");
    else if (strcmp(why, "duration") == 0)
        fprintf(f, " The impacts were followed for \\%sTSimUs~$\\mu$s, the specification's for "
                   "\\%sPaperTEndUs~$\\mu$s: the rims are judged before they settle, the first "
                   "suspect.", set, set);
    else if (strcmp(why, "size") == 0)
        fprintf(f, " The first suspect is the size of the campaign: the forests learnt from "
                   "\\%sRows{} impacts, the specification's from about \\%sPaperCollisions.",
                set, set);
    else if (strcmp(why, "proxy") == 0)
        fprintf(f, " The speed and the projectile's mass make up the impact energy, and "
                   "impurity importances share the credit between correlated features: the "
                   "rank says which of them the trees split on, not which the outcomes "
                   "follow.");
    else if (strcmp(why, "library") == 0)
        fprintf(f, " No impact of this campaign can reach the specification's value: its "
                   "heaviest projectile has \\%sProjMassMaxNg~ng.", set);
    else if (strcmp(why, "domain") == 0)
        fprintf(f, " More than \\%sMaxOutsidePct\\,\\%% of the queries left the training range "
                   "(rim model \\texttt{\\%sRimModel}), so the growth comes from the forest's "
                   "extrapolation, not from impacts like those the campaign simulated.", set, set);
    else
        fprintf(f, " None of these checks removes the difference: it stands for this model, "
                   "these libraries and this campaign.");
    fprintf(f, "\n\n");
}

/* \<set>Why: the paragraphs of the disagreeing claims of the default
 * reading, in table order (empty when none disagrees), and the numbers
 * they share. */
static void claims_write_why(const claims_row *r, size_t n, const char *set, FILE *f)
{
    double t_sim = NAN, t_paper = NAN, res = NAN;
    const char *law = NULL;
    for (size_t c = 0; c < n; c++) {
        if (isfinite(r[c].res_threshold)) res = r[c].res_threshold;
        if (isfinite(r[c].t_sim)) t_sim = r[c].t_sim;
        if (r[c].t_paper > 0) t_paper = r[c].t_paper;
        if (r[c].law) law = r[c].law;
    }
    char name[64];
    snprintf(name, sizeof name, "%sTSimUs", set);
    texnum_macro(f, name, t_sim * 1e6, &claims_tex_style);
    snprintf(name, sizeof name, "%sPaperTEndUs", set);
    texnum_macro(f, name, t_paper * 1e6, &claims_tex_style);
    fprintf(f, "\\newcommand{\\%sOtherLaw}{%s}\n", set, law ? law : "none");
    snprintf(name, sizeof name, "%sHeightResolutionPct", set);
    texnum_macro(f, name, 100 * res, &claims_tex_style);
    fprintf(f, "\\newcommand{\\%sWhy}{%%\n", set);
    for (size_t c = 0; c < n; c++)
        if (!r[c].reading->name[0] && r[c].verdict[0] == 'd') claims_why_one(r, n, c, set, f);
    fprintf(f, "}\n");
}

void claims_write_macros(const claims_row *r, size_t n, FILE *f)
{
    claims_write_macros_set(r, n, "Claims", f);
}

void claims_write_macros_set(const claims_row *r, size_t n, const char *set, FILE *f)
{
    claims_write_macros_cols(r, n, set, NULL, f);
}

void claims_write_macros_cols(const claims_row *r, size_t n, const char *set,
                              const claims_cols *x, FILE *f)
{
    size_t agree = 0, disagree = 0, untest = 0, depends = 0;
    for (size_t c = 0; c < n; c++) {
        const char *id = r[c].id;
        claims_tex_macro(f, id, "Ours", r[c].ours);
        claims_tex_macro(f, id, "Lo", r[c].lo);
        claims_tex_macro(f, id, "Hi", r[c].hi);
        fprintf(f, "\\newcommand{\\Claim%sN}{%zu}\n", id, r[c].n);
        fprintf(f, "\\newcommand{\\Claim%sVerdict}{%s}\n", id, r[c].verdict);
        fprintf(f, "\\newcommand{\\Claim%sReason}{%s}\n", id, r[c].reason ? r[c].reason : "none");
        if (r[c].law) {
            claims_tex_macro(f, id, "LawOurs", r[c].law_ours);
            claims_tex_macro(f, id, "LawLo", r[c].law_lo);
            claims_tex_macro(f, id, "LawHi", r[c].law_hi);
            claims_tex_macro(f, id, "LawNEff", r[c].law_n_eff);
            fprintf(f, "\\newcommand{\\Claim%sLawVerdict}{%s}\n", id, r[c].law_verdict);
        }
        if (isfinite(r[c].outside)) claims_tex_macro(f, id, "OutsidePct", 100 * r[c].outside);
        if (r[c].res_verdict) {
            claims_tex_macro(f, id, "ResOurs", r[c].res_ours);
            claims_tex_macro(f, id, "ResLo", r[c].res_lo);
            claims_tex_macro(f, id, "ResHi", r[c].res_hi);
            fprintf(f, "\\newcommand{\\Claim%sResVerdict}{%s}\n", id, r[c].res_verdict);
        }
        if (r[c].reading->name[0]) continue;   /* the counts are the paper's claims' */
        agree += r[c].verdict[0] == 'a';
        disagree += r[c].verdict[0] == 'd';
        untest += r[c].verdict[0] == 'u';
        int differs = 0;
        for (size_t k = 0; k < n; k++)
            differs |= r[k].def == r[c].def && strcmp(r[k].verdict, r[c].verdict) != 0;
        depends += differs;
    }
    fprintf(f, "\\newcommand{\\%sAgree}{%zu}\n\\newcommand{\\%sDisagree}{%zu}\n"
               "\\newcommand{\\%sUntestable}{%zu}\n", set, agree, set, disagree, set, untest);
    fprintf(f, "\\newcommand{\\%sReadingDependent}{%zu}\n", set, depends);
    /* The body of the paper's claims table: claim, range, n, ours [interval],
     * paper, verdict; one line per claim of the default reading, with the
     * verdicts under the other readings that concern it below its own. */
    fprintf(f, "\\newcommand{\\%sTableRows}{%%\n", set);
    for (size_t c = 0; c < n; c++) {
        if (r[c].reading->name[0]) continue;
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
        for (size_t k = 0; k < n; k++) {
            if (r[k].def != d || !r[k].reading->name[0]) continue;
            fprintf(f, "\\newline {\\scriptsize ");
            claims_tex_text(f, r[k].reading->label);
            fprintf(f, ": %s}", r[k].verdict);
        }
        /* the extra cells of the claim's default row (those of the other
         * readings are in claims.dat) */
        for (size_t j = 0; x && x->tex && j < x->ncol; j++) fprintf(f, " & %s", x->tex[c * x->ncol + j]);
        fprintf(f, " \\\\\n");
    }
    fprintf(f, "}\n");
    claims_write_why(r, n, set, f);
}
