/* h5io: the one module that writes and reads dustrim's HDF5 files.
 *
 * Conventions (docs/data.md):
 *  - SI units inside; every dataset carries a "units" and a "description"
 *    attribute, every group a "description".
 *  - The root carries provenance: program, version, git, config_hash, seed,
 *    config (the resolved configuration text), inputs, gsl_version,
 *    hdf5_version, and the file's schema name and schema_version.
 *  - No wall-clock times are stored and HDF5's object time stamps are off, so
 *    the same configuration and seed give byte-identical files.
 *  - Writes go to a unique temporary "<path>.tmp-XXXXXX" under an advisory
 *    lock on path (src/core/ofile.h: a second writer of the same output waits)
 *    and are renamed onto path by h5io_commit; a failed or aborted write
 *    leaves nothing under path.  The file is built in memory (HDF5's core
 *    driver) and written out by h5io_commit in one checked write, so a
 *    full disk is an ordinary error (exit 2 is the caller's) and HDF5
 *    itself never fails a flush (which used to crash in its exit handler).
 *  - Readers check the signature, the schema name and its version, and report
 *    a missing, truncated or foreign file in one line (HDF5's own error stack
 *    is silenced).
 */
#ifndef DUSTRIM_H5IO_H
#define DUSTRIM_H5IO_H

#include <stddef.h>
#include <stdint.h>
#include <hdf5.h>

#include "err.h"
#include "ofile.h"

#define H5IO_PATH_MAX 4096
#define H5IO_MAX_RANK 3

typedef enum { H5IO_F64, H5IO_I64, H5IO_I32, H5IO_U8 } h5io_type;

typedef struct {
    hid_t file;                  /* open HDF5 file, or -1 */
    int writing;                 /* 1 when created by h5io_create */
    char path[H5IO_PATH_MAX];    /* final path */
    char tmp[H5IO_PATH_MAX + 16]; /* temporary path while writing */
    ofile_t out;                 /* the temporary and the output's lock (writing only) */
} h5io_file;

typedef struct {
    const char *program;         /* e.g. "dustrim-pile" */
    const char *config_hash;     /* 16 hex digits from conf_hash_hex */
    const char *config_text;     /* resolved configuration (conf_canonical), may be NULL */
    uint64_t seed;               /* run seed */
    const char *inputs;          /* "path config_hash; ..." of files read, may be NULL */
} h5io_prov;

/* The project version (VERSION file, compiled in) and the git description
 * passed by make in $DUSTRIM_GIT ("unknown" outside make). */
const char *h5io_version(void);
const char *h5io_git(void);

int h5io_create(h5io_file *f, const char *path, const char *schema, int schema_version,
                const h5io_prov *prov, err_t *e);
int h5io_commit(h5io_file *f, err_t *e);
void h5io_abort(h5io_file *f);

int h5io_open(h5io_file *f, const char *path, const char *schema, int schema_version, err_t *e);
void h5io_close(h5io_file *f);

/* Groups (parents must exist) with a description attribute. */
int h5io_group(h5io_file *f, const char *path, const char *description, err_t *e);

/* Write a dataset of rank 1..3; dims[0] may be 0 (an empty table). */
int h5io_write(h5io_file *f, const char *path, h5io_type t, int rank, const size_t *dims,
               const void *data, const char *units, const char *description, err_t *e);

/* Read a whole dataset into a new buffer (free with free()).  The rank must
 * equal rank; dims receives the extents; units, when not NULL, must match the
 * stored units attribute exactly. */
int h5io_read(h5io_file *f, const char *path, h5io_type t, int rank, size_t *dims, void **data,
              const char *units, err_t *e);

/* Extents of a dataset without reading it. */
int h5io_dims(h5io_file *f, const char *path, int *rank, size_t *dims, err_t *e);
int h5io_exists(h5io_file *f, const char *path);

/* Attributes on an object ("/" for the root). */
int h5io_attr_str(h5io_file *f, const char *obj, const char *name, const char *value, err_t *e);
int h5io_attr_f64(h5io_file *f, const char *obj, const char *name, double value, err_t *e);
int h5io_attr_i64(h5io_file *f, const char *obj, const char *name, int64_t value, err_t *e);
int h5io_get_attr_str(h5io_file *f, const char *obj, const char *name, char *buf, size_t n,
                      err_t *e);
int h5io_get_attr_f64(h5io_file *f, const char *obj, const char *name, double *value, err_t *e);
int h5io_get_attr_i64(h5io_file *f, const char *obj, const char *name, int64_t *value, err_t *e);

#endif
