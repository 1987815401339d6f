#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "projectiles.h"
#include "valid.h"

/* Largest overlap of two grains that reading accepts, as a share of their
 * radii's sum: deposition and aggregation leave grains touching, and scenes
 * built at the adhesive equilibrium overlap (contact_delta_eq, below 1 % of
 * the sum for the library's grain sizes; dustrim-benchscene) must pass;
 * a grain inside another is not a deposit. */
#define PROJECTILES_OVERLAP_TOL 0.05

void projectiles_init(projectiles_t *p) { memset(p, 0, sizeof *p); }

void projectiles_free(projectiles_t *p)
{
    free(p->pos);
    free(p->radius);
    free(p->owner);
    free(p->offset);
    free(p->count);
    free(p->kind);
    free(p->seed);
    free(p->mass);
    free(p->r_sigma);
    free(p->r_gyration);
    projectiles_init(p);
}

static int projectiles_grow(void **ptr, size_t cap, size_t size, err_t *e)
{
    void *q = realloc(*ptr, cap * size);
    if (q == NULL) return err_set(e, ERR_RUNTIME, "out of memory growing the projectile library");
    *ptr = q;
    return ERR_OK;
}

int projectiles_append(projectiles_t *p, const double *pos, const double *radius, size_t n,
                       int64_t kind, int64_t seed, double mass, double r_sigma,
                       double r_gyration, err_t *e)
{
    if (p->nmono + n > p->cap_mono) {
        size_t cap = 2 * (p->nmono + n);
        ERR_TRY(projectiles_grow((void **)&p->pos, cap, 3 * sizeof(double), e));
        ERR_TRY(projectiles_grow((void **)&p->radius, cap, sizeof(double), e));
        ERR_TRY(projectiles_grow((void **)&p->owner, cap, sizeof(int64_t), e));
        p->cap_mono = cap;
    }
    if (p->nproj + 1 > p->cap_proj) {
        size_t cap = 2 * (p->nproj + 1);
        int64_t **iv[] = {&p->offset, &p->count, &p->kind, &p->seed};
        double **dv[] = {&p->mass, &p->r_sigma, &p->r_gyration};
        for (size_t i = 0; i < sizeof iv / sizeof iv[0]; i++)
            ERR_TRY(projectiles_grow((void **)iv[i], cap, sizeof(int64_t), e));
        for (size_t i = 0; i < sizeof dv / sizeof dv[0]; i++)
            ERR_TRY(projectiles_grow((void **)dv[i], cap, sizeof(double), e));
        p->cap_proj = cap;
    }
    size_t o = p->nmono, k = p->nproj;
    memcpy(p->pos + 3 * o, pos, 3 * n * sizeof(double));
    memcpy(p->radius + o, radius, n * sizeof(double));
    for (size_t i = 0; i < n; i++) p->owner[o + i] = (int64_t)k;
    p->offset[k] = (int64_t)o;
    p->count[k] = (int64_t)n;
    p->kind[k] = kind;
    p->seed[k] = seed;
    p->mass[k] = mass;
    p->r_sigma[k] = r_sigma;
    p->r_gyration[k] = r_gyration;
    p->nmono += n;
    p->nproj++;
    return ERR_OK;
}

/* One column of the file: where it lives in memory, its shape and meaning. */
typedef struct {
    const char *path;
    h5io_type type;
    int rows_are_monomers;  /* 1: nmono rows, 0: nproj rows */
    int width;              /* 1 or 3 */
    size_t offset;          /* offsetof(projectiles_t, pointer field) */
    const char *units, *description;
} projectiles_column;

static const projectiles_column projectiles_columns[] = {
    {"/monomers/position", H5IO_F64, 1, 3, offsetof(projectiles_t, pos), "m",
     "monomer centre relative to the projectile's centre of mass"},
    {"/monomers/radius", H5IO_F64, 1, 1, offsetof(projectiles_t, radius), "m", "monomer radius"},
    {"/monomers/projectile", H5IO_I64, 1, 1, offsetof(projectiles_t, owner), "1",
     "index of the owning projectile"},
    {"/projectiles/offset", H5IO_I64, 0, 1, offsetof(projectiles_t, offset), "1",
     "first row of the projectile in /monomers"},
    {"/projectiles/count", H5IO_I64, 0, 1, offsetof(projectiles_t, count), "1",
     "number of monomers"},
    {"/projectiles/kind", H5IO_I64, 0, 1, offsetof(projectiles_t, kind), "1",
     "0 monomer, 1 particle-cluster (BPCA), 2 cluster-cluster (BCCA), 3 compacted"},
    {"/projectiles/seed", H5IO_I64, 0, 1, offsetof(projectiles_t, seed), "1",
     "the projectile's random stream seed"},
    {"/projectiles/mass", H5IO_F64, 0, 1, offsetof(projectiles_t, mass), "kg", "total mass"},
    {"/projectiles/r_sigma", H5IO_F64, 0, 1, offsetof(projectiles_t, r_sigma), "m",
     "equivalent radius sqrt(orientation-averaged projected area / pi)"},
    {"/projectiles/r_gyration", H5IO_F64, 0, 1, offsetof(projectiles_t, r_gyration), "m",
     "radius of gyration about the centre of mass"},
};
#define PROJECTILES_NCOL (sizeof projectiles_columns / sizeof projectiles_columns[0])

