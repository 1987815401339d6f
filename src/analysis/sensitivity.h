/* sensitivity: which of the paper's claims survive a change of the contact
 * law's poorly constrained constants (issue 13, item 5; docs/analysis.md,
 * "Model sensitivity").
 *
 * The sensitivity stage (dustrim-sensitivity) runs the trade-off's
 * reference set of collisions at the campaign's own settings once
 * unchanged (the base) and once per variant (key=value overrides of
 * sensitivity.conf).  This module holds those runs (sensitivity.h5, schema
 * dustrim-sensitivity v1) and judges the claims with them:
 *
 *  - For claims row k (a claim under a reading, as claims_evaluate orders
 *    them) and variant v, the claim's own statistic (claims_stat_on) is
 *    computed on the reference cases in the claim's KE range that both the
 *    base and the variant ran to the end, weighted by the cases' campaign
 *    weights, once on the base runs and once on the variant's.  The shift
 *    is their difference (for an energy, claims_log_scale: the log of their
 *    ratio), with a 95 % paired percentile bootstrap interval (cases
 *    resampled, both runs of a case together).
 *  - The campaign's row is moved by that shift: ours + shift, and each side
 *    of its interval widened by the shift interval's side, in quadrature
 *    (the campaign and the reference set are independent samples); a share
 *    stays within [0, 1].  claims_judge then gives the verdict under the
 *    variant.
 *  - The claim holds when that verdict equals the campaign's; it flips
 *    (to the verdict named) when the shift alone, without its uncertainty,
 *    already changes the verdict, and is unsure when only the widening
 *    does; it is unmeasured when fewer than
 *    claims.sensitivity_min_n reference cases lie in its range or its
 *    statistic is undefined there (base, variant, or most resamples). */
#ifndef DUSTRIM_SENSITIVITY_H
#define DUSTRIM_SENSITIVITY_H

#include <stddef.h>
#include <stdio.h>

#include "claims.h"
#include "conf.h"
#include "err.h"
#include "h5io.h"
#include "record.h"
#include "stats.h"

#define SENSITIVITY_SCHEMA "dustrim-sensitivity"
#define SENSITIVITY_VERSION 1
#define SENSITIVITY_MAX_VARIANTS 16   /* variant slots v1 .. v16 of sensitivity.conf */
#define SENSITIVITY_NAME_MAX 48       /* characters of a variant name */

/* The runs of one sensitivity stage. */
typedef struct {
    size_t ncases;                    /* 1, reference cases */
    size_t nvar;                      /* 1, variants (the base not counted) */
    char name[SENSITIVITY_MAX_VARIANTS][SENSITIVITY_NAME_MAX]; /* text, variant names */
    char sets[SENSITIVITY_MAX_VARIANTS][CONF_STR_MAX];         /* text, their assignments, resolved */
    record_t *rec;                    /* (1 + nvar) x ncases: run 0 the base, run v + 1 variant v */
    double *weight;                   /* 1, ncases: the campaign probability each case stands for */
} sensitivity_runs;

void sensitivity_init(sensitivity_runs *R);
void sensitivity_free(sensitivity_runs *R);

/* sensitivity.h5: the runs as one record table (/collisions, run-major),
 * /case_weight, and per variant the root attributes variant_<v>_name and
 * variant_<v>_sets (v from 1; the count in "variants"). */
int sensitivity_write(const char *path, const sensitivity_runs *R, const h5io_prov *prov,
                      err_t *e);
int sensitivity_read(const char *path, sensitivity_runs *R, err_t *e);

/* holds: the moved row's verdict is the campaign's; flips: the shift alone
 * (the row moved by it, its interval not widened) already changes the
 * verdict; unsure: the shift alone keeps it, but not once its own
 * uncertainty widens the interval (the variant may change the verdict; the
 * reference set cannot tell); unmeasured: see above. */
typedef enum {
    SENSITIVITY_HOLDS, SENSITIVITY_FLIPS, SENSITIVITY_UNSURE, SENSITIVITY_UNMEASURED
} sensitivity_fate;

/* One claims row under one variant. */
typedef struct {
    size_t m;                         /* 1, reference cases measured */
    double base, var;                 /* the statistic on them: base runs, variant runs */
    double shift, shift_lo, shift_hi; /* var - base, or ln(var / base) for an energy; 95 % */
    int log_scale;                    /* 1: the shift is a log ratio */
    claims_row row;                   /* the campaign's row moved by the shift, judged again */
    const char *point_verdict;        /* the verdict of the row moved by the shift alone */
    sensitivity_fate fate;
    const char *why;                  /* unmeasured: the reason, a few words */
} sensitivity_cell;

/* The campaign's row r moved by a shift d with interval [dlo, dhi] (rules
 * above; log_scale: d is a log ratio) and judged again -> *out. */
void sensitivity_apply(const stats_params *p, const claims_row *r, double d, double dlo,
                       double dhi, int log_scale, claims_row *out);

/* The fate of the campaign's row r under a shift d [dlo, dhi]: the row
 * moved and widened (sensitivity_apply) -> *moved, the verdict of the row
 * moved by d alone -> *point_verdict, and the rule above. */
sensitivity_fate sensitivity_classify(const stats_params *p, const claims_row *r, double d,
                                      double dlo, double dhi, int log_scale, claims_row *moved,
                                      const char **point_verdict);

/* Every claims row (rows, as claims_evaluate wrote them, nrows =
 * claims_nrows()) under every variant of R: out[k * R->nvar + v]. */
int sensitivity_evaluate(const stats_params *p, const claims_row *rows, size_t nrows,
                         const sensitivity_runs *R, sensitivity_cell *out, err_t *e);

/* A cell as one word for claims.dat: "holds", "flips:<verdict>",
 * "unsure:<verdict>" (the moved row's verdict), "unmeasured". */
const char *sensitivity_word(const sensitivity_cell *c, char *buf, size_t n);

/* tables/claims-sensitivity.dat: one line per claims row and variant, with
 * the shift and the moved row. */
int sensitivity_write_table(const claims_row *rows, size_t nrows, const sensitivity_runs *R,
                            const sensitivity_cell *cells, long min_n, const char *label,
                            const char *path, err_t *e);

/* The claims' macros with the survival columns (claims_write_macros_cols)
 * and the sensitivity macros (docs/analysis.md lists them; min_n is
 * claims.sensitivity_min_n); R NULL: no variants (the macros still
 * defined, empty). */
void sensitivity_write_macros(const claims_row *rows, size_t nrows, const sensitivity_runs *R,
                              const sensitivity_cell *cells, long min_n, FILE *f);

#endif
