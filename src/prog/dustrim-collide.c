/* dustrim-collide: one collision of a projectile into a dust pile, written as
 * a collision file (docs/data.md, schema dustrim-collision v1), or a head-on
 * two-sphere collision printed as one key=value line (docs/engine.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "cli.h"
#include "collide.h"
#include "h5io.h"
#include "record.h"
#include "rng.h"

static const char *PROG = "dustrim-collide";
#define COLLISION_SCHEMA "dustrim-collision"
#define COLLISION_SCHEMA_VERSION 1

static void usage(void)
{
    printf("usage: %s --piles FILE --pile K --projectiles FILE --projectile J --speed V\n"
           "          --angle DEG|--angle-rad RAD --seed S [--config FILE] [--set key=value ...]\n"
           "          -o OUT.h5\n"
           "          [--frames [N]] [--impact-x X --impact-y Y] [--campaign campaign.conf]\n"
           "       %s --two-body --radius R [--radius2 R2] --speed V [--config FILE]\n"
           "          [--set key=value ...]\n"
           "       %s --config-doc | --help\n\n"
           "One collision: the pile's grains and the projectile (rigid, random orientation and\n"
           "azimuth from the seed, aimed at the impact point, incidence DEG from the pile axis)\n"
           "are integrated for run.t_end; the file holds grains, initial and final states,\n"
           "diagnostics, the record row and, with --frames, frames first_contact/mid/end;\n"
           "--frames N adds N frames /frames/seq_NNNN evenly over [0, run.t_end] (an animation:\n"
           "dustrim-export --set export.series=seq_ writes them for ParaView and OVITO).\n"
           "The record's outcome columns come from the outcome analysis the campaign runs\n"
           "(docs/analysis.md), with the [outcome] thresholds of --campaign (default: the\n"
           "keys' defaults); its index column is 0.\n"
           "Two-body: prints restitution=E stuck=0|1 contact_time=T max_overlap=D (SI units).\n"
           "--set routes material keys (Y, nu, gamma, rho, A, xi) to the material.\n"
           "--angle-rad gives the incidence in radians, exactly (dustrim-campaign --print-args\n"
           "prints it and every other real as a C99 hexadecimal float, so a replay is bit for\n"
           "bit).\n"
           "Exit status: 0 ok, 1 runtime failure (safety stop), 2 bad input.\n",
           PROG, PROG, PROG);
}

typedef struct {
    const char *config, *out, *piles, *projs, *campaign;
    long pile, proj;
    double speed, angle_deg, angle_rad, r1, r2, ix, iy;
    long seed, sequence;
    int two_body, frames, have_speed, have_angle, have_angle_rad, have_seed, have_pile, have_proj,
        have_ix, have_iy;
    cli_sets sets;
} opts;

static int need(int i, int argc, char **argv, err_t *e)
{
    if (i + 1 >= argc) return err_set(e, ERR_INPUT, "%s: missing value", argv[i]);
    return ERR_OK;
}

static int parse(int argc, char **argv, opts *o, err_t *e)
{
    memset(o, 0, sizeof *o);
    o->r2 = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--two-body")) o->two_body = 1;
        else if (!strcmp(a, "--frames")) {
            /* --frames [N]: the named frames, and N sequence frames when a
             * number follows */
            o->frames = 1;
            if (i + 1 < argc && argv[i + 1][0] >= '0' && argv[i + 1][0] <= '9')
                ERR_TRY(cli_long(a, argv[++i], 0, COLLIDE_MAX_SEQUENCE, &o->sequence, e));
        }
        else {
            ERR_TRY(need(i, argc, argv, e));
            const char *v = argv[++i];
            if (!strcmp(a, "--config")) o->config = v;
            else if (!strcmp(a, "-o")) o->out = v;
            else if (!strcmp(a, "--campaign")) o->campaign = v;
            else if (!strcmp(a, "--set")) ERR_TRY(cli_add_set(&o->sets, v, e));
            else if (!strcmp(a, "--piles")) o->piles = v;
            else if (!strcmp(a, "--projectiles")) o->projs = v;
            else if (!strcmp(a, "--pile")) { ERR_TRY(cli_long(a, v, 0, 1L << 40, &o->pile, e)); o->have_pile = 1; }
            else if (!strcmp(a, "--projectile")) { ERR_TRY(cli_long(a, v, 0, 1L << 40, &o->proj, e)); o->have_proj = 1; }
            else if (!strcmp(a, "--seed")) { ERR_TRY(cli_long(a, v, 0, (1L << 62), &o->seed, e)); o->have_seed = 1; }
            else if (!strcmp(a, "--speed")) { ERR_TRY(cli_real(a, v, &o->speed, e)); o->have_speed = 1; }
            else if (!strcmp(a, "--angle")) { ERR_TRY(cli_real(a, v, &o->angle_deg, e)); o->have_angle = 1; }
            else if (!strcmp(a, "--angle-rad")) { ERR_TRY(cli_real(a, v, &o->angle_rad, e)); o->have_angle_rad = 1; }
            else if (!strcmp(a, "--radius")) ERR_TRY(cli_real(a, v, &o->r1, e));
            else if (!strcmp(a, "--radius2")) ERR_TRY(cli_real(a, v, &o->r2, e));
            else if (!strcmp(a, "--impact-x")) { ERR_TRY(cli_real(a, v, &o->ix, e)); o->have_ix = 1; }
            else if (!strcmp(a, "--impact-y")) { ERR_TRY(cli_real(a, v, &o->iy, e)); o->have_iy = 1; }
            else return err_set(e, ERR_INPUT, "%s: unknown option (see --help)", a);
        }
    }
    return ERR_OK;
}

