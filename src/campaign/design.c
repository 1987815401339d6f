#include <math.h>
#include <stdio.h>
#include <string.h>

#include "conf.h"
#include "design.h"

int design_setup(design_t *d, const char *where, const char *edges, const char *counts,
                 long collisions, double speed_min, double speed_max, err_t *e)
{
    memset(d, 0, sizeof *d);
    d->collisions = collisions;
    d->speed_min = speed_min;
    d->speed_max = speed_max;
    int none_e = strcmp(edges, DESIGN_NONE) == 0, none_c = strcmp(counts, DESIGN_NONE) == 0;
    if (none_e && none_c) return ERR_OK;
    if (none_e != none_c)
        return err_set(e, ERR_INPUT, "%s: campaign.%s is '%s' but campaign.%s is '%s': give both "
                       "or neither", where, "strata_ke", edges, "strata_counts", counts);
    char what[320];
    double x[DESIGN_MAX_STRATA + 2], c[DESIGN_MAX_STRATA + 1];
    size_t ne, nc;
    snprintf(what, sizeof what, "%s: campaign.strata_ke", where);
    ERR_TRY(conf_parse_reals(what, edges, x, DESIGN_MAX_STRATA + 1, &ne, e));
    if (ne < 2) return err_set(e, ERR_INPUT, "%s: needs at least two edges, has %zu", what, ne);
    for (size_t s = 0; s < ne; s++) {
        if (!(x[s] > 0))
            return err_set(e, ERR_INPUT, "%s: edge %g J is not positive", what, x[s]);
        if (s > 0 && !(x[s] > x[s - 1]))
            return err_set(e, ERR_INPUT, "%s: edges must increase (%g after %g)", what, x[s],
                           x[s - 1]);
    }
    snprintf(what, sizeof what, "%s: campaign.strata_counts", where);
    ERR_TRY(conf_parse_reals(what, counts, c, DESIGN_MAX_STRATA, &nc, e));
    if (nc != ne - 1)
        return err_set(e, ERR_INPUT, "%s: %zu counts for %zu strata (campaign.strata_ke has %zu "
                       "edges)", what, nc, ne - 1, ne);
    long sum = 0;
    for (size_t s = 0; s < nc; s++) {
        if (!(c[s] >= 1 && c[s] == floor(c[s]) && c[s] <= 1e7))
            return err_set(e, ERR_INPUT, "%s: count %g is not a positive whole number", what,
                           c[s]);
        d->count[s] = (long)c[s];
        d->first[s] = sum;
        sum += d->count[s];
    }
    if (sum != collisions)
        return err_set(e, ERR_INPUT, "%s: the counts add up to %ld, campaign.collisions is %ld",
                       what, sum, collisions);
    d->nstrata = nc;
    d->first[nc] = sum;
    memcpy(d->ke_edge, x, ne * sizeof x[0]);
    return ERR_OK;
}

long design_stratum(const design_t *d, int64_t i)
{
    for (size_t s = 0; s < d->nstrata; s++)
        if (i < d->first[s + 1]) return (long)s;
    return d->nstrata > 0 ? (long)d->nstrata - 1 : -1;
}

int design_speeds(const design_t *d, long s, double m, double *lo, double *hi)
{
    /* KE = m v^2 / 2 (paper): the stratum's KE edges as speeds. */
    double a = sqrt(2 * d->ke_edge[s] / m), b = sqrt(2 * d->ke_edge[s + 1] / m);
    *lo = a > d->speed_min ? a : d->speed_min;
    *hi = b < d->speed_max ? b : d->speed_max;
    return *hi > *lo;
}

double design_speed(double lo, double hi, double u)
{
    return lo * pow(hi / lo, u);
}

design_weight design_weights(const design_t *d, long s, double z, double v, double lo,
                             double hi)
{
    double lmax = log(d->speed_max / d->speed_min), span = d->speed_max - d->speed_min;
    design_weight w;
    if (s < 0) {
        /* p_T / p_D with p_D log-uniform over the whole range. */
        w.log = 1.0;
        w.uniform = v * lmax / span;
        return w;
    }
    /* p_D = (n_s / N) (P(j) / z) / (v ln(hi / lo)); P(j) cancels. */
    double g = z * log(hi / lo) * (double)d->collisions / (double)d->count[s];
    w.log = g / lmax;
    w.uniform = g * v / span;
    return w;
}
