/* The cost model (src/campaign/cost.h): the fit recovers known coefficients from
 * synthetic records, the held-out score is what it says, the prediction is
 * the lognormal mean, LPT and the makespan give known answers, the model
 * file round-trips, and bad inputs are refused. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "cost.h"
#include "progress.h"

int main(void)
{
    err_t e = {0};
    /* Synthetic records: W = W0 10^(beta.x), cpu = 10^(a) W^b exactly. */
    enum { N = 200 };
    cost_sample s[N];
    const double a = -6.5, b = 0.9, beta[COST_NB] = {-4.0, -0.2, -0.01, 0.5, -0.7, 0.3};
    for (int i = 0; i < N; i++) {
        cost_sample *c = &s[i];
        c->index = i;
        c->f.log_ke = -14.0 + 8.0 * (double)((i * 37) % N) / N;
        c->f.log_nproj = log10(1.0 + (double)((i * 11) % 50));
        c->f.log_w0 = 7.0 + 0.01 * (double)(i % 13);
        c->f.log_npile = 3.0 + 0.1 * (double)((i * 17) % 23);
        c->f.log_tend = -6.0 - 0.5 * (double)(i % 3);
        c->f.active = 1;
        double r = beta[0] + beta[1] * c->f.log_ke + beta[2] * c->f.log_ke * c->f.log_ke +
                   beta[3] * c->f.log_nproj + beta[4] * c->f.log_npile + beta[5] * c->f.log_tend;
        c->particle_steps = pow(10.0, c->f.log_w0 + r);
        c->cpu_s = pow(10.0, a + b * log10(c->particle_steps));
    }
    cost_model M;
    memset(&M, 0, sizeof M);
    CHECK(cost_fit(s, N, &M, &e) == ERR_OK, "fit synthetic records (%s)", e.msg);
    CHECK_CLOSE(M.a, a, 1e-9, 1e-9, "work factor a");
    CHECK_CLOSE(M.b, b, 1e-9, 1e-9, "work factor b");
    for (int c = 0; c < COST_NB; c++) CHECK_CLOSE(M.beta[c], beta[c], 1e-8, 1e-8, "reach beta");
    CHECK(M.nfit == 150 && M.nheld == 50, "every 4th record held out (%ld fitted, %ld held)",
          M.nfit, M.nheld);
    CHECK(M.held_rms < 1e-9 && fabs(M.held_total) < 1e-9, "exact records: no held-out error");

    /* Prediction: the lognormal mean and variance of the scatter. */
    cost_model P = M;
    P.s_work = 0.2;
    P.s_reach = 0.0;
    double mean, var;
    cost_features f = {-10.0, 0.0, 3.0, -6.0, 7.0, 0};  /* every-grain run: W = W0 */
    cost_predict(&P, &f, &mean, &var);
    double mu = a + b * 7.0, sn = 0.2 * log(10.0);
    CHECK_CLOSE(mean, pow(10.0, mu) * exp(0.5 * sn * sn), 1e-12, 0, "lognormal mean");
    CHECK_CLOSE(var, mean * mean * (exp(sn * sn) - 1), 1e-12, 0, "lognormal variance");
    f.active = 1;
    f.log_nproj = 20;  /* a reach above 1 is cut at every grain, every step */
    double m2, v2;
    P.s_work = 0.0;
    cost_predict(&P, &f, &m2, &v2);
    CHECK_CLOSE(m2, pow(10.0, mu), 1e-12, 0, "the reach factor never exceeds 1");

    /* Scatter: a noisy copy gives a held-out error near the noise. */
    for (int i = 0; i < N; i++) s[i].cpu_s *= ((i / 4) % 2) ? 2.0 : 0.5;
    cost_fit(s, N, &M, &e);
    CHECK_CLOSE(M.s_work, log10(2.0), 0.1, 0, "work scatter ~ the +-log10(2) noise");
    CHECK_CLOSE(M.held_rms, log10(2.0), 0.1, 0, "held-out rms ~ the noise");

    /* Too few records. */
    err_clear(&e);
    CHECK(cost_fit(s, 4, &M, &e) == ERR_INPUT && strstr(e.msg, "need at least"),
          "4 records: refused (%s)", e.msg);

    /* LPT: costs 7 5 4 3 3 2 into 2 shards: 7+3+2 = 12 / 5+4+3 = 12. */
    double cost[6] = {3, 7, 2, 5, 3, 4}, load[3];
    long sh[6];
    CHECK(cost_lpt(cost, 6, 2, sh, load, &e) == ERR_OK && load[0] == 12 && load[1] == 12,
          "LPT: 7 5 4 3 3 2 -> 12 + 12 (%g + %g)", load[0], load[1]);
    CHECK(sh[1] == 0 && sh[3] == 1 && sh[5] == 1, "LPT: the costliest to shard 0, then the least loaded");
    cost_interleave(cost, 6, 2, sh, load);
    CHECK(load[0] == 8 && load[1] == 16, "interleave: 3+2+3 / 7+5+4 (%g / %g)", load[0], load[1]);
    /* LPT's bound: within 4/3 of the optimum (here a lower bound, max(total/k, max)). */
    enum { NL = 1000 };
    double *big = malloc(NL * sizeof *big), lk[7], tot = 0, mx = 0;
    long *bs = malloc(NL * sizeof *bs);
    for (int i = 0; i < NL; i++) {
        big[i] = exp(6.0 * (double)((i * 7919) % NL) / NL);  /* heavy-tailed */
        tot += big[i];
        if (big[i] > mx) mx = big[i];
    }
    cost_lpt(big, NL, 7, bs, lk, &e);
    double worst = 0;
    for (int k = 0; k < 7; k++) worst = lk[k] > worst ? lk[k] : worst;
    double lb = tot / 7 > mx ? tot / 7 : mx;
    CHECK(worst <= 4.0 / 3.0 * lb, "LPT of 1000 heavy-tailed costs in 7: %g <= 4/3 x %g", worst, lb);
    CHECK(worst < 1.01 * lb, "and in fact within 1 %% of the bound here");
    free(big);
    free(bs);
    err_clear(&e);
    CHECK(cost_lpt(cost, 6, 0, sh, load, &e) == ERR_INPUT, "0 shards refused");

    /* Makespan: shards in order onto the first free core. */
    double ld[5] = {4, 1, 1, 1, 3};
    CHECK(cost_makespan(ld, 5, 1) == 10, "1 core: the sum");
    CHECK(cost_makespan(ld, 5, 2) == 6, "2 cores: 4 | 1 1 1 3 -> 6 (got %g)", cost_makespan(ld, 5, 2));
    CHECK(cost_makespan(ld, 5, 64) == 4, "more cores than shards: the longest shard");

    /* The model file round-trips and is checked on load. */
    char path[] = "/tmp/dustrim-test-cost-XXXXXX";
    int fd = mkstemp(path);
    close(fd);
    snprintf(M.trained_on, sizeof M.trained_on, "synthetic");
    cost_model R;
    CHECK(cost_save(path, &M, &e) == ERR_OK && cost_load(path, &R, &e) == ERR_OK, "save, load");
    CHECK(R.a == M.a && R.b == M.b && R.beta[3] == M.beta[3] && R.nfit == M.nfit &&
              !strcmp(R.trained_on, "synthetic"),
          "round trip is exact");
    FILE *fp = fopen(path, "w");
    fputs("[cost]\na = 1\n", fp);
    fclose(fp);
    err_clear(&e);
    CHECK(cost_load(path, &R, &e) == ERR_INPUT && strstr(e.msg, "cost.b"),
          "a model file without b: %s", e.msg);
    unlink(path);

    /* The cost-weighted ETA: items of predicted cost 1, 1, 8; two done in
     * 2 s -> 8 s left (by count: 1 s); after a resume the items done before
     * do not count towards the rate. */
    progress_t pg;
    FILE *sink = fopen("/dev/null", "w");
    progress_start(&pg, "test", 3);
    pg.out = sink;
    pg.tty = 0;
    double w[3] = {1, 1, 8};
    CHECK_CLOSE(progress_eta(&pg, 2.0), 0.0, 0, 0, "nothing done: no ETA");
    progress_step(&pg, 2);
    CHECK_CLOSE(progress_eta(&pg, 2.0), 1.0, 1e-12, 0, "by count: 1 item left at 1 item/s");
    progress_weights(&pg, w);
    progress_step(&pg, 2);
    CHECK_CLOSE(progress_eta(&pg, 2.0), 8.0, 1e-12, 0, "cost-weighted: 8 s of cost left at 1/s");
    progress_start(&pg, "test", 3);
    pg.out = sink;
    pg.tty = 0;
    progress_weights(&pg, w);
    progress_resume(&pg, 1);
    progress_step(&pg, 2);
    CHECK_CLOSE(progress_eta(&pg, 0.5), 4.0, 1e-12, 0, "resumed after 1: 1 cost in 0.5 s, 8 left");
    fclose(sink);
    CHECK_DONE();
}
