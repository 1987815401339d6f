/* dem: the many-body state (packed rows per grain), the force loops and the
 * velocity Verlet integrator for positions and spins (solid spheres,
 * I = 2/5 m r^2), the chondrule wall, the drag outside the pile radius, and
 * the exact work accounting where the contact force jumps (docs/physics.md,
 * "The discontinuity").  Forces: each pair once, summed per grain in pair
 * order (one thread: into the grains' sums at once; several: at incidence
 * slots, then summed), so results are bit-identical for any thread count. */
#ifndef DUSTRIM_DEM_H
#define DUSTRIM_DEM_H

#include <stddef.h>
#include <stdint.h>

#include "contact.h"
#include "err.h"
#include "neigh.h"

/* Dissipation channels (diagnostics and the energy budget). */
/* DEM_DISS_DEPART: the kinetic energy carried off by pieces taken out of the
 * integration when they had left for good (dem_depart). */
/* DEM_DISS_SLEEP: the kinetic energy a grain still had when it was put back
 * to rest (dem_params.sleep_speed), booked so that the budget closes. */
enum {
    DEM_DISS_NORMAL,
    DEM_DISS_SLIDE,
    DEM_DISS_ROLL,
    DEM_DISS_TWIST,
    DEM_DISS_DRAG,
    DEM_DISS_SLEEP,
    DEM_DISS_DEPART,
    DEM_NDISS
};

/* Grain origin tags (dem_init's origin): the drag acts on pile grains only. */
enum { DEM_ORIGIN_PILE = 0, DEM_ORIGIN_PROJECTILE = 1 };

/* Failure codes (record status): 0 ok. */
enum { DEM_OK = 0, DEM_FAIL_NAN = 3, DEM_FAIL_OVERLAP = 4, DEM_FAIL_DT = 5, DEM_FAIL_ENERGY = 6 };

typedef struct {
    double dt;               /* s, timestep */
    double skin;             /* m, Verlet skin */
    double cell_extra;       /* m, added to 2 x median radius for the cell edge (usually = skin) */
    int wall;                /* 1: the chondrule surface is present */
    double wall_radius;      /* m, chondrule radius R_ch */
    double wall_center[3];   /* m, chondrule centre */
    double drag_tau;         /* s, drag time F = -m v / tau (0: no drag) */
    double drag_radius;      /* m, drag acts on pile grains (origin DEM_ORIGIN_PILE) with
                                sqrt(x^2 + y^2) beyond this, never on the projectile */
    long sort_every;         /* 1, spatial sort every this many list rebuilds (0: never) */
    double neigh_partial;    /* 1, a list build searches only around the grains that moved since
                                the last one (neigh_update, the same list) while they are at
                                most this fraction of the scene (0: always a full build) */
    double overlap_max;      /* 1, stop when delta / R_red exceeds this */
    double overlap_hertz;    /* 1, samples with delta / R_red above this are counted (0: none) */
    double dt_max_fraction;  /* 1, stop when dt exceeds this fraction of the shortest contact time */
    double wake_speed;       /* m/s, a frozen grain wakes when an active grain in contact with it
                                moves faster than this (dem_freeze; 0: any contact wakes) */
    double sleep_speed;      /* m/s, an active grain whose speed and spin speed (|w| r) stay below
                                this for sleep_time is put back to rest (0: never) */
    double sleep_time;       /* s, how long a grain must stay that slow before it sleeps */
    int eta_coordination;    /* 1: each contact's friction regularisation is divided by the larger
                                coordination number of its two grains (stable in packings) */
    double dt_live;          /* 1, adaptive timestep: dt = this x the shortest Hertz contact time of
                                the live pairs (dem_live_contact_time; 0: dt fixed) */
    double dt_ceiling;       /* s, the adaptive timestep's upper bound */
    long dt_every;           /* 1, steps between timestep updates (and after every list rebuild) */
    double dt_growth;        /* 1, the adaptive timestep grows by at most this factor per update */
} dem_params;

/* The grains are stored in packed rows, one per grain, each holding what
 * one loop reads together (docs/engine.md, "Performance"):
 *   xr (x, y, z, r): position (m) and radius (m): the pair and grain loops;
 *   kin (kinematics): velocity (m/s), spin (rad/s), force (N), torque (N m),
 *       1/m (1/kg), 1/I (1/(kg m^2)) and m (kg): the drift and the closing
 *       kick;
 *   ref (reference positions): position at the last list build, and before
 *       the last drift (m), the reduced radius R r / (R + r) of the grain and
 *       the wall (m) and that contact's friction regularisation eta (kg/s,
 *       contact_eta);
 *   pred (predicted): velocity (m/s) and spin (rad/s) predicted to the end of
 *       the step and the grain's active contacts (grains and wall) at the
 *       last step (1): the pair loop, for two grains at once.
 * The DEM_X(d, p) ... macros name one field of grain p. */
