/* Outcome analysis on constructed scenes with known answers, and the
 * union-find connectivity against an independent brute-force breadth-first
 * search on random polydisperse scenes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_rng.h>

#include "check.h"
#include "h5io.h"
#include "outcome.h"
#include "record.h"
#include "rim.h"
#include "rng.h"

#define R_CH 500e-6
#define R_PILE 50e-6
#define RG 5e-6       /* radius of the stack grains */
#define MAXG 16

typedef struct {
    size_t n;
    double pos0[3 * MAXG], pos1[3 * MAXG], r[MAXG], m[MAXG];
    unsigned char origin[MAXG];
} scene;

static void add(scene *s, double x, double y, double z, double r, int origin)
{
    size_t i = s->n++;
    s->pos0[3 * i] = s->pos1[3 * i] = x;
    s->pos0[3 * i + 1] = s->pos1[3 * i + 1] = y;
    s->pos0[3 * i + 2] = s->pos1[3 * i + 2] = z;
    s->r[i] = r;
    s->m[i] = 1000.0 * 4.0 / 3.0 * M_PI * r * r * r;   /* ice, 1 g/cm^3 (paper section 2.3) */
    s->origin[i] = (unsigned char)origin;
}

/* A vertical stack of k touching grains of radius RG on the axis, the first
 * resting on the surface (origin of the frame). */
static void stack(scene *s, int k)
{
    s->n = 0;
    for (int i = 0; i < k; i++) add(s, 0, 0, RG + 2 * RG * i, RG, OUTCOME_PILE);
}

static int analyse(const outcome_params *p, const scene *s, const double fc[3], record_t *rec,
                   unsigned char *cls)
{
    outcome_scene sc = {s->n, s->pos0, s->pos1, s->r, s->m, s->origin,
                        {fc[0], fc[1], fc[2]}, R_CH, R_PILE};
    memset(rec, 0, sizeof *rec);
    err_t e = {0};
    int st = outcome_analyse(p, &sc, rec, cls, &e);
    if (st) printf("# outcome_analyse: %s\n", e.msg);
    return st;
}

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* Independent route: O(N^2) contact matrix, breadth-first search from every
 * grain that touches the surface. */
static void bfs_attached(size_t n, const double *pos, const double *r, double tol,
                         unsigned char *att)
{
    size_t *queue = malloc(n * sizeof *queue), head = 0, tail = 0;
    const double c[3] = {0, 0, -R_CH};
    for (size_t i = 0; i < n; i++) {
        att[i] = dist3(pos + 3 * i, c) - R_CH - r[i] <= tol * r[i];
        if (att[i]) queue[tail++] = i;
    }
    while (head < tail) {
        size_t i = queue[head++];
        for (size_t j = 0; j < n; j++)
            if (!att[j] && dist3(pos + 3 * i, pos + 3 * j) <= (r[i] + r[j]) * (1 + tol)) {
                att[j] = 1;
                queue[tail++] = j;
            }
    }
    free(queue);
}

/* Check mode: argv = FILE SHARD INDEX.  FILE is a collision written by the
 * engine (dustrim-collide --frames), SHARD the campaign shard holding that
 * collision's record.  The record's outcome (computed by the campaign in
 * memory) is recomputed from the stored states by a second route: lost by
 * brute-force BFS, displaced by the direct formula, and the rim after from
 * rim_measure over the BFS-attached grains. */
