/* Convergence in the timestep (issue 14): with the contact-time friction
 * (model.eta_form = contact_time) the model no longer depends on dt, so
 * halving dt twice must change the outcomes by less than their statistical
 * error.  A small set: a monomer and a 7-monomer aggregate, into a compact
 * pile (three close-packed layers) and a porous one (ballistic deposition),
 * at a low and a high kinetic energy (1 and 30 m/s); each collision at
 * K seeds (orientation, azimuth, impact point) and at dt_factor 0.02, 0.01,
 * 0.005.  For every outcome column the statistical error is the standard
 * error of its mean over the seeds, sd / sqrt(K), floored at one grain for
 * the counts (the resolution of a count) and at 1e-3 of the column's scale
 * for the lengths and the mass (thickness, ranges, mean radius: the mean
 * grain radius; mass: the projectile's mass); the check: the seed-mean of
 * the column at dt and at dt / 4 differ by less than that error.  The
 * observed order of convergence log2(|x(dt) - x(dt/2)| / |x(dt/2) -
 * x(dt/4)|) is printed per column where both differences are nonzero, and
 * for the smooth diagnostics (kinetic energy at the end, energy dissipated),
 * whose differences are not dominated by chaotic grain-scale events.
 * docs/engine.md gives the table this prints. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "collide.h"
#include "deposit.h"
#include "outcome.h"
#include "record.h"
#include "rim.h"

#define NSEED 3
#define NDT 3
#define NCFG 5 /* the three fixed timesteps, then the adaptive one alone and with departures */
#define R_CH 500e-6

static collide_params P;
static material_t mat;

static double smass(double r) { return 4.0 / 3.0 * M_PI * r * r * r * mat.rho; }

/* Three close-packed layers (ABC) of 1 um grains within 6 um of the axis on
 * the chondrule cap, every contact at the paper law's equilibrium overlap. */
static void compact_pile(piles_t *pl, err_t *e)
{
    contact_model cm;
    contact_setup(&cm, &mat, "paper", 0.1, 1.0, e);
    const double r = 1e-6, s = 2 * r - contact_delta_eq(&cm, r / 2), rp = 6e-6;
    const double h = s * sqrt(2.0 / 3.0);
    double *pos = malloc(3 * 400 * sizeof *pos), *rad = malloc(400 * sizeof *rad),
           *mass = malloc(400 * sizeof *mass);
    size_t n = 0;
    for (int layer = 0; layer < 3; layer++) {
        /* ABC stacking: each layer shifted to the hollows of the one below */
        double ox = layer * 0.5 * s, oy = layer * s / (2 * sqrt(3.0));
        for (int i = -8; i <= 8; i++)
            for (int j = -8; j <= 8; j++) {
                double x = s * (i + 0.5 * j) + ox, y = s * sqrt(3.0) / 2 * j + oy;
                if (x * x + y * y > rp * rp || n >= 400) continue;
                pos[3 * n] = x, pos[3 * n + 1] = y;
                /* the bottom layer sits on the chondrule at delta_eq (wall R_red) */
                double rw = r * R_CH / (r + R_CH), dw = contact_delta_eq(&cm, rw);
                double z0 = sqrt(pow(R_CH + r - dw, 2) - x * x - y * y) - R_CH;
                pos[3 * n + 2] = (layer == 0 ? z0 : r - dw + layer * h);
                rad[n] = r, mass[n] = smass(r);
                n++;
            }
    }
    rim_geom g = {R_CH, rp, 0.95, 0.5, 1L << 12};
    rim_state rs;
    rim_measure(&g, pos, rad, mass, NULL, n, &rs, e);
    pl->chondrule_radius = R_CH;
    pl->pile_radius = rp;
    pl->density = mat.rho;
    piles_append(pl, pos, rad, mass, n, 0, 1, rs.porosity, rs.thickness, rs.mass, e);
    free(pos), free(rad), free(mass);
}

