/* dem: DEM with velocity Verlet on packed per-grain rows (docs/physics.md
 * and docs/engine.md describe the scheme and the data layout). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include "dem.h"
#include "unionfind.h"

/* Pairs and grains are processed in fixed chunks (a tuning constant, not
 * physics): every chunk's sums are formed in index order and the chunks are
 * added in order, so the totals do not depend on the thread count. */
#define DEM_CHUNK 256
/* Below this many grains the loops run on one thread (OpenMP start-up costs
 * more than the work; results are the same either way). */
#define DEM_OMP_MIN 2000
/* Whether a loop over n active grains runs on several threads: not below
 * DEM_OMP_MIN, nor when there is one thread (or the caller's parallel region
 * would give the loop one), so that one thread skips the OpenMP start-up and
 * the force sweep takes its one-thread path. */
static int dem_threaded(size_t n)
{
    return n > DEM_OMP_MIN && !omp_in_parallel() && omp_get_max_threads() > 1;
}
/* Moment of inertia of a solid sphere: I = (2/5) m r^2. */
static const double SPHERE_INERTIA = 0.4;

static int alloc_d(double **p, size_t n, err_t *e)
{
    *p = calloc(n ? n : 1, sizeof(double));
    return *p ? ERR_OK : err_set(e, ERR_RUNTIME, "out of memory for %zu grains", n);
}
static int alloc_u8(uint8_t **p, size_t n, err_t *e)
{
    *p = calloc(n ? n : 1, 1);
    return *p ? ERR_OK : err_set(e, ERR_RUNTIME, "out of memory for %zu grains", n);
}

/* The 5 per-grain double arrays besides the packed rows (grain_rows), for
 * allocation, freeing and permutation: the wall overlap and conservative
 * force (prev, cur) and the calm time; *count receives how many. */
static double **grain_arrays(dem_t *d, int *count)
{
    double **l[] = {&d->wd[0], &d->wd[1], &d->wg[0], &d->wg[1], &d->calm};
    const int N = (int)(sizeof l / sizeof l[0]);
    double **a = malloc(N * sizeof *a);
    if (!a) return NULL;
    for (int i = 0; i < N; i++) a[i] = (double *)l[i];
    *count = N;
    return a;
}

/* neigh_build reads the xr rows as they are: x, y, z, r. */
_Static_assert(DEM_XR == 4 && DEM_XR_X == 0 && DEM_XR_R == 3, "xr rows are neigh_build's");
/* spatial_sort's scratch holds the widest row. */
_Static_assert((int)DEM_KIN >= (int)DEM_XR && (int)DEM_KIN >= (int)DEM_REF &&
                   (int)DEM_KIN >= (int)DEM_PRED,
               "kin is the widest row");

/* The packed rows and their widths (doubles per grain). */
typedef struct {
    double **a;
    size_t w;
} grain_row;

static void grain_rows(dem_t *d, grain_row out[4])
{
    out[0] = (grain_row){&d->xr, DEM_XR};
    out[1] = (grain_row){&d->kin, DEM_KIN};
    out[2] = (grain_row){&d->ref, DEM_REF};
    out[3] = (grain_row){&d->pred, DEM_PRED};
}

static int pair_capacity(dem_t *d, size_t np, err_t *e)
{
    if (np <= d->pcap) return ERR_OK;
    size_t cap = np + np / 4 + 64;
    double **dd[] = {&d->prred,     &d->pmred,     &d->peta,     &d->pdelta[0],
                     &d->pdelta[1], &d->pfcons[0], &d->pfcons[1]};
    for (size_t i = 0; i < sizeof dd / sizeof dd[0]; i++) {
        double *q = realloc(*dd[i], cap * sizeof(double));
        if (!q) return err_set(e, ERR_RUNTIME, "out of memory for %zu pairs", cap);
        *dd[i] = q;
    }
    double *incft = realloc(d->incft, 12 * cap * sizeof(double)); /* 2 incidences x 6 */
    if (!incft) return err_set(e, ERR_RUNTIME, "out of memory for %zu pairs", cap);
    d->incft = incft;
    uint8_t *sa = realloc(d->sact, 2 * cap);
    if (!sa) return err_set(e, ERR_RUNTIME, "out of memory for %zu pairs", cap);
    d->sact = sa;
    int32_t **cl[] = {&d->wlist, &d->xlist};
    for (size_t i = 0; i < 2; i++) {
        int32_t *q = realloc(*cl[i], (cap / DEM_CHUNK + 1) * DEM_CHUNK * sizeof(int32_t));
        if (!q) return err_set(e, ERR_RUNTIME, "out of memory for %zu pairs", cap);
        *cl[i] = q;
    }
    int32_t **li[] = {&d->plist, &d->newp};
    for (size_t i = 0; i < 2; i++) {
        int32_t *q = realloc(*li[i], cap * sizeof(int32_t));
        if (!q) return err_set(e, ERR_RUNTIME, "out of memory for %zu pairs", cap);
        *li[i] = q;
    }
    uint8_t **u[] = {&d->ps[0], &d->ps[1], &d->pact, &d->pin};
    for (size_t i = 0; i < 4; i++) {
        uint8_t *q = realloc(*u[i], cap);
        if (!q) return err_set(e, ERR_RUNTIME, "out of memory for %zu pairs", cap);
        *u[i] = q;
    }
    d->pcap = cap;
    return ERR_OK;
}

static int chunk_capacity(dem_t *d, size_t nch, err_t *e)
{
    if (nch <= d->nchunk_cap) return ERR_OK;
    size_t cap = nch + 16;
    double *p = realloc(d->chunk_p, cap * DEM_NDISS * sizeof(double));
    if (!p) return err_set(e, ERR_RUNTIME, "out of memory for chunk sums");
    d->chunk_p = p;
    int64_t *f = realloc(d->chunk_first, cap * sizeof(int64_t));
    if (!f) return err_set(e, ERR_RUNTIME, "out of memory for chunk sums");
    d->chunk_first = f;
    int32_t **cn[] = {&d->chunk_nw, &d->chunk_nx};
    for (size_t i = 0; i < 2; i++) {
        int32_t *w = realloc(*cn[i], cap * sizeof(int32_t));
        if (!w) return err_set(e, ERR_RUNTIME, "out of memory for chunk sums");
        *cn[i] = w;
    }
    d->nchunk_cap = cap;
    return ERR_OK;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return (x > y) - (x < y);
}

typedef struct {
    int64_t cx, cy, cz;
    int64_t id;
    size_t at;
} sort_key;

static int cmp_key(const void *a, const void *b)
{
    const sort_key *p = a, *q = b;
    if (p->cz != q->cz) return p->cz < q->cz ? -1 : 1;
    if (p->cy != q->cy) return p->cy < q->cy ? -1 : 1;
    if (p->cx != q->cx) return p->cx < q->cx ? -1 : 1;
    return (p->id > q->id) - (p->id < q->id);
}

/* Reorder the grains by cell (z, y, x): neighbours sit close in memory. */
static int spatial_sort(dem_t *d, err_t *e)
{
    size_t n = d->n;
    sort_key *k = malloc(n * sizeof *k);
    double *tmp = malloc(DEM_KIN * n * sizeof *tmp); /* the widest row */
    int64_t *ti = malloc(n * sizeof *ti);
    uint8_t *tu = malloc(n);
    int na = 0;
    double **arr = grain_arrays(d, &na);
    if (!k || !tmp || !ti || !tu || !arr) {
        free(k), free(tmp), free(ti), free(tu), free(arr);
        return err_set(e, ERR_RUNTIME, "out of memory for the spatial sort");
    }
    for (size_t i = 0; i < n; i++) {
        neigh_cell_of(d->cell, DEM_X(d, i), DEM_Y(d, i), DEM_Z(d, i), &k[i].cx, &k[i].cy, &k[i].cz);
        k[i].id = d->id[i];
        k[i].at = i;
    }
    qsort(k, n, sizeof *k, cmp_key);
    for (int a = 0; a < na; a++) {
        double *v = *(double **)arr[a];
        for (size_t i = 0; i < n; i++) tmp[i] = v[k[i].at];
        memcpy(v, tmp, n * sizeof *tmp);
    }
    grain_row rows[4];
    grain_rows(d, rows);
    for (int a = 0; a < 4; a++) {
        const size_t w = rows[a].w;
        double *g = *rows[a].a;
        for (size_t i = 0; i < n; i++) memcpy(tmp + w * i, g + w * k[i].at, w * sizeof *g);
        memcpy(g, tmp, w * n * sizeof *g);
    }
    for (size_t i = 0; i < n; i++) ti[i] = d->id[k[i].at];
    memcpy(d->id, ti, n * sizeof *ti);
    uint8_t *u[] = {d->origin, d->wstate[0], d->wstate[1], d->wact, d->frozen};
    for (int a = 0; a < 5; a++) { /* (wnear is set after the sort) */
        if (!u[a]) continue;
        for (size_t i = 0; i < n; i++) tu[i] = u[a][k[i].at];
        memcpy(u[a], tu, n);
    }
    free(k), free(tmp), free(ti), free(tu), free(arr);
    return ERR_OK;
}

static inline uint64_t pair_key(int64_t a, int64_t b)
{
    return a < b ? ((uint64_t)a << 32) | (uint64_t)b : ((uint64_t)b << 32) | (uint64_t)a;
}

