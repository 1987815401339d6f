#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include "conf.h"

#define CONF_LINE_MAX 1024

static char *conf_trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
    return s;
}

const conf_key *conf_find(const conf_schema *s, const char *name)
{
    const char *dot = strrchr(name, '.');
    const conf_key *hit = NULL;
    int nhit = 0;
    for (size_t i = 0; i < s->nkeys; i++) {
        const conf_key *k = &s->keys[i];
        if (dot) {
            size_t sl = (size_t)(dot - name);
            if (strlen(k->section) == sl && strncmp(k->section, name, sl) == 0 &&
                strcmp(k->key, dot + 1) == 0)
                return k;
        } else if (strcmp(k->key, name) == 0) {
            hit = k;
            nhit++;
        }
    }
    return nhit == 1 ? hit : NULL;
}

static const conf_key *conf_find_in(const conf_schema *s, const char *section, const char *key)
{
    for (size_t i = 0; i < s->nkeys; i++)
        if (strcmp(s->keys[i].section, section) == 0 && strcmp(s->keys[i].key, key) == 0)
            return &s->keys[i];
    return NULL;
}

static int conf_choice_ok(const char *choices, const char *v)
{
    size_t vl = strlen(v);
    const char *p = choices;
    while (*p) {
        const char *bar = strchr(p, '|');
        size_t l = bar ? (size_t)(bar - p) : strlen(p);
        if (l == vl && strncmp(p, v, l) == 0) return 1;
        if (!bar) break;
        p = bar + 1;
    }
    return 0;
}

static void conf_name(const conf_key *k, char *buf, size_t n)
{
    if (k->section[0]) snprintf(buf, n, "%s.%s", k->section, k->key);
    else snprintf(buf, n, "%s", k->key);
}

/* Numbers are decimal only (docs/config.md, "Format"): a hexadecimal
 * "0x64" would be 100 to strtod and 0 followed by junk to strtol, so it is
 * refused by name; leading zeros are decimal ("010" is ten, never octal). */
static int conf_is_hex(const char *v)
{
    if (*v == '+' || *v == '-') v++;
    return v[0] == '0' && (v[1] == 'x' || v[1] == 'X');
}

int conf_list_check(const char *text, const char *name, err_t *e)
{
    const char *p = text;
    while (1) {
        const char *q = p;
        while (*q == ' ' || *q == '\t') q++;
        if (*q == ',' || *q == '\0')
            return err_set(e, ERR_INPUT, "%s%s'%s': empty entry in the comma list",
                           name ? name : "", name ? ": " : "", text);
        p = strchr(p, ',');
        if (p == NULL) return ERR_OK;
        p++;
    }
}

/* Parse text v into the field for k; where names the place for messages. */
static int conf_store(const conf_key *k, const char *v, void *target, const char *where, err_t *e)
{
    char name[128];
    conf_name(k, name, sizeof name);
    char *field = (char *)target + k->offset;
    if (v[0] == '\0')
        return err_set(e, ERR_INPUT, "%s: %s: empty value", where, name);
    if ((k->type == CONF_REAL || k->type == CONF_INT) && conf_is_hex(v))
        return err_set(e, ERR_INPUT, "%s: %s: '%s': numbers are decimal (no hexadecimal)", where,
                       name, v);
    switch (k->type) {
    case CONF_REAL: {
        char *end;
        errno = 0;
        double x = strtod(v, &end);
        if (end == v || *end != '\0' || errno == ERANGE || !isfinite(x))
            return err_set(e, ERR_INPUT, "%s: %s: '%s' is not a finite number", where, name, v);
        if (x < k->min || x > k->max)
            return err_set(e, ERR_INPUT, "%s: %s: %s is outside the allowed range [%g, %g] %s",
                           where, name, v, k->min, k->max, k->unit);
        memcpy(field, &x, sizeof x);
        return ERR_OK;
    }
    case CONF_INT: {
        char *end;
        errno = 0;
        long x = strtol(v, &end, 10);
        if (end == v || *end != '\0' || errno == ERANGE)
            return err_set(e, ERR_INPUT, "%s: %s: '%s' is not an integer", where, name, v);
        if ((double)x < k->min || (double)x > k->max)
            return err_set(e, ERR_INPUT, "%s: %s: %s is outside the allowed range [%.0f, %.0f]",
                           where, name, v, k->min, k->max);
        memcpy(field, &x, sizeof x);
        return ERR_OK;
    }
    case CONF_BOOL: {
        int x;
        if (!strcmp(v, "true") || !strcmp(v, "yes") || !strcmp(v, "1")) x = 1;
        else if (!strcmp(v, "false") || !strcmp(v, "no") || !strcmp(v, "0")) x = 0;
        else return err_set(e, ERR_INPUT, "%s: %s: '%s' is not true/false", where, name, v);
        memcpy(field, &x, sizeof x);
        return ERR_OK;
    }
    case CONF_STR:
        if (strlen(v) >= CONF_STR_MAX)
            return err_set(e, ERR_INPUT, "%s: %s: value longer than %d characters", where, name,
                           CONF_STR_MAX - 1);
        if (k->choices && !conf_choice_ok(k->choices, v))
            return err_set(e, ERR_INPUT, "%s: %s: '%s' is not one of %s", where, name, v,
                           k->choices);
        memcpy(field, v, strlen(v) + 1);
        return ERR_OK;
    }
    return err_set(e, ERR_RUNTIME, "%s: %s: unknown key type", where, name);
}

