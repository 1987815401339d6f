/* material: the grain material (elastic constants, surface energy, density,
 * dissipation constant) as its own small config schema, so that material
 * files (pipeline/config/materials/<name>.conf) can be swapped under any run.
 * Defaults are the paper's ice (Method, "Parameter selection"); A is the
 * project's fit (docs/physics.md, "How A was fixed"). */
#ifndef DUSTRIM_MATERIAL_H
#define DUSTRIM_MATERIAL_H

#include "conf.h"
#include "err.h"

typedef struct {
    double Y;        /* Pa, Young's modulus */
    double nu;       /* 1, Poisson's ratio */
    double gamma;    /* J/m^2, surface energy of one surface */
    double rho;      /* kg/m^3, grain density */
    double A;        /* s, viscoelastic dissipation constant (paper eq. rep) */
    double xi;       /* m, rolling yield distance xi_yield (paper eq. e_ro) */
    char name[CONF_STR_MAX]; /* label of the material */
} material_t;

/* The schema of a material file (section [material]). */
extern const conf_schema material_schema;

/* Derived moduli: reduced modulus M = Y / (2 (1 - nu^2)) (paper, after eq.
 * rep), shear modulus G = Y / (2 (1 + nu)), gamma_eff = 2 gamma (paper, after
 * eq. e_f_adh). */
double material_M(const material_t *m);   /* Pa */
double material_G(const material_t *m);   /* Pa */
double material_gamma_eff(const material_t *m); /* J/m^2 */

#endif
