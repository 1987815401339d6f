/* collide: one collision (or a two-body test collision) from the libraries,
 * the stage config and the material (docs/engine.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <gsl/gsl_rng.h>

#include "collide.h"
#include "rim.h"
#include "rng.h"

/* Chondrule radius when neither the config nor the pile library gives one
 * (paper, "Predicted Rim Growth": R_ch = 500 um). */
static const double DEFAULT_CHONDRULE_RADIUS = 500e-6;
/* Two-body runs start this many steps' travel apart (just before contact). */
static const double TWO_BODY_LEAD_STEPS = 5.0;

static const conf_key collide_keys[] = {
    {"run", "t_end", CONF_REAL, "s", "5e-6", 1e-12, 1e-3, NULL, offsetof(collide_params, t_end),
     "simulated time of one collision (paper: runs stop after 5 us)"},
    {"run", "diag_every", CONF_INT, "1", "200", 1, 1e9, NULL, offsetof(collide_params, diag_every),
     "steps between diagnostics samples and safety checks"},
    {"model", "law", CONF_STR, "", "paper", 0, 0, "paper|hertz|hertz_damped|jkr",
     offsetof(collide_params, law), "contact law (docs/physics.md lists them)"},
    {"model", "material", CONF_STR, "", "builtin", 0, 0, NULL, offsetof(collide_params, material),
     "material file; a relative path is found from the config file's folder, then from the "
     "installed data folder (materials/ice.conf); builtin: the built-in paper ice"},
    {"model", "eta_form", CONF_STR, "", "contact_time", 0, 0, "contact_time|paper_dt",
     offsetof(collide_params, eta_form),
     "friction regularisation eta of the sliding, rolling and twisting friction: contact_time = "
     "m_red / (eta_time x the pair's Hertz contact time at its adhesion-well speed), independent "
     "of dt up to dt_factor 0.02 (capped at eta_factor m_red / dt for stability above); "
     "paper_dt = the paper's eta_factor m_red / dt (docs/physics.md)"},
    {"model", "eta_time", CONF_REAL, "1", "0.2", 1e-4, 100, NULL,
     offsetof(collide_params, eta_time),
     "eta_form contact_time: the friction's relaxation time m_red / eta in units of the pair's "
     "Hertz contact time at its adhesion-well speed; 0.2 = the paper's eta at dt_factor 0.02 "
     "(docs/physics.md)"},
    {"model", "eta_factor", CONF_REAL, "1", "0.1", 1e-6, 10, NULL,
     offsetof(collide_params, eta_factor),
     "eta_form paper_dt: friction regularisation eta = eta_factor m_red / dt (paper: 0.1); "
     "contact_time: the stability cap of eta"},
    {"model", "energy_max", CONF_REAL, "1", "0.05", 1e-9, 1e9, NULL,
     offsetof(collide_params, energy_max),
     "safety: stop (status 6) when the energy budget is off by more than this fraction of the "
     "largest energy the scene has held (kinetic + |elastic| + |adhesion|)"},
    {"model", "eta_coordination", CONF_BOOL, "", "true", 0, 1, NULL,
     offsetof(collide_params, eta_coordination),
     "divide each contact's eta by the larger coordination number of its two grains: the "
     "paper's eta on every contact of a packed grain adds up to an unstable explicit damper "
     "(docs/physics.md); false = the paper's eta on every contact"},
    {"model", "dt", CONF_REAL, "s", "0", 0, 1e-6, NULL, offsetof(collide_params, dt),
     "fixed timestep; 0 = dt_factor x shortest contact time"},
    {"model", "dt_factor", CONF_REAL, "1", "0.02", 1e-5, 1, NULL,
     offsetof(collide_params, dt_factor),
     "timestep as a fraction of the Hertz contact time of the smallest pair at the reference "
     "speed (docs/physics.md, timestep; convergence measured in tests/test_two_body.c)"},
    {"model", "dt_adapt", CONF_BOOL, "", "false", 0, 1, NULL, offsetof(collide_params, dt_adapt),
     "adaptive timestep: every model.dt_adapt_every steps and after every list rebuild, dt = "
     "dt_factor x the shortest Hertz contact time of the live pairs (in contact or closing in, "
     "at their own radii, masses and energy-equivalent speeds), shrinking at once, growing by at "
     "most model.dt_growth, never above dt_factor x the smallest pair's time at its well speed "
     "(docs/engine.md, \"The adaptive timestep\"); false = dt fixed by the impact speed"},
    {"model", "dt_adapt_every", CONF_INT, "1", "5", 1, 1e6, NULL,
     offsetof(collide_params, dt_adapt_every), "adaptive timestep: steps between updates"},
    {"model", "dt_growth", CONF_REAL, "1", "1.05", 1, 2, NULL, offsetof(collide_params, dt_growth),
     "adaptive timestep: largest growth factor per update"},
    {"model", "dt_max_fraction", CONF_REAL, "1", "0.1", 1e-5, 1, NULL,
     offsetof(collide_params, dt_max_fraction),
     "safety: stop when dt exceeds this fraction of the shortest contact time in the scene"},
    {"model", "overlap_max", CONF_REAL, "1", "0.6", 1e-4, 1, NULL,
     offsetof(collide_params, overlap_max),
     "safety: stop when an overlap exceeds this x R_red (the contact circle is then "
     "sqrt(0.6) = 0.77 of the smaller grain's radius; docs/engine.md, \"The overlap stops\")"},
    {"model", "overlap_hertz", CONF_REAL, "1", "0.3", 1e-4, 1, NULL,
     offsetof(collide_params, overlap_hertz),
     "the Hertz law's range: the diagnostics samples whose largest overlap exceeds this x R_red "
     "are counted (record column overlap_beyond; overlap_peak the largest sampled overlap); "
     "at most model.overlap_max"},
    {"model", "dt_retries", CONF_INT, "1", "2", 0, 10, NULL, offsetof(collide_params, dt_retries),
     "a run stopped by a safety check for NaN, the timestep or the energy budget is rerun from "
     "the start with dt and eta_factor halved (the same friction eta), at most this many "
     "times; an overlap stop is not (docs/engine.md, \"Adapting the timestep\"); 0: never"},
    {"neigh", "skin_factor", CONF_REAL, "1", "0.3", 0.01, 10, NULL,
     offsetof(collide_params, skin_factor), "Verlet skin in units of the smallest radius"},
    {"neigh", "sort_every", CONF_INT, "1", "20", 0, 1e9, NULL, offsetof(collide_params, sort_every),
     "reorder grains spatially every this many list rebuilds (0: never)"},
    {"neigh", "partial_max", CONF_REAL, "1", "0.5", 0, 1, NULL,
     offsetof(collide_params, neigh_partial),
     "a list rebuild searches only around the grains that moved since the last one while "
     "they are at most this fraction of the scene (the same list as a full build, so the same "
     "results bit for bit; docs/engine.md, \"Partial list builds\"); 0: always a full build"},
    {"wall", "enabled", CONF_BOOL, "", "true", 0, 1, NULL, offsetof(collide_params, wall),
     "the chondrule surface is an infinitely heavy wall with the same contact law"},
    {"wall", "chondrule_radius", CONF_REAL, "m", "0", 0, 1, NULL,
     offsetof(collide_params, chondrule_radius),
     "chondrule radius; 0 = the pile library's value (paper: 500 um)"},
    {"drag", "tau", CONF_REAL, "s", "1e-6", 0, 1, NULL, offsetof(collide_params, drag_tau),
     "drag time of F = -m v / tau on grains beyond the drag radius (stands in for the "
     "unmodelled rim; project choice, docs/physics.md); 0 = no drag"},
    {"drag", "radius", CONF_REAL, "m", "0", 0, 1, NULL, offsetof(collide_params, drag_radius),
     "cylindrical radius beyond which drag acts; 0 = the pile radius (paper: 50 um)"},
    {"projectile", "gap", CONF_REAL, "m", "1e-7", 0, 1e-3, NULL, offsetof(collide_params, gap),
     "clearance along the path between the projectile and its first touch at t = 0 (capped at 1 percent of the run at the impact speed)"},
    {"projectile", "impact_radius", CONF_REAL, "m", "0", 0, 1e-3, NULL,
     offsetof(collide_params, impact_radius),
     "impact points are drawn uniformly in a disk of this radius around the axis (0: axis)"},
    {"speed", "stiffness", CONF_REAL, "1", "1", 1e-6, 1, NULL, offsetof(collide_params, stiffness),
     "Young's modulus factor (the standard DEM speed-up: t_c and dt grow as factor^-2/5; "
     "adhesion force kept; distortions in docs/engine.md); 1 = the material's modulus"},
    {"speed", "stiffness_overlap", CONF_REAL, "1", "0.1", 1e-3, 1, NULL,
     offsetof(collide_params, stiffness_overlap),
     "the stiffness factor is raised (never above 1) so that the Hertz head-on overlap of the "
     "smallest pair at the impact speed stays below this x R_red"},
    {"pile", "seat", CONF_BOOL, "", "false", 0, 1, NULL, offsetof(collide_params, seat),
     "before the impact, bring every contact of the pile's library (grain-grain and "
     "grain-chondrule) to the law's equilibrium overlap delta_eq, where the normal force "
     "vanishes, by Gauss-Seidel sweeps that move both grains of a contact: the library deposits "
     "contacts at delta = 0, out of adhesive equilibrium; a seating that would leave a grain "
     "unlinked from the chondrule is an error (docs/piles.md, \"Seating\")"},
    {"pile", "seat_tol", CONF_REAL, "1", "1e-9", 0, 1e-3, NULL, offsetof(collide_params, seat_tol),
     "pile.seat: two grains (or a grain and the chondrule) are in contact in the library when "
     "their gap is below this x the sum of their radii"},
    {"pile", "seat_res", CONF_REAL, "1", "1e-3", 1e-9, 0.9, NULL, offsetof(collide_params, seat_res),
     "pile.seat: the seating sweeps stop when every contact's overlap is within this x its "
     "delta_eq of delta_eq (1e-3: every contact force below 2e-3 of the adhesion force)"},
    {"pile", "seat_sweeps", CONF_INT, "1", "3000", 1, 1e7, NULL,
     offsetof(collide_params, seat_sweeps),
     "pile.seat: the seating stops after this many sweeps over the contacts even when a few "
     "over-constrained contacts are still off by more than seat_res (docs/piles.md, "
     "\"Seating\": most default piles converge in 100-600 sweeps)"},
    {"pile", "seat_omega", CONF_REAL, "1", "1.9", 0.1, 1.99, NULL,
     offsetof(collide_params, seat_omega),
     "pile.seat: over-relaxation factor of the Gauss-Seidel seating sweeps (1: plain "
     "projection; 1.9 needs the fewest sweeps on the default library, docs/piles.md)"},
    {"speed", "settle", CONF_BOOL, "", "false", 0, 1, NULL, offsetof(collide_params, settle),
     "relax the pile alone with extra drag before the projectile arrives; the relaxed pile is "
     "the t = 0 state (its cost is reported apart)"},
    {"speed", "settle_tau", CONF_REAL, "s", "0", 0, 1e-3, NULL, offsetof(collide_params, settle_tau),
     "drag time F = -m v / tau on every grain during the settling; 0 = 3 x the contact time of "
     "the smallest pair at the adhesion-well speed (near critical damping)"},
    {"speed", "settle_ke", CONF_REAL, "1", "1e-6", 1e-15, 1, NULL,
     offsetof(collide_params, settle_ke),
     "settling ends when the pile's kinetic energy is below this x |its potential energy|"},
    {"speed", "settle_tmax", CONF_REAL, "s", "1e-6", 1e-12, 1e-3, NULL,
     offsetof(collide_params, settle_tmax), "settling gives up after this simulated time"},
    {"speed", "freeze", CONF_BOOL, "", "false", 0, 1, NULL, offsetof(collide_params, freeze),
     "active set: pile grains start frozen (no force evaluation, no integration) and wake when "
     "an active grain makes or breaks a contact with them or touches them faster than the wake "
     "speed; false = every grain active"},
    {"speed", "wake_fraction", CONF_REAL, "1", "1e-3", 0, 1, NULL,
     offsetof(collide_params, wake_fraction),
     "wake speed as a fraction of the impact speed (speed.freeze)"},
    {"speed", "sleep_fraction", CONF_REAL, "1", "0", 0, 1, NULL,
     offsetof(collide_params, sleep_fraction),
     "re-freezing: an active grain whose speed and spin speed |w| r stay below this x the impact "
     "speed for speed.sleep_window is put back to rest (its kinetic energy booked as "
     "dissipation) and wakes again like a frozen grain; keep it below speed.wake_fraction; "
     "0 = off"},
    {"speed", "sleep_window", CONF_REAL, "s", "2e-8", 0, 1e-3, NULL,
     offsetof(collide_params, sleep_window),
     "re-freezing: how long a grain must stay that slow before it is put to rest"},
    {"speed", "drop_radius", CONF_REAL, "m", "0", 0, 1e-2, NULL,
     offsetof(collide_params, drop_radius),
     "far grains dropped: pile grains farther from the projectile centre at t = 0 than the reach "
     "drop_radius x max(1, (KE / drop_ke_ref)^(1/3)) + projectile radius are left out of the "
     "scene (kept at their initial positions, flagged), an outer shell min(4 mean radii, reach/2) "
     "is pinned; 0 = off"},
    {"speed", "drop_ke_ref", CONF_REAL, "J", "1e-10", 1e-20, 1, NULL,
     offsetof(collide_params, drop_ke_ref),
     "impact energy at which the reach starts to grow as KE^(1/3) (crater volume ~ KE)"},
    {"speed", "quiet_ke", CONF_REAL, "1", "0", 0, 1, NULL, offsetof(collide_params, quiet_ke),
     "early stop: end the run when the kinetic energy is below this x the impact KE and no "
     "contact was made or broken for speed.quiet_window; 0 = off (run to t_end)"},
    {"speed", "quiet_window", CONF_REAL, "s", "5e-7", 0, 1e-3, NULL,
     offsetof(collide_params, quiet_window),
     "early stop: how long the scene must stay quiet (sampled every run.diag_every steps)"},
    {"speed", "depart", CONF_BOOL, "", "false", 0, 1, NULL, offsetof(collide_params, depart),
     "at every diagnostics sample, take out of the scene the pieces that have left for good "
     "(touching neither the chondrule nor anything else, moving away from the chondrule, no "
     "grain on its present straight line meeting them before run.t_end); each is placed at the "
     "end where its flight takes it (docs/engine.md, \"Departed material\")"},
    {"twobody", "tmax", CONF_REAL, "1", "30", 1, 1e6, NULL, offsetof(collide_params, twobody_tmax),
     "two-body mode: a pair still touching after this many contact times is stuck"},
};

