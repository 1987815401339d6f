/* The growth Monte Carlo: library order and nearest match, the power-law
 * population, Gillespie waiting times (exponential with the right mean, KS)
 * and partners (in proportion to their rates, chi-square), exactly linear
 * growth under a constant +1 ng predictor, the clip at zero rim mass, the
 * porosity share, the shell geometry, and thread-count independence.
 * With "--write-library PATH" it only writes the small test library (used by
 * tests/test_grow_cli.sh) and exits. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_sort.h>

#include "check.h"
#include "grow.h"
#include "rng.h"


#define TEST_RHO 1000.0  /* kg/m^3, ice monomers */
#define TEST_NMONO 30    /* monomer radii log-spaced over 0.47-51 um */

/* A small library: 30 single monomers and 10 eight-monomer clusters whose
 * R_sigma is 1.6 times the monomer radius, in scrambled order. */
static int make_library(projectiles_t *p, err_t *e)
{
    projectiles_init(p);
    p->density = TEST_RHO;
    double pos[8 * 3] = {0}, rad[8];
    for (int i = 0; i < TEST_NMONO; i++) {
        int k = (i * 7) % TEST_NMONO;  /* scrambled: the library is sorted by grow */
        double r = 0.47e-6 * pow(51.0 / 0.47, k / (TEST_NMONO - 1.0));
        rad[0] = r;
        ERR_TRY(projectiles_append(p, pos, rad, 1, PROJ_MONOMER, k, 4.0 / 3.0 * M_PI * r * r * r * TEST_RHO,
                                   r, sqrt(0.6) * r, e));
    }
    for (int i = 0; i < 10; i++) {
        double r = 0.5e-6 * pow(2.0, i / 2.0);
        for (int q = 0; q < 8; q++) {
            rad[q] = r;
            pos[3 * q] = ((q & 1) ? 1 : -1) * r;
            pos[3 * q + 1] = ((q & 2) ? 1 : -1) * r;
            pos[3 * q + 2] = ((q & 4) ? 1 : -1) * r;
        }
        ERR_TRY(projectiles_append(p, pos, rad, 8, PROJ_BPCA, 100 + i,
                                   8 * 4.0 / 3.0 * M_PI * r * r * r * TEST_RHO, 1.6 * r, 1.7 * r, e));
    }
    return ERR_OK;
}

static void defaults(grow_params *p)
{
    err_t e = {0};
    memset(p, 0, sizeof *p);
    conf_defaults(&grow_schema, p, &e);
    snprintf(p->alphas, sizeof p->alphas, "1e-4");
    p->collisions = 2000;
    p->realisations = 1;
    p->count = 100000;
    grow_setup(p, &e);
}

/* Rates n_j C_j of the state (rim mass m, porosity phi) computed here, from the
 * formulas, for the population the run drew (the first draws of its stream). */
static double rates(const grow_params *p, const grow_library *L, const disk_state *d,
                    double m, double phi, long *per, double *w, uint64_t stream)
{
    err_t e = {0};
    gsl_rng *r = rng_stream((uint64_t)p->seed, "grow", stream, &e);
    memset(per, 0, L->n * sizeof *per);
    grow_population(L, p, r, per);
    gsl_rng_free(r);
    double mdust = 0;
    for (size_t j = 0; j < L->n; j++) mdust += per[j] * L->mass[j];
    double V = mdust / (p->dust_to_gas * d->rho_g);
    double R = grow_radius(p, m, phi);
    double M = 4.0 / 3.0 * M_PI * pow(p->ch_radius, 3) * p->ch_density + m;
    double st = disk_stokes(d, M, M_PI * R * R);
    turb_env t;
    turb_env_init(&t, d, p->alpha[0], p->vg_factor, p->brownian, &e);
    const turb_formula *f = turb_find(p->velocity);
    double total = 0;
    for (size_t j = 0; j < L->n; j++) {
        w[j] = per[j] * M_PI * pow(R + L->r_sigma[j], 2) * turb_speed(f, &t, st, L->stokes[j], M, L->mass[j]) / V;
        total += w[j];
    }
    return total;
}

