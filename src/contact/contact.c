/* contact: the contact laws (formulas: paper, Method section, eqs. rep,
 * e_f_adh, e_sl, e_ro, e_tw, e_visc; JKR: Wada et al. 2007, ApJ 661, 320,
 * eqs. 4-6; docs/physics.md writes every one down as coded). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "contact.h"

/* Hertz contact duration prefactor: t_c = 2.868 (m^2 / (R M^2 v))^(1/5)
 * (Hertz 1882; e.g. Poeschel & Schwager 2005, eq. 3.63; physics.md section 3). */
static const double HERTZ_TC_PREFACTOR = 2.868;
/* Newton iterations for the JKR contact radius: quadratic convergence from a
 * start within a factor 2, so 40 is a generous cap; tolerance in x = a/a0. */
static const int JKR_NEWTON_MAX = 40;
static const double JKR_NEWTON_TOL = 1e-14;

double contact_hertz_time(const contact_model *cm, double rred, double mred, double v)
{
    return HERTZ_TC_PREFACTOR * pow(mred * mred / (rred * cm->M * cm->M * v), 0.2);
}


double contact_delta_eq(const contact_model *cm, double rred)
{
    /* (4/3) M sqrt(R) delta^(3/2) = f_adh (physics.md section 4) */
    return pow(3.0 * contact_fadh(cm, rred) / (4.0 * cm->M * sqrt(rred)), 2.0 / 3.0);
}

static void paper_force(const contact_model *cm, const contact_in *in, contact_out *o)
{
    contact_paper_force(cm, in, o);
}

static double paper_fcons(const contact_model *cm, double delta, double rred, int s)
{
    (void)s;
    if (delta <= 0.0) return 0.0;
    return 4.0 / 3.0 * cm->M * sqrt(rred * delta) * delta - contact_fadh(cm, rred);
}

static void paper_energy(const contact_model *cm, double delta, double rred, int s, double *el,
                         double *adh)
{
    (void)s;
    if (delta <= 0.0) {
        *el = *adh = 0.0;
        return;
    }
    *el = 8.0 / 15.0 * cm->M * sqrt(rred) * pow(delta, 2.5); /* integral of eq. rep, A = 0 */
    *adh = -contact_fadh(cm, rred) * delta;
}

static int paper_state(const contact_model *cm, double delta, double rred, int s)
{
    (void)cm, (void)delta, (void)rred, (void)s;
    return 0;
}

static double zero_boundary(const contact_model *cm, double rred, int s, int t)
{
    (void)cm, (void)rred, (void)s, (void)t;
    return 0.0;
}

static double zero_reach(const contact_model *cm, double rred)
{
    (void)cm, (void)rred;
    return 0.0;
}

static int check_common(const contact_model *cm, err_t *e)
{
    if (!(cm->dt > 0.0)) return err_set(e, ERR_INPUT, "model.dt: timestep must be positive");
    if (!(cm->M > 0.0)) return err_set(e, ERR_INPUT, "material.Y: modulus must be positive");
    return ERR_OK;
}

static int paper_validate(const contact_model *cm, err_t *e)
{
    ERR_TRY(check_common(cm, e));
    if (!(cm->eta_factor > 0.0))
        return err_set(e, ERR_INPUT, "model.eta_factor: must be positive for law %s",
                       cm->law->name);
    return ERR_OK;
}

static int plain_validate(const contact_model *cm, err_t *e) { return check_common(cm, e); }

static void paper_init(contact_model *cm) { cm->damping = cm->adhesion = cm->friction = 1; }
static void hertz_init(contact_model *cm)
{
    cm->damping = cm->adhesion = cm->friction = 0;
}
static void damped_init(contact_model *cm)
{
    cm->damping = 1;
    cm->adhesion = cm->friction = 0;
}

/* ---- JKR (Wada et al. 2007, eqs. 4-6) with the paper's friction ---- */
double contact_jkr_a0(const contact_model *cm, double rred)
{
    return cbrt(9.0 * M_PI * cm->gamma * rred * rred / cm->M);
}
double contact_jkr_fc(const contact_model *cm, double rred) { return 3.0 * M_PI * cm->gamma * rred; }
double contact_jkr_dc(const contact_model *cm, double rred)
{
    double a0 = contact_jkr_a0(cm, rred);
    return a0 * a0 / (2.0 * cbrt(6.0) * rred);
}