static int cmp_i32(const void *a, const void *b)
{
    int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* The active set from scratch (after a list build or a freeze): the active
 * grains and every pair with an active grain, in index order. */
static void active_rebuild(dem_t *d)
{
    const uint8_t *fz = d->frozen;
    d->na_list = d->na_dead = 0;
    for (size_t p = 0; p < d->n; p++) {
        d->ain[p] = (uint8_t)(!fz || !fz[p]);
        if (d->ain[p]) d->alist[d->na_list++] = (int32_t)p;
    }
    d->np_list = d->np_dead = 0;
    for (size_t k = 0; k < d->nl.np; k++) {
        int32_t i = d->nl.pi[k], j = d->nl.pj[k];
        d->pin[k] = (uint8_t)(!fz || !fz[i] || !fz[j]);
        if (d->pin[k]) d->plist[d->np_list++] = (int32_t)k;
    }
    /* coordination numbers of every grain (active ones are recounted by each
     * force sweep; frozen ones keep theirs: a contact made or broken wakes them) */
    double *const pred = d->pred;
    for (size_t p = 0; p < d->n; p++) pred[DEM_PRED * p + DEM_PRED_NC] = 0.0;
    for (size_t k = 0; k < d->nl.np; k++)
        if (d->pact[k]) {
            pred[DEM_PRED * (size_t)d->nl.pi[k] + DEM_PRED_NC] += 1.0;
            pred[DEM_PRED * (size_t)d->nl.pj[k] + DEM_PRED_NC] += 1.0;
        }
    for (size_t p = 0; p < d->n; p++)
        if (d->wact[p] & 1) pred[DEM_PRED * p + DEM_PRED_NC] += 1.0;
}

/* Merge the m entries of b (any order, none in a) into the ascending list a
 * of *len entries (room for *len + m): the active set stays in index order,
 * so every loop visits grains and pairs in the order of a full sweep. */
static void merge_sorted(int32_t *a, size_t *len, int32_t *b, size_t m)
{
    if (!m) return;
    qsort(b, m, sizeof *b, cmp_i32);
    size_t i = *len, j = m, w = *len + m;
    while (j > 0) {
        if (i > 0 && a[i - 1] > b[j - 1]) a[--w] = a[--i];
        else a[--w] = b[--j];
    }
    *len += m;
}

/* Drop the entries at rest from the active lists once they are half dead. */
static void active_compact(dem_t *d)
{
    const uint8_t *fz = d->frozen;
    if (d->na_dead > 0 && 2 * d->na_dead > d->na_list) {
        size_t w = 0;
        for (size_t a = 0; a < d->na_list; a++) {
            int32_t p = d->alist[a];
            if (fz[p]) d->ain[p] = 0;
            else d->alist[w++] = p;
        }
        d->na_list = w;
        d->na_dead = 0;
    }
    if (d->np_dead > 0 && 2 * d->np_dead > d->np_list) {
        size_t w = 0;
        for (size_t a = 0; a < d->np_list; a++) {
            int32_t k = d->plist[a];
            if (fz[d->nl.pi[k]] && fz[d->nl.pj[k]]) d->pin[k] = 0;
            else d->plist[w++] = k;
        }
        d->np_list = w;
        d->np_dead = 0;
    }
}

/* Rebuild the pair list at the current positions; the pairs' previous
 * overlaps come from the positions before the last drift, their states
 * (bonds) carry over by the grains' original ids. */
static int build_list(dem_t *d, err_t *e)
{
    int o = d->cur;
    uint64_t *bonds = NULL;
    size_t nb = 0;
    int stateful = d->cm.law->reach(&d->cm, 1.0) > 0.0 || d->reach_max > 0.0;
    if (stateful && d->nl.np) {
        bonds = malloc(d->nl.np * sizeof *bonds);
        if (!bonds) return err_set(e, ERR_RUNTIME, "out of memory for bonds");
        for (size_t k = 0; k < d->nl.np; k++)
            if (d->ps[o][k]) bonds[nb++] = pair_key(d->id[d->nl.pi[k]], d->id[d->nl.pj[k]]);
        qsort(bonds, nb, sizeof *bonds, cmp_u64);
    }
    /* A partial build (neigh_update) needs the grains' order and the scene
     * of the last build: not after a spatial sort; a ghost's search place
     * (its parking place, below) counts as moved when it changed */
    int partial = d->par.neigh_partial > 0.0 && d->nl.built;
    if (d->par.sort_every > 0 && d->rebuilds % d->par.sort_every == 0) {
        partial = 0;
        int st = spatial_sort(d, e);
        if (st) {
            free(bonds);
            return st;
        }
    }
    if (partial) {
        size_t nm = 0;
        for (size_t p = 0; p < d->n; p++) {
            d->nmoved[p] = (uint8_t)(DEM_X(d, p) != DEM_X0(d, p) || DEM_Y(d, p) != DEM_Y0(d, p) ||
                                     DEM_Z(d, p) != DEM_Z0(d, p) ||
                                     (d->ghost && d->ghost[d->id[p]] != d->parked[p]));
            nm += d->nmoved[p];
        }
        partial = (double)nm <= d->par.neigh_partial * (double)d->n;
    }
    /* ghosts (dem_depart) are out of the scene: for the search they sit
     * in a parking plane above it, each at its own place (by original
     * index, a pitch apart, so none is within reach of another), then go
     * back to where they left.  The plane stays where it is while every
     * grain is at least a pitch below it (grains move less than half a
     * skin between builds), so that a ghost's search place does not change
     * and a partial build can follow; otherwise it is raised by the scene's
     * height, and the build is full. */
    double *gpos = NULL;
    size_t ng = 0;
    if (d->ghost) {
        for (size_t p = 0; p < d->n; p++) ng += d->ghost[d->id[p]];
        gpos = malloc((3 * ng + 1) * sizeof *gpos);
        if (!gpos) {
            free(bonds);
            return err_set(e, ERR_RUNTIME, "out of memory for %zu departed grains", ng);
        }
        double zmax = -INFINITY, zmin = INFINITY, rmax = 0.0;
        for (size_t p = 0; p < d->n; p++) {
            if (DEM_Z(d, p) > zmax) zmax = DEM_Z(d, p);
            if (DEM_Z(d, p) < zmin) zmin = DEM_Z(d, p);
            if (DEM_R(d, p) > rmax) rmax = DEM_R(d, p);
        }
        const double pitch = 2.0 * (2.0 * rmax + d->par.skin + d->reach_max);
        if (!(d->park_z >= zmax + pitch)) {
            d->park_z = zmax + pitch + (zmax - zmin);
            partial = 0;
        }
        const size_t row = (size_t)ceil(sqrt((double)d->n));
        size_t g = 0;
        for (size_t p = 0; p < d->n; p++) {
            if (!d->ghost[d->id[p]]) continue;
            gpos[3 * g] = DEM_X(d, p), gpos[3 * g + 1] = DEM_Y(d, p), gpos[3 * g + 2] = DEM_Z(d, p);
            const size_t id = (size_t)d->id[p];
            DEM_X(d, p) = pitch * (double)(id % row), DEM_Y(d, p) = pitch * (double)(id / row);
            DEM_Z(d, p) = d->park_z;
            g++;
        }
    }
    int st = partial ? neigh_update(&d->nl, d->n, d->xr, d->nmoved, d->cell,
                                    d->par.skin + d->reach_max, e)
                     : neigh_build(&d->nl, d->n, d->xr, d->cell, d->par.skin + d->reach_max, e);
    d->partial_builds += partial;
    if (gpos) {
        size_t g = 0;
        for (size_t p = 0; p < d->n; p++) {
            if (!d->ghost[d->id[p]]) continue;
            DEM_X(d, p) = gpos[3 * g], DEM_Y(d, p) = gpos[3 * g + 1], DEM_Z(d, p) = gpos[3 * g + 2];
            g++;
        }
        free(gpos);
        for (size_t p = 0; p < d->n; p++) d->parked[p] = d->ghost[d->id[p]];
    }
    if (!st) st = pair_capacity(d, d->nl.np, e);
    if (st) {
        free(bonds);
        return st;
    }
    for (size_t k = 0; k < d->nl.np; k++) {
        int32_t i = d->nl.pi[k], j = d->nl.pj[k];
        d->prred[k] = DEM_R(d, i) * DEM_R(d, j) / (DEM_R(d, i) + DEM_R(d, j));
        d->pmred[k] = DEM_M(d, i) * DEM_M(d, j) / (DEM_M(d, i) + DEM_M(d, j));
        d->peta[k] = d->cm.friction ? contact_eta(&d->cm, d->prred[k], d->pmred[k]) : 0.0;
        double ex = DEM_XP(d, i) - DEM_XP(d, j), ey = DEM_YP(d, i) - DEM_YP(d, j),
               ez = DEM_ZP(d, i) - DEM_ZP(d, j);
        double dl = DEM_R(d, i) + DEM_R(d, j) - sqrt(ex * ex + ey * ey + ez * ez);
        int s = 0;
        if (nb) {
            uint64_t key = pair_key(d->id[i], d->id[j]);
            s = bsearch(&key, bonds, nb, sizeof key, cmp_u64) != NULL;
        }
        d->pdelta[o][k] = d->pdelta[o ^ 1][k] = dl;
        d->ps[o][k] = d->ps[o ^ 1][k] = (uint8_t)s;
        d->pfcons[o][k] =
            contact_active(dl, s) ? d->cm.law->fcons(&d->cm, dl, d->prred[k], s) : 0.0;
        d->pfcons[o ^ 1][k] = d->pfcons[o][k];
        /* both buffers and the activity hold the contact: pairs of frozen
         * grains are not evaluated (compute_forces overwrites the rest) */
        d->pact[k] = (uint8_t)contact_active(dl, s);
    }
    free(bonds);
    for (size_t p = 0; p < d->n; p++)
        DEM_X0(d, p) = DEM_X(d, p), DEM_Y0(d, p) = DEM_Y(d, p), DEM_Z0(d, p) = DEM_Z(d, p);
    if (d->par.wall) {
        /* Grains that may come within the wall test's margin before the next
         * build: a grain moves less than skin / 2 between builds, so one
         * farther than margin + skin now fails grain_chunk's distance test at
         * every step until then, and is not tested. */
        const double *wc = d->par.wall_center, wr = d->par.wall_radius;
        const double margin = d->par.skin + d->reach_max;
        for (size_t p = 0; p < d->n; p++) {
            double ex = DEM_X(d, p) - wc[0], ey = DEM_Y(d, p) - wc[1], ez = DEM_Z(d, p) - wc[2];
            double far = wr + DEM_R(d, p) + margin + d->par.skin;
            d->wnear[p] = ex * ex + ey * ey + ez * ez < far * far || d->wstate[o][p];
        }
    }
    d->rebuilds++;
    active_rebuild(d);
    size_t nch = (d->nl.np + DEM_CHUNK - 1) / DEM_CHUNK + (d->n + DEM_CHUNK - 1) / DEM_CHUNK;
    return chunk_capacity(d, nch, e);
}

static inline void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* One contact between grain i (velocity vi, spin wi, radius ri) and a
 * partner (vj, wj, rj; the wall has zero velocity and spin) along n. */
static inline __attribute__((always_inline)) void
one_contact(const contact_model *cm, double delta, double rred, double mred, double eta,
            double share, int s,
            const double *n, const double *vi, const double *wi, double ri, const double *vj,
            const double *wj, double rj, contact_out *out, double *force, double *ti, double *tj)
{
    contact_in in;
    double vr[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
    double vrn = vr[0] * n[0] + vr[1] * n[1] + vr[2] * n[2];
    double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    double wsum[3] = {ai * wi[0] + aj * wj[0], ai * wi[1] + aj * wj[1], ai * wi[2] + aj * wj[2]};
    double wxn[3];
    cross3(wsum, n, wxn);
    double vc[3] = {vr[0] - wxn[0], vr[1] - wxn[1], vr[2] - wxn[2]};
    double vcn = vc[0] * n[0] + vc[1] * n[1] + vc[2] * n[2];
    double om[3] = {wi[0] - wj[0], wi[1] - wj[1], wi[2] - wj[2]};
    double oxn[3];
    cross3(om, n, oxn);
    in.delta = delta;
    in.rred = rred;
    in.mred = mred;
    in.vn = -vrn;
    for (int c = 0; c < 3; c++) {
        in.vt[c] = vc[c] - vcn * n[c];
        in.vr[c] = rred * oxn[c];
    }
    in.vtw = rred * (om[0] * n[0] + om[1] * n[1] + om[2] * n[2]);
    in.state = s;
    in.share = share;
    in.eta = eta;
    if (cm->law->force_inline) contact_paper_force(cm, &in, out);
    else cm->law->force(cm, &in, out);
    double nxf[3], nxr[3];
    cross3(n, out->ft, nxf);
    cross3(n, out->fr, nxr);
    for (int c = 0; c < 3; c++) {
        force[c] = out->fn * n[c] + out->ft[c];
        double roll = rred * nxr[c], twist = rred * out->ftw * n[c];
        ti[c] = -ai * nxf[c] + roll + twist;
        tj[c] = -aj * nxf[c] - roll - twist;
    }
}

/* ---- the pair loop in lanes ----
 * A block of up to DEM_LANES pairs is taken in three passes: the distances
 * (a straight-line loop of square roots), the per-pair bookkeeping in pair
 * order (states, crossings, wakes), and the forces of the block's active
 * contacts.  For the paper-family laws (contact_law.force_inline) the forces
 * run as straight-line loops over the lanes that the compiler turns into SIMD
 * (target_clones picks AVX-512, AVX2 or SSE4 when the program starts; plain
 * x86-64 runs them one lane at a time).  Every lane does the kinematics of
 * one_contact in the same order and then runs the very pieces of the law that
 * contact_paper_force runs (src/contact/contact.h: the law is written once),
 * and ISO C mode forbids contraction into FMA: the results are those of the
 * scalar law bit for bit, whatever the vector width (docs/engine.md,
 * Performance; tests/test_dem.c checks it).  The powers are summed afterwards in pair
 * order, so the chunk sums are unchanged too. */
#define DEM_LANES 64
/* How many pairs ahead the pair loop prefetches the grains' rows. */
#define DEM_PREFETCH 8
/* How many grains ahead the grain loop prefetches their pair forces. */
#define DEM_GRAIN_AHEAD 4
#ifndef DEM_SIMD /* (a build may pin one target, e.g. to check it against the scalar law) */
#define DEM_SIMD                                                                                   \
    __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "arch=x86-64-v2", "default")))
#endif

typedef struct {
    int n;                                      /* 1, lanes in use */
    int32_t k[DEM_LANES];                       /* 1, pair index */
    int s[DEM_LANES];                           /* 1, pair state */
    double ex[DEM_LANES], ey[DEM_LANES], ez[DEM_LANES]; /* m, x_i - x_j */
    double dist[DEM_LANES], delta[DEM_LANES];   /* m */
    double rred[DEM_LANES], mred[DEM_LANES];    /* m, kg */
    double eta[DEM_LANES];                      /* kg/s, friction regularisation (contact_eta) */
    double ri[DEM_LANES], rj[DEM_LANES];        /* m */
    double nc[DEM_LANES];                       /* 1, larger coordination number */
    double vix[DEM_LANES], viy[DEM_LANES], viz[DEM_LANES]; /* m/s, predicted */
    double vjx[DEM_LANES], vjy[DEM_LANES], vjz[DEM_LANES];
    double wix[DEM_LANES], wiy[DEM_LANES], wiz[DEM_LANES]; /* rad/s, predicted */
    double wjx[DEM_LANES], wjy[DEM_LANES], wjz[DEM_LANES];
    /* results */
    double fx[DEM_LANES], fy[DEM_LANES], fz[DEM_LANES];    /* N, on i */
    double tix[DEM_LANES], tiy[DEM_LANES], tiz[DEM_LANES]; /* N m, on i */
    double tjx[DEM_LANES], tjy[DEM_LANES], tjz[DEM_LANES]; /* N m, on j */
    double fcons[DEM_LANES];                    /* N */
    double pdamp[DEM_LANES], pslide[DEM_LANES], proll[DEM_LANES], ptwist[DEM_LANES]; /* W */
} dem_lanes;

/* dist = |x_i - x_j|, delta = (r_i + r_j) - dist, lane by lane. */
DEM_SIMD static void lanes_distance(int n, const double *ex, const double *ey, const double *ez,
                                    const double *rs, double *dist, double *delta)
{
    for (int l = 0; l < n; l++) {
        dist[l] = sqrt(ex[l] * ex[l] + ey[l] * ey[l] + ez[l] * ez[l]);
        delta[l] = rs[l] - dist[l];
    }
}

/* one_contact with contact_paper_force for every lane: the kinematics are
 * one_contact's expressions in its order, the law is contact.h's pieces
 * (contact_paper_normal, contact_paper_friction), the very code of the
 * scalar path. */
