#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gsl/gsl_rng.h>

#include "campaign.h"
#include "cost.h"
#include "progress.h"
#include "rng.h"

#define CAMPAIGN_STAGE "campaign"
#define CAMPAIGN_PART_MAGIC "dustrim-campaign-part"
#define CAMPAIGN_PART_VERSION 2
#define CAMPAIGN_DEG (M_PI / 180.0)
/* Expected draws of a stratum's projectile are 1/Z_s; give up after this
 * many times that (a safety bound, never reached by a sane library). */
#define CAMPAIGN_MAX_TRIES 1000.0

#define CK(sec, key, type, unit, def, lo, hi, field, doc) \
    {sec, key, type, unit, def, lo, hi, NULL, offsetof(campaign_params, field), doc}

/* [campaign] keys; the [outcome] keys are appended at run time from
 * outcome_keys, shifted to campaign_params.outcome. */
static const conf_key campaign_own_keys[] = {
    CK("campaign", "collisions", CONF_INT, "1", "100", 1, 1e7, collisions,
       "collisions in the whole campaign (paper: about 6000)"),
    CK("campaign", "shards", CONF_INT, "1", "2", 1, 4096, shards,
       "independent shard files the campaign is split into (one make target each)"),
    CK("campaign", "seed", CONF_INT, "1", "1", 0, 9.2e18, seed, "run seed of the campaign"),
    CK("campaign", "speed_min", CONF_REAL, "m/s", "0.01", 1e-4, 1e3, speed_min,
       "lowest impact speed; speeds are log-uniform (paper: 0.01 m/s)"),
    CK("campaign", "speed_max", CONF_REAL, "m/s", "100", 1e-4, 1e3, speed_max,
       "highest impact speed (paper: 100 m/s)"),
    CK("campaign", "angle_max", CONF_REAL, "deg", "30", 0, 89, angle_max_deg,
       "largest incidence angle from the pile axis; angles are uniform (paper: 0-30 deg)"),
    CK("campaign", "monomer_fraction", CONF_REAL, "1", "0.5", 0, 1, monomer_fraction,
       "probability that a collision's projectile is a single monomer"),
    {"campaign", "strata_ke", CONF_STR, "J", DESIGN_NONE, 0, 0, NULL,
     offsetof(campaign_params, strata_ke),
     "KE edges of the sampling strata, increasing, blank-separated (none: speeds log-uniform "
     "over the whole range; docs/campaign.md)"},
    {"campaign", "strata_counts", CONF_STR, "1", DESIGN_NONE, 0, 0, NULL,
     offsetof(campaign_params, strata_counts),
     "collisions in each stratum, one fewer than strata_ke's edges, adding up to collisions"},
    {"campaign", "balance", CONF_STR, "", "cost", 0, 0, "cost|interleave",
     offsetof(campaign_params, balance),
     "how collisions are split into shards: cost = longest predicted CPU first onto the least "
     "loaded shard (the cost model), interleave = collision i in shard i mod shards"},
    {"campaign", "cost_model", CONF_STR, "", "pipeline/config/cost.conf", 0, 0, NULL,
     offsetof(campaign_params, cost_model),
     "the cost model file (written by dustrim-cost --fit) that prices each collision"},
};
#define CAMPAIGN_NOWN (sizeof campaign_own_keys / sizeof campaign_own_keys[0])

conf_schema campaign_schema(campaign_keyset *ks)
{
    memcpy(ks->keys, campaign_own_keys, sizeof campaign_own_keys);
    outcome_conf_keys_at(offsetof(campaign_params, outcome), ks->keys + CAMPAIGN_NOWN);
    ks->n = CAMPAIGN_NOWN + outcome_nkeys;
    conf_schema s = {"campaign",
                     "Read by `dustrim-campaign` (stage collide): how the campaign draws its "
                     "collisions, and the outcome-analysis thresholds applied to each "
                     "(docs/analysis.md).",
                     ks->keys, ks->n};
    return s;
}

int campaign_load(const char *path, const cli_sets *sets, campaign_params *C, err_t *e)
{
    campaign_keyset ks;
    conf_schema s = campaign_schema(&ks);
    memset(C, 0, sizeof *C);
    ERR_TRY(cli_config(&s, path, sets, C, e));
    if (C->speed_max < C->speed_min)
        return err_set(e, ERR_INPUT, "%s: campaign.speed_max: %g is below speed_min %g",
                       path ? path : "defaults", C->speed_max, C->speed_min);
    if (C->shards > C->collisions)
        return err_set(e, ERR_INPUT, "%s: campaign.shards: %ld shards for %ld collisions",
                       path ? path : "defaults", C->shards, C->collisions);
    C->angle_max = C->angle_max_deg * CAMPAIGN_DEG;
    return design_setup(&C->design, path ? path : "defaults", C->strata_ke, C->strata_counts,
                        C->collisions, C->speed_min, C->speed_max, e);
}

