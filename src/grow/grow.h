/* grow: the rim-growth Monte Carlo (paper sec. 4; docs/growth.md).
 *
 * A chondrule (radius R_ch, density rho_ch) starts bare and sweeps up a
 * population of N dust particles drawn from the projectile library with
 * n(r) ~ r^-q (Mathis et al. 1977, q = 3.5) over [r_min, r_max]: each draw
 * picks a target radius from the power law and takes the library projectile
 * nearest to it in log R_sigma.  The population is held as a count per
 * library projectile, so a rate sweep costs the library size, not N.
 *
 * Gillespie (1977) direct method: the rate of collisions with dust particle d
 * is C_d = sigma_d Delta v_d / V (paper eq. collision_rate), sigma_d =
 * pi (R_eff + R_sigma,d)^2, Delta v_d from the chosen turbulence formula
 * (turb.h) between the rimmed chondrule and d, V = M_dust / (f_dg rho_g) the
 * volume holding the initial dust mass at the dust-to-gas ratio f_dg.  The
 * waiting time is -ln(U) / sum C; the partner is d with probability
 * C_d / sum C.
 *
 * Each collision: speed Delta v_d, incidence angle uniform in
 * [angle_min, angle_max], KE = 1/2 m_d Delta v^2 (the paper's KE, that of the
 * projectile hitting a fixed pile) or 1/2 mu Delta v^2 (config dust.ke);
 * the predictor (predict.h) gives the mass change and the patch's porosity
 * change.  Rim update (a uniform shell):
 *   m_rim += dmass, clipped at 0 (the clip is counted and flagged);
 *   phi += f_patch dporosity, f_patch = pi r_pile^2 / (4 pi R_ch^2) the share
 *     of the surface one collision's pile represents, clipped to
 *     [porosity_min, porosity_max];
 *   thickness h from the shell: m_rim = rho_grain (1 - phi) 4/3 pi
 *     ((R_ch + h)^3 - R_ch^3); R_eff = R_ch + h; M = M_ch + m_rim;
 *     St from Epstein drag on the area pi R_eff^2.
 *   The predictor's thickness change is not applied (the shell fixes h from
 *   mass and porosity).
 * A particle that the predictor says sticks (gain) leaves the population; on
 * a loss the projectile stays (it bounced) and the fragments are dropped.
 * The pile features handed to the predictor: porosity phi, thickness h, and
 * the mass of a pile-sized patch, f_patch m_rim.
 * SI units. */
#ifndef DUSTRIM_GROW_H
#define DUSTRIM_GROW_H

#include <stddef.h>
#include <stdint.h>
#include <gsl/gsl_rng.h>

#include "conf.h"
#include "disk.h"
#include "err.h"
#include "predict.h"
#include "progress.h"
#include "projectiles.h"
#include "turb.h"

#define GROW_MAX_ALPHA 32
#define GROW_RATE_BINS 10  /* the paper's Fig. 13: ten bins of the collision sequence */

enum { GROW_STOP_COUNT = 0, GROW_STOP_TIME = 1, GROW_STOP_EMPTY = 2 };

typedef struct {
    /* [run] */
    long seed;                    /* 1, run seed */
    char alphas[CONF_STR_MAX];    /* comma-separated alpha list */
    long realisations;            /* 1, per alpha */
    long collisions;              /* 1, collisions per realisation (upper limit) */
    double t_max;                 /* s, time limit per realisation (0: none) */
    /* [disk] */
    disk_params disk;
    double dust_to_gas;           /* 1, dust-to-gas mass ratio */
    /* [turb] */
    char velocity[CONF_STR_MAX];  /* turb formula name */
    double vg_factor;             /* 1, V_g = sqrt(vg_factor alpha) c_s */
    int brownian;                 /* 1 add Brownian motion in quadrature */
    /* [chondrule] */
    double ch_radius;             /* m */
    double ch_density;            /* kg/m^3 */
    /* [dust] */
    long count;                   /* 1, particles in the population */
    double r_min, r_max;          /* m, power-law range of target radii */
    double slope;                 /* 1, q in n(r) ~ r^-q */
    char ke_mode[CONF_STR_MAX];   /* "projectile" or "reduced" */
    /* [rim] */
    double grain_density;         /* kg/m^3, rim grain material */
    double porosity0;             /* 1, porosity the first grains build */
    double porosity_min, porosity_max; /* 1, porosity clip */
    double pile_radius;           /* m, radius of the DEM pile a collision acts on */
    char rim_model[CONF_STR_MAX]; /* how a pile's change maps onto the rim (grow_rim_models) */
    double porosity_share;        /* 1, share of the pile's porosity change the rim takes (derived) */
    double angle_min, angle_max;  /* rad, incidence-angle range */
    /* [predictor] */
    char predictor[CONF_STR_MAX]; /* predictor row name */
    double const_dmass;           /* kg */
    double const_dthickness;      /* m */
    double const_dporosity;       /* 1 */
    /* [tables] */
    long velocity_points;         /* 1, dust radii in the velocity table */
    /* --- derived by grow_setup, not config --- */
    double alpha[GROW_MAX_ALPHA]; /* 1 */
    size_t nalpha;                /* 1 */
} grow_params;

extern const conf_schema grow_schema;

/* Parse and check the derived parts (alpha list, ranges that depend on two
 * keys, names of the formula and predictor).  ERR_INPUT with "key: ...". */
int grow_setup(grow_params *p, err_t *e);

/* The library as the Monte Carlo sees it: one row per projectile, sorted by
 * R_sigma. */
