/* rsigma: orientation-averaged projected area of a cluster of spheres
 * (see rsigma.h and docs/projectiles.md for the method and its accuracy). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rsigma.h"

/* Neighbour grid of the exact method: square cells of one mean disk
 * diameter, at most RSIGMA_GRID_MAX cells per side (memory bound; larger
 * clusters get coarser cells, which costs time but never accuracy). */
#define RSIGMA_GRID_MAX 1024
/* Scanline method: refuse more rows than this (memory and time bound). */
#define RSIGMA_SCANLINE_MAX_ROWS 20000000L

static const rsigma_method rsigma_table[] = {
    {"exact",
     "Green's theorem over the arcs of every circle not covered by another disk: the exact "
     "area of the union up to rounding, O(n k log k) for n disks with k neighbours",
     rsigma_area_exact},
    {"scanline",
     "rows spaced r_min / rows_per_radius, on each row the exact union of the disks' chords; "
     "error falls as rows^-1.5 (a cross-check of the exact method)",
     rsigma_area_scanline},
};

const rsigma_method *rsigma_methods(size_t *n)
{
    *n = sizeof rsigma_table / sizeof rsigma_table[0];
    return rsigma_table;
}

const rsigma_method *rsigma_find(const char *name)
{
    size_t n;
    const rsigma_method *m = rsigma_methods(&n);
    for (size_t i = 0; i < n; i++)
        if (strcmp(m[i].name, name) == 0) return &m[i];
    return NULL;
}

void rsigma_direction(long k, long n, double d[3])
{
    /* Golden angle pi (3 - sqrt 5); z evenly spaced in (-1, 1) at the
     * midpoints of n equal-area bands (Gonzalez 2010). */
    const double golden = M_PI * (3.0 - sqrt(5.0));
    double z = 1.0 - (2.0 * (double)k + 1.0) / (double)n;
    double rho = sqrt(fmax(0.0, 1.0 - z * z));
    double phi = golden * (double)k;
    d[0] = rho * cos(phi);
    d[1] = rho * sin(phi);
    d[2] = z;
}

typedef struct {
    double a, b;  /* rad, start and end of an arc, 0 <= a < b <= 2 pi */
} rsigma_arc;

static int rsigma_arc_cmp(const void *p, const void *q)
{
    const rsigma_arc *u = p, *v = q;
    if (u->a != v->a) return u->a < v->a ? -1 : 1;
    if (u->b != v->b) return u->b < v->b ? -1 : 1;
    return 0;
}

/* (1/2) of the line integral of x dy - y dx along the arc [a, b] of the
 * circle (cx, cy, r), counter-clockwise. */
static double rsigma_arc_green(double cx, double cy, double r, double a, double b)
{
    return 0.5 * (r * r * (b - a) + r * cx * (sin(b) - sin(a)) - r * cy * (cos(b) - cos(a)));
}

/* Bounding box of the disks. */
static void rsigma_bbox(const double *x, const double *y, const double *r, size_t n,
                        double box[4])
{
    box[0] = box[2] = INFINITY;
    box[1] = box[3] = -INFINITY;
    for (size_t i = 0; i < n; i++) {
        box[0] = fmin(box[0], x[i] - r[i]);
        box[1] = fmax(box[1], x[i] + r[i]);
        box[2] = fmin(box[2], y[i] - r[i]);
        box[3] = fmax(box[3], y[i] + r[i]);
    }
}