const conf_schema collide_schema = {
    "collide", "dustrim-collide: one collision of a projectile into a dust pile (DEM).",
    collide_keys, sizeof collide_keys / sizeof collide_keys[0]};

int collide_load(const char *path, const cli_sets *sets, collide_params *P, material_t *mat,
                 err_t *e)
{
    if (path) ERR_TRY(conf_load(&collide_schema, path, P, e));
    else ERR_TRY(conf_defaults(&collide_schema, P, e));
    char from_file[CONF_STR_MAX];
    snprintf(from_file, sizeof from_file, "%s", P->material);
    int nsets = sets ? sets->nsets : 0;
    for (int i = 0; i < nsets; i++) {
        char key[CONF_STR_MAX];
        const char *eq = strchr(sets->sets[i], '=');
        size_t len = eq ? (size_t)(eq - sets->sets[i]) : strlen(sets->sets[i]);
        if (len >= sizeof key) len = sizeof key - 1;
        memcpy(key, sets->sets[i], len);
        key[len] = 0;
        if (eq && conf_find(&material_schema, key)) continue;
        ERR_TRY(conf_set(&collide_schema, P, sets->sets[i], e));
    }
    /* model.material: against the config file's folder (a --set value: the
     * current folder), then the installed data folder (conf_resolve_path);
     * the hash and the canonical text keep the value as written. */
    if (strcmp(P->material, "builtin")) {
        char mpath[4096];
        int from_set = strcmp(from_file, P->material) != 0;
        ERR_TRY(conf_resolve_path(from_set ? NULL : path, P->material, mpath, sizeof mpath, e));
        ERR_TRY(conf_load(&material_schema, mpath, mat, e));
    }
    else ERR_TRY(conf_defaults(&material_schema, mat, e));
    for (int i = 0; i < nsets; i++) {
        char key[CONF_STR_MAX];
        const char *eq = strchr(sets->sets[i], '=');
        if (!eq) continue;
        size_t len = (size_t)(eq - sets->sets[i]);
        if (len >= sizeof key) len = sizeof key - 1;
        memcpy(key, sets->sets[i], len);
        key[len] = 0;
        if (conf_find(&material_schema, key)) ERR_TRY(conf_set(&material_schema, mat, sets->sets[i], e));
    }
    if (P->overlap_hertz > P->overlap_max)
        return err_set(e, ERR_INPUT, "%s: model.overlap_hertz = %g must not exceed "
                       "model.overlap_max = %g", path ? path : "defaults", P->overlap_hertz,
                       P->overlap_max);
    /* a grain put to rest below the sleep speed must not be woken at once by
     * a neighbour that is just as slow */
    if (P->sleep_fraction > 0.0 && P->sleep_fraction >= P->wake_fraction)
        return err_set(e, ERR_INPUT, "%s: speed.sleep_fraction = %g must be below "
                       "speed.wake_fraction = %g", path ? path : "defaults", P->sleep_fraction,
                       P->wake_fraction);
    return ERR_OK;
}