/* Count and pick the k-th projectile of a kind class (monomer or not). */
static long campaign_nth_of_class(const projectiles_t *p, int monomer, long k)
{
    for (size_t j = 0; j < p->nproj; j++)
        if ((p->kind[j] == PROJ_MONOMER) == monomer && k-- == 0) return (long)j;
    return -1;
}

static long campaign_count_class(const projectiles_t *p, int monomer)
{
    long c = 0;
    for (size_t j = 0; j < p->nproj; j++) c += (p->kind[j] == PROJ_MONOMER) == monomer;
    return c;
}

/* The projectile of the variates (u_kind, u_pick): a monomer with
 * probability monomer_fraction (unless a kind is absent), then uniformly
 * within its kind. */
static long campaign_pick(const campaign_params *C, const projectiles_t *proj, long nmono,
                          double u_kind, double u_pick)
{
    long nagg = (long)proj->nproj - nmono;
    int monomer = nagg == 0 || (nmono > 0 && u_kind < C->monomer_fraction);
    long nclass = monomer ? nmono : nagg;
    return campaign_nth_of_class(proj, monomer, (long)(u_pick * (double)nclass));
}

/* P(j), the probability campaign_pick gives projectile j. */
static double campaign_p_projectile(const campaign_params *C, const projectiles_t *proj,
                                    long nmono, size_t j)
{
    long nagg = (long)proj->nproj - nmono;
    if (proj->kind[j] == PROJ_MONOMER)
        return (nagg == 0 ? 1.0 : C->monomer_fraction) / (double)nmono;
    return (nmono == 0 ? 1.0 : 1.0 - C->monomer_fraction) / (double)nagg;
}

double campaign_share_above(const campaign_params *C, const projectiles_t *proj, double ke,
                            int uniform)
{
    long nmono = campaign_count_class(proj, 1);
    double vmin = C->speed_min, vmax = C->speed_max, share = 0;
    for (size_t j = 0; j < proj->nproj; j++) {
        /* KE = m v^2 / 2 > ke for v above vc (paper's KE). */
        double vc = sqrt(2 * ke / proj->mass[j]), f;
        if (vc <= vmin) f = 1;
        else if (vc >= vmax) f = 0;
        else f = uniform ? (vmax - vc) / (vmax - vmin) : log(vmax / vc) / log(vmax / vmin);
        share += campaign_p_projectile(C, proj, nmono, j) * f;
    }
    return share;
}

/* Stratum s of a stratified design: keep drawing projectiles from r until
 * one can reach the stratum (the first try uses the collision's own
 * variates), then draw its speed log-uniformly over the speeds that do
 * (design.h). */
static int campaign_draw_stratum(const campaign_params *C, const projectiles_t *proj,
                                 long nmono, long s, gsl_rng *r, double u_kind, double u_pick,
                                 double u_speed, long *j, double *speed, design_weight *w,
                                 err_t *e)
{
    const design_t *d = &C->design;
    double z = 0, lo, hi;
    for (size_t k = 0; k < proj->nproj; k++)
        if (design_speeds(d, s, proj->mass[k], &lo, &hi))
            z += campaign_p_projectile(C, proj, nmono, k);
    if (!(z > 0))
        return err_set(e, ERR_INPUT, "campaign.strata_ke: no projectile of the library reaches "
                       "KE %g..%g J at speeds %g..%g m/s", d->ke_edge[s], d->ke_edge[s + 1],
                       d->speed_min, d->speed_max);
    for (long tries = 0;; tries++) {
        *j = campaign_pick(C, proj, nmono, u_kind, u_pick);
        if (design_speeds(d, s, proj->mass[*j], &lo, &hi)) break;
        /* z > 0, so this ends; the bound only guards a pathological z. */
        if (tries > CAMPAIGN_MAX_TRIES / z)
            return err_set(e, ERR_RUNTIME, "stratum %ld: no projectile after %ld draws", s,
                           tries);
        u_kind = gsl_rng_uniform(r);
        u_pick = gsl_rng_uniform(r);
    }
    *speed = design_speed(lo, hi, u_speed);
    *w = design_weights(d, s, z, *speed, lo, hi);
    return ERR_OK;
}

