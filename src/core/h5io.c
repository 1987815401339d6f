#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_version.h>
#include <hdf5_hl.h>

#include "h5io.h"

#ifndef DUSTRIM_VERSION
#define DUSTRIM_VERSION "unknown"
#endif

/* Datasets with at least this many elements are chunked and compressed. */
#define H5IO_COMPRESS_MIN 4096
#define H5IO_CHUNK_BYTES (1u << 20)
#define H5IO_DEFLATE_LEVEL 4
/* Growth step of a file being built in memory. */
#define H5IO_CORE_INCREMENT ((size_t)1 << 20)

const char *h5io_version(void) { return DUSTRIM_VERSION; }

const char *h5io_git(void)
{
    const char *g = getenv("DUSTRIM_GIT");
    return (g && *g) ? g : "unknown";
}

static void h5io_quiet(void) { H5Eset_auto2(H5E_DEFAULT, NULL, NULL); }

static hid_t h5io_native(h5io_type t)
{
    switch (t) {
    case H5IO_F64: return H5T_NATIVE_DOUBLE;
    case H5IO_I64: return H5T_NATIVE_INT64;
    case H5IO_I32: return H5T_NATIVE_INT32;
    case H5IO_U8: return H5T_NATIVE_UINT8;
    }
    return H5T_NATIVE_DOUBLE;
}

static size_t h5io_size(h5io_type t)
{
    switch (t) {
    case H5IO_F64: return 8;
    case H5IO_I64: return 8;
    case H5IO_I32: return 4;
    case H5IO_U8: return 1;
    }
    return 8;
}

static hid_t h5io_file_of(h5io_file *f) { return f->file; }

int h5io_attr_str(h5io_file *f, const char *obj, const char *name, const char *value, err_t *e)
{
    if (H5LTset_attribute_string(h5io_file_of(f), obj, name, value) < 0)
        return err_set(e, ERR_RUNTIME, "%s: cannot write attribute %s:%s", f->path, obj, name);
    return ERR_OK;
}

int h5io_attr_f64(h5io_file *f, const char *obj, const char *name, double value, err_t *e)
{
    if (H5LTset_attribute_double(h5io_file_of(f), obj, name, &value, 1) < 0)
        return err_set(e, ERR_RUNTIME, "%s: cannot write attribute %s:%s", f->path, obj, name);
    return ERR_OK;
}

int h5io_attr_i64(h5io_file *f, const char *obj, const char *name, int64_t value, err_t *e)
{
    long long v = value;
    if (H5LTset_attribute_long_long(h5io_file_of(f), obj, name, &v, 1) < 0)
        return err_set(e, ERR_RUNTIME, "%s: cannot write attribute %s:%s", f->path, obj, name);
    return ERR_OK;
}

/* Open attribute obj:name holding exactly one element (a scalar or a
 * one-element array, as h5py, pandas and the HDF5 tools write single values),
 * or set "missing KIND attribute" / "holds N values". */
static hid_t h5io_attr_open1(h5io_file *f, const char *obj, const char *name, const char *kind,
                             err_t *e)
{
    if (H5Aexists_by_name(f->file, obj, name, H5P_DEFAULT) <= 0) {
        err_set(e, ERR_INPUT, "%s: %s: missing %s attribute '%s'", f->path, obj, kind, name);
        return -1;
    }
    hid_t a = H5Aopen_by_name(f->file, obj, name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) {
        err_set(e, ERR_INPUT, "%s: %s: cannot open attribute '%s'", f->path, obj, name);
        return -1;
    }
    hid_t s = H5Aget_space(a);
    hssize_t np = s >= 0 ? H5Sget_simple_extent_npoints(s) : -1;
    if (s >= 0) H5Sclose(s);
    if (np != 1) {
        H5Aclose(a);
        err_set(e, ERR_INPUT, "%s: %s: attribute '%s' holds %lld values, expected one %s value",
                f->path, obj, name, (long long)np, kind);
        return -1;
    }
    return a;
}

/* Copy the text of one string (len bytes at most, stopping at a NUL) into
 * buf, dropping the padding of a space-padded (Fortran-style) string. */