char *collide_canonical(const collide_params *P, const material_t *mat)
{
    char *a = conf_canonical(&collide_schema, P), *b = conf_canonical(&material_schema, mat);
    char *out = NULL;
    if (a && b) {
        out = malloc(strlen(a) + strlen(b) + 2);
        if (out) sprintf(out, "%s\n%s", a, b);
    }
    free(a);
    free(b);
    return out;
}

void collide_hash_hex(const collide_params *P, const material_t *mat, char out[17])
{
    uint64_t h = conf_hash(&collide_schema, P) ^ (conf_hash(&material_schema, mat) * 1099511628211u);
    snprintf(out, 17, "%016llx", (unsigned long long)h);
}

/* The speed a pair reaches falling into the adhesion well. */
static double well_speed(const contact_model *cm, double rred, double mred)
{
    return contact_well_speed(cm, rred, mred);
}

double collide_timestep(const collide_params *P, const contact_model *cm, double r_min,
                        double m_min, double v)
{
    if (P->dt > 0.0) return P->dt;
    double rred = 0.5 * r_min, mred = 0.5 * m_min, vref = v;
    double vwell = well_speed(cm, rred, mred);
    if (vwell > vref) vref = vwell;
    return P->dt_factor * contact_hertz_time(cm, rred, mred, vref);
}

static double sphere_mass(double r, double rho) { return 4.0 / 3.0 * M_PI * r * r * r * rho; }

int collide_model(const collide_params *P, const material_t *mat, double stiffness,
                  contact_model *cm, err_t *e)
{
    material_t m = *mat;
    m.Y *= stiffness;
    ERR_TRY(contact_setup(cm, &m, P->law, P->eta_factor, 1.0, e));
    return contact_set_eta(cm, P->eta_form, P->eta_time, e);
}

/* Stiffness factor actually used: speed.stiffness, raised so that the Hertz
 * head-on maximum overlap of the smallest pair at speed v,
 * delta = (15 m v^2 / (16 M sqrt(R)))^(2/5) (energy balance of the Hertz
 * potential, physics.md section 3), stays below stiffness_overlap x R. */
static double stiffness_used(const collide_params *P, const material_t *mat, double rmin,
                             double v)
{
    double s = P->stiffness;
    if (s >= 1.0) return 1.0;
    double rred = 0.5 * rmin, mred = 0.5 * sphere_mass(rmin, mat->rho);
    double M = material_M(mat), dlim = P->stiffness_overlap * rred;
    double need = 15.0 * mred * v * v / (16.0 * M * sqrt(rred) * pow(dlim, 2.5));
    if (need > s) s = need;
    return s < 1.0 ? s : 1.0;
}

int collide_two_body(const collide_params *P, const material_t *mat, double r1, double r2,
                     double v, collide_two_body_result *out, err_t *e)
{
    memset(out, 0, sizeof *out);
    if (!(r1 > 0) || !(r2 > 0)) return err_set(e, ERR_INPUT, "--radius: must be positive");
    if (!(v > 0)) return err_set(e, ERR_INPUT, "--speed: must be positive");
    contact_model cm;
    double rmin = r1 < r2 ? r1 : r2;
    ERR_TRY(collide_model(P, mat, stiffness_used(P, mat, rmin, v), &cm, e));
    double m1 = sphere_mass(r1, mat->rho), m2 = sphere_mass(r2, mat->rho);
    double mmin = m1 < m2 ? m1 : m2;
    double dt = collide_timestep(P, &cm, rmin, mmin, v);
    cm.dt = dt;
    ERR_TRY(cm.law->validate(&cm, e));
    double rred = r1 * r2 / (r1 + r2), mred = m1 * m2 / (m1 + m2);
    double gap = TWO_BODY_LEAD_STEPS * v * dt;
    double pos[6] = {0, 0, 0, 0, 0, -(r1 + r2 + gap)};
    double vel[6] = {0, 0, -v * m2 / (m1 + m2), 0, 0, v * m1 / (m1 + m2)};
    double rad[2] = {r1, r2}, mass[2] = {m1, m2};
    dem_params par = {0};
    par.dt = dt;
    par.skin = r1 + r2;
    par.cell_extra = par.skin;
    par.overlap_max = P->overlap_max;
    par.overlap_hertz = P->overlap_hertz;
    par.dt_max_fraction = P->dt_max_fraction;
    dem_t d;
    ERR_TRY(dem_init(&d, 2, pos, vel, NULL, rad, mass, NULL, &cm, &par, e));
    dem_diag_t g0, g;
    dem_diag(&d, &g0);
    out->ke0 = g0.total;
    double vref = v;
    double tc = contact_hertz_time(&cm, rred, mred, vref);
    if (cm.gamma_eff > 0 || !strcmp(P->law, "jkr")) {
        /* with adhesion the pair may rattle in the well: allow for the slower
         * low-speed contact too */
        double tw = contact_hertz_time(&cm, rred, mred, 1e-2 * vref);
        if (tw > tc) tc = tw;
    }
    double tmax = gap / v + P->twobody_tmax * tc;
    int touched = 0, separated = 0, st = ERR_OK;
    double t_on = 0, t_off = 0, dmax = 0, dprev = -gap;
    int aprev = 0;
    while (d.t < tmax) {
        ERR_TRY_GOTO(st, dem_step(&d, e), done);
        double dl = d.nl.np ? d.pdelta[d.cur][0] : -INFINITY;
        int act = d.nl.np ? d.pact[0] : 0;
        if (act && !aprev) {
            double th = -dprev / (dl - dprev);
            if (!touched) t_on = d.t - d.par.dt + th * d.par.dt;
            touched = 1;
        }
        if (!act && aprev) {
            double b = dprev > 0 && dl <= 0 ? 0.0 : dl; /* jkr break: at the step */
            double th = (dl - dprev) != 0 ? (b - dprev) / (dl - dprev) : 1.0;
            t_off = d.t - d.par.dt + th * d.par.dt;
        }
        if (dl > dmax) dmax = dl;
        dprev = dl;
        aprev = act;
        if (touched && !act) {
            double w = (DEM_VZ(&d, 0) - DEM_VZ(&d, 1)) * (DEM_Z(&d, 0) > DEM_Z(&d, 1) ? 1.0 : -1.0);
            if (w > 0) {
                separated = 1;
                break;
            }
        }
        if (d.step % P->diag_every == 0) {
            dem_diag(&d, &g);
            ERR_TRY_GOTO(st, dem_check(&d, &g, e), done);
        }
    }
    dem_diag(&d, &g);
    out->stuck = !separated;
    out->restitution = separated ? fabs(DEM_VZ(&d, 0) - DEM_VZ(&d, 1)) / v : 0.0;
    out->contact_time = separated ? t_off - t_on : d.t - t_on;
    out->max_overlap = dmax;
    out->dt = dt;
    out->steps = d.step;
    out->energy_error = fabs(g.total - g0.total) / g0.total; /* g0.total = impact KE here */
    out->diss_normal = g.diss[DEM_DISS_NORMAL];
done:
    dem_free(&d);
    return st;
}

const char *const collide_frame_names[COLLIDE_NFRAMES] = {"first_contact", "mid", "end"};

void collide_result_free(collide_result *r)
{
    free(r->radius), free(r->mass), free(r->origin), free(r->pos0), free(r->vel0);
    free(r->pos1), free(r->vel1), free(r->omega1), free(r->diag), free(r->dropped);
    for (int f = 0; f < COLLIDE_NFRAMES; f++) free(r->frame_pos[f]), free(r->frame_vel[f]);
    free(r->seq_pos), free(r->seq_vel), free(r->seq_time);
    memset(r, 0, sizeof *r);
}

