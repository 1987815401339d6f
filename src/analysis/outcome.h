/* outcome: what one collision did to the rim, as a pure function of the
 * grains' reference and final states (docs/analysis.md has every definition
 * and threshold; the paper's section 2.2 and 3).
 *
 *  - attached / lost: a grain is attached when a chain of grain-grain
 *    contacts links it to a grain that touches the chondrule surface.  Two
 *    grains touch when |p_i - p_j| <= (r_i + r_j)(1 + tol); a grain touches
 *    the surface when its gap |p - c| - R_ch - r <= tol r.  Components are
 *    found by union-find over a sorted cell grid (cell edge 2 r_max (1 + tol)),
 *    so scattered grains far from the pile cost nothing extra.  A pile grain
 *    is lost when it is attached in the reference state and not at the end;
 *    a pile grain not attached in the reference state is loose (counted
 *    apart, never lost or displaced).  A projectile monomer is lost when it
 *    is not attached at the end.
 *  - displaced: an attached grain whose position relative to the chondrule
 *    centre changed by more than the displacement fraction (paper: 1 %):
 *    |p1 - p0| > f |p0 - c|.  A displaced grain that is also lost counts as
 *    lost only.
 *  - ranges: the largest distance from the first-contact point to the
 *    reference position of a displaced (resp. lost) pile grain; 0 if none.
 *  - rim after: rim_measure over the attached grains (pile grains and
 *    projectile monomers); rim before: rim_measure over the attached pile
 *    grains at their reference positions; mass change = mass after - mass
 *    before.
 *  - mean radius of lost pile grains (NaN if none) and of the grains of the
 *    rim after (attached grains of both origins).
 *  - fate: fragmented, bounced, restructured or stuck (outcome_fate).
 *  - the alternative readings of the paper's words (docs/outcomes.md), from
 *    the same states: lost_pile_isolated, the lost pile grains that touch no
 *    grain at the end (the literal "in contact with no other dust grain":
 *    a detached cluster is not lost), and displaced_pile_cluster, the lost
 *    pile grains of detached clusters that moved (displaced under that
 *    reading); displaced_pile_radial, the kept pile grains whose distance to
 *    the centre changed by more than the fraction, ||p1 - c| - |p0 - c|| >
 *    f |p0 - c| (the radial reading of "position relative to the core");
 *    thickness1_pile and porosity1_pile, the rim after without the
 *    projectile's monomers.  The records' default columns keep the readings
 *    the paper most likely used.
 * Frame: docs/data.md (chondrule centre (0,0,-R_ch), pile axis +z). */
#ifndef DUSTRIM_OUTCOME_H
#define DUSTRIM_OUTCOME_H

#include <stddef.h>

#include "conf.h"
#include "err.h"
#include "record.h"
#include "rim.h"

enum { OUTCOME_STUCK = 0, OUTCOME_BOUNCED = 1, OUTCOME_RESTRUCTURED = 2, OUTCOME_FRAGMENTED = 3 };
enum { OUTCOME_PILE = 0, OUTCOME_PROJECTILE = 1 };   /* grain origin codes (docs/data.md) */

typedef struct {
    double contact_tol;          /* 1, relative gap tolerance of a contact (grain-grain and grain-surface) */
    double displace_fraction;    /* 1, displacement / initial distance to the centre above which a grain is displaced (paper: 0.01) */
    double fragment_fraction;    /* 1, lost pile grains / pile grains at or above which the fate is "fragmented" */
    double restructure_fraction; /* 1, (displaced + lost) pile grains / pile grains above which the fate is "restructured" */
    double mass_fraction;        /* 1, share of the rim mass under the thickness (paper: 0.95) */
    double core_fraction;        /* 1, porosity cylinder radius / pile radius (paper: 0.5) */
    long samples;                /* 1, quasi-random points of the porosity estimate */
} outcome_params;

/* One collision's grains.  Rows: any order; origin says which are pile
 * grains and which projectile monomers.  pos0 is the reference state: the
 * collide stage passes the first-contact frame (pile grains have not moved
 * yet; the projectile is where it first touches), so that a projectile
 * monomer counts as displaced only when it moved after touching. */