static inline __attribute__((always_inline)) void lanes_paper_law(const contact_model *cm,
                                                                  int ecoord, dem_lanes *b,
                                                                  const int fric)
{
    const contact_paper_k k = contact_paper_constants(cm);
    const int n = b->n;
    for (int l = 0; l < n; l++) {
        const double dist = b->dist[l], delta = b->delta[l], rred = b->rred[l];
        const double nx = b->ex[l] / dist, ny = b->ey[l] / dist, nz = b->ez[l] / dist;
        /* 1 / nc in every lane, kept where it applies */
        const double nc = b->nc[l];
        const double share = contact_pick(ecoord & (nc > 1.0), 1.0 / nc, 1.0);
        /* one_contact: relative velocities at the contact */
        const double vrx = b->vix[l] - b->vjx[l], vry = b->viy[l] - b->vjy[l],
                     vrz = b->viz[l] - b->vjz[l];
        const double vrn = vrx * nx + vry * ny + vrz * nz;
        const double ai = b->ri[l] - 0.5 * delta, aj = b->rj[l] - 0.5 * delta;
        const double sx = ai * b->wix[l] + aj * b->wjx[l], sy = ai * b->wiy[l] + aj * b->wjy[l],
                     sz = ai * b->wiz[l] + aj * b->wjz[l];
        const double wxnx = sy * nz - sz * ny, wxny = sz * nx - sx * nz, wxnz = sx * ny - sy * nx;
        const double vcx = vrx - wxnx, vcy = vry - wxny, vcz = vrz - wxnz;
        const double vcn = vcx * nx + vcy * ny + vcz * nz;
        const double omx = b->wix[l] - b->wjx[l], omy = b->wiy[l] - b->wjy[l],
                     omz = b->wiz[l] - b->wjz[l];
        const double oxnx = omy * nz - omz * ny, oxny = omz * nx - omx * nz,
                     oxnz = omx * ny - omy * nx;
        const double vn = -vrn;
        const double vtx = vcx - vcn * nx, vty = vcy - vcn * ny, vtz = vcz - vcn * nz;
        const double vlx = rred * oxnx, vly = rred * oxny, vlz = rred * oxnz;
        const double vtw = rred * (omx * nx + omy * ny + omz * nz);
        /* the law: contact_paper_normal, contact_paper_friction */
        double fn, sd, fadh;
        contact_paper_normal(&k, delta, rred, vn, &fn, &b->fcons[l], &b->pdamp[l], &sd, &fadh);
        double ftx = 0.0, fty = 0.0, ftz = 0.0, frx = 0.0, fry = 0.0, frz = 0.0, ftw = 0.0;
        double ps = 0.0, pr = 0.0, pt = 0.0;
        if (fric)
            contact_paper_friction(&k, b->eta[l], share, rred, sd, fadh, vtx, vty, vtz, vlx, vly,
                                   vlz, vtw, &ftx, &fty, &ftz, &frx, &fry, &frz, &ftw, &ps, &pr,
                                   &pt);
        b->pslide[l] = ps;
        b->proll[l] = pr;
        b->ptwist[l] = pt;
        /* one_contact: force and torques */
        const double nxfx = ny * ftz - nz * fty, nxfy = nz * ftx - nx * ftz,
                     nxfz = nx * fty - ny * ftx;
        const double nxrx = ny * frz - nz * fry, nxry = nz * frx - nx * frz,
                     nxrz = nx * fry - ny * frx;
        b->fx[l] = fn * nx + ftx;
        b->fy[l] = fn * ny + fty;
        b->fz[l] = fn * nz + ftz;
        const double rx = rred * nxrx, ry = rred * nxry, rz = rred * nxrz;
        const double tw = rred * ftw, twx = tw * nx, twy = tw * ny, twz = tw * nz;
        b->tix[l] = -ai * nxfx + rx + twx;
        b->tiy[l] = -ai * nxfy + ry + twy;
        b->tiz[l] = -ai * nxfz + rz + twz;
        b->tjx[l] = -aj * nxfx - rx - twx;
        b->tjy[l] = -aj * nxfy - ry - twy;
        b->tjz[l] = -aj * nxfz - rz - twz;
    }
}

/* The law with friction or without (a constant in each loop, so that no
 * branch is left in the loop body for the vectorizer). */
DEM_SIMD static void lanes_paper(const contact_model *cm, int ecoord, dem_lanes *b)
{
    if (cm->friction) lanes_paper_law(cm, ecoord, b, 1);
    else lanes_paper_law(cm, ecoord, b, 0);
}

/* The forces of every lane: the paper-family laws in SIMD, any other law one
 * contact at a time through its row of the table. */
static void lanes_force(const contact_model *cm, int ecoord, dem_lanes *b)
{
    if (cm->law->force_inline) {
        lanes_paper(cm, ecoord, b);
        return;
    }
    for (int l = 0; l < b->n; l++) {
        const double dist = b->dist[l];
        double nv[3] = {b->ex[l] / dist, b->ey[l] / dist, b->ez[l] / dist};
        double vi[3] = {b->vix[l], b->viy[l], b->viz[l]}, vj[3] = {b->vjx[l], b->vjy[l], b->vjz[l]};
        double wi[3] = {b->wix[l], b->wiy[l], b->wiz[l]}, wj[3] = {b->wjx[l], b->wjy[l], b->wjz[l]};
        double share = ecoord && b->nc[l] > 1.0 ? 1.0 / b->nc[l] : 1.0, f[3], ti[3], tj[3];
        contact_out out;
        one_contact(cm, b->delta[l], b->rred[l], b->mred[l], b->eta[l], share, b->s[l], nv, vi,
                    wi, b->ri[l],
                    vj, wj, b->rj[l], &out, f, ti, tj);
        b->fx[l] = f[0], b->fy[l] = f[1], b->fz[l] = f[2];
        b->tix[l] = ti[0], b->tiy[l] = ti[1], b->tiz[l] = ti[2];
        b->tjx[l] = tj[0], b->tjy[l] = tj[1], b->tjz[l] = tj[2];
        b->fcons[l] = out.fcons;
        b->pdamp[l] = out.p_damp, b->pslide[l] = out.p_slide;
        b->proll[l] = out.p_roll, b->ptwist[l] = out.p_twist;
    }
}

/* A contact's state after this step's move to overlap delta (from state s0
 * at overlap dprev): *s the state, *act whether forces act; returns 1 when
 * the force regime changed (contact made or broken, bond formed or broken:
 * the jump correction's cue). */
static inline int regime(const contact_model *cm, int stateful, double delta, double rred, int s0,
                         double dprev, int *s, int *act)
{
    *s = stateful ? cm->law->state(cm, delta, rred, s0) : 0;
    *act = contact_active(delta, *s);
    int ro = (dprev > 0.0) | (s0 << 1), rn = (delta > 0.0) | (*s << 1);
    return ro != rn;
}

/* One chunk of the pair loop: forces of the active set's pairs into the
 * grains' sums (direct) or incidence slots, the chunk's dissipated power, the
 * first pile-projectile contact, grains to wake; in blocks of DEM_LANES. */
static void pair_chunk(dem_t *d, size_t ch, int direct)
{
    const int o = d->cur, c = o ^ 1;
    const contact_model *cm = &d->cm;
    const size_t np = d->np_list; /* pairs with an active grain */
    const int32_t *plist = d->plist;
    const int stateful = d->reach_max > 0.0;
    const uint8_t *fz = d->frozen;
    const double wake2 = d->par.wake_speed * d->par.wake_speed;
    const int ecoord = d->par.eta_coordination;
    /* the arrays, read once (the byte-sized stores below could alias d) */
    const double *const xr = d->xr, *const pred = d->pred;
    const double *const prred = d->prred, *const pmred = d->pmred, *const peta = d->peta;
    const int32_t *const pi = d->nl.pi, *const pj = d->nl.pj;
    const double *const pdo = d->pdelta[o];
    double *const pdc = d->pdelta[c], *const pgc = d->pfcons[c];
    const int32_t *const slot = d->nl.slot;
    double *const incft = d->incft, *const acc = d->acc;
    const uint8_t *const pso = d->ps[o], *const origin = d->origin;
    uint8_t *const psc = d->ps[c], *const pact = d->pact;
    uint8_t *const sact = d->sact;
    int32_t *const wl = d->wlist + ch * DEM_CHUNK, *const xl = d->xlist + ch * DEM_CHUNK;
    double P[DEM_NDISS] = {0};
    int64_t first = -1;
    int32_t nw = 0, nx = 0;
    dem_lanes b;
    /* the block's pairs before the distance pass */
    int32_t bk[DEM_LANES], bi[DEM_LANES], bj[DEM_LANES];
    double bex[DEM_LANES], bey[DEM_LANES], bez[DEM_LANES], brs[DEM_LANES];
    double bdist[DEM_LANES], bdelta[DEM_LANES];
    const size_t k0 = ch * DEM_CHUNK;
    const size_t k1 = (ch + 1) * DEM_CHUNK < np ? (ch + 1) * DEM_CHUNK : np;
    for (size_t kb = k0; kb < k1; kb += DEM_LANES) {
        const size_t ke = kb + DEM_LANES < k1 ? kb + DEM_LANES : k1;
        int m = 0;
        for (size_t kk = kb; kk < ke; kk++) {
            const int32_t k = plist[kk], i = pi[k], j = pj[k];
            if (kk + DEM_PREFETCH < k1) { /* the rows this loop reads a few pairs on */
                const int32_t kf = plist[kk + DEM_PREFETCH];
                __builtin_prefetch(xr + DEM_XR * (size_t)pj[kf]);
                __builtin_prefetch(xr + DEM_XR * (size_t)pi[kf]);
            }
            /* both at rest: the contact stands (both buffers hold it, see
             * dem_freeze and build_list), no force is evaluated */
            if (fz && fz[i] && fz[j]) continue;
            __builtin_prefetch(pred + DEM_PRED * (size_t)i); /* read below if in contact */
            __builtin_prefetch(pred + DEM_PRED * (size_t)j);
            const double *gi = xr + DEM_XR * (size_t)i, *gj = xr + DEM_XR * (size_t)j;
            bk[m] = k, bi[m] = i, bj[m] = j;
            bex[m] = gi[DEM_XR_X] - gj[DEM_XR_X];
            bey[m] = gi[DEM_XR_Y] - gj[DEM_XR_Y];
            bez[m] = gi[DEM_XR_Z] - gj[DEM_XR_Z];
            brs[m] = gi[DEM_XR_R] + gj[DEM_XR_R];
            m++;
        }
        lanes_distance(m, bex, bey, bez, brs, bdist, bdelta);
        b.n = 0;
        for (int q = 0; q < m; q++) {
            const int32_t k = bk[q], i = bi[q], j = bj[q];
            const double delta = bdelta[q], rred = prred[k];
            int s, act;
            const int crossed = regime(cm, stateful, delta, rred, pso[k], pdo[k], &s, &act);
            pdc[k] = delta;
            psc[k] = (uint8_t)s;
            pact[k] = (uint8_t)act;
            if (!direct) sact[slot[2 * k]] = sact[slot[2 * k + 1]] = (uint8_t)act;
            if (crossed) xl[nx++] = k; /* for the jump correction, in pair order */
            if (fz && (fz[i] == DEM_FROZEN || fz[j] == DEM_FROZEN) && (act || crossed)) {
                /* wake the frozen one on a contact made or broken, or when
                 * the active one touching it is fast */
                const double *va = pred + DEM_PRED * (size_t)(fz[i] ? j : i);
                double v2 = va[DEM_PRED_VX] * va[DEM_PRED_VX] + va[DEM_PRED_VY] * va[DEM_PRED_VY] +
                            va[DEM_PRED_VZ] * va[DEM_PRED_VZ];
                if (crossed || v2 > wake2) wl[nw++] = fz[i] ? i : j;
            }
            if (!act) {
                pgc[k] = 0.0;
                continue;
            }
            const int l = b.n++;
            b.k[l] = k, b.s[l] = s;
            b.ex[l] = bex[q], b.ey[l] = bey[q], b.ez[l] = bez[q];
            b.dist[l] = bdist[q], b.delta[l] = delta;
            b.rred[l] = rred, b.mred[l] = pmred[k], b.eta[l] = peta[k];
            b.ri[l] = xr[DEM_XR * (size_t)i + DEM_XR_R];
            b.rj[l] = xr[DEM_XR * (size_t)j + DEM_XR_R];
            const double *vi = pred + DEM_PRED * (size_t)i, *vj = pred + DEM_PRED * (size_t)j;
            b.nc[l] = vi[DEM_PRED_NC] > vj[DEM_PRED_NC] ? vi[DEM_PRED_NC] : vj[DEM_PRED_NC];
            b.vix[l] = vi[DEM_PRED_VX], b.viy[l] = vi[DEM_PRED_VY], b.viz[l] = vi[DEM_PRED_VZ];
            b.vjx[l] = vj[DEM_PRED_VX], b.vjy[l] = vj[DEM_PRED_VY], b.vjz[l] = vj[DEM_PRED_VZ];
            b.wix[l] = vi[DEM_PRED_WX], b.wiy[l] = vi[DEM_PRED_WY], b.wiz[l] = vi[DEM_PRED_WZ];
            b.wjx[l] = vj[DEM_PRED_WX], b.wjy[l] = vj[DEM_PRED_WY], b.wjz[l] = vj[DEM_PRED_WZ];
            if (origin[i] != origin[j] && (first < 0 || (int64_t)k < first)) first = (int64_t)k;
        }
        lanes_force(cm, ecoord, &b);
        /* one thread (direct): each pair is added to both grains' sums at
         * once, in pair order, which is the order the incidence slots would
         * be summed in.  The pairs come sorted by their grain i, and no pair
         * of i's run has i as its j, so i's sum stays in registers for the
         * run (loaded at its start, stored at its end). */
        int32_t ri = -1;
        double r0 = 0.0, r1 = 0.0, r2 = 0.0, r3 = 0.0, r4 = 0.0, r5 = 0.0, r6 = 0.0;
        for (int l = 0; l < b.n; l++) { /* in pair order */
            const size_t k = (size_t)b.k[l];
            if (direct) {
                if (pi[k] != ri) {
                    if (ri >= 0) {
                        double *a = acc + DEM_ACC * (size_t)ri;
                        a[0] = r0, a[1] = r1, a[2] = r2, a[3] = r3, a[4] = r4, a[5] = r5, a[6] = r6;
                    }
                    ri = pi[k];
                    const double *a = acc + DEM_ACC * (size_t)ri;
                    r0 = a[0], r1 = a[1], r2 = a[2], r3 = a[3], r4 = a[4], r5 = a[5], r6 = a[6];
                }
                r0 += b.fx[l], r1 += b.fy[l], r2 += b.fz[l];
                r3 += b.tix[l], r4 += b.tiy[l], r5 += b.tiz[l];
                r6 += 1.0;
                double *aj = acc + DEM_ACC * (size_t)pj[k];
                aj[0] += -b.fx[l], aj[1] += -b.fy[l], aj[2] += -b.fz[l];
                aj[3] += b.tjx[l], aj[4] += b.tjy[l], aj[5] += b.tjz[l];
                aj[6] += 1.0;
            } else {
                /* the force and torque on each grain at its incidence slot
                 * (on j the force is -f: a - b and a + (-b) round alike) */
                double *si = incft + 6 * (size_t)slot[2 * k],
                       *sj = incft + 6 * (size_t)slot[2 * k + 1];
                si[0] = b.fx[l], si[1] = b.fy[l], si[2] = b.fz[l];
                si[3] = b.tix[l], si[4] = b.tiy[l], si[5] = b.tiz[l];
                sj[0] = -b.fx[l], sj[1] = -b.fy[l], sj[2] = -b.fz[l];
                sj[3] = b.tjx[l], sj[4] = b.tjy[l], sj[5] = b.tjz[l];
            }
            pgc[k] = b.fcons[l];
            P[DEM_DISS_NORMAL] += b.pdamp[l];
            P[DEM_DISS_SLIDE] += b.pslide[l];
            P[DEM_DISS_ROLL] += b.proll[l];
            P[DEM_DISS_TWIST] += b.ptwist[l];
        }
        if (ri >= 0) {
            double *a = acc + DEM_ACC * (size_t)ri;
            a[0] = r0, a[1] = r1, a[2] = r2, a[3] = r3, a[4] = r4, a[5] = r5, a[6] = r6;
        }
    }
    memcpy(d->chunk_p + ch * DEM_NDISS, P, sizeof P);
    d->chunk_first[ch] = first;
    d->chunk_nw[ch] = nw;
    d->chunk_nx[ch] = nx;
}

