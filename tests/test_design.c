/* test_design: the campaign's stratified sampling design in log KE and its
 * design weights (src/campaign/design.h).
 *
 * The central check (issue 13): a stratified campaign, reweighted to the
 * log-uniform speed law, recovers an unstratified campaign's binned means
 * within their errors, and reweighted to uniform speeds recovers the
 * unstratified campaign reweighted the same way.  The "outcome" is a
 * synthetic function of the drawn inputs (KE, projectile kind, angle) plus
 * noise, so that the test needs no DEM run: what is tested is the draw and
 * the weights, not the engine. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "check.h"
#include "design.h"
#include "stats.h"

enum { NPROJ = 24, NDRAW = 24000, NBIN = 10 };

/* A library of monomers and aggregates of 1 um ice grains, masses spread
 * over three decades, so that each KE decade mixes kinds differently. */
static void make_projectiles(projectiles_t *p, int64_t *kind, int64_t *count, double *mass,
                             double *rs)
{
    memset(p, 0, sizeof *p);
    const double m1 = 4.0 / 3.0 * M_PI * 1e-18 * 917; /* kg, a 1 um ice monomer */
    for (int j = 0; j < NPROJ; j++) {
        int mono = j < NPROJ / 2;
        kind[j] = mono ? PROJ_MONOMER : PROJ_BPCA;
        count[j] = mono ? 1 : (int64_t)pow(10, 3.0 * (j - NPROJ / 2 + 1) / (NPROJ / 2));
        mass[j] = m1 * (double)count[j] * (mono ? 1 + 0.1 * j : 1);
        rs[j] = 1e-6 * cbrt((double)count[j]);
    }
    p->nproj = NPROJ;
    p->kind = kind;
    p->count = count;
    p->mass = mass;
    p->r_sigma = rs;
}

/* The synthetic outcome of a record: smooth in log KE, offset by kind and
 * angle, plus reproducible noise of sd 0.3 from the collision's seed. */
static double outcome_of(const record_t *r)
{
    double u1 = ((double)((uint64_t)r->seed % 1000003) + 0.5) / 1000003.0;
    double u2 = ((double)(((uint64_t)r->seed >> 20) % 999983) + 0.5) / 999983.0;
    double noise = 0.3 * sqrt(-2 * log(u1)) * cos(2 * M_PI * u2);
    return 0.4 * log10(r->ke) + (r->proj_kind == PROJ_MONOMER ? 1.0 : 0.0) +
           0.8 * r->angle + noise;
}

typedef struct {
    double sw, sw2, swy, swyy; /* sums of w, w^2, w y, w y^2 */
    long n;
} wsum;

static void wsum_add(wsum *s, double w, double y)
{
    s->sw += w;
    s->sw2 += w * w;
    s->swy += w * y;
    s->swyy += w * y * y;
    s->n++;
}

/* Weighted mean and its standard error (ratio estimator); sd^2 weighted. */
static void wsum_mean(const wsum *s, double *mean, double *se)
{
    *mean = s->swy / s->sw;
    double var = s->swyy / s->sw - *mean * *mean;
    *se = sqrt(var * s->sw2) / s->sw;
}

static int draw_all(const char *edges, const char *counts, long n, const collide_params *P,
                    const piles_t *piles, const projectiles_t *proj, record_t *rows)
{
    char a[CONF_STR_MAX + 16], b[CONF_STR_MAX + 16], c[32];
    snprintf(a, sizeof a, "strata_ke=%s", edges);
    snprintf(b, sizeof b, "strata_counts=%s", counts);
    snprintf(c, sizeof c, "collisions=%ld", n);
    cli_sets sets = {{a, b, c, "seed=77"}, 4};
    campaign_params C;
    err_t e = {0};
    if (campaign_load(NULL, &sets, &C, &e)) {
        printf("# campaign_load: %s\n", e.msg);
        return 1;
    }
    collide_input in;
    for (long i = 0; i < n; i++)
        if (campaign_draw(&C, P, piles, proj, i, &in, &rows[i], &e)) {
            printf("# campaign_draw %ld: %s\n", i, e.msg);
            return 1;
        }
    return 0;
}

