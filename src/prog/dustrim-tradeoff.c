/* dustrim-tradeoff: speed against accuracy (issue 7, docs/tradeoff.md).
 * Runs the reference set of collisions at reference accuracy and at every
 * named setting of tradeoff.conf, and writes the cost and the error of each
 * setting (tradeoff.h5, schema dustrim-tradeoff v1), a table for the figure
 * and LaTeX macros.  Reference runs are cached in a separate file keyed by
 * configuration and collision, so adding a setting does not rerun them. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "h5io.h"
#include "progress.h"
#include "texnum.h"
#include "tradeoff.h"

static const char *PROG = "dustrim-tradeoff";

static void usage(void)
{
    printf("usage: %s --config tradeoff.conf --collide collide.conf --campaign campaign.conf\n"
           "          --piles piles.h5 --projectiles projectiles.h5 -o tradeoff.h5\n"
           "          [--table tradeoff.dat] [--macros tradeoff-macros.tex]\n"
           "          [--cache tradeoff-reference.h5] [--runs runs.dat] [--set key=value ...]\n"
           "       %s --config-doc | --help\n\n"
           "Runs every reference collision at the reference accuracy (collide.conf plus\n"
           "reference.sets) and at each setting (collide.conf plus the setting's list; the\n"
           "setting \"default\" is collide.conf alone) and compares cost and outcomes.\n"
           "--set goes to tradeoff.conf when the key is one of its keys, else to the collide\n"
           "config or the material (for every run, the reference included).\n"
           "--cache: reference runs are read from and written to this file (default\n"
           "OUT with -reference.h5 for .h5).  --runs: a text table with one row per run.\n"
           "Threads: OMP_NUM_THREADS, one collision per\n"
           "thread (outcomes do not depend on it; CPU seconds are per thread).\n"
           "Exit status: 0 ok, 1 runtime failure, 2 bad input.\n",
           PROG, PROG);
}

typedef struct {
    const char *config, *collide, *campaign, *piles, *projs, *out, *table, *macros, *cache, *runs;
    cli_sets t_sets, c_sets;
} opts;

static int parse(int argc, char **argv, opts *o, int *done, err_t *e)
{
    memset(o, 0, sizeof *o);
    *done = 0;
    conf_schema ts = tradeoff_schema();
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help")) {
            usage();
            *done = 1;
            return ERR_OK;
        }
        if (!strcmp(a, "--config-doc")) {
            conf_doc_markdown(&ts, stdout);
            *done = 1;
            return ERR_OK;
        }
        if (i + 1 >= argc) return err_set(e, ERR_INPUT, "%s: missing value", a);
        const char *v = argv[++i];
        if (!strcmp(a, "--config")) o->config = v;
        else if (!strcmp(a, "--collide")) o->collide = v;
        else if (!strcmp(a, "--campaign")) o->campaign = v;
        else if (!strcmp(a, "--piles")) o->piles = v;
        else if (!strcmp(a, "--projectiles")) o->projs = v;
        else if (!strcmp(a, "-o")) o->out = v;
        else if (!strcmp(a, "--table")) o->table = v;
        else if (!strcmp(a, "--macros")) o->macros = v;
        else if (!strcmp(a, "--cache")) o->cache = v;
        else if (!strcmp(a, "--runs")) o->runs = v;
        else if (!strcmp(a, "--set")) {
            char key[256];
            snprintf(key, sizeof key, "%s", v);
            char *eq = strchr(key, '=');
            if (eq) *eq = '\0';
            ERR_TRY(cli_add_set(conf_find(&ts, key) ? &o->t_sets : &o->c_sets, v, e));
        } else return err_set(e, ERR_INPUT, "%s: unknown option (see --help)", a);
    }
    const char *miss = !o->config ? "--config" : !o->collide ? "--collide"
                     : !o->campaign ? "--campaign" : !o->piles ? "--piles"
                     : !o->projs ? "--projectiles" : !o->out ? "-o" : NULL;
    if (miss) return err_set(e, ERR_INPUT, "%s is required (see --help)", miss);
    return ERR_OK;
}

/* A text that grows (for provenance and joined names). */
typedef struct {
    char *s;
    size_t len, cap;
} text_t;

static int text_add(text_t *t, const char *a, err_t *e)
{
    size_t n = strlen(a);
    if (t->len + n + 1 > t->cap) {
        size_t cap = 2 * (t->len + n + 1) + 256;
        char *s = realloc(t->s, cap);
        if (s == NULL) return err_set(e, ERR_RUNTIME, "out of memory for text");
        t->s = s;
        t->cap = cap;
    }
    memcpy(t->s + t->len, a, n + 1);
    t->len += n;
    return ERR_OK;
}

/* Everything one invocation holds. */
typedef struct {
    tradeoff_params T;
    campaign_params C;
    piles_t piles;
    projectiles_t proj;
    size_t nset;                       /* 1, runs per case: 0 reference, 1 default, 2.. slots */
    tradeoff_setting set[TRADEOFF_MAX_SLOTS + 2];
    collide_params P[TRADEOFF_MAX_SLOTS + 2];
    material_t mat[TRADEOFF_MAX_SLOTS + 2];
    tradeoff_case *cases;
    size_t n;                          /* 1, cases */
    record_t *rows;                    /* nset x n */
    uint64_t *key;                     /* n, cache keys of the reference runs */
    double *vmax;                      /* m/s, nset x n, largest grain speed (NaN: failed) */
    tradeoff_cache_rest rest;          /* cache entries not used by this run (kept in the cache) */
    double edges[TRADEOFF_MAX_LIST];   /* J */
    size_t nbins;
    tradeoff_summary *sum;             /* nset */
    double *bin_value, *bin_error;     /* nset x nbins x NQ */
    double *bin_se;                    /* nbins x NQ, the campaign's statistical error of a bin mean */
    double *goal_ratio;                /* nset, tradeoff_goal_ratio (<= 1: the goal's error part met) */
    double *stratum_error;             /* nset x nbins, tradeoff_strata (NaN: failed or no case) */
    long *stratum_cases;               /* nset x nbins, cases of the stratum the setting ran */
    double *stratum_goal;              /* nset x nbins, tradeoff_stratum_goal's ratio */
    double *stratum_noise;             /* nset x nbins, tradeoff_stratum_goal's noise (< 1: unresolved) */
    long *stratum_compared;            /* nset x nbins, cases of the stratum compared with the reference */
} state_t;

