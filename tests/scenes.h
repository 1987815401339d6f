/* Tiny libraries built in code for the campaign and tradeoff tests: one
 * layer of touching grains on the chondrule cap, and the smallest
 * projectiles (a monomer and a two-monomer aggregate). */
#ifndef DUSTRIM_TEST_SCENES_H
#define DUSTRIM_TEST_SCENES_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "piles.h"
#include "projectiles.h"
#include "rim.h"

#define R_CH 500e-6
#define RHO 1000.0

/* One layer of touching grains on the chondrule cap, around the axis. */
static inline void scene_layer_pile(piles_t *pl)
{
    double pos[19 * 3], rad[19], mass[19];
    size_t n = 0;
    double r = 1e-6;
    for (int i = -2; i <= 2; i++)
        for (int j = -2; j <= 2; j++) {
            if (abs(i + j) > 2 || n >= 19) continue;
            double x = 2 * r * (i + 0.5 * j), y = 2 * r * (sqrt(3.0) / 2 * j);
            double rr = R_CH + r; /* centre on the sphere of radius R_ch + r */
            pos[3 * n] = x;
            pos[3 * n + 1] = y;
            pos[3 * n + 2] = sqrt(rr * rr - x * x - y * y) - R_CH;
            rad[n] = r;
            mass[n] = RHO * 4.0 / 3.0 * M_PI * r * r * r;
            n++;
        }
    rim_geom g = {R_CH, 50e-6, 0.95, 0.5, 1L << 12};
    rim_state s;
    err_t e = {0};
    rim_measure(&g, pos, rad, mass, NULL, n, &s, &e);
    piles_init(pl);
    pl->chondrule_radius = R_CH;
    pl->pile_radius = 50e-6;
    pl->density = RHO;
    strcpy(pl->method_codes, "0 test");
    piles_append(pl, pos, rad, mass, n, 0, 1, s.porosity, s.thickness, s.mass, &e);
}

/* Projectile 0: a 0.5 um monomer; 1: two of them touching (BPCA). */
static inline void scene_projectiles(projectiles_t *p)
{
    err_t e = {0};
    projectiles_init(p);
    p->density = RHO;
    double r = 0.5e-6, m = RHO * 4.0 / 3.0 * M_PI * r * r * r;
    double one[3] = {0, 0, 0}, two[6] = {-r, 0, 0, r, 0, 0}, rr[2] = {r, r};
    projectiles_append(p, one, rr, 1, PROJ_MONOMER, 1, m, r, r * sqrt(0.6), &e);
    projectiles_append(p, two, rr, 2, PROJ_BPCA, 2, 2 * m, 1.3 * r, r * 1.1, &e);
}

#endif