/* One chunk of the grain loop: each active grain's force and torque summed
 * in pair order, its wall contact and drag, the closing half-kick; in blocks
 * of DEM_LANES grains, whose wall contacts go through the lanes like the
 * pairs' (the wall is a partner at rest: zero velocity and spin). */
static void grain_chunk(dem_t *d, size_t ch, int init, int direct)
{
    const int o = d->cur, c = o ^ 1;
    const double h = 0.5 * d->par.dt;
    const contact_model *cm = &d->cm;
    const size_t n = d->na_list; /* active grains */
    const int32_t *alist = d->alist;
    const int stateful = d->reach_max > 0.0;
    const double wr = d->par.wall_radius;
    const double wc[3] = {d->par.wall_center[0], d->par.wall_center[1], d->par.wall_center[2]};
    const int wall = d->par.wall;
    const double tau = d->par.drag_tau, rdrag2 = d->par.drag_radius * d->par.drag_radius;
    const double wall_margin = d->par.skin + d->reach_max;
    const uint8_t *fz = d->frozen;
    const int ecoord = d->par.eta_coordination;
    /* the arrays, read once (the byte-sized stores below could alias d) */
    const double *const xr = d->xr, *const incft = d->incft, *const acc = d->acc;
    const uint8_t *const origin = d->origin;
    double *const kin = d->kin;
    double *const pred = d->pred;
    const int32_t *const start = d->nl.start;
    const uint8_t *const sact = d->sact, *const wnear = d->wnear;
    const uint8_t *const wso = d->wstate[o];
    uint8_t *const wsc = d->wstate[c], *const wact = d->wact;
    const double *const wdo = d->wd[o];
    double *const wdc = d->wd[c], *const wgc = d->wg[c];
    double P[DEM_NDISS] = {0};
    int32_t *const wxl = d->wxlist + ch * DEM_CHUNK, nwx = 0;
    dem_lanes b;
    int32_t bp[DEM_LANES]; /* the block's grains */
    int bl[DEM_LANES];     /* each one's wall lane (-1: no wall contact) */
    double bF[DEM_LANES][3], bT[DEM_LANES][3], bnc[DEM_LANES]; /* N, N m, 1: pair sums */
    const size_t p0 = ch * DEM_CHUNK;
    const size_t p1 = (ch + 1) * DEM_CHUNK < n ? (ch + 1) * DEM_CHUNK : n;
    for (size_t pb = p0; pb < p1; pb += DEM_LANES) {
        const size_t pe = pb + DEM_LANES < p1 ? pb + DEM_LANES : p1;
        int nq = 0;
        b.n = 0;
        for (size_t pp = pb; pp < pe; pp++) {
            const size_t p = (size_t)alist[pp];
            if (pp + DEM_GRAIN_AHEAD < p1) { /* pair forces and position, a few grains on */
                const size_t pn = (size_t)alist[pp + DEM_GRAIN_AHEAD];
                if (!direct) __builtin_prefetch(incft + 6 * (size_t)start[pn]);
                __builtin_prefetch(xr + DEM_XR * pn);
                __builtin_prefetch(pred + DEM_PRED * pn);
                __builtin_prefetch(kin + DEM_KIN * pn, 1);
                __builtin_prefetch(kin + DEM_KIN * pn + DEM_KIN / 2, 1);
            }
            if (fz && fz[p]) continue; /* at rest: its wall contact stands (dem_freeze) */
            const int q = nq++;
            /* the pair sums in registers (bF and incft could alias) */
            double sfx = 0.0, sfy = 0.0, sfz = 0.0, stx = 0.0, sty = 0.0, stz = 0.0, nc = 0.0;
            if (direct) { /* summed by the pair loop */
                const double *a = acc + DEM_ACC * p;
                sfx = a[0], sfy = a[1], sfz = a[2], stx = a[3], sty = a[4], stz = a[5], nc = a[6];
            } else {
                for (int32_t s = start[p]; s < start[p + 1]; s++) {
                    if (!sact[s]) continue;
                    nc += 1.0;
                    const double *f = incft + 6 * (size_t)s;
                    sfx += f[0], sfy += f[1], sfz += f[2];
                    stx += f[3], sty += f[4], stz += f[5];
                }
            }
            bF[q][0] = sfx, bF[q][1] = sfy, bF[q][2] = sfz;
            bT[q][0] = stx, bT[q][1] = sty, bT[q][2] = stz;
            bp[q] = (int32_t)p;
            bl[q] = -1;
            bnc[q] = nc;
            if (!wall) continue;
            const double *const predp = pred + DEM_PRED * p;
            const double *const xrp = xr + DEM_XR * p;
            const double rp = xrp[DEM_XR_R];
            double wex = 0.0, wey = 0.0, wez = 0.0, wd2 = 0.0;
            int far = !wnear[p];
            if (!far) {
                const double wfar = wr + rp + wall_margin;
                wex = xrp[DEM_XR_X] - wc[0];
                wey = xrp[DEM_XR_Y] - wc[1];
                wez = xrp[DEM_XR_Z] - wc[2];
                wd2 = wex * wex + wey * wey + wez * wez;
                far = wd2 >= wfar * wfar && !wso[p];
            }
            if (far) {
                /* far from the wall: a sentinel overlap (no crossing can
                 * reach delta = 0 within one step from beyond the skin) */
                wdc[p] = -wall_margin;
                wsc[p] = 0;
                wact[p] = 0;
                wgc[p] = 0.0;
            } else {
                double dist = sqrt(wd2);
                double delta = wr + rp - dist;
                double rred = d->ref[DEM_REF * p + DEM_REF_WR];
                int s, act;
                const int crossed = regime(cm, stateful, delta, rred, wso[p], wdo[p], &s, &act);
                wdc[p] = delta;
                wsc[p] = (uint8_t)s;
                wact[p] = (uint8_t)(act | (crossed << 1));
                if (crossed) wxl[nwx++] = (int32_t)p; /* for the jump correction */
                wgc[p] = 0.0;
                if (act) {
                    const int l = b.n++;
                    bl[q] = l;
                    b.s[l] = s;
                    b.ex[l] = wex, b.ey[l] = wey, b.ez[l] = wez;
                    b.dist[l] = dist, b.delta[l] = delta;
                    b.rred[l] = rred, b.mred[l] = kin[DEM_KIN * p + DEM_KIN_M];
                    b.eta[l] = d->ref[DEM_REF * p + DEM_REF_WE];
                    b.ri[l] = rp, b.rj[l] = wr;
                    b.nc[l] = predp[DEM_PRED_NC];
                    b.vix[l] = predp[DEM_PRED_VX], b.viy[l] = predp[DEM_PRED_VY];
                    b.viz[l] = predp[DEM_PRED_VZ];
                    b.wix[l] = predp[DEM_PRED_WX], b.wiy[l] = predp[DEM_PRED_WY];
                    b.wiz[l] = predp[DEM_PRED_WZ];
                    b.vjx[l] = b.vjy[l] = b.vjz[l] = b.wjx[l] = b.wjy[l] = b.wjz[l] = 0.0;
                }
            }
        }
        lanes_force(cm, ecoord, &b);
        for (int q = 0; q < nq; q++) {
            const size_t p = (size_t)bp[q];
            double *F = bF[q], *T = bT[q];
            double *const predp = pred + DEM_PRED * p;
            const int l = bl[q];
            if (l >= 0) {
                wgc[p] = b.fcons[l];
                F[0] += b.fx[l], F[1] += b.fy[l], F[2] += b.fz[l];
                T[0] += b.tix[l], T[1] += b.tiy[l], T[2] += b.tiz[l];
                P[DEM_DISS_NORMAL] += b.pdamp[l];
                P[DEM_DISS_SLIDE] += b.pslide[l];
                P[DEM_DISS_ROLL] += b.proll[l];
                P[DEM_DISS_TWIST] += b.ptwist[l];
            }
            const double *const xrp = xr + DEM_XR * p;
            double *const g = kin + DEM_KIN * p;
            /* the drag stands in for the rim beyond the patch: it acts on
             * pile grains that moved out of the pile's radial extent, never
             * on the incoming projectile (paper, Method; docs/physics.md) */
            if (tau > 0.0 && origin[p] == DEM_ORIGIN_PILE &&
                xrp[DEM_XR_X] * xrp[DEM_XR_X] + xrp[DEM_XR_Y] * xrp[DEM_XR_Y] > rdrag2) {
                /* velocities predicted to the end of the step */
                double v[3] = {predp[DEM_PRED_VX], predp[DEM_PRED_VY], predp[DEM_PRED_VZ]};
                double k = g[DEM_KIN_M] / tau; /* F = -m v / tau (docs/physics.md, drag) */
                for (int a = 0; a < 3; a++) F[a] -= k * v[a];
                P[DEM_DISS_DRAG] += k * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            }
            predp[DEM_PRED_NC] = bnc[q] + (double)(wact[p] & 1); /* read by the next sweep */
            g[DEM_KIN_FX] = F[0], g[DEM_KIN_FY] = F[1], g[DEM_KIN_FZ] = F[2];
            g[DEM_KIN_TX] = T[0], g[DEM_KIN_TY] = T[1], g[DEM_KIN_TZ] = T[2];
            if (!init) { /* closing half-kick of velocity Verlet */
                const double im = g[DEM_KIN_IM], iI = g[DEM_KIN_II];
                g[DEM_KIN_VX] += h * F[0] * im;
                g[DEM_KIN_VY] += h * F[1] * im;
                g[DEM_KIN_VZ] += h * F[2] * im;
                g[DEM_KIN_WX] += h * T[0] * iI;
                g[DEM_KIN_WY] += h * T[1] * iI;
                g[DEM_KIN_WZ] += h * T[2] * iI;
            }
        }
    }
    /* grain chunks follow the pair chunks in the chunk sums */
    const size_t nchp = (d->np_list + DEM_CHUNK - 1) / DEM_CHUNK;
    memcpy(d->chunk_p + (nchp + ch) * DEM_NDISS, P, sizeof P);
    d->chunk_nx[nchp + ch] = nwx;
}