static void setup_errors(void)
{
    design_t d;
    err_t e = {0};
    struct { const char *edges, *counts; long n; const char *want; } bad[] = {
        {"1e-16 1e-12", "none", 10, "give both or neither"},
        {"1e-16 1e-12 1e-13", "5 5", 10, "edges must increase"},
        {"0 1e-12", "10", 10, "is not positive"},
        {"1e-16 1e-12", "5 5", 10, "2 counts for 1 strata"},
        {"1e-16 1e-12 1e-8", "5 6", 10, "add up to 11"},
        {"1e-16 1e-12 1e-8", "5 4.5", 10, "not a positive whole number"},
        {"1e-16 1e-12 1e-8", "5 0", 5, "not a positive whole number"},
        {"1e-16 x", "5", 5, "is not a list of numbers"},
        {"1e-16", "5", 5, "needs at least two edges"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        err_clear(&e);
        int st = design_setup(&d, "campaign.conf", bad[k].edges, bad[k].counts, bad[k].n, 0.01,
                              100, &e);
        CHECK(st == ERR_INPUT && strstr(e.msg, bad[k].want) && strstr(e.msg, "campaign.conf"),
              "strata '%s' / '%s': refused naming the file (%s)", bad[k].edges, bad[k].counts,
              e.msg);
    }
    err_clear(&e);
    CHECK(design_setup(&d, "x", "1e-16 1e-12 1e-8", "3 7", 10, 0.01, 100, &e) == ERR_OK &&
              design_stratum(&d, 0) == 0 && design_stratum(&d, 2) == 0 &&
              design_stratum(&d, 3) == 1 && design_stratum(&d, 9) == 1,
          "collisions 0-2 in stratum 0, 3-9 in stratum 1");
    design_t u;
    design_setup(&u, "x", "none", "none", 10, 0.01, 100, &e);
    CHECK(design_stratum(&u, 5) == -1, "unstratified: stratum -1");
    design_weight w = design_weights(&u, -1, 0, 1.0, 0, 0);
    CHECK_CLOSE(w.uniform, log(1e4) / (100 - 0.01), 1e-15, 0,
                "unstratified: uniform weight = f_U / f_L at 1 m/s");
}

int main(void)
{
    setup_errors();

    projectiles_t proj;
    int64_t kind[NPROJ], count[NPROJ];
    double mass[NPROJ], rs[NPROJ];
    make_projectiles(&proj, kind, count, mass, rs);
    piles_t piles;
    memset(&piles, 0, sizeof piles);
    int64_t pcount[1] = {100};
    double por[1] = {0.8}, th[1] = {5e-5}, pm[1] = {1e-12};
    piles.npiles = 1;
    piles.count = pcount;
    piles.porosity = por;
    piles.thickness = th;
    piles.pmass = pm;
    collide_params P;
    memset(&P, 0, sizeof P);
    P.impact_radius = 2e-5;

    /* The library's KE reach at 0.01-100 m/s: 1.9e-19 .. 1.9e-8 J. */
    const char *edges = "1e-19 1e-18 1e-17 1e-16 1e-15 1e-14 1e-13 1e-12 1e-11 1e-10 1e-9 1e-8 1e-7";
    const char *counts = "2000 2000 2000 2000 2000 2000 2000 2000 2000 2000 2000 2000";
    record_t *st = malloc(NDRAW * sizeof *st), *un = malloc(NDRAW * sizeof *un);
    int bad = draw_all(edges, counts, NDRAW, &P, &piles, &proj, st) ||
              draw_all("none", "none", NDRAW, &P, &piles, &proj, un);
    CHECK(!bad, "a stratified and an unstratified campaign of %d draws each", NDRAW);
    if (bad) CHECK_DONE();

    /* Every draw in its stratum, at a speed the campaign allows. */
    double e0[13];
    size_t ne;
    err_t e = {0};
    conf_parse_reals("edges", edges, e0, 13, &ne, &e);
    int inside = 1, pos = 1;
    for (long i = 0; i < NDRAW; i++) {
        long s = st[i].stratum;
        inside &= s == i / 2000 && st[i].ke >= e0[s] && st[i].ke < e0[s + 1] &&
                  st[i].speed >= 0.01 && st[i].speed <= 100;
        pos &= st[i].w_log > 0 && st[i].w_uniform > 0 && isfinite(st[i].w_log);
        pos &= un[i].stratum == -1 && un[i].w_log == 1.0;
    }
    CHECK(inside, "every stratified draw has its stratum's KE and an allowed speed");
    CHECK(pos, "weights positive and finite; unstratified log weights 1");

    /* The weights add up to the campaign size: the strata cover all the KE
     * the library reaches, so the reweighted design is the whole population. */
    double sw = 0, swu = 0, suu = 0;
    for (long i = 0; i < NDRAW; i++) {
        sw += st[i].w_log;
        swu += st[i].w_uniform;
        suu += un[i].w_uniform;
    }
    CHECK(fabs(sw / NDRAW - 1) < 0.05, "mean log weight %.4f = 1 within 5 %%", sw / NDRAW);
    CHECK(fabs(swu / NDRAW - 1) < 0.1 && fabs(suu / NDRAW - 1) < 0.1,
          "mean uniform weight %.4f (stratified), %.4f (unstratified) = 1 within 10 %%",
          swu / NDRAW, suu / NDRAW);

    /* Binned means, one bin per KE decade 1e-18 .. 1e-8 J. */
    wsum sl[NBIN] = {{0}}, su[NBIN] = {{0}}, ul[NBIN] = {{0}}, uu[NBIN] = {{0}};
    wsum hi_s = {0}, hi_u = {0}; /* share above 1e-11 J, uniform speeds */
    for (long i = 0; i < NDRAW; i++) {
        long bs = (long)floor(log10(st[i].ke)) + 18, bu = (long)floor(log10(un[i].ke)) + 18;
        double ys = outcome_of(&st[i]), yu = outcome_of(&un[i]);
        if (bs >= 0 && bs < NBIN) {
            wsum_add(&sl[bs], st[i].w_log, ys);
            wsum_add(&su[bs], st[i].w_uniform, ys);
        }
        if (bu >= 0 && bu < NBIN) {
            wsum_add(&ul[bu], 1.0, yu);
            wsum_add(&uu[bu], un[i].w_uniform, yu);
        }
        wsum_add(&hi_s, st[i].w_uniform, st[i].ke > 1e-11);
        wsum_add(&hi_u, un[i].w_uniform, un[i].ke > 1e-11);
    }
    int nb = 0, agree_log = 1, agree_uni = 1, differs;
    double worst = 0;
    for (int b = 0; b < NBIN; b++) {
        if (ul[b].n < 100 || sl[b].n < 100 || uu[b].n < 100) continue;
        nb++;
        double m1, s1, m2, s2, m3, s3, m4, s4;
        wsum_mean(&sl[b], &m1, &s1);
        wsum_mean(&ul[b], &m2, &s2);
        wsum_mean(&su[b], &m3, &s3);
        wsum_mean(&uu[b], &m4, &s4);
        double z = fabs(m1 - m2) / hypot(s1, s2), zu = fabs(m3 - m4) / hypot(s3, s4);
        worst = fmax(worst, fmax(z, zu));
        agree_log &= z < 4;
        agree_uni &= zu < 4;
        printf("# KE 1e%d J: log %.4f +- %.4f (strat.) vs %.4f +- %.4f; uniform %.4f vs %.4f\n",
               b - 18, m1, s1, m2, s2, m3, m4);
    }
    CHECK(nb >= 8, "%d KE decades with 100 draws in each campaign", nb);
    CHECK(agree_log, "reweighted to log-uniform speeds, the stratified means match the "
                     "unstratified ones within 4 sigma (worst %.2f sigma)", worst);
    CHECK(agree_uni, "reweighted to uniform speeds, both campaigns agree within 4 sigma");

    /* The same through the estimator dustrim-stats uses (stats_binned: the
     * weighted ratio mean and its standard error), and the weights matter
     * inside a bin too: unweighted, the stratified draws over-represent the
     * projectiles that reach a decade only at the edge of their speed range,
     * and some decade's mean moves off the population's. */
    {
        double *x = malloc(2 * NDRAW * sizeof *x), *y = x + NDRAW;
        double *xu = malloc(2 * NDRAW * sizeof *xu), *yu = xu + NDRAW;
        double *w = malloc(NDRAW * sizeof *w);
        for (long i = 0; i < NDRAW; i++) {
            x[i] = st[i].ke;
            y[i] = outcome_of(&st[i]);
            w[i] = st[i].w_log;
            xu[i] = un[i].ke;
            yu[i] = outcome_of(&un[i]);
        }
        double ed[NBIN + 1];
        stats_log_edges(1e-18, 1e-8, NBIN, ed);
        stats_moment mw[NBIN], mn[NBIN], mu[NBIN];
        err_t be = {0};
        int okb = stats_binned(x, y, w, NULL, NDRAW, ed, NBIN, 100, mw, &be) == ERR_OK &&
                  stats_binned(x, y, NULL, NULL, NDRAW, ed, NBIN, 100, mn, &be) == ERR_OK &&
                  stats_binned(xu, yu, NULL, NULL, NDRAW, ed, NBIN, 100, mu, &be) == ERR_OK;
        int agree = okb, nbin = 0;
        double zmax_w = 0, zmax_n = 0;
        for (int b = 0; okb && b < NBIN; b++) {
            if (!isfinite(mw[b].mean) || !isfinite(mu[b].mean)) continue;
            nbin++;
            double zw = fabs(mw[b].mean - mu[b].mean) / hypot(mw[b].sem, mu[b].sem);
            double zn = fabs(mn[b].mean - mu[b].mean) / hypot(mn[b].sem, mu[b].sem);
            agree &= zw < 4;
            zmax_w = fmax(zmax_w, zw);
            zmax_n = fmax(zmax_n, zn);
        }
        CHECK(okb && nbin >= 8 && agree,
              "stats_binned, weighted to log-uniform speeds: %d decades agree with the "
              "unstratified campaign within 4 sigma (worst %.2f)", nbin, zmax_w);
        CHECK(zmax_n > 4, "unweighted, some decade's stratified mean is %.1f sigma off the "
                          "population's (the per-bin check can fail)", zmax_n);
        free(x);
        free(xu);
        free(w);
    }

    /* The weights matter: the stratified campaign's unweighted mean over all
     * its draws is far from the population's. */
    wsum all_s = {0}, all_u = {0}, all_w = {0};
    for (long i = 0; i < NDRAW; i++) {
        wsum_add(&all_s, 1.0, outcome_of(&st[i]));
        wsum_add(&all_w, st[i].w_log, outcome_of(&st[i]));
        wsum_add(&all_u, 1.0, outcome_of(&un[i]));
    }
    double ms, ss, mw, sw_, mu, su_;
    wsum_mean(&all_s, &ms, &ss);
    wsum_mean(&all_w, &mw, &sw_);
    wsum_mean(&all_u, &mu, &su_);
    differs = fabs(ms - mu) / hypot(ss, su_) > 10;
    CHECK(differs && fabs(mw - mu) / hypot(sw_, su_) < 4,
          "campaign mean: unweighted stratified %.3f is off the population's %.3f; weighted "
          "%.3f agrees", ms, mu, mw);
    double fs, es, fu, eu;
    wsum_mean(&hi_s, &fs, &es);
    wsum_mean(&hi_u, &fu, &eu);
    CHECK(fabs(fs - fu) < 4 * hypot(es, eu),
          "share above 1e-11 J at uniform speeds: %.3f +- %.3f (stratified) vs %.3f +- %.3f",
          fs, es, fu, eu);

    /* The exact shares above 1e-11 J (an integral over the speed laws)
     * against the draws: log-uniform directly, uniform through w_uniform. */
    {
        cli_sets sets = {{"collisions=10"}, 1};
        campaign_params C;
        campaign_load(NULL, &sets, &C, &e);
        double sl_ = campaign_share_above(&C, &proj, 1e-11, 0);
        double sx = campaign_share_above(&C, &proj, 1e-11, 1);
        long above = 0;
        for (long i = 0; i < NDRAW; i++) above += un[i].ke > 1e-11;
        double f = (double)above / NDRAW, sf = sqrt(f * (1 - f) / NDRAW);
        CHECK(fabs(f - sl_) < 4 * sf, "share above 1e-11 J, log speeds: exact %.4f, drawn %.4f",
              sl_, f);
        CHECK(fabs(fu - sx) < 4 * eu, "share above 1e-11 J, uniform speeds: exact %.4f, "
              "reweighted %.4f +- %.4f", sx, fu, eu);
        CHECK(fabs(campaign_share_above(&C, &proj, 1e-30, 1) - 1) < 1e-12 &&
                  campaign_share_above(&C, &proj, 1, 0) == 0,
              "every impact above 1e-30 J, none above 1 J");
    }

    /* The draws are reproducible and the unstratified ones are those of a
     * campaign without the strata keys (same variates, same order). */
    record_t again[3];
    draw_all(edges, counts, NDRAW, &P, &piles, &proj, st);
    memcpy(again, st + 5000, sizeof again);
    draw_all(edges, counts, NDRAW, &P, &piles, &proj, st);
    CHECK(memcmp(again, st + 5000, sizeof again) == 0, "stratified draws are reproducible");
    free(st);
    free(un);
    CHECK_DONE();
}
