/* Head-on two-sphere collisions against closed-form physics (physics.md
 * sections 1-4): Hertz contact time, restitution 1 without dissipation (with
 * and without the constant adhesion jump), the Mueller-Poeschel restitution
 * with damping, JKR's sticking speed, and convergence in dt. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "collide.h"

static collide_params P;
static material_t mat;

static void reset(const char *law)
{
    err_t e = {0};
    collide_load(NULL, NULL, &P, &mat, &e);
    snprintf(P.law, sizeof P.law, "%s", law);
}

static collide_two_body_result run(double r, double v)
{
    collide_two_body_result out;
    err_t e = {0};
    int st = collide_two_body(&P, &mat, r, r, v, &out, &e);
    if (st) printf("# two-body failed: %s\n", e.msg);
    return out;
}

/* Mueller & Poeschel 2011 (PRE 84, 021302) Pade [1/4] restitution, with
 * beta = A (rho_H / m_eff)^(2/5) for the paper's damping form (no 3/2 on A;
 * docs/physics.md). */
static double pade(double r, double v, double A)
{
    double M = mat.Y / (2 * (1 - mat.nu * mat.nu)), R = r / 2;
    double m = 4.0 / 3.0 * M_PI * r * r * r * mat.rho, me = m / 2;
    double rhoH = 4.0 / 3.0 * M * sqrt(R), beta = A * pow(rhoH / me, 0.4);
    double x = sqrt(beta) * pow(v, 0.1);
    return (1 + 0.501086 * x) /
           (1 + 0.501086 * x + 1.15345 * x * x + 0.577977 * pow(x, 3) + 0.532178 * pow(x, 4));
}

