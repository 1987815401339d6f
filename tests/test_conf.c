/* Config parser: values, defaults, overrides, hashing, and every error path. */
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "conf.h"

typedef struct {
    double speed;        /* m/s */
    long count;          /* 1 */
    char law[CONF_STR_MAX];
    int frozen;
    double radius;       /* m */
    char colour[CONF_STR_MAX];
} demo_conf;

static const conf_key demo_keys[] = {
    {"", "count", CONF_INT, "1", NULL, 1, 1000, NULL, offsetof(demo_conf, count), "items"},
    {"run", "speed", CONF_REAL, "m/s", "1.5", 0.01, 100, NULL, offsetof(demo_conf, speed), "speed"},
    {"run", "law", CONF_STR, "", "paper", 0, 0, "paper|hertz", offsetof(demo_conf, law), "law"},
    {"run", "frozen", CONF_BOOL, "", "false", 0, 1, NULL, offsetof(demo_conf, frozen), "freeze"},
    {"geom", "radius", CONF_REAL, "m", "5e-5", 1e-7, 1e-3, NULL, offsetof(demo_conf, radius), "r"},
    {"geom", "colour", CONF_STR, "", "\"#ffffff\"", 0, 0, NULL, offsetof(demo_conf, colour), "c"},
};
static const conf_schema demo = {"demo", "A demo schema.", demo_keys,
                                 sizeof demo_keys / sizeof demo_keys[0]};