/* x = a/a0 on the stable branch x >= 6^(-2/3) solving
 * delta / delta_c = 6^(1/3) (2 x^2 - (4/3) x^(1/2))  (Wada et al. 2007, eq. 5). */
static double jkr_x(double q)
{
    double xc = pow(6.0, -2.0 / 3.0);
    double qmin = cbrt(6.0) * (2.0 * xc * xc - 4.0 / 3.0 * sqrt(xc)); /* = -1 */
    if (q <= qmin) return xc;
    double x = sqrt((q > 0 ? q : 0) / (2.0 * cbrt(6.0))) + 1.0; /* right of the root: h >= 0 */
    for (int it = 0; it < JKR_NEWTON_MAX; it++) {
        double h = cbrt(6.0) * (2.0 * x * x - 4.0 / 3.0 * sqrt(x)) - q;
        double dh = cbrt(6.0) * (4.0 * x - 2.0 / 3.0 / sqrt(x));
        double step = h / dh;
        x -= step;
        if (x < xc) x = xc;
        if (fabs(step) < JKR_NEWTON_TOL * x) break;
    }
    return x;
}

double contact_jkr_a(const contact_model *cm, double delta, double rred)
{
    return contact_jkr_a0(cm, rred) * jkr_x(delta / contact_jkr_dc(cm, rred));
}

/* P(x) = 4 F_c delta_c 6^(1/3) [(4/5) x^5 - (4/3) x^(7/2) + x^2 / 3]: the
 * antiderivative of F d(delta) along the JKR curve (docs/physics.md). */
static double jkr_P(double x)
{
    return 4.0 * cbrt(6.0) *
           (0.8 * pow(x, 5) - 4.0 / 3.0 * pow(x, 3.5) + x * x / 3.0);
}

static void jkr_force(const contact_model *cm, const contact_in *in, contact_out *o)
{
    double a0 = contact_jkr_a0(cm, in->rred), fc = contact_jkr_fc(cm, in->rred);
    double x = jkr_x(in->delta / contact_jkr_dc(cm, in->rred));
    double f = 4.0 * fc * (x * x * x - pow(x, 1.5)); /* Wada et al. 2007, eq. 4 */
    o->fn = f;
    o->fcons = f;
    o->p_damp = 0.0;
    if (cm->friction) contact_friction(cm, in, a0 * x, fc, o);
    else contact_no_friction(o);
}

static double jkr_fcons(const contact_model *cm, double delta, double rred, int s)
{
    if (!s) return 0.0;
    double x = jkr_x(delta / contact_jkr_dc(cm, rred));
    return 4.0 * contact_jkr_fc(cm, rred) * (x * x * x - pow(x, 1.5));
}

static void jkr_energy(const contact_model *cm, double delta, double rred, int s, double *el,
                       double *adh)
{
    *adh = 0.0;
    if (!s) {
        *el = 0.0;
        return;
    }
    double x = jkr_x(delta / contact_jkr_dc(cm, rred));
    double x0 = pow(2.0 / 3.0, 2.0 / 3.0); /* delta = 0 on the curve */
    *el = contact_jkr_fc(cm, rred) * contact_jkr_dc(cm, rred) * (jkr_P(x) - jkr_P(x0));
}

static int jkr_state(const contact_model *cm, double delta, double rred, int s)
{
    if (!s) return delta > 0.0;
    return delta > -contact_jkr_dc(cm, rred);
}

static double jkr_boundary(const contact_model *cm, double rred, int s, int t)
{
    return (s == 1 && t == 0) ? -contact_jkr_dc(cm, rred) : 0.0;
}

static double jkr_reach(const contact_model *cm, double rred) { return contact_jkr_dc(cm, rred); }

static int jkr_validate(const contact_model *cm, err_t *e)
{
    ERR_TRY(check_common(cm, e));
    if (!(cm->gamma > 0.0))
        return err_set(e, ERR_INPUT, "material.gamma: law jkr needs a positive surface energy");
    if (!(cm->eta_factor > 0.0))
        return err_set(e, ERR_INPUT, "model.eta_factor: must be positive for law jkr");
    return ERR_OK;
}

static void jkr_init(contact_model *cm)
{
    cm->damping = 0;
    cm->adhesion = 1;
    cm->friction = 1;
}

