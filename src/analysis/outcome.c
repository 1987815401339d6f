/* outcome: per-collision outcome analysis (definitions in outcome.h and
 * docs/analysis.md). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "outcome.h"
#include "unionfind.h"
#include "valid.h"

#define P(field) offsetof(outcome_params, field)
const conf_key outcome_keys[] = {
    {"outcome", "contact_tol", CONF_REAL, "1", "0.01", 0, 0.5, NULL, P(contact_tol),
     "two grains touch when their centre distance is at most (r_i + r_j)(1 + contact_tol); a "
     "grain touches the chondrule surface when its gap is at most contact_tol r (covers the "
     "adhesive equilibrium overlap and grains still separating at the end of the run)"},
    {"outcome", "displace_fraction", CONF_REAL, "1", "0.01", 1e-6, 0.5, NULL,
     P(displace_fraction),
     "a kept grain is displaced when |p1 - p0| exceeds this fraction of |p0 - c| (paper "
     "section 2.2: 1 %)"},
    {"outcome", "fragment_fraction", CONF_REAL, "1", "0.1", 1e-6, 1, NULL, P(fragment_fraction),
     "fate fragmented when at least this share of the pile grains is lost"},
    {"outcome", "restructure_fraction", CONF_REAL, "1", "0.01", 0, 1, NULL,
     P(restructure_fraction),
     "fate restructured when more than this share of the pile grains is displaced or lost"},
    {"outcome", "mass_fraction", CONF_REAL, "1", "0.95", 0.5, 1, NULL, P(mass_fraction),
     "share of the rim mass under the thickness (paper section 3: 95 %)"},
    {"outcome", "core_fraction", CONF_REAL, "1", "0.5", 0.05, 1, NULL, P(core_fraction),
     "porosity cylinder radius over pile radius (paper section 3: half)"},
    {"outcome", "samples", CONF_INT, "1", "131072", 1024, 1e8, NULL, P(samples),
     "Sobol points of the porosity estimate (2^17: error below 1e-3, tests/test_rim.c)"},
};
#undef P
const size_t outcome_nkeys = sizeof outcome_keys / sizeof outcome_keys[0];

void outcome_conf_keys_at(size_t base, conf_key *out)
{
    for (size_t i = 0; i < outcome_nkeys; i++) {
        out[i] = outcome_keys[i];
        out[i].offset += base;
    }
}

void outcome_defaults(outcome_params *p)
{
    /* The same numbers as the defaults of outcome_keys (checked in
     * tests/test_outcome.c against conf_defaults). */
    p->contact_tol = 0.01;
    p->displace_fraction = 0.01;
    p->fragment_fraction = 0.1;
    p->restructure_fraction = 0.01;
    p->mass_fraction = 0.95;
    p->core_fraction = 0.5;
    p->samples = 131072;
}

/* ---- sorted cell grid ----------------------------------------------------- */

typedef struct {
    int64_t c[3];   /* 1, cell coordinates */
    size_t i;       /* 1, grain row */
} outcome_cell;

static int outcome_cmp_cell(const void *pa, const void *pb)
{
    const outcome_cell *a = pa, *b = pb;
    for (int d = 0; d < 3; d++)
        if (a->c[d] != b->c[d]) return a->c[d] < b->c[d] ? -1 : 1;
    return (a->i > b->i) - (a->i < b->i);
}

/* First entry whose cell is >= c (entries sorted by cell, then row). */
static size_t outcome_lower(const outcome_cell *cells, size_t n, const int64_t c[3])
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        int less = 0;
        for (int d = 0; d < 3; d++) {
            if (cells[mid].c[d] != c[d]) {
                less = cells[mid].c[d] < c[d];
                break;
            }
        }
        if (less) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* Largest |cell coordinate| allowed: keeps floor(x / h) and its +-1
 * neighbours inside int64 (positions farther than this many cells are a
 * runaway state, refused). */
#define OUTCOME_CELL_LIMIT 1e15

/* The contact graph of a state: attached[i] = 1 when grain i is linked to
 * the surface; touching (NULL or n bytes) gets 1 where grain i touches some
 * other grain (whatever that grain is linked to). */