/* Uniform random rotation matrix from three uniforms (Shoemake 1992). */
static void random_rotation(gsl_rng *g, double R[9])
{
    double u1 = gsl_rng_uniform(g), u2 = gsl_rng_uniform(g), u3 = gsl_rng_uniform(g);
    double a = sqrt(1 - u1), b = sqrt(u1);
    double q0 = a * sin(2 * M_PI * u2), q1 = a * cos(2 * M_PI * u2);
    double q2 = b * sin(2 * M_PI * u3), q3 = b * cos(2 * M_PI * u3);
    /* q = (w = q3, x = q0, y = q1, z = q2) */
    double w = q3, x = q0, y = q1, z = q2;
    R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - z * w), R[2] = 2 * (x * z + y * w);
    R[3] = 2 * (x * y + z * w), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - x * w);
    R[6] = 2 * (x * z - y * w), R[7] = 2 * (y * z + x * w), R[8] = 1 - 2 * (x * x + y * y);
}

/* The full-scene state (n x 3 rows) from the simulated subset sel[0..m):
 * dropped grains stay at their initial positions, at rest. */
static void scene_state(const collide_result *r, const dem_t *d, const size_t *sel, double *tmp,
                        double *pos, double *vel, double *omega)
{
    size_t m = d->n;
    double *outs[3] = {pos, vel, omega};
    for (int a = 0; a < 3; a++) {
        if (!outs[a]) continue;
        dem_state(d, a == 0 ? tmp : NULL, a == 1 ? tmp : NULL, a == 2 ? tmp : NULL);
        if (a == 0) memcpy(outs[a], r->pos0, 3 * r->n * sizeof(double));
        else memset(outs[a], 0, 3 * r->n * sizeof(double));
        for (size_t q = 0; q < m; q++)
            for (int c = 0; c < 3; c++) outs[a][3 * sel[q] + c] = tmp[3 * q + c];
    }
}

static int keep_frame(collide_result *r, int f, const dem_t *d, const size_t *sel, double *tmp,
                      err_t *e)
{
    size_t n = r->n;
    if (!r->frame_pos[f]) {
        r->frame_pos[f] = malloc(3 * n * sizeof(double));
        r->frame_vel[f] = malloc(3 * n * sizeof(double));
        if (!r->frame_pos[f] || !r->frame_vel[f]) return err_set(e, ERR_RUNTIME, "out of memory");
    }
    scene_state(r, d, sel, tmp, r->frame_pos[f], r->frame_vel[f], NULL);
    r->frame_time[f] = d->t;
    r->have_frame[f] = 1;
    return ERR_OK;
}

/* Sequence frame k (collide_input.frames) from the current state; its time
 * becomes the state's when it was taken during the run (within dt/2 of the
 * nominal one), and stays nominal when it fills the rest after an early stop. */
static void keep_seq(collide_result *r, size_t k, const dem_t *d, const size_t *sel, double *tmp,
                     int during)
{
    size_t n3 = 3 * r->n;
    scene_state(r, d, sel, tmp, r->seq_pos + k * n3, r->seq_vel + k * n3, NULL);
    if (during) r->seq_time[k] = d->t;
}

static int push_diag(collide_result *r, const dem_diag_t *g, err_t *e)
{
    if (r->ndiag == r->cap_diag) {
        size_t cap = r->cap_diag ? 2 * r->cap_diag : 256;
        dem_diag_t *q = realloc(r->diag, cap * sizeof *q);
        if (!q) return err_set(e, ERR_RUNTIME, "out of memory for diagnostics");
        r->diag = q;
        r->cap_diag = cap;
    }
    r->diag[r->ndiag++] = *g;
    return ERR_OK;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* Default settling drag time in contact times of the smallest pair at the
 * adhesion-well speed: a damped oscillator m x'' = -k x - m x'/tau is
 * critically damped at tau = 1/(2 omega) = t_c / (2 pi) for the fastest
 * contacts; 3 t_c leaves the small grains underdamped but lets the large
 * ones (longer contact times) relax without being overdamped. */
static const double SETTLE_TAU_TC = 3.0;
/* Thickness of the pinned boundary shell of a cut scene, in mean pile grain
 * radii (two mean grain layers hold the cut surface in place), and at most
 * this fraction of the reach. */
static const double DROP_SHELL_RADII = 4.0;
static const double DROP_SHELL_MAX = 0.5;

/* Seat the pile's contacts (pile.seat; docs/piles.md, "Seating").  The
 * library contacts (pairs, and grain-chondrule pairs, whose library gap is
 * below seat_tol x the sum of their radii) are brought to their equilibrium
 * overlap delta_eq(R_red) together, by projected Gauss-Seidel sweeps with
 * over-relaxation: each contact in turn moves its two grains along their
 * line of centres, in inverse proportion to their masses (the chondrule does
 * not move), so that the pair sits at delta_eq.  Contacts are visited in
 * library order (supports first).  Pairs that the seating pushes into
 * overlap join the set.  It stops when every contact is within seat_res x
 * delta_eq of its equilibrium overlap; a pile not seated after seat_sweeps
 * sweeps, or one whose seating opens a library contact (delta <= 0), is an
 * error: seating never detaches a grain. */
typedef struct {
    int32_t i, j;           /* 1, grains (j = -1: the chondrule) */
    double target;          /* m, centre distance at delta_eq */
    double deq;             /* m, delta_eq of the pair */
} seat_contact;

typedef struct {
    seat_contact *c;        /* contacts */
    size_t n, cap;          /* 1 */
} seat_set;

static int seat_add(seat_set *s, int32_t i, int32_t j, double target, double deq, err_t *e)
{
    if (s->n == s->cap) {
        size_t cap = s->cap ? 2 * s->cap : 1024;
        seat_contact *q = realloc(s->c, cap * sizeof *q);
        if (!q) return err_set(e, ERR_RUNTIME, "pile.seat: out of memory for %zu contacts", cap);
        s->c = q;
        s->cap = cap;
    }
    s->c[s->n++] = (seat_contact){i, j, target, deq};
    return ERR_OK;
}

static double seat_dist(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

static int seat_cmp(const void *pa, const void *pb)
{
    const seat_contact *a = pa, *b = pb;
    if (a->i != b->i) return a->i < b->i ? -1 : 1;
    return (a->j > b->j) - (a->j < b->j);
}

/* Add the pairs of the neighbour list nl (built on xr) that are library
 * contacts (lib = 1: gap in the library positions lib_pos below tol x the
 * radius sum) or, lib = 0, that are not library contacts but overlap in pos. */
static int seat_collect(const contact_model *cm, const neigh_t *nl, const double *lib_pos,
                        const double *pos, const double *radius, double tol, int lib,
                        seat_set *s, long *added, err_t *e)
{
    const size_t nsorted = s->n; /* s->c[0 .. nsorted) is sorted (seat_cmp) */
    for (size_t k = 0; k < nl->np; k++) {
        int32_t i = nl->pi[k], j = nl->pj[k];
        if (i < j) { int32_t t = i; i = j; j = t; } /* the later grain first */
        double sr = radius[i] + radius[j];
        int is_lib = seat_dist(lib_pos + 3 * i, lib_pos + 3 * j) - sr <= tol * sr;
        if (lib ? !is_lib : (is_lib || seat_dist(pos + 3 * i, pos + 3 * j) >= sr)) continue;
        seat_contact key = {i, j, 0, 0};
        if (!lib && bsearch(&key, s->c, nsorted, sizeof key, seat_cmp)) continue; /* seated already */
        double deq = contact_delta_eq(cm, radius[i] * radius[j] / sr);
        ERR_TRY(seat_add(s, i, j, sr - deq, deq, e));
        if (added) (*added)++;
    }
    return ERR_OK;
}

static int seat_pile(const collide_params *P, const contact_model *cm, const dem_params *par,
                     size_t np, double *pos, const double *radius, const double *mass,
                     collide_seat_info *info, err_t *e)
{
    memset(info, 0, sizeof *info);
    const double tol = P->seat_tol, rw = par->wall_radius, *wc = par->wall_center;
    double *lib = malloc(3 * np * sizeof *lib), *xr = malloc(4 * np * sizeof *xr);
    double *w = malloc(np * sizeof *w);
    seat_set s = {0};
    neigh_t nl;
    neigh_init(&nl);
    int st = ERR_OK;
    if (!lib || !xr || !w) {
        st = err_set(e, ERR_RUNTIME, "pile.seat: out of memory for %zu grains", np);
        goto done;
    }
    memcpy(lib, pos, 3 * np * sizeof *lib);
    double rmean = 0.0, rmax = 0.0;
    for (size_t i = 0; i < np; i++) {
        for (int c = 0; c < 3; c++) xr[4 * i + c] = pos[3 * i + c];
        xr[4 * i + 3] = radius[i];
        rmean += radius[i] / (double)np;
        if (radius[i] > rmax) rmax = radius[i];
        w[i] = 1.0 / mass[i];
    }
    /* the library contacts */
    ERR_TRY_GOTO(st, neigh_build(&nl, np, xr, 2.0 * rmean, 2.0 * tol * rmax, e), done);
    ERR_TRY_GOTO(st, seat_collect(cm, &nl, lib, pos, radius, tol, 1, &s, NULL, e), done);
    if (par->wall)
        for (size_t i = 0; i < np; i++) {
            double sr = rw + radius[i];
            if (seat_dist(pos + 3 * i, wc) - sr > tol * sr) continue;
            double deq = contact_delta_eq(cm, radius[i] * rw / sr);
            ERR_TRY_GOTO(st, seat_add(&s, (int32_t)i, -1, sr - deq, deq, e), done);
        }
    qsort(s.c, s.n, sizeof *s.c, seat_cmp);
    info->contacts = (long)s.n;
    for (;;) {
        double res = INFINITY;
        while (res > P->seat_res && info->sweeps < P->seat_sweeps) {
            res = 0.0;
            for (size_t a = 0; a < s.n; a++) {
                const seat_contact *c = &s.c[a];
                double *pi = pos + 3 * c->i, *pj = c->j >= 0 ? pos + 3 * c->j : NULL;
                const double *qj = pj ? pj : wc;
                double d[3] = {pi[0] - qj[0], pi[1] - qj[1], pi[2] - qj[2]};
                double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]), f = L - c->target;
                if (fabs(f) > res * c->deq) res = fabs(f) / c->deq;
                double wi = w[c->i], wj = pj ? w[c->j] : 0.0;
                double k = P->seat_omega * f / (L * (wi + wj));
                for (int q = 0; q < 3; q++) {
                    pi[q] -= wi * k * d[q];
                    if (pj) pj[q] += wj * k * d[q];
                }
            }
            info->sweeps++;
        }
        info->residual = res;
        if (info->sweeps >= P->seat_sweeps) break; /* frustrated contacts: see the check below */
        /* pairs pushed into overlap join the set, and the sweeps go on */
        for (size_t i = 0; i < np; i++)
            for (int c = 0; c < 3; c++) xr[4 * i + c] = pos[3 * i + c];
        long added = 0;
        ERR_TRY_GOTO(st, neigh_build(&nl, np, xr, 2.0 * rmean, 0.0, e), done);
        ERR_TRY_GOTO(st, seat_collect(cm, &nl, lib, pos, radius, tol, 0, &s, &added, e), done);
        if (added == 0) break;
        info->added += added;
        qsort(s.c, s.n, sizeof *s.c, seat_cmp);
    }
    /* seating never detaches a grain: every grain is linked to the chondrule
     * through closed contacts (delta > 0); union-find, node np the wall */
    {
        size_t *up = malloc((np + 1) * sizeof *up);
        if (!up) {
            st = err_set(e, ERR_RUNTIME, "pile.seat: out of memory");
            goto done;
        }
        for (size_t i = 0; i <= np; i++) up[i] = i;
        for (size_t a = 0; a < s.n; a++) {
            const seat_contact *c = &s.c[a];
            double L = seat_dist(pos + 3 * c->i, c->j >= 0 ? pos + 3 * c->j : wc);
            if (L >= c->target + c->deq) {
                info->open++;
                continue;
            }
            size_t x = (size_t)c->i, y = c->j >= 0 ? (size_t)c->j : np;
            while (up[x] != x) x = up[x] = up[up[x]];
            while (up[y] != y) y = up[y] = up[up[y]];
            if (x < y) up[x] = y; /* the larger root wins: the wall, np, stays a root */
            else if (y < x) up[y] = x;
        }
        long loose = 0;
        size_t first = np;
        for (size_t i = 0; i < np; i++) {
            size_t x = i;
            while (up[x] != x) x = up[x];
            if (x != np && !loose++) first = i;
        }
        free(up);
        if (loose) {
            st = err_set(e, ERR_RUNTIME, "pile.seat: %ld grains (the first: %zu) are no longer "
                         "linked to the chondrule through closed contacts (%ld contacts open, "
                         "worst %.3g delta_eq off after %ld sweeps)", loose, first, info->open,
                         info->residual, info->sweeps);
            goto done;
        }
    }
    for (size_t i = 0; i < np; i++) {
        double sh = seat_dist(pos + 3 * i, lib + 3 * i);
        if (sh > info->shift) info->shift = sh;
    }
done:
    neigh_free(&nl);
    free(s.c), free(lib), free(xr), free(w);
    return st;
}

