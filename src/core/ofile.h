/* ofile: how every dustrim program puts an output file in place.
 *
 * An output is never written under its own name.  ofile_open
 *  1. takes an advisory lock (flock) on "<dir>/.<name>.lock", so that two
 *     programs writing the same output take turns: the second one prints a
 *     note and waits until the first has committed or aborted;
 *  2. creates a unique temporary "<path>.tmp-XXXXXX" (mkstemp, mode 0666
 *     less the umask), so that no other writer can truncate or share it.
 * ofile_commit checks every write, closes the temporary and renames it onto
 * path (atomic within a filesystem), then removes the lock file and releases
 * the lock; ofile_abort removes the temporary and releases the lock.  A
 * killed writer leaves at most its own "<path>.tmp-XXXXXX" (and possibly a
 * stale, unlocked .lock file, which the next writer reuses); the next
 * writer of path removes such temporaries once it holds the lock (no live
 * writer of path can own one then).
 *
 * The lock file is removed while the lock is held; a writer that waited on
 * a lock file that has since been removed sees that its descriptor no
 * longer names the file at that path and locks afresh (the usual
 * flock-and-unlink protocol), so at most one writer holds an output. */
#ifndef DUSTRIM_OFILE_H
#define DUSTRIM_OFILE_H

#include <stdio.h>

#include "err.h"

#define OFILE_PATH_MAX 4096
#define OFILE_SUFFIX ".tmp-XXXXXX"  /* mkstemp template appended to the path */

typedef struct {
    char path[OFILE_PATH_MAX];   /* final path */
    char tmp[OFILE_PATH_MAX + 16]; /* unique temporary while writing, "" when none */
    char lock[OFILE_PATH_MAX + 16]; /* lock file beside path */
    int lock_fd;                 /* descriptor holding the flock, or -1 */
    FILE *fp;                    /* stream on the temporary (ofile_open), or NULL */
} ofile_t;

/* Lock path, create its unique temporary and open a stream on it (o->fp). */
int ofile_open(ofile_t *o, const char *path, err_t *e);

/* Close the stream (every write and the close checked), rename the
 * temporary onto path and release the lock.  On failure the temporary is
 * removed and the old file at path, if any, is kept. */
int ofile_commit(ofile_t *o, err_t *e);

/* Remove the temporary and release the lock (safe to call twice). */
void ofile_abort(ofile_t *o);

/* A write to o->fp failed with errno en: abort and say so (ENOSPC, EDQUOT,
 * EROFS, EACCES, ENOENT are the user's to fix: ERR_INPUT, exit 2). */
int ofile_write_error(ofile_t *o, int en, err_t *e);

/* ERR_INPUT for the errno values above, ERR_RUNTIME for the rest. */
int ofile_errno_status(int en);

#endif
