/* ofile: outputs through a locked unique temporary.  Commit and abort leave
 * exactly the output (or nothing); two writers of one output take turns (the
 * second waits for the first's commit); many concurrent writers never hold
 * one output at once; two concurrent HDF5 writers of one file leave a whole
 * file of one of them (before the fix the second truncated the first's
 * "<path>.tmp" and a zero-filled file was kept with exit 0); a stale lock
 * file is reused; errors name the path. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "check.h"
#include "h5io.h"
#include "ofile.h"

#define WRITERS 6       /* concurrent processes in the exclusion test */
#define ROUNDS 15       /* outputs each of them writes */
#define HN 200000       /* doubles per HDF5 writer (big enough to overlap) */

static int dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *de; d && (de = readdir(d)) != NULL;)
        n += strcmp(de->d_name, ".") != 0 && strcmp(de->d_name, "..") != 0;
    if (d) closedir(d);
    return n;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void nap(double s)
{
    struct timespec t = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&t, NULL);
}

static int slurp(const char *path, char *buf, size_t n)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    size_t got = fread(buf, 1, n - 1, f);
    buf[got] = '\0';
    fclose(f);
    return (int)got;
}

/* Child of the exclusion test: ROUNDS times lock, prove nobody else is
 * inside (an O_EXCL marker), write, commit. */
static int writer(const char *out, const char *marker, int id)
{
    for (int r = 0; r < ROUNDS; r++) {
        err_t e = {0};
        ofile_t o;
        if (ofile_open(&o, out, &e)) return 2;
        int fd = open(marker, O_CREAT | O_EXCL | O_WRONLY, 0600);
        if (fd < 0) return 3; /* another writer holds the same output */
        close(fd);
        for (int k = 0; k < 200; k++) fprintf(o.fp, "%d\n", id);
        nap(1e-3);
        unlink(marker);
        if (ofile_commit(&o, &e)) return 4;
    }
    return 0;
}

static int h5_writer(const char *path, double value)
{
    static double x[HN];
    for (int i = 0; i < HN; i++) x[i] = value;
    err_t e = {0};
    h5io_file f;
    h5io_prov p = {"test_ofile", "0123456789abcdef", NULL, 1, NULL};
    size_t d[1] = {HN};
    if (h5io_create(&f, path, "demo", 1, &p, &e)) return 2;
    if (h5io_write(&f, "/x", H5IO_F64, 1, d, x, "1", "a constant", &e)) {
        h5io_abort(&f);
        return 3;
    }
    return h5io_commit(&f, &e) ? 4 : 0;
}