static int seat_law_check(const contact_model *cm, err_t *e)
{
    if (strcmp(cm->law->name, "paper"))
        return err_set(e, ERR_INPUT, "pile.seat: needs law paper (the equilibrium overlap of "
                       "law %s is not coded)", cm->law->name);
    return ERR_OK;
}

static double collide_wall_radius(const collide_params *P, const piles_t *pl)
{
    return P->chondrule_radius > 0 ? P->chondrule_radius
           : (pl->chondrule_radius > 0 ? pl->chondrule_radius : DEFAULT_CHONDRULE_RADIUS);
}

int collide_seat(const collide_params *P, const material_t *mat, double stiffness,
                 const piles_t *pl, size_t k, double *pos, collide_seat_info *info, err_t *e)
{
    memset(info, 0, sizeof *info);
    if (k >= pl->npiles)
        return err_set(e, ERR_INPUT, "pile.seat: pile %zu out of range (%zu piles)", k,
                       pl->npiles);
    contact_model cm;
    ERR_TRY(collide_model(P, mat, stiffness, &cm, e));
    ERR_TRY(seat_law_check(&cm, e));
    size_t np = (size_t)pl->count[k], off = (size_t)pl->offset[k];
    memcpy(pos, pl->pos + 3 * off, 3 * np * sizeof *pos);
    if (np < 2 && !P->wall) return ERR_OK;
    double *m = malloc((np ? np : 1) * sizeof *m);
    if (!m) return err_set(e, ERR_RUNTIME, "out of memory for %zu grains", np);
    for (size_t i = 0; i < np; i++) m[i] = sphere_mass(pl->radius[off + i], mat->rho);
    dem_params par = {0};
    par.wall = P->wall;
    par.wall_radius = collide_wall_radius(P, pl);
    par.wall_center[2] = -par.wall_radius;
    int st = seat_pile(P, &cm, &par, np, pos, pl->radius + off, m, info, e);
    free(m);
    if (st) err_prefix(e, "pile %zu: ", k);
    return st;
}

/* Relax the pile alone (docs/engine.md, "Speed knobs": speed.settle): the same model and wall,
 * drag on every grain, until KE < settle_ke x |potential|; pos (np x 3) is
 * replaced by the settled positions. */
static int settle_pile(const collide_params *P, const contact_model *cm0, const dem_params *par0,
                       size_t np, double *pos, const double *radius, const double *mass,
                       double rmin, double mmin, collide_result *r, err_t *e)
{
    contact_model cm = *cm0;
    double dt = collide_timestep(P, &cm, rmin, mmin, 0.0);
    if (!(dt > 0.0) || !isfinite(dt) || dt < par0->dt) dt = par0->dt;
    cm.dt = dt;
    dem_params par = *par0;
    par.dt = dt;
    par.sleep_speed = 0.0; /* the pile relaxes as a whole: no grain is put to rest early */
    par.drag_radius = 0.0;
    par.drag_tau = P->settle_tau > 0 ? P->settle_tau
                   : SETTLE_TAU_TC * contact_hertz_time(&cm, 0.5 * rmin, 0.5 * mmin,
                                                        well_speed(&cm, 0.5 * rmin, 0.5 * mmin));
    if (par.drag_tau < 10.0 * dt)
        return err_set(e, ERR_INPUT, "speed.settle_tau: %g s is shorter than 10 timesteps "
                       "(dt = %g s)", par.drag_tau, dt);
    double *vel = calloc(3 * np, sizeof *vel);
    if (!vel) return err_set(e, ERR_RUNTIME, "out of memory");
    dem_t d;
    int st = dem_init(&d, np, pos, vel, NULL, radius, mass, NULL, &cm, &par, e);
    if (st) {
        free(vel);
        return st;
    }
    clock_t c0 = clock();
    dem_diag_t g;
    dem_diag(&d, &g);
    while (d.t < P->settle_tmax) {
        ERR_TRY_GOTO(st, dem_step(&d, e), done);
        if (d.step % P->diag_every) continue;
        dem_diag(&d, &g);
        err_t se = {0};
        if (dem_check(&d, &g, &se)) {
            st = err_set(e, ERR_RUNTIME, "settling: %s", se.msg);
            goto done;
        }
        if (g.ekin_trans + g.ekin_rot <= P->settle_ke * fabs(g.e_elastic + g.e_adhesion)) break;
    }
    dem_diag(&d, &g);
    r->settle_steps = d.step;
    r->settle_ke_end = g.ekin_trans + g.ekin_rot;
    double *p1 = malloc(3 * np * sizeof *p1);
    if (!p1) {
        st = err_set(e, ERR_RUNTIME, "out of memory");
        goto done;
    }
    dem_state(&d, p1, NULL, NULL);
    r->settle_shift_max = 0.0;
    for (size_t i = 0; i < np; i++) {
        double dx = p1[3 * i] - pos[3 * i], dy = p1[3 * i + 1] - pos[3 * i + 1],
               dz = p1[3 * i + 2] - pos[3 * i + 2], s = sqrt(dx * dx + dy * dy + dz * dz);
        if (s > r->settle_shift_max) r->settle_shift_max = s;
    }
    memcpy(pos, p1, 3 * np * sizeof *p1);
    free(p1);
    r->settle_cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
done:
    dem_free(&d);
    free(vel);
    return st;
}

