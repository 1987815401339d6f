/* dustrim-synth-outcomes: write a SYNTHETIC outcomes.h5 (schema
 * dustrim-outcomes v1) for the tests and the benchmark of the forest stage
 * while no real campaign exists.  Nothing here is simulated: every row comes
 * from a made-up response model whose shape only resembles the trends of the
 * paper (sections 3 and 4): gain below a kinetic-energy threshold that
 * depends on the rim porosity, loss of a rim fraction growing with KE above
 * it, compaction growing with KE.  The file's root attribute "synthetic" says
 * so. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "cli.h"
#include "conf.h"
#include "h5io.h"
#include "record.h"
#include "rng.h"

#define PROG "dustrim-synth-outcomes"
#define SYNTH_LABEL "SYNTHETIC: made by dustrim-synth-outcomes from a made-up response model"

typedef struct {
    long seed;            /* 1 */
    long rows;            /* 1, collisions to write */
    double failed_share;  /* 1, share of rows marked as failed (status 1) */
    double label_noise;   /* 1, width of the gain/loss transition in decades of KE */
} synth_conf;

#define OFF(f) offsetof(synth_conf, f)
static const conf_key synth_keys[] = {
    {"", "seed", CONF_INT, "1", "7", 0, 4294967295.0, NULL, OFF(seed), "run seed of the rows"},
    {"", "rows", CONF_INT, "1", "6000", 1, 1e7, NULL, OFF(rows),
     "collisions to write (the paper's campaign has about 6000)"},
    {"", "failed_share", CONF_REAL, "1", "0.02", 0, 0.5, NULL, OFF(failed_share),
     "share of rows marked failed (status 1), which the forest stage must drop"},
    {"", "label_noise", CONF_REAL, "1", "0.35", 0.01, 5, NULL, OFF(label_noise),
     "width (decades of KE) of the logistic gain/loss transition; wider means noisier classes"},
};
#undef OFF
static const conf_schema synth_schema = {
    "synth-outcomes",
    "dustrim-synth-outcomes: writes a synthetic outcomes.h5 (made-up response model) for the "
    "forest stage's tests and benchmark.",
    synth_keys, sizeof synth_keys / sizeof synth_keys[0]};

/* The made-up model's constants.  Ranges follow the paper's campaign
 * (section 2.2): piles of porosity 0.73-0.98 and thickness 10-118 um on a
 * 50 um patch, monomers 0.5-10 um, aggregates R_sigma 0.47-51 um, speeds
 * 0.01-100 m/s, angles 0-30 degrees; ice density 1000 kg/m^3
 * (physics.md).  The response (threshold near 1e-10 J, slopes, noise) is
 * invented. */
static const struct {
    double por_lo, por_hi, thick_lo, thick_hi, pile_r, rho;
    double mono_lo, mono_hi, agg_lo, agg_hi, agg_mono_r, monomer_share;
    double v_lo, v_hi, angle_max;
    double lg_ke_mid, por_shift, por_ref; /* log10 J of the gain/loss threshold at porosity
                                           * por_ref; its shift, decades per unit porosity */
    double stick_hi, stick_drop;  /* stuck fraction of the projectile at low KE, drop at threshold */
    double loss_amp, loss_slope, loss_max; /* lost rim fraction at threshold, decades^-1, cap */
    double bounce_share;          /* share of loss rows that keep the mass exactly (bounce) */
    double noise;                 /* lognormal sigma of the mass changes */
    double comp_amp, comp_mid, comp_w; /* thickness compaction fraction: amplitude, log10 J, width */
    double pcomp_amp;             /* porosity drop at full compaction */
    double dthick_noise, dporo_noise;
    double erode_thick;           /* thickness lost per unit of rim mass fraction lost */
    double D_bpca, D_bcca, D_compact; /* fractal dimensions of the aggregate kinds */
} M = {0.73, 0.98, 10e-6, 118e-6, 50e-6, 1000.0,
       0.5e-6, 10e-6, 0.47e-6, 51e-6, 0.5e-6, 0.4,
       0.01, 100.0, 30.0 * M_PI / 180.0,
       -10.0, 4.0, 0.85,
       0.9, 0.4,
       0.05, 0.6, 0.9,
       0.1,
       0.3,
       0.35, -10.5, 0.8,
       0.06,
       0.02, 0.004,
       0.5,
       2.8, 2.0, 3.0};

