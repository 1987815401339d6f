/* err: status codes and the error record every fallible function fills.
 *
 * Every function that can fail returns an int status (ERR_OK, ERR_RUNTIME,
 * ERR_INPUT) and, on failure, writes one line into the caller's err_t.  Only a
 * program's main() prints the message and exits; library code never does.
 * A notice (a resumed checkpoint, a rerun at a smaller timestep: news that is
 * no failure) goes through err_notice to the callback the program put in its
 * err_t (cli.h: CLI_ERR(PROG) prints "PROG: line" on stderr); an err_t
 * without one drops it.
 * Status codes double as process exit codes: 0 success, 1 runtime failure,
 * 2 bad input (README.md and docs/config.md; tests/test_docs.sh checks that
 * every exit status the docs claim is one of these).
 */
#ifndef DUSTRIM_ERR_H
#define DUSTRIM_ERR_H

#include <stddef.h>

enum { ERR_OK = 0, ERR_RUNTIME = 1, ERR_INPUT = 2 };

#define ERR_MSG_MAX 1024

/* Where notices go: CTX is the err_t's notice_ctx, LINE one line without
 * a newline or program name. */
typedef void (*err_notice_fn)(void *ctx, const char *line);

typedef struct {
    int code;               /* ERR_* of the first failure */
    char msg[ERR_MSG_MAX];  /* "file:line: key: what is wrong" style, no program name */
    err_notice_fn notice;   /* the notices' callback, NULL: dropped (err_clear keeps it) */
    void *notice_ctx;       /* its first argument */
} err_t;

/* Record a failure (only the first one is kept) and return its code. */
int err_set(err_t *e, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefix an existing message, e.g. with the file being read. */
int err_prefix(err_t *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* A notice: one line to e's callback, if it has one. */
void err_notice(const err_t *e, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Clear the record. */
void err_clear(err_t *e);

/* The one propagation macro.  ERR_TRY(call) returns the status of a failing
 * call from the enclosing function.  With a cleanup label, write
 * ERR_TRY_GOTO(st, call, label): it stores the status in st and jumps. */
#define ERR_TRY(call)                                   \
    do {                                                \
        int err_try_st_ = (call);                       \
        if (err_try_st_ != ERR_OK) return err_try_st_;  \
    } while (0)

#define ERR_TRY_GOTO(st, call, label)                   \
    do {                                                \
        (st) = (call);                                  \
        if ((st) != ERR_OK) goto label;                 \
    } while (0)

/* Allocate or fail with a runtime error naming what was being allocated. */
void *err_malloc(err_t *e, size_t n, size_t size, const char *what);

#endif