static int check_file(const char *path, const char *shard, long index)
{
    err_t e = {0};
    outcome_loaded L;
    CHECK(outcome_load_collision(path, &L, &e) == ERR_OK, "load %s (%s)", path, e.msg);
    if (e.code) CHECK_DONE();
    h5io_file f;
    record_t *rows = NULL;
    size_t nrows = 0;
    int st = h5io_open(&f, shard, "dustrim-shard", 1, &e);
    if (st == ERR_OK) {
        st = record_read(&f, &rows, &nrows, &e);
        h5io_close(&f);
    }
    const record_t *r = NULL;
    for (size_t i = 0; st == ERR_OK && i < nrows; i++)
        if (rows[i].index == index) r = &rows[i];
    CHECK(r != NULL, "shard %s holds collision %ld (%s)", shard, index, e.msg);
    if (r == NULL) CHECK_DONE();
    outcome_params p;
    outcome_defaults(&p);
    const outcome_scene *s = &L.scene;
    unsigned char *att = malloc(s->n), *keep = malloc(s->n);
    bfs_attached(s->n, s->pos1, s->radius, p.contact_tol, att);
    long lost_pile = 0, lost_proj = 0, disp_pile = 0, disp_proj = 0;
    const double c[3] = {0, 0, -s->chondrule_radius};
    for (size_t i = 0; i < s->n; i++) {
        int moved = dist3(s->pos1 + 3 * i, s->pos0 + 3 * i) >
                    p.displace_fraction * dist3(s->pos0 + 3 * i, c);
        int proj = s->origin[i] == OUTCOME_PROJECTILE;
        if (!att[i]) *(proj ? &lost_proj : &lost_pile) += 1;
        else if (moved) *(proj ? &disp_proj : &disp_pile) += 1;
        keep[i] = att[i];
    }
    CHECK(lost_pile == r->lost_pile && lost_proj == r->lost_proj,
          "lost grains by BFS on the stored state (%ld + %ld) = the campaign's (%lld + %lld)",
          lost_pile, lost_proj, (long long)r->lost_pile, (long long)r->lost_proj);
    CHECK(disp_pile == r->displaced_pile && disp_proj == r->displaced_proj,
          "displaced grains by the direct formula (%ld + %ld) = the campaign's (%lld + %lld)",
          disp_pile, disp_proj, (long long)r->displaced_pile, (long long)r->displaced_proj);
    CHECK(lost_pile + lost_proj + disp_pile + disp_proj > 0,
          "the replayed collision moved or removed something (a test that can fail)");
    rim_geom g = {s->chondrule_radius, s->pile_radius, p.mass_fraction, p.core_fraction, p.samples};
    rim_state after;
    CHECK(rim_measure(&g, s->pos1, s->radius, s->mass, keep, s->n, &after, &e) == ERR_OK,
          "rim after, over the BFS-attached grains");
    CHECK_CLOSE(after.thickness, r->thickness1, 1e-9, 0, "thickness after");
    CHECK_CLOSE(after.porosity, r->porosity1, 0, 1e-9, "porosity after");
    CHECK_CLOSE(after.mass, r->mass1, 1e-12, 0, "rim mass after");
    free(att);
    free(keep);
    free(rows);
    outcome_loaded_free(&L);
    CHECK_DONE();
}

