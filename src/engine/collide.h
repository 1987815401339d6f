/* collide: set up and run one collision of projectile j into pile k (or a
 * head-on two-sphere collision), with the configuration of the collide stage.
 * This is the in-process API the campaign driver calls for each collision;
 * dustrim-collide is a thin program around it. */
#ifndef DUSTRIM_COLLIDE_H
#define DUSTRIM_COLLIDE_H

#include <stddef.h>
#include <stdint.h>

#include "cli.h"
#include "conf.h"
#include "contact.h"
#include "dem.h"
#include "err.h"
#include "material.h"
#include "piles.h"
#include "projectiles.h"

typedef struct {
    /* [run] */
    double t_end;            /* s, simulated time of one collision (paper: 5 us) */
    long diag_every;         /* 1, steps between diagnostics and safety checks */
    /* [model] */
    char law[CONF_STR_MAX];  /* contact law name (contact_laws) */
    char material[CONF_STR_MAX]; /* material file, "builtin" = the built-in paper ice */
    char eta_form[CONF_STR_MAX]; /* friction regularisation form (contact_eta_forms) */
    double eta_time;         /* 1, contact_time form: m_red / eta in well-speed contact times */
    double eta_factor;       /* 1, paper_dt form: eta = eta_factor m_red / dt (paper: 0.1) */
    double energy_max;       /* 1, stop when the budget error exceeds this x the largest energy held */
    int eta_coordination;    /* 1, eta of a contact / the larger coordination number of its grains */
    double dt;               /* s, fixed timestep; 0 = the rule dt_factor x t_c */
    double dt_factor;        /* 1, dt = dt_factor x shortest contact time */
    double dt_max_fraction;  /* 1, safety: stop if dt > this x shortest contact time */
    double overlap_max;      /* 1, safety: stop if delta / R_red exceeds this */
    double overlap_hertz;    /* 1, samples with delta / R_red above this are counted (Hertz range) */
    long dt_retries;         /* 1, reruns at half the timestep after a safety stop */
    int dt_adapt;            /* 1, the timestep follows the live contacts (dem_live_contact_time) */
    long dt_adapt_every;     /* 1, steps between adaptive timestep updates */
    double dt_growth;        /* 1, largest growth of the adaptive timestep per update */
    /* [neigh] */
    double skin_factor;      /* 1, Verlet skin = skin_factor x smallest radius */
    long sort_every;         /* 1, spatial sort every this many list rebuilds */
    double neigh_partial;    /* 1, partial list builds while at most this fraction of grains moved */
    /* [wall] */
    int wall;                /* 1, the chondrule surface is a wall */
    double chondrule_radius; /* m, 0 = the pile library's value */
    /* [drag] */
    double drag_tau;         /* s, F = -m v / tau beyond the pile radius; 0 = off */
    double drag_radius;      /* m, 0 = the pile library's pile radius */
    /* [projectile] */
    double gap;              /* m, clearance between projectile and pile top at t = 0 */
    double impact_radius;    /* m, impact points drawn uniformly within this disk */
    /* [speed]: the speed knobs, each neutral at its reference value (docs/engine.md) */
    double stiffness;        /* 1, Young's modulus factor (1: the material's) */
    double stiffness_overlap;/* 1, the factor is raised so that the predicted head-on overlap of the
                                smallest pair at the impact speed stays below this x R_red */
    int settle;              /* 1, relax the pile alone (damped) before the projectile arrives */
    int seat;                /* 1, put every touching contact of the pile at its equilibrium overlap */
    double seat_tol;         /* 1, contacts: pairs whose gap is below this x (R_i + R_j) */
    double seat_res;         /* 1, seated when every contact is within this x delta_eq of delta_eq */
    long seat_sweeps;        /* 1, most seating sweeps before the pile is an error */
    double seat_omega;       /* 1, over-relaxation factor of the seating sweeps */
    double settle_tau;       /* s, drag time of the settling (0: settle_tau_tc x t_c) */
    double settle_ke;        /* 1, settling ends when KE < this x |pile potential energy| */
    double settle_tmax;      /* s, settling gives up after this long */
    int freeze;              /* 1, pile grains start frozen and wake when reached */
    double wake_fraction;    /* 1, wake speed = this x impact speed */
    double sleep_fraction;   /* 1, sleep speed = this x impact speed (0: grains never re-freeze) */
    double sleep_window;     /* s, a grain slower than the sleep speed this long is re-frozen */
    double drop_radius;      /* m, grains farther than the reach from the impact point are dropped
                                (0: off) */
    double drop_ke_ref;      /* J, reach = drop_radius x max(1, (KE / drop_ke_ref)^(1/3)) + the
                                projectile's radius */
    double quiet_ke;         /* 1, early stop when KE < this x impact KE ... (0: off) */
    double quiet_window;     /* s, ... and no contact was made or broken for this long */
    int depart;              /* 1, pieces that have left for good are taken out (dem_depart) */
    /* [twobody] */
    double twobody_tmax;     /* 1, two-body runs stop (stuck) after this many contact times */
} collide_params;

