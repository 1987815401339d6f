/* stats: shard merging, binning, the section-3 tables and the summary
 * (definitions in stats.h and docs/analysis.md). */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "stats.h"
#include "texnum.h"

#define P(field) offsetof(stats_params, field)
static const conf_key stats_keys[] = {
    {"bins", "ke_min", CONF_REAL, "J", "1e-16", 1e-30, 1, NULL, P(ke_min),
     "lower edge of the log-spaced KE bins (paper Figs. 3-9: 1e-16 J)"},
    {"bins", "ke_max", CONF_REAL, "J", "1e-7", 1e-30, 1, NULL, P(ke_max),
     "upper edge of the KE bins (paper: 1e-7 J)"},
    {"bins", "ke_bins", CONF_INT, "1", "18", 1, STATS_MAX_BINS, NULL, P(ke_bins),
     "number of KE bins (18 over 9 decades: two per decade)"},
    {"bins", "min_count", CONF_INT, "1", "3", 1, 1e6, NULL, P(min_count),
     "a bin with fewer values is written as NaN (not drawn)"},
    {"map", "ke_bins", CONF_INT, "1", "9", 1, STATS_MAX_BINS, NULL, P(map_ke_bins),
     "log-spaced KE bins of the heat maps (paper Figs. 10-11), over bins.ke_min .. bins.ke_max"},
    {"map", "porosity_min", CONF_REAL, "1", "0.7", 0, 1, NULL, P(porosity_min),
     "original-porosity axis of the maps and the angle groups, lower end (piles: 0.73-0.98)"},
    {"map", "porosity_max", CONF_REAL, "1", "1", 0, 1, NULL, P(porosity_max),
     "original-porosity axis, upper end"},
    {"map", "porosity_bins", CONF_INT, "1", "5", 1, STATS_MAX_BINS, NULL, P(porosity_bins),
     "linear original-porosity bins of the maps"},
    {"map", "thickness_min", CONF_REAL, "m", "0", 0, 1, NULL, P(thickness_min),
     "original-thickness axis of the maps, lower end (piles: 10-118 um)"},
    {"map", "thickness_max", CONF_REAL, "m", "1.2e-4", 1e-9, 1, NULL, P(thickness_max),
     "original-thickness axis, upper end"},
    {"map", "thickness_bins", CONF_INT, "1", "6", 1, STATS_MAX_BINS, NULL, P(thickness_bins),
     "linear original-thickness bins of the maps"},
    {"angle", "angle_max", CONF_REAL, "rad", "0.5235987755982988", 1e-6, 1.5707963267948966,
     NULL, P(angle_max), "upper end of the incidence-angle axis (campaign: 0-30 degrees)"},
    {"angle", "angle_bins", CONF_INT, "1", "6", 1, STATS_MAX_BINS, NULL, P(angle_bins),
     "linear incidence-angle bins (6: 5 degrees each)"},
    {"angle", "ke_min", CONF_REAL, "J", "1e-11", 0, 1, NULL, P(angle_ke_min),
     "only impacts with KE above this enter the angle table (paper Fig. 11: 1e-11 J)"},
    {"angle", "porosity_groups", CONF_INT, "1", "3", 1, 20, NULL, P(porosity_groups),
     "original-porosity groups of the angle table, linear over map.porosity_min .. max"},
    {"claims", "high_ke", CONF_REAL, "J", "1e-11", 0, 1, NULL, P(high_ke),
     "KE above which the shares of impacts raising porosity and height are counted (paper: 1e-11 J)"},
    {"claims", "crush_ke", CONF_REAL, "J", "2e-8", 0, 1, NULL, P(crush_ke),
     "KE above which the mean height loss is quoted (paper: 2e-8 J, > 80 %)"},
    {"population", "law", CONF_STR, "", "log", 0, 0, "log|uniform|design", P(population),
     "the population every statistic describes: impact speeds log-uniform or uniform over the "
     "campaign's range (through the records' design weights), or the campaign's draws as they "
     "are (docs/campaign.md)"},
    {"claims", "bootstrap", CONF_INT, "1", "1000", 10, 1e6, NULL, P(claims_bootstrap),
     "bootstrap resamples behind each claim's 95 % interval (tables/claims.dat)"},
    {"claims", "seed", CONF_INT, "1", "20261219", 0, 9e18, NULL, P(claims_seed),
     "run seed of the claims' bootstrap streams"},
    {"claims", "min_n", CONF_INT, "1", "10", 1, 1e6, NULL, P(claims_min_n),
     "a claim whose KE range holds fewer collisions is untestable"},
    {"claims", "sensitivity_min_n", CONF_INT, "1", "4", 2, 1e6, NULL, P(claims_sens_min_n),
     "the sensitivity stage's reference cases in a claim's KE range needed to measure how a "
     "model change shifts its statistic (fewer: unmeasured; docs/analysis.md, \"Model "
     "sensitivity\")"},
    {"claims", "paper_t_end", CONF_REAL, "s", "5e-6", 1e-12, 1, NULL, P(claims_paper_t_end),
     "the paper's simulated time per impact (5 us): a disagreeing claim of a campaign whose "
     "impacts were followed for less is diagnosed \"duration\" (docs/outcomes.md)"},
    {"claims", "height_resolution", CONF_REAL, "1", "0.01", 0, 1, NULL,
     P(claims_height_resolution),
     "a rise of the rim height below this share of it (1 %: on a 50 um rim, the radius of the "
     "smallest grains, 0.5 um) is not a raised height in the diagnosis' \"resolution\" check of "
     "the share of impacts raising the height (docs/outcomes.md)"},
    {"claims", "paper_collisions", CONF_INT, "1", "6000", 1, 1e9, NULL,
     P(claims_paper_collisions),
     "the paper's campaign size (~6000 impacts): a disagreeing claim about the forests of a "
     "smaller campaign is diagnosed \"size\" (docs/analysis.md)"},
    {"claims", "max_outside", CONF_REAL, "1", "0.5", 0, 1, NULL, P(claims_max_outside),
     "a disagreeing growth claim whose runs queried the forest outside its training range more "
     "often than this share is diagnosed \"domain\" (docs/analysis.md)"},
    {"merge", "expected", CONF_INT, "1", "0", 0, 1e12, NULL, P(expected),
     "campaign size: indices 0 .. expected-1 are expected; 0 = unknown (gaps between the "
     "smallest and largest index are reported)"},
    {"synthetic", "collisions", CONF_INT, "1", "600", 1, 1e8, NULL, P(synth_collisions),
     "dustrim-synth-shards only: synthetic collisions to write"},
    {"synthetic", "shards", CONF_INT, "1", "4", 1, 10000, NULL, P(synth_shards),
     "dustrim-synth-shards only: shard files (contiguous index blocks)"},
    {"synthetic", "seed", CONF_INT, "1", "20261213", 0, 9e18, NULL, P(synth_seed),
     "dustrim-synth-shards only: run seed of the synthetic streams"},
};
#undef P

