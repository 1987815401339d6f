/* claims: every claim of the paper's section 3 (outcomes of single impacts)
 * computed from the outcome table, with a bootstrap 95 % interval, and a
 * verdict against the paper's value (issue 13; docs/analysis.md, "Claims").
 *
 * A claim is a statistic over the collisions of a KE range (weighted
 * towards the population of stats.conf's population.law) and a test: the
 * paper's value inside our interval (CLAIMS_EQUAL), or our interval wholly
 * above (CLAIMS_ABOVE) or below (CLAIMS_BELOW) a bound the paper's words
 * imply.  Verdicts: "agrees", "disagrees", or "untestable" when the range
 * holds fewer than claims.min_n collisions, the statistic is undefined, or
 * the interval straddles the bound; an untestable row estimates the number
 * of collisions that would decide it (the interval shrinking as 1/sqrt(n)).
 * The table of claims is data from the paper, cited per row.
 *
 * Readings (claims_readings): where the paper's words allow two
 * definitions (docs/outcomes.md), every claim that depends on one is
 * evaluated under each: the default reading first (the records' default
 * columns), then one row per alternative that concerns it, with the id
 * <Id><Reading>.  A reader sees whether a verdict depends on the reading. */
#ifndef DUSTRIM_CLAIMS_H
#define DUSTRIM_CLAIMS_H

#include <stddef.h>
#include <stdio.h>

#include "err.h"
#include "record.h"
#include "stats.h"

typedef enum { CLAIMS_EQUAL, CLAIMS_ABOVE, CLAIMS_BELOW } claims_test;

/* The definitions a claim depends on (claims_def.uses, claims_reading.concerns). */
enum {
    CLAIMS_USES_LOST = 1,       /* which pile grains are lost */
    CLAIMS_USES_DISPLACED = 2,  /* which pile grains are displaced */
    CLAIMS_USES_RIM = 4,        /* which grains make the rim after (height, porosity) */
    CLAIMS_USES_CROSSOVER = 8   /* the displaced/lost crossover in counts or fractions */
};

/* One reading of the paper's definitions: the per-collision quantities the
 * claims' statistics use, from the record's columns. */
typedef struct {
    const char *name;           /* id suffix, letters only; "" for the default */
    const char *label;          /* a few words for the table */
    const char *doc;            /* what it means and where the paper allows it */
    unsigned concerns;          /* CLAIMS_USES_* of the claims it changes; 0: the default */
    double (*lost)(const record_t *r);        /* 1, pile grains lost */
    double (*displaced)(const record_t *r);   /* 1, pile grains displaced */
    double (*thickness1)(const record_t *r);  /* m, rim thickness after */
    double (*porosity1)(const record_t *r);   /* 1, rim porosity after */
    int crossover_counts;       /* 1: crossover of the mean counts; 0: of the mean fractions */
} claims_reading;

extern const claims_reading claims_readings[];
extern const size_t claims_nreadings;

/* The collisions a statistic sees: rows with status 0 in the claim's KE
 * range, each with its design weight. */
typedef struct {
    const record_t *const *row; /* n pointers into the outcome table */
    const double *w;            /* 1, n design weights */
    size_t n;                   /* 1 */
    const stats_params *p;      /* the stats configuration (bins, cuts) */
    const claims_reading *rd;   /* the definitions in use */
} claims_sample;

typedef double (*claims_stat)(const claims_sample *s);

typedef struct {
    const char *id;             /* macro stem: letters only */
    const char *where;          /* where the paper says it */
    const char *text;           /* the claim, in our words */
    const char *statistic;      /* what is computed */
    const char *units;
    double ke_lo, ke_hi;        /* J, the collisions the statistic sees (0, INFINITY: all) */
    claims_test test;
    double paper;               /* the paper's value or bound, in the statistic's units */
    claims_stat stat;
    unsigned uses;              /* CLAIMS_USES_*: the definitions the statistic depends on */
    int share;                  /* 1: the statistic is a (weighted) share of impacts; its
                                   interval is the Wilson score interval on n_eff */
    claims_stat stat_resolved;  /* the statistic counting only changes beyond the resolution
                                   claims.height_resolution (the diagnosis' "resolution"
                                   check); NULL: no such check */
} claims_def;

typedef struct {
    const claims_def *def;
    const claims_reading *reading;
    char id[64];                /* def->id followed by reading->name */
    size_t n;                   /* 1, collisions in the range */
    double n_eff;               /* 1, their effective sample size */
    double ours;                /* the statistic on the whole sample */
    double lo, hi;              /* 95 % bootstrap interval (NaN: undefined) */
    const char *verdict;        /* "agrees", "disagrees", "untestable" */
    double n_needed;            /* 1, collisions that would decide an untestable row (NaN otherwise) */
    /* The diagnosis (claims_diagnose; docs/outcomes.md, "Why a claim disagrees") */
    const char *reason;         /* code of a claims_reasons row */
    const char *agrees_under;   /* name of the first other reading of this claim that agrees; NULL */
    const char *law;            /* the other speed law the row was evaluated under; NULL: none */
    double law_ours, law_lo, law_hi; /* the statistic and interval under that law */
    double law_n_eff;           /* 1, effective sample size under that law */
    const char *law_verdict;    /* the verdict under that law; NULL: none */
    double res_ours, res_lo, res_hi; /* the statistic and interval counting only changes beyond
                                   claims.height_resolution (NaN: no such check) */
    const char *res_verdict;    /* the verdict of that statistic; NULL: none */
    double res_threshold;       /* 1, claims.height_resolution (NaN: no such check) */
    double t_sim;               /* s, longest simulated time of the campaign's impacts (NaN: none) */
    double t_paper;             /* s, the paper's simulated time (claims.paper_t_end) */
    double outside;             /* 1, mlclaims growth rows: share of forest queries outside the
                                   training range in the claim's runs (NaN otherwise) */
    const char *note;           /* a further sentence of evidence for the paper (LaTeX, its
                                   numbers macros only), or NULL */
} claims_row;