/* The force sweep over the active set: the pair loop, then the per-grain
 * sums (with the closing half-kick fused in).  Chunks are fixed, so the
 * sums do not depend on the thread count, nor on which thread runs which
 * chunk: they are dealt out dynamically, so that a core slower than the
 * other (a shared machine) does not hold the sweep back; small active sets
 * skip the OpenMP start-up (and a caller's own parallel region is never
 * joined). */
static void force_sweep(dem_t *d, int init)
{
    const size_t nchp = (d->np_list + DEM_CHUNK - 1) / DEM_CHUNK;
    const size_t nchg = (d->na_list + DEM_CHUNK - 1) / DEM_CHUNK;
    if (dem_threaded(d->na_list)) {
#pragma omp parallel
        {
#pragma omp for schedule(dynamic, 1)
            for (size_t ch = 0; ch < nchp; ch++) pair_chunk(d, ch, 0);
#pragma omp for schedule(dynamic, 1)
            for (size_t ch = 0; ch < nchg; ch++) grain_chunk(d, ch, init, 0);
        }
    } else { /* one thread: the pair loop adds into the grains' sums directly */
        for (size_t a = 0; a < d->na_list; a++)
            memset(d->acc + DEM_ACC * (size_t)d->alist[a], 0, DEM_ACC * sizeof(double));
        for (size_t ch = 0; ch < nchp; ch++) pair_chunk(d, ch, 1);
        for (size_t ch = 0; ch < nchg; ch++) grain_chunk(d, ch, init, 1);
    }
}

/* Forces and torques at the current positions, with velocities predicted to
 * the end of the step (v + dt/2 F/m on top of the half-kicked v). */
static void compute_forces(dem_t *d, int init)
{
    const int o = d->cur, c = o ^ 1;
    /* chunk counts of this sweep (the wakes below lengthen the lists) */
    const size_t nchp = (d->np_list + DEM_CHUNK - 1) / DEM_CHUNK;
    const size_t nchg = (d->na_list + DEM_CHUNK - 1) / DEM_CHUNK;
    const uint8_t *fz = d->frozen;
    force_sweep(d, init);
    d->sweep_nchp = nchp, d->sweep_nchg = nchg;
    d->cur = c;
    if (fz) { /* the woken start at rest with zero force (their first half-kick) */
        size_t ng = 0, npn = 0;
        int32_t *newg = d->newg, *newp = d->newp;
        for (size_t ch = 0; ch < nchp; ch++)
            for (int32_t w = 0; w < d->chunk_nw[ch]; w++) {
                int32_t p = d->wlist[ch * DEM_CHUNK + w];
                if (d->frozen[p] != DEM_FROZEN) continue;
                d->frozen[p] = DEM_ACTIVE;
                d->nactive++;
                d->n_woken++;
                d->calm[p] = 0.0;
                DEM_FX(d, p) = DEM_FY(d, p) = DEM_FZ(d, p) = DEM_TX(d, p) = DEM_TY(d, p) =
                    DEM_TZ(d, p) = 0.0;
                if (d->ain[p]) d->na_dead--; /* a dead entry lives again */
                else d->ain[p] = 1, newg[ng++] = p;
                for (int32_t s = d->nl.start[p]; s < d->nl.start[p + 1]; s++) {
                    int32_t q = d->nl.inc[s], k = q >> 1, other = q & 1 ? d->nl.pi[k] : d->nl.pj[k];
                    if (!d->pin[k]) d->pin[k] = 1, newp[npn++] = k;
                    else if (d->frozen[other]) d->np_dead--; /* was at rest at both ends */
                }
            }
        merge_sorted(d->alist, &d->na_list, newg, ng);
        merge_sorted(d->plist, &d->np_list, newp, npn);
    }
    double Ptot[DEM_NDISS] = {0};
    for (size_t ch = 0; ch < nchp + nchg; ch++)
        for (int a = 0; a < DEM_NDISS; a++) Ptot[a] += d->chunk_p[ch * DEM_NDISS + a];
    d->first_cross = -1; /* the lowest pair index, as a full sweep finds it first */
    for (size_t ch = 0; ch < nchp; ch++)
        if (d->chunk_first[ch] >= 0 && (d->first_cross < 0 || d->chunk_first[ch] < d->first_cross))
            d->first_cross = d->chunk_first[ch];
    if (init) memcpy(d->p_prev, Ptot, sizeof Ptot);
    for (int a = 0; a < DEM_NDISS; a++) {
        d->diss[a] += 0.5 * (d->p_prev[a] + Ptot[a]) * (init ? 0.0 : d->par.dt);
        d->p_prev[a] = Ptot[a];
    }
}

/* Exact work where a contact's force regime changed during the drift
 * (docs/physics.md, "The discontinuity"): the trapezoid work of velocity
 * Verlet for the force part that jumps is replaced by its exact work along
 * the step (contact_jump_energy), through an impulse along n that changes the
 * relative normal kinetic energy by the difference. */
static void jump_correction(dem_t *d, double mred, double d0, int s0, double g0, double d1,
                            int s1, double g1, double rred, const double *n, double *vi,
                            double *vj, double invmi, double invmj)
{
    double loss;
    double dE = contact_jump_energy(&d->cm, rred, d0, s0, g0, d1, s1, g1, &loss);
    d->diss[DEM_DISS_NORMAL] += loss;
    double w = (vi[0] - vj[0]) * n[0] + (vi[1] - vj[1]) * n[1] + (vi[2] - vj[2]) * n[2];
    double q = w * w + 2.0 * dE / mred;
    double sgn = w > 0.0 ? 1.0 : (w < 0.0 ? -1.0 : (d1 < d0 ? 1.0 : -1.0));
    double w1 = 0.0;
    if (q >= 0.0) w1 = sgn * sqrt(q);
    else d->residual += -(dE + 0.5 * mred * w * w);
    double J = mred * (w1 - w);
    for (int a = 0; a < 3; a++) {
        vi[a] += J * invmi * n[a];
        vj[a] -= J * invmj * n[a];
    }
}

static void corrections(dem_t *d)
{
    const int c = d->cur, o = c ^ 1;
    /* the pairs whose regime changed in the last sweep (pair_chunk lists
     * them per chunk, in pair order; the pairs of grains woken by that sweep
     * were not evaluated and have no crossing) */
    for (size_t ch = 0; ch < d->sweep_nchp; ch++) {
        for (int32_t x = 0; x < d->chunk_nx[ch]; x++) {
            const size_t k = (size_t)d->xlist[ch * DEM_CHUNK + x];
            d->events++;
            int32_t i = d->nl.pi[k], j = d->nl.pj[k];
            /* a pinned partner is infinitely heavy (a frozen one was just woken) */
            double invmi = d->frozen && d->frozen[i] ? 0.0 : DEM_INVM(d, i);
            double invmj = d->frozen && d->frozen[j] ? 0.0 : DEM_INVM(d, j);
            double mred = invmi == 0.0 ? DEM_M(d, j) : (invmj == 0.0 ? DEM_M(d, i) : d->pmred[k]);
            double ex = DEM_X(d, i) - DEM_X(d, j), ey = DEM_Y(d, i) - DEM_Y(d, j),
                   ez = DEM_Z(d, i) - DEM_Z(d, j);
            double dist = sqrt(ex * ex + ey * ey + ez * ez);
            double nv[3] = {ex / dist, ey / dist, ez / dist};
            double vi[3] = {DEM_VX(d, i), DEM_VY(d, i), DEM_VZ(d, i)},
                   vj[3] = {DEM_VX(d, j), DEM_VY(d, j), DEM_VZ(d, j)};
            jump_correction(d, mred, d->pdelta[o][k], d->ps[o][k], d->pfcons[o][k], d->pdelta[c][k],
                            d->ps[c][k], d->pfcons[c][k], d->prred[k], nv, vi, vj, invmi, invmj);
            DEM_VX(d, i) = vi[0], DEM_VY(d, i) = vi[1], DEM_VZ(d, i) = vi[2];
            DEM_VX(d, j) = vj[0], DEM_VY(d, j) = vj[1], DEM_VZ(d, j) = vj[2];
        }
    }
    if (!d->par.wall) return;
    const double *wc = d->par.wall_center;
    for (size_t ch = 0; ch < d->sweep_nchg; ch++) {
        for (int32_t x = 0; x < d->chunk_nx[d->sweep_nchp + ch]; x++) {
            const size_t p = (size_t)d->wxlist[ch * DEM_CHUNK + x];
            d->events++;
            double ex = DEM_X(d, p) - wc[0], ey = DEM_Y(d, p) - wc[1], ez = DEM_Z(d, p) - wc[2];
            double dist = sqrt(ex * ex + ey * ey + ez * ez);
            double nv[3] = {ex / dist, ey / dist, ez / dist};
            double vi[3] = {DEM_VX(d, p), DEM_VY(d, p), DEM_VZ(d, p)}, vj[3] = {0, 0, 0};
            double rred = DEM_WRRED(d, p);
            jump_correction(d, DEM_M(d, p), d->wd[o][p], d->wstate[o][p], d->wg[o][p], d->wd[c][p],
                            d->wstate[c][p], d->wg[c][p], rred, nv, vi, vj, DEM_INVM(d, p), 0.0);
            DEM_VX(d, p) = vi[0], DEM_VY(d, p) = vi[1], DEM_VZ(d, p) = vi[2];
        }
    }
}

int dem_init(dem_t *d, size_t n, const double *pos, const double *vel, const double *omega,
             const double *radius, const double *mass, const uint8_t *origin,
             const contact_model *cm, const dem_params *par, err_t *e)
{
    memset(d, 0, sizeof *d);
    if (n == 0) return err_set(e, ERR_INPUT, "dem: no grains");
    if (n > (size_t)INT32_MAX / 4) return err_set(e, ERR_INPUT, "dem: too many grains (%zu)", n);
    d->n = n;
    d->nactive = n;
    d->cm = *cm;
    d->par = *par;
    d->dt_low = d->dt_high = par->dt;
    if (par->dt_live > 0.0 && (!(par->dt_ceiling > 0.0) || par->dt_every < 1 ||
                               !(par->dt_growth >= 1.0)))
        return err_set(e, ERR_INPUT, "dem: the adaptive timestep needs a positive ceiling, an "
                       "update interval of at least one step and a growth factor of at least 1");
    int na = 0;
    double **arr = grain_arrays(d, &na);
    if (!arr) return err_set(e, ERR_RUNTIME, "out of memory");
    int st = ERR_OK;
    for (int a = 0; a < na && !st; a++) st = alloc_d((double **)arr[a], n, e);
    free(arr);
    if (!st) st = alloc_u8(&d->origin, n, e);
    if (!st) st = alloc_u8(&d->wstate[0], n, e);
    if (!st) st = alloc_u8(&d->wstate[1], n, e);
    if (!st) st = alloc_u8(&d->wact, n, e);
    if (!st) st = alloc_u8(&d->wnear, n, e);
    if (!st) st = alloc_u8(&d->nmoved, n, e);
    if (!st) st = alloc_u8(&d->ain, n, e);
    if (!st && par->sleep_speed > 0.0) st = alloc_u8(&d->frozen, n, e); /* all active */
    if (!st) {
        d->id = calloc(n, sizeof *d->id);
        d->alist = calloc(n, sizeof *d->alist);
        d->newg = calloc(n, sizeof *d->newg);
        d->wxlist = calloc((n / DEM_CHUNK + 1) * DEM_CHUNK, sizeof *d->wxlist);
        d->acc = calloc(DEM_ACC * (n ? n : 1), sizeof *d->acc);
        grain_row rows[4];
        grain_rows(d, rows);
        int bad = 0;
        for (int a = 0; a < 4; a++) bad |= !(*rows[a].a = calloc(rows[a].w * n, sizeof(double)));
        if (!d->id || !d->alist || !d->newg || !d->wxlist || !d->acc || bad)
            st = err_set(e, ERR_RUNTIME, "out of memory");
    }
    if (st) {
        dem_free(d);
        return st;
    }
    neigh_init(&d->nl);
    double rmax = 0.0;
    d->r_min = INFINITY;
    for (size_t i = 0; i < n; i++) {
        if (!(radius[i] > 0.0) || !(mass[i] > 0.0) || !isfinite(pos[3 * i]) ||
            !isfinite(pos[3 * i + 1]) || !isfinite(pos[3 * i + 2])) {
            dem_free(d);
            return err_set(e, ERR_INPUT, "dem: grain %zu has a bad radius, mass or position", i);
        }
        DEM_X(d, i) = DEM_XP(d, i) = pos[3 * i];
        DEM_Y(d, i) = DEM_YP(d, i) = pos[3 * i + 1];
        DEM_Z(d, i) = DEM_ZP(d, i) = pos[3 * i + 2];
        DEM_VX(d, i) = vel[3 * i], DEM_VY(d, i) = vel[3 * i + 1], DEM_VZ(d, i) = vel[3 * i + 2];
        if (omega) {
            DEM_WX(d, i) = omega[3 * i];
            DEM_WY(d, i) = omega[3 * i + 1];
            DEM_WZ(d, i) = omega[3 * i + 2];
        }
        DEM_R(d, i) = radius[i];
        DEM_WRRED(d, i) = radius[i] * par->wall_radius / (radius[i] + par->wall_radius);
        DEM_WETA(d, i) = cm->friction ? contact_eta(cm, DEM_WRRED(d, i), mass[i]) : 0.0;
        DEM_M(d, i) = mass[i];
        DEM_INVM(d, i) = 1.0 / mass[i];
        DEM_INVI(d, i) = 1.0 / (SPHERE_INERTIA * mass[i] * radius[i] * radius[i]);
        d->id[i] = (int64_t)i;
        d->origin[i] = origin ? origin[i] : 0;
        if (radius[i] > rmax) rmax = radius[i];
        if (radius[i] < d->r_min) d->r_min = radius[i], d->m_min = mass[i];
    }
    d->reach_max = cm->law->reach(cm, 0.5 * rmax);
    if (par->wall) {
        double rw = rmax * par->wall_radius / (rmax + par->wall_radius);
        double rw2 = cm->law->reach(cm, rw);
        if (rw2 > d->reach_max) d->reach_max = rw2;
    }
    double *rs = malloc(n * sizeof *rs);
    if (!rs) {
        dem_free(d);
        return err_set(e, ERR_RUNTIME, "out of memory");
    }
    memcpy(rs, radius, n * sizeof *rs);
    qsort(rs, n, sizeof *rs, cmp_dbl);
    d->cell = 2.0 * rs[n / 2] + par->cell_extra + d->reach_max;
    free(rs);
    /* the wall's previous overlaps: the starting positions */
    if (par->wall)
        for (size_t p = 0; p < n; p++) {
            double ex = DEM_X(d, p) - par->wall_center[0], ey = DEM_Y(d, p) - par->wall_center[1],
                   ez = DEM_Z(d, p) - par->wall_center[2];
            d->wd[0][p] = par->wall_radius + DEM_R(d, p) - sqrt(ex * ex + ey * ey + ez * ez);
            d->wstate[0][p] = 0;
            if (d->wd[0][p] > 0 && d->reach_max > 0) d->wstate[0][p] = 1;
            double rred = DEM_WRRED(d, p);
            d->wg[0][p] = contact_active(d->wd[0][p], d->wstate[0][p])
                              ? cm->law->fcons(cm, d->wd[0][p], rred, d->wstate[0][p])
                              : 0.0;
        }
    d->cur = 0;
    st = build_list(d, e);
    if (!st && d->reach_max > 0) /* grains that start overlapping start bonded */
        for (size_t k = 0; k < d->nl.np; k++)
            if (d->pdelta[0][k] > 0) {
                d->ps[0][k] = 1;
                d->pfcons[0][k] = cm->law->fcons(cm, d->pdelta[0][k], d->prred[k], 1);
            }
    if (st) {
        dem_free(d);
        return st;
    }
    for (size_t p = 0; p < n; p++) {
        double *g = d->pred + DEM_PRED * p;
        g[DEM_PRED_VX] = DEM_VX(d, p), g[DEM_PRED_VY] = DEM_VY(d, p), g[DEM_PRED_VZ] = DEM_VZ(d, p);
        g[DEM_PRED_WX] = DEM_WX(d, p), g[DEM_PRED_WY] = DEM_WY(d, p), g[DEM_PRED_WZ] = DEM_WZ(d, p);
    }
    compute_forces(d, 1);
    return ERR_OK;
}