int main(void)
{
    char dir[] = "/tmp/dustrim-test-ofile-XXXXXX";
    if (!mkdtemp(dir)) return 1;
    char out[256], marker[256], h5[256], buf[65536];
    snprintf(out, sizeof out, "%s/out.txt", dir);
    snprintf(marker, sizeof marker, "%s/inside", dir);
    snprintf(h5, sizeof h5, "%s/o.h5", dir);
    err_t e = {0};

    /* Commit: only the output is left, with the umask's permissions. */
    ofile_t o;
    mode_t um = umask(022);
    CHECK(ofile_open(&o, out, &e) == ERR_OK && o.fp && strstr(o.tmp, "out.txt.tmp-"),
          "open: a unique temporary %s", o.tmp);
    CHECK(access(out, F_OK) != 0, "nothing under the final name while writing");
    CHECK(dir_entries(dir) == 2, "while writing: the temporary and the lock file");
    fputs("hello\n", o.fp);
    CHECK(ofile_commit(&o, &e) == ERR_OK, "commit (%s)", e.msg);
    struct stat sb;
    CHECK(slurp(out, buf, sizeof buf) == 6 && strcmp(buf, "hello\n") == 0, "content in place");
    CHECK(stat(out, &sb) == 0 && (sb.st_mode & 0777) == 0644, "mode 0644 under umask 022 (%o)",
          (unsigned)(sb.st_mode & 0777));
    CHECK(dir_entries(dir) == 1, "after commit: the output alone");

    /* Abort keeps the old output and leaves nothing else. */
    CHECK(ofile_open(&o, out, &e) == ERR_OK, "reopen");
    fputs("half a new file", o.fp);
    ofile_abort(&o);
    ofile_abort(&o); /* twice is harmless */
    CHECK(slurp(out, buf, sizeof buf) == 6 && dir_entries(dir) == 1,
          "abort: the old output kept, no temporary, no lock");

    /* Two temporaries of one path are distinct files. */
    char t1[OFILE_PATH_MAX + 16];
    CHECK(ofile_open(&o, out, &e) == ERR_OK, "open again");
    snprintf(t1, sizeof t1, "%s", o.tmp);
    ofile_abort(&o);
    CHECK(ofile_open(&o, out, &e) == ERR_OK && strcmp(t1, o.tmp) != 0,
          "another open makes another temporary name (%s, %s)", t1, o.tmp);
    ofile_abort(&o);

    /* A killed writer's temporary (and only this output's) is removed by
     * the next writer of the output, which holds the lock. */
    char tstale[300], tother[300], tnear[300];
    snprintf(tstale, sizeof tstale, "%s/out.txt.tmp-Ab12Cd", dir);
    snprintf(tother, sizeof tother, "%s/other.txt.tmp-Ab12Cd", dir);
    snprintf(tnear, sizeof tnear, "%s/out.txt.tmp-Ab12Cde", dir);
    FILE *f1 = fopen(tstale, "w"), *f2 = fopen(tother, "w"), *f3 = fopen(tnear, "w");
    if (f1) fclose(f1);
    if (f2) fclose(f2);
    if (f3) fclose(f3);
    CHECK(ofile_open(&o, out, &e) == ERR_OK && access(tstale, F_OK) != 0,
          "a killed writer's temporary %s is removed by the next writer", tstale);
    CHECK(access(tother, F_OK) == 0 && access(tnear, F_OK) == 0,
          "another output's temporary and a longer name are kept");
    ofile_abort(&o);
    unlink(tother);
    unlink(tnear);
    CHECK(dir_entries(dir) == 1, "after the sweep: the output alone");

    /* A second writer waits for the first to commit, then writes its own. */
    CHECK(ofile_open(&o, out, &e) == ERR_OK, "parent takes the output");
    double t0 = now();
    pid_t pid = fork();
    if (pid == 0) {
        /* fork copied the parent's lock descriptor: drop the copy, or the
         * lock would outlive the parent's commit in this process. */
        close(o.lock_fd);
        err_t ce = {0};
        ofile_t c;
        if (ofile_open(&c, out, &ce)) _exit(2);
        /* The parent committed before we got the lock. */
        char b[64];
        int ok = slurp(out, b, sizeof b) > 0 && strcmp(b, "first\n") == 0;
        fputs("second\n", c.fp);
        _exit(ok && ofile_commit(&c, &ce) == ERR_OK ? 0 : 3);
    }
    nap(0.3);
    fputs("first\n", o.fp);
    int child_done = waitpid(pid, NULL, WNOHANG) == pid;
    CHECK(!child_done, "the second writer is still waiting while the first holds the output");
    CHECK(ofile_commit(&o, &e) == ERR_OK, "first commits");
    int ws = 0;
    waitpid(pid, &ws, 0);
    CHECK(WIFEXITED(ws) && WEXITSTATUS(ws) == 0 && now() - t0 >= 0.25,
          "the second writer got the output only after the first's commit (%.2f s, exit %d)",
          now() - t0, WIFEXITED(ws) ? WEXITSTATUS(ws) : -1);
    CHECK(slurp(out, buf, sizeof buf) > 0 && strcmp(buf, "second\n") == 0 &&
              dir_entries(dir) == 1, "then the second's file is in place, nothing else left");

    /* Many writers, many rounds: never two inside one output at once. */
    pid_t kids[WRITERS];
    for (int k = 0; k < WRITERS; k++) {
        kids[k] = fork();
        if (kids[k] == 0) _exit(writer(out, marker, k + 1));
    }
    int bad = 0;
    for (int k = 0; k < WRITERS; k++) {
        waitpid(kids[k], &ws, 0);
        bad += !WIFEXITED(ws) || WEXITSTATUS(ws) != 0;
    }
    CHECK(bad == 0, "%d writers x %d rounds: mutual exclusion held, every commit ok (%d bad)",
          WRITERS, ROUNDS, bad);
    int len = slurp(out, buf, sizeof buf), whole = len > 0;
    for (int i = 0; whole && i < len; i += 2) whole = buf[i] == buf[0] && buf[i + 1] == '\n';
    CHECK(whole && len == 400 && dir_entries(dir) == 1,
          "the output is one writer's whole file (%d bytes), nothing else left", len);

    /* Two concurrent HDF5 writers of one output. */
    pid_t a = fork();
    if (a == 0) _exit(h5_writer(h5, 1.0));
    pid_t b = fork();
    if (b == 0) _exit(h5_writer(h5, 2.0));
    int wa = 0, wb = 0;
    waitpid(a, &wa, 0);
    waitpid(b, &wb, 0);
    CHECK(WIFEXITED(wa) && WEXITSTATUS(wa) == 0 && WIFEXITED(wb) && WEXITSTATUS(wb) == 0,
          "two concurrent HDF5 writers both succeed");
    h5io_file f;
    double *x = NULL;
    size_t dims[1] = {0};
    int st = h5io_open(&f, h5, "demo", 1, &e);
    if (st == ERR_OK) st = h5io_read(&f, "/x", H5IO_F64, 1, dims, (void **)&x, "1", &e);
    if (st == ERR_OK) h5io_close(&f);
    int same = st == ERR_OK && dims[0] == HN && (x[0] == 1.0 || x[0] == 2.0);
    for (size_t i = 0; same && i < HN; i++) same = x[i] == x[0];
    CHECK(same, "the file holds one writer's data, whole (no zeros, no mix): %s",
          st ? e.msg : "read ok");
    free(x);
    CHECK(dir_entries(dir) == 2, "no temporaries or locks left (%d entries)", dir_entries(dir));

    /* A stale lock file (its writer was killed) does not block. */
    char stale[256];
    snprintf(stale, sizeof stale, "%s/.out.txt.lock", dir);
    FILE *sf = fopen(stale, "w");
    if (sf) fclose(sf);
    CHECK(ofile_open(&o, out, &e) == ERR_OK && ofile_commit(&o, &e) == ERR_OK &&
              access(stale, F_OK) != 0, "a stale lock file is taken over and removed");

    /* Errors name the path. */
    err_clear(&e);
    CHECK(ofile_open(&o, dir, &e) == ERR_INPUT && strstr(e.msg, dir) && strstr(e.msg, "folder"),
          "an output naming a folder: %s", e.msg);
    err_clear(&e);
    CHECK(ofile_open(&o, "/nonexistent-dir/x.txt", &e) == ERR_INPUT &&
              strstr(e.msg, "/nonexistent-dir/x.txt") && strstr(e.msg, "does the folder exist"),
          "a missing folder: %s", e.msg);
    umask(um);
    unlink(out);
    unlink(h5);
    rmdir(dir);
    CHECK_DONE();
}