static int load_settings(const opts *o, state_t *S, err_t *e)
{
    S->nset = 0;
    ERR_TRY(tradeoff_parse_sets("reference", S->T.reference, &S->set[S->nset++], e));
    ERR_TRY(tradeoff_parse_sets("default", "", &S->set[S->nset++], e));
    for (int k = 0; k < TRADEOFF_MAX_SLOTS; k++)
        if (!tradeoff_slot_unused(S->T.slot[k])) ERR_TRY(tradeoff_parse_setting(S->T.slot[k], &S->set[S->nset++], e));
    tradeoff_setting common;
    ERR_TRY(tradeoff_parse_sets("common", S->T.common, &common, e));
    for (size_t s = 0; s < S->nset; s++) {
        cli_sets all = o->c_sets;
        for (int j = 0; j < common.sets.nsets; j++)
            ERR_TRY(cli_add_set(&all, common.sets.sets[j], e));
        for (int j = 0; j < S->set[s].sets.nsets; j++)
            ERR_TRY(cli_add_set(&all, S->set[s].sets.sets[j], e));
        int st = collide_load(o->collide, &all, &S->P[s], &S->mat[s], e);
        if (st) return err_prefix(e, "setting '%s': ", S->set[s].name);
    }
    return ERR_OK;
}

static int run_all(state_t *S, const char *cache, char *const *run_text, const h5io_prov *prov,
                   err_t *e)
{
    size_t total = S->nset * S->n;
    S->rows = err_malloc(e, total, sizeof *S->rows, "run records");
    S->key = err_malloc(e, total, sizeof *S->key, "cache keys");
    S->vmax = err_malloc(e, total, sizeof *S->vmax, "largest speeds");
    int *have = calloc(total, sizeof *have);
    size_t *job = malloc(total * sizeof *job);
    err_t *errs = calloc(total, sizeof *errs);
    for (size_t r = 0; errs && r < total; r++) {   /* the runs' notices are the program's */
        errs[r].notice = e->notice;
        errs[r].notice_ctx = e->notice_ctx;
    }
    int st = ERR_OK;
    if (!S->rows || !S->key || !S->vmax || !have || !job || !errs) {
        st = err_set(e, ERR_RUNTIME, "out of memory for %zu runs", total);
        goto out;
    }
    memset(S->rows, 0, total * sizeof *S->rows);
    for (size_t r = 0; r < total; r++) S->vmax[r] = NAN;
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    char *ocanon = conf_canonical(&cs, &S->C);
    if (ocanon == NULL) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the campaign text");
        goto out;
    }
    for (size_t r = 0; r < total; r++)
        S->key[r] = tradeoff_case_key(run_text[r / S->n], ocanon, &S->cases[r % S->n]);
    free(ocanon);
    long hits[2];
    tradeoff_cache_read(cache, S->key, total, S->n, S->n, S->rows, S->vmax, have, &S->rest, hits);
    if (hits[0] || hits[1] || S->rest.n)
        fprintf(stderr, "%s: %s: %ld of %zu reference runs and %ld of %zu setting runs from the "
                        "cache\n", PROG, cache, hits[0], S->n, hits[1], total - S->n);
    /* A high-KE case outside select.high_settings is not run by that
     * setting, whatever the cache holds (the outputs do not depend on it). */
    for (size_t r = S->n; r < total; r++)
        if (S->cases[r % S->n].high && !tradeoff_high_runs(&S->T, S->set[r / S->n].name)) {
            memset(&S->rows[r], 0, sizeof S->rows[r]);
            S->rows[r].status = TRADEOFF_NOT_RUN;
            S->rows[r].index = (int64_t)(r % S->n);
            S->vmax[r] = NAN;
            have[r] = -1;
        }
    /* Two phases: the reference runs (then the cache is written, so that an
     * interrupted run keeps them), then every setting. */
    for (int phase = 0; phase < 2; phase++) {
        size_t lo = phase ? S->n : 0, hi = phase ? total : S->n, nj = 0;
        for (size_t r = lo; r < hi; r++)
            if (have[r] == 0) job[nj++] = r;
        progress_t pg;
        progress_start(&pg, phase ? "dustrim-tradeoff: settings" : "dustrim-tradeoff: reference",
                       (long)nj);
        long done = 0;
        omp_set_max_active_levels(1);  /* each collision runs on its own thread only */
#pragma omp parallel for schedule(dynamic, 1)
        for (size_t k = 0; k < nj; k++) {
            size_t r = job[k], s = r / S->n, i = r % S->n;
            tradeoff_run_case(&S->P[s], &S->mat[s], &S->C.outcome, &S->piles, &S->proj,
                              &S->cases[i], &S->rows[r], &S->vmax[r], &errs[r]);
            S->rows[r].index = (int64_t)i;
            have[r] = errs[r].code == ERR_OK;
#pragma omp critical(tradeoff_progress)
            progress_step(&pg, ++done);
        }
        progress_end(&pg);
        for (size_t r = lo; r < hi; r++)
            if (errs[r].code) {
                *e = errs[r];
                st = err_prefix(e, "setting '%s', case %zu: ", S->set[r / S->n].name, r % S->n);
                goto out;
            }
        for (size_t r = lo; r < hi; r++)
            if (S->rows[r].status && S->rows[r].status != TRADEOFF_NOT_RUN)
                fprintf(stderr, "%s: setting '%s', case %zu stopped by a safety check "
                                "(status %lld)\n", PROG, S->set[r / S->n].name, r % S->n,
                        (long long)S->rows[r].status);
        if (nj > 0)
            ERR_TRY_GOTO(st, tradeoff_cache_write(cache, S->key, total, S->rows, S->vmax, have,
                                                  &S->rest, prov, e), out);
    }
out:
    free(have);
    free(job);
    free(errs);
    return st;
}