static int h5io_text_out(h5io_file *f, const char *obj, const char *name, const char *s,
                         size_t len, H5T_str_t pad, char *buf, size_t n, err_t *e)
{
    const char *nul = memchr(s, '\0', len);
    if (nul) len = (size_t)(nul - s);
    if (pad == H5T_STR_SPACEPAD)
        while (len > 0 && s[len - 1] == ' ') len--;
    if (len + 1 > n)
        return err_set(e, ERR_INPUT, "%s: %s: attribute '%s' is longer than %zu bytes", f->path,
                       obj, name, n - 1);
    memcpy(buf, s, len);
    buf[len] = '\0';
    return ERR_OK;
}

/* Text attributes as the ecosystem writes them: fixed-length (dustrim,
 * h5py's numpy bytes, h5dump/h5import, Fortran's space padding) or
 * variable-length (h5py's and pandas' str), ASCII or UTF-8 (the bytes are
 * passed through), a scalar or a one-element array. */
int h5io_get_attr_str(h5io_file *f, const char *obj, const char *name, char *buf, size_t n,
                      err_t *e)
{
    hid_t a = h5io_attr_open1(f, obj, name, "text", e);
    if (a < 0) return e->code;
    hid_t ft = H5Aget_type(a);
    int st = ERR_OK;
    if (ft < 0 || H5Tget_class(ft) != H5T_STRING) {
        st = err_set(e, ERR_INPUT, "%s: %s: missing text attribute '%s' (it is not a string)",
                     f->path, obj, name);
        goto done;
    }
    H5T_str_t pad = H5Tget_strpad(ft);
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_cset(mt, H5Tget_cset(ft));
    if (H5Tis_variable_str(ft) > 0) {
        char *v = NULL;
        H5Tset_size(mt, H5T_VARIABLE);
        if (H5Aread(a, mt, &v) < 0) {
            st = err_set(e, ERR_INPUT, "%s: %s: cannot read attribute '%s'", f->path, obj, name);
        } else {
            st = v ? h5io_text_out(f, obj, name, v, strlen(v), pad, buf, n, e)
                   : h5io_text_out(f, obj, name, "", 0, pad, buf, n, e);
            if (v) H5free_memory(v);
        }
    } else {
        size_t sz = H5Tget_size(ft);
        char *tmp = calloc(sz + 1, 1);
        if (tmp == NULL) {
            st = err_set(e, ERR_RUNTIME, "out of memory reading an attribute");
        } else {
            H5Tset_size(mt, sz);
            H5Tset_strpad(mt, pad);
            if (H5Aread(a, mt, tmp) < 0)
                st = err_set(e, ERR_INPUT, "%s: %s: cannot read attribute '%s'", f->path, obj,
                             name);
            else
                st = h5io_text_out(f, obj, name, tmp, sz, pad, buf, n, e);
            free(tmp);
        }
    }
    H5Tclose(mt);
done:
    if (ft >= 0) H5Tclose(ft);
    H5Aclose(a);
    return st;
}

/* The largest whole number a double holds exactly (2^53). */
#define H5IO_EXACT_INT 9007199254740992.0

/* One number, converted by HDF5 from whatever numeric type is stored (an
 * h5py int where a real is expected reads fine). */
static int h5io_get_attr_num(h5io_file *f, const char *obj, const char *name, hid_t mem,
                             const char *kind, void *value, err_t *e)
{
    hid_t a = h5io_attr_open1(f, obj, name, kind, e);
    if (a < 0) return e->code;
    hid_t ft = H5Aget_type(a);
    H5T_class_t c = ft >= 0 ? H5Tget_class(ft) : H5T_NO_CLASS;
    int st = ERR_OK;
    if (c != H5T_INTEGER && c != H5T_FLOAT)
        st = err_set(e, ERR_INPUT, "%s: %s: missing %s attribute '%s' (it is not a number)",
                     f->path, obj, kind, name);
    else if (c == H5T_FLOAT && H5Tequal(mem, H5T_NATIVE_INT64) > 0) {
        /* a real where an integer is expected: only a whole number in range */
        double d = 0;
        if (H5Aread(a, H5T_NATIVE_DOUBLE, &d) < 0 || !(d == floor(d)) || fabs(d) > H5IO_EXACT_INT)
            st = err_set(e, ERR_INPUT, "%s: %s: attribute '%s' is not an integer", f->path, obj,
                         name);
        else
            *(int64_t *)value = (int64_t)d;
    } else if (H5Aread(a, mem, value) < 0)
        st = err_set(e, ERR_INPUT, "%s: %s: cannot read %s attribute '%s'", f->path, obj, kind,
                     name);
    if (ft >= 0) H5Tclose(ft);
    H5Aclose(a);
    return st;
}

