#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "snap.h"
#include "valid.h"

static int cmp_time(const void *pa, const void *pb)
{
    const snap_frame_info *a = pa, *b = pb;
    if (a->time != b->time) return a->time < b->time ? -1 : 1;
    return strcmp(a->name, b->name);
}

/* Members of /frames (HDF5 link iteration by name, so the order is fixed). */
static int list_frames(snap_t *s, err_t *e)
{
    size_t nf = 0;
    hid_t g = -1;
    if (h5io_exists(&s->f, "/frames")) {
        g = H5Gopen2(s->f.file, "/frames", H5P_DEFAULT);
        H5G_info_t gi;
        if (g < 0 || H5Gget_info(g, &gi) < 0) {
            if (g >= 0) H5Gclose(g);
            return err_set(e, ERR_INPUT, "%s: /frames: cannot read the group", s->f.path);
        }
        nf = (size_t)gi.nlinks;
    }
    if (nf + 2 > SNAP_MAX_FRAMES) {
        H5Gclose(g);
        return err_set(e, ERR_INPUT, "%s: /frames: %zu frames, at most %d", s->f.path, nf,
                       SNAP_MAX_FRAMES - 2);
    }
    s->frames = err_malloc(e, nf + 2, sizeof *s->frames, "frame list");
    if (!s->frames) {
        if (g >= 0) H5Gclose(g);
        return ERR_RUNTIME;
    }
    double tmax = 0;
    int st = ERR_OK;
    for (size_t k = 0; k < nf && st == ERR_OK; k++) {
        snap_frame_info *fi = &s->frames[1 + k];
        ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, (hsize_t)k, fi->name,
                                         sizeof fi->name, H5P_DEFAULT);
        if (len < 0 || (size_t)len >= sizeof fi->name) {
            st = err_set(e, ERR_INPUT, "%s: /frames: member %zu has no usable name", s->f.path, k);
            break;
        }
        char obj[SNAP_NAME_MAX + 16];
        snprintf(obj, sizeof obj, "/frames/%s", fi->name);
        st = h5io_get_attr_f64(&s->f, obj, "time", &fi->time, e);
        if (fi->time > tmax) tmax = fi->time;
    }
    if (g >= 0) H5Gclose(g);
    if (st != ERR_OK) return st;
    strcpy(s->frames[0].name, "initial");
    s->frames[0].time = 0;
    s->nframes = nf + 1;
    qsort(s->frames + 1, nf, sizeof *s->frames, cmp_time);
    if (h5io_exists(&s->f, "/final/position")) {
        strcpy(s->frames[s->nframes].name, "final");
        s->frames[s->nframes].time = tmax;
        s->nframes++;
    }
    return ERR_OK;
}