static int run_one(const grow_params *p, const grow_library *L, const disk_state *d,
                   grow_series *s, err_t *e)
{
    predict_params pp = {.const_dmass = p->const_dmass, .const_dthickness = p->const_dthickness,
                         .const_dporosity = p->const_dporosity};
    predict_model pm;
    ERR_TRY(predict_open(&pm, p->predictor, &pp, e));
    grow_ctx c = {p, L, d, turb_find(p->velocity), &pm, NULL};
    int st = grow_run(&c, 0, 0, s, e);
    predict_close(&pm);
    return st;
}

/* grow_mechanism on two hand-made runs of alpha 1e-3 and one of 1e-2 (to
 * be skipped): shares and means known by hand. */
static void test_mechanism(void)
{
    double speed[3][4] = {{1, 2, 3, 4}, {5, 6, 7, 8}, {100, 100, 100, 100}};
    double ke[3][4] = {{1e-15, 4e-15, 2e-15, 3e-15}, {5e-15, 6e-15, 7e-15, 8e-15}, {1, 1, 1, 1}};
    double pred[3][4] = {{2e-12, -1e-12, 4e-12, -3e-12}, {6e-12, 0, -5e-12, 0}, {9, 9, 9, 9}};
    double app[3][4] = {{2e-12, -1e-12, 4e-12, -3e-12}, {6e-12, 0, -5e-12, 0}, {9, 9, 9, 9}};
    double por[3][4] = {{0.8, 0.8, 0.6, 0.6}, {0.7, 0.7, 0.7, 0.7}, {0, 0, 0, 0}};
    int32_t gain[3][4] = {{1, 0, 1, 0}, {1, 1, 0, 0}, {1, 1, 1, 1}};
    int32_t clip[3][4] = {{0, 0, 0, 1}, {0, 0, 0, 0}, {0, 0, 0, 0}};
    int64_t out[3][4] = {{1, 0, 0, 0}, {2, 4, 0, 0}, {0, 0, 0, 0}};
    grow_series s[3];
    memset(s, 0, sizeof s);
    for (int k = 0; k < 3; k++) {
        s[k].alpha = k < 2 ? 1e-3 : 1e-2;
        s[k].n = k == 1 ? 2 : 4;   /* the second run stopped after two collisions */
        s[k].speed = speed[k];
        s[k].ke = ke[k];
        s[k].dmass_pred = pred[k];
        s[k].dmass = app[k];
        s[k].porosity = por[k];
        s[k].gain = gain[k];
        s[k].clip = clip[k];
        s[k].outside_mask = out[k];
    }
    err_t e = {0};
    grow_mech m;
    CHECK(grow_mechanism(s, 3, 1e-3, &m, &e) == ERR_OK, "grow_mechanism (%s)", e.msg);
    /* six collisions: speeds 1 2 3 4 5 6; gains 2, 4, 6, 0 (1e-12 kg); losses -1, -3 */
    CHECK(m.runs == 2 && m.collisions == 6, "two runs of alpha 1e-3, 6 collisions (%zu, %zu)",
          m.runs, m.collisions);
    CHECK_CLOSE(m.speed_mean, 3.5, 1e-15, 0, "mean speed");
    CHECK_CLOSE(m.ke_median, 3.5e-15, 1e-12, 0, "median KE of 1 2 3 4 5 6 (1e-15 J)");
    CHECK_CLOSE(m.loss_share, 2.0 / 6, 1e-15, 0, "2 of 6 called a loss");
    CHECK_CLOSE(m.gain_mean, 3e-12, 1e-12, 0, "mean gain (2 + 4 + 6 + 0) / 4");
    CHECK_CLOSE(m.loss_mean, -2e-12, 1e-12, 0, "mean loss (-1 - 3) / 2");
    CHECK_CLOSE(m.net_mean, 8e-12 / 6, 1e-12, 0, "mean change per collision 8 / 6");
    CHECK_CLOSE(m.clipped_share, 1.0 / 6, 1e-15, 0, "1 of 6 clipped");
    CHECK_CLOSE(m.outside_share, 3.0 / 6, 1e-15, 0, "3 of 6 outside the training range");
    CHECK_CLOSE(m.porosity_mean, (0.8 + 0.8 + 0.6 + 0.6 + 0.7 + 0.7) / 6, 1e-15, 0,
                "mean porosity");
    CHECK(grow_mechanism(s, 3, 1e-5, &m, &e) == ERR_OK && m.runs == 0 && m.collisions == 0 &&
              isnan(m.loss_share) && isnan(m.gain_mean) && isnan(m.ke_median),
          "an alpha without runs: 0 collisions, NaN means");
    s[2].alpha = 1e-3;
    gain[2][0] = gain[2][1] = gain[2][2] = gain[2][3] = 0;
    CHECK(grow_mechanism(s, 3, 1e-3, &m, &e) == ERR_OK && m.collisions == 10 &&
              fabs(m.loss_share - 0.6) < 1e-15,
          "a third run of that alpha, all losses: 6 of 10 (%g)", m.loss_share);
}