static void **projectiles_field(projectiles_t *p, const projectiles_column *c)
{
    return (void **)((char *)p + c->offset);
}

int projectiles_write(const projectiles_t *p, const char *path, const h5io_prov *prov, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_create(&f, path, PROJECTILES_SCHEMA, PROJECTILES_SCHEMA_VERSION, prov, e));
    int st = ERR_OK;
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "density", p->density, e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/monomers", "all monomers of all projectiles", e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/projectiles", "one row per projectile", e), fail);
    for (size_t i = 0; i < PROJECTILES_NCOL; i++) {
        const projectiles_column *c = &projectiles_columns[i];
        size_t dims[2] = {c->rows_are_monomers ? p->nmono : p->nproj, 3};
        void *data = *projectiles_field((projectiles_t *)p, c);
        ERR_TRY_GOTO(st, h5io_write(&f, c->path, c->type, c->width == 3 ? 2 : 1, dims, data,
                                    c->units, c->description, e), fail);
    }
    return h5io_commit(&f, e);
fail:
    h5io_abort(&f);
    return st;
}

/* Every value a collision reads, checked once (issue 16): a NaN mass used
 * to give a NaN kinetic energy with exit 0. */
static int projectiles_check_values(const projectiles_t *p, const char *path, err_t *e)
{
    ERR_TRY(valid_positive(path, "density", p->density, e));
    size_t n = p->nmono, m = p->nproj;
    ERR_TRY(valid_reals(path, "/monomers/position", p->pos, n, 3, -INFINITY, 0, INFINITY, e));
    ERR_TRY(valid_reals(path, "/monomers/radius", p->radius, n, 1, 0, 1, INFINITY, e));
    ERR_TRY(valid_reals(path, "/projectiles/mass", p->mass, m, 1, 0, 1, INFINITY, e));
    ERR_TRY(valid_reals(path, "/projectiles/r_sigma", p->r_sigma, m, 1, 0, 1, INFINITY, e));
    ERR_TRY(valid_reals(path, "/projectiles/r_gyration", p->r_gyration, m, 1, 0, 0, INFINITY, e));
    ERR_TRY(valid_ints(path, "/projectiles/kind", p->kind, m, PROJ_MONOMER, PROJ_COMPACT, e));
    ERR_TRY(valid_owners(path, "/monomers/projectile", "projectile",
                         "/projectiles/offset, /projectiles/count", p->owner, p->offset, p->count,
                         m, e));
    for (size_t k = 0; k < m; k++) {
        size_t o = (size_t)p->offset[k], c = (size_t)p->count[k];
        char what[64];
        snprintf(what, sizeof what, "projectile %zu", k);
        ERR_TRY(valid_no_overlap(path, "/monomers/position", what, p->pos + 3 * o, p->radius + o,
                                 c, o, PROJECTILES_OVERLAP_TOL, e));
    }
    return ERR_OK;
}

int projectiles_read(projectiles_t *p, const char *path, err_t *e)
{
    projectiles_init(p);
    h5io_file f;
    ERR_TRY(h5io_open(&f, path, PROJECTILES_SCHEMA, PROJECTILES_SCHEMA_VERSION, e));
    int st = ERR_OK, rank;
    size_t d[2];
    ERR_TRY_GOTO(st, h5io_get_attr_f64(&f, "/", "density", &p->density, e), fail);
    ERR_TRY_GOTO(st, h5io_dims(&f, "/monomers/radius", &rank, d, e), fail);
    p->nmono = p->cap_mono = d[0];
    ERR_TRY_GOTO(st, h5io_dims(&f, "/projectiles/offset", &rank, d, e), fail);
    p->nproj = p->cap_proj = d[0];
    for (size_t i = 0; i < PROJECTILES_NCOL; i++) {
        const projectiles_column *c = &projectiles_columns[i];
        size_t want = c->rows_are_monomers ? p->nmono : p->nproj;
        int r = c->width == 3 ? 2 : 1;
        ERR_TRY_GOTO(st, h5io_read(&f, c->path, c->type, r, d, projectiles_field(p, c), c->units,
                                   e), fail);
        ERR_TRY_GOTO(st, valid_shape(path, c->path, r, d, want, 3, e), fail);
    }
    for (size_t k = 0; k < p->nproj; k++)
        if (p->offset[k] < 0 || p->count[k] < 1 ||
            (uint64_t)p->offset[k] > p->nmono ||
            (uint64_t)p->count[k] > p->nmono - (uint64_t)p->offset[k]) { /* no int64 overflow */
            st = err_set(e, ERR_INPUT, "%s: projectile %zu: rows outside /monomers", path, k);
            goto fail;
        }
    ERR_TRY_GOTO(st, projectiles_check_values(p, path, e), fail);
    h5io_close(&f);
    return ERR_OK;
fail:
    h5io_close(&f);
    projectiles_free(p);
    return st;
}