const conf_schema stats_schema = {
    "stats",
    "Read by `dustrim-stats` (merges the collision shards into outcomes.h5, writes the "
    "section-3 tables, the summary and the LaTeX macros; docs/analysis.md) and, section "
    "`[synthetic]` only, by `dustrim-synth-shards`.",
    stats_keys, sizeof stats_keys / sizeof stats_keys[0]};

int stats_check(const stats_params *p, err_t *e)
{
    if (!(p->ke_max > p->ke_min))
        return err_set(e, ERR_INPUT, "bins.ke_max: %g must exceed bins.ke_min %g", p->ke_max,
                       p->ke_min);
    if (!(p->porosity_max > p->porosity_min))
        return err_set(e, ERR_INPUT, "map.porosity_max: %g must exceed map.porosity_min %g",
                       p->porosity_max, p->porosity_min);
    if (!(p->thickness_max > p->thickness_min))
        return err_set(e, ERR_INPUT, "map.thickness_max: %g must exceed map.thickness_min %g",
                       p->thickness_max, p->thickness_min);
    return ERR_OK;
}

/* ---- binning ------------------------------------------------------------ */

void stats_log_edges(double lo, double hi, size_t nbins, double *edges)
{
    double a = log10(lo), b = log10(hi);
    for (size_t k = 0; k <= nbins; k++) edges[k] = pow(10, a + (b - a) * (double)k / (double)nbins);
    edges[0] = lo;
    edges[nbins] = hi;
}

void stats_lin_edges(double lo, double hi, size_t nbins, double *edges)
{
    for (size_t k = 0; k <= nbins; k++) edges[k] = lo + (hi - lo) * (double)k / (double)nbins;
    edges[nbins] = hi;
}

long stats_bin(const double *edges, size_t nbins, double x)
{
    if (!(x >= edges[0] && x <= edges[nbins])) return -1;
    size_t lo = 0, hi = nbins;   /* edges[lo] <= x < edges[hi] or x == edges[nbins] */
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (x >= edges[mid]) lo = mid;
        else hi = mid;
    }
    return (long)lo;
}

static int stats_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Percentile q (0..1) of sorted v, linear between order statistics. */
static double stats_quantile(const double *v, size_t n, double q)
{
    double h = q * (double)(n - 1);
    size_t i = (size_t)floor(h);
    if (i + 1 >= n) return v[n - 1];
    return v[i] + (h - (double)i) * (v[i + 1] - v[i]);
}

void stats_moments(double *v, size_t n, stats_moment *m)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(v[i])) v[k++] = v[i];
    m->n = k;
    m->n_eff = (double)k;
    if (k == 0) {
        m->mean = m->sem = m->p16 = m->median = m->p84 = NAN;
        return;
    }
    qsort(v, k, sizeof *v, stats_cmp_double);   /* also fixes the summation order */
    double s = 0;
    for (size_t i = 0; i < k; i++) s += v[i];
    m->mean = s / (double)k;
    double ss = 0;
    for (size_t i = 0; i < k; i++) ss += (v[i] - m->mean) * (v[i] - m->mean);
    m->sem = k > 1 ? sqrt(ss / (double)(k - 1) / (double)k) : 0;
    /* 16/84: the one-sigma quantiles of a normal distribution. */
    m->p16 = stats_quantile(v, k, 0.16);
    m->median = stats_quantile(v, k, 0.5);
    m->p84 = stats_quantile(v, k, 0.84);
}

static int stats_cmp_vw(const void *a, const void *b)
{
    const stats_vw *x = a, *y = b;
    return (x->v > y->v) - (x->v < y->v);
}

/* Weighted percentile q of p sorted by value: order statistic i sits at
 * c_i = w_0 + ... + w_{i-1} on a scale of length W - w_{k-1}, with linear
 * interpolation between neighbours; with every weight 1 this is
 * stats_quantile's placement (h = q (k - 1)) operation for operation. */
static double stats_wquantile(const stats_vw *p, size_t k, double wsum, double q)
{
    double h = q * (wsum - p[k - 1].w), c = 0;
    for (size_t i = 0; i + 1 < k; i++) {
        if (h < c + p[i].w) return p[i].v + (h - c) / p[i].w * (p[i + 1].v - p[i].v);
        c += p[i].w;
    }
    return p[k - 1].v;
}

void stats_wmoments(stats_vw *p, size_t n, stats_moment *m)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (isfinite(p[i].v) && p[i].w > 0) p[k++] = p[i];
    m->n = k;
    if (k == 0) {
        m->n_eff = 0;
        m->mean = m->sem = m->p16 = m->median = m->p84 = NAN;
        return;
    }
    qsort(p, k, sizeof *p, stats_cmp_vw);
    double sw = 0, sw2 = 0, swv = 0;
    for (size_t i = 0; i < k; i++) {
        sw += p[i].w;
        sw2 += p[i].w * p[i].w;
        swv += p[i].w * p[i].v;
    }
    m->mean = swv / sw;
    m->n_eff = sw * sw / sw2;
    double ss = 0;
    for (size_t i = 0; i < k; i++) ss += p[i].w * p[i].w * (p[i].v - m->mean) * (p[i].v - m->mean);
    m->sem = k > 1 && m->n_eff > 1 ? sqrt(ss / (sw * sw) * m->n_eff / (m->n_eff - 1)) : 0;
    m->p16 = stats_wquantile(p, k, sw, 0.16);
    m->median = stats_wquantile(p, k, sw, 0.5);
    m->p84 = stats_wquantile(p, k, sw, 0.84);
}