void dem_free(dem_t *d)
{
    int na = 0;
    double **arr = grain_arrays(d, &na);
    if (arr) {
        for (int a = 0; a < na; a++) free(*(double **)arr[a]);
        free(arr);
    }
    free(d->origin), free(d->wstate[0]), free(d->wstate[1]), free(d->wact), free(d->wnear), free(d->nmoved),
        free(d->id);
    free(d->frozen), free(d->wlist), free(d->chunk_nw);
    free(d->xlist), free(d->wxlist), free(d->chunk_nx);
    free(d->xr), free(d->kin), free(d->ref), free(d->pred);
    free(d->ain), free(d->alist), free(d->newg), free(d->plist), free(d->newp), free(d->pin);
    free(d->prred), free(d->pmred), free(d->peta), free(d->pdelta[0]), free(d->pdelta[1]);
    free(d->pfcons[0]);
    free(d->pfcons[1]), free(d->ps[0]), free(d->ps[1]), free(d->pact);
    free(d->incft), free(d->sact), free(d->acc), free(d->chunk_p), free(d->chunk_first);
    free(d->away), free(d->dep_root), free(d->dep_sum), free(d->dep_flag), free(d->dep_vel), free(d->ghost), free(d->parked);
    neigh_free(&d->nl);
    memset(d, 0, sizeof *d);
}

/* Grain p at rest: velocity, spin (and their predictions), force and torque
 * zero, its position before the drift its position now. */
static void put_at_rest(dem_t *d, size_t p)
{
    double *const k = d->kin + DEM_KIN * p, *const g0 = d->ref + DEM_REF * p;
    const double *const q = d->xr + DEM_XR * p;
    static const int zero[] = {DEM_KIN_VX, DEM_KIN_VY, DEM_KIN_VZ, DEM_KIN_WX,
                               DEM_KIN_WY, DEM_KIN_WZ, DEM_KIN_FX, DEM_KIN_FY,
                               DEM_KIN_FZ, DEM_KIN_TX, DEM_KIN_TY, DEM_KIN_TZ};
    for (size_t a = 0; a < sizeof zero / sizeof zero[0]; a++) k[zero[a]] = 0.0;
    memset(d->pred + DEM_PRED * p, 0, DEM_PRED_NC * sizeof(double)); /* predicted v and w */
    g0[DEM_REF_XP] = q[DEM_XR_X], g0[DEM_REF_YP] = q[DEM_XR_Y], g0[DEM_REF_ZP] = q[DEM_XR_Z];
}

int dem_freeze(dem_t *d, const uint8_t *flag, err_t *e)
{
    if (!d->frozen) {
        d->frozen = calloc(d->n, 1);
        if (!d->frozen) return err_set(e, ERR_RUNTIME, "out of memory for %zu grains", d->n);
    }
    /* both buffers of every contact hold the current state, no crossing is
     * pending: a pair of grains at rest then needs no evaluation */
    const int c = d->cur, o = c ^ 1;
    for (size_t k = 0; k < d->nl.np; k++) {
        d->pdelta[o][k] = d->pdelta[c][k];
        d->ps[o][k] = d->ps[c][k];
        d->pfcons[o][k] = d->pfcons[c][k];
    }
    for (size_t p = 0; p < d->n; p++) {
        d->wd[o][p] = d->wd[c][p];
        d->wstate[o][p] = d->wstate[c][p];
        d->wg[o][p] = d->wg[c][p];
        d->wact[p] &= 1;
    }
    d->nactive = 0;
    for (size_t p = 0; p < d->n; p++) {
        uint8_t f = flag[d->id[p]];
        if (f > DEM_PINNED) return err_set(e, ERR_INPUT, "dem_freeze: bad flag %d", (int)f);
        d->frozen[p] = f;
        if (f == DEM_ACTIVE) {
            d->nactive++;
            continue;
        }
        put_at_rest(d, (size_t)p);
    }
    active_rebuild(d);
    return ERR_OK;
}

/* Put back to rest every active grain that has been slower than
 * par.sleep_speed (speed and spin speed |w| r) for par.sleep_time: its
 * kinetic energy is booked as DEM_DISS_SLEEP, its contacts with grains at
 * rest stand (both buffers hold the current state, as in dem_freeze), and it
 * wakes again like a frozen grain.  In alist order: the same for any thread
 * count. */
static void sleep_pass(dem_t *d)
{
    const double vs2 = d->par.sleep_speed * d->par.sleep_speed, dt = d->par.dt;
    const int c = d->cur, o = c ^ 1;
    uint8_t *fz = d->frozen;
    for (size_t a = 0; a < d->na_list; a++) {
        const int32_t p = d->alist[a];
        if (fz[p]) continue;
        double v2 =
            DEM_VX(d, p) * DEM_VX(d, p) + DEM_VY(d, p) * DEM_VY(d, p) + DEM_VZ(d, p) * DEM_VZ(d, p);
        double w2 =
            DEM_WX(d, p) * DEM_WX(d, p) + DEM_WY(d, p) * DEM_WY(d, p) + DEM_WZ(d, p) * DEM_WZ(d, p);
        if (v2 >= vs2 || w2 * DEM_R(d, p) * DEM_R(d, p) >= vs2) {
            d->calm[p] = 0.0;
            continue;
        }
        d->calm[p] += dt;
        if (d->calm[p] < d->par.sleep_time) continue;
        d->diss[DEM_DISS_SLEEP] += 0.5 * DEM_M(d, p) * v2 + 0.5 * w2 / DEM_INVI(d, p);
        put_at_rest(d, (size_t)p);
        d->calm[p] = 0.0;
        fz[p] = DEM_FROZEN;
        d->nactive--;
        d->n_slept++;
        d->na_dead++;
        for (int32_t s = d->nl.start[p]; s < d->nl.start[p + 1]; s++) {
            int32_t q = d->nl.inc[s], k = q >> 1, other = q & 1 ? d->nl.pi[k] : d->nl.pj[k];
            if (!fz[other]) continue; /* still evaluated, from the active side */
            d->pdelta[o][k] = d->pdelta[c][k];
            d->ps[o][k] = d->ps[c][k];
            d->pfcons[o][k] = d->pfcons[c][k];
            d->np_dead++;
        }
        d->wd[o][p] = d->wd[c][p];
        d->wstate[o][p] = d->wstate[c][p];
        d->wg[o][p] = d->wg[c][p];
        d->wact[p] &= 1;
    }
    active_compact(d);
}

/* The opening half-kick and the drift of grain p; returns the square of its
 * displacement since the last list build (m^2). */
static inline double drift_one(dem_t *d, size_t p, double dt)
{
    double *const k = d->kin + DEM_KIN * p, *const q = d->xr + DEM_XR * p;
    double *const g0 = d->ref + DEM_REF * p, *const g = d->pred + DEM_PRED * p;
    const double h = 0.5 * dt, im = k[DEM_KIN_IM], iI = k[DEM_KIN_II];
    /* the half-kick's increments, each used twice (the same rounding both times) */
    const double ax = h * k[DEM_KIN_FX] * im, ay = h * k[DEM_KIN_FY] * im,
                 az = h * k[DEM_KIN_FZ] * im;
    const double bx = h * k[DEM_KIN_TX] * iI, by = h * k[DEM_KIN_TY] * iI,
                 bz = h * k[DEM_KIN_TZ] * iI;
    const double vx = k[DEM_KIN_VX] + ax, vy = k[DEM_KIN_VY] + ay, vz = k[DEM_KIN_VZ] + az;
    const double wx = k[DEM_KIN_WX] + bx, wy = k[DEM_KIN_WY] + by, wz = k[DEM_KIN_WZ] + bz;
    const double x = q[DEM_XR_X], y = q[DEM_XR_Y], z = q[DEM_XR_Z];
    k[DEM_KIN_VX] = vx, k[DEM_KIN_VY] = vy, k[DEM_KIN_VZ] = vz;
    k[DEM_KIN_WX] = wx, k[DEM_KIN_WY] = wy, k[DEM_KIN_WZ] = wz;
    /* velocities predicted to the end of the step, for the velocity-
     * dependent forces: v + dt/2 F_old / m on top of the half-kick */
    g[DEM_PRED_VX] = vx + ax, g[DEM_PRED_VY] = vy + ay, g[DEM_PRED_VZ] = vz + az;
    g[DEM_PRED_WX] = wx + bx, g[DEM_PRED_WY] = wy + by, g[DEM_PRED_WZ] = wz + bz;
    g0[DEM_REF_XP] = x, g0[DEM_REF_YP] = y, g0[DEM_REF_ZP] = z;
    const double x1 = x + dt * vx, y1 = y + dt * vy, z1 = z + dt * vz;
    q[DEM_XR_X] = x1, q[DEM_XR_Y] = y1, q[DEM_XR_Z] = z1;
    double ex = x1 - g0[DEM_REF_X0], ey = y1 - g0[DEM_REF_Y0], ez = z1 - g0[DEM_REF_Z0];
    return ex * ex + ey * ey + ez * ez;
}