int campaign_draw(const campaign_params *C, const collide_params *P, const piles_t *piles,
                  const projectiles_t *proj, int64_t i, collide_input *in, record_t *rec,
                  err_t *e)
{
    if (piles->npiles == 0) return err_set(e, ERR_INPUT, "the pile library is empty");
    if (proj->nproj == 0) return err_set(e, ERR_INPUT, "the projectile library is empty");
    gsl_rng *r = rng_stream((uint64_t)C->seed, CAMPAIGN_STAGE, (uint64_t)i, e);
    if (r == NULL) return e->code;
    long nmono = campaign_count_class(proj, 1);
    /* Always draw the same number of variates, so that the later draws do not
     * depend on which branch was taken. */
    double u_pile = gsl_rng_uniform(r), u_kind = gsl_rng_uniform(r), u_pick = gsl_rng_uniform(r);
    double u_speed = gsl_rng_uniform(r), u_angle = gsl_rng_uniform(r);
    double u_rho = gsl_rng_uniform(r), u_phi = gsl_rng_uniform(r);
    /* 62 bits, so that dustrim-collide --seed can replay the collision. */
    uint64_t seed = (gsl_rng_get(r) ^ ((uint64_t)gsl_rng_get(r) << 32)) & ((1ULL << 62) - 1);
    long s = design_stratum(&C->design, i), j = 0;
    double speed = 0;
    design_weight w;
    if (s < 0) {
        j = campaign_pick(C, proj, nmono, u_kind, u_pick);
        speed = design_speed(C->speed_min, C->speed_max, u_speed);
        w = design_weights(&C->design, s, 0, speed, 0, 0);
    } else {
        int st = campaign_draw_stratum(C, proj, nmono, s, r, u_kind, u_pick, u_speed, &j, &speed,
                                       &w, e);
        if (st) {
            gsl_rng_free(r);
            return st;
        }
    }
    gsl_rng_free(r);
    size_t k = (size_t)(u_pile * (double)piles->npiles);
    if (k >= piles->npiles) k = piles->npiles - 1;
    double rho = P->impact_radius * sqrt(u_rho), phi = 2 * M_PI * u_phi;
    campaign_choice c = {k, (size_t)j, speed, u_angle * C->angle_max, rho * cos(phi), rho * sin(phi),
                         seed, s, w.log, w.uniform};
    campaign_setup(piles, proj, &c, i, in, rec);
    return ERR_OK;
}

void campaign_setup(const piles_t *piles, const projectiles_t *proj, const campaign_choice *c,
                    int64_t index, collide_input *in, record_t *rec)
{
    const size_t k = c->pile, j = c->projectile;
    memset(in, 0, sizeof *in);
    in->piles = piles;
    in->pile = k;
    in->proj = proj;
    in->projectile = j;
    in->speed = c->speed;
    in->angle = c->angle;
    in->impact_x = c->impact_x;
    in->impact_y = c->impact_y;
    in->seed = c->seed;
    in->frames = 1;  /* the first-contact frame is the outcome's reference state */

    memset(rec, 0, sizeof *rec);
    rec->index = index;
    rec->pile = (int64_t)k;
    rec->projectile = (int64_t)j;
    rec->proj_kind = proj->kind[j];
    rec->proj_count = proj->count[j];
    rec->proj_mass = proj->mass[j];
    rec->r_sigma = proj->r_sigma[j];
    rec->speed = c->speed;
    rec->angle = c->angle;
    rec->impact_x = c->impact_x;
    rec->impact_y = c->impact_y;
    rec->ke = record_ke(proj->mass[j], c->speed);
    rec->seed = (int64_t)c->seed;
    rec->pile_count = piles->count[k];
    rec->thickness0 = piles->thickness[k];
    rec->porosity0 = piles->porosity[k];
    rec->mass0 = piles->pmass[k];
    rec->stratum = c->stratum;
    rec->w_log = c->w_log;
    rec->w_uniform = c->w_uniform;
}

static void campaign_outcome_nan(record_t *rec)
{
    rec->displaced_pile = rec->lost_pile = rec->displaced_proj = rec->lost_proj = -1;
    rec->loose_pile = -1;
    rec->range_displaced = rec->range_lost = NAN;
    rec->thickness1 = rec->porosity1 = rec->mass1 = rec->dmass = NAN;
    rec->mean_r_lost = rec->mean_r_kept = NAN;
    rec->fate = -1;
    rec->lost_pile_isolated = rec->displaced_pile_cluster = rec->displaced_pile_radial = -1;
    rec->thickness1_pile = rec->porosity1_pile = NAN;
}

