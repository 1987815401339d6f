#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <GL/osmesa.h>
#include <gsl/gsl_version.h>
#include <hdf5.h>
#include <png.h>

#include "cli.h"
#include "conf.h"
#include "h5io.h"

int cli_add_set(cli_sets *s, const char *assignment, err_t *e)
{
    if (s->nsets >= CLI_MAX_SETS)
        return err_set(e, ERR_INPUT, "--set: more than %d overrides", CLI_MAX_SETS);
    s->sets[s->nsets++] = assignment;
    return ERR_OK;
}

int cli_config(const conf_schema *schema, const char *path, const cli_sets *sets, void *target,
               err_t *e)
{
    if (path) ERR_TRY(conf_load(schema, path, target, e));
    else ERR_TRY(conf_defaults(schema, target, e));
    for (int i = 0; sets && i < sets->nsets; i++) ERR_TRY(conf_set(schema, target, sets->sets[i], e));
    return ERR_OK;
}

int cli_fail(const char *program, const err_t *e)
{
    fprintf(stderr, "%s: %s\n", program, e->msg[0] ? e->msg : "failed");
    return e->code ? e->code : ERR_RUNTIME;
}

void cli_notice(void *program, const char *line)
{
    fprintf(stderr, "%s: %s\n", (const char *)program, line);
}

int cli_long(const char *opt, const char *v, long min, long max, long *out, err_t *e)
{
    char *end;
    errno = 0;
    long x = strtol(v, &end, 10);
    if (end == v || *end || errno == ERANGE || x < min || x > max)
        return err_set(e, ERR_INPUT, "%s: '%s' is not an integer in [%ld, %ld]", opt, v, min, max);
    *out = x;
    return ERR_OK;
}

int cli_real(const char *opt, const char *v, double *out, err_t *e)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v || *end || errno == ERANGE || !isfinite(x))
        return err_set(e, ERR_INPUT, "%s: '%s' is not a finite number", opt, v);
    *out = x;
    return ERR_OK;
}

static const cli_opt *cli_find(const cli_opt *opts, const char *name)
{
    for (const cli_opt *o = opts; o->name; o++)
        if (!strcmp(o->name, name)) return o;
    return NULL;
}

/* Store one value option's value. */
static int cli_store(const cli_opt *o, const char *v, err_t *e)
{
    switch (o->kind) {
    case CLI_STR: *(const char **)o->target = v; return ERR_OK;
    case CLI_LONG: return cli_long(o->name, v, o->min, o->max, (long *)o->target, e);
    case CLI_REAL: return cli_real(o->name, v, (double *)o->target, e);
    case CLI_SET: return cli_add_set((cli_sets *)o->target, v, e);
    case CLI_CALL: return o->call(o->target, v, e);
    case CLI_FLAG:
    case CLI_ACTION: break;
    }
    return err_set(e, ERR_RUNTIME, "%s: option kind %d takes no value", o->name, (int)o->kind);
}

int cli_parse(const cli_opt *opts, int argc, char **argv, cli_pos *pos, err_t *e)
{
    int nopts = 0;
    while (opts[nopts].name) nopts++;
    if (nopts > CLI_MAX_OPTS)
        return err_set(e, ERR_RUNTIME, "cli_parse: more than %d options in the table", CLI_MAX_OPTS);
    char given[CLI_MAX_OPTS] = {0};
    if (pos) pos->n = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int optlike = a[0] == '-' && a[1] != '\0';
        const cli_opt *o = optlike ? cli_find(opts, a) : NULL;
        if (!o) {
            int bounded = pos && pos->max > 0;
            if (bounded && (optlike || pos->n >= pos->max))
                return err_set(e, ERR_INPUT, "unknown or extra argument '%s' (see --help)", a);
            if (optlike || !pos) return err_set(e, ERR_INPUT, "%s: unknown option (see --help)", a);
            pos->args[pos->n++] = a;
            continue;
        }
        given[o - opts] = 1;
        if (o->seen) *o->seen = 1;
        if (o->kind == CLI_ACTION) {
            *(int *)o->target = (int)o->min;
            return ERR_OK;
        }
        if (o->kind == CLI_FLAG) {
            *(int *)o->target = 1;
            continue;
        }
        if (i + 1 >= argc) return err_set(e, ERR_INPUT, "%s: missing value (see --help)", a);
        ERR_TRY(cli_store(o, argv[++i], e));
    }
    for (int k = 0; k < nopts; k++) {
        const cli_opt *o = &opts[k];
        if (!o->required || given[k]) continue;
        if (o->required[0]) return err_set(e, ERR_INPUT, "%s", o->required);
        return err_set(e, ERR_INPUT, "%s is required (see --help)", o->name);
    }
    return ERR_OK;
}

