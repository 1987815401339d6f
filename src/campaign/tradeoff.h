/* tradeoff: speed against accuracy (issue 7, docs/tradeoff.md).
 *
 * A reference set of collisions (a grid of piles x projectiles x speeds
 * chosen deterministically from the libraries) is run once at reference
 * accuracy (the base collide.conf plus the reference --set list) and once at
 * each named setting (a list of --set assignments on top of the base
 * collide.conf).  Every run is analysed like a campaign collision (the
 * first-contact frame is the reference state of outcome_analyse), so each
 * gives a record_t.  For every setting the module measures the cost (CPU
 * seconds of the collision's own thread, particle-steps) and the error of
 * five normalised outcomes against the reference, per collision, aggregated,
 * and for the campaign-level means in bins of KE weighted to the campaign's
 * distribution; it marks the Pareto front of (cost, largest bin error).
 *
 * The harness knows no engine key by name: a setting is text handed to
 * collide_load as cli_sets, so a new engine knob is a new config line. */
#ifndef DUSTRIM_TRADEOFF_H
#define DUSTRIM_TRADEOFF_H

#include <stddef.h>
#include <stdint.h>

#include "campaign.h"
#include "cli.h"
#include "collide.h"
#include "conf.h"
#include "err.h"
#include "h5io.h"
#include "outcome.h"
#include "piles.h"
#include "projectiles.h"
#include "record.h"

#define TRADEOFF_SCHEMA "dustrim-tradeoff"
#define TRADEOFF_VERSION 1
#define TRADEOFF_CACHE_SCHEMA "dustrim-tradeoff-reference"
#define TRADEOFF_CACHE_VERSION 1
#define TRADEOFF_MAX_SLOTS 24     /* setting slots s1 .. s24 in tradeoff.conf */
#define TRADEOFF_MAX_LIST 32      /* numbers in one list value */
#define TRADEOFF_NAME_MAX 48      /* characters of a setting name */
#define TRADEOFF_NQ 5             /* normalised outcomes compared */
#define TRADEOFF_NONE "none"      /* the word for an empty list or an unused slot */
#define TRADEOFF_ALL "all"        /* select.high_settings: every setting */
/* record_t.status of a run a setting does not make (a high-KE case outside
 * select.high_settings): left out of that setting's summary, with the
 * reference's run of the same case. */
#define TRADEOFF_NOT_RUN (-1)

/* The five normalised outcomes (index into the q arrays). */
enum { TRADEOFF_Q_DISPLACED, TRADEOFF_Q_LOST, TRADEOFF_Q_DTHICK, TRADEOFF_Q_DPOR, TRADEOFF_Q_DMASS };
extern const char *const tradeoff_q_names[TRADEOFF_NQ];

typedef struct {
    /* [select] */
    char porosity_q[CONF_STR_MAX];   /* 1, list of pile porosity quantiles in [0,1] */
    char thickness_q[CONF_STR_MAX];  /* 1, list of pile thickness quantiles in [0,1] */
    long max_pile_grains;            /* 1, only piles with at most this many grains are candidates */
    char monomer_q[CONF_STR_MAX];    /* 1, list of mass quantiles among the monomers ("" = none) */
    char aggregate_q[CONF_STR_MAX];  /* 1, list of mass quantiles among the aggregates ("" = none) */
    long speeds;                     /* 1, speeds per (pile, projectile), log-spaced */
    double angle_deg;                /* deg, incidence angle of every reference collision */
    double angle;                    /* rad, derived */
    long seed;                       /* 1, run seed of the collisions' engine streams */
    char common[CONF_STR_MAX];       /* text, --set list for every run ("none": empty) */
    /* [select], the high-KE part (issue 14): large aggregates at high speeds */
    char high_aggregate_q[CONF_STR_MAX]; /* 1, mass quantiles among the aggregates ("none": no part) */
    char high_speeds[CONF_STR_MAX];  /* m/s, list of impact speeds of the high-KE part */
    long high_max_pile_grains;       /* 1, pile cap of the high-KE part */
    long replicates;                 /* 1, runs of every case at distinct seeds (1: once) */
    char high_settings[CONF_STR_MAX]; /* text, names of the settings run there ("all": every one) */
    /* [reference] */
    char reference[CONF_STR_MAX];    /* text, the reference --set list */
    /* [stats] */
    char ke_edges[CONF_STR_MAX];     /* J, list of KE bin edges, increasing */
    double floor;                    /* 1, smallest denominator of a relative bin error */
    double goal_speedup;             /* 1, the goal: default at least this much cheaper */
    double goal_error;               /* 1, the goal: every bin statistic within this */
    /* [settings] */
    char slot[TRADEOFF_MAX_SLOTS][CONF_STR_MAX]; /* text, "name: key=value key=value" or "none" */
} tradeoff_params;

