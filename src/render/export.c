#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export.h"
#include "neigh.h"

/* Significant digits of the text dump: 17 reproduce a double exactly. */
#define EXPORT_DIGITS 17

static const char *base_name(const char *path)
{
    const char *b = strrchr(path, '/');
    return b ? b + 1 : path;
}

int export_contacts(double contact_tol, double chondrule_radius, size_t n, const double *radius,
                    const double *pos, int32_t *contacts, err_t *e)
{
    double rmax = 0, rmean = 0, tol = 1 + contact_tol;
    if (n == 0) return ERR_OK;
    double *xr = err_malloc(e, 4 * n, sizeof *xr, "contact search");
    if (!xr) return ERR_RUNTIME;
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) xr[4 * i + k] = pos[3 * i + k];
        xr[4 * i + 3] = radius[i];
        rmax = fmax(rmax, radius[i]);
        rmean += radius[i] / (double)n;
    }
    /* The candidates: pairs closer than r_i + r_j + 2 tol r_max, a superset
     * of the contacts (r_i + r_j)(1 + tol), found by the pair list; the
     * exact test below decides.  The margin of 1e-9 r_max keeps a pair at
     * the contact distance among the candidates whatever the rounding. */
    neigh_t nl;
    neigh_init(&nl);
    int st = neigh_build(&nl, n, xr, 2 * rmean, 2 * contact_tol * rmax + 1e-9 * rmax, e);
    free(xr);
    if (st != ERR_OK) {
        neigh_free(&nl);
        return st;
    }
    const double c[3] = {0, 0, -chondrule_radius};
    for (size_t i = 0; i < n; i++) {
        const double *pi = pos + 3 * i;
        double dc = sqrt((pi[0] - c[0]) * (pi[0] - c[0]) + (pi[1] - c[1]) * (pi[1] - c[1]) +
                         (pi[2] - c[2]) * (pi[2] - c[2]));
        contacts[i] = dc - chondrule_radius <= radius[i] * tol; /* the chondrule surface */
    }
    for (size_t k = 0; k < nl.np; k++) {
        size_t i = (size_t)nl.pi[k], j = (size_t)nl.pj[k];
        const double *pi = pos + 3 * i, *pj = pos + 3 * j;
        double ex = pi[0] - pj[0], ey = pi[1] - pj[1], ez = pi[2] - pj[2];
        double reach = (radius[i] + radius[j]) * tol;
        if (ex * ex + ey * ey + ez * ez < reach * reach) {
            contacts[i]++;
            contacts[j]++;
        }
    }
    neigh_free(&nl);
    return ERR_OK;
}