/* One attempt of collide_run at the timestep P gives. */
/* One collision's set-up as it crosses the seams of collide_attempt. */
typedef struct {
    size_t np, nq, n;        /* 1, pile grains, projectile monomers, both */
    size_t oq;               /* 1, the projectile's first monomer in its library */
    double rmin;             /* m, smallest grain of the collision */
    double rmin_pile;        /* m, smallest pile grain */
    double rmean_pile;       /* m, mean pile grain radius */
    contact_model cm;        /* the contact law at the run's stiffness and dt */
    dem_params par;          /* the engine's parameters */
    size_t m;                /* 1, grains in the scene */
    size_t *sel;             /* 1, n: the scene's grains, as rows of the result */
    uint8_t *flag;           /* 1, n: DEM_ACTIVE, DEM_FROZEN or DEM_PINNED per scene grain */
    double *tmp;             /* 9 n doubles of scratch */
    int inited;              /* 1: dem_init succeeded (dem_free is due) */
} collide_setup;

/* Seam 1, parameter mapping: the checks of the input, the library rows into
 * r, the impact KE, the contact model at the run's stiffness and timestep,
 * and the engine's parameters.  Fills cs; on failure r may hold allocations
 * (collide_attempt frees them). */
static int collide_map(const collide_params *P, const material_t *mat, const collide_input *in,
                       collide_result *r, collide_setup *cs, err_t *e)
{
    const piles_t *pl = in->piles;
    const projectiles_t *pr = in->proj;
    if (in->pile >= pl->npiles)
        return err_set(e, ERR_INPUT, "--pile: index %zu out of range (library has %zu piles)",
                       in->pile, pl->npiles);
    if (in->projectile >= pr->nproj)
        return err_set(e, ERR_INPUT,
                       "--projectile: index %zu out of range (library has %zu projectiles)",
                       in->projectile, pr->nproj);
    if (!(in->speed > 0) || !isfinite(in->speed))
        return err_set(e, ERR_INPUT, "--speed: must be a positive number of m/s");
    if (!(in->angle >= 0) || !(in->angle < M_PI / 2))
        return err_set(e, ERR_INPUT, "--angle: must be in [0, 90) degrees");
    size_t np = (size_t)pl->count[in->pile], off = (size_t)pl->offset[in->pile];
    size_t nq = (size_t)pr->count[in->projectile], oq = (size_t)pr->offset[in->projectile];
    size_t n = np + nq;
    r->n = n;
    r->n_pile = np;
    r->radius = malloc(n * sizeof(double));
    r->mass = malloc(n * sizeof(double));
    r->origin = malloc(n);
    r->pos0 = malloc(3 * n * sizeof(double));
    r->vel0 = calloc(3 * n, sizeof(double));
    r->pos1 = malloc(3 * n * sizeof(double));
    r->vel1 = malloc(3 * n * sizeof(double));
    r->omega1 = malloc(3 * n * sizeof(double));
    r->dropped = calloc(n, 1);
    size_t *sel = cs->sel = malloc(n * sizeof *sel);
    uint8_t *flag = cs->flag = calloc(n, 1);
    double *tmp = cs->tmp = malloc(9 * n * sizeof *tmp);
    int st = ERR_OK;
    if (!r->radius || !r->mass || !r->origin || !r->pos0 || !r->vel0 || !r->pos1 || !r->vel1 ||
        !r->omega1 || !r->dropped || !sel || !flag || !tmp) {
        st = err_set(e, ERR_RUNTIME, "out of memory for %zu grains", n);
        return st;
    }
    double rmin = INFINITY, rmin_pile = INFINITY, rmean_pile = 0.0;
    for (size_t i = 0; i < np; i++) {
        r->radius[i] = pl->radius[off + i];
        r->mass[i] = sphere_mass(r->radius[i], mat->rho);
        r->origin[i] = 0;
        for (int c = 0; c < 3; c++) r->pos0[3 * i + c] = pl->pos[3 * (off + i) + c];
        if (r->radius[i] < rmin_pile) rmin_pile = r->radius[i];
        rmean_pile += r->radius[i] / (double)np;
    }
    rmin = rmin_pile;
    double mproj = 0.0;
    for (size_t k = 0; k < nq; k++) {
        double rk = pr->radius[oq + k];
        if (rk < rmin) rmin = rk;
        mproj += sphere_mass(rk, mat->rho);
    }
    r->ke = 0.5 * mproj * in->speed * in->speed;
    contact_model cm;
    r->stiffness = stiffness_used(P, mat, rmin, in->speed);
    ERR_TRY(collide_model(P, mat, r->stiffness, &cm, e));
    double mmin = sphere_mass(rmin, mat->rho);
    cm.dt = collide_timestep(P, &cm, rmin, mmin, in->speed);
    ERR_TRY(cm.law->validate(&cm, e));
    r->dt = cm.dt;
    dem_params par = {0};
    par.dt = cm.dt;
    par.skin = P->skin_factor * rmin;
    par.cell_extra = par.skin;
    par.wall = P->wall;
    par.wall_radius = collide_wall_radius(P, pl);
    par.wall_center[2] = -par.wall_radius;
    par.drag_tau = P->drag_tau;
    par.drag_radius = P->drag_radius > 0 ? P->drag_radius : pl->pile_radius;
    if (par.drag_tau > 0 && !(par.drag_radius > 0))
        par.drag_tau = 0; /* no pile radius known: no drag */
    if (par.drag_tau > 0 && cm.dt > 0.1 * par.drag_tau) {
        st = err_set(e, ERR_INPUT, "drag.tau: %g s is shorter than 10 timesteps (dt = %g s)",
                     par.drag_tau, cm.dt);
        return st;
    }
    par.sort_every = P->sort_every;
    par.neigh_partial = P->neigh_partial;
    par.overlap_max = P->overlap_max;
    par.overlap_hertz = P->overlap_hertz;
    par.dt_max_fraction = P->dt_max_fraction;
    par.wake_speed = P->wake_fraction * in->speed;
    par.sleep_speed = P->sleep_fraction * in->speed;
    par.eta_coordination = P->eta_coordination;
    par.sleep_time = P->sleep_window;
    if (P->dt_adapt) {
        if (P->dt > 0.0) {
            st = err_set(e, ERR_INPUT, "model.dt_adapt: needs model.dt = 0 (the timestep from "
                         "the contact times), not a fixed dt of %g s", P->dt);
            return st;
        }
        /* the ceiling: the smallest pair at its well speed, and short enough
         * for the drag and the sleep window (checked below at the first dt) */
        par.dt_live = P->dt_factor;
        par.dt_ceiling = collide_timestep(P, &cm, rmin, mmin, 0.0);
        if (par.drag_tau > 0) par.dt_ceiling = fmin(par.dt_ceiling, 0.1 * par.drag_tau);
        if (par.sleep_speed > 0.0) par.dt_ceiling = fmin(par.dt_ceiling, 0.1 * P->sleep_window);
        par.dt_every = P->dt_adapt_every;
        par.dt_growth = P->dt_growth;
    }
    if (par.sleep_speed > 0.0 && P->sleep_window < 10.0 * cm.dt) {
        /* a window of a few steps would put a grain woken at rest straight back */
        st = err_set(e, ERR_INPUT, "speed.sleep_window: %g s is shorter than 10 timesteps "
                     "(dt = %g s)", P->sleep_window, cm.dt);
        return st;
    }
    cs->np = np;
    cs->nq = nq;
    cs->n = n;
    cs->oq = oq;
    cs->rmin = rmin;
    cs->rmin_pile = rmin_pile;
    cs->rmean_pile = rmean_pile;
    cs->cm = cm;
    cs->par = par;
    return ERR_OK;
}

