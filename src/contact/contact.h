/* contact: the table of contact laws between two spheres (or a sphere and
 * the chondrule wall).  Each row has a name, a doc string, a parameter check,
 * an init that fixes the run constants, and the per-contact functions the
 * engine calls: the forces and dissipated powers of one contact, the
 * conservative normal force and potential, and the pair-state rule (JKR's
 * bond).  Formulas, signs and the exact relative velocities used: see
 * docs/physics.md.  Conventions: n points from grain j to grain i; the
 * overlap delta = R_i + R_j - d; normal forces are positive when repulsive;
 * every returned force acts on grain i (grain j gets minus it). */
#ifndef DUSTRIM_CONTACT_H
#define DUSTRIM_CONTACT_H

#include "err.h"
#include "material.h"

typedef struct contact_law contact_law;
typedef struct contact_eta_form contact_eta_form;

typedef struct {
    const contact_law *law;  /* the chosen row */
    double M;                /* Pa, reduced modulus Y / (2 (1 - nu^2)) */
    double G;                /* Pa, shear modulus Y / (2 (1 + nu)) */
    double A;                /* s, viscoelastic constant (0 when the law has no damping) */
    double gamma;            /* J/m^2, surface energy of one surface */
    double gamma_eff;        /* J/m^2, 2 gamma (0 when the law has no adhesion) */
    double xi;               /* m, rolling yield distance */
    const contact_eta_form *eta_form; /* the friction regularisation's row (contact_eta_forms) */
    double eta_factor;       /* 1, paper_dt form: eta = eta_factor * m_red / dt (paper: 0.1) */
    double eta_time;         /* 1, contact_time form: eta = min(m_red / (eta_time t_w),
                                eta_factor m_red / dt), t_w the pair's Hertz contact time at
                                its adhesion-well speed */
    double eta_k;            /* kg^(1/2) m^(-1/3) s^-1, contact_time form: eta =
                                eta_k sqrt(m_red) cbrt(R_red) (fixed by contact_set_eta) */
    double dt;               /* s, the run's timestep (sets eta in the paper_dt form) */
    int damping, adhesion, friction; /* 1 when the law has the channel */
} contact_model;

typedef struct {
    double delta;            /* m, overlap (may be negative for a bonded JKR pair) */
    double rred;             /* m, reduced radius R_i R_j / (R_i + R_j) */
    double mred;             /* kg, reduced mass */
    double vn;               /* m/s, d(delta)/dt (positive while approaching) */
    double vt[3];            /* m/s, tangential velocity of i relative to j at the contact point */
    double vr[3];            /* m/s, rolling velocity R_red (omega_i - omega_j) x n */
    double vtw;              /* m/s, twisting velocity R_red (omega_i - omega_j) . n */
    int state;               /* 1, pair state after this step's state rule */
    double eta;              /* kg/s, the pair's friction regularisation (contact_eta) */
    double share;            /* 1, this contact's share of the friction regularisation eta
                                (dem: 1 / the larger coordination number of its grains when
                                model.eta_coordination is on; 0 counts as 1, the whole eta) */
} contact_in;

typedef struct {
    double fn;               /* N, total normal force on i along n (repulsive > 0) */
    double fcons;            /* N, its conservative part (elastic + adhesion) */
    double ft[3];            /* N, tangential (sliding) force on i */
    double fr[3];            /* N, rolling pseudo-force: torque on i = R_red n x fr */
    double ftw;              /* N, twisting pseudo-force: torque on i = R_red ftw n */
    double p_damp, p_slide, p_roll, p_twist; /* W, dissipated powers (>= 0) */
} contact_out;

