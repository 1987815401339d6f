/* rim: thickness, porosity and mass of a rim patch, with the paper's
 * definitions (section 3):
 *  - thickness: the height above the chondrule surface below which 95 % of
 *    the rim mass lies.  Each grain's mass is spread over its own volume, so
 *    the fraction of grain i below height h is the volume of a spherical cap,
 *    t^2 (3 - 2 t) with t = (h - (h_i - r_i)) / (2 r_i) clipped to [0, 1]
 *    (h_i = |p_i - c| - R_ch, the height of the centre); h is found by
 *    bisection to round-off, so the result is exact for the model.
 *  - porosity: the empty fraction of the region between the chondrule
 *    surface and the shell at the thickness, inside the coaxial cylinder of
 *    half the pile radius.  Estimated with Sobol quasi-random points
 *    (GSL qrng), weighted by the local shell depth; with the default 2^17
 *    points the error is below 1e-3 (tests/test_rim.c).
 * Frame: docs/data.md (chondrule centre at (0,0,-R_ch), pile axis +z). */
#ifndef DUSTRIM_RIM_H
#define DUSTRIM_RIM_H

#include <stddef.h>

#include "err.h"

typedef struct {
    double chondrule_radius;  /* m, R_ch */
    double pile_radius;       /* m, radial extent of the patch */
    double mass_fraction;     /* 1, share of the mass under the thickness (paper: 0.95) */
    double core_fraction;     /* 1, porosity cylinder radius / pile radius (paper: 0.5) */
    long samples;             /* 1, quasi-random points for the porosity */
} rim_geom;

typedef struct {
    double thickness;         /* m */
    double porosity;          /* 1 */
    double mass;              /* kg, mass of the grains counted */
    size_t count;             /* 1, grains counted */
} rim_state;

/* Measure the rim made of grains i with keep[i] != 0 (keep NULL: all).
 * pos is n x 3 (m), r (m), m (kg). */
int rim_measure(const rim_geom *g, const double *pos, const double *r, const double *m,
                const unsigned char *keep, size_t n, rim_state *out, err_t *e);

/* Porosity of the region up to a given thickness (m). */
int rim_porosity_at(const rim_geom *g, const double *pos, const double *r,
                    const unsigned char *keep, size_t n, double thickness, double *porosity,
                    err_t *e);

/* Height of a point above the chondrule surface (m). */
double rim_height(const rim_geom *g, const double *p);

#endif
