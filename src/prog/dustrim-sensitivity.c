/* dustrim-sensitivity: the sensitivity stage (issue 13, item 5;
 * docs/analysis.md, "Model sensitivity").  Runs the trade-off's reference
 * set of collisions (tradeoff.conf's [select]) at the campaign's own
 * settings (collide.conf plus sensitivity.conf's run.common), once
 * unchanged (the base) and once per variant of sensitivity.conf, analyses
 * every run like a campaign collision, and writes the runs
 * (sensitivity.h5, schema dustrim-sensitivity v1), a table with one row per
 * run and LaTeX macros of its cost.  Which claims survive is judged by the
 * stats stage (dustrim-stats --sensitivity). */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "h5io.h"
#include "ofile.h"
#include "progress.h"
#include "sensitivity.h"
#include "sensrun.h"
#include "stats.h"
#include "tradeoff.h"

static const char *PROG = "dustrim-sensitivity";
#define USAGE_COLUMN 20

static void usage(const cli_opt *opts, FILE *f)
{
    fprintf(f,
            "usage: %s --config sensitivity.conf --tradeoff tradeoff.conf --collide collide.conf\n"
            "          --campaign campaign.conf --piles piles.h5 --projectiles projectiles.h5\n"
            "          -o sensitivity.h5 [--runs runs.dat] [--macros macros.tex]\n"
            "          [--cache cache.h5] [--set k=v]...\n"
            "Runs the trade-off's reference cases at collide.conf (plus run.common) once\n"
            "unchanged and once per variant of sensitivity.conf.  --set goes to\n"
            "sensitivity.conf when the key is one of its keys, else to every run's collide\n"
            "config or material.  --cache: finished runs are read from and written to this\n"
            "file, keyed by their resolved configuration and case (default: OUT with\n"
            "-cache.h5 for .h5), so that adding a variant runs only the new one.\n"
            "Threads: OMP_NUM_THREADS, one collision per thread\n"
            "(outcomes do not depend on it).  Exit status: 0 ok, 1 runtime failure, 2 bad input.\n",
            PROG);
    cli_usage(opts, USAGE_COLUMN, f);
}

/* Everything one invocation holds. */
typedef struct {
    sensrun_params S;
    tradeoff_params T;
    campaign_params C;
    piles_t piles;
    projectiles_t proj;
    size_t nrun;                                   /* 1, the base and the variants */
    tradeoff_setting set[SENSITIVITY_MAX_VARIANTS + 1];
    collide_params P[SENSITIVITY_MAX_VARIANTS + 1];
    material_t mat[SENSITIVITY_MAX_VARIANTS + 1];
    tradeoff_case *cases;                          /* the cases run */
    size_t n;                                      /* 1 */
    sensitivity_runs R;
    char inputs[2 * H5IO_PATH_MAX + 64];           /* the libraries and their config hashes */
} state_t;

/* The base (common sets and the command line's) and every variant on top. */
static int load_runs(const char *collide, const cli_sets *c_sets, state_t *X, err_t *e)
{
    tradeoff_setting common;
    ERR_TRY(tradeoff_parse_sets("run.common", X->S.common, &common, e));
    cli_sets base = {0};
    for (int j = 0; j < common.sets.nsets; j++) ERR_TRY(cli_add_set(&base, common.sets.sets[j], e));
    for (int j = 0; j < c_sets->nsets; j++) ERR_TRY(cli_add_set(&base, c_sets->sets[j], e));
    if (collide_load(collide, &base, &X->P[0], &X->mat[0], e)) return err_prefix(e, "base: ");
    ERR_TRY(tradeoff_parse_sets("base", "", &X->set[0], e));
    X->nrun = 1;
    for (int k = 0; k < SENSITIVITY_MAX_VARIANTS; k++) {
        if (tradeoff_slot_unused(X->S.slot[k])) continue;
        tradeoff_setting raw;
        ERR_TRY(tradeoff_parse_setting(X->S.slot[k], &raw, e));
        for (size_t r = 1; r < X->nrun; r++)
            if (!strcmp(X->set[r].name, raw.name))
                return err_set(e, ERR_INPUT, "variants.v%d: the name '%s' is used twice", k + 1,
                               raw.name);
        char text[CONF_STR_MAX];
        ERR_TRY(sensrun_resolve(&raw, &X->P[0], &X->mat[0], text, sizeof text, e));
        tradeoff_setting *v = &X->set[X->nrun];
        ERR_TRY(tradeoff_parse_sets(raw.name, text, v, e));
        cli_sets all = base;
        for (int j = 0; j < v->sets.nsets; j++) ERR_TRY(cli_add_set(&all, v->sets.sets[j], e));
        if (collide_load(collide, &all, &X->P[X->nrun], &X->mat[X->nrun], e))
            return err_prefix(e, "variant '%s': ", v->name);
        X->nrun++;
    }
    if (X->nrun == 1) return err_set(e, ERR_INPUT, "no variant: every slot of [variants] is none");
    return ERR_OK;
}