void cli_usage(const cli_opt *opts, int width, FILE *f)
{
    for (const cli_opt *o = opts; o->name; o++) {
        if (!o->help) continue;
        const char *tab = strchr(o->help, '\t');
        const char *text = tab ? tab + 1 : o->help;
        int meta = tab ? (int)(tab - o->help) : 0;
        int n = meta ? fprintf(f, "  %s %.*s", o->name, meta, o->help) : fprintf(f, "  %s", o->name);
        fprintf(f, "%*s", n < width ? width - n : 1, "");
        for (const char *h = text; *h; h++) {
            fputc(*h, f);
            if (*h == '\n') fprintf(f, "%*s", width, "");
        }
        fputc('\n', f);
    }
}

void cli_git_recorded(char *buf, size_t n)
{
    snprintf(buf, n, "unknown");
    char dir[4096];
    if (conf_exe_dir(dir, sizeof dir) != 0) return;
    const char *rel[] = {"/../share/dustrim/git", "/../git-describe"};
    for (size_t k = 0; k < sizeof rel / sizeof rel[0]; k++) {
        char path[4200];
        snprintf(path, sizeof path, "%s%s", dir, rel[k]);
        FILE *f = fopen(path, "r");
        if (!f) continue;
        char line[256];
        if (fgets(line, sizeof line, f)) {
            line[strcspn(line, "\r\n")] = '\0';
            if (line[0]) snprintf(buf, n, "%s", line);
        }
        fclose(f);
        if (strcmp(buf, "unknown")) return;
    }
}

static void cli_version(const char *program)
{
    unsigned maj, min, rel;
    H5get_libversion(&maj, &min, &rel);
    printf("%s %s (git %s)\n", program, h5io_version(), h5io_git());
    printf("libraries: GSL %s, HDF5 %u.%u.%u, libpng %s, OSMesa %d.%d.%d", gsl_version, maj, min,
           rel, png_get_libpng_ver(NULL), OSMESA_MAJOR_VERSION, OSMESA_MINOR_VERSION,
           OSMESA_PATCH_VERSION);
#ifdef _OPENMP
    printf(", OpenMP %d", _OPENMP);
#endif
    printf("\ndata folder: %s\n", conf_datadir());
}

int cli_begin(const char *program, int *argc, char ***argv)
{
    const char *g = getenv("DUSTRIM_GIT");
    if (!g || !*g) {
        char rec[256];
        cli_git_recorded(rec, sizeof rec);
        setenv("DUSTRIM_GIT", rec, 1);
    }
    int n = *argc, extra = 0;
    char **av = *argv;
    for (int i = 1; i < n; i++) {
        if (!strcmp(av[i], "--version")) {
            cli_version(program);
            return 0;
        }
        const char *eq = strchr(av[i], '=');
        if (av[i][0] == '-' && av[i][1] == '-' && eq && eq > av[i] + 2) extra++;
    }
    if (!extra) return -1;
    char **out = malloc((size_t)(n + extra + 1) * sizeof *out);
    if (!out) {
        fprintf(stderr, "%s: out of memory for the arguments\n", program);
        return ERR_RUNTIME;
    }
    int m = 0;
    for (int i = 0; i < n; i++) {
        char *eq = i ? strchr(av[i], '=') : NULL;
        if (eq && av[i][0] == '-' && av[i][1] == '-' && eq > av[i] + 2) {
            size_t len = (size_t)(eq - av[i]);
            char *name = malloc(len + 1);
            if (!name) {
                free(out);
                fprintf(stderr, "%s: out of memory for the arguments\n", program);
                return ERR_RUNTIME;
            }
            memcpy(name, av[i], len);
            name[len] = '\0';
            out[m++] = name;
            out[m++] = eq + 1;
        } else {
            out[m++] = av[i];
        }
    }
    out[m] = NULL;
    *argc = m;
    *argv = out;
    return -1;
}
