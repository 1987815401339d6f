#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "record.h"

#define COL(name, kind, units, desc) {#name, kind, offsetof(record_t, name), units, desc}
#define I RECORD_I64
#define F RECORD_F64

const record_column record_columns[] = {
    COL(index, I, "1", "collision index in the campaign"),
    COL(pile, I, "1", "pile index in piles.h5"),
    COL(projectile, I, "1", "projectile index in projectiles.h5"),
    COL(proj_kind, I, "1", "projectile kind: 0 monomer, 1 BPCA, 2 BCCA, 3 compacted"),
    COL(proj_count, I, "1", "monomers in the projectile"),
    COL(proj_mass, F, "kg", "projectile mass"),
    COL(r_sigma, F, "m", "projectile equivalent radius"),
    COL(speed, F, "m/s", "impact speed"),
    COL(angle, F, "rad", "incidence angle from the pile axis"),
    COL(impact_x, F, "m", "aimed impact point, x"),
    COL(impact_y, F, "m", "aimed impact point, y"),
    COL(ke, F, "J", "projectile kinetic energy 1/2 m v^2"),
    COL(seed, I, "1", "the collision's stream seed"),
    COL(pile_count, I, "1", "grains in the pile before the impact"),
    COL(thickness0, F, "m", "rim thickness before (95 % of the mass)"),
    COL(porosity0, F, "1", "rim porosity before"),
    COL(mass0, F, "kg", "rim mass before"),
    COL(stratum, I, "1", "KE stratum of the sampling design (campaign.strata_ke), -1 if unstratified"),
    COL(w_log, F, "1", "design weight towards log-uniform speeds over the campaign's range"),
    COL(w_uniform, F, "1", "design weight towards uniform speeds over the campaign's range"),
    COL(displaced_pile, I, "1", "pile grains displaced (moved > 1 % of their distance to the chondrule centre) but kept"),
    COL(lost_pile, I, "1", "pile grains connected to the chondrule surface before the impact and no longer after"),
    COL(loose_pile, I, "1", "pile grains not connected to the chondrule surface already before the impact (neither lost nor displaced)"),
    COL(displaced_proj, I, "1", "projectile monomers displaced but kept"),
    COL(lost_proj, I, "1", "projectile monomers not attached at the end"),
    COL(range_displaced, F, "m", "largest distance from the first-contact point to a displaced grain"),
    COL(range_lost, F, "m", "largest distance from the first-contact point to a lost grain"),
    COL(thickness1, F, "m", "rim thickness after"),
    COL(porosity1, F, "1", "rim porosity after"),
    COL(mass1, F, "kg", "rim mass after, kept projectile monomers included"),
    COL(dmass, F, "kg", "rim mass change mass1 - mass0"),
    COL(mean_r_lost, F, "m", "mean radius of lost grains (NaN if none)"),
    COL(mean_r_kept, F, "m", "mean radius of grains that stay"),
    COL(fate, I, "1", "0 stuck, 1 bounced, 2 restructured, 3 fragmented"),
    COL(lost_pile_isolated, I, "1", "lost pile grains that touch no other grain at the end "
        "(lost under the literal reading; docs/outcomes.md)"),
    COL(displaced_pile_cluster, I, "1", "lost pile grains in a detached cluster of touching "
        "grains that moved > 1 % (displaced, not lost, under the literal reading)"),
    COL(displaced_pile_radial, I, "1", "kept pile grains whose distance to the chondrule centre "
        "changed by > 1 % of it (the radial reading of displaced)"),
    COL(thickness1_pile, F, "m", "rim thickness after, of the kept pile grains alone (projectile "
        "monomers left out)"),
    COL(porosity1_pile, F, "1", "rim porosity after, of the kept pile grains alone"),
    COL(steps, I, "1", "integration steps"),
    COL(t_stop, F, "s", "end of the run: run.t_end unless the quiet stop ended it earlier"),
    COL(cpu_s, F, "s", "CPU time of the collision"),
    COL(particle_steps, F, "1", "sum over steps of the particles integrated"),
    COL(energy_error, F, "1", "energy budget residual relative to the largest energy the scene held"),
    COL(status, I, "1", "0 ok, otherwise the engine's failure code"),
    COL(retries, I, "1", "reruns from the start at half the timestep after a safety stop "
                         "(model.dt_retries); the cost columns add up every attempt"),
    COL(overlap_peak, F, "1", "largest sampled contact overlap over R_red (pairs and the wall)"),
    COL(overlap_beyond, I, "1", "diagnostics samples with an overlap above model.overlap_hertz "
                                "(the Hertz law's range; docs/engine.md)"),
};
const size_t record_ncolumns = sizeof record_columns / sizeof record_columns[0];

#undef I
#undef F
#undef COL

const record_column *record_find(const char *name)
{
    for (size_t i = 0; i < record_ncolumns; i++)
        if (strcmp(record_columns[i].name, name) == 0) return &record_columns[i];
    return NULL;
}

double record_get(const record_t *r, const record_column *c)
{
    const char *p = (const char *)r + c->offset;
    if (c->kind == RECORD_I64) {
        int64_t v;
        memcpy(&v, p, sizeof v);
        return (double)v;
    }
    double v;
    memcpy(&v, p, sizeof v);
    return v;
}

