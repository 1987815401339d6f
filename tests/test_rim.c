/* Rim measures against closed forms: the 95 % thickness of one grain, the
 * porosity of a known sphere in the exact region volume, masks, and the
 * round-trip of the pile library file. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "piles.h"
#include "rim.h"

/* Exact volume between the chondrule surface and the shell at thickness T,
 * inside the cylinder of radius a: integral of 2 pi rho (z_top - z_surface). */
static double region_volume(double R, double T, double a)
{
    double S = R + T;
    return 2 * M_PI / 3 *
           ((S * S * S - pow(S * S - a * a, 1.5)) - (R * R * R - pow(R * R - a * a, 1.5)));
}

int main(void)
{
    rim_geom g = {500e-6, 50e-6, 0.95, 0.5, 1L << 17};
    err_t e = {0};
    rim_state s;
    /* One grain of radius r resting on the surface on the axis. */
    double r = 2e-6, p1[3] = {0, 0, r}, m1 = 1.0;
    CHECK(rim_measure(&g, p1, &r, &m1, NULL, 1, &s, &e) == ERR_OK, "measure one grain");
    /* t^2 (3 - 2t) = 0.95 -> t = 0.86465...; thickness = 2 r t. */
    double t = 0.5;
    for (int i = 0; i < 100; i++) t -= (t * t * (3 - 2 * t) - 0.95) / (6 * t * (1 - t));
    CHECK_CLOSE(s.thickness, 2 * r * t, 1e-9, 0, "95 % thickness of one grain = 2 r t");
    CHECK(s.count == 1 && s.mass == 1.0, "mass and count");
    /* A grain without a radius is refused, naming its height: the height was
     * read after its buffer was freed (issue 16, ASan under make check-unit
     * SANITIZE=1: use after free at rim.c). */
    {
        double p2[6] = {0, 0, r, 0, 0, 7e-6}, r2[2] = {r, 0}, m2[2] = {1, 1};
        char want_msg[128];
        snprintf(want_msg, sizeof want_msg, "rim: grain 1 has radius 0 and height %g",
                 rim_height(&g, p2 + 3));
        err_clear(&e);
        CHECK(rim_measure(&g, p2, r2, m2, NULL, 2, &s, &e) == ERR_RUNTIME &&
                  strcmp(e.msg, want_msg) == 0, "a grain of radius 0: '%s' (want '%s')", e.msg,
              want_msg);
        err_clear(&e);
    }

    /* Porosity of the region with one sphere fully inside it. */
    double T = 20e-6, rb = 6e-6, pb[3] = {3e-6, -2e-6, 9e-6}, por;
    CHECK(rim_porosity_at(&g, pb, &rb, NULL, 1, T, &por, &e) == ERR_OK, "porosity call");
    double want = 1 - (4.0 / 3.0) * M_PI * rb * rb * rb / region_volume(500e-6, T, 25e-6);
    CHECK_CLOSE(por, want, 0, 1e-3, "porosity of one known sphere (Sobol error < 1e-3)");

    /* Many small spheres on a lattice: solid volume known exactly. */
    enum { NL = 8 };
    double pos[NL * NL * NL * 3], rad[NL * NL * NL], mass[NL * NL * NL];
    size_t n = 0;
    double rl = 0.9e-6, step = 2.4e-6;
    for (int i = 0; i < NL; i++)
        for (int j = 0; j < NL; j++)
            for (int k = 0; k < NL; k++) {
                pos[3 * n] = (i - NL / 2 + 0.5) * step;
                pos[3 * n + 1] = (j - NL / 2 + 0.5) * step;
                pos[3 * n + 2] = 1.5e-6 + k * step;
                rad[n] = rl;
                mass[n] = 1;
                n++;
            }
    CHECK(rim_porosity_at(&g, pos, rad, NULL, n, T, &por, &e) == ERR_OK, "lattice porosity");
    want = 1 - n * (4.0 / 3.0) * M_PI * rl * rl * rl / region_volume(500e-6, T, 25e-6);
    CHECK_CLOSE(por, want, 0, 1e-3, "porosity of a lattice of 512 spheres");

    /* A mask removes grains from both measures. */
    unsigned char keep[NL * NL * NL];
    memset(keep, 1, sizeof keep);
    for (size_t i = 0; i < n; i++) keep[i] = (i % NL) < NL / 2; /* lower half in z */
    CHECK(rim_measure(&g, pos, rad, mass, keep, n, &s, &e) == ERR_OK && s.count == n / 2 &&
              s.mass == (double)(n / 2),
          "mask counts only kept grains");
    rim_state full;
    rim_measure(&g, pos, rad, mass, NULL, n, &full, &e);
    CHECK(full.thickness > s.thickness, "upper half removed lowers the thickness (%g < %g)", s.thickness, full.thickness);

    /* Empty rim. */
    CHECK(rim_measure(&g, pos, rad, mass, keep, 0, &s, &e) == ERR_OK && s.thickness == 0 &&
              s.porosity == 1,
          "empty rim: thickness 0, porosity 1");
    double bad = -1;
    err_clear(&e);
    CHECK(rim_measure(&g, p1, &bad, &m1, NULL, 1, &s, &e) == ERR_RUNTIME, "negative radius refused");

    /* The pile library round-trips through its file. */
    piles_t lib, back;
    piles_init(&lib);
    lib.chondrule_radius = 500e-6;
    lib.pile_radius = 50e-6;
    lib.density = 1000;
    strcpy(lib.method_codes, "0 bpd");
    err_clear(&e);
    CHECK(piles_append(&lib, pos, rad, mass, n, 0, 11, 0.8, T, 1.0, &e) == ERR_OK &&
              piles_append(&lib, p1, &r, &m1, 1, 0, 12, 0.9, 1e-6, 2.0, &e) == ERR_OK,
          "append two piles");
    char path[] = "/tmp/dustrim-test-rim-XXXXXX";
    close(mkstemp(path));
    h5io_prov prov = {"test_rim", "0000000000000000", NULL, 1, NULL};
    CHECK(piles_write(&lib, path, &prov, &e) == ERR_OK, "write piles (%s)", e.msg);
    CHECK(piles_read(&back, path, &e) == ERR_OK, "read piles (%s)", e.msg);
    CHECK(back.npiles == 2 && back.ngrains == n + 1 && back.count[1] == 1 &&
              back.offset[1] == (int64_t)n && back.pos[3 * n + 2] == r && back.seed[1] == 12 &&
              back.thickness[0] == T && back.pile[n] == 1,
          "piles round-trip");
    piles_free(&lib);
    piles_free(&back);
    unlink(path);
    CHECK_DONE();
}
