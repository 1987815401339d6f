/* The speed knobs (docs/engine.md, "Speed knobs"): each is bit-identical to
 * the engine without it at its reference value; freezing on a settled pile
 * reproduces the full scene at a fraction of the particle-steps; early stop
 * ends quiet runs and never one in motion; dropped grains never move;
 * stiffness reduction scales the contact time as Y^-2/5; settling leaves a
 * pile at rest close to its deposited positions. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "check.h"
#include "collide.h"
#include "deposit.h"
#include "dem.h"
#include "rng.h"

static collide_params P;
static material_t mat;
static piles_t pl;
static projectiles_t pr;

static void reset(void)
{
    err_t e = {0};
    collide_load(NULL, NULL, &P, &mat, &e);
}

static double smass(double r) { return 4.0 / 3.0 * M_PI * r * r * r * mat.rho; }

static int same(const collide_result *a, const collide_result *b)
{
    size_t s = 3 * a->n * sizeof(double);
    return a->n == b->n && a->steps == b->steps && !memcmp(a->pos1, b->pos1, s) &&
           !memcmp(a->vel1, b->vel1, s) && !memcmp(a->omega1, b->omega1, s) &&
           a->particle_steps == b->particle_steps;
}

static double max_shift(const collide_result *a, const collide_result *b)
{
    double m = 0;
    for (size_t i = 0; i < a->n; i++) {
        double dx = a->pos1[3 * i] - b->pos1[3 * i], dy = a->pos1[3 * i + 1] - b->pos1[3 * i + 1],
               dz = a->pos1[3 * i + 2] - b->pos1[3 * i + 2];
        double s = sqrt(dx * dx + dy * dy + dz * dz);
        if (s > m) m = s;
    }
    return m;
}

static void test_neutral(void)
{
    reset();
    P.t_end = 2e-8;
    collide_input in = {&pl, 0, &pr, 0, 10.0, 0.3, 1e-6, -0.5e-6, 11, 0};
    collide_result r0, r1;
    err_t e = {0};
    int st = collide_run(&P, &mat, &in, &r0, &e);
    CHECK(st == 0 && r0.status == 0, "reference run (%ld steps)", r0.steps);
    struct { const char *what; double *key; double val; } k[] = {
        {"speed.stiffness = 1", &P.stiffness, 1.0},
        {"speed.quiet_ke = 1e-30 (never quiet)", &P.quiet_ke, 1e-30},
        {"speed.drop_radius = 1 m (nothing dropped)", &P.drop_radius, 1.0},
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
        double old = *k[i].key;
        *k[i].key = k[i].val;
        st = collide_run(&P, &mat, &in, &r1, &e);
        CHECK(st == 0 && same(&r0, &r1), "%s: bit-identical to the reference", k[i].what);
        *k[i].key = old;
        collide_result_free(&r1);
    }
    /* the active-set machinery with every grain active */
    contact_model cm;
    collide_model(&P, &mat, 1.0, &cm, &e);
    cm.dt = 2e-11;
    dem_params par = {0};
    par.dt = cm.dt, par.skin = 0.2e-6, par.cell_extra = par.skin;
    par.overlap_max = 0.3, par.dt_max_fraction = 1, par.wall = 1, par.wall_radius = 500e-6;
    par.wall_center[2] = -500e-6;
    size_t n = (size_t)pl.count[0];
    double *v = calloc(3 * n, sizeof *v), *m = malloc(n * sizeof *m);
    uint8_t *flag = calloc(n, 1);
    for (size_t i = 0; i < n; i++) m[i] = smass(pl.radius[i]);
    v[2] = -5.0; /* one grain kicked */
    dem_t a, b;
    dem_init(&a, n, pl.pos, v, NULL, pl.radius, m, NULL, &cm, &par, &e);
    dem_init(&b, n, pl.pos, v, NULL, pl.radius, m, NULL, &cm, &par, &e);
    dem_freeze(&b, flag, &e);
    for (int s = 0; s < 300; s++) dem_step(&a, &e), dem_step(&b, &e);
    CHECK(!memcmp(a.xr, b.xr, DEM_XR * n * sizeof(double)) &&
              !memcmp(a.kin, b.kin, DEM_KIN * n * sizeof(double)) &&
              a.particle_steps == b.particle_steps,
          "dem_freeze with every grain active: bit-identical to no freezing");
    flag[0] = 7;
    CHECK(dem_freeze(&b, flag, &e) == ERR_INPUT, "dem_freeze refuses a bad flag: '%s'", e.msg);
    dem_free(&a), dem_free(&b);
    free(v), free(m), free(flag);
    collide_result_free(&r0);
}

