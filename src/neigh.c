#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "neigh.h"

/* Spatial hash of a cell (Teschner et al. 2003 primes), masked to nb. */
static inline size_t cell_hash(int64_t ix, int64_t iy, int64_t iz, size_t nb)
{
    uint64_t h = ((uint64_t)ix * 73856093u) ^ ((uint64_t)iy * 19349663u) ^
                 ((uint64_t)iz * 83492791u);
    h ^= h >> 29;
    return (size_t)(h & (nb - 1));
}

void neigh_init(neigh_t *nl) { memset(nl, 0, sizeof *nl); }

void neigh_free(neigh_t *nl)
{
    free(nl->pi);
    free(nl->pj);
    free(nl->start);
    free(nl->inc);
    free(nl->slot);
    free(nl->bstart);
    free(nl->border);
    free(nl->cx);
    free(nl->cy);
    free(nl->cz);
    free(nl->cnt);
    neigh_init(nl);
}

void neigh_cell_of(double cell, double x, double y, double z, int64_t *ix, int64_t *iy,
                   int64_t *iz)
{
    *ix = (int64_t)floor(x / cell);
    *iy = (int64_t)floor(y / cell);
    *iz = (int64_t)floor(z / cell);
}

static int grow(void **p, size_t n, size_t size, err_t *e, const char *what)
{
    void *q = realloc(*p, (n ? n : 1) * size);
    if (!q) return err_set(e, ERR_RUNTIME, "out of memory for %s (%zu items)", what, n);
    *p = q;
    return ERR_OK;
}

/* Does i search j?  The larger grain searches; equal radii: lower index. */
static inline int owns(const double *r, int32_t i, int32_t j)
{
    return r[j] < r[i] || (r[j] == r[i] && j > i);
}

/* Visit (count or fill) the partners of grain i. */
static size_t search(const neigh_t *nl, int32_t i, const double *x, const double *y,
                     const double *z, const double *r, double cut_extra, int32_t *out)
{
    double reach = 2.0 * r[i] + cut_extra;
    int64_t k = (int64_t)ceil(reach / nl->cell);
    size_t found = 0;
    /* only cells that can hold a point within reach of the centre: a cell
     * |d| cells away is at least (|d| - 1) cell edges away along that axis */
    double c2 = nl->cell * nl->cell, reach2 = reach * reach;
    for (int64_t dz = -k; dz <= k; dz++) {
        double gz = (double)(llabs(dz) > 0 ? llabs(dz) - 1 : 0);
        for (int64_t dy = -k; dy <= k; dy++) {
            double gy = (double)(llabs(dy) > 0 ? llabs(dy) - 1 : 0);
            double rest = reach2 - (gz * gz + gy * gy) * c2;
            if (rest < 0) continue;
            int64_t kx = (int64_t)ceil(sqrt(rest) / nl->cell) + 1;
            if (kx > k) kx = k;
            for (int64_t dx = -kx; dx <= kx; dx++) {
                int64_t qx = nl->cx[i] + dx, qy = nl->cy[i] + dy, qz = nl->cz[i] + dz;
                size_t b = cell_hash(qx, qy, qz, nl->nb);
                for (int32_t s = nl->bstart[b]; s < nl->bstart[b + 1]; s++) {
                    int32_t j = nl->border[s];
                    if (nl->cx[j] != qx || nl->cy[j] != qy || nl->cz[j] != qz) continue;
                    if (!owns(r, i, j)) continue;
                    double ex = x[i] - x[j], ey = y[i] - y[j], ez = z[i] - z[j];
                    double cut = r[i] + r[j] + cut_extra;
                    if (ex * ex + ey * ey + ez * ez >= cut * cut) continue;
                    if (out) out[found] = j;
                    found++;
                }
            }
        }
    }
    return found;
}

static int cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