int stats_binned(const double *x, const double *y, const double *w, const unsigned char *mask,
                 size_t n, const double *edges, size_t nbins, size_t min_count, stats_moment *out,
                 err_t *e)
{
    double *buf = err_malloc(e, n ? n : 1, sizeof *buf, "bin values");
    stats_vw *pw = w ? err_malloc(e, n ? n : 1, sizeof *pw, "bin values") : NULL;
    if (!buf || (w && !pw)) {
        free(buf);
        return e->code;
    }
    for (size_t k = 0; k < nbins; k++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++)
            if ((!mask || mask[i]) && isfinite(y[i]) && stats_bin(edges, nbins, x[i]) == (long)k) {
                if (w) pw[m].v = y[i], pw[m].w = w[i];
                buf[m++] = y[i];
            }
        if (w) stats_wmoments(pw, m, &out[k]);
        else stats_moments(buf, m, &out[k]);
        if (out[k].n < min_count) {
            size_t keep = out[k].n;
            stats_moments(buf, 0, &out[k]);
            out[k].n = keep;
        }
    }
    free(buf);
    free(pw);
    return ERR_OK;
}

/* ---- merging ------------------------------------------------------------- */

typedef struct {
    int64_t index;
    size_t pos;
} stats_key;

static int stats_cmp_key(const void *a, const void *b)
{
    const stats_key *x = a, *y = b;
    if (x->index != y->index) return x->index < y->index ? -1 : 1;
    return (x->pos > y->pos) - (x->pos < y->pos);
}

static void stats_note_gap(stats_merge_report *rep, long long lo, long long hi)
{
    if (hi < lo) return;
    rep->missing += (size_t)(hi - lo + 1);
    if (rep->nmiss_list < STATS_REPORT_LIST) {
        rep->miss_lo[rep->nmiss_list] = lo;
        rep->miss_hi[rep->nmiss_list] = hi;
        rep->nmiss_list++;
    }
}

int stats_merge(record_t *rows, size_t n, long expected, size_t *nout, stats_merge_report *rep,
                err_t *e)
{
    memset(rep, 0, sizeof *rep);
    rep->first_conflict = -1;
    rep->rows_in = n;
    *nout = 0;
    if (n == 0) {
        if (expected > 0) stats_note_gap(rep, 0, expected - 1);
        return ERR_OK;
    }
    stats_key *key = err_malloc(e, n, sizeof *key, "merge keys");
    record_t *tmp = err_malloc(e, n, sizeof *tmp, "merge rows");
    if (!key || !tmp) {
        free(key);
        free(tmp);
        return e->code;
    }
    for (size_t i = 0; i < n; i++) {
        key[i].index = rows[i].index;
        key[i].pos = i;
    }
    qsort(key, n, sizeof *key, stats_cmp_key);
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        const record_t *r = &rows[key[i].pos];
        if (m > 0 && tmp[m - 1].index == r->index) {
            rep->duplicates++;
            /* cpu_s measures the machine: a rerun of one collision differs in it alone */
            record_t x = tmp[m - 1], y = *r;
            x.cpu_s = y.cpu_s = 0;
            if (memcmp(&x, &y, sizeof x) != 0 && rep->conflicts++ == 0)
                rep->first_conflict = r->index;
            if (rep->ndup_list < STATS_REPORT_LIST &&
                (rep->ndup_list == 0 || rep->dup_first[rep->ndup_list - 1] != r->index))
                rep->dup_first[rep->ndup_list++] = r->index;
            continue;
        }
        if (expected > 0 && (r->index < 0 || r->index >= expected)) rep->out_of_range++;
        tmp[m++] = *r;
    }
    memcpy(rows, tmp, m * sizeof *rows);
    free(tmp);
    free(key);
    /* Gaps: against 0 .. expected-1 when the campaign size is known, else
     * between the smallest and the largest index present. */
    long long lo = expected > 0 ? 0 : rows[0].index;
    long long prev = lo - 1;
    for (size_t i = 0; i < m; i++) {
        long long ix = rows[i].index;
        if (expected > 0 && ix >= expected) break;
        if (ix < lo) continue;
        stats_note_gap(rep, prev + 1, ix - 1);
        prev = ix;
    }
    if (expected > 0) stats_note_gap(rep, prev + 1, expected - 1);
    rep->rows_out = m;
    *nout = m;
    return ERR_OK;
}

/* ---- derived quantities ---------------------------------------------------- */

double stats_thickness_change_pct(const record_t *r)
{
    return r->thickness0 > 0 ? 100 * (r->thickness1 - r->thickness0) / r->thickness0 : NAN;
}

double stats_porosity_change(const record_t *r) { return r->porosity1 - r->porosity0; }

static double stats_frac(int64_t count, int64_t total)
{
    return total > 0 ? (double)count / (double)total : NAN;
}

/* Columns derived from the rows; one array each, NaN where undefined. */
enum {
    Q_KE, Q_DISP_FRAC, Q_LOST_FRAC, Q_DISP_N, Q_LOST_N, Q_RANGE_D, Q_RANGE_L, Q_RANGE_D_NORM,
    Q_RANGE_L_NORM, Q_DTHICK, Q_DPOR, Q_POR_UP, Q_THICK_UP, Q_R_LOST, Q_R_KEPT, Q_POR0, Q_THICK0,
    Q_ANGLE, Q_COUNT
};

typedef struct {
    size_t n;
    double *q[Q_COUNT];
    double *w;                /* 1, design weight of each row towards the population; NULL: none */
    unsigned char *ok, *mono, *agg;
} stats_cols;

static void stats_cols_free(stats_cols *c)
{
    for (int k = 0; k < Q_COUNT; k++) free(c->q[k]);
    free(c->w);
    free(c->ok);
    free(c->mono);
    free(c->agg);
}

void stats_population_text(const stats_params *p, char *buf, size_t n)
{
    if (strcmp(p->population, "design") == 0)
        snprintf(buf, n, "design (the campaign's draws, unweighted)");
    else
        snprintf(buf, n, "%s (speeds %s over the campaign's range, through the design weights "
                 "w_%s)", p->population, strcmp(p->population, "log") ? "uniform" : "log-uniform",
                 p->population);
}

/* The design weight of a row towards the population p->population names
 * (design.h); the "design" population takes the draws as they are. */