int rsigma_area_exact(const double *x, const double *y, const double *r, size_t n,
                      double resolution, double *area, err_t *e)
{
    (void)resolution;
    *area = 0.0;
    if (n == 0) return ERR_OK;
    double box[4], rmean = 0.0;
    rsigma_bbox(x, y, r, n, box);
    for (size_t i = 0; i < n; i++) rmean += r[i] / (double)n;
    /* Work relative to the box centre: smaller terms in the Green sums. */
    double ox = 0.5 * (box[0] + box[1]), oy = 0.5 * (box[2] + box[3]);
    double h = 2.0 * rmean;
    double w = box[1] - box[0], ht = box[3] - box[2];
    if (w / h > RSIGMA_GRID_MAX) h = w / RSIGMA_GRID_MAX;
    if (ht / h > RSIGMA_GRID_MAX) h = ht / RSIGMA_GRID_MAX;
    long nx = (long)floor(w / h) + 1, ny = (long)floor(ht / h) + 1;
    size_t ncell = (size_t)nx * (size_t)ny;

    int st = ERR_OK;
    size_t *start = err_malloc(e, ncell + 1, sizeof *start, "the disk grid");
    size_t *stamp = err_malloc(e, n, sizeof *stamp, "the disk stamps");
    long *cell = err_malloc(e, 4 * n, sizeof *cell, "the disk cell ranges");
    rsigma_arc *arcs = err_malloc(e, 2 * n + 2, sizeof *arcs, "the arc list");
    size_t *entry = NULL;
    if (!start || !stamp || !cell || !arcs) {
        st = ERR_RUNTIME;
        goto done;
    }
    memset(start, 0, (ncell + 1) * sizeof *start);
    for (size_t i = 0; i < n; i++) {
        long *c = cell + 4 * i;
        c[0] = (long)floor((x[i] - r[i] - box[0]) / h);
        c[1] = (long)floor((x[i] + r[i] - box[0]) / h);
        c[2] = (long)floor((y[i] - r[i] - box[2]) / h);
        c[3] = (long)floor((y[i] + r[i] - box[2]) / h);
        if (c[0] < 0) c[0] = 0;
        if (c[2] < 0) c[2] = 0;
        if (c[1] >= nx) c[1] = nx - 1;
        if (c[3] >= ny) c[3] = ny - 1;
        for (long cy = c[2]; cy <= c[3]; cy++)
            for (long cx = c[0]; cx <= c[1]; cx++) start[cy * nx + cx + 1]++;
        stamp[i] = 0;
    }
    for (size_t k = 0; k < ncell; k++) start[k + 1] += start[k];
    entry = err_malloc(e, start[ncell] ? start[ncell] : 1, sizeof *entry, "the grid entries");
    if (!entry) {
        st = ERR_RUNTIME;
        goto done;
    }
    /* Fill the cells in disk order. */
    {
        size_t *cursor = err_malloc(e, ncell, sizeof *cursor, "the grid cursors");
        if (!cursor) {
            st = ERR_RUNTIME;
            goto done;
        }
        memcpy(cursor, start, ncell * sizeof *cursor);
        for (size_t i = 0; i < n; i++) {
            const long *c = cell + 4 * i;
            for (long cy = c[2]; cy <= c[3]; cy++)
                for (long cx = c[0]; cx <= c[1]; cx++) entry[cursor[cy * nx + cx]++] = i;
        }
        free(cursor);
    }

    double total = 0.0;
    for (size_t i = 0; i < n; i++) {
        const long *c = cell + 4 * i;
        size_t m = 0;
        int covered = 0;
        for (long cy = c[2]; cy <= c[3] && !covered; cy++)
            for (long cx = c[0]; cx <= c[1] && !covered; cx++) {
                size_t k0 = start[cy * nx + cx], k1 = start[cy * nx + cx + 1];
                for (size_t k = k0; k < k1; k++) {
                    size_t j = entry[k];
                    if (j == i || stamp[j] == i + 1) continue;
                    stamp[j] = i + 1;
                    double dx = x[j] - x[i], dy = y[j] - y[i];
                    double d = hypot(dx, dy);
                    if (d >= r[i] + r[j]) continue;  /* apart or tangent */
                    if (r[j] - r[i] >= d) {
                        /* i lies inside j; of identical disks the lowest index counts */
                        if (r[i] == r[j] && d == 0.0 && j > i) continue;
                        covered = 1;
                        break;
                    }
                    if (r[i] - r[j] >= d) continue;  /* j inside i covers no arc of i */
                    double theta = atan2(dy, dx);
                    double cs = (r[i] * r[i] + d * d - r[j] * r[j]) / (2.0 * r[i] * d);
                    double al = acos(fmax(-1.0, fmin(1.0, cs)));
                    double lo = theta - al, hi = theta + al;
                    if (lo < 0.0) {
                        lo += 2.0 * M_PI;
                        hi += 2.0 * M_PI;
                    }
                    if (hi > 2.0 * M_PI) {
                        arcs[m++] = (rsigma_arc){lo, 2.0 * M_PI};
                        arcs[m++] = (rsigma_arc){0.0, hi - 2.0 * M_PI};
                    } else {
                        arcs[m++] = (rsigma_arc){lo, hi};
                    }
                }
            }
        if (covered) continue;
        double cxi = x[i] - ox, cyi = y[i] - oy;
        if (m == 0) {
            total += M_PI * r[i] * r[i];
            continue;
        }
        qsort(arcs, m, sizeof *arcs, rsigma_arc_cmp);
        double at = 0.0;
        for (size_t k = 0; k < m; k++) {
            if (arcs[k].a > at) total += rsigma_arc_green(cxi, cyi, r[i], at, arcs[k].a);
            if (arcs[k].b > at) at = arcs[k].b;
        }
        if (at < 2.0 * M_PI) total += rsigma_arc_green(cxi, cyi, r[i], at, 2.0 * M_PI);
    }
    *area = total;
done:
    free(start);
    free(stamp);
    free(cell);
    free(arcs);
    free(entry);
    return st;
}

