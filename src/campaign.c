#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_rng.h>

#include "campaign.h"
#include "progress.h"
#include "rng.h"

#define CAMPAIGN_STAGE "campaign"
#define CAMPAIGN_PART_MAGIC "dustrim-campaign-part"
#define CAMPAIGN_PART_VERSION 1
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
    rec->loose_pile = -1;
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

static void campaign_part_header(const campaign_shard_run *R, char *buf, size_t n)
{
    snprintf(buf, n, "%s %d %s %ld %ld %ld %zu\n", CAMPAIGN_PART_MAGIC, CAMPAIGN_PART_VERSION,
             R->config_hash, R->shard, R->C->shards, R->C->collisions, sizeof(record_t));
}

/* Open the .part file, keep its complete rows if its header matches; returns
 * the open file positioned at the end and the rows kept. */
static int campaign_part_open(const campaign_shard_run *R, const char *part, FILE **fp,
                              record_t *rows, long nmax, long *nkept, err_t *e)
{
    char want[256], got[256];
    campaign_part_header(R, want, sizeof want);
    *nkept = 0;
    FILE *f = fopen(part, "r+b");
    if (f) {
        int ok = fgets(got, sizeof got, f) != NULL && strcmp(got, want) == 0;
        if (ok) {
            long hl = (long)strlen(want);
            fseek(f, 0, SEEK_END);
            long size = ftell(f), nrows = (size - hl) / (long)sizeof(record_t);
            if (nrows > nmax) nrows = nmax;
            fseek(f, hl, SEEK_SET);
            long k = 0;
            for (; k < nrows; k++) {
                if (fread(&rows[k], sizeof(record_t), 1, f) != 1) break;
                if (rows[k].index != R->shard + k * R->C->shards) break;
            }
            *nkept = k;
            /* Drop a torn last row and anything after a mismatch. */
            fflush(f);
            if (ftruncate(fileno(f), hl + k * (long)sizeof(record_t)) != 0) {
                fclose(f);
                return err_set(e, ERR_RUNTIME, "%s: cannot truncate: %s", part, strerror(errno));
            }
            fseek(f, 0, SEEK_END);
            if (k > 0)
                fprintf(stderr, "dustrim-campaign: %s: resuming after %ld finished collisions\n",
                        R->out, k);
            *fp = f;
            return ERR_OK;
        }
        fclose(f);
        fprintf(stderr, "dustrim-campaign: %s: checkpoint from another configuration, "
                        "starting the shard afresh\n", part);
    }
    f = fopen(part, "w+b");
    if (f == NULL)
        return err_set(e, ERR_INPUT, "%s: cannot create checkpoint: %s", part, strerror(errno));
    if (fputs(want, f) == EOF || fflush(f) != 0) {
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
        if (fwrite(&rows[k], sizeof rows[k], 1, f) != 1 || fflush(f) != 0 ||
            fsync(fileno(f)) != 0) {
            st = err_set(e, ERR_RUNTIME, "%s: cannot append to the checkpoint", part);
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
    fclose(f);
    f = NULL;
    unlink(part);
    *finished = 1;
out:
    if (f) fclose(f);
    free(rows);
    return st;
}