int dem_step(dem_t *d, err_t *e)
{
    const double dt = d->par.dt;
    double maxd2 = 0.0;
    const uint8_t *fz = d->frozen;
    const int32_t *alist = d->alist;
    const size_t na = d->na_list;
    if (dem_threaded(na)) {
        /* dynamic: see force_sweep; the largest move does not depend on the order */
#pragma omp parallel for schedule(dynamic, 512) reduction(max : maxd2)
        for (size_t pp = 0; pp < na; pp++) {
            const size_t p = (size_t)alist[pp];
            if (fz && fz[p]) continue; /* at rest: x = xp = x0 stay */
            double d2 = drift_one(d, p, dt);
            if (d2 > maxd2) maxd2 = d2;
        }
    } else /* small active sets: no OpenMP start-up */
        for (size_t pp = 0; pp < na; pp++) {
            const size_t p = (size_t)alist[pp];
            if (fz && fz[p]) continue;
            double d2 = drift_one(d, p, dt);
            if (d2 > maxd2) maxd2 = d2;
        }
    const int rebuilt = 4.0 * maxd2 > d->par.skin * d->par.skin;
    if (rebuilt) ERR_TRY(build_list(d, e));
    compute_forces(d, 0); /* includes the closing half-kick */
    corrections(d);
    if (d->par.sleep_speed > 0.0) sleep_pass(d);
    d->step++;
    d->particle_steps += (double)d->nactive;
    if (!(d->par.dt_live > 0.0)) {
        d->t = d->step * dt;
        return ERR_OK;
    }
    /* the adaptive timestep, for the next step: shrinks at once, grows by at
     * most par.dt_growth per update (velocity Verlet with the step's own dt
     * in both half-kicks) */
    d->t += dt;
    if (rebuilt || d->step % d->par.dt_every == 0) {
        double want = d->par.dt_live * dem_live_contact_time(d);
        if (want > d->par.dt_ceiling) want = d->par.dt_ceiling;
        if (want > d->par.dt_growth * dt) want = d->par.dt_growth * dt;
        d->par.dt = want;
        if (want < d->dt_low) d->dt_low = want;
        if (want > d->dt_high) d->dt_high = want;
    }
    return ERR_OK;
}

/* One contact's share of dem_live_contact_time: q = m^4 / (R^2 v^2) at its
 * energy-equivalent speed (in contact: v^2 = v_n^2 + 2 U_el / m, U_el =
 * (8/15) M sqrt(R) delta^(5/2), Hertz; apart: the closing speed), INFINITY
 * when it neither touches nor closes in.  vr = (v_i - v_j).(x_i - x_j), e2
 * = |x_i - x_j|^2. */
static inline double live_q(double vr, double e2, double rred, double mred, double delta,
                            int touching, double M)
{
    double v2;
    if (touching && delta > 0.0)
        v2 = vr * vr / e2 + 16.0 / 15.0 * M * sqrt(rred * delta) * delta * delta / mred;
    else if (vr < 0.0) v2 = vr * vr / e2;
    else return INFINITY;
    if (!(v2 > 0.0)) return INFINITY;
    return mred * mred * mred * mred / (rred * rred * v2);
}

double dem_live_contact_time(const dem_t *d)
{
    /* t_c = C (m^2 / (R M^2 v))^(1/5) is shortest where q = m^4 / (R^2 v^2) is
     * smallest: one pass without powers, one pow at the end */
    const int c = d->cur;
    const uint8_t *fz = d->frozen;
    double qmin = INFINITY;
    const double M = d->cm.M;
    for (size_t kk = 0; kk < d->np_list; kk++) {
        const int32_t k = d->plist[kk], i = d->nl.pi[k], j = d->nl.pj[k];
        if (fz && fz[i] && fz[j]) continue;
        double ex = DEM_X(d, i) - DEM_X(d, j), ey = DEM_Y(d, i) - DEM_Y(d, j),
               ez = DEM_Z(d, i) - DEM_Z(d, j);
        double vr = (DEM_VX(d, i) - DEM_VX(d, j)) * ex + (DEM_VY(d, i) - DEM_VY(d, j)) * ey +
                    (DEM_VZ(d, i) - DEM_VZ(d, j)) * ez;
        double q = live_q(vr, ex * ex + ey * ey + ez * ez, d->prred[k], d->pmred[k],
                          d->pdelta[c][k], d->pact[k], M);
        if (q < qmin) qmin = q;
    }
    if (d->par.wall) {
        const double *w = d->par.wall_center;
        for (size_t pp = 0; pp < d->na_list; pp++) {
            const size_t p = (size_t)d->alist[pp];
            if ((fz && fz[p]) || !d->wnear[p]) continue;
            double ex = DEM_X(d, p) - w[0], ey = DEM_Y(d, p) - w[1], ez = DEM_Z(d, p) - w[2];
            double vr = DEM_VX(d, p) * ex + DEM_VY(d, p) * ey + DEM_VZ(d, p) * ez;
            double q = live_q(vr, ex * ex + ey * ey + ez * ez, DEM_WRRED(d, p), DEM_M(d, p),
                              d->wd[c][p], d->wact[p] & 1, M);
            if (q < qmin) qmin = q;
        }
    }
    if (!isfinite(qmin)) return INFINITY;
    /* q = (m^2 / (R v))^2: t_c from the contact module's own formula */
    return contact_hertz_time(&d->cm, 1.0, 1.0, 1.0) * pow(sqrt(qmin), 0.2);
}

void dem_diag(const dem_t *d, dem_diag_t *g)
{
    memset(g, 0, sizeof *g);
    g->time = d->t;
    const int c = d->cur;
    for (size_t p = 0; p < d->n; p++) {
        double v2 =
            DEM_VX(d, p) * DEM_VX(d, p) + DEM_VY(d, p) * DEM_VY(d, p) + DEM_VZ(d, p) * DEM_VZ(d, p);
        double w2 =
            DEM_WX(d, p) * DEM_WX(d, p) + DEM_WY(d, p) * DEM_WY(d, p) + DEM_WZ(d, p) * DEM_WZ(d, p);
        g->ekin_trans += 0.5 * DEM_M(d, p) * v2;
        g->ekin_rot += 0.5 * w2 / DEM_INVI(d, p);
        if (sqrt(v2) > g->vmax) g->vmax = sqrt(v2);
    }
    for (size_t k = 0; k < d->nl.np; k++) {
        if (!d->pact[k]) continue;
        double el, adh;
        d->cm.law->energy(&d->cm, d->pdelta[c][k], d->prred[k], d->ps[c][k], &el, &adh);
        g->e_elastic += el;
        g->e_adhesion += adh;
        g->contacts++;
        double ratio = d->pdelta[c][k] / d->prred[k];
        if (ratio > g->max_overlap_ratio) g->max_overlap_ratio = ratio;
    }
    if (d->par.wall)
        for (size_t p = 0; p < d->n; p++) {
            if (!(d->wact[p] & 1)) continue;
            double rred = DEM_WRRED(d, p), el, adh;
            d->cm.law->energy(&d->cm, d->wd[c][p], rred, d->wstate[c][p], &el, &adh);
            g->e_elastic += el;
            g->e_adhesion += adh;
            g->contacts++;
            if (d->wd[c][p] / rred > g->max_overlap_ratio)
                g->max_overlap_ratio = d->wd[c][p] / rred;
        }
    g->total = g->ekin_trans + g->ekin_rot + g->e_elastic + g->e_adhesion;
    for (int a = 0; a < DEM_NDISS; a++) {
        g->diss[a] = d->diss[a];
        g->total += d->diss[a];
    }
    g->residual = d->residual;
}

/* Departed material (dem.h).  Union-find (unionfind.h) over the active
 * contacts, the wall node n standing for the chondrule; roots are visited in
 * grain order, so the result does not depend on threads. */
/* Kinetic energy of grain p, translation and spin (J). */
static inline double grain_ekin(const dem_t *d, size_t p)
{
    double v2 = DEM_VX(d, p) * DEM_VX(d, p) + DEM_VY(d, p) * DEM_VY(d, p) +
                DEM_VZ(d, p) * DEM_VZ(d, p);
    double w2 = DEM_WX(d, p) * DEM_WX(d, p) + DEM_WY(d, p) * DEM_WY(d, p) +
                DEM_WZ(d, p) * DEM_WZ(d, p);
    return 0.5 * DEM_M(d, p) * v2 + 0.5 * w2 / DEM_INVI(d, p);
}

/* per root: mass, mass x position, momentum, and (dem_departure_clear) the
 * piece's bounding radius about its centre of mass (kg, kg m, kg m/s, m) */
enum { DEP_M, DEP_MX, DEP_MY, DEP_MZ, DEP_PX, DEP_PY, DEP_PZ, DEP_B, DEP_NSUM };
enum { DEP_WALL = 1, DEP_NEAR = 2, DEP_AWAY = 4 };

int dem_departed(dem_t *d, double *ekin_away, size_t *n_away, err_t *e)
{
    const size_t n = d->n;
    *ekin_away = 0.0;
    *n_away = 0;
    if (!d->away) {
        d->away = calloc(n ? n : 1, 1);
        d->dep_root = malloc((n + 1) * sizeof *d->dep_root);
        d->dep_sum = malloc((n + 1) * DEP_NSUM * sizeof *d->dep_sum);
        d->dep_flag = malloc(n + 1);
        if (!d->away || !d->dep_root || !d->dep_sum || !d->dep_flag)
            return err_set(e, ERR_RUNTIME, "out of memory for the departure analysis of %zu grains",
                           n);
    }
    int32_t *root = d->dep_root;
    unionfind_t uf;
    ERR_TRY(unionfind_init(&uf, n + 1, "the departure analysis", e));
    for (size_t k = 0; k < d->nl.np; k++)
        if (d->pact[k]) unionfind_union(&uf, (size_t)d->nl.pi[k], (size_t)d->nl.pj[k]);
    if (d->par.wall)
        for (size_t p = 0; p < n; p++)
            if (d->wact[p] & 1) unionfind_union(&uf, p, n);
    for (size_t p = 0; p <= n; p++) root[p] = (int32_t)unionfind_find(&uf, p); /* flat */
    unionfind_free(&uf);
    memset(d->dep_sum, 0, (n + 1) * DEP_NSUM * sizeof *d->dep_sum);
    memset(d->dep_flag, 0, n + 1);
    for (size_t p = 0; p < n; p++) {
        int32_t r = root[p];
        double *S = d->dep_sum + DEP_NSUM * (size_t)r, m = DEM_M(d, p);
        S[DEP_M] += m;
        S[DEP_MX] += m * DEM_X(d, p), S[DEP_MY] += m * DEM_Y(d, p), S[DEP_MZ] += m * DEM_Z(d, p);
        S[DEP_PX] += m * DEM_VX(d, p), S[DEP_PY] += m * DEM_VY(d, p), S[DEP_PZ] += m * DEM_VZ(d, p);
    }
    d->dep_flag[root[n]] |= DEP_WALL;
    /* a piece is held back while a listed pair joins it to another piece
     * that is within the skin of it or closing in on it (a piece barely
     * separating is still within the outcome's touch tolerance of the rest) */
    for (size_t k = 0; k < d->nl.np; k++) {
        if (d->pact[k]) continue;
        int32_t i = d->nl.pi[k], j = d->nl.pj[k];
        int32_t ri = root[i], rj = root[j];
        if (ri == rj) continue;
        double ex = DEM_X(d, i) - DEM_X(d, j), ey = DEM_Y(d, i) - DEM_Y(d, j),
               ez = DEM_Z(d, i) - DEM_Z(d, j);
        double vn = (DEM_VX(d, i) - DEM_VX(d, j)) * ex + (DEM_VY(d, i) - DEM_VY(d, j)) * ey +
                    (DEM_VZ(d, i) - DEM_VZ(d, j)) * ez;
        double gap = sqrt(ex * ex + ey * ey + ez * ez) - DEM_R(d, i) - DEM_R(d, j);
        if (vn < 0.0 || gap < d->par.skin) d->dep_flag[ri] |= DEP_NEAR, d->dep_flag[rj] |= DEP_NEAR;
    }
    const double *c = d->par.wall_center;
    for (size_t p = 0; p < n; p++) {
        if ((size_t)root[p] != p) continue; /* the roots only */
        const double *S = d->dep_sum + DEP_NSUM * p;
        if (d->dep_flag[p] & (DEP_WALL | DEP_NEAR)) continue;
        double rx = S[DEP_MX] / S[DEP_M] - c[0], ry = S[DEP_MY] / S[DEP_M] - c[1],
               rz = S[DEP_MZ] / S[DEP_M] - c[2];
        if (rx * S[DEP_PX] + ry * S[DEP_PY] + rz * S[DEP_PZ] > 0.0) d->dep_flag[p] |= DEP_AWAY;
    }
    for (size_t p = 0; p < n; p++) {
        d->away[p] = (uint8_t)((d->dep_flag[root[p]] & DEP_AWAY) != 0);
        if (!d->away[p]) continue;
        (*n_away)++;
        *ekin_away += grain_ekin(d, p);
    }
    return ERR_OK;
}

/* Closest approach of the point x + v s (s in [0, T]) to the point q. */
static double dep_closest2(const double x[3], const double v[3], double T, const double q[3])
{
    double w[3] = {q[0] - x[0], q[1] - x[1], q[2] - x[2]};
    double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    double s = vv > 0.0 ? (w[0] * v[0] + w[1] * v[1] + w[2] * v[2]) / vv : 0.0;
    if (s < 0.0) s = 0.0;
    if (s > T) s = T;
    double a = w[0] - s * v[0], b = w[1] - s * v[1], z = w[2] - s * v[2];
    return a * a + b * b + z * z;
}

