/* aggregate: builders of projectiles — single ice monomers and ballistic
 * hit-and-stick aggregates (docs/projectiles.md, physics.md §5).
 *
 * Builders are rows of a table (name, projectile kind, doc, function), chosen
 * by name in agg.conf:
 *   monomer  one sphere of a given radius;
 *   bpca     ballistic particle–cluster aggregation: monomers arrive one by
 *            one on straight lines from random directions and stick where
 *            they first touch (fractal dimension -> 3; Mukai et al. 1992,
 *            A&A 262, 315);
 *   bcca     ballistic cluster–cluster aggregation: clusters of equal (or
 *            nearly equal) monomer count collide pairwise on straight lines
 *            and stick at first contact (D ~ 1.9–2.0; Mukai et al. 1992,
 *            Kempf et al. 1999, Icarus 141, 388);
 *   bam1     the compacted variant: ballistic aggregation with one migration
 *            (Shen, Draine & Johnson 2008, ApJ 689, 260): after its first
 *            contact the arriving monomer rolls over the monomer it hit, in
 *            the direction it was travelling, until it touches a second one.
 * Monomer radii of aggregates follow n(r) dr ∝ r^-slope dr on [r_min, r_max]
 * (Mathis et al. 1977; physics.md §5).  All positions of a finished
 * projectile are relative to its centre of mass.
 */
#ifndef DUSTRIM_AGGREGATE_H
#define DUSTRIM_AGGREGATE_H

#include <stddef.h>
#include <gsl/gsl_rng.h>

#include "err.h"

/* Two monomers touch when their gap is within this fraction of the sum of
 * their radii (placement at contact is exact up to rounding, ~1e-15). */
#define AGGREGATE_CONTACT_RTOL 1e-9

typedef struct {
    double r_min, r_max;  /* m, radius range of the monomers of aggregates */
    double slope;         /* 1, q of n(r) ∝ r^-q (3.5: Mathis et al. 1977) */
    double density;       /* kg/m^3, monomer material (ice: 1000, physics.md §2) */
} aggregate_params;

typedef struct {
    long n;         /* 1, monomer count (aggregates) */
    double radius;  /* m, the radius (single monomers) */
} aggregate_target;

typedef struct {
    size_t n, cap;   /* 1, monomers and allocated rows */
    double *pos;     /* m, n x 3 */
    double *radius;  /* m, n */
} aggregate_t;

typedef int (*aggregate_build_fn)(const aggregate_params *p, aggregate_target t, gsl_rng *r,
                                  aggregate_t *out, err_t *e);

typedef struct {
    const char *name;
    int kind;  /* PROJ_* of projectiles.h */
    const char *doc;
    aggregate_build_fn build;
} aggregate_builder;

const aggregate_builder *aggregate_builders(size_t *n);
const aggregate_builder *aggregate_find(const char *name);

void aggregate_init(aggregate_t *a);
void aggregate_free(aggregate_t *a);

/* The builders (out is reset first; positions end relative to the centre of
 * mass). */
int aggregate_monomer(const aggregate_params *p, aggregate_target t, gsl_rng *r,
                      aggregate_t *out, err_t *e);
int aggregate_bpca(const aggregate_params *p, aggregate_target t, gsl_rng *r, aggregate_t *out,
                   err_t *e);
int aggregate_bcca(const aggregate_params *p, aggregate_target t, gsl_rng *r, aggregate_t *out,
                   err_t *e);
int aggregate_bam1(const aggregate_params *p, aggregate_target t, gsl_rng *r, aggregate_t *out,
                   err_t *e);

/* One radius from n(r) ∝ r^-slope on [r_min, r_max] (inverse CDF). */
double aggregate_draw_radius(const aggregate_params *p, gsl_rng *r);

/* Mass (kg) of the spheres at density rho. */
double aggregate_mass(const aggregate_t *a, double rho);

/* Mass-weighted centre of the spheres (m). */
void aggregate_centre(const aggregate_t *a, double c[3]);

/* Shift the spheres so that their centre of mass is the origin. */
void aggregate_recentre(aggregate_t *a);

/* Radius of gyration (m) about the centre of mass, mass-weighted; with
 * self = 1 it includes each sphere's own (3/5) r^2 (the body's R_g), with
 * self = 0 only the centres (the usual fractal-dimension convention). */
double aggregate_gyration(const aggregate_t *a, int self);

/* Invariants: the largest overlap (r_i + r_j - d) / (r_i + r_j) over all
 * pairs (negative when nothing overlaps), the number of touching pairs (gap
 * within AGGREGATE_CONTACT_RTOL) and whether they join every sphere.  O(n^2). */
int aggregate_check(const aggregate_t *a, double *max_overlap, long *contacts, int *connected,
                    err_t *e);

#endif
