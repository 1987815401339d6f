/* dustrim-forest: the forest stage (paper section 4).  Reads the collision
 * outcomes (outcomes.h5), trains the gain/loss classifier, the per-class
 * mass-change regressors and the thickness and porosity regressors with a
 * grid search by k-fold cross-validation on the training part, and writes
 * the models with their test metrics to forest.h5 (schema dustrim-forest v1),
 * optionally the metrics table and the paper macros. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "conf.h"
#include "err.h"
#include "forest.h"
#include "h5io.h"
#include "lcurve.h"
#include "learn.h"

#define PROG "dustrim-forest"
#define USAGE_COLUMN 20 /* where the option descriptions start in --help */

/* The usage text; the option lines come from the table. */
static void usage(const cli_opt *opts, FILE *f)
{
    fprintf(f,
            "usage: " PROG " --config FILE --outcomes OUTCOMES.h5 -o FOREST.h5\n"
            "       [--metrics FILE.dat] [--macros FILE.tex] [--export FILE.csv]\n"
            "       [--set key=value]...\n"
            "       " PROG " --config-doc | --help\n\n"
            "Learns the collision outcomes with random forests (paper section 4): a\n"
            "gain/loss classifier on class-balanced rows, mass-change regressors for\n"
            "each class, thickness- and porosity-change regressors; 80/20 train/test\n"
            "split, hyperparameters by grid search with k-fold cross-validation on the\n"
            "training part; metrics on the test part.\n\n");
    cli_usage(opts, USAGE_COLUMN, f);
    fprintf(f, "\nThreads: OMP_NUM_THREADS (results do not depend on it).\n");
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *config = NULL, *outcomes = NULL, *out = NULL, *metrics = NULL, *macros = NULL;
    const char *export = NULL, *learning = NULL, *lmacros = NULL;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
    int act = CLI_RUN;
    const char *req = "--outcomes and -o are required (try --help)";
    const cli_opt opts[] = {
        {"--config", CLI_STR, &config, .help = "FILE\tforest.conf (defaults when omitted)"},
        {"--outcomes", CLI_STR, &outcomes, .required = req,
         .help = "FILE\tcollision outcomes (schema dustrim-outcomes v1)"},
        {"-o", CLI_STR, &out, .required = req, .help = "FILE\toutput forest.h5"},
        {"--metrics", CLI_STR, &metrics,
         .help = "FILE\talso write the metrics and importances as a text table"},
        {"--macros", CLI_STR, &macros, .help = "FILE\talso write the numbers as LaTeX macros"},
        {"--export", CLI_STR, &export, .help = "FILE\talso write the data set, split and folds as CSV\n"
                                               "(tests/bench/forest_sklearn.py reads it)"},
        {"--learning", CLI_STR, &learning,
         .help = "FILE\talso run the learning curve and write its table (docs/forest.md)"},
        {"--learning-macros", CLI_STR, &lmacros,
         .help = "FILE\tthe learning curve's LaTeX macros (needs --learning)"},
        {"--set", CLI_SET, &sets, .help = "key=value\toverride a config key (repeatable)"},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC, .help = "\tprint the config keys as markdown"},
        {"--help", CLI_ACTION, &act, .min = CLI_HELP, .help = "\tthis text"},
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e) != ERR_OK) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(opts, stdout);
    if (act == CLI_DOC) conf_doc_markdown(&learn_schema, stdout);
    if (act != CLI_RUN) return 0;
    learn_conf c;
    memset(&c, 0, sizeof c);
    if (cli_config(&learn_schema, config, &sets, &c, &e) != ERR_OK) return cli_fail(PROG, &e);
    learn_setup s;
    if (learn_setup_make(&c, config ? config : "(defaults)", &s, &e) != ERR_OK)
        return cli_fail(PROG, &e);

    learn_data d;
    char ohash[17];
    if (learn_read_outcomes(outcomes, &s.fs, &d, ohash, &e) != ERR_OK) return cli_fail(PROG, &e);
    learn_report rep;
    int st = learn_run(&s, &d, &rep, &e);
    if (st != ERR_OK) {
        err_prefix(&e, "%s: ", outcomes);
        learn_data_free(&d);
        return cli_fail(PROG, &e);
    }
    char hash[17], inputs[H5IO_PATH_MAX + 32];
    conf_hash_hex(&learn_schema, &s.c, hash);
    snprintf(inputs, sizeof inputs, "%s %s", outcomes, ohash);
    char *canon = conf_canonical(&learn_schema, &s.c);
    h5io_prov prov = {PROG, hash, canon, (uint64_t)s.c.seed, inputs};
    st = learn_write_h5(out, &s, &d, &rep, &prov, &e);
    free(canon);
    if (st == ERR_OK && metrics) st = learn_write_metrics(metrics, &s, &d, &rep, &e);
    if (st == ERR_OK && macros) st = learn_write_macros(macros, &s, &d, &rep, &e);
    if (st == ERR_OK && export) st = learn_write_csv(export, &s, &d, &rep, &e);
    if (st == ERR_OK && lmacros && !learning)
        st = err_set(&e, ERR_INPUT, "--learning-macros needs --learning");
    if (st == ERR_OK && learning) {
        lcurve_result lc;
        st = lcurve_run(&s, &d, &rep, &lc, &e);
        if (st == ERR_OK) st = lcurve_write_table(learning, &s, &lc, &e);
        if (st == ERR_OK && lmacros) st = lcurve_write_macros(lmacros, &s, &lc, &e);
        if (st == ERR_OK)
            printf("%s: learning curve: acc(n) = %.4f - %.4f / sqrt(n); %.3g rows for %.0f %%\n",
                   PROG, lc.a, lc.b, lc.n_target, 100 * s.c.learning_target);
    }
    if (st == ERR_OK) {
        printf("%s: %zu rows (%zu read), %zu train, %zu test, %zu balanced classifier rows\n",
               PROG, d.n, d.n_read, rep.n_train, rep.n_test, rep.n_balanced);
        for (size_t k = 0; k < LEARN_NMODELS; k++) {
            const learn_result *r = &rep.r[k];
            const forest_params *b = &r->cv.set[r->cv.best];
            printf("%-11s trees %ld depth %ld leaf %ld mtry %ld  ", r->model.name, b->n_trees,
                   b->max_depth, b->min_leaf, b->max_features);
            if (r->classifier)
                printf("accuracy %.4f (cv %.4f +- %.4f)", r->accuracy, r->cv.mean[r->cv.best],
                       r->cv.sd[r->cv.best]);
            else
                printf("MAE %.4g RMSE %.4g R2 %.4f %s", r->reg.mae, r->reg.rmse, r->reg.r2,
                       r->model.target_units);
            printf("  [grid %.2f s, fit %.2f s]\n", r->cv_time_s, r->fit_time_s);
        }
    }
    learn_report_free(&rep);
    learn_data_free(&d);
    if (st != ERR_OK) return cli_fail(PROG, &e);
    return 0;
}
