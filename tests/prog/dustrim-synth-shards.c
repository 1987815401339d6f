/* dustrim-synth-shards: write SYNTHETIC collision shards (schema
 * dustrim-shard v1) for tests and demos of the stats stage and the
 * section-3 figures while no real campaign exists.  Nothing here is
 * simulated: every row is drawn from a made-up response model whose shape
 * only resembles the trends the paper reports (section 3).  Every file
 * carries the root attribute "synthetic" saying so, and dustrim-stats
 * propagates the label into outcomes.h5, the tables, the summary and the
 * figures. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "cli.h"
#include "h5io.h"
#include "outcome.h"
#include "record.h"
#include "rng.h"
#include "stats.h"

static const char *const PROG = "dustrim-synth-shards";
#define USAGE_COLUMN 18 /* where the option descriptions start in --help */
#define SYNTH_LABEL "SYNTHETIC: made by dustrim-synth-shards from a made-up response model, not simulated"

/* The made-up model.  Ranges follow the paper's campaign (section 2.2):
 * KE log-uniform over 1e-16..1e-7 J, piles of porosity 0.73-0.98 and
 * thickness 10-118 um on a 50 um patch, monomers 0.5-10 um, aggregates
 * R_sigma 0.47-51 um, angle 0-30 degrees.  The response shapes (logistic
 * steps in log10 KE, their centres and widths) are invented to resemble the
 * paper's Figs. 3-11; they are not physics. */
static const struct {
    double lg_ke_lo, lg_ke_hi;        /* log10(J) */
    double por_lo, por_hi;            /* 1 */
    double thick_lo, thick_hi;        /* m */
    double pile_radius;               /* m */
    double rho;                       /* kg/m^3, ice (paper section 2.3) */
    double grain_r;                   /* m, typical rim grain radius */
    double mono_lo, mono_hi;          /* m, monomer radii */
    double agg_lo, agg_hi;            /* m, aggregate R_sigma */
    double agg_fill;                  /* 1, aggregate filling factor inside R_sigma */
    double monomer_share;             /* 1, share of monomer projectiles */
    double angle_max;                 /* rad */
    double lost_amp, lost_mid, lost_w;       /* lost fraction: amplitude, centre log10 J, width */
    double lost_lo_amp, lost_lo_mid, lost_lo_w; /* the low-energy lost tail */
    double disp_amp, disp_mid, disp_w;       /* displaced fraction */
    double noise;                            /* 1, lognormal sigma of the fractions */
    double range0, range_slope;              /* m at 1e-12 J, decades of range per decade of KE */
    double crush_amp, crush_mid, crush_w;    /* thickness loss by disruption (fraction) */
    double comp_amp, comp_mid, comp_w;       /* thickness loss by compaction (fraction) */
    double angle_relief;                     /* 1, compaction lost at the largest angle */
    double dthick_noise;                     /* 1 */
    double pcomp_amp, pcomp_mid, pcomp_w;    /* porosity loss by compaction */
    double pfrag_amp, pfrag_mid, pfrag_w;    /* porosity gain by fragmentation (thin rims) */
    double pnoise;                           /* 1 */
    double r_lost_gain, r_lost_mid, r_lost_w;/* lost grains larger than kept at high KE */
    double bounce_amp, bounce_mid, bounce_w; /* projectile bounce probability */
    double stick_growth;                     /* 1, thickness added by a staying projectile / (R_sigma / thickness) */
    double fail_share;                       /* 1, rows marked failed (status 3) */
} M = {
    -16, -7, 0.73, 0.98, 10e-6, 118e-6, 50e-6, 1000, 1.2e-6, 0.5e-6, 10e-6, 0.47e-6, 51e-6,
    0.3, 0.5, 0.5235987755982988,
    0.5, -8.5, 0.9, 0.01, -13, 0.7,
    0.7, -8.2, 0.45,
    0.3,
    8e-6, 0.25,
    0.85, -8.2, 0.35, 0.25, -11, 0.8, 0.4, 0.02,
    0.04, -11, 0.8, 0.10, -8.3, 0.4, 0.006,
    0.5, -9.5, 0.8,
    0.4, -12, 1.0,
    0.05, 0.01,
};

static double sig(double x) { return 1 / (1 + exp(-x)); }

