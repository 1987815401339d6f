/* dustrim-cost: the campaign's price before it runs (issue 17).
 *   --fit        fit the per-collision cost model (src/campaign/cost.h) to the records
 *                of earlier runs and write the model file;
 *   --estimate   print the predicted CPU hours and the wall time on N cores;
 *   --status     one line for the whole campaign (all shards, checkpoints
 *                included) with a cost-weighted ETA;
 *   --print-slurm  the resources of the Slurm job array (cluster.conf and
 *                the plan's costliest shard) as shell assignments;
 *   --measured   the measured CPU of a run's collisions by KE decade, and
 *                the price of a stratified design from those measurements
 *                (issue 13, item 7);
 *   --size-classes  the most that per-size-class time steps could save on
 *                each pile of a library (src/campaign/stepclass.h; issue 14). */
#include <glob.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "campaign.h"
#include "cli.h"
#include "cost.h"
#include "h5io.h"
#include "progress.h"
#include "stepclass.h"

static const char *PROG = "dustrim-cost";

#define COST_MAX_TRAIN 16
#define COST_MAX_CORES 16
#define COST_S_PER_H 3600.0
#define COST_BAD_EXTRAP_DEX 0.5 /* warn when the nominal work leaves the fitted range by this */
#define COST_CORES_MAX 10000000L /* the largest core count --cores takes */
#define COST_M_PER_UM 1e-6 /* --size-classes prints radii in micrometres */
#define COST_CLASS_RATIO 2.0 /* --size-classes: nested classes, each step twice the next finer */

/* [cluster] of cluster.conf: the Slurm resources (docs/pipeline.md). */
typedef struct {
    char partition[CONF_STR_MAX]; /* Slurm partition ("" = the site's default) */
    char account[CONF_STR_MAX];   /* Slurm account ("" = none given) */
    char memory[CONF_STR_MAX];    /* memory per task, Slurm syntax (e.g. 4G) */
    long cpus;                    /* 1, CPUs per task */
    double time_factor;           /* 1, task time limit = this x the costliest shard's prediction */
    double time_min;              /* s, smallest task time limit */
    long nodes;                   /* 1, nodes of the one-allocation (srun) variant */
    double final_time;            /* s, time limit of the job after the array (stats onwards) */
} cluster_params;

static const conf_key cluster_keys[] = {
    {"cluster", "partition", CONF_STR, "", "-", 0, 0, NULL, offsetof(cluster_params, partition),
     "Slurm partition of the job array and the final job (-: the site's default)"},
    {"cluster", "account", CONF_STR, "", "-", 0, 0, NULL, offsetof(cluster_params, account),
     "Slurm account to charge (-: none given)"},
    {"cluster", "memory", CONF_STR, "", "2G", 0, 0, NULL, offsetof(cluster_params, memory),
     "memory per array task, in Slurm's syntax (a shard holds one collision's scene)"},
    {"cluster", "cpus", CONF_INT, "1", "1", 1, 256, NULL, offsetof(cluster_params, cpus),
     "CPUs per array task (a shard is single-threaded unless OMP_NUM_THREADS says otherwise)"},
    {"cluster", "time_factor", CONF_REAL, "1", "3", 1, 100, NULL,
     offsetof(cluster_params, time_factor),
     "task time limit = this x the predicted CPU of the costliest shard (the cost model's "
     "held-out error and a slower node)"},
    {"cluster", "time_min", CONF_REAL, "s", "600", 60, 1e7, NULL, offsetof(cluster_params, time_min),
     "smallest task time limit"},
    {"cluster", "nodes", CONF_INT, "1", "1", 1, 100000, NULL, offsetof(cluster_params, nodes),
     "nodes of the one-allocation variant (srun: one make per node over disjoint shard sets)"},
    {"cluster", "final_time", CONF_REAL, "s", "3600", 60, 1e7, NULL,
     offsetof(cluster_params, final_time),
     "time limit of the job that runs stats and every later stage after the array"},
};

static conf_schema cluster_schema(void)
{
    conf_schema s = {"cluster",
                     "Read by `dustrim-cost --print-slurm` (make slurm): the resources of the "
                     "campaign's Slurm jobs (docs/pipeline.md, \"Slurm\").",
                     cluster_keys, sizeof cluster_keys / sizeof cluster_keys[0]};
    return s;
}

typedef struct {
    const char *conf, *data;
} train_run;

typedef struct {
    int fit, estimate, status, print_slurm, measured, size_classes;
    double class_ratio;          /* 1, --size-classes: the ratio of neighbouring class steps */
    int have_ratio;
    const char *config, *campaign, *piles, *projs, *model, *out, *plan, *data, *cluster, *cores;
    long shards;
    int have_shards;
    train_run train[COST_MAX_TRAIN];
    int ntrain;
    cli_sets sets;
} opts;