const contact_law contact_laws[] = {
    {"paper",
     "the paper's law: Hertz repulsion with viscoelastic damping A, constant DMT adhesion "
     "4 pi R gamma_eff, regularised sliding/rolling/twisting friction with their caps",
     paper_validate, paper_init, paper_force, paper_fcons, paper_energy, paper_state,
     zero_boundary, zero_reach, 0, 1},
    {"hertz", "Hertz repulsion only (no damping, adhesion or friction): elastic spheres",
     plain_validate, hertz_init, paper_force, paper_fcons, paper_energy, paper_state,
     zero_boundary, zero_reach, 1, 1},
    {"hertz_damped", "Hertz repulsion with viscoelastic damping A (no adhesion, no friction)",
     plain_validate, damped_init, paper_force, paper_fcons, paper_energy, paper_state,
     zero_boundary, zero_reach, 1, 1},
    {"jkr",
     "JKR normal force with contact hysteresis (Wada et al. 2007): bond forms at delta = 0, "
     "breaks at -delta_c; the paper's friction with the JKR contact radius and F_c",
     jkr_validate, jkr_init, jkr_force, jkr_fcons, jkr_energy, jkr_state, jkr_boundary,
     jkr_reach, 1, 0},
};
const int contact_nlaws = sizeof contact_laws / sizeof contact_laws[0];

/* ---- the friction regularisation eta (docs/physics.md) ---- */

double contact_well_speed(const contact_model *cm, double rred, double mred)
{
    double well = 0.0;
    if (cm->gamma_eff > 0.0) well = contact_fadh(cm, rred) * contact_delta_eq(cm, rred);
    else if (!strcmp(cm->law->name, "jkr")) well = contact_jkr_fc(cm, rred) * contact_jkr_dc(cm, rred);
    return sqrt(2.0 * well / mred);
}

/* The paper's form (Method, eq. e_visc): eta = eta_factor m_red / dt. */
static double eta_paper_dt(const contact_model *cm, double rred, double mred)
{
    (void)rred;
    return cm->eta_factor * mred / cm->dt;
}

/* The contact-time form: eta = m_red / (eta_time t_w) with t_w the Hertz
 * contact time of the pair at its adhesion-well speed v_w.  For both
 * adhesive laws the well energy is W = K R^(4/3) (paper: f_adh delta_eq =
 * 4 pi gamma_eff (3 pi gamma_eff / M)^(2/3) R^(4/3); JKR: F_c delta_c =
 * 3 pi gamma a0^2 / (2 6^(1/3)), a0^2 ~ R^(4/3)), so v_w^2 = 2 W / m and
 * t_w = 2.868 (m^2 / (R M^2 v_w))^(1/5) = C sqrt(m) / cbrt(R): eta =
 * eta_k sqrt(m_red) cbrt(R_red), eta_k = 1 / (eta_time C) fixed once
 * (contact_set_eta; test_contact checks it against the direct formula). */
static double eta_contact_time(const contact_model *cm, double rred, double mred)
{
    /* capped at the paper's eta_factor m_red / dt, the explicit damper's
     * stability ceiling: it binds only when dt > eta_factor eta_time t_w,
     * i.e. never at dt_factor <= 0.02 with the defaults (the timestep rule
     * gives dt <= 0.02 t_w for every pair of the scene; docs/physics.md) */
    double eta = cm->eta_k * sqrt(mred) * cbrt(rred), cap = cm->eta_factor * mred / cm->dt;
    return eta < cap ? eta : cap;
}

const contact_eta_form contact_eta_forms[] = {
    {"contact_time",
     "eta = m_red / (eta_time t_w), t_w the Hertz contact time of the pair at its adhesion-well "
     "speed: a material constant per pair, independent of the timestep; eta_time 0.2 gives the "
     "paper's 0.1 m_red / dt at the default dt_factor 0.02 for any pair struck below its well "
     "speed; capped at eta_factor m_red / dt (stability; binds only above dt_factor 0.02)",
     eta_contact_time},
    {"paper_dt",
     "the paper's eta = eta_factor m_red / dt (eta_factor 0.1): the friction changes with the "
     "timestep",
     eta_paper_dt},
};
const int contact_neta_forms = sizeof contact_eta_forms / sizeof contact_eta_forms[0];