typedef struct {
    size_t n;                     /* 1, projectiles */
    double *mass;                 /* kg */
    double *r_sigma;              /* m */
    double *stokes;               /* 1, Epstein Stokes number in the disk */
    int64_t *kind;                /* 1, PROJ_* */
    int64_t *count;               /* 1, monomers */
    int64_t *index;               /* 1, row in projectiles.h5 */
} grow_library;

int grow_library_init(grow_library *L, const projectiles_t *p, const disk_state *d, err_t *e);
void grow_library_free(grow_library *L);

/* Draw n particles: per[j] += 1 for each (per has L->n zeroed entries). */
void grow_population(const grow_library *L, const grow_params *p, gsl_rng *r, long *per);

/* Nearest library row to radius r in log R_sigma. */
size_t grow_nearest(const grow_library *L, double r);

/* Gillespie partner choice: the index j with sum_{i<j} w_i <= u W < sum_{i<=j} w_i,
 * W = sum w, u in [0, 1); rows with w = 0 are never chosen. */
size_t grow_select(const double *w, size_t n, double total, double u);

/* One realisation's series (all arrays of length n). */
typedef struct {
    double alpha;                 /* 1 */
    long realisation;             /* 1 */
    uint64_t seed;                /* 1, stream seed */
    size_t n, cap;                /* 1, collisions done / allocated */
    int stop;                     /* 1, GROW_STOP_* */
    long clipped;                 /* 1, collisions whose loss was clipped at zero rim mass */
    long outside;                 /* 1, collisions whose features left the forest's training range */
    double *time;                 /* s, time of the collision */
    double *rim_mass;             /* kg, rim mass after */
    double *thickness;            /* m, rim thickness after */
    double *porosity;             /* 1, rim porosity after */
    double *dust_radius;          /* m, R_sigma of the partner */
    double *dust_mass;            /* kg, mass of the partner */
    double *ke;                   /* J */
    double *speed;                /* m/s */
    double *angle;                /* rad */
    double *dmass;                /* kg, rim mass change applied (after the clip) */
    double *dmass_pred;           /* kg, rim mass change the predictor gave (before the clip) */
    double *stokes;               /* 1, the rimmed chondrule's St before the collision */
    int64_t *projectile;          /* 1, library row of the partner */
    int32_t *gain;                /* 1, predictor said gain */
    int32_t *clip;                /* 1, 1 if the loss was clipped */
    int64_t *outside_mask;        /* 1, features outside the training range (forest_outside bits) */
} grow_series;

/* How the predicted change of a 50 um pile maps onto the whole rim
 * (docs/growth.md, "Rim update"): a row per reading, chosen by rim.model. */
typedef struct {
    const char *name;
    const char *doc;
    /* share of the pile's porosity change that the rim's porosity takes */
    double (*porosity_share)(const grow_params *p);
} grow_rim_model;
extern const grow_rim_model grow_rim_models[];
extern const size_t grow_rim_nmodels;

void grow_series_free(grow_series *s);

/* The rimmed chondrule's radius (m) for rim mass m (kg) and porosity phi. */
double grow_radius(const grow_params *p, double m, double phi);

/* Context shared (read-only) by all realisations. */
typedef struct {
    const grow_params *p;
    const grow_library *lib;
    const disk_state *disk;
    const turb_formula *formula;
    const predict_model *pred;
    progress_t *progress;         /* runs done, or NULL (updated under a lock) */
} grow_ctx;

/* Run realisation k of alpha index ia with stream rng_stream(seed, "grow",
 * ia * 1000 + k). */
int grow_run(const grow_ctx *c, size_t ia, long k, grow_series *s, err_t *e);

/* Run all realisations (OpenMP over runs; results independent of the thread
 * count).  runs has nalpha * realisations entries, alpha-major. */
int grow_run_all(const grow_ctx *c, grow_series *runs, err_t *e);

/* Write growth.h5 (schema dustrim-growth v1). */
#define GROW_SCHEMA "dustrim-growth"
#define GROW_SCHEMA_VERSION 1
int grow_write(const char *path, const grow_ctx *c, const grow_series *runs, size_t nruns,
               const h5io_prov *prov, err_t *e);

/* What drives growth and erosion at one alpha (docs/growth.md, "What drives
 * growth and erosion"): the predictor's verdicts over every collision of the
 * runs of that alpha. */
typedef struct {
    double alpha;                 /* 1 */
    size_t runs;                  /* 1, realisations of this alpha */
    size_t collisions;            /* 1, over those runs */
    double speed_mean;            /* m/s, mean impact speed */
    double ke_median;             /* J, median impact energy */
    double loss_share;            /* 1, collisions the predictor called a loss */
    double gain_mean;             /* kg, mean predicted dmass of the gain collisions */
    double loss_mean;             /* kg, mean predicted dmass of the loss collisions (< 0) */
    double net_mean;              /* kg, mean predicted dmass over all collisions */
    double applied_mean;          /* kg, mean applied dmass (after the clip) */
    double clipped_share;         /* 1, collisions whose loss was clipped at zero rim mass */
    double outside_share;         /* 1, queries outside the forest's training range */
    double porosity_mean;         /* 1, mean rim porosity after the collisions */
} grow_mech;

/* The summary of the runs whose alpha equals alpha (runs: nruns series,
 * each with its arrays of length n; those of another alpha are skipped).
 * NaN where a mean has no collision.  ERR_RUNTIME when out of memory. */
int grow_mechanism(const grow_series *runs, size_t nruns, double alpha, grow_mech *m, err_t *e);

/* Text tables for the figures into dir: growth-mass.dat, growth-rate.dat,
 * growth-velocity.dat, growth-time.dat, growth-domain.dat and
 * growth-mechanism.dat (grow_mechanism per alpha). */
int grow_tables(const char *dir, const grow_ctx *c, const grow_series *runs, size_t nruns,
                err_t *e);

#endif