conf_schema tradeoff_schema(void);
int tradeoff_load(const char *path, const cli_sets *sets, tradeoff_params *T, err_t *e);

/* Parse a whitespace-separated list of finite reals (at most max); "none"
 * is the empty list. */
int tradeoff_parse_list(const char *what, const char *text, double *out, size_t max, size_t *n,
                        err_t *e);

/* A named setting: its name and --set list (pointing into buf). */
typedef struct {
    char name[TRADEOFF_NAME_MAX];    /* text */
    char text[CONF_STR_MAX];         /* text, the assignments as written */
    char buf[CONF_STR_MAX];          /* storage of the tokens */
    cli_sets sets;                   /* the assignments */
} tradeoff_setting;

/* "name: a=1 b=2" -> setting; "none" (TRADEOFF_NONE) is an unused slot
 * and, for tradeoff_parse_sets, the empty list (name: letters, digits, '_' or '-'; every
 * token must contain '=').  A bare list "a=1 b=2" with name given. */
int tradeoff_parse_setting(const char *slot, tradeoff_setting *s, err_t *e);
int tradeoff_slot_unused(const char *slot);
int tradeoff_parse_sets(const char *name, const char *text, tradeoff_setting *s, err_t *e);

/* One collision of the reference set. */
typedef struct {
    size_t pile, projectile;         /* 1, library indices */
    int aggregate;                   /* 1, 0 monomer, 1 aggregate */
    double speed;                    /* m/s */
    double angle;                    /* rad, incidence angle from the pile axis */
    double ke;                       /* J, m v^2 / 2 */
    double weight;                   /* 1, campaign probability the case stands for (sums to 1) */
    long bin;                        /* 1, KE bin, -1 outside every bin */
    uint64_t seed;                   /* 1, engine stream seed */
    int high;                        /* 1, 1 for a case of the high-KE part */
} tradeoff_case;

/* The grid: selected piles x projectiles x speeds (speed k at the midpoint
 * of the k-th of `speeds` equal log intervals of [speed_min, speed_max],
 * so each stands for an equal share of the campaign's log-uniform speeds).
 * *cases is malloc'd. */
int tradeoff_cases(const tradeoff_params *T, const campaign_params *C, const piles_t *piles,
                   const projectiles_t *proj, tradeoff_case **cases, size_t *n, err_t *e);

/* Whether the setting called name runs the high-KE cases (the reference
 * and the default always do; the others when select.high_settings lists
 * them or is "all"). */
int tradeoff_high_runs(const tradeoff_params *T, const char *name);

/* Pile k nearest to the quantile pair (qp, qt) in rank space, among piles
 * with count <= max_grains; -1 if none. */
long tradeoff_pick_pile(const piles_t *piles, double qp, double qt, long max_grains);
/* Projectile of the class (monomer or not) at mass quantile q; -1 if none. */
long tradeoff_pick_projectile(const projectiles_t *proj, int monomer, double q);

/* Run one case with P and analyse it like a campaign collision; rec->cpu_s
 * is the CPU time of the calling thread.  vmax (NULL or one double, m/s)
 * receives the largest grain speed in the kept frames and the final state
 * (NaN when the run failed). */
int tradeoff_run_case(const collide_params *P, const material_t *mat, const outcome_params *op,
                      const piles_t *piles, const projectiles_t *proj, const tradeoff_case *c,
                      record_t *rec, double *vmax, err_t *e);

