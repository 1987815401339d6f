#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_rng.h>

#include "rng.h"
#include "campaign.h"
#include "tradeoff.h"

#define TRADEOFF_STAGE "tradeoff"
#define TRADEOFF_DEG (M_PI / 180.0)

const char *const tradeoff_q_names[TRADEOFF_NQ] = {"displaced", "lost", "dthickness",
                                                   "dporosity", "dmass"};

#define TK(sec, key, type, unit, def, lo, hi, field, doc) \
    {sec, key, type, unit, def, lo, hi, NULL, offsetof(tradeoff_params, field), doc}
#define TSLOT(k) \
    TK("settings", "s" #k, CONF_STR, "", "none", 0, 0, slot[k - 1], \
       "setting slot: \"name: key=value key=value ...\" (collide or material keys), none = unused")

static const conf_key tradeoff_keys[] = {
    TK("select", "porosity_q", CONF_STR, "1", "0 1", 0, 0, porosity_q,
       "pile porosity quantiles (compact 0 .. porous 1), crossed with thickness_q"),
    TK("select", "thickness_q", CONF_STR, "1", "0 1", 0, 0, thickness_q,
       "pile thickness quantiles (thin 0 .. thick 1); each pair picks the nearest pile in rank space"),
    TK("select", "max_pile_grains", CONF_INT, "1", "1000000000", 1, 1e9, max_pile_grains,
       "only piles of at most this many grains are candidates (keeps the reference affordable)"),
    TK("select", "monomer_q", CONF_STR, "1", "0.5", 0, 0, monomer_q,
       "mass quantiles among the monomer projectiles (none = no monomers)"),
    TK("select", "aggregate_q", CONF_STR, "1", "0.5", 0, 0, aggregate_q,
       "mass quantiles among the aggregate projectiles (none = no aggregates)"),
    TK("select", "speeds", CONF_INT, "1", "3", 1, 64, speeds,
       "speeds per (pile, projectile): midpoints of equal log intervals of the campaign's range"),
    TK("select", "angle", CONF_REAL, "deg", "15", 0, 89, angle_deg,
       "incidence angle of every reference collision (the campaign's mean for 0-30 deg)"),
    TK("select", "seed", CONF_INT, "1", "7", 0, 9.2e18, seed,
       "run seed of the collisions' engine streams (orientation, azimuth)"),
    TK("select", "common", CONF_STR, "", "none", 0, 0, common,
       "--set list applied to every run, the reference and the default included (e.g. a shorter run.t_end)"),
    TK("select", "high_aggregate_q", CONF_STR, "1", "none", 0, 0, high_aggregate_q,
       "the high-KE part (issue 14): mass quantiles among the aggregates, each at every "
       "high_speeds value into every pile of porosity_q x thickness_q (none = no high-KE part)"),
    TK("select", "high_speeds", CONF_STR, "m/s", "20 45 100", 0, 0, high_speeds,
       "impact speeds of the high-KE part (inside the campaign's speed_min..speed_max)"),
    TK("select", "high_max_pile_grains", CONF_INT, "1", "1000000000", 1, 1e9, high_max_pile_grains,
       "the high-KE part's pile cap: only piles of at most this many grains are candidates"),
    TK("select", "replicates", CONF_INT, "1", "1", 1, 16, replicates,
       "runs of every case (grid and high-KE) at distinct seeds, i.e. projectile orientations and "
       "azimuths, each with a 1/replicates share of the case's weight: the chaos of an "
       "energetic impact then shows in the paired differences (noise_keK)"),
    TK("select", "high_settings", CONF_STR, "", "all", 0, 0, high_settings,
       "names of the settings run on the high-KE part besides the reference and the default "
       "(all = every setting, none = only those two)"),
    TK("reference", "sets", CONF_STR, "", "model.dt_factor=0.005", 0, 0, reference,
       "the reference: --set list on top of collide.conf (issue 7: dt_factor 4x smaller, no shortcuts)"),
    TK("stats", "ke_edges", CONF_STR, "J", "1e-16 1e-13 1e-10 1e-7", 0, 0, ke_edges,
       "edges of the KE bins of the campaign-level statistics (increasing)"),
    TK("stats", "floor", CONF_REAL, "1", "0.01", 1e-9, 1, floor,
       "smallest denominator of a relative bin error (a bin mean below it is judged absolutely)"),
    TK("stats", "goal_speedup", CONF_REAL, "1", "5", 1, 1e6, goal_speedup,
       "issue 7's goal: the default at least this many times cheaper than the reference"),
    TK("stats", "goal_error", CONF_REAL, "1", "0.02", 0, 1, goal_error,
       "issue 7's goal: every binned statistic within this relative error"),
    TSLOT(1), TSLOT(2), TSLOT(3), TSLOT(4), TSLOT(5), TSLOT(6), TSLOT(7), TSLOT(8),
    TSLOT(9), TSLOT(10), TSLOT(11), TSLOT(12), TSLOT(13), TSLOT(14), TSLOT(15), TSLOT(16),
    TSLOT(17), TSLOT(18), TSLOT(19), TSLOT(20), TSLOT(21), TSLOT(22), TSLOT(23), TSLOT(24),
};

conf_schema tradeoff_schema(void)
{
    conf_schema s = {"tradeoff",
                     "Read by `dustrim-tradeoff` (stage tradeoff): which reference collisions, "
                     "the reference accuracy, the named settings and the binned statistics "
                     "(docs/tradeoff.md).",
                     tradeoff_keys, sizeof tradeoff_keys / sizeof tradeoff_keys[0]};
    return s;
}

int tradeoff_parse_list(const char *what, const char *text, double *out, size_t max, size_t *n,
                        err_t *e)
{
    *n = 0;
    if (!strcmp(text, TRADEOFF_NONE)) return ERR_OK;
    return conf_parse_reals(what, text, out, max, n, e);
}

