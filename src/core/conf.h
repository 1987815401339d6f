/* conf: the one configuration format and its parser.
 *
 * Format (docs/config.md): UTF-8 text, one "key = value" per line, keys grouped
 * under "[section]" headers, "#" starts a comment, blank lines ignored.
 * Every program describes its keys once in a schema (type, unit, default,
 * allowed range, doc string, where the value lands in its parameter struct);
 * the parser fills the struct, applies defaults and validates every value, so
 * code downstream never re-checks parameters.
 *
 * Errors read "file:line: section.key: what is wrong" and carry ERR_INPUT.
 */
#ifndef DUSTRIM_CONF_H
#define DUSTRIM_CONF_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "err.h"

#define CONF_STR_MAX 256

typedef enum {
    CONF_REAL,  /* double */
    CONF_INT,   /* long */
    CONF_STR,   /* char[CONF_STR_MAX] */
    CONF_BOOL   /* int, 0 or 1; "true/false/yes/no/1/0" */
} conf_type;

typedef struct {
    const char *section;  /* "" for keys before any [section] */
    const char *key;
    conf_type type;
    const char *unit;     /* SI unit of the value as written, "1" if dimensionless, "" for text */
    const char *def;      /* default as text; NULL makes the key required */
    double min, max;      /* closed allowed range (REAL, INT) */
    const char *choices;  /* "a|b|c" allowed words for CONF_STR, or NULL for any text */
    size_t offset;        /* offsetof() the field in the parameter struct */
    const char *doc;      /* one sentence: what it is, where the number comes from */
} conf_key;

typedef struct {
    const char *name;     /* config file stem, e.g. "pile" for pile.conf */
    const char *doc;      /* which program reads it and what for */
    const conf_key *keys;
    size_t nkeys;
} conf_schema;

/* Load path into target (a struct laid out as the schema's offsets say).
 * Unknown key, duplicate key, malformed value, value out of range, unknown
 * section, missing required key: ERR_INPUT with "path:line: key: ...". */
int conf_load(const conf_schema *s, const char *path, void *target, err_t *e);

/* Fill target with the defaults only (every key must have one). */
int conf_defaults(const conf_schema *s, void *target, err_t *e);

/* Apply one "key=value" override (key as "section.key", or the bare key when
 * it is unique in the schema); validated exactly like a file line. */
int conf_set(const conf_schema *s, void *target, const char *assignment, err_t *e);

/* 64-bit FNV-1a hash of the canonical text of the resolved values (independent
 * of comments, order and spacing in the file) and the same as 16 hex digits. */
uint64_t conf_hash(const conf_schema *s, const void *target);
void conf_hash_hex(const conf_schema *s, const void *target, char out[17]);

/* FNV-1a 64 (the hash behind every configuration hash): continue hash h
 * over n bytes; start from CONF_HASH_BASIS.  conf_hash_text_hex hashes a
 * text from the basis and writes 16 hex digits. */
#define CONF_HASH_BASIS 1469598103934665603ULL /* FNV-1a 64 offset basis */
uint64_t conf_hash_bytes(uint64_t h, const void *p, size_t n);
void conf_hash_text_hex(const char *text, char out[17]);

/* Canonical text of the resolved configuration, loadable again. The caller
 * frees the returned string; NULL on allocation failure. */
char *conf_canonical(const conf_schema *s, const void *target);

/* A comma list in a text value (e.g. grow's run.alphas, forest's grid
 * lists): ERR_INPUT "NAME: 'TEXT': empty entry in the comma list" when an
 * entry is empty or blank ("1,,2", "1,", ",1", ""), so that no entry is
 * silently dropped (name NULL: no "NAME: ").  The entries are the caller's to parse. */
int conf_list_check(const char *text, const char *name, err_t *e);

/* Markdown table of the schema for docs/config.md. */
void conf_doc_markdown(const conf_schema *s, FILE *out);

/* Look a key up; NULL if absent. Accepts "section.key" or a unique bare key. */
const conf_key *conf_find(const conf_schema *s, const char *name);

/* Parse the text value of a list key: finite reals separated by blanks, at
 * most max of them, into out[0..*n).  what names the key in messages
 * ("file: section.key"). */
int conf_parse_reals(const char *what, const char *text, double *out, size_t max, size_t *n,
                     err_t *e);
/* The installed data directory (materials, run configs, docs): $DUSTRIM_DATA
 * when set, else EXE/../share/dustrim when it exists (an installed program
 * finds its own, wherever PREFIX was), else the compiled-in default
 * /usr/local/share/dustrim. */
const char *conf_datadir(void);

/* The folder of the running executable (/proc/self/exe); 0 on success. */
int conf_exe_dir(char *buf, size_t n);

/* Resolve a file a configuration names (model.material): an absolute path as
 * it is; a relative one against the directory of the config file that named
 * it (config_path; NULL or "" for the command line: the current directory),
 * then against conf_datadir().  out receives the first that exists (or the
 * first candidate when none does, so the open names it); ERR_INPUT when a
 * path does not fit. */
int conf_resolve_path(const char *config_path, const char *value, char *out, size_t n, err_t *e);

#endif
