#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "valid.h"

int valid_shape(const char *file, const char *dset, int rank, const size_t *d, size_t rows,
                size_t cols, err_t *e)
{
    if (rank == 2 && d[1] != cols)
        return err_set(e, ERR_INPUT, "%s: %s has shape (%zu, %zu), expected (%zu, %zu)", file,
                       dset, d[0], d[1], rows, cols);
    if (d[0] != rows)
        return err_set(e, ERR_INPUT, "%s: %s has %zu rows, expected %zu", file, dset, d[0], rows);
    return ERR_OK;
}

int valid_reals(const char *file, const char *dset, const double *x, size_t n, size_t width,
                double lo, int lo_open, double hi, err_t *e)
{
    for (size_t i = 0; i < n * width; i++) {
        double v = x[i];
        size_t row = i / width;
        char col[32] = "";
        if (width > 1) snprintf(col, sizeof col, " column %zu", i % width);
        if (!isfinite(v))
            return err_set(e, ERR_INPUT, "%s: %s row %zu%s: %g is not a finite number", file,
                           dset, row, col, v);
        if ((lo_open ? v <= lo : v < lo) || v > hi) {
            if (isinf(hi))
                return err_set(e, ERR_INPUT, "%s: %s row %zu%s: %g must be %s %g", file, dset, row,
                               col, v, lo_open ? ">" : ">=", lo);
            return err_set(e, ERR_INPUT, "%s: %s row %zu%s: %g is outside %s%g, %g]", file, dset,
                           row, col, v, lo_open ? "(" : "[", lo, hi);
        }
    }
    return ERR_OK;
}

int valid_ints(const char *file, const char *dset, const int64_t *x, size_t n, int64_t lo,
               int64_t hi, err_t *e)
{
    for (size_t i = 0; i < n; i++)
        if (x[i] < lo || x[i] > hi)
            return err_set(e, ERR_INPUT, "%s: %s row %zu: %lld is outside [%lld, %lld]", file, dset,
                           i, (long long)x[i], (long long)lo, (long long)hi);
    return ERR_OK;
}

int valid_owners(const char *file, const char *dset, const char *group, const char *index_dsets,
                 const int64_t *owner, const int64_t *offset, const int64_t *count, size_t m,
                 err_t *e)
{
    for (size_t k = 0; k < m; k++)
        for (size_t i = (size_t)offset[k]; i < (size_t)(offset[k] + count[k]); i++)
            if (owner[i] != (int64_t)k)
                return err_set(e, ERR_INPUT, "%s: %s row %zu: %lld, but the row lies in %s %zu (%s)",
                               file, dset, i, (long long)owner[i], group, k, index_dsets);
    return ERR_OK;
}

int valid_positive(const char *file, const char *name, double v, err_t *e)
{
    if (!(isfinite(v) && v > 0))
        return err_set(e, ERR_INPUT, "%s: attribute %s: %g must be a finite number > 0", file, name,
                       v);
    return ERR_OK;
}

/* Cells per axis are capped, and so is their number per sphere (the cells
 * grow, by doubling, until it holds): a sparse set cannot ask for a huge
 * grid (make fuzz found a pile file whose spread asked for 1024^3 cells,
 * an 8 GiB calloc).  Cells larger than a diameter find every overlap. */
#define VALID_MAX_CELLS_AXIS 1024
#define VALID_CELLS_PER_SPHERE 8

