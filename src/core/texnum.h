/* texnum: numbers for the LaTeX macro files (\newcommand{\Name}{...}) that
 * the stages write for the paper: one formatter for every stage, each with
 * its own style (how many digits, when a power of ten, in math or not).
 *
 * A value v is written plain (the style's printf format) when v == 0 or
 * plain_min <= |v| < plain_max, otherwise as m\times10^{e} with
 * e = floor(log10|v|), m = v / 10^e printed by the mantissa format; with
 * carry, a mantissa that the format would round up to 10 (m >= 9.95, for a
 * one-decimal format) moves to the next power.  A style without a plain
 * format writes every nonzero value as a power of ten.  A non-finite value is
 * the style's nan text. */
#ifndef DUSTRIM_TEXNUM_H
#define DUSTRIM_TEXNUM_H

#include <stddef.h>
#include <stdio.h>

enum { TEXNUM_MAX = 96 };   /* bytes of a formatted number, with its NUL */

typedef struct {
    const char *plain;       /* printf format of a plain number ("%.3g"), NULL: never plain */
    double plain_min;        /* 1, smallest |v| written plain */
    double plain_max;        /* 1, |v| from here on as a power of ten */
    const char *mantissa;    /* printf format of the mantissa ("%.2g", "%.1f") */
    int carry;               /* 1: m >= 9.95 becomes 1 with the exponent one up */
    int math;                /* 1: a power of ten inside \ensuremath{} (for text) */
    const char *nan;         /* text of a non-finite value */
} texnum_style;

/* v in style s into buf (n bytes, TEXNUM_MAX is enough). */
void texnum_format(char *buf, size_t n, double v, const texnum_style *s);

/* \newcommand{\NAME}{v in style s} and a newline. */
void texnum_macro(FILE *f, const char *name, double v, const texnum_style *s);

/* \newcommand{\NAME}{v by the printf format FMT (one double)}, or {n/a}
 * when v is not finite. */
void texnum_macro_fmt(FILE *f, const char *name, const char *fmt, double v);

#endif