static void synth_row(const stats_params *p, const outcome_params *op, int64_t k, record_t *r,
                      gsl_rng *g)
{
    memset(r, 0, sizeof *r);
    r->index = k;
    /* An unstratified draw: each row stands for itself in every population. */
    r->stratum = -1;
    r->w_log = r->w_uniform = 1;
    r->seed = (int64_t)(rng_stream_seed((uint64_t)p->synth_seed, "synthetic", (uint64_t)k) >> 1);
    double s = M.lg_ke_lo + (M.lg_ke_hi - M.lg_ke_lo) * gsl_rng_uniform(g);
    r->ke = pow(10, s);
    r->porosity0 = M.por_lo + (M.por_hi - M.por_lo) * gsl_rng_uniform(g);
    r->thickness0 = M.thick_lo + (M.thick_hi - M.thick_lo) * gsl_rng_uniform(g);
    double area = M_PI * M.pile_radius * M.pile_radius;
    r->mass0 = M.rho * area * r->thickness0 * (1 - r->porosity0);
    double vg = 4.0 / 3.0 * M_PI * pow(M.grain_r, 3);
    r->pile_count = (int64_t)(area * r->thickness0 * (1 - r->porosity0) / vg);
    r->pile = (int64_t)gsl_rng_uniform_int(g, 40);
    r->projectile = (int64_t)gsl_rng_uniform_int(g, 400);
    int mono = gsl_rng_uniform(g) < M.monomer_share;
    if (mono) {
        r->proj_kind = 0;
        r->r_sigma = M.mono_lo * pow(M.mono_hi / M.mono_lo, gsl_rng_uniform(g));
        r->proj_count = 1;
        r->proj_mass = M.rho * 4.0 / 3.0 * M_PI * pow(r->r_sigma, 3);
    } else {
        r->proj_kind = 1 + (int64_t)gsl_rng_uniform_int(g, 3);
        r->r_sigma = M.agg_lo * pow(M.agg_hi / M.agg_lo, gsl_rng_uniform(g));
        r->proj_mass = M.agg_fill * M.rho * 4.0 / 3.0 * M_PI * pow(r->r_sigma, 3);
        r->proj_count = 1 + (int64_t)(r->proj_mass / (M.rho * vg));
    }
    r->speed = sqrt(2 * r->ke / r->proj_mass);
    r->angle = M.angle_max * gsl_rng_uniform(g);
    r->impact_x = (gsl_rng_uniform(g) - 0.5) * 10e-6;
    r->impact_y = (gsl_rng_uniform(g) - 0.5) * 10e-6;

    double fl = (M.lost_amp * sig((s - M.lost_mid) / M.lost_w) +
                 M.lost_lo_amp * sig((s - M.lost_lo_mid) / M.lost_lo_w)) *
                exp(gsl_ran_gaussian(g, M.noise));
    double fd = M.disp_amp * sig((s - M.disp_mid) / M.disp_w) * exp(gsl_ran_gaussian(g, M.noise));
    if (fl > 1) fl = 1;
    if (fd > 1 - fl) fd = 1 - fl;
    r->lost_pile = (int64_t)floor(fl * (double)r->pile_count + gsl_rng_uniform(g));
    r->displaced_pile = (int64_t)floor(fd * (double)r->pile_count + gsl_rng_uniform(g));
    double rmax = sqrt(4 * M.pile_radius * M.pile_radius + r->thickness0 * r->thickness0);
    double rg = fmin(rmax, (r->r_sigma + M.range0 * pow(10, M.range_slope * (s + 12))) *
                               exp(gsl_ran_gaussian(g, M.noise)));
    r->range_displaced = r->displaced_pile ? rg : 0;
    r->range_lost = r->lost_pile ? fmin(rmax, 1.1 * rg) : 0;

    double frac = r->angle / M.angle_max;
    double comp = M.comp_amp * sig((s - M.comp_mid) / M.comp_w) * (1 - M.angle_relief * frac);
    double loss = M.crush_amp * sig((s - M.crush_mid) / M.crush_w) + comp * (1 - fl);
    int bounced = gsl_rng_uniform(g) < M.bounce_amp * sig((s - M.bounce_mid) / M.bounce_w);
    /* A projectile that stays adds a layer of about its own size. */
    double grow = bounced ? 0 : M.stick_growth * r->r_sigma / r->thickness0;
    double dth = -loss + grow + gsl_ran_gaussian(g, M.dthick_noise);
    if (dth < -0.99) dth = -0.99;
    r->thickness1 = r->thickness0 * (1 + dth);
    double porous = (r->porosity0 - M.por_lo) / (M.por_hi - M.por_lo);
    double thin = 1 - (r->thickness0 - M.thick_lo) / (M.thick_hi - M.thick_lo);
    double dpor = -M.pcomp_amp * sig((s - M.pcomp_mid) / M.pcomp_w) * (0.3 + porous) *
                      (1 - M.angle_relief * frac) +
                  M.pfrag_amp * sig((s - M.pfrag_mid) / M.pfrag_w) * thin +
                  gsl_ran_gaussian(g, M.pnoise);
    r->porosity1 = fmin(0.999, fmax(0.3, r->porosity0 + dpor));

    r->lost_proj = bounced ? r->proj_count : 0;
    r->displaced_proj = 0;
    r->mass1 = r->mass0 * (1 - fl) + (bounced ? 0 : r->proj_mass);
    r->dmass = r->mass1 - r->mass0;
    r->mean_r_kept = M.grain_r * exp(gsl_ran_gaussian(g, 0.1));
    r->mean_r_lost = r->lost_pile
                         ? M.grain_r * (1 + M.r_lost_gain * sig((s - M.r_lost_mid) / M.r_lost_w)) *
                               exp(gsl_ran_gaussian(g, 0.1))
                         : NAN;
    /* The alternative readings (docs/outcomes.md), without further draws (the
     * stream stays as it was): a third of the lost grains leave in clusters
     * that count as displaced under the literal reading; the radial reading
     * sees four in five of the displaced; without the projectile's grains
     * the rim does not grow. */
    r->displaced_pile_cluster = r->lost_pile / 3;
    r->lost_pile_isolated = r->lost_pile - r->displaced_pile_cluster;
    r->displaced_pile_radial = (4 * r->displaced_pile) / 5;
    r->thickness1_pile = fmin(r->thickness1, r->thickness0 * fmax(0.01, 1 + dth - grow));
    r->porosity1_pile = r->porosity1;
    r->fate = outcome_fate(op, (long)r->pile_count, (long)r->displaced_pile, (long)r->lost_pile,
                           (long)r->proj_count, (long)r->lost_proj);
    r->steps = 100000;
    r->particle_steps = (double)r->steps * (double)r->pile_count;
    r->cpu_s = 1e-7 * r->particle_steps;
    r->energy_error = 1e-3 * gsl_rng_uniform(g);
    r->status = gsl_rng_uniform(g) < M.fail_share ? 3 : 0;
}

