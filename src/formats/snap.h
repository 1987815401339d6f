/* snap: one collision file (collision.h5, schema dustrim-collision v1,
 * docs/data.md) opened for rendering and exporting.
 *
 * A "frame" is one stored state of all N grains: "initial" (the
 * /grains/initial_position, t = 0, no velocities stored), any group under
 * /frames (first_contact, mid, end, and whatever else the collide stage kept,
 * each with a "time" attribute), or "final" (/final, time = the largest frame
 * time).  Frames are listed in time order.
 */
#ifndef DUSTRIM_SNAP_H
#define DUSTRIM_SNAP_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "h5io.h"

#define SNAP_SCHEMA "dustrim-collision"
#define SNAP_SCHEMA_VERSION 1
#define SNAP_NAME_MAX 64
#define SNAP_MAX_FRAMES 4096

typedef struct {
    char name[SNAP_NAME_MAX];  /* "initial", a /frames member, or "final" */
    double time;               /* s */
} snap_frame_info;

typedef struct {
    h5io_file f;               /* open collision file */
    size_t n;                  /* grains (pile + projectile) */
    size_t n_pile;             /* rows with origin 0 */
    double *radius;            /* m, n */
    int64_t *origin;           /* 1, n: 0 pile grain, 1 projectile monomer */
    double *pos0;              /* m, n x 3, initial positions */
    double chondrule_radius;   /* m */
    double pile_radius;        /* m */
    size_t nframes;            /* entries of frames[] */
    snap_frame_info *frames;   /* time-ordered, "initial" first, "final" last */
} snap_t;

/* Open and read the grain table and the frame list.  A missing or foreign
 * file, a wrong schema, inconsistent sizes: ERR_INPUT, one line. */
int snap_open(snap_t *s, const char *path, err_t *e);
void snap_close(snap_t *s);

/* Index of a frame by name; -1 if absent. */
long snap_find(const snap_t *s, const char *name);

/* "initial, first_contact, mid, end, final" for messages. */
void snap_names(const snap_t *s, char *buf, size_t n);

/* Positions (m, n x 3) and velocities (m/s, n x 3; zeros for "initial",
 * which stores none) of frame k; free() both. */
int snap_read(snap_t *s, size_t k, double **pos, double **vel, err_t *e);

#endif
