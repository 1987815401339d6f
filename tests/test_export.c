/* Export round trip: a hand-made collision file, exported, read back from
 * the XDMF's dataset references and from the LAMMPS dump, compared. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "export.h"
#include "h5io.h"
#include "snap.h"

#define UM 1e-6
#define RCH (500 * UM)
#define N 4

static void write_collision(const char *path)
{
    err_t e = {0};
    h5io_file f;
    h5io_prov prov = {"test_export", "0123456789abcdef", NULL, 1, NULL};
    h5io_create(&f, path, SNAP_SCHEMA, SNAP_SCHEMA_VERSION, &prov, &e);
    double r[N] = {1 * UM, 1 * UM, 2 * UM, 1.5 * UM};
    int64_t o[N] = {0, 0, 0, 1};
    /* 0 rests on the surface, 1 on 0, 2 on the surface far off, 3 the projectile */
    double p0[3 * N] = {0, 0, 1 * UM, 0, 0, 3 * UM, 30 * UM, 0, 0, 0, 0, 40 * UM};
    p0[8] = -RCH + sqrt(pow(RCH + 2 * UM, 2) - pow(30 * UM, 2));
    double pm[3 * N], vm[3 * N];
    memcpy(pm, p0, sizeof pm);
    pm[8] += 9 * UM;                  /* 2 jumps up: lost */
    pm[5] += 0.5 * UM;                /* 1 lifts 0.5 um off 0 (> 2 % of 2 um): lost */
    pm[9] = 0, pm[10] = 0, pm[11] = 5.5 * UM; /* 3 touches 1 only (2 um apart < 2.5 um) */
    for (int i = 0; i < 3 * N; i++) vm[i] = 0.1 * i - 0.3;
    size_t d1[1] = {N}, d3[2] = {N, 3};
    h5io_group(&f, "/grains", "g", &e);
    double m[N];
    for (int i = 0; i < N; i++) m[i] = 1000.0 * 4.0 / 3.0 * M_PI * r[i] * r[i] * r[i];
    h5io_write(&f, "/grains/radius", H5IO_F64, 1, d1, r, "m", "r", &e);
    h5io_write(&f, "/grains/mass", H5IO_F64, 1, d1, m, "kg", "m", &e);
    h5io_write(&f, "/grains/origin", H5IO_I64, 1, d1, o, "1", "o", &e);
    h5io_write(&f, "/grains/initial_position", H5IO_F64, 2, d3, p0, "m", "p", &e);
    h5io_group(&f, "/frames", "f", &e);
    h5io_group(&f, "/frames/mid", "f", &e);
    h5io_write(&f, "/frames/mid/position", H5IO_F64, 2, d3, pm, "m", "p", &e);
    h5io_write(&f, "/frames/mid/velocity", H5IO_F64, 2, d3, vm, "m/s", "v", &e);
    h5io_attr_f64(&f, "/frames/mid", "time", 1.5e-6, &e);
    h5io_attr_f64(&f, "/", "chondrule_radius", RCH, &e);
    h5io_attr_f64(&f, "/", "pile_radius", 50 * UM, &e);
    /* what the outcome analysis reads besides (src/analysis/outcome.h); no /frames/first_contact:
     * the reference is the initial state */
    h5io_group(&f, "/final", "f", &e);
    h5io_write(&f, "/final/position", H5IO_F64, 2, d3, pm, "m", "p", &e);
    h5io_write(&f, "/final/velocity", H5IO_F64, 2, d3, vm, "m/s", "v", &e);
    h5io_attr_f64(&f, "/", "first_contact_x", 0, &e);
    h5io_attr_f64(&f, "/", "first_contact_y", 0, &e);
    h5io_attr_f64(&f, "/", "first_contact_z", 4 * UM, &e);
    h5io_commit(&f, &e);
    if (e.code) printf("# writing the fixture failed: %s\n", e.msg);
}