static int mkdirs(const char *dir, err_t *e)
{
    char buf[H5IO_PATH_MAX];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *q = buf + 1; *q; q++) {
        if (*q != '/') continue;
        *q = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return err_set(e, ERR_RUNTIME, "%s: cannot create: %s", buf, strerror(errno));
        *q = '/';
    }
    if (mkdir(buf, 0777) != 0 && errno != EEXIST)
        return err_set(e, ERR_RUNTIME, "%s: cannot create: %s", buf, strerror(errno));
    return ERR_OK;
}

/* The usage text; the option lines come from the table. */
static void usage(const cli_opt *opts, FILE *f)
{
    fprintf(f,
            "usage: %s [--config stats.conf] [--set key=value]... -o DIR\n"
            "Write SYNTHETIC collision shards DIR/shard-K.h5 (K = 0 .. synthetic.shards-1, "
            "contiguous index blocks) for tests and demos of dustrim-stats.  The rows come from a "
            "made-up response model, not from simulations, and every file says so.\n",
            PROG);
    cli_usage(opts, USAGE_COLUMN, f);
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    cli_sets sets = {0};
    const char *conf = NULL, *out = NULL;
    int act = CLI_RUN;
    const cli_opt opts[] = {
        {"--config", CLI_STR, &conf, .help = "FILE\tstats.conf (only its [synthetic] section is used)"},
        {"--set", CLI_SET, &sets, .help = "k=v\toverride a key (e.g. synthetic.collisions=100)"},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC, .help = "\tprint where the keys are documented"},
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"-o", CLI_STR, &out, .help = "DIR\toutput folder"},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(opts, stdout);
    if (act == CLI_DOC)
        printf("## `dustrim-synth-shards`\n\nReads the `[synthetic]` section of `stats.conf` "
               "(keys listed under `stats.conf` above); writes SYNTHETIC shards for tests and "
               "demos only.\n\n");
    if (act != CLI_RUN) return 0;
    stats_params p;
    if (cli_config(&stats_schema, conf, &sets, &p, &e) || stats_check(&p, &e))
        return cli_fail(PROG, &e);
    if (!out) {
        err_set(&e, ERR_INPUT, "-o DIR: output folder required");
        return cli_fail(PROG, &e);
    }
    outcome_params op;
    outcome_defaults(&op);
    char hash[17];
    conf_hash_hex(&stats_schema, &p, hash);
    char *text = conf_canonical(&stats_schema, &p);
    int st = mkdirs(out, &e);
    size_t N = (size_t)p.synth_collisions, S = (size_t)p.synth_shards;
    record_t *rows = malloc((N / S + 2) * sizeof *rows);
    if (!rows && st == ERR_OK) st = err_set(&e, ERR_RUNTIME, "out of memory");
    for (size_t k = 0; k < S && st == ERR_OK; k++) {
        size_t lo = k * N / S, hi = (k + 1) * N / S;
        for (size_t i = lo; i < hi && st == ERR_OK; i++) {
            gsl_rng *g = rng_stream((uint64_t)p.synth_seed, "synthetic", i, &e);
            if (!g) {
                st = e.code;
                break;
            }
            synth_row(&p, &op, (int64_t)i, &rows[i - lo], g);
            gsl_rng_free(g);
        }
        if (st) break;
        char path[H5IO_PATH_MAX];
        snprintf(path, sizeof path, "%s/shard-%zu.h5", out, k);
        h5io_prov prov = {PROG, hash, text, (uint64_t)p.synth_seed, NULL};
        h5io_file f;
        st = h5io_create(&f, path, STATS_SHARD_SCHEMA, STATS_SHARD_VERSION, &prov, &e);
        if (st) break;
        st = h5io_attr_str(&f, "/", "synthetic", SYNTH_LABEL, &e);
        if (st == ERR_OK) st = h5io_attr_i64(&f, "/", "shard", (int64_t)k, &e);
        if (st == ERR_OK) st = record_write(&f, rows, hi - lo, &e);
        if (st == ERR_OK) st = h5io_commit(&f, &e);
        else h5io_abort(&f);
    }
    free(rows);
    free(text);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
