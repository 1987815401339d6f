/* texnum: LaTeX numbers (definitions in texnum.h). */
#include <math.h>

#include "texnum.h"

void texnum_format(char *buf, size_t n, double v, const texnum_style *s)
{
    if (!isfinite(v)) {
        snprintf(buf, n, "%s", s->nan);
        return;
    }
    double a = fabs(v);
    if (a == 0 || (s->plain && a >= s->plain_min && a < s->plain_max)) {
        snprintf(buf, n, s->plain ? s->plain : "%g", v);
        return;
    }
    int ex = (int)floor(log10(a));
    double m = v / pow(10, ex);
    if (s->carry && fabs(m) >= 9.95) {
        m /= 10;
        ex++;
    }
    char mant[TEXNUM_MAX];
    snprintf(mant, sizeof mant, s->mantissa, m);
    snprintf(buf, n, s->math ? "\\ensuremath{%s\\times10^{%d}}" : "%s\\times10^{%d}", mant, ex);
}

void texnum_macro(FILE *f, const char *name, double v, const texnum_style *s)
{
    char b[TEXNUM_MAX];
    texnum_format(b, sizeof b, v, s);
    fprintf(f, "\\newcommand{\\%s}{%s}\n", name, b);
}

void texnum_macro_fmt(FILE *f, const char *name, const char *fmt, double v)
{
    if (!isfinite(v)) {
        fprintf(f, "\\newcommand{\\%s}{n/a}\n", name);
        return;
    }
    char b[TEXNUM_MAX];
    snprintf(b, sizeof b, fmt, v);
    fprintf(f, "\\newcommand{\\%s}{%s}\n", name, b);
}