int record_write(h5io_file *f, const record_t *rows, size_t n, err_t *e)
{
    ERR_TRY(h5io_group(f, "/collisions", "one row per collision: inputs, outcome, cost", e));
    void *col = err_malloc(e, n, 8, "record column");
    if (col == NULL) return e->code;
    int st = ERR_OK;
    for (size_t c = 0; c < record_ncolumns && st == ERR_OK; c++) {
        const record_column *rc = &record_columns[c];
        for (size_t i = 0; i < n; i++)
            memcpy((char *)col + 8 * i, (const char *)&rows[i] + rc->offset, 8);
        char path[128];
        snprintf(path, sizeof path, "/collisions/%s", rc->name);
        size_t dims[1] = {n};
        st = h5io_write(f, path, rc->kind == RECORD_I64 ? H5IO_I64 : H5IO_F64, 1, dims, col,
                        rc->units, rc->description, e);
    }
    free(col);
    return st;
}

/* Value checks of a read table (issue 16): the input columns of every row
 * and the outcome columns of rows with status 0 must be finite and in
 * range; rows a safety stop ended keep NaN / -1 outcomes by design
 * (campaign.h).  Columns not named here are not checked. */
typedef struct {
    const char *name;         /* column */
    double lo, hi;            /* allowed range (units of the column) */
    int lo_open;              /* 1: lo itself is not allowed */
    int when_ok;              /* 1: only in rows with status 0 */
} record_check_rule;

static const record_check_rule record_checks[] = {
    {"index", 0, INFINITY, 0, 0},
    {"pile", 0, INFINITY, 0, 0},
    {"projectile", 0, INFINITY, 0, 0},
    {"proj_kind", 0, 3, 0, 0},
    {"proj_count", 1, INFINITY, 0, 0},
    {"proj_mass", 0, INFINITY, 1, 0},
    {"r_sigma", 0, INFINITY, 1, 0},
    {"speed", 0, INFINITY, 1, 0},
    {"angle", 0, M_PI / 2, 0, 0},
    {"impact_x", -INFINITY, INFINITY, 0, 0},
    {"impact_y", -INFINITY, INFINITY, 0, 0},
    {"ke", 0, INFINITY, 0, 0},
    {"pile_count", 1, INFINITY, 0, 0},
    {"thickness0", 0, INFINITY, 0, 0},
    {"porosity0", 0, 1, 0, 0},
    {"mass0", 0, INFINITY, 0, 0},
    {"stratum", -1, INFINITY, 0, 0},
    {"w_log", 0, INFINITY, 1, 0},
    {"w_uniform", 0, INFINITY, 1, 0},
    {"thickness1", 0, INFINITY, 0, 1},
    {"porosity1", 0, 1, 0, 1},
    {"mass1", 0, INFINITY, 0, 1},
    {"dmass", -INFINITY, INFINITY, 0, 1},
    {"lost_pile_isolated", 0, INFINITY, 0, 1},
    {"displaced_pile_cluster", 0, INFINITY, 0, 1},
    {"displaced_pile_radial", 0, INFINITY, 0, 1},
    {"thickness1_pile", 0, INFINITY, 0, 1},
    {"porosity1_pile", 0, 1, 0, 1},
    {"overlap_peak", 0, INFINITY, 0, 0},
    {"overlap_beyond", 0, INFINITY, 0, 0},
    {"steps", 0, INFINITY, 0, 0},
    {"cpu_s", 0, INFINITY, 0, 0},
};
#define RECORD_NCHECKS (sizeof record_checks / sizeof record_checks[0])

int record_check(const char *file, const record_t *rows, size_t n, err_t *e)
{
    for (size_t k = 0; k < RECORD_NCHECKS; k++) {
        const record_check_rule *c = &record_checks[k];
        const record_column *col = record_find(c->name);
        if (col == NULL) continue;
        for (size_t i = 0; i < n; i++) {
            if (c->when_ok && rows[i].status != 0) continue;
            double v = record_get(&rows[i], col);
            if (!isfinite(v) || (c->lo_open ? v <= c->lo : v < c->lo) || v > c->hi)
                return err_set(e, ERR_INPUT, "%s: /collisions/%s row %zu (collision %lld): %g is "
                                             "%s %s%g, %g]", file, c->name, i,
                               (long long)rows[i].index, v,
                               !isfinite(v) ? "not a finite number; expected a value in"
                                            : "outside", c->lo_open ? "(" : "[", c->lo, c->hi);
        }
    }
    return ERR_OK;
}

int record_read(h5io_file *f, record_t **rows, size_t *n, err_t *e)
{
    *rows = NULL;
    *n = 0;
    size_t dims[1];
    int rank;
    ERR_TRY(h5io_dims(f, "/collisions/index", &rank, dims, e));
    record_t *out = err_malloc(e, dims[0], sizeof *out, "collision records");
    if (out == NULL) return e->code;
    for (size_t c = 0; c < record_ncolumns; c++) {
        const record_column *rc = &record_columns[c];
        char path[128];
        snprintf(path, sizeof path, "/collisions/%s", rc->name);
        size_t d[1];
        void *col = NULL;
        int st = h5io_read(f, path, rc->kind == RECORD_I64 ? H5IO_I64 : H5IO_F64, 1, d, &col,
                           rc->units, e);
        if (st == ERR_OK && d[0] != dims[0])
            st = err_set(e, ERR_INPUT, "%s: %s has %zu rows, /collisions/index %zu", f->path, path,
                         d[0], dims[0]);
        if (st) {
            free(col);
            free(out);
            return st;
        }
        for (size_t i = 0; i < dims[0]; i++)
            memcpy((char *)&out[i] + rc->offset, (char *)col + 8 * i, 8);
        free(col);
    }
    *rows = out;
    *n = dims[0];
    return ERR_OK;
}