static int run_all(state_t *X, const char *cache, const h5io_prov *prov, err_t *e)
{
    size_t total = X->nrun * X->n;
    sensitivity_runs *R = &X->R;
    R->ncases = X->n;
    R->nvar = X->nrun - 1;
    for (size_t v = 0; v < R->nvar; v++) {
        snprintf(R->name[v], sizeof R->name[v], "%s", X->set[v + 1].name);
        snprintf(R->sets[v], sizeof R->sets[v], "%s", X->set[v + 1].text);
    }
    R->rec = calloc(total, sizeof *R->rec);
    R->weight = calloc(X->n, sizeof *R->weight);
    err_t *errs = calloc(total, sizeof *errs);
    uint64_t *key = calloc(total, sizeof *key);
    int *have = calloc(total, sizeof *have);
    size_t *job = calloc(total, sizeof *job);
    if (!R->rec || !R->weight || !errs || !key || !have || !job) {
        free(errs);
        free(key);
        free(have);
        free(job);
        return err_set(e, ERR_RUNTIME, "out of memory for %zu runs", total);
    }
    /* The cache key of a run: its resolved configuration (collide and
     * material), the libraries, the outcome thresholds and the case. */
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    char *ocanon = conf_canonical(&cs, &X->C);
    int st = ocanon ? ERR_OK : err_set(e, ERR_RUNTIME, "out of memory for the campaign text");
    for (size_t s = 0; !st && s < X->nrun; s++) {
        char *c = collide_canonical(&X->P[s], &X->mat[s]);
        char *t = c ? malloc(strlen(c) + strlen(X->inputs) + 1) : NULL;
        if (!t) st = err_set(e, ERR_RUNTIME, "out of memory for the configuration text");
        else {
            sprintf(t, "%s%s", c, X->inputs);
            for (size_t i = 0; i < X->n; i++) key[s * X->n + i] = tradeoff_case_key(t, ocanon, &X->cases[i]);
        }
        free(c);
        free(t);
    }
    free(ocanon);
    tradeoff_cache_rest rest = {0};
    long hits[2] = {0, 0};
    if (!st) tradeoff_cache_read(cache, key, total, X->n, X->n, R->rec, NULL, have, &rest, hits);
    if (!st && (hits[0] || hits[1] || rest.n))
        fprintf(stderr, "%s: %s: %ld of %zu base runs and %ld of %zu variant runs from the cache\n",
                PROG, cache, hits[0], X->n, hits[1], total - X->n);
    size_t nj = 0;
    for (size_t r = 0; !st && r < total; r++)
        if (!have[r]) job[nj++] = r;
    for (size_t i = 0; i < X->n; i++) R->weight[i] = X->cases[i].weight;
    for (size_t r = 0; r < total; r++) {   /* the runs' notices are the program's */
        errs[r].notice = e->notice;
        errs[r].notice_ctx = e->notice_ctx;
    }
    progress_t pg;
    progress_start(&pg, "dustrim-sensitivity: runs", (long)nj);
    long done = 0;
    omp_set_max_active_levels(1);   /* each collision runs on its own thread only */
#pragma omp parallel for schedule(dynamic, 1)
    for (size_t k = 0; k < nj; k++) {
        size_t r = job[k], s = r / X->n, i = r % X->n;
        tradeoff_run_case(&X->P[s], &X->mat[s], &X->C.outcome, &X->piles, &X->proj,
                          &X->cases[i], &R->rec[r], NULL, &errs[r]);
        R->rec[r].index = (int64_t)i;
        have[r] = errs[r].code == ERR_OK;
#pragma omp critical(sensitivity_progress)
        progress_step(&pg, ++done);
    }
    progress_end(&pg);
    for (size_t r = 0; r < total && st == ERR_OK; r++)
        if (errs[r].code) {
            *e = errs[r];
            st = err_prefix(e, "run '%s', case %zu: ", X->set[r / X->n].name, r % X->n);
        }
    /* The finished runs go into the cache, even when another failed. */
    if (nj > 0) {
        err_t ce = {0};
        int cst = tradeoff_cache_write(cache, key, total, R->rec, NULL, have, &rest, prov, &ce);
        if (cst && !st) {
            *e = ce;
            st = cst;
        }
    }
    tradeoff_cache_rest_free(&rest);
    free(key);
    free(have);
    free(job);
    for (size_t r = 0; r < total && st == ERR_OK; r++)
        if (R->rec[r].status)
            fprintf(stderr, "%s: run '%s', case %zu stopped by a safety check (status %lld): "
                            "left out of the claims' shifts\n", PROG, X->set[r / X->n].name,
                    r % X->n, (long long)R->rec[r].status);
    free(errs);
    return st;
}