int tradeoff_load(const char *path, const cli_sets *sets, tradeoff_params *T, err_t *e)
{
    conf_schema s = tradeoff_schema();
    memset(T, 0, sizeof *T);
    ERR_TRY(cli_config(&s, path, sets, T, e));
    const char *where = path ? path : "defaults";
    double v[TRADEOFF_MAX_LIST];
    size_t n;
    const struct { const char *name; const char *text; int unit; int need; } lists[] = {
        {"select.porosity_q", T->porosity_q, 1, 1}, {"select.thickness_q", T->thickness_q, 1, 1},
        {"select.monomer_q", T->monomer_q, 1, 0}, {"select.aggregate_q", T->aggregate_q, 1, 0},
        {"select.high_aggregate_q", T->high_aggregate_q, 1, 0},
        {"stats.ke_edges", T->ke_edges, 0, 1}};
    for (size_t l = 0; l < sizeof lists / sizeof lists[0]; l++) {
        char what[128];
        snprintf(what, sizeof what, "%s: %s", where, lists[l].name);
        ERR_TRY(tradeoff_parse_list(what, lists[l].text, v, TRADEOFF_MAX_LIST, &n, e));
        if (lists[l].need && n == 0) return err_set(e, ERR_INPUT, "%s: empty list", what);
        for (size_t i = 0; i < n; i++) {
            if (lists[l].unit && (v[i] < 0 || v[i] > 1))
                return err_set(e, ERR_INPUT, "%s: %g is outside [0, 1]", what, v[i]);
            if (!lists[l].unit && (v[i] <= 0 || (i > 0 && v[i] <= v[i - 1])))
                return err_set(e, ERR_INPUT, "%s: edges must be positive and increasing", what);
        }
        if (!lists[l].unit && n < 2)
            return err_set(e, ERR_INPUT, "%s: at least two edges (one bin)", what);
    }
    ERR_TRY(tradeoff_parse_list("select", T->monomer_q, v, TRADEOFF_MAX_LIST, &n, e));
    size_t nm = n;
    ERR_TRY(tradeoff_parse_list("select", T->aggregate_q, v, TRADEOFF_MAX_LIST, &n, e));
    if (nm + n == 0)
        return err_set(e, ERR_INPUT, "%s: select.monomer_q, select.aggregate_q: both empty", where);
    ERR_TRY(tradeoff_parse_list("select", T->high_aggregate_q, v, TRADEOFF_MAX_LIST, &n, e));
    size_t nh = n;
    char what[128];
    snprintf(what, sizeof what, "%s: select.high_speeds", where);
    ERR_TRY(tradeoff_parse_list(what, T->high_speeds, v, TRADEOFF_MAX_LIST, &n, e));
    if (nh > 0 && n == 0)
        return err_set(e, ERR_INPUT, "%s: empty list (select.high_aggregate_q is set)", what);
    for (size_t i = 0; i < n; i++)
        if (!(v[i] > 0))
            return err_set(e, ERR_INPUT, "%s: %g is not a positive speed", what, v[i]);
    tradeoff_setting st;
    ERR_TRY(tradeoff_parse_sets("reference", T->reference, &st, e));
    ERR_TRY(tradeoff_parse_sets("common", T->common, &st, e));
    for (int k = 0; k < TRADEOFF_MAX_SLOTS; k++) {
        if (tradeoff_slot_unused(T->slot[k])) continue;
        int r = tradeoff_parse_setting(T->slot[k], &st, e);
        if (r) return err_prefix(e, "%s: settings.s%d: ", where, k + 1);
        if (!strcmp(st.name, "default") || !strcmp(st.name, "reference"))
            return err_set(e, ERR_INPUT, "%s: settings.s%d: the name '%s' is reserved", where,
                           k + 1, st.name);
        for (int j = 0; j < k; j++) {
            tradeoff_setting o;
            if (!tradeoff_slot_unused(T->slot[j]) && tradeoff_parse_setting(T->slot[j], &o, e) == ERR_OK &&
                !strcmp(o.name, st.name))
                return err_set(e, ERR_INPUT, "%s: settings.s%d: name '%s' already used by s%d",
                               where, k + 1, st.name, j + 1);
        }
    }
    /* Every name of select.high_settings is a setting of a slot. */
    char names[CONF_STR_MAX], *save = NULL;
    snprintf(names, sizeof names, "%s", T->high_settings);
    for (char *t = strtok_r(names, " \t", &save); t; t = strtok_r(NULL, " \t", &save)) {
        if (!strcmp(t, TRADEOFF_ALL) || !strcmp(t, TRADEOFF_NONE) || !strcmp(t, "default"))
            continue;
        int found = 0;
        for (int k = 0; k < TRADEOFF_MAX_SLOTS && !found; k++)
            found = !tradeoff_slot_unused(T->slot[k]) &&
                    tradeoff_parse_setting(T->slot[k], &st, e) == ERR_OK && !strcmp(st.name, t);
        if (!found)
            return err_set(e, ERR_INPUT, "%s: select.high_settings: '%s' is no setting of "
                           "[settings]", where, t);
    }
    T->angle = T->angle_deg * TRADEOFF_DEG;
    return ERR_OK;
}

int tradeoff_high_runs(const tradeoff_params *T, const char *name)
{
    if (!strcmp(name, "reference") || !strcmp(name, "default")) return 1;
    char names[CONF_STR_MAX], *save = NULL;
    snprintf(names, sizeof names, "%s", T->high_settings);
    for (char *t = strtok_r(names, " \t", &save); t; t = strtok_r(NULL, " \t", &save))
        if (!strcmp(t, TRADEOFF_ALL) || !strcmp(t, name)) return 1;
    return 0;
}

int tradeoff_slot_unused(const char *slot)
{
    return !strcmp(slot, TRADEOFF_NONE);
}