static void summarise(state_t *S)
{
    size_t nb = S->nbins * TRADEOFF_NQ;
    for (size_t s = 0; s < S->nset; s++) {
        tradeoff_summarise(S->cases, S->rows, S->rows + s * S->n, S->n, S->nbins, S->T.floor,
                           &S->sum[s], S->bin_error + s * nb);
        tradeoff_bins_compared(S->cases, S->rows, S->rows + s * S->n, S->n, S->nbins,
                               S->bin_value + s * nb);
    }
    tradeoff_bin_se(S->cases, S->rows, S->n, S->nbins, (double)S->C.collisions, S->bin_se);
    for (size_t s = 0; s < S->nset; s++) {
        tradeoff_strata(S->bin_error + s * nb, S->nbins, S->stratum_error + s * S->nbins);
        for (size_t b = 0; b < S->nbins; b++) {
            long c = 0;
            for (size_t i = 0; i < S->n; i++)
                c += S->cases[i].bin == (long)b && S->rows[s * S->n + i].status != TRADEOFF_NOT_RUN;
            S->stratum_cases[s * S->nbins + b] = c;
        }
    }
    for (size_t s = 0; s < S->nset; s++) {
        const size_t o = s * S->nbins;
        tradeoff_stratum_goal(S->cases, S->rows, S->rows + s * S->n, S->n, S->nbins,
                              S->T.goal_error, S->T.floor, S->bin_se, S->stratum_goal + o,
                              S->stratum_noise + o, S->stratum_compared + o);
        S->goal_ratio[s] = S->sum[s].failures ? NAN
                         : tradeoff_goal_of_strata(S->stratum_goal + o, S->stratum_compared + o,
                                                   S->nbins);
    }
    double cost[TRADEOFF_MAX_SLOTS + 2], err[TRADEOFF_MAX_SLOTS + 2];
    int front[TRADEOFF_MAX_SLOTS + 2];
    for (size_t s = 0; s < S->nset; s++) {
        /* Particle-steps, not CPU seconds: the front (and the best setting
         * below) must not depend on how busy the machine was. */
        cost[s] = S->sum[s].ps_mean;
        err[s] = S->sum[s].failures ? NAN : S->sum[s].max_bin_error;
    }
    tradeoff_pareto(cost, err, S->nset, front);
    for (size_t s = 0; s < S->nset; s++) S->sum[s].pareto = front[s];
}

/* --- outputs --------------------------------------------------------------- */

static int write_h5(const char *path, const state_t *S, const h5io_prov *prov, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_create(&f, path, TRADEOFF_SCHEMA, TRADEOFF_VERSION, prov, e));
    size_t n = S->n, ns = S->nset, nb = S->nbins;
    size_t cap = ns * n * TRADEOFF_NQ + ns * nb * TRADEOFF_NQ + 2 * (n + ns + nb + 2);
    double *d = malloc(cap * sizeof *d);
    int64_t *l = malloc(cap * sizeof *l);
    text_t names = {0}, sets = {0}, qn = {0};
    int st = (d && l) ? ERR_OK : err_set(e, ERR_RUNTIME, "out of memory for the output");
    for (size_t s = 0; !st && s < ns; s++) {
        if (!st) st = text_add(&names, S->set[s].name, e);
        if (!st) st = text_add(&names, "\n", e);
        if (!st) st = text_add(&sets, S->set[s].text, e);
        if (!st) st = text_add(&sets, "\n", e);
    }
    for (int q = 0; !st && q < TRADEOFF_NQ; q++) {
        st = text_add(&qn, tradeoff_q_names[q], e);
        if (!st) st = text_add(&qn, q + 1 < TRADEOFF_NQ ? " " : "", e);
    }
    if (st) goto fail;
    ERR_TRY_GOTO(st, record_write(&f, S->rows, n, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/collisions", "note", "the reference runs", e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "q_names", qn.s, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "setting_names", names.s, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "setting_sets", sets.s, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "floor", S->T.floor, e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/cases", "the reference collisions (one row each)", e), fail);
    size_t d1[1] = {n};
#define CASE_COL(name, type, buf, expr, units, desc)                                      \
    do {                                                                                   \
        for (size_t i = 0; i < n; i++) buf[i] = (expr);                                    \
        ERR_TRY_GOTO(st, h5io_write(&f, "/cases/" name, type, 1, d1, buf, units, desc, e), \
                     fail);                                                                \
    } while (0)
    CASE_COL("pile", H5IO_I64, l, (int64_t)S->cases[i].pile, "1", "pile index in piles.h5");
    CASE_COL("projectile", H5IO_I64, l, (int64_t)S->cases[i].projectile, "1",
             "projectile index in projectiles.h5");
    CASE_COL("aggregate", H5IO_I64, l, S->cases[i].aggregate, "1", "0 monomer, 1 aggregate");
    CASE_COL("speed", H5IO_F64, d, S->cases[i].speed, "m/s", "impact speed");
    CASE_COL("ke", H5IO_F64, d, S->cases[i].ke, "J", "impact kinetic energy m v^2 / 2");
    CASE_COL("weight", H5IO_F64, d, S->cases[i].weight, "1",
             "share of the campaign's distribution the case stands for");
    CASE_COL("bin", H5IO_I64, l, S->cases[i].bin, "1", "KE bin, -1 outside every bin");
    CASE_COL("high", H5IO_I64, l, S->cases[i].high, "1",
             "1 for a case of the high-KE part (select.high_aggregate_q)");
    ERR_TRY_GOTO(st, h5io_group(&f, "/runs", "every run: [setting][case], setting 0 the reference", e), fail);
    size_t d2[2] = {ns, n}, d3[3] = {ns, n, TRADEOFF_NQ};