static void usage(void)
{
    printf("usage: %s --fit --train CONFDIR:DATADIR [--train ...] -o cost.conf\n"
           "       %s --estimate RUN [--cores 2,64,512] [--shards K]\n"
           "       %s --status --campaign campaign.conf --plan plan.txt --data DIR [--cores N]\n"
           "       %s --print-slurm --campaign campaign.conf --plan plan.txt --cluster cluster.conf\n"
           "       %s --measured --data DIR [--campaign campaign.conf]\n"
           "       %s --size-classes --piles piles.h5 [--class-ratio 2]\n"
           "       %s --config-doc | --help\n"
           "where RUN is --config collide.conf --campaign campaign.conf --piles piles.h5\n"
           "  --projectiles projectiles.h5 [--model cost.conf (default: campaign.cost_model)]\n\n"
           "--fit reads each training run's collide.conf (CONFDIR), piles.h5, projectiles.h5\n"
           "and collisions/shard-*.h5 (DATADIR), fits the cost model (src/campaign/cost.h) with every\n"
           "%dth record held out and writes it (the plan: dustrim-campaign --make-plan).\n"
           "--estimate prints\n"
           "the CPU hours and the wall time on each core count, without running anything.\n"
           "--measured reads DIR/collisions/shard-*.h5 (and checkpoints) and prints, per decade\n"
           "of impact energy, the collisions, stops, and the median, mean and largest CPU s of\n"
           "those that ran to the end; with --campaign, the price of its strata at those means.\n"
           "--size-classes prints, per pile, the most that a time step per size class (steps\n"
           "RATIO apart) could save in grain-steps: every grain at the Hertz contact time of\n"
           "a pair of its own size, which no real scheme beats (docs/engine.md).\n"
           "Exit status: 0 ok, 1 runtime failure, 2 bad input.\n",
           PROG, PROG, PROG, PROG, PROG, PROG, PROG, COST_HOLD);
}

static int add_train(void *target, const char *v, err_t *e)
{
    opts *o = target;
    const char *colon = strchr(v, ':');
    if (colon == NULL || colon == v || colon[1] == '\0')
        return err_set(e, ERR_INPUT, "--train '%s': expected CONFDIR:DATADIR", v);
    if (o->ntrain >= COST_MAX_TRAIN)
        return err_set(e, ERR_INPUT, "--train: at most %d runs", COST_MAX_TRAIN);
    size_t n = (size_t)(colon - v);
    char *c = malloc(n + 1);
    if (c == NULL) return err_set(e, ERR_RUNTIME, "out of memory");
    memcpy(c, v, n);
    c[n] = '\0';
    o->train[o->ntrain].conf = c;
    o->train[o->ntrain].data = colon + 1;
    o->ntrain++;
    return ERR_OK;
}

static int parse(int argc, char **argv, opts *o, int *done, err_t *e)
{
    memset(o, 0, sizeof *o);
    *done = 0;
    int act = CLI_RUN;
    const cli_opt table[] = {
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC},
        {"--fit", CLI_FLAG, .target = &o->fit},
        {"--estimate", CLI_FLAG, .target = &o->estimate},
        {"--status", CLI_FLAG, .target = &o->status},
        {"--print-slurm", CLI_FLAG, .target = &o->print_slurm},
        {"--measured", CLI_FLAG, .target = &o->measured},
        {"--size-classes", CLI_FLAG, .target = &o->size_classes},
        {"--class-ratio", CLI_REAL, &o->class_ratio, .seen = &o->have_ratio},
        {"--train", CLI_CALL, .target = o, .call = add_train},
        {"--config", CLI_STR, .target = &o->config},
        {"--campaign", CLI_STR, .target = &o->campaign},
        {"--piles", CLI_STR, .target = &o->piles},
        {"--projectiles", CLI_STR, .target = &o->projs},
        {"--model", CLI_STR, .target = &o->model},
        {"--plan", CLI_STR, .target = &o->plan},
        {"--data", CLI_STR, .target = &o->data},
        {"--cluster", CLI_STR, .target = &o->cluster},
        {"--cores", CLI_STR, .target = &o->cores},
        {"--shards", CLI_LONG, &o->shards, .min = 1, .max = 4096, .seen = &o->have_shards},
        {"--set", CLI_SET, .target = &o->sets},
        {"-o", CLI_STR, .target = &o->out},
        CLI_END,
    };
    ERR_TRY(cli_parse(table, argc, argv, NULL, e));
    if (act == CLI_HELP) usage();
    if (act == CLI_DOC) {
        conf_schema a = cost_schema(), b = cluster_schema();
        conf_doc_markdown(&a, stdout);
        conf_doc_markdown(&b, stdout);
    }
    if (act != CLI_RUN) {
        *done = 1;
        return ERR_OK;
    }
    int modes = o->fit + o->estimate + o->status + o->print_slurm + o->measured + o->size_classes;
    if (modes != 1)
        return err_set(e, ERR_INPUT, "give exactly one of --fit, --estimate, --status, "
                       "--print-slurm, --measured, --size-classes (see --help)");
    const char *miss = NULL;
    if (o->fit) miss = o->ntrain == 0 ? "--train" : !o->out ? "-o" : NULL;
    else if (o->status) miss = !o->campaign ? "--campaign" : !o->plan ? "--plan" : !o->data ? "--data" : NULL;
    else if (o->print_slurm)
        miss = !o->campaign ? "--campaign" : !o->plan ? "--plan" : !o->cluster ? "--cluster" : NULL;
    else if (o->measured) miss = !o->data ? "--data" : NULL;
    else if (o->size_classes) miss = !o->piles ? "--piles" : NULL;
    else
        miss = !o->campaign ? "--campaign" : !o->piles ? "--piles" : !o->projs ? "--projectiles"
             : NULL;
    if (miss) return err_set(e, ERR_INPUT, "%s is required (see --help)", miss);
    if (!o->have_ratio) o->class_ratio = COST_CLASS_RATIO;
    else if (!(o->class_ratio > 1.0))
        return err_set(e, ERR_INPUT, "--class-ratio %g: must be > 1 (the ratio of two classes' steps)",
                       o->class_ratio);
    return ERR_OK;
}