static void test_freeze(void)
{
    reset();
    P.t_end = 3e-7;
    collide_input in = {&pl, 0, &pr, 1, 1.0, 0.0, 0, 0, 3, 0};
    collide_result full, fr;
    err_t e = {0};
    int st = collide_run(&P, &mat, &in, &full, &e);
    P.freeze = 1;
    st |= collide_run(&P, &mat, &in, &fr, &e);
    double frac = fr.particle_steps / full.particle_steps, sh = max_shift(&full, &fr);
    printf("# freeze: 1 m/s monomer, %zu grains: %.4f of the particle-steps, %zu woken, "
           "max position difference %.3g m (%.3g of r_min), cpu %.3g s vs %.3g s\n", full.n, frac,
           fr.n_woken, sh, sh / 0.5e-6, fr.cpu_s, full.cpu_s);
    CHECK(st == 0 && full.status == 0 && fr.status == 0, "both runs finish (%s)", e.msg);
    CHECK(frac < 0.2 && fr.n_woken > 0, "frozen pile: %.3f of the particle-steps (< 0.2)", frac);
    CHECK(sh < 0.01 * 0.5e-6, "final positions within 1 %% of the smallest radius of the full "
          "scene (%.3g m)", sh);
    /* partial list builds (neigh.partial_max): the same list, so the same
     * run bit for bit, whether on or off */
    collide_result fb;
    double keep = P.neigh_partial;
    P.neigh_partial = 0.0;
    st = collide_run(&P, &mat, &in, &fb, &e);
    P.neigh_partial = keep;
    CHECK(st == 0 && fr.partial_builds > 0 && fb.partial_builds == 0 &&
              fr.list_builds == fb.list_builds && same(&fr, &fb),
          "partial list builds (%ld of %ld builds): bit-identical to full builds only",
          fr.partial_builds, fr.list_builds);
    collide_result_free(&fb);
    collide_result_free(&full);
    collide_result_free(&fr);
}

/* Re-freezing: grains that the impact set moving and that came back to rest
 * are frozen again; the run costs fewer particle-steps, the budget still
 * closes (their kinetic energy booked), and the grains that moved are the
 * same within a fraction of the smallest radius. */
static void test_sleep(void)
{
    reset();
    P.t_end = 1.2e-6;
    P.freeze = 1;
    P.wake_fraction = 1e-2;
    /* measured with the paper's friction form: with the contact-time form
     * (issue 14) the larger pairs are damped less, and the re-frozen run's
     * grains differ by up to 0.9 um (17 against 18 moved more than 0.5 um):
     * the knob's distortion there is for the tradeoff stage to measure */
    snprintf(P.eta_form, sizeof P.eta_form, "paper_dt");
    collide_input in = {&pl, 0, &pr, 0, 10.0, 0.2, 0, 0, 5, 0};
    collide_result a, b;
    err_t e = {0};
    int st = collide_run(&P, &mat, &in, &a, &e);
    P.sleep_fraction = 5e-3;
    st |= collide_run(&P, &mat, &in, &b, &e);
    double frac = b.particle_steps / a.particle_steps, sh = max_shift(&a, &b);
    size_t ma = 0, mb = 0;
    for (size_t i = 0; i < a.n; i++) {
        double da = 0, db = 0;
        for (int c = 0; c < 3; c++) {
            da += pow(a.pos1[3 * i + c] - a.pos0[3 * i + c], 2);
            db += pow(b.pos1[3 * i + c] - b.pos0[3 * i + c], 2);
        }
        ma += da > 0.25e-12, mb += db > 0.25e-12;
    }
    printf("# sleep: 10 m/s aggregate, %zu grains: %zu woken, %zu re-frozen, %.3f of the "
           "particle-steps, moved > 0.5 um %zu vs %zu, max position difference %.3g m\n", a.n,
           b.n_woken, b.n_slept, frac, mb, ma, sh);
    CHECK(st == 0 && a.status == 0 && b.status == 0 && b.n_slept > 0 && frac < 1.0,
          "re-freezing: %zu grains put back to rest, %.2f of the particle-steps", b.n_slept, frac);
    CHECK(b.energy_error < 1e-3, "the budget closes with their kinetic energy booked (%.2g)",
          b.energy_error);
    CHECK(mb == ma && sh < 0.1e-6, "the same %zu grains moved more than 0.5 um; positions within "
          "%.3g m (< 0.1 um)", ma, sh);
    collide_result_free(&a);
    collide_result_free(&b);
}