enum { DEM_XR_X, DEM_XR_Y, DEM_XR_Z, DEM_XR_R, DEM_XR };
enum {
    DEM_KIN_VX, DEM_KIN_VY, DEM_KIN_VZ, DEM_KIN_WX, DEM_KIN_WY, DEM_KIN_WZ,
    DEM_KIN_FX, DEM_KIN_FY, DEM_KIN_FZ, DEM_KIN_TX, DEM_KIN_TY, DEM_KIN_TZ,
    DEM_KIN_IM, DEM_KIN_II, DEM_KIN_M, DEM_KIN = 16
};
enum { DEM_REF_X0, DEM_REF_Y0, DEM_REF_Z0, DEM_REF_XP, DEM_REF_YP, DEM_REF_ZP, DEM_REF_WR,
       DEM_REF_WE, DEM_REF = 8 };
enum { DEM_PRED_VX, DEM_PRED_VY, DEM_PRED_VZ, DEM_PRED_WX, DEM_PRED_WY, DEM_PRED_WZ, DEM_PRED_NC,
       DEM_PRED = 8 };

#define DEM_ROW(d, a, n, p, f) ((d)->a[(size_t)(n) * (size_t)(p) + (f)])
#define DEM_X(d, p) DEM_ROW(d, xr, DEM_XR, p, DEM_XR_X)
#define DEM_Y(d, p) DEM_ROW(d, xr, DEM_XR, p, DEM_XR_Y)
#define DEM_Z(d, p) DEM_ROW(d, xr, DEM_XR, p, DEM_XR_Z)
#define DEM_R(d, p) DEM_ROW(d, xr, DEM_XR, p, DEM_XR_R)
#define DEM_VX(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_VX)
#define DEM_VY(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_VY)
#define DEM_VZ(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_VZ)
#define DEM_WX(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_WX)
#define DEM_WY(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_WY)
#define DEM_WZ(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_WZ)
#define DEM_FX(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_FX)
#define DEM_FY(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_FY)
#define DEM_FZ(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_FZ)
#define DEM_TX(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_TX)
#define DEM_TY(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_TY)
#define DEM_TZ(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_TZ)
#define DEM_INVM(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_IM)
#define DEM_INVI(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_II)
#define DEM_M(d, p) DEM_ROW(d, kin, DEM_KIN, p, DEM_KIN_M)
#define DEM_X0(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_X0)
#define DEM_Y0(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_Y0)
#define DEM_Z0(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_Z0)
#define DEM_XP(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_XP)
#define DEM_YP(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_YP)
#define DEM_ZP(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_ZP)
#define DEM_WRRED(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_WR)
#define DEM_WETA(d, p) DEM_ROW(d, ref, DEM_REF, p, DEM_REF_WE)

/* Doubles per grain in dem_t.acc: the pair sums the one-thread force sweep
 * forms in its pair loop (force, torque, active contacts and a spare, so a
 * row is one 64-byte line), in the order in which the incidence slots would
 * be summed (dem.c, pair_chunk). */
enum { DEM_ACC = 8 };
/* Grain activity (dem_freeze): active; frozen (at rest until woken); pinned for good. */
enum { DEM_ACTIVE = 0, DEM_FROZEN = 1, DEM_PINNED = 2 };

typedef struct {
    double time;             /* s */
    double ekin_trans, ekin_rot; /* J */
    double e_elastic, e_adhesion; /* J, potential energies of the contacts */
    double diss[DEM_NDISS];  /* J, dissipated so far per channel */
    double residual;         /* J, energy the jump correction could not place (integrator error) */
    double total;            /* J, kinetic + potential + dissipated + residual */
    double max_overlap_ratio;/* 1, max delta / R_red over contacts */
    long contacts;           /* 1, active grain-grain and grain-wall contacts */
    double vmax;             /* m/s, largest grain speed */
} dem_diag_t;