#define RUN_COL(name, type, buf, expr, units, desc)                                       \
    do {                                                                                   \
        for (size_t r = 0; r < ns * n; r++) buf[r] = (expr);                               \
        ERR_TRY_GOTO(st, h5io_write(&f, "/runs/" name, type, 2, d2, buf, units, desc, e),  \
                     fail);                                                                \
    } while (0)
    RUN_COL("cpu_s", H5IO_F64, d, S->rows[r].cpu_s, "s", "CPU time of the collision's thread");
    RUN_COL("particle_steps", H5IO_F64, d, S->rows[r].particle_steps, "1",
            "sum over steps of the active particles");
    RUN_COL("steps", H5IO_I64, l, S->rows[r].steps, "1", "integration steps");
    RUN_COL("status", H5IO_I64, l, S->rows[r].status, "1",
            "0 ok, -1 not run (a high-KE case outside select.high_settings), else the engine's "
            "failure code");
    RUN_COL("vmax", H5IO_F64, d, S->vmax[r], "m/s",
            "largest grain speed in the kept frames and the final state (NaN: failed or cached)");
    RUN_COL("energy_error", H5IO_F64, d, S->rows[r].energy_error, "1",
            "largest |energy budget residual| / impact KE");
    for (size_t r = 0; r < ns * n; r++) tradeoff_q(&S->rows[r], d + r * TRADEOFF_NQ);
    ERR_TRY_GOTO(st, h5io_write(&f, "/runs/q", H5IO_F64, 3, d3, d, "1",
                                "normalised outcomes (q_names): displaced and lost fractions of "
                                "the pile, dthickness/thickness0, dporosity, dmass/mass0", e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/settings", "per setting, setting 0 the reference", e), fail);
    size_t ds[1] = {ns}, dq[2] = {ns, TRADEOFF_NQ}, db[3] = {ns, nb, TRADEOFF_NQ};
#define SET_COL(name, type, buf, expr, units, desc)                                       \
    do {                                                                                   \
        for (size_t s = 0; s < ns; s++) buf[s] = (expr);                                   \
        ERR_TRY_GOTO(st, h5io_write(&f, "/settings/" name, type, 1, ds, buf, units, desc, e), \
                     fail);                                                                \
    } while (0)
    SET_COL("cpu_mean", H5IO_F64, d, S->sum[s].cpu_mean, "s", "campaign-weighted mean CPU per collision");
    SET_COL("ps_mean", H5IO_F64, d, S->sum[s].ps_mean, "1",
            "campaign-weighted mean particle-steps per collision");
    SET_COL("speedup_cpu", H5IO_F64, d, S->sum[s].speedup_cpu, "1", "reference cpu_mean / cpu_mean");
    SET_COL("speedup_ps", H5IO_F64, d, S->sum[s].speedup_ps, "1", "reference ps_mean / ps_mean");
    SET_COL("max_bin_error", H5IO_F64, d, S->sum[s].max_bin_error, "1",
            "largest relative error of a binned statistic");
    SET_COL("goal_ratio", H5IO_F64, d, S->goal_ratio[s], "1",
            "largest |bin mean - reference| / max(goal |reference|, campaign standard error, "
            "floor goal): <= 1 meets the error goal");
    SET_COL("failures", H5IO_I64, l, S->sum[s].failures, "1", "runs stopped by a safety check");
    SET_COL("pareto", H5IO_I64, l, S->sum[s].pareto, "1", "1 on the Pareto front of (particle-steps per collision, max_bin_error)");
    for (size_t s = 0; s < ns; s++)
        for (int q = 0; q < TRADEOFF_NQ; q++) d[s * TRADEOFF_NQ + q] = S->sum[s].mean_abs[q];
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/mean_abs_error", H5IO_F64, 2, dq, d, "1",
                                "mean |q - q_ref| over the cases", e), fail);
    for (size_t s = 0; s < ns; s++)
        for (int q = 0; q < TRADEOFF_NQ; q++) d[s * TRADEOFF_NQ + q] = S->sum[s].max_abs[q];
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/max_abs_error", H5IO_F64, 2, dq, d, "1",
                                "largest |q - q_ref| over the cases", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/bin_value", H5IO_F64, 3, db, S->bin_value, "1",
                                "campaign-weighted mean of q per KE bin over the cases compared "
                                "(the setting ran them and the reference ran them to the end)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/bin_error", H5IO_F64, 3, db, S->bin_error, "1",
                                "|bin_value - reference| / max(|reference|, floor)", e), fail);
    size_t dse[2] = {nb, TRADEOFF_NQ};
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/bin_se", H5IO_F64, 2, dse, S->bin_se, "1",
                                "the campaign's standard error of each reference bin mean "
                                "(campaign.collisions collisions)", e), fail);
    size_t dst[2] = {ns, nb};
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/stratum_error", H5IO_F64, 2, dst, S->stratum_error,
                                "1", "largest bin_error over the outcomes in each KE stratum (NaN: "
                                "a run of it failed, or the setting ran no case of it)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/stratum_goal", H5IO_F64, 2, dst, S->stratum_goal,
                                "1", "goal_ratio within each KE stratum (<= 1: the error goal met "
                                "there; NaN: a run of it failed or no case)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/settings/stratum_noise", H5IO_F64, 2, dst,
                                S->stratum_noise, "1",
                                "largest |mean - reference| / (2 x the standard error of the mean "
                                "paired difference) in each KE stratum (< 1: not resolved by the "
                                "reference set; NaN: fewer than 2 cases, a failed run or none)",
                                e), fail);
    size_t de[1] = {nb + 1};
    ERR_TRY_GOTO(st, h5io_write(&f, "/ke_edges", H5IO_F64, 1, de, S->edges, "J",
                                "edges of the KE bins", e), fail);
    free(d);
    free(l);
    free(names.s);
    free(sets.s);
    free(qn.s);
    return h5io_commit(&f, e);
fail:
    free(d);
    free(l);
    free(names.s);
    free(sets.s);
    free(qn.s);
    h5io_abort(&f);
    return st;
}

static int write_table(const char *path, const state_t *S, err_t *e)
{
    ofile_t out; /* a locked unique temporary, renamed onto path (src/core/ofile.h) */
    ERR_TRY(ofile_open(&out, path, e));
    FILE *f = out.fp;
    fprintf(f, "# dustrim-tradeoff: one row per setting (row 0 the reference)\n"
               "# cpu: campaign-weighted mean CPU s per collision; err: largest relative error "
               "of a binned statistic\n"
               "# goal_error %g\n"
               "# reference_failed %ld (cases whose reference run a safety check stopped: left "
               "out of every comparison)\n"
               "# idx name cpu_s particle_steps speedup_cpu speedup_ps max_bin_error", S->T.goal_error,
            S->sum[0].ref_failed);
    for (int q = 0; q < TRADEOFF_NQ; q++) fprintf(f, " mean_abs_%s", tradeoff_q_names[q]);
    fprintf(f, " pareto failures goal_ratio");
    for (size_t b = 0; b < S->nbins; b++) fprintf(f, " err_ke%zu", b);
    for (size_t b = 0; b < S->nbins; b++) fprintf(f, " goal_ke%zu", b);
    for (size_t b = 0; b < S->nbins; b++) fprintf(f, " noise_ke%zu", b);
    fprintf(f, "\n# strata %zu first_column %d (err_keK: the largest relative error of the "
               "binned statistics of stratum K, nan: a run of it failed, -: no case of it run)\n",
            S->nbins, 16);
    fprintf(f, "# stratum_goal first_column %zu (goal_keK: goal_ratio within stratum K, <= 1: "
               "met there)\n", 16 + S->nbins);
    fprintf(f, "# stratum_noise first_column %zu (noise_keK: the stratum's largest difference "
               "over 2 standard errors of the mean paired difference; < 1: the reference set "
               "does not resolve it)\n", 16 + 2 * S->nbins);
    for (size_t b = 0; b < S->nbins; b++)
        fprintf(f, "# stratum %zu %g %g J\n", b, S->edges[b], S->edges[b + 1]);
    for (size_t s = 0; s < S->nset; s++) {
        const tradeoff_summary *u = &S->sum[s];
        fprintf(f, "%zu %s %.6g %.6g %.6g %.6g %.6g", s, S->set[s].name, u->cpu_mean, u->ps_mean,
                u->speedup_cpu, u->speedup_ps, u->max_bin_error);
        for (int q = 0; q < TRADEOFF_NQ; q++) fprintf(f, " %.6g", u->mean_abs[q]);
        fprintf(f, " %d %ld %.6g", u->pareto, u->failures, S->goal_ratio[s]);
        const double *col[3] = {S->stratum_error, S->stratum_goal, S->stratum_noise};
        for (int c = 0; c < 3; c++)
            for (size_t b = 0; b < S->nbins; b++) {
                if (S->stratum_cases[s * S->nbins + b] == 0) fprintf(f, " -");
                else fprintf(f, " %.6g", col[c][s * S->nbins + b]);
            }
        fprintf(f, "\n");
    }
    return ofile_commit(&out, e);
}