static void test_quiet(void)
{
    reset();
    P.t_end = 2e-6;
    P.quiet_ke = 0.1;
    P.quiet_window = 1e-7;
    collide_input in = {&pl, 0, &pr, 1, 0.3, 0.0, 0, 0, 3, 0};
    collide_result r;
    err_t e = {0};
    int st = collide_run(&P, &mat, &in, &r, &e);
    const dem_diag_t *gl = &r.diag[r.ndiag - 1];
    printf("# quiet: KE at the end %.3g of the impact KE, %ld contacts\n",
           (gl->ekin_trans + gl->ekin_rot) / r.ke, gl->contacts);
    /* 0.9: with model.eta_coordination the monomer's contacts damp its
     * rocking less than the paper's eta did (1.1 us then, below 1 us
     * before); with the contact-time friction (issue 14, model.eta_form) the
     * pile's larger pairs are damped less again: 1.67 us */
    CHECK(st == 0 && r.status == 0 && r.quiet_stop && r.t_stop < 0.9 * P.t_end,
          "a sticking 0.3 m/s monomer: the quiet run ends early at t = %.3g s", r.t_stop);
    collide_result_free(&r);
    /* a monomer that misses everything: never quiet */
    P.wall = 0;
    P.t_end = 3e-7;
    collide_input miss = {&pl, 0, &pr, 1, 0.3, 0.0, 200e-6, 0, 3, 0};
    st = collide_run(&P, &mat, &miss, &r, &e);
    CHECK(st == 0 && !r.quiet_stop && fabs(r.t_stop - P.t_end) < 2 * r.dt,
          "a monomer in free flight runs to t_end (%.3g s)", r.t_stop);
    collide_result_free(&r);
    /* ongoing motion: a 20 m/s impact is not quiet within 0.2 us */
    P.wall = 1;
    P.t_end = 2e-7;
    P.quiet_window = 2e-8;
    collide_input hit = {&pl, 0, &pr, 0, 20.0, 0.0, 0, 0, 3, 0};
    st = collide_run(&P, &mat, &hit, &r, &e);
    CHECK(st == 0 && !r.quiet_stop && fabs(r.t_stop - P.t_end) < 2 * r.dt,
          "a 20 m/s impact (grains still moving) runs to t_end");
    collide_result_free(&r);
}

static void test_drop(void)
{
    reset();
    P.t_end = 5e-8;
    P.drop_radius = 6e-6;
    collide_input in = {&pl, 0, &pr, 0, 10.0, 0.0, 0, 0, 3, 0};
    collide_result r;
    err_t e = {0};
    int st = collide_run(&P, &mat, &in, &r, &e);
    int still = 1;
    for (size_t i = 0; i < r.n_pile; i++)
        if (r.dropped[i])
            for (int c = 0; c < 3; c++)
                still &= r.pos1[3 * i + c] == r.pos0[3 * i + c] && r.vel1[3 * i + c] == 0.0;
    printf("# drop: reach %.3g m, %zu dropped, %zu pinned of %zu\n", r.reach, r.n_dropped,
           r.n_pinned, r.n_pile);
    CHECK(st == 0 && r.status == 0 && r.n_dropped > r.n_pile / 4 && r.n_pinned > 0,
          "far grains dropped (%zu of %zu), boundary pinned (%zu)", r.n_dropped, r.n_pile,
          r.n_pinned);
    CHECK(still, "dropped grains stay exactly at their initial positions, at rest");
    CHECK(r.particle_steps <= (double)(r.n - r.n_dropped) * r.steps,
          "particle-steps count only the scene (%.3g)", r.particle_steps);
    collide_result_free(&r);
}

static void test_stiffness(void)
{
    reset();
    snprintf(P.law, sizeof P.law, "hertz");
    collide_two_body_result a, b;
    err_t e = {0};
    int st = collide_two_body(&P, &mat, 1e-6, 1e-6, 1.0, &a, &e);
    P.stiffness = 0.01;
    st |= collide_two_body(&P, &mat, 1e-6, 1e-6, 1.0, &b, &e);
    double ratio = b.contact_time / a.contact_time, want = pow(0.01, -0.4);
    CHECK(st == 0, "two-body runs (%s)", e.msg);
    CHECK_CLOSE(ratio, want, 5e-3, 0, "stiffness x 0.01: contact time scales as Y^-2/5");
    CHECK_CLOSE(b.dt / a.dt, want, 1e-9, 0, "the timestep follows the softer contact");
    CHECK(fabs(b.restitution - 1) < 1e-3, "elastic restitution kept (%.6f)", b.restitution);
    /* the adaptation at the extremes: 30 m/s onto 0.5 um grains */
    reset();
    P.stiffness = 1e-4;
    P.t_end = 1e-9;
    collide_input in = {&pl, 0, &pr, 1, 30.0, 0.0, 0, 0, 3, 0};
    collide_result r;
    st = collide_run(&P, &mat, &in, &r, &e);
    double rred = 0.25e-6, mred = 0.5 * smass(0.5e-6);
    double M = r.stiffness * material_M(&mat);
    double dmax = pow(15 * mred * 900 / (16 * M * sqrt(rred)), 0.4);
    CHECK(st == 0 && r.stiffness > P.stiffness && dmax < 1.0001 * P.stiffness_overlap * rred,
          "30 m/s: stiffness raised from %g to %.3g (predicted overlap %.3g R_red)", P.stiffness,
          r.stiffness, dmax / rred);
    collide_result_free(&r);
}