int valid_no_overlap(const char *file, const char *dset, const char *what, const double *pos,
                     const double *r, size_t n, size_t offset, double rel_tol, err_t *e)
{
    if (n < 2) return ERR_OK;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    double rmax = 0;
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], pos[3 * i + a]);
            hi[a] = fmax(hi[a], pos[3 * i + a]);
        }
        rmax = fmax(rmax, r[i]);
    }
    double cell = 2 * rmax;
    for (int a = 0; a < 3; a++)
        if (!isfinite(hi[a] - lo[a]))
            return err_set(e, ERR_INPUT, "%s: %s (%s): positions not finite", file, dset, what);
    if (!(cell > 0) || !isfinite(cell))
        return err_set(e, ERR_INPUT, "%s: %s (%s): radii not finite and > 0", file, dset, what);
    size_t nc[3], ncell;
    for (;;) {
        ncell = 1;
        for (int a = 0; a < 3; a++) {
            double span = (hi[a] - lo[a]) / cell;
            nc[a] = span >= VALID_MAX_CELLS_AXIS ? VALID_MAX_CELLS_AXIS : (size_t)span + 1;
            ncell *= nc[a];
        }
        if (ncell <= VALID_CELLS_PER_SPHERE * n) break;
        cell *= 2;
    }
    double inv[3];
    for (int a = 0; a < 3; a++) inv[a] = nc[a] / fmax(hi[a] - lo[a] + cell, cell);
    size_t *start = calloc(ncell + 1, sizeof *start), *order = malloc(n * sizeof *order);
    size_t *cellof = malloc(n * sizeof *cellof);
    if (!start || !order || !cellof) {
        free(start), free(order), free(cellof);
        return err_set(e, ERR_RUNTIME, "out of memory checking %s for overlaps", what);
    }
    size_t c3[3];
    for (size_t i = 0; i < n; i++) {
        for (int a = 0; a < 3; a++) {
            size_t k = (size_t)((pos[3 * i + a] - lo[a]) * inv[a]);
            c3[a] = k >= nc[a] ? nc[a] - 1 : k;
        }
        cellof[i] = (c3[2] * nc[1] + c3[1]) * nc[0] + c3[0];
        start[cellof[i] + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) start[c + 1] += start[c];
    size_t *fill = malloc(ncell * sizeof *fill);
    int st = ERR_OK;
    if (!fill) {
        st = err_set(e, ERR_RUNTIME, "out of memory checking %s for overlaps", what);
        goto out;
    }
    memcpy(fill, start, ncell * sizeof *fill);
    for (size_t i = 0; i < n; i++) order[fill[cellof[i]]++] = i;
    /* Each pair once: a cell with itself, and with the 13 of its 26
     * neighbours that come after it in (dz, dy, dx) order. */
    for (size_t c = 0; c < ncell && st == ERR_OK; c++) {
        if (start[c] == start[c + 1]) continue;
        long cx = (long)(c % nc[0]), cy = (long)(c / nc[0] % nc[1]), cz = (long)(c / (nc[0] * nc[1]));
        for (int nb = 13; nb < 27 && st == ERR_OK; nb++) {
            long x = cx + nb % 3 - 1, y = cy + nb / 3 % 3 - 1, z = cz + nb / 9 - 1;
            if (x < 0 || y < 0 || z < 0 || x >= (long)nc[0] || y >= (long)nc[1] ||
                z >= (long)nc[2])
                continue;
            size_t cc = ((size_t)z * nc[1] + (size_t)y) * nc[0] + (size_t)x;
            for (size_t p = start[c]; p < start[c + 1] && st == ERR_OK; p++) {
                size_t i = order[p];
                const double *pi = pos + 3 * i;
                for (size_t q = cc == c ? p + 1 : start[cc]; q < start[cc + 1]; q++) {
                    size_t j = order[q];
                    double dx = pi[0] - pos[3 * j], dy = pi[1] - pos[3 * j + 1];
                    double dz = pi[2] - pos[3 * j + 2], d2 = dx * dx + dy * dy + dz * dz;
                    double sr = r[i] + r[j], lim = sr * (1 - rel_tol);
                    if (d2 < lim * lim) {
                        size_t lo_i = i < j ? i : j, hi_i = i < j ? j : i;
                        st = err_set(e, ERR_INPUT, "%s: %s rows %zu and %zu (%s): grains overlap "
                                                   "by %.3g of their radii's sum", file, dset,
                                     lo_i + offset, hi_i + offset, what, 1 - sqrt(d2) / sr);
                        break;
                    }
                }
            }
        }
    }
out:
    free(fill), free(start), free(order), free(cellof);
    return st;
}