int h5io_get_attr_f64(h5io_file *f, const char *obj, const char *name, double *value, err_t *e)
{
    return h5io_get_attr_num(f, obj, name, H5T_NATIVE_DOUBLE, "numeric", value, e);
}

int h5io_get_attr_i64(h5io_file *f, const char *obj, const char *name, int64_t *value, err_t *e)
{
    return h5io_get_attr_num(f, obj, name, H5T_NATIVE_INT64, "integer", value, e);
}

int h5io_create(h5io_file *f, const char *path, const char *schema, int schema_version,
                const h5io_prov *prov, err_t *e)
{
    h5io_quiet();
    f->file = -1;
    f->writing = 0;
    if (snprintf(f->path, sizeof f->path, "%s", path) >= (int)sizeof f->path)
        return err_set(e, ERR_INPUT, "%s: path too long", path);
    ERR_TRY(ofile_open(&f->out, path, e));
    f->writing = 1;
    snprintf(f->tmp, sizeof f->tmp, "%s", f->out.tmp);
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_obj_track_times(fcpl, 0); /* no time stamps on the root group */
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    /* Pin the format so that every library version writes the same bytes. */
    H5Pset_libver_bounds(fapl, H5F_LIBVER_EARLIEST, H5F_LIBVER_V18);
    /* Built in memory (the core driver, no backing store) and written out
     * by h5io_commit through the output's own stream: HDF5 never touches
     * the disk, so a full disk is one checked write, not a failed flush
     * inside the library. */
    H5Pset_fapl_core(fapl, H5IO_CORE_INCREMENT, 0);
    f->file = H5Fcreate(f->tmp, H5F_ACC_TRUNC, fcpl, fapl);
    H5Pclose(fcpl);
    H5Pclose(fapl);
    if (f->file < 0) {
        h5io_abort(f);
        return err_set(e, ERR_RUNTIME, "%s: cannot create an HDF5 file", f->tmp);
    }
    char gsl[32], h5[32];
    unsigned maj, min, rel;
    H5get_libversion(&maj, &min, &rel);
    snprintf(h5, sizeof h5, "%u.%u.%u", maj, min, rel);
    snprintf(gsl, sizeof gsl, "%s", GSL_VERSION);
    int st = ERR_OK;
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "schema", schema, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_i64(f, "/", "schema_version", schema_version, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "program", prov->program, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "version", h5io_version(), e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "git", h5io_git(), e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "config_hash", prov->config_hash, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "config", prov->config_text ? prov->config_text : "", e),
                 fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "inputs", prov->inputs ? prov->inputs : "", e), fail);
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)prov->seed);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "seed", seed, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "gsl_version", gsl, e), fail);
    ERR_TRY_GOTO(st, h5io_attr_str(f, "/", "hdf5_version", h5, e), fail);
    return ERR_OK;
fail:
    h5io_abort(f);
    return st;
}

/* Give back a file id whatever state it is in (an id whose close failed
 * would otherwise stay in the library's table and be closed again, and
 * crash, in HDF5's exit handler): close every object still open in it, then
 * drop the file's references. */
static void h5io_drop(hid_t file)
{
    ssize_t n = H5Fget_obj_count(file, H5F_OBJ_ALL | H5F_OBJ_LOCAL);
    if (n > 1) {
        hid_t *ids = calloc((size_t)n, sizeof *ids);
        if (ids) {
            n = H5Fget_obj_ids(file, H5F_OBJ_ALL | H5F_OBJ_LOCAL, (size_t)n, ids);
            for (ssize_t i = 0; i < n; i++)
                if (ids[i] != file) H5Oclose(ids[i]);
            free(ids);
        }
    }
    H5Fclose(file);
}

