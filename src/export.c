#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export.h"

/* Significant digits of the text dump: 17 reproduce a double exactly. */
#define EXPORT_DIGITS 17

static const char *base_name(const char *path)
{
    const char *b = strrchr(path, '/');
    return b ? b + 1 : path;
}

static int write_h5(snap_t *s, size_t k, const double *pos, const double *vel,
                    const uint8_t *fate, const char *path, const h5io_prov *prov, err_t *e)
{
    size_t n = s->n, d1[1] = {n}, d3[2] = {n, 3};
    int32_t *f32 = err_malloc(e, n, sizeof *f32, "fate column");
    int32_t *o32 = err_malloc(e, n, sizeof *o32, "origin column");
    int64_t *id = err_malloc(e, n, sizeof *id, "id column");
    int st = ERR_RUNTIME;
    h5io_file f;
    f.file = -1;
    if (!f32 || !o32 || !id) goto done;
    for (size_t i = 0; i < n; i++) {
        f32[i] = fate[i];
        o32[i] = (int32_t)s->origin[i];
        id[i] = (int64_t)i + 1;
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
                                "outcome class against the outcome's reference state (docs/analysis.md): " OUTCOME_CLASS_CODES, e), fail);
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
    return st;
}

/* Open path.tmp for a text file. */
static FILE *text_open(const char *path, char *tmp, size_t ntmp, err_t *e)
{
    snprintf(tmp, ntmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) err_set(e, ERR_RUNTIME, "%s: cannot create (%s)", tmp, strerror(errno));
    return f;
}

static int text_close(FILE *f, const char *tmp, const char *path, err_t *e)
{
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) {
        remove(tmp);
        return err_set(e, ERR_RUNTIME, "%s: cannot write", path);
    }
    return ERR_OK;
}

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

static int write_xdmf(const snap_t *s, size_t k, const char *h5path, const char *path, err_t *e)
{
    char tmp[H5IO_PATH_MAX];
    FILE *f = text_open(path, tmp, sizeof tmp, e);
    if (!f) return ERR_RUNTIME;
    const char *h5 = base_name(h5path);
    size_t n = s->n;
    fprintf(f, "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
               "    <Grid Name=\"%s\" GridType=\"Uniform\">\n"
               "      <Time Value=\"%.17g\"/>\n"
               "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"%zu\" "
               "NodesPerElement=\"1\"/>\n"
               "      <Geometry GeometryType=\"XYZ\">\n", s->frames[k].name, s->frames[k].time, n);
    xdmf_item(f, n, 3, "Float", 8, h5, "/grains/position");
    fprintf(f, "      </Geometry>\n");
    struct { const char *name, *kind, *type; int comps, prec; const char *dset; } at[] = {
        {"radius", "Scalar", "Float", 1, 8, "/grains/radius"},
        {"velocity", "Vector", "Float", 3, 8, "/grains/velocity"},
        {"fate", "Scalar", "Int", 1, 4, "/grains/fate"},
        {"origin", "Scalar", "Int", 1, 4, "/grains/origin"},
        {"id", "Scalar", "Int", 1, 8, "/grains/id"}};
    for (size_t a = 0; a < sizeof at / sizeof at[0]; a++) {
        fprintf(f, "      <Attribute Name=\"%s\" AttributeType=\"%s\" Center=\"Node\">\n",
                at[a].name, at[a].kind);
        xdmf_item(f, n, at[a].comps, at[a].type, at[a].prec, h5, at[a].dset);
        fprintf(f, "      </Attribute>\n");
    }
    fprintf(f, "    </Grid>\n  </Domain>\n</Xdmf>\n");
    return text_close(f, tmp, path, e);
}

static int write_dump(const snap_t *s, size_t k, const double *pos, const double *vel,
                      const uint8_t *fate, const char *path, err_t *e)
{
    char tmp[H5IO_PATH_MAX];
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < s->n; i++)
        for (int c = 0; c < 3; c++) {
            double a = pos[3 * i + c] - s->radius[i], b = pos[3 * i + c] + s->radius[i];
            if (a < lo[c]) lo[c] = a;
            if (b > hi[c]) hi[c] = b;
        }
    if (s->n == 0)
        for (int c = 0; c < 3; c++) lo[c] = hi[c] = 0;
    FILE *f = text_open(path, tmp, sizeof tmp, e);
    if (!f) return ERR_RUNTIME;
    fprintf(f, "ITEM: TIMESTEP\n%zu\nITEM: NUMBER OF ATOMS\n%zu\nITEM: BOX BOUNDS ff ff ff\n", k,
            s->n);
    for (int c = 0; c < 3; c++) fprintf(f, "%.*g %.*g\n", EXPORT_DIGITS, lo[c], EXPORT_DIGITS, hi[c]);
    fprintf(f, "ITEM: ATOMS id type x y z radius vx vy vz fate\n");
    for (size_t i = 0; i < s->n; i++) {
        const double *p = pos + 3 * i, *v = vel + 3 * i;
        fprintf(f, "%zu %d %.*g %.*g %.*g %.*g %.*g %.*g %.*g %d\n", i + 1, (int)s->origin[i] + 1,
                EXPORT_DIGITS, p[0], EXPORT_DIGITS, p[1], EXPORT_DIGITS, p[2], EXPORT_DIGITS,
                s->radius[i], EXPORT_DIGITS, v[0], EXPORT_DIGITS, v[1], EXPORT_DIGITS, v[2],
                (int)fate[i]);
    }
    return text_close(f, tmp, path, e);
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
    int st = ERR_RUNTIME;
    if (!fate) goto done;
    /* the outcome module's classes, against its reference state (docs/analysis.md) */
    ERR_TRY_GOTO(st, outcome_classify_frame(op, s->f.path, s->n, pos, fate, NULL, e), done);
    ERR_TRY_GOTO(st, write_h5(s, k, pos, vel, fate, h5, prov, e), done);
    ERR_TRY_GOTO(st, write_xdmf(s, k, h5, xdmf, e), done);
    ERR_TRY_GOTO(st, write_dump(s, k, pos, vel, fate, dump, e), done);
done:
    free(pos);
    free(vel);
    free(fate);
    return st;
}