int conf_defaults(const conf_schema *s, void *target, err_t *e)
{
    for (size_t i = 0; i < s->nkeys; i++) {
        const conf_key *k = &s->keys[i];
        if (k->def == NULL) {
            char name[128];
            conf_name(k, name, sizeof name);
            return err_set(e, ERR_INPUT, "%s: %s: required key has no default", s->name, name);
        }
        ERR_TRY(conf_store(k, k->def, target, "default", e));
    }
    return ERR_OK;
}

/* Why a line is not text, or "" (issue 16: binary garbage was echoed raw
 * and a NUL byte was reported as a long line). */
static const char *conf_not_text(const char *line, size_t n, size_t *col)
{
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)line[i];
        *col = i + 1;
        if (c == '\0') return "a NUL byte";
        if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
            return "a control character";
    }
    return "";
}

/* Cut a line at its comment: the first '#' outside double quotes.  A value
 * that holds '#' (a colour "#c9b48f") is written in double quotes; inside
 * them \" is a quote and \\ a backslash (docs/config.md). */
static int conf_cut_comment(char *line)
{
    int quoted = 0;
    for (char *p = line; *p; p++) {
        if (quoted && *p == '\\' && p[1]) p++;
        else if (*p == '"') quoted = !quoted;
        else if (*p == '#' && !quoted) {
            *p = '\0';
            return 1;
        }
    }
    return 0;
}

/* A value in double quotes: strip them and resolve the escapes in place. */
static int conf_unquote(char *val, const char *where, const char *name, err_t *e)
{
    if (*val != '"') return ERR_OK;
    char *out = val;
    for (const char *p = val + 1;; p++) {
        if (*p == '\0')
            return err_set(e, ERR_INPUT, "%s: %s: unterminated quote in the value", where, name);
        if (*p == '\\' && (p[1] == '"' || p[1] == '\\')) {
            *out++ = *++p;
        } else if (*p == '"') {
            if (p[1] != '\0')
                return err_set(e, ERR_INPUT, "%s: %s: text after the closing quote ('%s')", where,
                               name, p + 1);
            break;
        } else {
            *out++ = *p;
        }
    }
    *out = '\0';
    return ERR_OK;
}

