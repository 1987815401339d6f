/* campaign: the collision campaign of the collide stage (issue 4).
 *
 * Collision i of a campaign of N draws, from its own stream
 * rng_stream(seed, "campaign", i): a pile uniformly from the pile library;
 * a projectile (a monomer with probability monomer_fraction, else an
 * aggregate, each uniformly among its kind); a speed log-uniform in
 * [speed_min, speed_max]; an incidence angle uniform in [0, angle_max]; an
 * aim point uniform in the disk of the collide config's impact_radius; and
 * the collision's own engine seed.  Shard k of K runs the collisions
 * i = k, k + K, k + 2K, ... (interleaved, so every shard sees the same mix
 * of cheap and expensive impacts).
 *
 * Resuming: after each finished collision the shard appends its record to
 * "<shard>.part" (a text header, then raw record rows each followed by its
 * 64-bit FNV-1a checksum, flushed and synced).  The header hashes every
 * input a collision depends on: the configuration hash the caller passes,
 * the engine and material (collide_hash_hex), the campaign keys, the
 * content of both libraries (every array a collision reads), the program
 * version (VERSION: bumped when results change), the shard, the shard
 * count, the campaign size and the record layout.  A restarted shard keeps
 * the complete rows of a .part whose header matches, up to the first row
 * whose checksum fails (a note says so), and continues after them; a .part
 * of other inputs is discarded with a note naming the field that differs.
 * The .part is locked (flock) while a shard runs: a second process on the
 * same shard fails at once (exit 2) instead of appending to it.  The final
 * HDF5 shard is written (temporary name, rename) only when every collision
 * of the shard is done, and the .part is removed then.  Since every
 * collision depends only on (configuration, seed, i), a resumed shard holds
 * the same rows as an uninterrupted one, up to the CPU-time column. */
#ifndef DUSTRIM_CAMPAIGN_H
#define DUSTRIM_CAMPAIGN_H

#include <stddef.h>
#include <stdint.h>

#include "collide.h"
#include "conf.h"
#include "design.h"
#include "cost.h"
#include "err.h"
#include "outcome.h"
#include "piles.h"
#include "projectiles.h"
#include "record.h"

#define CAMPAIGN_SHARD_SCHEMA "dustrim-shard"
#define CAMPAIGN_SHARD_VERSION 1

typedef struct {
    /* [campaign] */
    long collisions;          /* 1, collisions in the whole campaign */
    long shards;              /* 1, shards the campaign is split into */
    long seed;                /* 1, run seed of the campaign */
    double speed_min;         /* m/s */
    double speed_max;         /* m/s */
    double angle_max_deg;     /* deg, as written in the config */
    double angle_max;         /* rad, derived at setup */
    double monomer_fraction;  /* 1, share of monomer projectiles */
    char strata_ke[CONF_STR_MAX];     /* J, KE edges of the strata as written, or "none" */
    char strata_counts[CONF_STR_MAX]; /* 1, collisions per stratum as written, or "none" */
    design_t design;          /* the sampling design derived from the above (design.h) */
    char balance[CONF_STR_MAX];    /* "cost" (LPT on predicted costs) or "interleave" */
    char cost_model[CONF_STR_MAX]; /* path of the cost model file (src/campaign/cost.h) */
    /* [outcome] */
    outcome_params outcome;
} campaign_params;

/* The schema of campaign.conf: the [campaign] keys plus the [outcome] keys
 * of src/analysis/outcome.h shifted into campaign_params.outcome.  The keys live in
 * the caller's keyset. */
#define CAMPAIGN_MAX_KEYS 64
typedef struct {
    conf_key keys[CAMPAIGN_MAX_KEYS];
    size_t n;                 /* 1, keys in use */
} campaign_keyset;
conf_schema campaign_schema(campaign_keyset *ks);

/* Load campaign.conf (NULL: defaults) and derive the SI fields. */
int campaign_load(const char *path, const cli_sets *sets, campaign_params *C, err_t *e);

/* What one collision is, however it was chosen: drawn by the campaign
 * (campaign_draw), a case of the trade-off grid (tradeoff_run_case) or the
 * command line of dustrim-collide. */
typedef struct {
    size_t pile, projectile;    /* 1, rows of the libraries */
    double speed;               /* m/s, impact speed */
    double angle;               /* rad, impact angle from the normal */
    double impact_x, impact_y;  /* m, aim point on the pile's top plane */
    uint64_t seed;              /* 1, the engine's seed (dustrim-collide --seed) */
    long stratum;               /* 1, design stratum, -1: drawn by no stratum */
    double w_log, w_uniform;    /* 1, design weights (1: chosen, not drawn) */
} campaign_choice;

/* The one place a choice becomes the engine's input and the input columns of
 * the record: in (frames = 1, the first-contact frame that is the outcome's
 * reference) and rec (zeroed, then index, the library columns of the pile and
 * projectile, the choice and its KE, record_ke). */
void campaign_setup(const piles_t *piles, const projectiles_t *proj, const campaign_choice *c,
                    int64_t index, collide_input *in, record_t *rec);

