#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_qrng.h>

#include "rim.h"

/* Bisection steps for the thickness: 2^-80 of the rim height, below round-off. */
#define RIM_BISECT_STEPS 80
/* Cells of the point-in-grain grid are this many times the median radius. */
#define RIM_CELL_PER_RADIUS 2.0

static int rim_solid_fraction(const rim_geom *g, const double *pos, const double *r,
                              const unsigned char *keep, size_t n, double thickness,
                              double *solid, err_t *e);

double rim_height(const rim_geom *g, const double *p)
{
    double z = p[2] + g->chondrule_radius;
    return sqrt(p[0] * p[0] + p[1] * p[1] + z * z) - g->chondrule_radius;
}

/* Mass of the counted grains below height h. */
static double rim_mass_below(const double *hc, const double *r, const double *m,
                             const unsigned char *keep, size_t n, double h)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        if (keep && !keep[i]) continue;
        double t = (h - (hc[i] - r[i])) / (2 * r[i]);
        if (t <= 0) continue;
        s += t >= 1 ? m[i] : m[i] * t * t * (3 - 2 * t);
    }
    return s;
}

static int rim_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Solid fraction of the porosity region from Sobol points, using a uniform
 * grid over the region in which each grain is listed in every cell its
 * bounding box touches. */
int rim_porosity_at(const rim_geom *g, const double *pos, const double *r,
                    const unsigned char *keep, size_t n, double thickness, double *porosity,
                    err_t *e)
{
    double solid = 0;
    ERR_TRY(rim_solid_fraction(g, pos, r, keep, n, thickness, &solid, e));
    *porosity = 1 - solid;
    return ERR_OK;
}