/* Seam 2, scene placement and selection: the pile seated and settled, the
 * projectile rotated, aimed and slid to its first touch, the grains within
 * the reach selected (pinned, frozen or active), and the engine started on
 * them (*d; cs->inited once dem_init succeeded). */
static int collide_place(const collide_params *P, const material_t *mat,
                         const collide_input *in, collide_result *r, collide_setup *cs,
                         dem_t *d, err_t *e)
{
    const projectiles_t *pr = in->proj;
    const size_t np = cs->np;
    const size_t nq = cs->nq;
    const size_t n = cs->n;
    const size_t oq = cs->oq;
    const double rmin_pile = cs->rmin_pile;
    const double rmean_pile = cs->rmean_pile;
    size_t *sel = cs->sel;
    uint8_t *flag = cs->flag;
    double *tmp = cs->tmp;
    const contact_model cm = cs->cm;
    const dem_params par = cs->par;
    int st = ERR_OK;
    if (P->seat && np > 1) {
        ERR_TRY(seat_law_check(&cm, e));
        ERR_TRY(seat_pile(P, &cm, &par, np, r->pos0, r->radius, r->mass, &r->seat, e));
    }
    if (P->settle && np > 1)
        ERR_TRY(settle_pile(P, &cm, &par, np, r->pos0, r->radius, r->mass, rmin_pile,
                                     sphere_mass(rmin_pile, mat->rho), r, e));
    double ztop = -INFINITY;
    for (size_t i = 0; i < np; i++)
        if (r->pos0[3 * i + 2] + r->radius[i] > ztop) ztop = r->pos0[3 * i + 2] + r->radius[i];
    if (np == 0) ztop = 0.0;
    gsl_rng *g = rng_stream(in->seed, "collide", 0, e);
    if (!g) {
        st = e->code ? e->code : ERR_RUNTIME;
        return st;
    }
    double R[9];
    random_rotation(g, R);
    double phi = 2 * M_PI * gsl_rng_uniform(g);
    gsl_rng_free(g);
    r->azimuth = phi;
    double u[3] = {sin(in->angle) * cos(phi), sin(in->angle) * sin(phi), -cos(in->angle)};
    double lowest = INFINITY, proj_radius = 0.0;
    for (size_t k = 0; k < nq; k++) {
        const double *q = pr->pos + 3 * (oq + k);
        size_t i = np + k;
        r->radius[i] = pr->radius[oq + k];
        r->mass[i] = sphere_mass(r->radius[i], mat->rho);
        r->origin[i] = 1;
        for (int c = 0; c < 3; c++)
            r->pos0[3 * i + c] = R[3 * c] * q[0] + R[3 * c + 1] * q[1] + R[3 * c + 2] * q[2];
        if (r->pos0[3 * i + 2] - r->radius[i] < lowest) lowest = r->pos0[3 * i + 2] - r->radius[i];
        double rq = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) + r->radius[i];
        if (rq > proj_radius) proj_radius = rq;
    }
    /* Start above the pile top plane, then slide the rigid projectile along u
     * to its first touch with a pile grain or the chondrule (sphere sweep),
     * and back off by the gap: the collision starts at once. */
    double s = (P->gap - lowest) / cos(in->angle);
    double com[3] = {in->impact_x - s * u[0], in->impact_y - s * u[1], ztop - s * u[2]};
    {
        double rch = par.wall_radius;
        double thit = INFINITY;
        for (size_t k = 0; k < nq; k++) {
            const double *q = r->pos0 + 3 * (np + k);
            double c[3] = {com[0] + q[0], com[1] + q[1], com[2] + q[2]};
            for (size_t j = 0; j <= np; j++) {
                double w[3], S;
                if (j < np) {
                    for (int a = 0; a < 3; a++) w[a] = c[a] - r->pos0[3 * j + a];
                    S = r->radius[np + k] + r->radius[j];
                } else {
                    w[0] = c[0], w[1] = c[1], w[2] = c[2] + rch;
                    S = r->radius[np + k] + rch;
                }
                double uw = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
                double disc = uw * uw - (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) + S * S;
                if (disc <= 0) continue;
                double t = -uw - sqrt(disc);
                if (t >= 0 && t < thit) thit = t;
            }
        }
        /* the gap never takes more than 1 % of the run to cross */
        double gap = fmin(P->gap, 0.01 * in->speed * P->t_end);
        double adv = isfinite(thit) ? fmax(thit - gap, 0.0) : 0.0;
        for (int a = 0; a < 3; a++) com[a] += adv * u[a];
    }
    for (size_t k = 0; k < nq; k++) {
        size_t i = np + k;
        for (int c = 0; c < 3; c++) {
            r->pos0[3 * i + c] += com[c];
            r->vel0[3 * i + c] = in->speed * u[c];
        }
    }
    /* the scene: every grain, or those within the reach (docs/engine.md) */
    size_t m = 0;
    if (P->drop_radius > 0.0) {
        r->reach = P->drop_radius * fmax(1.0, cbrt(r->ke / P->drop_ke_ref)) + proj_radius;
        double shell = fmin(DROP_SHELL_RADII * rmean_pile, DROP_SHELL_MAX * r->reach);
        for (size_t i = 0; i < np; i++) {
            /* from the projectile's centre at t = 0 (one gap before its
             * first touch) */
            double dx = r->pos0[3 * i] - com[0], dy = r->pos0[3 * i + 1] - com[1],
                   dz = r->pos0[3 * i + 2] - com[2], dist = sqrt(dx * dx + dy * dy + dz * dz);
            if (dist > r->reach) {
                r->dropped[i] = 1;
                r->n_dropped++;
                continue;
            }
            if (dist > r->reach - shell) flag[m] = DEM_PINNED, r->n_pinned++;
            else flag[m] = P->freeze ? DEM_FROZEN : DEM_ACTIVE;
            sel[m++] = i;
        }
    } else
        for (size_t i = 0; i < np; i++) {
            flag[m] = P->freeze ? DEM_FROZEN : DEM_ACTIVE;
            sel[m++] = i;
        }
    for (size_t i = np; i < n; i++) flag[m] = DEM_ACTIVE, sel[m++] = i;
    double *spos = tmp, *svel = tmp + 3 * n, *srad = tmp + 6 * n, *smass = srad + n;
    uint8_t *sorig = (uint8_t *)(smass + n);
    for (size_t q = 0; q < m; q++) {
        size_t i = sel[q];
        for (int c = 0; c < 3; c++) spos[3 * q + c] = r->pos0[3 * i + c], svel[3 * q + c] = r->vel0[3 * i + c];
        srad[q] = r->radius[i];
        smass[q] = r->mass[i];
        sorig[q] = r->origin[i];
    }
    ERR_TRY(dem_init(d, m, spos, svel, NULL, srad, smass, sorig, &cm, &par, e));
    cs->inited = 1;
    if (P->freeze || r->n_pinned) ERR_TRY(dem_freeze(d, flag, e));
    cs->m = m;
    return ERR_OK;
}

/* Seam 3, the run loop: steps to run.t_end or a stop (a safety check, the
 * energy budget, the quiet scene), keeping the frames, the animation
 * sequence and the diagnostics, then the final state and the cost. */