struct contact_law {
    const char *name;
    const char *doc;
    /* Check the law's parameters (once, at setup). */
    int (*validate)(const contact_model *cm, err_t *e);
    /* Fix the law's switches in cm (damping, adhesion, friction). */
    void (*init)(contact_model *cm);
    /* Forces of one active contact. */
    void (*force)(const contact_model *cm, const contact_in *in, contact_out *out);
    /* Conservative normal force (N, repulsive > 0) and potential energy split
     * into elastic and adhesive parts (J) at overlap delta in state s.
     * U(0, 0) = 0 and U is continuous in delta within one state. */
    double (*fcons)(const contact_model *cm, double delta, double rred, int s);
    void (*energy)(const contact_model *cm, double delta, double rred, int s, double *e_el,
                   double *e_adh);
    /* Pair state after moving to overlap delta from state s (0 = no bond). */
    int (*state)(const contact_model *cm, double delta, double rred, int s);
    /* Overlap at which the transition from state s to state t happens. */
    double (*boundary)(const contact_model *cm, double rred, int s, int t);
    /* How far below delta = 0 a bonded contact persists (m, >= 0). */
    double (*reach)(const contact_model *cm, double rred);
    /* 1: the whole conservative normal force jumps at a state change (JKR);
     * 0: only the constant adhesion jumps at delta = 0 (the Hertz part is
     * continuous and left to velocity Verlet). */
    int jump_all;
    /* 1: force is contact_paper_force, which the engine may call inline */
    int force_inline;
};

/* The friction regularisation eta (kg/s) of a pair: how the paper's
 * f = -v min(eta |v|, cap) / |v| fixes eta (docs/physics.md, "The friction
 * regularisation").  One row per form: name, doc and the pair's eta. */
struct contact_eta_form {
    const char *name;
    const char *doc;
    double (*eta)(const contact_model *cm, double rred, double mred);
};

extern const contact_eta_form contact_eta_forms[];
extern const int contact_neta_forms;

/* "contact_time|paper_dt" for the config schema. */
const char *contact_eta_choices(void);

/* Choose the friction regularisation form by name with its constant
 * eta_time (contact_time form; the paper_dt form uses cm->eta_factor and
 * cm->dt); validates.  contact_setup leaves cm on paper_dt. */
int contact_set_eta(contact_model *cm, const char *form, double eta_time, err_t *e);

/* The pair's eta (kg/s) under cm's form. */
static inline double contact_eta(const contact_model *cm, double rred, double mred)
{
    return cm->eta_form->eta(cm, rred, mred);
}

/* Speed (m/s) a pair reaches falling into its adhesion well (paper law:
 * sqrt(2 f_adh delta_eq / m_red); JKR: sqrt(2 F_c delta_c / m_red); 0 without
 * adhesion). */
double contact_well_speed(const contact_model *cm, double rred, double mred);

extern const contact_law contact_laws[];
extern const int contact_nlaws;

/* The row named name, or NULL. */
const contact_law *contact_find(const char *name);

/* "paper|hertz|..." for the config schema. */
const char *contact_choices(void);

/* Fill cm from a material, the law's name, eta_factor and dt; validate. */
int contact_setup(contact_model *cm, const material_t *mat, const char *law, double eta_factor,
                  double dt, err_t *e);

/* Is the contact active (forces nonzero) at overlap delta in state s? */
static inline int contact_active(double delta, int s) { return delta > 0.0 || s != 0; }

/* Exact conservative work (J) on the pair along a straight path in delta from
 * (d0, s0) to (d1, s1), and the energy lost at a state change (J, >= 0). */
double contact_work(const contact_model *cm, double rred, double d0, int s0, double d1, int s1,
                    double *loss);

/* Energy (J) to add to the pair's relative normal kinetic energy after a
 * velocity Verlet step whose drift took the contact from (d0, s0) to (d1, s1)
 * with conservative normal forces g0, g1 (N) at the ends: the exact work of
 * the jumping force part minus its trapezoid work -(ga0 + ga1)/2 (d1 - d0).
 * loss: energy taken out at a bond break (J). */
double contact_jump_energy(const contact_model *cm, double rred, double d0, int s0, double g0,
                           double d1, int s1, double g1, double *loss);

/* Closed-form numbers used by the laws and the tests. */
double contact_hertz_time(const contact_model *cm, double rred, double mred, double v); /* s */
double contact_delta_eq(const contact_model *cm, double rred); /* m, paper-law equilibrium */
double contact_jkr_a0(const contact_model *cm, double rred);    /* m */
double contact_jkr_fc(const contact_model *cm, double rred);    /* N */
double contact_jkr_dc(const contact_model *cm, double rred);    /* m */
double contact_jkr_a(const contact_model *cm, double delta, double rred); /* m, contact radius */

/* ---- the paper-family force (paper, hertz, hertz_damped), inline so that
 * the engine's pair loop can use it without a call (docs/engine.md) ---- */
#include <math.h>
#include <stdint.h>
#include <string.h>