/* The "file:dataset" text of the DataItem that follows marker in xml. */
static int item_ref(const char *xml, const char *marker, char *file, char *dset)
{
    const char *m = strstr(xml, marker);
    if (!m) return 0;
    const char *a = strstr(m, "Format=\"HDF\">");
    if (!a) return 0;
    a += strlen("Format=\"HDF\">");
    const char *b = strchr(a, '<'), *c = memchr(a, ':', (size_t)(b - a));
    if (!b || !c) return 0;
    memcpy(file, a, (size_t)(c - a));
    file[c - a] = '\0';
    memcpy(dset, c + 1, (size_t)(b - c - 1));
    dset[b - c - 1] = '\0';
    return 1;
}

int main(void)
{
    char dir[] = "/tmp/dustrim-test-export-XXXXXX";
    if (!mkdtemp(dir)) return 1;
    char src[256], stem[256], path[512];
    snprintf(src, sizeof src, "%s/collision.h5", dir);
    snprintf(stem, sizeof stem, "%s/mid", dir);
    write_collision(src);
    err_t e = {0};
    snap_t s;
    int st = snap_open(&s, src, &e);
    CHECK(st == ERR_OK && s.n == N && s.n_pile == 3, "collision fixture opens (%s)", e.msg);
    CHECK(s.nframes == 3 && !strcmp(s.frames[0].name, "initial") && !strcmp(s.frames[1].name, "mid") &&
              !strcmp(s.frames[2].name, "final"),
          "frames listed: initial, mid, final");
    outcome_params op;
    outcome_defaults(&op);
    h5io_prov prov = {"test_export", "0123456789abcdef", NULL, 1, src};
    st = export_frame(&s, 1, &op, stem, &prov, &e);
    CHECK(st == ERR_OK, "export the mid frame (%s)", e.msg);
    double *pos, *vel;
    snap_read(&s, 1, &pos, &vel, &e);

    /* XDMF: follow every reference into the HDF5 file it names */
    snprintf(path, sizeof path, "%s.xdmf", stem);
    FILE *fx = fopen(path, "r");
    char xml[8192] = "";
    size_t nx = fx ? fread(xml, 1, sizeof xml - 1, fx) : 0;
    xml[nx] = '\0';
    if (fx) fclose(fx);
    CHECK(strstr(xml, "TopologyType=\"Polyvertex\" NumberOfElements=\"4\"") != NULL,
          "XDMF: a 4-point Polyvertex grid");
    /* one frame: no <Time> (meshio refuses it outside a temporal collection,
     * issue 15); the time is in the .h5 and the dump */
    CHECK(strstr(xml, "<Time") == NULL, "XDMF of one frame: a plain grid, no Time element");
    CHECK(strstr(xml, "<DataItem Dimensions=\"4 1\" NumberType=\"Int\" Precision=\"8\" "
                      "Format=\"HDF\">mid.h5:/grains/vertex</DataItem>") != NULL,
          "XDMF: the Polyvertex topology has its connectivity (meshio needs it)");
    char file[256], dset[256];
    int ok = item_ref(xml, "<Geometry GeometryType=\"XYZ\">", file, dset);
    CHECK(ok && !strcmp(file, "mid.h5") && !strcmp(dset, "/grains/position"),
          "XDMF geometry references mid.h5:/grains/position (relative)");
    h5io_file f;
    snprintf(path, sizeof path, "%s/%s", dir, file);
    st = h5io_open(&f, path, EXPORT_SCHEMA, EXPORT_SCHEMA_VERSION, &e);
    CHECK(st == ERR_OK, "the referenced file opens as %s (%s)", EXPORT_SCHEMA, e.msg);
    size_t d[3];
    double *xp = NULL, *xv = NULL, *xr = NULL;
    int32_t *xf = NULL;
    h5io_read(&f, dset, H5IO_F64, 2, d, (void **)&xp, "m", &e);
    CHECK(xp && d[0] == N && d[1] == 3 && !memcmp(xp, pos, sizeof(double) * 3 * N),
          "positions read back exactly");
    ok = item_ref(xml, "Name=\"velocity\" AttributeType=\"Vector\"", file, dset);
    h5io_read(&f, dset, H5IO_F64, 2, d, (void **)&xv, "m/s", &e);
    CHECK(ok && xv && !memcmp(xv, vel, sizeof(double) * 3 * N), "velocities read back exactly");
    ok = item_ref(xml, "Name=\"radius\"", file, dset);
    h5io_read(&f, dset, H5IO_F64, 1, d, (void **)&xr, "m", &e);
    CHECK(ok && xr && !memcmp(xr, s.radius, sizeof(double) * N), "radii read back exactly");
    ok = item_ref(xml, "Name=\"fate\"", file, dset);
    h5io_read(&f, dset, H5IO_I32, 1, d, (void **)&xf, "1", &e);
    CHECK(ok && xf && xf[0] == OUTCOME_UNDISTURBED && xf[1] == OUTCOME_LOST && xf[2] == OUTCOME_LOST,
          "fates: resting grain undisturbed; 0.5 um lift and 9 um jump lost (%d %d %d %d)",
          xf ? xf[0] : -1, xf ? xf[1] : -1, xf ? xf[2] : -1, xf ? xf[3] : -1);
    CHECK(xf && xf[3] == OUTCOME_LOST, "projectile monomer resting on a lost grain is lost too");
    char frame[64] = "";
    h5io_get_attr_str(&f, "/", "frame", frame, sizeof frame, &e);
    CHECK(!strcmp(frame, "mid"), "export file names its frame");
    h5io_close(&f);

    /* LAMMPS dump */
    snprintf(path, sizeof path, "%s.dump", stem);
    FILE *fd = fopen(path, "r");
    char line[512];
    int step = -1, natoms = -1;
    double box[6];
    ok = fd != NULL;
    double dtime = -1;
    ok = ok && fgets(line, sizeof line, fd) && !strcmp(line, "ITEM: TIME\n");
    ok = ok && fscanf(fd, "%lf\n", &dtime) == 1 && fabs(dtime - 1.5e-6) < 1e-18;
    ok = ok && fgets(line, sizeof line, fd) && !strcmp(line, "ITEM: TIMESTEP\n");
    ok = ok && fscanf(fd, "%d\n", &step) == 1;
    ok = ok && fgets(line, sizeof line, fd) && !strcmp(line, "ITEM: NUMBER OF ATOMS\n");
    ok = ok && fscanf(fd, "%d\n", &natoms) == 1;
    ok = ok && fgets(line, sizeof line, fd) && !strcmp(line, "ITEM: BOX BOUNDS ff ff ff\n");
    for (int c = 0; ok && c < 3; c++) ok = fscanf(fd, "%lf %lf\n", &box[2 * c], &box[2 * c + 1]) == 2;
    ok = ok && fgets(line, sizeof line, fd) &&
         !strcmp(line, "ITEM: ATOMS id type x y z radius vx vy vz fate contacts\n");
    CHECK(ok && step == 1 && natoms == N,
          "dump header (ITEM: TIME %g s, timestep %d = frame order, %d atoms)", dtime, step, natoms);
    CHECK(ok && fabs(box[0] - (-1.5 * UM)) < 1e-18 && fabs(box[1] - 32 * UM) < 1e-18,
          "box bounds: x from -1.5 um to 32 um (grains' extent)");
    int exact = ok;
    for (int i = 0; exact && i < N; i++) {
        int id, type, fate, nc;
        double v[7];
        exact = fscanf(fd, "%d %d %lf %lf %lf %lf %lf %lf %lf %d %d\n", &id, &type, &v[0], &v[1],
                       &v[2], &v[3], &v[4], &v[5], &v[6], &fate, &nc) == 11;
        exact = exact && id == i + 1 && type == (int)s.origin[i] + 1 && fate == xf[i] && nc >= 0;
        for (int k = 0; k < 3; k++) exact = exact && v[k] == pos[3 * i + k] && v[4 + k] == vel[3 * i + k];
        exact = exact && v[3] == s.radius[i];
    }
    CHECK(exact, "dump rows: id, type, position, radius, velocity, fate and contacts read back exactly");
    if (fd) fclose(fd);

    /* initial frame: zero velocities; no leftovers */
    snprintf(stem, sizeof stem, "%s/initial", dir);
    st = export_frame(&s, 0, &op, stem, &prov, &e);
    snprintf(path, sizeof path, "%s.h5", stem);
    h5io_open(&f, path, EXPORT_SCHEMA, EXPORT_SCHEMA_VERSION, &e);
    double *iv = NULL;
    int32_t *ifa = NULL;
    h5io_read(&f, "/grains/velocity", H5IO_F64, 2, d, (void **)&iv, "m/s", &e);
    h5io_read(&f, "/grains/fate", H5IO_I32, 1, d, (void **)&ifa, "1", &e);
    CHECK(st == ERR_OK && iv && iv[0] == 0 && iv[11] == 0, "initial frame exports zero velocities");
    CHECK(ifa && ifa[0] == 0 && ifa[1] == 0 && ifa[2] == 0 && ifa[3] == OUTCOME_LOST,
          "initial frame: pile attached, the projectile in flight counts as lost");
    h5io_close(&f);
    snprintf(path, sizeof path, "%s.dump.tmp", stem);
    CHECK(access(path, F_OK) != 0, "no .tmp file left behind");
    free(pos);
    free(vel);
    free(xp);
    free(xv);
    free(xr);
    free(xf);
    free(iv);
    free(ifa);
    snap_close(&s);
    /* export_contacts against every pair: a polydisperse random cluster on
     * the chondrule (radius 1e-4 m, top at the origin), contact_tol 0.05 */
    {
        enum { M = 400 };
        double rr[M], pp[3 * M], rch = 1e-4, ctol = 0.05;
        int32_t got[M], want[M];
        unsigned long x = 12345;
        for (int i = 0; i < M; i++) {
            double u[4];
            for (int k = 0; k < 4; k++) {
                x = x * 6364136223846793005UL + 1442695040888963407UL;
                u[k] = (double)(x >> 11) / 9007199254740992.0;
            }
            rr[i] = 1e-7 * (0.5 + 2 * u[3]);
            pp[3 * i] = 3e-6 * (u[0] - 0.5);
            pp[3 * i + 1] = 3e-6 * (u[1] - 0.5);
            pp[3 * i + 2] = 1.5e-6 * u[2];
        }
        for (int i = 0; i < M; i++) {
            double h = sqrt(pp[3 * i] * pp[3 * i] + pp[3 * i + 1] * pp[3 * i + 1] +
                            (pp[3 * i + 2] + rch) * (pp[3 * i + 2] + rch)) - rch;
            want[i] = h <= rr[i] * (1 + ctol);
            for (int j = 0; j < M; j++) {
                if (j == i) continue;
                double dx = pp[3 * i] - pp[3 * j], dy = pp[3 * i + 1] - pp[3 * j + 1],
                       dz = pp[3 * i + 2] - pp[3 * j + 2], reach = (rr[i] + rr[j]) * (1 + ctol);
                want[i] += dx * dx + dy * dy + dz * dz < reach * reach;
            }
        }
        st = export_contacts(ctol, rch, M, rr, pp, got, &e);
        int same = st == ERR_OK, total = 0;
        for (int i = 0; i < M; i++) same &= got[i] == want[i], total += want[i];
        CHECK(same && total > M, "export_contacts: every grain's count equals the all-pairs count "
                                 "(%d contacts of %d grains)", total, M);
        CHECK(export_contacts(ctol, rch, 0, rr, pp, got, &e) == ERR_OK, "no grains: no contacts");
    }
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    if (system(cmd) != 0) printf("# could not remove %s\n", dir);
    CHECK_DONE();
}