/* Why a row has its verdict: a table of reasons, each with its code (a
 * token of claims.dat's reason column and of the \Claim<Id>Reason macro) and
 * what it means.  claims_diagnose takes the first that applies. */
typedef struct {
    const char *code;
    const char *doc;
} claims_reason;

extern const claims_reason claims_reasons[];
extern const size_t claims_nreasons;
/* The row of claims_reasons with this code (NULL: none). */
const claims_reason *claims_reason_find(const char *code);

#define CLAIMS_MAX 64             /* room for every row claims_evaluate writes */
extern const claims_def claims_defs[];
extern const size_t claims_ndefs;

/* Rows claims_evaluate writes: every claim under the default reading (row c
 * is claims_defs[c]), then every (claim, alternative reading) pair the
 * reading concerns, claim by claim. */
size_t claims_nrows(void);

/* Evaluate every claim on the rows (out has claims_nrows() entries), then
 * once more weighted to the other speed law (log <-> uniform; none when
 * population.law = design) and diagnose every row (claims_diagnose). */
int claims_evaluate(const stats_params *p, const record_t *rows, size_t n, claims_row *out,
                    err_t *e);

/* The Wilson score interval (95 %) of a share p among n trials (n may be an
 * effective sample size): unlike the percentile bootstrap it keeps a width
 * at p = 0 and p = 1. */
void claims_wilson(double p, double n, double *lo, double *hi);

/* The verdict of a row whose n, ours, lo and hi are set (and n_needed for
 * an untestable one), by the rules above. */
void claims_judge(const stats_params *p, claims_row *r);

/* The claim and reading of row k of claims_evaluate's output (k < claims_nrows()). */
void claims_row_which(size_t k, const claims_def **d, const claims_reading **rd);

/* A claim's statistic under a reading on n rows with weights w (the rows
 * are taken as given: no status or KE-range selection); NaN for n = 0 or
 * where the statistic is undefined.  For the sensitivity stage, which
 * evaluates the claims' own statistics on other collisions than the
 * campaign's (src/analysis/sensitivity.h). */
double claims_stat_on(const stats_params *p, const claims_def *d, const claims_reading *rd,
                      const record_t *const *row, const double *w, size_t n);

/* 1 when the claim's statistic is an energy (units J: positive, spanning
 * decades), whose changes are measured as ratios, not differences. */
int claims_log_scale(const claims_def *d);

/* claims.dat's own columns (claims_write_table); extra columns follow. */
#define CLAIMS_NCOL 27

/* Extra columns after claims.dat's CLAIMS_NCOL (the sensitivity stage's survival
 * per variant): names and one-line docs for the header, one word per row
 * and column for the table, and LaTeX text per row and column for the
 * paper's claims table (tex may be NULL: no extra cells there). */
typedef struct {
    size_t ncol;
    const char *const *name;   /* ncol */
    const char *const *doc;    /* ncol */
    const char *const *cell;   /* nrows x ncol, row-major, no blanks */
    const char *const *tex;    /* nrows x ncol, or NULL */
} claims_cols;
/* The reason of every row (r: n rows of one claims table, the law_* and
 * t_sim fields set): agrees -> "agrees"; untestable -> "few" (n below
 * claims.min_n), "undefined" (no value or interval) or "straddles"; a
 * disagreeing row -> "reading" when another reading of its claim agrees,
 * "population" when it agrees under the other speed law, "resolution" when
 * it agrees counting only rises beyond claims.height_resolution, "duration"
 * when the
 * campaign's impacts were simulated for less than claims.paper_t_end, else
 * "stands". */
void claims_diagnose(const stats_params *p, claims_row *r, size_t n);

/* tables/claims.dat (and any table of claims rows: the header lists the
 * rows' claims, and the readings when some row has another one) */
int claims_write_table(const claims_row *r, size_t n, const char *label, const char *path,
                       err_t *e);
/* The same with extra columns CLAIMS_NCOL+1 = 28.. (x NULL: none). */
int claims_write_table_cols(const claims_row *r, size_t n, const char *label, const char *path,
                            const claims_cols *x, err_t *e);

/* The claims' macros (appended to the stats macros): per row
 * \Claim<Id>{Ours,Lo,Hi,N,Verdict,Reason} and, under the other speed law,
 * \Claim<Id>Law{Ours,Lo,Hi,NEff,Verdict} (alternative readings: <Id><Reading>),
 * the counts of the default rows' verdicts, \ClaimsReadingDependent (claims
 * whose verdict changes under some reading), and \ClaimsTableRows, the body
 * of the paper's claims table (one line per claim; the verdicts under other
 * readings in its verdict cell). */
void claims_write_macros(const claims_row *r, size_t n, FILE *f);
/* ... and \ClaimsWhy: one paragraph per disagreeing claim of the default
 * reading, its evidence as the macros above (docs/outcomes.md). */
/* The same with another stem than "Claims" for the counts and the table
 * body (\<set>Agree, ..., \<set>TableRows), for a second table of claims. */
void claims_write_macros_set(const claims_row *r, size_t n, const char *set, FILE *f);
/* The same with the extra columns' LaTeX cells (of the claim's default
 * row) after the verdict in every line of the table body (x NULL or
 * x->tex NULL: none). */
void claims_write_macros_cols(const claims_row *r, size_t n, const char *set,
                              const claims_cols *x, FILE *f);

#endif