/* 0: a 1 um monomer; 1: seven 1 um monomers as a 3-D cross, seated. */
static void projectiles(projectiles_t *pr, err_t *e)
{
    contact_model cm;
    contact_setup(&cm, &mat, "paper", 0.1, 1.0, e);
    double r = 1e-6, s = 2 * r - contact_delta_eq(&cm, r / 2);
    double one[3] = {0, 0, 0}, r1[1] = {r};
    projectiles_append(pr, one, r1, 1, PROJ_MONOMER, 1, smass(r), r, 0, e);
    double q[21] = {0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s};
    double rr[7] = {r, r, r, r, r, r, r};
    projectiles_append(pr, q, rr, 7, PROJ_COMPACT, 2, 7 * smass(r), 2.2e-6, 1.6e-6, e);
}

enum { C_DISP, C_LOST, C_DPROJ, C_LPROJ, C_THICK, C_POR, C_DMASS, C_RDISP, C_RLOST, C_RKEPT,
       C_KE, C_DISS, NCOL };
static const char *col_name[NCOL] = {"displaced_pile", "lost_pile", "displaced_proj",
                                     "lost_proj", "thickness1", "porosity1", "dmass",
                                     "range_displaced", "range_lost", "mean_r_kept",
                                     "ke_end (diag)", "dissipated (diag)"};
/* 0: count (floor 1 grain); 1: length (floor 1e-3 mean radius); 2: porosity
 * (floor 1e-3); 3: mass (floor 1e-3 projectile mass); 4: a diagnostic
 * energy, not an outcome column: checked against 1 % of its value (or of
 * the impact KE if larger) */
static const int col_kind[NCOL] = {0, 0, 0, 0, 1, 2, 3, 1, 1, 1, 4, 4};

static int one_run(const piles_t *pl, const projectiles_t *pr, size_t pj, double v, uint64_t seed,
                   double dtf, int adapt, int depart, double *x, double *scale_m, double *scale_e,
                   err_t *e)
{
    P.dt_factor = dtf;
    P.dt_adapt = adapt;
    P.depart = depart;
    /* the seeds differ in orientation and in the impact point: K points on
     * a 1.5 um circle around the axis */
    double ph = 2.0 * M_PI * (double)seed / NSEED;
    collide_input in = {pl, 0, pr, pj, v, 0.0, 1.5e-6 * cos(ph), 1.5e-6 * sin(ph), seed, 1};
    collide_result r;
    int st = collide_run(&P, &mat, &in, &r, e);
    if (st) return st;
    if (r.status || !r.have_frame[COLLIDE_FRAME_FIRST]) {
        printf("# run stopped: status %d (%s)\n", r.status, r.message);
        collide_result_free(&r);
        return ERR_RUNTIME;
    }
    outcome_params op;
    outcome_defaults(&op);
    outcome_scene sc = {r.n, r.frame_pos[COLLIDE_FRAME_FIRST], r.pos1, r.radius, r.mass,
                        r.origin, {r.first_contact[0], r.first_contact[1], r.first_contact[2]},
                        pl->chondrule_radius, pl->pile_radius};
    record_t rec;
    memset(&rec, 0, sizeof rec);
    st = outcome_analyse(&op, &sc, &rec, NULL, e);
    const dem_diag_t *g = &r.diag[r.ndiag - 1];
    double diss = 0.0;
    /* the energy of the pieces taken out (speed.depart) is still kinetic
     * energy of grains flying on, not dissipated */
    for (int c = 0; c < DEM_NDISS; c++)
        if (c != DEM_DISS_DEPART) diss += g->diss[c];
    x[C_DISP] = (double)rec.displaced_pile, x[C_LOST] = (double)rec.lost_pile;
    x[C_DPROJ] = (double)rec.displaced_proj, x[C_LPROJ] = (double)rec.lost_proj;
    x[C_THICK] = rec.thickness1, x[C_POR] = rec.porosity1, x[C_DMASS] = rec.dmass;
    x[C_RDISP] = rec.range_displaced, x[C_RLOST] = rec.range_lost, x[C_RKEPT] = rec.mean_r_kept;
    x[C_KE] = g->ekin_trans + g->ekin_rot + g->diss[DEM_DISS_DEPART], x[C_DISS] = diss;
    double mp = 0.0;
    for (size_t i = r.n_pile; i < r.n; i++) mp += r.mass[i];
    *scale_m = mp;
    *scale_e = r.ke;
    collide_result_free(&r);
    return st;
}

