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
 * The table of claims is data from the paper, cited per row. */
#ifndef DUSTRIM_CLAIMS_H
#define DUSTRIM_CLAIMS_H

#include <stddef.h>
#include <stdio.h>

#include "err.h"
#include "record.h"
#include "stats.h"

typedef enum { CLAIMS_EQUAL, CLAIMS_ABOVE, CLAIMS_BELOW } claims_test;

/* The collisions a statistic sees: rows with status 0 in the claim's KE
 * range, each with its design weight. */
typedef struct {
    const record_t *const *row; /* n pointers into the outcome table */
    const double *w;            /* 1, n design weights */
    size_t n;                   /* 1 */
    const stats_params *p;      /* the stats configuration (bins, cuts) */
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
} claims_def;

typedef struct {
    const claims_def *def;
    size_t n;                   /* 1, collisions in the range */
    double n_eff;               /* 1, their effective sample size */
    double ours;                /* the statistic on the whole sample */
    double lo, hi;              /* 95 % bootstrap interval (NaN: undefined) */
    const char *verdict;        /* "agrees", "disagrees", "untestable" */
    double n_needed;            /* 1, collisions that would decide an untestable row (NaN otherwise) */
} claims_row;

#define CLAIMS_MAX 32             /* room for every claim in claims_defs */
extern const claims_def claims_defs[];
extern const size_t claims_ndefs;

/* Evaluate every claim on the rows (out has claims_ndefs entries). */
int claims_evaluate(const stats_params *p, const record_t *rows, size_t n, claims_row *out,
                    err_t *e);

/* tables/claims.dat */
int claims_write_table(const claims_row *r, size_t n, const char *label, const char *path,
                       err_t *e);

/* The claims' macros (appended to the stats macros): per claim
 * \Claim<Id>{Ours,Lo,Hi,N,Verdict}, and \ClaimsTableRows, the body of the
 * paper's claims table. */
void claims_write_macros(const claims_row *r, size_t n, FILE *f);

#endif