int tradeoff_parse_sets(const char *name, const char *text, tradeoff_setting *s, err_t *e)
{
    memset(s, 0, sizeof *s);
    snprintf(s->name, sizeof s->name, "%s", name);
    snprintf(s->text, sizeof s->text, "%s", text);
    snprintf(s->buf, sizeof s->buf, "%s", strcmp(text, TRADEOFF_NONE) ? text : "");
    char *save = NULL;
    for (char *t = strtok_r(s->buf, " \t", &save); t; t = strtok_r(NULL, " \t", &save)) {
        char *eq = strchr(t, '=');
        if (eq == NULL || eq == t)
            return err_set(e, ERR_INPUT, "%s: '%s' is not a key=value assignment", name, t);
        ERR_TRY(cli_add_set(&s->sets, t, e));
    }
    return ERR_OK;
}

int tradeoff_parse_setting(const char *slot, tradeoff_setting *s, err_t *e)
{
    const char *colon = strchr(slot, ':');
    if (colon == NULL)
        return err_set(e, ERR_INPUT, "'%s': expected \"name: key=value ...\"", slot);
    size_t len = (size_t)(colon - slot);
    while (len > 0 && isspace((unsigned char)slot[len - 1])) len--;
    size_t start = 0;
    while (start < len && isspace((unsigned char)slot[start])) start++;
    if (len == start || len - start >= TRADEOFF_NAME_MAX)
        return err_set(e, ERR_INPUT, "'%s': the name must have 1 to %d characters", slot,
                       TRADEOFF_NAME_MAX - 1);
    char name[TRADEOFF_NAME_MAX];
    memcpy(name, slot + start, len - start);
    name[len - start] = '\0';
    for (const char *p = name; *p; p++)
        if (!isalnum((unsigned char)*p) && *p != '_' && *p != '-')
            return err_set(e, ERR_INPUT, "'%s': name '%s': letters, digits, '_' or '-' only", slot,
                           name);
    return tradeoff_parse_sets(name, colon + 1, s, e);
}

/* --- the grid ------------------------------------------------------------ */

/* Rank (0..n-1, ties by index) of element k of v among the candidates. */
static double tradeoff_rank(const double *v, const int *cand, size_t n, size_t k)
{
    long r = 0;
    for (size_t i = 0; i < n; i++)
        if (cand[i] && i != k && (v[i] < v[k] || (v[i] == v[k] && i < k))) r++;
    return (double)r;
}

long tradeoff_pick_pile(const piles_t *piles, double qp, double qt, long max_grains)
{
    size_t n = piles->npiles, nc = 0;
    int *cand = calloc(n ? n : 1, sizeof *cand);
    if (cand == NULL) return -1;
    for (size_t k = 0; k < n; k++) nc += (cand[k] = piles->count[k] <= max_grains);
    long best = -1;
    double bd = INFINITY;
    for (size_t k = 0; k < n; k++) {
        if (!cand[k]) continue;
        double scale = nc > 1 ? (double)(nc - 1) : 1.0;
        double rp = tradeoff_rank(piles->porosity, cand, n, k) / scale;
        double rt = tradeoff_rank(piles->thickness, cand, n, k) / scale;
        double d = (rp - qp) * (rp - qp) + (rt - qt) * (rt - qt);
        if (d < bd) {
            bd = d;
            best = (long)k;
        }
    }
    free(cand);
    return best;
}

long tradeoff_pick_projectile(const projectiles_t *proj, int monomer, double q)
{
    size_t n = proj->nproj, nc = 0;
    int *cand = calloc(n ? n : 1, sizeof *cand);
    if (cand == NULL) return -1;
    for (size_t j = 0; j < n; j++) nc += (cand[j] = (proj->kind[j] == PROJ_MONOMER) == monomer);
    long want = nc ? lround(q * (double)(nc - 1)) : -1, pick = -1;
    for (size_t j = 0; j < n && want >= 0; j++)
        if (cand[j] && (long)tradeoff_rank(proj->mass, cand, n, j) == want) pick = (long)j;
    free(cand);
    return pick;
}

static int tradeoff_has(const long *v, size_t n, long x)
{
    for (size_t i = 0; i < n; i++)
        if (v[i] == x) return 1;
    return 0;
}

/* Case i's KE bin and its engine stream seed (rng_stream(seed, "tradeoff", i)). */
static int tradeoff_case_finish(const tradeoff_params *T, const double *edges, size_t ne,
                                tradeoff_case *c, size_t i, err_t *e)
{
    c->bin = -1;
    for (size_t q = 0; q + 1 < ne; q++)
        if (c->ke >= edges[q] && c->ke < edges[q + 1]) c->bin = (long)q;
    gsl_rng *r = rng_stream((uint64_t)T->seed, TRADEOFF_STAGE, (uint64_t)i, e);
    if (r == NULL) return e->code;
    c->seed = (gsl_rng_get(r) ^ ((uint64_t)gsl_rng_get(r) << 32)) & ((1ULL << 62) - 1);
    gsl_rng_free(r);
    return ERR_OK;
}

/* The piles of porosity_q x thickness_q among those of at most cap grains
 * (duplicates dropped) -> pl[*npl]; `key` names the cap in the error. */
static int tradeoff_piles(const piles_t *piles, const double *qp, size_t np, const double *qt,
                          size_t nt, long cap, const char *key, long *pl, size_t *npl, err_t *e)
{
    *npl = 0;
    for (size_t a = 0; a < np; a++)
        for (size_t b = 0; b < nt; b++) {
            long k = tradeoff_pick_pile(piles, qp[a], qt[b], cap);
            if (k < 0)
                return err_set(e, ERR_INPUT, "no pile with at most %ld grains (%s)", cap, key);
            if (!tradeoff_has(pl, *npl, k)) pl[(*npl)++] = k;
        }
    return ERR_OK;
}

