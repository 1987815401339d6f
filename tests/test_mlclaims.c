/* test_mlclaims: the claims of the learning section and conclusions on
 * hand-made inputs with known answers: accuracy, MAE, RMSE and largest
 * change from the test rows, the rank of the impact energy, growth against
 * alpha from the runs; verdicts agree, disagree and untestable where the
 * inputs are made to; intervals hold the estimate; reproducible. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "mlclaims.h"

static const claims_row *find(const claims_row *r, const char *id)
{
    for (size_t c = 0; c < mlclaims_ndefs; c++)
        if (strcmp(r[c].id, id) == 0) return &r[c];
    return NULL;
}

enum { NC = 200, NG = 100, NL = 40, NR = 60 };

int main(void)
{
    err_t e = {0};
    stats_params p;
    CHECK(conf_defaults(&stats_schema, &p, &e) == ERR_OK, "stats defaults (%s)", e.msg);
    CHECK(mlclaims_ndefs <= CLAIMS_MAX, "%zu claims fit CLAIMS_MAX", mlclaims_ndefs);

    /* 176 of 200 test rows right: 88 %. */
    unsigned char correct[NC];
    for (int i = 0; i < NC; i++) correct[i] = i % 25 >= 3;
    /* gain rows: errors of +-0.5 ng (MAE 0.5, RMSE 0.5), the largest gain 20.8 ng */
    double gy[NG], gyh[NG];
    for (int i = 0; i < NG; i++) {
        gy[i] = i == 7 ? 20.8 : 1.0 + 0.01 * i;
        gyh[i] = gy[i] + (i % 2 ? 0.5 : -0.5);
    }
    /* loss rows: errors of 10 ng, far from the paper's 2.2 */
    double ly[NL], lyh[NL];
    for (int i = 0; i < NL; i++) {
        ly[i] = -5.0 - i;
        lyh[i] = ly[i] + 10;
    }
    const char *feat[4] = {"speed", "ke", "porosity0", "angle"};
    double imp[4] = {0.2, 0.5, 0.2, 0.1};
    /* growth: 10 runs per alpha 1e-6 .. 1e-1; low alpha gain 0.01 ng per
     * collision; at 1e-3 the second half changes by +-0.002; above 1e-2 the
     * rim is a twentieth of the low-alpha one */
    double alpha[NR], rate[NR], late[NR], fin[NR];
    for (int i = 0; i < NR; i++) {
        int k = i / 10;
        alpha[i] = pow(10, -6 + k);
        rate[i] = k <= 1 ? 0.01 + 0.001 * (i % 3) : 0.001;
        late[i] = k == 3 ? (i % 2 ? 0.002 : -0.002) : 0.005;
        fin[i] = k <= 1 ? 20.0 : k >= 4 ? 1.0 : 5.0;
    }
    mlclaims_input in = {NC, correct, NG, NL, gy, gyh, ly, lyh, 4, feat, imp, 500,
                         NR, alpha, rate, late, fin, 0, 0, 0, NULL, NULL};
    claims_row r[CLAIMS_MAX], r2[CLAIMS_MAX];
    CHECK(mlclaims_evaluate(&p, &in, r, &e) == ERR_OK, "evaluate (%s)", e.msg);

    const claims_row *c = find(r, "ForestAccuracy");
    CHECK(c && c->n == NC && fabs(c->ours - 0.88) < 1e-12 && c->lo < 0.88 && c->hi > 0.88 &&
              !strcmp(c->verdict, "agrees"),
          "accuracy 176/200 = 0.88 [%.3f, %.3f]: agrees", c ? c->lo : NAN, c ? c->hi : NAN);
    {
        /* the Wilson interval of 176/200 (by hand: centre 0.87284, half-width 0.04518) */
        double z = 1.959963984540054, nn = 200, ph = 0.88;
        double mid = (ph + z * z / (2 * nn)) / (1 + z * z / nn);
        double half = z / (1 + z * z / nn) * sqrt(ph * (1 - ph) / nn + z * z / (4 * nn * nn));
        CHECK(c && fabs(c->lo - (mid - half)) < 1e-9 && fabs(c->hi - (mid + half)) < 1e-9 &&
                  fabs(c->lo - 0.8277) < 1e-4 && fabs(c->hi - 0.9180) < 1e-4,
              "accuracy: the Wilson score interval [%.4f, %.4f]", c ? c->lo : NAN,
              c ? c->hi : NAN);
        /* every test row right: the interval keeps a width (the bootstrap's would not) */
        unsigned char all1[13];
        memset(all1, 1, sizeof all1);
        mlclaims_input a1 = in;
        a1.n_cls = 13;
        a1.correct = all1;
        claims_row ra[CLAIMS_MAX];
        CHECK(mlclaims_evaluate(&p, &a1, ra, &e) == ERR_OK, "evaluate 13 of 13 right");
        const claims_row *q = find(ra, "ForestAccuracy");
        CHECK(q && q->ours == 1 && fabs(q->hi - 1) < 1e-12 && q->lo < 0.8 && q->lo > 0.7 &&
                  !strcmp(q->verdict, "agrees"),
              "13 of 13 right: [%.3f, 1] holds 0.88: agrees (%s)", q ? q->lo : NAN,
              q ? q->verdict : "?");
    }
    c = find(r, "GainMAE");
    CHECK(c && c->n == NG && fabs(c->ours - 0.5) < 1e-12 && !strcmp(c->verdict, "agrees"),
          "gain MAE 0.5 ng: agrees (%g)", c ? c->ours : NAN);
    c = find(r, "GainRMSE");
    CHECK(c && fabs(c->ours - 0.5) < 1e-12 && c->hi < 1.1 && !strcmp(c->verdict, "disagrees"),
          "gain RMSE 0.5 ng (every error 0.5) excludes 1.1: disagrees (%s)", c ? c->verdict : "?");
    c = find(r, "LossMAE");
    CHECK(c && c->n == NL && fabs(c->ours - 10) < 1e-12 && !strcmp(c->verdict, "disagrees"),
          "loss MAE 10 ng against 2.2: disagrees");
    c = find(r, "LossRMSE");
    CHECK(c && fabs(c->ours - 10) < 1e-12, "loss RMSE 10 ng");
    c = find(r, "GainMax");
    CHECK(c && fabs(c->ours - 20.8) < 1e-12 && c->hi == c->ours && !strcmp(c->verdict, "agrees"),
          "largest gain 20.8 ng: agrees (interval [%g, %g])", c ? c->lo : NAN, c ? c->hi : NAN);
    c = find(r, "LossMax");
    CHECK(c && fabs(c->ours - 44) < 1e-12 && !strcmp(c->verdict, "disagrees"),
          "largest loss 44 ng against 80.6: disagrees (%g)", c ? c->ours : NAN);
    c = find(r, "KEFirst");
    CHECK(c && c->ours == 1 && c->lo == 1 && c->hi == 1 && c->n == 500 &&
              !strcmp(c->verdict, "agrees"),
          "ke has the largest importance: rank 1, agrees, n = training rows");
    c = find(r, "GrowthLowAlpha");
    CHECK(c && c->n == 20 && fabs(c->ours - (0.01 + 0.001 * 19 / 20)) < 1e-12 &&
              c->lo > 0 && !strcmp(c->verdict, "agrees"),
          "alpha <= 1e-5: 20 runs gaining 0.01095 ng per collision on average: agrees (%g)",
          c ? c->ours : NAN);
    c = find(r, "StallMidAlpha");
    CHECK(c && c->n == 10 && fabs(c->ours) < 1e-12 && c->lo < 0 && c->hi > 0 &&
              !strcmp(c->verdict, "agrees"),
          "alpha = 1e-3: 10 runs whose second half changes by +-0.002: 0 inside, agrees");
    c = find(r, "NoRimHighAlpha");
    CHECK(c && c->n == 20 && fabs(c->ours - 0.05) < 1e-12 && !strcmp(c->verdict, "agrees"),
          "alpha >= 1e-2: a twentieth of the low-alpha rim: below 0.1, agrees (%g)",
          c ? c->ours : NAN);

    c = find(r, "WeakTurbulenceMore");
    CHECK(c && c->n == NR && c->ours < -0.8 && c->hi < 0 && !strcmp(c->verdict, "agrees"),
          "final mass falls with alpha (20, 20, 5, 5, 1, 1 ng): rank correlation %.3f < 0, "
          "agrees", c ? c->ours : NAN);
    c = find(r, "ErosionMidAlpha");
    CHECK(c && c->n == 20 && fabs(c->ours - 0.0025) < 1e-12 && !strcmp(c->verdict, "disagrees"),
          "alpha 1e-4 and 1e-3: second halves gain 0.0025 ng per collision on average, not "
          "eroded: disagrees (%g, %s)", c ? c->ours : NAN, c ? c->verdict : "?");

    /* The reasons of the disagreeing rows.  With no outcome rows given the
     * learning rows' campaign is smaller than the paper's: size; the growth
     * row without the runs' query counts: stands. */
    c = find(r, "LossMAE");
    CHECK(c && !strcmp(c->reason, "size"), "loss MAE disagrees, 0 outcome rows < %ld: size (%s)",
          p.claims_paper_collisions, c ? c->reason : "?");
    c = find(r, "ErosionMidAlpha");
    CHECK(c && !strcmp(c->reason, "stands") && isnan(c->outside),
          "erosion disagrees, no query counts: stands (%s)", c ? c->reason : "?");
    c = find(r, "GainMAE");
    CHECK(c && !strcmp(c->reason, "agrees"), "gain MAE agrees: agrees (%s)", c ? c->reason : "?");
    {
        mlclaims_input dg = in;
        double rn[NR], ro[NR], gy2[NG];
        for (int i = 0; i < NR; i++) {
            rn[i] = 100;
            /* alpha 1e-4 (runs 20-29) queried outside in 80 of 100, 1e-3 in 30 */
            ro[i] = i / 10 == 2 ? 80 : i / 10 == 3 ? 30 : 0;
        }
        for (int i = 0; i < NG; i++) gy2[i] = i == 7 ? 9.0 : gy[i];
        dg.run_collisions = rn;
        dg.run_outside = ro;
        dg.n_rows = 10000;
        dg.gain_y = gy2;
        dg.proj_mass_max = 9.5;   /* ng: no gain can reach 20.8 */
        claims_row rd[CLAIMS_MAX];
        CHECK(mlclaims_evaluate(&p, &dg, rd, &e) == ERR_OK, "evaluate the diagnosis input");
        c = find(rd, "ErosionMidAlpha");
        CHECK(c && fabs(c->outside - 0.55) < 1e-12 && !strcmp(c->reason, "domain"),
              "alpha 1e-4 and 1e-3: 110 of 200 queries outside > 0.5: domain (%g, %s)",
              c ? c->outside : NAN, c ? c->reason : "?");
        c = find(rd, "GainMax");
        CHECK(c && !strcmp(c->verdict, "disagrees") && !strcmp(c->reason, "library"),
              "largest gain 9 ng, heaviest projectile 9.5 ng < 20.8: library (%s)",
              c ? c->reason : "?");
        c = find(rd, "LossMAE");
        CHECK(c && !strcmp(c->reason, "stands"),
              "loss MAE disagrees with 10000 outcome rows: stands (%s)", c ? c->reason : "?");
        c = find(rd, "GrowthLowAlpha");
        CHECK(c && c->outside == 0 && !strcmp(c->reason, "agrees"),
              "alpha <= 1e-5: no query outside, agrees (%g)", c ? c->outside : NAN);
        /* below the threshold: the growth row stands */
        for (int i = 0; i < NR; i++) ro[i] = i / 10 == 2 ? 40 : 0;
        CHECK(mlclaims_evaluate(&p, &dg, rd, &e) == ERR_OK, "evaluate");
        c = find(rd, "ErosionMidAlpha");
        CHECK(c && fabs(c->outside - 0.2) < 1e-12 && !strcmp(c->reason, "stands"),
              "40 of 200 queries outside, below 0.5: stands (%s)", c ? c->reason : "?");
        c = find(rd, "GainMax");
        CHECK(c && c->note && strstr(c->note, "\\MLClaimsGainMaxAllNg"),
              "the disagreeing largest gain cites the whole table's largest gain");
        /* the energy ranked second behind the speed, a factor of it: proxy;
         * behind the porosity: not a factor, the campaign is large: stands */
        double imp2[4] = {0.5, 0.3, 0.1, 0.1}, imp3[4] = {0.1, 0.3, 0.5, 0.1};
        dg.importance = imp2;
        CHECK(mlclaims_evaluate(&p, &dg, rd, &e) == ERR_OK, "evaluate");
        c = find(rd, "KEFirst");
        CHECK(c && c->ours == 2 && !strcmp(c->verdict, "disagrees") &&
                  !strcmp(c->reason, "proxy") && c->note,
              "ke second behind speed: proxy (%s)", c ? c->reason : "?");
        dg.importance = imp3;
        CHECK(mlclaims_evaluate(&p, &dg, rd, &e) == ERR_OK, "evaluate");
        c = find(rd, "KEFirst");
        CHECK(c && c->ours == 2 && !strcmp(c->reason, "stands"),
              "ke second behind porosity0, 10000 rows: stands (%s)", c ? c->reason : "?");
        dg.importance = imp;
        /* the library bound only where the heaviest projectile is lighter */
        dg.proj_mass_max = 54;
        CHECK(mlclaims_evaluate(&p, &dg, rd, &e) == ERR_OK, "evaluate");
        c = find(rd, "GainMax");
        CHECK(c && !strcmp(c->reason, "stands"),
              "largest gain 9 ng, heaviest projectile 54 ng: stands (%s)", c ? c->reason : "?");
    }

    /* Untestable: too few runs; a feature list without ke. */
    mlclaims_input few = in;
    few.n_runs = 15;   /* 10 at 1e-6, 5 at 1e-5: none at 1e-3 or above */
    const char *noke[4] = {"speed", "proj_mass", "porosity0", "angle"};
    few.feature = noke;
    CHECK(mlclaims_evaluate(&p, &few, r2, &e) == ERR_OK, "evaluate the small input");
    c = find(r2, "StallMidAlpha");
    CHECK(c && c->n == 0 && !strcmp(c->verdict, "untestable") && c->n_needed == p.claims_min_n,
          "no run at alpha = 1e-3: untestable, needs %ld (%s)", p.claims_min_n,
          c ? c->verdict : "?");
    c = find(r2, "KEFirst");
    CHECK(c && isnan(c->ours) && !strcmp(c->verdict, "untestable"),
          "no ke feature: rank undefined, untestable");
    /* Reproducible; a different seed moves the intervals, not the values. */
    CHECK(mlclaims_evaluate(&p, &in, r2, &e) == ERR_OK && memcmp(r, r2, mlclaims_ndefs * sizeof *r) == 0,
          "the same input twice: the same rows bit for bit");
    p.claims_seed += 1;
    mlclaims_evaluate(&p, &in, r2, &e);
    int same_values = 1, moved = 0;
    for (size_t k = 0; k < mlclaims_ndefs; k++) {
        same_values &= r[k].ours == r2[k].ours || (isnan(r[k].ours) && isnan(r2[k].ours));
        moved += r[k].lo != r2[k].lo;
    }
    CHECK(same_values && moved > 0, "another seed: the same values, %d intervals moved", moved);
    for (size_t k = 0; k < mlclaims_ndefs; k++)
        CHECK(!(r[k].lo > r[k].ours) && !(r[k].hi < r[k].ours), "%s: interval [%g, %g] holds %g",
              r[k].id, r[k].lo, r[k].hi, r[k].ours);
    CHECK_DONE();
}
