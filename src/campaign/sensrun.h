/* sensrun: the sensitivity stage's configuration (sensitivity.conf; issue
 * 13, item 5; docs/analysis.md, "Model sensitivity").
 *
 * The stage runs the trade-off's reference set (tradeoff.conf's [select]:
 * the same piles, projectiles, speeds, angle and seed) at the campaign's
 * own settings (collide.conf, plus run.common) once unchanged and once per
 * variant.  A variant is a named list of collide or material assignments,
 * as a trade-off setting is ("name: key=value ..."); "key*=f" multiplies
 * the base value of a real key by f, so that "A*=2" doubles the material's
 * damping constant whatever the material file holds. */
#ifndef DUSTRIM_SENSRUN_H
#define DUSTRIM_SENSRUN_H

#include <stddef.h>

#include "cli.h"
#include "collide.h"
#include "conf.h"
#include "err.h"
#include "sensitivity.h"
#include "tradeoff.h"

#define SENSRUN_CASES_ALL "all"
#define SENSRUN_CASES_GRID "grid"
#define SENSRUN_CASES_HIGH "high"

typedef struct {
    /* [run] */
    char cases[CONF_STR_MAX];        /* text, all | grid | high: which reference cases run */
    char common[CONF_STR_MAX];       /* text, --set list for every run, the base included ("none") */
    /* [variants] */
    char slot[SENSITIVITY_MAX_VARIANTS][CONF_STR_MAX]; /* text, "name: key=value ..." or "none" */
} sensrun_params;

conf_schema sensrun_schema(void);
int sensrun_load(const char *path, const cli_sets *sets, sensrun_params *S, err_t *e);

/* Whether a reference case runs under run.cases. */
int sensrun_keeps(const sensrun_params *S, const tradeoff_case *c);

/* A variant's assignments resolved against the base configuration (P,
 * mat): "key=value" as written, "key*=f" as key=(base value x f), with the
 * base value of a real collide or material key; the result, blank-
 * separated, into out.  Errors name the variant and the assignment. */
int sensrun_resolve(const tradeoff_setting *v, const collide_params *P, const material_t *mat,
                    char *out, size_t n, err_t *e);

#endif
