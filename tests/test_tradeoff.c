/* tradeoff: list and setting parsing, config validation, the deterministic
 * choice of piles and projectiles, the case grid's speeds and weights, the
 * normalised outcomes, summaries against a reference (known answers), the
 * Pareto front, and one real run that must equal the campaign's analysis of
 * the same collision (same frame convention). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "scenes.h"
#include "tradeoff.h"

/* A cleared error for a call expected to fail (the first failure wins). */
#define FRESH (e = (err_t){0}, &e)

/* A pile library: pile k has k+1 grains on the surface and the given
 * porosity and thickness (the measured numbers are set, not measured). */
static void make_piles(piles_t *pl, const double *por, const double *thick, size_t np)
{
    err_t e = {0};
    piles_init(pl);
    pl->chondrule_radius = R_CH;
    pl->pile_radius = 50e-6;
    pl->density = RHO;
    strcpy(pl->method_codes, "0 test");
    for (size_t k = 0; k < np; k++) {
        double pos[3 * 8], rad[8], mass[8];
        size_t n = k + 1;
        for (size_t i = 0; i < n; i++) {
            double r = 1e-6;
            pos[3 * i] = 2.0 * r * (double)i;
            pos[3 * i + 1] = 0;
            pos[3 * i + 2] = sqrt((R_CH + r) * (R_CH + r) - pos[3 * i] * pos[3 * i]) - R_CH;
            rad[i] = r;
            mass[i] = RHO * 4.0 / 3.0 * M_PI * r * r * r;
        }
        piles_append(pl, pos, rad, mass, n, 0, (int64_t)k, por[k], thick[k], 1e-15, &e);
    }
}

static void make_projectiles(projectiles_t *p)
{
    err_t e = {0};
    scene_projectiles(p); /* 0, 1 */
    double r = 0.5e-6, m = RHO * 4.0 / 3.0 * M_PI * r * r * r;
    double r2 = 2 * r, big[3] = {0, 0, 0};
    projectiles_append(p, big, &r2, 1, PROJ_MONOMER, 3, 8 * m, r2, r2 * sqrt(0.6), &e); /* 2 */
}

/* One layer of touching grains on the chondrule cap (as tests/test_campaign.c). */

static record_t rec_with(long count, long disp, long lost, double t0, double t1, double p0,
                         double p1, double m0, double dm, double cpu, double ps)
{
    record_t r;
    memset(&r, 0, sizeof r);
    r.pile_count = count;
    r.displaced_pile = disp;
    r.lost_pile = lost;
    r.thickness0 = t0;
    r.thickness1 = t1;
    r.porosity0 = p0;
    r.porosity1 = p1;
    r.mass0 = m0;
    r.dmass = dm;
    r.cpu_s = cpu;
    r.particle_steps = ps;
    return r;
}

