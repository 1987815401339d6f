/* rsigma: the equivalent radius of a cluster of spheres from its
 * orientation-averaged projected area (docs/projectiles.md).
 *
 *   R_sigma = sqrt(sigma / pi),  sigma = <A(d)> over isotropic directions d,
 *
 * where A(d) is the area of the union of the disks that the spheres cast on
 * the plane perpendicular to d (physics.md §5; the paper's definition).  A
 * single sphere gives R_sigma = r exactly.  Two pieces, each a knob:
 *
 *  - directions: a Fibonacci (golden-angle) set of n points on the sphere,
 *    deterministic, so no random stream is needed (Gonzalez 2010, Math.
 *    Geosci. 42, 49, "Measurement of areas on a sphere using Fibonacci and
 *    latitude-longitude lattices");
 *  - the area of a union of disks, chosen by name from rsigma_methods():
 *    "exact" (the boundary-arc integral of Green's theorem over the uncovered
 *    arcs of every circle: exact up to rounding) or "scanline" (exact chord
 *    lengths on rows spaced r_min / rows_per_radius: a controlled
 *    discretisation, kept as an independent cross-check).
 */
#ifndef DUSTRIM_RSIGMA_H
#define DUSTRIM_RSIGMA_H

#include <stddef.h>

#include "err.h"

/* Area of the union of n disks (centres x, y, radii r); resolution is the
 * scanline method's rows per smallest radius (ignored by "exact"). */
typedef int (*rsigma_area_fn)(const double *x, const double *y, const double *r, size_t n,
                              double resolution, double *area, err_t *e);

typedef struct {
    const char *name;
    const char *doc;
    rsigma_area_fn area;
} rsigma_method;

/* The table of area methods; rsigma_find returns NULL for an unknown name. */
const rsigma_method *rsigma_methods(size_t *n);
const rsigma_method *rsigma_find(const char *name);

typedef struct {
    const rsigma_method *method;  /* area of a union of disks */
    long orientations;            /* 1, number of Fibonacci directions */
    double rows_per_radius;       /* 1, scanline rows per smallest radius */
} rsigma_params;

/* Direction k of the n-point Fibonacci set (unit vector). */
void rsigma_direction(long k, long n, double d[3]);

/* Area of the union of n disks, exactly (boundary arcs). */
int rsigma_area_exact(const double *x, const double *y, const double *r, size_t n,
                      double resolution, double *area, err_t *e);

/* Area of the union of n disks by scanlines. */
int rsigma_area_scanline(const double *x, const double *y, const double *r, size_t n,
                         double resolution, double *area, err_t *e);

/* Projected area of spheres (pos n x 3, radius) along the unit direction d. */
int rsigma_projected_area(const rsigma_params *p, const double *pos, const double *radius,
                          size_t n, const double d[3], double *area, err_t *e);

/* R_sigma (m) and the mean projected area sigma (m^2; may be NULL).  One
 * sphere returns its radius exactly. */
int rsigma_compute(const rsigma_params *p, const double *pos, const double *radius, size_t n,
                   double *r_sigma, double *sigma, err_t *e);

#endif
