/* deposit: ballistic deposition of porous dust piles (rim patches) on the
 * chondrule surface (docs/piles.md, physics.md section 5).
 *
 * Frame (docs/data.md): pile axis +z, origin on the chondrule surface under
 * the axis, chondrule centre at (0,0,-R_ch).  Grains are spheres of one
 * density with radii drawn from n(r) ~ r^-q on [r_min, r_max] (Mathis et al.
 * 1977: q = 3.5) by the inverse CDF.  Every deposited unit (a monomer, or an
 * aggregate built on the fly) starts above the pile at (x, y) uniform in the
 * pile disk and falls straight along -z until it first touches the chondrule
 * surface or a grain (exact ray-sphere intersection; a 2-D grid of columns
 * keeps the search local).  What happens after first contact is the method:
 *
 *   bpd        hit-and-stick.
 *   bam1       roll over the hit grain, in the vertical plane of steepest
 *              descent, until touching a second grain (Shen, Draine & Johnson
 *              2008, ApJ 689, 260).
 *   bam2       as bam1, then roll over the two grains, along the circle that
 *              keeps both contacts, downhill until touching a third.
 *   aggregate  hit-and-stick deposition of small ballistic particle-cluster
 *              aggregates (BPCA) instead of monomers (Xiang et al. 2019).
 *   fluffy     hit-and-stick deposition of ballistic cluster-cluster
 *              aggregates (BCCA, fractal dimension ~2).
 *
 * Edge cases (the same words are in docs/piles.md):
 *  - first contact with the chondrule surface: the grain sticks there (the
 *    surface is a perfectly sticky substrate; no rolling on it);
 *  - rolling on one grain reaches that grain's equator with no second
 *    contact: the grain stops there, touching only the grain it rolled on
 *    (letting it fall on instead lets small grains trickle through the pores
 *    and packs bam2 piles to porosity ~0.45, far below the paper's range;
 *    docs/piles.md);
 *  - rolling that touches the chondrule surface: the surface is a contact
 *    like a grain (bam1 stops; bam2 rolls on grain + surface);
 *  - bam2 reaching the lowest point of its two-contact circle with no third
 *    contact stops there (two contacts);  a circle with no downhill direction
 *    (the two centres on one vertical) stops at once;
 *  - rolling that would carry the centre out of the pile cylinder stops where
 *    the centre meets the cylinder, still touching the grain(s) it rolled on;
 *  - an aggregate is placed so that every monomer centre is inside the pile
 *    cylinder (its centre of mass is uniform in the disk shrunk by its lateral
 *    extent); an aggregate as wide as the pile is an input error.
 * Every grain therefore touches the surface or an earlier grain when it
 * stops, so the pile is connected, and contacts are placed at exact contact
 * distance (overlaps are round-off only). */
#ifndef DUSTRIM_DEPOSIT_H
#define DUSTRIM_DEPOSIT_H

#include <stddef.h>
#include <stdint.h>
#include <gsl/gsl_rng.h>

#include "err.h"
#include "material.h"
#include "piles.h"
#include "rim.h"

enum { DEPOSIT_BPD, DEPOSIT_BAM1, DEPOSIT_BAM2, DEPOSIT_AGGREGATE, DEPOSIT_FLUFFY,
       DEPOSIT_NMETHODS };

typedef struct {
    double chondrule_radius;  /* m, R_ch */
    double pile_radius;       /* m, radius of the pile cylinder */
    double density;           /* kg/m^3, grain material */
    double r_min, r_max;      /* m, monomer radius range */
    double slope;             /* 1, q of n(r) ~ r^-q */
    long agg_monomers;        /* 1, monomers per BPCA aggregate (method aggregate) */
    long fluffy_monomers;     /* 1, monomers per BCCA aggregate (method fluffy) */
    long max_grains;          /* 1, a pile that needs more grains is a runtime error */
    rim_geom rim;             /* measurement geometry (rim.h) */
} deposit_params;