/* "2,64,512" -> cores[]; one number at least, each in [1, 1e7]. */
static int parse_cores(const char *text, long *cores, int *n, err_t *e)
{
    *n = 0;
    const char *p = text;
    while (1) {
        char *end;
        long v = strtol(p, &end, 10);
        if (end == p || v < 1 || v > COST_CORES_MAX || (*end != ',' && *end != '\0'))
            return err_set(e, ERR_INPUT, "--cores '%s': expected a comma list of core counts", text);
        if (*n >= COST_MAX_CORES)
            return err_set(e, ERR_INPUT, "--cores: at most %d counts", COST_MAX_CORES);
        cores[(*n)++] = v;
        if (*end == '\0') break;
        p = end + 1;
    }
    return ERR_OK;
}

/* --- fit ------------------------------------------------------------------ */

/* A shard's checkpoint: PATH ends in ".part". */
static int is_checkpoint(const char *path)
{
    size_t l = strlen(path);
    return l > 5 && !strcmp(path + l - 5, ".part");
}

/* A shard file whose checkpoint (PATH.part) exists is the output of an
 * earlier run that the shard's rerun in progress will replace: its rows are
 * the checkpoint's, and the old file is skipped. */
static int superseded(const char *path)
{
    if (is_checkpoint(path)) return 0;
    char part[H5IO_PATH_MAX + 8];
    struct stat sb;
    snprintf(part, sizeof part, "%s.part", path);
    return stat(part, &sb) == 0;
}

/* The records of DIR/collisions: finished shards and the checkpoints of
 * unfinished ones (a finished shard's checkpoint is removed, so no row is
 * read twice; a shard being rerun counts its checkpoint, superseded).
 * what names the folder in the error.  *all malloc'd. */
static int run_rows(const char *dir, const char *what, record_t **all, size_t *nall, err_t *e)
{
    char path[H5IO_PATH_MAX];
    glob_t g;
    *all = NULL;
    *nall = 0;
    snprintf(path, sizeof path, "%s/collisions/shard-*.h5", dir);
    int gr = glob(path, 0, NULL, &g);
    snprintf(path, sizeof path, "%s/collisions/shard-*.h5.part", dir);
    gr = glob(path, gr == 0 ? GLOB_APPEND : 0, NULL, &g) == 0 ? 0 : gr;
    if (gr != 0) return err_set(e, ERR_INPUT, "%s: no records (%s)", what, path);
    int st = ERR_OK;
    for (size_t q = 0; q < g.gl_pathc && st == ERR_OK; q++) {
        record_t *rows = NULL;
        size_t nr = 0;
        const char *gp = g.gl_pathv[q];
        if (superseded(gp)) continue;
        if (is_checkpoint(gp)) {
            st = campaign_part_read(gp, &rows, &nr, e);
        } else {
            h5io_file f;
            st = h5io_open(&f, gp, CAMPAIGN_SHARD_SCHEMA, CAMPAIGN_SHARD_VERSION, e);
            if (st == ERR_OK) {
                st = record_read(&f, &rows, &nr, e);
                h5io_close(&f);
            }
        }
        if (st == ERR_OK && nr > 0) {
            record_t *grown = realloc(*all, (*nall + nr) * sizeof *grown);
            if (grown == NULL) st = err_set(e, ERR_RUNTIME, "out of memory for the records");
            else {
                memcpy(grown + *nall, rows, nr * sizeof *rows);
                *all = grown;
                *nall += nr;
            }
        }
        free(rows);
    }
    globfree(&g);
    return st;
}