/* CPU seconds of run s over the cases. */
static double run_cpu(const state_t *X, size_t s)
{
    double c = 0;
    for (size_t i = 0; i < X->n; i++) c += X->R.rec[s * X->n + i].cpu_s;
    return c;
}

static int write_runs(const char *path, const state_t *X, err_t *e)
{
    ofile_t out;
    ERR_TRY(ofile_open(&out, path, e));
    FILE *f = out.fp;
    fprintf(f, "# dustrim-sensitivity: one row per run (docs/analysis.md, \"Model sensitivity\")\n");
    for (size_t s = 1; s < X->nrun; s++) fprintf(f, "# variant %s: %s\n", X->set[s].name, X->set[s].text);
    fprintf(f, "# 1 run  2 case  3 pile  4 projectile  5 aggregate  6 speed (m/s)  7 ke (J)  "
               "8 high  9 status  10 cpu_s  11 particle_steps  12 lost_pile  13 displaced_pile  "
               "14 thickness change (%%)  15 porosity change  16 dmass (kg)\n");
    for (size_t r = 0; r < X->nrun * X->n; r++) {
        size_t s = r / X->n, i = r % X->n;
        const record_t *w = &X->R.rec[r];
        const tradeoff_case *c = &X->cases[i];
        fprintf(f, "%s %zu %zu %zu %d %.6g %.6g %d %lld %.6g %.6g %lld %lld %.8g %.8g %.8g\n",
                X->set[s].name, i, c->pile, c->projectile, c->aggregate, c->speed, c->ke, c->high,
                (long long)w->status, w->cpu_s, w->particle_steps, (long long)w->lost_pile,
                (long long)w->displaced_pile, stats_thickness_change_pct(w),
                stats_porosity_change(w), w->dmass);
    }
    return ofile_commit(&out, e);
}

static int write_macros(const char *path, const state_t *X, err_t *e)
{
    ofile_t out;
    ERR_TRY(ofile_open(&out, path, e));
    FILE *f = out.fp;
    double vcpu = 0;
    long stopped = 0;
    for (size_t s = 1; s < X->nrun; s++) vcpu += run_cpu(X, s);
    for (size_t r = 0; r < X->nrun * X->n; r++) stopped += X->R.rec[r].status != 0;
    fprintf(f, "%% generated by dustrim-sensitivity (docs/analysis.md, \"Model sensitivity\")\n");
    fprintf(f, "\\newcommand{\\SensitivityCasesRun}{%s}\n", X->S.cases);
    fprintf(f, "\\newcommand{\\SensitivityRunsStopped}{%ld}\n", stopped);
    fprintf(f, "\\newcommand{\\SensitivityBaseCPU}{%.3g}\n", run_cpu(X, 0));
    fprintf(f, "\\newcommand{\\SensitivityVariantCPU}{%.3g}\n", vcpu);
    return ofile_commit(&out, e);
}

