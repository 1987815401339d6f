/* design: the campaign's sampling design in log KE, and the design weights
 * that turn its collisions into any named population (issue 13).
 *
 * Unstratified (the default, and every campaign before the design existed):
 * each collision's speed is log-uniform over [speed_min, speed_max].
 * Stratified: the campaign's collisions are split into KE strata
 * [E_s, E_s+1) with a target count n_s each; collision i belongs to the
 * stratum whose index range [first_s, first_s + n_s) holds i.  Within a
 * stratum, a projectile j is drawn as in the unstratified campaign
 * (P(j): the kind with probability monomer_fraction, then uniformly within
 * the kind) but kept only when some speed in [speed_min, speed_max] gives it
 * a KE inside the stratum; the speed is then log-uniform over exactly those
 * speeds, [lo_sj, hi_sj).
 *
 * The design density of (j, v) in stratum s is
 *     p_D(j, v) = (n_s / N) P(j) / Z_s / (v ln(hi_sj / lo_sj)),
 *     Z_s = sum over the projectiles that reach s of P(j),
 * and a population T with the same P(j) and a speed law f_T(v) has density
 * P(j) f_T(v).  The design weight of a collision is p_T / p_D: a weighted
 * mean over the campaign estimates the population's mean over the KE range
 * the strata cover (docs/campaign.md).  Two populations are recorded:
 * "log" (f_T = 1 / (v ln(speed_max / speed_min))) and "uniform"
 * (f_T = 1 / (speed_max - speed_min)). */
#ifndef DUSTRIM_DESIGN_H
#define DUSTRIM_DESIGN_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"

#define DESIGN_MAX_STRATA 32
#define DESIGN_NONE "none"

typedef struct {
    size_t nstrata;                        /* 1, 0: unstratified */
    double ke_edge[DESIGN_MAX_STRATA + 1]; /* J, stratum s is [ke_edge[s], ke_edge[s+1]) */
    long count[DESIGN_MAX_STRATA];         /* 1, collisions of each stratum */
    long first[DESIGN_MAX_STRATA + 1];     /* 1, first collision index of each stratum */
    long collisions;                       /* 1, N, the campaign's collisions */
    double speed_min, speed_max;           /* m/s, the campaign's speed range */
} design_t;

/* Parse and check the strata (edges: increasing KEs in J; counts: positive
 * integers, one fewer than the edges, adding up to collisions), or "none"
 * for both.  where names the config file in messages. */
int design_setup(design_t *d, const char *where, const char *edges, const char *counts,
                 long collisions, double speed_min, double speed_max, err_t *e);

/* The stratum of collision i, or -1 for an unstratified design. */
long design_stratum(const design_t *d, int64_t i);

/* The speeds that give mass m (kg) a KE in stratum s, within the speed
 * range: [*lo, *hi) in m/s.  Returns 1 when that range is not empty. */
int design_speeds(const design_t *d, long s, double m, double *lo, double *hi);

/* The speed of a collision from the uniform variate u in [0, 1):
 * log-uniform over [lo, hi). */
double design_speed(double lo, double hi, double u);

/* The design weights of a collision at speed v (m/s) with feasible speeds
 * [lo, hi) in stratum s, where the projectiles that reach s carry a total
 * probability z (Z_s above).  Unstratified designs (s < 0) ignore lo, hi and
 * z: their log weight is 1. */
typedef struct {
    double log;     /* 1, weight towards log-uniform speeds */
    double uniform; /* 1, weight towards uniform speeds */
} design_weight;
design_weight design_weights(const design_t *d, long s, double z, double v, double lo,
                             double hi);

#endif