int h5io_commit(h5io_file *f, err_t *e)
{
    /* The finished file image, from memory. */
    unsigned char *img = NULL;
    ssize_t n = -1;
    if (H5Fflush(f->file, H5F_SCOPE_LOCAL) >= 0) n = H5Fget_file_image(f->file, NULL, 0);
    if (n > 0 && (img = malloc((size_t)n)) != NULL &&
        H5Fget_file_image(f->file, img, (size_t)n) != n)
        n = -1;
    if (n <= 0 || img == NULL) {
        free(img);
        h5io_abort(f);
        return err_set(e, ERR_RUNTIME, "%s: cannot finish the HDF5 file in memory%s", f->path,
                       n > 0 ? " (out of memory)" : "");
    }
    h5io_drop(f->file);
    f->file = -1;
    /* Into the temporary that h5io_create opened. */
    errno = 0;
    size_t put = fwrite(img, 1, (size_t)n, f->out.fp);
    int en = errno;
    free(img);
    f->writing = 0;
    if (put == (size_t)n && fflush(f->out.fp) != 0) en = errno, put = 0;
    if (put != (size_t)n) return ofile_write_error(&f->out, en, e);
    return ofile_commit(&f->out, e);
}

void h5io_abort(h5io_file *f)
{
    if (f->file >= 0) h5io_drop(f->file);
    f->file = -1;
    if (f->writing) ofile_abort(&f->out);
    f->writing = 0;
}

int h5io_open(h5io_file *f, const char *path, const char *schema, int schema_version, err_t *e)
{
    h5io_quiet();
    f->file = -1;
    f->writing = 0;
    snprintf(f->path, sizeof f->path, "%s", path);
    f->tmp[0] = '\0';
    if (access(path, R_OK) != 0)
        return err_set(e, ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    htri_t is = H5Fis_hdf5(path);
    if (is <= 0)
        return err_set(e, ERR_INPUT, "%s: not an HDF5 file", path);
    f->file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f->file < 0)
        return err_set(e, ERR_INPUT, "%s: cannot open HDF5 file (truncated or damaged?)", path);
    char got[128];
    err_t tmp = {0};
    if (h5io_get_attr_str(f, "/", "schema", got, sizeof got, &tmp) != ERR_OK) {
        h5io_close(f);
        return err_set(e, ERR_INPUT, "%s: not a dustrim file (no schema attribute)", path);
    }
    if (strcmp(got, schema) != 0) {
        h5io_close(f);
        return err_set(e, ERR_INPUT, "%s: holds a '%s' file, expected '%s'", path, got, schema);
    }
    int64_t v = -1; /* set by the read; -1 keeps gcc -O3 from warning */
    if (h5io_get_attr_i64(f, "/", "schema_version", &v, &tmp) != ERR_OK || v != schema_version) {
        h5io_close(f);
        return err_set(e, ERR_INPUT, "%s: schema '%s' version %lld, this program reads version %d",
                       path, schema, (long long)(tmp.code ? -1 : v), schema_version);
    }
    return ERR_OK;
}

void h5io_close(h5io_file *f)
{
    if (f->file >= 0) H5Fclose(f->file);
    f->file = -1;
}

int h5io_exists(h5io_file *f, const char *path)
{
    if (strcmp(path, "/") == 0) return 1;
    /* Check every prefix: H5Lexists fails on a missing intermediate group. */
    char buf[H5IO_PATH_MAX];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *p = buf + 1; ; p++) {
        if (*p == '/' || *p == '\0') {
            char c = *p;
            *p = '\0';
            if (H5Lexists(f->file, buf, H5P_DEFAULT) <= 0) return 0;
            if (c == '\0') return 1;
            *p = c;
        }
    }
}

int h5io_group(h5io_file *f, const char *path, const char *description, err_t *e)
{
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gcpl, 0);
    hid_t g = H5Gcreate2(f->file, path, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    H5Pclose(gcpl);
    if (g < 0) return err_set(e, ERR_RUNTIME, "%s: cannot create group %s", f->path, path);
    H5Gclose(g);
    return h5io_attr_str(f, path, "description", description, e);
}

