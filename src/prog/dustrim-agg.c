/* dustrim-agg: build the projectile library — single ice monomers and small
 * ballistic aggregates, each with its equivalent radius R_sigma — and write
 * data/RUN/projectiles.h5 (docs/data.md) and a text table for gnuplot.
 * Method and choices: docs/projectiles.md. */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "aggregate.h"
#include "cli.h"
#include "conf.h"
#include "err.h"
#include "h5io.h"
#include "progress.h"
#include "projectiles.h"
#include "rng.h"
#include "rsigma.h"

#define PROG "dustrim-agg"
#define AGG_USAGE_COLUMN 18 /* where the option descriptions start in --help */

/* Stream of projectile j of kind K: rng_stream(seed, "agg", K * STRIDE + j),
 * so that adding projectiles of any kind never changes an existing one. */
#define AGG_STREAM_STRIDE ((uint64_t)1 << 32)
#define AGG_NKINDS 4

typedef struct {
    long seed;                      /* 1, run seed */
    double density;                 /* kg/m^3, monomer material */
    double r_min, r_max, slope;     /* m, m, 1: radii of aggregate monomers, n(r) ∝ r^-slope */
    long mono_count;                /* 1, single monomers */
    double mono_r_min, mono_r_max;  /* m, their radius range (log-spaced targets) */
    long count[AGG_NKINDS];         /* 1, aggregates per kind (index 0 unused) */
    long n_min[AGG_NKINDS];         /* 1, smallest target monomer count per kind */
    long n_max[AGG_NKINDS];         /* 1, largest target monomer count per kind */
    char compact_method[CONF_STR_MAX];  /* builder of the compacted kind */
    char rs_method[CONF_STR_MAX];   /* union-of-disks area method */
    long rs_orientations;           /* 1, Fibonacci directions */
    double rs_rows;                 /* 1, scanline rows per smallest radius */
} agg_conf;

#define AGG_OFF(f) offsetof(agg_conf, f)
static const conf_key agg_keys[] = {
    {"", "seed", CONF_INT, "1", "1", 0, 9007199254740992.0, NULL, AGG_OFF(seed),
     "run seed; projectile j of kind K draws from rng_stream(seed, \"agg\", K 2^32 + j)"},
    {"material", "density", CONF_REAL, "kg/m^3", "1000", 100, 10000, NULL, AGG_OFF(density),
     "monomer density (ice, physics.md §2)"},
    {"size", "r_min", CONF_REAL, "m", "0.5e-6", 1e-8, 1e-3, NULL, AGG_OFF(r_min),
     "smallest monomer radius in aggregates (physics.md §5: 0.5 µm)"},
    {"size", "r_max", CONF_REAL, "m", "10e-6", 1e-8, 1e-3, NULL, AGG_OFF(r_max),
     "largest monomer radius in aggregates (physics.md §5: 10 µm)"},
    {"size", "slope", CONF_REAL, "1", "3.5", 0, 10, NULL, AGG_OFF(slope),
     "q of the size distribution n(r) ∝ r^-q of aggregate monomers (Mathis et al. 1977: 3.5)"},
    {"monomer", "count", CONF_INT, "1", "12", 0, 100000, NULL, AGG_OFF(mono_count),
     "number of single-monomer projectiles"},
    {"monomer", "r_min", CONF_REAL, "m", "0.5e-6", 1e-8, 1e-3, NULL, AGG_OFF(mono_r_min),
     "radius of the smallest single monomer (targets log-spaced from r_min to r_max)"},
    {"monomer", "r_max", CONF_REAL, "m", "10e-6", 1e-8, 1e-3, NULL, AGG_OFF(mono_r_max),
     "radius of the largest single monomer"},
    {"bpca", "count", CONF_INT, "1", "24", 0, 100000, NULL, AGG_OFF(count[PROJ_BPCA]),
     "number of ballistic particle-cluster aggregates"},
    {"bpca", "n_min", CONF_INT, "1", "2", 1, 1000000, NULL, AGG_OFF(n_min[PROJ_BPCA]),
     "smallest target monomer count (targets log-spaced from n_min to n_max)"},
    {"bpca", "n_max", CONF_INT, "1", "2048", 1, 1000000, NULL, AGG_OFF(n_max[PROJ_BPCA]),
     "largest target monomer count"},
    {"bcca", "count", CONF_INT, "1", "32", 0, 100000, NULL, AGG_OFF(count[PROJ_BCCA]),
     "number of ballistic cluster-cluster aggregates"},
    {"bcca", "n_min", CONF_INT, "1", "2", 1, 1000000, NULL, AGG_OFF(n_min[PROJ_BCCA]),
     "smallest target monomer count"},
    {"bcca", "n_max", CONF_INT, "1", "6000", 1, 1000000, NULL, AGG_OFF(n_max[PROJ_BCCA]),
     "largest target monomer count (about 5000 give R_sigma = 50 µm, docs/projectiles.md)"},
    {"compact", "count", CONF_INT, "1", "24", 0, 100000, NULL, AGG_OFF(count[PROJ_COMPACT]),
     "number of compacted aggregates"},
    {"compact", "n_min", CONF_INT, "1", "2", 1, 1000000, NULL, AGG_OFF(n_min[PROJ_COMPACT]),
     "smallest target monomer count"},
    {"compact", "n_max", CONF_INT, "1", "2048", 1, 1000000, NULL, AGG_OFF(n_max[PROJ_COMPACT]),
     "largest target monomer count"},
    {"compact", "method", CONF_STR, "", "bam1", 0, 0, "bam1", AGG_OFF(compact_method),
     "builder of the compacted kind: bam1 = ballistic aggregation with one migration (Shen, "
     "Draine & Johnson 2008)"},
    {"rsigma", "method", CONF_STR, "", "exact", 0, 0, "exact|scanline", AGG_OFF(rs_method),
     "area of the union of projected disks: exact (boundary arcs) or scanline"},
    {"rsigma", "orientations", CONF_INT, "1", "64", 1, 100000, NULL, AGG_OFF(rs_orientations),
     "Fibonacci directions averaged; 64 keep the R_sigma error below 0.2 % (docs/projectiles.md)"},
    {"rsigma", "rows_per_radius", CONF_REAL, "1", "8", 0.5, 1000, NULL, AGG_OFF(rs_rows),
     "scanline rows per smallest monomer radius (scanline only; 8 give 0.24 % on one sphere)"},
};
static const conf_schema agg_schema = {
    "agg", "dustrim-agg: the projectile library (single monomers and ballistic aggregates)",
    agg_keys, sizeof agg_keys / sizeof agg_keys[0]};

