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

/* neigh_update marks the fine cells within this many cells of each moved
 * grain; grains whose search spans more cells than that always search
 * again.  A tuning constant: the list is exact for any value >= 1. */
#define NEIGH_MARK_CELLS 2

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
    free(nl->pi2);
    free(nl->pj2);
    free(nl->ostart);
    free(nl->searched);
    free(nl->kept);
    grid_free(&nl->mfine);
    grid_free(&nl->mcoarse);
    free(nl->nstart);
    free(nl->mlist);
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

/* Slack of axis_gap, in cell edges: far above the rounding of a position's
 * cell (floor of x / cell) and of its place in the cell, so that a cell that
 * could hold a partner is never skipped (a tuning constant: the list is exact
 * for any value >= 0 that covers the rounding; it only visits more cells). */
#define NEIGH_GAP_SLACK 1e-9

/* A lower bound (in cell edges) of the distance along one axis from a point
 * at u (its place in its cell, 0..1) to the cell d cells away. */
static inline double axis_gap(double u, int64_t d)
{
    double g = d > 0 ? (double)d - u : d < 0 ? u + (double)(-d) - 1.0 : 0.0;
    g -= NEIGH_GAP_SLACK;
    return g > 0.0 ? g : 0.0;
}

/* Append the partners of grain i found in grid g to b (the pairs i owns,
 * within reach = 2 r_i + cut_extra); returns how many.  cg holds the cell of
 * i (g itself, or the full grid of which g holds a subset). */
