#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "piles.h"
#include "valid.h"

/* Largest overlap of two grains that reading accepts, as a share of their
 * radii's sum: deposition and aggregation leave grains touching, and scenes
 * built at the adhesive equilibrium overlap (contact_delta_eq, below 1 % of
 * the sum for the library's grain sizes; dustrim-benchscene) must pass;
 * a grain inside another is not a deposit. */
#define PILES_OVERLAP_TOL 0.05

void piles_init(piles_t *p) { memset(p, 0, sizeof *p); }

void piles_free(piles_t *p)
{
    free(p->pos);
    free(p->radius);
    free(p->mass);
    free(p->pile);
    free(p->offset);
    free(p->count);
    free(p->method);
    free(p->seed);
    free(p->porosity);
    free(p->thickness);
    free(p->pmass);
    piles_init(p);
}

static int piles_grow(void **ptr, size_t cap, size_t size, err_t *e)
{
    void *q = realloc(*ptr, cap * size);
    if (q == NULL) return err_set(e, ERR_RUNTIME, "out of memory growing the pile library");
    *ptr = q;
    return ERR_OK;
}

int piles_append(piles_t *p, const double *pos, const double *radius, const double *mass,
                 size_t n, int64_t method, int64_t seed, double porosity, double thickness,
                 double rim_mass, err_t *e)
{
    if (p->ngrains + n > p->cap_grains) {
        size_t cap = 2 * (p->ngrains + n);
        ERR_TRY(piles_grow((void **)&p->pos, cap, 3 * sizeof(double), e));
        ERR_TRY(piles_grow((void **)&p->radius, cap, sizeof(double), e));
        ERR_TRY(piles_grow((void **)&p->mass, cap, sizeof(double), e));
        ERR_TRY(piles_grow((void **)&p->pile, cap, sizeof(int64_t), e));
        p->cap_grains = cap;
    }
    if (p->npiles + 1 > p->cap_piles) {
        size_t cap = 2 * (p->npiles + 1);
        ERR_TRY(piles_grow((void **)&p->offset, cap, sizeof(int64_t), e));
        ERR_TRY(piles_grow((void **)&p->count, cap, sizeof(int64_t), e));
        ERR_TRY(piles_grow((void **)&p->method, cap, sizeof(int64_t), e));
        ERR_TRY(piles_grow((void **)&p->seed, cap, sizeof(int64_t), e));
        ERR_TRY(piles_grow((void **)&p->porosity, cap, sizeof(double), e));
        ERR_TRY(piles_grow((void **)&p->thickness, cap, sizeof(double), e));
        ERR_TRY(piles_grow((void **)&p->pmass, cap, sizeof(double), e));
        p->cap_piles = cap;
    }
    size_t o = p->ngrains, k = p->npiles;
    memcpy(p->pos + 3 * o, pos, 3 * n * sizeof(double));
    memcpy(p->radius + o, radius, n * sizeof(double));
    memcpy(p->mass + o, mass, n * sizeof(double));
    for (size_t i = 0; i < n; i++) p->pile[o + i] = (int64_t)k;
    p->offset[k] = (int64_t)o;
    p->count[k] = (int64_t)n;
    p->method[k] = method;
    p->seed[k] = seed;
    p->porosity[k] = porosity;
    p->thickness[k] = thickness;
    p->pmass[k] = rim_mass;
    p->ngrains += n;
    p->npiles++;
    return ERR_OK;
}

int piles_write(const piles_t *p, const char *path, const h5io_prov *prov, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_create(&f, path, PILES_SCHEMA, PILES_SCHEMA_VERSION, prov, e));
    size_t g3[2] = {p->ngrains, 3}, g1[1] = {p->ngrains}, p1[1] = {p->npiles};
    int st = ERR_OK;
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "chondrule_radius", p->chondrule_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "pile_radius", p->pile_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "density", p->density, e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/grains", "all grains of all piles, one row each", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/position", H5IO_F64, 2, g3, p->pos, "m",
                                "grain centre; origin on the chondrule surface under the pile axis, "
                                "chondrule centre at (0,0,-chondrule_radius)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/radius", H5IO_F64, 1, g1, p->radius, "m",
                                "grain radius", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/mass", H5IO_F64, 1, g1, p->mass, "kg", "grain mass",
                                e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/pile", H5IO_I64, 1, g1, p->pile, "1",
                                "index of the pile the grain belongs to", e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/piles", "one row per pile (rim patch)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/offset", H5IO_I64, 1, p1, p->offset, "1",
                                "first row of the pile in /grains", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/count", H5IO_I64, 1, p1, p->count, "1",
                                "number of grains in the pile", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/method", H5IO_I64, 1, p1, p->method, "1",
                                "deposition method code (attribute codes)", e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/piles/method", "codes", p->method_codes, e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/seed", H5IO_I64, 1, p1, p->seed, "1",
                                "the pile's random stream seed", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/porosity", H5IO_F64, 1, p1, p->porosity, "1",
                                "empty fraction of the coaxial cylinder of half the pile radius, "
                                "surface to thickness", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/thickness", H5IO_F64, 1, p1, p->thickness, "m",
                                "height above the chondrule surface holding 95 % of the rim mass",
                                e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/piles/mass", H5IO_F64, 1, p1, p->pmass, "kg", "rim mass", e),
                 fail);
    return h5io_commit(&f, e);