static const char *agg_kind_names[AGG_NKINDS] = {"monomer", "bpca", "bcca", "compact"};

typedef struct {
    int kind;          /* PROJ_* */
    long j;            /* 1, index within its kind */
    aggregate_target target;
    uint64_t stream;   /* 1, stream index */
    aggregate_t a;     /* the built projectile */
    double r_sigma, r_gyration, mass;  /* m, m, kg */
    int status;
    err_t err;
} agg_item;

/* Fraction u_j in [0, 1] of the j-th target of a kind: 0, 1, then the van
 * der Corput sequence in base 2 (1/2, 1/4, 3/4, 1/8, ...), so that any
 * count spreads evenly and adding more never moves the earlier targets. */
static double agg_spread(long j)
{
    if (j == 0) return 0.0;
    if (j == 1) return 1.0;
    unsigned long m = (unsigned long)(j - 1);
    double u = 0.0, f = 0.5;
    while (m) {
        if (m & 1u) u += f;
        m >>= 1;
        f *= 0.5;
    }
    return u;
}

static int agg_validate(const agg_conf *c, const char *path, err_t *e)
{
    const char *w = path ? path : "defaults";
    if (c->r_min > c->r_max)
        return err_set(e, ERR_INPUT, "%s: size.r_min: %g is larger than size.r_max = %g", w,
                       c->r_min, c->r_max);
    if (c->mono_r_min > c->mono_r_max)
        return err_set(e, ERR_INPUT, "%s: monomer.r_min: %g is larger than monomer.r_max = %g",
                       w, c->mono_r_min, c->mono_r_max);
    for (int k = 1; k < AGG_NKINDS; k++)
        if (c->n_min[k] > c->n_max[k])
            return err_set(e, ERR_INPUT, "%s: %s.n_min: %ld is larger than %s.n_max = %ld", w,
                           agg_kind_names[k], c->n_min[k], agg_kind_names[k], c->n_max[k]);
    if (c->mono_count + c->count[1] + c->count[2] + c->count[3] < 1)
        return err_set(e, ERR_INPUT, "%s: monomer.count: the library would be empty", w);
    return ERR_OK;
}

static const aggregate_builder *agg_builder(const agg_conf *c, int kind)
{
    static const char *const names[AGG_NKINDS] = {"monomer", "bpca", "bcca", NULL};
    return aggregate_find(kind == PROJ_COMPACT ? c->compact_method : names[kind]);
}

