/* dustrim-stats: the stats stage.  Merges whatever collision shards exist
 * (schema dustrim-shard v1; files or folders of shard-*.h5) into one
 * outcome table (outcomes.h5, schema dustrim-outcomes v1, one row per
 * collision sorted by index), reports duplicates and missing indices, and
 * writes the tables behind the paper's Figs. 3-11, a key = value summary and
 * LaTeX macros of the numbers the paper quotes (docs/analysis.md). */
#include <errno.h>
#include <dirent.h>
#include <glob.h>
#include <libgen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "claims.h"
#include "cli.h"
#include "h5io.h"
#include "record.h"
#include "sensitivity.h"
#include "stats.h"

static const char *const PROG = "dustrim-stats";
#define USAGE_COLUMN 18 /* where the option descriptions start in --help */
#define MAX_INPUTS 4096

/* The usage text; the option lines come from the table. */
static void usage(const cli_opt *opts, FILE *f)
{
    fprintf(f,
            "usage: %s [--config stats.conf] [--set key=value]... -o OUTCOMES.h5\n"
            "          [--tables DIR] [--summary FILE] [--macros FILE] SHARD.h5|DIR...\n"
            "Merge collision shards (files, or folders holding shard-*.h5) into OUTCOMES.h5,\n"
            "sorted by collision index (duplicates and missing indices are reported), and\n"
            "write the section-3 tables, a key = value summary and LaTeX macros.\n"
            "Shards of different campaigns (seed, configuration, libraries) and duplicate\n"
            "indices with different results are refused unless --allow-mixed is given.\n",
            PROG);
    cli_usage(opts, USAGE_COLUMN, f);
}

/* What makes two shards parts of one campaign (issue 16): the run seed, the
 * configuration text apart from the campaign's size and shard count (a
 * campaign can be regrown or resharded without changing a collision:
 * campaign.collisions, campaign.shards, synthetic.collisions and
 * synthetic.shards are left out), and the configuration hashes of the
 * libraries it read (the "inputs" attribute, paths left out). */
#define SHARD_CONFIG_MAX 65536
typedef struct {
    char seed[32];              /* 1, the run seed as stored */
    char config[17];            /* 1, FNV-1a hex of the filtered configuration text */
    char libraries[256];        /* 1, the libraries' hashes, in input order */
} shard_id;

static int shard_id_size_key(const char *section, const char *line)
{
    if (strcmp(section, "campaign") != 0 && strcmp(section, "synthetic") != 0) return 0;
    return strncmp(line, "shards ", 7) == 0 || strncmp(line, "collisions ", 11) == 0;
}

static int shard_id_read(h5io_file *f, shard_id *id, err_t *e)
{
    memset(id, 0, sizeof *id);
    char *text = malloc(SHARD_CONFIG_MAX);
    if (!text) return err_set(e, ERR_RUNTIME, "out of memory");
    err_t q = {0};
    if (h5io_get_attr_str(f, "/", "seed", id->seed, sizeof id->seed, &q) != ERR_OK)
        snprintf(id->seed, sizeof id->seed, "(none)");
    err_clear(&q);
    if (h5io_get_attr_str(f, "/", "config", text, SHARD_CONFIG_MAX, &q) != ERR_OK) text[0] = '\0';
    uint64_t h = CONF_HASH_BASIS;
    char section[128] = "";
    for (char *line = text; *line;) {
        size_t len = strcspn(line, "\n");
        char one[512];
        snprintf(one, sizeof one, "%.*s", (int)(len < sizeof one - 1 ? len : sizeof one - 1), line);
        if (one[0] == '[') snprintf(section, sizeof section, "%.*s", (int)strcspn(one + 1, "]"),
                                    one + 1);
        if (!shard_id_size_key(section, one)) h = conf_hash_bytes(h, line, len + (line[len] != 0));
        line += len + (line[len] != 0);
    }
    snprintf(id->config, sizeof id->config, "%016llx", (unsigned long long)h);
    err_clear(&q);
    if (h5io_get_attr_str(f, "/", "inputs", text, SHARD_CONFIG_MAX, &q) != ERR_OK) text[0] = '\0';
    /* "path hash; path hash": keep the hashes */
    for (char *part = strtok(text, ";"); part; part = strtok(NULL, ";")) {
        char *sp = strrchr(part, ' ');
        const char *hash = sp ? sp + 1 : part;
        size_t used = strlen(id->libraries);
        snprintf(id->libraries + used, sizeof id->libraries - used, "%s%s", used ? " " : "", hash);
    }
    free(text);
    return ERR_OK;
}