int dem_departure_clear(dem_t *d, double t_left, int64_t *blocker)
{
    *blocker = -1;
    if (!d->away) return 1;
    const size_t n = d->n;
    int32_t *const root = d->dep_root;
    uint8_t *const flag = d->dep_flag;
    double *const sum = d->dep_sum;
    /* each flagged piece's bounding radius about its centre of mass */
    for (size_t p = 0; p < n; p++)
        if (d->away[p]) sum[DEP_NSUM * (size_t)root[p] + DEP_B] = 0.0;
    for (size_t p = 0; p < n; p++) {
        if (!d->away[p]) continue;
        double *S = sum + DEP_NSUM * (size_t)root[p];
        double ex = DEM_X(d, p) - S[DEP_MX] / S[DEP_M], ey = DEM_Y(d, p) - S[DEP_MY] / S[DEP_M],
               ez = DEM_Z(d, p) - S[DEP_MZ] / S[DEP_M];
        double q = sqrt(ex * ex + ey * ey + ez * ez) + DEM_R(d, p);
        if (q > S[DEP_B]) S[DEP_B] = q;
    }
    int clear = 1;
    for (size_t r = 0; r < n; r++) {
        if ((size_t)root[r] != r || !(flag[r] & DEP_AWAY)) continue;
        const double *S = sum + DEP_NSUM * r;
        double x[3] = {S[DEP_MX] / S[DEP_M], S[DEP_MY] / S[DEP_M], S[DEP_MZ] / S[DEP_M]};
        double v[3] = {S[DEP_PX] / S[DEP_M], S[DEP_PY] / S[DEP_M], S[DEP_PZ] / S[DEP_M]};
        const double b = S[DEP_B] + d->par.skin; /* with the skin */
        int hit = 0;
        int64_t who = -1;
        if (d->par.wall) {
            double R = d->par.wall_radius + b;
            if (dep_closest2(x, v, t_left, d->par.wall_center) < R * R) hit = 1;
        }
        /* each other grain on its own straight line: the relative path (a
         * faster grain behind catches the piece up); a piece unflagged above
         * is in the way like any other grain */
        for (size_t p = 0; p < n && !hit; p++) {
            if ((flag[root[p]] & DEP_AWAY) || (d->ghost && d->ghost[d->id[p]]))
                continue; /* flagged pieces fly on, ghosts are gone */
            double q[3] = {DEM_X(d, p), DEM_Y(d, p), DEM_Z(d, p)}, R = b + DEM_R(d, p);
            double u[3] = {v[0] - DEM_VX(d, p), v[1] - DEM_VY(d, p), v[2] - DEM_VZ(d, p)};
            if (dep_closest2(x, u, t_left, q) < R * R) hit = 1, who = d->id[p];
        }
        if (!hit) continue;
        clear = 0;
        if (*blocker < 0) *blocker = who;
        flag[r] &= (uint8_t)~DEP_AWAY;
    }
    for (size_t p = 0; p < n; p++) d->away[p] = (uint8_t)((flag[root[p]] & DEP_AWAY) != 0);
    return clear;
}

int dem_depart(dem_t *d, double t_left, size_t *removed, err_t *e)
{
    *removed = 0;
    if (!d->away || !(t_left > 0.0)) return ERR_OK;
    const size_t n = d->n;
    size_t any = 0;
    for (size_t p = 0; p < n; p++) any += d->away[p];
    if (!any) return ERR_OK;
    if (!d->frozen) {
        d->frozen = calloc(n, 1);
        if (!d->frozen) return err_set(e, ERR_RUNTIME, "out of memory for %zu grains", n);
        active_rebuild(d);
    }
    if (!d->ghost) {
        d->ghost = calloc(n, 1);
        d->parked = calloc(n, 1);
        d->dep_vel = calloc(9 * n, sizeof *d->dep_vel);
        d->park_z = NAN;
        if (!d->ghost || !d->parked || !d->dep_vel)
            return err_set(e, ERR_RUNTIME, "out of memory for %zu grains", n);
    }
    /* the potential energy of the contacts inside the pieces goes with them */
    const int c = d->cur;
    for (size_t k = 0; k < d->nl.np; k++) {
        const int32_t i = d->nl.pi[k], j = d->nl.pj[k];
        if (!d->pact[k] || !d->away[i] || !d->away[j]) continue;
        double el, adh;
        d->cm.law->energy(&d->cm, d->pdelta[c][k], d->prred[k], d->ps[c][k], &el, &adh);
        d->diss[DEM_DISS_DEPART] += el + adh;
    }
    const double tau = d->par.drag_tau, rdrag2 = d->par.drag_radius * d->par.drag_radius;
    uint8_t *fz = d->frozen;
    for (size_t r = 0; r < n; r++) {
        if ((size_t)d->dep_root[r] != r || !(d->dep_flag[r] & DEP_AWAY)) continue;
        /* the piece flies on rigidly with its centre of mass: a straight
         * line, or the drag's exponential (v' = -v / tau, docs/physics.md)
         * when it is all pile grains beyond the drag radius */
        const double *S = d->dep_sum + DEP_NSUM * r;
        double x[3] = {S[DEP_MX] / S[DEP_M], S[DEP_MY] / S[DEP_M], S[DEP_MZ] / S[DEP_M]};
        double v[3] = {S[DEP_PX] / S[DEP_M], S[DEP_PY] / S[DEP_M], S[DEP_PZ] / S[DEP_M]};
        int dragged = tau > 0.0 && x[0] * x[0] + x[1] * x[1] > rdrag2;
        for (size_t p = 0; p < n && dragged; p++)
            if ((size_t)d->dep_root[p] == r && d->origin[p] != DEM_ORIGIN_PILE) dragged = 0;
        double f = dragged ? exp(-t_left / tau) : 1.0, path = dragged ? tau * (1.0 - f) : t_left;
        for (size_t p = 0; p < n; p++) {
            if ((size_t)d->dep_root[p] != r) continue;
            /* kept by original index: the spatial sort permutes the rows */
            double *q = d->dep_vel + 9 * (size_t)d->id[p];
            q[0] = f * DEM_VX(d, p), q[1] = f * DEM_VY(d, p), q[2] = f * DEM_VZ(d, p);
            q[3] = DEM_WX(d, p), q[4] = DEM_WY(d, p), q[5] = DEM_WZ(d, p);
            q[6] = path * v[0], q[7] = path * v[1], q[8] = path * v[2];
            d->diss[DEM_DISS_DEPART] += grain_ekin(d, p);
            put_at_rest(d, p);
            if (!fz[p]) d->nactive--, d->na_dead++;
            fz[p] = DEM_PINNED;
            d->ghost[d->id[p]] = 1;
            (*removed)++;
        }
    }
    /* a new list without them (build_list leaves ghosts out) */
    return build_list(d, e);
}

void dem_depart_finish(dem_t *d)
{
    if (!d->ghost) return;
    for (size_t p = 0; p < d->n; p++) {
        if (!d->ghost[d->id[p]]) continue;
        const double *q = d->dep_vel + 9 * (size_t)d->id[p];
        DEM_VX(d, p) = q[0], DEM_VY(d, p) = q[1], DEM_VZ(d, p) = q[2];
        DEM_WX(d, p) = q[3], DEM_WY(d, p) = q[4], DEM_WZ(d, p) = q[5];
        DEM_X(d, p) += q[6], DEM_Y(d, p) += q[7], DEM_Z(d, p) += q[8];
    }
}

double dem_min_contact_time(const dem_t *d, double v)
{
    return contact_hertz_time(&d->cm, 0.5 * d->r_min, 0.5 * d->m_min, v);
}

int dem_check(dem_t *d, const dem_diag_t *g, err_t *e)
{
    for (size_t p = 0; p < d->n; p++) {
        double s = DEM_X(d, p) + DEM_Y(d, p) + DEM_Z(d, p) + DEM_VX(d, p) + DEM_VY(d, p) +
                   DEM_VZ(d, p) + DEM_WX(d, p) + DEM_WY(d, p) + DEM_WZ(d, p) + DEM_FX(d, p) +
                   DEM_FY(d, p) + DEM_FZ(d, p);
        if (!isfinite(s)) {
            d->fail = DEM_FAIL_NAN;
            return err_set(e, ERR_RUNTIME, "step %ld (t = %.6g s): grain %lld has a non-finite "
                           "position, velocity, spin or force", d->step, d->t, (long long)d->id[p]);
        }
    }
    /* the timestep first: a step too long for the scene's speeds is the
     * cause of whatever else goes wrong (and is retried at dt / 2) */
    double v = 2.0 * g->vmax;
    if (v > 0.0) {
        double tc = dem_min_contact_time(d, v);
        if (d->par.dt > d->par.dt_max_fraction * tc) {
            size_t pm = 0;
            double best = -1;
            for (size_t p = 0; p < d->n; p++) {
                double v2 = DEM_VX(d, p) * DEM_VX(d, p) + DEM_VY(d, p) * DEM_VY(d, p) +
                            DEM_VZ(d, p) * DEM_VZ(d, p);
                if (v2 > best) best = v2, pm = p;
            }
            d->fail = DEM_FAIL_DT;
            return err_set(e, ERR_RUNTIME,
                           "step %ld (t = %.6g s): timestep %.4g s exceeds %g of the shortest "
                           "contact time %.4g s (grain %lld moves at %.4g m/s)", d->step, d->t,
                           d->par.dt, d->par.dt_max_fraction, tc, (long long)d->id[pm], sqrt(best));
        }
    }
    /* the Hertz range (par.overlap_hertz): an excursion beyond it is kept
     * and counted, the run goes on; only overlap_max stops it */
    if (g->max_overlap_ratio > d->overlap_peak) d->overlap_peak = g->max_overlap_ratio;
    if (d->par.overlap_hertz > 0.0 && g->max_overlap_ratio > d->par.overlap_hertz)
        d->overlap_beyond++;
    if (g->max_overlap_ratio > d->par.overlap_max) {
        const int c = d->cur;
        for (size_t k = 0; k < d->nl.np; k++)
            if (d->pact[k] && d->pdelta[c][k] / d->prred[k] > d->par.overlap_max) {
                const int32_t i = d->nl.pi[k], j = d->nl.pj[k];
                double ex = DEM_X(d, i) - DEM_X(d, j), ey = DEM_Y(d, i) - DEM_Y(d, j),
                       ez = DEM_Z(d, i) - DEM_Z(d, j), dist = sqrt(ex * ex + ey * ey + ez * ez);
                double vn = -((DEM_VX(d, i) - DEM_VX(d, j)) * ex + (DEM_VY(d, i) - DEM_VY(d, j)) * ey +
                              (DEM_VZ(d, i) - DEM_VZ(d, j)) * ez) / dist;
                static const char *const oname[2] = {"pile", "projectile"};
                d->fail = DEM_FAIL_OVERLAP;
                /* the pair named with what tells the cause: radii, origins,
                 * contacts (coordination at the last step), approach speed */
                return err_set(e, ERR_RUNTIME,
                               "step %ld (t = %.6g s): grains %lld and %lld overlap by %.4g of "
                               "R_red (limit model.overlap_max = %g; radii %.3g and %.3g m, %s "
                               "and %s, %g and %g contacts, approaching at %.3g m/s)", d->step,
                               d->t, (long long)d->id[i], (long long)d->id[j],
                               d->pdelta[c][k] / d->prred[k], d->par.overlap_max, DEM_R(d, i),
                               DEM_R(d, j), oname[d->origin[i] ? 1 : 0],
                               oname[d->origin[j] ? 1 : 0], d->pred[DEM_PRED * (size_t)i + DEM_PRED_NC],
                               d->pred[DEM_PRED * (size_t)j + DEM_PRED_NC], vn);
            }
        d->fail = DEM_FAIL_OVERLAP;
        return err_set(e, ERR_RUNTIME, "step %ld: a grain overlaps the chondrule wall by %.4g of "
                       "R_red (limit model.overlap_max = %g)", d->step, g->max_overlap_ratio,
                       d->par.overlap_max);
    }
    return ERR_OK;
}

void dem_state(const dem_t *d, double *pos, double *vel, double *omega)
{
    for (size_t p = 0; p < d->n; p++) {
        size_t q = (size_t)d->id[p];
        if (pos)
            pos[3 * q] = DEM_X(d, p), pos[3 * q + 1] = DEM_Y(d, p), pos[3 * q + 2] = DEM_Z(d, p);
        if (vel)
            vel[3 * q] = DEM_VX(d, p), vel[3 * q + 1] = DEM_VY(d, p), vel[3 * q + 2] = DEM_VZ(d, p);
        if (omega) {
            omega[3 * q] = DEM_WX(d, p);
            omega[3 * q + 1] = DEM_WY(d, p);
            omega[3 * q + 2] = DEM_WZ(d, p);
        }
    }
}

void dem_contact_point(const dem_t *d, int64_t k, double *pt)
{
    int32_t i = d->nl.pi[k], j = d->nl.pj[k];
    double ex = DEM_X(d, i) - DEM_X(d, j), ey = DEM_Y(d, i) - DEM_Y(d, j),
           ez = DEM_Z(d, i) - DEM_Z(d, j);
    double dist = sqrt(ex * ex + ey * ey + ez * ez);
    double a = DEM_R(d, i) - 0.5 * (DEM_R(d, i) + DEM_R(d, j) - dist);
    pt[0] = DEM_X(d, i) - a * ex / dist;
    pt[1] = DEM_Y(d, i) - a * ey / dist;
    pt[2] = DEM_Z(d, i) - a * ez / dist;
}