static int outcome_graph(const outcome_params *p, size_t n, const double *pos,
                         const double *radius, double chondrule_radius, unsigned char *attached,
                         unsigned char *touching, err_t *e)
{
    if (!(chondrule_radius > 0))
        return err_set(e, ERR_INPUT, "outcome: chondrule radius %g must be > 0", chondrule_radius);
    if (n == 0) return ERR_OK;
    double rmax = 0;
    for (size_t i = 0; i < n; i++) {
        if (!(radius[i] > 0) || !isfinite(radius[i]))
            return err_set(e, ERR_INPUT, "outcome: grain %zu has radius %g", i, radius[i]);
        for (int d = 0; d < 3; d++)
            if (!isfinite(pos[3 * i + d]))
                return err_set(e, ERR_INPUT, "outcome: grain %zu has a non-finite position", i);
        if (radius[i] > rmax) rmax = radius[i];
    }
    const double tol = p->contact_tol;
    const double h = 2 * rmax * (1 + tol);   /* any touching pair lies in adjacent cells */
    unionfind_t uf;
    int st = unionfind_init(&uf, n + 1, "the contact graph", e);
    outcome_cell *cells = st == ERR_OK ? err_malloc(e, n, sizeof *cells, "contact cells") : NULL;
    if (!cells) {
        st = ERR_RUNTIME;
        goto done;
    }
    const size_t surface = n;   /* virtual node: the chondrule surface */
    if (touching) memset(touching, 0, n);
    for (size_t i = 0; i < n; i++) {
        cells[i].i = i;
        for (int d = 0; d < 3; d++) {
            double q = floor(pos[3 * i + d] / h);
            if (fabs(q) > OUTCOME_CELL_LIMIT) {
                st = err_set(e, ERR_INPUT, "outcome: grain %zu is %g m from the origin", i,
                             pos[3 * i + d]);
                goto done;
            }
            cells[i].c[d] = (int64_t)q;
        }
        double dx = pos[3 * i], dy = pos[3 * i + 1], dz = pos[3 * i + 2] + chondrule_radius;
        double gap = sqrt(dx * dx + dy * dy + dz * dz) - chondrule_radius - radius[i];
        if (gap <= tol * radius[i]) unionfind_union(&uf, i, surface);
    }
    qsort(cells, n, sizeof *cells, outcome_cmp_cell);
    for (size_t k = 0; k < n; k++) {
        const size_t i = cells[k].i;
        const double *pi = pos + 3 * i;
        for (int ox = -1; ox <= 1; ox++)
            for (int oy = -1; oy <= 1; oy++)
                for (int oz = -1; oz <= 1; oz++) {
                    int64_t c[3] = {cells[k].c[0] + ox, cells[k].c[1] + oy, cells[k].c[2] + oz};
                    for (size_t m = outcome_lower(cells, n, c);
                         m < n && cells[m].c[0] == c[0] && cells[m].c[1] == c[1] &&
                         cells[m].c[2] == c[2];
                         m++) {
                        const size_t j = cells[m].i;
                        if (j <= i) continue;   /* each pair once */
                        const double *pj = pos + 3 * j;
                        double ddx = pi[0] - pj[0], ddy = pi[1] - pj[1], ddz = pi[2] - pj[2];
                        double reach = (radius[i] + radius[j]) * (1 + tol);
                        if (ddx * ddx + ddy * ddy + ddz * ddz <= reach * reach) {
                            unionfind_union(&uf, i, j);
                            if (touching) touching[i] = touching[j] = 1;
                        }
                    }
                }
    }
    const size_t root = unionfind_find(&uf, surface);
    for (size_t i = 0; i < n; i++) attached[i] = unionfind_find(&uf, i) == root;
done:
    unionfind_free(&uf);
    free(cells);
    return st;
}

int outcome_attached(const outcome_params *p, size_t n, const double *pos, const double *radius,
                     double chondrule_radius, unsigned char *attached, err_t *e)
{
    return outcome_graph(p, n, pos, radius, chondrule_radius, attached, NULL, e);
}

/* ---- fate ------------------------------------------------------------------ */