static int two_body(const opts *o, err_t *e)
{
    collide_params P;
    material_t mat;
    ERR_TRY(collide_load(o->config, &o->sets, &P, &mat, e));
    if (!(o->r1 > 0)) return err_set(e, ERR_INPUT, "--radius: a positive radius (m) is required");
    if (o->r2 != -1 && !(o->r2 > 0)) return err_set(e, ERR_INPUT, "--radius2: must be positive");
    if (!o->have_speed || !(o->speed > 0))
        return err_set(e, ERR_INPUT, "--speed: a positive speed (m/s) is required");
    collide_two_body_result r;
    ERR_TRY(collide_two_body(&P, &mat, o->r1, o->r2 > 0 ? o->r2 : o->r1, o->speed, &r, e));
    printf("restitution=%.9g stuck=%d contact_time=%.9g max_overlap=%.9g\n", r.restitution,
           r.stuck, r.contact_time, r.max_overlap);
    return ERR_OK;
}

static int write_series(h5io_file *f, const collide_result *r, err_t *e)
{
    size_t m = r->ndiag, dims[1] = {m};
    double *col = malloc((m ? m : 1) * sizeof *col);
    if (!col) return err_set(e, ERR_RUNTIME, "out of memory");
    struct { const char *name, *units, *desc; int which; } ser[] = {
        {"time", "s", "simulated time of the sample", 0},
        {"ekin_trans", "J", "translational kinetic energy", 1},
        {"ekin_rot", "J", "rotational kinetic energy", 2},
        {"e_elastic", "J", "elastic energy of the contacts", 3},
        {"e_adhesion", "J", "adhesion energy of the contacts (negative)", 4},
        {"diss_normal", "J", "dissipated by normal damping (and JKR bond breaking)", 5},
        {"diss_slide", "J", "dissipated by sliding friction", 6},
        {"diss_roll", "J", "dissipated by rolling friction", 7},
        {"diss_twist", "J", "dissipated by twisting friction", 8},
        {"diss_drag", "J", "dissipated by the drag beyond the pile radius", 9},
        {"diss_sleep", "J", "kinetic energy of grains put back to rest (speed.sleep_fraction)", 14},
        {"diss_depart", "J", "kinetic energy carried off by pieces taken out (speed.depart)", 15},
        {"work_wall", "J", "work done by the wall (fixed wall: zero)", 10},
        {"residual", "J", "energy the jump correction could not place", 11},
        {"max_overlap_ratio", "1", "largest overlap / R_red", 12},
        {"contacts", "1", "active contacts (grain-grain and grain-wall)", 13},
    };
    int st = ERR_OK;
    for (size_t s = 0; s < sizeof ser / sizeof ser[0] && !st; s++) {
        for (size_t i = 0; i < m; i++) {
            const dem_diag_t *g = &r->diag[i];
            double v = 0;
            switch (ser[s].which) {
            case 0: v = g->time; break;
            case 1: v = g->ekin_trans; break;
            case 2: v = g->ekin_rot; break;
            case 3: v = g->e_elastic; break;
            case 4: v = g->e_adhesion; break;
            case 10: v = 0.0; break;
            case 11: v = g->residual; break;
            case 12: v = g->max_overlap_ratio; break;
            case 13: v = (double)g->contacts; break;
            case 14: v = g->diss[DEM_DISS_SLEEP]; break;
            case 15: v = g->diss[DEM_DISS_DEPART]; break;
            default: v = g->diss[ser[s].which - 5]; break;
            }
            col[i] = v;
        }
        char path[128];
        snprintf(path, sizeof path, "/diagnostics/%s", ser[s].name);
        st = h5io_write(f, path, H5IO_F64, 1, dims, col, ser[s].units, ser[s].desc, e);
    }
    free(col);
    return st;
}