static int write_runs(const char *path, const state_t *S, err_t *e)
{
    ofile_t out; /* a locked unique temporary, renamed onto path (src/core/ofile.h) */
    ERR_TRY(ofile_open(&out, path, e));
    FILE *f = out.fp;
    fprintf(f, "# dustrim-tradeoff: one row per run (setting 0 the reference)\n"
               "# setting name case pile projectile aggregate speed ke status energy_error vmax "
               "cpu_s particle_steps");
    for (int q = 0; q < TRADEOFF_NQ; q++) fprintf(f, " %s", tradeoff_q_names[q]);
    fprintf(f, " pile_count retries high\n");
    for (size_t r = 0; r < S->nset * S->n; r++) {
        size_t s = r / S->n, i = r % S->n;
        const record_t *w = &S->rows[r];
        double q[TRADEOFF_NQ];
        tradeoff_q(w, q);
        fprintf(f, "%zu %s %zu %zu %zu %d %.6g %.6g %lld %.6g %.6g %.6g %.6g", s, S->set[s].name,
                i, S->cases[i].pile, S->cases[i].projectile, S->cases[i].aggregate,
                S->cases[i].speed, S->cases[i].ke, (long long)w->status, w->energy_error,
                S->vmax[r], w->cpu_s, w->particle_steps);
        for (int k = 0; k < TRADEOFF_NQ; k++) fprintf(f, " %.8g", q[k]);
        fprintf(f, " %lld %lld %d\n", (long long)S->piles.count[S->cases[i].pile],
                (long long)w->retries, S->cases[i].high);
    }
    return ofile_commit(&out, e);
}

/* A number as LaTeX math text: 3.2\times10^{-16}, or plain when 1e-3 <= |x| < 1e4;
 * two significant digits. */
static const texnum_style tradeoff_tex_style = {"%.2g", 1e-3, 1e4, "%.2g", 0, 0, "\\text{n/a}"};
/* one significant digit (the KE edges) */
static const texnum_style tradeoff_tex_style1 = {"%.1g", 1e-3, 1e4, "%.1g", 0, 0, "\\text{n/a}"};

/* A setting's name as \texttt{...}, its underscores escaped. */
static void write_tt_name(FILE *f, const char *name)
{
    fprintf(f, "\\texttt{");
    for (const char *p = name; *p; p++) {
        if (*p == '_') fputc('\\', f);
        fputc(*p, f);
    }
    fprintf(f, "}");
}