int outcome_fate(const outcome_params *p, long pile_count, long displaced_pile, long lost_pile,
                 long proj_count, long lost_proj)
{
    double np = pile_count > 0 ? (double)pile_count : 1;
    if (lost_pile >= p->fragment_fraction * np && lost_pile > 0) return OUTCOME_FRAGMENTED;
    if (proj_count > 0 && lost_proj >= proj_count) return OUTCOME_BOUNCED;
    if (displaced_pile + lost_pile > p->restructure_fraction * np) return OUTCOME_RESTRUCTURED;
    return OUTCOME_STUCK;
}

const char *outcome_fate_name(long fate)
{
    static const char *const names[] = {"stuck", "bounced", "restructured", "fragmented"};
    return fate >= 0 && fate <= OUTCOME_FRAGMENTED ? names[fate] : "unknown";
}

/* ---- the analysis ----------------------------------------------------------- */

static double outcome_dist(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

int outcome_analyse(const outcome_params *p, const outcome_scene *s, record_t *rec,
                    unsigned char *cls, err_t *e)
{
    if (!(s->pile_radius > 0))
        return err_set(e, ERR_INPUT, "outcome: pile radius %g must be > 0", s->pile_radius);
    const size_t n = s->n;
    for (size_t i = 0; i < n; i++)
        if (s->origin[i] != OUTCOME_PILE && s->origin[i] != OUTCOME_PROJECTILE)
            return err_set(e, ERR_INPUT, "outcome: grain %zu has origin %d (0 pile, 1 projectile)",
                           i, s->origin[i]);
    unsigned char *att = err_malloc(e, n ? n : 1, 1, "attached flags");
    unsigned char *att0 = err_malloc(e, n ? n : 1, 1, "attached-before flags");
    unsigned char *pile = err_malloc(e, n ? n : 1, 1, "pile flags");
    unsigned char *touch = err_malloc(e, n ? n : 1, 1, "touching flags");
    unsigned char *pile1 = err_malloc(e, n ? n : 1, 1, "kept pile flags");
    int st = ERR_OK;
    if (!att || !att0 || !pile || !touch || !pile1) {
        st = e->code;
        goto done;
    }
    ERR_TRY_GOTO(st, outcome_graph(p, n, s->pos1, s->radius, s->chondrule_radius, att, touch, e),
                 done);
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < 3; d++)
            if (!isfinite(s->pos0[3 * i + d])) {
                st = err_set(e, ERR_INPUT, "outcome: grain %zu has a non-finite reference position",
                             i);
                goto done;
            }
    /* lost means linked before and detached after: the reference state's links */
    ERR_TRY_GOTO(st, outcome_attached(p, n, s->pos0, s->radius, s->chondrule_radius, att0, e),
                 done);

    const double c[3] = {0, 0, -s->chondrule_radius};
    long npile = 0, nproj = 0, dpile = 0, lpile = 0, dproj = 0, lproj = 0, nkept = 0, loose = 0;
    long lone = 0, dcluster = 0, dradial = 0;   /* the alternative readings (outcome.h) */
    double range_d = 0, range_l = 0, sum_r_lost = 0, sum_r_kept = 0;
    for (size_t i = 0; i < n; i++) {
        const double *p0 = s->pos0 + 3 * i, *p1 = s->pos1 + 3 * i;
        const int is_pile = s->origin[i] == OUTCOME_PILE;
        /* the rim before: the pile grains linked to the surface */
        pile[i] = (unsigned char)(is_pile && att0[i]);
        const double r0 = outcome_dist(p0, c), limit = p->displace_fraction * r0;
        const int moved = outcome_dist(p1, p0) > limit;
        /* the rim after without the projectile's grains */
        pile1[i] = (unsigned char)(is_pile && att[i]);
        unsigned char k = att[i] ? (moved ? OUTCOME_DISPLACED : OUTCOME_UNDISTURBED) : OUTCOME_LOST;
        if (is_pile && !att0[i]) k = OUTCOME_LOOSE;
        if (cls) cls[i] = k;
        if (att[i]) {
            nkept++;
            sum_r_kept += s->radius[i];
        }
        if (is_pile) {
            npile++;
            double dist = outcome_dist(p0, s->first_contact);
            if (k == OUTCOME_LOST) {
                lpile++;
                sum_r_lost += s->radius[i];
                if (dist > range_l) range_l = dist;
                /* the literal reading: lost only if it touches nothing; a
                 * grain of a detached cluster stays, displaced if it moved */
                if (!touch[i]) lone++;
                else if (moved) dcluster++;
            } else if (k == OUTCOME_DISPLACED || k == OUTCOME_UNDISTURBED) {
                if (k == OUTCOME_DISPLACED) {
                    dpile++;
                    if (dist > range_d) range_d = dist;
                }
                /* the radial reading: the change of the distance to the centre */
                if (fabs(outcome_dist(p1, c) - r0) > limit) dradial++;
            } else if (k == OUTCOME_LOOSE) {
                loose++;
            }
        } else {
            nproj++;
            if (k == OUTCOME_LOST) lproj++;
            else if (k == OUTCOME_DISPLACED) dproj++;
        }
    }
    rim_geom g = {s->chondrule_radius, s->pile_radius, p->mass_fraction, p->core_fraction,
                  p->samples};
    rim_state before, after;
    ERR_TRY_GOTO(st, rim_measure(&g, s->pos0, s->radius, s->mass, pile, n, &before, e), done);
    ERR_TRY_GOTO(st, rim_measure(&g, s->pos1, s->radius, s->mass, att, n, &after, e), done);
    rim_state after_pile;
    ERR_TRY_GOTO(st, rim_measure(&g, s->pos1, s->radius, s->mass, pile1, n, &after_pile, e),
                 done);

    rec->pile_count = npile;
    rec->proj_count = nproj;
    rec->displaced_pile = dpile;
    rec->lost_pile = lpile;
    rec->loose_pile = loose;
    rec->displaced_proj = dproj;
    rec->lost_proj = lproj;
    rec->range_displaced = range_d;
    rec->range_lost = range_l;
    rec->thickness0 = before.thickness;
    rec->porosity0 = before.porosity;
    rec->mass0 = before.mass;
    rec->thickness1 = after.thickness;
    rec->porosity1 = after.porosity;
    rec->mass1 = after.mass;
    rec->dmass = after.mass - before.mass;
    rec->mean_r_lost = lpile > 0 ? sum_r_lost / (double)lpile : NAN;
    rec->mean_r_kept = nkept > 0 ? sum_r_kept / (double)nkept : NAN;
    rec->fate = outcome_fate(p, npile, dpile, lpile, nproj, lproj);
    rec->lost_pile_isolated = lone;
    rec->displaced_pile_cluster = dcluster;
    rec->displaced_pile_radial = dradial;
    rec->thickness1_pile = after_pile.thickness;
    rec->porosity1_pile = after_pile.porosity;
done:
    free(att);
    free(att0);
    free(pile);
    free(touch);
    free(pile1);
    return st;
}