static int rim_solid_fraction(const rim_geom *g, const double *pos, const double *r,
                              const unsigned char *keep, size_t n, double thickness,
                              double *solid, err_t *e)
{
    const double a = g->core_fraction * g->pile_radius, R = g->chondrule_radius;
    const double zlo = -R + sqrt(R * R - a * a), zhi = thickness;
    /* Grains that can touch the region. */
    size_t *idx = err_malloc(e, n, sizeof *idx, "rim grain index");
    double *rs = err_malloc(e, n, sizeof *rs, "rim radii");
    if (!idx || !rs) {
        free(idx);
        free(rs);
        return e->code;
    }
    size_t nk = 0;
    for (size_t i = 0; i < n; i++) {
        if (keep && !keep[i]) continue;
        const double *p = pos + 3 * i;
        double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
        if (rho - r[i] > a || p[2] + r[i] < zlo || p[2] - r[i] > zhi) continue;
        rs[nk] = r[i];
        idx[nk++] = i;
    }
    if (nk == 0) {
        free(idx);
        free(rs);
        *solid = 0;
        return ERR_OK;
    }
    qsort(rs, nk, sizeof *rs, rim_cmp_double);
    double cell = RIM_CELL_PER_RADIUS * rs[nk / 2];
    free(rs);
    int nx = (int)ceil(2 * a / cell), nz = (int)ceil((zhi - zlo) / cell);
    if (nx < 1) nx = 1;
    if (nz < 1) nz = 1;
    size_t ncell = (size_t)nx * nx * nz;
    size_t *start = err_malloc(e, ncell + 1, sizeof *start, "rim cells");
    if (!start) {
        free(idx);
        return e->code;
    }
    /* Two passes: count, then fill (CSR layout). */
    size_t *list = NULL, total = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            size_t acc = 0;
            for (size_t c = 0; c <= ncell; c++) {
                size_t k = start[c];
                start[c] = acc;
                acc += k;
            }
            total = start[ncell];
            list = err_malloc(e, total, sizeof *list, "rim cell lists");
            if (!list) {
                free(idx);
                free(start);
                return e->code;
            }
        }
        size_t *fill = pass == 1 ? calloc(ncell, sizeof *fill) : NULL;
        if (pass == 1 && !fill) {
            free(idx);
            free(start);
            free(list);
            return err_set(e, ERR_RUNTIME, "out of memory in rim cells");
        }
        for (size_t j = 0; j < nk; j++) {
            size_t i = idx[j];
            const double *p = pos + 3 * i;
            int x0 = (int)floor((p[0] - r[i] + a) / cell), x1 = (int)floor((p[0] + r[i] + a) / cell);
            int y0 = (int)floor((p[1] - r[i] + a) / cell), y1 = (int)floor((p[1] + r[i] + a) / cell);
            int z0 = (int)floor((p[2] - r[i] - zlo) / cell), z1 = (int)floor((p[2] + r[i] - zlo) / cell);
            if (x0 < 0) x0 = 0;
            if (y0 < 0) y0 = 0;
            if (z0 < 0) z0 = 0;
            if (x1 >= nx) x1 = nx - 1;
            if (y1 >= nx) y1 = nx - 1;
            if (z1 >= nz) z1 = nz - 1;
            for (int cz = z0; cz <= z1; cz++)
                for (int cy = y0; cy <= y1; cy++)
                    for (int cx = x0; cx <= x1; cx++) {
                        size_t c = ((size_t)cz * nx + cy) * nx + cx;
                        if (pass == 0) start[c]++;
                        else list[start[c] + fill[c]++] = i;
                    }
        }
        free(fill);
        if (pass == 0) start[ncell] = 0;
    }
    free(idx);
    gsl_qrng *q = gsl_qrng_alloc(gsl_qrng_sobol, 3);
    if (!q) {
        free(start);
        free(list);
        return err_set(e, ERR_RUNTIME, "cannot allocate a Sobol generator");
    }
    double wsum = 0, wsolid = 0;
    for (long s = 0; s < g->samples;) {
        double u[3];
        gsl_qrng_get(q, u);
        double x = (2 * u[0] - 1) * a, y = (2 * u[1] - 1) * a, rho2 = x * x + y * y;
        if (rho2 > a * a) continue;  /* outside the cylinder: not a sample */
        s++;
        double zs = -R + sqrt(R * R - rho2), zt = -R + sqrt((R + thickness) * (R + thickness) - rho2);
        double w = zt - zs, z = zs + u[2] * w;
        wsum += w;
        int cx = (int)((x + a) / cell), cy = (int)((y + a) / cell), cz = (int)((z - zlo) / cell);
        if (cx >= nx) cx = nx - 1;
        if (cy >= nx) cy = nx - 1;
        if (cz >= nz) cz = nz - 1;
        if (cz < 0) cz = 0;
        size_t c = ((size_t)cz * nx + cy) * nx + cx;
        for (size_t k = start[c]; k < start[c + 1]; k++) {
            const double *p = pos + 3 * list[k];
            double dx = x - p[0], dy = y - p[1], dz = z - p[2], rr = r[list[k]];
            if (dx * dx + dy * dy + dz * dz <= rr * rr) {
                wsolid += w;
                break;
            }
        }
    }
    gsl_qrng_free(q);
    free(start);
    free(list);
    *solid = wsum > 0 ? wsolid / wsum : 0;
    return ERR_OK;
}

int rim_measure(const rim_geom *g, const double *pos, const double *r, const double *m,
                const unsigned char *keep, size_t n, rim_state *out, err_t *e)
{
    memset(out, 0, sizeof *out);
    double *hc = err_malloc(e, n, sizeof *hc, "rim heights");
    if (!hc) return e->code;
    double top = 0, total = 0;
    for (size_t i = 0; i < n; i++) {
        hc[i] = rim_height(g, pos + 3 * i);
        if (keep && !keep[i]) continue;
        if (!(r[i] > 0) || !isfinite(hc[i])) {
            double h = hc[i]; /* read before the free (ASan: use after free) */
            free(hc);
            return err_set(e, ERR_RUNTIME, "rim: grain %zu has radius %g and height %g", i, r[i], h);
        }
        total += m[i];
        out->count++;
        if (hc[i] + r[i] > top) top = hc[i] + r[i];
    }
    out->mass = total;
    if (out->count == 0) {
        free(hc);
        out->porosity = 1;
        return ERR_OK;
    }
    double lo = 0, hi = top, want = g->mass_fraction * total;
    for (int it = 0; it < RIM_BISECT_STEPS; it++) {
        double mid = 0.5 * (lo + hi);
        if (rim_mass_below(hc, r, m, keep, n, mid) < want) lo = mid;
        else hi = mid;
    }
    free(hc);
    out->thickness = 0.5 * (lo + hi);
    return rim_porosity_at(g, pos, r, keep, n, out->thickness, &out->porosity, e);
}
