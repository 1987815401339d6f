/* projectiles: the projectile library in memory and in projectiles.h5
 * (docs/data.md, schema dustrim-projectiles v1).  All monomers of all
 * projectiles sit in one flat table; positions are relative to the owning
 * projectile's centre of mass. */
#ifndef DUSTRIM_PROJECTILES_H
#define DUSTRIM_PROJECTILES_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "h5io.h"

#define PROJECTILES_SCHEMA "dustrim-projectiles"
#define PROJECTILES_SCHEMA_VERSION 1

enum { PROJ_MONOMER = 0, PROJ_BPCA = 1, PROJ_BCCA = 2, PROJ_COMPACT = 3 };

typedef struct {
    size_t nmono, nproj;        /* 1 */
    size_t cap_mono, cap_proj;  /* 1, allocated rows */
    double *pos;                /* m, nmono x 3, relative to the projectile's centre of mass */
    double *radius;             /* m */
    int64_t *owner;             /* 1, owning projectile of each monomer */
    int64_t *offset, *count;    /* 1, per projectile */
    int64_t *kind;              /* 1, PROJ_* */
    int64_t *seed;              /* 1, stream seed */
    double *mass;               /* kg */
    double *r_sigma;            /* m, sqrt(<projected area>/pi) */
    double *r_gyration;         /* m */
    double density;             /* kg/m^3 */
} projectiles_t;

void projectiles_init(projectiles_t *p);
void projectiles_free(projectiles_t *p);

int projectiles_append(projectiles_t *p, const double *pos, const double *radius, size_t n,
                       int64_t kind, int64_t seed, double mass, double r_sigma,
                       double r_gyration, err_t *e);

int projectiles_write(const projectiles_t *p, const char *path, const h5io_prov *prov, err_t *e);
int projectiles_read(projectiles_t *p, const char *path, err_t *e);

#endif
