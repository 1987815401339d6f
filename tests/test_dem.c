/* The many-body engine: neighbour list against brute force, a resting
 * adhesive pair, conservation laws in a free oblique collision with friction,
 * spin-up, the wall, drag, safety stops, thread-count independence and an
 * extreme impact with a closed energy budget. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "check.h"
#include "collide.h"
#include "deposit.h"
#include "dem.h"
#include "neigh.h"
#include "rng.h"

static collide_params P;
static material_t mat;

static void reset(const char *law)
{
    err_t e = {0};
    collide_load(NULL, NULL, &P, &mat, &e);
    snprintf(P.law, sizeof P.law, "%s", law);
}

static double smass(double r) { return 4.0 / 3.0 * M_PI * r * r * r * mat.rho; }

static dem_params plain_params(double dt, double skin)
{
    dem_params p = {0};
    p.dt = dt;
    p.skin = skin;
    p.cell_extra = skin;
    p.overlap_max = 0.3;
    p.dt_max_fraction = 0.1;
    return p;
}

/* Within the cut: grains i and j of xr (x, y, z, r rows) closer than
 * r_i + r_j + skin. */
static int within_cut(const double *xr, size_t i, size_t j, double skin)
{
    double d2 = 0.0, c = xr[4 * i + 3] + xr[4 * j + 3] + skin;
    for (int a = 0; a < 3; a++) {
        double d = xr[4 * i + a] - xr[4 * j + a];
        d2 += d * d;
    }
    return d2 < c * c;
}

/* The pairs within the cut, by brute force. */
static size_t brute_pairs(const double *xr, size_t n, double skin)
{
    size_t c = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) c += (size_t)within_cut(xr, i, j, skin);
    return c;
}

/* The pairs of the list that are within the cut (and not a grain with itself). */
static size_t listed_within(const neigh_t *nl, const double *xr, double skin)
{
    size_t c = 0;
    for (size_t k = 0; k < nl->np; k++)
        c += nl->pi[k] != nl->pj[k] &&
             within_cut(xr, (size_t)nl->pi[k], (size_t)nl->pj[k], skin);
    return c;
}

/* The search visits only the cells whose box comes within reach of the
 * centre (neigh.c, axis_gap): exact lists against brute force in scenes
 * that stress the cell geometry -- a dense polydisperse box around the
 * origin (negative coordinates, floor below zero), and grains sitting on
 * cell faces, edges and corners, a rounding error either side, with
 * partners just inside the cut across the boundary. */
static void test_neigh_cells(void)
{
    const double skin = 0.2e-6, cell = 2 * 0.6e-6 + skin;
    err_t e = {0};
    gsl_rng *g = rng_stream(1, "test-neigh-cells", 0, &e);
    for (int scene = 0; scene < 2; scene++) {
        size_t n = scene == 0 ? 3000 : 0;
        double *xr = malloc(4 * 4000 * sizeof *xr);
        if (scene == 0)
            for (size_t i = 0; i < n; i++) {
                for (int a = 0; a < 3; a++) xr[4 * i + a] = 30e-6 * (gsl_rng_uniform(g) - 0.5);
                xr[4 * i + 3] = 0.5e-6 * pow(1 - gsl_rng_uniform(g) * (1 - pow(20.0, -2.5)), -0.4);
            }
        else
            /* a grain on a cell corner (or a face or an edge), nudged by a
             * few ulps either way, and a partner at 0.999 of the cut along
             * a random direction */
            for (int c = 0; c < 1000; c++) {
                double *p = xr + 4 * n, *q = xr + 4 * (n + 1);
                for (int a = 0; a < 3; a++) {
                    double v = cell * (double)((long)(gsl_rng_uniform_int(g, 21)) - 10);
                    if (gsl_rng_uniform(g) < 0.3) v += cell * gsl_rng_uniform(g);
                    double ulps = (double)((long)gsl_rng_uniform_int(g, 7) - 3);
                    p[a] = v + ulps * 1e-16 * (fabs(v) > 0 ? fabs(v) : 1e-6);
                }
                p[3] = 0.5e-6 * (1.0 + gsl_rng_uniform(g));
                q[3] = 0.5e-6 * (1.0 + gsl_rng_uniform(g));
                double dir[3], len = 0.0;
                for (int a = 0; a < 3; a++) dir[a] = gsl_rng_uniform(g) - 0.5, len += dir[a] * dir[a];
                len = sqrt(len);
                double dist = 0.999 * (p[3] + q[3] + skin);
                for (int a = 0; a < 3; a++) q[a] = p[a] + dist * dir[a] / len;
                n += 2;
            }
        neigh_t nl;
        neigh_init(&nl);
        int st = neigh_build(&nl, n, xr, cell, skin, &e);
        size_t brute = brute_pairs(xr, n, skin), found = listed_within(&nl, xr, skin);
        CHECK(st == ERR_OK && nl.np == brute && found == brute && brute > (scene ? 999u : 1000u),
              "%s: the list holds exactly the %zu brute-force pairs (got %zu)",
              scene ? "grains on cell faces, edges and corners, partners across them"
                    : "dense polydisperse box around the origin", brute, nl.np);
        neigh_free(&nl);
        free(xr);
    }
    gsl_rng_free(g);
}

