#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "err.h"

int err_set(err_t *e, int code, const char *fmt, ...)
{
    if (e == NULL) return code;
    if (e->code != ERR_OK) return e->code;  /* keep the first failure */
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->msg, sizeof e->msg, fmt, ap);
    va_end(ap);
    e->code = code;
    return code;
}

int err_prefix(err_t *e, const char *fmt, ...)
{
    if (e == NULL) return ERR_RUNTIME;
    char head[ERR_MSG_MAX], old[ERR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(head, sizeof head, fmt, ap);
    va_end(ap);
    memcpy(old, e->msg, sizeof old);
    snprintf(e->msg, sizeof e->msg, "%s%s", head, old);
    return e->code;
}

void err_clear(err_t *e)
{
    e->code = ERR_OK;
    e->msg[0] = '\0';
}

void *err_malloc(err_t *e, size_t n, size_t size, const char *what)
{
    if (n == 0) n = 1;
    void *p = calloc(n, size);
    if (p == NULL)
        err_set(e, ERR_RUNTIME, "out of memory allocating %zu x %zu bytes for %s", n, size, what);
    return p;
}

void err_notice(const err_t *e, const char *fmt, ...)
{
    if (e == NULL || e->notice == NULL) return;
    char line[ERR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    e->notice(e->notice_ctx, line);
}
