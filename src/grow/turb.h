/* turb: turbulence-induced relative velocities of two particles, as a table
 * of named formulas (chosen by name in config, grow.conf [turb] velocity).
 *
 * The turbulence: large eddies of speed V_g and turnover time t_L = 1/Omega,
 * a Kolmogorov cascade down to the smallest eddies of turnover time
 * t_eta = Re^(-1/2) t_L, Re = nu_T / nu_m, nu_T = alpha c_s^2 / Omega
 * (paper sec. 4; Ormel & Cuzzi 2007, A&A 466, 413, hereafter OC07).
 * V_g = sqrt(alpha) c_s by default, or sqrt(1.5 alpha) c_s (config).
 *
 * Rows:
 *  - paper: Delta v = V_g Re^(1/4) |St_1 - St_2| (the paper's eq. for v_T);
 *    the tightly coupled limit of OC07 (both t_s < t_eta).
 *  - ormel_cuzzi: OC07's closed-form expression for all regimes (their
 *    eq. 16 with the class I / class II eddy boundary t* = y_a t_1 of their
 *    sec. 3.4, y_a = 1.6, clipped to [t_eta, t_L]); reduces to the paper's
 *    formula for St_1 << Re^(-1/2), to OC07's intermediate-regime eq. 28
 *    (Delta v^2 = V_g^2 St_1 [2 y_a - (1+e) + 2/(1+e) (1/(1+y_a) + e^3/(y_a+e))],
 *    e = St_2/St_1) for Re^(-1/2) << St_2 <= St_1 << 1, and to the heavy
 *    limit Delta v^2 = V_g^2 (1/(1+St_1) + 1/(1+St_2)) for St_1, St_2 >> 1.
 *    Derivation and checks: docs/growth.md, tests/test_turb.c.
 * Brownian motion sqrt(8 k_B T (m_1+m_2)/(pi m_1 m_2)) can be added in
 * quadrature (turb_env.brownian).  SI units. */
#ifndef DUSTRIM_TURB_H
#define DUSTRIM_TURB_H

#include <stddef.h>

#include "disk.h"
#include "err.h"

/* OC07 sec. 3.4: the class I/II boundary t* = y_a t_1 for t_1 << t_L. */
#define TURB_OC07_YA 1.6

typedef struct {
    double alpha;     /* 1, turbulence strength */
    double vg;        /* m/s, large-eddy speed V_g */
    double re;        /* 1, Reynolds number nu_T / nu_m */
    double st_eta;    /* 1, Re^(-1/2): Stokes number of a particle with t_s = t_eta */
    double temp;      /* K, gas temperature (Brownian term) */
    int brownian;     /* 1 to add Brownian motion in quadrature */
} turb_env;

/* Squared turbulent relative velocity (m^2/s^2) of Stokes numbers st1, st2. */
typedef double (*turb_dv2_fn)(const turb_env *t, double st1, double st2);

typedef struct {
    const char *name;
    const char *doc;
    turb_dv2_fn dv2;
} turb_formula;

extern const turb_formula turb_formulas[];
extern const size_t turb_nformulas;

/* Row by name; NULL if absent. */
const turb_formula *turb_find(const char *name);

/* "paper|ormel_cuzzi", the names joined by '|' (static storage). */
const char *turb_names(void);

/* Set up the turbulence at one alpha.  vg_factor: V_g = sqrt(vg_factor alpha) c_s
 * (1 or 1.5).  ERR_INPUT for alpha or vg_factor <= 0. */
int turb_env_init(turb_env *t, const disk_state *d, double alpha, double vg_factor,
                  int brownian, err_t *e);

/* Relative speed (m/s) of two particles: the formula's turbulent part, plus
 * the Brownian part in quadrature when t->brownian (masses m1, m2 in kg). */
double turb_speed(const turb_formula *f, const turb_env *t, double st1, double st2, double m1,
                  double m2);

/* The Brownian relative speed alone (m/s). */
double turb_brownian(double temp, double m1, double m2);

/* OC07 eq. 28, the intermediate-regime bracket as a function of e = St_2/St_1
 * (0 <= e <= 1): Delta v^2 = V_g^2 St_1 turb_oc07_intermediate(e). */
double turb_oc07_intermediate(double e);

#endif