static void test_neigh(void)
{
    /* polydisperse random grains, 0.5-10 um, in a 60 um box */
    size_t n = 1500;
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *z = malloc(n * sizeof *z),
           *r = malloc(n * sizeof *r);
    err_t e = {0};
    gsl_rng *g = rng_stream(1, "test-neigh", 0, &e);
    for (size_t i = 0; i < n; i++) {
        x[i] = 60e-6 * gsl_rng_uniform(g);
        y[i] = 60e-6 * gsl_rng_uniform(g);
        z[i] = 60e-6 * gsl_rng_uniform(g);
        r[i] = 0.5e-6 * pow(1 - gsl_rng_uniform(g) * (1 - pow(20.0, -2.5)), -0.4);
    }
    gsl_rng_free(g);
    neigh_t nl;
    neigh_init(&nl);
    double skin = 0.2e-6;
    double *xr = malloc(4 * n * sizeof *xr);
    for (size_t i = 0; i < n; i++) {
        xr[4 * i] = x[i], xr[4 * i + 1] = y[i], xr[4 * i + 2] = z[i];
        xr[4 * i + 3] = r[i];
    }
    int st = neigh_build(&nl, n, xr, 2 * 0.6e-6 + skin, skin, &e);
    size_t brute = brute_pairs(xr, n, skin), found = listed_within(&nl, xr, skin);
    CHECK(st == ERR_OK && nl.np == brute && found == brute,
          "hashed-cell list finds exactly the %zu brute-force pairs (got %zu)", brute, nl.np);
    int dup = 0, order = 1;
    for (size_t k = 1; k < nl.np; k++) {
        if (nl.pi[k] == nl.pi[k - 1] && nl.pj[k] == nl.pj[k - 1]) dup = 1;
        if (nl.pi[k] < nl.pi[k - 1] || (nl.pi[k] == nl.pi[k - 1] && nl.pj[k] <= nl.pj[k - 1]))
            order = 0;
    }
    CHECK(!dup, "no pair appears twice");
    CHECK(order, "pairs are sorted by i, then j (the order the force sums rely on)");
    CHECK(nl.coarse.cell > 3 * nl.fine.cell,
          "the 10 um grains search a coarse grid (cell %.3g m, fine %.3g m)", nl.coarse.cell,
          nl.fine.cell);
    int slots = 1;
    for (size_t k = 0; k < nl.np; k++)
        for (int role = 0; role < 2; role++) {
            int32_t sl = nl.slot[2 * k + role], gr = role ? nl.pj[k] : nl.pi[k];
            if (nl.inc[sl] != (int32_t)(2 * k + role) || sl < nl.start[gr] ||
                sl >= nl.start[gr + 1])
                slots = 0;
        }
    CHECK(slots, "each pair's slots are its incidences, within its grains' ranges");
    /* the same list from two threads (partners found in any order per thread) */
    size_t np1 = nl.np;
    int32_t *pi1 = malloc(np1 * sizeof *pi1), *pj1 = malloc(np1 * sizeof *pj1);
    memcpy(pi1, nl.pi, np1 * sizeof *pi1);
    memcpy(pj1, nl.pj, np1 * sizeof *pj1);
    int nt = omp_get_max_threads();
    omp_set_num_threads(2);
    neigh_t n2;
    neigh_init(&n2);
    st = neigh_build(&n2, n, xr, 2 * 0.6e-6 + skin, skin, &e);
    omp_set_num_threads(nt);
    CHECK(st == ERR_OK && n2.np == np1 && !memcmp(n2.pi, pi1, np1 * sizeof *pi1) &&
              !memcmp(n2.pj, pj1, np1 * sizeof *pj1),
          "two threads build the same list");
    neigh_free(&n2);
    /* neigh_update: after moving some grains (a few far, most a little, the
     * big ones too), the list equals a fresh full build's, array for array;
     * over several rounds, so an update follows an update; and under two
     * threads.  Moved grains go both ways across the cut. */
    {
        neigh_t nu, nf;
        neigh_init(&nu), neigh_init(&nf);
        uint8_t *mv = malloc(n);
        double *xu = malloc(4 * n * sizeof *xu);
        /* the same grains in a 20 um box: dense, so that big grains have
         * moved partners several cells away */
        for (size_t i = 0; i < 4 * n; i++) xu[i] = i % 4 == 3 ? xr[i] : xr[i] / 3.0;
        gsl_rng *gm = rng_stream(2, "test-neigh-update", 0, &e);
        int same = neigh_build(&nu, n, xu, 2 * 0.6e-6 + skin, skin, &e) == ERR_OK, partial = 1;
        size_t moved_total = 0, changed = 0;
        for (int round = 0; round < 6 && same; round++) {
            double frac = round < 3 ? 0.05 : 0.4;
            for (size_t i = 0; i < n; i++) {
                mv[i] = gsl_rng_uniform(gm) < frac || (round == 2 && xu[4 * i + 3] > 5e-6);
                if (!mv[i]) continue;
                double amp = gsl_rng_uniform(gm) < 0.1 ? 5e-6 : 0.3e-6;
                for (int a = 0; a < 3; a++) xu[4 * i + a] += amp * (2 * gsl_rng_uniform(gm) - 1);
                moved_total++;
            }
            size_t np_before = nu.np;
            omp_set_num_threads(round % 2 ? 2 : 1);
            same = neigh_update(&nu, n, xu, mv, 2 * 0.6e-6 + skin, skin, &e) == ERR_OK &&
                   neigh_build(&nf, n, xu, 2 * 0.6e-6 + skin, skin, &e) == ERR_OK;
            omp_set_num_threads(nt);
            partial = partial && nu.partial > 0;
            changed += nu.np != np_before;
            same = same && nu.np == nf.np && !memcmp(nu.pi, nf.pi, nf.np * sizeof *nf.pi) &&
                   !memcmp(nu.pj, nf.pj, nf.np * sizeof *nf.pj) &&
                   !memcmp(nu.start, nf.start, (n + 1) * sizeof *nf.start) &&
                   !memcmp(nu.inc, nf.inc, 2 * nf.np * sizeof *nf.inc) &&
                   !memcmp(nu.slot, nf.slot, 2 * nf.np * sizeof *nf.slot) &&
                   !memcmp(nu.ostart, nf.ostart, (n + 1) * sizeof *nf.ostart);
        }
        CHECK(same && partial && changed > 0,
              "neigh_update after 6 rounds of moves (%zu grains moved in all, the list's size "
              "changed %zu times) equals a full build, pairs, incidences and owner offsets",
              moved_total, changed);
        /* a different cut (or grain count) is a full build */
        CHECK(neigh_update(&nu, n, xu, mv, 2 * 0.6e-6 + skin, 2 * skin, &e) == ERR_OK &&
                  nu.partial == 0, "neigh_update with another cut falls back to a full build");
        gsl_rng_free(gm);
        free(mv), free(xu);
        neigh_free(&nu), neigh_free(&nf);
    }
    /* A NaN position is refused by grain (it was a signed overflow in the
     * cell search, UBSan, issue 16); so is a runaway one. */
    neigh_t n3;
    neigh_init(&n3);
    double keep = xr[4 * 7 + 1];
    xr[4 * 7 + 1] = NAN;
    err_t e3 = {0};
    CHECK(neigh_build(&n3, n, xr, 2 * 0.6e-6 + skin, skin, &e3) == ERR_RUNTIME &&
              strstr(e3.msg, "neigh: grain 7 at"), "a NaN position is refused: %s", e3.msg);
    xr[4 * 7 + 1] = 1e300;
    err_clear(&e3);
    CHECK(neigh_build(&n3, n, xr, 2 * 0.6e-6 + skin, skin, &e3) == ERR_RUNTIME &&
              strstr(e3.msg, "grain 7"), "a runaway position is refused: %s", e3.msg);
    xr[4 * 7 + 1] = keep;
    neigh_free(&n3);
    free(pi1), free(pj1);
    neigh_free(&nl);
    free(xr);
    free(x), free(y), free(z), free(r);
}

/* One contact as the engine's scalar code forms it (dem.c, one_contact with
 * contact_paper_force): grain i (velocity vi, spin wi, radius ri) and a
 * partner (vj, wj, rj; the wall: at rest) along n; force on i, torques on i
 * and j.  The engine evaluates the paper-family laws in SIMD lanes; this is
 * the reference they must reproduce bit for bit.  capped[0..2] (NULL: not
 * counted): sliding, rolling, twisting at their caps (regime counters). */
static void scalar_one(const contact_model *cm, int ecoord, double delta, double rred, double mred,
                       double nc, const double *n, const double *vi, const double *wi, double ri,
                       const double *vj, const double *wj, double rj, double *f, double *ti,
                       double *tj, long *capped)
{
    contact_in in;
    double vr[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
    double vrn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
    double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    double ws[3] = {ai * wi[0] + aj * wj[0], ai * wi[1] + aj * wj[1], ai * wi[2] + aj * wj[2]};
    double wxn[3] = {ws[1] * n[2] - ws[2] * n[1], ws[2] * n[0] - ws[0] * n[2],
                     ws[0] * n[1] - ws[1] * n[0]};
    double vc[3] = {vr[0] - wxn[0], vr[1] - wxn[1], vr[2] - wxn[2]};
    double vcn = vc[0] * n[0] + vc[1] * n[1] + vc[2] * n[2];
    double om[3] = {wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]};
    double oxn[3] = {om[1] * n[2] - om[2] * n[1], om[2] * n[0] - om[0] * n[2],
                     om[0] * n[1] - om[1] * n[0]};
    in.delta = delta, in.rred = rred, in.mred = mred, in.vn = -vrn;
    for (int c = 0; c < 3; c++) in.vt[c] = vc[c] - vcn * n[c], in.vr[c] = rred * oxn[c];
    in.vtw = rred * (om[0] * n[0] + om[1] * n[1] + om[2] * n[2]);
    in.state = 0;
    in.share = ecoord && nc > 1.0 ? 1.0 / nc : 1.0;
    in.eta = contact_eta(cm, rred, mred);
    contact_out o;
    contact_paper_force(cm, &in, &o);
    double nxf[3] = {n[1] * o.ft[2] - n[2] * o.ft[1], n[2] * o.ft[0] - n[0] * o.ft[2],
                     n[0] * o.ft[1] - n[1] * o.ft[0]};
    double nxr[3] = {n[1] * o.fr[2] - n[2] * o.fr[1], n[2] * o.fr[0] - n[0] * o.fr[2],
                     n[0] * o.fr[1] - n[1] * o.fr[0]};
    for (int c = 0; c < 3; c++) {
        f[c] = o.fn * n[c] + o.ft[c];
        double roll = rred * nxr[c], twist = rred * o.ftw * n[c];
        ti[c] = -ai * nxf[c] + roll + twist;
        tj[c] = -aj * nxf[c] - roll - twist;
    }
    /* a regime is capped when the force is below eta |v| (docs/physics.md) */
    double eta = in.eta * in.share;
    double vt = sqrt(in.vt[0] * in.vt[0] + in.vt[1] * in.vt[1] + in.vt[2] * in.vt[2]);
    double vl = sqrt(in.vr[0] * in.vr[0] + in.vr[1] * in.vr[1] + in.vr[2] * in.vr[2]);
    double ft = sqrt(o.ft[0] * o.ft[0] + o.ft[1] * o.ft[1] + o.ft[2] * o.ft[2]);
    double fr = sqrt(o.fr[0] * o.fr[0] + o.fr[1] * o.fr[1] + o.fr[2] * o.fr[2]);
    if (capped && cm->friction) {
        capped[0] += ft < (1.0 - 1e-9) * eta * vt;
        capped[1] += fr < (1.0 - 1e-9) * eta * vl;
        capped[2] += fabs(o.ftw) < (1.0 - 1e-9) * eta * fabs(in.vtw);
    }
}

