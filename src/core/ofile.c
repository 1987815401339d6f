#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ofile.h"

#define OFILE_MODE 0666  /* created files: this less the umask, as fopen would */

/* "<dir>/.<name>.lock" beside path. */
static int ofile_lock_name(ofile_t *o, err_t *e)
{
    const char *slash = strrchr(o->path, '/');
    int dlen = slash ? (int)(slash - o->path + 1) : 0;
    const char *name = slash ? slash + 1 : o->path;
    if (*name == '\0') return err_set(e, ERR_INPUT, "%s: output path names a folder", o->path);
    if (snprintf(o->lock, sizeof o->lock, "%.*s.%s.lock", dlen, o->path, name) >=
        (int)sizeof o->lock)
        return err_set(e, ERR_INPUT, "%s: path too long", o->path);
    return ERR_OK;
}

/* A few words on what the user can do about errno en. */
static const char *ofile_hint(int en)
{
    return en == ENOENT ? " (does the folder exist?)"
         : en == EROFS ? " (the filesystem is mounted read-only)"
         : en == EACCES ? " (no write permission in the folder)"
         : en == ENOSPC || en == EDQUOT ? " (the disk is full)" : "";
}

int ofile_errno_status(int en)
{
    return (en == ENOENT || en == EROFS || en == EACCES || en == ENOSPC || en == EDQUOT ||
            en == ENOTDIR) ? ERR_INPUT : ERR_RUNTIME;
}

int ofile_write_error(ofile_t *o, int en, err_t *e)
{
    ofile_abort(o);
    return err_set(e, ofile_errno_status(en), "%s: write failed: %s%s; nothing was written",
                   o->path, en ? strerror(en) : "I/O error", ofile_hint(en));
}

/* Why a file cannot be created in path's folder, in words. */
static int ofile_create_error(const ofile_t *o, const char *what, int en, err_t *e)
{
    return err_set(e, ofile_errno_status(en), "%s: cannot create %s: %s%s", o->path, what,
                   strerror(en), ofile_hint(en));
}

static int ofile_lock(ofile_t *o, err_t *e)
{
    ERR_TRY(ofile_lock_name(o, e));
    int noted = 0;
    for (;;) {
        int fd = open(o->lock, O_RDWR | O_CREAT | O_CLOEXEC, OFILE_MODE);
        if (fd < 0) return ofile_create_error(o, "its lock file", errno, e);
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            if (errno != EWOULDBLOCK) {
                int en = errno;
                close(fd);
                return err_set(e, ERR_RUNTIME, "%s: cannot lock %s: %s", o->path, o->lock,
                               strerror(en));
            }
            if (!noted)
                err_notice(e, "note: %s: another program is writing this file; waiting for it "
                              "to finish (lock %s)", o->path, o->lock);
            noted = 1;
            if (flock(fd, LOCK_EX) != 0) {
                int en = errno;
                close(fd);
                return err_set(e, ERR_RUNTIME, "%s: cannot lock %s: %s", o->path, o->lock,
                               strerror(en));
            }
        }
        /* Still the file at that name?  Else its holder removed it: again. */
        struct stat a, b;
        if (fstat(fd, &a) == 0 && stat(o->lock, &b) == 0 && a.st_dev == b.st_dev &&
            a.st_ino == b.st_ino) {
            o->lock_fd = fd;
            return ERR_OK;
        }
        close(fd);
    }
}

static void ofile_unlock(ofile_t *o)
{
    if (o->lock_fd < 0) return;
    unlink(o->lock);  /* while still held: see the header */
    close(o->lock_fd);
    o->lock_fd = -1;
}

/* Remove "<name>.tmp-XXXXXX" files beside path: what killed writers of
 * this output left.  Called with the lock held, so no live writer of path
 * owns one (a writer makes its temporary only while holding the lock and
 * renames or removes it before letting go).  Best effort: a folder that
 * cannot be listed leaves them. */
static void ofile_sweep(const ofile_t *o)
{
    const char *slash = strrchr(o->path, '/');
    const char *name = slash ? slash + 1 : o->path;
    char dir[OFILE_PATH_MAX];  /* the folder, with its trailing '/' */
    if (slash) snprintf(dir, sizeof dir, "%.*s", (int)(slash - o->path) + 1, o->path);
    else snprintf(dir, sizeof dir, "./");
    size_t nlen = strlen(name), slen = strlen(OFILE_SUFFIX), xlen = strlen("XXXXXX");
    DIR *d = opendir(dir);
    if (d == NULL) return;
    struct dirent *de;
    while ((de = readdir(d)) != NULL) {
        if (strlen(de->d_name) != nlen + slen || strncmp(de->d_name, name, nlen) != 0 ||
            strncmp(de->d_name + nlen, OFILE_SUFFIX, slen - xlen) != 0)
            continue;
        char stale[2 * OFILE_PATH_MAX];
        snprintf(stale, sizeof stale, "%s%s", dir, de->d_name);
        struct stat sb;
        if (lstat(stale, &sb) == 0 && S_ISREG(sb.st_mode)) unlink(stale);
    }
    closedir(d);
}

int ofile_open(ofile_t *o, const char *path, err_t *e)
{
    memset(o, 0, sizeof *o);
    o->lock_fd = -1;
    if (snprintf(o->path, sizeof o->path, "%s", path) >= (int)sizeof o->path)
        return err_set(e, ERR_INPUT, "%s: path too long", path);
    struct stat sb;
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode))
        return err_set(e, ERR_INPUT, "%s: is a folder, expected an output file name", path);
    ERR_TRY(ofile_lock(o, e));
    ofile_sweep(o);
    snprintf(o->tmp, sizeof o->tmp, "%s%s", path, OFILE_SUFFIX);
    int fd = mkstemp(o->tmp);
    if (fd < 0) {
        int en = errno;
        o->tmp[0] = '\0';
        ofile_unlock(o);
        return ofile_create_error(o, "a temporary file", en, e);
    }
    mode_t um = umask(0);
    umask(um);
    if (fchmod(fd, OFILE_MODE & ~um) != 0) { /* mkstemp makes 0600 */
        int en = errno;
        close(fd);
        ofile_abort(o);
        return err_set(e, ERR_RUNTIME, "%s: cannot set permissions: %s", o->tmp, strerror(en));
    }
    o->fp = fdopen(fd, "w");
    if (o->fp == NULL) {
        int en = errno;
        close(fd);
        ofile_abort(o);
        return err_set(e, ERR_RUNTIME, "%s: cannot open a stream: %s", o->tmp, strerror(en));
    }
    return ERR_OK;
}

int ofile_commit(ofile_t *o, err_t *e)
{
    if (o->fp) {
        errno = 0;
        int bad = fflush(o->fp) != 0 || ferror(o->fp);
        int en = errno;
        bad |= fclose(o->fp) != 0;
        if (bad && en == 0) en = errno;
        o->fp = NULL;
        if (bad) return ofile_write_error(o, en, e);
    }
    if (rename(o->tmp, o->path) != 0) {
        int en = errno;
        ofile_abort(o);
        return err_set(e, ofile_errno_status(en), "%s: cannot rename into place: %s%s", o->path,
                       strerror(en), ofile_hint(en));
    }
    o->tmp[0] = '\0';
    ofile_unlock(o);
    return ERR_OK;
}

void ofile_abort(ofile_t *o)
{
    if (o->fp) fclose(o->fp);
    o->fp = NULL;
    if (o->tmp[0]) unlink(o->tmp);
    o->tmp[0] = '\0';
    ofile_unlock(o);
}