static int collision(const opts *o, err_t *e)
{
    if (!o->piles) return err_set(e, ERR_INPUT, "--piles: a pile library file is required");
    if (!o->projs) return err_set(e, ERR_INPUT, "--projectiles: a projectile library is required");
    if (!o->have_pile) return err_set(e, ERR_INPUT, "--pile: an index is required");
    if (!o->have_proj) return err_set(e, ERR_INPUT, "--projectile: an index is required");
    if (!o->have_speed) return err_set(e, ERR_INPUT, "--speed: required");
    if (!o->have_angle && !o->have_angle_rad)
        return err_set(e, ERR_INPUT, "--angle: required (or --angle-rad)");
    if (o->have_angle && o->have_angle_rad)
        return err_set(e, ERR_INPUT, "--angle-rad: give --angle or --angle-rad, not both");
    if (!o->have_seed) return err_set(e, ERR_INPUT, "--seed: required");
    if (!o->out) return err_set(e, ERR_INPUT, "-o: an output file is required");
    if (o->have_ix != o->have_iy) return err_set(e, ERR_INPUT, "--impact-x/--impact-y: give both");
    collide_params P;
    material_t mat;
    ERR_TRY(collide_load(o->config, &o->sets, &P, &mat, e));
    campaign_params C;
    ERR_TRY(campaign_load(o->campaign, NULL, &C, e)); /* the [outcome] thresholds */
    piles_t pl;
    projectiles_t pr;
    piles_init(&pl);
    projectiles_init(&pr);
    int st = ERR_OK;
    collide_result r;
    memset(&r, 0, sizeof r);
    char *canon = NULL;
    h5io_file f = {.file = -1};
    ERR_TRY_GOTO(st, piles_read(&pl, o->piles, e), out);
    ERR_TRY_GOTO(st, projectiles_read(&pr, o->projs, e), out);
    /* one collision, drawn by no campaign design: no stratum, weight 1; the
     * impact point from --impact-x/y, else drawn below from the seed */
    double angle = o->have_angle_rad ? o->angle_rad : o->angle_deg * M_PI / 180.0;
    campaign_choice ch = {(size_t)o->pile, (size_t)o->proj, o->speed, angle, 0, 0,
                          (uint64_t)o->seed, -1, 1, 1};
    collide_input in;
    record_t row;
    if (o->have_ix) {
        ch.impact_x = o->ix;
        ch.impact_y = o->iy;
    } else if (P.impact_radius > 0) {
        gsl_rng *g = rng_stream(ch.seed, "collide-impact", 0, e);
        if (!g) {
            st = e->code ? e->code : ERR_RUNTIME;
            goto out;
        }
        double rr = P.impact_radius * sqrt(gsl_rng_uniform(g)), ph = 2 * M_PI * gsl_rng_uniform(g);
        gsl_rng_free(g);
        ch.impact_x = rr * cos(ph);
        ch.impact_y = rr * sin(ph);
    }
    campaign_setup(&pl, &pr, &ch, 0, &in, &row);
    /* The first-contact frame is the outcome's reference (always kept; the
     * frames are written with --frames), plus --frames N evenly spaced ones. */
    in.frames = 1 + (o->frames ? (int)o->sequence : 0);
    ERR_TRY_GOTO(st, collide_run(&P, &mat, &in, &r, e), out);
    if (r.status != DEM_OK) {
        st = err_set(e, ERR_RUNTIME, "safety stop (status %d): %s; nothing written", r.status,
                     r.message);
        goto out;
    }
    char hash[17];
    collide_hash_hex(&P, &mat, hash);
    canon = collide_canonical(&P, &mat);
    char inputs[2 * H5IO_PATH_MAX + 64];
    snprintf(inputs, sizeof inputs, "%s; %s", o->piles, o->projs);
    h5io_prov prov = {PROG, hash, canon, (uint64_t)o->seed, inputs};
    ERR_TRY_GOTO(st, h5io_create(&f, o->out, COLLISION_SCHEMA, COLLISION_SCHEMA_VERSION, &prov, e), out);
    size_t n = r.n, d1[1] = {n}, d3[2] = {n, 3};
    ERR_TRY_GOTO(st, h5io_group(&f, "/grains", "per grain: pile grains first, then the projectile's monomers", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/radius", H5IO_F64, 1, d1, r.radius, "m", "grain radius", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/mass", H5IO_F64, 1, d1, r.mass, "kg", "grain mass (4/3 pi r^3 rho of the material)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/origin", H5IO_U8, 1, d1, r.origin, "1", "0 pile grain, 1 projectile monomer", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/initial_position", H5IO_F64, 2, d3, r.pos0, "m", "positions at t = 0", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/initial_velocity", H5IO_F64, 2, d3, r.vel0, "m/s", "velocities at t = 0 (projectile: the impact velocity)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/dropped", H5IO_U8, 1, d1, r.dropped, "1", "1: left out of the scene by speed.drop_radius (final = initial position, at rest)", e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/final", "state at the end of the run", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/final/position", H5IO_F64, 2, d3, r.pos1, "m", "final positions", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/final/velocity", H5IO_F64, 2, d3, r.vel1, "m/s", "final velocities", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/final/omega", H5IO_F64, 2, d3, r.omega1, "rad/s", "final spins", e), fail);
    if (o->frames) {
        ERR_TRY_GOTO(st, h5io_group(&f, "/frames", "kept frames for rendering and the outcome's "
                                    "reference state", e), fail);
        for (int k = 0; k < COLLIDE_NFRAMES; k++) {
            if (!r.have_frame[k]) continue;
            char g[64], p[96];
            snprintf(g, sizeof g, "/frames/%s", collide_frame_names[k]);
            ERR_TRY_GOTO(st, h5io_group(&f, g, "grain state at this moment", e), fail);
            ERR_TRY_GOTO(st, h5io_attr_f64(&f, g, "time", r.frame_time[k], e), fail);
            snprintf(p, sizeof p, "%s/position", g);
            ERR_TRY_GOTO(st, h5io_write(&f, p, H5IO_F64, 2, d3, r.frame_pos[k], "m", "positions", e), fail);
            snprintf(p, sizeof p, "%s/velocity", g);
            ERR_TRY_GOTO(st, h5io_write(&f, p, H5IO_F64, 2, d3, r.frame_vel[k], "m/s", "velocities", e), fail);
        }
        for (size_t k = 0; k < r.nseq; k++) {
            char g[64], p[96];
            snprintf(g, sizeof g, "/frames/seq_%04zu", k);
            ERR_TRY_GOTO(st, h5io_group(&f, g, "animation frame (--frames N): grain state at run.t_end k/(N-1)", e), fail);
            ERR_TRY_GOTO(st, h5io_attr_f64(&f, g, "time", r.seq_time[k], e), fail);
            snprintf(p, sizeof p, "%s/position", g);
            ERR_TRY_GOTO(st, h5io_write(&f, p, H5IO_F64, 2, d3, r.seq_pos + 3 * n * k, "m", "positions", e), fail);
            snprintf(p, sizeof p, "%s/velocity", g);
            ERR_TRY_GOTO(st, h5io_write(&f, p, H5IO_F64, 2, d3, r.seq_vel + 3 * n * k, "m/s", "velocities", e), fail);
        }
    }
    ERR_TRY_GOTO(st, h5io_group(&f, "/diagnostics", "time series every run.diag_every steps", e), fail);
    ERR_TRY_GOTO(st, write_series(&f, &r, e), fail);
    /* the record as the campaign writes it (src/campaign/campaign.c): inputs
     * by campaign_setup (above), then campaign_record_result */
    ERR_TRY_GOTO(st, campaign_record_result(&C.outcome, &P, &pl, &r, &row, e), fail);
    ERR_TRY_GOTO(st, record_write(&f, &row, 1, e), fail);
    struct { const char *k; double v; } af[] = {
        {"speed", o->speed}, {"angle", in.angle}, {"impact_x", in.impact_x},
        {"impact_y", in.impact_y}, {"first_contact_x", r.first_contact[0]},
        {"first_contact_y", r.first_contact[1]}, {"first_contact_z", r.first_contact[2]},
        {"first_contact_time", r.first_contact_time}, {"azimuth", r.azimuth},
        {"chondrule_radius", P.chondrule_radius > 0 ? P.chondrule_radius : pl.chondrule_radius},
        {"pile_radius", pl.pile_radius}, {"wall_s", r.wall_s}, {"particle_steps", r.particle_steps},
        {"dt", r.dt}, {"dt_first", r.dt_first}, {"dt_low", r.dt_low}, {"dt_high", r.dt_high}, {"energy_error", r.energy_error}, {"energy_scale", r.energy_scale},
        {"t_stop", r.t_stop}, {"stiffness", r.stiffness}, {"reach", r.reach},
        {"settle_cpu_s", r.settle_cpu_s}, {"settle_ke_end", r.settle_ke_end},
        {"settle_shift_max", r.settle_shift_max}};
    for (size_t k = 0; k < sizeof af / sizeof af[0]; k++)
        ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", af[k].k, af[k].v, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "pile", o->pile, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "projectile", o->proj, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "steps", r.steps, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "status", r.status, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "retries", r.retries, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_pile", (int64_t)r.n_pile, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_grains", (int64_t)r.n, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "quiet_stop", r.quiet_stop, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_departed", (int64_t)r.n_departed, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_blocked", (int64_t)r.n_blocked, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "settle_steps", r.settle_steps, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_dropped", (int64_t)r.n_dropped, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_pinned", (int64_t)r.n_pinned, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_woken", (int64_t)r.n_woken, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "n_slept", (int64_t)r.n_slept, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "seat_shift", r.seat.shift, e), fail); /* m */
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "seat_residual", r.seat.residual, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "seat_contacts", r.seat.contacts, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "seat_added", r.seat.added, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "seat_sweeps", r.seat.sweeps, e), fail);
    ERR_TRY_GOTO(st, h5io_commit(&f, e), fail);
    goto out;
fail:
    h5io_abort(&f);
out:
    free(canon);
    collide_result_free(&r);
    piles_free(&pl);
    projectiles_free(&pr);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage();
            return 0;
        }
        if (!strcmp(argv[i], "--config-doc")) {
            conf_doc_markdown(&collide_schema, stdout);
            conf_doc_markdown(&material_schema, stdout);
            return 0;
        }
    }
    err_t e = CLI_ERR(PROG);
    opts o;
    if (parse(argc, argv, &o, &e)) return cli_fail(PROG, &e);
    int st = o.two_body ? two_body(&o, &e) : collision(&o, &e);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
