/* lammps: read a LAMMPS data file of atom_style sphere (the format written by
 * LAMMPS's write_data and read by read_data) into grain positions and radii
 * (docs/piles.md, "From LAMMPS").
 *
 * Header keywords read: "N atoms", "xlo xhi", "ylo yhi", "zlo zhi"; a
 * tilted (triclinic) box is refused.  The Atoms section holds per line
 *   atom-ID atom-type diameter density x y z [ix iy iz]
 * (image flags unwrap periodic positions); other sections (Velocities,
 * Masses, ...) are skipped.  Values are converted from the LAMMPS unit
 * system named (a table: si, cgs, micro, nano) to SI.  Grains are returned
 * sorted by atom ID, so the file's line order does not matter. */
#ifndef DUSTRIM_LAMMPS_H
#define DUSTRIM_LAMMPS_H

#include <stddef.h>

#include "err.h"

typedef struct {
    const char *name;   /* LAMMPS "units" style */
    double length;      /* m per length unit */
    double density;     /* kg/m^3 per density unit (mass / length^3) */
    const char *doc;
} lammps_units;

extern const lammps_units lammps_unit_styles[];
extern const size_t lammps_nunit_styles;

/* The unit style called name, or NULL. */
const lammps_units *lammps_units_find(const char *name);

typedef struct {
    size_t n;            /* 1, atoms */
    double *pos;         /* m, n x 3, unwrapped */
    double *radius;      /* m */
    double *density;     /* kg/m^3 */
    long *id;            /* 1, LAMMPS atom IDs, ascending */
    double lo[3], hi[3]; /* m, box bounds */
} lammps_data;

/* Read path; ERR_INPUT with "path:line: what" for anything malformed. */
int lammps_read(const char *path, const lammps_units *u, lammps_data *d, err_t *e);
void lammps_free(lammps_data *d);

#endif