const char *contact_eta_choices(void) { return "contact_time|paper_dt"; }

int contact_set_eta(contact_model *cm, const char *form, double eta_time, err_t *e)
{
    if (!strcmp(form, "paper_dt")) {
        cm->eta_form = &contact_eta_forms[1];
        return ERR_OK;
    }
    if (strcmp(form, "contact_time"))
        return err_set(e, ERR_INPUT, "model.eta_form: unknown friction regularisation '%s' "
                       "(choices %s)", form, contact_eta_choices());
    if (!(eta_time > 0.0) || !isfinite(eta_time))
        return err_set(e, ERR_INPUT, "model.eta_time: must be a positive number (got %g)",
                       eta_time);
    cm->eta_form = &contact_eta_forms[0];
    cm->eta_time = eta_time;
    cm->eta_k = 0.0;
    if (!cm->friction) return ERR_OK; /* no friction: eta is never used */
    /* C from a unit reference pair (R = 1 m, m = 1 kg): t_w = C sqrt(m) / cbrt(R) */
    double vw = contact_well_speed(cm, 1.0, 1.0);
    if (!(vw > 0.0))
        return err_set(e, ERR_INPUT, "model.eta_form: contact_time needs an adhesive law (law %s "
                       "has no adhesion well)", cm->law->name);
    cm->eta_k = 1.0 / (eta_time * contact_hertz_time(cm, 1.0, 1.0, vw));
    return ERR_OK;
}

const contact_law *contact_find(const char *name)
{
    for (int i = 0; i < contact_nlaws; i++)
        if (!strcmp(contact_laws[i].name, name)) return &contact_laws[i];
    return NULL;
}

const char *contact_choices(void) { return "paper|hertz|hertz_damped|jkr"; }

int contact_setup(contact_model *cm, const material_t *mat, const char *law, double eta_factor,
                  double dt, err_t *e)
{
    memset(cm, 0, sizeof *cm);
    cm->law = contact_find(law);
    if (!cm->law) return err_set(e, ERR_INPUT, "model.law: unknown contact law '%s'", law);
    cm->M = material_M(mat);
    cm->G = material_G(mat);
    cm->gamma = mat->gamma;
    cm->xi = mat->xi;
    cm->eta_factor = eta_factor;
    cm->eta_form = &contact_eta_forms[1]; /* paper_dt until contact_set_eta */
    cm->dt = dt;
    cm->law->init(cm);
    cm->A = cm->damping ? mat->A : 0.0;
    cm->gamma_eff = (cm->adhesion && strcmp(law, "jkr")) ? material_gamma_eff(mat) : 0.0;
    return cm->law->validate(cm, e);
}

double contact_work(const contact_model *cm, double rred, double d0, int s0, double d1, int s1,
                    double *loss)
{
    const contact_law *L = cm->law;
    double el, adh, u0, u1, ua, ub;
    L->energy(cm, d0, rred, s0, &el, &adh);
    u0 = el + adh;
    L->energy(cm, d1, rred, s1, &el, &adh);
    u1 = el + adh;
    if (s0 == s1) {
        *loss = 0.0;
        return u0 - u1;
    }
    double db = L->boundary(cm, rred, s0, s1);
    L->energy(cm, db, rred, s0, &el, &adh);
    ua = el + adh;
    L->energy(cm, db, rred, s1, &el, &adh);
    ub = el + adh;
    *loss = ua - ub > 0.0 ? ua - ub : 0.0;
    return u0 - ua + ub - u1;
}

double contact_jump_energy(const contact_model *cm, double rred, double d0, int s0, double g0,
                           double d1, int s1, double g1, double *loss)
{
    if (cm->law->jump_all)
        return contact_work(cm, rred, d0, s0, d1, s1, loss) + 0.5 * (g0 + g1) * (d1 - d0);
    *loss = 0.0;
    /* constant adhesion: potential -f max(delta, 0), force -f H(delta) */
    double f = contact_fadh(cm, rred);
    double a0 = d0 > 0 ? d0 : 0.0, a1 = d1 > 0 ? d1 : 0.0;
    double ga0 = d0 > 0 ? -f : 0.0, ga1 = d1 > 0 ? -f : 0.0;
    return f * (a1 - a0) + 0.5 * (ga0 + ga1) * (d1 - d0);
}