/* The SIMD lanes and the per-grain sums reproduce the scalar law exactly:
 * a compressed polydisperse cluster on the chondrule wall, with random
 * velocities and spins, its first forces (pair contacts in incidence order,
 * then the wall) against the reference; for the paper law (every friction
 * regime must occur) and for Hertz + damping (no friction). */
static void lanes_exact(const char *law, const char *form)
{
    reset(law);
    const size_t n = 150;
    double pos[3 * 150], vel[3 * 150], om[3 * 150], rad[150], mass[150];
    err_t e = {0};
    gsl_rng *g = rng_stream(7, "test-lanes", 0, &e);
    for (size_t i = 0; i < n; i++) {
        rad[i] = 0.5e-6 * (1.0 + 3.0 * gsl_rng_uniform(g));
        mass[i] = smass(rad[i]);
        for (int c = 0; c < 3; c++) {
            pos[3 * i + c] = 8e-6 * gsl_rng_uniform(g);
            /* half the grains slow (1 mm/s, 0.1 rad/s), half fast (10 km/s,
             * 1e9 rad/s): slow pairs are below every friction cap, pairs
             * with a fast grain above them (a test of arithmetic) */
            const int fast = (int)(i % 2);
            vel[3 * i + c] = (fast ? 2e4 : 2e-3) * (gsl_rng_uniform(g) - 0.5);
            om[3 * i + c] = (fast ? 2e9 : 0.2) * (gsl_rng_uniform(g) - 0.5);
        }
    }
    gsl_rng_free(g);
    contact_model cm;
    contact_setup(&cm, &mat, law, P.eta_factor, 1e-11, &e);
    contact_set_eta(&cm, form, P.eta_time, &e);
    dem_params par = plain_params(1e-11, 0.2e-6);
    par.overlap_max = 10.0; /* a test of arithmetic, not of physics */
    par.eta_coordination = 1;
    par.wall = 1;
    par.wall_radius = 500e-6; /* its surface at z = 1 um under the cluster */
    par.wall_center[0] = par.wall_center[1] = 4e-6;
    par.wall_center[2] = 1e-6 - 500e-6;
    dem_t d;
    CHECK(dem_init(&d, n, pos, vel, om, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
          "%s: cluster set up (%s)", law, e.msg);
    /* coordination numbers as the first sweep sees them: pair contacts */
    double *nc = calloc(n, sizeof *nc);
    long active = 0, walls = 0, capped[3] = {0, 0, 0};
    for (size_t k = 0; k < d.nl.np; k++) {
        int32_t i = d.nl.pi[k], j = d.nl.pj[k];
        double ex = DEM_X(&d, i) - DEM_X(&d, j), ey = DEM_Y(&d, i) - DEM_Y(&d, j),
               ez = DEM_Z(&d, i) - DEM_Z(&d, j);
        if (DEM_R(&d, i) + DEM_R(&d, j) - sqrt(ex * ex + ey * ey + ez * ez) > 0.0)
            nc[i] += 1.0, nc[j] += 1.0, active++;
    }
    static const double zero3[3] = {0.0, 0.0, 0.0};
    size_t bad = 0;
    for (size_t p = 0; p < n; p++) {
        double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, f[3], ti[3], tj[3];
        for (int32_t s = d.nl.start[p]; s < d.nl.start[p + 1]; s++) {
            int32_t q = d.nl.inc[s], k = q >> 1, i = d.nl.pi[k], j = d.nl.pj[k];
            double ex = DEM_X(&d, i) - DEM_X(&d, j), ey = DEM_Y(&d, i) - DEM_Y(&d, j),
                   ez = DEM_Z(&d, i) - DEM_Z(&d, j);
            double dist = sqrt(ex * ex + ey * ey + ez * ez);
            double ri = DEM_R(&d, i), rj = DEM_R(&d, j), delta = ri + rj - dist;
            if (!(delta > 0.0)) continue;
            double nv[3] = {ex / dist, ey / dist, ez / dist};
            double vi[3] = {DEM_VX(&d, i), DEM_VY(&d, i), DEM_VZ(&d, i)};
            double vj[3] = {DEM_VX(&d, j), DEM_VY(&d, j), DEM_VZ(&d, j)};
            double wi[3] = {DEM_WX(&d, i), DEM_WY(&d, i), DEM_WZ(&d, i)};
            double wj[3] = {DEM_WX(&d, j), DEM_WY(&d, j), DEM_WZ(&d, j)};
            double mi = DEM_M(&d, i), mj = DEM_M(&d, j);
            scalar_one(&cm, 1, delta, ri * rj / (ri + rj), mi * mj / (mi + mj),
                       nc[i] > nc[j] ? nc[i] : nc[j], nv, vi, wi, ri, vj, wj, rj, f, ti, tj,
                       (q & 1) ? NULL : capped); /* each pair counted once */
            for (int c = 0; c < 3; c++) {
                F[c] = q & 1 ? F[c] - f[c] : F[c] + f[c];
                T[c] += q & 1 ? tj[c] : ti[c];
            }
        }
        const double *wc = par.wall_center, wr = par.wall_radius, rp = DEM_R(&d, p);
        double ex = DEM_X(&d, p) - wc[0], ey = DEM_Y(&d, p) - wc[1], ez = DEM_Z(&d, p) - wc[2];
        double dist = sqrt(ex * ex + ey * ey + ez * ez), delta = wr + rp - dist;
        if (delta > 0.0) {
            double nv[3] = {ex / dist, ey / dist, ez / dist};
            double v[3] = {DEM_VX(&d, p), DEM_VY(&d, p), DEM_VZ(&d, p)};
            double w[3] = {DEM_WX(&d, p), DEM_WY(&d, p), DEM_WZ(&d, p)};
            scalar_one(&cm, 1, delta, rp * wr / (rp + wr), DEM_M(&d, p), nc[p], nv, v, w, rp,
                       zero3, zero3, wr, f, ti, tj, capped);
            for (int c = 0; c < 3; c++) F[c] += f[c], T[c] += ti[c];
            walls++;
        }
        if (F[0] != DEM_FX(&d, p) || F[1] != DEM_FY(&d, p) || F[2] != DEM_FZ(&d, p) ||
            T[0] != DEM_TX(&d, p) || T[1] != DEM_TY(&d, p) || T[2] != DEM_TZ(&d, p))
            bad++;
    }
    CHECK(active > 200 && walls > 5 && bad == 0,
          "%s, eta %s: SIMD lanes = scalar law bit for bit: %zu of %zu grains differ (%ld pair "
          "and %ld wall contacts)",
          law, form, bad, n, active, walls);
    if (cm.friction)
        CHECK(capped[0] > 0 && capped[1] > 0 && capped[2] > 0 &&
                  capped[0] < active && capped[1] < active && capped[2] < active,
              "%s, eta %s: contacts at and below the sliding, rolling, twisting caps (capped: "
              "%ld, %ld, %ld of %ld)",
              law, form, capped[0], capped[1], capped[2], active + walls);
    free(nc);
    dem_free(&d);
}

static void test_lanes_exact(void)
{
    lanes_exact("paper", "paper_dt");
    lanes_exact("paper", "contact_time");
    lanes_exact("hertz_damped", "contact_time");
}

static void test_resting_pair(void)
{
    reset("paper");
    double r = 1e-6, m = smass(r);
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "paper", P.eta_factor, 1.0, &e);
    cm.dt = collide_timestep(&P, &cm, r, m, 0.01);
    double deq = contact_delta_eq(&cm, r / 2);
    double pos[6] = {0, 0, 0, 0, 0, 2 * r - deq}, vel[6] = {0}, rad[2] = {r, r}, mass[2] = {m, m};
    dem_params par = plain_params(cm.dt, 0.3 * r);
    dem_t d;
    CHECK(dem_init(&d, 2, pos, vel, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK, "pair set up");
    long steps = (long)(1e-6 / cm.dt);
    double worst = 0;
    for (long s = 0; s < steps; s++) {
        dem_step(&d, &e);
        double dl = 2 * r - fabs(DEM_Z(&d, 1) - DEM_Z(&d, 0));
        if (fabs(dl - deq) > worst) worst = fabs(dl - deq);
    }
    CHECK(worst < 1e-6 * deq, "resting pair at delta_eq stays put for 1 us (max drift %.2g of "
          "delta_eq over %ld steps)", worst / deq, steps);
    dem_free(&d);
}

static void momenta(const dem_t *d, double *p, double *L)
{
    memset(p, 0, 3 * sizeof *p);
    memset(L, 0, 3 * sizeof *L);
    for (size_t i = 0; i < d->n; i++) {
        double v[3] = {DEM_VX(d, i), DEM_VY(d, i), DEM_VZ(d, i)},
               x[3] = {DEM_X(d, i), DEM_Y(d, i), DEM_Z(d, i)};
        double I = 1.0 / DEM_INVI(d, i), w[3] = {DEM_WX(d, i), DEM_WY(d, i), DEM_WZ(d, i)};
        for (int c = 0; c < 3; c++) p[c] += DEM_M(d, i) * v[c];
        L[0] += DEM_M(d, i) * (x[1] * v[2] - x[2] * v[1]) + I * w[0];
        L[1] += DEM_M(d, i) * (x[2] * v[0] - x[0] * v[2]) + I * w[1];
        L[2] += DEM_M(d, i) * (x[0] * v[1] - x[1] * v[0]) + I * w[2];
    }
}

static void test_oblique(void)
{
    reset("paper");
    double r1 = 1e-6, r2 = 1.5e-6, m1 = smass(r1), m2 = smass(r2), v = 2.0;
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "paper", P.eta_factor, 1.0, &e);
    cm.dt = collide_timestep(&P, &cm, r1, m1, v);
    /* grain 0 comes down on grain 1 with impact parameter 0.6 (r1 + r2) */
    double b = 0.6 * (r1 + r2);
    double pos[6] = {b, 0.1e-6, sqrt(pow(r1 + r2, 2) - b * b - 1e-14) + 0.02e-6, 0, 0, 0};
    double vel[6] = {0, 0, -v, 0, 0, 0};
    double om[6] = {1e5, -2e5, 3e5, 0, 0, 0};
    double rad[2] = {r1, r2}, mass[2] = {m1, m2};
    dem_params par = plain_params(cm.dt, r1);
    dem_t d;
    dem_init(&d, 2, pos, vel, om, rad, mass, NULL, &cm, &par, &e);
    double p0[3], L0[3], p1[3], L1[3];
    momenta(&d, p0, L0);
    for (long s = 0; s < (long)(6e-8 / cm.dt); s++) dem_step(&d, &e);
    momenta(&d, p1, L1);
    double dp = 0, dL = 0, Ls = 0;
    for (int c = 0; c < 3; c++) {
        dp = fmax(dp, fabs(p1[c] - p0[c]));
        dL = fmax(dL, fabs(L1[c] - L0[c]));
        Ls = fmax(Ls, fabs(L0[c]));
    }
    CHECK(dp <= 1e-12 * m1 * v, "momentum conserved in an oblique adhesive collision with "
          "friction (|dp| = %.2g of m v)", dp / (m1 * v));
    CHECK(dL <= 1e-10 * Ls, "angular momentum (orbit + spin) conserved (|dL| = %.2g of |L|)",
          dL / Ls);
    dem_free(&d);
    /* spin-up from rest */
    double om0[6] = {0};
    dem_init(&d, 2, pos, vel, om0, rad, mass, NULL, &cm, &par, &e);
    for (long s = 0; s < (long)(6e-8 / cm.dt); s++) dem_step(&d, &e);
    double w0 = sqrt(DEM_WX(&d, 0) * DEM_WX(&d, 0) + DEM_WY(&d, 0) * DEM_WY(&d, 0) +
                     DEM_WZ(&d, 0) * DEM_WZ(&d, 0));
    dem_diag_t g;
    dem_diag(&d, &g);
    CHECK(w0 * r1 > 1e-3 * v && g.ekin_rot > 0 && g.diss[DEM_DISS_SLIDE] > 0,
          "oblique impact spins up: omega r = %.3g m/s, E_rot = %.3g J, sliding loss %.3g J",
          w0 * r1, g.ekin_rot, g.diss[DEM_DISS_SLIDE]);
    dem_free(&d);
}