static int fit_run(const train_run *t, cost_sample **s, size_t *n, size_t *cap, long *nrec,
                   err_t *e)
{
    char path[H5IO_PATH_MAX];
    collide_params P;
    material_t mat;
    snprintf(path, sizeof path, "%s/collide.conf", t->conf);
    ERR_TRY(collide_load(path, NULL, &P, &mat, e));
    piles_t piles;
    projectiles_t proj;
    snprintf(path, sizeof path, "%s/piles.h5", t->data);
    ERR_TRY(piles_read(&piles, path, e));
    snprintf(path, sizeof path, "%s/projectiles.h5", t->data);
    int st = projectiles_read(&proj, path, e);
    if (st) {
        piles_free(&piles);
        return st;
    }
    record_t *rows = NULL;
    size_t nr = 0;
    char what[2 * H5IO_PATH_MAX + 16];
    snprintf(what, sizeof what, "--train %s:%s", t->conf, t->data);
    ERR_TRY_GOTO(st, run_rows(t->data, what, &rows, &nr, e), out);
    for (size_t i = 0; i < nr && st == ERR_OK; i++) {
        if (rows[i].status != 0) continue;  /* a failed run's cost is not a price */
        if (*n == *cap) {
            size_t nc = *cap ? 2 * *cap : 256;
            cost_sample *ns = realloc(*s, nc * sizeof *ns);
            if (ns == NULL) {
                st = err_set(e, ERR_RUNTIME, "out of memory for the records");
                break;
            }
            *s = ns;
            *cap = nc;
        }
        cost_sample *c = &(*s)[*n];
        st = cost_features_of(&P, &mat, &piles, &proj, &rows[i], &c->f, e);
        if (st) {
            err_prefix(e, "%s/collisions, collision %lld: ", t->data, (long long)rows[i].index);
            break;
        }
        c->cpu_s = rows[i].cpu_s;
        c->particle_steps = rows[i].particle_steps;
        c->index = rows[i].index;
        (*n)++;
        (*nrec)++;
    }
    free(rows);
out:
    piles_free(&piles);
    projectiles_free(&proj);
    return st;
}

static int do_fit(const opts *o, err_t *e)
{
    cost_sample *s = NULL;
    size_t n = 0, cap = 0;
    cost_model M;
    memset(&M, 0, sizeof M);
    int st = ERR_OK;
    size_t first[COST_MAX_TRAIN + 1] = {0};  /* samples of run r: first[r] .. first[r+1]-1 */
    for (int r = 0; r < o->ntrain && st == ERR_OK; r++) {
        long nrec = 0;
        first[r] = n;
        st = fit_run(&o->train[r], &s, &n, &cap, &nrec, e);
        first[r + 1] = n;
        size_t len = strlen(M.trained_on);
        snprintf(M.trained_on + len, sizeof M.trained_on - len, "%s%s (%ld records)", r ? ", " : "",
                 o->train[r].data, nrec);
    }
    if (st == ERR_OK) st = cost_fit(s, n, &M, e);
    if (st == ERR_OK) st = cost_save(o->out, &M, e);
    if (st == ERR_OK)
        printf("%s: fitted %ld records of %s: work log10 cpu = %.3f + %.3f log10 W (scatter %.2f "
               "dex), reach scatter %.2f dex; held out %ld: rms %.2f dex, total %+.1f %% -> %s\n",
               PROG, M.nfit, M.trained_on, M.a, M.b, M.s_work, M.s_reach, M.nheld, M.held_rms,
               100.0 * M.held_total, o->out);
    /* The held-out score of each run's records alone. */
    for (int r = 0; st == ERR_OK && r < o->ntrain; r++) {
        double sq = 0, pred = 0, meas = 0;
        long nh = 0;
        for (size_t i = first[r]; i < first[r + 1]; i++) {
            if (s[i].index % COST_HOLD != COST_HOLD - 1 || !(s[i].cpu_s > 0)) continue;
            double mean, var;
            cost_predict(&M, &s[i].f, &mean, &var);
            sq += (log10(mean) - log10(s[i].cpu_s)) * (log10(mean) - log10(s[i].cpu_s));
            pred += mean;
            meas += s[i].cpu_s;
            nh++;
        }
        if (nh > 0)
            printf("  held out of %s: %ld records, rms %.2f dex, summed CPU %.3g s predicted for "
                   "%.3g s measured (%+.1f %%)\n", o->train[r].data, nh, sqrt(sq / (double)nh),
                   pred, meas, 100.0 * (pred / meas - 1.0));
    }
    free(s);
    return st;
}

/* --- price every collision of a campaign ----------------------------------- */

typedef struct {
    campaign_params C;
    collide_params P;
    material_t mat;
    cost_model M;
    double *mean, *sd;        /* s, per collision */
    double wmin, wmax;        /* 1, range of log10 W0 */
    char model_path[CONF_STR_MAX];
} priced;

/* --set goes to campaign.conf when the key is one of its keys, else to the
 * collide config or the material (as dustrim-campaign's). */
static int route_sets(const cli_sets *all, cli_sets *camp, cli_sets *coll, err_t *e)
{
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    memset(camp, 0, sizeof *camp);
    memset(coll, 0, sizeof *coll);
    for (int i = 0; i < all->nsets; i++) {
        char key[256];
        snprintf(key, sizeof key, "%s", all->sets[i]);
        char *eq = strchr(key, '=');
        if (eq) *eq = '\0';
        ERR_TRY(cli_add_set(conf_find(&cs, key) ? camp : coll, all->sets[i], e));
    }
    return ERR_OK;
}