int conf_load(const conf_schema *s, const char *path, void *target, err_t *e)
{
    struct stat sb;
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode))
        return err_set(e, ERR_INPUT, "%s: is a folder, not a config file", path);
    FILE *f = fopen(path, "r");
    if (f == NULL)
        return err_set(e, ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    int *seen = err_malloc(e, s->nkeys, sizeof *seen, "config bookkeeping");
    if (seen == NULL) {
        fclose(f);
        return e->code;
    }
    char section[128] = "";
    char *buf = NULL;
    size_t cap = 0;
    ssize_t got;
    int lineno = 0, st = ERR_OK;
    while ((got = getline(&buf, &cap, f)) != -1) {
        lineno++;
        char where[600];
        snprintf(where, sizeof where, "%s:%d", path, lineno);
        char *line = buf;
        size_t n = (size_t)got;
        /* A UTF-8 byte-order mark (some editors write one) is not part of the text. */
        if (lineno == 1 && n >= 3 && memcmp(line, "\xEF\xBB\xBF", 3) == 0) line += 3, n -= 3;
        size_t col = 0;
        const char *why = conf_not_text(line, n, &col);
        if (*why) {
            st = err_set(e, ERR_INPUT, "%s: %s (byte 0x%02x) at column %zu: not a text file?",
                         where, why, (unsigned)(unsigned char)line[col - 1], col);
            goto done;
        }
        if (n > CONF_LINE_MAX - 2) {
            st = err_set(e, ERR_INPUT, "%s: line longer than %d characters", where,
                         CONF_LINE_MAX - 2);
            goto done;
        }
        int cut = conf_cut_comment(line);
        char *t = conf_trim(line);
        if (*t == '\0') continue;
        if (*t == '[') {
            char *close = strchr(t, ']');
            if (close == NULL || close[1] != '\0') {
                st = err_set(e, ERR_INPUT, "%s: malformed section header '%s'", where, t);
                goto done;
            }
            *close = '\0';
            char *name = conf_trim(t + 1);
            int known = 0;
            for (size_t i = 0; i < s->nkeys; i++)
                if (strcmp(s->keys[i].section, name) == 0) known = 1;
            if (!known || strlen(name) >= sizeof section) {
                st = err_set(e, ERR_INPUT, "%s: [%s]: unknown section", where, name);
                goto done;
            }
            strcpy(section, name);
            continue;
        }
        char *eq = strchr(t, '=');
        if (eq == NULL) {
            st = err_set(e, ERR_INPUT, "%s: '%s': expected 'key = value'", where, t);
            goto done;
        }
        *eq = '\0';
        char *key = conf_trim(t), *val = conf_trim(eq + 1);
        const conf_key *k = conf_find_in(s, section, key);
        char kname[300];
        snprintf(kname, sizeof kname, "%s%s%s", section, section[0] ? "." : "", key);
        if (k != NULL && *val == '\0' && cut) {
            st = err_set(e, ERR_INPUT, "%s: %s: empty value ('#' starts a comment; a value that "
                                       "holds '#' goes in double quotes: %s = \"#c9b48f\")",
                         where, kname, key);
            goto done;
        }
        if (k != NULL) ERR_TRY_GOTO(st, conf_unquote(val, where, kname, e), done);
        if (k == NULL) {
            st = err_set(e, ERR_INPUT, "%s: %s%s%s: unknown key", where, section,
                         section[0] ? "." : "", key);
            goto done;
        }
        size_t idx = (size_t)(k - s->keys);
        if (seen[idx]) {
            st = err_set(e, ERR_INPUT, "%s: %s%s%s: duplicate key (first set on line %d)", where,
                         section, section[0] ? "." : "", key, seen[idx]);
            goto done;
        }
        seen[idx] = lineno;
        ERR_TRY_GOTO(st, conf_store(k, val, target, where, e), done);
    }
    if (ferror(f)) {
        st = err_set(e, ERR_INPUT, "%s: read error", path);
        goto done;
    }
    for (size_t i = 0; i < s->nkeys; i++) {
        if (seen[i]) continue;
        const conf_key *k = &s->keys[i];
        char where[600];
        snprintf(where, sizeof where, "%s:%d", path, lineno);
        if (k->def == NULL) {
            char name[128];
            conf_name(k, name, sizeof name);
            st = err_set(e, ERR_INPUT, "%s: %s: missing required key", where, name);
            goto done;
        }
        ERR_TRY_GOTO(st, conf_store(k, k->def, target, where, e), done);
    }
done:
    free(buf);
    free(seen);
    fclose(f);
    return st;
}

int conf_set(const conf_schema *s, void *target, const char *assignment, err_t *e)
{
    char buf[CONF_LINE_MAX];
    if (strlen(assignment) >= sizeof buf)
        return err_set(e, ERR_INPUT, "--set: assignment too long");
    strcpy(buf, assignment);
    char *eq = strchr(buf, '=');
    if (eq == NULL)
        return err_set(e, ERR_INPUT, "--set %s: expected key=value", assignment);
    *eq = '\0';
    char *key = conf_trim(buf), *val = conf_trim(eq + 1);
    const conf_key *k = conf_find(s, key);
    if (k == NULL)
        return err_set(e, ERR_INPUT, "--set: %s: unknown or ambiguous key in %s.conf", key,
                       s->name);
    return conf_store(k, val, target, "--set", e);
}