typedef struct {
    size_t n;                /* 1, grains */
    double *xr, *kin, *ref, *pred; /* the packed rows (see DEM_XR ...; units per field there) */
    double *calm;            /* s, how long the grain has been slower than sleep_speed */
    int64_t *id;             /* 1, original index of each grain (spatial sorting permutes) */
    uint8_t *origin;         /* 1, caller's tag (DEM_ORIGIN_PILE 0, DEM_ORIGIN_PROJECTILE 1) */
    uint8_t *wstate[2];      /* 1, wall contact state (prev, cur) */
    double *wd[2], *wg[2];   /* m, N: wall overlap and conservative force (prev, cur) */
    uint8_t *wact;           /* 1, wall contact active */
    uint8_t *wnear;          /* 1, within reach of the wall until the next list build */
    uint8_t *nmoved;         /* 1, moved since the last list build (build_list's scratch) */
    long partial_builds;     /* 1, list builds that searched only around moved grains */
    double overlap_peak;     /* 1, largest overlap / R_red dem_check has seen */
    long overlap_beyond;     /* 1, dem_check samples with an overlap above par.overlap_hertz */
    uint8_t *frozen;         /* 1, DEM_ACTIVE / DEM_FROZEN / DEM_PINNED (NULL: all active) */
    int32_t *wlist;          /* 1, grains to wake, DEM_CHUNK slots per pair chunk */
    int32_t *chunk_nw;       /* 1, used slots per chunk */
    int32_t *xlist;          /* 1, pairs whose force regime changed (DEM_CHUNK per pair chunk) */
    int32_t *wxlist;         /* 1, grains whose wall regime changed (DEM_CHUNK per grain chunk) */
    int32_t *chunk_nx;       /* 1, used slots: of xlist per pair chunk, then of wxlist per grain chunk */
    size_t sweep_nchp, sweep_nchg; /* 1, pair and grain chunks of the last force sweep */
    /* the active set: only these grains and pairs are visited by a step */
    int32_t *alist;          /* 1, grains that are (or were, until compacted) active, ascending */
    size_t na_list;          /* 1, entries of alist */
    size_t na_dead;          /* 1, entries of alist that are at rest again */
    uint8_t *ain;            /* 1, per grain: listed in alist */
    int32_t *plist;          /* 1, pairs with an active grain (or dead until compacted), ascending */
    size_t np_list;          /* 1, entries of plist */
    size_t np_dead;          /* 1, entries of plist whose grains are both at rest */
    uint8_t *pin;            /* 1, per pair: listed in plist */
    int32_t *newp;           /* 1, scratch: pairs joining plist in one step */
    int32_t *newg;           /* 1, scratch: grains joining alist in one step */
    /* pair data, indexed like nl.pi / nl.pj */
    neigh_t nl;
    size_t pcap;             /* 1, allocated pair rows */
    double *prred, *pmred;   /* m, kg */
    double *peta;            /* kg/s, the pair's friction regularisation (contact_eta) */
    double *pdelta[2], *pfcons[2]; /* m, N: overlap and conservative normal force (prev, cur) */
    uint8_t *ps[2];          /* 1, pair state (prev, cur) */
    uint8_t *pact;           /* 1, the pair's contact is active */
    /* per incidence (nl.inc order: each grain's pairs together, in pair order) */
    double *incft;           /* N, N m: the pair's force and torque on this grain (6 each) */
    uint8_t *sact;           /* 1, the pair's contact is active */
    /* per grain, the one-thread sweep's pair sums (DEM_ACC each: force (N), torque (N m), active
       contacts (1), a spare), added in pair order, as the incidence slots are summed */
    double *acc;
    int cur;                 /* 1, which of the [2] arrays is current */
    /* chunk sums of dissipated power */
    size_t nchunk_cap;       /* 1 */
    double *chunk_p;         /* W, DEM_NDISS per chunk */
    int64_t *chunk_first;    /* 1, first pile-projectile contact per chunk (-1 none) */
    double p_prev[DEM_NDISS];/* W, dissipated power at the last step */
    double diss[DEM_NDISS];  /* J */
    double residual;         /* J */
    /* model */
    contact_model cm;
    dem_params par;
    double reach_max;        /* m, bonded contacts persist to this negative overlap */
    double cell;             /* m, cell edge */
    double r_min, m_min;     /* m, kg: the smallest grain (timestep check) */
    long step;               /* 1 */
    double dt_low, dt_high;  /* s, the shortest and longest timestep taken */
    double t;                /* s */
    long rebuilds;           /* 1 */
    double particle_steps;   /* 1, sum over steps of the active grains */
    size_t nactive;          /* 1, active grains now */
    long n_woken;            /* 1, times a frozen or sleeping grain was woken */
    long n_slept;            /* 1, times an active grain was put back to rest */
    long events;             /* 1, contacts made or broken so far (force regime changes) */
    uint8_t *away;           /* 1, per grain (scene order): departed (dem_departed; NULL: none) */
    uint8_t *ghost;          /* 1, per grain (original order): taken out by dem_depart (NULL: none) */
    uint8_t *parked;         /* 1, per grain (scene order): a ghost at the last list build, which
                                searched it at its parking place (build_list) */
    double park_z;           /* m, height of the ghosts' parking plane (NaN: not placed yet) */
    double *dep_vel;         /* m/s, rad/s, m: per grain (original order), its velocity and spin at
                                t_end and its displacement from where it left to its place at t_end
                                (9 each; dem_depart) */
    int32_t *dep_root;       /* 1, scratch of dem_departed: union-find parents (n + 1, the wall n) */
    double *dep_sum;         /* kg, kg m, kg m/s: scratch of dem_departed, 7 sums per root */
    uint8_t *dep_flag;       /* 1, scratch of dem_departed: per root, wall-linked or approached */
    int64_t first_cross;     /* 1, a pair index with a pile-projectile contact now (-1 none) */
    int fail;                /* 1, DEM_FAIL_* of a stopped run */
} dem_t;

