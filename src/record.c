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
    COL(steps, I, "1", "integration steps"),
    COL(t_stop, F, "s", "end of the run: run.t_end unless the quiet stop ended it earlier"),
    COL(cpu_s, F, "s", "CPU time of the collision"),
    COL(particle_steps, F, "1", "sum over steps of the particles integrated"),
    COL(energy_error, F, "1", "energy budget residual relative to the largest energy the scene held"),
    COL(status, I, "1", "0 ok, otherwise the engine's failure code"),
    COL(retries, I, "1", "reruns from the start at half the timestep after a safety stop "
                         "(model.dt_retries); the cost columns add up every attempt"),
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
