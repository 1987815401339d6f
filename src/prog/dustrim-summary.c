/* dustrim-summary: the numbers of the paper that no single stage owns, as
 * LaTeX macros: the run's name, the libraries' sizes and ranges, the
 * material and engine settings, the campaign's size and cost.  Reads the
 * stage outputs and configurations; writes one .tex file (temporary name,
 * then rename).  Every macro is documented in docs/paper.md. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "stats.h"
#include "cli.h"
#include "collide.h"
#include "h5io.h"
#include "piles.h"
#include "projectiles.h"
#include "record.h"
#include "texnum.h"

static const char *PROG = "dustrim-summary";
#define UM 1e6   /* m -> um */
#define GPA 1e-9 /* Pa -> GPa */
#define NM 1e9   /* m -> nm */
#define US 1e6   /* s -> us */

static void usage(void)
{
    printf("usage: %s --run NAME --piles piles.h5 --projectiles projectiles.h5\n"
           "          --outcomes outcomes.h5 --config collide.conf --campaign campaign.conf\n"
           "          --stats stats.conf -o macros.tex\n"
           "       %s --help\n\n"
           "Writes the paper's macros for the libraries, material, engine settings and the\n"
           "campaign's size and cost (docs/paper.md lists them).\n"
           "Exit status: 0 ok, 1 runtime failure, 2 bad input.\n",
           PROG, PROG);
}

typedef struct {
    const char *run, *piles, *projs, *outcomes, *config, *campaign, *stats, *out;
} opts;

static int parse(int argc, char **argv, opts *o, int *done, err_t *e)
{
    memset(o, 0, sizeof *o);
    int act = CLI_RUN;
    /* --config-doc prints nothing: no config of its own, it reads the stages' */
    const cli_opt table[] = {
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC},
        {"--run", CLI_STR, &o->run, .required = CLI_REQUIRED},
        {"--piles", CLI_STR, &o->piles, .required = CLI_REQUIRED},
        {"--projectiles", CLI_STR, &o->projs, .required = CLI_REQUIRED},
        {"--outcomes", CLI_STR, &o->outcomes, .required = CLI_REQUIRED},
        {"--config", CLI_STR, &o->config, .required = CLI_REQUIRED},
        {"--campaign", CLI_STR, &o->campaign, .required = CLI_REQUIRED},
        {"--stats", CLI_STR, &o->stats, .required = CLI_REQUIRED},
        {"-o", CLI_STR, &o->out, .required = CLI_REQUIRED},
        CLI_END,
    };
    ERR_TRY(cli_parse(table, argc, argv, NULL, e));
    if (act == CLI_HELP) usage();
    *done = act != CLI_RUN;
    return ERR_OK;
}

/* A number for the text: three significant digits, scientific notation as
 * LaTeX math when it is very large or small. */
static const texnum_style summary_tex_style = {"%.3g", 1e-2, 1e5, "%.2f", 0, 1, "n/a"};
static void num(FILE *f, const char *name, double x) { texnum_macro(f, name, x, &summary_tex_style); }