int tradeoff_cases(const tradeoff_params *T, const campaign_params *C, const piles_t *piles,
                   const projectiles_t *proj, tradeoff_case **cases, size_t *ncases, err_t *e)
{
    double qp[TRADEOFF_MAX_LIST], qt[TRADEOFF_MAX_LIST], qm[TRADEOFF_MAX_LIST];
    double qa[TRADEOFF_MAX_LIST], edges[TRADEOFF_MAX_LIST], qh[TRADEOFF_MAX_LIST];
    double vh[TRADEOFF_MAX_LIST];
    size_t np, nt, nm, na, ne, nqh, nvh;
    ERR_TRY(tradeoff_parse_list("select.porosity_q", T->porosity_q, qp, TRADEOFF_MAX_LIST, &np, e));
    ERR_TRY(tradeoff_parse_list("select.thickness_q", T->thickness_q, qt, TRADEOFF_MAX_LIST, &nt, e));
    ERR_TRY(tradeoff_parse_list("select.monomer_q", T->monomer_q, qm, TRADEOFF_MAX_LIST, &nm, e));
    ERR_TRY(tradeoff_parse_list("select.aggregate_q", T->aggregate_q, qa, TRADEOFF_MAX_LIST, &na, e));
    ERR_TRY(tradeoff_parse_list("select.high_aggregate_q", T->high_aggregate_q, qh,
                                TRADEOFF_MAX_LIST, &nqh, e));
    ERR_TRY(tradeoff_parse_list("select.high_speeds", T->high_speeds, vh, TRADEOFF_MAX_LIST, &nvh, e));
    ERR_TRY(tradeoff_parse_list("stats.ke_edges", T->ke_edges, edges, TRADEOFF_MAX_LIST, &ne, e));
    long pl[TRADEOFF_MAX_LIST * TRADEOFF_MAX_LIST], pm[TRADEOFF_MAX_LIST], pa[TRADEOFF_MAX_LIST];
    long plh[TRADEOFF_MAX_LIST * TRADEOFF_MAX_LIST], ph[TRADEOFF_MAX_LIST];
    size_t npl = 0, npm = 0, npa = 0, nplh = 0, nph = 0;
    ERR_TRY(tradeoff_piles(piles, qp, np, qt, nt, T->max_pile_grains, "select.max_pile_grains",
                           pl, &npl, e));
    for (size_t a = 0; a < nm; a++) {
        long j = tradeoff_pick_projectile(proj, 1, qm[a]);
        if (j < 0) return err_set(e, ERR_INPUT, "select.monomer_q: the library has no monomers");
        if (!tradeoff_has(pm, npm, j)) pm[npm++] = j;
    }
    for (size_t a = 0; a < na; a++) {
        long j = tradeoff_pick_projectile(proj, 0, qa[a]);
        if (j < 0)
            return err_set(e, ERR_INPUT, "select.aggregate_q: the library has no aggregates");
        if (!tradeoff_has(pa, npa, j)) pa[npa++] = j;
    }
    /* The high-KE part (issue 14): the aggregates of high_aggregate_q at
     * every high_speeds value into every pile of the grid under its own cap. */
    double vlo = INFINITY;
    if (nqh > 0) {
        ERR_TRY(tradeoff_piles(piles, qp, np, qt, nt, T->high_max_pile_grains,
                               "select.high_max_pile_grains", plh, &nplh, e));
        for (size_t a = 0; a < nqh; a++) {
            long j = tradeoff_pick_projectile(proj, 0, qh[a]);
            if (j < 0)
                return err_set(e, ERR_INPUT, "select.high_aggregate_q: the library has no "
                               "aggregates");
            if (!tradeoff_has(ph, nph, j)) ph[nph++] = j;
        }
        for (size_t k = 0; k < nvh; k++) {
            if (vh[k] < C->speed_min || vh[k] > C->speed_max)
                return err_set(e, ERR_INPUT, "select.high_speeds: %g m/s is outside the "
                               "campaign's speed_min..speed_max (%g..%g m/s)", vh[k],
                               C->speed_min, C->speed_max);
            vlo = fmin(vlo, vh[k]);
        }
        if (C->monomer_fraction >= 1)
            return err_set(e, ERR_INPUT, "select.high_aggregate_q: the campaign draws no "
                           "aggregates (campaign.monomer_fraction = 1)");
    } else nvh = 0;
    /* The campaign's share of each class (campaign_draw: monomer with
     * probability monomer_fraction); a class not selected gives its share
     * to the other. */
    double share_m = npa == 0 ? 1.0 : npm == 0 ? 0.0 : C->monomer_fraction;
    size_t nlow = npl * (npm + npa) * (size_t)T->speeds, nhigh = nplh * nph * nvh;
    size_t n = nlow + nhigh;
    tradeoff_case *c = err_malloc(e, n, sizeof *c, "tradeoff cases");
    if (c == NULL) return e->code;
    memset(c, 0, n * sizeof *c);
    size_t i = 0;
    for (size_t a = 0; a < npl; a++)
        for (size_t b = 0; b < npm + npa; b++) {
            int agg = b >= npm;
            long j = agg ? pa[b - npm] : pm[b];
            double wclass = agg ? (1 - share_m) / (double)npa : share_m / (double)npm;
            for (long s = 0; s < T->speeds; s++, i++) {
                c[i].pile = (size_t)pl[a];
                c[i].projectile = (size_t)j;
                c[i].aggregate = agg;
                c[i].speed = C->speed_min * pow(C->speed_max / C->speed_min,
                                                ((double)s + 0.5) / (double)T->speeds);
                c[i].angle = T->angle;
                c[i].ke = record_ke(proj->mass[j], c[i].speed);
                c[i].weight = wclass / (double)npl / (double)T->speeds;
                if (tradeoff_case_finish(T, edges, ne, &c[i], i, e)) {
                    free(c);
                    return e->code;
                }
            }
        }
    /* A high-KE case stands for an equal part of the campaign's aggregate
     * impacts at speeds from the lowest of high_speeds to speed_max (the
     * log-uniform share log(speed_max / v_lo) / log(speed_max / speed_min)
     * of (1 - monomer_fraction)); those impacts are also in the low part's
     * top speed interval, so the summed weights exceed 1 by that share and
     * every mean divides by the weights it sums. */
    double whigh = nhigh ? (1 - C->monomer_fraction) *
                               (C->speed_max > C->speed_min
                                    ? log(C->speed_max / vlo) / log(C->speed_max / C->speed_min)
                                    : 1.0) / (double)nhigh
                         : 0;
    if (nhigh && !(whigh > 0)) whigh = 1.0 / (double)nhigh;  /* vlo = speed_max: a point */
    for (size_t a = 0; a < nplh; a++)
        for (size_t b = 0; b < nph; b++)
            for (size_t s = 0; s < nvh; s++, i++) {
                c[i].pile = (size_t)plh[a];
                c[i].projectile = (size_t)ph[b];
                c[i].aggregate = 1;
                c[i].speed = vh[s];
                c[i].angle = T->angle;
                c[i].ke = 0.5 * proj->mass[ph[b]] * vh[s] * vh[s];  /* paper: KE = m v^2 / 2 */
                c[i].weight = whigh;
                c[i].high = 1;
                if (tradeoff_case_finish(T, edges, ne, &c[i], i, e)) {
                    free(c);
                    return e->code;
                }
            }
    /* Replicates (issue 14): copies of every case after the first n, case i's
     * r-th copy at index n (r - 1) + i, each with its own engine stream
     * (tradeoff_case_finish at that index), so that the first n cases, their
     * seeds and their cached runs stay what they are without replicates. */
    if (T->replicates > 1) {
        size_t R = (size_t)T->replicates;
        tradeoff_case *g = realloc(c, n * R * sizeof *g);
        if (g == NULL) {
            free(c);
            return err_set(e, ERR_RUNTIME, "out of memory for %zu tradeoff cases", n * R);
        }
        c = g;
        for (size_t k = 0; k < n; k++) c[k].weight /= (double)R;
        for (size_t r = 1; r < R; r++)
            for (size_t k = 0; k < n; k++) {
                size_t m = n * r + k;
                c[m] = c[k];
                if (tradeoff_case_finish(T, edges, ne, &c[m], m, e)) {
                    free(c);
                    return e->code;
                }
            }
        n *= R;
    }
    *cases = c;
    *ncases = n;
    return ERR_OK;
}