/* The inputs of collision i (fills the input fields of rec and in). */
int campaign_draw(const campaign_params *C, const collide_params *P, const piles_t *piles,
                  const projectiles_t *proj, int64_t i, collide_input *in, record_t *rec,
                  err_t *e);

/* The share of a population's impacts with KE above ke (J), exactly (an
 * integral over the speed law, summed over the library with the campaign's
 * projectile probabilities): uniform 0 for log-uniform speeds over the
 * campaign's range, 1 for uniform speeds (design.h). */
double campaign_share_above(const campaign_params *C, const projectiles_t *proj, double ke,
                            int uniform);

/* Fill the cost, status and outcome fields of rec from a finished run: the
 * outcome is analysed against the first-contact frame (the initial state
 * when the projectile never touched); a run stopped by a safety check keeps
 * its status and gets NaN / -1 outcome columns. */
int campaign_record_result(const outcome_params *op, const collide_params *P,
                           const piles_t *piles, const collide_result *res, record_t *rec,
                           err_t *e);

/* Run collision i and fill its whole record (inputs, outcome, cost). */
int campaign_collision(const campaign_params *C, const collide_params *P, const material_t *mat,
                       const piles_t *piles, const projectiles_t *proj, int64_t i,
                       record_t *rec, err_t *e);

/* Everything a shard run needs. */
typedef struct {
    const campaign_params *C;
    const collide_params *P;
    const material_t *mat;
    const piles_t *piles;
    const projectiles_t *proj;
    long shard;               /* 1, k in [0, K) */
    const char *out;          /* path of the HDF5 shard */
    const h5io_prov *prov;    /* provenance of the shard file */
    const char *config_hash;  /* 16 hex digits over every configuration read */
    long stop_after;          /* 1, stop (resumably) after this many new collisions; 0 = never */
    const int64_t *members;   /* 1, the shard's collision indices, ascending (NULL: interleaved) */
    long nmembers;            /* 1, entries of members */
    const double *pred;       /* s, predicted CPU of each member (NULL: ETA by count) */
    FILE *progress;           /* where the progress lines go (NULL: none; a program: stderr) */
} campaign_shard_run;

/* The collision index of the k-th row of a shard. */
int64_t campaign_member(const campaign_shard_run *R, long k);

/* The whole, checksummed rows of a checkpoint (shard-K.h5.part: a header
 * line, then each record row and its checksum), up to the first torn or
 * damaged row, without locking or checking the header; *rows malloc'd. */
int campaign_part_read(const char *path, record_t **rows, size_t *n, err_t *e);

/* --- the plan: which collision runs in which shard (issue 17) -------------
 * A text file made once per campaign by `dustrim-cost --plan` and read by
 * every shard:
 *   dustrim-plan 1 <config hash> <collisions> <shards> <balance>
 *   <index> <shard> <predicted cpu s> <predicted sd s>     (one line per collision)
 * The config hash is that of the collide and campaign configurations
 * (campaign_config_hash); a shard refuses a plan made for another one. */
#define CAMPAIGN_PLAN_MAGIC "dustrim-plan"
#define CAMPAIGN_PLAN_VERSION 1

/* 16 hex digits over the canonical collide + campaign configuration texts. */
int campaign_config_hash(const collide_params *P, const material_t *mat, const campaign_params *C,
                         char out[17], err_t *e);

int campaign_plan_write(const char *path, const char *hash, const campaign_params *C,
                        const long *shard_of, const double *mean, const double *sd, err_t *e);

/* The plan, whole: shard_of, mean and sd (each C->collisions long, malloc'd). */
typedef struct {
    long *shard_of;           /* 1 */
    double *mean, *sd;        /* s */
    long n;                   /* 1, collisions */
    long shards;              /* 1 */
} campaign_plan;
int campaign_plan_read(const char *path, const char *hash, const campaign_params *C,
                       campaign_plan *pl, err_t *e);
void campaign_plan_free(campaign_plan *pl);

/* Price every collision of the campaign with the cost model M
 * (src/campaign/cost.h): mean[i] and sd[i] in s, and the range of log10 nominal
 * work met (wmin, wmax; for the extrapolation warning). */
int campaign_price(const campaign_params *C, const collide_params *P, const material_t *mat,
                   const piles_t *piles, const projectiles_t *proj, const cost_model *M,
                   double *mean, double *sd, double *wmin, double *wmax, err_t *e);

/* Split by campaign.balance (cost: LPT on mean; interleave) and write the
 * plan: the whole --make-plan of dustrim-campaign. */
int campaign_make_plan(const campaign_params *C, const collide_params *P, const material_t *mat,
                       const piles_t *piles, const projectiles_t *proj, const char *model_path,
                       const char *out, err_t *e);

/* The members of shard k of a plan, ascending, and their predicted costs. */
int campaign_plan_members(const campaign_plan *pl, long k, int64_t **members, double **pred,
                          long *n, err_t *e);

/* Run (or resume) one shard.  *finished is 1 when the HDF5 shard was written. */
int campaign_shard(const campaign_shard_run *R, int *finished, err_t *e);

#endif