static void test_wall_and_drag(void)
{
    reset("hertz");
    double r = 2e-6, m = smass(r), v = 1.0, R = 500e-6;
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "hertz", 0.1, 1.0, &e);
    double rred = r * R / (r + R);
    double tc = contact_hertz_time(&cm, rred, m, v);
    cm.dt = 0.01 * tc;
    double pos[3] = {0, 0, r + 5 * v * cm.dt}, vel[3] = {0, 0, -v}, rad[1] = {r}, mass[1] = {m};
    dem_params par = plain_params(cm.dt, r);
    par.wall = 1;
    par.wall_radius = R;
    par.wall_center[2] = -R;
    dem_t d;
    dem_init(&d, 1, pos, vel, NULL, rad, mass, NULL, &cm, &par, &e);
    double ton = -1, toff = -1, zp = pos[2];
    while (d.t < 3 * tc) {
        dem_step(&d, &e);
        if (ton < 0 && DEM_Z(&d, 0) < r)
            ton = d.t - d.par.dt * (r - DEM_Z(&d, 0)) / (zp - DEM_Z(&d, 0));
        if (ton > 0 && toff < 0 && DEM_Z(&d, 0) > r)
            toff = d.t - d.par.dt * (DEM_Z(&d, 0) - r) / (DEM_Z(&d, 0) - zp);
        zp = DEM_Z(&d, 0);
    }
    CHECK_CLOSE(DEM_VZ(&d, 0), v, 1e-4, 0,
                "elastic grain bounces off the chondrule wall with e = 1 within 1e-4");
    CHECK_CLOSE(toff - ton, tc, 5e-3, 0,
                "wall contact time = Hertz with R_red = r R_ch/(r + R_ch), m");
    dem_free(&d);
    /* drag: F = -m v / tau beyond the drag radius */
    double pos2[3] = {60e-6, 0, 20e-6}, vel2[3] = {1.0, 0, 0};
    par.wall = 0;
    par.drag_tau = 1e-7;
    par.drag_radius = 50e-6;
    par.dt = 1e-10;
    cm.dt = 1e-10;
    dem_init(&d, 1, pos2, vel2, NULL, rad, mass, NULL, &cm, &par, &e);
    for (int s = 0; s < 1000; s++) dem_step(&d, &e);
    CHECK_CLOSE(DEM_VX(&d, 0), exp(-1e-7 / 1e-7), 1e-5, 0, "drag: v(tau) = v0 / e");
    dem_diag_t g;
    dem_diag(&d, &g);
    CHECK_CLOSE(g.diss[DEM_DISS_DRAG], 0.5 * m * (1 - DEM_VX(&d, 0) * DEM_VX(&d, 0)), 1e-5, 0,
                "drag dissipation = kinetic energy lost");
    dem_free(&d);
    /* the same grain tagged as the projectile's: no drag (issue 14: the drag
     * stands in for the rim, so it never brakes the incoming projectile) */
    uint8_t proj[1] = {DEM_ORIGIN_PROJECTILE};
    dem_init(&d, 1, pos2, vel2, NULL, rad, mass, proj, &cm, &par, &e);
    for (int s = 0; s < 1000; s++) dem_step(&d, &e);
    dem_diag(&d, &g);
    CHECK(DEM_VX(&d, 0) == 1.0 && g.diss[DEM_DISS_DRAG] == 0.0,
          "drag: a projectile grain beyond the drag radius keeps its speed (v = %.17g)",
          DEM_VX(&d, 0));
    dem_free(&d);
}