extern const conf_schema collide_schema;

/* Load the collide config (NULL: defaults), then the material file it names
 * (or the built-in ice), then the --set overrides: a key of the material
 * schema goes to the material, any other to the collide config. */
int collide_load(const char *path, const cli_sets *sets, collide_params *P, material_t *mat,
                 err_t *e);

/* Canonical text and hash of both resolved configurations. */
char *collide_canonical(const collide_params *P, const material_t *mat);
void collide_hash_hex(const collide_params *P, const material_t *mat, char out[17]);

/* The timestep rule (docs/physics.md, "Timestep"): dt_factor x the Hertz
 * contact time of the smallest pair at v_ref = max(v, v_well), v_well the
 * speed gained falling into the adhesion well; or P->dt when set. */
double collide_timestep(const collide_params *P, const contact_model *cm, double r_min,
                        double m_min, double v);

typedef struct {
    double restitution;      /* 1, separation speed / impact speed (0 when stuck) */
    int stuck;               /* 1, still in contact at the end */
    double contact_time;     /* s, first touch to last separation (interpolated) */
    double max_overlap;      /* m, largest overlap */
    double dt;               /* s, timestep used */
    long steps;              /* 1 */
    double energy_error;     /* 1, |budget residual| / max(impact KE, |E potential| at t = 0) */
    double diss_normal;      /* J, dissipated in normal damping */
    double ke0;              /* J, kinetic energy at the start (COM frame) */
} collide_two_body_result;

/* The contact model of a run: the named law for the material, with Young's
 * modulus scaled by `stiffness` (M and G scale with it; adhesion force,
 * surface energy, damping time A and friction caps are kept). */
int collide_model(const collide_params *P, const material_t *mat, double stiffness,
                  contact_model *cm, err_t *e);

/* Head-on collision of two spheres (radii r1, r2, relative speed v). */
int collide_two_body(const collide_params *P, const material_t *mat, double r1, double r2,
                     double v, collide_two_body_result *out, err_t *e);

/* What pile.seat did to one pile (docs/piles.md, "Seating"). */
typedef struct {
    double shift;            /* m, largest move of a grain */
    long contacts;           /* 1, library contacts seated (grain-grain and grain-chondrule) */
    long added;              /* 1, pairs the seating pushed into overlap, seated too */
    long sweeps;             /* 1, Gauss-Seidel sweeps */
    double residual;         /* 1, largest |delta - delta_eq| / delta_eq in the last sweep */
    long open;               /* 1, seated contacts left open (delta <= 0; over-constrained grains) */
} collide_seat_info;

/* Seat pile k of the library with the configuration's contact law and
 * material at Young's modulus factor `stiffness` (pile.seat, whatever its
 * value): pos (count[k] x 3) receives the seated positions.  An error when
 * the pile cannot be seated or a contact opens. */
int collide_seat(const collide_params *P, const material_t *mat, double stiffness,
                 const piles_t *pl, size_t k, double *pos, collide_seat_info *info, err_t *e);

enum { COLLIDE_FRAME_FIRST, COLLIDE_FRAME_MID, COLLIDE_FRAME_END, COLLIDE_NFRAMES };
extern const char *const collide_frame_names[COLLIDE_NFRAMES];

typedef struct {
    const piles_t *piles;    /* library of piles */
    size_t pile;             /* 1, pile index */
    const projectiles_t *proj; /* library of projectiles */
    size_t projectile;       /* 1, projectile index */
    double speed;            /* m/s */
    double angle;            /* rad, incidence angle from the pile axis */
    double impact_x, impact_y; /* m, aimed point on the pile's top plane */
    uint64_t seed;           /* 1, stream seed (orientation, azimuth) */
    int frames;              /* 1, 0: keep no frames; 1 + N: keep first_contact / mid / end
                              * and N frames seq_NNNN evenly spaced over [0, run.t_end]
                              * (an animation; N at most COLLIDE_MAX_SEQUENCE); after an
                              * early stop the rest hold the final (quiet) state at their
                              * own times */
} collide_input;

