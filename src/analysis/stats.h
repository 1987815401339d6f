/* stats: merging collision shards into one outcome table, binning it, and
 * writing the text tables behind the paper's section-3 figures and the
 * summary numbers the paper quotes.  Every definition, bin and cut:
 * docs/analysis.md.
 *
 * Spread convention: every binned quantity is written as n, mean, standard
 * error of the mean (sample standard deviation / sqrt(n); 0 when n = 1),
 * and the 16th, 50th and 84th percentiles (linear interpolation between
 * order statistics).  Figures draw the mean with standard-error bars and
 * the 16-84 % band.  Bins with fewer than min_count values hold NaN. */
#ifndef DUSTRIM_STATS_H
#define DUSTRIM_STATS_H

#include <stddef.h>
#include <stdio.h>

#include "conf.h"
#include "err.h"
#include "ofile.h"
#include "record.h"

#define STATS_SHARD_SCHEMA "dustrim-shard"
#define STATS_SHARD_VERSION 1
#define STATS_OUTCOMES_SCHEMA "dustrim-outcomes"
#define STATS_OUTCOMES_VERSION 1
#define STATS_MAX_BINS 200

typedef struct {
    /* [bins] */
    double ke_min, ke_max;       /* J, range of the log-spaced KE bins */
    long ke_bins;                /* 1, KE bins */
    long min_count;              /* 1, fewer values in a bin: NaN */
    /* [map] */
    long map_ke_bins;            /* 1, log-spaced KE bins of the heat maps (same range) */
    double porosity_min, porosity_max; /* 1, original-porosity axis of the maps and groups */
    long porosity_bins;          /* 1 */
    double thickness_min, thickness_max; /* m, original-thickness axis of the maps */
    long thickness_bins;         /* 1 */
    /* [angle] */
    double angle_max;            /* rad, incidence-angle axis 0 .. angle_max */
    long angle_bins;             /* 1 */
    double angle_ke_min;         /* J, only impacts above this KE (paper Fig. 11: 1e-11 J) */
    long porosity_groups;        /* 1, original-porosity groups (linear over porosity_min..max) */
    /* [claims] */
    double high_ke;              /* J, the paper's "high-energy" cut (1e-11 J) */
    double crush_ke;             /* J, the cut of the height-loss claim (2e-8 J) */
    long claims_bootstrap;       /* 1, bootstrap resamples per claim */
    long claims_seed;            /* 1, seed of the bootstrap streams */
    long claims_min_n;           /* 1, fewer collisions in a claim's range: untestable */
    long claims_sens_min_n;      /* 1, fewer sensitivity cases in a claim's range: unmeasured */
    double claims_paper_t_end;   /* s, the paper's simulated time per impact (5 us) */
    double claims_height_resolution; /* 1, share of the rim height below which a rise is not
                                    counted by the diagnosis' "resolution" check */
    long claims_paper_collisions; /* 1, the paper's campaign size (~6000 impacts) */
    double claims_max_outside;   /* 1, share of forest queries outside the training range above
                                    which a growth claim's runs are called extrapolations */
    /* [population] */
    char population[CONF_STR_MAX]; /* "log", "uniform" or "design" (design.h) */
    /* [merge] */
    long expected;               /* 1, campaign size (indices 0..expected-1); 0: unknown */
    /* [synthetic] (read only by dustrim-synth-shards) */
    long synth_collisions;       /* 1 */
    long synth_shards;           /* 1 */
    long synth_seed;             /* 1 */
} stats_params;

extern const conf_schema stats_schema;

/* Checks across keys (ke_max > ke_min, map axes increasing): ERR_INPUT. */
int stats_check(const stats_params *p, err_t *e);

/* Moments of one bin. */
typedef struct {
    size_t n;                    /* 1, values */
    double n_eff;                /* 1, effective sample size (sum w)^2 / sum w^2; n unweighted */
    double mean, sem;            /* units of the value */
    double p16, median, p84;     /* units of the value */
} stats_moment;

/* n + 1 log-spaced edges from lo to hi. */
void stats_log_edges(double lo, double hi, size_t nbins, double *edges);
/* n + 1 linear edges. */
void stats_lin_edges(double lo, double hi, size_t nbins, double *edges);
/* Bin of x: edges[k] <= x < edges[k+1] (the last bin includes its upper
 * edge); -1 outside or for NaN. */
long stats_bin(const double *edges, size_t nbins, double x);

/* Moments of the finite values in v (n values; v is reordered). */
void stats_moments(double *v, size_t n, stats_moment *m);

/* The design weight of a row towards p->population (1 for "design"). */
double stats_row_weight(const stats_params *p, const record_t *r);

/* The KE (J) where the binned mean displaced fraction overtakes the lost
 * one (w: design weights or NULL; NaN where there is no such crossing). */
double stats_crossover(const stats_params *p, const double *ke, const double *disp,
                       const double *lost, const double *w, size_t n);

/* One line naming the population of p->population, for table headers. */
void stats_population_text(const stats_params *p, char *buf, size_t n);

/* A value and its design weight (weighted moments). */
typedef struct {
    double v;                    /* units of the value */
    double w;                    /* 1, design weight, > 0 */
} stats_vw;

/* Weighted moments of the finite values in p (reordered): the ratio
 * estimator sum w v / sum w, its standard error
 * sqrt(sum w^2 (v - mean)^2) / sum w times sqrt(n_eff / (n_eff - 1)), and
 * weighted percentiles (the order statistics placed at their cumulative
 * weight, linear between).  With every weight 1 these are the moments of
 * stats_moments. */