/* --- one run ------------------------------------------------------------- */

static double tradeoff_thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The larger of a and b, NaN when either is (a failure is never hidden). */
static double tradeoff_nanmax(double a, double b)
{
    return (isnan(a) || isnan(b)) ? NAN : fmax(a, b);
}


int tradeoff_run_case(const collide_params *P, const material_t *mat, const outcome_params *op,
                      const piles_t *piles, const projectiles_t *proj, const tradeoff_case *c,
                      record_t *rec, double *vmax, err_t *e)
{
    if (vmax) *vmax = NAN;
    /* Aimed at the pile axis.  A reference case is chosen, not drawn: it
     * belongs to no stratum and carries no design weight of a population. */
    campaign_choice ch = {c->pile, c->projectile, c->speed, c->angle, 0, 0, c->seed, -1, 1, 1};
    collide_input in;
    campaign_setup(piles, proj, &ch, 0, &in, rec);
    collide_result res;
    memset(&res, 0, sizeof res);
    double t0 = tradeoff_thread_cpu();
    int st = collide_run(P, mat, &in, &res, e);
    double cpu = tradeoff_thread_cpu() - t0;
    if (st) {
        collide_result_free(&res);
        return st;
    }
    if (vmax) {
        double v2 = 0;
        for (int k = -1; k < COLLIDE_NFRAMES; k++) {
            const double *v = k < 0 ? res.vel1 : res.have_frame[k] ? res.frame_vel[k] : NULL;
            for (size_t i = 0; v && i < res.n; i++)
                v2 = fmax(v2, v[3 * i] * v[3 * i] + v[3 * i + 1] * v[3 * i + 1] +
                                  v[3 * i + 2] * v[3 * i + 2]);
        }
        *vmax = sqrt(v2);
    }
    /* The campaign's record filling: the same frame convention and analysis. */
    st = campaign_record_result(op, P, piles, &res, rec, e);
    rec->cpu_s = cpu;  /* this thread's CPU time (runs are parallel here) */
    collide_result_free(&res);
    return st;
}

/* --- errors and statistics ----------------------------------------------- */

void tradeoff_q(const record_t *r, double q[TRADEOFF_NQ])
{
    if (r->status != 0 || r->pile_count <= 0) {
        for (int k = 0; k < TRADEOFF_NQ; k++) q[k] = NAN;
        return;
    }
    double n = (double)r->pile_count;
    q[TRADEOFF_Q_DISPLACED] = (double)r->displaced_pile / n;
    q[TRADEOFF_Q_LOST] = (double)r->lost_pile / n;
    q[TRADEOFF_Q_DTHICK] = r->thickness0 > 0 ? (r->thickness1 - r->thickness0) / r->thickness0 : NAN;
    q[TRADEOFF_Q_DPOR] = r->porosity1 - r->porosity0;
    q[TRADEOFF_Q_DMASS] = r->mass0 > 0 ? r->dmass / r->mass0 : NAN;
}

/* Whether like (NULL: every case ran) ran case i. */
static int tradeoff_ran(const record_t *like, size_t i)
{
    return like == NULL || like[i].status != TRADEOFF_NOT_RUN;
}