static int price(const opts *o, priced *pr, err_t *e)
{
    memset(pr, 0, sizeof *pr);
    cli_sets camp, coll;
    ERR_TRY(route_sets(&o->sets, &camp, &coll, e));
    ERR_TRY(campaign_load(o->campaign, &camp, &pr->C, e));
    ERR_TRY(collide_load(o->config, &coll, &pr->P, &pr->mat, e));
    if (o->have_shards) pr->C.shards = o->shards;
    snprintf(pr->model_path, sizeof pr->model_path, "%s", o->model ? o->model : pr->C.cost_model);
    ERR_TRY(cost_load(pr->model_path, &pr->M, e));
    piles_t piles;
    projectiles_t proj;
    ERR_TRY(piles_read(&piles, o->piles, e));
    int st = projectiles_read(&proj, o->projs, e);
    if (st) {
        piles_free(&piles);
        return st;
    }
    long n = pr->C.collisions;
    pr->mean = err_malloc(e, (size_t)n, sizeof(double), "predicted costs");
    pr->sd = err_malloc(e, (size_t)n, sizeof(double), "predicted costs");
    if (!pr->mean || !pr->sd) st = e->code;
    if (st == ERR_OK)
        st = campaign_price(&pr->C, &pr->P, &pr->mat, &piles, &proj, &pr->M, pr->mean, pr->sd,
                            &pr->wmin, &pr->wmax, e);
    piles_free(&piles);
    projectiles_free(&proj);
    return st;
}

static void priced_free(priced *pr)
{
    free(pr->mean);
    free(pr->sd);
}

static int split(const priced *pr, long k, int lpt, long *shard_of, double *load, err_t *e)
{
    if (lpt) return cost_lpt(pr->mean, (size_t)pr->C.collisions, k, shard_of, load, e);
    cost_interleave(pr->mean, (size_t)pr->C.collisions, k, shard_of, load);
    return ERR_OK;
}

static void print_h(double s)
{
    if (s >= COST_S_PER_H) printf("%10.3g h  ", s / COST_S_PER_H);
    else printf("%10.3g s  ", s);
}

static int do_estimate(const opts *o, err_t *e)
{
    long cores[COST_MAX_CORES];
    int ncores;
    ERR_TRY(parse_cores(o->cores ? o->cores : "2,64,512", cores, &ncores, e));
    priced pr;
    int st = price(o, &pr, e);
    long n = pr.C.collisions, K = pr.C.shards;
    long kmax = K;
    for (int c = 0; c < ncores; c++)
        if (cores[c] > kmax) kmax = cores[c] < n ? cores[c] : n;
    long *shard_of = NULL;
    double *lpt = NULL, *inter = NULL, *own = NULL;
    if (st == ERR_OK) {
        shard_of = err_malloc(e, (size_t)n, sizeof *shard_of, "plan");
        lpt = err_malloc(e, (size_t)kmax, sizeof *lpt, "plan");
        inter = err_malloc(e, (size_t)kmax, sizeof *inter, "plan");
        own = err_malloc(e, (size_t)kmax, sizeof *own, "plan");
        if (!shard_of || !lpt || !inter || !own) st = e->code;
    }
    if (st) goto out;
    double tot = 0, var = 0, mx = 0;
    for (long i = 0; i < n; i++) {
        tot += pr.mean[i];
        var += pr.sd[i] * pr.sd[i];
        if (pr.mean[i] > mx) mx = pr.mean[i];
    }
    int use_lpt = !strcmp(pr.C.balance, "cost");
    printf("%s: %s: %ld collisions, %ld shards (balance %s)\n", PROG, o->campaign, n, K,
           pr.C.balance);
    printf("  cost model %s, fitted on %s: %ld records\n", pr.model_path, pr.M.trained_on,
           pr.M.nfit);
    printf("  held-out error (%ld records, every %dth): rms %.2f dex (a factor %.2f per "
           "collision), summed CPU %+.1f %%\n", pr.M.nheld, COST_HOLD, pr.M.held_rms,
           pow(10.0, pr.M.held_rms), 100.0 * pr.M.held_total);
    printf("  predicted CPU: %.3g h +- %.2g h (1 sd of the per-collision scatter; add the "
           "held-out error for the model's), %s law, costliest collision %.3g s\n",
           tot / COST_S_PER_H, sqrt(var) / COST_S_PER_H,
           cost_active(&pr.P) ? "active-set" : "every-grain", mx);
    int extrap = pr.wmin < pr.M.log_w0_min - COST_BAD_EXTRAP_DEX ||
                 pr.wmax > pr.M.log_w0_max + COST_BAD_EXTRAP_DEX;
    printf("  %snominal work 10^%.1f..10^%.1f particle-steps, the fit saw 10^%.1f..10^%.1f\n",
           extrap ? "warning: extrapolated: " : "", pr.wmin, pr.wmax, pr.M.log_w0_min,
           pr.M.log_w0_max);
    ERR_TRY_GOTO(st, split(&pr, K, use_lpt, shard_of, own, e), out);
    ERR_TRY_GOTO(st, split(&pr, K, 0, shard_of, inter, e), out);
    ERR_TRY_GOTO(st, split(&pr, K, 1, shard_of, lpt, e), out);
    printf("  %8s %7s %12s %12s %12s %12s\n", "cores", "shards", "CPU/cores", "wall", "interleaved",
           "shards=cores");
    for (int c = 0; c < ncores; c++) {
        long p = cores[c];
        double ideal = tot / (double)p;
        double w_own = cost_makespan(own, K, p), w_int = cost_makespan(inter, K, p);
        long kp = p < n ? p : n;
        double *lp = lpt;
        ERR_TRY_GOTO(st, split(&pr, kp, 1, shard_of, lp, e), out);
        double w_p = cost_makespan(lp, kp, p);
        ERR_TRY_GOTO(st, split(&pr, K, 1, shard_of, lpt, e), out);
        printf("  %8ld %7ld ", p, K);
        print_h(ideal);
        print_h(w_own);
        print_h(w_int);
        print_h(w_p);
        printf("\n");
    }
    printf("  (wall: the shards run %s on the cores in order, as make -jN or a job array; "
           "shards=cores: an LPT split into one shard per core)\n", use_lpt ? "balanced" : "interleaved");
out:
    free(shard_of);
    free(lpt);
    free(inter);
    free(own);
    priced_free(&pr);
    return st;
}