typedef struct {
    size_t n;                    /* 1, grains */
    const double *pos0;          /* m, n x 3, reference positions */
    const double *pos1;          /* m, n x 3, final positions */
    const double *radius;        /* m, n */
    const double *mass;          /* kg, n */
    const unsigned char *origin; /* 1, n: OUTCOME_PILE or OUTCOME_PROJECTILE */
    double first_contact[3];     /* m, the first projectile-rim contact point */
    double chondrule_radius;     /* m, R_ch */
    double pile_radius;          /* m, radial extent of the patch */
} outcome_scene;

/* Per-grain classification (optional output of outcome_analyse). */
enum { OUTCOME_UNDISTURBED = 0, OUTCOME_DISPLACED = 1, OUTCOME_LOST = 2, OUTCOME_LOOSE = 3 };
/* "0 undisturbed, ..." for attributes and docs. */
#define OUTCOME_CLASS_CODES "0 undisturbed, 1 displaced, 2 lost, 3 loose (not attached before)"

/* The keys of the [outcome] section, offsets relative to an outcome_params.
 * A program whose parameter struct holds an outcome_params at offset base
 * gets shifted copies with outcome_conf_keys_at (out has room for
 * outcome_nkeys entries). */
extern const conf_key outcome_keys[];
extern const size_t outcome_nkeys;
void outcome_conf_keys_at(size_t base, conf_key *out);

/* Fill the defaults (the values of outcome_keys). */
void outcome_defaults(outcome_params *p);

/* attached[i] = 1 when grain i is connected to the chondrule surface in the
 * state pos (n x 3).  Union-find over a sorted cell grid. */
int outcome_attached(const outcome_params *p, size_t n, const double *pos, const double *radius,
                     double chondrule_radius, unsigned char *attached, err_t *e);

/* Fill the outcome fields of rec (displaced_*, lost_*, loose_pile, ranges, thickness0/1,
 * porosity0/1, mass0/1, dmass, mean radii, fate, pile_count, proj_count, and the
 * alternative readings' lost_pile_isolated, displaced_pile_cluster,
 * displaced_pile_radial, thickness1_pile, porosity1_pile);
 * inputs and cost fields are left alone.  cls (NULL or n bytes) receives the
 * per-grain class OUTCOME_UNDISTURBED / DISPLACED / LOST / LOOSE. */
int outcome_analyse(const outcome_params *p, const outcome_scene *s, record_t *rec,
                    unsigned char *cls, err_t *e);

/* The fate label from counts (see docs/analysis.md):
 * fragmented if lost_pile >= fragment_fraction * pile_count;
 * else bounced if no projectile monomer stays;
 * else restructured if displaced_pile + lost_pile > restructure_fraction * pile_count;
 * else stuck. */
int outcome_fate(const outcome_params *p, long pile_count, long displaced_pile, long lost_pile,
                 long proj_count, long lost_proj);

/* A collision's grains read from a collision.h5 (schema dustrim-collision
 * v1, docs/data.md): radius, mass, origin, final positions, and as the
 * reference state the first-contact frame (/frames/first_contact/position;
 * /grains/initial_position when the file has no such frame); first-contact
 * point, chondrule and pile radius from the root attributes.  The scene's
 * pointers point into the loaded arrays. */
typedef struct {
    outcome_scene scene;
    double *pos0, *pos1, *radius, *mass;   /* m, m, m, kg */
    unsigned char *origin;                 /* 1 */
    int reference_is_first_contact;        /* 1 if pos0 is the first-contact frame */
} outcome_loaded;

#define OUTCOME_COLLISION_SCHEMA "dustrim-collision"
#define OUTCOME_COLLISION_VERSION 1

int outcome_load_collision(const char *path, outcome_loaded *out, err_t *e);
void outcome_loaded_free(outcome_loaded *s);

/* The outcome classification of one stored frame of a collision file (the
 * renderer's and dustrim-export's, so that a picture shows the record's
 * classes): the grains and the reference state of path as
 * outcome_load_collision reads them, pos (n x 3, m) in place of the final
 * positions.  cls (n bytes) gets the per-grain class, rec (NULL or a record)
 * the counts; n must be the file's grain count. */
int outcome_classify_frame(const outcome_params *p, const char *path, size_t n, const double *pos,
                           unsigned char *cls, record_t *rec, err_t *e);

/* Name of a fate code ("stuck", ...); "unknown" outside the range. */
const char *outcome_fate_name(long fate);

#endif
