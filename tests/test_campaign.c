/* Campaign driver: reproducible draws, interleaved shards, resuming after an
 * interruption gives the same rows as an uninterrupted shard, a checkpoint
 * from another configuration is discarded, and bad shard indices are
 * refused.  Tiny libraries are built in code; collisions are short. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "campaign.h"
#include "check.h"
#include "scenes.h"


static int rows_equal(const record_t *a, const record_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        record_t x = a[i], y = b[i];
        x.cpu_s = y.cpu_s = 0; /* the only column that depends on the machine */
        if (memcmp(&x, &y, sizeof x) != 0) return 0;
    }
    return 1;
}

static int read_shard(const char *path, record_t **rows, size_t *n)
{
    err_t e = {0};
    h5io_file f;
    if (h5io_open(&f, path, CAMPAIGN_SHARD_SCHEMA, CAMPAIGN_SHARD_VERSION, &e)) return 1;
    int st = record_read(&f, rows, n, &e);
    h5io_close(&f);
    return st;
}

int main(void)
{
    err_t e = {0};
    piles_t piles;
    projectiles_t proj;
    scene_layer_pile(&piles);
    scene_projectiles(&proj);
    cli_sets csets = {{"collisions=6", "shards=2", "speed_min=0.05", "speed_max=1"}, 4};
    campaign_params C;
    CHECK(campaign_load(NULL, &csets, &C, &e) == ERR_OK, "campaign defaults + overrides (%s)",
          e.msg);
    CHECK_CLOSE(C.angle_max, 30 * M_PI / 180, 1e-15, 0, "angle_max converted to rad");
    cli_sets psets = {{"run.t_end=4e-8"}, 1};
    collide_params P;
    material_t mat;
    CHECK(collide_load(NULL, &psets, &P, &mat, &e) == ERR_OK, "collide defaults (%s)", e.msg);

    /* Draws: reproducible, inside their ranges, independent of sharding. */
    collide_input in1, in2;
    record_t r1, r2;
    campaign_draw(&C, &P, &piles, &proj, 3, &in1, &r1, &e);
    campaign_draw(&C, &P, &piles, &proj, 3, &in2, &r2, &e);
    CHECK(memcmp(&r1, &r2, sizeof r1) == 0, "the same index draws the same collision");
    int in_range = 1, nmono = 0;
    enum { ND = 2000 };
    for (int i = 0; i < ND; i++) {
        campaign_draw(&C, &P, &piles, &proj, i, &in1, &r1, &e);
        in_range &= r1.speed >= C.speed_min && r1.speed <= C.speed_max && r1.angle >= 0 &&
                    r1.angle <= C.angle_max && r1.ke == 0.5 * r1.proj_mass * r1.speed * r1.speed;
        nmono += r1.proj_kind == PROJ_MONOMER;
    }
    CHECK(in_range, "speeds, angles in range; KE = m v^2 / 2");
    /* Binomial(2000, 0.5): 5 sigma = 112. */
    CHECK(abs(nmono - ND / 2) < 112, "monomer share %d / %d near monomer_fraction 0.5", nmono, ND);
    cli_sets c2 = {{"collisions=6", "shards=3", "speed_min=0.05", "speed_max=1"}, 4};
    campaign_params C3;
    campaign_load(NULL, &c2, &C3, &e);
    campaign_draw(&C3, &P, &piles, &proj, 4, &in1, &r1, &e);
    campaign_draw(&C, &P, &piles, &proj, 4, &in2, &r2, &e);
    CHECK(memcmp(&r1, &r2, sizeof r1) == 0, "a collision does not depend on the shard count");

    /* A whole shard, and the same shard interrupted twice and resumed. */
    char dir[] = "/tmp/dustrim-test-campaign-XXXXXX";
    mkdtemp(dir);
    char a[256], b[256], bpart[300];
    snprintf(a, sizeof a, "%s/a.h5", dir);
    snprintf(b, sizeof b, "%s/b.h5", dir);
    snprintf(bpart, sizeof bpart, "%s.part", b);
    h5io_prov prov = {"test_campaign", "0123456789abcdef", NULL, 1, NULL};
    campaign_shard_run R = {&C, &P, &mat, &piles, &proj, 0, a, &prov, "0123456789abcdef", 0, NULL, 0, NULL};
    int fin = 0;
    err_clear(&e);
    CHECK(campaign_shard(&R, &fin, &e) == ERR_OK && fin == 1, "whole shard (%s)", e.msg);
    record_t *ra = NULL, *rb = NULL;
    size_t na = 0, nb = 0;
    CHECK(read_shard(a, &ra, &na) == 0 && na == 3 && ra[0].index == 0 && ra[1].index == 2 &&
              ra[2].index == 4,
          "shard 0 of 2 holds collisions 0, 2, 4");
    int sane = 1;
    for (size_t i = 0; i < na; i++)
        sane &= ra[i].status == 0 && ra[i].steps > 0 && isfinite(ra[i].mass1) &&
                ra[i].pile_count == (int64_t)piles.count[0];
    CHECK(sane, "rows have status 0, steps, and an analysed outcome");

    R.out = b;
    R.stop_after = 1;
    CHECK(campaign_shard(&R, &fin, &e) == ERR_OK && fin == 0 && access(b, F_OK) != 0 &&
              access(bpart, F_OK) == 0,
          "stopped after 1: no shard file, a checkpoint");
    /* Tear the checkpoint's last row half-way, as a kill during a write would. */
    FILE *f = fopen(bpart, "ab");
    fwrite("torn", 1, 4, f);
    fclose(f);
    CHECK(campaign_shard(&R, &fin, &e) == ERR_OK && fin == 0, "resumed, stopped after 1 more");
    R.stop_after = 0;
    CHECK(campaign_shard(&R, &fin, &e) == ERR_OK && fin == 1 && access(bpart, F_OK) != 0,
          "resumed to the end; checkpoint removed");
    CHECK(read_shard(b, &rb, &nb) == 0 && nb == na && rows_equal(ra, rb, na),
          "interrupted + resumed shard has the same rows as the uninterrupted one");
    free(rb);

    /* A checkpoint of another configuration is not reused. */
    unlink(b);
    R.stop_after = 1;
    campaign_shard(&R, &fin, &e);
    R.config_hash = "ffffffffffffffff";
    R.stop_after = 0;
    CHECK(campaign_shard(&R, &fin, &e) == ERR_OK && fin == 1, "foreign checkpoint: fresh start");
    CHECK(read_shard(b, &rb, &nb) == 0 && nb == na && rows_equal(ra, rb, na),
          "and still the same rows");
    free(rb);

    R.shard = 2;
    err_clear(&e);
    CHECK(campaign_shard(&R, &fin, &e) == ERR_INPUT && strstr(e.msg, "--shard 2"),
          "shard index outside the campaign: %s", e.msg);
    cli_sets bad = {{"collisions=6", "speed_min=10", "speed_max=1"}, 3};
    err_clear(&e);
    CHECK(campaign_load(NULL, &bad, &C3, &e) == ERR_INPUT && strstr(e.msg, "speed_max"),
          "speed_max below speed_min: %s", e.msg);
    free(ra);
    unlink(a);
    unlink(b);
    rmdir(dir);
    piles_free(&piles);
    projectiles_free(&proj);
    CHECK_DONE();
}