/* --- status: the campaign in one line --------------------------------------- */

/* Rows of a checkpoint and their CPU seconds (none when it is missing). */
static long part_rows(const char *path, double *cpu, err_t *e)
{
    *cpu = 0.0;
    record_t *rows = NULL;
    size_t n = 0;
    err_t quiet = {0};
    (void)e;
    if (campaign_part_read(path, &rows, &n, &quiet) != ERR_OK) return 0;
    for (size_t i = 0; i < n; i++) *cpu += rows[i].cpu_s;
    free(rows);
    return (long)n;
}

static int do_status(const opts *o, err_t *e)
{
    campaign_params C;
    cli_sets camp, coll;
    ERR_TRY(route_sets(&o->sets, &camp, &coll, e));
    ERR_TRY(campaign_load(o->campaign, &camp, &C, e));
    campaign_plan pl;
    ERR_TRY(campaign_plan_read(o->plan, NULL, &C, &pl, e));
    long cores = 1;
    if (o->cores) {
        int nc;
        long cs[COST_MAX_CORES];
        int st = parse_cores(o->cores, cs, &nc, e);
        if (st) {
            campaign_plan_free(&pl);
            return st;
        }
        cores = cs[0];
    }
    double *left = err_malloc(e, (size_t)C.shards, sizeof *left, "status");
    if (left == NULL) {
        campaign_plan_free(&pl);
        return e->code;
    }
    double pred_tot = 0, pred_done = 0, meas_done = 0;
    long ndone = 0, complete = 0, started = 0;
    for (long k = 0; k < C.shards; k++) {
        int64_t *mem;
        double *pred;
        long m;
        int st = campaign_plan_members(&pl, k, &mem, &pred, &m, e);
        if (st) {
            free(left);
            campaign_plan_free(&pl);
            return st;
        }
        char path[H5IO_PATH_MAX];
        snprintf(path, sizeof path, "%s/collisions/shard-%ld.h5", o->data, k);
        double ptot = 0;
        for (long j = 0; j < m; j++) ptot += pred[j];
        pred_tot += ptot;
        long d = 0;
        double cpu = 0;
        struct stat sb;
        if (stat(path, &sb) == 0 && !superseded(path)) {
            h5io_file f;
            record_t *rows = NULL;
            size_t nr = 0;
            err_t ign = {0};
            if (h5io_open(&f, path, CAMPAIGN_SHARD_SCHEMA, CAMPAIGN_SHARD_VERSION, &ign) == ERR_OK) {
                if (record_read(&f, &rows, &nr, &ign) == ERR_OK)
                    for (size_t i = 0; i < nr; i++) cpu += rows[i].cpu_s;
                h5io_close(&f);
            }
            free(rows);
            d = m;
            complete++;
        } else {
            char part[H5IO_PATH_MAX + 8];
            snprintf(part, sizeof part, "%s.part", path);
            d = part_rows(part, &cpu, e);
            if (d > m) d = m;
        }
        started += d > 0;
        double pd = 0;
        for (long j = 0; j < d; j++) pd += pred[j];
        pred_done += pd;
        meas_done += cpu;
        left[k] = ptot - pd;
        ndone += d;
        free(mem);
        free(pred);
    }
    double ratio = pred_done > 0 ? meas_done / pred_done : 1.0;
    double eta = ratio * cost_makespan(left, C.shards, cores);
    char stamp[32] = "";
    time_t t = time(NULL);
    struct tm tm;
    if (gmtime_r(&t, &tm)) strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &tm);
    printf("%s campaign %s: %ld/%ld collisions, %ld/%ld shards complete (%ld started), %.0f %% "
           "of the predicted CPU done; measured/predicted %.2f; ETA %.3g s on %ld core%s "
           "(cost-weighted)\n", stamp, o->data, ndone, C.collisions, complete, C.shards, started,
           pred_tot > 0 ? 100.0 * pred_done / pred_tot : 0.0, ratio, eta, cores,
           cores == 1 ? "" : "s");
    free(left);
    campaign_plan_free(&pl);
    return ERR_OK;
}

/* --- Measured cost by KE (--measured) ---------------------------------------- */

/* n, median, mean and largest CPU of the rows with KE in [lo, hi) that ran
 * to the end; *stops counts the others. */
