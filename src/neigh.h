/* neigh: the Verlet pair list of a polydisperse sphere packing, built from a
 * hashed cell grid.  Each pair is found once, by its larger grain (equal radii:
 * the lower index), which searches only grains not larger than itself within
 * R_i + R_j + cut_extra: a grain searches cells out to 2 R_i + cut_extra, so
 * the many small grains look at 27 cells and only the few big ones look
 * further; the work stays O(N) for 0.5-10 um monomers and for aggregates of
 * small monomers of any extent.  Cells are hashed (no bounding box), so grains
 * flying far away cost nothing.  Pairs come out sorted by (i, j-order of the
 * search), each particle's incidences (CSR) sorted by pair index: the force
 * sums are in a fixed order whatever the thread count. */
#ifndef DUSTRIM_NEIGH_H
#define DUSTRIM_NEIGH_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"

typedef struct {
    size_t np, cap;          /* 1, pairs in use / allocated */
    int32_t *pi, *pj;        /* 1, the pair's grains (pi the larger or equal-lower-index) */
    size_t n;                /* 1, grains the CSR was built for */
    int32_t *start;          /* 1, n + 1 offsets into inc */
    int32_t *inc;            /* 1, 2 np incidences: pair index * 2 + role (0: i, 1: j) */
    int32_t *slot;           /* 1, 2 np: where pair k's incidences sit in inc (2 k: i, 2 k + 1: j) */
    double cell;             /* m, cell edge */
    /* scratch */
    size_t nb;               /* 1, hash buckets (power of two) */
    int32_t *bstart, *border; /* 1, bucket offsets and grains sorted by bucket */
    int64_t *cx, *cy, *cz;   /* 1, each grain's cell */
    int32_t *cnt;            /* 1, pairs per searching grain */
    size_t scratch_n;        /* 1, grains the scratch holds */
} neigh_t;

void neigh_init(neigh_t *nl);
void neigh_free(neigh_t *nl);

/* Build the list of pairs with |x_i - x_j| < r_i + r_j + cut_extra.  cell is
 * the cell edge (m, > 0); typically 2 * median radius + cut_extra. */
int neigh_build(neigh_t *nl, size_t n, const double *x, const double *y, const double *z,
                const double *r, double cell, double cut_extra, err_t *e);

/* Cell coordinates of a point (used for spatial sorting). */
void neigh_cell_of(double cell, double x, double y, double z, int64_t *ix, int64_t *iy,
                   int64_t *iz);

#endif