/* The high-KE part and the per-stratum errors (issue 14). */
static void write_strata_macros(FILE *f, const state_t *S)
{
    char b[128], c[128], pct[32];
    size_t nh = 0;
    double hmin = INFINITY, hmax = 0;
    for (size_t i = 0; i < S->n; i++)
        if (S->cases[i].high) {
            nh++;
            hmin = fmin(hmin, S->cases[i].ke);
            hmax = fmax(hmax, S->cases[i].ke);
        }
    /* distinct impacts: the replicates of a case are one impact */
    fprintf(f, "\\newcommand{\\TradeoffNHighKE}{%zu}\n",
            nh / (size_t)S->T.replicates);
    fprintf(f, "\\newcommand{\\TradeoffRefFailures}{%ld}\n", S->sum[0].ref_failed);
    texnum_format(b, sizeof b, nh ? hmin : NAN, &tradeoff_tex_style);
    fprintf(f, "\\newcommand{\\TradeoffHighKEMin}{%s}\n", b);
    texnum_format(b, sizeof b, nh ? hmax : NAN, &tradeoff_tex_style);
    fprintf(f, "\\newcommand{\\TradeoffHighKEMax}{%s}\n", b);
    size_t nsel = 0;
    for (size_t s = 1; s < S->nset; s++) nsel += tradeoff_high_runs(&S->T, S->set[s].name);
    fprintf(f, "\\newcommand{\\TradeoffNHighKESettings}{%zu}\n", nsel);
    /* The default's error in every stratum that holds a case, in order. */
    fprintf(f, "\\newcommand{\\TradeoffDefaultStrataErrors}{");
    long top = -1;
    int first = 1;
    for (size_t k = 0; k < S->nbins; k++) {
        if (S->stratum_cases[S->nbins + k] == 0) continue;
        top = (long)k;
        tradeoff_percent_text(S->stratum_error[S->nbins + k], pct, sizeof pct);
        texnum_format(b, sizeof b, S->edges[k], &tradeoff_tex_style1);
        texnum_format(c, sizeof c, S->edges[k + 1], &tradeoff_tex_style1);
        fprintf(f, "%s%s\\,\\%% ($%s$--$%s$~J)", first ? "" : ", ", pct, b, c);
        first = 0;
    }
    fprintf(f, "}\n");
    /* The highest stratum holding a case of the reference. */
    for (size_t k = 0; k < S->nbins; k++)
        if (S->stratum_cases[k]) top = (long)k;
    texnum_format(b, sizeof b, top >= 0 ? S->edges[top] : NAN, &tradeoff_tex_style1);
    fprintf(f, "\\newcommand{\\TradeoffTopStratumLow}{%s}\n", b);
    texnum_format(b, sizeof b, top >= 0 ? S->edges[top + 1] : NAN, &tradeoff_tex_style1);
    fprintf(f, "\\newcommand{\\TradeoffTopStratumHigh}{%s}\n", b);
    tradeoff_percent_text(top >= 0 ? S->stratum_error[S->nbins + (size_t)top] : NAN, pct,
                          sizeof pct);
    fprintf(f, "\\newcommand{\\TradeoffDefaultTopStratumError}{%s}\n", pct);
    /* Settings that ran the top stratum and miss goal_error there (or failed). */
    fprintf(f, "\\newcommand{\\TradeoffTopStratumBreaks}{");
    long nbreak = 0;
    for (size_t s = 1; top >= 0 && s < S->nset; s++) {
        size_t k = s * S->nbins + (size_t)top;
        if (S->stratum_cases[k] == 0) continue;
        double x = S->stratum_error[k];
        if (isnan(x) || x > S->T.goal_error) {
            fprintf(f, "%s", nbreak++ ? ", " : "");
            write_tt_name(f, S->set[s].name);
        }
    }
    fprintf(f, "%s}\n", nbreak ? "" : "none");
    fprintf(f, "\\newcommand{\\TradeoffNTopStratumBreaks}{%ld}\n", nbreak);
    /* The goal per stratum, and whether a miss is resolved by the reference
     * set (tradeoff_stratum_goal): the default's, in order, then the misses
     * of every setting, resolved or not. */
    fprintf(f, "\\newcommand{\\TradeoffDefaultStrataGoal}{");
    first = 1;
    for (size_t k = 0; k < S->nbins; k++) {
        if (S->stratum_cases[S->nbins + k] == 0) continue;
        double r = S->stratum_goal[S->nbins + k], z = S->stratum_noise[S->nbins + k];
        tradeoff_number_text(r, pct, sizeof pct);
        texnum_format(b, sizeof b, S->edges[k], &tradeoff_tex_style1);
        texnum_format(c, sizeof c, S->edges[k + 1], &tradeoff_tex_style1);
        fprintf(f, "%s%s ($%s$--$%s$~J", first ? "" : ", ", pct, b, c);
        if (r > 1) {
            tradeoff_number_text(z, pct, sizeof pct);
            if (isnan(z)) fprintf(f, ", one case: not decidable");
            else if (isinf(z)) fprintf(f, ", resolved: no spread");
            else fprintf(f, z < 1 ? ", not resolved: %s" : ", resolved: %s", pct);
        }
        fprintf(f, ")");
        first = 0;
    }
    fprintf(f, "}\n");
    long nun = 0, nres = 0, nund = 0;
    fprintf(f, "\\newcommand{\\TradeoffResolvedMisses}{");
    for (size_t s = 1; s < S->nset; s++)
        for (size_t k = 0; k < S->nbins; k++) {
            size_t i = s * S->nbins + k;
            if (S->stratum_cases[i] == 0 || !(S->stratum_goal[i] > 1)) continue;
            if (S->stratum_noise[i] < 1) {
                nun++;
                continue;
            }
            if (isnan(S->stratum_noise[i])) { /* one case's worth of weight */
                nund++;
                continue;
            }
            texnum_format(b, sizeof b, S->edges[k], &tradeoff_tex_style1);
            texnum_format(c, sizeof c, S->edges[k + 1], &tradeoff_tex_style1);
            fprintf(f, "%s", nres++ ? ", " : "");
            write_tt_name(f, S->set[s].name);
            fprintf(f, " ($%s$--$%s$~J)", b, c);
        }
    fprintf(f, "%s}\n", nres ? "" : "none");
    fprintf(f, "\\newcommand{\\TradeoffNResolvedMisses}{%ld}\n", nres);
    fprintf(f, "\\newcommand{\\TradeoffNUnresolvedMisses}{%ld}\n", nun);
    fprintf(f, "\\newcommand{\\TradeoffNUndecidedMisses}{%ld}\n", nund);
}

