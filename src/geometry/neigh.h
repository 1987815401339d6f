/* neigh: the Verlet pair list of a polydisperse sphere packing, built from
 * hashed cell grids.  Each pair is found once, by its larger grain (equal
 * radii: the lower index), which searches only grains not larger than itself
 * within R_i + R_j + cut_extra.  Two grids: the fine one (cell about two
 * median radii), where the many small grains look at 27 cells, and a coarse
 * one (cell about the largest grain's reach / 2) that a big grain uses when
 * visiting its candidates there is cheaper than sweeping thousands of empty
 * fine cells.  Which grid finds a pair does not matter: the list holds
 * exactly the pairs within the cut, sorted by (i, j), so it is the same
 * whatever the grids or the thread count.  Cells are hashed (no bounding
 * box): grains flying far away cost nothing.  Each grain's incidences (CSR)
 * are sorted by pair index: the force sums are in a fixed order. */
#ifndef DUSTRIM_NEIGH_H
#define DUSTRIM_NEIGH_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"

/* One hashed grid (scratch of neigh_build). */
typedef struct {
    double cell;             /* m, cell edge (0: grid not built) */
    size_t nb;               /* 1, hash buckets (power of two) */
    int32_t *bstart;         /* 1, nb + 1 bucket offsets into border */
    int32_t *border;         /* 1, grains sorted by bucket (stable in index) */
    int64_t *cx, *cy, *cz;   /* 1, each grain's cell */
    uint64_t *ekey;          /* 1, the cell key (neigh.c, cell_key) of each entry of border */
    double occupancy;        /* 1, grains per occupied bucket */
    size_t cap;              /* 1, entries border and ekey can hold (subset grids) */
} neigh_grid;

/* One thread's partner buffer (scratch of neigh_build). */
typedef struct {
    int32_t *j;              /* 1, partners found, grain after grain */
    size_t n, cap;           /* 1, used / allocated */
    int fail;                /* 1, out of memory */
} neigh_buf;

typedef struct {
    size_t np, cap;          /* 1, pairs in use / allocated */
    int32_t *pi, *pj;        /* 1, the pair's grains (pi the larger or equal-lower-index) */
    size_t n;                /* 1, grains the CSR was built for */
    int32_t *start;          /* 1, n + 1 offsets into inc */
    int32_t *inc;            /* 1, 2 np incidences: pair index * 2 + role (0: i, 1: j) */
    int32_t *slot;           /* 1, 2 np: where pair k's incidences sit in inc (2k: i, 2k + 1: j) */
    double cell;             /* m, fine cell edge */
    double cut;              /* m, the cut_extra of the last build */
    int built;               /* 1, the list holds the pairs of the last build or update */
    size_t partial;          /* 1, grains searched by the last neigh_update, at least 1 (0: the
                                last was a full build) */
    int32_t *ostart;         /* 1, n + 1: where each grain's owned pairs start (pairs are sorted
                                by owner) */
    /* scratch */
    int32_t *pi2, *pj2;      /* 1, cap: the list being assembled by neigh_update */
    uint8_t *searched;       /* 1, n: how neigh_update searched each grain (2: all its pairs,
                                1: its moved partners, 0: not) */
    int32_t *kept;           /* 1, n + 1: unmoved partners each owner keeps (neigh_update) */
    neigh_grid mfine, mcoarse; /* the moved grains alone, in the cells of fine and coarse */
    int32_t *nstart;         /* 1, n + 1: the new owner offsets */
    int32_t *mlist;          /* 1, n: the grains neigh_update searches */
    neigh_grid fine, coarse;
    int32_t *cnt;            /* 1, n + 1: partners per searching grain, then offsets */
    int64_t *first;          /* 1, n: where grain i's partners start in its thread's buffer */
    int32_t *owner;          /* 1, n: the thread that searched grain i */
    neigh_buf *tb;           /* 1, one buffer per thread */
    int ntb;                 /* 1, buffers */
    size_t scratch_n;        /* 1, grains the scratch holds */
} neigh_t;

void neigh_init(neigh_t *nl);
void neigh_free(neigh_t *nl);

/* Build the list of pairs with |x_i - x_j| < r_i + r_j + cut_extra.  xr holds
 * 4 doubles per grain: x, y, z (m) and r (m).  cell is the fine cell edge
 * (m, > 0); typically 2 * median radius + cut_extra. */
int neigh_build(neigh_t *nl, size_t n, const double *xr, double cell, double cut_extra,
                err_t *e);

/* The same list as neigh_build, for positions of which only the grains
 * with moved[i] != 0 changed since the last build or update (same n, radii,
 * cell and cut_extra; otherwise this is neigh_build).  Pairs of two unmoved
 * grains are kept (their distance did not change); the moved grains search
 * all their pairs, and the unmoved grains near one search for moved partners
 * among the moved grains alone.  Cheaper than a full build while the moved
 * grains are a small part of the scene. */
int neigh_update(neigh_t *nl, size_t n, const double *xr, const uint8_t *moved, double cell,
                 double cut_extra, err_t *e);

/* Cell coordinates of a point (used for spatial sorting). */
void neigh_cell_of(double cell, double x, double y, double z, int64_t *ix, int64_t *iy,
                   int64_t *iz);

#endif