static void count(FILE *f, const char *name, long x)
{
    fprintf(f, "\\newcommand{\\%s}{%ld}\n", name, x);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int write_macros(const opts *o, FILE *f, err_t *e)
{
    piles_t pl;
    projectiles_t pj;
    collide_params P;
    material_t mat;
    campaign_params C;
    ERR_TRY(collide_load(o->config, NULL, &P, &mat, e));
    ERR_TRY(campaign_load(o->campaign, NULL, &C, e));
    stats_params sp;
    ERR_TRY(cli_config(&stats_schema, o->stats, NULL, &sp, e));
    ERR_TRY(piles_read(&pl, o->piles, e));
    int st = projectiles_read(&pj, o->projs, e);
    if (st) {
        piles_free(&pl);
        return st;
    }
    record_t *rows = NULL;
    size_t nrows = 0;
    h5io_file h;
    st = h5io_open(&h, o->outcomes, "dustrim-outcomes", 1, e);
    if (st == ERR_OK) {
        st = record_read(&h, &rows, &nrows, e);
        h5io_close(&h);
        if (st == ERR_OK) st = record_check(o->outcomes, rows, nrows, e);
    }
    if (st) {
        free(rows);
        piles_free(&pl);
        projectiles_free(&pj);
        return st;
    }
    fprintf(f, "%% dustrim-summary: libraries, material, engine and campaign cost "
               "(docs/paper.md)\n");
    fprintf(f, "\\newcommand{\\RunName}{%s}\n", o->run);
    double pmin = INFINITY, pmax = -INFINITY, tmin = INFINITY, tmax = -INFINITY;
    long gmax = 0;
    for (size_t k = 0; k < pl.npiles; k++) {
        pmin = fmin(pmin, pl.porosity[k]);
        pmax = fmax(pmax, pl.porosity[k]);
        tmin = fmin(tmin, pl.thickness[k]);
        tmax = fmax(tmax, pl.thickness[k]);
        if (pl.count[k] > gmax) gmax = pl.count[k];
    }
    count(f, "NPiles", (long)pl.npiles);
    count(f, "NPileGrains", (long)pl.ngrains);
    count(f, "MaxPileGrains", gmax);
    fprintf(f, "\\newcommand{\\PorosityMin}{%.2f}\n\\newcommand{\\PorosityMax}{%.2f}\n", pmin, pmax);
    fprintf(f, "\\newcommand{\\ThicknessMinUm}{%.0f}\n\\newcommand{\\ThicknessMaxUm}{%.0f}\n",
            tmin * UM, tmax * UM);
    fprintf(f, "\\newcommand{\\PileRadiusUm}{%.0f}\n", pl.pile_radius * UM);
    double rch = P.chondrule_radius > 0 ? P.chondrule_radius : pl.chondrule_radius;
    fprintf(f, "\\newcommand{\\ChondruleRadiusUm}{%.0f}\n", rch * UM);
    double rsmin = INFINITY, rsmax = -INFINITY;
    long nmono = 0, mmax = 0;
    for (size_t j = 0; j < pj.nproj; j++) {
        rsmin = fmin(rsmin, pj.r_sigma[j]);
        rsmax = fmax(rsmax, pj.r_sigma[j]);
        nmono += pj.kind[j] == PROJ_MONOMER;
        if (pj.count[j] > mmax) mmax = pj.count[j];
    }
    count(f, "NProjectiles", (long)pj.nproj);
    count(f, "NMonomerProjectiles", nmono);
    count(f, "MaxProjectileMonomers", mmax);
    fprintf(f, "\\newcommand{\\RsigmaMinUm}{%.2f}\n\\newcommand{\\RsigmaMaxUm}{%.1f}\n",
            rsmin * UM, rsmax * UM);
    fprintf(f, "\\newcommand{\\YoungGPa}{%.3g}\n\\newcommand{\\Poisson}{%.3g}\n", mat.Y * GPA,
            mat.nu);
    fprintf(f, "\\newcommand{\\SurfaceEnergy}{%.3g}\n\\newcommand{\\Density}{%.0f}\n", mat.gamma,
            mat.rho);
    fprintf(f, "\\newcommand{\\RollingLengthNm}{%.3g}\n", mat.xi * NM);
    num(f, "DampingA", mat.A);
    fprintf(f, "\\newcommand{\\MaterialName}{%s}\n", mat.name);
    fprintf(f, "\\newcommand{\\ContactLaw}{%s}\n", P.law);
    fprintf(f, "\\newcommand{\\SimTimeUs}{%.3g}\n", P.t_end * US);
    fprintf(f, "\\newcommand{\\OverlapHertz}{%.3g}\n\\newcommand{\\OverlapStop}{%.3g}\n",
            P.overlap_hertz, P.overlap_max);
    num(f, "TimestepFactor", P.dt_factor);
    num(f, "EtaFactor", P.eta_factor);
    num(f, "DragTauUs", P.drag_tau * US);
    count(f, "CampaignSize", C.collisions);
    count(f, "CampaignShards", C.shards);
    num(f, "SpeedMin", C.speed_min);
    num(f, "SpeedMax", C.speed_max);
    fprintf(f, "\\newcommand{\\AngleMaxDeg}{%.0f}\n", C.angle_max_deg);
    /* Which population the paper's fractions describe (docs/campaign.md):
     * the share of impacts above the high-energy cut under each speed law,
     * exact for this library, and that of the campaign as drawn. */
    num(f, "PctAboveHighKELog", 100 * campaign_share_above(&C, &pj, sp.high_ke, 0));
    num(f, "PctAboveHighKEUniform", 100 * campaign_share_above(&C, &pj, sp.high_ke, 1));
    /* Cost of the campaign: CPU time and particle-steps of the finished rows. */
    double *cpu = err_malloc(e, nrows, sizeof *cpu, "cost column");
    if (cpu == NULL) {
        st = e->code;
    } else {
        double tot = 0, ps = 0, emax = 0;
        size_t n = 0;
        long failed = 0;
        for (size_t i = 0; i < nrows; i++) {
            if (rows[i].status != 0) {
                failed++;
                continue;
            }
            cpu[n++] = rows[i].cpu_s;
            tot += rows[i].cpu_s;
            ps += rows[i].particle_steps;
            if (rows[i].energy_error > emax) emax = rows[i].energy_error;
        }
        qsort(cpu, n, sizeof *cpu, cmp_double);
        count(f, "CampaignFinished", (long)n);
        count(f, "CampaignFailed", failed);
        num(f, "CampaignCPUHours", tot / 3600);
        num(f, "CollisionCPUMedian", n ? cpu[n / 2] : NAN);
        num(f, "CollisionCPUMax", n ? cpu[n - 1] : NAN);
        num(f, "ParticleStepsPerSecond", tot > 0 ? ps / tot : NAN);
        num(f, "EnergyErrorMax", emax);
        free(cpu);
    }
    free(rows);
    piles_free(&pl);
    projectiles_free(&pj);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    opts o;
    int done;
    if (parse(argc, argv, &o, &done, &e)) return cli_fail(PROG, &e);
    if (done) return 0;
    ofile_t out; /* a locked unique temporary, renamed onto o.out (src/core/ofile.h) */
    if (ofile_open(&out, o.out, &e)) return cli_fail(PROG, &e);
    int st = write_macros(&o, out.fp, &e);
    if (st == ERR_OK) st = ofile_commit(&out, &e);
    else ofile_abort(&out);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