static double stats_weight(const stats_params *p, const record_t *r)
{
    return strcmp(p->population, "uniform") == 0 ? r->w_uniform : r->w_log;
}

double stats_row_weight(const stats_params *p, const record_t *r)
{
    return strcmp(p->population, "design") == 0 ? 1.0 : stats_weight(p, r);
}

static int stats_cols_make(const stats_params *p, const record_t *rows, size_t n, stats_cols *c,
                           err_t *e)
{
    memset(c, 0, sizeof *c);
    c->n = n;
    size_t m = n ? n : 1;
    for (int k = 0; k < Q_COUNT; k++)
        if (!(c->q[k] = err_malloc(e, m, sizeof(double), "table column"))) goto fail;
    if (strcmp(p->population, "design") != 0) {
        if (!(c->w = err_malloc(e, m, sizeof(double), "weight column"))) goto fail;
        for (size_t i = 0; i < n; i++) {
            c->w[i] = stats_weight(p, &rows[i]);
            if (!(c->w[i] > 0 && isfinite(c->w[i]))) {
                err_set(e, ERR_INPUT, "collision %lld: design weight w_%s = %g is not positive "
                        "(population.law = %s needs the campaign's weights)",
                        (long long)rows[i].index, p->population, c->w[i], p->population);
                goto fail;
            }
        }
    }
    if (!(c->ok = err_malloc(e, m, 1, "row mask")) || !(c->mono = err_malloc(e, m, 1, "row mask")) ||
        !(c->agg = err_malloc(e, m, 1, "row mask")))
        goto fail;
    for (size_t i = 0; i < n; i++) {
        const record_t *r = &rows[i];
        double **q = c->q;
        c->ok[i] = r->status == 0;
        c->mono[i] = c->ok[i] && r->proj_kind == 0;
        c->agg[i] = c->ok[i] && r->proj_kind != 0;
        q[Q_KE][i] = r->ke;
        q[Q_DISP_FRAC][i] = stats_frac(r->displaced_pile, r->pile_count);
        q[Q_LOST_FRAC][i] = stats_frac(r->lost_pile, r->pile_count);
        q[Q_DISP_N][i] = (double)r->displaced_pile;
        q[Q_LOST_N][i] = (double)r->lost_pile;
        /* A range exists only where some grain was affected. */
        q[Q_RANGE_D][i] = r->displaced_pile > 0 ? r->range_displaced : NAN;
        q[Q_RANGE_L][i] = r->lost_pile > 0 ? r->range_lost : NAN;
        q[Q_RANGE_D_NORM][i] = r->r_sigma > 0 ? q[Q_RANGE_D][i] / r->r_sigma : NAN;
        q[Q_RANGE_L_NORM][i] = r->r_sigma > 0 ? q[Q_RANGE_L][i] / r->r_sigma : NAN;
        q[Q_DTHICK][i] = stats_thickness_change_pct(r);
        q[Q_DPOR][i] = stats_porosity_change(r);
        q[Q_POR_UP][i] = isfinite(q[Q_DPOR][i]) ? (q[Q_DPOR][i] > 0) : NAN;
        q[Q_THICK_UP][i] = isfinite(q[Q_DTHICK][i]) ? (q[Q_DTHICK][i] > 0) : NAN;
        q[Q_R_LOST][i] = r->lost_pile > 0 ? r->mean_r_lost : NAN;
        q[Q_R_KEPT][i] = r->mean_r_kept;
        q[Q_POR0][i] = r->porosity0;
        q[Q_THICK0][i] = r->thickness0;
        q[Q_ANGLE][i] = r->angle;
    }
    return ERR_OK;
fail:
    stats_cols_free(c);
    return e->code;
}

/* ---- text output ----------------------------------------------------------- */

int stats_text_open(ofile_t *o, const char *path, FILE **f, err_t *e)
{
    ERR_TRY(ofile_open(o, path, e));
    *f = o->fp;
    return ERR_OK;
}

int stats_text_commit(ofile_t *o, err_t *e) { return ofile_commit(o, e); }

static void stats_put(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, " %.6g", v);
    else fprintf(f, " NaN");
}

static void stats_put_moment(FILE *f, const stats_moment *m)
{
    fprintf(f, " %zu", m->n);
    stats_put(f, m->mean);
    stats_put(f, m->sem);
    stats_put(f, m->p16);
    stats_put(f, m->median);
    stats_put(f, m->p84);
}

/* One "series" table: per x bin (lo, hi, mid), nq binned quantities, each
 * as n mean sem p16 median p84.  mid is geometric for log bins. */
typedef struct {
    const char *name;          /* column group name for the header */
    int q;                     /* Q_* */
    const unsigned char *mask; /* rows */
    const char *units;
} stats_series;

static int stats_series_table(const char *dir, const char *file, const char *label,
                              const char *population, const char *what, const double *x, const char *xname,
                              const char *xunits, int logx, const double *edges, size_t nb,
                              const stats_cols *c, const stats_series *s, size_t ns,
                              size_t min_count, err_t *e)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    stats_moment *mom = err_malloc(e, nb * ns, sizeof *mom, "moments");
    if (!mom) return e->code;
    int st = ERR_OK;
    for (size_t j = 0; j < ns && st == ERR_OK; j++)
        st = stats_binned(x, c->q[s[j].q], c->w, s[j].mask, c->n, edges, nb, min_count,
                          mom + j * nb, e);
    ofile_t of;
    FILE *f = NULL;
    if (st == ERR_OK) st = stats_text_open(&of, path, &f, e);
    if (st != ERR_OK) {
        free(mom);
        return st;
    }
    fprintf(f, "# %s\n# %s\n", label, what);
    fprintf(f, "# population: %s\n", population);
    fprintf(f, "# spread: n, mean, standard error of the mean, 16th/50th/84th percentiles; "
               "NaN: fewer than %zu values\n", min_count);
    fprintf(f, "# 1 %s_lo (%s)  2 %s_hi  3 %s_mid (%s)\n", xname, xunits, xname, xname,
            logx ? "geometric" : "arithmetic");
    for (size_t j = 0; j < ns; j++)
        fprintf(f, "# %zu-%zu %s (%s): n mean sem p16 median p84\n", 4 + 6 * j, 9 + 6 * j,
                s[j].name, s[j].units);
    fprintf(f, "# %zu-%zu effective sample size (sum w)^2 / sum w^2 of each group above, in "
               "order\n", 4 + 6 * ns, 3 + 7 * ns);
    for (size_t k = 0; k < nb; k++) {
        double mid = logx ? sqrt(edges[k] * edges[k + 1]) : 0.5 * (edges[k] + edges[k + 1]);
        fprintf(f, "%.6g %.6g %.6g", edges[k], edges[k + 1], mid);
        for (size_t j = 0; j < ns; j++) stats_put_moment(f, &mom[j * nb + k]);
        for (size_t j = 0; j < ns; j++) stats_put(f, mom[j * nb + k].n_eff);
        fprintf(f, "\n");
    }
    free(mom);
    return stats_text_commit(&of, e);
}