int h5io_write(h5io_file *f, const char *path, h5io_type t, int rank, const size_t *dims,
               const void *data, const char *units, const char *description, err_t *e)
{
    if (rank < 1 || rank > H5IO_MAX_RANK)
        return err_set(e, ERR_RUNTIME, "%s: %s: rank %d not supported", f->path, path, rank);
    hsize_t hd[H5IO_MAX_RANK], chunk[H5IO_MAX_RANK];
    size_t n = 1, row = 1;
    for (int i = 0; i < rank; i++) {
        hd[i] = dims[i];
        n *= dims[i];
        if (i > 0) row *= dims[i];
    }
    hid_t space = H5Screate_simple(rank, hd, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    if (n >= H5IO_COMPRESS_MIN) {
        size_t rows = H5IO_CHUNK_BYTES / (row * h5io_size(t));
        if (rows < 1) rows = 1;
        if (rows > dims[0]) rows = dims[0];
        chunk[0] = rows;
        for (int i = 1; i < rank; i++) chunk[i] = dims[i];
        H5Pset_chunk(dcpl, rank, chunk);
        H5Pset_shuffle(dcpl);
        H5Pset_deflate(dcpl, H5IO_DEFLATE_LEVEL);
    }
    hid_t d = H5Dcreate2(f->file, path, h5io_native(t), space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    H5Pclose(dcpl);
    int st = ERR_OK;
    if (d < 0) {
        st = err_set(e, ERR_RUNTIME, "%s: cannot create dataset %s", f->path, path);
    } else {
        if (n > 0 && H5Dwrite(d, h5io_native(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
            st = err_set(e, ERR_RUNTIME, "%s: cannot write dataset %s", f->path, path);
        H5Dclose(d);
    }
    H5Sclose(space);
    if (st) return st;
    ERR_TRY(h5io_attr_str(f, path, "units", units, e));
    return h5io_attr_str(f, path, "description", description, e);
}

int h5io_dims(h5io_file *f, const char *path, int *rank, size_t *dims, err_t *e)
{
    if (!h5io_exists(f, path))
        return err_set(e, ERR_INPUT, "%s: missing dataset %s", f->path, path);
    hid_t d = H5Dopen2(f->file, path, H5P_DEFAULT);
    if (d < 0) return err_set(e, ERR_INPUT, "%s: %s is not a dataset", f->path, path);
    hid_t s = H5Dget_space(d);
    int r = H5Sget_simple_extent_ndims(s);
    hsize_t hd[H5IO_MAX_RANK];
    int st = ERR_OK;
    if (r < 1 || r > H5IO_MAX_RANK) {
        st = err_set(e, ERR_INPUT, "%s: %s: unsupported rank %d", f->path, path, r);
    } else {
        H5Sget_simple_extent_dims(s, hd, NULL);
        for (int i = 0; i < r; i++) dims[i] = (size_t)hd[i];
        *rank = r;
    }
    H5Sclose(s);
    H5Dclose(d);
    return st;
}

int h5io_read(h5io_file *f, const char *path, h5io_type t, int rank, size_t *dims, void **data,
              const char *units, err_t *e)
{
    int r;
    *data = NULL;
    ERR_TRY(h5io_dims(f, path, &r, dims, e));
    if (r != rank)
        return err_set(e, ERR_INPUT, "%s: %s: rank %d, expected %d", f->path, path, r, rank);
    if (units) {
        char got[128];
        ERR_TRY(h5io_get_attr_str(f, path, "units", got, sizeof got, e));
        if (strcmp(got, units) != 0)
            return err_set(e, ERR_INPUT, "%s: %s: units '%s', expected '%s'", f->path, path, got,
                           units);
    }
    /* A damaged header can declare any shape: a product that overflows, or
     * more than memory holds, is the file's fault (make fuzz: "out of memory
     * allocating 837814975464333 x 8 bytes", exit 1). */
    size_t n = 1, esz = h5io_size(t);
    for (int i = 0; i < r; i++) {
        if (dims[i] != 0 && n > SIZE_MAX / esz / dims[i])
            return err_set(e, ERR_INPUT, "%s: %s: a shape of more than %zu bytes (damaged file?)",
                           f->path, path, SIZE_MAX);
        n *= dims[i];
    }
    void *buf = calloc(n ? n : 1, esz);
    if (buf == NULL)
        return err_set(e, ERR_INPUT, "%s: %s: %zu values of %zu bytes do not fit in memory "
                                     "(damaged file?)", f->path, path, n, esz);
    hid_t d = H5Dopen2(f->file, path, H5P_DEFAULT);
    herr_t ok = (d >= 0 && n > 0) ? H5Dread(d, h5io_native(t), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf)
                                  : (d >= 0 ? 0 : -1);
    if (d >= 0) H5Dclose(d);
    if (ok < 0) {
        free(buf);
        return err_set(e, ERR_INPUT, "%s: cannot read dataset %s (damaged file?)", f->path, path);
    }
    *data = buf;
    return ERR_OK;
}