static int write_macros(const char *path, const state_t *S, err_t *e)
{
    char b[128];
    ofile_t out; /* a locked unique temporary, renamed onto path (src/core/ofile.h) */
    ERR_TRY(ofile_open(&out, path, e));
    FILE *f = out.fp;
    const tradeoff_summary *def = &S->sum[1];
    double kmin = INFINITY, kmax = 0;
    for (size_t i = 0; i < S->n; i++) {
        kmin = fmin(kmin, S->cases[i].ke);
        kmax = fmax(kmax, S->cases[i].ke);
    }
    long best = -1, npar = 0;
    for (size_t s = 1; s < S->nset; s++) {
        npar += S->sum[s].pareto;
        if (S->sum[s].failures == 0 && S->goal_ratio[s] <= 1 &&
            (best < 0 || S->sum[s].speedup_ps > S->sum[best].speedup_ps))
            best = (long)s;
    }
    fprintf(f, "%% generated by dustrim-tradeoff (docs/tradeoff.md names every macro)\n");
    fprintf(f, "\\newcommand{\\TradeoffNCollisions}{%zu}\n", S->n);
    /* the distinct impacts and the orientations each is run at
     * (select.replicates >= 1, checked when tradeoff.conf is loaded) */
    fprintf(f, "\\newcommand{\\TradeoffNCases}{%zu}\n", S->n / (size_t)S->T.replicates);
    fprintf(f, "\\newcommand{\\TradeoffReplicates}{%ld}\n", S->T.replicates);
    fprintf(f, "\\newcommand{\\TradeoffNSettings}{%zu}\n", S->nset - 1);
    size_t nfull = 0;
    for (size_t kb = 0; kb < S->nbins; kb++) {
        int any = 0;
        for (size_t i = 0; i < S->n; i++) any |= S->cases[i].bin == (long)kb;
        nfull += any;
    }
    fprintf(f, "\\newcommand{\\TradeoffNBins}{%zu}\n", nfull);
    texnum_format(b, sizeof b, kmin, &tradeoff_tex_style);
    fprintf(f, "\\newcommand{\\TradeoffKEMin}{%s}\n", b);
    texnum_format(b, sizeof b, kmax, &tradeoff_tex_style);
    fprintf(f, "\\newcommand{\\TradeoffKEMax}{%s}\n", b);
    fprintf(f, "\\newcommand{\\TradeoffRefCPU}{%.3g}\n", S->sum[0].cpu_mean);
    texnum_format(b, sizeof b, S->sum[0].ps_mean, &tradeoff_tex_style);
    fprintf(f, "\\newcommand{\\TradeoffRefParticleSteps}{%s}\n", b);
    fprintf(f, "\\newcommand{\\TradeoffDefaultCPU}{%.3g}\n", def->cpu_mean);
    fprintf(f, "\\newcommand{\\TradeoffDefaultSpeedupCPU}{%.2f}\n", def->speedup_cpu);
    fprintf(f, "\\newcommand{\\TradeoffDefaultSpeedupPS}{%.2f}\n", def->speedup_ps);
    char pct[32];
    tradeoff_percent_text(def->max_bin_error, pct, sizeof pct); /* never "0.00" (issue 15) */
    fprintf(f, "\\newcommand{\\TradeoffDefaultMaxBinError}{%s}\n", pct);
    fprintf(f, "\\newcommand{\\TradeoffDefaultFailures}{%ld}\n", def->failures);
    int meets = def->failures == 0 && def->speedup_ps >= S->T.goal_speedup &&
                S->goal_ratio[1] <= 1;
    tradeoff_number_text(S->goal_ratio[1], pct, sizeof pct); /* a tiny ratio is not "0.00" */
    fprintf(f, "\\newcommand{\\TradeoffDefaultGoalRatio}{%s}\n", pct);
    fprintf(f, "\\newcommand{\\TradeoffDefaultMeetsGoal}{%s}\n", meets ? "meet" : "miss");
    fprintf(f, "\\newcommand{\\TradeoffGoalSpeedup}{%g}\n", S->T.goal_speedup);
    fprintf(f, "\\newcommand{\\TradeoffGoalError}{%g}\n", 100 * S->T.goal_error);
    fprintf(f, "\\newcommand{\\TradeoffNPareto}{%ld}\n", npar);
    fprintf(f, "\\newcommand{\\TradeoffBestName}{%s}\n", best < 0 ? "none" : S->set[best].name);
    if (best < 0) {
        fprintf(f, "\\newcommand{\\TradeoffBestSpeedupPS}{--}\n");
        fprintf(f, "\\newcommand{\\TradeoffBestMaxBinError}{--}\n");
        fprintf(f, "\\newcommand{\\TradeoffBestSentence}{No setting stays within that "
                   "tolerance.}\n");
    } else {
        fprintf(f, "\\newcommand{\\TradeoffBestSpeedupPS}{%.2f}\n", S->sum[best].speedup_ps);
        tradeoff_percent_text(S->sum[best].max_bin_error, pct, sizeof pct);
        fprintf(f, "\\newcommand{\\TradeoffBestMaxBinError}{%s}\n", pct);
        /* a setting that skipped the high-KE part is judged without it */
        int skipped = 0;
        for (size_t k = 0; k < S->nbins; k++)
            skipped |= S->stratum_cases[k] > S->stratum_cases[(size_t)best * S->nbins + k];
        fprintf(f, "\\newcommand{\\TradeoffBestSentence}{The cheapest setting that stays "
                   "within that tolerance is \\texttt{%s}, at %.2f times fewer particle-steps than the "
                   "reference and an error of %s\\,\\%%%s.}\n", S->set[best].name,
                S->sum[best].speedup_ps, pct,
                skipped ? ", judged on the impacts it ran (it was not run on the high-energy part)"
                        : "");
    }
    fprintf(f, "\\newcommand{\\TradeoffReferenceSets}{");
    for (const char *p = S->set[0].text; *p; p++) {
        if (*p == '_' || *p == '%' || *p == '&' || *p == '#' || *p == '$') fputc('\\', f);
        fputc(*p, f);
    }
    fprintf(f, "}\n");
    double emax = 0;
    for (size_t i = 0; i < S->n; i++) emax = fmax(emax, S->rows[i].energy_error);
    texnum_format(b, sizeof b, emax, &tradeoff_tex_style);
    fprintf(f, "\\newcommand{\\TradeoffRefEnergyError}{%s}\n", b);
    write_strata_macros(f, S);
    return ofile_commit(&out, e);
}

static void print_summary(const state_t *S)
{
    printf("%-14s %10s %12s %9s %9s %9s %7s %5s %4s", "setting", "cpu_s", "particle_st",
           "speedup", "sp(ps)", "max_bin", "goal_r", "front", "fail");
    for (size_t b = 0; b < S->nbins; b++) printf(" %8s%zu", "err_ke", b);
    printf("\n");
    for (size_t s = 0; s < S->nset; s++) {
        const tradeoff_summary *u = &S->sum[s];
        printf("%-14s %10.4g %12.4g %9.3f %9.3f %9.4f %7.3f %5d %4ld", S->set[s].name,
               u->cpu_mean, u->ps_mean, u->speedup_cpu, u->speedup_ps, u->max_bin_error,
               S->goal_ratio[s], u->pareto, u->failures);
        for (size_t b = 0; b < S->nbins; b++) {
            if (S->stratum_cases[s * S->nbins + b] == 0) printf(" %9s", "-");
            else printf(" %9.4f", S->stratum_error[s * S->nbins + b]);
        }
        printf("\n");
    }
    if (S->sum[0].ref_failed)
        printf("%ld reference runs stopped by a safety check: those cases are left out of every "
               "comparison\n", S->sum[0].ref_failed);
}