/* The bin means over the cases with mask[i] (NULL: every case). */
static void tradeoff_bins_mask(const tradeoff_case *cases, const record_t *rows, const char *mask,
                               size_t n, size_t nbins, double *value)
{
    for (size_t b = 0; b < nbins; b++) {
        double w = 0, sum[TRADEOFF_NQ] = {0};
        for (size_t i = 0; i < n; i++) {
            if (cases[i].bin != (long)b || (mask && !mask[i])) continue;
            double q[TRADEOFF_NQ];
            tradeoff_q(&rows[i], q);
            for (int k = 0; k < TRADEOFF_NQ; k++) sum[k] += cases[i].weight * q[k];
            w += cases[i].weight;
        }
        for (int k = 0; k < TRADEOFF_NQ; k++)
            value[b * TRADEOFF_NQ + k] = w > 0 ? sum[k] / w : NAN;
    }
}

void tradeoff_bins_like(const tradeoff_case *cases, const record_t *rows, const record_t *like,
                        size_t n, size_t nbins, double *value)
{
    char *mask = like ? malloc(n ? n : 1) : NULL;
    for (size_t i = 0; mask && i < n; i++) mask[i] = (char)tradeoff_ran(like, i);
    if (like && mask == NULL) {
        for (size_t b = 0; b < nbins * TRADEOFF_NQ; b++) value[b] = NAN;
        return;
    }
    tradeoff_bins_mask(cases, rows, mask, n, nbins, value);
    free(mask);
}

void tradeoff_bins(const tradeoff_case *cases, const record_t *rows, size_t n, size_t nbins,
                   double *value)
{
    tradeoff_bins_mask(cases, rows, NULL, n, nbins, value);
}

/* The cases a setting is compared on: it ran them and the reference ran
 * them to the end (a reference run stopped by a safety check leaves nothing
 * to compare with; tradeoff_summary.ref_failed counts them).  malloc'd. */
static char *tradeoff_compared(const record_t *ref, const record_t *rows, size_t n)
{
    char *m = malloc(n ? n : 1);
    for (size_t i = 0; m && i < n; i++)
        m[i] = (char)(tradeoff_ran(rows, i) && ref[i].status == 0);
    return m;
}

void tradeoff_bins_compared(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                            size_t n, size_t nbins, double *value)
{
    char *mask = tradeoff_compared(ref, rows, n);
    if (mask == NULL) {
        for (size_t b = 0; b < nbins * TRADEOFF_NQ; b++) value[b] = NAN;
        return;
    }
    tradeoff_bins_mask(cases, rows, mask, n, nbins, value);
    free(mask);
}

void tradeoff_strata(const double *bin_error, size_t nbins, double *stratum)
{
    for (size_t b = 0; b < nbins; b++) {
        stratum[b] = 0;
        for (int k = 0; k < TRADEOFF_NQ; k++)
            stratum[b] = tradeoff_nanmax(stratum[b], bin_error[b * TRADEOFF_NQ + k]);
    }
}

void tradeoff_summarise(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                        size_t n, size_t nbins, double floor, tradeoff_summary *s,
                        double *bin_error)
{
    memset(s, 0, sizeof *s);
    double w = 0, cr = 0, pr = 0;
    size_t nran = 0;
    char *mask = tradeoff_compared(ref, rows, n);
    if (mask == NULL) {
        s->max_bin_error = NAN;
        return;
    }
    for (size_t i = 0; i < n; i++) {
        nran += (size_t)mask[i];
        s->ref_failed += tradeoff_ran(rows, i) && ref[i].status != 0;
    }
    for (size_t i = 0; i < n; i++) {
        if (!mask[i]) continue;
        w += cases[i].weight;
        s->cpu_mean += cases[i].weight * rows[i].cpu_s;
        s->ps_mean += cases[i].weight * rows[i].particle_steps;
        cr += cases[i].weight * ref[i].cpu_s;
        pr += cases[i].weight * ref[i].particle_steps;
        s->failures += rows[i].status != 0;
        double q[TRADEOFF_NQ], qr[TRADEOFF_NQ];
        tradeoff_q(&rows[i], q);
        tradeoff_q(&ref[i], qr);
        for (int k = 0; k < TRADEOFF_NQ; k++) {
            double d = fabs(q[k] - qr[k]);
            s->mean_abs[k] += d / (double)nran;
            s->max_abs[k] = tradeoff_nanmax(s->max_abs[k], d);
        }
    }
    if (w > 0) {
        s->cpu_mean /= w;
        s->ps_mean /= w;
        cr /= w;
        pr /= w;
    }
    s->speedup_cpu = s->cpu_mean > 0 ? cr / s->cpu_mean : NAN;
    s->speedup_ps = s->ps_mean > 0 ? pr / s->ps_mean : NAN;
    double *vr = malloc((nbins ? nbins : 1) * TRADEOFF_NQ * sizeof *vr);
    double *vs = malloc((nbins ? nbins : 1) * TRADEOFF_NQ * sizeof *vs);
    s->max_bin_error = 0;
    if (vr == NULL || vs == NULL) {
        s->max_bin_error = NAN;
    } else {
        tradeoff_bins_mask(cases, ref, mask, n, nbins, vr);
        tradeoff_bins_mask(cases, rows, mask, n, nbins, vs);
        for (size_t b = 0; b < nbins * TRADEOFF_NQ; b++) {
            /* An empty bin (no case of it compared) is skipped. */
            int empty = 1;
            for (size_t i = 0; i < n; i++)
                if (cases[i].bin == (long)(b / TRADEOFF_NQ) && mask[i]) empty = 0;
            double d = fabs(vs[b] - vr[b]) / fmax(fabs(vr[b]), floor);
            if (empty) d = 0;
            if (bin_error) bin_error[b] = empty ? NAN : d;
            s->max_bin_error = tradeoff_nanmax(s->max_bin_error, d);
        }
    }
    free(vr);
    free(vs);
    free(mask);
}