int main(int argc, char **argv)
{
    err_t e = {0};
    projectiles_t proj;
    if (make_library(&proj, &e) != ERR_OK) {
        printf("not ok 1 - library: %s\n", e.msg);
        return 1;
    }
    if (argc == 3 && strcmp(argv[1], "--write-library") == 0) {
        h5io_prov prov = {"test_grow", "0000000000000000", NULL, 0, NULL};
        int st = projectiles_write(&proj, argv[2], &prov, &e);
        if (st) fprintf(stderr, "test_grow: %s\n", e.msg);
        projectiles_free(&proj);
        return st;
    }

    grow_params p;
    defaults(&p);
    disk_state d;
    disk_at(&p.disk, &d, &e);
    grow_library L;
    CHECK(grow_library_init(&L, &proj, &d, &e) == ERR_OK, "library loads (%s)", e.msg);
    int sorted = 1;
    for (size_t j = 1; j < L.n; j++) sorted &= L.r_sigma[j - 1] <= L.r_sigma[j];
    CHECK(L.n == 40 && sorted, "library sorted by R_sigma (%zu rows)", L.n);
    CHECK(proj.r_sigma[L.index[0]] == L.r_sigma[0] && proj.mass[L.index[7]] == L.mass[7],
          "library keeps each row's file index");
    CHECK(grow_nearest(&L, 1e-9) == 0 && grow_nearest(&L, 1.0) == L.n - 1, "nearest clamps at ends");
    int near_ok = 1;
    for (size_t j = 0; j + 1 < L.n; j++) {
        double gm = sqrt(L.r_sigma[j] * L.r_sigma[j + 1]);  /* log midpoint */
        if (L.r_sigma[j + 1] > L.r_sigma[j] * 1.0001)
            near_ok &= grow_nearest(&L, gm * 0.999) == j && grow_nearest(&L, gm * 1.001) == j + 1;
    }
    CHECK(near_ok, "nearest in log R_sigma switches at the geometric midpoint");

    /* The population follows n(r) ~ r^-3.5 at the library's resolution: the share
     * of particles mapped below the log midpoint of two monomer rows vs the CDF. */
    {
        long *per = calloc(L.n, sizeof *per);
        gsl_rng *r = rng_stream(7, "test", 0, &e);
        grow_population(&L, &p, r, per);
        gsl_rng_free(r);
        long tot = 0, below = 0;
        size_t cut = 12;
        double rc = sqrt(L.r_sigma[cut] * L.r_sigma[cut + 1]);
        for (size_t j = 0; j < L.n; j++) {
            tot += per[j];
            if (j <= cut) below += per[j];
        }
        double s = 1 - p.slope;
        double want = (pow(rc, s) - pow(p.r_min, s)) / (pow(p.r_max, s) - pow(p.r_min, s));
        double sig = sqrt(want * (1 - want) / tot);
        CHECK(tot == p.count && fabs((double)below / tot - want) < 5 * sig,
              "population: share below %.3g um = %.4f, power law %.4f (5 sigma %.4f)", rc * 1e6,
              (double)below / tot, want, 5 * sig);
        free(per);
    }

    /* Gillespie: a predictor that always loses a little from a bare chondrule
     * leaves the state and the population unchanged (the loss is clipped), so
     * every waiting time is exponential with the same rate, and every partner is
     * drawn with probability n_j C_j / sum. */
    {
        grow_params q = p;
        q.const_dmass = -1e-30;
        grow_series s;
        CHECK(run_one(&q, &L, &d, &s, &e) == ERR_OK && s.n == (size_t)q.collisions,
              "frozen-state run (%s)", e.msg);
        long *per = calloc(L.n, sizeof *per);
        double *w = calloc(L.n, sizeof *w);
        double total = rates(&q, &L, &d, 0.0, q.porosity0, per, w, 0);
        size_t n = s.n;
        double *dt = malloc(n * sizeof *dt), mean = 0;
        for (size_t i = 0; i < n; i++) {
            dt[i] = s.time[i] - (i ? s.time[i - 1] : 0.0);
            mean += dt[i] / n;
        }
        CHECK(fabs(mean * total - 1) < 4 / sqrt((double)n),
              "mean waiting time x total rate = %.4f (1 +- %.3f)", mean * total, 4 / sqrt((double)n));
        gsl_sort(dt, 1, n);
        double D = 0;
        for (size_t i = 0; i < n; i++) {
            double F = gsl_cdf_exponential_P(dt[i], 1.0 / total);
            D = fmax(D, fmax(fabs(F - (double)i / n), fabs((double)(i + 1) / n - F)));
        }
        /* Kolmogorov distribution: P(sqrt(n) D > 1.95) = 0.001. */
        CHECK(sqrt((double)n) * D < 1.95, "waiting times exponential: KS sqrt(n) D = %.3f < 1.95",
              sqrt((double)n) * D);
        /* Partners: chi-square over rows, pooling rows expected below 5. */
        double *obs = calloc(L.n, sizeof *obs);
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j < L.n; j++)
                if (L.index[j] == s.projectile[i]) obs[j]++;
        double chi = 0, po = 0, pe = 0;
        int dof = -1;
        for (size_t j = 0; j < L.n; j++) {
            double ex = n * w[j] / total;
            if (ex >= 5) {
                chi += (obs[j] - ex) * (obs[j] - ex) / ex;
                dof++;
            } else {
                po += obs[j];
                pe += ex;
            }
        }
        if (pe > 0) {
            chi += (po - pe) * (po - pe) / pe;
            dof++;
        }
        double pval = gsl_cdf_chisq_Q(chi, dof);
        CHECK(dof >= 5 && pval > 1e-3, "partners in proportion to rates: chi2 %.1f, dof %d, p %.3f",
              chi, dof, pval);
        CHECK(s.clipped == (long)n && s.rim_mass[n - 1] == 0.0, "every loss from a bare rim clipped");
        free(obs);
        free(dt);
        free(per);
        free(w);
        grow_series_free(&s);
    }

    /* grow_select on fixed weights: chi-square over 1e5 draws. */
    {
        double w[6] = {1, 0, 3, 0.5, 5, 0.5}, tot = 10, cnt[6] = {0};
        gsl_rng *r = rng_stream(3, "test", 1, &e);
        int n = 100000;
        for (int i = 0; i < n; i++) cnt[grow_select(w, 6, tot, gsl_rng_uniform(r))]++;
        gsl_rng_free(r);
        double chi = 0;
        for (int j = 0; j < 6; j++)
            if (w[j] > 0) chi += pow(cnt[j] - n * w[j] / tot, 2) / (n * w[j] / tot);
        CHECK(cnt[1] == 0 && cnt[3] > 0 && gsl_cdf_chisq_Q(chi, 3) > 1e-3,
              "grow_select: zero-rate rows never chosen, chi2 %.2f (3 dof)", chi);
        CHECK(grow_select(w, 6, tot, 0.0) == 0 && grow_select(w, 6, tot, 0.9999999999) == 5,
              "grow_select at both ends");
    }

    /* +1 ng per collision: exactly linear growth. */
    {
        grow_params q = p;
        q.const_dmass = 1e-12;
        grow_series s;
        CHECK(run_one(&q, &L, &d, &s, &e) == ERR_OK, "constant +1 ng run (%s)", e.msg);
        double worst = 0;
        int mono = 1;
        for (size_t i = 0; i < s.n; i++) {
            worst = fmax(worst, fabs(s.rim_mass[i] - (i + 1) * 1e-12) / ((i + 1) * 1e-12));
            if (i) mono &= s.time[i] > s.time[i - 1] && s.thickness[i] > s.thickness[i - 1];
        }
        CHECK(s.n == 2000 && worst < 1e-12, "mass after n collisions = n ng (worst rel. error %.2g)",
              worst);
        CHECK(mono, "time and thickness increase");
        double R = q.ch_radius, h = s.thickness[s.n - 1], phi = s.porosity[s.n - 1];
        double mshell = q.grain_density * (1 - phi) * 4.0 / 3.0 * M_PI * (pow(R + h, 3) - pow(R, 3));
        CHECK_CLOSE(mshell, s.rim_mass[s.n - 1], 1e-9, 0, "thickness: uniform shell holds the rim mass");
        CHECK(s.clipped == 0 && phi == q.porosity0, "no clip, porosity unchanged");
        grow_series_free(&s);
    }

    /* Porosity: rim.model = shell moves the rim porosity by the pile's share of
     * the surface, rim.model = paper by the pile's whole change. */
    {
        grow_params q = p;
        q.collisions = 1;
        q.const_dporosity = -0.2;
        snprintf(q.rim_model, sizeof q.rim_model, "shell");
        CHECK(grow_setup(&q, &e) == ERR_OK, "rim.model = shell");
        grow_series s;
        run_one(&q, &L, &d, &s, &e);
        double f = q.pile_radius * q.pile_radius / (4 * q.ch_radius * q.ch_radius);
        CHECK_CLOSE(s.porosity[0], q.porosity0 - 0.2 * f, 1e-14, 0, "shell: porosity += f_patch dporosity");
        grow_series_free(&s);
        snprintf(q.rim_model, sizeof q.rim_model, "paper");
        CHECK(grow_setup(&q, &e) == ERR_OK && q.porosity_share == 1, "rim.model = paper");
        run_one(&q, &L, &d, &s, &e);
        CHECK_CLOSE(s.porosity[0], q.porosity0 - 0.2, 1e-14, 0, "paper: porosity += dporosity");
        CHECK(s.outside == 0 && s.outside_mask[0] == 0,
              "the constant predictor has no training domain: nothing flagged");
        grow_series_free(&s);
        snprintf(q.rim_model, sizeof q.rim_model, "patchwork");
        err_clear(&e);
        CHECK(grow_setup(&q, &e) == ERR_INPUT && strstr(e.msg, "rim.model") &&
                  strstr(e.msg, "patchwork"), "an unknown rim model is refused (%s)", e.msg);
        snprintf(q.rim_model, sizeof q.rim_model, "shell");
        grow_setup(&q, &e);
        q.collisions = 50;
        q.const_dporosity = -1.0;
        q.pile_radius = 2 * q.ch_radius;  /* f_patch = 1: clip at porosity_min */
        grow_setup(&q, &e);
        run_one(&q, &L, &d, &s, &e);
        CHECK(s.porosity[s.n - 1] == q.porosity_min, "porosity clipped at porosity_min");
        grow_series_free(&s);
    }

    /* Sticking particles leave: with N = 50 and every collision a gain, the dust runs out. */
    {
        grow_params q = p;
        q.count = 50;
        q.collisions = 500;
        grow_series s;
        run_one(&q, &L, &d, &s, &e);
        CHECK(s.n == 50 && s.stop == GROW_STOP_EMPTY, "50 particles, 50 sticking collisions, then empty");
        grow_series_free(&s);
        q.count = 100000;
        q.t_max = 1e-300;
        run_one(&q, &L, &d, &s, &e);
        CHECK(s.n == 0 && s.stop == GROW_STOP_TIME, "time limit stops before the first collision");
        grow_series_free(&s);
    }

    /* The OC07 formula and the reduced-mass KE option. */
    {
        grow_params q = p;
        q.collisions = 20;
        snprintf(q.velocity, sizeof q.velocity, "ormel_cuzzi");
        snprintf(q.ke_mode, sizeof q.ke_mode, "reduced");
        grow_series s;
        run_one(&q, &L, &d, &s, &e);
        double M = 4.0 / 3.0 * M_PI * pow(q.ch_radius, 3) * q.ch_density;
        double mu = M * s.dust_mass[0] / (M + s.dust_mass[0]);
        CHECK_CLOSE(s.ke[0], 0.5 * mu * s.speed[0] * s.speed[0], 1e-14, 0, "KE = 1/2 mu v^2 option");
        grow_series_free(&s);
    }

    /* Thread-count independence of grow_run_all. */
    {
        grow_params q = p;
        snprintf(q.alphas, sizeof q.alphas, "1e-6,1e-3,1e-1");
        q.realisations = 3;
        q.collisions = 300;
        q.count = 5000;
        grow_setup(&q, &e);
        predict_params pp = {.const_dmass = 1e-13};
        predict_model pm;
        predict_open(&pm, "constant", &pp, &e);
        grow_ctx c = {&q, &L, &d, turb_find(q.velocity), &pm, NULL};
        grow_series a[9], b[9];
        omp_set_num_threads(1);
        int s1 = grow_run_all(&c, a, &e);
        omp_set_num_threads(2);
        int s2 = grow_run_all(&c, b, &e);
        int same = s1 == ERR_OK && s2 == ERR_OK;
        for (int i = 0; i < 9 && same; i++)
            same = a[i].n == b[i].n && !memcmp(a[i].time, b[i].time, a[i].n * sizeof(double)) &&
                   !memcmp(a[i].projectile, b[i].projectile, a[i].n * sizeof(int64_t));
        CHECK(same, "1 and 2 threads give identical series");
        CHECK(a[0].seed == rng_stream_seed(1, "grow", 0) && a[4].seed == rng_stream_seed(1, "grow", 1001),
              "realisation k of alpha i uses stream 1000 i + k");
        CHECK(a[0].time[299] > a[6].time[299],
              "weak turbulence: slower collisions (t_300 = %.3g s at 1e-6, %.3g s at 0.1)",
              a[0].time[299], a[6].time[299]);
        for (int i = 0; i < 9; i++) {
            grow_series_free(&a[i]);
            grow_series_free(&b[i]);
        }
        predict_close(&pm);
    }

    /* Setup errors. */
    {
        /* an empty entry was dropped by strtok, 0x1p-10 read as hex: both refused now */
        const char *bad[][2] = {{"run.alphas", "1e-6,x"}, {"run.alphas", "0"}, {"run.alphas", ""},
                                {"predictor.name", "nope"}, {"dust.r_min", "1e-4"},
                                {"run.alphas", "1e-6,,1e-3"}, {"run.alphas", "1e-6,0x1p-10"}};
        for (int i = 0; i < 7; i++) {
            grow_params q;
            defaults(&q);
            char as[300];
            snprintf(as, sizeof as, "%s=%s", bad[i][0], bad[i][1]);
            err_clear(&e);
            int st = conf_set(&grow_schema, &q, as, &e);
            if (st == ERR_OK) st = grow_setup(&q, &e);
            CHECK(st == ERR_INPUT && strstr(e.msg, bad[i][0]), "setup refuses %s: %s", as, e.msg);
        }
        predict_model pm;
        predict_params pp = {0};
        err_clear(&e);
        CHECK(predict_open(&pm, "forest", &pp, &e) == ERR_INPUT, "no forest row yet: %s", e.msg);
    }
    grow_library_free(&L);
    projectiles_free(&proj);
    test_mechanism();
    CHECK_DONE();
}
