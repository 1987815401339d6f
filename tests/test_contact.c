/* Contact laws: the table, parameter checks and closed-form numbers
 * (physics.md sections 1, 2 and 4; Wada et al. 2007). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "collide.h"
#include "contact.h"

int main(void)
{
    material_t mat;
    err_t e = {0};
    CHECK(conf_defaults(&material_schema, &mat, &e) == ERR_OK, "material defaults load");
    CHECK(mat.Y == 70e9 && mat.nu == 0.31 && mat.gamma == 0.19 && mat.rho == 1000,
          "defaults are the paper's ice (Y 70 GPa, nu 0.31, gamma 0.19, rho 1000)");
    CHECK_CLOSE(material_G(&mat), 26.7e9, 2e-3, 0, "G = Y / (2 (1 + nu)) = 26.7 GPa (physics.md)");
    const char *need[] = {"paper", "hertz", "hertz_damped", "jkr"};
    for (int i = 0; i < 4; i++) {
        const contact_law *L = contact_find(need[i]);
        CHECK(L && L->doc && strlen(L->doc) > 10, "law '%s' is in the table with a doc string",
              need[i]);
    }
    CHECK(contact_find("nope") == NULL, "unknown law is not found");
    contact_model cm;
    CHECK(contact_setup(&cm, &mat, "nope", 0.1, 1e-11, &e) == ERR_INPUT &&
              strstr(e.msg, "unknown contact law"), "setup rejects an unknown law (%s)", e.msg);
    err_clear(&e);
    CHECK(contact_setup(&cm, &mat, "paper", 0.0, 1e-11, &e) == ERR_INPUT &&
              strstr(e.msg, "eta_factor"), "paper law rejects eta_factor 0 (%s)", e.msg);
    err_clear(&e);
    material_t m0 = mat;
    m0.gamma = 0;
    CHECK(contact_setup(&cm, &m0, "jkr", 0.1, 1e-11, &e) == ERR_INPUT && strstr(e.msg, "gamma"),
          "jkr rejects gamma = 0 (%s)", e.msg);
    err_clear(&e);
    CHECK(contact_setup(&cm, &mat, "paper", 0.1, 0.0, &e) == ERR_INPUT, "dt = 0 is rejected");
    err_clear(&e);

    /* paper law: adhesion force and equilibrium overlap */
    CHECK(contact_setup(&cm, &mat, "paper", 0.1, 1e-11, &e) == ERR_OK, "paper law sets up");
    double R = 0.5e-6; /* two 1 um grains */
    CHECK_CLOSE(contact_fadh(&cm, R), 4 * M_PI * R * 2 * 0.19, 1e-14, 0, "f_adh = 4 pi R 2 gamma");
    double deq = contact_delta_eq(&cm, R);
    CHECK(fabs(cm.law->fcons(&cm, deq, R, 0)) < 1e-9 * contact_fadh(&cm, R),
          "conservative force vanishes at delta_eq = (3 f_adh / (4 M sqrt R))^(2/3)");
    /* force law values at a given state (eq. rep, eq. e_sl) */
    contact_in in = {0};
    contact_out out;
    in.delta = 2e-9;
    in.rred = R;
    in.mred = 2e-15;
    in.vn = 0.5;
    in.vt[0] = 1e-3;
    in.eta = contact_eta(&cm, in.rred, in.mred);
    cm.law->force(&cm, &in, &out);
    double M = cm.M, a = sqrt(R * 2e-9);
    double want = 4.0 / 3.0 * M * a * (2e-9 + mat.A * 0.5) - contact_fadh(&cm, R);
    CHECK_CLOSE(out.fn, want, 1e-12, 0, "normal force = (4/3) M sqrt(R d)(d + A v_n) - f_adh");
    double eta = 0.1 * 2e-15 / 1e-11, cap = 0.5 * cm.G * M_PI * a * a;
    CHECK_CLOSE(-out.ft[0], fmin(eta * 1e-3, cap), 1e-12, 0, "sliding force = min(eta v_t, cap)");
    in.vt[0] = 100.0;
    cm.law->force(&cm, &in, &out);
    CHECK_CLOSE(-out.ft[0], cap, 1e-12, 0, "sliding force capped at G pi a^2 / 2");
    CHECK_CLOSE(out.p_slide, cap * 100.0, 1e-12, 0, "sliding power = |f_t| |v_t|");
    in.vt[0] = 0;
    in.vr[1] = 50.0;
    cm.law->force(&cm, &in, &out);
    CHECK_CLOSE(-out.fr[1] * R, 2 * contact_fadh(&cm, R) * mat.xi, 1e-12, 0,
                "rolling torque capped at 2 f_adh xi");
    in.vr[1] = 0;
    in.vtw = 50.0;
    cm.law->force(&cm, &in, &out);
    CHECK_CLOSE(-out.ftw * R, cm.G * a * a * a / (3 * M_PI), 1e-12, 0,
                "twisting torque capped at G a^3 / (3 pi)");
    /* energy: elastic + adhesive potential is the antiderivative of fcons */
    double el1, ad1, el2, ad2, h = 1e-13;
    cm.law->energy(&cm, 2e-9 + h, R, 0, &el1, &ad1);
    cm.law->energy(&cm, 2e-9 - h, R, 0, &el2, &ad2);
    CHECK_CLOSE((el1 + ad1 - el2 - ad2) / (2 * h), cm.law->fcons(&cm, 2e-9, R, 0), 1e-6, 0,
                "dU/d delta = conservative force (paper)");

    /* JKR closed forms (physics.md section 4) */
    CHECK(contact_setup(&cm, &mat, "jkr", 0.1, 1e-11, &e) == ERR_OK, "jkr sets up");
    double a0 = contact_jkr_a0(&cm, R), fc = contact_jkr_fc(&cm, R), dc = contact_jkr_dc(&cm, R);
    CHECK_CLOSE(a0 * a0 * a0, 9 * M_PI * 0.19 * R * R / cm.M, 1e-12, 0, "a0^3 = 9 pi gamma R^2 / M");
    CHECK_CLOSE(fc, 3 * M_PI * 0.19 * R, 1e-14, 0, "F_c = 3 pi gamma R");
    CHECK_CLOSE(dc, a0 * a0 / (2 * cbrt(6.0) * R), 1e-14, 0, "delta_c = a0^2 / (2 6^(1/3) R)");
    CHECK_CLOSE(contact_jkr_a(&cm, 0.0, R), a0 * pow(2.0 / 3.0, 2.0 / 3.0), 1e-10, 0,
                "a(0) = (2/3)^(2/3) a0");
    CHECK_CLOSE(contact_jkr_a(&cm, a0 * a0 / (3 * R), R), a0, 1e-10, 0, "a(a0^2 / 3R) = a0");
    CHECK(fabs(cm.law->fcons(&cm, a0 * a0 / (3 * R), R, 1)) < 1e-9 * fc,
          "JKR force vanishes at the equilibrium delta_0 = a0^2 / (3 R)");
    CHECK_CLOSE(cm.law->fcons(&cm, -dc, R, 1), -5.0 / 9.0 * fc, 1e-8, 0,
                "JKR force at the break point = -5/9 F_c");
    double el, ad;
    cm.law->energy(&cm, -dc, R, 1, &el, &ad);
    CHECK_CLOSE(el / (fc * dc), 0.9355, 2e-4, 0, "breaking energy = 0.9355 F_c delta_c");
    double mr = 0.5 * 4.0 / 3.0 * M_PI * 1e-18 * 1000;
    CHECK_CLOSE(sqrt(2 * el / mr), 0.684, 2e-3, 0, "sticking speed 0.684 m/s (r = 1 um, physics.md)");
    CHECK(cm.law->state(&cm, 1e-12, R, 0) == 1 && cm.law->state(&cm, -0.5 * dc, R, 1) == 1 &&
              cm.law->state(&cm, -1.01 * dc, R, 1) == 0 && cm.law->state(&cm, -0.5 * dc, R, 0) == 0,
          "JKR bond forms at delta > 0 and breaks below -delta_c");
    /* Hertz time from physics.md section 3: 4.1e-9 s (1 um), 2.0e-8 s (5 um) */
    CHECK(contact_setup(&cm, &mat, "hertz", 0.1, 1e-11, &e) == ERR_OK, "hertz sets up");
    double m5 = 4.0 / 3.0 * M_PI * pow(5e-6, 3) * 1000;
    CHECK_CLOSE(contact_hertz_time(&cm, 2.5e-6, m5 / 2, 1.0), 2.0e-8, 0.03, 0,
                "Hertz time for 5 um ice at 1 m/s (physics.md: 2.0e-8 s)");
    CHECK(cm.A == 0 && cm.gamma_eff == 0 && cm.friction == 0, "hertz law has no damping, adhesion, friction");
    /* the friction regularisation forms (issue 14; docs/physics.md) */
    {
        contact_model cp, cj, ch;
        err_t e2 = {0};
        contact_setup(&cp, &mat, "paper", 0.1, 1e-11, &e2);
        CHECK(!strcmp(cp.eta_form->name, "paper_dt") &&
                  contact_eta(&cp, 0.5e-6, 2e-15) == 0.1 * 2e-15 / 1e-11,
              "contact_setup leaves the paper's eta = eta_factor m_red / dt");
        CHECK(contact_set_eta(&cp, "contact_time", 0.2, &e2) == ERR_OK, "contact_time sets up");
        contact_setup(&cj, &mat, "jkr", 0.1, 1e-11, &e2);
        CHECK(contact_set_eta(&cj, "contact_time", 0.2, &e2) == ERR_OK,
              "contact_time sets up for jkr");
        /* eta = m / (0.2 t_c(R, m, v_w)) by the direct formula, for several pairs */
        double rs[] = {0.25e-6, 0.5e-6, 2.4e-6, 5e-6, 0.5e-6 * 500e-6 / 500.5e-6};
        double worst = 0.0;
        for (int k = 0; k < 5; k++)
            for (int l = 0; l < 2; l++) {
                const contact_model *c = l ? &cj : &cp;
                double R2 = rs[k], m2 = 4.0 / 3.0 * M_PI * pow(2 * R2, 3) * mat.rho / 2;
                double w2 = m2 / (0.2 * contact_hertz_time(c, R2, m2,
                                                           contact_well_speed(c, R2, m2)));
                double rel = fabs(contact_eta(c, R2, m2) / w2 - 1);
                if (rel > worst) worst = rel;
            }
        CHECK(worst < 1e-12, "contact_time: eta = m_red / (eta_time t_c(v_well)) for 5 pairs of "
              "two laws to %.2g", worst);
        /* the calibration: a 1 um pair below its well speed, at the default
         * dt = 0.02 t_c(v_well), gets the paper's 0.1 m_red / dt */
        double R1 = 0.5e-6, m1 = 4.0 / 3.0 * M_PI * 1e-18 * mat.rho / 2;
        double dt1 = 0.02 * contact_hertz_time(&cp, R1, m1, contact_well_speed(&cp, R1, m1));
        CHECK_CLOSE(contact_eta(&cp, R1, m1), 0.1 * m1 / dt1, 1e-12, 0,
                    "contact_time at eta_time 0.2 = the paper's eta at the default dt");
        /* independent of dt up to the stability cap eta_factor m_red / dt,
         * which binds only above dt = 0.02 t_w (eta_factor 0.1, eta_time 0.2) */
        double eta1 = contact_eta(&cp, R1, m1);
        cp.dt = 1e-13;
        CHECK(contact_eta(&cp, R1, m1) == eta1, "contact_time: eta does not depend on dt");
        cp.dt = 0.99 * dt1;
        CHECK(contact_eta(&cp, R1, m1) == eta1, "contact_time: the cap does not bind below "
              "dt = 0.02 t_w");
        cp.dt = 2 * dt1;
        CHECK_CLOSE(contact_eta(&cp, R1, m1), 0.1 * m1 / (2 * dt1), 1e-15, 0,
                    "contact_time: above it eta is capped at eta_factor m_red / dt");
        CHECK(contact_set_eta(&cp, "stokes", 0.2, &e2) == ERR_INPUT &&
                  strstr(e2.msg, "model.eta_form") && strstr(e2.msg, "stokes"),
              "unknown eta form refused (%s)", e2.msg);
        e2 = (err_t){0};
        CHECK(contact_set_eta(&cp, "contact_time", 0.0, &e2) == ERR_INPUT &&
                  strstr(e2.msg, "model.eta_time"),
              "eta_time 0 refused (%s)", e2.msg);
        material_t mg = mat;
        mg.gamma = 0.0;
        contact_setup(&ch, &mg, "paper", 0.1, 1e-11, &e2);
        e2 = (err_t){0};
        CHECK(contact_set_eta(&ch, "contact_time", 0.2, &e2) == ERR_INPUT &&
                  strstr(e2.msg, "adhesi"),
              "contact_time without an adhesion well refused (%s)", e2.msg);
        contact_setup(&ch, &mat, "hertz", 0.1, 1e-11, &e2);
        CHECK(contact_set_eta(&ch, "contact_time", 0.2, &e2) == ERR_OK,
              "a law without friction takes contact_time (eta unused)");
    }
    CHECK_DONE();
}
