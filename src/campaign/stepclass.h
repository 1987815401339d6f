/* stepclass: what per-size-class time steps could save on a polydisperse
 * scene, before anyone builds them (issue 14, "Per-size-class time steps
 * where the pile is polydisperse"; docs/engine.md, "Per-size-class time
 * steps").
 *
 * The engine's step is dt = model.dt_factor x the Hertz contact time of the
 * stiffest pair (the fixed rule: the smallest grain; model.dt_adapt: the
 * smallest live pair).  Hertz: t_c = 2.87 (m*^2 / (R* E*^2 v))^(1/5), with
 * m* and R* the pair's reduced mass and radius; for an equal pair of radius
 * r at one speed m* ~ r^3 and R* ~ r, so t_c ~ r.  A multiple-time-step
 * scheme gives each grain the step of its size class: dt_min x ratio^k,
 * k = floor(log_ratio(r / r_min)), the classes nested so that the coarse
 * steps land on fine ones (ratio 2 is the usual choice).
 *
 * The bound below is optimistic on purpose: it lets every grain step at
 * the contact time of a pair of its own size.  A grain touching a smaller
 * one needs that pair's (shorter) time, and a pair across two classes is
 * evaluated at the finer rate, so no real scheme saves more.  It counts
 * grain-steps only; the bookkeeping of the classes is free in it. */
#ifndef DUSTRIM_STEPCLASS_H
#define DUSTRIM_STEPCLASS_H

#include <stddef.h>

#include "err.h"

typedef struct {
    size_t n;              /* 1, grains */
    double r_min, r_median; /* m */
    double share_first;    /* 1, grains in the finest class (r < ratio r_min) */
    double gain_classes;   /* 1, grain-steps at one step / grain-steps with classes */
    double gain_continuous; /* 1, the same with every grain at its own step (dt ~ r) */
} stepclass_bound;

/* The bound for n grains of the given radii (m, each finite and > 0) with
 * classes ratio apart (ratio > 1).  ERR_INPUT on an empty set, a bad radius
 * or a bad ratio. */
int stepclass_of(const double *radius, size_t n, double ratio, stepclass_bound *b, err_t *e);

#endif