static size_t search(const neigh_grid *g, const neigh_grid *cg, int32_t i, const double *xr,
                     double cut_extra, double reach, neigh_buf *b)
{
    const double *const pi = xr + 4 * (size_t)i;
    int64_t k = (int64_t)ceil(reach / g->cell);
    size_t found = 0;
    /* only cells that can hold a point within reach of the centre: a cell
     * |d| cells away is at least (|d| - 1) cell edges away along that axis */
    double c2 = g->cell * g->cell, reach2 = reach * reach;
    /* where the centre sits in its cell (0..1 per axis), for the exact gap
     * to each neighbouring cell along each axis (in cell edges) */
    const double u[3] = {pi[0] / g->cell - (double)cg->cx[i], pi[1] / g->cell - (double)cg->cy[i],
                         pi[2] / g->cell - (double)cg->cz[i]};
    for (int64_t dz = -k; dz <= k; dz++) {
        double gz = (double)(llabs(dz) > 0 ? llabs(dz) - 1 : 0);
        const double az = axis_gap(u[2], dz);
        for (int64_t dy = -k; dy <= k; dy++) {
            double gy = (double)(llabs(dy) > 0 ? llabs(dy) - 1 : 0);
            double rest = reach2 - (gz * gz + gy * gy) * c2;
            if (rest < 0) continue;
            const double ay = axis_gap(u[1], dy);
            /* the exact gaps: what is left of the reach for the x axis */
            const double restx = reach2 - (az * az + ay * ay) * c2;
            if (restx < 0) continue;
            int64_t kx = k; /* (at k <= 2 pruning saves nothing: visit the whole row) */
            if (k > 2) {
                kx = (int64_t)ceil(sqrt(rest) / g->cell) + 1;
                if (kx > k) kx = k;
            }
            for (int64_t dx = -kx; dx <= kx; dx++) {
                const double ax = axis_gap(u[0], dx);
                if (ax * ax * c2 > restx) continue; /* no point of that cell is within reach */
                int64_t qx = cg->cx[i] + dx, qy = cg->cy[i] + dy, qz = cg->cz[i] + dz;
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

/* What both builds share: the scratch for n grains, one partner buffer per
 * thread, every position checked, both grids filled; *rmax the largest
 * radius (m). */
static int prepare(neigh_t *nl, size_t n, const double *xr, double cell, double cut_extra,
                   double *rmax_out, err_t *e)
{
    if (!(cell > 0.0)) return err_set(e, ERR_RUNTIME, "neigh: cell size must be positive");
    if (n != nl->scratch_n) {
        nl->scratch_n = 0; /* until every scratch array is there */
        nl->built = 0;
        ERR_TRY(grid_alloc(&nl->fine, n, e));
        ERR_TRY(grid_alloc(&nl->coarse, n, e));
        ERR_TRY(grow((void **)&nl->cnt, n + 1, sizeof(int32_t), e, "pair counts"));
        ERR_TRY(grow((void **)&nl->ostart, n + 1, sizeof(int32_t), e, "pair offsets"));
        ERR_TRY(grow((void **)&nl->searched, n, 1, e, "search flags"));
        ERR_TRY(grow((void **)&nl->kept, n + 1, sizeof(int32_t), e, "pair counts"));
        ERR_TRY(grow((void **)&nl->nstart, n + 1, sizeof(int32_t), e, "pair offsets"));
        ERR_TRY(grow((void **)&nl->mlist, n, sizeof(int32_t), e, "moved grains"));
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
    for (int t = 0; t < nl->ntb; t++) nl->tb[t].n = 0, nl->tb[t].fail = 0;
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
    size_t nbmax = nl->fine.nb > nl->coarse.nb ? nl->fine.nb : nl->coarse.nb;
    int32_t *cur = malloc(nbmax * sizeof(int32_t));
    if (!cur) return err_set(e, ERR_RUNTIME, "out of memory for bucket cursors");
    grid_fill(&nl->fine, n, xr, cur);
    if (nl->coarse.cell > 0.0) grid_fill(&nl->coarse, n, xr, cur);
    free(cur);
    *rmax_out = rmax;
    return ERR_OK;
}

/* The grid in which a search of this reach visits fewer cells and candidates. */
static const neigh_grid *pick_from(const neigh_grid *fine, const neigh_grid *coarse,
                                   double reach)
{
    if (coarse->cell > 0.0 && grid_cells(coarse, reach) * (1.0 + coarse->occupancy) <
                                  grid_cells(fine, reach) * (1.0 + fine->occupancy))
        return coarse;
    return fine;
}

static const neigh_grid *pick_grid(const neigh_t *nl, double reach)
{
    return pick_from(&nl->fine, &nl->coarse, reach);
}

/* Grid sub holds the m grains of list, in the cells of grid full (the same
 * cell edge): bstart, border and ekey only; cells come from full. */
static int grid_fill_sub(neigh_grid *sub, const neigh_grid *full, const int32_t *list, size_t m,
                         err_t *e)
{
    sub->cell = full->cell;
    if (!(full->cell > 0.0)) return ERR_OK;
    size_t nb = 1;
    while (nb < 2 * m) nb <<= 1;
    if (nb > sub->nb) {
        sub->nb = 0;
        ERR_TRY(grow((void **)&sub->bstart, nb + 1, sizeof(int32_t), e, "cell buckets"));
        ERR_TRY(grow((void **)&sub->cx, nb, sizeof(int64_t), e, "bucket cursors"));
        sub->nb = nb;
    }
    if (m > sub->cap) {
        ERR_TRY(grow((void **)&sub->border, m, sizeof(int32_t), e, "cell entries"));
        ERR_TRY(grow((void **)&sub->ekey, m, sizeof(uint64_t), e, "cell keys"));
        sub->cap = m;
    }
    nb = sub->nb;
    memset(sub->bstart, 0, (nb + 1) * sizeof(int32_t));
    for (size_t q = 0; q < m; q++) {
        const int32_t i = list[q];
        sub->bstart[cell_hash(full->cx[i], full->cy[i], full->cz[i], nb) + 1]++;
    }
    size_t used = 0;
    for (size_t b = 0; b < nb; b++) {
        used += sub->bstart[b + 1] > 0;
        sub->bstart[b + 1] += sub->bstart[b];
    }
    sub->occupancy = used ? (double)m / (double)used : 0.0;
    int64_t *cur = sub->cx; /* the bucket cursors (sub has no cells of its own) */
    for (size_t b = 0; b < nb; b++) cur[b] = sub->bstart[b];
    for (size_t q = 0; q < m; q++) {
        const int32_t i = list[q];
        size_t slot = (size_t)cur[cell_hash(full->cx[i], full->cy[i], full->cz[i], nb)]++;
        sub->border[slot] = i;
        sub->ekey[slot] = cell_key(full->cx[i], full->cy[i], full->cz[i]);
    }
    return ERR_OK;
}

static int pair_room(neigh_t *nl, size_t np, err_t *e)
{
    if (np > (size_t)INT32_MAX / 2) return err_set(e, ERR_RUNTIME, "neigh: too many pairs");
    if (np <= nl->cap) return ERR_OK;
    size_t cap = np + np / 4 + 16;
    ERR_TRY(grow((void **)&nl->pi, cap, sizeof(int32_t), e, "pairs"));
    ERR_TRY(grow((void **)&nl->pj, cap, sizeof(int32_t), e, "pairs"));
    ERR_TRY(grow((void **)&nl->pi2, cap, sizeof(int32_t), e, "pairs"));
    ERR_TRY(grow((void **)&nl->pj2, cap, sizeof(int32_t), e, "pairs"));
    ERR_TRY(grow((void **)&nl->inc, 2 * cap, sizeof(int32_t), e, "incidences"));
    ERR_TRY(grow((void **)&nl->slot, 2 * cap, sizeof(int32_t), e, "incidences"));
    nl->cap = cap;
    return ERR_OK;
}

/* The incidences per grain, in pair order (pi, pj and np set). */
static void finish_csr(neigh_t *nl, size_t n)
{
    const size_t np = nl->np;
    memset(nl->start, 0, (n + 1) * sizeof(int32_t));
    for (size_t k = 0; k < np; k++) {
        nl->start[nl->pi[k] + 1]++;
        nl->start[nl->pj[k] + 1]++;
    }
    for (size_t i = 0; i < n; i++) nl->start[i + 1] += nl->start[i];
    int32_t *fill = nl->cnt; /* reused as cursors */
    memcpy(fill, nl->start, (n + 1) * sizeof(int32_t));
    for (size_t k = 0; k < np; k++) {
        nl->slot[2 * k] = fill[nl->pi[k]];
        nl->inc[fill[nl->pi[k]]++] = (int32_t)(2 * k);
        nl->slot[2 * k + 1] = fill[nl->pj[k]];
        nl->inc[fill[nl->pj[k]]++] = (int32_t)(2 * k + 1);
    }
    nl->n = n;
    nl->built = 1;
}

int neigh_build(neigh_t *nl, size_t n, const double *xr, double cell, double cut_extra,
                err_t *e)
{
    double rmax;
    nl->built = 0;
    ERR_TRY(prepare(nl, n, xr, cell, cut_extra, &rmax, e));
    nl->cell = cell, nl->cut = cut_extra;
    nl->partial = 0;
    /* one search per grain, into its thread's buffer, in whichever grid
     * visits fewer cells and candidates */
    int32_t *cnt = nl->cnt;
#pragma omp parallel
    {
        neigh_buf *b = &nl->tb[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 64)
        for (size_t i = 0; i < n; i++) {
            double reach = 2.0 * xr[4 * i + 3] + cut_extra;
            nl->first[i] = (int64_t)b->n;
            nl->owner[i] = omp_get_thread_num();
            const neigh_grid *g = pick_grid(nl, reach);
            cnt[i] = (int32_t)search(g, g, (int32_t)i, xr, cut_extra, reach, b);
        }
    }
    for (int t = 0; t < nl->ntb; t++)
        if (nl->tb[t].fail) return err_set(e, ERR_RUNTIME, "out of memory for the pair search");
    size_t np = 0;
    for (size_t i = 0; i < n; i++) {
        int32_t c = cnt[i];
        nl->ostart[i] = cnt[i] = (int32_t)np;
        np += (size_t)c;
        if (np > (size_t)INT32_MAX / 2) return err_set(e, ERR_RUNTIME, "neigh: too many pairs");
    }
    nl->ostart[n] = cnt[n] = (int32_t)np;
    ERR_TRY(pair_room(nl, np, e));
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
    finish_csr(nl, n);
    return ERR_OK;
}

int neigh_update(neigh_t *nl, size_t n, const double *xr, const uint8_t *moved, double cell,
                 double cut_extra, err_t *e)
{
    if (!nl->built || n != nl->n || n != nl->scratch_n || cell != nl->cell ||
        cut_extra != nl->cut)
        return neigh_build(nl, n, xr, cell, cut_extra, e);
    double rmax;
    nl->built = 0;
    ERR_TRY(prepare(nl, n, xr, cell, cut_extra, &rmax, e));
    /* The pairs of two unmoved grains are as they were.  A moved grain
     * searches all its pairs in the full grids; an unmoved one keeps its
     * unmoved partners and looks for moved ones in grids that hold only the
     * moved grains (few, so mostly empty cells).  An unmoved grain whose
     * search spans at most NEIGH_MARK_CELLS fine cells each way, with no
     * moved grain that close, has no moved partner and does not look.  The
     * marks are per hash bucket: a bucket shared with a marked cell only
     * makes a grain look needlessly. */
    size_t nm = 0;
    for (size_t i = 0; i < n; i++)
        if (moved[i]) nl->mlist[nm++] = (int32_t)i;
    ERR_TRY(grid_fill_sub(&nl->mfine, &nl->fine, nl->mlist, nm, e));
    ERR_TRY(grid_fill_sub(&nl->mcoarse, &nl->coarse, nl->mlist, nm, e));
    const neigh_grid *fine = &nl->fine;
    const int64_t km = NEIGH_MARK_CELLS;
    uint8_t *mark = calloc(fine->nb, 1);
    if (!mark) return err_set(e, ERR_RUNTIME, "out of memory for the cell marks");
    for (size_t q = 0; q < nm; q++) {
        const int32_t i = nl->mlist[q];
        for (int64_t dz = -km; dz <= km; dz++)
            for (int64_t dy = -km; dy <= km; dy++)
                for (int64_t dx = -km; dx <= km; dx++)
                    mark[cell_hash(fine->cx[i] + dx, fine->cy[i] + dy, fine->cz[i] + dz,
                                   fine->nb)] = 1;
    }
    /* searched: 2 moved (all pairs anew), 1 unmoved looking for moved
     * partners, 0 neither */
    uint8_t *searched = nl->searched;
    size_t ns = 0;
    for (size_t i = 0; i < n; i++) {
        const double reach = 2.0 * xr[4 * i + 3] + cut_extra;
        searched[i] = moved[i] ? 2
                      : ceil(reach / cell) > (double)km ||
                                mark[cell_hash(fine->cx[i], fine->cy[i], fine->cz[i], fine->nb)]
                          ? 1
                          : 0;
        if (searched[i]) nl->mlist[ns++] = (int32_t)i; /* (the moved list is in the grids now) */
    }
    free(mark);
    int32_t *cnt = nl->cnt, *kept = nl->kept, *nst = nl->nstart;
    /* kept: the unmoved partners an unmoved owner keeps */
    for (size_t a = 0; a < n; a++) {
        int32_t c = 0;
        if (!moved[a])
            for (int32_t k = nl->ostart[a]; k < nl->ostart[a + 1]; k++) c += !moved[nl->pj[k]];
        kept[a] = c;
        cnt[a] = 0;
    }
    const neigh_grid *mcoarse = nl->mcoarse.cell > 0.0 ? &nl->mcoarse : NULL;
#pragma omp parallel
    {
        neigh_buf *b = &nl->tb[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 64)
        for (size_t q = 0; q < ns; q++) {
            const int32_t i = nl->mlist[q];
            double reach = 2.0 * xr[4 * (size_t)i + 3] + cut_extra;
            nl->first[i] = (int64_t)b->n;
            nl->owner[i] = omp_get_thread_num();
            const neigh_grid *g;
            if (searched[i] == 2) g = pick_grid(nl, reach);
            else g = mcoarse ? pick_from(&nl->mfine, mcoarse, reach) : &nl->mfine;
            const neigh_grid *cg = g == &nl->mfine ? &nl->fine : g == mcoarse ? &nl->coarse : g;
            cnt[i] = (int32_t)search(g, cg, i, xr, cut_extra, reach, b);
        }
    }
    for (int t = 0; t < nl->ntb; t++)
        if (nl->tb[t].fail) return err_set(e, ERR_RUNTIME, "out of memory for the pair search");
    size_t np = 0;
    for (size_t a = 0; a < n; a++) {
        nst[a] = (int32_t)np;
        np += (size_t)kept[a] + (size_t)cnt[a];
        if (np > (size_t)INT32_MAX / 2) return err_set(e, ERR_RUNTIME, "neigh: too many pairs");
    }
    nst[n] = (int32_t)np;
    ERR_TRY(pair_room(nl, np, e));
    /* the new owner segments: the kept partners (ascending as they were),
     * then those found, the whole segment sorted when some were found */
#pragma omp parallel for schedule(dynamic, 256)
    for (size_t a = 0; a < n; a++) {
        const int32_t s0 = nst[a], s1 = nst[a + 1];
        int32_t *o = nl->pj2 + s0, w = 0;
        if (!moved[a])
            for (int32_t k = nl->ostart[a]; k < nl->ostart[a + 1]; k++)
                if (!moved[nl->pj[k]]) o[w++] = nl->pj[k];
        if (cnt[a] > 0) {
            memcpy(o + w, nl->tb[nl->owner[a]].j + nl->first[a], (size_t)cnt[a] * sizeof *o);
            qsort(o, (size_t)(s1 - s0), sizeof *o, cmp_i32);
        }
        for (int32_t k = s0; k < s1; k++) nl->pi2[k] = (int32_t)a;
    }
    int32_t *t;
    t = nl->pi, nl->pi = nl->pi2, nl->pi2 = t;
    t = nl->pj, nl->pj = nl->pj2, nl->pj2 = t;
    memcpy(nl->ostart, nst, (n + 1) * sizeof(int32_t));
    nl->np = np;
    nl->partial = ns ? ns : 1;
    finish_csr(nl, n);
    return ERR_OK;
}