int main(void)
{
    const double r = 1e-6;
    /* 1. elastic Hertz spheres */
    reset("hertz");
    double M = mat.Y / (2 * (1 - mat.nu * mat.nu)), m = 4.0 / 3.0 * M_PI * r * r * r * mat.rho;
    double speeds[] = {0.01, 1.0, 100.0};
    for (int i = 0; i < 3; i++) {
        double v = speeds[i];
        collide_two_body_result o = run(r, v);
        /* Hertz: t_c = 2.868 (m_eff^2 / (R M^2 v))^(1/5), physics.md section 3 */
        double tc = 2.868 * pow(pow(m / 2, 2) / (r / 2 * M * M * v), 0.2);
        CHECK_CLOSE(o.restitution, 1.0, 0, 1e-4, "hertz: restitution 1");
        CHECK_CLOSE(o.contact_time, tc, 5e-3, 0, "hertz: contact time = Hertz formula within 0.5 %");
        CHECK(o.energy_error < 1e-6, "hertz at %g m/s: energy conserved to %.2g (< 1e-6)", v,
              o.energy_error);
    }
    /* physics.md's number: 4.1e-9 s for r = 1 um at 1 m/s */
    CHECK_CLOSE(run(r, 1.0).contact_time, 4.1e-9, 0.02, 0, "contact time matches physics.md 4.1 ns");

    /* 2. damping only: Pade within 1 % at several speeds and two radii */
    reset("hertz_damped");
    double dspeeds[] = {0.01, 0.3, 1.0, 10.0, 100.0};
    for (int k = 0; k < 2; k++) {
        double rr = k ? 5e-6 : 1e-6;
        for (int i = 0; i < 5; i++) {
            double e = run(rr, dspeeds[i]).restitution, want = pade(rr, dspeeds[i], mat.A);
            CHECK_CLOSE(e, want, 1e-2, 0, "damped: restitution = Mueller-Poeschel Pade");
        }
    }
    CHECK_CLOSE(pade(1e-6, 1.0, mat.A), 0.80, 2e-3, 0, "default A gives 0.80 at 1 m/s for 1 um");

    /* 3. the adhesion jump without damping: restitution 1 within 1e-3 */
    reset("paper");
    mat.A = 0.0;
    double aspeeds[] = {0.01, 0.02, 0.05, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0};
    double worst = 0;
    for (int i = 0; i < 10; i++) {
        collide_two_body_result o = run(r, aspeeds[i]);
        CHECK(!o.stuck && fabs(o.restitution - 1) < 1e-3,
              "adhesion, no damping, %g m/s: restitution %.7f within 1e-3 of 1", aspeeds[i],
              o.restitution);
        if (fabs(o.restitution - 1) > worst) worst = fabs(o.restitution - 1);
    }
    printf("# worst |e - 1| with adhesion, no damping, 0.01-100 m/s: %.3g\n", worst);
    /* the same for 0.5 um and 5 um grains at the extremes */
    CHECK_CLOSE(run(0.5e-6, 0.01).restitution, 1.0, 0, 1e-3, "0.5 um at 0.01 m/s: e = 1");
    CHECK_CLOSE(run(5e-6, 0.01).restitution, 1.0, 0, 1e-3, "5 um at 0.01 m/s: e = 1");

    /* 4. the paper's law: a slow monomer sticks */
    reset("paper");
    collide_two_body_result o = run(r, 0.01);
    CHECK(o.stuck == 1, "paper law, 0.01 m/s: the monomers stick");
    /* the stuck pair sits near the equilibrium overlap */
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "paper", 0.1, 1e-11, &e);
    CHECK(o.max_overlap > contact_delta_eq(&cm, r / 2) && o.max_overlap < 2 * contact_delta_eq(&cm, r / 2),
          "stuck pair's max overlap %.3g lies between delta_eq and 2 delta_eq", o.max_overlap);

    /* 4b. issue 14: the friction regularisation form (model.eta_form) leaves
     * the two-body restitution and sticking as they were (paper_dt, the
     * form before) within 1e-3 at the default dt: head-on, no friction acts */
    {
        double tv[] = {0.01, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0};
        double dmax = 0.0;
        int same = 1;
        for (int i = 0; i < 7; i++) {
            reset("paper");
            snprintf(P.eta_form, sizeof P.eta_form, "paper_dt");
            collide_two_body_result a = run(r, tv[i]);
            snprintf(P.eta_form, sizeof P.eta_form, "contact_time");
            collide_two_body_result b = run(r, tv[i]);
            same &= a.stuck == b.stuck;
            if (!a.stuck && fabs(a.restitution - b.restitution) > dmax)
                dmax = fabs(a.restitution - b.restitution);
            printf("# two-body 1 um, %g m/s: paper_dt e = %.9f stuck %d, contact_time e = %.9f "
                   "stuck %d\n", tv[i], a.restitution, a.stuck, b.restitution, b.stuck);
        }
        CHECK(same && dmax < 1e-3, "eta forms: the same sticking and restitution within 1e-3 "
              "(largest difference %.3g) at 0.01-100 m/s", dmax);
    }

    /* 5. JKR: sticking speed (physics.md: 0.684 m/s for 1 um ice at 70 GPa) and
     * e = sqrt(1 - (v_s / v)^2) above it (energy loss 0.9355 F_c delta_c) */
    reset("jkr");
    CHECK(run(r, 0.66).stuck == 1, "jkr: 0.66 m/s sticks (v_stick 0.684)");
    CHECK(run(r, 0.71).stuck == 0, "jkr: 0.71 m/s bounces");
    double jv[] = {1.0, 3.0, 10.0};
    for (int i = 0; i < 3; i++) {
        double want = sqrt(1 - pow(0.684 / jv[i], 2));
        CHECK_CLOSE(run(r, jv[i]).restitution, want, 5e-3, 0, "jkr: e = sqrt(1 - (v_s/v)^2)");
    }

    /* 6. convergence in dt with damping (and adhesion): paper law, A on,
     * friction irrelevant head-on.  Errors against a dt/8 reference. */
    reset("paper");
    double v = 3.0, f0 = P.dt_factor;
    P.dt_factor = f0 / 8;
    double eref = run(r, v).restitution;
    double err[3];
    for (int k = 0; k < 3; k++) {
        P.dt_factor = f0 / (1 << k);
        err[k] = fabs(run(r, v).restitution - eref);
    }
    double order = log(err[0] / err[1]) / log(2.0);
    printf("# damping on, 3 m/s: |e(dt) - e_ref| = %.3g, %.3g, %.3g at dt_factor %g, %g, %g; "
           "order %.2f, %.2f\n", err[0], err[1], err[2], f0, f0 / 2, f0 / 4, order,
           log(err[1] / err[2]) / log(2.0));
    CHECK(order > 1.5, "restitution converges at second order in dt with damping (order %.2f)",
          order);
    CHECK(err[0] < 2e-3 * eref, "default dt and dt/2 agree: |e(dt) - e_ref| = %.2g < 0.2 %%",
          err[0]);
    CHECK_DONE();
}