int campaign_record_result(const outcome_params *op, const collide_params *P,
                           const piles_t *piles, const collide_result *res, record_t *rec,
                           err_t *e)
{
    rec->steps = res->steps;
    rec->t_stop = res->t_stop;
    rec->cpu_s = res->cpu_s;
    rec->particle_steps = res->particle_steps;
    rec->energy_error = res->energy_error;
    rec->overlap_peak = res->overlap_peak;
    rec->overlap_beyond = res->overlap_beyond;
    _Static_assert((int)RECORD_OK == DEM_OK && (int)RECORD_STOP_NAN == DEM_FAIL_NAN &&
                       (int)RECORD_STOP_OVERLAP == DEM_FAIL_OVERLAP &&
                       (int)RECORD_STOP_DT == DEM_FAIL_DT && (int)RECORD_STOP_ENERGY == DEM_FAIL_ENERGY,
                   "the record's status codes are the engine's failure codes");
    rec->status = res->status;
    rec->retries = res->retries;
    if (res->status != 0) {
        campaign_outcome_nan(rec);  /* the state is not trusted; the row says why */
        return ERR_OK;
    }
    outcome_scene s;
    s.n = res->n;
    s.pos0 = res->have_frame[COLLIDE_FRAME_FIRST] ? res->frame_pos[COLLIDE_FRAME_FIRST] : res->pos0;
    s.pos1 = res->pos1;
    s.radius = res->radius;
    s.mass = res->mass;
    s.origin = res->origin;
    for (int d = 0; d < 3; d++)
        s.first_contact[d] = isfinite(res->first_contact[d]) ? res->first_contact[d] : 0.0;
    s.chondrule_radius = P->chondrule_radius > 0 ? P->chondrule_radius : piles->chondrule_radius;
    s.pile_radius = piles->pile_radius;
    return outcome_analyse(op, &s, rec, NULL, e);
}

int campaign_collision(const campaign_params *C, const collide_params *P, const material_t *mat,
                       const piles_t *piles, const projectiles_t *proj, int64_t i,
                       record_t *rec, err_t *e)
{
    collide_input in;
    ERR_TRY(campaign_draw(C, P, piles, proj, i, &in, rec, e));
    collide_result res;
    memset(&res, 0, sizeof res);
    int st = collide_run(P, mat, &in, &res, e);
    if (st == ERR_OK) {
        if (res.status != 0)
            err_notice(e, "collision %lld stopped: %s", (long long)i, res.message);
        st = campaign_record_result(&C->outcome, P, piles, &res, rec, e);
        if (st) err_prefix(e, "collision %lld: outcome: ", (long long)i);
    } else {
        err_prefix(e, "collision %lld: ", (long long)i);
    }
    collide_result_free(&res);
    return st;
}

/* --- resumable shard ----------------------------------------------------- */

/* FNV-1a over an array (its element count first, so that a shorter array
 * followed by other data cannot hash like a longer one). */
static uint64_t campaign_hash_array(uint64_t h, const void *p, size_t n, size_t size)
{
    uint64_t count = n;
    h = conf_hash_bytes(h, &count, sizeof count);
    return n ? conf_hash_bytes(h, p, n * size) : h;
}

/* Content hash of the two libraries: every array and scalar a collision
 * reads, not the files' bytes (their provenance, e.g. the git description,
 * does not change a collision). */
