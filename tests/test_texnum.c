/* texnum: the macro files' numbers in each stage's style, against strings
 * written out by hand (the stages' formatters before there was one). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "texnum.h"

static const texnum_style claims = {"%.3g", 1e-3, 1e4, "%.2g", 0, 1, "n/a"};
static const texnum_style stats = {NULL, 0, 0, "%.1f", 1, 1, "n/a"};
static const texnum_style summary = {"%.3g", 1e-2, 1e5, "%.2f", 0, 1, "n/a"};
static const texnum_style tradeoff = {"%.2g", 1e-3, 1e4, "%.2g", 0, 0, "\\text{n/a}"};

static void want(const texnum_style *s, const char *sn, double v, const char *w)
{
    char b[TEXNUM_MAX];
    texnum_format(b, sizeof b, v, s);
    CHECK(strcmp(b, w) == 0, "%s style, %g: '%s' (want '%s')", sn, v, b, w);
}

int main(void)
{
    want(&claims, "claims", 0.5, "0.5");
    want(&claims, "claims", 0, "0");
    want(&claims, "claims", 1e-3, "0.001");
    want(&claims, "claims", 9.5e-4, "\\ensuremath{9.5\\times10^{-4}}");
    want(&claims, "claims", 12345, "\\ensuremath{1.2\\times10^{4}}");
    want(&claims, "claims", -2.5e-7, "\\ensuremath{-2.5\\times10^{-7}}");
    want(&claims, "claims", NAN, "n/a");
    want(&stats, "stats", 3.14e-12, "\\ensuremath{3.1\\times10^{-12}}");
    want(&stats, "stats", 9.96e-12, "\\ensuremath{1.0\\times10^{-11}}");
    want(&stats, "stats", 1.0, "\\ensuremath{1.0\\times10^{0}}");
    want(&stats, "stats", INFINITY, "n/a");
    want(&summary, "summary", 0.01, "0.01");
    want(&summary, "summary", 99999, "1e+05");
    want(&summary, "summary", 123456, "\\ensuremath{1.23\\times10^{5}}");
    want(&summary, "summary", 0.00512, "\\ensuremath{5.12\\times10^{-3}}");
    want(&tradeoff, "tradeoff", 3.21e-16, "3.2\\times10^{-16}");
    want(&tradeoff, "tradeoff", 42.4, "42");
    want(&tradeoff, "tradeoff", NAN, "\\text{n/a}");
    char b[512];
    FILE *f = fmemopen(b, sizeof b, "w");
    texnum_macro(f, "KE", 2e-9, &stats);
    texnum_macro_fmt(f, "Pct", "%.0f", 37.6);
    texnum_macro_fmt(f, "None", "%.1f", NAN);
    fclose(f);
    CHECK(strcmp(b, "\\newcommand{\\KE}{\\ensuremath{2.0\\times10^{-9}}}\n\\newcommand{\\Pct}{38}\n"
                    "\\newcommand{\\None}{n/a}\n") == 0,
          "macros: %s", b);
    CHECK_DONE();
}