/* Canonical rendering of one value: %.17g for reals keeps every bit. */
static int conf_render(const conf_key *k, const void *target, char *buf, size_t n)
{
    const char *field = (const char *)target + k->offset;
    switch (k->type) {
    case CONF_REAL: {
        double x;
        memcpy(&x, field, sizeof x);
        return snprintf(buf, n, "%.17g", x);
    }
    case CONF_INT: {
        long x;
        memcpy(&x, field, sizeof x);
        return snprintf(buf, n, "%ld", x);
    }
    case CONF_BOOL: {
        int x;
        memcpy(&x, field, sizeof x);
        return snprintf(buf, n, "%s", x ? "true" : "false");
    }
    case CONF_STR:
        return snprintf(buf, n, "%s", field);
    }
    return snprintf(buf, n, "?");
}

char *conf_canonical(const conf_schema *s, const void *target)
{
    size_t cap = 256 + s->nkeys * (CONF_STR_MAX + 160), len = 0;
    char *out = malloc(cap);
    if (out == NULL) return NULL;
    out[0] = '\0';
    const char *cur = NULL;
    for (size_t i = 0; i < s->nkeys; i++) {
        const conf_key *k = &s->keys[i];
        if (cur == NULL || strcmp(cur, k->section) != 0) {
            if (k->section[0]) len += (size_t)snprintf(out + len, cap - len, "[%s]\n", k->section);
            cur = k->section;
        }
        char v[CONF_STR_MAX + 32], q[2 * CONF_STR_MAX + 40];
        conf_render(k, target, v, sizeof v);
        /* Text holding '#' or '"' (or edge blanks) is written quoted, so
         * that the canonical text loads back (conf_cut_comment). */
        size_t vl = strlen(v);
        if (k->type == CONF_STR && (strpbrk(v, "#\"\\") ||
                                    (vl && (isspace((unsigned char)v[0]) ||
                                            isspace((unsigned char)v[vl - 1]))))) {
            size_t j = 0;
            q[j++] = '"';
            for (size_t c = 0; c < vl; c++) {
                if (v[c] == '"' || v[c] == '\\') q[j++] = '\\';
                q[j++] = v[c];
            }
            q[j++] = '"';
            q[j] = '\0';
        } else {
            snprintf(q, sizeof q, "%s", v);
        }
        len += (size_t)snprintf(out + len, cap - len, "%s = %s\n", k->key, q);
    }
    return out;
}

uint64_t conf_hash_bytes(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) {
        h ^= b[i];
        h *= 1099511628211ULL; /* FNV-1a 64 prime */
    }
    return h;
}

void conf_hash_text_hex(const char *text, char out[17])
{
    snprintf(out, 17, "%016llx",
             (unsigned long long)conf_hash_bytes(CONF_HASH_BASIS, text, strlen(text)));
}

uint64_t conf_hash(const conf_schema *s, const void *target)
{
    uint64_t h = CONF_HASH_BASIS;
    for (size_t i = 0; i < s->nkeys; i++) {
        const conf_key *k = &s->keys[i];
        char v[CONF_STR_MAX + 32], line[CONF_STR_MAX + 320];
        conf_render(k, target, v, sizeof v);
        int n = snprintf(line, sizeof line, "%s.%s=%s\n", k->section, k->key, v);
        h = conf_hash_bytes(h, line, (size_t)n);
    }
    return h;
}

void conf_hash_hex(const conf_schema *s, const void *target, char out[17])
{
    snprintf(out, 17, "%016llx", (unsigned long long)conf_hash(s, target));
}

static const char *conf_type_name(conf_type t)
{
    switch (t) {
    case CONF_REAL: return "real";
    case CONF_INT: return "integer";
    case CONF_STR: return "text";
    case CONF_BOOL: return "boolean";
    }
    return "?";
}

