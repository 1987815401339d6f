/* turb: relative-velocity formulas (see turb.h and docs/growth.md). */
#include <math.h>
#include <string.h>

#include "turb.h"

/* The paper's eq. for v_T: V_g Re^(1/4) (St_1 - St_2), squared. */
static double turb_paper(const turb_env *t, double st1, double st2)
{
    double dv = t->vg * pow(t->re, 0.25) * fabs(st1 - st2);
    return dv * dv;
}

/* OC07 eq. 16: the sum over eddies of turnover time between t_eta and t_L of
 * the particles' velocity differences, split at t* (the eddy whose crossing
 * time equals its lifetime) into class II eddies (t > t*: both particles
 * follow them in part, first bracket) and class I eddies (t_eta < t < t*:
 * the particles receive uncorrelated kicks, second bracket).  All times in
 * units of t_L: s1 >= s2 the Stokes numbers, d = Re^(-1/2), ss = t_star / t_L. */
static double turb_oc07(const turb_env *t, double st1, double st2)
{
    double s1 = fmax(st1, st2), s2 = fmin(st1, st2), d = t->st_eta;
    if (!(s1 > 0)) return 0.0;
    double ss = fmin(fmax(TURB_OC07_YA * s1, d), 1.0);
    double class2 = (s1 - s2) / (s1 + s2) *
                    (s1 * s1 / (ss + s1) - s1 * s1 / (1.0 + s1) - s2 * s2 / (ss + s2) +
                     s2 * s2 / (1.0 + s2));
    double class1 = 2.0 * (ss - d) + s1 * s1 / (s1 + ss) - s1 * s1 / (s1 + d) +
                    s2 * s2 / (s2 + ss) - s2 * s2 / (s2 + d);
    double v2 = t->vg * t->vg * (class2 + class1);
    return v2 > 0 ? v2 : 0.0;  /* round-off guard: the exact sum is >= 0 */
}

const turb_formula turb_formulas[] = {
    {"paper", "the paper's v_T = V_g Re^(1/4) (St_1 - St_2): OC07's tightly coupled limit, "
              "valid while both stopping times are below the Kolmogorov time (St << Re^-1/2)",
     turb_paper},
    {"ormel_cuzzi", "Ormel & Cuzzi 2007 (A&A 466, 413) eq. 16, all regimes: tightly coupled, "
                    "intermediate (Delta v ~ 1.4-1.7 V_g sqrt(St_1)) and heavy; boundary eddy "
                    "t* = 1.6 t_1 clipped to [t_eta, t_L]",
     turb_oc07},
};
const size_t turb_nformulas = sizeof turb_formulas / sizeof turb_formulas[0];

const turb_formula *turb_find(const char *name)
{
    for (size_t i = 0; i < turb_nformulas; i++)
        if (strcmp(turb_formulas[i].name, name) == 0) return &turb_formulas[i];
    return NULL;
}

const char *turb_names(void) { return "paper|ormel_cuzzi"; }

int turb_env_init(turb_env *t, const disk_state *d, double alpha, double vg_factor,
                  int brownian, err_t *e)
{
    if (!(alpha > 0 && vg_factor > 0))
        return err_set(e, ERR_INPUT, "turb: alpha and the V_g factor must be positive");
    t->alpha = alpha;
    t->vg = sqrt(vg_factor * alpha) * d->cs;
    double nu_t = alpha * d->cs * d->cs / d->omega;  /* paper sec. 4 */
    t->re = nu_t / d->nu_m;
    t->st_eta = 1.0 / sqrt(t->re);                   /* t_eta / t_L = Re^-1/2 (OC07 sec. 2) */
    t->temp = d->temp;
    t->brownian = brownian;
    return ERR_OK;
}

double turb_brownian(double temp, double m1, double m2)
{
    return sqrt(8.0 * DISK_KB * temp * (m1 + m2) / (M_PI * m1 * m2));
}

double turb_speed(const turb_formula *f, const turb_env *t, double st1, double st2, double m1,
                  double m2)
{
    double v2 = f->dv2(t, st1, st2);
    if (t->brownian) {
        double vb = turb_brownian(t->temp, m1, m2);
        v2 += vb * vb;
    }
    return sqrt(v2);
}

double turb_oc07_intermediate(double e)
{
    double y = TURB_OC07_YA;
    return 2.0 * y - (1.0 + e) + 2.0 / (1.0 + e) * (1.0 / (1.0 + y) + e * e * e / (y + e));
}