void stats_wmoments(stats_vw *p, size_t n, stats_moment *m);

/* Bin y by x: out[k] for k < nbins gets the moments of the finite y whose x
 * falls in bin k and whose mask is set (mask NULL: all), weighted by w (NULL:
 * unweighted).  Bins with fewer than min_count values are set to n and NaN
 * moments. */
int stats_binned(const double *x, const double *y, const double *w, const unsigned char *mask,
                 size_t n,
                 const double *edges, size_t nbins, size_t min_count, stats_moment *out,
                 err_t *e);

/* Merge report. */
#define STATS_REPORT_LIST 8
typedef struct {
    size_t rows_in;              /* 1, rows read */
    size_t rows_out;             /* 1, distinct indices */
    size_t duplicates;           /* 1, rows dropped because their index came earlier */
    size_t conflicts;            /* 1, of those, rows that differ from the kept one (cpu_s aside) */
    long long first_conflict;    /* 1, index of the first conflicting duplicate, -1 when none */
    size_t missing;              /* 1, indices absent (0..expected-1, or min..max) */
    long long dup_first[STATS_REPORT_LIST];   /* 1, first duplicated indices */
    size_t ndup_list;
    long long miss_lo[STATS_REPORT_LIST], miss_hi[STATS_REPORT_LIST]; /* 1, first missing ranges */
    size_t nmiss_list;
    size_t out_of_range;         /* 1, indices < 0 or >= expected (expected > 0), kept */
} stats_merge_report;

/* Sort rows (n) by index, keep the first row of each index (input order
 * decides), count duplicates, conflicts and gaps.  rows is reordered in
 * place; *nout distinct rows remain at the front. */
int stats_merge(record_t *rows, size_t n, long expected, size_t *nout, stats_merge_report *rep,
                err_t *e);

/* Kinds of engine stops counted by the summary (docs/analysis.md). */
enum { STATS_STOP_NAN, STATS_STOP_OVERLAP, STATS_STOP_DT, STATS_STOP_ENERGY, STATS_STOP_OTHER,
       STATS_NSTOP };
extern const char *const stats_stop_names[STATS_NSTOP];

/* The numbers the paper quotes (docs/analysis.md, "Summary"). */
typedef struct {
    size_t collisions;           /* 1, rows in the outcome table */
    size_t used;                 /* 1, rows with status 0 */
    size_t excluded;             /* 1, rows with status != 0 */
    size_t stops[STATS_NSTOP];   /* 1, those by kind (stats_stop_names: the engine's DEM_FAIL_*
                                    codes, then any other status) */
    double stop_ke_max;          /* J, the largest impact KE among them (NaN: none) */
    size_t beyond_hertz;         /* 1, used rows whose run went beyond model.overlap_hertz */
    double overlap_peak;         /* 1, the largest overlap_peak among the used rows */
    size_t high_count;           /* 1, used rows with KE > high_ke */
    double high_neff;            /* 1, their effective sample size under the population */
    double high_porosity_up;     /* 1, share of those whose porosity rose */
    double high_height_up;       /* 1, share of those whose thickness rose */
    double ke_cross;             /* J, KE where the mean displaced fraction overtakes the lost one (NaN: none) */
    size_t crush_count;          /* 1, used rows with KE > crush_ke */
    double crush_neff;           /* 1, their effective sample size under the population */
    double crush_height_loss;    /* %, mean thickness loss of those (positive = loss) */
    double lost_over_kept;       /* 1, mean of mean_r_lost / mean_r_kept over high-KE rows with losses */
} stats_summary;

/* Per-row derived quantities used by the tables (exposed for the tests). */
double stats_thickness_change_pct(const record_t *r);   /* %, 100 (t1 - t0) / t0 */
double stats_porosity_change(const record_t *r);        /* 1, phi1 - phi0 */

/* Compute the summary of rows (all rows; status != 0 excluded and counted). */
int stats_summarise(const stats_params *p, const record_t *rows, size_t n, stats_summary *s,
                    err_t *e);

/* Write every table into dir (created if absent), each via <file>.tmp and
 * rename.  label is written as a comment line at the top of every table
 * (provenance; "SYNTHETIC ..." for synthetic input). */
int stats_write_tables(const stats_params *p, const record_t *rows, size_t n, const char *dir,
                       const char *label, err_t *e);

/* Summary as "key = value" lines and as LaTeX macros, each via tmp+rename. */
int stats_write_summary(const stats_params *p, const stats_summary *s,
                        const stats_merge_report *m, int synthetic, const char *path, err_t *e);
/* extra (NULL: none) appends further macros to the same file, with ctx. */
typedef void (*stats_macro_hook)(void *ctx, FILE *f);
int stats_write_macros(const stats_params *p, const stats_summary *s, int synthetic,
                       stats_macro_hook extra, void *ctx, const char *path, err_t *e);

/* Text output helpers: open a locked unique temporary (src/core/ofile.h); close,
 * check and rename. */
int stats_text_open(ofile_t *o, const char *path, FILE **f, err_t *e);
int stats_text_commit(ofile_t *o, err_t *e);

/* Read an outcomes.h5 (schema dustrim-outcomes v1). *rows malloc'd. */
int stats_read_outcomes(const char *path, record_t **rows, size_t *n, err_t *e);

#endif