/* The normalised outcomes of a record (NaN when the run failed). */
void tradeoff_q(const record_t *r, double q[TRADEOFF_NQ]);

/* Summary of one setting against the reference. */
typedef struct {
    double cpu_mean;                 /* s, campaign-weighted mean CPU per collision */
    double ps_mean;                  /* 1, campaign-weighted mean particle-steps per collision */
    double speedup_cpu;              /* 1, reference cpu_mean / this cpu_mean */
    double speedup_ps;               /* 1, the same in particle-steps */
    double mean_abs[TRADEOFF_NQ];    /* 1, mean |q - q_ref| over the collisions */
    double max_abs[TRADEOFF_NQ];     /* 1, largest |q - q_ref| */
    double max_bin_error;            /* 1, largest relative bin error over bins and outcomes */
    long failures;                   /* 1, runs with status != 0 among the cases compared */
    long ref_failed;                 /* 1, cases it ran left out: the reference run failed */
    int pareto;                      /* 1, on the front of (1/speedup, max_bin_error) */
} tradeoff_summary;

/* Campaign-weighted means of the q's per KE bin: value[b * NQ + q]; NaN for
 * an empty bin.  Failed runs count as NaN (the bin becomes NaN). */
void tradeoff_bins(const tradeoff_case *cases, const record_t *rows, size_t n, size_t nbins,
                   double *value);
/* The same over the cases that `like` ran (a case whose row in like has
 * status TRADEOFF_NOT_RUN is left out; like NULL: every case), so that a
 * setting is compared with the reference on the cases it ran. */
void tradeoff_bins_like(const tradeoff_case *cases, const record_t *rows, const record_t *like,
                        size_t n, size_t nbins, double *value);

/* The bin means of rows over the cases compared with the reference: those
 * rows ran and ref ran to the end (as tradeoff_summarise). */
void tradeoff_bins_compared(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                            size_t n, size_t nbins, double *value);

/* The error of each KE stratum (bin): the largest over the outcomes of
 * bin_error (nbins x NQ, from tradeoff_summarise) -> stratum[nbins]; NaN
 * when a run of the stratum failed or when it holds no case. */
void tradeoff_strata(const double *bin_error, size_t nbins, double *stratum);

/* Fill a summary of rows (a setting) against ref, over the cases the
 * setting ran (status TRADEOFF_NOT_RUN rows are left out, in both) and the
 * reference ran to the end (a case whose reference run failed is left out
 * of every comparison and counted in ref_failed: there is nothing to
 * compare with).  bin_error receives
 * |value - ref| / max(|ref|, floor) per bin and outcome (nbins x NQ). */
void tradeoff_summarise(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                        size_t n, size_t nbins, double floor, tradeoff_summary *s,
                        double *bin_error);

/* The campaign's statistical error of each bin mean (nbins x NQ): the
 * campaign-weighted standard deviation of the reference q over the cases of
 * the bin, divided by sqrt(N_campaign x the bin's campaign weight), i.e.
 * the standard error of the bin mean of a campaign of ncampaign collisions
 * drawn from the distribution the cases stand for.  NaN for a bin with no
 * case. */
void tradeoff_bin_se(const tradeoff_case *cases, const record_t *ref, size_t n, size_t nbins,
                     double ncampaign, double *se);

/* The goal per setting: the largest over bins and outcomes of
 * |mean - mean_ref| / max(goal |mean_ref|, se, floor x goal): at most 1 when
 * every binned statistic is within the goal or within its statistical error,
 * whichever is larger.  NaN when a run failed. */
double tradeoff_goal_ratio(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                           size_t n, size_t nbins, double goal, double floor, const double *se);