void tradeoff_bin_se(const tradeoff_case *cases, const record_t *ref, size_t n, size_t nbins,
                     double ncampaign, double *se)
{
    for (size_t b = 0; b < nbins; b++) {
        double w = 0, m[TRADEOFF_NQ] = {0}, v[TRADEOFF_NQ] = {0};
        for (size_t i = 0; i < n; i++) {
            if (cases[i].bin != (long)b || ref[i].status != 0) continue;
            double q[TRADEOFF_NQ];
            tradeoff_q(&ref[i], q);
            for (int k = 0; k < TRADEOFF_NQ; k++) m[k] += cases[i].weight * q[k];
            w += cases[i].weight;
        }
        for (int k = 0; k < TRADEOFF_NQ; k++) m[k] = w > 0 ? m[k] / w : NAN;
        for (size_t i = 0; i < n; i++) {
            if (cases[i].bin != (long)b || ref[i].status != 0) continue;
            double q[TRADEOFF_NQ];
            tradeoff_q(&ref[i], q);
            for (int k = 0; k < TRADEOFF_NQ; k++)
                v[k] += cases[i].weight * (q[k] - m[k]) * (q[k] - m[k]);
        }
        for (int k = 0; k < TRADEOFF_NQ; k++)
            se[b * TRADEOFF_NQ + k] = w > 0 ? sqrt(v[k] / w) / sqrt(ncampaign * w) : NAN;
    }
}

double tradeoff_goal_of_strata(const double *ratio, const long *ncompared, size_t nbins)
{
    /* an empty stratum is skipped, a failed run's NaN kept */
    double worst = 0;
    for (size_t b = 0; b < nbins; b++)
        if (ncompared[b] != 0) worst = tradeoff_nanmax(worst, ratio[b]);
    return worst;
}

double tradeoff_goal_ratio(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                           size_t n, size_t nbins, double goal, double floor, const double *se)
{
    size_t m = nbins ? nbins : 1;
    double *ratio = malloc(m * sizeof *ratio), *noise = malloc(m * sizeof *noise);
    long *nc = malloc(m * sizeof *nc);
    double worst = NAN;
    if (ratio && noise && nc) {
        tradeoff_stratum_goal(cases, ref, rows, n, nbins, goal, floor, se, ratio, noise, nc);
        worst = tradeoff_goal_of_strata(ratio, nc, nbins);
    }
    free(ratio);
    free(noise);
    free(nc);
    return worst;
}

void tradeoff_stratum_goal(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                           size_t n, size_t nbins, double goal, double floor, const double *se,
                           double *ratio, double *noise, long *ncompared)
{
    char *mask = tradeoff_compared(ref, rows, n);
    for (size_t b = 0; b < nbins; b++) {
        ratio[b] = noise[b] = NAN;
        if (ncompared) ncompared[b] = mask == NULL ? -1 : 0;
        if (mask == NULL) continue;
        double w = 0, md[TRADEOFF_NQ] = {0}, mr[TRADEOFF_NQ] = {0};
        size_t m = 0;
        for (size_t i = 0; i < n; i++) {
            if (cases[i].bin != (long)b || !mask[i]) continue;
            double q[TRADEOFF_NQ], qr[TRADEOFF_NQ];
            tradeoff_q(&rows[i], q);
            tradeoff_q(&ref[i], qr);
            for (int k = 0; k < TRADEOFF_NQ; k++) {
                md[k] += cases[i].weight * (q[k] - qr[k]);
                mr[k] += cases[i].weight * qr[k];
            }
            w += cases[i].weight;
            m++;
        }
        if (ncompared) ncompared[b] = (long)m;
        if (m == 0 || !(w > 0)) continue;
        double v[TRADEOFF_NQ] = {0}, wsq = 0;
        for (int k = 0; k < TRADEOFF_NQ; k++) md[k] /= w, mr[k] /= w;
        for (size_t i = 0; i < n; i++) {
            if (cases[i].bin != (long)b || !mask[i]) continue;
            double q[TRADEOFF_NQ], qr[TRADEOFF_NQ], u = cases[i].weight / w;
            tradeoff_q(&rows[i], q);
            tradeoff_q(&ref[i], qr);
            wsq += u * u;
            for (int k = 0; k < TRADEOFF_NQ; k++) {
                double d = q[k] - qr[k] - md[k];
                v[k] += u * u * d * d;
            }
        }
        /* the noise needs two cases' worth of weight (Kish: 1 / sum u^2) */
        const int spread = m > 1 && 1.0 / wsq >= 2.0 - 1e-12;
        double rk[TRADEOFF_NQ], zk[TRADEOFF_NQ], r = 0;
        int worst = 0;
        for (int k = 0; k < TRADEOFF_NQ; k++) {
            double tol = fmax(fmax(goal * fabs(mr[k]), se[b * TRADEOFF_NQ + k]), floor * goal);
            /* a failed run's q is NaN, and so are the stratum's numbers */
            rk[k] = fabs(md[k]) / tol;
            r = tradeoff_nanmax(r, rk[k]);
            if (rk[k] > rk[worst]) worst = k;
            double sd = spread ? sqrt(v[k] * (double)m / (double)(m - 1)) : NAN;
            zk[k] = !spread ? NAN : md[k] == 0.0 ? 0.0 : sd > 0 ? fabs(md[k]) / (2.0 * sd) : INFINITY;
        }
        /* the resolution of the outcomes that miss (a miss is resolved when
         * one of them is); with none missing, that of the worst outcome */
        double z = zk[worst];
        int any = 0;
        for (int k = 0; k < TRADEOFF_NQ; k++)
            if (rk[k] > 1) z = any++ ? tradeoff_nanmax(z, zk[k]) : zk[k];
        ratio[b] = r;
        noise[b] = isnan(r) ? NAN : z;
    }
    free(mask);
}

void tradeoff_pareto(const double *cost, const double *err, size_t n, int *front)
{
    for (size_t i = 0; i < n; i++) {
        front[i] = isfinite(cost[i]) && isfinite(err[i]);
        for (size_t j = 0; j < n && front[i]; j++) {
            if (j == i || !isfinite(cost[j]) || !isfinite(err[j])) continue;
            int le = cost[j] <= cost[i] && err[j] <= err[i];
            int lt = cost[j] < cost[i] || err[j] < err[i];
            if (le && lt) front[i] = 0;
        }
    }
}

