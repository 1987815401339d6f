/* export: one stored frame of a collision for OVITO and ParaView.
 *
 * export_frame writes three files next to each other from STEM:
 *   STEM.h5    schema dustrim-export v1: /grains/{id, origin, radius,
 *              position, velocity, fate} of that frame (SI units), root
 *              attributes frame, time, source (the collision file);
 *   STEM.xdmf  an XDMF 3 description of STEM.h5 (ParaView: File > Open,
 *              "Xdmf3ReaderS"): a Polyvertex grid whose points are the grain
 *              centres, with radius, velocity, fate, origin and id as point
 *              attributes referencing the HDF5 datasets by relative name;
 *   STEM.dump  a LAMMPS text dump (OVITO: File > Load File), SI units:
 *              ITEM: TIMESTEP (the frame's position in the file's time
 *              order), NUMBER OF ATOMS, BOX BOUNDS ff ff ff (the grains'
 *              extent), ATOMS id type x y z radius vx vy vz fate, with
 *              id = row + 1, type = origin + 1 (1 pile, 2 projectile).
 * Fates are the outcome module's classes (OUTCOME_CLASS_CODES) of the
 * frame against the outcome's reference state, the classes the record
 * counts (src/outcome.h, outcome_classify_frame).  Every
 * file goes to "<name>.tmp" first and is renamed when complete.
 */
#ifndef DUSTRIM_EXPORT_H
#define DUSTRIM_EXPORT_H

#include "err.h"
#include "outcome.h"
#include "h5io.h"
#include "snap.h"

#define EXPORT_SCHEMA "dustrim-export"
#define EXPORT_SCHEMA_VERSION 1

int export_frame(snap_t *s, size_t k, const outcome_params *op, const char *stem,
                 const h5io_prov *prov, err_t *e);

#endif
