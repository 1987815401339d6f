#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "material.h"
#include "sensrun.h"

#define SK(sec, key, type, unit, def, lo, hi, choices, field, doc) \
    {sec, key, type, unit, def, lo, hi, choices, offsetof(sensrun_params, field), doc}
#define SSLOT(k) \
    SK("variants", "v" #k, CONF_STR, "", "none", 0, 0, NULL, slot[k - 1], \
       "variant slot: \"name: key=value key*=factor ...\" (collide or material keys; *= scales " \
       "the base value), none = unused")

static const conf_key sensrun_keys[] = {
    SK("run", "cases", CONF_STR, "", "all", 0, 0, "all|grid|high", cases,
       "which of the trade-off's reference cases run: all, the grid alone, or the high-KE part "
       "alone"),
    SK("run", "common", CONF_STR, "", "none", 0, 0, NULL, common,
       "--set list applied to every run, the base included (none: the campaign's collide.conf "
       "exactly, the model the claims are computed from)"),
    SSLOT(1), SSLOT(2), SSLOT(3), SSLOT(4), SSLOT(5), SSLOT(6), SSLOT(7), SSLOT(8),
    SSLOT(9), SSLOT(10), SSLOT(11), SSLOT(12), SSLOT(13), SSLOT(14), SSLOT(15), SSLOT(16),
};

conf_schema sensrun_schema(void)
{
    conf_schema s = {"sensitivity",
                     "Read by `dustrim-sensitivity` (stage sensitivity): which of the trade-off's "
                     "reference cases run, and the model variants run on them besides the base "
                     "(docs/analysis.md, \"Model sensitivity\").",
                     sensrun_keys, sizeof sensrun_keys / sizeof sensrun_keys[0]};
    return s;
}

int sensrun_load(const char *path, const cli_sets *sets, sensrun_params *S, err_t *e)
{
    conf_schema s = sensrun_schema();
    memset(S, 0, sizeof *S);
    ERR_TRY(cli_config(&s, path, sets, S, e));
    /* Every slot in use must parse: a bad one is named here, once. */
    for (int k = 0; k < SENSITIVITY_MAX_VARIANTS; k++) {
        if (tradeoff_slot_unused(S->slot[k])) continue;
        tradeoff_setting t;
        if (tradeoff_parse_setting(S->slot[k], &t, e))
            return err_prefix(e, "%s: variants.v%d: ", path ? path : "defaults", k + 1);
        if (strlen(t.name) >= SENSITIVITY_NAME_MAX)
            return err_set(e, ERR_INPUT, "%s: variants.v%d: name '%s' is longer than %d",
                           path ? path : "defaults", k + 1, t.name, SENSITIVITY_NAME_MAX - 1);
        if (!strcmp(t.name, "base"))
            return err_set(e, ERR_INPUT, "%s: variants.v%d: 'base' names the unchanged runs",
                           path ? path : "defaults", k + 1);
    }
    return ERR_OK;
}

int sensrun_keeps(const sensrun_params *S, const tradeoff_case *c)
{
    if (!strcmp(S->cases, SENSRUN_CASES_GRID)) return !c->high;
    if (!strcmp(S->cases, SENSRUN_CASES_HIGH)) return c->high;
    return 1;
}

/* The base value of a real key of the collide or the material schema. */
static int sensrun_base(const char *key, const collide_params *P, const material_t *mat,
                        double *v)
{
    const conf_key *k = conf_find(&material_schema, key);
    const void *target = mat;
    if (!k) {
        k = conf_find(&collide_schema, key);
        target = P;
    }
    if (!k || k->type != CONF_REAL) return k ? -1 : 0;
    *v = *(const double *)((const char *)target + k->offset);
    return 1;
}

int sensrun_resolve(const tradeoff_setting *v, const collide_params *P, const material_t *mat,
                    char *out, size_t n, err_t *e)
{
    size_t len = 0;
    out[0] = '\0';
    for (int j = 0; j < v->sets.nsets; j++) {
        const char *a = v->sets.sets[j];
        char one[CONF_STR_MAX];
        const char *star = strstr(a, "*=");
        if (star) {
            char key[CONF_STR_MAX];
            snprintf(key, sizeof key, "%.*s", (int)(star - a), a);
            char *end = NULL;
            double f = strtod(star + 2, &end);
            if (end == star + 2 || *end || !isfinite(f) || !(f > 0))
                return err_set(e, ERR_INPUT, "variant '%s': %s: the factor must be a positive "
                                             "number", v->name, a);
            double base;
            int got = sensrun_base(key, P, mat, &base);
            if (got == 0)
                return err_set(e, ERR_INPUT, "variant '%s': %s: unknown key '%s'", v->name, a,
                               key);
            if (got < 0)
                return err_set(e, ERR_INPUT, "variant '%s': %s: '%s' is not a real-valued key",
                               v->name, a, key);
            /* the shortest text that reads back as the same double */
            double x = base * f;
            for (int digits = 15; digits <= 17; digits++) {
                snprintf(one, sizeof one, "%s=%.*g", key, digits, x);
                if (strtod(strchr(one, '=') + 1, NULL) == x) break;
            }
        } else {
            snprintf(one, sizeof one, "%s", a);
        }
        int w = snprintf(out + len, n - len, "%s%s", len ? " " : "", one);
        if (w < 0 || (size_t)w >= n - len)
            return err_set(e, ERR_INPUT, "variant '%s': its assignments exceed %zu characters",
                           v->name, n - 1);
        len += (size_t)w;
    }
    return ERR_OK;
}