/* ---- collision.h5 ------------------------------------------------------------ */

void outcome_loaded_free(outcome_loaded *s)
{
    free(s->pos0);
    free(s->pos1);
    free(s->radius);
    free(s->mass);
    free(s->origin);
    memset(s, 0, sizeof *s);
}

/* An n x 3 array of positions: its shape and every value finite (issue 16). */
static int outcome_read_vec(h5io_file *f, const char *path, size_t n, double **out, err_t *e)
{
    size_t d[2];
    void *buf = NULL;
    ERR_TRY(h5io_read(f, path, H5IO_F64, 2, d, &buf, "m", e));
    *out = buf;
    ERR_TRY(valid_shape(f->path, path, 2, d, n, 3, e));
    return valid_reals(f->path, path, *out, n, 3, -INFINITY, 0, INFINITY, e);
}

/* The values of what outcome_load_collision read (issue 16, "values not
 * checked"): every grain's radius and mass finite and > 0, its origin a pile
 * (0) or projectile (1) grain, the scene's radii finite and > 0, the first
 * contact point finite, or NaN in all three coordinates (no contact). */
static int outcome_check_collision(const char *path, const outcome_loaded *L, size_t n,
                                   const double fc[3], err_t *e)
{
    ERR_TRY(valid_reals(path, "/grains/radius", L->radius, n, 1, 0, 1, INFINITY, e));
    ERR_TRY(valid_reals(path, "/grains/mass", L->mass, n, 1, 0, 1, INFINITY, e));
    for (size_t i = 0; i < n; i++)
        if (L->origin[i] != OUTCOME_PILE && L->origin[i] != OUTCOME_PROJECTILE)
            return err_set(e, ERR_INPUT, "%s: /grains/origin row %zu: %u is not %d (pile) or %d "
                                         "(projectile)", path, i, (unsigned)L->origin[i],
                           OUTCOME_PILE, OUTCOME_PROJECTILE);
    ERR_TRY(valid_positive(path, "chondrule_radius", L->scene.chondrule_radius, e));
    ERR_TRY(valid_positive(path, "pile_radius", L->scene.pile_radius, e));
    int nans = isnan(fc[0]) + isnan(fc[1]) + isnan(fc[2]);
    if (nans == 3) return ERR_OK;
    for (int k = 0; k < 3; k++)
        if (!isfinite(fc[k]))
            return err_set(e, ERR_INPUT, "%s: attribute first_contact_%c: %g is not a finite "
                                         "number (all three NaN: no contact)", path, "xyz"[k],
                           fc[k]);
    return ERR_OK;
}

