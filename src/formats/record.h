/* record: one collision's inputs, outcome and cost, and the column table that
 * writes and reads it.  The collide stage writes these rows to its shards,
 * stats merges them into outcomes.h5, forest reads them as features and
 * targets.  Definitions of the outcome quantities: docs/analysis.md and the
 * paper's section 3 (displaced: position relative to the chondrule centre
 * changed by more than 1 %; lost: no longer connected to the surface). */
#ifndef DUSTRIM_RECORD_H
#define DUSTRIM_RECORD_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "h5io.h"

typedef struct {
    /* --- inputs --- */
    int64_t index;            /* 1, collision index in the campaign */
    int64_t pile;             /* 1, pile index in piles.h5 */
    int64_t projectile;       /* 1, projectile index in projectiles.h5 */
    int64_t proj_kind;        /* 1, 0 monomer, 1 BPCA, 2 BCCA, 3 compacted */
    int64_t proj_count;       /* 1, monomers in the projectile */
    double proj_mass;         /* kg */
    double r_sigma;           /* m, projectile equivalent radius */
    double speed;             /* m/s, impact speed */
    double angle;             /* rad, incidence angle from the pile axis */
    double impact_x, impact_y;/* m, aimed impact point on the pile's top plane */
    double ke;                /* J, 1/2 m v^2 of the projectile */
    int64_t seed;             /* 1, the collision's stream seed */
    int64_t pile_count;       /* 1, grains in the pile before */
    double thickness0;        /* m, rim thickness before */
    double porosity0;         /* 1, rim porosity before */
    double mass0;             /* kg, rim mass before */
    int64_t stratum;          /* 1, KE stratum of the sampling design, -1 unstratified */
    double w_log;             /* 1, design weight towards log-uniform speeds (design.h) */
    double w_uniform;         /* 1, design weight towards uniform speeds */
    /* --- outcome --- */
    int64_t displaced_pile;   /* 1, pile grains displaced but not lost */
    int64_t lost_pile;        /* 1, pile grains lost: attached before, detached after */
    int64_t loose_pile;       /* 1, pile grains not attached already before the impact */
    int64_t displaced_proj;   /* 1, projectile monomers displaced but kept */
    int64_t lost_proj;        /* 1, projectile monomers not attached at the end */
    double range_displaced;   /* m, largest distance first-contact point -> displaced grain */
    double range_lost;        /* m, the same for lost grains */
    double thickness1;        /* m, rim thickness after */
    double porosity1;         /* 1, rim porosity after */
    double mass1;             /* kg, rim mass after (kept projectile monomers count) */
    double dmass;             /* kg, mass1 - mass0 */
    double mean_r_lost;       /* m, mean radius of lost grains (NaN if none) */
    double mean_r_kept;       /* m, mean radius of grains that stay */
    int64_t fate;             /* 1, 0 stuck, 1 bounced, 2 restructured, 3 fragmented */
    /* --- the same grain states under the alternative readings of the paper's
     * definitions (outcome.h, docs/outcomes.md) --- */
    int64_t lost_pile_isolated;     /* 1, lost pile grains that touch no grain at the end */
    int64_t displaced_pile_cluster; /* 1, lost pile grains in a detached cluster that moved */
    int64_t displaced_pile_radial;  /* 1, kept pile grains whose distance to the centre changed */
    double thickness1_pile;   /* m, rim thickness after, pile grains only */
    double porosity1_pile;    /* 1, rim porosity after, pile grains only */
    /* --- cost and health --- */
    int64_t steps;            /* 1, integration steps */
    double t_stop;            /* s, end of the run (run.t_end unless the quiet stop ended it) */
    double cpu_s;             /* s, CPU time of the collision */
    double particle_steps;    /* 1, sum over steps of active particles */
    double energy_error;      /* 1, |energy budget residual| / impact KE */
    int64_t status;           /* 1, RECORD_OK, otherwise the engine's failure code (RECORD_STOP_*) */
    int64_t retries;          /* 1, reruns at half the timestep after safety stops (model.dt_retries) */
    double overlap_peak;      /* 1, largest sampled overlap / R_red */
    int64_t overlap_beyond;   /* 1, samples with an overlap above model.overlap_hertz */
} record_t;

/* The status column's codes: the engine's safety stops (DEM_FAIL_* of
 * src/engine/dem.h, equal by the compile-time assertions of
 * src/campaign/campaign.c, which fills the column), named here so that the
 * analysis reads the record without the engine's header (docs/layers.md). */
enum { RECORD_OK = 0, RECORD_STOP_NAN = 3, RECORD_STOP_OVERLAP = 4, RECORD_STOP_DT = 5,
       RECORD_STOP_ENERGY = 6 };

/* The impact kinetic energy of the ke column, the paper's KE = m v^2 / 2
 * (J, from kg and m/s): the one place it is written. */
static inline double record_ke(double mass, double speed) { return 0.5 * mass * speed * speed; }

typedef enum { RECORD_I64, RECORD_F64 } record_kind;

typedef struct {
    const char *name;         /* dataset name under /collisions */
    record_kind kind;
    size_t offset;            /* offsetof(record_t, field) */
    const char *units;
    const char *description;
} record_column;

extern const record_column record_columns[];
extern const size_t record_ncolumns;

/* Write n rows as /collisions/<column> datasets (the group is created). */
int record_write(h5io_file *f, const record_t *rows, size_t n, err_t *e);

/* Read all rows of /collisions; *rows is malloc'd (free()). */
int record_read(h5io_file *f, record_t **rows, size_t *n, err_t *e);

/* Value checks of campaign records (shards, outcomes; issue 16): the input
 * columns of every row and the outcome columns of rows with status 0
 * finite and in range, else ERR_INPUT naming the file, column, row and
 * collision.  Collision files of synthetic scenes carry NaN for what they
 * do not measure and are not checked. */
int record_check(const char *file, const record_t *rows, size_t n, err_t *e);

/* Column lookup by name; NULL if absent. */
const record_column *record_find(const char *name);

/* Value of a column in a row, as double. */
double record_get(const record_t *r, const record_column *c);

#endif
