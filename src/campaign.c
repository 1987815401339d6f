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
#include "progress.h"
#include "rng.h"

#define CAMPAIGN_STAGE "campaign"
#define CAMPAIGN_PART_MAGIC "dustrim-campaign-part"
#define CAMPAIGN_PART_VERSION 2
#define CAMPAIGN_DEG (M_PI / 180.0)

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
    return ERR_OK;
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

int campaign_draw(const campaign_params *C, const collide_params *P, const piles_t *piles,
                  const projectiles_t *proj, int64_t i, collide_input *in, record_t *rec,
                  err_t *e)
{
    if (piles->npiles == 0) return err_set(e, ERR_INPUT, "the pile library is empty");
    if (proj->nproj == 0) return err_set(e, ERR_INPUT, "the projectile library is empty");
    gsl_rng *r = rng_stream((uint64_t)C->seed, CAMPAIGN_STAGE, (uint64_t)i, e);
    if (r == NULL) return e->code;
    long nmono = campaign_count_class(proj, 1), nagg = (long)proj->nproj - nmono;
    /* Always draw the same number of variates, so that the later draws do not
     * depend on which branch was taken. */
    double u_pile = gsl_rng_uniform(r), u_kind = gsl_rng_uniform(r), u_pick = gsl_rng_uniform(r);
    double u_speed = gsl_rng_uniform(r), u_angle = gsl_rng_uniform(r);
    double u_rho = gsl_rng_uniform(r), u_phi = gsl_rng_uniform(r);
    /* 62 bits, so that dustrim-collide --seed can replay the collision. */
    uint64_t seed = (gsl_rng_get(r) ^ ((uint64_t)gsl_rng_get(r) << 32)) & ((1ULL << 62) - 1);
    gsl_rng_free(r);
    int monomer = nagg == 0 || (nmono > 0 && u_kind < C->monomer_fraction);
    long nclass = monomer ? nmono : nagg;
    long j = campaign_nth_of_class(proj, monomer, (long)(u_pick * (double)nclass));
    size_t k = (size_t)(u_pile * (double)piles->npiles);
    if (k >= piles->npiles) k = piles->npiles - 1;
    memset(in, 0, sizeof *in);
    in->piles = piles;
    in->pile = k;
    in->proj = proj;
    in->projectile = (size_t)j;
    in->speed = C->speed_min * pow(C->speed_max / C->speed_min, u_speed);
    in->angle = u_angle * C->angle_max;
    double rho = P->impact_radius * sqrt(u_rho), phi = 2 * M_PI * u_phi;
    in->impact_x = rho * cos(phi);
    in->impact_y = rho * sin(phi);
    in->seed = seed;
    in->frames = 1;  /* the first-contact frame is the outcome's reference state */

    memset(rec, 0, sizeof *rec);
    rec->index = i;
    rec->pile = (int64_t)k;
    rec->projectile = j;
    rec->proj_kind = proj->kind[j];
    rec->proj_count = proj->count[j];
    rec->proj_mass = proj->mass[j];
    rec->r_sigma = proj->r_sigma[j];
    rec->speed = in->speed;
    rec->angle = in->angle;
    rec->impact_x = in->impact_x;
    rec->impact_y = in->impact_y;
    rec->ke = 0.5 * proj->mass[j] * in->speed * in->speed;  /* paper: KE = m v^2 / 2 */
    rec->seed = (int64_t)seed;
    rec->pile_count = piles->count[k];
    rec->thickness0 = piles->thickness[k];
    rec->porosity0 = piles->porosity[k];
    rec->mass0 = piles->pmass[k];
    return ERR_OK;
}

static void campaign_outcome_nan(record_t *rec)
{
    rec->displaced_pile = rec->lost_pile = rec->displaced_proj = rec->lost_proj = -1;
    rec->range_displaced = rec->range_lost = NAN;
    rec->thickness1 = rec->porosity1 = rec->mass1 = rec->dmass = NAN;
    rec->mean_r_lost = rec->mean_r_kept = NAN;
    rec->fate = -1;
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
            fprintf(stderr, "dustrim-campaign: collision %lld stopped: %s\n", (long long)i,
                    res.message);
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
                fprintf(stderr, "dustrim-campaign: %s: row %ld fails its checksum (damaged "
                                "checkpoint): dropping it and the rows after it\n", part, k);
                break;
            }
            if (rows[k].index != R->shard + k * R->C->shards) break;
        }
        /* Drop a torn last row and anything after a mismatch. */
        fflush(f);
        if (ftruncate(fileno(f), hl + k * rl) != 0) {
            fclose(f);
            return err_set(e, ERR_RUNTIME, "%s: cannot truncate: %s", part, strerror(errno));
        }
        fseek(f, 0, SEEK_END);
        if (k > 0)
            fprintf(stderr, "dustrim-campaign: %s: resuming after %ld finished collisions\n",
                    R->out, k);
        *nkept = k;
        *fp = f;
        return ERR_OK;
    }
    if (have)
        fprintf(stderr, "dustrim-campaign: %s: checkpoint of other inputs (its %s differs), "
                        "discarded; starting the shard afresh\n", part,
                campaign_part_mismatch(want, got));
    fflush(f);
    if (ftruncate(fileno(f), 0) != 0 || fseek(f, 0, SEEK_SET) != 0 || fputs(want, f) == EOF ||
        fflush(f) != 0) {
        fclose(f);
        return err_set(e, ERR_RUNTIME, "%s: cannot write checkpoint", part);
    }
    *fp = f;
    return ERR_OK;
}

int campaign_shard(const campaign_shard_run *R, int *finished, err_t *e)
{
    const campaign_params *C = R->C;
    *finished = 0;
    if (R->shard < 0 || R->shard >= C->shards)
        return err_set(e, ERR_INPUT, "--shard %ld: outside 0..%ld (campaign.shards)", R->shard,
                       C->shards - 1);
    long n = (C->collisions - R->shard + C->shards - 1) / C->shards;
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
    progress_resume(&pg, done);
    long fresh = 0;
    for (long k = done; k < n; k++) {
        if (R->stop_after > 0 && fresh >= R->stop_after) break;
        int64_t i = R->shard + k * C->shards;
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