/* Build, check and measure one projectile. */
static int agg_build_one(const agg_conf *c, const rsigma_params *rp, agg_item *it)
{
    err_t *e = &it->err;
    aggregate_params ap = {c->r_min, c->r_max, c->slope, c->density};
    gsl_rng *g = rng_stream((uint64_t)c->seed, "agg", it->stream, e);
    if (!g) return ERR_RUNTIME;
    int st = agg_builder(c, it->kind)->build(&ap, it->target, g, &it->a, e);
    gsl_rng_free(g);
    if (st) return st;
    aggregate_recentre(&it->a);
    double ov;
    long contacts;
    int conn;
    ERR_TRY(aggregate_check(&it->a, &ov, &contacts, &conn, e));
    if (ov > AGGREGATE_CONTACT_RTOL || !conn)
        return err_set(e, ERR_RUNTIME, "%s %ld: overlap %.3g of the contact distance, %s",
                       agg_kind_names[it->kind], it->j, ov, conn ? "connected" : "not connected");
    ERR_TRY(rsigma_compute(rp, it->a.pos, it->a.radius, it->a.n, &it->r_sigma, NULL, e));
    it->mass = aggregate_mass(&it->a, c->density);
    it->r_gyration = aggregate_gyration(&it->a, 1);
    return ERR_OK;
}

/* The folder of path must accept new files (checked up front so that a bad
 * output path fails in a second, not after the build). */
static int agg_writable(const char *path, err_t *e)
{
    char dir[H5IO_PATH_MAX];
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(dir, sizeof dir, ".");
    else if (slash == path) snprintf(dir, sizeof dir, "/");
    else snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    if (access(dir, W_OK | X_OK) != 0)
        return err_set(e, ERR_RUNTIME, "%s: cannot write into folder %s: %s", path, dir,
                       strerror(errno));
    return ERR_OK;
}

/* The usage text; the option lines come from the table. */
static void agg_usage(const cli_opt *opts, FILE *f)
{
    fprintf(f,
            "usage: " PROG " [--config FILE] -o OUT.h5 [--table FILE] [--set key=value]...\n"
            "       " PROG " --config-doc | --help\n"
            "Build the projectile library: single ice monomers and ballistic aggregates\n"
            "(BPCA, BCCA, compacted BAM1), each with R_sigma = sqrt(<projected area>/pi).\n");
    cli_usage(opts, AGG_USAGE_COLUMN, f);
    fprintf(f, "Threads: OMP_NUM_THREADS; the output does not depend on it.\n");
}

/* Write the table into tab's temporary (committed by the caller). */
static int agg_write_table(ofile_t *tab, const char *path, const projectiles_t *lib,
                           const char *hash, long seed, err_t *e)
{
    ERR_TRY(ofile_open(tab, path, e));
    FILE *f = tab->fp;
    fprintf(f, "# dustrim-agg projectile library, one row per projectile\n");
    fprintf(f, "# config_hash %s seed %ld; kind: 0 monomer, 1 bpca, 2 bcca, 3 compact\n", hash,
            seed);
    fprintf(f, "# index kind kind_name n_monomers mass r_sigma r_gyration\n");
    fprintf(f, "# 1 1 - 1 kg m m\n");
    for (size_t k = 0; k < lib->nproj; k++)
        fprintf(f, "%zu %lld %s %lld %.9e %.9e %.9e\n", k, (long long)lib->kind[k],
                agg_kind_names[lib->kind[k]], (long long)lib->count[k], lib->mass[k],
                lib->r_sigma[k], lib->r_gyration[k]);
    return ERR_OK;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *config = NULL, *out = NULL, *table = NULL;
    cli_sets sets = {{0}, 0};
    err_t e = CLI_ERR(PROG);
    int act = CLI_RUN;
    const cli_opt opts[] = {
        {"--config", CLI_STR, &config, .help = "FILE\tagg.conf (defaults when absent)"},
        {"-o", CLI_STR, &out, .required = "-o OUT.h5: missing output path (see --help)",
         .help = "OUT.h5\tthe library (schema dustrim-projectiles, docs/data.md)"},
        {"--table", CLI_STR, &table, .help = "FILE\ttext table, one row per projectile\n"
                                             "(default: DIR/tables/projectiles.dat next to OUT)"},
        {"--set", CLI_SET, &sets, .help = "key=value\toverride one key (repeatable)"},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC, .help = "\tprint the markdown table of the keys"},
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP) agg_usage(opts, stdout);
    if (act == CLI_DOC) conf_doc_markdown(&agg_schema, stdout);
    if (act != CLI_RUN) return 0;
    agg_conf c;
    if (cli_config(&agg_schema, config, &sets, &c, &e)) return cli_fail(PROG, &e);
    if (agg_validate(&c, config, &e)) return cli_fail(PROG, &e);

    char tpath[H5IO_PATH_MAX];
    if (table) {
        snprintf(tpath, sizeof tpath, "%s", table);
    } else {
        const char *slash = strrchr(out, '/');
        int dl = slash ? (int)(slash - out) : 1;
        snprintf(tpath, sizeof tpath, "%.*s/tables", dl, slash ? out : ".");
        if (mkdir(tpath, 0777) != 0 && errno != EEXIST) {
            err_set(&e, ERR_RUNTIME, "%s: cannot create folder: %s", tpath, strerror(errno));
            return cli_fail(PROG, &e);
        }
        snprintf(tpath + strlen(tpath), sizeof tpath - strlen(tpath), "/projectiles.dat");
    }
    /* Fail before the work when an output cannot be written. */
    if (agg_writable(out, &e) || agg_writable(tpath, &e)) return cli_fail(PROG, &e);

    rsigma_params rp = {rsigma_find(c.rs_method), c.rs_orientations, c.rs_rows};
    /* the plan: kind by kind, j = 0 .. count-1 */
    long counts[AGG_NKINDS] = {c.mono_count, c.count[1], c.count[2], c.count[3]};
    long n = 0;
    for (int k = 0; k < AGG_NKINDS; k++) n += counts[k];
    agg_item *items = err_malloc(&e, (size_t)n, sizeof *items, "the projectile plan");
    if (!items) return cli_fail(PROG, &e);
    long m = 0;
    for (int k = 0; k < AGG_NKINDS; k++)
        for (long j = 0; j < counts[k]; j++, m++) {
            agg_item *it = &items[m];
            memset(it, 0, sizeof *it);
            aggregate_init(&it->a);
            it->kind = k;
            it->j = j;
            it->stream = (uint64_t)k * AGG_STREAM_STRIDE + (uint64_t)j;
            double u = agg_spread(j);
            if (k == PROJ_MONOMER) {
                it->target = (aggregate_target){1, c.mono_r_min * pow(c.mono_r_max / c.mono_r_min, u)};
            } else {
                double t = (double)c.n_min[k] * pow((double)c.n_max[k] / (double)c.n_min[k], u);
                it->target = (aggregate_target){lround(t), 0.0};
            }
        }
    /* Largest first for load balance; each item writes only its own slot. */
    long *order = err_malloc(&e, (size_t)n, sizeof *order, "the build order");
    if (!order) return cli_fail(PROG, &e);
    for (long i = 0; i < n; i++) order[i] = i;
    for (long i = 1; i < n; i++) { /* insertion sort by target count, descending, stable */
        long v = order[i], p = i;
        while (p > 0 && items[order[p - 1]].target.n < items[v].target.n) {
            order[p] = order[p - 1];
            p--;
        }
        order[p] = v;
    }
    progress_t prog;
    progress_start(&prog, PROG ": projectiles", n);
    long done = 0;