/* ---- the paper-family law, written once ----
 * The pieces below take a contact's scalars and return theirs without
 * branches: where the law has two regimes both are computed and one is kept
 * by contact_pick, which is exact.  The scalar path (contact_paper_force, the
 * friction of JKR) and the engine's SIMD lanes (src/engine/dem.c,
 * lanes_paper_law: one lane per contact, the same calls) run the same code,
 * so the lanes are the scalar law bit for bit by construction (ISO C mode:
 * no contraction into FMA; tests/test_dem.c still checks it).  The material
 * constants come in a contact_paper_k by value, so that the lanes' loop
 * reads no memory its stores might alias. */

/* c ? a : b by bit masks: exact, and never turned into a branch, which
 * would leave floating-point operations under a condition and stop the
 * vectorizer (they may raise exceptions) on targets without masked SIMD. */
static inline double contact_pick(int c, double a, double b)
{
    uint64_t ua, ub, m = (uint64_t)0 - (uint64_t)(c != 0);
    memcpy(&ua, &a, sizeof ua);
    memcpy(&ub, &b, sizeof ub);
    ua = (ua & m) | (ub & ~m);
    memcpy(&a, &ua, sizeof a);
    return a;
}

/* The material constants of the paper-family law. */
typedef struct {
    double c43M;     /* Pa, (4/3) M of eq. rep */
    double A;        /* s, the viscoelastic damping constant of eq. rep */
    double gam;      /* J/m^2, gamma_eff of eq. e_f_adh */
    double xi;       /* m, the critical rolling displacement of eq. e_ro */
    double cslide;   /* Pa, G pi / 2 of eq. e_sl */
    double ctwist;   /* Pa, G / (3 pi) of eq. e_tw */
} contact_paper_k;

static inline contact_paper_k contact_paper_constants(const contact_model *cm)
{
    return (contact_paper_k){4.0 / 3.0 * cm->M, cm->A,          cm->gamma_eff,
                             cm->xi,            0.5 * cm->G * M_PI, cm->G * (1.0 / (3.0 * M_PI))};
}

/* f_adh = 4 pi R_red gamma_eff (paper eq. e_f_adh), N */
static inline double contact_fadh(const contact_model *cm, double rred)
{
    return 4.0 * M_PI * rred * cm->gamma_eff;
}

/* Hertz repulsion with viscoelastic damping A and constant DMT adhesion
 * (paper eqs. rep, e_f_adh) at overlap delta, reduced radius rred and
 * approach speed vn: the normal force fn (N, repulsive > 0), its
 * conservative part fcons, the damping power pdamp (W), the contact radius
 * a = sqrt(R_red delta) (m) and f_adh (N) for the friction caps.  The
 * viscoelastic repulsion never pulls: max(0, .) (Schwager & Poeschel 2008:
 * the collision ends when the repulsive force vanishes). */
static inline __attribute__((always_inline)) void
contact_paper_normal(const contact_paper_k *k, double delta, double rred, double vn, double *fn,
                     double *fcons, double *pdamp, double *a, double *fadh)
{
    const double sd = sqrt(rred * delta);
    const double fel = k->c43M * sd * delta;           /* eq. rep, elastic part */
    const double fd = k->c43M * sd * k->A * vn;        /* eq. rep, A v_n part */
    const double frep = contact_pick(fel + fd > 0.0, fel + fd, 0.0);
    const double fa = 4.0 * M_PI * rred * k->gam;
    *fn = frep - fa;
    *fcons = fel - fa;
    *pdamp = (frep - fel) * vn;
    *a = sd;
    *fadh = fa;
}

/* f = -v/|v| min(eta |v|, cap), the friction regularisation of one motion
 * (velocity v, m/s): the force (N) and the power it takes (W); the linear
 * regime f = -eta v needs no root. */
static inline __attribute__((always_inline)) void
contact_paper_reg(double eta, double vx, double vy, double vz, double cap, double *fx, double *fy,
                  double *fz, double *p)
{
    const double s2 = vx * vx + vy * vy + vz * vz;
    const int lin = eta * eta * s2 <= cap * cap;
    const double s = sqrt(s2), kk = -cap / s;
    *fx = contact_pick(lin, -eta * vx, kk * vx);
    *fy = contact_pick(lin, -eta * vy, kk * vy);
    *fz = contact_pick(lin, -eta * vz, kk * vz);
    *p = contact_pick(lin, eta * s2, cap * s);
}