/* Two-dimensional map: KE (log) x y (linear), mean change of thickness (%)
 * and porosity per cell; blocks of constant KE separated by blank lines
 * (gnuplot grid order). */
static int stats_map_table(const stats_params *p, const char *dir, const char *file,
                           const char *label, const stats_cols *c, int qy, const char *yname,
                           const char *yunits, double ylo, double yhi, size_t ny, err_t *e)
{
    size_t nx = (size_t)p->map_ke_bins;
    double ex[STATS_MAX_BINS + 1], ey[STATS_MAX_BINS + 1];
    stats_log_edges(p->ke_min, p->ke_max, nx, ex);
    stats_lin_edges(ylo, yhi, ny, ey);
    size_t n = c->n;
    stats_vw *bt = err_malloc(e, n ? n : 1, sizeof *bt, "map values");
    stats_vw *bp = err_malloc(e, n ? n : 1, sizeof *bp, "map values");
    ofile_t of;
    FILE *f = NULL;
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, file);
    int st = (!bt || !bp) ? e->code : stats_text_open(&of, path, &f, e);
    if (st != ERR_OK) {
        free(bt);
        free(bp);
        return st;
    }
    char pop[CONF_STR_MAX + 96];
    stats_population_text(p, pop, sizeof pop);
    fprintf(f, "# %s\n# mean change of rim thickness (%%) and porosity per cell of KE (log bins) x "
               "original %s (linear bins); NaN: fewer than %ld collisions\n# population: %s\n",
            label, yname, p->min_count, pop);
    fprintf(f, "# 1 log10(ke_mid / J)  2 %s_mid (%s)  3 n  4 thickness change mean (%%)  "
               "5 porosity change mean (1)  6 ke_mid (J)  7 ke_lo  8 ke_hi  9 %s_lo  10 %s_hi\n",
            yname, yunits, yname, yname);
    for (size_t kx = 0; kx < nx; kx++) {
        for (size_t ky = 0; ky < ny; ky++) {
            size_t m = 0, mp = 0;
            for (size_t i = 0; i < n; i++) {
                if (!c->ok[i] || stats_bin(ex, nx, c->q[Q_KE][i]) != (long)kx ||
                    stats_bin(ey, ny, c->q[qy][i]) != (long)ky)
                    continue;
                double w = c->w ? c->w[i] : 1.0;
                if (isfinite(c->q[Q_DTHICK][i])) bt[m].v = c->q[Q_DTHICK][i], bt[m++].w = w;
                if (isfinite(c->q[Q_DPOR][i])) bp[mp].v = c->q[Q_DPOR][i], bp[mp++].w = w;
            }
            stats_moment mt, mpo;
            stats_wmoments(bt, m, &mt);
            stats_wmoments(bp, mp, &mpo);
            double kmid = sqrt(ex[kx] * ex[kx + 1]);
            fprintf(f, "%.6g %.6g %zu", log10(kmid), 0.5 * (ey[ky] + ey[ky + 1]), mt.n);
            stats_put(f, mt.n >= (size_t)p->min_count ? mt.mean : NAN);
            stats_put(f, mpo.n >= (size_t)p->min_count ? mpo.mean : NAN);
            fprintf(f, " %.6g %.6g %.6g %.6g %.6g\n", kmid, ex[kx], ex[kx + 1], ey[ky], ey[ky + 1]);
        }
        fprintf(f, "\n");
    }
    free(bt);
    free(bp);
    return stats_text_commit(&of, e);
}

/* Incidence angle: for KE > angle.ke_min, per original-porosity group (one
 * gnuplot index block each), per angle bin, the mean change among impacts
 * that raised the quantity and among those that lowered it. */
static int stats_angle_table(const stats_params *p, const char *dir, const char *label,
                             const stats_cols *c, err_t *e)
{
    size_t na = (size_t)p->angle_bins, ng = (size_t)p->porosity_groups, n = c->n;
    double ea[STATS_MAX_BINS + 1], eg[21];
    stats_lin_edges(0, p->angle_max, na, ea);
    stats_lin_edges(p->porosity_min, p->porosity_max, ng, eg);
    unsigned char *mask[4];
    int st = ERR_OK;
    for (int k = 0; k < 4; k++) mask[k] = err_malloc(e, n ? n : 1, 1, "angle masks");
    char path[4200];
    snprintf(path, sizeof path, "%s/incidence-angle.dat", dir);
    ofile_t of;
    FILE *f = NULL;
    if (!mask[0] || !mask[1] || !mask[2] || !mask[3]) st = e->code;
    stats_moment *mom = err_malloc(e, 4 * na, sizeof *mom, "angle moments");
    if (st == ERR_OK && !mom) st = e->code;
    if (st == ERR_OK) st = stats_text_open(&of, path, &f, e);
    if (st == ERR_OK) {
        fprintf(f, "# %s\n# impacts with KE > %g J: mean change per incidence-angle bin, split "
                   "into impacts that raised and that lowered the quantity; one block (gnuplot "
                   "index) per original-porosity group\n", label, p->angle_ke_min);
        fprintf(f, "# spread: n, mean, standard error of the mean, 16th/50th/84th percentiles; "
                   "NaN: fewer than %ld values\n", p->min_count);
        fprintf(f, "# 1 angle_lo (rad)  2 angle_hi  3 angle_mid  4-9 thickness change of "
                   "increases (%%)  10-15 thickness change of decreases (%%)  16-21 porosity "
                   "change of increases (1)  22-27 porosity change of decreases (1)\n");
    }
    for (size_t g = 0; g < ng && st == ERR_OK; g++) {
        size_t count = 0;
        for (size_t i = 0; i < n; i++) {
            int in = c->ok[i] && c->q[Q_KE][i] > p->angle_ke_min &&
                     stats_bin(eg, ng, c->q[Q_POR0][i]) == (long)g;
            count += (size_t)in;
            double dt = c->q[Q_DTHICK][i], dp = c->q[Q_DPOR][i];
            mask[0][i] = in && dt > 0;
            mask[1][i] = in && dt < 0;
            mask[2][i] = in && dp > 0;
            mask[3][i] = in && dp < 0;
        }
        const int qs[4] = {Q_DTHICK, Q_DTHICK, Q_DPOR, Q_DPOR};
        for (int k = 0; k < 4 && st == ERR_OK; k++)
            st = stats_binned(c->q[Q_ANGLE], c->q[qs[k]], c->w, mask[k], n, ea, na,
                              (size_t)p->min_count, mom + k * na, e);
        if (st) break;
        fprintf(f, "# group %zu: original porosity %.4g .. %.4g, %zu impacts\n", g, eg[g],
                eg[g + 1], count);
        for (size_t a = 0; a < na; a++) {
            fprintf(f, "%.6g %.6g %.6g", ea[a], ea[a + 1], 0.5 * (ea[a] + ea[a + 1]));
            for (int k = 0; k < 4; k++) stats_put_moment(f, &mom[k * na + a]);
            fprintf(f, "\n");
        }
        fprintf(f, "\n\n");
    }
    for (int k = 0; k < 4; k++) free(mask[k]);
    free(mom);
    if (f == NULL) return st;
    if (st != ERR_OK) {
        ofile_abort(&of);
        return st;
    }
    return stats_text_commit(&of, e);
}