static int write_h5(snap_t *s, size_t k, const double *pos, const double *vel,
                    const uint8_t *fate, const int32_t *contacts, const char *path,
                    const h5io_prov *prov, err_t *e)
{
    size_t n = s->n, d1[1] = {n}, d3[2] = {n, 3};
    int32_t *f32 = err_malloc(e, n, sizeof *f32, "fate column");
    int32_t *o32 = err_malloc(e, n, sizeof *o32, "origin column");
    int64_t *id = err_malloc(e, n, sizeof *id, "id column");
    int64_t *vx = err_malloc(e, n, sizeof *vx, "vertex column");
    int st = ERR_RUNTIME;
    h5io_file f;
    f.file = -1;
    if (!f32 || !o32 || !id || !vx) goto done;
    for (size_t i = 0; i < n; i++) {
        f32[i] = fate[i];
        o32[i] = (int32_t)s->origin[i];
        id[i] = (int64_t)i + 1;
        vx[i] = (int64_t)i;
    }
    ERR_TRY_GOTO(st, h5io_create(&f, path, EXPORT_SCHEMA, EXPORT_SCHEMA_VERSION, prov, e), done);
    ERR_TRY_GOTO(st, h5io_group(&f, "/grains", "one frame of a collision, per grain", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/id", H5IO_I64, 1, d1, id, "1",
                                "grain number, row + 1 (as in the LAMMPS dump)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/origin", H5IO_I32, 1, d1, o32, "1",
                                "0 pile grain, 1 projectile monomer", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/radius", H5IO_F64, 1, d1, s->radius, "m",
                                "grain radius", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/position", H5IO_F64, 2, d3, pos, "m",
                                "grain centres (chondrule centre at (0, 0, -R_ch))", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/velocity", H5IO_F64, 2, d3, vel, "m/s",
                                "grain velocities (zero for the initial frame: none stored)", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/fate", H5IO_I32, 1, d1, f32, "1",
                                "outcome class against the outcome's reference state "
                                "(docs/analysis.md): " OUTCOME_CLASS_CODES, e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/contacts", H5IO_I32, 1, d1, contacts, "1",
                                "touching grains and the chondrule surface (outcome.contact_tol)", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/vertex", H5IO_I64, 2, (size_t[2]){n, 1}, vx, "1",
                                "XDMF Polyvertex connectivity: row index", e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "frame", s->frames[k].name, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "time", s->frames[k].time, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "source", s->f.path, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "chondrule_radius", s->chondrule_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_commit(&f, e), fail);
    goto done;
fail:
    h5io_abort(&f);
done:
    free(f32);
    free(o32);
    free(id);
    free(vx);
    return st;
}

/* Open a text output (a locked unique temporary, src/core/ofile.h). */
static FILE *text_open(const char *path, ofile_t *o, err_t *e)
{
    return ofile_open(o, path, e) == ERR_OK ? o->fp : NULL;
}

static int text_close(ofile_t *o, err_t *e) { return ofile_commit(o, e); }

static void xdmf_item(FILE *f, size_t n, int comps, const char *type, int prec, const char *h5,
                      const char *dset)
{
    if (comps > 1)
        fprintf(f, "        <DataItem Dimensions=\"%zu %d\" NumberType=\"%s\" Precision=\"%d\" "
                   "Format=\"HDF\">%s:%s</DataItem>\n", n, comps, type, prec, h5, dset);
    else
        fprintf(f, "        <DataItem Dimensions=\"%zu\" NumberType=\"%s\" Precision=\"%d\" "
                   "Format=\"HDF\">%s:%s</DataItem>\n", n, type, prec, h5, dset);
}

/* The grid of one frame: a Polyvertex topology over the grain centres with
 * the per-grain attributes; frame datasets under prefix ("/grains" for one
 * frame, "/frames/NNNN" in a series). */
static void xdmf_grid(FILE *f, size_t n, const char *name, const double *time, const char *h5,
                      const char *prefix)
{
    char dset[128];
    fprintf(f, "    <Grid Name=\"%s\" GridType=\"Uniform\">\n", name);
    if (time) fprintf(f, "      <Time Value=\"%.17g\"/>\n", *time);
    fprintf(f, "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
               "NodesPerElement=\"1\">\n", n);
    fprintf(f, "        <DataItem Dimensions=\"%zu 1\" NumberType=\"Int\" Precision=\"8\" "
               "Format=\"HDF\">%s:/grains/vertex</DataItem>\n      </Topology>\n"
               "      <Geometry GeometryType=\"XYZ\">\n", n, h5);
    snprintf(dset, sizeof dset, "%s/position", prefix);
    xdmf_item(f, n, 3, "Float", 8, h5, dset);
    fprintf(f, "      </Geometry>\n");
    struct { const char *name, *kind, *type; int comps, prec; const char *dset; int frame; } at[] = {
        {"radius", "Scalar", "Float", 1, 8, "/grains/radius", 0},
        {"velocity", "Vector", "Float", 3, 8, "velocity", 1},
        {"fate", "Scalar", "Int", 1, 4, "fate", 1},
        {"contacts", "Scalar", "Int", 1, 4, "contacts", 1},
        {"origin", "Scalar", "Int", 1, 4, "/grains/origin", 0},
        {"id", "Scalar", "Int", 1, 8, "/grains/id", 0}};
    for (size_t a = 0; a < sizeof at / sizeof at[0]; a++) {
        fprintf(f, "      <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n",
                at[a].name, at[a].kind);
        if (at[a].frame) snprintf(dset, sizeof dset, "%s/%s", prefix, at[a].dset);
        else snprintf(dset, sizeof dset, "%s", at[a].dset);
        xdmf_item(f, n, at[a].comps, at[a].type, at[a].prec, h5, dset);
        fprintf(f, "      </Attribute>\n");
    }
    fprintf(f, "    </Grid>\n");
}

/* One frame: a plain Uniform grid (no Time element, which meshio's reader
 * refuses outside a temporal collection; the time is in STEM.h5 and the dump). */
static int write_xdmf(const snap_t *s, size_t k, const char *h5path, const char *path, err_t *e)
{
    ofile_t tmp;
    FILE *f = text_open(path, &tmp, e);
    if (!f) return e->code;
    fprintf(f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n");
    xdmf_grid(f, s->n, s->frames[k].name, NULL, base_name(h5path), "/grains");
    fprintf(f, "  </Domain>\n</Xdmf>\n");
    return text_close(&tmp, e);
}

/* One frame of a LAMMPS text dump: ITEM: TIME (s), ITEM: TIMESTEP (the
 * frame's index), the atoms with fate and contact count. */
static void dump_frame(FILE *f, const snap_t *s, size_t step, double time, const double *pos,
                       const double *vel, const uint8_t *fate, const int32_t *contacts)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < s->n; i++)
        for (int c = 0; c < 3; c++) {
            double a = pos[3 * i + c] - s->radius[i], b = pos[3 * i + c] + s->radius[i];
            if (a < lo[c]) lo[c] = a;
            if (b > hi[c]) hi[c] = b;
        }
    if (s->n == 0)
        for (int c = 0; c < 3; c++) lo[c] = hi[c] = 0;
    fprintf(f, "ITEM: TIME\n%.*g\nITEM: TIMESTEP\n%zu\nITEM: NUMBER OF ATOMS\n%zu\n"
               "ITEM: BOX BOUNDS ff ff ff\n", EXPORT_DIGITS, time, step, s->n);
    for (int c = 0; c < 3; c++) fprintf(f, "%.*g %.*g\n", EXPORT_DIGITS, lo[c], EXPORT_DIGITS, hi[c]);
    fprintf(f, "ITEM: ATOMS id type x y z radius vx vy vz fate contacts\n");
    for (size_t i = 0; i < s->n; i++) {
        const double *p = pos + 3 * i, *v = vel + 3 * i;
        fprintf(f, "%zu %d %.*g %.*g %.*g %.*g %.*g %.*g %.*g %d %d\n", i + 1,
                (int)s->origin[i] + 1, EXPORT_DIGITS, p[0], EXPORT_DIGITS, p[1], EXPORT_DIGITS,
                p[2], EXPORT_DIGITS, s->radius[i], EXPORT_DIGITS, v[0], EXPORT_DIGITS, v[1],
                EXPORT_DIGITS, v[2], (int)fate[i], (int)contacts[i]);
    }
}