/* Issue 14, item 0: a wide aggregate overhanging the drag cylinder arrives
 * at its full launch speed.  The projectile is a hollow shell of 0.5 um
 * monomers, 8 um in radius (so that every orientation overhangs alike: 93 %
 * of its monomers start outside the 3 um cylinder of a small BPD pile whose
 * radius is the drag radius); a drag time of 10 ns (10 % of the run) makes
 * any braking before contact obvious. */
static void test_drag_rim_only(void)
{
    reset("paper");
    piles_t pl;
    projectiles_t pr;
    err_t e = {0};
    piles_init(&pl);
    projectiles_init(&pr);
    deposit_test_pile(&pl, 30, 0.5e-6, 1e-6, 3e-6, 500e-6, &mat, 7, &e);
    enum { NCHAIN = 100 };
    double rm = 0.5e-6, rs = 8e-6, q[3 * NCHAIN], rr[NCHAIN];
    for (int k = 0; k < NCHAIN; k++) { /* Fibonacci points on the sphere */
        double z = 1.0 - (2.0 * k + 1.0) / NCHAIN, rho = sqrt(1.0 - z * z);
        double ph = k * M_PI * (3.0 - sqrt(5.0));
        q[3 * k] = rs * rho * cos(ph), q[3 * k + 1] = rs * rho * sin(ph), q[3 * k + 2] = rs * z;
        rr[k] = rm;
    }
    projectiles_append(&pr, q, rr, NCHAIN, PROJ_BCCA, 1, NCHAIN * smass(rm), rs, rs, &e);
    P.t_end = 1e-7;
    P.drag_tau = 1e-8;
    P.gap = 1e-7;
    collide_input in = {&pl, 0, &pr, 0, 10.0, 0.0, 0.0, 0.0, 5, 1};
    collide_result r;
    int st = collide_run(&P, &mat, &in, &r, &e);
    CHECK(st == 0 && r.status == 0 && r.have_frame[COLLIDE_FRAME_FIRST],
          "overhanging chain: the run finishes with a first contact (%s)", e.msg);
    if (!st && r.status == 0 && r.have_frame[COLLIDE_FRAME_FIRST]) {
        size_t out = 0;
        double pz = 0.0, p0 = 0.0, mtot = 0.0;
        for (size_t i = r.n_pile; i < r.n; i++) {
            const double *x = r.pos0 + 3 * i;
            if (x[0] * x[0] + x[1] * x[1] > pl.pile_radius * pl.pile_radius) out++;
            pz += r.mass[i] * r.frame_vel[COLLIDE_FRAME_FIRST][3 * i + 2];
            p0 += r.mass[i] * r.vel0[3 * i + 2];
            mtot += r.mass[i];
        }
        double vcm = -pz / mtot, v0 = -p0 / mtot;
        printf("# drag test: %zu of %d monomers start outside the %.3g m drag radius; centre-of-"
               "mass speed at the first contact (t = %.3g s) %.9g m/s, launched at %.9g m/s\n",
               out, NCHAIN, pl.pile_radius, r.frame_time[COLLIDE_FRAME_FIRST], vcm, v0);
        CHECK(out > NCHAIN / 2, "most of the chain (%zu of %d monomers) overhangs the cylinder",
              out, NCHAIN);
        /* 1e-5: the first-contact step itself (its adhesion jump correction
         * takes ~4e-6 of the speed); before the fix the same run arrived at
         * 9.10 m/s */
        CHECK_CLOSE(vcm, v0, 1e-5, 0,
                    "the overhanging aggregate arrives at its launch speed at first contact");
        collide_result_free(&r);
    }
    piles_free(&pl);
    projectiles_free(&pr);
}

/* A small test scene: BPD pile + a compact 7-monomer projectile. */
static void scene(piles_t *pl, projectiles_t *pr, size_t npile)
{
    err_t e = {0};
    piles_init(pl);
    projectiles_init(pr);
    deposit_test_pile(pl, npile, 0.5e-6, 2e-6, 15e-6, 500e-6, &mat, 7, &e);
    double rm = 0.6e-6, s = 2 * rm * 0.999;
    double q[21] = {0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s};
    double rr[7] = {rm, rm, rm, rm, rm, rm, rm};
    projectiles_append(pr, q, rr, 7, PROJ_COMPACT, 1, 7 * smass(rm), 1.3e-6, 1.0e-6, &e);
    double one[3] = {0, 0, 0}, r1[1] = {1e-6};
    projectiles_append(pr, one, r1, 1, PROJ_MONOMER, 2, smass(1e-6), 1e-6, 0, &e);
}

static void test_threads_and_extremes(void)
{
    reset("paper");
    piles_t pl;
    projectiles_t pr;
    scene(&pl, &pr, 2500);
    CHECK(pl.npiles == 1 && pl.count[0] == 2500,
          "BPD test pile of 2500 grains built (porosity %.2f,"
          " thickness %.2g m)",
          pl.porosity[0], pl.thickness[0]);
    collide_input in = {&pl, 0, &pr, 0, 10.0, 0.3, 1e-6, -0.5e-6, 11, 0};
    P.t_end = 1e-8;
    collide_result r1, r2;
    err_t e = {0};
    omp_set_num_threads(1);
    int s1 = collide_run(&P, &mat, &in, &r1, &e);
    omp_set_num_threads(2);
    int s2 = collide_run(&P, &mat, &in, &r2, &e);
    omp_set_num_threads(1); /* the rest runs single-threaded (the machine is shared) */
    CHECK(s1 == 0 && s2 == 0 && r1.status == 0 && r2.status == 0, "both runs finish (%s)", e.msg);
    CHECK(r1.n == r2.n && !memcmp(r1.pos1, r2.pos1, 3 * r1.n * sizeof(double)) &&
              !memcmp(r1.vel1, r2.vel1, 3 * r1.n * sizeof(double)) &&
              !memcmp(r1.omega1, r2.omega1, 3 * r1.n * sizeof(double)),
          "final state bit-identical for 1 thread (the pair loop sums into the grains) and 2 "
          "threads (the incidence slots; %zu grains, %ld steps)", r1.n, r1.steps);
    CHECK(isfinite(r1.first_contact[0]) && r1.first_contact_time > 0,
          "first contact found at t = %.3g s", r1.first_contact_time);
    collide_result_free(&r1);
    collide_result_free(&r2);
    piles_free(&pl);
    projectiles_free(&pr);
    scene(&pl, &pr, 300); /* a small porous pile for the extremes */
    in.piles = &pl;
    in.proj = &pr;

    /* 0.01 m/s monomer sticks to the pile */
    collide_input slow = {&pl, 0, &pr, 1, 0.01, 0.0, 0, 0, 3, 0};
    P.t_end = 3e-7;
    int st = collide_run(&P, &mat, &slow, &r1, &e);
    size_t mono = r1.n - 1;
    double vz = r1.vel1[3 * mono + 2];
    double z0 = r1.pos0[3 * mono + 2], z1 = r1.pos1[3 * mono + 2];
    CHECK(st == 0 && r1.status == 0 && fabs(vz) < 0.01 && z1 < z0,
          "0.01 m/s monomer sticks (final v_z %.3g m/s)", vz);
    collide_result_free(&r1);

    /* 100 m/s projectile into the porous pile: runs to the end, closed budget */
    collide_input fast = {&pl, 0, &pr, 0, 100.0, 0.2, 0, 0, 5, 0};
    P.t_end = 1.5e-7;
    st = collide_run(&P, &mat, &fast, &r1, &e);
    int finite = 1;
    for (size_t i = 0; i < 3 * r1.n; i++) finite &= isfinite(r1.pos1[i]) && isfinite(r1.vel1[i]);
    const dem_diag_t *last = &r1.diag[r1.ndiag - 1];
    double dissipated = 0;
    for (int c = 0; c < DEM_NDISS; c++) dissipated += last->diss[c];
    printf("# 100 m/s: %ld steps, dt %.3g s, energy error %.3g of KE, dissipated %.3g of KE "
           "(normal %.3g slide %.3g roll %.3g twist %.3g drag %.3g)\n", r1.steps, r1.dt,
           r1.energy_error, dissipated / r1.ke, last->diss[0] / r1.ke, last->diss[1] / r1.ke,
           last->diss[2] / r1.ke, last->diss[3] / r1.ke, last->diss[4] / r1.ke);
    CHECK(st == 0 && r1.status == 0 && finite && fabs(last->time - P.t_end) < 2 * r1.dt,
          "100 m/s impact runs to the end without NaN (%s)", r1.message);
    CHECK(r1.energy_error < 1e-2 && dissipated > 0.1 * r1.ke,
          "energy budget closes to %.2g of the impact energy (< 1 %%)", r1.energy_error);
    collide_result_free(&r1);

    /* safety stops */
    P.t_end = 2e-8;
    P.dt = 5e-10;
    st = collide_run(&P, &mat, &in, &r1, &e);
    CHECK(st == 0 && r1.status == DEM_FAIL_DT && strstr(r1.message, "timestep") &&
              strstr(r1.message, "grain") && strstr(r1.message, "step"),
          "too long a timestep stops the run: '%s'", r1.message);
    collide_result_free(&r1);
    P.dt = 0;
    P.overlap_max = 1e-4;
    st = collide_run(&P, &mat, &in, &r1, &e);
    CHECK(st == 0 && r1.status == DEM_FAIL_OVERLAP && strstr(r1.message, "overlap"),
          "overlap above the limit stops the run: '%s'", r1.message);
    collide_result_free(&r1);
    /* beyond the Hertz range (model.overlap_hertz) but below the stop: the
     * run goes on, the excursion is counted and its peak kept */
    P.overlap_max = 0.6;
    P.overlap_hertz = 1e-4;
    st = collide_run(&P, &mat, &in, &r1, &e);
    CHECK(st == 0 && r1.status == 0 && r1.overlap_beyond > 0 && r1.overlap_peak > 1e-4 &&
              r1.overlap_peak < 0.6,
          "an overlap beyond model.overlap_hertz is counted, not stopped (%ld samples, peak "
          "%.3g R_red)", r1.overlap_beyond, r1.overlap_peak);
    collide_result_free(&r1);
    P.overlap_hertz = 0.3;
    st = collide_run(&P, &mat, &in, &r1, &e);
    CHECK(st == 0 && r1.status == 0 && r1.overlap_beyond == 0 && r1.overlap_peak > 0 &&
              r1.overlap_peak < 0.3,
          "within the Hertz range nothing is counted (peak %.3g R_red)", r1.overlap_peak);
    collide_result_free(&r1);
    P.overlap_max = 0.3;
    collide_input bad = in;
    bad.pile = 3;
    CHECK(collide_run(&P, &mat, &bad, &r1, &e) == ERR_INPUT && strstr(e.msg, "out of range"),
          "out-of-range pile index is bad input (%s)", e.msg);
    piles_free(&pl);
    projectiles_free(&pr);
}

