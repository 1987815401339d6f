/* export: one stored frame of a collision for OVITO and ParaView.
 *
 * export_frame writes three files next to each other from STEM:
 *   STEM.h5    schema dustrim-export v1: /grains/{id, origin, radius,
 *              position, velocity, fate, contacts, vertex} of that frame (SI
 *              units), root attributes frame, time, source (the collision file);
 *   STEM.xdmf  an XDMF 3 description of STEM.h5 (ParaView: File > Open,
 *              "Xdmf3ReaderS"; meshio.read): a Polyvertex grid (connectivity
 *              /grains/vertex) whose points are the grain centres, with
 *              radius, velocity, fate, contacts, origin and id as point
 *              attributes referencing the HDF5 datasets by relative name;
 *   STEM.dump  a LAMMPS text dump (OVITO: File > Load File), SI units:
 *              ITEM: TIME (s), ITEM: TIMESTEP (the frame's position in the
 *              file's time order), NUMBER OF ATOMS, BOX BOUNDS ff ff ff (the
 *              grains' extent), ATOMS id type x y z radius vx vy vz fate
 *              contacts, with id = row + 1, type = origin + 1 (1 pile, 2
 *              projectile).
 * Fates are the outcome module's classes (OUTCOME_CLASS_CODES) of the
 * frame against the outcome's reference state, the classes the record
 * counts (src/analysis/outcome.h, outcome_classify_frame).  Every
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

/* A time series of the frames ks[0..nk) (time order) for OVITO and ParaView:
 *   STEM.h5    schema dustrim-trajectory v1: /grains/{id, origin, radius,
 *              vertex} once, /frames/NNNN/{position, velocity, fate,
 *              contacts} per frame (attributes time, s, and name);
 *   STEM.xdmf  an XDMF 3 temporal collection (GridType Collection,
 *              CollectionType Temporal) of one Polyvertex grid per frame,
 *              each with its Time; read by ParaView and by meshio's
 *              TimeSeriesReader;
 *   STEM.dump  a multi-frame LAMMPS text dump, each frame headed by
 *              ITEM: TIME (s) and ITEM: TIMESTEP (the frame index).
 * All three are written to temporary names and appear together. */
#define EXPORT_SERIES_SCHEMA "dustrim-trajectory"
int export_series(snap_t *s, const size_t *ks, size_t nk, const outcome_params *op,
                  const char *stem, const h5io_prov *prov, err_t *e);

/* Contact count per grain at positions pos (m): the grains closer than
 * (r_i + r_j)(1 + contact_tol), plus 1 when it touches the chondrule surface
 * (height |p - c| - R_ch <= r_i (1 + contact_tol)): the outcome module's
 * touching rule (src/analysis/outcome.h; contact_tol is outcome.contact_tol).  The
 * candidate pairs come from the pair list (src/geometry/neigh.h). */
int export_contacts(double contact_tol, double chondrule_radius, size_t n, const double *radius,
                    const double *pos, int32_t *contacts, err_t *e);

#endif
