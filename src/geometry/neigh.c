#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "neigh.h"

/* Largest |cell index| a position may have: far below the int64 range, so
 * that index arithmetic (the search adds small offsets) cannot overflow. */
#define NEIGH_MAX_CELL_INDEX 1e15

/* The coarse grid's cell is this fraction of the largest grain's reach
 * (2 R_max + cut): that grain then looks at 5^3 coarse cells.  It is built
 * only when its cell is at least COARSE_MIN_RATIO fine cells (a narrow size
 * range gains nothing from it).  Tuning constants, not physics: the list is
 * exact either way. */
static const double COARSE_REACH_FRACTION = 0.5;
static const double COARSE_MIN_RATIO = 3.0;

/* Spatial hash of a cell (Teschner et al. 2003 primes), masked to nb. */
static inline size_t cell_hash(int64_t ix, int64_t iy, int64_t iz, size_t nb)
{
    uint64_t h = ((uint64_t)ix * 73856093u) ^ ((uint64_t)iy * 19349663u) ^
                 ((uint64_t)iz * 83492791u);
    h ^= h >> 29;
    return (size_t)(h & (nb - 1));
}

/* A cell's coordinates packed into one word, 21 bits each (wrapping): two
 * cells share a key only when 2^21 cells apart along an axis.  A grain of
 * such a cell that shares a bucket with a searched cell passes the key test
 * but fails the exact distance test (it is 2^21 cells away), and no search
 * spans 2^21 cells, so no pair is found twice: the list stays exact. */
static inline uint64_t cell_key(int64_t ix, int64_t iy, int64_t iz)
{
    const uint64_t m = (UINT64_C(1) << 21) - 1;
    return (((uint64_t)ix & m) << 42) | (((uint64_t)iy & m) << 21) | ((uint64_t)iz & m);
}

void neigh_init(neigh_t *nl) { memset(nl, 0, sizeof *nl); }

static void grid_free(neigh_grid *g)
{
    free(g->bstart);
    free(g->border);
    free(g->cx);
    free(g->cy);
    free(g->cz);
    free(g->ekey);
}

void neigh_free(neigh_t *nl)
{
    free(nl->pi);
    free(nl->pj);
    free(nl->start);
    free(nl->inc);
    free(nl->slot);
    grid_free(&nl->fine);
    grid_free(&nl->coarse);
    free(nl->cnt);
    free(nl->first);
    free(nl->owner);
    for (int t = 0; t < nl->ntb; t++) free(nl->tb[t].j);
    free(nl->tb);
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
    if (!q) return err_set(e, ERR_RUNTIME, "out of memory for %zu %s", n, what);
    *p = q;
    return ERR_OK;
}

static int grid_alloc(neigh_grid *g, size_t n, err_t *e)
{
    size_t nb = 1;
    while (nb < 2 * n) nb <<= 1;
    g->nb = 0; /* set once every array is there: a failed call leaves none in use */
    ERR_TRY(grow((void **)&g->bstart, nb + 1, sizeof(int32_t), e, "cell buckets"));
    ERR_TRY(grow((void **)&g->border, n, sizeof(int32_t), e, "cell entries"));
    ERR_TRY(grow((void **)&g->cx, n, sizeof(int64_t), e, "cells"));
    ERR_TRY(grow((void **)&g->cy, n, sizeof(int64_t), e, "cells"));
    ERR_TRY(grow((void **)&g->cz, n, sizeof(int64_t), e, "cells"));
    ERR_TRY(grow((void **)&g->ekey, n, sizeof(uint64_t), e, "cell keys"));
    g->nb = nb;
    return ERR_OK;
}

/* Hash every grain into the grid's buckets (counting sort, stable in index);
 * cur: nb scratch cursors. */
static void grid_fill(neigh_grid *g, size_t n, const double *xr, int32_t *cur)
{
    const size_t nb = g->nb;
    memset(g->bstart, 0, (nb + 1) * sizeof(int32_t));
    for (size_t i = 0; i < n; i++) {
        neigh_cell_of(g->cell, xr[4 * i], xr[4 * i + 1], xr[4 * i + 2], &g->cx[i], &g->cy[i],
                      &g->cz[i]);
        g->bstart[cell_hash(g->cx[i], g->cy[i], g->cz[i], nb) + 1]++;
    }
    size_t used = 0;
    for (size_t b = 0; b < nb; b++) {
        used += g->bstart[b + 1] > 0;
        g->bstart[b + 1] += g->bstart[b];
    }
    g->occupancy = used ? (double)n / (double)used : 0.0;
    memcpy(cur, g->bstart, nb * sizeof(int32_t));
    for (size_t i = 0; i < n; i++)
        g->border[cur[cell_hash(g->cx[i], g->cy[i], g->cz[i], nb)]++] = (int32_t)i;
    for (size_t s = 0; s < n; s++) {
        const int32_t j = g->border[s];
        g->ekey[s] = cell_key(g->cx[j], g->cy[j], g->cz[j]);
    }
}