static int run(const opts *o, err_t *e)
{
    state_t *S = calloc(1, sizeof *S);
    if (S == NULL) return err_set(e, ERR_RUNTIME, "out of memory");
    int st = ERR_OK;
    text_t prov_text = {0};
    char *run_text[TRADEOFF_MAX_SLOTS + 2] = {0};
    char *c0 = NULL, *tc = NULL, *kc = NULL;
    piles_init(&S->piles);
    projectiles_init(&S->proj);
    ERR_TRY_GOTO(st, tradeoff_load(o->config, &o->t_sets, &S->T, e), out);
    ERR_TRY_GOTO(st, campaign_load(o->campaign, NULL, &S->C, e), out);
    ERR_TRY_GOTO(st, load_settings(o, S, e), out);
    ERR_TRY_GOTO(st, tradeoff_parse_list("stats.ke_edges", S->T.ke_edges, S->edges,
                                         TRADEOFF_MAX_LIST, &S->nbins, e), out);
    S->nbins--;
    ERR_TRY_GOTO(st, piles_read(&S->piles, o->piles, e), out);
    ERR_TRY_GOTO(st, projectiles_read(&S->proj, o->projs, e), out);
    ERR_TRY_GOTO(st, tradeoff_cases(&S->T, &S->C, &S->piles, &S->proj, &S->cases, &S->n, e), out);
    /* Provenance: every resolved configuration and the libraries' hashes. */
    char ph[17] = "", qh[17] = "", inputs[2 * H5IO_PATH_MAX + 128], hash[17];
    {
        err_t ign = {0};
        h5io_file f;
        if (h5io_open(&f, o->piles, "dustrim-piles", 1, &ign) == ERR_OK) {
            h5io_get_attr_str(&f, "/", "config_hash", ph, sizeof ph, &ign);
            h5io_close(&f);
        }
        if (h5io_open(&f, o->projs, "dustrim-projectiles", 1, &ign) == ERR_OK) {
            h5io_get_attr_str(&f, "/", "config_hash", qh, sizeof qh, &ign);
            h5io_close(&f);
        }
    }
    snprintf(inputs, sizeof inputs, "%s %s; %s %s", o->piles, ph, o->projs, qh);
    conf_schema ts = tradeoff_schema();
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    tc = conf_canonical(&ts, &S->T);
    kc = conf_canonical(&cs, &S->C);
    c0 = collide_canonical(&S->P[0], &S->mat[0]);
    if (!tc || !kc || !c0) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the configuration text");
        goto out;
    }
    ERR_TRY_GOTO(st, text_add(&prov_text, tc, e), out);
    ERR_TRY_GOTO(st, text_add(&prov_text, kc, e), out);
    ERR_TRY_GOTO(st, text_add(&prov_text, c0, e), out);
    for (int j = 0; j < o->c_sets.nsets; j++) {
        ERR_TRY_GOTO(st, text_add(&prov_text, "# --set ", e), out);
        ERR_TRY_GOTO(st, text_add(&prov_text, o->c_sets.sets[j], e), out);
        ERR_TRY_GOTO(st, text_add(&prov_text, "\n", e), out);
    }
    conf_hash_text_hex(prov_text.s, hash);
    /* Each run's cache-key text: its resolved configuration and the libraries. */
    for (size_t s = 0; s < S->nset; s++) {
        char *cs_ = collide_canonical(&S->P[s], &S->mat[s]);
        if (cs_ == NULL || (run_text[s] = malloc(strlen(cs_) + strlen(inputs) + 1)) == NULL) {
            free(cs_);
            st = err_set(e, ERR_RUNTIME, "out of memory for the configuration text");
            goto out;
        }
        sprintf(run_text[s], "%s%s", cs_, inputs);
        free(cs_);
    }
    h5io_prov prov = {PROG, hash, prov_text.s, (uint64_t)S->T.seed, inputs};
    char cache[H5IO_PATH_MAX + 32];
    if (o->cache) snprintf(cache, sizeof cache, "%s", o->cache);
    else {
        snprintf(cache, sizeof cache, "%s", o->out);
        size_t L = strlen(cache);
        if (L > 3 && !strcmp(cache + L - 3, ".h5")) cache[L - 3] = '\0';
        strncat(cache, "-reference.h5", sizeof cache - strlen(cache) - 1);
    }
    fprintf(stderr, "%s: %zu collisions x %zu runs (reference + %zu settings)\n", PROG, S->n,
            S->nset, S->nset - 1);
    ERR_TRY_GOTO(st, run_all(S, cache, run_text, &prov, e), out);
    size_t nb = S->nset * S->nbins * TRADEOFF_NQ;
    S->sum = calloc(S->nset, sizeof *S->sum);
    S->bin_value = calloc(nb ? nb : 1, sizeof *S->bin_value);
    S->bin_error = calloc(nb ? nb : 1, sizeof *S->bin_error);
    S->bin_se = calloc(S->nbins * TRADEOFF_NQ + 1, sizeof *S->bin_se);
    S->goal_ratio = calloc(S->nset, sizeof *S->goal_ratio);
    S->stratum_error = calloc(S->nset * S->nbins + 1, sizeof *S->stratum_error);
    S->stratum_cases = calloc(S->nset * S->nbins + 1, sizeof *S->stratum_cases);
    S->stratum_goal = calloc(S->nset * S->nbins + 1, sizeof *S->stratum_goal);
    S->stratum_noise = calloc(S->nset * S->nbins + 1, sizeof *S->stratum_noise);
    S->stratum_compared = calloc(S->nset * S->nbins + 1, sizeof *S->stratum_compared);
    if (!S->sum || !S->bin_value || !S->bin_error || !S->bin_se || !S->goal_ratio ||
        !S->stratum_error || !S->stratum_cases || !S->stratum_goal || !S->stratum_noise ||
        !S->stratum_compared) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the summaries");
        goto out;
    }
    summarise(S);
    ERR_TRY_GOTO(st, write_h5(o->out, S, &prov, e), out);
    if (o->table) ERR_TRY_GOTO(st, write_table(o->table, S, e), out);
    if (o->macros) ERR_TRY_GOTO(st, write_macros(o->macros, S, e), out);
    if (o->runs) ERR_TRY_GOTO(st, write_runs(o->runs, S, e), out);
    print_summary(S);
out:
    free(prov_text.s);
    for (size_t s = 0; s < TRADEOFF_MAX_SLOTS + 2; s++) free(run_text[s]);
    free(c0);
    free(tc);
    free(kc);
    piles_free(&S->piles);
    projectiles_free(&S->proj);
    free(S->cases);
    free(S->rows);
    free(S->key);
    free(S->vmax);
    tradeoff_cache_rest_free(&S->rest);
    free(S->sum);
    free(S->bin_value);
    free(S->bin_error);
    free(S->bin_se);
    free(S->goal_ratio);
    free(S->stratum_error);
    free(S->stratum_cases);
    free(S->stratum_goal);
    free(S->stratum_noise);
    free(S->stratum_compared);
    free(S);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    opts o;
    int done;
    if (parse(argc, argv, &o, &done, &e)) return cli_fail(PROG, &e);
    if (done) return 0;
    if (run(&o, &e)) return cli_fail(PROG, &e);
    return 0;
}