typedef struct {
    double lo, hi;  /* m, chord ends on one row */
} rsigma_chord;

static int rsigma_chord_cmp(const void *p, const void *q)
{
    const rsigma_chord *u = p, *v = q;
    if (u->lo != v->lo) return u->lo < v->lo ? -1 : 1;
    if (u->hi != v->hi) return u->hi < v->hi ? -1 : 1;
    return 0;
}

int rsigma_area_scanline(const double *x, const double *y, const double *r, size_t n,
                         double resolution, double *area, err_t *e)
{
    *area = 0.0;
    if (n == 0) return ERR_OK;
    if (!(resolution > 0.0))
        return err_set(e, ERR_INPUT, "rsigma: scanline resolution %g is not positive",
                       resolution);
    double box[4], rmin = INFINITY;
    rsigma_bbox(x, y, r, n, box);
    for (size_t i = 0; i < n; i++) rmin = fmin(rmin, r[i]);
    double h = rmin / resolution;
    double rows = ceil((box[3] - box[2]) / h);
    if (rows > (double)RSIGMA_SCANLINE_MAX_ROWS)
        return err_set(e, ERR_INPUT, "rsigma: scanline needs %.0f rows (more than %ld)", rows,
                       RSIGMA_SCANLINE_MAX_ROWS);
    long ny = (long)rows;
    int st = ERR_OK;
    size_t *start = err_malloc(e, (size_t)ny + 1, sizeof *start, "the scanline rows");
    size_t *cursor = err_malloc(e, (size_t)ny, sizeof *cursor, "the scanline cursors");
    rsigma_chord *chord = NULL;
    if (!start || !cursor) {
        st = ERR_RUNTIME;
        goto done;
    }
    memset(start, 0, ((size_t)ny + 1) * sizeof *start);
    /* Row k sits at y = box[2] + (k + 1/2) h; disk i crosses the rows with
     * |y_k - y_i| < r_i. */
#define RSIGMA_ROW_LO(i) ((long)ceil((y[i] - r[i] - box[2]) / h - 0.5))
#define RSIGMA_ROW_HI(i) ((long)floor((y[i] + r[i] - box[2]) / h - 0.5))
    for (size_t i = 0; i < n; i++) {
        long k0 = RSIGMA_ROW_LO(i), k1 = RSIGMA_ROW_HI(i);
        if (k0 < 0) k0 = 0;
        if (k1 >= ny) k1 = ny - 1;
        for (long k = k0; k <= k1; k++) start[k + 1]++;
    }
    for (long k = 0; k < ny; k++) start[k + 1] += start[k];
    chord = err_malloc(e, start[ny] ? start[ny] : 1, sizeof *chord, "the scanline chords");
    if (!chord) {
        st = ERR_RUNTIME;
        goto done;
    }
    memcpy(cursor, start, (size_t)ny * sizeof *cursor);
    for (size_t i = 0; i < n; i++) {
        long k0 = RSIGMA_ROW_LO(i), k1 = RSIGMA_ROW_HI(i);
        if (k0 < 0) k0 = 0;
        if (k1 >= ny) k1 = ny - 1;
        for (long k = k0; k <= k1; k++) {
            double yk = box[2] + ((double)k + 0.5) * h - y[i];
            double c = sqrt(fmax(0.0, r[i] * r[i] - yk * yk));
            chord[cursor[k]++] = (rsigma_chord){x[i] - c, x[i] + c};
        }
    }
#undef RSIGMA_ROW_LO
#undef RSIGMA_ROW_HI
    double total = 0.0;
    for (long k = 0; k < ny; k++) {
        size_t m = start[k + 1] - start[k];
        if (m == 0) continue;
        rsigma_chord *row = chord + start[k];
        qsort(row, m, sizeof *row, rsigma_chord_cmp);
        double lo = row[0].lo, hi = row[0].hi, len = 0.0;
        for (size_t j = 1; j < m; j++) {
            if (row[j].lo > hi) {
                len += hi - lo;
                lo = row[j].lo;
                hi = row[j].hi;
            } else if (row[j].hi > hi) {
                hi = row[j].hi;
            }
        }
        total += (len + hi - lo) * h;
    }
    *area = total;
done:
    free(start);
    free(cursor);
    free(chord);
    return st;
}