int outcome_load_collision(const char *path, outcome_loaded *out, err_t *e)
{
    memset(out, 0, sizeof *out);
    h5io_file f;
    ERR_TRY(h5io_open(&f, path, OUTCOME_COLLISION_SCHEMA, OUTCOME_COLLISION_VERSION, e));
    size_t d[1], dm[1], dorg[1];
    void *r = NULL, *m = NULL, *o = NULL;
    int st = h5io_read(&f, "/grains/radius", H5IO_F64, 1, d, &r, "m", e);
    out->radius = r;
    if (st == ERR_OK) st = h5io_read(&f, "/grains/mass", H5IO_F64, 1, dm, &m, "kg", e);
    out->mass = m;
    if (st == ERR_OK) st = h5io_read(&f, "/grains/origin", H5IO_U8, 1, dorg, &o, "1", e);
    out->origin = o;
    size_t n = d[0];
    if (st == ERR_OK) st = valid_shape(path, "/grains/mass", 1, dm, n, 1, e);
    if (st == ERR_OK) st = valid_shape(path, "/grains/origin", 1, dorg, n, 1, e);
    out->reference_is_first_contact = h5io_exists(&f, "/frames/first_contact/position");
    if (st == ERR_OK)
        st = outcome_read_vec(&f, out->reference_is_first_contact ? "/frames/first_contact/position"
                                                                  : "/grains/initial_position",
                              n, &out->pos0, e);
    if (st == ERR_OK) st = outcome_read_vec(&f, "/final/position", n, &out->pos1, e);
    outcome_scene *s = &out->scene;
    if (st == ERR_OK) st = h5io_get_attr_f64(&f, "/", "chondrule_radius", &s->chondrule_radius, e);
    if (st == ERR_OK) st = h5io_get_attr_f64(&f, "/", "pile_radius", &s->pile_radius, e);
    if (st == ERR_OK) st = h5io_get_attr_f64(&f, "/", "first_contact_x", &s->first_contact[0], e);
    if (st == ERR_OK) st = h5io_get_attr_f64(&f, "/", "first_contact_y", &s->first_contact[1], e);
    if (st == ERR_OK) st = h5io_get_attr_f64(&f, "/", "first_contact_z", &s->first_contact[2], e);
    h5io_close(&f);
    if (st == ERR_OK) st = outcome_check_collision(path, out, n, s->first_contact, e);
    if (st != ERR_OK) {
        outcome_loaded_free(out);
        return st;
    }
    s->n = n;
    s->pos0 = out->pos0;
    s->pos1 = out->pos1;
    s->radius = out->radius;
    s->mass = out->mass;
    s->origin = out->origin;
    return ERR_OK;
}

int outcome_classify_frame(const outcome_params *p, const char *path, size_t n, const double *pos,
                           unsigned char *cls, record_t *rec, err_t *e)
{
    outcome_loaded L;
    ERR_TRY(outcome_load_collision(path, &L, e));
    int st = ERR_OK;
    if (L.scene.n != n)
        st = err_set(e, ERR_INPUT, "%s: %zu grains, the frame has %zu", path, L.scene.n, n);
    record_t tmp;
    memset(&tmp, 0, sizeof tmp);
    L.scene.pos1 = pos;
    if (st == ERR_OK) st = outcome_analyse(p, &L.scene, rec ? rec : &tmp, cls, e);
    outcome_loaded_free(&L);
    return st;
}
