#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lammps.h"

#define LAMMPS_LINE_MAX 4096

/* LAMMPS's unit styles (docs.lammps.org/units.html): length and density
 * (mass per length^3) in SI. */
const lammps_units lammps_unit_styles[] = {
    {"si", 1.0, 1.0, "meters, kg/m^3"},
    {"cgs", 1e-2, 1e3, "centimeters, g/cm^3"},
    {"micro", 1e-6, 1e3, "micrometers, picograms/micrometer^3"},
    {"nano", 1e-9, 1e3, "nanometers, attograms/nanometer^3"},
};
const size_t lammps_nunit_styles = sizeof lammps_unit_styles / sizeof lammps_unit_styles[0];

const lammps_units *lammps_units_find(const char *name)
{
    for (size_t i = 0; i < lammps_nunit_styles; i++)
        if (!strcmp(lammps_unit_styles[i].name, name)) return &lammps_unit_styles[i];
    return NULL;
}

void lammps_free(lammps_data *d)
{
    free(d->pos);
    free(d->radius);
    free(d->density);
    free(d->id);
    memset(d, 0, sizeof *d);
}

/* Parse up to max numbers from s; returns how many (stops at '#'). */
static int lammps_numbers(const char *s, double *v, int max, int *junk)
{
    int k = 0;
    *junk = 0;
    while (*s) {
        while (isspace((unsigned char)*s)) s++;
        if (*s == '\0' || *s == '#') break;
        char *end;
        errno = 0;
        double x = strtod(s, &end);
        if (end == s || (*end && !isspace((unsigned char)*end) && *end != '#') || errno == ERANGE) {
            *junk = 1;
            return k;
        }
        if (k < max) v[k] = x;
        k++;
        s = end;
    }
    return k;
}

typedef struct {
    long id;
    double x[3], r, rho;
} lammps_row;

static int lammps_by_id(const void *a, const void *b)
{
    long x = ((const lammps_row *)a)->id, y = ((const lammps_row *)b)->id;
    return (x > y) - (x < y);
}