int main(void)
{
    err_t e = {0};
    double v[TRADEOFF_MAX_LIST];
    size_t n;

    /* Lists. */
    CHECK(tradeoff_parse_list("x", " 1 2.5e-3  7 ", v, TRADEOFF_MAX_LIST, &n, &e) == ERR_OK &&
              n == 3 && v[1] == 2.5e-3, "a list of three numbers");
    CHECK(tradeoff_parse_list("x", "none", v, TRADEOFF_MAX_LIST, &n, &e) == ERR_OK && n == 0,
          "none is the empty list");
    CHECK(tradeoff_parse_list("x", "1 two", v, TRADEOFF_MAX_LIST, &n, FRESH) == ERR_INPUT &&
              strstr(e.msg, "not a list of numbers"), "a word in a list is refused (%s)", e.msg);
    CHECK(tradeoff_parse_list("x", "1 2 3", v, 2, &n, FRESH) == ERR_INPUT, "too many numbers");

    /* Settings. */
    tradeoff_setting s;
    CHECK(tradeoff_parse_setting(" dt2 : model.dt_factor=0.04  neigh.skin_factor=0.5", &s, &e) ==
              ERR_OK && !strcmp(s.name, "dt2") && s.sets.nsets == 2 &&
              !strcmp(s.sets.sets[1], "neigh.skin_factor=0.5"), "a named setting with two sets");
    CHECK(tradeoff_parse_setting("noname model.dt=1", &s, FRESH) == ERR_INPUT, "no colon: refused");
    CHECK(tradeoff_parse_setting("a b: model.dt=1", &s, FRESH) == ERR_INPUT &&
              strstr(e.msg, "letters, digits"), "a space in a name: refused (%s)", e.msg);
    CHECK(tradeoff_parse_setting("x: model.dt", &s, FRESH) == ERR_INPUT &&
              strstr(e.msg, "not a key=value"), "a token without '=': refused (%s)", e.msg);
    CHECK(tradeoff_parse_sets("r", "none", &s, &e) == ERR_OK && s.sets.nsets == 0,
          "none is the empty --set list");

    /* Config validation. */
    tradeoff_params T;
    CHECK(tradeoff_load(NULL, NULL, &T, &e) == ERR_OK, "defaults load (%s)", e.msg);
    CHECK_CLOSE(T.angle, 15 * M_PI / 180, 1e-15, 0, "angle converted to rad");
    const char *bad[][2] = {
        {"porosity_q=0 1.5", "outside [0, 1]"},
        {"ke_edges=1e-10 1e-12", "increasing"},
        {"ke_edges=1e-10", "at least two edges"},
        {"s1=default: model.dt=1e-12", "reserved"},
        {"high_aggregate_q=0.5 1.2", "select.high_aggregate_q: 1.2 is outside [0, 1]"},
        {"high_speeds=20 -5", "select.high_speeds: -5 is not a positive speed"},
        {"high_speeds=20 fast", "select.high_speeds"},
        {"high_settings=nosuch", "select.high_settings: 'nosuch' is no setting"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        cli_sets cs = {{bad[k][0]}, 1};
        CHECK(tradeoff_load(NULL, &cs, &T, FRESH) == ERR_INPUT && strstr(e.msg, bad[k][1]),
              "%s refused (%s)", bad[k][0], e.msg);
    }
    cli_sets dup = {{"s1=x: a=1", "s3=x: b=2"}, 2};
    CHECK(tradeoff_load(NULL, &dup, &T, FRESH) == ERR_INPUT && strstr(e.msg, "already used"),
          "a duplicate setting name is refused (%s)", e.msg);
    cli_sets noh = {{"high_aggregate_q=1", "high_speeds=none"}, 2};
    CHECK(tradeoff_load(NULL, &noh, &T, FRESH) == ERR_INPUT &&
              strstr(e.msg, "select.high_speeds: empty list"),
          "a high-KE part without speeds is refused (%s)", e.msg);
    cli_sets hs = {{"s2=fast: model.dt_factor=0.04", "s5=adapt: model.dt_adapt=true",
                    "high_settings=adapt default"}, 3};
    CHECK(tradeoff_load(NULL, &hs, &T, &e) == ERR_OK && tradeoff_high_runs(&T, "adapt") &&
              !tradeoff_high_runs(&T, "fast") && tradeoff_high_runs(&T, "reference") &&
              tradeoff_high_runs(&T, "default"),
          "high_settings: the listed setting, the reference and the default run there (%s)", e.msg);
    cli_sets hn = {{"s2=fast: model.dt_factor=0.04", "high_settings=none"}, 2};
    CHECK(tradeoff_load(NULL, &hn, &T, &e) == ERR_OK && !tradeoff_high_runs(&T, "fast") &&
              tradeoff_high_runs(&T, "default"), "high_settings = none: reference and default only");
    CHECK(tradeoff_load(NULL, NULL, &T, &e) == ERR_OK && tradeoff_high_runs(&T, "anything"),
          "high_settings defaults to all");
    cli_sets both = {{"monomer_q=none", "aggregate_q=none"}, 2};
    CHECK(tradeoff_load(NULL, &both, &T, FRESH) == ERR_INPUT && strstr(e.msg, "both empty"),
          "no projectile at all is refused (%s)", e.msg);

    /* Pile choice in rank space: porosities and thicknesses with known ranks. */
    double por[4] = {0.9, 0.6, 0.8, 0.7}, th[4] = {1e-5, 9e-5, 3e-5, 5e-5};
    piles_t pl;
    make_piles(&pl, por, th, 4);
    CHECK(tradeoff_pick_pile(&pl, 1, 0, 1000) == 0, "most porous, thinnest: pile 0");
    CHECK(tradeoff_pick_pile(&pl, 0, 1, 1000) == 1, "most compact, thickest: pile 1");
    CHECK(tradeoff_pick_pile(&pl, 1, 1, 1000) == 2, "porous and thick: pile 2 (nearest in ranks, ties to the lower index)");
    CHECK(tradeoff_pick_pile(&pl, 1, 1, 2) == 0, "at most 2 grains: only piles 0, 1; ranks among them");
    CHECK(tradeoff_pick_pile(&pl, 0, 1, 0) == -1, "no candidate: -1");
    projectiles_t pr;
    make_projectiles(&pr);
    CHECK(tradeoff_pick_projectile(&pr, 1, 0) == 0 && tradeoff_pick_projectile(&pr, 1, 1) == 2,
          "monomer mass quantiles 0 and 1: projectiles 0 and 2");
    CHECK(tradeoff_pick_projectile(&pr, 0, 0.5) == 1, "the only aggregate");

    /* The grid: 2 piles x (2 monomers + 1 aggregate) x 2 speeds. */
    cli_sets gs = {{"porosity_q=0 1", "thickness_q=1", "monomer_q=0 1", "aggregate_q=0.5",
                    "speeds=2", "ke_edges=1e-30 1e-17 1e-3"}, 6};
    CHECK(tradeoff_load(NULL, &gs, &T, &e) == ERR_OK, "grid config (%s)", e.msg);
    campaign_params C;
    cli_sets cc = {{"speed_min=0.01", "speed_max=100", "monomer_fraction=0.25"}, 3};
    campaign_load(NULL, &cc, &C, &e);
    tradeoff_case *cases = NULL;
    size_t nc = 0;
    CHECK(tradeoff_cases(&T, &C, &pl, &pr, &cases, &nc, &e) == ERR_OK && nc == 12,
          "12 cases: 2 piles x 3 projectiles x 2 speeds (%s)", e.msg);
    double wsum = 0, wmono = 0;
    int speeds_ok = 1, bins_ok = 1;
    for (size_t i = 0; i < nc; i++) {
        wsum += cases[i].weight;
        wmono += cases[i].aggregate ? 0 : cases[i].weight;
        /* Midpoints of 2 equal log intervals of [0.01, 100]: 0.1 and 10 m/s. */
        double want = (i % 2) ? 10.0 : 0.1;
        speeds_ok &= fabs(cases[i].speed - want) < 1e-12 * want;
        long bin = cases[i].ke < 1e-17 ? 0 : 1;
        bins_ok &= cases[i].bin == bin;
    }
    CHECK_CLOSE(wsum, 1, 1e-12, 0, "weights sum to 1");
    CHECK_CLOSE(wmono, 0.25, 1e-12, 0, "monomers carry monomer_fraction of the weight");
    CHECK(speeds_ok, "speeds 0.1 and 10 m/s (log midpoints)");
    CHECK(bins_ok, "KE bins assigned by the edges");
    CHECK(cases[0].seed != cases[1].seed && cases[0].seed < (1ULL << 62), "distinct 62-bit seeds");

    /* The high-KE part: the largest aggregate (the library's only one,
     * 8 m at quantile 1) at 20 and 100 m/s into the same 2 piles, under its
     * own cap; appended after the 12 cases of the grid, whose seeds and
     * weights do not change. */
    tradeoff_case *hc = NULL;
    size_t nhc = 0;
    cli_sets hg = {{"porosity_q=0 1", "thickness_q=1", "monomer_q=0 1", "aggregate_q=0.5",
                    "speeds=2", "ke_edges=1e-30 1e-17 1e-3", "high_aggregate_q=1",
                    "high_speeds=20 100", "high_max_pile_grains=3"}, 9};
    CHECK(tradeoff_load(NULL, &hg, &T, &e) == ERR_OK, "high-KE config (%s)", e.msg);
    CHECK(tradeoff_cases(&T, &C, &pl, &pr, &hc, &nhc, &e) == ERR_OK && nhc == 16,
          "12 + 4 cases: 2 piles x 1 aggregate x 2 speeds (%s)", e.msg);
    int low_same = 1, high_ok = 1;
    for (size_t i = 0; i < 12; i++)
        low_same &= hc[i].seed == cases[i].seed && hc[i].weight == cases[i].weight &&
                    !hc[i].high && hc[i].pile == cases[i].pile;
    CHECK(low_same, "the low part is unchanged by the high-KE part (seeds, weights, piles)");
    /* Piles of at most 3 grains: 0 (porosity 0.9), 1 (0.6), 2 (0.8); with
     * thickness quantile 1: compact 1 (thickest, 9e-5), porous 2 (3e-5
     * beats 1e-5 at porosity rank 1 of 2: pile 0 is porosity rank 2). */
    double m1 = pr.mass[1];
    /* The share of aggregate impacts at 20-100 m/s of a log-uniform
     * 0.01-100 m/s: log(5)/log(1e4), times 1 - monomer_fraction (0.75),
     * split over 4 cases. */
    double wh = 0.75 * log(5.0) / log(1e4) / 4;
    for (size_t i = 12; i < 16; i++) {
        double vv = (i % 2) ? 100 : 20;
        high_ok &= hc[i].high && hc[i].aggregate && hc[i].projectile == 1 &&
                   hc[i].speed == vv && fabs(hc[i].ke - 0.5 * m1 * vv * vv) < 1e-12 * hc[i].ke &&
                   fabs(hc[i].weight - wh) < 1e-15 && hc[i].bin == 1 && hc[i].seed != hc[i - 1].seed;
    }
    CHECK(high_ok, "high-KE cases: the aggregate at 20 and 100 m/s, KE = m v^2/2, weight %g, "
          "top bin", wh);
    CHECK(hc[12].pile != hc[14].pile && hc[12].pile == cases[0].pile,
          "high-KE piles: compact and porous, picked as in the grid");
    tradeoff_case *hc2 = NULL;
    size_t nhc2 = 0;
    CHECK(tradeoff_cases(&T, &C, &pl, &pr, &hc2, &nhc2, &e) == ERR_OK && nhc2 == nhc &&
              memcmp(hc, hc2, nhc * sizeof *hc) == 0, "the selection is deterministic");
    free(hc2);
    /* Replicates: the 16 cases three times; the first 16 keep their seeds
     * and inputs (so their cached runs stay valid) with a third of their
     * weights, each copy has the original's inputs and a seed of its own. */
    cli_sets hr = {{"porosity_q=0 1", "thickness_q=1", "monomer_q=0 1", "aggregate_q=0.5",
                    "speeds=2", "ke_edges=1e-30 1e-17 1e-3", "high_aggregate_q=1",
                    "high_speeds=20 100", "high_max_pile_grains=3", "replicates=3"}, 10};
    CHECK(tradeoff_load(NULL, &hr, &T, &e) == ERR_OK, "replicates config (%s)", e.msg);
    CHECK(tradeoff_cases(&T, &C, &pl, &pr, &hc2, &nhc2, &e) == ERR_OK && nhc2 == 48,
          "3 replicates of 16 cases: 48 (%zu)", nhc2);
    int rep_ok = 1;
    double wrep = 0, wsum1 = 0;
    for (size_t i = 0; i < 48; i++) {
        const tradeoff_case *o = &hc[i % 16];
        rep_ok &= hc2[i].pile == o->pile && hc2[i].projectile == o->projectile &&
                  hc2[i].speed == o->speed && hc2[i].bin == o->bin && hc2[i].high == o->high &&
                  fabs(hc2[i].weight - o->weight / 3) < 1e-15 * o->weight;
        rep_ok &= i < 16 ? hc2[i].seed == o->seed : hc2[i].seed != o->seed;
        for (size_t j = 0; j < i; j++) rep_ok &= hc2[j].seed != hc2[i].seed;
        wrep += hc2[i].weight;
    }
    for (size_t i = 0; i < 16; i++) wsum1 += hc[i].weight;
    CHECK(rep_ok && fabs(wrep - wsum1) < 1e-12, "replicates: the originals' seeds, new seeds for "
          "the copies, a third of the weight each (weights sum %g, %g without)", wrep, wsum1);
    free(hc2);
    cli_sets hr0 = {{"replicates=0"}, 1};
    CHECK(tradeoff_load(NULL, &hr0, &T, FRESH) == ERR_INPUT && strstr(e.msg, "select.replicates"),
          "replicates = 0 is refused (%s)", e.msg);
    cli_sets hcap = {{"high_aggregate_q=1", "high_max_pile_grains=0"}, 2};
    CHECK(tradeoff_load(NULL, &hcap, &T, FRESH) == ERR_INPUT &&
              strstr(e.msg, "select.high_max_pile_grains"), "a cap of 0 is refused (%s)", e.msg);
    /* Past the key's range check: the library's piles all exceed the cap. */
    cli_sets hq = {{"high_aggregate_q=1"}, 1};
    CHECK(tradeoff_load(NULL, &hq, &T, &e) == ERR_OK, "high_aggregate_q alone (%s)", e.msg);
    T.high_max_pile_grains = 0;
    CHECK(tradeoff_cases(&T, &C, &pl, &pr, &hc2, &nhc2, FRESH) == ERR_INPUT &&
              strstr(e.msg, "select.high_max_pile_grains"), "no pile under the high-KE cap: the "
          "error names the key (%s)", e.msg);
    cli_sets hfast = {{"high_aggregate_q=1", "high_speeds=20 300"}, 2};
    tradeoff_load(NULL, &hfast, &T, &e);
    CHECK(tradeoff_cases(&T, &C, &pl, &pr, &hc2, &nhc2, FRESH) == ERR_INPUT &&
              strstr(e.msg, "select.high_speeds: 300 m/s is outside"),
          "a high-KE speed outside the campaign's range is refused (%s)", e.msg);

    /* Per-stratum errors and the not-run mark, known answers: 3 cases in
     * two bins; case 2 (bin 1) is a high-KE case the setting does not run. */
    tradeoff_case c3[3] = {{0, 0, 0, 1, 0, 1e-16, 0.5, 0, 1, 0}, {0, 0, 0, 1, 0, 1e-16, 0.5, 1, 2, 0},
                           {0, 0, 1, 50, 0, 1e-9, 0.25, 1, 3, 1}};
    record_t r3[3] = {rec_with(100, 20, 0, 1, 1, 0.9, 0.9, 1, 0, 4, 400),
                      rec_with(100, 40, 10, 1, 1, 0.9, 0.9, 1, 0, 4, 400),
                      rec_with(100, 80, 50, 1, 1, 0.9, 0.9, 1, 0, 100, 1e4)};
    record_t s3[3] = {rec_with(100, 21, 0, 1, 1, 0.9, 0.9, 1, 0, 1, 100),
                      rec_with(100, 40, 12, 1, 1, 0.9, 0.9, 1, 0, 1, 100),
                      rec_with(100, 0, 0, 1, 1, 0.9, 0.9, 1, 0, 1, 1)};
    double be3[2 * TRADEOFF_NQ], st3[2];
    tradeoff_summary u3;
    tradeoff_summarise(c3, r3, s3, 3, 2, 0.01, &u3, be3);
    tradeoff_strata(be3, 2, st3);
    /* bin 0: displaced 0.2 -> 0.21 (5 %); bin 1: weights 0.5 and 0.25, lost
     * (0.5 x 0.1 + 0.25 x 0.5) / 0.75 = 0.2333 -> (0.5 x 0.12) / 0.75 = 0.08. */
    CHECK_CLOSE(st3[0], 0.05, 1e-9, 0, "stratum 0: 0.01 / 0.2");
    CHECK_CLOSE(st3[1], fabs(0.08 - 0.7 / 3) / (0.7 / 3), 1e-9, 0,
                "stratum 1: the lost fraction, weighted");
    s3[2].status = TRADEOFF_NOT_RUN;
    tradeoff_summarise(c3, r3, s3, 3, 2, 0.01, &u3, be3);
    tradeoff_strata(be3, 2, st3);
    CHECK_CLOSE(st3[1], 0.2, 1e-9, 0, "a case not run leaves the reference too: lost 0.1 -> 0.12");
    CHECK_CLOSE(u3.speedup_ps, 4, 1e-9, 0, "speedup over the cases run: 400 / 100");
    CHECK(u3.failures == 0, "a case not run is no failure");
    double se3[2 * TRADEOFF_NQ] = {0};
    CHECK_CLOSE(tradeoff_goal_ratio(c3, r3, s3, 3, 2, 0.02, 0.01, se3), 0.02 / (0.02 * 0.1), 1e-9,
                0, "goal ratio over the cases run: 0.02 / (0.02 x 0.1)");
    s3[2].status = 0;
    s3[0].status = 4;
    tradeoff_summarise(c3, r3, s3, 3, 2, 0.01, &u3, be3);
    tradeoff_strata(be3, 2, st3);
    CHECK(isnan(st3[0]) && isfinite(st3[1]), "a failure in stratum 0 makes it NaN, not stratum 1");
    s3[0].status = 0;
    /* The reference run of case 2 failed: case 2 is left out of the
     * comparison (counted), whatever the setting did there. */
    r3[2].status = 4;
    s3[2].status = 4;
    tradeoff_summarise(c3, r3, s3, 3, 2, 0.01, &u3, be3);
    tradeoff_strata(be3, 2, st3);
    CHECK(u3.failures == 0 && u3.ref_failed == 1 && fabs(st3[1] - 0.2) < 1e-9 &&
              fabs(u3.speedup_ps - 4) < 1e-9,
          "a failed reference run: the case is left out and counted (stratum 1: %g)", st3[1]);
    tradeoff_summarise(c3, r3, r3, 3, 2, 0.01, &u3, be3);
    CHECK(u3.failures == 0 && u3.ref_failed == 1 && u3.max_bin_error == 0,
          "the reference against itself: no failure, error 0, one case left out");
    double se3b[2 * TRADEOFF_NQ];
    tradeoff_bin_se(c3, r3, 3, 2, 100, se3b);
    CHECK(isfinite(se3b[TRADEOFF_NQ + 1]), "the statistical error leaves the failed reference run out");
    double bv3[2 * TRADEOFF_NQ];
    tradeoff_bins_compared(c3, r3, s3, 3, 2, bv3);
    CHECK_CLOSE(bv3[TRADEOFF_NQ + 1], 0.12, 1e-12, 0,
                "bin means over the cases compared: the failed reference's case left out");
    r3[2].status = s3[2].status = 0;
    c3[0].bin = c3[1].bin = 1;
    tradeoff_summarise(c3, r3, s3, 3, 2, 0.01, &u3, be3);
    tradeoff_strata(be3, 2, st3);
    CHECK(isnan(st3[0]) && isfinite(st3[1]), "a stratum with no case: NaN");
    free(hc);

    /* The goal and its resolution per stratum, known answers: 3 cases in
     * bin 1 (weights 1/4, 1/4, 1/2), the reference's displaced fraction 0.2
     * in each, the setting's 0.24, 0.20, 0.22 (every other outcome equal).
     * Mean difference 0.02 against a tolerance of 0.02 x 0.2: ratio 5; the
     * differences' deviations 0.02, -0.02, 0: sigma_d^2 = 3/2 (2 x 1/16 x
     * 4e-4) = 7.5e-5, noise 0.02 / (2 sigma_d) = 1.1547 (resolved). */
    {
        tradeoff_case g[3] = {{0, 0, 0, 1, 0, 1e-12, 0.25, 1, 1, 0},
                              {0, 0, 0, 1, 0, 1e-12, 0.25, 1, 2, 0},
                              {0, 0, 0, 1, 0, 1e-12, 0.5, 1, 3, 0}};
        record_t gr[3], gx[3];
        const long disp[3] = {24, 20, 22};
        for (int i = 0; i < 3; i++) {
            gr[i] = rec_with(100, 20, 0, 1, 1, 0.9, 0.9, 1, 0, 4, 400);
            gx[i] = rec_with(100, disp[i], 0, 1, 1, 0.9, 0.9, 1, 0, 1, 100);
        }
        double se[2 * TRADEOFF_NQ] = {0}, ratio[2], noise[2];
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(isnan(ratio[0]) && isnan(noise[0]), "stratum goal: a stratum with no case is NaN");
        CHECK_CLOSE(ratio[1], 5.0, 1e-9, 0, "stratum goal: 0.02 / (0.02 x 0.2)");
        CHECK_CLOSE(noise[1], 0.02 / (2.0 * sqrt(7.5e-5)), 1e-9, 0,
                    "stratum noise: the weighted paired standard error");
        CHECK_CLOSE(tradeoff_goal_ratio(g, gr, gx, 3, 2, 0.02, 0.01, se), ratio[1], 1e-12, 0,
                    "the largest stratum goal is the goal ratio");
        long ncmp[2];
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, ncmp);
        CHECK(ncmp[0] == 0 && ncmp[1] == 3, "stratum goal: cases compared per stratum (%ld, %ld)",
              ncmp[0], ncmp[1]);
        CHECK_CLOSE(tradeoff_goal_of_strata(ratio, ncmp, 2), ratio[1], 0, 0,
                    "goal of the strata: the empty stratum's NaN skipped");
        const long nc_full[2] = {1, 3}, nc_none[2] = {0, 0};
        CHECK(isnan(tradeoff_goal_of_strata(ratio, nc_full, 2)),
              "goal of the strata: a NaN stratum with a case kept");
        CHECK(tradeoff_goal_of_strata(ratio, nc_none, 2) == 0.0,
              "goal of the strata: no stratum with a case gives 0");
        se[TRADEOFF_NQ + 0] = 0.01; /* the campaign's error, wider than 2 % */
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK_CLOSE(ratio[1], 2.0, 1e-9, 0, "stratum goal: within the campaign's error 0.01");
        se[TRADEOFF_NQ + 0] = 0;
        for (int i = 0; i < 3; i++) gx[i].displaced_pile = 22;
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(ratio[1] > 4.99 && isinf(noise[1]), "a difference without spread is resolved (%g)",
              noise[1]);
        gx[0].displaced_pile = 20 + 6, gx[1].displaced_pile = 20, gx[2].displaced_pile = 20;
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        /* one case alone differs: d = 0.06, 0, 0 -> mean 0.015; deviations
         * 0.045, -0.015, -0.015: sigma_d^2 = 3/2 (0.045^2 + 0.015^2 +
         * 4 x 0.015^2) / 16 = 2.953125e-4 -> noise 0.4364 (not resolved) */
        CHECK_CLOSE(noise[1], 0.015 / (2.0 * sqrt(2.953125e-4)), 1e-9, 0,
                    "one outlier (equal weights would give 1/2): not resolved");
        CHECK_CLOSE(ratio[1], 3.75, 1e-9, 0, "one outlier: ratio 0.015 / 0.004");
        /* the same miss, and a tiny steady difference of the lost fraction
         * (0.1 -> 0.1001 everywhere: within the goal, no spread): the noise
         * is that of the outcome that misses, not the steady one's INFINITY */
        for (int i = 0; i < 3; i++) {
            gr[i].pile_count = gx[i].pile_count = 100000;
            gr[i].displaced_pile = 20000, gr[i].lost_pile = 10000;
            gx[i].displaced_pile = i == 0 ? 26000 : 20000, gx[i].lost_pile = 10010;
        }
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK_CLOSE(noise[1], 0.015 / (2.0 * sqrt(2.953125e-4)), 1e-9, 0,
                    "the noise of the outcome that misses, not of one within the goal");
        /* one case carrying almost all the weight: less than two cases' worth
         * (Kish 1 / sum w^2 = 1.23), no noise */
        tradeoff_case gk[3] = {g[0], g[1], g[2]};
        gk[0].weight = 0.9, gk[1].weight = gk[2].weight = 0.05;
        tradeoff_stratum_goal(gk, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(ratio[1] > 1 && isnan(noise[1]), "one case with 90 %% of the weight: no noise (%g)",
              noise[1]);
        for (int i = 0; i < 3; i++) {
            gr[i] = rec_with(100, 20, 0, 1, 1, 0.9, 0.9, 1, 0, 4, 400);
            gx[i] = rec_with(100, 20, 0, 1, 1, 0.9, 0.9, 1, 0, 1, 100);
        }
        gx[0].displaced_pile = 26;
        tradeoff_stratum_goal(g, gr, gr, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(ratio[1] == 0 && noise[1] == 0, "the reference against itself: 0 and 0");
        gx[2].status = 4;
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(isnan(ratio[1]) && isnan(noise[1]), "a failed run makes the stratum NaN");
        gx[2].status = TRADEOFF_NOT_RUN;
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(isfinite(ratio[1]) && isfinite(noise[1]), "a case not run is left out");
        gx[1].status = TRADEOFF_NOT_RUN;
        tradeoff_stratum_goal(g, gr, gx, 3, 2, 0.02, 0.01, se, ratio, noise, NULL);
        CHECK(isfinite(ratio[1]) && isnan(noise[1]), "one case: a ratio, no noise");
    }

    /* Normalised outcomes. */
    record_t a = rec_with(100, 10, 5, 2e-5, 1.5e-5, 0.9, 0.8, 1e-12, 2e-13, 1, 100);
    double q[TRADEOFF_NQ];
    tradeoff_q(&a, q);
    CHECK(q[0] == 0.1 && q[1] == 0.05 && fabs(q[2] + 0.25) < 1e-12 && fabs(q[3] + 0.1) < 1e-12 &&
              fabs(q[4] - 0.2) < 1e-12, "q: fractions, relative dthickness, dporosity, dmass/mass0");
    record_t f = a;
    f.status = 3;
    tradeoff_q(&f, q);
    CHECK(isnan(q[0]) && isnan(q[4]), "a failed run has NaN outcomes");

    /* Summary: two cases in one bin, equal weights. */
    tradeoff_case c2[2] = {{0, 0, 0, 1, 0, 1e-16, 0.5, 0, 1, 0}, {0, 0, 0, 1, 0, 1e-16, 0.5, 0, 2, 0}};
    record_t ref[2] = {rec_with(100, 10, 0, 1, 1, 0.9, 0.9, 1, 0, 4, 400),
                       rec_with(100, 30, 0, 1, 1, 0.9, 0.9, 1, 0, 8, 800)};
    record_t set[2] = {rec_with(100, 11, 0, 1, 1, 0.9, 0.9, 1, 0, 1, 100),
                       rec_with(100, 30, 0, 1, 1, 0.9, 0.9, 1, 0, 2, 100)};
    tradeoff_summary u;
    double be[TRADEOFF_NQ];
    tradeoff_summarise(c2, ref, set, 2, 1, 0.01, &u, be);
    CHECK_CLOSE(u.speedup_cpu, 4, 1e-12, 0, "CPU speedup = weighted mean ratio 6/1.5");
    CHECK_CLOSE(u.speedup_ps, 6, 1e-12, 0, "particle-step speedup 600/100");
    CHECK_CLOSE(u.mean_abs[0], 0.005, 1e-9, 0, "mean |d displaced| = 0.01/2");
    CHECK_CLOSE(u.max_abs[0], 0.01, 1e-9, 0, "max |d displaced| = 0.01");
    /* Bin mean 0.2 -> 0.205: relative error 0.025; zero-valued lost: 0 / floor. */
    CHECK_CLOSE(be[0], 0.025, 1e-9, 0, "bin error of displaced: 0.005 / 0.2");
    CHECK_CLOSE(u.max_bin_error, 0.025, 1e-9, 0, "largest bin error");
    CHECK(u.failures == 0, "no failures");
    /* Statistical error: weighted SD 0.1 of (0.1, 0.3), campaign of 100 in the
     * bin -> 0.01; the 0.005 deviation is half of max(0.02 x 0.2, 0.01). */
    double se[TRADEOFF_NQ];
    tradeoff_bin_se(c2, ref, 2, 1, 100, se);
    CHECK_CLOSE(se[0], 0.01, 1e-9, 0, "campaign standard error of the displaced bin mean");
    CHECK(se[1] == 0, "no spread, no statistical error");
    CHECK_CLOSE(tradeoff_goal_ratio(c2, ref, set, 2, 1, 0.02, 0.01, se), 0.5, 1e-9, 0,
                "goal ratio: deviation / max(goal x mean, standard error)");
    double se0[TRADEOFF_NQ] = {0};
    CHECK_CLOSE(tradeoff_goal_ratio(c2, ref, set, 2, 1, 0.02, 0.01, se0), 1.25, 1e-9, 0,
                "goal ratio without statistical error: 0.005 / 0.004");
    set[1].status = 4;
    tradeoff_summarise(c2, ref, set, 2, 1, 0.01, &u, be);
    CHECK(u.failures == 1 && isnan(u.max_bin_error), "a failed run: counted, error NaN");
    /* Two bins, the failure in the first: a later finite bin must not hide it. */
    c2[1].bin = 0;
    c2[0].bin = 1;
    tradeoff_summarise(c2, ref, set, 2, 2, 0.01, &u, NULL);
    CHECK(isnan(u.max_bin_error) && isnan(u.max_abs[0]), "a failure in one bin of two: still NaN");
    double se2[2 * TRADEOFF_NQ] = {0};
    CHECK(isnan(tradeoff_goal_ratio(c2, ref, set, 2, 2, 0.02, 0.01, se2)),
          "goal ratio with a failure in one bin of two: NaN");

    /* Pareto: (cost, err) = (1,0) (0.5,0.1) (0.6,0.2) (0.2,0.5) (0.3,NaN). */
    double cost[5] = {1, 0.5, 0.6, 0.2, 0.3}, err[5] = {0, 0.1, 0.2, 0.5, NAN};
    int front[5];
    tradeoff_pareto(cost, err, 5, front);
    CHECK(front[0] && front[1] && !front[2] && front[3] && !front[4],
          "front: the reference, the two non-dominated, not the dominated nor the NaN");

    /* One real run equals the campaign's analysis of the same collision. */
    piles_t layer;
    scene_layer_pile(&layer);
    cli_sets cs2 = {{"collisions=4", "shards=1", "speed_min=0.5", "speed_max=2"}, 4};
    campaign_params C2;
    campaign_load(NULL, &cs2, &C2, &e);
    cli_sets ps = {{"run.t_end=3e-8", "projectile.impact_radius=0"}, 2};
    collide_params P;
    material_t mat;
    CHECK(collide_load(NULL, &ps, &P, &mat, &e) == ERR_OK, "collide config (%s)", e.msg);
    record_t rc, rt;
    collide_input in;
    double vm;
    CHECK(campaign_collision(&C2, &P, &mat, &layer, &pr, 1, &rc, &e) == ERR_OK, "campaign run");
    campaign_draw(&C2, &P, &layer, &pr, 1, &in, &rt, &e);
    tradeoff_case one = {in.pile, in.projectile, pr.kind[in.projectile] != PROJ_MONOMER,
                         in.speed, in.angle, rt.ke, 1, 0, in.seed, 0};
    CHECK(tradeoff_run_case(&P, &mat, &C2.outcome, &layer, &pr, &one, &rt, &vm, FRESH) == ERR_OK &&
              vm > 0 && vm < 3 * in.speed,
          "tradeoff run; largest grain speed %g below 3 x the impact speed %g (%s)", vm, in.speed, e.msg);
    rt.index = rc.index;
    rt.impact_x = rc.impact_x;
    rt.impact_y = rc.impact_y;
    rt.w_uniform = rc.w_uniform;  /* a chosen case has no design weight */
    rt.cpu_s = rc.cpu_s = 0;
    CHECK(rc.status == 0 && rc.steps > 0 && memcmp(&rc, &rt, sizeof rc) == 0,
          "the record equals the campaign's (same reference frame and analysis)");
    CHECK(tradeoff_case_key("a", "b", &one) == tradeoff_case_key("a", "b", &one) &&
              tradeoff_case_key("a", "b", &one) != tradeoff_case_key("a", "c", &one),
          "cache keys: stable, and change with the configuration");

    free(cases);
    piles_free(&pl);
    piles_free(&layer);
    projectiles_free(&pr);
    /* the paper's "within X %": a tiny nonzero error is never printed 0.00 (issue 15) */
    struct { double f; const char *want; } pc[] = {
        {0.0, "0"}, {4.2e-5, "0.0042"}, {3.5e-3, "0.35"}, {0.0197, "1.97"}, {0.5, "50.00"},
        {NAN, "--"}};
    for (size_t i = 0; i < sizeof pc / sizeof pc[0]; i++) {
        char b[32];
        tradeoff_percent_text(pc[i].f, b, sizeof b);
        CHECK(!strcmp(b, pc[i].want), "percent text of %g: '%s' (want '%s')", pc[i].f, b,
              pc[i].want);
    }
    char r[32];
    tradeoff_number_text(8.1e-4, r, sizeof r);
    CHECK(!strcmp(r, "0.00081"), "a goal ratio of 8.1e-4 reads '%s', not 0.00", r);
    CHECK_DONE();
}