/* Orthonormal e1, e2 perpendicular to the unit vector d. */
static void rsigma_basis(const double d[3], double e1[3], double e2[3])
{
    /* Cross d with the coordinate axis least aligned with it. */
    double a[3] = {0, 0, 0};
    int m = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(d[i]) < fabs(d[m])) m = i;
    a[m] = 1.0;
    e1[0] = d[1] * a[2] - d[2] * a[1];
    e1[1] = d[2] * a[0] - d[0] * a[2];
    e1[2] = d[0] * a[1] - d[1] * a[0];
    double l = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int i = 0; i < 3; i++) e1[i] /= l;
    e2[0] = d[1] * e1[2] - d[2] * e1[1];
    e2[1] = d[2] * e1[0] - d[0] * e1[2];
    e2[2] = d[0] * e1[1] - d[1] * e1[0];
}

static int rsigma_project_area(const rsigma_params *p, const double *pos, const double *radius,
                               size_t n, const double d[3], double *u, double *v, double *area,
                               err_t *e)
{
    double e1[3], e2[3];
    rsigma_basis(d, e1, e2);
    for (size_t i = 0; i < n; i++) {
        const double *q = pos + 3 * i;
        u[i] = q[0] * e1[0] + q[1] * e1[1] + q[2] * e1[2];
        v[i] = q[0] * e2[0] + q[1] * e2[1] + q[2] * e2[2];
    }
    return p->method->area(u, v, radius, n, p->rows_per_radius, area, e);
}

int rsigma_projected_area(const rsigma_params *p, const double *pos, const double *radius,
                          size_t n, const double d[3], double *area, err_t *e)
{
    double *u = err_malloc(e, n ? 2 * n : 1, sizeof *u, "projected centres");
    if (!u) return ERR_RUNTIME;
    int st = rsigma_project_area(p, pos, radius, n, d, u, u + n, area, e);
    free(u);
    return st;
}

int rsigma_compute(const rsigma_params *p, const double *pos, const double *radius, size_t n,
                   double *r_sigma, double *sigma, err_t *e)
{
    if (p->orientations < 1)
        return err_set(e, ERR_INPUT, "rsigma: %ld orientations", p->orientations);
    if (n == 1) {
        /* Every projection of one sphere is a disk of its radius: R_sigma = r
         * exactly, without the rounding of pi r^2 / pi (tests check the
         * general path on one sphere through rsigma_projected_area). */
        if (sigma) *sigma = M_PI * radius[0] * radius[0];
        *r_sigma = radius[0];
        return ERR_OK;
    }
    double *u = err_malloc(e, n ? 2 * n : 1, sizeof *u, "projected centres");
    if (!u) return ERR_RUNTIME;
    double sum = 0.0;
    int st = ERR_OK;
    for (long k = 0; k < p->orientations && st == ERR_OK; k++) {
        double d[3], a = 0.0;
        rsigma_direction(k, p->orientations, d);
        st = rsigma_project_area(p, pos, radius, n, d, u, u + n, &a, e);
        sum += a;
    }
    free(u);
    if (st) return st;
    double s = sum / (double)p->orientations;
    if (sigma) *sigma = s;
    *r_sigma = sqrt(s / M_PI);
    return ERR_OK;
}