static int run(const char *conf, const char *tconf, const char *collide, const char *campaign,
               const char *piles, const char *projs, const char *out, const char *runs,
               const char *macros, const char *cache_opt, const cli_sets *s_sets,
               const cli_sets *c_sets, err_t *e)
{
    state_t *X = calloc(1, sizeof *X);
    if (!X) return err_set(e, ERR_RUNTIME, "out of memory");
    piles_init(&X->piles);
    projectiles_init(&X->proj);
    sensitivity_init(&X->R);
    tradeoff_case *all = NULL;
    char *text = NULL;
    int st = ERR_OK;
    ERR_TRY_GOTO(st, sensrun_load(conf, s_sets, &X->S, e), out);
    ERR_TRY_GOTO(st, tradeoff_load(tconf, NULL, &X->T, e), out);
    /* Each reference case once: the variants' claims are judged by their own
     * paired bootstrap, and the trade-off's replicates (select.replicates)
     * would multiply the stage's cost for that test only. */
    X->T.replicates = 1;
    ERR_TRY_GOTO(st, campaign_load(campaign, NULL, &X->C, e), out);
    ERR_TRY_GOTO(st, load_runs(collide, c_sets, X, e), out);
    ERR_TRY_GOTO(st, piles_read(&X->piles, piles, e), out);
    ERR_TRY_GOTO(st, projectiles_read(&X->proj, projs, e), out);
    size_t nall = 0;
    ERR_TRY_GOTO(st, tradeoff_cases(&X->T, &X->C, &X->piles, &X->proj, &all, &nall, e), out);
    X->cases = calloc(nall + 1, sizeof *X->cases);
    if (!X->cases) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the cases");
        goto out;
    }
    for (size_t i = 0; i < nall; i++)
        if (sensrun_keeps(&X->S, &all[i])) X->cases[X->n++] = all[i];
    if (X->n == 0) {
        st = err_set(e, ERR_INPUT, "%s: run.cases = %s keeps none of the %zu reference cases",
                     conf, X->S.cases, nall);
        goto out;
    }
    /* Provenance: every configuration as resolved, and the libraries. */
    conf_schema ss = sensrun_schema(), ts = tradeoff_schema();
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    char *parts[4] = {conf_canonical(&ss, &X->S), conf_canonical(&ts, &X->T),
                      conf_canonical(&cs, &X->C), collide_canonical(&X->P[0], &X->mat[0])};
    size_t len = 64;
    for (int k = 0; k < 4; k++) len += parts[k] ? strlen(parts[k]) + 1 : 0;
    for (size_t s = 1; s < X->nrun; s++) len += strlen(X->set[s].text) + SENSITIVITY_NAME_MAX + 16;
    text = calloc(len, 1);
    int okp = text != NULL;
    for (int k = 0; k < 4; k++) {
        okp &= parts[k] != NULL;
        if (okp) strcat(strcat(text, parts[k]), "\n");
        free(parts[k]);
    }
    for (size_t s = 1; okp && s < X->nrun; s++)
        sprintf(text + strlen(text), "# variant %s: %s\n", X->set[s].name, X->set[s].text);
    if (!okp) {
        st = err_set(e, ERR_RUNTIME, "out of memory for the configuration text");
        goto out;
    }
    char hash[17], ph[17] = "", qh[17] = "";
    {   /* the libraries by their config hashes */
        err_t ign = {0};
        h5io_file f;
        if (h5io_open(&f, piles, "dustrim-piles", 1, &ign) == ERR_OK) {
            h5io_get_attr_str(&f, "/", "config_hash", ph, sizeof ph, &ign);
            h5io_close(&f);
        }
        if (h5io_open(&f, projs, "dustrim-projectiles", 1, &ign) == ERR_OK) {
            h5io_get_attr_str(&f, "/", "config_hash", qh, sizeof qh, &ign);
            h5io_close(&f);
        }
    }
    snprintf(X->inputs, sizeof X->inputs, "%s %s; %s %s", piles, ph, projs, qh);
    conf_hash_text_hex(text, hash);
    h5io_prov prov = {PROG, hash, text, (uint64_t)X->T.seed, X->inputs};
    char cache[H5IO_PATH_MAX + 32];
    if (cache_opt) snprintf(cache, sizeof cache, "%s", cache_opt);
    else {
        snprintf(cache, sizeof cache, "%s", out);
        size_t L = strlen(cache);
        if (L > 3 && !strcmp(cache + L - 3, ".h5")) cache[L - 3] = '\0';
        strncat(cache, "-cache.h5", sizeof cache - strlen(cache) - 1);
    }
    fprintf(stderr, "%s: %zu reference cases x %zu runs (base + %zu variants)\n", PROG, X->n,
            X->nrun, X->nrun - 1);
    ERR_TRY_GOTO(st, run_all(X, cache, &prov, e), out);
    ERR_TRY_GOTO(st, sensitivity_write(out, &X->R, &prov, e), out);
    if (runs) st = write_runs(runs, X, e);
    if (!st && macros) st = write_macros(macros, X, e);
    if (st) {   /* a later output failed: take back the earlier ones (a grouped target) */
        unlink(out);
        if (runs && e->code && !strstr(e->msg, runs)) unlink(runs);
        goto out;
    }
    printf("%-14s %10s %8s\n", "run", "cpu_s", "stopped");
    for (size_t s = 0; s < X->nrun; s++) {
        long stopped = 0;
        for (size_t i = 0; i < X->n; i++) stopped += X->R.rec[s * X->n + i].status != 0;
        printf("%-14s %10.4g %8ld\n", X->set[s].name, run_cpu(X, s), stopped);
    }