static int write_dump(const snap_t *s, size_t k, const double *pos, const double *vel,
                      const uint8_t *fate, const int32_t *contacts, const char *path, err_t *e)
{
    ofile_t tmp;
    FILE *f = text_open(path, &tmp, e);
    if (!f) return e->code;
    dump_frame(f, s, k, s->frames[k].time, pos, vel, fate, contacts);
    return text_close(&tmp, e);
}

int export_frame(snap_t *s, size_t k, const outcome_params *op, const char *stem,
                 const h5io_prov *prov, err_t *e)
{
    char h5[H5IO_PATH_MAX], xdmf[H5IO_PATH_MAX], dump[H5IO_PATH_MAX];
    if (snprintf(h5, sizeof h5, "%s.h5", stem) >= (int)sizeof h5 - 8)
        return err_set(e, ERR_INPUT, "%s: output path too long", stem);
    snprintf(xdmf, sizeof xdmf, "%s.xdmf", stem);
    snprintf(dump, sizeof dump, "%s.dump", stem);
    double *pos = NULL, *vel = NULL;
    ERR_TRY(snap_read(s, k, &pos, &vel, e));
    uint8_t *fate = err_malloc(e, s->n, 1, "fates");
    int32_t *nc = err_malloc(e, s->n, sizeof *nc, "contact counts");
    int st = ERR_RUNTIME;
    if (!fate || !nc) goto done;
    /* the outcome module's classes, against its reference state (docs/analysis.md) */
    ERR_TRY_GOTO(st, outcome_classify_frame(op, s->f.path, s->n, pos, fate, NULL, e), done);
    ERR_TRY_GOTO(st, export_contacts(op->contact_tol, s->chondrule_radius, s->n, s->radius, pos,
                                     nc, e), done);
    ERR_TRY_GOTO(st, write_h5(s, k, pos, vel, fate, nc, h5, prov, e), done);
    ERR_TRY_GOTO(st, write_xdmf(s, k, h5, xdmf, e), done);
    ERR_TRY_GOTO(st, write_dump(s, k, pos, vel, fate, nc, dump, e), done);
done:
    free(pos);
    free(vel);
    free(fate);
    free(nc);
    return st;
}

