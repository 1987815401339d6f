/* predict: the collision-outcome predictor of the growth Monte Carlo, as a
 * table of named predictors (grow.conf [predictor] name, or --predictor).
 *
 * Given the features of one collision -- the same ones the forest is trained
 * on (src/formats/record.h; predict_features_from_record maps a record row) -- a
 * predictor says whether the rim gains or loses mass and by how much, and how
 * the rim's thickness and porosity change.
 *
 * Rows now:
 *  - constant: a fixed mass, thickness and porosity change from config, for
 *    tests and the exactly-linear growth check.
 * Adding the forest (issue 5, first half): write
 *    static int predict_forest_open(predict_model *m, const predict_params *p, err_t *e)
 *        -- forest_load(p->forest_path, ...) into m->state;
 *    static int predict_forest_eval(const predict_model *m, const predict_features *f,
 *                                   predict_outcome *o, err_t *e)
 *        -- fill the forest's feature vector from *f in the forest file's feature
 *           order, classify gain/loss, then the class's mass regressor and the
 *           thickness/porosity regressors (forest_predict);
 *    static void predict_forest_close(predict_model *m) -- forest_free(m->state);
 * and add the row {"forest", doc, 1, open, eval, close} to predict_kinds[] in
 * predict.c (the marked place).  Nothing else changes: dustrim-grow already
 * passes --forest PATH as predict_params.forest_path, and a row with
 * needs_forest = 1 makes the program require it.  eval must be thread-safe
 * (realisations run in parallel): only read m->state. */
#ifndef DUSTRIM_PREDICT_H
#define DUSTRIM_PREDICT_H

#include <stddef.h>
#include <stdint.h>

#include "err.h"
#include "record.h"

typedef struct {
    /* the rim (pile) before the collision */
    double porosity;      /* 1, rim porosity */
    double thickness;     /* m, rim thickness */
    double mass;          /* kg, rim mass of a pile-sized patch */
    /* the projectile */
    int64_t proj_kind;    /* 1, PROJ_* (0 monomer, 1 BPCA, 2 BCCA, 3 compacted) */
    double r_sigma;       /* m, equivalent radius */
    double proj_mass;     /* kg */
    int64_t proj_count;   /* 1, monomers */
    /* the impact */
    double speed;         /* m/s */
    double angle;         /* rad, from the surface normal */
    double ke;            /* J */
} predict_features;

typedef struct {
    int gain;             /* 1 the rim gains mass (the projectile stays), 0 it loses */
    double dmass;         /* kg, rim mass after minus before */
    double dthickness;    /* m, thickness after minus before (of the pile) */
    double dporosity;     /* 1, porosity after minus before (of the pile) */
    uint64_t outside;     /* 1, bit mask of the features outside the model's training range
                           * (forest_outside; 0: inside, or a model without a domain) */
} predict_outcome;

typedef struct {
    char forest_path[4096];  /* forest.h5 for predictors that need it ("" if none) */
    double const_dmass;      /* kg, constant predictor's mass change */
    double const_dthickness; /* m, constant predictor's thickness change */
    double const_dporosity;  /* 1, constant predictor's porosity change */
} predict_params;

typedef struct predict_kind predict_kind;

typedef struct {
    const predict_kind *kind;  /* the row */
    predict_params params;     /* copy of the parameters */
    void *state;               /* the row's loaded model (forest), or NULL */
} predict_model;

struct predict_kind {
    const char *name;
    const char *doc;
    int needs_forest;  /* 1: predict_params.forest_path must name a file */
    int (*open)(predict_model *m, const predict_params *p, err_t *e);
    int (*eval)(const predict_model *m, const predict_features *f, predict_outcome *o,
                err_t *e);
    void (*close)(predict_model *m);
};

extern const predict_kind predict_kinds[];
extern const size_t predict_nkinds;

/* Row by name; NULL if absent. */
const predict_kind *predict_find(const char *name);

/* Names joined by '|' into buf. */
void predict_names(char *buf, size_t n);

/* Open the named predictor (ERR_INPUT for an unknown name or a missing
 * forest path); close with predict_close. */
int predict_open(predict_model *m, const char *name, const predict_params *p, err_t *e);
int predict_eval(const predict_model *m, const predict_features *f, predict_outcome *o,
                 err_t *e);
void predict_close(predict_model *m);

/* The features of a collision record (inputs part): thickness0, porosity0,
 * mass0, proj_kind, r_sigma, proj_mass, proj_count, speed, angle, ke. */
void predict_features_from_record(const record_t *r, predict_features *f);

#endif