/* The goal and its resolution per KE stratum (issue 14), over the cases
 * compared (tradeoff_summarise's).  ratio[b]: tradeoff_goal_ratio within
 * stratum b (the largest over the outcomes of |mean - mean_ref| / max(goal
 * |mean_ref|, se, floor x goal)).  noise[b]: |mean - mean_ref| / (2
 * sigma_d), sigma_d the standard error of the weighted mean of the paired
 * differences q - q_ref over the stratum's cases (normalised weights w:
 * sigma_d^2 = m / (m - 1) sum w^2 (d - mean d)^2, m cases), the largest
 * over the outcomes that miss the goal (ratio > 1), or that of the
 * outcome with the largest ratio when none misses; below 1 the reference
 * set cannot tell the setting from the reference there, whatever ratio
 * says (a chaotic outcome differs from run to run by more than any bias
 * the set could show).  0 / 0 (no difference at all) is 0, a difference
 * without spread INFINITY.  Both NaN where the stratum holds no compared
 * case or a run of it failed; noise NaN with less than two cases' worth of
 * weight (1 / sum w^2 < 2, Kish's effective number).  ncompared[b] (when
 * not NULL): the stratum's cases compared, -1 for every stratum when the
 * comparison could not be made (out of memory; ratio and noise NaN). */
void tradeoff_stratum_goal(const tradeoff_case *cases, const record_t *ref, const record_t *rows,
                           size_t n, size_t nbins, double goal, double floor, const double *se,
                           double *ratio, double *noise, long *ncompared);

/* tradeoff_goal_ratio from tradeoff_stratum_goal's ratio and ncompared:
 * the largest ratio over the strata with a compared case (NaN if one of
 * them is NaN, 0 if none holds a case). */
double tradeoff_goal_of_strata(const double *ratio, const long *ncompared, size_t nbins);

/* Mark the Pareto front: minimise cost[i] and err[i] (NaN err is never on it). */
void tradeoff_pareto(const double *cost, const double *err, size_t n, int *front);

/* The cache key of a reference run: FNV-1a over the reference configuration
 * text, the outcome configuration text and the case's inputs. */
uint64_t tradeoff_case_key(const char *ref_canon, const char *outcome_canon,
                           const tradeoff_case *c);

/* The run cache (tradeoff-reference.h5, schema dustrim-tradeoff-reference
 * v1; the sensitivity stage keeps one of its own): finished runs keyed by
 * tradeoff_case_key over the run's resolved configuration and its case,
 * so that a run whose configuration and case are unchanged is read back
 * instead of rerun.  Entries of the file that the caller's runs do not use
 * are kept (rest) and written back with them. */
typedef struct {
    record_t *rows;                  /* n cached runs the caller did not use */
    int64_t *key;                    /* 1, their keys */
    double *vmax;                    /* m/s, their largest grain speeds (NaN: unknown) */
    size_t n;                        /* 1 */
} tradeoff_cache_rest;

void tradeoff_cache_rest_free(tradeoff_cache_rest *rest);

/* For every run r < total whose key[r] the file at path holds: rows[r]
 * (its index set to r % ncases), vmax[r] (vmax may be NULL) and have[r] = 1;
 * hits[0] counts the hits among r < nfirst, hits[1] the others.  The
 * file's other entries go into *rest.  A missing, foreign or unreadable
 * file is an empty cache (nothing is a hit). */
void tradeoff_cache_read(const char *path, const uint64_t *key, size_t total, size_t ncases,
                         size_t nfirst, record_t *rows, double *vmax, int *have,
                         tradeoff_cache_rest *rest, long hits[2]);

/* Write every run with have[r] == 1 (key[r], rows[r], vmax[r]: NaN when
 * vmax is NULL) and the rest to path (temp name + rename). */
int tradeoff_cache_write(const char *path, const uint64_t *key, size_t total,
                         const record_t *rows, const double *vmax, const int *have,
                         const tradeoff_cache_rest *rest, const h5io_prov *prov, err_t *e);

/* A fraction as a percentage for the paper's text, never a nonzero value
 * shown as "0.00": exactly 0 -> "0", below 1 % two significant digits
 * ("0.0042", "0.35"), else two decimals ("1.97"); not finite -> "--". */
void tradeoff_percent_text(double fraction, char *buf, size_t n);

/* The same rule for a plain number (a ratio): "0", "0.0042", "1.97". */
void tradeoff_number_text(double x, char *buf, size_t n);

#endif