#pragma omp parallel for schedule(dynamic, 1)
    for (long i = 0; i < n; i++) {
        agg_item *it = &items[order[i]];
        it->status = agg_build_one(&c, &rp, it);
#pragma omp critical(agg_progress)
        progress_step(&prog, ++done);
    }
    progress_end(&prog);
    free(order);

    int st = ERR_OK;
    projectiles_t lib;
    projectiles_init(&lib);
    lib.density = c.density;
    for (long i = 0; i < n && st == ERR_OK; i++) {
        agg_item *it = &items[i];
        if (it->status) {
            e = it->err;
            st = it->status;
            break;
        }
        st = projectiles_append(&lib, it->a.pos, it->a.radius, it->a.n, it->kind,
                                (int64_t)rng_stream_seed((uint64_t)c.seed, "agg", it->stream),
                                it->mass, it->r_sigma, it->r_gyration, &e);
    }
    for (long i = 0; i < n; i++) aggregate_free(&items[i].a);
    free(items);

    char hash[17];
    conf_hash_hex(&agg_schema, &c, hash);
    char *canon = conf_canonical(&agg_schema, &c);
    if (st == ERR_OK && !canon) st = err_set(&e, ERR_RUNTIME, "out of memory");
    ofile_t tab;
    int have_tab = 0;
    if (st == ERR_OK) {
        st = agg_write_table(&tab, tpath, &lib, hash, c.seed, &e);
        have_tab = st == ERR_OK;
    }
    if (st == ERR_OK) {
        h5io_prov prov = {PROG, hash, canon, (uint64_t)c.seed, ""};
        st = projectiles_write(&lib, out, &prov, &e);
    }
    if (have_tab) {
        if (st != ERR_OK) ofile_abort(&tab);
        else if ((st = ofile_commit(&tab, &e)) != ERR_OK) unlink(out);
    }
    if (st == ERR_OK) {
        double lo = INFINITY, hi = 0.0;
        for (size_t k = 0; k < lib.nproj; k++) {
            lo = fmin(lo, lib.r_sigma[k]);
            hi = fmax(hi, lib.r_sigma[k]);
        }
        fprintf(stderr, PROG ": %zu projectiles, %zu monomers, R_sigma %.4g..%.4g um -> %s, %s\n",
                lib.nproj, lib.nmono, lo * 1e6, hi * 1e6, out, tpath);
    }
    free(canon);
    projectiles_free(&lib);
    return st ? cli_fail(PROG, &e) : 0;
}