int main(int argc, char **argv)
{
    if (argc == 4) return check_file(argv[1], argv[2], atol(argv[3]));
    outcome_params p;
    outcome_defaults(&p);
    p.samples = 4096;   /* the porosity is not what these scenes test */
    record_t rec;
    unsigned char cls[MAXG];
    scene s;
    const double fc[3] = {0, 0, 2 * 3 * RG};   /* top of a 3-stack */

    /* Defaults in code equal the key table's defaults. */
    {
        conf_schema sch = {"outcome", "test", outcome_keys, outcome_nkeys};
        outcome_params q;
        err_t e = {0};
        CHECK(conf_defaults(&sch, &q, &e) == ERR_OK, "outcome keys have defaults");
        outcome_defaults(&p);
        CHECK(q.contact_tol == p.contact_tol && q.displace_fraction == p.displace_fraction &&
                  q.fragment_fraction == p.fragment_fraction &&
                  q.restructure_fraction == p.restructure_fraction &&
                  q.mass_fraction == p.mass_fraction && q.core_fraction == p.core_fraction &&
                  q.samples == p.samples,
              "outcome_defaults equals the key table");
        conf_key shifted[16];
        outcome_conf_keys_at(64, shifted);
        CHECK(shifted[0].offset == outcome_keys[0].offset + 64 &&
                  !strcmp(shifted[0].key, outcome_keys[0].key),
              "outcome_conf_keys_at shifts offsets");
        p.samples = 4096;
    }

    /* 1. A stack of touching grains, nothing moved. */
    stack(&s, 3);
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK, "analyse the untouched stack");
    CHECK(rec.displaced_pile == 0 && rec.lost_pile == 0 && rec.pile_count == 3 &&
              rec.proj_count == 0,
          "untouched stack: 0 displaced, 0 lost, 3 pile grains (got %ld, %ld, %ld)",
          (long)rec.displaced_pile, (long)rec.lost_pile, (long)rec.pile_count);
    CHECK(rec.range_displaced == 0 && rec.range_lost == 0 && isnan(rec.mean_r_lost),
          "no affected grain: ranges 0, mean lost radius NaN");
    CHECK_CLOSE(rec.dmass, 0, 0, 1e-30, "untouched stack: no mass change");
    CHECK_CLOSE(rec.thickness1, rec.thickness0, 1e-12, 0, "untouched stack: same thickness");
    CHECK(rec.fate == OUTCOME_STUCK, "untouched: fate stuck");

    /* 2. The top grain rolls over the middle one (contact kept) by a chord of
     * 2 % of its distance to the chondrule centre -> displaced; 0.5 % -> not. */
    double d0 = R_CH + 5 * RG;
    for (int k = 0; k < 2; k++) {
        stack(&s, 3);
        double chord = (k == 0 ? 0.02 : 0.005) * d0;
        double th = 2 * asin(chord / (2 * 2 * RG));   /* rotation about grain 1's centre */
        s.pos1[6] = 2 * RG * sin(th);
        s.pos1[8] = 3 * RG + 2 * RG * cos(th);
        CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK, "analyse the rolled stack");
        long want = k == 0 ? 1 : 0;
        CHECK(rec.displaced_pile == want && rec.lost_pile == 0,
              "grain moved by %s: displaced %ld (got %ld, lost %ld)", k == 0 ? "2 %" : "0.5 %",
              want, (long)rec.displaced_pile, (long)rec.lost_pile);
        if (k == 0) {
            CHECK(cls[2] == OUTCOME_DISPLACED && cls[0] == OUTCOME_UNDISTURBED,
                  "per-grain classes");
            CHECK_CLOSE(rec.range_displaced, dist3(s.pos0 + 6, fc), 1e-12, 0,
                        "range of displaced = |p0 - first contact|");
        }
    }

    /* 3. The top grain lifted out of contact by 1 um -> lost (not displaced:
     * 1 um < 1 %); lifted by 50 um -> lost only, although it also moved. */
    for (int k = 0; k < 2; k++) {
        stack(&s, 3);
        s.pos1[8] += k == 0 ? 1e-6 : 50e-6;
        CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK, "analyse the lifted stack");
        CHECK(rec.lost_pile == 1 && rec.displaced_pile == 0 && cls[2] == OUTCOME_LOST,
              "grain lifted by %s: lost 1, displaced 0 (got %ld, %ld)", k ? "50 um" : "1 um",
              (long)rec.lost_pile, (long)rec.displaced_pile);
        CHECK_CLOSE(rec.range_lost, dist3(s.pos0 + 6, fc), 1e-12, 0,
                    "range of lost = |p0 - first contact|");
        CHECK_CLOSE(rec.mean_r_lost, RG, 1e-12, 0, "mean radius of lost grains");
        CHECK_CLOSE(rec.dmass, -s.m[2], 1e-9, 0, "mass change = - lost grain mass");
        CHECK(rec.fate == OUTCOME_FRAGMENTED, "a third lost: fragmented (got %s)",
              outcome_fate_name(rec.fate));
    }
    /* Within the contact tolerance: a gap of 0.5 % of the radius sum stays. */
    stack(&s, 3);
    s.pos1[8] += 0.005 * 2 * RG;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK && rec.lost_pile == 0,
          "gap inside contact_tol: still attached");
    p.contact_tol = 1e-3;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK && rec.lost_pile == 1,
          "same gap with contact_tol 0.001: lost (got %ld)", (long)rec.lost_pile);
    p.contact_tol = 0.01;

    /* 4. A cluster of three touching grains detached together -> 3 lost. */
    stack(&s, 4);
    for (int i = 1; i < 4; i++) s.pos1[3 * i + 2] += 3e-6;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK, "analyse the detached cluster");
    CHECK(rec.lost_pile == 3 && rec.displaced_pile == 0,
          "three touching grains detached together: 3 lost (got %ld)", (long)rec.lost_pile);
    /* The bottom grain lifted off the surface takes the whole stack. */
    stack(&s, 4);
    for (int i = 0; i < 4; i++) s.pos1[3 * i + 2] += 1e-6;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK && rec.lost_pile == 4,
          "stack lifted off the surface: 4 lost");

    /* 5. Projectile monomers are counted separately: one stays on top of
     * the stack, one flies off; one pile grain is knocked off. */
    stack(&s, 3);
    double rp = 1e-6, ztop = 6 * RG + rp;
    add(&s, 0, 0, ztop, rp, OUTCOME_PROJECTILE);                /* stays */
    add(&s, 0, 0, ztop + 2 * rp, rp, OUTCOME_PROJECTILE);       /* leaves */
    s.pos1[3 * 4 + 2] += 20e-6;
    /* on the curved surface (its gap there is 0) */
    add(&s, 30e-6, 0, sqrt((R_CH + RG) * (R_CH + RG) - 900e-12) - R_CH, RG, OUTCOME_PILE); /* knocked off */
    s.pos1[3 * 5 + 2] += 10e-6;
    const double fc2[3] = {0, 0, 6 * RG};
    CHECK(analyse(&p, &s, fc2, &rec, cls) == ERR_OK, "analyse the mixed scene");
    CHECK(rec.pile_count == 4 && rec.proj_count == 2 && rec.lost_pile == 1 && rec.lost_proj == 1 &&
              rec.displaced_proj == 0,
          "pile and projectile counted apart (pile %ld/%ld lost, proj %ld/%ld lost)",
          (long)rec.lost_pile, (long)rec.pile_count, (long)rec.lost_proj, (long)rec.proj_count);
    CHECK_CLOSE(rec.range_lost, dist3(s.pos0 + 15, fc2), 1e-12, 0,
                "range of lost counts pile grains only (hand distance)");
    CHECK_CLOSE(rec.mass1, s.m[0] + s.m[1] + s.m[2] + s.m[3], 1e-12, 0,
                "mass after = kept pile grains + kept projectile monomer");
    CHECK_CLOSE(rec.mean_r_kept, (3 * RG + rp) / 4, 1e-12, 0, "mean radius of kept grains");

    /* 5b. Lost means linked before and detached after (issue 13): a pile
     * grain not linked to the surface already in the reference state (a
     * grain 1 um above the surface, touching nothing) is loose, neither
     * lost nor displaced, and not part of the rim before; a grain knocked
     * off counts as lost as before. */
    stack(&s, 3);
    add(&s, 30e-6, 0, sqrt((R_CH + RG) * (R_CH + RG) - 900e-12) - R_CH + 1e-6, RG, OUTCOME_PILE);
    s.pos1[3 * 3 + 2] += 10e-6;                                 /* and it moves away */
    add(&s, -30e-6, 0, sqrt((R_CH + RG) * (R_CH + RG) - 900e-12) - R_CH, RG, OUTCOME_PILE);
    s.pos1[3 * 4 + 2] += 10e-6;                                 /* knocked off */
    CHECK(analyse(&p, &s, fc2, &rec, cls) == ERR_OK, "analyse the scene with a loose grain");
    CHECK(rec.lost_pile == 1 && rec.loose_pile == 1 && rec.displaced_pile == 0 &&
              cls[3] == OUTCOME_LOOSE && cls[4] == OUTCOME_LOST,
          "unlinked before: loose, not lost (lost %ld, loose %ld, classes %d %d)",
          (long)rec.lost_pile, (long)rec.loose_pile, cls[3], cls[4]);
    CHECK_CLOSE(rec.mass0, s.m[0] + s.m[1] + s.m[2] + s.m[4], 1e-12, 0,
                "rim before: the linked pile grains only");
    CHECK_CLOSE(rec.range_lost, dist3(s.pos0 + 12, fc2), 1e-12, 0,
                "range of lost: the knocked-off grain, not the loose one");

    /* 6. A projectile monomer that sticks: mass change = projectile mass. */
    stack(&s, 3);
    add(&s, 0, 0, ztop, rp, OUTCOME_PROJECTILE);
    CHECK(analyse(&p, &s, fc2, &rec, cls) == ERR_OK, "analyse the sticking projectile");
    CHECK_CLOSE(rec.dmass, s.m[3], 1e-9, 0, "sticking projectile: dmass = projectile mass");
    CHECK(rec.fate == OUTCOME_STUCK && rec.lost_proj == 0, "sticking projectile: fate stuck");
    /* The same monomer leaving: bounced, no mass change. */
    s.pos1[3 * 3 + 2] += 5e-6;
    CHECK(analyse(&p, &s, fc2, &rec, cls) == ERR_OK && rec.fate == OUTCOME_BOUNCED &&
              fabs(rec.dmass) < 1e-30,
          "leaving projectile: fate bounced, dmass 0 (got %s)", outcome_fate_name(rec.fate));
    /* Rim after = rim of the kept grains, by a direct rim_measure. */
    {
        rim_geom g = {R_CH, R_PILE, p.mass_fraction, p.core_fraction, p.samples};
        unsigned char keep[MAXG] = {1, 1, 1, 0};
        rim_state rs;
        err_t e = {0};
        rim_measure(&g, s.pos1, s.r, s.m, keep, s.n, &rs, &e);
        CHECK_CLOSE(rec.thickness1, rs.thickness, 1e-12, 0, "thickness after = rim of kept grains");
        CHECK_CLOSE(rec.porosity1, rs.porosity, 1e-12, 0, "porosity after = rim of kept grains");
    }

    /* 6b. The alternative readings of the paper's definitions
     * (docs/outcomes.md), from the same grain states.  Each case gives the
     * two readings different answers, so that swapping them fails. */
    /* Lost with and without detached clusters: a stack of five; the top two
     * leave together, still touching each other, 30 um up; a grain at the
     * side is knocked off alone.  Transitive (default): 3 lost.  Literal
     * ("in contact with no other grain"): 1 lost, the cluster's 2 grains
     * displaced (they moved 30 um > 1 % of ~525 um). */
    stack(&s, 5);
    for (int i = 3; i < 5; i++) s.pos1[3 * i + 2] += 30e-6;
    add(&s, 30e-6, 0, sqrt((R_CH + RG) * (R_CH + RG) - 900e-12) - R_CH, RG, OUTCOME_PILE);
    s.pos1[3 * 5 + 2] += 10e-6;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK, "analyse the two-grain detached cluster");
    CHECK(rec.lost_pile == 3 && rec.displaced_pile == 0,
          "transitive reading: the cluster and the lone grain lost, 3 (got %ld, displaced %ld)",
          (long)rec.lost_pile, (long)rec.displaced_pile);
    CHECK(rec.lost_pile_isolated == 1 && rec.displaced_pile_cluster == 2,
          "literal reading: only the lone grain lost, the cluster displaced (got %ld lost, %ld "
          "displaced in clusters)", (long)rec.lost_pile_isolated,
          (long)rec.displaced_pile_cluster);
    /* The same cluster lifted by only 1 um (below 1 % of its distance to the
     * centre): lost (default) or neither lost nor displaced (literal). */
    stack(&s, 5);
    for (int i = 3; i < 5; i++) s.pos1[3 * i + 2] += 1e-6;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK && rec.lost_pile == 2 &&
              rec.lost_pile_isolated == 0 && rec.displaced_pile_cluster == 0,
          "cluster lifted 1 um: 2 lost (transitive), 0 lost and 0 displaced (literal); got %ld, "
          "%ld, %ld", (long)rec.lost_pile, (long)rec.lost_pile_isolated,
          (long)rec.displaced_pile_cluster);
    /* A detached pile grain that touches a detached projectile monomer is in
     * contact with a grain: not lost under the literal reading. */
    stack(&s, 3);
    add(&s, 0, 0, ztop, rp, OUTCOME_PROJECTILE);
    s.pos1[3 * 2 + 2] += 20e-6;
    s.pos1[3 * 3 + 2] += 20e-6;
    CHECK(analyse(&p, &s, fc2, &rec, cls) == ERR_OK && rec.lost_pile == 1 &&
              rec.lost_proj == 1 && rec.lost_pile_isolated == 0 &&
              rec.displaced_pile_cluster == 1,
          "pile grain leaving with a projectile monomer: lost 1 / 0 (got %ld, %ld)",
          (long)rec.lost_pile, (long)rec.lost_pile_isolated);
    /* Displaced by the length of the move and by the radial change: the top
     * grain of a stack rolls 90 degrees over the middle one (moves 14 um, its
     * distance to the centre falls 9.9 um: both readings); a grain on the
     * surface slides 10 um along it (distance to the centre unchanged:
     * displaced by the length only). */
    stack(&s, 3);
    s.pos1[6] = 2 * RG;
    s.pos1[8] = 3 * RG;
    {
        double x0 = -30e-6, x1 = -40e-6, rr = R_CH + RG;
        add(&s, x0, 0, sqrt(rr * rr - x0 * x0) - R_CH, RG, OUTCOME_PILE);
        s.pos1[9] = x1;
        s.pos1[11] = sqrt(rr * rr - x1 * x1) - R_CH;
    }
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK && rec.lost_pile == 0,
          "analyse the rolled and the sliding grain (nothing lost)");
    CHECK(rec.displaced_pile == 2 && rec.displaced_pile_radial == 1,
          "displaced by the length of the move 2, by the radial change 1 (got %ld, %ld)",
          (long)rec.displaced_pile, (long)rec.displaced_pile_radial);
    /* A lost grain is not displaced under either reading. */
    stack(&s, 3);
    s.pos1[8] += 50e-6;
    CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_OK && rec.displaced_pile_radial == 0 &&
              rec.displaced_pile == 0 && rec.lost_pile == 1,
          "a lost grain moving radially is displaced under neither reading");
    /* Rim height with and without the projectile's grains: a monomer of the
     * grains' size sticks on the untouched stack.  With it (default) the
     * height rises; without it the rim after is the rim before. */
    stack(&s, 3);
    add(&s, 0, 0, 6 * RG + RG, RG, OUTCOME_PROJECTILE);
    CHECK(analyse(&p, &s, fc2, &rec, cls) == ERR_OK && rec.lost_proj == 0,
          "analyse the stack with a stuck monomer on top");
    CHECK(rec.thickness1 > rec.thickness0 * 1.2,
          "with the projectile's grains the height rises (%.3g -> %.3g m)", rec.thickness0,
          rec.thickness1);
    CHECK_CLOSE(rec.thickness1_pile, rec.thickness0, 1e-12, 0,
                "without them the height after is the height before");
    CHECK_CLOSE(rec.porosity1_pile, rec.porosity0, 1e-12, 0,
                "without them the porosity after is the porosity before");
    CHECK(fabs(rec.porosity1 - rec.porosity1_pile) > 1e-3,
          "with them the porosity differs (%.4f vs %.4f)", rec.porosity1, rec.porosity1_pile);

    /* 7. Fate thresholds. */
    CHECK(outcome_fate(&p, 1000, 0, 100, 1, 0) == OUTCOME_FRAGMENTED, "fate: 10 %% lost fragments");
    CHECK(outcome_fate(&p, 1000, 0, 99, 1, 1) == OUTCOME_BOUNCED, "fate: 9.9 %% lost, proj gone: bounced");
    CHECK(outcome_fate(&p, 1000, 6, 5, 1, 0) == OUTCOME_RESTRUCTURED, "fate: 11 affected: restructured");
    CHECK(outcome_fate(&p, 1000, 5, 5, 1, 0) == OUTCOME_STUCK, "fate: 10 affected of 1000: stuck");
    CHECK(!strcmp(outcome_fate_name(2), "restructured") && !strcmp(outcome_fate_name(9), "unknown"),
          "fate names");

    /* 8. Union-find against brute-force BFS on random polydisperse scenes
     * (radii log-uniform 0.5-10 um in a 100 um box on the surface). */
    {
        gsl_rng *g = rng_stream(7, "test-outcome", 0, &(err_t){0});
        const size_t n = 600;
        double *pos = malloc(3 * n * sizeof *pos), *r = malloc(n * sizeof *r);
        unsigned char *a = malloc(n), *b = malloc(n);
        int agree = 1;
        size_t natt = 0;
        for (int trial = 0; trial < 4; trial++) {
            double tol = trial * 0.05;
            for (size_t i = 0; i < n; i++) {
                r[i] = 0.5e-6 * pow(20, gsl_rng_uniform(g));
                pos[3 * i] = (gsl_rng_uniform(g) - 0.5) * 100e-6;
                pos[3 * i + 1] = (gsl_rng_uniform(g) - 0.5) * 100e-6;
                pos[3 * i + 2] = gsl_rng_uniform(g) * 80e-6;
            }
            p.contact_tol = tol;
            err_t e = {0};
            int st = outcome_attached(&p, n, pos, r, R_CH, a, &e);
            bfs_attached(n, pos, r, tol, b);
            natt = 0;
            for (size_t i = 0; i < n; i++) {
                if (a[i] != b[i]) agree = 0;
                natt += a[i];
            }
            CHECK(st == ERR_OK && agree && natt > n / 10 && natt < n - n / 10,
                  "union-find = brute-force BFS (tol %.2f: %zu of %zu attached)", tol, natt, n);
        }
        free(pos);
        free(r);
        free(a);
        free(b);
        gsl_rng_free(g);
        p.contact_tol = 0.01;
    }

    /* 9. A stored collision file (schema dustrim-collision): loading it and
     * analysing gives the same record as the scene in memory. */
    {
        stack(&s, 3);
        add(&s, 0, 0, 6 * RG + 1e-6, 1e-6, OUTCOME_PROJECTILE);
        add(&s, 30e-6, 0, sqrt((R_CH + RG) * (R_CH + RG) - 900e-12) - R_CH, RG, OUTCOME_PILE);
        s.pos1[3 * 4 + 2] += 10e-6;
        record_t direct, loaded;
        analyse(&p, &s, fc2, &direct, NULL);
        char path[] = "/tmp/dustrim-test-outcome-XXXXXX";
        int fd = mkstemp(path);
        close(fd);
        err_t e = {0};
        h5io_prov prov = {"test_outcome", "0123456789abcdef", NULL, 0, NULL};
        h5io_file f;
        size_t d1[1] = {s.n}, d2[2] = {s.n, 3};
        int st = h5io_create(&f, path, OUTCOME_COLLISION_SCHEMA, OUTCOME_COLLISION_VERSION, &prov, &e);
        if (!st) st = h5io_group(&f, "/grains", "grains", &e);
        if (!st) st = h5io_group(&f, "/final", "final state", &e);
        if (!st) st = h5io_group(&f, "/frames", "frames", &e);
        if (!st) st = h5io_group(&f, "/frames/first_contact", "first contact", &e);
        if (!st) st = h5io_write(&f, "/grains/radius", H5IO_F64, 1, d1, s.r, "m", "radius", &e);
        if (!st) st = h5io_write(&f, "/grains/mass", H5IO_F64, 1, d1, s.m, "kg", "mass", &e);
        if (!st) st = h5io_write(&f, "/grains/origin", H5IO_U8, 1, d1, s.origin, "1", "origin", &e);
        if (!st) st = h5io_write(&f, "/frames/first_contact/position", H5IO_F64, 2, d2, s.pos0, "m", "p", &e);
        if (!st) st = h5io_write(&f, "/final/position", H5IO_F64, 2, d2, s.pos1, "m", "p", &e);
        if (!st) st = h5io_attr_f64(&f, "/", "chondrule_radius", R_CH, &e);
        if (!st) st = h5io_attr_f64(&f, "/", "pile_radius", R_PILE, &e);
        if (!st) st = h5io_attr_f64(&f, "/", "first_contact_x", fc2[0], &e);
        if (!st) st = h5io_attr_f64(&f, "/", "first_contact_y", fc2[1], &e);
        if (!st) st = h5io_attr_f64(&f, "/", "first_contact_z", fc2[2], &e);
        if (!st) st = h5io_commit(&f, &e);
        CHECK(st == ERR_OK, "write a collision file (%s)", e.msg);
        outcome_loaded L;
        st = outcome_load_collision(path, &L, &e);
        CHECK(st == ERR_OK && L.scene.n == s.n && L.reference_is_first_contact,
              "load the collision file (%s)", e.msg);
        memset(&loaded, 0, sizeof loaded);
        if (st == ERR_OK) st = outcome_analyse(&p, &L.scene, &loaded, NULL, &e);
        CHECK(st == ERR_OK && loaded.lost_pile == 1 && loaded.lost_pile == direct.lost_pile &&
                  loaded.displaced_pile == direct.displaced_pile &&
                  loaded.lost_proj == direct.lost_proj && loaded.range_lost == direct.range_lost &&
                  loaded.thickness1 == direct.thickness1 && loaded.porosity1 == direct.porosity1 &&
                  loaded.dmass == direct.dmass,
              "analysis from the file equals the analysis in memory");
        outcome_loaded_free(&L);
        err_clear(&e);
        CHECK(outcome_load_collision("/nonexistent/collision.h5", &L, &e) == ERR_INPUT,
              "missing collision file refused (%s)", e.msg);
        unlink(path);
    }

    /* 10. Bad input. */
    {
        stack(&s, 2);
        s.r[1] = 0;
        CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_INPUT, "zero radius refused");
        stack(&s, 2);
        s.pos1[5] = NAN;
        CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_INPUT, "NaN position refused");
        stack(&s, 2);
        s.origin[1] = 7;
        CHECK(analyse(&p, &s, fc, &rec, cls) == ERR_INPUT, "bad origin code refused");
    }
    CHECK_DONE();
}
