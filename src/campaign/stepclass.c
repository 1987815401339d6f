/* stepclass: the upper bound on what per-size-class time steps save
 * (stepclass.h has the argument). */
#include "stepclass.h"

#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics_double.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int stepclass_of(const double *radius, size_t n, double ratio, stepclass_bound *b, err_t *e)
{
    memset(b, 0, sizeof *b);
    if (!n) return err_set(e, ERR_INPUT, "stepclass: no grains");
    if (!(ratio > 1.0) || !isfinite(ratio))
        return err_set(e, ERR_INPUT, "stepclass: class ratio %g must be finite and > 1", ratio);
    double r_min = INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (!(radius[i] > 0.0) || !isfinite(radius[i]))
            return err_set(e, ERR_INPUT, "stepclass: grain %zu has radius %g m (must be > 0)", i,
                           radius[i]);
        if (radius[i] < r_min) r_min = radius[i];
    }
    /* steps per unit time, relative to stepping every grain at dt_min:
     * a class-k grain takes ratio^-k of them, a continuous one r_min / r */
    double s_classes = 0.0, s_cont = 0.0;
    size_t first = 0;
    const double lr = log(ratio);
    for (size_t i = 0; i < n; i++) {
        double q = radius[i] / r_min;
        double k = floor(log(q) / lr);
        if (k < 0.0) k = 0.0; /* (rounding at q = 1) */
        /* the log's rounding must not move a radius across a class edge */
        if (k > 0.0 && pow(ratio, k) > q) k -= 1.0;
        if (pow(ratio, k + 1.0) <= q) k += 1.0;
        s_classes += pow(ratio, -k);
        s_cont += 1.0 / q;
        first += k == 0.0;
    }
    double *sorted = err_malloc(e, n, sizeof *sorted, "stepclass");
    if (!sorted) return e->code;
    memcpy(sorted, radius, n * sizeof *sorted);
    gsl_sort(sorted, 1, n);
    b->r_median = gsl_stats_median_from_sorted_data(sorted, 1, n);
    free(sorted);
    b->n = n;
    b->r_min = r_min;
    b->share_first = (double)first / (double)n;
    b->gain_classes = (double)n / s_classes;
    b->gain_continuous = (double)n / s_cont;
    return ERR_OK;
}
