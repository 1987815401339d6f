/* stepclass (src/campaign/stepclass.h): known answers for the bound on what
 * per-size-class time steps save, the class edges, and bad input refused. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "check.h"
#include "stepclass.h"

int main(void)
{
    err_t e = {0};
    stepclass_bound b;
    /* one size: nothing to save */
    double eq[5] = {1e-6, 1e-6, 1e-6, 1e-6, 1e-6};
    CHECK(stepclass_of(eq, 5, 2.0, &b, &e) == ERR_OK, "equal grains accepted");
    CHECK_CLOSE(b.gain_classes, 1.0, 1e-15, 0, "equal grains: no gain with classes");
    CHECK_CLOSE(b.gain_continuous, 1.0, 1e-15, 0, "equal grains: no gain continuous");
    CHECK_CLOSE(b.share_first, 1.0, 0, 0, "equal grains: all in the finest class");
    /* half at r, half at 2r (exactly on the edge: the coarser class):
     * steps 1/2 + 1/4 of one step each -> gain 4/3, both ways */
    double two[4] = {1e-6, 2e-6, 1e-6, 2e-6};
    CHECK(stepclass_of(two, 4, 2.0, &b, &e) == ERR_OK, "two sizes accepted");
    CHECK_CLOSE(b.gain_classes, 4.0 / 3.0, 1e-14, 0, "r and 2r: gain 4/3 with classes");
    CHECK_CLOSE(b.gain_continuous, 4.0 / 3.0, 1e-14, 0, "r and 2r: gain 4/3 continuous");
    CHECK_CLOSE(b.share_first, 0.5, 0, 0, "r and 2r: half in the finest class");
    CHECK_CLOSE(b.r_median, 1.5e-6, 1e-14, 0, "r and 2r: the median");
    CHECK_CLOSE(b.r_min, 1e-6, 0, 0, "r and 2r: r_min");
    /* just below the edge: the finest class, while the continuous step gains */
    double below[2] = {1e-6, 1.99e-6};
    CHECK(stepclass_of(below, 2, 2.0, &b, &e) == ERR_OK, "1.99 r accepted");
    CHECK_CLOSE(b.gain_classes, 1.0, 1e-15, 0, "1.99 r: same class, no gain");
    CHECK_CLOSE(b.gain_continuous, 2.0 / (1.0 + 1.0 / 1.99), 1e-14, 0,
                "1.99 r: continuous gain 2 / (1 + 1/1.99)");
    /* class edges of another ratio, at exact powers (9 r: class 2 of ratio 3) */
    double three[3] = {1e-6, 3e-6, 9e-6};
    CHECK(stepclass_of(three, 3, 3.0, &b, &e) == ERR_OK, "ratio 3 accepted");
    CHECK_CLOSE(b.gain_classes, 3.0 / (1.0 + 1.0 / 3.0 + 1.0 / 9.0), 1e-14, 0,
                "r, 3r, 9r at ratio 3: classes 0, 1, 2");
    /* the bound never exceeds the continuous one (a class step is at most r / r_min) */
    double mix[6] = {5e-7, 6.6e-7, 7.2e-7, 1.3e-6, 3.1e-6, 9.4e-6};
    CHECK(stepclass_of(mix, 6, 2.0, &b, &e) == ERR_OK, "a polydisperse set accepted");
    CHECK(b.gain_classes >= 1.0 && b.gain_classes <= b.gain_continuous,
          "1 <= gain with classes (%g) <= continuous (%g)", b.gain_classes, b.gain_continuous);
    /* bad input (a fresh error each time: err_set keeps the first message) */
    e = (err_t){0};
    CHECK(stepclass_of(eq, 0, 2.0, &b, &e) == ERR_INPUT && strstr(e.msg, "no grains"),
          "no grains refused: %s", e.msg);
    e = (err_t){0};
    double badr[2] = {1e-6, 0.0};
    CHECK(stepclass_of(badr, 2, 2.0, &b, &e) == ERR_INPUT && strstr(e.msg, "grain 1"),
          "a zero radius refused, naming the grain: %s", e.msg);
    e = (err_t){0};
    badr[1] = NAN;
    CHECK(stepclass_of(badr, 2, 2.0, &b, &e) == ERR_INPUT, "a NaN radius refused: %s", e.msg);
    e = (err_t){0};
    CHECK(stepclass_of(eq, 5, 1.0, &b, &e) == ERR_INPUT && strstr(e.msg, "ratio 1"),
          "ratio 1 refused: %s", e.msg);
    e = (err_t){0};
    CHECK(stepclass_of(eq, 5, INFINITY, &b, &e) == ERR_INPUT, "ratio inf refused: %s", e.msg);
    CHECK_DONE();
}
