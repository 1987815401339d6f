/* cli: the pieces every dustrim program's main() shares.
 * Options every program takes: --help, --version, --config FILE, --set
 * key=value (repeatable; overrides after the file), --config-doc (print the
 * markdown table of its keys), -o OUT; "--opt=value" is "--opt value".
 * Messages read "program: what is wrong". */
#ifndef DUSTRIM_CLI_H
#define DUSTRIM_CLI_H

#include <stdio.h>

#include "conf.h"
#include "err.h"

/* The first call of every program's main(), before any parsing:
 *  - "--version" anywhere prints "PROGRAM VERSION (git DESCRIPTION)" and the
 *    libraries' versions (GSL, HDF5, libpng, OSMesa, OpenMP) and returns 0;
 *  - every "--name=value" argument is split into "--name" "value" (argv is
 *    replaced by a new array when one is split; it lives until exit);
 *  - outside make, $DUSTRIM_GIT is set from the git description recorded at
 *    build or install time (cli_git_recorded), so provenance keeps it;
 * returns -1 to go on, or the exit status (1: out of memory). */
int cli_begin(const char *program, int *argc, char ***argv);

/* The git description recorded beside the executable: PREFIX/share/dustrim/git
 * for an installed program, build/git-describe in the build tree (written by
 * make, never a prerequisite, so a commit reruns nothing); "unknown" when
 * neither exists.  buf gets the text. */
void cli_git_recorded(char *buf, size_t n);

#define CLI_MAX_SETS 64
#define CLI_MAX_OPTS 64  /* rows in one option table (a fixed array marks those given) */

typedef struct {
    const char *sets[CLI_MAX_SETS];  /* --set assignments in order */
    int nsets;
} cli_sets;

/* Remember one --set (ERR_INPUT past CLI_MAX_SETS). */
int cli_add_set(cli_sets *s, const char *assignment, err_t *e);

/* Load path (or the schema's defaults when path is NULL), then apply the
 * --set overrides in order. */
int cli_config(const conf_schema *schema, const char *path, const cli_sets *sets, void *target,
               err_t *e);

/* Print "program: message" to stderr and return the status as exit code. */
int cli_fail(const char *program, const err_t *e);

/* The notices' printer of a program (err.h, err_notice): "PROGRAM: line" on
 * stderr, PROGRAM the context.  CLI_ERR(PROG) is a program's err_t with it. */
void cli_notice(void *program, const char *line);
#define CLI_ERR(program) {.notice = cli_notice, .notice_ctx = (void *)(program)}

/* Parse a non-negative integer / a finite real option value. */
int cli_long(const char *opt, const char *v, long min, long max, long *out, err_t *e);
int cli_real(const char *opt, const char *v, double *out, err_t *e);

/* The table-driven option parser of the programs' main().
 *
 * A program lists its options in a table of cli_opt rows ending with a row
 * whose name is NULL, and calls cli_parse once.  Arguments are read in order;
 * a value option takes the next argument whatever it looks like.  Messages:
 *   "NAME: missing value (see --help)"      a value option is the last argument
 *   "NAME: unknown option (see --help)"     no row of that name
 *   "unknown or extra argument 'ARG' (see --help)"
 *                                            the same, or one positional argument
 *                                            too many, for a program that takes
 *                                            a fixed number of them
 *   the row's `required` text (or "NAME is required (see --help)")
 *                                            a required option is absent
 * and those of cli_long, cli_real and cli_add_set; all are ERR_INPUT (a table
 * of more than CLI_MAX_OPTS rows is ERR_RUNTIME).  An argument that starts
 * with '-' (other than "-" alone) is an option.  A CLI_ACTION row ends the
 * parse at once: later arguments and the required check are skipped. */
typedef enum {
    CLI_FLAG,   /* no value: *(int *)target = 1 */
    CLI_STR,    /* *(const char **)target = the value (points into argv) */
    CLI_LONG,   /* *(long *)target = the value, an integer in [min, max] */
    CLI_REAL,   /* *(double *)target = the value, a finite number */
    CLI_SET,    /* cli_add_set((cli_sets *)target, value): --set key=value */
    CLI_CALL,   /* call(target, value, e): the program's own use of the value */
    CLI_ACTION  /* no value: *(int *)target = (int)min and parsing stops here
                 * (--help, --config-doc: the program acts on the code) */
} cli_kind;

typedef struct {
    const char *name;      /* "--outcomes", "-o"; NULL ends the table */
    cli_kind kind;
    void *target;          /* what the value is stored into (see cli_kind) */
    const char *help;      /* for cli_usage: "PLACEHOLDER\twhat it is" (the part before
                            * the tab follows the name); NULL: not listed */
    long min, max;         /* CLI_LONG: the allowed range; CLI_ACTION: min is the code */
    int *seen;             /* set to 1 when the option is given; may be NULL */
    const char *required;  /* NULL: optional; else the message when absent,
                            * CLI_REQUIRED for the standard one */
    int (*call)(void *target, const char *value, err_t *e); /* CLI_CALL */
} cli_opt;

/* The standard "NAME is required (see --help)" message. */
#define CLI_REQUIRED ""

/* Positional arguments: NULL in cli_parse when a program takes none. */
typedef struct {
    const char **args;  /* filled in order */
    int max;            /* how many args holds; 0: unbounded (args has argc slots) */
    int n;              /* out: how many were given */
} cli_pos;

/* Parse argv[1 .. argc-1] against opts (see above).  Targets of options that
 * are absent are left as they are.  ERR_OK or ERR_INPUT. */
int cli_parse(const cli_opt *opts, int argc, char **argv, cli_pos *pos, err_t *e);

/* Print "  NAME PLACEHOLDER" padded to `width` columns (at least one space),
 * then the rest of the help, for every row that has help, in table order; a
 * newline in the help continues it on a new line at column `width`. */
void cli_usage(const cli_opt *opts, int width, FILE *f);

/* The codes programs give their --help and --config-doc rows (CLI_ACTION). */
enum { CLI_RUN = 0, CLI_HELP = 1, CLI_DOC = 2 };

/* The rows most programs share: --help, --config-doc (into the int *action),
 * --config FILE (into the const char **config), --set key=value (cli_sets *). */
#define CLI_COMMON_ROWS(action, config, sets)                       \
    {"--help", CLI_ACTION, .target = (action), .min = CLI_HELP},    \
    {"--config-doc", CLI_ACTION, .target = (action), .min = CLI_DOC}, \
    {"--config", CLI_STR, .target = (config)},                      \
    {"--set", CLI_SET, .target = (sets)}

/* The row that ends a table. */
#define CLI_END {NULL, CLI_FLAG, .target = NULL}

#endif