static void campaign_libraries_hash(const piles_t *pl, const projectiles_t *pr, char out[17])
{
    uint64_t h = CONF_HASH_BASIS;
    h = campaign_hash_array(h, pl->pos, 3 * pl->ngrains, sizeof *pl->pos);
    h = campaign_hash_array(h, pl->radius, pl->ngrains, sizeof *pl->radius);
    h = campaign_hash_array(h, pl->mass, pl->ngrains, sizeof *pl->mass);
    h = campaign_hash_array(h, pl->offset, pl->npiles, sizeof *pl->offset);
    h = campaign_hash_array(h, pl->count, pl->npiles, sizeof *pl->count);
    h = campaign_hash_array(h, pl->porosity, pl->npiles, sizeof *pl->porosity);
    h = campaign_hash_array(h, pl->thickness, pl->npiles, sizeof *pl->thickness);
    h = campaign_hash_array(h, pl->pmass, pl->npiles, sizeof *pl->pmass);
    double ps[3] = {pl->chondrule_radius, pl->pile_radius, pl->density};
    h = campaign_hash_array(h, ps, 3, sizeof *ps);
    h = campaign_hash_array(h, pr->pos, 3 * pr->nmono, sizeof *pr->pos);
    h = campaign_hash_array(h, pr->radius, pr->nmono, sizeof *pr->radius);
    h = campaign_hash_array(h, pr->offset, pr->nproj, sizeof *pr->offset);
    h = campaign_hash_array(h, pr->count, pr->nproj, sizeof *pr->count);
    h = campaign_hash_array(h, pr->kind, pr->nproj, sizeof *pr->kind);
    h = campaign_hash_array(h, pr->mass, pr->nproj, sizeof *pr->mass);
    h = campaign_hash_array(h, pr->r_sigma, pr->nproj, sizeof *pr->r_sigma);
    h = campaign_hash_array(h, &pr->density, 1, sizeof pr->density);
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

/* The checkpoint's header: one line of fields that must all match for its
 * rows to be reused (CAMPAIGN_PART_FIELDS names them, for the note). */
static const char *const campaign_part_fields[] = {
    "format", "format version", "configuration hash", "engine and material hash",
    "campaign hash", "libraries content hash", "program version", "shard", "shards",
    "collisions", "record size"};
#define CAMPAIGN_PART_NFIELDS (sizeof campaign_part_fields / sizeof campaign_part_fields[0])

static void campaign_part_header(const campaign_shard_run *R, char *buf, size_t n)
{
    char eng[17], camp[17], libs[17];
    collide_hash_hex(R->P, R->mat, eng);
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    conf_hash_hex(&cs, R->C, camp);
    campaign_libraries_hash(R->piles, R->proj, libs);
    snprintf(buf, n, "%s %d %s %s %s %s %s %ld %ld %ld %zu\n", CAMPAIGN_PART_MAGIC,
             CAMPAIGN_PART_VERSION, R->config_hash, eng, camp, libs, h5io_version(), R->shard,
             R->C->shards, R->C->collisions, sizeof(record_t));
}

/* Which header field differs, in words ("" when none does). */
static const char *campaign_part_mismatch(const char *want, const char *got)
{
    for (size_t k = 0; k < CAMPAIGN_PART_NFIELDS; k++) {
        size_t lw = strcspn(want, " \n"), lg = strcspn(got, " \n");
        if (lw != lg || strncmp(want, got, lw) != 0) return campaign_part_fields[k];
        want += lw + (want[lw] == ' ');
        got += lg + (got[lg] == ' ');
    }
    return "";
}

/* Checksum stored after each checkpoint row: FNV-1a of the row's bytes. */
static uint64_t campaign_row_sum(const record_t *r)
{
    return conf_hash_bytes(CONF_HASH_BASIS, r, sizeof *r);
}

int campaign_part_read(const char *path, record_t **rows, size_t *n, err_t *e)
{
    *rows = NULL;
    *n = 0;
    FILE *f = fopen(path, "rb");
    if (f == NULL) return err_set(e, ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    int c;
    while ((c = fgetc(f)) != EOF && c != '\n') {}
    size_t cap = 0;
    record_t r;
    uint64_t sum;
    int st = ERR_OK;
    while (fread(&r, sizeof r, 1, f) == 1 && fread(&sum, sizeof sum, 1, f) == 1 &&
           sum == campaign_row_sum(&r)) {
        if (*n == cap) {
            cap = cap ? 2 * cap : 64;
            record_t *nr = realloc(*rows, cap * sizeof *nr);
            if (nr == NULL) {
                st = err_set(e, ERR_RUNTIME, "out of memory reading %s", path);
                break;
            }
            *rows = nr;
        }
        (*rows)[(*n)++] = r;
    }
    fclose(f);
    return st;
}

/* Open and lock the checkpoint file (created empty when missing): a second
 * dustrim-campaign on the same shard fails here instead of appending to the
 * same file.  The lock is checked to be on the file that still has that
 * name (a finishing shard removes it). */
static int campaign_part_lock(const char *part, int *fdp, err_t *e)
{
    for (;;) {
        int fd = open(part, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
        if (fd < 0)
            return err_set(e, ofile_errno_status(errno), "%s: cannot create checkpoint: %s",
                           part, strerror(errno));
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            close(fd);
            return err_set(e, ERR_INPUT, "%s: another dustrim-campaign is running this shard "
                                         "(its checkpoint is locked); wait for it or stop it",
                           part);
        }
        struct stat a, b;
        if (fstat(fd, &a) == 0 && stat(part, &b) == 0 && a.st_ino == b.st_ino &&
            a.st_dev == b.st_dev) {
            *fdp = fd;
            return ERR_OK;
        }
        close(fd);
    }
}

/* Open the .part file, keep its complete rows if its header matches (every
 * input of the shard hashed, see campaign_part_header) and their checksums
 * hold; returns the open, locked file positioned at the end and the rows
 * kept. */
static int campaign_part_open(const campaign_shard_run *R, const char *part, FILE **fp,
                              record_t *rows, long nmax, long *nkept, err_t *e)
{
    char want[512], got[512] = "";
    campaign_part_header(R, want, sizeof want);
    *nkept = 0;
    int fd = -1;
    ERR_TRY(campaign_part_lock(part, &fd, e));
    FILE *f = fdopen(fd, "r+b");
    if (f == NULL) {
        close(fd);
        return err_set(e, ERR_RUNTIME, "%s: cannot open checkpoint: %s", part, strerror(errno));
    }
    int have = fgets(got, sizeof got, f) != NULL;
    long hl = (long)strlen(want), k = 0;
    if (have && strcmp(got, want) == 0) {
        const long rl = (long)(sizeof(record_t) + sizeof(uint64_t));
        fseek(f, 0, SEEK_END);
        long size = ftell(f), nrows = (size - hl) / rl;
        if (nrows > nmax) nrows = nmax;
        fseek(f, hl, SEEK_SET);
        for (; k < nrows; k++) {
            uint64_t sum;
            if (fread(&rows[k], sizeof(record_t), 1, f) != 1 || fread(&sum, sizeof sum, 1, f) != 1)
                break;
            if (sum != campaign_row_sum(&rows[k])) {
                err_notice(e, "%s: row %ld fails its checksum (damaged checkpoint): dropping it "
                              "and the rows after it", part, k);
                break;
            }
            if (rows[k].index != campaign_member(R, k)) break;
        }
        /* Drop a torn last row and anything after a mismatch. */
        fflush(f);
        if (ftruncate(fileno(f), hl + k * rl) != 0) {
            fclose(f);
            return err_set(e, ERR_RUNTIME, "%s: cannot truncate: %s", part, strerror(errno));
        }
        fseek(f, 0, SEEK_END);
        if (k > 0)
            err_notice(e, "%s: resuming after %ld finished collisions", R->out, k);
        *nkept = k;
        *fp = f;
        return ERR_OK;
    }
    if (have)
        err_notice(e, "%s: checkpoint of other inputs (its %s differs), discarded; starting the "
                      "shard afresh", part, campaign_part_mismatch(want, got));
    fflush(f);
    if (ftruncate(fileno(f), 0) != 0 || fseek(f, 0, SEEK_SET) != 0 || fputs(want, f) == EOF ||
        fflush(f) != 0) {
        fclose(f);
        return err_set(e, ERR_RUNTIME, "%s: cannot write checkpoint", part);
    }
    *fp = f;
    return ERR_OK;
}

int64_t campaign_member(const campaign_shard_run *R, long k)
{
    return R->members ? R->members[k] : R->shard + (int64_t)k * R->C->shards;
}

int campaign_shard(const campaign_shard_run *R, int *finished, err_t *e)
{
    const campaign_params *C = R->C;
    *finished = 0;
    if (R->shard < 0 || R->shard >= C->shards)
        return err_set(e, ERR_INPUT, "--shard %ld: outside 0..%ld (campaign.shards)", R->shard,
                       C->shards - 1);
    long n = R->members ? R->nmembers : (C->collisions - R->shard + C->shards - 1) / C->shards;
    if (n == 0) return err_set(e, ERR_INPUT, "--shard %ld: the plan gives it no collision",
                               R->shard);
    record_t *rows = err_malloc(e, (size_t)n, sizeof *rows, "shard records");
    if (rows == NULL) return e->code;
    char part[H5IO_PATH_MAX + 8];
    snprintf(part, sizeof part, "%s.part", R->out);
    FILE *f = NULL;
    long done = 0;
    int st = ERR_OK;
    ERR_TRY_GOTO(st, campaign_part_open(R, part, &f, rows, n, &done, e), out);
    progress_t pg;
    char label[H5IO_PATH_MAX + 32];
    snprintf(label, sizeof label, "dustrim-campaign: %s", R->out);
    progress_start(&pg, label, n);
    progress_to(&pg, R->progress);
    progress_weights(&pg, R->pred);
    progress_resume(&pg, done);
    long fresh = 0;
    for (long k = done; k < n; k++) {
        if (R->stop_after > 0 && fresh >= R->stop_after) break;
        int64_t i = campaign_member(R, k);
        ERR_TRY_GOTO(st, campaign_collision(C, R->P, R->mat, R->piles, R->proj, i, &rows[k], e),
                     out);
        uint64_t sum = campaign_row_sum(&rows[k]);
        if (fwrite(&rows[k], sizeof rows[k], 1, f) != 1 || fwrite(&sum, sizeof sum, 1, f) != 1 ||
            fflush(f) != 0 ||
            fsync(fileno(f)) != 0) {
            int en = errno;
            st = err_set(e, ofile_errno_status(en), "%s: cannot append to the checkpoint: %s%s",
                         part, strerror(en), en == ENOSPC ? " (the disk is full)" : "");
            goto out;
        }
        done = k + 1;
        fresh++;
        progress_step(&pg, done);
    }
    progress_end(&pg);
    if (done < n) goto out;  /* stopped on request: resumable */
    h5io_file h;
    ERR_TRY_GOTO(st, h5io_create(&h, R->out, CAMPAIGN_SHARD_SCHEMA, CAMPAIGN_SHARD_VERSION, R->prov,
                                 e), out);
    if ((st = h5io_attr_i64(&h, "/", "shard", R->shard, e)) ||
        (st = h5io_attr_i64(&h, "/", "shards", C->shards, e)) ||
        (st = h5io_attr_i64(&h, "/", "campaign_collisions", C->collisions, e)) ||
        (st = record_write(&h, rows, (size_t)n, e))) {
        h5io_abort(&h);
        goto out;
    }
    ERR_TRY_GOTO(st, h5io_commit(&h, e), out);
    unlink(part); /* while still locked (campaign_part_lock) */
    fclose(f);
    f = NULL;
    *finished = 1;
out:
    if (f) fclose(f);
    free(rows);
    return st;
}

/* --- the plan -------------------------------------------------------------- */

int campaign_config_hash(const collide_params *P, const material_t *mat, const campaign_params *C,
                         char out[17], err_t *e)
{
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    char *a = collide_canonical(P, mat), *b = conf_canonical(&cs, C), *all = NULL;
    if (a && b && (all = malloc(strlen(a) + strlen(b) + 1))) {
        sprintf(all, "%s%s", a, b);
        conf_hash_text_hex(all, out);
    }
    free(a);
    free(b);
    int ok = all != NULL;
    free(all);
    return ok ? ERR_OK : err_set(e, ERR_RUNTIME, "out of memory for the configuration text");
}

int campaign_plan_write(const char *path, const char *hash, const campaign_params *C,
                        const long *shard_of, const double *mean, const double *sd, err_t *e)
{
    char tmp[H5IO_PATH_MAX + 8];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (f == NULL) return err_set(e, ERR_INPUT, "%s: cannot create: %s", tmp, strerror(errno));
    int ok = fprintf(f, "%s %d %s %ld %ld %s\n", CAMPAIGN_PLAN_MAGIC, CAMPAIGN_PLAN_VERSION, hash,
                     C->collisions, C->shards, C->balance) > 0;
    for (long i = 0; ok && i < C->collisions; i++)
        ok = fprintf(f, "%ld %ld %.6e %.6e\n", i, shard_of[i], mean[i], sd[i]) > 0;
    ok = (fclose(f) == 0) && ok;
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return err_set(e, ERR_RUNTIME, "%s: cannot write the plan", path);
    }
    return ERR_OK;
}

void campaign_plan_free(campaign_plan *pl)
{
    free(pl->shard_of);
    free(pl->mean);
    free(pl->sd);
    memset(pl, 0, sizeof *pl);
}

int campaign_plan_read(const char *path, const char *hash, const campaign_params *C,
                       campaign_plan *pl, err_t *e)
{
    memset(pl, 0, sizeof *pl);
    FILE *f = fopen(path, "r");
    if (f == NULL) return err_set(e, ERR_INPUT, "%s: cannot open the plan: %s", path,
                                  strerror(errno));
    char magic[32], h[32], bal[CONF_STR_MAX];
    int ver;
    long n, k;
    int st = ERR_OK;
    if (fscanf(f, "%31s %d %31s %ld %ld %255s", magic, &ver, h, &n, &k, bal) != 6 ||
        strcmp(magic, CAMPAIGN_PLAN_MAGIC) != 0 || ver != CAMPAIGN_PLAN_VERSION) {
        st = err_set(e, ERR_INPUT, "%s: not a %s %d file", path, CAMPAIGN_PLAN_MAGIC,
                     CAMPAIGN_PLAN_VERSION);
        goto out;
    }
    if (hash && strcmp(h, hash) != 0) {
        st = err_set(e, ERR_INPUT, "%s: made for another configuration (hash %s, this run %s); "
                     "remake it", path, h, hash);
        goto out;
    }
    if (n != C->collisions || k != C->shards) {
        st = err_set(e, ERR_INPUT, "%s: %ld collisions in %ld shards, the campaign has %ld in %ld",
                     path, n, k, C->collisions, C->shards);
        goto out;
    }
    pl->n = n;
    pl->shards = k;
    pl->shard_of = err_malloc(e, (size_t)n, sizeof(long), "plan");
    pl->mean = err_malloc(e, (size_t)n, sizeof(double), "plan");
    pl->sd = err_malloc(e, (size_t)n, sizeof(double), "plan");
    if (!pl->shard_of || !pl->mean || !pl->sd) {
        st = e->code;
        goto out;
    }
    for (long i = 0; i < n; i++) {
        long ix, s;
        if (fscanf(f, "%ld %ld %lf %lf", &ix, &s, &pl->mean[i], &pl->sd[i]) != 4 || ix != i ||
            s < 0 || s >= k) {
            st = err_set(e, ERR_INPUT, "%s: line %ld: expected collision %ld with a shard in 0..%ld",
                         path, i + 2, i, k - 1);
            goto out;
        }
        pl->shard_of[i] = s;
    }
out:
    fclose(f);
    if (st) campaign_plan_free(pl);
    return st;
}

int campaign_plan_members(const campaign_plan *pl, long k, int64_t **members, double **pred,
                          long *n, err_t *e)
{
    long m = 0;
    for (long i = 0; i < pl->n; i++) m += pl->shard_of[i] == k;
    *members = err_malloc(e, (size_t)(m ? m : 1), sizeof **members, "shard members");
    *pred = err_malloc(e, (size_t)(m ? m : 1), sizeof **pred, "shard costs");
    if (*members == NULL || *pred == NULL) {
        free(*members);
        free(*pred);
        *members = NULL;
        *pred = NULL;
        return e->code;
    }
    m = 0;
    for (long i = 0; i < pl->n; i++)
        if (pl->shard_of[i] == k) {
            (*members)[m] = i;
            (*pred)[m++] = pl->mean[i];
        }
    *n = m;
    return ERR_OK;
}

int campaign_price(const campaign_params *C, const collide_params *P, const material_t *mat,
                   const piles_t *piles, const projectiles_t *proj, const cost_model *M,
                   double *mean, double *sd, double *wmin, double *wmax, err_t *e)
{
    *wmin = INFINITY;
    *wmax = -INFINITY;
    for (long i = 0; i < C->collisions; i++) {
        collide_input in;
        record_t rec;
        cost_features f;
        ERR_TRY(campaign_draw(C, P, piles, proj, i, &in, &rec, e));
        ERR_TRY(cost_features_of(P, mat, piles, proj, &rec, &f, e));
        double var;
        cost_predict(M, &f, &mean[i], &var);
        sd[i] = sqrt(var);
        if (f.log_w0 < *wmin) *wmin = f.log_w0;
        if (f.log_w0 > *wmax) *wmax = f.log_w0;
    }
    return ERR_OK;
}

int campaign_make_plan(const campaign_params *C, const collide_params *P, const material_t *mat,
                       const piles_t *piles, const projectiles_t *proj, const char *model_path,
                       const char *out, err_t *e)
{
    cost_model M;
    ERR_TRY(cost_load(model_path, &M, e));
    size_t n = (size_t)C->collisions;
    double *mean = err_malloc(e, n, sizeof *mean, "plan"), *sd = err_malloc(e, n, sizeof *sd, "plan");
    double *load = err_malloc(e, (size_t)C->shards, sizeof *load, "plan");
    long *shard_of = err_malloc(e, n, sizeof *shard_of, "plan");
    int st = ERR_OK;
    double wmin, wmax;
    char hash[17];
    if (!mean || !sd || !load || !shard_of) {
        st = e->code;
        goto out;
    }
    ERR_TRY_GOTO(st, campaign_price(C, P, mat, piles, proj, &M, mean, sd, &wmin, &wmax, e), out);
    if (!strcmp(C->balance, "cost")) ERR_TRY_GOTO(st, cost_lpt(mean, n, C->shards, shard_of, load, e), out);
    else cost_interleave(mean, n, C->shards, shard_of, load);
    ERR_TRY_GOTO(st, campaign_config_hash(P, mat, C, hash, e), out);
    ERR_TRY_GOTO(st, campaign_plan_write(out, hash, C, shard_of, mean, sd, e), out);
    double tot = 0, mx = 0;
    for (long k = 0; k < C->shards; k++) {
        tot += load[k];
        if (load[k] > mx) mx = load[k];
    }
    err_notice(e, "%ld collisions in %ld shards (balance %s): predicted %.3g CPU s, costliest "
                  "shard %.3g s (mean %.3g s) -> %s", C->collisions, C->shards, C->balance, tot, mx,
               tot / (double)C->shards, out);
out:
    free(mean);
    free(sd);
    free(load);
    free(shard_of);
    return st;
}