static void test_nan(void)
{
    reset("hertz");
    double pos[6] = {0, 0, 0, 0, 0, 3e-6}, vel[6] = {0}, rad[2] = {1e-6, 1e-6};
    double mass[2] = {smass(1e-6), smass(1e-6)};
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "hertz", 0.1, 1e-11, &e);
    dem_params par = plain_params(1e-11, 1e-6);
    dem_t d;
    dem_init(&d, 2, pos, vel, NULL, rad, mass, NULL, &cm, &par, &e);
    DEM_VY(&d, 1) = NAN;
    dem_step(&d, &e);
    dem_diag_t g;
    dem_diag(&d, &g);
    int st = dem_check(&d, &g, &e);
    CHECK(st == ERR_RUNTIME && d.fail == DEM_FAIL_NAN && strstr(e.msg, "grain 1") &&
              strstr(e.msg, "step 1"), "NaN is caught with grain and step: '%s'", e.msg);
    dem_free(&d);
}

/* An FCC cluster of 13 equal grains (the centre has 12 contacts) with small
 * random velocities and spins: the paper's eta on every contact makes an
 * explicit damper that is unstable at this coordination (the budget books
 * far more dissipation than the cluster ever held); with eta divided by the
 * coordination number the budget closes.  Then re-freezing puts every grain
 * back to rest, books its kinetic energy, and empties the active set. */
static double cluster_run(const char *form, int ecoord, double sleep_speed, long steps,
                          dem_diag_t *g0, dem_diag_t *g1, double *held, dem_t *keep) {
    reset("paper");
    double r = 1e-6, m = smass(r);
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "paper", P.eta_factor, 1.0, &e);
    contact_set_eta(&cm, form, P.eta_time, &e);
    cm.dt = collide_timestep(&P, &cm, r, m, 0.1);
    double deq = contact_delta_eq(&cm, r / 2), a = (2 * r - deq) / sqrt(2.0);
    double pos[39] = {0}, vel[39], om[39], rad[13], mass[13];
    int n = 1;
    for (int i = -1; i <= 1; i++)
        for (int j = -1; j <= 1; j++)
            for (int k = -1; k <= 1; k++)
                if (abs(i) + abs(j) + abs(k) == 2) { /* the 12 face-centred neighbours */
                    pos[3 * n] = i * a, pos[3 * n + 1] = j * a, pos[3 * n + 2] = k * a;
                    n++;
                }
    gsl_rng *g = rng_stream(3, "test-cluster", 0, &e);
    for (int i = 0; i < 13; i++) {
        rad[i] = r, mass[i] = m;
        for (int c = 0; c < 3; c++) {
            vel[3 * i + c] = 0.02 * (gsl_rng_uniform(g) - 0.5);
            om[3 * i + c] = 0.02 / r * (gsl_rng_uniform(g) - 0.5);
        }
    }
    gsl_rng_free(g);
    dem_params par = plain_params(cm.dt, 0.3 * r);
    par.eta_coordination = ecoord;
    par.sleep_speed = sleep_speed;
    par.sleep_time = 200 * cm.dt;
    dem_t d;
    if (dem_init(&d, 13, pos, vel, om, rad, mass, NULL, &cm, &par, &e)) return -1;
    dem_diag(&d, g0);
    *held = 0;
    double dev = 0;
    for (long s = 0; s < steps; s++) {
        dem_step(&d, &e);
        if (s % 50 == 0 || s == steps - 1) {
            dem_diag(&d, g1);
            double h = g1->ekin_trans + g1->ekin_rot + fabs(g1->e_elastic) + fabs(g1->e_adhesion);
            if (h > *held) *held = h;
            dev = fmax(dev, fabs(g1->total - g0->total));
        }
    }
    if (keep) *keep = d;
    else dem_free(&d);
    return dev / *held;
}

static void test_packing(void)
{
    dem_diag_t g0, g1;
    double held, err_paper, err_coord;
    err_paper = cluster_run("paper_dt", 0, 0, 4000, &g0, &g1, &held, NULL);
    double booked_paper =
        g1.diss[DEM_DISS_SLIDE] + g1.diss[DEM_DISS_ROLL] + g1.diss[DEM_DISS_TWIST];
    CHECK(err_paper > 1.0 && booked_paper > 2 * held,
          "the paper's eta on all 12 contacts of a packed grain is unstable: friction books "
          "%.3g x the largest energy held, budget off by %.3g of it",
          booked_paper / held, err_paper);
    err_coord = cluster_run("paper_dt", 1, 0, 4000, &g0, &g1, &held, NULL);
    double booked = g1.diss[DEM_DISS_SLIDE] + g1.diss[DEM_DISS_ROLL] + g1.diss[DEM_DISS_TWIST];
    CHECK(err_coord < 1e-3 && booked < held,
          "eta / coordination: budget closes to %.2g, friction books %.3g of the energy held",
          err_coord, booked / held);
    /* The contact-time friction (issue 14) does not remove the need: these
     * 1 um grains at 0.1 m/s sit at its calibration point (the timestep
     * 0.02 t_c(v_well)), where it equals the paper's eta, so its explicit
     * sum over 12 contacts is just as unstable; model.eta_coordination
     * stays (docs/physics.md). */
    double err_ct = cluster_run("contact_time", 0, 0, 4000, &g0, &g1, &held, NULL);
    double booked_ct = g1.diss[DEM_DISS_SLIDE] + g1.diss[DEM_DISS_ROLL] + g1.diss[DEM_DISS_TWIST];
    CHECK(err_ct > 1.0 && booked_ct > 2 * held,
          "contact-time eta without the coordination division: unstable too (friction books "
          "%.3g x the energy held)", booked_ct / held);
    err_ct = cluster_run("contact_time", 1, 0, 4000, &g0, &g1, &held, NULL);
    booked_ct = g1.diss[DEM_DISS_SLIDE] + g1.diss[DEM_DISS_ROLL] + g1.diss[DEM_DISS_TWIST];
    CHECK(err_ct < 1e-3 && booked_ct < held,
          "contact-time eta / coordination: budget closes to %.2g", err_ct);
    dem_t d;
    double err_sleep = cluster_run("paper_dt", 1, 1.5e-2, 5000, &g0, &g1, &held, &d);

    CHECK(d.nactive == 0 && d.n_slept >= 13 && d.np_list == 0 && d.na_list == 0,
          "re-freezing: every grain back at rest (%ld put to rest), the active set empty "
          "(%zu grains, %zu pairs listed)", d.n_slept, d.na_list, d.np_list);
    CHECK(g1.diss[DEM_DISS_SLEEP] > 0 && err_sleep < 1e-3 && g1.ekin_trans + g1.ekin_rot == 0.0,
          "their kinetic energy is booked (%.3g J, budget error %.2g)", g1.diss[DEM_DISS_SLEEP],
          err_sleep);
    dem_free(&d);
}

