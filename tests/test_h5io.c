/* HDF5 layer: round trip, provenance, atomic writes, byte-identical output,
 * and every reader error path (missing, foreign, truncated, wrong schema). */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "h5io.h"

#define N 5000

static int write_file(const char *path)
{
    err_t e = {0};
    h5io_file f;
    h5io_prov p = {"test_h5io", "0123456789abcdef", "[a]\nb = 1\n", 42, "none"};
    if (h5io_create(&f, path, "demo", 3, &p, &e)) return 1;
    static double x[N];
    int64_t id[4] = {1, 2, 3, 4};
    for (int i = 0; i < N; i++) x[i] = 1e-6 * i;
    size_t d1[1] = {N}, d2[2] = {2, 2};
    int st = h5io_group(&f, "/grains", "all grains of all piles", &e) ||
             h5io_write(&f, "/grains/radius", H5IO_F64, 1, d1, x, "m", "grain radius", &e) ||
             h5io_write(&f, "/grains/id", H5IO_I64, 2, d2, id, "1", "ids", &e) ||
             h5io_attr_f64(&f, "/grains", "porosity", 0.9, &e);
    if (st) {
        h5io_abort(&f);
        return 1;
    }
    return h5io_commit(&f, &e);
}

/* Entries of a folder, . and .. not counted. */
static int dir_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    for (struct dirent *de; d && (de = readdir(d)) != NULL;)
        n += strcmp(de->d_name, ".") != 0 && strcmp(de->d_name, "..") != 0;
    if (d) closedir(d);
    return n;
}

static int files_equal(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int eq = fa && fb;
    while (eq) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb) eq = 0;
        if (ca == EOF) break;
    }
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return eq;
}