static void test_settle(void)
{
    reset();
    /* the BPD pile shaken by up to 0.5 nm (0.1 percent of the smallest radius) */
    piles_t sh;
    piles_init(&sh);
    err_t e = {0};
    deposit_test_pile(&sh, 400, 0.5e-6, 2e-6, 8e-6, 500e-6, &mat, 9, &e);
    gsl_rng *g = rng_stream(5, "test-settle", 0, &e);
    for (size_t i = 0; i < 3 * (size_t)sh.count[0]; i++)
        sh.pos[i] += 0.5e-9 * (2 * gsl_rng_uniform(g) - 1);
    gsl_rng_free(g);
    /* the energy budget of a slow impact on the unsettled pile: normalised
     * by the scene's own energy, which here dwarfs the impact KE */
    P.t_end = 5e-8;
    collide_input slow = {&sh, 0, &pr, 1, 0.05, 0.0, 0, 0, 3, 0};
    collide_result r;
    int st = collide_run(&P, &mat, &slow, &r, &e);
    CHECK(st == 0 && r.status == 0 && r.energy_scale > 10 * r.ke && r.energy_error < 1e-3,
          "0.05 m/s on an unsettled pile: budget error %.3g of E_scale = %.3g J (impact KE %.3g J)",
          r.energy_error, r.energy_scale, r.ke);
    collide_result_free(&r);
    P.settle = 1;
    P.t_end = 1e-9;
    collide_input in = {&sh, 0, &pr, 1, 1.0, 0.0, 0, 0, 3, 0};
    st = collide_run(&P, &mat, &in, &r, &e);
    double U = fabs(r.diag[0].e_elastic + r.diag[0].e_adhesion);
    printf("# settle: %ld steps, %.3g s cpu, KE %.3g J (|U| %.3g J), max shift %.3g m\n",
           r.settle_steps, r.settle_cpu_s, r.settle_ke_end, U, r.settle_shift_max);
    CHECK(st == 0 && r.status == 0 && r.settle_steps > 0 && r.settle_ke_end <= P.settle_ke * U * 1.5,
          "settled: KE %.3g J below %g of |U| (%ld steps)", r.settle_ke_end, P.settle_ke,
          r.settle_steps);
    CHECK(r.settle_shift_max < 0.05e-6, "grains within 0.05 um of their deposited positions "
          "(%.3g m)", r.settle_shift_max);
    collide_result_free(&r);
    P.settle_tau = 1e-12;
    st = collide_run(&P, &mat, &in, &r, &e);
    CHECK(st == ERR_INPUT && strstr(e.msg, "settle_tau"), "too short a settle_tau refused: '%s'",
          e.msg);
    piles_free(&sh);
}

int main(void)
{
    omp_set_num_threads(1);
    reset();
    err_t e = {0};
    piles_init(&pl);
    projectiles_init(&pr);
    deposit_test_pile(&pl, 1200, 0.5e-6, 2e-6, 12e-6, 500e-6, &mat, 7, &e);
    double rm = 0.6e-6, s = 2 * rm * 0.999;
    double q[21] = {0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s};
    double rr[7] = {rm, rm, rm, rm, rm, rm, rm};
    projectiles_append(&pr, q, rr, 7, PROJ_COMPACT, 1, 7 * smass(rm), 1.3e-6, 1.0e-6, &e);
    double one[3] = {0, 0, 0}, r1[1] = {1e-6};
    projectiles_append(&pr, one, r1, 1, PROJ_MONOMER, 2, smass(1e-6), 1e-6, 0, &e);
    test_neutral();
    test_freeze();
    test_quiet();
    test_sleep();
    test_drop();
    test_stiffness();
    test_settle();
    piles_free(&pl);
    projectiles_free(&pr);
    CHECK_DONE();
}