static const char *write_tmp(const char *text)
{
    static char path[64];
    strcpy(path, "/tmp/dustrim-test-conf-XXXXXX");
    int fd = mkstemp(path);
    FILE *f = fdopen(fd, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

/* Load text; return the status and copy the message. */
static int load(const char *text, demo_conf *c, char *msg)
{
    const char *p = write_tmp(text);
    err_t e = {0};
    int st = conf_load(&demo, p, c, &e);
    strcpy(msg, e.msg);
    unlink(p);
    return st;
}

int main(void)
{
    demo_conf c;
    char msg[ERR_MSG_MAX];
    int st = load("count = 7  # comment\n[run]\nspeed = 2.5\nlaw = hertz\nfrozen = yes\n", &c, msg);
    CHECK(st == ERR_OK, "valid file loads (%s)", msg);
    CHECK(c.count == 7 && c.speed == 2.5 && !strcmp(c.law, "hertz") && c.frozen == 1,
          "values land in their fields");
    CHECK(c.radius == 5e-5, "missing optional key takes its default");

    struct { const char *text, *want; } bad[] = {
        {"count = 7\n[run]\nsped = 2\n", ":3: run.sped: unknown key"},
        {"count = 7\ncount = 8\n", ":2: count: duplicate key"},
        {"count = 7\n[run]\nspeed = 2.5x\n", ":3: run.speed: '2.5x' is not a finite number"},
        {"count = 7\n[run]\nspeed = nan\n", "is not a finite number"},
        {"count = 7\n[run]\nspeed = 1000\n", ":3: run.speed: 1000 is outside the allowed range"},
        {"count = 0\n", ":1: count: 0 is outside the allowed range"},
        {"count = 2.5\n", ":1: count: '2.5' is not an integer"},
        {"[run]\nspeed = 2\n", ": count: missing required key"},
        {"count = 1\n[nope]\n", ":2: [nope]: unknown section"},
        {"count = 1\n[run\n", ":2: malformed section header"},
        {"count = 1\njunk\n", ":2: 'junk': expected 'key = value'"},
        {"count = 1\n[run]\nlaw = jkr\n", "'jkr' is not one of paper|hertz"},
        {"count = 1\n[run]\nfrozen = maybe\n", "is not true/false"},
        {"count =\n", ":1: count: empty value"},
        /* numbers are decimal: hexadecimal refused by name (strtod would
         * read 0x64 as 100, strtol as 0 and junk) */
        {"count = 0x64\n", ":1: count: '0x64': numbers are decimal (no hexadecimal)"},
        {"count = 1\n[run]\nspeed = 0x1p3\n", ":3: run.speed: '0x1p3': numbers are decimal"},
        {"count = 1\n[run]\nspeed = -0X2\n", "numbers are decimal"},
        {"count = 1\n[run]\nspeed = inf\n", "is not a finite number"},
        {"count = 1e2\n", "'1e2' is not an integer"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        st = load(bad[i].text, &c, msg);
        CHECK(st == ERR_INPUT && strstr(msg, bad[i].want) != NULL, "bad input %zu -> '%s' (got '%s')",
              i, bad[i].want, msg);
    }
    err_t e = {0};
    st = conf_load(&demo, "/nonexistent/x.conf", &c, &e);
    CHECK(st == ERR_INPUT && strstr(e.msg, "/nonexistent/x.conf: cannot open"), "missing file: %s",
          e.msg);

    /* Overrides and hashing. */
    load("count = 7\n", &c, msg);
    uint64_t h0 = conf_hash(&demo, &c);
    load("# other layout, same values\n\n  count=7\n[geom]\nradius = 5e-05\n", &c, msg);
    CHECK(conf_hash(&demo, &c) == h0, "hash ignores comments, layout and explicit defaults");
    err_clear(&e);
    CHECK(conf_set(&demo, &c, "speed=3", &e) == ERR_OK && c.speed == 3, "--set bare key");
    CHECK(conf_hash(&demo, &c) != h0, "hash changes with a value");
    err_clear(&e);
    CHECK(conf_set(&demo, &c, "geom.radius=1e-6", &e) == ERR_OK && c.radius == 1e-6,
          "--set section.key");
    err_clear(&e);
    CHECK(conf_set(&demo, &c, "nokey=3", &e) == ERR_INPUT && strstr(e.msg, "nokey: unknown"),
          "--set unknown key: %s", e.msg);
    err_clear(&e);
    CHECK(conf_set(&demo, &c, "speed", &e) == ERR_INPUT, "--set without '='");
    err_clear(&e);
    CHECK(conf_set(&demo, &c, "speed=-1", &e) == ERR_INPUT && strstr(e.msg, "outside"),
          "--set out of range");

    /* Canonical text loads back to the same hash. */
    char *canon = conf_canonical(&demo, &c);
    uint64_t h1 = conf_hash(&demo, &c);
    demo_conf c2;
    st = load(canon, &c2, msg);
    CHECK(st == ERR_OK && conf_hash(&demo, &c2) == h1, "canonical text round-trips (%s)", msg);
    free(canon);
    err_clear(&e);
    CHECK(conf_defaults(&demo, &c, &e) == ERR_INPUT, "defaults refuse a required key");
    /* Issue 16, unclear messages: quoting, text checks, folders, BOMs. */
    st = load("count = 1\n[geom]\ncolour = \"#c9b48f\"   # the rim's colour\n", &c, msg);
    CHECK(st == ERR_OK && !strcmp(c.colour, "#c9b48f"), "a quoted colour keeps its '#' (%s) %s",
          c.colour, msg);
    st = load("count = 1\n[geom]\ncolour = \"a \\\"b\\\" \\\\ c\"\n", &c, msg);
    CHECK(st == ERR_OK && !strcmp(c.colour, "a \"b\" \\ c"), "escapes \\\" and \\\\ (%s)", c.colour);
    CHECK(load("count = 1\n[geom]\ncolour = #c9b48f\n", &c, msg) == ERR_INPUT &&
              strstr(msg, ":3: geom.colour: empty value ('#' starts a comment; a value that holds "
                          "'#' goes in double quotes: colour = \"#c9b48f\")"),
          "an unquoted colour says how to quote it: %s", msg);
    CHECK(load("[geom]\ncolour = \"#c9b48f\n", &c, msg) == ERR_INPUT &&
              strstr(msg, ":2: geom.colour: unterminated quote"), "unterminated quote: %s", msg);
    CHECK(load("[geom]\ncolour = \"#c9\" b8f\n", &c, msg) == ERR_INPUT &&
              strstr(msg, "text after the closing quote"), "text after a quote: %s", msg);
    st = load("\xEF\xBB\xBF" "count = 3\n", &c, msg);
    CHECK(st == ERR_OK && c.count == 3, "a UTF-8 byte-order mark is skipped (%s)", msg);
    CHECK(load("count = 3\n[run]\nspeed = \x01\x02\xff\n", &c, msg) == ERR_INPUT &&
              strstr(msg, ":3: a control character (byte 0x01) at column 9: not a text file?"),
          "binary garbage is named, not echoed: %s", msg);
    {
        char nul[] = "count = 3\nco\0unt = 4\n";
        const char *p = write_tmp("");
        FILE *f = fopen(p, "wb");
        fwrite(nul, 1, sizeof nul - 1, f);
        fclose(f);
        err_t en = {0};
        CHECK(conf_load(&demo, p, &c, &en) == ERR_INPUT &&
                  strstr(en.msg, ":2: a NUL byte (byte 0x00) at column 3"),
              "a NUL byte is named as such: %s", en.msg);
        unlink(p);
        err_clear(&en);
        CHECK(conf_load(&demo, "/tmp", &c, &en) == ERR_INPUT &&
                  strstr(en.msg, "/tmp: is a folder, not a config file"), "a folder: %s", en.msg);
    }
    {
        /* canonical text of a value with '#' and '"' loads back */
        demo_conf d, d2;
        load("count = 2\n", &d, msg);
        strcpy(d.colour, "#8e \"x\"");
        char *ct = conf_canonical(&demo, &d);
        st = load(ct, &d2, msg);
        CHECK(st == ERR_OK && !strcmp(d2.colour, d.colour), "canonical text quotes '#' and '\"' "
              "and loads back (%s) %s", d2.colour, msg);
        free(ct);
    }

    /* Leading zeros are decimal, never octal (make's and bash's 010 is 8). */
    st = load("count = 010\n[run]\nspeed = 010.5\n", &c, msg);
    CHECK(st == ERR_OK && c.count == 10 && c.speed == 10.5, "010 is ten (%s)", msg);

    /* Comma lists: an empty or blank entry is an error, never dropped. */
    const char *lists_ok[] = {"1", "1,2", " 1 , 2 ", "a,b,c"};
    for (size_t i = 0; i < sizeof lists_ok / sizeof lists_ok[0]; i++) {
        err_clear(&e);
        CHECK(conf_list_check(lists_ok[i], "k", &e) == ERR_OK, "list '%s' accepted", lists_ok[i]);
    }
    const char *lists_bad[] = {"", "1,,2", "1,", ",1", "1, ,2", " "};
    for (size_t i = 0; i < sizeof lists_bad / sizeof lists_bad[0]; i++) {
        err_clear(&e);
        CHECK(conf_list_check(lists_bad[i], "grid.n_trees", &e) == ERR_INPUT &&
                  strstr(e.msg, "grid.n_trees: '") && strstr(e.msg, "empty entry in the comma list"),
              "list '%s' refused: %s", lists_bad[i], e.msg);
    }
    CHECK_DONE();
}
