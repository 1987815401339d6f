/* valid: the value checks every reader applies (issue 16).  Shapes, finite
 * values, ranges and overlaps give one-line errors naming the file, the
 * dataset and the row; the grid overlap search agrees with brute force on
 * random polydisperse sets; touching spheres pass. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "valid.h"

/* Brute force: the first overlapping pair (i < j), or 0 when none. */
static int brute(const double *pos, const double *r, size_t n, double tol)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) {
            double d2 = 0;
            for (int a = 0; a < 3; a++) d2 += pow(pos[3 * i + a] - pos[3 * j + a], 2);
            double lim = (r[i] + r[j]) * (1 - tol);
            if (d2 < lim * lim) return 1;
        }
    return 0;
}

int main(void)
{
    err_t e = {0};
    size_t d2[2] = {10, 2}, d1[1] = {9};
    CHECK(valid_shape("f.h5", "/grains/position", 2, d2, 10, 3, &e) == ERR_INPUT &&
              strstr(e.msg, "f.h5: /grains/position has shape (10, 2), expected (10, 3)"),
          "an (n, 2) positions array: %s", e.msg);
    err_clear(&e);
    CHECK(valid_shape("f.h5", "/grains/radius", 1, d1, 10, 3, &e) == ERR_INPUT &&
              strstr(e.msg, "has 9 rows, expected 10"), "too few rows: %s", e.msg);
    err_clear(&e);
    double x[6] = {1, 2, 3, 4, NAN, 6};
    CHECK(valid_reals("f.h5", "/grains/position", x, 2, 3, -INFINITY, 0, INFINITY, &e) ==
                  ERR_INPUT && strstr(e.msg, "/grains/position row 1 column 1: nan is not a finite"),
          "NaN named by row and column: %s", e.msg);
    err_clear(&e);
    double m[3] = {1e-15, 0, 2e-15};
    CHECK(valid_reals("f.h5", "/grains/mass", m, 3, 1, 0, 1, INFINITY, &e) == ERR_INPUT &&
              strstr(e.msg, "/grains/mass row 1: 0 must be > 0"), "zero mass: %s", e.msg);
    err_clear(&e);
    double por[2] = {0.5, 1.2};
    CHECK(valid_reals("f.h5", "/piles/porosity", por, 2, 1, 0, 0, 1, &e) == ERR_INPUT &&
              strstr(e.msg, "row 1: 1.2 is outside [0, 1]"), "porosity above 1: %s", e.msg);
    err_clear(&e);
    double inf[1] = {INFINITY};
    CHECK(valid_reals("f.h5", "/x", inf, 1, 1, 0, 0, 1, &e) == ERR_INPUT, "infinity refused");
    err_clear(&e);
    CHECK(valid_reals("f.h5", "/piles/porosity", por, 1, 1, 0, 0, 1, &e) == ERR_OK,
          "a value in range passes");
    int64_t k[3] = {0, 3, 4};
    CHECK(valid_ints("f.h5", "/projectiles/kind", k, 3, 0, 3, &e) == ERR_INPUT &&
              strstr(e.msg, "/projectiles/kind row 2: 4 is outside [0, 3]"), "kind 4: %s", e.msg);
    err_clear(&e);
    CHECK(valid_positive("f.h5", "pile_radius", -1, &e) == ERR_INPUT &&
              strstr(e.msg, "attribute pile_radius"), "a negative attribute: %s", e.msg);
    err_clear(&e);
    CHECK(valid_positive("f.h5", "density", NAN, &e) == ERR_INPUT, "a NaN attribute");
    err_clear(&e);

    /* Touching spheres pass; a 1e-6 overlap is caught and named. */
    double pos[9] = {0, 0, 0, 2e-6, 0, 0, 5e-6, 0, 0}, r[3] = {1e-6, 1e-6, 1e-6};
    CHECK(valid_no_overlap("f.h5", "/grains/position", "pile 0", pos, r, 3, 0, 1e-9, &e) == ERR_OK,
          "touching spheres pass");
    pos[3] = 2e-6 * (1 - 1e-6);
    CHECK(valid_no_overlap("f.h5", "/grains/position", "pile 4", pos, r, 3, 100, 1e-9, &e) ==
                  ERR_INPUT && strstr(e.msg, "/grains/position rows 100 and 101 (pile 4): grains overlap"),
          "an overlap by 1e-6 of the radii's sum: %s", e.msg);
    err_clear(&e);

    /* Random polydisperse sets: the grid search finds an overlap exactly
     * when brute force does. */
    srand(16);
    int agree = 1, found = 0;
    enum { NS = 300, NG = 60 };
    for (int t = 0; t < NS; t++) {
        double p[3 * NG], rr[NG];
        double box = 10e-6 * (1 + t % 7);
        for (int i = 0; i < NG; i++) {
            for (int a = 0; a < 3; a++) p[3 * i + a] = box * rand() / RAND_MAX;
            rr[i] = (0.05 + 0.5 * rand() / RAND_MAX) * 1e-6 * (i == 0 ? 8 : 1);
        }
        int want = brute(p, rr, NG, 1e-9);
        err_t q = {0};
        int got = valid_no_overlap("f", "/p", "set", p, rr, NG, 0, 1e-9, &q) != ERR_OK;
        agree &= want == got;
        found += got;
    }
    CHECK(agree && found > 20 && found < NS - 20,
          "grid search agrees with brute force on %d random sets (%d with an overlap)", NS, found);

    /* A sparse set spread over all three axes (make fuzz: a damaged pile
     * file asked for 1024^3 cells, an 8 GiB calloc, and failed as "out of
     * memory" or was killed): the grid stays small, the answer right. */
    {
        double sp[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1 + 1.5e-6, 0, 0};
        double sr[5] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-6};
        err_clear(&e);
        CHECK(valid_no_overlap("f.h5", "/p", "sparse", sp, sr, 4, 0, 1e-9, &e) == ERR_OK,
              "a sparse set 1 m wide of 1 um spheres: no overlap (%s)", e.msg);
        err_clear(&e);
        CHECK(valid_no_overlap("f.h5", "/p", "sparse", sp, sr, 5, 0, 1e-9, &e) == ERR_INPUT &&
                  strstr(e.msg, "rows 1 and 4 (sparse): grains overlap"),
              "the same with an overlapping pair far from the others: %s", e.msg);
        err_clear(&e);
        double inf_p[6] = {0, 0, 0, INFINITY, 0, 0};
        CHECK(valid_no_overlap("f.h5", "/p", "bad", inf_p, sr, 2, 0, 1e-9, &e) == ERR_INPUT,
              "an infinite position is refused, not searched: %s", e.msg);
        err_clear(&e);
    }
    CHECK_DONE();
}