/* Does i search j?  The larger grain searches; equal radii: lower index. */
static inline int owns(const double *xr, int32_t i, int32_t j)
{
    const double ri = xr[4 * (size_t)i + 3], rj = xr[4 * (size_t)j + 3];
    return rj < ri || (rj == ri && j > i);
}

/* Cells visited by a search of reach `reach` in grid g (an upper bound). */
static double grid_cells(const neigh_grid *g, double reach)
{
    double k = ceil(reach / g->cell);
    return (2.0 * k + 1.0) * (2.0 * k + 1.0) * (2.0 * k + 1.0);
}

/* Append the partners of grain i found in grid g to b; returns how many. */
static size_t search(const neigh_grid *g, int32_t i, const double *xr, double cut_extra,
                     neigh_buf *b)
{
    const double *const pi = xr + 4 * (size_t)i;
    double reach = 2.0 * pi[3] + cut_extra;
    int64_t k = (int64_t)ceil(reach / g->cell);
    size_t found = 0;
    /* only cells that can hold a point within reach of the centre: a cell
     * |d| cells away is at least (|d| - 1) cell edges away along that axis */
    double c2 = g->cell * g->cell, reach2 = reach * reach;
    for (int64_t dz = -k; dz <= k; dz++) {
        double gz = (double)(llabs(dz) > 0 ? llabs(dz) - 1 : 0);
        for (int64_t dy = -k; dy <= k; dy++) {
            double gy = (double)(llabs(dy) > 0 ? llabs(dy) - 1 : 0);
            double rest = reach2 - (gz * gz + gy * gy) * c2;
            if (rest < 0) continue;
            int64_t kx = k; /* (at k <= 2 pruning saves nothing: visit the whole row) */
            if (k > 2) {
                kx = (int64_t)ceil(sqrt(rest) / g->cell) + 1;
                if (kx > k) kx = k;
            }
            for (int64_t dx = -kx; dx <= kx; dx++) {
                int64_t qx = g->cx[i] + dx, qy = g->cy[i] + dy, qz = g->cz[i] + dz;
                size_t h = cell_hash(qx, qy, qz, g->nb);
                const uint64_t key = cell_key(qx, qy, qz);
                for (int32_t s = g->bstart[h]; s < g->bstart[h + 1]; s++) {
                    if (g->ekey[s] != key) continue;
                    int32_t j = g->border[s];
                    if (!owns(xr, i, j)) continue;
                    const double *const pj = xr + 4 * (size_t)j;
                    double ex = pi[0] - pj[0], ey = pi[1] - pj[1], ez = pi[2] - pj[2];
                    double cut = pi[3] + pj[3] + cut_extra;
                    if (ex * ex + ey * ey + ez * ez >= cut * cut) continue;
                    if (b->n == b->cap) {
                        size_t cap = b->cap ? 2 * b->cap : 1024;
                        int32_t *q = realloc(b->j, cap * sizeof *q);
                        if (!q) {
                            b->fail = 1;
                            return found;
                        }
                        b->j = q, b->cap = cap;
                    }
                    b->j[b->n++] = j;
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

int neigh_build(neigh_t *nl, size_t n, const double *xr, double cell, double cut_extra,
                err_t *e)
{
    if (!(cell > 0.0)) return err_set(e, ERR_RUNTIME, "neigh: cell size must be positive");
    nl->cell = cell;
    if (n != nl->scratch_n) {
        nl->scratch_n = 0; /* until every scratch array is there */
        ERR_TRY(grid_alloc(&nl->fine, n, e));
        ERR_TRY(grid_alloc(&nl->coarse, n, e));
        ERR_TRY(grow((void **)&nl->cnt, n + 1, sizeof(int32_t), e, "pair counts"));
        ERR_TRY(grow((void **)&nl->first, n, sizeof(int64_t), e, "pair offsets"));
        ERR_TRY(grow((void **)&nl->owner, n, sizeof(int32_t), e, "pair owners"));
        ERR_TRY(grow((void **)&nl->start, n + 1, sizeof(int32_t), e, "incidences"));
        nl->scratch_n = n;
    }
    int nt = omp_get_max_threads();
    if (nt > nl->ntb) {
        neigh_buf *tb = realloc(nl->tb, (size_t)nt * sizeof *tb);
        if (!tb) return err_set(e, ERR_RUNTIME, "out of memory for %d pair buffers", nt);
        memset(tb + nl->ntb, 0, (size_t)(nt - nl->ntb) * sizeof *tb);
        nl->tb = tb, nl->ntb = nt;
    }
    nl->n = n;
    double rmax = 0.0;
    for (size_t i = 0; i < n; i++) {
        /* A NaN or runaway position would make its cell index undefined
         * (a signed overflow in the search): refuse it here, by grain. */
        const double *p = xr + 4 * i;
        int bad = !(isfinite(p[3]) && p[3] >= 0.0);
        for (int a = 0; a < 3 && !bad; a++) bad = !(fabs(p[a] / cell) < NEIGH_MAX_CELL_INDEX);
        if (bad)
            return err_set(e, ERR_RUNTIME, "neigh: grain %zu at (%g, %g, %g) m, radius %g m: "
                                           "not a finite place in the search grid", i, p[0], p[1],
                           p[2], p[3]);
        if (p[3] > rmax) rmax = p[3];
    }
    nl->fine.cell = cell;
    nl->coarse.cell = COARSE_REACH_FRACTION * (2.0 * rmax + cut_extra);
    if (nl->coarse.cell < COARSE_MIN_RATIO * cell) nl->coarse.cell = 0.0;
    {
        size_t nbmax = nl->fine.nb > nl->coarse.nb ? nl->fine.nb : nl->coarse.nb;
        int32_t *cur = malloc(nbmax * sizeof(int32_t));
        if (!cur) return err_set(e, ERR_RUNTIME, "out of memory for bucket cursors");
        grid_fill(&nl->fine, n, xr, cur);
        if (nl->coarse.cell > 0.0) grid_fill(&nl->coarse, n, xr, cur);
        free(cur);
    }
    /* one search per grain, into its thread's buffer, in whichever grid
     * visits fewer cells and candidates */
    const neigh_grid *fine = &nl->fine, *coarse = nl->coarse.cell > 0.0 ? &nl->coarse : NULL;
    int32_t *cnt = nl->cnt;
    for (int t = 0; t < nt; t++) nl->tb[t].n = 0, nl->tb[t].fail = 0;
#pragma omp parallel
    {
        neigh_buf *b = &nl->tb[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 64)
        for (size_t i = 0; i < n; i++) {
            double reach = 2.0 * xr[4 * i + 3] + cut_extra;
            const neigh_grid *g = fine;
            if (coarse && grid_cells(coarse, reach) * (1.0 + coarse->occupancy) <
                              grid_cells(fine, reach) * (1.0 + fine->occupancy))
                g = coarse;
            nl->first[i] = (int64_t)b->n;
            nl->owner[i] = omp_get_thread_num();
            cnt[i] = (int32_t)search(g, (int32_t)i, xr, cut_extra, b);
        }
    }
    for (int t = 0; t < nt; t++)
        if (nl->tb[t].fail) return err_set(e, ERR_RUNTIME, "out of memory for the pair search");
    size_t np = 0;
    for (size_t i = 0; i < n; i++) {
        int32_t c = cnt[i];
        cnt[i] = (int32_t)np;
        np += (size_t)c;
        if (np > (size_t)INT32_MAX / 2) return err_set(e, ERR_RUNTIME, "neigh: too many pairs");
    }
    cnt[n] = (int32_t)np;
    if (np > nl->cap) {
        size_t cap = np + np / 4 + 16;
        ERR_TRY(grow((void **)&nl->pi, cap, sizeof(int32_t), e, "pairs"));
        ERR_TRY(grow((void **)&nl->pj, cap, sizeof(int32_t), e, "pairs"));
        ERR_TRY(grow((void **)&nl->inc, 2 * cap, sizeof(int32_t), e, "incidences"));
        ERR_TRY(grow((void **)&nl->slot, 2 * cap, sizeof(int32_t), e, "incidences"));
        nl->cap = cap;
    }
    nl->np = np;
    /* each grain's partners, sorted by index */
#pragma omp parallel for schedule(dynamic, 64)
    for (size_t i = 0; i < n; i++) {
        size_t c = (size_t)(cnt[i + 1] - cnt[i]);
        if (!c) continue;
        int32_t *o = nl->pj + cnt[i];
        memcpy(o, nl->tb[nl->owner[i]].j + nl->first[i], c * sizeof *o);
        qsort(o, c, sizeof *o, cmp_i32);
        for (size_t q = 0; q < c; q++) nl->pi[cnt[i] + q] = (int32_t)i;
    }
    /* incidences per grain, in pair order */
    memset(nl->start, 0, (n + 1) * sizeof(int32_t));
    for (size_t k = 0; k < np; k++) {
        nl->start[nl->pi[k] + 1]++;
        nl->start[nl->pj[k] + 1]++;
    }
    for (size_t i = 0; i < n; i++) nl->start[i + 1] += nl->start[i];
    int32_t *fill = cnt; /* reused as cursors */
    memcpy(fill, nl->start, (n + 1) * sizeof(int32_t));
    for (size_t k = 0; k < np; k++) {
        nl->slot[2 * k] = fill[nl->pi[k]];
        nl->inc[fill[nl->pi[k]]++] = (int32_t)(2 * k);
        nl->slot[2 * k + 1] = fill[nl->pj[k]];
        nl->inc[fill[nl->pj[k]]++] = (int32_t)(2 * k + 1);
    }
    return ERR_OK;
}