/* Per-collision points for the scatter plots (Figs. 7 and 8). */
static int stats_points_table(const char *dir, const char *label, const record_t *rows,
                              size_t n, err_t *e)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/rim-points.dat", dir);
    ofile_t of;
    FILE *f;
    ERR_TRY(stats_text_open(&of, path, &f, e));
    fprintf(f, "# %s\n# one line per collision with status 0, by index\n", label);
    fprintf(f, "# 1 index  2 ke (J)  3 thickness0 (m)  4 porosity0  5 thickness1 (m)  "
               "6 porosity1  7 thickness change (%%)  8 porosity change  9 proj_kind  "
               "10 r_sigma (m)  11 angle (rad)  12 fate\n");
    for (size_t i = 0; i < n; i++) {
        const record_t *r = &rows[i];
        if (r->status != 0) continue;
        fprintf(f, "%lld", (long long)r->index);
        stats_put(f, r->ke);
        stats_put(f, r->thickness0);
        stats_put(f, r->porosity0);
        stats_put(f, r->thickness1);
        stats_put(f, r->porosity1);
        stats_put(f, stats_thickness_change_pct(r));
        stats_put(f, stats_porosity_change(r));
        fprintf(f, " %lld", (long long)r->proj_kind);
        stats_put(f, r->r_sigma);
        stats_put(f, r->angle);
        fprintf(f, " %lld\n", (long long)r->fate);
    }
    return stats_text_commit(&of, e);
}

int stats_write_tables(const stats_params *p, const record_t *rows, size_t n, const char *dir,
                       const char *label, err_t *e)
{
    if (mkdir(dir, 0777) != 0 && errno != EEXIST)
        return err_set(e, ERR_RUNTIME, "%s: cannot create: %s", dir, strerror(errno));
    stats_cols c;
    ERR_TRY(stats_cols_make(p, rows, n, &c, e));
    size_t nb = (size_t)p->ke_bins, mc = (size_t)p->min_count;
    double ek[STATS_MAX_BINS + 1];
    stats_log_edges(p->ke_min, p->ke_max, nb, ek);
    const double *ke = c.q[Q_KE];
    char pop[CONF_STR_MAX + 96];
    stats_population_text(p, pop, sizeof pop);
    int st = ERR_OK;
#define SERIES(file, what, arr)                                                                  \
    do {                                                                                         \
        if (st == ERR_OK)                                                                        \
            st = stats_series_table(dir, file, label, pop, what, ke, "ke", "J", 1, ek, nb, &c,  \
                                    arr, sizeof arr / sizeof arr[0], mc, e);                    \
    } while (0)
    const stats_series affected[] = {
        {"displaced fraction of the pile grains", Q_DISP_FRAC, c.ok, "1"},
        {"lost fraction of the pile grains", Q_LOST_FRAC, c.ok, "1"},
        {"displaced pile grains", Q_DISP_N, c.ok, "1"},
        {"lost pile grains", Q_LOST_N, c.ok, "1"}};
    SERIES("affected.dat", "Fig. 3: displaced and lost pile grains vs KE", affected);
    const stats_series range[] = {
        {"range of displaced grains (collisions with any)", Q_RANGE_D, c.ok, "m"},
        {"range of lost grains (collisions with any)", Q_RANGE_L, c.ok, "m"}};
    SERIES("range.dat", "Fig. 4: largest distance first contact -> affected pile grain vs KE",
           range);
    const stats_series ma[] = {
        {"monomers: displaced pile grains", Q_DISP_N, c.mono, "1"},
        {"monomers: lost pile grains", Q_LOST_N, c.mono, "1"},
        {"aggregates: displaced pile grains", Q_DISP_N, c.agg, "1"},
        {"aggregates: lost pile grains", Q_LOST_N, c.agg, "1"},
        {"monomers: range displaced", Q_RANGE_D, c.mono, "m"},
        {"monomers: range lost", Q_RANGE_L, c.mono, "m"},
        {"aggregates: range displaced", Q_RANGE_D, c.agg, "m"},
        {"aggregates: range lost", Q_RANGE_L, c.agg, "m"}};
    SERIES("monomer-aggregate.dat", "Fig. 5: monomer (proj_kind 0) vs aggregate projectiles", ma);
    const stats_series rn[] = {
        {"monomers: range displaced / R_sigma", Q_RANGE_D_NORM, c.mono, "1"},
        {"monomers: range lost / R_sigma", Q_RANGE_L_NORM, c.mono, "1"},
        {"aggregates: range displaced / R_sigma", Q_RANGE_D_NORM, c.agg, "1"},
        {"aggregates: range lost / R_sigma", Q_RANGE_L_NORM, c.agg, "1"}};
    SERIES("range-normalised.dat", "Fig. 6: range normalised by the projectile's R_sigma", rn);
    const stats_series ch[] = {
        {"thickness change 100 (t1 - t0) / t0", Q_DTHICK, c.ok, "%"},
        {"porosity change phi1 - phi0", Q_DPOR, c.ok, "1"},
        {"share of impacts raising porosity", Q_POR_UP, c.ok, "1"},
        {"share of impacts raising thickness", Q_THICK_UP, c.ok, "1"}};
    SERIES("rim-change.dat", "Fig. 8: change of rim thickness and porosity vs KE", ch);
    const stats_series sz[] = {
        {"mean radius of lost pile grains (collisions with losses)", Q_R_LOST, c.ok, "m"},
        {"mean radius of kept grains", Q_R_KEPT, c.ok, "m"}};
    SERIES("lost-kept-size.dat", "Fig. 9: mean size of lost and kept grains vs KE", sz);
#undef SERIES
    if (st == ERR_OK) st = stats_points_table(dir, label, rows, n, e);
    if (st == ERR_OK)
        st = stats_map_table(p, dir, "map-ke-porosity.dat", label, &c, Q_POR0, "porosity0", "1",
                             p->porosity_min, p->porosity_max, (size_t)p->porosity_bins, e);
    if (st == ERR_OK)
        st = stats_map_table(p, dir, "map-ke-thickness.dat", label, &c, Q_THICK0, "thickness0",
                             "m", p->thickness_min, p->thickness_max, (size_t)p->thickness_bins, e);
    if (st == ERR_OK) st = stats_angle_table(p, dir, label, &c, e);
    stats_cols_free(&c);
    return st;
}