/* argv[1] (optional): the eta form to measure (default: the schema's,
 * contact_time); `test_convergence paper_dt` shows the paper's form for
 * comparison (docs/engine.md), and then reports instead of checking.
 * `test_convergence contact_time nocoord`: the same without
 * model.eta_coordination (its effect on the outcomes, docs/physics.md). */
int main(int argc, char **argv)
{
    err_t e = {0};
    collide_load(NULL, NULL, &P, &mat, &e);
    int report_only = argc > 1;
    if (report_only) snprintf(P.eta_form, sizeof P.eta_form, "%s", argv[1]);
    if (argc > 2 && !strcmp(argv[2], "nocoord")) P.eta_coordination = 0;
    printf("# eta form %s, eta_coordination %d\n", P.eta_form, P.eta_coordination);
    double worst_ratio = 0.0;
    P.t_end = 2e-7;
    /* the default run's active set (pile grains frozen until touched) */
    P.freeze = 1;
    P.wake_fraction = 1e-3;
    piles_t pl[2];
    projectiles_t pr;
    piles_init(&pl[0]), piles_init(&pl[1]);
    projectiles_init(&pr);
    compact_pile(&pl[0], &e);
    deposit_test_pile(&pl[1], 120, 1e-6, 2e-6, 8e-6, R_CH, &mat, 7, &e);
    projectiles(&pr, &e);
    CHECK(pl[0].npiles == 1 && pl[1].npiles == 1 && pr.nproj == 2,
          "scenes: compact pile (%lld grains, porosity %.2f), porous pile (%lld grains, porosity "
          "%.2f), monomer and aggregate (%s)", (long long)pl[0].count[0], pl[0].porosity[0],
          (long long)pl[1].count[0], pl[1].porosity[0], e.msg);
    const char *pname[2] = {"compact", "porous"}, *jname[2] = {"monomer", "aggregate"};
    const double speeds[2] = {1.0, 30.0};
    const double dtf[NDT] = {0.02, 0.01, 0.005};
    int bad_total = 0, runs_ok = 1;
    printf("# %-8s %-9s %5s %-17s %12s %12s %12s %10s %6s %12s %12s\n", "pile", "proj", "v",
           "column", "x(dt)", "x(dt/2)", "x(dt/4)", "stat.err", "order", "x(adapt)",
           "x(+depart)");
    for (int ip = 0; ip < 2; ip++)
        for (size_t jp = 0; jp < 2; jp++)
            for (int iv = 0; iv < 2; iv++) {
                double x[NCFG][NSEED][NCOL], sm = 0, se = 0;
                for (int k = 0; k < NCFG; k++)
                    for (int s = 0; s < NSEED; s++)
                        if (one_run(&pl[ip], &pr, jp, speeds[iv], (uint64_t)s,
                                    k < NDT ? dtf[k] : dtf[0], k >= NDT, k == NDT + 1, x[k][s],
                                    &sm, &se, &e)) {
                            printf("# %s/%s/%g m/s failed: %s\n", pname[ip], jname[jp],
                                   speeds[iv], e.msg);
                            runs_ok = 0;
                            goto next;
                        }
                int bad = 0, bad_adapt = 0, bad_depart = 0;
                double scene_worst = 0.0, diss_rel = NAN, diss_order = NAN, worst_adapt = 0.0,
                       worst_depart = 0.0;
                for (int c = 0; c < NCOL; c++) {
                    double mean[NCFG] = {0}, sd = 0;
                    int nn = 0;
                    for (int k = 0; k < NCFG; k++) {
                        int cnt = 0;
                        for (int s = 0; s < NSEED; s++)
                            if (isfinite(x[k][s][c])) mean[k] += x[k][s][c], cnt++;
                        mean[k] = cnt ? mean[k] / cnt : NAN;
                    }
                    for (int s = 0; s < NSEED; s++)
                        if (isfinite(x[0][s][c])) sd += pow(x[0][s][c] - mean[0], 2), nn++;
                    sd = nn > 1 ? sqrt(sd / (nn - 1)) : 0.0;
                    double err = nn > 0 ? sd / sqrt((double)nn) : 0.0, fl;
                    switch (col_kind[c]) {
                    case 0: fl = 1.0; break;
                    case 1: fl = 1e-3 * 1e-6; break;
                    case 2: fl = 1e-3; break;
                    case 3: fl = 1e-3 * sm; break;
                    default: fl = 1e-2 * fmax(fabs(mean[0]), se); break;
                    }
                    if (err < fl || col_kind[c] == 4) err = fl;
                    double d01 = fabs(mean[0] - mean[1]), d12 = fabs(mean[1] - mean[2]);
                    double d02 = fabs(mean[0] - mean[2]);
                    double order = d01 > 0 && d12 > 0 ? log(d01 / d12) / log(2.0) : NAN;
                    int ok = (isnan(mean[0]) && isnan(mean[2])) || d02 < err;
                    if (!ok) bad++;
                    /* the adaptive timestep, alone and with departures, against dt / 4 */
                    double d32 = fabs(mean[3] - mean[2]), d42 = fabs(mean[4] - mean[2]);
                    int ok_a = (isnan(mean[3]) && isnan(mean[2])) || d32 < err;
                    int ok_d = (isnan(mean[4]) && isnan(mean[2])) || d42 < err;
                    if (!ok_a) bad_adapt++;
                    if (!ok_d) bad_depart++;
                    if (col_kind[c] != 4 && d32 / err > worst_adapt) worst_adapt = d32 / err;
                    if (col_kind[c] != 4 && d42 / err > worst_depart) worst_depart = d42 / err;
                    if (col_kind[c] != 4 && d02 / err > worst_ratio) worst_ratio = d02 / err;
                    if (col_kind[c] != 4 && d02 / err > scene_worst) scene_worst = d02 / err;
                    if (c == C_DISS) diss_rel = d02 / fabs(mean[2]), diss_order = order;
                    printf("# %-8s %-9s %5g %-17s %12.5g %12.5g %12.5g %10.3g %6.2f %12.5g "
                           "%12.5g%s%s%s\n", pname[ip], jname[jp], speeds[iv], col_name[c],
                           mean[0], mean[1], mean[2], err, order, mean[3], mean[4],
                           ok ? "" : "  <- dt above its error",
                           ok_a ? "" : "  <- adaptive above its error",
                           ok_d ? "" : "  <- departures above their error");
                }
                printf("# summary | %s | %s | %g | %d | %.2f | %.2g | %.2f | %.2f | %.2f |\n",
                       pname[ip], jname[jp], speeds[iv], bad, scene_worst, diss_rel, diss_order,
                       worst_adapt, worst_depart);
                if (report_only) printf("# %s pile, %s, %g m/s: %d columns above their error\n",
                                        pname[ip], jname[jp], speeds[iv], bad);
                else {
                    CHECK(bad == 0, "%s pile, %s, %g m/s: halving dt twice moves every outcome "
                          "column by less than its statistical error (%d columns above)",
                          pname[ip], jname[jp], speeds[iv], bad);
                    CHECK(bad_adapt == 0, "%s pile, %s, %g m/s: the adaptive timestep "
                          "(model.dt_adapt) is within the error of dt / 4 in every column (%d "
                          "above)", pname[ip], jname[jp], speeds[iv], bad_adapt);
                    CHECK(bad_depart == 0, "%s pile, %s, %g m/s: with departures taken out "
                          "(speed.depart) too (%d above)", pname[ip], jname[jp], speeds[iv],
                          bad_depart);
                }
                bad_total += bad;
            next:;
            }
    CHECK(runs_ok, "every run completed");
    printf("# columns above their error: %d; largest |x(dt) - x(dt/4)| / error of an outcome "
           "column: %.3g\n", bad_total, worst_ratio);
    piles_free(&pl[0]), piles_free(&pl[1]);
    projectiles_free(&pr);
    CHECK_DONE();
}
