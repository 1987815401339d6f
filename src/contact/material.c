#include <stddef.h>

#include "material.h"

/* Defaults: the paper's ice (Y, nu, gamma, rho as stated in its Method
 * section).  A = 2.56e-10 s: restitution 0.80 at 1 m/s for two 1 um ice
 * grains (Mueller & Poeschel 2011 Pade form with beta = A (rho_H/m)^(2/5) for the
 * paper's form of eq. rep, which has no factor 3/2 on A; the fit is
 * written down in docs/physics.md).  xi = 8e-10 m: Wada et al. 2007's ice
 * value (physics.md section 2). */
static const conf_key material_keys[] = {
    {"material", "name", CONF_STR, "", "ice-paper", 0, 0, NULL, offsetof(material_t, name),
     "label of the material (free text, goes into the provenance)"},
    {"material", "Y", CONF_REAL, "Pa", "70e9", 1e6, 1e13, NULL, offsetof(material_t, Y),
     "Young's modulus; 70 GPa as the paper states (real ice: 7-9.5 GPa)"},
    {"material", "nu", CONF_REAL, "1", "0.31", 0, 0.499, NULL, offsetof(material_t, nu),
     "Poisson's ratio (paper: 0.31)"},
    {"material", "gamma", CONF_REAL, "J/m^2", "0.19", 0, 10, NULL, offsetof(material_t, gamma),
     "surface energy of one surface; gamma_eff = 2 gamma (paper: 0.19, Gundlach et al. 2011)"},
    {"material", "rho", CONF_REAL, "kg/m^3", "1000", 1, 1e5, NULL, offsetof(material_t, rho),
     "grain density (paper: 1 g/cm^3)"},
    {"material", "A", CONF_REAL, "s", "2.56e-10", 0, 1e-6, NULL, offsetof(material_t, A),
     "viscoelastic dissipation constant; default: restitution 0.80 at 1 m/s for 1 um ice grains "
     "(docs/physics.md)"},
    {"material", "xi", CONF_REAL, "m", "8e-10", 0, 1e-6, NULL, offsetof(material_t, xi),
     "rolling yield distance xi_yield (Wada et al. 2007 ice: 8 A)"},
};

const conf_schema material_schema = {
    "material", "Grain material read by dustrim-collide (pipeline/config/materials/*.conf).",
    material_keys, sizeof material_keys / sizeof material_keys[0]};

double material_M(const material_t *m) { return m->Y / (2.0 * (1.0 - m->nu * m->nu)); }
double material_G(const material_t *m) { return m->Y / (2.0 * (1.0 + m->nu)); }
double material_gamma_eff(const material_t *m) { return 2.0 * m->gamma; }