static int collide_loop(const collide_params *P, const collide_input *in, collide_result *r,
                        const collide_setup *cs, dem_t *d, err_t *e)
{
    const size_t n = cs->n;
    size_t *sel = cs->sel;
    double *tmp = cs->tmp;
    const contact_model cm = cs->cm;
    const dem_params par = cs->par;
    int st = ERR_OK;
    double w0 = now_s();
    clock_t c0 = clock();
    long nsteps = (long)ceil(P->t_end / cm.dt - 1e-9);
    dem_diag_t gd, g0;
    dem_diag(d, &g0);
    ERR_TRY(push_diag(r, &g0, e));
    /* energy scale of the budget: the impact KE or the scene's own energy
     * (adhesion relaxation of the pile), whichever is larger */
    r->energy_scale = fmax(r->ke, g0.ekin_trans + g0.ekin_rot + fabs(g0.e_elastic) +
                                      fabs(g0.e_adhesion));
    r->first_contact[0] = r->first_contact[1] = r->first_contact[2] = NAN;
    r->first_contact_time = NAN;
    int have_fc = 0;
    long mid_step = nsteps / 2;
    double mid_t = 0.5 * P->t_end;
    /* The animation sequence: frame k at t_end k / (N - 1) (one frame: t_end). */
    size_t nseq = in->frames > 1 ? (size_t)(in->frames - 1) : 0, next_seq = 0;
    if (nseq) {
        r->seq_pos = malloc(nseq * 3 * n * sizeof(double));
        r->seq_vel = malloc(nseq * 3 * n * sizeof(double));
        r->seq_time = malloc(nseq * sizeof(double));
        if (!r->seq_pos || !r->seq_vel || !r->seq_time) {
            st = err_set(e, ERR_RUNTIME, "out of memory for %zu sequence frames", nseq);
            return st;
        }
        for (size_t q = 0; q < nseq; q++)
            r->seq_time[q] = nseq > 1 ? P->t_end * (double)q / (double)(nseq - 1) : P->t_end;
        r->nseq = nseq;
        while (next_seq < nseq && r->seq_time[next_seq] <= 0.5 * cm.dt)
            keep_seq(r, next_seq++, d, sel, tmp + 6 * n, 1);
    }
    err_t se = {0};
    long ev_mark = 0;
    double quiet_since = NAN, dev_max = 0.0;
    /* fixed dt: nsteps steps; adaptive: until t_end is reached */
    const int adaptive = par.dt_live > 0.0;
    for (long k = 0; adaptive || k < nsteps; k++) {
        const int last = adaptive ? d->t + d->par.dt >= P->t_end * (1.0 - 1e-12) : k == nsteps - 1;
        ERR_TRY(dem_step(d, e));
        if (!have_fc && d->first_cross >= 0) {
            have_fc = 1;
            dem_contact_point(d, d->first_cross, r->first_contact);
            r->first_contact_time = d->t;
            mid_step = d->step + (nsteps - d->step) / 2;
            mid_t = 0.5 * (d->t + P->t_end);
            if (in->frames)
                ERR_TRY(keep_frame(r, COLLIDE_FRAME_FIRST, d, sel, tmp + 6 * n, e));
        }
        while (next_seq < nseq && d->t >= r->seq_time[next_seq] - 0.5 * cm.dt)
            keep_seq(r, next_seq++, d, sel, tmp + 6 * n, 1);
        if (in->frames && (adaptive ? d->t >= mid_t : d->step == mid_step) &&
            !r->have_frame[COLLIDE_FRAME_MID])
            ERR_TRY(keep_frame(r, COLLIDE_FRAME_MID, d, sel, tmp + 6 * n, e));
        if (d->step % P->diag_every == 0 || last) {
            dem_diag(d, &gd);
            ERR_TRY(push_diag(r, &gd, e));
            /* the budget error relative to the largest energy the scene has
             * held so far: a slow impact can release far more adhesion
             * energy (woken grains snapping into their wells) than it brings */
            double held = gd.ekin_trans + gd.ekin_rot + fabs(gd.e_elastic) + fabs(gd.e_adhesion);
            if (held > r->energy_scale) r->energy_scale = held;
            double dev = fabs(gd.total - g0.total);
            if (dev > dev_max) dev_max = dev;
            r->energy_error = dev_max / r->energy_scale;
            if (dem_check(d, &gd, &se) != ERR_OK) { /* NaN, timestep, overlap first */
                r->status = d->fail;
                snprintf(r->message, sizeof r->message, "%s", se.msg);
                break;
            }
            if (r->energy_error > P->energy_max) {
                r->status = DEM_FAIL_ENERGY;
                snprintf(r->message, sizeof r->message,
                         "step %ld (t = %.6g s): the energy budget is off by %.3g of the largest "
                         "energy held (%.3g J; limit model.energy_max = %g)", d->step, d->t,
                         r->energy_error, r->energy_scale, P->energy_max);
                break;
            }
            if (P->depart) { /* take out what has left for good */
                double ekin_away = 0.0, t_left = P->t_end - d->t;
                size_t n_away = 0, removed = 0;
                int64_t blocker = -1;
                ERR_TRY(dem_departed(d, &ekin_away, &n_away, e));
                if (n_away && !last) {
                    if (!dem_departure_clear(d, t_left, &blocker)) r->n_blocked++;
                    ERR_TRY(dem_depart(d, t_left, &removed, e));
                    r->n_departed += removed;
                }
            }
            if (P->quiet_ke > 0.0) { /* early stop when the scene is quiet */
                int calm = gd.ekin_trans + gd.ekin_rot < P->quiet_ke * r->ke;
                if (!calm || d->events != ev_mark) {
                    quiet_since = calm ? d->t : NAN;
                    ev_mark = d->events;
                } else if (isnan(quiet_since)) {
                    quiet_since = d->t;
                } else if (d->t - quiet_since >= P->quiet_window && !last) {
                    r->quiet_stop = 1;
                    break;
                }
            }
        }
        if (last) break;
    }
    dem_depart_finish(d); /* the removed pieces' velocities at t_end */
    while (next_seq < nseq) /* stopped early: the rest hold the final (quiet) state */
        keep_seq(r, next_seq++, d, sel, tmp + 6 * n, 0);
    if (in->frames && !r->have_frame[COLLIDE_FRAME_MID]) /* stopped before mid: the end state */
        ERR_TRY(keep_frame(r, COLLIDE_FRAME_MID, d, sel, tmp + 6 * n, e));
    if (in->frames) ERR_TRY(keep_frame(r, COLLIDE_FRAME_END, d, sel, tmp + 6 * n, e));
    scene_state(r, d, sel, tmp + 6 * n, r->pos1, r->vel1, r->omega1);
    r->t_stop = d->t;
    r->n_woken = (size_t)d->n_woken;
    r->n_slept = (size_t)d->n_slept;
    r->steps = d->step;
    r->dt_low = d->dt_low;
    r->dt_high = d->dt_high;
    r->particle_steps = d->particle_steps;
    r->list_builds = d->rebuilds;
    r->partial_builds = d->partial_builds;
    r->overlap_peak = d->overlap_peak;
    r->overlap_beyond = d->overlap_beyond;
    r->wall_s = now_s() - w0;
    r->cpu_s = (double)(clock() - c0) / CLOCKS_PER_SEC;
    return ERR_OK;
}

/* One run of a collision: the three seams in turn. */
static int collide_attempt(const collide_params *P, const material_t *mat,
                           const collide_input *in, collide_result *r, err_t *e)
{
    memset(r, 0, sizeof *r);
    collide_setup cs;
    memset(&cs, 0, sizeof cs);
    dem_t d;
    memset(&d, 0, sizeof d);
    int st = collide_map(P, mat, in, r, &cs, e);
    if (st == ERR_OK) st = collide_place(P, mat, in, r, &cs, &d, e);
    if (st == ERR_OK) st = collide_loop(P, in, r, &cs, &d, e);
    if (cs.inited) dem_free(&d);
    free(cs.sel), free(cs.flag), free(cs.tmp);
    if (st) collide_result_free(r);
    return st;
}

/* A run that a safety check stopped for NaN, the timestep or the energy
 * budget is unstable at its timestep: rerun it from the start with dt
 * halved, up to model.dt_retries times.  eta_factor is halved with it, so that the friction regularisation
 * eta = eta_factor m_red / dt, i.e. the model, stays the same (tradeoff.md,
 * "The reference keeps the model").  The cost fields add up every attempt. */
int collide_run(const collide_params *P, const material_t *mat, const collide_input *in,
                collide_result *r, err_t *e)
{
    collide_params Q = *P;
    double wall = 0.0, cpu = 0.0, ps = 0.0, dt0 = NAN;
    for (long attempt = 0;; attempt++) {
        ERR_TRY(collide_attempt(&Q, mat, in, r, e));
        wall += r->wall_s, cpu += r->cpu_s, ps += r->particle_steps;
        if (attempt == 0) dt0 = r->dt;
        r->wall_s = wall, r->cpu_s = cpu, r->particle_steps = ps;
        r->retries = attempt;
        r->dt_first = dt0;
        /* an overlap stop is the contact law's range, not the step's: Hertz
         * beyond overlap_max x R_red at any dt (stress_fast_aggregate.sh) */
        if (r->status == DEM_OK || r->status == DEM_FAIL_OVERLAP || attempt >= P->dt_retries)
            return ERR_OK;
        err_notice(e, "safety stop at dt = %.4g s (%s); rerunning at dt / 2", r->dt, r->message);
        collide_result_free(r);
        if (Q.dt > 0.0) Q.dt *= 0.5;
        else Q.dt_factor *= 0.5;
        Q.eta_factor *= 0.5;
    }
}