fail:
    h5io_abort(&f);
    return st;
}

/* Read one column into a freshly allocated array and check its length. */
static int piles_col(h5io_file *f, const char *path, h5io_type t, int rank, size_t want,
                     const char *units, void **out, err_t *e)
{
    size_t d[2];
    ERR_TRY(h5io_read(f, path, t, rank, d, out, units, e));
    return valid_shape(f->path, path, rank, d, want, 3, e);
}

/* Every value a collision reads, checked once (issue 16): finite, in
 * range, each grain owned by the pile whose rows hold it, and no two grains
 * of one pile overlapping (deposition leaves them touching at most). */
static int piles_check_values(const piles_t *p, const char *path, err_t *e)
{
    ERR_TRY(valid_positive(path, "chondrule_radius", p->chondrule_radius, e));
    ERR_TRY(valid_positive(path, "pile_radius", p->pile_radius, e));
    ERR_TRY(valid_positive(path, "density", p->density, e));
    size_t n = p->ngrains, m = p->npiles;
    ERR_TRY(valid_reals(path, "/grains/position", p->pos, n, 3, -INFINITY, 0, INFINITY, e));
    ERR_TRY(valid_reals(path, "/grains/radius", p->radius, n, 1, 0, 1, INFINITY, e));
    ERR_TRY(valid_reals(path, "/grains/mass", p->mass, n, 1, 0, 1, INFINITY, e));
    ERR_TRY(valid_reals(path, "/piles/porosity", p->porosity, m, 1, 0, 0, 1, e));
    ERR_TRY(valid_reals(path, "/piles/thickness", p->thickness, m, 1, 0, 0, INFINITY, e));
    ERR_TRY(valid_reals(path, "/piles/mass", p->pmass, m, 1, 0, 0, INFINITY, e));
    ERR_TRY(valid_owners(path, "/grains/pile", "pile", "/piles/offset, /piles/count", p->pile,
                         p->offset, p->count, m, e));
    for (size_t k = 0; k < m; k++) {
        size_t o = (size_t)p->offset[k], c = (size_t)p->count[k];
        char what[64];
        snprintf(what, sizeof what, "pile %zu", k);
        ERR_TRY(valid_no_overlap(path, "/grains/position", what, p->pos + 3 * o, p->radius + o, c,
                                 o, PILES_OVERLAP_TOL, e));
    }
    return ERR_OK;
}

int piles_read(piles_t *p, const char *path, err_t *e)
{
    piles_init(p);
    h5io_file f;
    ERR_TRY(h5io_open(&f, path, PILES_SCHEMA, PILES_SCHEMA_VERSION, e));
    int st = ERR_OK, rank;
    size_t d[2];
    ERR_TRY_GOTO(st, h5io_get_attr_f64(&f, "/", "chondrule_radius", &p->chondrule_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_get_attr_f64(&f, "/", "pile_radius", &p->pile_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_get_attr_f64(&f, "/", "density", &p->density, e), fail);
    ERR_TRY_GOTO(st, h5io_dims(&f, "/grains/radius", &rank, d, e), fail);
    p->ngrains = p->cap_grains = d[0];
    ERR_TRY_GOTO(st, h5io_dims(&f, "/piles/offset", &rank, d, e), fail);
    p->npiles = p->cap_piles = d[0];
    ERR_TRY_GOTO(st, piles_col(&f, "/grains/position", H5IO_F64, 2, p->ngrains, "m", (void **)&p->pos, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/grains/radius", H5IO_F64, 1, p->ngrains, "m", (void **)&p->radius, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/grains/mass", H5IO_F64, 1, p->ngrains, "kg", (void **)&p->mass, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/grains/pile", H5IO_I64, 1, p->ngrains, "1", (void **)&p->pile, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/offset", H5IO_I64, 1, p->npiles, "1", (void **)&p->offset, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/count", H5IO_I64, 1, p->npiles, "1", (void **)&p->count, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/method", H5IO_I64, 1, p->npiles, "1", (void **)&p->method, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/seed", H5IO_I64, 1, p->npiles, "1", (void **)&p->seed, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/porosity", H5IO_F64, 1, p->npiles, "1", (void **)&p->porosity, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/thickness", H5IO_F64, 1, p->npiles, "m", (void **)&p->thickness, e), fail);
    ERR_TRY_GOTO(st, piles_col(&f, "/piles/mass", H5IO_F64, 1, p->npiles, "kg", (void **)&p->pmass, e), fail);
    ERR_TRY_GOTO(st, h5io_get_attr_str(&f, "/piles/method", "codes", p->method_codes,
                                       sizeof p->method_codes, e), fail);
    for (size_t k = 0; k < p->npiles; k++)
        if (p->offset[k] < 0 || p->count[k] < 0 ||
            (uint64_t)p->offset[k] > p->ngrains ||
            (uint64_t)p->count[k] > p->ngrains - (uint64_t)p->offset[k]) { /* no int64 overflow */
            st = err_set(e, ERR_INPUT, "%s: pile %zu: rows %lld+%lld outside /grains", path, k,
                         (long long)p->offset[k], (long long)p->count[k]);
            goto fail;
        }
    ERR_TRY_GOTO(st, piles_check_values(p, path, e), fail);
    h5io_close(&f);
    return ERR_OK;
fail:
    h5io_close(&f);
    piles_free(p);
    return st;
}