static double sigmoid(double x) { return 1.0 / (1.0 + exp(-x)); }
static double log_uniform(gsl_rng *r, double lo, double hi)
{
    return exp(log(lo) + gsl_rng_uniform(r) * (log(hi) - log(lo)));
}

static void synth_row(const synth_conf *c, long k, gsl_rng *r, record_t *o)
{
    memset(o, 0, sizeof *o);
    o->index = k;
    /* An unstratified draw: each row stands for itself in every population. */
    o->stratum = -1;
    o->w_log = o->w_uniform = 1;
    o->pile = (int64_t)gsl_rng_uniform_int(r, 100);
    o->projectile = (int64_t)gsl_rng_uniform_int(r, 1000);
    o->seed = (int64_t)(rng_stream_seed((uint64_t)c->seed, "synth-outcomes", (uint64_t)k) >> 1);
    o->porosity0 = M.por_lo + (M.por_hi - M.por_lo) * gsl_rng_uniform(r);
    o->thickness0 = M.thick_lo + (M.thick_hi - M.thick_lo) * gsl_rng_uniform(r);
    o->mass0 = M.rho * (1 - o->porosity0) * M.pile_r * M.pile_r * M_PI * o->thickness0;
    o->pile_count = (int64_t)(o->mass0 / (M.rho * 4.0 / 3.0 * M_PI * pow(M.agg_mono_r, 3)));
    const double m0 = M.rho * 4.0 / 3.0 * M_PI * pow(M.agg_mono_r, 3);
    if (gsl_rng_uniform(r) < M.monomer_share) {
        o->proj_kind = 0;
        o->r_sigma = log_uniform(r, M.mono_lo, M.mono_hi);
        o->proj_count = 1;
        o->proj_mass = M.rho * 4.0 / 3.0 * M_PI * pow(o->r_sigma, 3);
    } else {
        o->proj_kind = 1 + (int64_t)gsl_rng_uniform_int(r, 3);
        o->r_sigma = log_uniform(r, M.agg_lo, M.agg_hi);
        double D = o->proj_kind == 1 ? M.D_bpca : o->proj_kind == 2 ? M.D_bcca : M.D_compact;
        double n = pow(fmax(o->r_sigma / M.agg_mono_r, 1.0), D);
        o->proj_count = (int64_t)fmax(1.0, floor(n));
        o->proj_mass = (double)o->proj_count * m0;
    }
    o->speed = log_uniform(r, M.v_lo, M.v_hi);
    o->angle = M.angle_max * gsl_rng_uniform(r);
    o->impact_x = (gsl_rng_uniform(r) - 0.5) * M.pile_r;
    o->impact_y = (gsl_rng_uniform(r) - 0.5) * M.pile_r;
    o->ke = 0.5 * o->proj_mass * o->speed * o->speed;
    const double lg = log10(o->ke);
    const double mid = M.lg_ke_mid + M.por_shift * (o->porosity0 - M.por_ref);
    const double x = (lg - mid) / c->label_noise;
    const int gain = gsl_rng_uniform(r) < sigmoid(-x);
    const double noise = exp(gsl_ran_gaussian(r, M.noise));
    if (gain) {
        double f = M.stick_hi * (1 - M.stick_drop * sigmoid(x)) * noise;
        o->dmass = fmin(f, 1.0) * o->proj_mass;
        o->fate = 0;
        o->lost_proj = (int64_t)((1 - fmin(f, 1.0)) * (double)o->proj_count);
    } else if (gsl_rng_uniform(r) < M.bounce_share) {
        o->dmass = 0;
        o->fate = 1;
        o->lost_proj = o->proj_count;
    } else {
        double f = fmin(M.loss_max, M.loss_amp * pow(10.0, M.loss_slope * (lg - mid)) * noise);
        o->dmass = -f * o->mass0;
        o->fate = 3;
        o->lost_proj = o->proj_count;
        o->lost_pile = (int64_t)(f * (double)o->pile_count);
    }
    o->mass1 = o->mass0 + o->dmass;
    double comp = M.comp_amp * sigmoid((lg - M.comp_mid) / M.comp_w) *
                  (o->porosity0 - M.por_lo) / (M.por_hi - M.por_lo);
    double eroded = o->dmass < 0 ? -o->dmass / o->mass0 : 0;
    o->thickness1 = o->thickness0 * (1 - comp - M.erode_thick * eroded + gsl_ran_gaussian(r, M.dthick_noise));
    o->porosity1 = o->porosity0 - M.pcomp_amp * comp / M.comp_amp +
                   gsl_ran_gaussian(r, M.dporo_noise);
    o->mean_r_lost = o->lost_pile > 0 ? M.agg_mono_r : NAN;
    o->mean_r_kept = M.agg_mono_r;
    /* the alternative readings (docs/outcomes.md): every lost grain alone, the
     * projectile's grains not raising the rim (no extra draws: the stream is
     * as before) */
    o->lost_pile_isolated = o->lost_pile;
    o->displaced_pile_radial = o->displaced_pile;
    o->thickness1_pile = o->thickness1;
    o->porosity1_pile = o->porosity1;
    o->status = gsl_rng_uniform(r) < c->failed_share ? 1 : 0;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *config = NULL, *out = NULL;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
    int act = CLI_RUN;
    const cli_opt opts[] = {
        CLI_COMMON_ROWS(&act, &config, &sets),
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        {"-o", CLI_STR, &out, .required = "-o is required (try --help)"},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e) != ERR_OK) return cli_fail(PROG, &e);
    if (act == CLI_HELP)
        printf("usage: " PROG " [--config FILE] [--set key=value]... -o OUTCOMES.h5\n"
               "       " PROG " --config-doc | --help\n\n"
               "Writes a SYNTHETIC outcomes.h5 (made-up response model, not simulated)\n"
               "for the forest stage's tests and benchmark.\n");
    if (act == CLI_DOC) conf_doc_markdown(&synth_schema, stdout);
    if (act != CLI_RUN) return 0;
    synth_conf c;
    if (cli_config(&synth_schema, config, &sets, &c, &e) != ERR_OK) return cli_fail(PROG, &e);
    record_t *rows = calloc((size_t)c.rows, sizeof *rows);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (!rows || !r) {
        err_set(&e, ERR_RUNTIME, "out of memory for %ld rows", c.rows);
        return cli_fail(PROG, &e);
    }
    for (long k = 0; k < c.rows; k++) {
        rng_reseed(r, (uint64_t)c.seed, "synth-outcomes", (uint64_t)k);
        synth_row(&c, k, r, &rows[k]);
    }
    gsl_rng_free(r);
    char hash[17];
    conf_hash_hex(&synth_schema, &c, hash);
    char *canon = conf_canonical(&synth_schema, &c);
    h5io_prov prov = {PROG, hash, canon, (uint64_t)c.seed, ""};
    h5io_file f;
    int st = h5io_create(&f, out, "dustrim-outcomes", 1, &prov, &e);
    free(canon);
    if (st == ERR_OK) st = h5io_attr_str(&f, "/", "synthetic", SYNTH_LABEL, &e);
    if (st == ERR_OK) st = record_write(&f, rows, (size_t)c.rows, &e);
    if (st == ERR_OK) st = h5io_commit(&f, &e);
    else h5io_abort(&f);
    free(rows);
    if (st != ERR_OK) return cli_fail(PROG, &e);
    return 0;
}
