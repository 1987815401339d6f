/* valid: value checks of what a reader loaded (issue 16, "values not
 * checked").  Every HDF5 reader checks the shape, finiteness and range of
 * what it read before anything is computed from it, and names the file,
 * the dataset and the row in its one-line error ("FILE: DATASET row R: ...").
 * Each check returns ERR_OK or ERR_INPUT. */
#ifndef DUSTRIM_VALID_H
#define DUSTRIM_VALID_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"

/* Shape of a dataset read with rank `rank` and extents d: rows must be
 * `rows` and (rank 2) the second extent `cols`. */
int valid_shape(const char *file, const char *dset, int rank, const size_t *d, size_t rows,
                size_t cols, err_t *e);

/* Every one of n x width values finite and in [lo, hi] (lo excluded when
 * lo_open: "must be > lo").  Pass -INFINITY / INFINITY for no bound. */
int valid_reals(const char *file, const char *dset, const double *x, size_t n, size_t width,
                double lo, int lo_open, double hi, err_t *e);

/* Every one of n integers in [lo, hi]. */
int valid_ints(const char *file, const char *dset, const int64_t *x, size_t n, int64_t lo,
               int64_t hi, err_t *e);

/* Rows offset[k] .. offset[k]+count[k]-1 of the owner column dset all hold
 * k, for the m groups named by group ("pile", "projectile"); the error
 * names the row, its value and the group it lies in (from the index
 * datasets index_dsets, e.g. "/piles/offset, /piles/count"). */
int valid_owners(const char *file, const char *dset, const char *group, const char *index_dsets,
                 const int64_t *owner, const int64_t *offset, const int64_t *count, size_t m,
                 err_t *e);

/* No two of the n spheres (centres pos, n x 3; radii r) overlap by more
 * than rel_tol of the sum of their radii (touching spheres, as deposition
 * and aggregation place them, pass).  A hashed grid of cells of the largest
 * diameter makes it O(n).  `what` names the set ("pile 3"); the error names
 * both rows (first + offset). */
int valid_no_overlap(const char *file, const char *dset, const char *what, const double *pos,
                     const double *r, size_t n, size_t offset, double rel_tol, err_t *e);

/* A scalar attribute finite and > 0. */
int valid_positive(const char *file, const char *name, double v, err_t *e);

#endif
