/* Campaign driver: reproducible draws, interleaved shards, resuming after an
 * interruption gives the same rows as an uninterrupted shard, a checkpoint
 * from another configuration is discarded, and bad shard indices are
 * refused.  Tiny libraries are built in code; collisions are short. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <stddef.h>
#include <sys/file.h>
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

/* stderr into a file while a call runs, to check the notes it prints. */
static int capture_fd = -1;
static void capture_begin(const char *path)
{
    fflush(stderr);
    capture_fd = dup(2);
    FILE *f = fopen(path, "w");
    dup2(fileno(f), 2);
    fclose(f);
}

static char captured[16384];
static void capture_end(const char *path)
{
    fflush(stderr);
    dup2(capture_fd, 2);
    close(capture_fd);
    FILE *f = fopen(path, "r");
    size_t n = f ? fread(captured, 1, sizeof captured - 1, f) : 0;
    captured[n] = '\0';
    if (f) fclose(f);
}

static int capture_end_has(const char *path, const char *needle)
{
    capture_end(path);
    return strstr(captured, needle) != NULL;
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
    err_t e = CLI_ERR("test_campaign");   /* its notices on stderr, as a program's */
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
    /* campaign_setup: the engine's input and the record from one choice */
    campaign_choice ch = {0, 1, 0.7, 0.3, 1e-7, -2e-7, 99, -1, 1, 1};
    campaign_setup(&piles, &proj, &ch, 17, &in1, &r1);
    CHECK(in1.pile == 0 && in1.projectile == 1 && in1.speed == 0.7 && in1.angle == 0.3 &&
              in1.impact_x == 1e-7 && in1.impact_y == -2e-7 && in1.seed == 99 && in1.frames == 1 &&
              in1.piles == &piles && in1.proj == &proj,
          "campaign_setup: the engine's input is the choice, with the first-contact frame");
    CHECK(r1.index == 17 && r1.pile == 0 && r1.projectile == 1 && r1.proj_mass == proj.mass[1] &&
              r1.proj_count == proj.count[1] && r1.pile_count == piles.count[0] &&
              r1.thickness0 == piles.thickness[0] && r1.speed == 0.7 && r1.angle == 0.3 &&
              r1.impact_x == 1e-7 && r1.impact_y == -2e-7 && r1.seed == 99 && r1.stratum == -1 &&
              r1.w_log == 1 && r1.w_uniform == 1 && r1.ke == 0.5 * proj.mass[1] * 0.7 * 0.7,
          "campaign_setup: the record's input columns, KE = m v^2 / 2 (%g J)", r1.ke);

    /* A whole shard, and the same shard interrupted twice and resumed. */
    char dir[] = "/tmp/dustrim-test-campaign-XXXXXX";
    mkdtemp(dir);
    char a[256], b[256], bpart[300];
    snprintf(a, sizeof a, "%s/a.h5", dir);
    snprintf(b, sizeof b, "%s/b.h5", dir);
    snprintf(bpart, sizeof bpart, "%s.part", b);
    h5io_prov prov = {"test_campaign", "0123456789abcdef", NULL, 1, NULL};
    campaign_shard_run R = {&C, &P, &mat, &piles, &proj, 0, a, &prov, "0123456789abcdef", 0, NULL, 0, NULL,
                           NULL};   /* no progress lines: the library prints nothing itself */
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

    /* Issue 16: stale checkpoints.  The header hashes every input, so a
     * checkpoint made from other pile library contents, another material or
     * another engine setting is discarded with a note naming what differs
     * (before, only the two configuration hashes were compared and 9 of 32
     * rows from the old piles were kept). */
    char note[300];
    snprintf(note, sizeof note, "%s/stderr", dir);
    R.config_hash = "0123456789abcdef";
    unlink(b);
    R.stop_after = 1;
    campaign_shard(&R, &fin, &e);
    double *rsave = malloc(piles.ngrains * sizeof *rsave);
    memcpy(rsave, piles.radius, piles.ngrains * sizeof *rsave);
    for (size_t i = 0; i < piles.ngrains; i++) piles.radius[i] *= 0.999;
    R.stop_after = 0;
    capture_begin(note);
    int st = campaign_shard(&R, &fin, &e);
    CHECK(capture_end_has(note, "libraries content hash differs") && st == ERR_OK && fin == 1,
          "a checkpoint of other pile library contents is discarded, with a note");
    char c3[300];
    snprintf(c3, sizeof c3, "%s/c.h5", dir);
    R.out = c3;
    campaign_shard(&R, &fin, &e);
    R.out = b;
    record_t *rc = NULL;
    size_t nc = 0;
    CHECK(read_shard(b, &rb, &nb) == 0 && read_shard(c3, &rc, &nc) == 0 && nb == na && nc == na &&
              rows_equal(rb, rc, na) && !rows_equal(ra, rb, 1),
          "and no row of the old library is kept: the shard equals a fresh run on the new one");
    free(rb);
    free(rc);
    unlink(c3);
    memcpy(piles.radius, rsave, piles.ngrains * sizeof *rsave);
    free(rsave);
    unlink(b);
    R.stop_after = 1;
    campaign_shard(&R, &fin, &e);
    material_t mat2 = mat;
    mat2.gamma *= 1.01;
    R.mat = &mat2;
    R.stop_after = 0;
    capture_begin(note);
    st = campaign_shard(&R, &fin, &e);
    CHECK(capture_end_has(note, "engine and material hash differs") && st == ERR_OK,
          "a checkpoint of another material is discarded, with a note");
    R.mat = &mat;
    unlink(b);
    R.stop_after = 1;
    campaign_shard(&R, &fin, &e);
    collide_params P2 = P;
    P2.t_end *= 1.5;
    R.P = &P2;
    R.stop_after = 0;
    capture_begin(note);
    st = campaign_shard(&R, &fin, &e);
    CHECK(capture_end_has(note, "engine and material hash differs") && st == ERR_OK,
          "a checkpoint of another engine setting (run.t_end) is discarded, with a note");
    R.P = &P;

    /* A flipped bit in a checkpoint row is caught by the row's checksum:
     * that row and the later ones are recomputed. */
    unlink(b);
    R.stop_after = 2;
    campaign_shard(&R, &fin, &e);
    f = fopen(bpart, "r+b");
    char head[512];
    long hl = fgets(head, sizeof head, f) ? (long)strlen(head) : 0;
    long at = hl + (long)(sizeof(record_t) + sizeof(uint64_t)) + (long)offsetof(record_t, speed);
    fseek(f, at, SEEK_SET);
    int c = fgetc(f);
    fseek(f, at, SEEK_SET);
    fputc(c ^ 0x10, f);
    fclose(f);
    R.stop_after = 0;
    capture_begin(note);
    st = campaign_shard(&R, &fin, &e);
    capture_end(note);
    CHECK(strstr(captured, "row 1 fails its checksum") && strstr(captured, "resuming after 1") &&
              st == ERR_OK && fin == 1,
          "a flipped bit in row 1: the row is dropped, the shard resumes after row 0");
    CHECK(read_shard(b, &rb, &nb) == 0 && nb == na && rows_equal(ra, rb, na),
          "and the finished shard equals the uninterrupted one");
    free(rb);

    /* Library code prints nothing itself: the same kind of resume with an
     * err_t that has no notice callback says nothing. */
    unlink(b);
    R.stop_after = 1;
    campaign_shard(&R, &fin, &e);
    R.stop_after = 0;
    err_t quiet = {0};
    capture_begin(note);
    st = campaign_shard(&R, &fin, &quiet);
    capture_end(note);
    CHECK(st == ERR_OK && fin == 1 && !strstr(captured, "resuming"),
          "a resume through an err_t without a notice callback prints no notice");

    /* Two processes on one shard: the second fails at once, naming the
     * checkpoint, instead of appending to the same file. */
    unlink(b);
    int lk = open(bpart, O_RDWR | O_CREAT, 0644);
    flock(lk, LOCK_EX);
    err_clear(&e);
    CHECK(campaign_shard(&R, &fin, &e) == ERR_INPUT && strstr(e.msg, bpart) &&
              strstr(e.msg, "another dustrim-campaign is running this shard") && fin == 0,
          "a locked checkpoint: %s", e.msg);
    close(lk);
    unlink(bpart);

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
    unlink(note);
    rmdir(dir);
    piles_free(&piles);
    projectiles_free(&proj);
    CHECK_DONE();
}