int neigh_build(neigh_t *nl, size_t n, const double *x, const double *y, const double *z,
                const double *r, double cell, double cut_extra, err_t *e)
{
    if (!(cell > 0.0)) return err_set(e, ERR_RUNTIME, "neigh: cell size must be positive");
    nl->cell = cell;
    if (n != nl->scratch_n) {
        size_t nb = 1;
        while (nb < 2 * n) nb <<= 1;
        nl->nb = nb;
        ERR_TRY(grow((void **)&nl->bstart, nb + 1, sizeof(int32_t), e, "cell buckets"));
        ERR_TRY(grow((void **)&nl->border, n, sizeof(int32_t), e, "cell order"));
        ERR_TRY(grow((void **)&nl->cx, n, sizeof(int64_t), e, "cells"));
        ERR_TRY(grow((void **)&nl->cy, n, sizeof(int64_t), e, "cells"));
        ERR_TRY(grow((void **)&nl->cz, n, sizeof(int64_t), e, "cells"));
        ERR_TRY(grow((void **)&nl->cnt, n + 1, sizeof(int32_t), e, "pair counts"));
        ERR_TRY(grow((void **)&nl->start, n + 1, sizeof(int32_t), e, "incidences"));
        nl->scratch_n = n;
    }
    nl->n = n;
    size_t nb = nl->nb;
    memset(nl->bstart, 0, (nb + 1) * sizeof(int32_t));
    for (size_t i = 0; i < n; i++) {
        neigh_cell_of(cell, x[i], y[i], z[i], &nl->cx[i], &nl->cy[i], &nl->cz[i]);
        nl->bstart[cell_hash(nl->cx[i], nl->cy[i], nl->cz[i], nb) + 1]++;
    }
    for (size_t b = 0; b < nb; b++) nl->bstart[b + 1] += nl->bstart[b];
    /* counting sort into buckets, stable in grain index */
    int32_t *fill = nl->cnt; /* reuse as cursor */
    {
        int32_t *cur = malloc(nb * sizeof(int32_t));
        if (!cur) return err_set(e, ERR_RUNTIME, "out of memory for bucket cursors");
        memcpy(cur, nl->bstart, nb * sizeof(int32_t));
        for (size_t i = 0; i < n; i++)
            nl->border[cur[cell_hash(nl->cx[i], nl->cy[i], nl->cz[i], nb)]++] = (int32_t)i;
        free(cur);
    }
    /* pass 1: count partners of each grain */
#pragma omp parallel for schedule(dynamic, 64)
    for (size_t i = 0; i < n; i++)
        fill[i] = (int32_t)search(nl, (int32_t)i, x, y, z, r, cut_extra, NULL);
    size_t np = 0;
    for (size_t i = 0; i < n; i++) {
        int32_t c = fill[i];
        fill[i] = (int32_t)np;
        np += (size_t)c;
    }
    fill[n] = (int32_t)np;
    if (np > (size_t)INT32_MAX / 2) return err_set(e, ERR_RUNTIME, "neigh: too many pairs");
    if (np > nl->cap) {
        size_t cap = np + np / 4 + 16;
        ERR_TRY(grow((void **)&nl->pi, cap, sizeof(int32_t), e, "pairs"));
        ERR_TRY(grow((void **)&nl->pj, cap, sizeof(int32_t), e, "pairs"));
        ERR_TRY(grow((void **)&nl->inc, 2 * cap, sizeof(int32_t), e, "incidences"));
        ERR_TRY(grow((void **)&nl->slot, 2 * cap, sizeof(int32_t), e, "incidences"));
        nl->cap = cap;
    }
    nl->np = np;
    /* pass 2: fill, each grain's partners sorted by index */
#pragma omp parallel for schedule(dynamic, 64)
    for (size_t i = 0; i < n; i++) {
        int32_t *o = nl->pj + fill[i];
        size_t c = search(nl, (int32_t)i, x, y, z, r, cut_extra, o);
        qsort(o, c, sizeof *o, cmp_i32);
        for (size_t q = 0; q < c; q++) nl->pi[fill[i] + q] = (int32_t)i;
    }
    /* incidences per grain, in pair order */
    memset(nl->start, 0, (n + 1) * sizeof(int32_t));
    for (size_t k = 0; k < np; k++) {
        nl->start[nl->pi[k] + 1]++;
        nl->start[nl->pj[k] + 1]++;
    }
    for (size_t i = 0; i < n; i++) nl->start[i + 1] += nl->start[i];
    memcpy(fill, nl->start, (n + 1) * sizeof(int32_t));
    for (size_t k = 0; k < np; k++) {
        nl->slot[2 * k] = fill[nl->pi[k]];
        nl->inc[fill[nl->pi[k]]++] = (int32_t)(2 * k);
        nl->slot[2 * k + 1] = fill[nl->pj[k]];
        nl->inc[fill[nl->pj[k]]++] = (int32_t)(2 * k + 1);
    }
    return ERR_OK;
}
