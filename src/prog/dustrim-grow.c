/* dustrim-grow: the rim-growth Monte Carlo stage (paper sec. 4).
 * Reads the projectile library (and, for the forest predictor, forest.h5),
 * grows rims on a chondrule for each alpha and realisation, and writes
 * growth.h5 (schema dustrim-growth v1) and the figure tables. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "conf.h"
#include "disk.h"
#include "err.h"
#include "grow.h"
#include "h5io.h"
#include "predict.h"
#include "progress.h"
#include "projectiles.h"
#include "turb.h"

#define PROG "dustrim-grow"
#define USAGE_COLUMN 23 /* where the option descriptions start in --help */

/* The usage text; the option lines come from the table. */
static void usage(const cli_opt *opts, FILE *f)
{
    fprintf(f,
            "usage: " PROG " --config FILE --projectiles PROJECTILES.h5 [--forest FOREST.h5]\n"
            "       -o GROWTH.h5 [--tables DIR] [--predictor NAME] [--set key=value]...\n"
            "       " PROG " --config-doc | --help\n\n"
            "The rim-growth Monte Carlo: a bare chondrule sweeps up dust drawn from the\n"
            "projectile library (n(r) ~ r^-3.5) in MMSN turbulence, partners and waiting\n"
            "times by the Gillespie method, outcomes from the named predictor, for every\n"
            "alpha in run.alphas and run.realisations realisations each.\n\n");
    cli_usage(opts, USAGE_COLUMN, f);
    fprintf(f, "\nThreads: OMP_NUM_THREADS (results do not depend on it).\n");
}

/* The projectile file's own config hash, for the provenance line. */
static void input_hash(const char *path, const char *schema, int version, char *out, size_t n)
{
    h5io_file f;
    err_t e = {0};
    snprintf(out, n, "unknown");
    if (h5io_open(&f, path, schema, version, &e) != ERR_OK) return;
    h5io_get_attr_str(&f, "/", "config_hash", out, n, &e);
    h5io_close(&f);
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *config = NULL, *proj_path = NULL, *forest = NULL, *out = NULL, *tables = NULL;
    const char *predictor = NULL;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
    int act = CLI_RUN;
    const char *req = "--projectiles and -o are required (try --help)";
    const cli_opt opts[] = {
        {"--config", CLI_STR, &config, .help = "FILE\tgrow.conf (defaults when omitted)"},
        {"--projectiles", CLI_STR, &proj_path, .required = req,
         .help = "FILE\tprojectile library (schema dustrim-projectiles)"},
        {"--forest", CLI_STR, &forest, .help = "FILE\tforest.h5, for predictors that need it"},
        {"-o", CLI_STR, &out, .required = req, .help = "FILE\toutput growth.h5"},
        {"--tables", CLI_STR, &tables,
         .help = "DIR\talso write growth-{mass,rate,velocity,time}.dat into DIR"},
        {"--predictor", CLI_STR, &predictor, .help = "NAME\tsame as --set predictor.name=NAME"},
        {"--set", CLI_SET, &sets, .help = "key=value\toverride a config key (repeatable)"},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC, .help = "\tprint the config keys as markdown"},
        {"--help", CLI_ACTION, &act, .min = CLI_HELP, .help = "\tthis text"},
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e) != ERR_OK) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(opts, stdout);
    if (act == CLI_DOC) conf_doc_markdown(&grow_schema, stdout);
    if (act != CLI_RUN) return 0;

    grow_params p;
    memset(&p, 0, sizeof p);
    if (cli_config(&grow_schema, config, &sets, &p, &e) != ERR_OK) return cli_fail(PROG, &e);
    if (predictor) {
        char assign[CONF_STR_MAX + 32];
        snprintf(assign, sizeof assign, "predictor.name=%s", predictor);
        if (conf_set(&grow_schema, &p, assign, &e) != ERR_OK) return cli_fail(PROG, &e);
    }
    if (grow_setup(&p, &e) != ERR_OK) {
        err_prefix(&e, "%s: ", config ? config : "--set");
        return cli_fail(PROG, &e);
    }
    if (tables) {
        struct stat sb;
        if (stat(tables, &sb) != 0 && mkdir(tables, 0777) != 0) {
            err_set(&e, ERR_INPUT, "--tables %s: cannot create: %s", tables, strerror(errno));
            return cli_fail(PROG, &e);
        }
    }

    disk_state disk;
    if (disk_at(&p.disk, &disk, &e) != ERR_OK) return cli_fail(PROG, &e);
    projectiles_t proj;
    if (projectiles_read(&proj, proj_path, &e) != ERR_OK) return cli_fail(PROG, &e);
    grow_library lib;
    int st = grow_library_init(&lib, &proj, &disk, &e);
    if (st != ERR_OK) {
        err_prefix(&e, "%s: ", proj_path);
        projectiles_free(&proj);
        return cli_fail(PROG, &e);
    }
    predict_params pp = {.const_dmass = p.const_dmass, .const_dthickness = p.const_dthickness,
                         .const_dporosity = p.const_dporosity};
    snprintf(pp.forest_path, sizeof pp.forest_path, "%s", forest ? forest : "");
    predict_model pred;
    st = predict_open(&pred, p.predictor, &pp, &e);
    grow_series *runs = NULL;
    size_t nruns = p.nalpha * (size_t)p.realisations;
    if (st != ERR_OK) goto done;

    runs = calloc(nruns, sizeof *runs);
    if (!runs) {
        st = err_set(&e, ERR_RUNTIME, "out of memory for %zu runs", nruns);
        goto done;
    }
    progress_t prog;
    progress_start(&prog, PROG ": realisations", (long)nruns);
    grow_ctx ctx = {&p, &lib, &disk, turb_find(p.velocity), &pred, &prog};
    ERR_TRY_GOTO(st, grow_run_all(&ctx, runs, &e), done);
    progress_end(&prog);

    char hash[17], phash[64], inputs[8400];
    conf_hash_hex(&grow_schema, &p, hash);
    input_hash(proj_path, PROJECTILES_SCHEMA, PROJECTILES_SCHEMA_VERSION, phash, sizeof phash);
    if (forest)
        snprintf(inputs, sizeof inputs, "%s %s; %s", proj_path, phash, forest);
    else
        snprintf(inputs, sizeof inputs, "%s %s", proj_path, phash);
    char *canon = conf_canonical(&grow_schema, &p);
    h5io_prov prov = {PROG, hash, canon, (uint64_t)p.seed, inputs};
    st = grow_write(out, &ctx, runs, nruns, &prov, &e);
    free(canon);
    /* Tables after the file, so they are never older than it (make). */
    if (st == ERR_OK && tables) {
        st = grow_tables(tables, &ctx, runs, nruns, &e);
        if (st != ERR_OK) remove(out);
    }

done:
    if (runs)
        for (size_t i = 0; i < nruns; i++) grow_series_free(&runs[i]);
    free(runs);
    predict_close(&pred);
    grow_library_free(&lib);
    projectiles_free(&proj);
    if (st != ERR_OK) return cli_fail(PROG, &e);
    return 0;
}