#define COLLIDE_MAX_SEQUENCE 1000

typedef struct {
    size_t n, n_pile;        /* 1, grains; the first n_pile are the pile's */
    double *radius, *mass;   /* m, kg */
    uint8_t *origin;         /* 1, 0 pile, 1 projectile */
    double *pos0, *vel0;     /* m, m/s: initial state, n x 3 */
    double *pos1, *vel1, *omega1; /* m, m/s, rad/s: final state */
    double *frame_pos[COLLIDE_NFRAMES], *frame_vel[COLLIDE_NFRAMES]; /* m, m/s */
    double frame_time[COLLIDE_NFRAMES]; /* s */
    int have_frame[COLLIDE_NFRAMES]; /* 1 */
    size_t nseq;             /* 1, sequence frames kept (collide_input.frames - 1) */
    double *seq_pos, *seq_vel; /* m, m/s: nseq x n x 3 */
    double *seq_time;        /* s, nominal time of each sequence frame */
    double first_contact[3]; /* m, first pile-projectile contact point (NaN if none) */
    double first_contact_time; /* s */
    double azimuth;          /* rad, azimuth of the incoming direction */
    size_t ndiag, cap_diag;  /* 1 */
    dem_diag_t *diag;        /* diagnostics series */
    long steps;              /* 1 */
    double wall_s, cpu_s;    /* s */
    double particle_steps;   /* 1 */
    long list_builds;        /* 1, pair-list builds (full and partial) */
    long partial_builds;     /* 1, of them built around the moved grains only (neigh_update) */
    double overlap_peak;     /* 1, largest sampled overlap / R_red (pairs and the wall) */
    long overlap_beyond;     /* 1, diagnostics samples with an overlap above overlap_hertz */
    double dt;               /* s */
    double ke;               /* J, impact kinetic energy */
    double energy_error;     /* 1, max |budget residual| over the run / E_scale, E_scale = max(impact
                                KE, the largest kinetic + |elastic| + |adhesive| energy the scene
                                held at any sample) */
    double energy_scale;     /* J, that E_scale */
    double t_stop;           /* s, simulated time at the end of the run (t_end unless stopped early) */
    int quiet_stop;          /* 1, the run ended early because the scene was quiet */
    double dt_low, dt_high;  /* s, the shortest and longest timestep taken (model.dt_adapt) */
    size_t n_departed;       /* 1, grains taken out of the integration (speed.depart) */
    size_t n_blocked;        /* 1, samples at which a departing piece was kept because its path was
                                not clear */
    double stiffness;        /* 1, Young's modulus factor used (>= speed.stiffness, see there) */
    collide_seat_info seat;  /* what pile.seat did (zeros: off) */
    uint8_t *dropped;        /* 1, per grain: 1 dropped from the scene (final = initial position) */
    size_t n_dropped, n_pinned; /* 1, dropped grains, pinned boundary grains */
    double reach;            /* m, reach of the impact (drop_radius > 0), else 0 */
    long settle_steps;       /* 1, steps of the settling */
    double settle_cpu_s;     /* s, CPU time of the settling (not in cpu_s) */
    double settle_ke_end;    /* J, kinetic energy when the settling ended */
    double settle_shift_max; /* m, largest displacement of a grain by the settling */
    size_t n_woken;          /* 1, times a frozen or re-frozen grain was woken during the run */
    size_t n_slept;          /* 1, times an active grain was re-frozen (speed.sleep_fraction) */
    long retries;            /* 1, reruns at half the timestep before this result (model.dt_retries) */
    double dt_first;         /* s, the timestep of the first attempt (dt: the one that ran) */
    int status;              /* 1, DEM_OK or DEM_FAIL_* */
    char message[ERR_MSG_MAX]; /* the failure message, "" when ok */
} collide_result;

/* Run one collision.  Returns ERR_INPUT for bad inputs (index out of range,
 * ...), ERR_RUNTIME for allocation failures; a NaN, timestep or energy stop is rerun at
 * half the timestep up to P->dt_retries times (an overlap stop is not); a run still stopped
 * returns ERR_OK with res->status != 0 and res->message set.  res->wall_s, cpu_s and
 * particle_steps add up every attempt; every other field is the last attempt's. */
int collide_run(const collide_params *P, const material_t *mat, const collide_input *in,
                collide_result *res, err_t *e);
void collide_result_free(collide_result *res);

#endif