/* Names of the stop kinds (summary keys stops_<name>): NaN or inf (status
 * 3), overlap above model.overlap_max (4), timestep above dt_max_fraction
 * (5), energy budget above model.energy_max (6), any other nonzero status. */
const char *const stats_stop_names[STATS_NSTOP] = {"nan", "overlap", "dt", "energy", "other"};

/* ---- summary ------------------------------------------------------------------ */

int stats_summarise(const stats_params *p, const record_t *rows, size_t n, stats_summary *s,
                    err_t *e)
{
    memset(s, 0, sizeof *s);
    s->collisions = n;
    s->stop_ke_max = NAN;
    /* Shares and means weighted towards the population (population.law);
     * every weight is 1 for "design". */
    int weighted = strcmp(p->population, "design") != 0;
    double por_up = 0, h_up = 0, nratio = 0, loss = 0, ratio = 0;
    double wh = 0, wh2 = 0, wc = 0, wc2 = 0;
    for (size_t i = 0; i < n; i++) {
        const record_t *r = &rows[i];
        if (r->status != 0) {
            /* never dropped silently: counted by kind (a stop at high KE
             * biases the high-energy bins) */
            s->excluded++;
            int k = r->status == RECORD_STOP_NAN       ? STATS_STOP_NAN
                    : r->status == RECORD_STOP_OVERLAP ? STATS_STOP_OVERLAP
                    : r->status == RECORD_STOP_DT      ? STATS_STOP_DT
                    : r->status == RECORD_STOP_ENERGY  ? STATS_STOP_ENERGY
                                                    : STATS_STOP_OTHER;
            s->stops[k]++;
            if (!(r->ke <= s->stop_ke_max)) s->stop_ke_max = r->ke;
            continue;
        }
        s->used++;
        /* runs that went beyond the Hertz range and were kept (docs/engine.md) */
        if (r->overlap_beyond > 0) s->beyond_hertz++;
        if (r->overlap_peak > s->overlap_peak) s->overlap_peak = r->overlap_peak;
        double w = weighted ? stats_weight(p, r) : 1.0;
        if (!(w > 0 && isfinite(w)))
            return err_set(e, ERR_INPUT, "collision %lld: design weight w_%s = %g is not positive",
                           (long long)r->index, p->population, w);
        if (r->ke > p->high_ke) {
            s->high_count++;
            wh += w;
            wh2 += w * w;
            por_up += w * (stats_porosity_change(r) > 0);
            h_up += w * (stats_thickness_change_pct(r) > 0);
            if (r->lost_pile > 0 && r->mean_r_kept > 0 && isfinite(r->mean_r_lost)) {
                ratio += w * r->mean_r_lost / r->mean_r_kept;
                nratio += w;
            }
        }
        if (r->ke > p->crush_ke) {
            double d = stats_thickness_change_pct(r);
            if (isfinite(d)) {
                s->crush_count++;
                wc += w;
                wc2 += w * w;
                loss += -d * w;
            }
        }
    }
    s->high_porosity_up = s->high_count ? por_up / wh : NAN;
    s->high_height_up = s->high_count ? h_up / wh : NAN;
    s->high_neff = s->high_count ? wh * wh / wh2 : 0;
    s->crush_height_loss = s->crush_count ? loss / wc : NAN;
    s->crush_neff = s->crush_count ? wc * wc / wc2 : 0;
    s->lost_over_kept = nratio > 0 ? ratio / nratio : NAN;

    stats_cols c;
    ERR_TRY(stats_cols_make(p, rows, n, &c, e));
    s->ke_cross = stats_crossover(p, c.q[Q_KE], c.q[Q_DISP_FRAC], c.q[Q_LOST_FRAC], c.w, n);
    stats_cols_free(&c);
    return ERR_OK;
}

double stats_crossover(const stats_params *p, const double *ke, const double *disp,
                       const double *lost, const double *w, size_t n)
{
    /* The lowest populated bin k from which on every populated bin has
     * displaced > lost, interpolated in log KE between the populated bin j
     * below it (displaced <= lost) and k.  NaN if the top bin has
     * displaced <= lost, or if displaced > lost in every bin. */
    size_t nb = (size_t)p->ke_bins;
    double ek[STATS_MAX_BINS + 1];
    stats_log_edges(p->ke_min, p->ke_max, nb, ek);
    stats_moment md[STATS_MAX_BINS], ml[STATS_MAX_BINS];
    err_t e = {0};
    if (stats_binned(ke, disp, w, NULL, n, ek, nb, (size_t)p->min_count, md, &e) ||
        stats_binned(ke, lost, w, NULL, n, ek, nb, (size_t)p->min_count, ml, &e))
        return NAN;
    long k = -1, j = -1;
    for (long b = (long)nb - 1; b >= 0; b--) {
        if (!isfinite(md[b].mean) || !isfinite(ml[b].mean)) continue;
        if (md[b].mean > ml[b].mean) k = b;
        else {
            j = b;
            break;
        }
    }
    if (k < 0 || j < 0) return NAN;
    double dj = md[j].mean - ml[j].mean, dk = md[k].mean - ml[k].mean;
    double xj = log10(sqrt(ek[j] * ek[j + 1])), xk = log10(sqrt(ek[k] * ek[k + 1]));
    return pow(10, xj + (xk - xj) * (-dj) / (dk - dj));
}