int snap_open(snap_t *s, const char *path, err_t *e)
{
    memset(s, 0, sizeof *s);
    s->f.file = -1;
    ERR_TRY(h5io_open(&s->f, path, SNAP_SCHEMA, SNAP_SCHEMA_VERSION, e));
    size_t d[3];
    int st;
    ERR_TRY_GOTO(st, h5io_read(&s->f, "/grains/radius", H5IO_F64, 1, d, (void **)&s->radius, "m", e),
                 fail);
    s->n = d[0];
    ERR_TRY_GOTO(st, h5io_read(&s->f, "/grains/origin", H5IO_I64, 1, d, (void **)&s->origin, NULL, e),
                 fail);
    if (d[0] != s->n) goto size;
    ERR_TRY_GOTO(st, h5io_read(&s->f, "/grains/initial_position", H5IO_F64, 2, d, (void **)&s->pos0,
                               "m", e), fail);
    ERR_TRY_GOTO(st, valid_shape(path, "/grains/initial_position", 2, d, s->n, 3, e), fail);
    ERR_TRY_GOTO(st, valid_reals(path, "/grains/radius", s->radius, s->n, 1, 0, 1, INFINITY, e),
                 fail);
    ERR_TRY_GOTO(st, valid_reals(path, "/grains/initial_position", s->pos0, s->n, 3, -INFINITY, 0,
                                 INFINITY, e), fail);
    for (size_t i = 0; i < s->n; i++) {
        if (s->origin[i] != 0 && s->origin[i] != 1) {
            st = err_set(e, ERR_INPUT, "%s: /grains/origin: row %zu is %lld, not 0 or 1", path, i,
                         (long long)s->origin[i]);
            goto fail;
        }
        s->n_pile += s->origin[i] == 0;
    }
    ERR_TRY_GOTO(st, h5io_get_attr_f64(&s->f, "/", "chondrule_radius", &s->chondrule_radius, e), fail);
    ERR_TRY_GOTO(st, h5io_get_attr_f64(&s->f, "/", "pile_radius", &s->pile_radius, e), fail);
    if (!(s->chondrule_radius > 0) || !(s->pile_radius > 0)) {
        st = err_set(e, ERR_INPUT, "%s: chondrule_radius and pile_radius must be positive", path);
        goto fail;
    }
    ERR_TRY_GOTO(st, list_frames(s, e), fail);
    return ERR_OK;
size:
    st = err_set(e, ERR_INPUT, "%s: /grains tables disagree in length", path);
fail:
    snap_close(s);
    return st;
}

void snap_close(snap_t *s)
{
    if (s->f.file >= 0) h5io_close(&s->f);
    s->f.file = -1;
    free(s->radius);
    free(s->origin);
    free(s->pos0);
    free(s->frames);
    s->radius = s->pos0 = NULL;
    s->origin = NULL;
    s->frames = NULL;
    s->n = s->nframes = 0;
}

long snap_find(const snap_t *s, const char *name)
{
    for (size_t k = 0; k < s->nframes; k++)
        if (!strcmp(s->frames[k].name, name)) return (long)k;
    return -1;
}

void snap_names(const snap_t *s, char *buf, size_t n)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t k = 0; k < s->nframes && used + 1 < n; k++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", k ? ", " : "", s->frames[k].name);
}

int snap_read(snap_t *s, size_t k, double **pos, double **vel, err_t *e)
{
    *pos = *vel = NULL;
    if (k >= s->nframes) return err_set(e, ERR_INPUT, "snap: frame %zu of %zu", k, s->nframes);
    const char *name = s->frames[k].name;
    if (!strcmp(name, "initial")) {
        *pos = err_malloc(e, s->n, 3 * sizeof **pos, "positions");
        *vel = err_malloc(e, s->n, 3 * sizeof **vel, "velocities");
        if (!*pos || !*vel) goto oom;
        memcpy(*pos, s->pos0, s->n * 3 * sizeof **pos);
        return ERR_OK;
    }
    char pp[SNAP_NAME_MAX + 32], vp[SNAP_NAME_MAX + 32];
    if (!strcmp(name, "final") && k == s->nframes - 1) {
        snprintf(pp, sizeof pp, "/final/position");
        snprintf(vp, sizeof vp, "/final/velocity");
    } else {
        snprintf(pp, sizeof pp, "/frames/%s/position", name);
        snprintf(vp, sizeof vp, "/frames/%s/velocity", name);
    }
    size_t d[3];
    int st;
    ERR_TRY_GOTO(st, h5io_read(&s->f, pp, H5IO_F64, 2, d, (void **)pos, "m", e), fail);
    if (d[0] != s->n || d[1] != 3) goto size;
    ERR_TRY_GOTO(st, h5io_read(&s->f, vp, H5IO_F64, 2, d, (void **)vel, "m/s", e), fail);
    if (d[0] != s->n || d[1] != 3) goto size;
    return ERR_OK;
size:
    st = err_set(e, ERR_INPUT, "%s: %s: not %zu x 3 like /grains", s->f.path, pp, s->n);
    goto fail;
oom:
    st = ERR_RUNTIME;
fail:
    free(*pos);
    free(*vel);
    *pos = *vel = NULL;
    return st;
}