uint64_t tradeoff_case_key(const char *ref_canon, const char *outcome_canon,
                           const tradeoff_case *c)
{
    uint64_t h = CONF_HASH_BASIS;
    h = conf_hash_bytes(h, ref_canon, strlen(ref_canon));
    h = conf_hash_bytes(h, outcome_canon, strlen(outcome_canon));
    uint64_t v[6] = {c->pile, c->projectile, c->seed, 0, 0, 0};
    memcpy(&v[3], &c->speed, sizeof(double));
    memcpy(&v[4], &c->angle, sizeof(double));
    return conf_hash_bytes(h, v, sizeof v);
}

void tradeoff_number_text(double x, char *buf, size_t n)
{
    if (!isfinite(x)) snprintf(buf, n, "--");
    else if (x == 0.0) snprintf(buf, n, "0");
    else if (fabs(x) < 1.0) snprintf(buf, n, "%.2g", x);
    else snprintf(buf, n, "%.2f", x);
}

void tradeoff_percent_text(double fraction, char *buf, size_t n)
{
    tradeoff_number_text(100.0 * fraction, buf, n);
}

/* --- the run cache ---------------------------------------------------------- */

void tradeoff_cache_rest_free(tradeoff_cache_rest *rest)
{
    free(rest->rows);
    free(rest->key);
    free(rest->vmax);
    memset(rest, 0, sizeof *rest);
}

void tradeoff_cache_read(const char *path, const uint64_t *key, size_t total, size_t ncases,
                         size_t nfirst, record_t *rows, double *vmax, int *have,
                         tradeoff_cache_rest *rest, long hits[2])
{
    err_t ign = {0};
    h5io_file f;
    memset(rest, 0, sizeof *rest);
    hits[0] = hits[1] = 0;
    if (h5io_open(&f, path, TRADEOFF_CACHE_SCHEMA, TRADEOFF_CACHE_VERSION, &ign) != ERR_OK) return;
    record_t *crow = NULL;
    size_t n = 0, dims[1], vd[1];
    int64_t *keys = NULL;
    double *cv = NULL;
    if (record_read(&f, &crow, &n, &ign) == ERR_OK &&
        h5io_read(&f, "/key", H5IO_I64, 1, dims, (void **)&keys, "1", &ign) == ERR_OK &&
        dims[0] == n) {
        if (h5io_read(&f, "/vmax", H5IO_F64, 1, vd, (void **)&cv, "m/s", &ign) != ERR_OK ||
            vd[0] != n) {
            free(cv);
            cv = NULL;
        }
        char *used = calloc(n ? n : 1, 1);
        for (size_t r = 0; r < total; r++)
            for (size_t j = 0; j < n; j++)
                if ((uint64_t)keys[j] == key[r]) {
                    rows[r] = crow[j];
                    rows[r].index = (int64_t)(r % ncases);
                    if (vmax) vmax[r] = cv ? cv[j] : NAN;
                    have[r] = 1;
                    if (used) used[j] = 1;
                    hits[r >= nfirst]++;
                    break;
                }
        /* Entries of other configurations or cases stay in the cache. */
        rest->rows = malloc((n ? n : 1) * sizeof *rest->rows);
        rest->key = malloc((n ? n : 1) * sizeof *rest->key);
        rest->vmax = malloc((n ? n : 1) * sizeof *rest->vmax);
        for (size_t j = 0; used && rest->rows && rest->key && rest->vmax && j < n; j++)
            if (!used[j]) {
                rest->rows[rest->n] = crow[j];
                rest->key[rest->n] = keys[j];
                rest->vmax[rest->n++] = cv ? cv[j] : NAN;
            }
        free(used);
    }
    free(crow);
    free(keys);
    free(cv);
    h5io_close(&f);
}

int tradeoff_cache_write(const char *path, const uint64_t *key, size_t total,
                         const record_t *rows, const double *vmax, const int *have,
                         const tradeoff_cache_rest *rest, const h5io_prov *prov, err_t *e)
{
    size_t m = rest->n;
    for (size_t r = 0; r < total; r++) m += have[r] == 1;
    int64_t *k = err_malloc(e, m ? m : 1, sizeof *k, "cache keys");
    record_t *cr = err_malloc(e, m ? m : 1, sizeof *cr, "cache rows");
    double *v = err_malloc(e, m ? m : 1, sizeof *v, "cache speeds");
    int st = (k && cr && v) ? ERR_OK : e->code;
    size_t j = 0;
    for (size_t r = 0; !st && r < total; r++)
        if (have[r] == 1) {
            k[j] = (int64_t)key[r];
            cr[j] = rows[r];
            v[j++] = vmax ? vmax[r] : NAN;
        }
    for (size_t i = 0; !st && i < rest->n; i++) {
        k[j] = rest->key[i];
        cr[j] = rest->rows[i];
        v[j++] = rest->vmax[i];
    }
    h5io_file f;
    size_t dims[1] = {m};
    if (!st && (st = h5io_create(&f, path, TRADEOFF_CACHE_SCHEMA, TRADEOFF_CACHE_VERSION, prov,
                                 e)) == ERR_OK) {
        if ((st = record_write(&f, cr, m, e)) ||
            (st = h5io_write(&f, "/key", H5IO_I64, 1, dims, k, "1",
                             "cache key of each run (resolved configuration and inputs)", e)) ||
            (st = h5io_write(&f, "/vmax", H5IO_F64, 1, dims, v, "m/s",
                             "largest grain speed of each run", e)))
            h5io_abort(&f);
        else
            st = h5io_commit(&f, e);
    }
    free(k);
    free(cr);
    free(v);
    return st;
}