/* Refuse a shard of another campaign than the first one read. */
static int shard_id_same(const shard_id *a, const char *apath, const shard_id *b,
                         const char *bpath, err_t *e)
{
    const char *what = NULL, *va = NULL, *vb = NULL;
    if (strcmp(a->seed, b->seed) != 0) what = "run seed", va = a->seed, vb = b->seed;
    else if (strcmp(a->config, b->config) != 0)
        what = "configuration (hash of its text, shard count and size aside)", va = a->config,
        vb = b->config;
    else if (strcmp(a->libraries, b->libraries) != 0)
        what = "pile/projectile libraries (their config hashes)", va = a->libraries,
        vb = b->libraries;
    if (!what) return ERR_OK;
    return err_set(e, ERR_INPUT, "%s: from another campaign than %s: its %s differs (%s, not %s); "
                                 "--allow-mixed merges them anyway", bpath, apath, what,
                   vb[0] ? vb : "none", va[0] ? va : "none");
}

/* Move every file of the staging folder into dir (made if missing) when ok
 * is ERR_OK, else delete them; the staging folder goes either way. */
static int move_tables(const char *stage, const char *dir, int ok, err_t *e)
{
    int st = ok;
    if (st == ERR_OK && mkdir(dir, 0777) != 0 && errno != EEXIST)
        st = err_set(e, ofile_errno_status(errno), "%s: cannot create: %s", dir, strerror(errno));
    DIR *d = opendir(stage);
    for (struct dirent *de; d && (de = readdir(d)) != NULL;) {
        if (!strcmp(de->d_name, ".") || !strcmp(de->d_name, "..")) continue;
        char from[2 * H5IO_PATH_MAX], to[2 * H5IO_PATH_MAX];
        snprintf(from, sizeof from, "%s/%s", stage, de->d_name);
        snprintf(to, sizeof to, "%s/%s", dir, de->d_name);
        if (st == ERR_OK && rename(from, to) != 0)
            st = err_set(e, ERR_RUNTIME, "%s: cannot move into place: %s", to, strerror(errno));
        if (st != ERR_OK) unlink(from);
    }
    if (d) closedir(d);
    rmdir(stage);
    return st;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Expand the command-line inputs: files as given, folders to their
 * shard-*.h5 in name order. */
typedef struct {
    const claims_row *rows;
    size_t n;
    const sensitivity_runs *sens;    /* NULL: no --sensitivity */
    const sensitivity_cell *cells;   /* n x sens->nvar */
    long min_n;                      /* claims.sensitivity_min_n */
} claims_out;

static void claims_hook(void *ctx, FILE *f)
{
    const claims_out *c = ctx;
    sensitivity_write_macros(c->rows, c->n, c->sens, c->cells, c->min_n, f);
}

static int expand(const char **args, int nargs, char ***paths, size_t *np, err_t *e)
{
    char **out = calloc(MAX_INPUTS, sizeof *out);
    size_t n = 0;
    if (!out) return err_set(e, ERR_RUNTIME, "out of memory");
    for (int i = 0; i < nargs; i++) {
        struct stat sb;
        if (stat(args[i], &sb) != 0) {
            for (size_t k = 0; k < n; k++) free(out[k]);
            free(out);
            return err_set(e, ERR_INPUT, "%s: cannot read: %s", args[i], strerror(errno));
        }
        if (S_ISDIR(sb.st_mode)) {
            char pat[H5IO_PATH_MAX];
            snprintf(pat, sizeof pat, "%s/shard-*.h5", args[i]);
            glob_t g;
            int rc = glob(pat, 0, NULL, &g);
            if (rc != 0) {
                if (rc != GLOB_NOMATCH) globfree(&g);
                for (size_t k = 0; k < n; k++) free(out[k]);
                free(out);
                return err_set(e, ERR_INPUT, "%s: no shard-*.h5 files in this folder", args[i]);
            }
            size_t first = n;
            for (size_t k = 0; k < g.gl_pathc && n < MAX_INPUTS; k++) out[n++] = strdup(g.gl_pathv[k]);
            qsort(out + first, n - first, sizeof *out, cmp_str);
            globfree(&g);
        } else if (n < MAX_INPUTS) {
            out[n++] = strdup(args[i]);
        }
        if (n >= MAX_INPUTS) {
            for (size_t k = 0; k < n; k++) free(out[k]);
            free(out);
            return err_set(e, ERR_INPUT, "more than %d shard files", MAX_INPUTS);
        }
    }
    *paths = out;
    *np = n;
    return ERR_OK;
}

/* The program; main owns the input list, so that every early error return
 * here leaves nothing allocated (LeakSanitizer, issue 16). */
static int stats_main(int argc, char **argv, const char **inputs)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    cli_sets sets = {0};
    const char *conf = NULL, *out = NULL, *tables = NULL, *summary = NULL, *macros = NULL;
    const char *sens_path = NULL;
    int allow_mixed = 0;
    int act = CLI_RUN;
    const cli_opt opts[] = {
        {"--config", CLI_STR, &conf, .help = "FILE\tstats.conf (docs/config.md)"},
        {"--set", CLI_SET, &sets, .help = "k=v\toverride a key (repeatable)"},
        {"--allow-mixed", CLI_FLAG, &allow_mixed,
         .help = "\tmerge shards of different campaigns; keep the first of\n"
                 "conflicting duplicates (noted)"},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC, .help = "\tprint the key table"},
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"-o", CLI_STR, &out, .help = "FILE\tmerged outcome table"},
        {"--tables", CLI_STR, &tables, .help = "DIR\ttables folder (default: tables/ beside FILE)"},
        {"--summary", CLI_STR, &summary,
         .help = "FILE\tsummary (default: stats-summary.txt beside FILE)"},
        {"--macros", CLI_STR, &macros,
         .help = "FILE\tLaTeX macros (default: stats-macros.tex beside FILE)"},
        {"--sensitivity", CLI_STR, &sens_path,
         .help = "FILE\tsensitivity.h5 (dustrim-sensitivity): which claims survive\n"
                 "each model variant (claims.dat columns 28..)"},
        CLI_END,
    };
    cli_pos pos = {inputs, 0, 0};
    if (cli_parse(opts, argc, argv, &pos, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(opts, stdout);
    if (act == CLI_DOC) conf_doc_markdown(&stats_schema, stdout);
    if (act != CLI_RUN) return 0;
    int ninputs = pos.n;
    stats_params p;
    if (cli_config(&stats_schema, conf, &sets, &p, &e) || stats_check(&p, &e))
        return cli_fail(PROG, &e);
    if (!out) {
        err_set(&e, ERR_INPUT, "-o OUTCOMES.h5: output file required");
        return cli_fail(PROG, &e);
    }
    if (ninputs == 0) {
        err_set(&e, ERR_INPUT, "no shard files or folders given");
        return cli_fail(PROG, &e);
    }
    /* Default side outputs beside the outcome table. */
    char dirbuf[H5IO_PATH_MAX], tdef[H5IO_PATH_MAX], sdef[H5IO_PATH_MAX], mdef[H5IO_PATH_MAX];
    snprintf(dirbuf, sizeof dirbuf, "%s", out);
    const char *dir = dirname(dirbuf);
    snprintf(tdef, sizeof tdef, "%s/tables", dir);
    snprintf(sdef, sizeof sdef, "%s/stats-summary.txt", dir);
    snprintf(mdef, sizeof mdef, "%s/stats-macros.tex", dir);
    if (!tables) tables = tdef;
    if (!summary) summary = sdef;
    if (!macros) macros = mdef;

    /* Read every shard before writing anything. */
    char **paths = NULL;
    size_t np = 0;
    if (expand(inputs, ninputs, &paths, &np, &e)) return cli_fail(PROG, &e);
    record_t *all = NULL;
    size_t nall = 0, nsynth = 0;
    size_t inlen = 1;
    char *inlist = calloc(1, 1);
    int st = ERR_OK;
    shard_id first_id, id;
    for (size_t k = 0; k < np && st == ERR_OK; k++) {
        h5io_file f;
        st = h5io_open(&f, paths[k], STATS_SHARD_SCHEMA, STATS_SHARD_VERSION, &e);
        if (st) break;
        record_t *rows = NULL;
        size_t n = 0;
        st = shard_id_read(&f, k == 0 ? &first_id : &id, &e);
        if (st == ERR_OK && k > 0 && !allow_mixed)
            st = shard_id_same(&first_id, paths[0], &id, paths[k], &e);
        if (st == ERR_OK) st = record_read(&f, &rows, &n, &e);
        if (st == ERR_OK) st = record_check(paths[k], rows, n, &e);
        char hash[64] = "unknown", lab[512];
        err_t quiet = {0};
        h5io_get_attr_str(&f, "/", "config_hash", hash, sizeof hash, &quiet);
        err_t quiet2 = {0};
        if (h5io_get_attr_str(&f, "/", "synthetic", lab, sizeof lab, &quiet2) == ERR_OK) nsynth++;
        h5io_close(&f);
        if (st) {
            free(rows);
            break;
        }
        record_t *grown = realloc(all, (nall + n + 1) * sizeof *all);
        size_t add = strlen(paths[k]) + strlen(hash) + 4;
        char *gl = realloc(inlist, inlen + add);
        if (!grown || !gl) {
            free(grown ? NULL : rows);
            st = err_set(&e, ERR_RUNTIME, "out of memory reading %s", paths[k]);
            if (grown) all = grown, free(rows);
            if (gl) inlist = gl;
            break;
        }
        all = grown;
        inlist = gl;
        if (n) memcpy(all + nall, rows, n * sizeof *rows);
        nall += n;
        free(rows);
        snprintf(inlist + inlen - 1, add + 1, "%s%s %s", inlen > 1 ? "; " : "", paths[k], hash);
        inlen = strlen(inlist) + 1;
    }
    if (st == ERR_OK && nsynth > 0 && nsynth < np)
        st = err_set(&e, ERR_INPUT, "%zu of %zu shards are synthetic: refusing to mix synthetic "
                                    "and simulated collisions", nsynth, np);
    /* The sensitivity stage's runs, read before anything is written. */
    sensitivity_runs sens;
    sensitivity_init(&sens);
    if (st == ERR_OK && sens_path) st = sensitivity_read(sens_path, &sens, &e);
    if (st) {
        free(all);
        free(inlist);
        for (size_t k = 0; k < np; k++) free(paths[k]);
        free(paths);
        return cli_fail(PROG, &e);
    }
    const int synthetic = nsynth > 0;

    size_t nrows = 0;
    stats_merge_report rep;
    st = stats_merge(all, nall, p.expected, &nrows, &rep, &e);
    if (st == ERR_OK && rep.conflicts && !allow_mixed)
        st = err_set(&e, ERR_INPUT, "%zu duplicate collision indices hold different results "
                                    "(the first: index %lld): refusing to merge; --allow-mixed "
                                    "keeps the first of each", rep.conflicts, rep.first_conflict);
    if (st == ERR_OK && rep.duplicates) {
        fprintf(stderr, "%s: note: %zu duplicate rows dropped (%zu differ from the kept row); "
                        "indices", PROG, rep.duplicates, rep.conflicts);
        for (size_t k = 0; k < rep.ndup_list; k++) fprintf(stderr, " %lld", rep.dup_first[k]);
        fprintf(stderr, "%s\n", rep.duplicates > rep.ndup_list ? " ..." : "");
    }
    if (st == ERR_OK && rep.missing) {
        fprintf(stderr, "%s: note: %zu collision indices missing:", PROG, rep.missing);
        for (size_t k = 0; k < rep.nmiss_list; k++)
            fprintf(stderr, " %lld-%lld", rep.miss_lo[k], rep.miss_hi[k]);
        fprintf(stderr, "%s\n", rep.nmiss_list == STATS_REPORT_LIST ? " ..." : "");
    }
    if (st == ERR_OK && rep.out_of_range)
        fprintf(stderr, "%s: note: %zu indices outside 0..%ld (merge.expected)\n", PROG,
                rep.out_of_range, p.expected - 1);

    /* outcomes.h5 */
    char hash[17];
    conf_hash_hex(&stats_schema, &p, hash);
    char *text = conf_canonical(&stats_schema, &p);
    stats_summary sum;
    if (st == ERR_OK) st = stats_summarise(&p, all, nrows, &sum, &e);
    if (st == ERR_OK) {
        h5io_prov prov = {PROG, hash, text, 0, inlist};
        h5io_file f;
        st = h5io_create(&f, out, STATS_OUTCOMES_SCHEMA, STATS_OUTCOMES_VERSION, &prov, &e);
        if (st == ERR_OK) {
            if (synthetic)
                st = h5io_attr_str(&f, "/", "synthetic",
                                   "SYNTHETIC: merged from shards made by dustrim-synth-shards, "
                                   "not simulated", &e);
            if (st == ERR_OK) st = h5io_attr_i64(&f, "/", "shards", (int64_t)np, &e);
            if (st == ERR_OK) st = h5io_attr_i64(&f, "/", "duplicates", (int64_t)rep.duplicates, &e);
            if (st == ERR_OK) st = h5io_attr_i64(&f, "/", "missing", (int64_t)rep.missing, &e);
            if (st == ERR_OK) st = h5io_attr_i64(&f, "/", "excluded", (int64_t)sum.excluded, &e);
            if (st == ERR_OK) st = record_write(&f, all, nrows, &e);
            if (st == ERR_OK) st = h5io_commit(&f, &e);
            else h5io_abort(&f);
        }
    }
    char label[1024];
    snprintf(label, sizeof label, "%sdustrim-stats %s (git %s), stats config %s: %zu collisions "
             "(%zu with status != 0 excluded) from %zu shard files",
             synthetic ? "SYNTHETIC DATA (dustrim-synth-shards, not simulated): " : "",
             h5io_version(), h5io_git(), hash, nrows, sum.excluded, np);
    int wrote_outcomes = st == ERR_OK;
    /* The tables are written into a fresh folder beside their own and moved
     * in only when every output is written: a failure leaves none of them
     * half-renewed (issue 16). */
    char tstage[H5IO_PATH_MAX + 16] = "";
    if (st == ERR_OK) {
        snprintf(tstage, sizeof tstage, "%s.tmp-XXXXXX", tables);
        if (mkdtemp(tstage) == NULL) {
            st = err_set(&e, ofile_errno_status(errno), "%s: cannot create a folder beside it: %s",
                         tables, strerror(errno));
            tstage[0] = '\0';
        }
    }
    if (st == ERR_OK) st = stats_write_tables(&p, all, nrows, tstage, label, &e);
    if (st == ERR_OK) st = stats_write_summary(&p, &sum, &rep, synthetic, summary, &e);
    /* The paper's claims, tested: tables/claims.dat (staged with the other
     * tables) and their macros. */
    claims_row claims[CLAIMS_MAX];
    claims_out co = {claims, claims_nrows(), NULL, NULL, p.claims_sens_min_n};
    sensitivity_cell *cells = NULL;
    const char **cname = NULL, **cdoc = NULL;
    char (*cword)[32] = NULL;
    const char **cptr = NULL;
    if (st == ERR_OK) st = claims_evaluate(&p, all, nrows, claims, &e);
    if (st == ERR_OK && sens_path) {
        /* Model sensitivity (issue 13): the survival of every claims row
         * under each variant, as claims.dat's columns 28.. (the runs were
         * read with the shards, before anything was written). */
        size_t nc = co.n * sens.nvar;
        if (st == ERR_OK) {
            cells = calloc(nc + 1, sizeof *cells);
            cname = calloc(sens.nvar + 1, sizeof *cname);
            cdoc = calloc(sens.nvar + 1, sizeof *cdoc);
            cword = calloc(nc + 1, sizeof *cword);
            cptr = calloc(nc + 1, sizeof *cptr);
            if (!cells || !cname || !cdoc || !cword || !cptr)
                st = err_set(&e, ERR_RUNTIME, "out of memory for the sensitivity");
        }
        if (st == ERR_OK) st = sensitivity_evaluate(&p, claims, co.n, &sens, cells, &e);
        if (st == ERR_OK) {
            co.sens = &sens;
            co.cells = cells;
            for (size_t v = 0; v < sens.nvar; v++) {
                cname[v] = sens.name[v];
                cdoc[v] = "survival under this variant (holds, flips:<verdict>, unsure:<verdict>, "
                          "unmeasured; "
                          "docs/analysis.md, \"Model sensitivity\")";
            }
            for (size_t i = 0; i < nc; i++)
                cptr[i] = sensitivity_word(&cells[i], cword[i], sizeof cword[i]);
        }
    }
    if (st == ERR_OK) {
        char cpath[H5IO_PATH_MAX + 32];
        claims_cols x = {sens.nvar, cname, cdoc, cptr, NULL};
        snprintf(cpath, sizeof cpath, "%s/claims.dat", tstage);
        st = claims_write_table_cols(claims, co.n, label, cpath, sens.nvar ? &x : NULL, &e);
        snprintf(cpath, sizeof cpath, "%s/claims-sensitivity.dat", tstage);
        if (st == ERR_OK)
            st = sensitivity_write_table(claims, co.n, &sens, cells, p.claims_sens_min_n, label,
                                         cpath, &e);
    }
    if (st == ERR_OK) st = stats_write_macros(&p, &sum, synthetic, claims_hook, &co, macros, &e);
    if (tstage[0]) st = move_tables(tstage, tables, st, &e);
    sensitivity_free(&sens);
    free(cells);
    free(cname);
    free(cdoc);
    free(cword);
    free(cptr);
    /* A later output failed: take back outcomes.h5, so that a stage that
     * failed does not leave its main output looking finished. */
    if (st != ERR_OK && wrote_outcomes) unlink(out);
    free(text);
    free(all);
    free(inlist);
    for (size_t k = 0; k < np; k++) free(paths[k]);
    free(paths);
    if (st) return cli_fail(PROG, &e);
    return 0;
}

int main(int argc, char **argv)
{
    const char **inputs = calloc((size_t)argc, sizeof *inputs);
    if (inputs == NULL) {
        fprintf(stderr, "%s: out of memory\n", PROG);
        return ERR_RUNTIME;
    }
    int st = stats_main(argc, argv, inputs);
    free(inputs);
    return st;
}