void conf_doc_markdown(const conf_schema *s, FILE *out)
{
    fprintf(out, "## `%s.conf`\n\n%s\n\n", s->name, s->doc);
    fprintf(out, "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n");
    for (size_t i = 0; i < s->nkeys; i++) {
        const conf_key *k = &s->keys[i];
        char name[128], allowed[CONF_STR_MAX + 64];
        conf_name(k, name, sizeof name);
        if (k->type == CONF_REAL) snprintf(allowed, sizeof allowed, "%g … %g", k->min, k->max);
        else if (k->type == CONF_INT) snprintf(allowed, sizeof allowed, "%.0f … %.0f", k->min, k->max);
        else if (k->type == CONF_BOOL) snprintf(allowed, sizeof allowed, "true, false");
        else if (k->choices) {
            snprintf(allowed, sizeof allowed, "%s", k->choices);
            for (char *p = allowed; *p; p++)
                if (*p == '|') *p = ',';
        } else snprintf(allowed, sizeof allowed, "any text");
        fprintf(out, "| `%s` | %s | %s | %s | %s | %s |\n", name, conf_type_name(k->type),
                k->unit[0] ? k->unit : "–", k->def ? k->def : "**required**", allowed, k->doc);
    }
    fprintf(out, "\n");
}

int conf_parse_reals(const char *what, const char *text, double *out, size_t max, size_t *n,
                     err_t *e)
{
    *n = 0;
    const char *p = text;
    for (;;) {
        while (*p && isspace((unsigned char)*p)) p++;
        if (!*p) break;
        char *end;
        double v = strtod(p, &end);
        if (end == p || (*end && !isspace((unsigned char)*end)) || !isfinite(v))
            return err_set(e, ERR_INPUT, "%s: '%s' is not a list of numbers", what, text);
        if (*n >= max) return err_set(e, ERR_INPUT, "%s: more than %zu numbers", what, max);
        out[(*n)++] = v;
        p = end;
    }
    return ERR_OK;
}

#ifndef DUSTRIM_DATADIR
#define DUSTRIM_DATADIR "/usr/local/share/dustrim"
#endif

int conf_exe_dir(char *buf, size_t n)
{
    ssize_t len = readlink("/proc/self/exe", buf, n - 1);
    if (len <= 0 || (size_t)len >= n - 1) return -1;
    buf[len] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash) return -1;
    *slash = '\0';
    return 0;
}

const char *conf_datadir(void)
{
    const char *d = getenv("DUSTRIM_DATA");
    if (d && *d) return d;
    /* the installed tree beside the executable: cached in the environment so
     * that the returned text lives as long as the process */
    char dir[4096], cand[4200];
    if (conf_exe_dir(dir, sizeof dir) == 0) {
        snprintf(cand, sizeof cand, "%s/../share/dustrim", dir);
        if (access(cand, F_OK) == 0) {
            char *real = realpath(cand, NULL);
            if (real && setenv("DUSTRIM_DATA", real, 1) == 0) {
                free(real);
                return getenv("DUSTRIM_DATA");
            }
            free(real);
        }
    }
    return DUSTRIM_DATADIR;
}

int conf_resolve_path(const char *config_path, const char *value, char *out, size_t n, err_t *e)
{
    if (value[0] == '/' || value[0] == '\0') {
        if (snprintf(out, n, "%s", value) >= (int)n)
            return err_set(e, ERR_INPUT, "%s: path too long", value);
        return ERR_OK;
    }
    char first[4096];
    int len = 0;
    const char *slash = config_path ? strrchr(config_path, '/') : NULL;
    if (slash)
        len = snprintf(first, sizeof first, "%.*s/%s", (int)(slash - config_path), config_path,
                       value);
    else
        len = snprintf(first, sizeof first, "%s", value);
    if (len >= (int)sizeof first || len >= (int)n)
        return err_set(e, ERR_INPUT, "%s: path too long", value);
    char second[4096];
    int len2 = snprintf(second, sizeof second, "%s/%s", conf_datadir(), value);
    const char *pick = first;
    if (access(first, F_OK) != 0 && len2 < (int)sizeof second && len2 < (int)n &&
        access(second, F_OK) == 0)
        pick = second;
    snprintf(out, n, "%s", pick);
    return ERR_OK;
}