/* Set up n grains (positions, velocities, spins as n x 3 rows; omega may be
 * NULL for no spin), compute the first forces.  par is copied and fixed from
 * then on: the wall's radius and centre are folded into per-grain data (the
 * grain-wall reduced radius, the near-wall flags). */
int dem_init(dem_t *d, size_t n, const double *pos, const double *vel, const double *omega,
             const double *radius, const double *mass, const uint8_t *origin,
             const contact_model *cm, const dem_params *par, err_t *e);
void dem_free(dem_t *d);

/* Freeze grains: flag[i] (caller's original order) is DEM_ACTIVE, DEM_FROZEN
 * or DEM_PINNED.  Frozen and pinned grains are put at rest (velocity, spin
 * and force zero).  A frozen grain wakes (with zero force for its first
 * half-kick) when a contact with an active grain is made or broken, or when
 * an active grain touching it moves faster than par.wake_speed.  With
 * par.sleep_speed > 0 an active grain that stays slower than that for
 * par.sleep_time is frozen again (its kinetic energy booked as
 * DEM_DISS_SLEEP).  A step costs in proportion to the active grains and their
 * pairs, not to the scene. */
int dem_freeze(dem_t *d, const uint8_t *flag, err_t *e);

/* One velocity Verlet step. */
int dem_step(dem_t *d, err_t *e);

/* Energies and counts now (fixed summation order). */
void dem_diag(const dem_t *d, dem_diag_t *out);

/* Safety: NaN/inf, timestep, overlap (in that order).  Fills d->fail and e. */
int dem_check(dem_t *d, const dem_diag_t *g, err_t *e);

/* State in the caller's original grain order (n x 3 rows each; any may be NULL). */
void dem_state(const dem_t *d, double *pos, double *vel, double *omega);

/* Contact point of pair k (m): on the line of centres, at R_i - delta/2 from i. */
void dem_contact_point(const dem_t *d, int64_t k, double *p);

/* Departed material (docs/engine.md, "Departed material"): the connected
 * pieces (grains joined by active contacts) that touch neither the chondrule
 * nor anything else, whose centre of mass moves away from the chondrule
 * centre and whose listed neighbour pairs with other pieces all separate,
 * with gaps above the skin.  Flags them in d->away (allocated here) and returns the kinetic energy they
 * carry (J, translation and spin) in *ekin_away and their grains in *n_away.
 * The dynamics do not change. */
int dem_departed(dem_t *d, double *ekin_away, size_t *n_away, err_t *e);

/* Whether every flagged piece's straight path over the next t_left seconds
 * (its centre of mass at its velocity, swept with the piece's bounding
 * radius plus the skin) misses the chondrule and every unflagged grain, each
 * on its own straight line from where it is now (relative motion).  Returns 1 clear, 0 not (*blocker: the first grain in the way,
 * -1 the wall), and unflags the pieces that are not clear. */
int dem_departure_clear(dem_t *d, double t_left, int64_t *blocker);

/* Take the flagged pieces out of the scene: each becomes a ghost, pinned at
 * rest where it is, in no pair of the neighbour list (build_list searches it
 * far away), so nothing touches it.  Its kinetic energy and the potential
 * energy of its inner contacts are booked as DEM_DISS_DEPART (the budget
 * closes); its velocity and spin at t_end and its rigid displacement to
 * where it will be then (a straight line, or the drag's exponential for a
 * piece of pile grains beyond the drag radius) are kept for
 * dem_depart_finish.  *removed: the grains taken out. */
int dem_depart(dem_t *d, double t_left, size_t *removed, err_t *e);

/* Move the ghosts to their places at t_end with their velocities and spins
 * then (after the last step, for the final state). */
void dem_depart_finish(dem_t *d);

/* The shortest Hertz contact time among the live pairs (s; INFINITY when
 * none): each pair with an active grain that is in contact or closing in,
 * grain-grain and grain-wall, at its own reduced radius and mass and its
 * energy-equivalent impact speed v^2 = v_n^2 + 2 U_el / m_red (U_el the
 * Hertz elastic energy of its overlap; docs/engine.md, "The adaptive
 * timestep"). */
double dem_live_contact_time(const dem_t *d);

/* Shortest Hertz contact time of the scene's smallest pair at relative speed v. */
double dem_min_contact_time(const dem_t *d, double v);

#endif