out:
    free(text);
    free(all);
    free(X->cases);
    sensitivity_free(&X->R);
    piles_free(&X->piles);
    projectiles_free(&X->proj);
    free(X);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    const char *conf = NULL, *tconf = NULL, *collide = NULL, *campaign = NULL, *piles = NULL,
               *projs = NULL, *out = NULL, *runs = NULL, *macros = NULL, *cache = NULL;
    cli_sets sets = {0}, s_sets = {0}, c_sets = {0};
    int act = CLI_RUN;
    const cli_opt opts[] = {
        {"--config", CLI_STR, &conf, .required = CLI_REQUIRED, .help = "FILE\tsensitivity.conf (docs/config.md)"},
        {"--tradeoff", CLI_STR, &tconf, .required = CLI_REQUIRED,
         .help = "FILE\ttradeoff.conf: its [select] picks the reference cases"},
        {"--collide", CLI_STR, &collide, .required = CLI_REQUIRED, .help = "FILE\tthe campaign's collide.conf"},
        {"--campaign", CLI_STR, &campaign, .required = CLI_REQUIRED,
         .help = "FILE\tcampaign.conf (speed range, outcome thresholds)"},
        {"--piles", CLI_STR, &piles, .required = CLI_REQUIRED, .help = "FILE\tpiles.h5"},
        {"--projectiles", CLI_STR, &projs, .required = CLI_REQUIRED, .help = "FILE\tprojectiles.h5"},
        {"-o", CLI_STR, &out, .required = CLI_REQUIRED, .help = "FILE\tsensitivity.h5"},
        {"--runs", CLI_STR, &runs, .help = "FILE\ta text table, one row per run"},
        {"--macros", CLI_STR, &macros, .help = "FILE\tLaTeX macros of the cost"},
        {"--cache", CLI_STR, &cache, .help = "FILE\tthe run cache (default: OUT-cache.h5)"},
        {"--set", CLI_SET, &sets, .help = "k=v\toverride a key (repeatable)"},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC, .help = "\tprint the key table"},
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e)) return cli_fail(PROG, &e);
    conf_schema ss = sensrun_schema();
    if (act == CLI_HELP) usage(opts, stdout);
    if (act == CLI_DOC) conf_doc_markdown(&ss, stdout);
    if (act != CLI_RUN) return 0;
    for (int j = 0; j < sets.nsets; j++) {
        char key[CONF_STR_MAX];
        snprintf(key, sizeof key, "%.*s", (int)strcspn(sets.sets[j], "="), sets.sets[j]);
        if (cli_add_set(conf_find(&ss, key) ? &s_sets : &c_sets, sets.sets[j], &e))
            return cli_fail(PROG, &e);
    }
    if (run(conf, tconf, collide, campaign, piles, projs, out, runs, macros, cache, &s_sets,
            &c_sets, &e))
        return cli_fail(PROG, &e);
    return 0;
}