int lammps_read(const char *path, const lammps_units *u, lammps_data *d, err_t *e)
{
    memset(d, 0, sizeof *d);
    FILE *f = fopen(path, "r");
    if (!f) return err_set(e, ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    char line[LAMMPS_LINE_MAX];
    int lineno = 0, st = ERR_OK, have_box[3] = {0, 0, 0}, section = 0; /* 1 Atoms, 2 other */
    long natoms = -1;
    size_t got = 0;
    lammps_row *rows = NULL;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    if (!fgets(line, sizeof line, f)) { /* line 1: the title, always skipped */
        st = err_set(e, ERR_INPUT, "%s: empty file, not a LAMMPS data file", path);
        goto done;
    }
    lineno = 1;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (!strchr(line, '\n') && !feof(f)) {
            st = err_set(e, ERR_INPUT, "%s:%d: line longer than %d characters", path, lineno,
                         LAMMPS_LINE_MAX - 2);
            goto done;
        }
        char *t = line;
        while (isspace((unsigned char)*t)) t++;
        if (*t == '\0' || *t == '#') continue;
        if (isalpha((unsigned char)*t)) { /* a section header */
            char word[64] = "", style[64] = "";
            sscanf(t, "%63s", word);
            const char *hash = strchr(t, '#');
            if (hash) sscanf(hash + 1, "%63s", style);
            if (!strcmp(word, "Atoms")) {
                if (natoms < 0) {
                    st = err_set(e, ERR_INPUT, "%s:%d: Atoms before the 'N atoms' header line",
                                 path, lineno);
                    goto done;
                }
                if (style[0] && strcmp(style, "sphere")) {
                    st = err_set(e, ERR_INPUT, "%s:%d: atom_style '%s', expected sphere", path,
                                 lineno, style);
                    goto done;
                }
                if (rows) {
                    st = err_set(e, ERR_INPUT, "%s:%d: a second Atoms section", path, lineno);
                    goto done;
                }
                rows = err_malloc(e, (size_t)(natoms > 0 ? natoms : 1), sizeof *rows, path);
                if (!rows) {
                    st = e->code;
                    goto done;
                }
                section = 1;
            } else {
                section = 2;
            }
            continue;
        }
        double v[10];
        int junk, k = lammps_numbers(t, v, 10, &junk);
        if (section == 0) { /* header: numbers then keywords */
            char *kw = t;
            while (*kw && (isdigit((unsigned char)*kw) || strchr("+-.eE \t", *kw))) kw++;
            if (!strncmp(kw, "atoms", 5) && k == 1) {
                if (v[0] < 0 || v[0] != (double)(long)v[0]) {
                    st = err_set(e, ERR_INPUT, "%s:%d: atom count %g", path, lineno, v[0]);
                    goto done;
                }
                natoms = (long)v[0];
            } else if (!strncmp(kw, "xy xz yz", 8)) {
                st = err_set(e, ERR_INPUT, "%s:%d: a tilted (triclinic) box is not supported",
                             path, lineno);
                goto done;
            } else {
                static const char *axes[3] = {"xlo xhi", "ylo yhi", "zlo zhi"};
                for (int a = 0; a < 3; a++)
                    if (!strncmp(kw, axes[a], 7)) {
                        if (k != 2 || !(v[0] < v[1])) {
                            st = err_set(e, ERR_INPUT, "%s:%d: %s needs two increasing numbers",
                                         path, lineno, axes[a]);
                            goto done;
                        }
                        lo[a] = v[0] * u->length;
                        hi[a] = v[1] * u->length;
                        have_box[a] = 1;
                    }
            }
            continue;
        }
        if (section == 2) continue;
        if (junk || (k != 7 && k != 10)) {
            st = err_set(e, ERR_INPUT, "%s:%d: an atom_style sphere line has 7 or 10 numbers "
                         "(id type diameter density x y z [ix iy iz])", path, lineno);
            goto done;
        }
        if ((long)got >= natoms) {
            st = err_set(e, ERR_INPUT, "%s:%d: more Atoms lines than the %ld atoms of the header",
                         path, lineno, natoms);
            goto done;
        }
        lammps_row *r = &rows[got];
        r->id = (long)v[0];
        if (!(v[2] > 0) || !(v[3] > 0)) {
            st = err_set(e, ERR_INPUT, "%s:%d: atom %ld: diameter %g and density %g must be "
                         "positive (a point particle is not a grain)", path, lineno, r->id, v[2],
                         v[3]);
            goto done;
        }
        r->r = 0.5 * v[2] * u->length;
        r->rho = v[3] * u->density;
        for (int a = 0; a < 3; a++) {
            double img = k == 10 ? v[7 + a] : 0.0;
            r->x[a] = v[4 + a] * u->length + img * (hi[a] - lo[a]);
        }
        got++;
    }
    if (natoms < 0) {
        st = err_set(e, ERR_INPUT, "%s: no 'N atoms' header line: not a LAMMPS data file", path);
        goto done;
    }
    for (int a = 0; a < 3; a++)
        if (!have_box[a]) {
            st = err_set(e, ERR_INPUT, "%s: the header lacks the box bounds (xlo xhi, ylo yhi, "
                         "zlo zhi)", path);
            goto done;
        }
    if ((long)got != natoms) {
        st = err_set(e, ERR_INPUT, "%s: %zu Atoms lines, the header says %ld atoms", path, got,
                     natoms);
        goto done;
    }
    if (got == 0) {
        st = err_set(e, ERR_INPUT, "%s: no atoms", path);
        goto done;
    }
    qsort(rows, got, sizeof *rows, lammps_by_id);
    for (size_t i = 1; i < got; i++)
        if (rows[i].id == rows[i - 1].id) {
            st = err_set(e, ERR_INPUT, "%s: atom ID %ld appears twice", path, rows[i].id);
            goto done;
        }
    d->pos = err_malloc(e, got, 3 * sizeof *d->pos, path);
    d->radius = err_malloc(e, got, sizeof *d->radius, path);
    d->density = err_malloc(e, got, sizeof *d->density, path);
    d->id = err_malloc(e, got, sizeof *d->id, path);
    if (!d->pos || !d->radius || !d->density || !d->id) {
        st = e->code;
        goto done;
    }
    for (size_t i = 0; i < got; i++) {
        memcpy(&d->pos[3 * i], rows[i].x, sizeof rows[i].x);
        d->radius[i] = rows[i].r;
        d->density[i] = rows[i].rho;
        d->id[i] = rows[i].id;
    }
    d->n = got;
    memcpy(d->lo, lo, sizeof lo);
    memcpy(d->hi, hi, sizeof hi);
done:
    free(rows);
    fclose(f);
    if (st) lammps_free(d);
    return st;
}