static void stats_kv(FILE *f, const char *key, double v)
{
    if (isfinite(v)) fprintf(f, "%s = %.6g\n", key, v);
    else fprintf(f, "%s = nan\n", key);
}

int stats_write_summary(const stats_params *p, const stats_summary *s,
                        const stats_merge_report *m, int synthetic, const char *path, err_t *e)
{
    ofile_t of;
    FILE *f;
    ERR_TRY(stats_text_open(&of, path, &f, e));
    fprintf(f, "# dustrim-stats summary (docs/analysis.md, \"Summary\")%s\n",
            synthetic ? "\n# SYNTHETIC DATA: made by dustrim-synth-shards, not simulated" : "");
    fprintf(f, "synthetic = %s\n", synthetic ? "yes" : "no");
    fprintf(f, "collisions = %zu\nused = %zu\nexcluded_status = %zu\n", s->collisions, s->used,
            s->excluded);
    for (int k = 0; k < STATS_NSTOP; k++)
        fprintf(f, "stops_%s = %zu\n", stats_stop_names[k], s->stops[k]);
    stats_kv(f, "stops_ke_max", s->stop_ke_max);
    fprintf(f, "beyond_hertz = %zu\n", s->beyond_hertz);
    stats_kv(f, "overlap_peak_max", s->overlap_peak);
    fprintf(f, "rows_read = %zu\nduplicates = %zu\nconflicts = %zu\nmissing = %zu\n", m->rows_in,
            m->duplicates, m->conflicts, m->missing);
    fprintf(f, "population = %s\n", p->population);
    stats_kv(f, "high_ke_cut", p->high_ke);
    fprintf(f, "high_ke_count = %zu\n", s->high_count);
    stats_kv(f, "high_ke_neff", s->high_neff);
    stats_kv(f, "high_ke_porosity_up_fraction", s->high_porosity_up);
    stats_kv(f, "high_ke_height_up_fraction", s->high_height_up);
    stats_kv(f, "high_ke_lost_over_kept_radius", s->lost_over_kept);
    stats_kv(f, "ke_displaced_over_lost", s->ke_cross);
    stats_kv(f, "crush_ke_cut", p->crush_ke);
    fprintf(f, "crush_count = %zu\n", s->crush_count);
    stats_kv(f, "crush_neff", s->crush_neff);
    stats_kv(f, "crush_height_loss_pct", s->crush_height_loss);
    return stats_text_commit(&of, e);
}

/* A number as LaTeX: a x 10^b (one decimal) in math mode, "n/a" when not
 * finite or not positive. */
static const texnum_style stats_tex_style = {NULL, 0, 0, "%.1f", 1, 1, "n/a"};
static void stats_tex_sci(FILE *f, const char *name, double v)
{
    texnum_macro(f, name, v > 0 ? v : NAN, &stats_tex_style);
}

int stats_write_macros(const stats_params *p, const stats_summary *s, int synthetic,
                       stats_macro_hook extra, void *ctx, const char *path, err_t *e)
{
    ofile_t of;
    FILE *f;
    ERR_TRY(stats_text_open(&of, path, &f, e));
    fprintf(f, "%% dustrim-stats: numbers quoted in the text (docs/analysis.md, \"Macros\")\n");
    if (synthetic) fprintf(f, "%% SYNTHETIC DATA: made by dustrim-synth-shards, not simulated\n");
    fprintf(f, "\\newcommand{\\StatsSynthetic}{%s}\n", synthetic ? "1" : "0");
    fprintf(f, "\\newcommand{\\NCollisions}{%zu}\n", s->used);
    fprintf(f, "\\newcommand{\\NExcluded}{%zu}\n", s->excluded);
    fprintf(f, "\\newcommand{\\NBeyondHertz}{%zu}\n", s->beyond_hertz);
    fprintf(f, "\\newcommand{\\OverlapPeakMax}{%.2f}\n", s->overlap_peak);
    fprintf(f, "\\newcommand{\\PopulationLaw}{%s}\n", p->population);
    stats_tex_sci(f, "HighKECut", p->high_ke);
    fprintf(f, "\\newcommand{\\NHighKE}{%zu}\n", s->high_count);
    texnum_macro_fmt(f, "PctHighKEPorosityUp", "%.0f", s->high_porosity_up * 100);
    texnum_macro_fmt(f, "PctHighKEHeightUp", "%.0f", s->high_height_up * 100);
    stats_tex_sci(f, "KEDisplacedOverLost", s->ke_cross);
    stats_tex_sci(f, "CrushKECut", p->crush_ke);
    fprintf(f, "\\newcommand{\\NCrush}{%zu}\n", s->crush_count);
    texnum_macro_fmt(f, "PctCrushHeightLoss", "%.0f", s->crush_height_loss);
    if (isfinite(s->lost_over_kept))
        fprintf(f, "\\newcommand{\\LostOverKeptRadius}{%.2f}\n", s->lost_over_kept);
    else
        fprintf(f, "\\newcommand{\\LostOverKeptRadius}{n/a}\n");
    if (extra) extra(ctx, f);
    return stats_text_commit(&of, e);
}

int stats_read_outcomes(const char *path, record_t **rows, size_t *n, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_open(&f, path, STATS_OUTCOMES_SCHEMA, STATS_OUTCOMES_VERSION, e));
    int st = record_read(&f, rows, n, e);
    h5io_close(&f);
    if (st == ERR_OK && (st = record_check(path, *rows, *n, e)) != ERR_OK) {
        free(*rows);
        *rows = NULL;
        *n = 0;
    }
    return st;
}