static void test_energy_stop(void)
{
    reset("paper");
    piles_t pl;
    projectiles_t pr;
    scene(&pl, &pr, 300);
    collide_input in = {&pl, 0, &pr, 1, 1.0, 0.0, 0, 0, 3, 0};
    P.t_end = 1e-7;
    P.energy_max = 1e-12;
    collide_result r;
    err_t e = {0};
    int st = collide_run(&P, &mat, &in, &r, &e);
    CHECK(st == 0 && r.status == DEM_FAIL_ENERGY && strstr(r.message, "energy budget") &&
              strstr(r.message, "model.energy_max"),
          "a budget error above model.energy_max stops the run with status 6: '%s'", r.message);
    collide_result_free(&r);
    piles_free(&pl);
    projectiles_free(&pr);
}


/* Partial list builds with departed ghosts: a ghost is searched at a fixed
 * parking place, so the builds after a departure can stay partial.  Two
 * copies of one scene, with partial builds and without, must hold the same
 * list after every step (pair for pair, in order) and the same state bit
 * for bit; ghosts are in no pair; and a live grain rising towards the
 * parking plane moves it (a full build), after which partial builds go on. */
static void test_ghost_partial(void)
{
    reset("paper");
    const double r = 1e-6, m = smass(r), R = 500e-6, skin = 0.3 * r;
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "paper", P.eta_factor, 1.0, &e);
    /* a layer of 8 x 8 grains at rest, 0.1 r apart (pairs within the skin,
     * no contact); 4 grains rising fast far above it, two alone and two in
     * contact (they depart, the pair as one piece with its inner pair);
     * another pair in contact rising slowly off a grain at rest, within its
     * skin (it departs later, when the gap has opened: the plane is placed
     * by then, so that build can be partial); two
     * side by side within the skin of each other, rising together (never
     * departed: their pair does not separate), and one sinking slowly
     * towards the layer from high above (it keeps the rebuilds coming) */
    enum { NL = 64, NR = 4, N = NL + NR + 3 + 3 };
    double pos[3 * N] = {0}, vel[3 * N] = {0}, rad[N], mass[N];
    for (int i = 0; i < NL; i++)
        pos[3 * i] = 2.1 * r * (i % 8), pos[3 * i + 1] = 2.1 * r * (i / 8), pos[3 * i + 2] = 0.0;
    const double deq = contact_delta_eq(&cm, r / 2);
    for (int i = 0; i < NR; i++) {
        pos[3 * (NL + i)] = i < 3 ? 4.0 * r * i : 8.0 * r + 2.0 * r - deq;
        pos[3 * (NL + i) + 2] = 20e-6;
        vel[3 * (NL + i) + 2] = 3.0;
    }
    const int a2 = NL + NR, s1 = NL + NR + 2;
    pos[3 * a2] = 30e-6, pos[3 * a2 + 2] = 8e-6, vel[3 * a2 + 2] = 5.0;
    pos[3 * (a2 + 1)] = 30e-6 + 2.1 * r, pos[3 * (a2 + 1) + 2] = 8e-6, vel[3 * (a2 + 1) + 2] = 5.0;
    pos[3 * s1 + 1] = -20e-6, pos[3 * s1 + 2] = 12e-6, vel[3 * s1 + 2] = -1.0;
    const int q0 = NL + NR + 3;
    pos[3 * q0] = -20e-6, pos[3 * q0 + 1] = 20e-6, pos[3 * q0 + 2] = 20e-6;
    for (int i = 1; i <= 2; i++) {
        pos[3 * (q0 + i)] = -20e-6, pos[3 * (q0 + i) + 1] = 20e-6;
        pos[3 * (q0 + i) + 2] = 20e-6 + 2.05 * r + (i - 1) * (2.0 * r - deq);
        vel[3 * (q0 + i) + 2] = 1.0;
    }
    for (int i = 0; i < N; i++) rad[i] = r, mass[i] = m;
    dem_params par = plain_params(1e-9, skin);
    par.wall_center[2] = -R; /* sets "away"; no wall contacts */
    par.wall_radius = R;
    par.neigh_partial = 0.5;
    dem_t a, b;
    CHECK(dem_init(&a, N, pos, vel, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
          "ghost scene set up (partial builds)");
    par.neigh_partial = 0.0;
    CHECK(dem_init(&b, N, pos, vel, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
          "ghost scene set up (full builds only)");
    int same = 1, clean = 1;
    long partial_at_depart = -1, partial_at_repark = -1;
    double park0 = NAN;
    size_t removed_total = 0, departures = 0;
    for (int s = 0; s < 12000 && same; s++) {
        const long built = a.rebuilds;
        same &= dem_step(&a, &e) == ERR_OK && dem_step(&b, &e) == ERR_OK;
        /* right after a rebuild, when nothing has moved since: a new
         * ghost's search place changed all the same */
        if (a.rebuilds != built) {
            double ek;
            size_t na, ra = 0, rb = 0;
            same &= dem_departed(&a, &ek, &na, &e) == ERR_OK && dem_departed(&b, &ek, &na, &e) == ERR_OK;
            same &= dem_depart(&a, 1e-6, &ra, &e) == ERR_OK && dem_depart(&b, 1e-6, &rb, &e) == ERR_OK;
            same &= ra == rb;
            removed_total += ra;
            departures += ra > 0;
            if (ra && partial_at_depart < 0) partial_at_depart = a.partial_builds;
        }
        if (a.ghost && isnan(park0)) park0 = a.park_z;
        if (!isnan(park0) && a.park_z != park0 && partial_at_repark < 0)
            partial_at_repark = a.partial_builds;
        same &= a.nl.np == b.nl.np && !memcmp(a.nl.pi, b.nl.pi, a.nl.np * sizeof *a.nl.pi) &&
                !memcmp(a.nl.pj, b.nl.pj, a.nl.np * sizeof *a.nl.pj) &&
                !memcmp(a.xr, b.xr, DEM_XR * (size_t)N * sizeof(double)) &&
                !memcmp(a.kin, b.kin, DEM_KIN * (size_t)N * sizeof(double));
        for (size_t k = 0; a.ghost && k < a.nl.np; k++)
            clean &= !a.ghost[a.id[a.nl.pi[k]]] && !a.ghost[a.id[a.nl.pj[k]]];
    }
    CHECK(same, "partial and full builds: the same list after every step and the same state "
          "bit for bit (%zu grains departed)", removed_total);
    CHECK(removed_total == NR + 2 && departures == 2,
          "the %d fast risers departed, then the slow pair (%zu grains in %zu departures); the "
          "pair rising side by side did not", NR, removed_total, departures);
    CHECK(clean, "no ghost is in a pair");
    CHECK(partial_at_depart >= 0 && partial_at_repark > partial_at_depart,
          "builds after the departure are partial (%ld partial at the departure, %ld when the "
          "parking plane moved)", partial_at_depart, partial_at_repark);
    CHECK(a.partial_builds > partial_at_repark && b.partial_builds == 0,
          "partial builds go on after the plane moved (%ld of %ld builds partial)",
          a.partial_builds, a.rebuilds);
    dem_free(&a), dem_free(&b);
}

/* Departed material (dem_departed, dem_departure_clear, dem_departure_advance):
 * which pieces count as gone for good, the path check and the free flight. */
static void test_departed(void)
{
    reset("paper");
    double r = 1e-6, m = smass(r), R = 500e-6;
    contact_model cm;
    err_t e = {0};
    contact_setup(&cm, &mat, "paper", P.eta_factor, 1.0, &e);
    cm.dt = collide_timestep(&P, &cm, r, m, 1.0);
    double deq = contact_delta_eq(&cm, r / 2);
    /* 0-1: a resting bonded pair; 2: free, rising at 1 m/s straight below
     * grain 4; 3: free, falling towards the chondrule; 4: rising at 1 m/s
     * towards grain 5 at rest just above it (a listed, closing pair); 6:
     * rising off grain 5, but still within the skin of it */
    double gap = 0.2 * r, z5 = 40e-6 + 2 * r + gap;
    double pos[21] = {0, 0, 0,   0, 0, 2 * r - deq,   0, 0, 20e-6,
                      30e-6, 0, 10e-6,   0, 0, 40e-6,   0, 0, z5,   0, 0, z5 + 2.1 * r};
    double vel[21] = {0, 0, 0,   0, 0, 0,   0, 0, 1.0,   0, 0, -1.0,   0, 0, 1.0,   0, 0, 0,
                      0, 0, 1.0};
    double rad[7] = {r, r, r, r, r, r, r}, mass[7] = {m, m, m, m, m, m, m};
    dem_params par = plain_params(cm.dt, 0.3 * r);
    par.wall_center[2] = -R; /* the chondrule centre sets "away"; no wall contacts */
    par.wall_radius = R;
    dem_t d;
    CHECK(dem_init(&d, 7, pos, vel, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
          "departure scene set up");
    double ek = -1;
    size_t na = 99;
    CHECK(dem_departed(&d, &ek, &na, &e) == ERR_OK, "dem_departed runs");
    int want[7] = {0, 0, 1, 0, 0, 0, 0}, ok = 1;
    for (size_t p = 0; p < 7; p++) ok &= d.away[p] == want[d.id[p]];
    CHECK(ok && na == 1, "only the free rising grain has departed (%zu flagged): not the bonded "
          "pair at rest, the falling grain, the pair closing in on each other, nor the grain "
          "rising within the skin of another", na);
    CHECK_CLOSE(ek, 0.5 * m, 1e-12, 0, "the departed kinetic energy is the rising grain's");
    int64_t who = -2;
    CHECK(dem_departure_clear(&d, 1e-8, &who) == 1 && who == -1,
          "a 10 nm path is clear of every grain");
    CHECK(dem_departure_clear(&d, 1e-4, &who) == 0 && who == 5,
          "a 100 um path runs into grain 5 at rest (blocker %lld; grain 4 rises as fast and "
          "stays ahead)", (long long)who);
    na = 0;
    for (size_t p = 0; p < 7; p++) na += d.away[p];
    CHECK(na == 0, "the blocked piece is no longer flagged");
    dem_departed(&d, &ek, &na, &e);
    size_t q = 0, removed = 0;
    while (d.id[q] != 2) q++;
    double z0 = DEM_Z(&d, q);
    dem_diag_t g0, g1;
    dem_diag(&d, &g0);
    CHECK(dem_depart(&d, 1e-6, &removed, &e) == ERR_OK && removed == 1, "one grain taken out");
    dem_diag(&d, &g1);
    CHECK(DEM_Z(&d, q) == z0 && d.frozen[q] == DEM_PINNED && DEM_VZ(&d, q) == 0.0 &&
          d.nactive == 6, "it is taken out: pinned at rest where it left, out of the "
          "integration (%zu active)", d.nactive);
    CHECK(fabs(g1.total - g0.total) < 1e-12 * 0.5 * m && g1.diss[DEM_DISS_DEPART] > 0.4 * m,
          "the energy budget closes: its kinetic energy is booked as departed (%.4g J of %.4g J)",
          g1.diss[DEM_DISS_DEPART], 0.5 * m);
    for (int k = 0; k < 100; k++) dem_step(&d, &e);
    CHECK(DEM_Z(&d, q) == z0, "it stays put while the rest is integrated");
    dem_depart_finish(&d);
    CHECK_CLOSE(DEM_Z(&d, q) - z0, 1e-6, 1e-9, 0, "at the end it is where its free flight "
                "takes it: 1 m/s for 1 us is 1 um");
    CHECK(DEM_VZ(&d, q) == 1.0, "with its velocity at t_end");
    dem_free(&d);
    /* caught up: 0 rises at 1 m/s, 1 below it at 3 m/s (held back: within the
     * skin of grain 2, at rest beside it, off the line) */
    {
        double pc[9] = {0, 0, 20e-6,   0, 0, 10e-6,   2.2 * r, 0, 10e-6 + 0.5 * r};
        double vc[9] = {0, 0, 1.0,   0, 0, 3.0,   0, 0, 0};
        CHECK(dem_init(&d, 3, pc, vc, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
              "catch-up scene set up");
        dem_departed(&d, &ek, &na, &e);
        int ok1 = na == 1;
        for (size_t p = 0; p < 3; p++) ok1 &= d.away[p] == (d.id[p] == 0);
        CHECK(ok1, "the upper grain has departed, the lower one (within the skin of another) not");
        CHECK(dem_departure_clear(&d, 1e-5, &who) == 0 && who == 1,
              "the faster grain behind would catch it up within 10 us: not clear (blocker "
              "%lld)", (long long)who);
        dem_free(&d);
    }
    /* a bonded pair flying off as one piece: its inner contact goes with it
     * (energy booked, no pair left in the list), and it lands rigidly */
    {
        double pb[6] = {0, 0, 20e-6,   0, 0, 20e-6 + 2 * r - deq}, vb[6] = {0, 0, 2.0, 0, 0, 2.0};
        CHECK(dem_init(&d, 2, pb, vb, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
              "flying pair set up");
        dem_diag(&d, &g0);
        dem_departed(&d, &ek, &na, &e);
        dem_depart(&d, 1e-6, &removed, &e);
        dem_diag(&d, &g1);
        CHECK(na == 2 && removed == 2 && d.nl.np == 0 && g1.contacts == 0,
              "the pair departs as one piece and leaves no pair in the list (%zu pairs)",
              d.nl.np);
        CHECK(fabs(g1.total - g0.total) < 1e-9 * fabs(g0.total),
              "the budget closes with its contact's energy booked too (%.3g J of %.3g J)",
              g1.total - g0.total, g0.total);
        dem_depart_finish(&d);
        CHECK_CLOSE(fabs(DEM_Z(&d, 1) - DEM_Z(&d, 0)), 2 * r - deq, 1e-12, 0,
                    "it lands rigidly (the same distance between the two)");
        dem_free(&d);
    }
    /* a pile grain beyond the drag radius flies on under the drag:
     * x = v tau (1 - exp(-t / tau)), v = v0 exp(-t / tau) */
    double pos1[3] = {60e-6, 0, 20e-6}, vel1[3] = {0, 0, 1.0};
    par.drag_tau = 1e-6;
    par.drag_radius = 50e-6;
    CHECK(dem_init(&d, 1, pos1, vel1, NULL, rad, mass, NULL, &cm, &par, &e) == ERR_OK,
          "drag scene set up");
    dem_departed(&d, &ek, &na, &e);
    dem_depart(&d, 2e-6, &removed, &e);
    dem_depart_finish(&d);
    CHECK(na == 1, "the lone rising pile grain has departed");
    CHECK_CLOSE(DEM_Z(&d, 0) - 20e-6, 1e-6 * (1 - exp(-2.0)), 1e-9, 0,
                "drag flight: x = v tau (1 - e^(-t/tau))");
    CHECK_CLOSE(DEM_VZ(&d, 0), exp(-2.0), 1e-12, 0, "drag flight: v = v0 e^(-t/tau)");
    dem_free(&d);
}

int main(void)
{
    test_departed();
    test_ghost_partial();
    test_packing();
    test_energy_stop();
    test_neigh();
    test_neigh_cells();
    test_lanes_exact();
    test_resting_pair();
    test_oblique();
    test_wall_and_drag();
    test_drag_rim_only();
    test_nan();
    test_threads_and_extremes();
    CHECK_DONE();
}
