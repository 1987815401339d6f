/* cost: the price of a collision before it runs (issue 17).
 *
 * A collision's CPU time is modelled in two factors, each fitted by least
 * squares in log10 to the records of earlier runs:
 *
 *   work:  log10 cpu_s = a + b log10 W, W the particle-steps the engine
 *          integrated (record column particle_steps);
 *   reach: log10 (W / W0) = beta . (1, L, L^2, log10 n_proj, log10 n_pile,
 *          log10 (t_end / 1 s)) when the run's
 *          active-set knobs are on (speed.freeze, speed.drop_radius,
 *          speed.quiet_ke), else 0: every grain integrated every step.
 *
 * W0 = (pile grains + projectile monomers) x run.t_end / dt is the nominal
 * work, dt the collision's timestep by the engine's own rule
 * (collide_timestep), L = log10(KE / 1 J).  Both factors have a residual
 * scatter s (dex); a prediction is the lognormal mean
 * 10^mu exp((s ln 10)^2 / 2), its variance that of the lognormal.  The fit
 * holds out every COST_HOLD-th record (index % COST_HOLD == COST_HOLD - 1)
 * and reports its error there.
 *
 * The model lives in a small config-format file (schema "cost", keys below)
 * written by `dustrim-cost --fit`; a campaign's plan (which collision runs
 * in which shard) is a function of the configuration and that file only. */
#ifndef DUSTRIM_COST_H
#define DUSTRIM_COST_H

#include <stddef.h>
#include <stdint.h>

#include "collide.h"
#include "conf.h"
#include "err.h"
#include "piles.h"
#include "projectiles.h"
#include "record.h"

#define COST_NB 6   /* reach terms: 1, L, L^2, log10 n_proj, log10 n_pile, log10 t_end */
#define COST_HOLD 4 /* every 4th record (by index) is held out */

typedef struct {
    double log_ke;     /* 1, log10(KE / 1 J) */
    double log_nproj;  /* 1, log10 projectile monomers */
    double log_npile;  /* 1, log10 pile grains */
    double log_tend;   /* 1, log10(run.t_end / 1 s) */
    double log_w0;     /* 1, log10 nominal particle-steps */
    int active;        /* 1, the run's active-set knobs are on */
} cost_features;

typedef struct {
    double a, b;              /* 1, work factor: log10 cpu_s = a + b log10 W */
    double s_work;            /* dex, its residual scatter */
    double beta[COST_NB];     /* 1, reach factor coefficients */
    double s_reach;           /* dex, its residual scatter */
    long nfit;                /* 1, records fitted */
    long nheld;               /* 1, records held out */
    double held_rms;          /* dex, rms of log10(predicted / measured) on the held-out records */
    double held_total;        /* 1, sum predicted / sum measured - 1 on the held-out records */
    double fit_cpu_s;         /* s, total CPU of the fitted records */
    double log_w0_min, log_w0_max; /* 1, range of log10 W0 fitted (extrapolation check) */
    char trained_on[CONF_STR_MAX]; /* the runs whose records were fitted */
} cost_model;

/* The schema of the model file. */
conf_schema cost_schema(void);
int cost_load(const char *path, cost_model *M, err_t *e);
int cost_save(const char *path, const cost_model *M, err_t *e);

/* 1 when the run integrates only an active set (the reach factor applies). */
int cost_active(const collide_params *P);

/* Features of a drawn collision (rec's input fields). */
int cost_features_of(const collide_params *P, const material_t *mat, const piles_t *piles,
                     const projectiles_t *proj, const record_t *rec, cost_features *f,
                     err_t *e);

/* Predicted mean CPU seconds and its variance (s^2) for one collision. */
void cost_predict(const cost_model *M, const cost_features *f, double *mean, double *var);

/* One fitted record: its features and what it measured. */
typedef struct {
    cost_features f;
    double cpu_s;          /* s */
    double particle_steps; /* 1 */
    int64_t index;         /* 1, collision index (held out when index % COST_HOLD == COST_HOLD-1) */
} cost_sample;

/* Fit both factors to the non-held-out samples and score the held-out ones.
 * Needs at least COST_NB + 2 fitted samples (active ones, for the reach). */
int cost_fit(const cost_sample *s, size_t n, cost_model *M, err_t *e);

/* Longest processing time first: collision j (cost[j]) goes to the least
 * loaded of k shards, costliest first (ties: lower index first, lower shard
 * first).  shard_of[j] in [0, k); load[k] the sums. */
int cost_lpt(const double *cost, size_t n, long k, long *shard_of, double *load, err_t *e);

/* Interleaved split (the former rule): collision j in shard j % k. */
void cost_interleave(const double *cost, size_t n, long k, long *shard_of, double *load);

/* Wall time of k shard loads on p cores when each core takes the next shard
 * in order as it frees (what make -jp and a job array do). */
double cost_makespan(const double *load, long k, long p);

#endif
