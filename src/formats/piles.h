/* piles: the pile library in memory and in piles.h5 (docs/data.md, schema
 * dustrim-piles v1).  All grains of all piles sit in one flat table; pile k
 * owns rows offset[k] .. offset[k]+count[k]-1.  Frame: pile axis +z, origin
 * on the chondrule surface under the axis, chondrule centre (0,0,-R_ch). */
#ifndef DUSTRIM_PILES_H
#define DUSTRIM_PILES_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "h5io.h"

#define PILES_SCHEMA "dustrim-piles"
#define PILES_SCHEMA_VERSION 1

typedef struct {
    size_t ngrains, npiles;     /* 1 */
    size_t cap_grains, cap_piles; /* 1, allocated rows */
    double *pos;                /* m, ngrains x 3, row-major */
    double *radius;             /* m */
    double *mass;               /* kg */
    int64_t *pile;              /* 1, owning pile of each grain */
    int64_t *offset, *count;    /* 1, per pile */
    int64_t *method;            /* 1, deposition method code per pile */
    int64_t *seed;              /* 1, stream seed per pile */
    double *porosity;           /* 1, per pile */
    double *thickness;          /* m, per pile */
    double *pmass;              /* kg, rim mass per pile */
    double chondrule_radius;    /* m */
    double pile_radius;         /* m */
    double density;             /* kg/m^3 */
    char method_codes[256];     /* e.g. "0 bpd, 1 bam1, 2 bam2, 3 aggregate" */
} piles_t;

void piles_init(piles_t *p);
void piles_free(piles_t *p);

/* Append one pile of n grains (positions n x 3) with its measured numbers. */
int piles_append(piles_t *p, const double *pos, const double *radius, const double *mass,
                 size_t n, int64_t method, int64_t seed, double porosity, double thickness,
                 double rim_mass, err_t *e);

int piles_write(const piles_t *p, const char *path, const h5io_prov *prov, err_t *e);
int piles_read(piles_t *p, const char *path, err_t *e);

#endif