static int measured_band(const record_t *r, size_t n, double lo, double hi, long *count,
                         long *stops, double *median, double *mean, double *max, err_t *e)
{
    double *c = err_malloc(e, n ? n : 1, sizeof *c, "--measured");
    if (c == NULL) return e->code;
    long m = 0;
    *stops = 0;
    double sum = 0;
    *max = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(r[i].ke >= lo && r[i].ke < hi)) continue;
        if (r[i].status != 0) {
            (*stops)++;
            continue;
        }
        c[m++] = r[i].cpu_s;
        sum += r[i].cpu_s;
        if (r[i].cpu_s > *max) *max = r[i].cpu_s;
    }
    gsl_sort(c, 1, (size_t)m);
    *count = m;
    *median = m == 0 ? NAN : gsl_stats_median_from_sorted_data(c, 1, (size_t)m);
    *mean = m ? sum / (double)m : NAN;
    if (m == 0) *max = NAN;
    free(c);
    return ERR_OK;
}

static int do_measured(const opts *o, err_t *e)
{
    record_t *r;
    size_t n;
    char what[H5IO_PATH_MAX + 16];
    snprintf(what, sizeof what, "--data %s", o->data);
    ERR_TRY(run_rows(o->data, what, &r, &n, e));
    int st = ERR_OK;
    design_t D = {0};
    if (o->sets.nsets > 0 && !o->campaign) {
        st = err_set(e, ERR_INPUT, "--measured: --set %s needs --campaign (its keys are campaign "
                     "keys)", o->sets.sets[0]);
        goto out;
    }
    if (o->campaign) {
        campaign_params C;
        cli_sets camp, coll;
        st = route_sets(&o->sets, &camp, &coll, e);
        if (st == ERR_OK && coll.nsets > 0)
            st = err_set(e, ERR_INPUT, "--measured: --set %s: not a campaign key (only the "
                         "campaign's keys price a design)", coll.sets[0]);
        if (st == ERR_OK) st = campaign_load(o->campaign, &camp, &C, e);
        if (st == ERR_OK) D = C.design;
        if (st) goto out;
    }
    double lo_ke = INFINITY, hi_ke = 0, total = 0;
    for (size_t i = 0; i < n; i++) {
        if (r[i].ke > 0 && r[i].ke < lo_ke) lo_ke = r[i].ke;
        if (r[i].ke > hi_ke) hi_ke = r[i].ke;
        total += r[i].cpu_s;
    }
    printf("# %s: %zu collisions, %.6g CPU s in all (one thread each, as measured)\n", o->data, n,
           total);
    printf("| KE decade (J) | collisions | stops | median CPU (s) | mean CPU (s) | largest (s) |\n"
           "|---|---|---|---|---|---|\n");
    if (n > 0 && hi_ke > 0)
        /* one decade below and above the extremes' logarithms: pow(10, dec)
         * and log10 may round a KE next to a power of ten either way */
        for (int dec = (int)floor(log10(lo_ke)) - 1; dec <= (int)floor(log10(hi_ke)) + 1; dec++) {
            long m, stops;
            double med, mean, max;
            st = measured_band(r, n, pow(10.0, dec), pow(10.0, dec + 1), &m, &stops, &med, &mean,
                               &max, e);
            if (st) goto out;
            if (m + stops == 0) continue;
            printf("| 1e%d..1e%d | %ld | %ld | %.3g | %.3g | %.4g |\n", dec, dec + 1, m, stops, med,
                   mean, max);
        }
    if (o->campaign && D.nstrata == 0)
        printf("# %s is not stratified: no design to price\n", o->campaign);
    if (o->campaign && D.nstrata > 0) {
        double price = 0;
        int lower = 0;
        printf("\n# the strata of %s at the measured mean CPU of each:\n", o->campaign);
        printf("| stratum (J) | collisions | measured there | mean CPU (s) | CPU s |\n"
               "|---|---|---|---|---|\n");
        for (size_t s = 0; s < D.nstrata; s++) {
            long m, stops;
            double med, mean, max;
            st = measured_band(r, n, D.ke_edge[s], D.ke_edge[s + 1], &m, &stops, &med, &mean, &max,
                               e);
            if (st) goto out;
            if (m == 0) lower = 1;
            else price += (double)D.count[s] * mean;
            printf("| %g..%g | %ld | %ld | %.3g | %.4g |\n", D.ke_edge[s], D.ke_edge[s + 1],
                   D.count[s], m, mean, m ? (double)D.count[s] * mean : NAN);
        }
        printf("# the design's price: %s%.4g CPU s (%.3g CPU h)%s\n", lower ? "at least " : "",
               price, price / COST_S_PER_H,
               lower ? "; a stratum without a measured collision is left out" : "");
    }
out:
    free(r);
    return st;
}

/* --- Slurm resources -------------------------------------------------------- */

/* Slurm's H:MM:SS of max(s, min_s) seconds, rounded up to whole minutes. */
static void slurm_time(double s, double min_s, char out[32])
{
    if (s < min_s) s = min_s;
    long minutes = (long)ceil(s / 60.0);
    snprintf(out, 32, "%ld:%02ld:00", minutes / 60, minutes % 60);
}