int main(void)
{
    char dir[] = "/tmp/dustrim-test-h5-XXXXXX";
    mkdtemp(dir);
    char a[256], b[256];
    snprintf(a, sizeof a, "%s/a.h5", dir);
    snprintf(b, sizeof b, "%s/b.h5", dir);
    setenv("DUSTRIM_GIT", "v-a", 1);
    CHECK(write_file(a) == 0, "write a file");
    CHECK(dir_entries(dir) == 1, "no temporary or lock file left after commit");
    setenv("DUSTRIM_GIT", "v-test", 1);
    CHECK(write_file(b) == 0, "write it again");
    CHECK(!files_equal(a, b), "a different git description shows in the bytes");
    setenv("DUSTRIM_GIT", "v-a", 1);
    CHECK(write_file(b) == 0 && files_equal(a, b), "same inputs give byte-identical files");

    err_t e = {0};
    h5io_file f;
    CHECK(h5io_open(&f, a, "demo", 3, &e) == ERR_OK, "open with the right schema (%s)", e.msg);
    size_t dims[3];
    double *r = NULL;
    CHECK(h5io_read(&f, "/grains/radius", H5IO_F64, 1, dims, (void **)&r, "m", &e) == ERR_OK &&
              dims[0] == N && r[N - 1] == 1e-6 * (N - 1),
          "dataset round-trips through compression");
    free(r);
    int64_t *id = NULL;
    CHECK(h5io_read(&f, "/grains/id", H5IO_I64, 2, dims, (void **)&id, "1", &e) == ERR_OK &&
              dims[0] == 2 && dims[1] == 2 && id[3] == 4,
          "2-d integer dataset");
    free(id);
    char buf[256];
    double por;
    CHECK(h5io_get_attr_str(&f, "/", "program", buf, sizeof buf, &e) == ERR_OK &&
              !strcmp(buf, "test_h5io"),
          "program attribute");
    CHECK(h5io_get_attr_str(&f, "/", "seed", buf, sizeof buf, &e) == ERR_OK && !strcmp(buf, "42"),
          "seed attribute");
    CHECK(h5io_get_attr_str(&f, "/", "config_hash", buf, sizeof buf, &e) == ERR_OK &&
              strlen(buf) == 16,
          "config hash attribute");
    CHECK(h5io_get_attr_str(&f, "/", "hdf5_version", buf, sizeof buf, &e) == ERR_OK &&
              buf[0] == '1',
          "hdf5 version attribute");
    CHECK(h5io_get_attr_str(&f, "/grains", "description", buf, sizeof buf, &e) == ERR_OK,
          "group description");
    CHECK(h5io_get_attr_str(&f, "/grains/radius", "units", buf, sizeof buf, &e) == ERR_OK &&
              !strcmp(buf, "m"),
          "dataset units");
    CHECK(h5io_get_attr_f64(&f, "/grains", "porosity", &por, &e) == ERR_OK && por == 0.9,
          "numeric attribute");
    err_clear(&e);
    CHECK(h5io_read(&f, "/grains/radius", H5IO_F64, 1, dims, (void **)&r, "um", &e) == ERR_INPUT &&
              strstr(e.msg, "units 'm', expected 'um'"),
          "units mismatch: %s", e.msg);
    err_clear(&e);
    CHECK(h5io_read(&f, "/grains/nothing", H5IO_F64, 1, dims, (void **)&r, NULL, &e) == ERR_INPUT &&
              strstr(e.msg, "missing dataset /grains/nothing"),
          "missing dataset: %s", e.msg);
    err_clear(&e);
    CHECK(h5io_read(&f, "/nogroup/x", H5IO_F64, 1, dims, (void **)&r, NULL, &e) == ERR_INPUT,
          "missing group: %s", e.msg);
    err_clear(&e);
    CHECK(h5io_read(&f, "/grains/radius", H5IO_F64, 2, dims, (void **)&r, NULL, &e) == ERR_INPUT &&
              strstr(e.msg, "rank 1, expected 2"),
          "wrong rank: %s", e.msg);
    h5io_close(&f);

    err_clear(&e);
    CHECK(h5io_open(&f, a, "piles", 3, &e) == ERR_INPUT && strstr(e.msg, "holds a 'demo' file"),
          "foreign schema: %s", e.msg);
    err_clear(&e);
    CHECK(h5io_open(&f, a, "demo", 4, &e) == ERR_INPUT && strstr(e.msg, "version 3"),
          "schema version: %s", e.msg);
    err_clear(&e);
    CHECK(h5io_open(&f, "/nonexistent.h5", "demo", 3, &e) == ERR_INPUT &&
              strstr(e.msg, "cannot read"),
          "missing file: %s", e.msg);
    char txt[300];
    snprintf(txt, sizeof txt, "%s/text.h5", dir);
    FILE *t = fopen(txt, "w");
    fputs("not hdf5 at all\n", t);
    fclose(t);
    err_clear(&e);
    CHECK(h5io_open(&f, txt, "demo", 3, &e) == ERR_INPUT && strstr(e.msg, "not an HDF5 file"),
          "text file: %s", e.msg);
    /* Truncate a copy to half its size. */
    char cut[300];
    snprintf(cut, sizeof cut, "%s/cut.h5", dir);
    FILE *in = fopen(a, "rb"), *out = fopen(cut, "wb");
    fseek(in, 0, SEEK_END);
    long sz = ftell(in);
    rewind(in);
    for (long i = 0; i < sz / 2; i++) fputc(fgetc(in), out);
    fclose(in);
    fclose(out);
    err_clear(&e);
    int st = h5io_open(&f, cut, "demo", 3, &e);
    if (st == ERR_OK) {
        st = h5io_read(&f, "/grains/radius", H5IO_F64, 1, dims, (void **)&r, "m", &e);
        h5io_close(&f);
    }
    CHECK(st == ERR_INPUT, "truncated file is refused: %s", e.msg);

    /* Abort leaves nothing behind. */
    int nbefore = dir_entries(dir);
    char c[300];
    snprintf(c, sizeof c, "%s/aborted.h5", dir);
    h5io_prov p = {"test_h5io", "0", NULL, 0, NULL};
    err_clear(&e);
    h5io_create(&f, c, "demo", 1, &p, &e);
    h5io_abort(&f);
    CHECK(access(c, F_OK) != 0 && dir_entries(dir) == nbefore,
          "abort leaves neither the file nor a temporary nor a lock");
    err_clear(&e);
    CHECK(h5io_create(&f, "/nonexistent-dir/x.h5", "demo", 1, &p, &e) == ERR_INPUT &&
              strstr(e.msg, "/nonexistent-dir/x.h5") && strstr(e.msg, "does the folder exist"),
          "create in a missing folder: %s", e.msg);
    CHECK_DONE();
}