int export_series(snap_t *s, const size_t *ks, size_t nk, const outcome_params *op,
                  const char *stem, const h5io_prov *prov, err_t *e)
{
    char h5[H5IO_PATH_MAX], xdmf[H5IO_PATH_MAX], dump[H5IO_PATH_MAX];
    ofile_t dtmp, xtmp;
    if (snprintf(h5, sizeof h5, "%s.h5", stem) >= (int)sizeof h5 - 8)
        return err_set(e, ERR_INPUT, "%s: output path too long", stem);
    snprintf(xdmf, sizeof xdmf, "%s.xdmf", stem);
    snprintf(dump, sizeof dump, "%s.dump", stem);
    size_t n = s->n, d1[1] = {n}, d3[2] = {n, 3};
    double *pos = NULL, *vel = NULL;
    uint8_t *fate = err_malloc(e, n, 1, "fates");
    int32_t *nc = err_malloc(e, n, sizeof *nc, "contact counts");
    int32_t *f32 = err_malloc(e, n, sizeof *f32, "fate column");
    int32_t *o32 = err_malloc(e, n, sizeof *o32, "origin column");
    int64_t *id = err_malloc(e, n, sizeof *id, "id column");
    int64_t *vx = err_malloc(e, n, sizeof *vx, "vertex column");
    FILE *df = NULL, *xf = NULL;
    h5io_file f;
    f.file = -1;
    int st = ERR_RUNTIME;
    if (!fate || !nc || !f32 || !o32 || !id || !vx) goto done;
    for (size_t i = 0; i < n; i++) {
        o32[i] = (int32_t)s->origin[i];
        id[i] = (int64_t)i + 1;
        vx[i] = (int64_t)i;
    }
    ERR_TRY_GOTO(st, h5io_create(&f, h5, EXPORT_SERIES_SCHEMA, EXPORT_SCHEMA_VERSION, prov, e),
                 done);
    df = text_open(dump, &dtmp, e);
    xf = df ? text_open(xdmf, &xtmp, e) : NULL;
    if (!df || !xf) {
        st = e->code;
        goto fail;
    }
    ERR_TRY_GOTO(st, h5io_group(&f, "/grains", "per grain, the same in every frame", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/id", H5IO_I64, 1, d1, id, "1",
                                "grain number, row + 1 (as in the LAMMPS dump)", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/origin", H5IO_I32, 1, d1, o32, "1",
                                "0 pile grain, 1 projectile monomer", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/radius", H5IO_F64, 1, d1, s->radius, "m",
                                "grain radius", e), fail);
    ERR_TRY_GOTO(st, h5io_write(&f, "/grains/vertex", H5IO_I64, 2, (size_t[2]){n, 1}, vx, "1",
                                "XDMF Polyvertex connectivity: row index", e), fail);
    ERR_TRY_GOTO(st, h5io_group(&f, "/frames", "one group per frame, in time order", e), fail);
    fprintf(xf, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
                "  <Grid Name=\"collision\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
    for (size_t q = 0; q < nk; q++) {
        size_t k = ks[q];
        ERR_TRY_GOTO(st, snap_read(s, k, &pos, &vel, e), fail);
        ERR_TRY_GOTO(st, outcome_classify_frame(op, s->f.path, n, pos, fate, NULL, e), fail);
        ERR_TRY_GOTO(st, export_contacts(op->contact_tol, s->chondrule_radius, n, s->radius, pos,
                                         nc, e), fail);
        for (size_t i = 0; i < n; i++) f32[i] = fate[i];
        char g[64], path[96];
        snprintf(g, sizeof g, "/frames/%04zu", q);
        ERR_TRY_GOTO(st, h5io_group(&f, g, "one frame: grain state, fate and contacts", e), fail);
        ERR_TRY_GOTO(st, h5io_attr_f64(&f, g, "time", s->frames[k].time, e), fail);
        ERR_TRY_GOTO(st, h5io_attr_str(&f, g, "name", s->frames[k].name, e), fail);
        snprintf(path, sizeof path, "%s/position", g);
        ERR_TRY_GOTO(st, h5io_write(&f, path, H5IO_F64, 2, d3, pos, "m",
                                    "grain centres (chondrule centre at (0, 0, -R_ch))", e), fail);
        snprintf(path, sizeof path, "%s/velocity", g);
        ERR_TRY_GOTO(st, h5io_write(&f, path, H5IO_F64, 2, d3, vel, "m/s", "grain velocities", e),
                     fail);
        snprintf(path, sizeof path, "%s/fate", g);
        ERR_TRY_GOTO(st, h5io_write(&f, path, H5IO_I32, 1, d1, f32, "1",
                                    "outcome class against the outcome's reference state: "
                                    OUTCOME_CLASS_CODES, e), fail);
        snprintf(path, sizeof path, "%s/contacts", g);
        ERR_TRY_GOTO(st, h5io_write(&f, path, H5IO_I32, 1, d1, nc, "1",
                                    "touching grains and the chondrule surface (outcome.contact_tol)",
                                    e), fail);
        xdmf_grid(xf, n, s->frames[k].name, &s->frames[k].time, base_name(h5), g);
        dump_frame(df, s, q, s->frames[k].time, pos, vel, fate, nc);
        free(pos);
        free(vel);
        pos = vel = NULL;
    }
    fprintf(xf, "  </Grid>\n  </Domain>\n</Xdmf>\n");
    ERR_TRY_GOTO(st, h5io_attr_i64(&f, "/", "frames", (int64_t)nk, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(&f, "/", "source", s->f.path, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_f64(&f, "/", "chondrule_radius", s->chondrule_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_commit(&f, e), fail);
    st = text_close(&dtmp, e);
    df = NULL;
    if (st == ERR_OK) st = text_close(&xtmp, e);
    else ofile_abort(&xtmp);
    xf = NULL;
    if (st) {
        remove(h5);
        remove(dump);
    }
    goto done;
fail:
    h5io_abort(&f);
    if (df) ofile_abort(&dtmp);
    if (xf) ofile_abort(&xtmp);
    df = xf = NULL;
done:
    free(pos);
    free(vel);
    free(fate);
    free(nc);
    free(f32);
    free(o32);
    free(id);
    free(vx);
    return st;
}