static int do_print_slurm(const opts *o, err_t *e)
{
    campaign_params C;
    cli_sets camp, coll;
    ERR_TRY(route_sets(&o->sets, &camp, &coll, e));
    ERR_TRY(campaign_load(o->campaign, &camp, &C, e));
    cluster_params K;
    conf_schema cs = cluster_schema();
    memset(&K, 0, sizeof K);
    ERR_TRY(cli_config(&cs, o->cluster, &coll, &K, e));  /* --set of a non-campaign key */
    campaign_plan pl;
    ERR_TRY(campaign_plan_read(o->plan, NULL, &C, &pl, e));
    double mx = 0;
    double *load = calloc((size_t)C.shards, sizeof *load);
    if (load == NULL) {
        campaign_plan_free(&pl);
        return err_set(e, ERR_RUNTIME, "out of memory");
    }
    /* Each shard priced at its mean + 1 sd of the scatter (conservative). */
    for (long i = 0; i < pl.n; i++) load[pl.shard_of[i]] += pl.mean[i] + pl.sd[i];
    for (long k = 0; k < C.shards; k++)
        if (load[k] > mx) mx = load[k];
    double alloc = cost_makespan(load, C.shards, K.nodes * K.cpus);
    free(load);
    campaign_plan_free(&pl);
    /* Values as single-quoted shell words (a quote in a value is refused). */
    if (strchr(K.partition, '\'') || strchr(K.account, '\'') || strchr(K.memory, '\''))
        return err_set(e, ERR_INPUT, "%s: a cluster value holds a quote", o->cluster);
    char t_task[32], t_final[32], t_alloc[32];
    slurm_time(K.time_factor * mx, K.time_min, t_task);
    slurm_time(K.final_time, K.time_min, t_final);
    slurm_time(K.time_factor * alloc + K.final_time, K.time_min, t_alloc);
    printf("SLURM_PARTITION='%s'\nSLURM_ACCOUNT='%s'\nSLURM_MEM='%s'\nSLURM_CPUS=%ld\n"
           "SLURM_TIME=%s\nSLURM_FINAL_TIME=%s\nSLURM_ALLOC_TIME=%s\nSLURM_NODES=%ld\n"
           "NSHARDS=%ld\n", strcmp(K.partition, "-") ? K.partition : "",
           strcmp(K.account, "-") ? K.account : "", K.memory, K.cpus, t_task, t_final, t_alloc,
           K.nodes, C.shards);
    return ERR_OK;
}

/* --- Per-size-class time steps (--size-classes) ---------------------------- */

/* One row per pile of the library and a last row for all its grains together
 * (grain-steps summed over the piles: a campaign that hits every pile alike). */
static int do_size_classes(const opts *o, err_t *e)
{
    piles_t L;
    piles_init(&L);
    int st = piles_read(&L, o->piles, e);
    if (st) {
        piles_free(&L);
        return st;
    }
    printf("# %s: per-size-class time steps, classes %g apart: the most they could save\n"
           "# (every grain at the contact time of a pair of its own size; docs/engine.md)\n"
           "# pile grains r_min_um r_median_um share_finest gain_classes gain_continuous\n",
           o->piles, o->class_ratio);
    double n_all = 0.0, s_classes = 0.0, s_cont = 0.0, first = 0.0;
    for (size_t k = 0; k < L.npiles && !st; k++) {
        stepclass_bound b;
        st = stepclass_of(L.radius + L.offset[k], (size_t)L.count[k], o->class_ratio, &b, e);
        if (st) {
            char why[sizeof e->msg];
            snprintf(why, sizeof why, "%s", e->msg);
            err_set(e, st, "%s: pile %zu: %s", o->piles, k, why);
            break;
        }
        printf("%zu %zu %.4g %.4g %.4f %.4f %.4f\n", k, b.n, b.r_min / COST_M_PER_UM,
               b.r_median / COST_M_PER_UM, b.share_first, b.gain_classes, b.gain_continuous);
        n_all += (double)b.n;
        s_classes += (double)b.n / b.gain_classes;
        s_cont += (double)b.n / b.gain_continuous;
        first += b.share_first * (double)b.n;
    }
    if (!st && !(n_all > 0.0)) st = err_set(e, ERR_INPUT, "%s: no piles", o->piles);
    if (!st)
        printf("# all %.0f grains: share in the finest class %.4f, gain with classes %.4f, "
               "continuous %.4f\n", n_all, first / n_all, n_all / s_classes, n_all / s_cont);
    piles_free(&L);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    opts o;
    int done;
    int st = parse(argc, argv, &o, &done, &e);
    if (st == ERR_OK && !done) {
        if (o.fit) st = do_fit(&o, &e);
        else if (o.estimate) st = do_estimate(&o, &e);
        else if (o.status) st = do_status(&o, &e);
        else if (o.measured) st = do_measured(&o, &e);
        else if (o.size_classes) st = do_size_classes(&o, &e);
        else st = do_print_slurm(&o, &e);
    }
    for (int r = 0; r < o.ntrain; r++) free((char *)o.train[r].conf);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