/* Sliding, rolling and twisting friction of the paper (eqs. e_sl, e_ro,
 * e_tw, e_visc), shared by the paper law and JKR: the pair's eta (kg/s,
 * contact_eta: the paper's eta_factor m_red / dt or the contact-time form)
 * times the contact's share (> 0: a grain with n_c contacts feels n_c such
 * dampers, and their explicit sum is unstable above a few contacts;
 * docs/physics.md, "Friction regularisation in packings"); a the contact
 * radius (m), froll the force of the rolling cap (N); vt the sliding, vr the
 * rolling velocity (m/s), vtw the twisting speed (m/s).  The rolling and
 * twisting torques act through the lever R_red, so their caps become the
 * pseudo-forces D_r / R_red and D_t / R_red: ft, fr (N), ftw (N) and the
 * powers (W). */
static inline __attribute__((always_inline)) void
contact_paper_friction(const contact_paper_k *k, double eta_pair, double share, double rred,
                       double a, double froll, double vtx, double vty, double vtz, double vrx,
                       double vry, double vrz, double vtw, double *ftx, double *fty, double *ftz,
                       double *frx, double *fry, double *frz, double *ftw, double *p_slide,
                       double *p_roll, double *p_twist)
{
    const double eta = eta_pair * contact_pick(share > 0.0, share, 1.0);
    const double inv_lever = 1.0 / rred;
    const double cap_slide = k->cslide * a * a;                   /* eq. e_sl */
    const double cap_roll = 2.0 * froll * k->xi * inv_lever;      /* eq. e_ro, / lever */
    const double cap_twist = k->ctwist * a * a * a * inv_lever;   /* eq. e_tw, / lever */
    contact_paper_reg(eta, vtx, vty, vtz, cap_slide, ftx, fty, ftz, p_slide);
    contact_paper_reg(eta, vrx, vry, vrz, cap_roll, frx, fry, frz, p_roll);
    const double s = fabs(vtw), mag = contact_pick(eta * s < cap_twist, eta * s, cap_twist);
    *ftw = contact_pick(vtw > 0, -mag, contact_pick(vtw < 0, mag, 0.0));
    *p_twist = mag * s;
}

/* contact_paper_friction on a contact_in (the JKR law's friction). */
static inline __attribute__((always_inline)) void
contact_friction(const contact_model *cm, const contact_in *in, double a, double froll,
                 contact_out *o)
{
    const contact_paper_k k = contact_paper_constants(cm);
    contact_paper_friction(&k, in->eta, in->share, in->rred, a, froll, in->vt[0], in->vt[1],
                           in->vt[2], in->vr[0], in->vr[1], in->vr[2], in->vtw, &o->ft[0],
                           &o->ft[1], &o->ft[2], &o->fr[0], &o->fr[1], &o->fr[2], &o->ftw,
                           &o->p_slide, &o->p_roll, &o->p_twist);
}

static inline void contact_no_friction(contact_out *o)
{
    o->ft[0] = o->ft[1] = o->ft[2] = 0.0;
    o->fr[0] = o->fr[1] = o->fr[2] = 0.0;
    o->ftw = 0.0;
    o->p_slide = o->p_roll = o->p_twist = 0.0;
}

/* The paper-family force (paper, hertz, hertz_damped) of one contact. */
static inline __attribute__((always_inline)) void
contact_paper_force(const contact_model *cm, const contact_in *in, contact_out *o)
{
    const contact_paper_k k = contact_paper_constants(cm);
    double a, fadh;
    contact_paper_normal(&k, in->delta, in->rred, in->vn, &o->fn, &o->fcons, &o->p_damp, &a,
                         &fadh);
    if (cm->friction)
        contact_paper_friction(&k, in->eta, in->share, in->rred, a, fadh, in->vt[0], in->vt[1],
                               in->vt[2], in->vr[0], in->vr[1], in->vr[2], in->vtw, &o->ft[0],
                               &o->ft[1], &o->ft[2], &o->fr[0], &o->fr[1], &o->fr[2], &o->ftw,
                               &o->p_slide, &o->p_roll, &o->p_twist);
    else contact_no_friction(o);
}

#endif