/* One pile under construction: its grains and the column grid. */
typedef struct {
    size_t n, cap;            /* 1, grains and allocated rows */
    double *pos;              /* m, n x 3 */
    double *r;                /* m */
    double *m;                /* kg */
    size_t units;             /* 1, deposited units (monomers or aggregates) */
    long rolls;               /* 1, bam grains that rolled (diagnostic) */
    long second;              /* 1, of those, rolls that ended at a second contact */
    double cell;              /* m, column width */
    double x0;                /* m, lower corner of the grid in x and y */
    int nc;                   /* 1, columns per side */
    uint32_t **col;           /* per column: indices of grains whose footprint touches it */
    uint32_t *ncol, *capcol;  /* 1, per column: used and allocated entries */
    uint32_t *mark;           /* 1, per grain: last query that saw it (deduplication) */
    uint32_t stamp;           /* 1, current query */
    double *qbuf, *sbuf;      /* m, aggregate scratch: monomer offsets (x3) and radii */
    size_t qcap;              /* 1, scratch rows */
} deposit_pile;

typedef int (*deposit_unit_fn)(const deposit_params *p, deposit_pile *pile, gsl_rng *rng,
                               err_t *e);

typedef struct {
    const char *name;         /* config word and /piles/method code name */
    const char *doc;          /* one sentence for docs and --help */
    deposit_unit_fn unit;     /* deposit one unit (monomer or aggregate) */
} deposit_method;

/* The method table; the row index is the method code stored in piles.h5. */
extern const deposit_method deposit_methods[DEPOSIT_NMETHODS];

/* Row of a method name, or -1. */
int deposit_method_find(const char *name);

/* "0 bpd, 1 bam1, ..." for the /piles/method codes attribute. */
void deposit_method_codes(char *buf, size_t n);

/* Check the parameters once (ranges that span several keys). */
int deposit_check(const deposit_params *p, err_t *e);

/* Radius drawn from n(r) ~ r^-q on [r_min, r_max] by the inverse CDF, and
 * the analytic CDF (for tests). */
double deposit_radius(const deposit_params *p, gsl_rng *rng);
double deposit_radius_cdf(const deposit_params *p, double r);

int deposit_pile_init(deposit_pile *pile, const deposit_params *p, err_t *e);
void deposit_pile_free(deposit_pile *pile);

/* Add a grain of radius r (m) at centre x (m) to the pile (and its grid);
 * runtime error past max_grains.  Used by the methods and by tests. */
int deposit_add(const deposit_params *p, deposit_pile *pile, const double *x, double r,
                err_t *e);

/* Drop one monomer of radius r (m) at (x0, y0) (m) with method bpd, bam1 or
 * bam2 and add it; x receives its resting centre (tests, known answers). */
int deposit_monomer_at(const deposit_params *p, deposit_pile *pile, gsl_rng *rng, int method,
                       double r, double x0, double y0, double *x, err_t *e);

/* Deposit units of method until rim_measure's thickness reaches target (m),
 * then measure the pile with the full rim geometry into out. */
int deposit_build(const deposit_params *p, int method, double target, gsl_rng *rng,
                  deposit_pile *pile, rim_state *out, err_t *e);

/* Deposit exactly nunits units (tests). */
int deposit_units(const deposit_params *p, int method, size_t nunits, gsl_rng *rng,
                  deposit_pile *pile, err_t *e);

/* A porous test pile by ballistic hit-and-stick deposition (BPD): n grains
 * with radii from n(r) dr ~ r^-3.5 dr in [rmin, rmax] (physics.md section 5)
 * dropped along -z at uniform points of the disk of radius pile_radius onto
 * the chondrule (radius rch); each stops at its first contact, placed at the
 * paper law's equilibrium overlap (contact_delta_eq of mat), so that it
 * starts at rest in the engine.  For tests and benchmarks (the pile stage
 * builds the real library with deposit_build).  Appends one pile to pl. */
int deposit_test_pile(piles_t *pl, size_t n, double rmin, double rmax, double pile_radius,
                      double rch, const material_t *mat, uint64_t seed, err_t *e);

#endif
