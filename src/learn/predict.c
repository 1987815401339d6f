/* predict: the predictor table (see predict.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "forest.h"
#include "learn.h"
#include "predict.h"

/* The models of forest.h5 the growth stage uses (docs/forest.md). */
enum { PF_CLASS, PF_GAIN, PF_LOSS, PF_THICK, PF_PORO, PF_N };
static const char *const predict_forest_names[PF_N] = {"gain_loss", "dmass_gain", "dmass_loss",
                                                       "dthickness", "dporosity"};
/* Class index of "gain" in the gain_loss classifier (learn.c: 1 = dmass > 0). */
#define PREDICT_GAIN_CLASS 1.0

typedef struct {
    forest_model m[PF_N];
} predict_forest_state;

static void predict_forest_close(predict_model *m)
{
    predict_forest_state *s = m->state;
    if (s) {
        for (int k = 0; k < PF_N; k++) forest_free(&s->m[k]);
        free(s);
    }
    m->state = NULL;
}

static int predict_forest_open(predict_model *m, const predict_params *p, err_t *e)
{
    predict_forest_state *s = err_malloc(e, 1, sizeof *s, "forest predictor");
    if (s == NULL) return e->code;
    for (int k = 0; k < PF_N; k++) forest_init(&s->m[k]);
    m->state = s;
    for (int k = 0; k < PF_N; k++) {
        int st = forest_load(p->forest_path, predict_forest_names[k], &s->m[k], e);
        if (st) {
            predict_forest_close(m);
            return st;
        }
    }
    return ERR_OK;
}

/* Evaluate one model on the features of f, given as a record row. */
static int predict_forest_one(const forest_model *fm, const record_t *r, double *out,
                              uint64_t *outside, err_t *e)
{
    double x[64];
    if (fm->n_features > sizeof x / sizeof x[0])
        return err_set(e, ERR_INPUT, "forest model %s: %zu features, at most 64", fm->name,
                       fm->n_features);
    ERR_TRY(learn_x_from_record(fm, r, x, e));
    *out = forest_predict(fm, x);
    if (outside) *outside = forest_outside(fm, x);
    return ERR_OK;
}

static int predict_forest_eval(const predict_model *m, const predict_features *f,
                               predict_outcome *o, err_t *e)
{
    const predict_forest_state *s = m->state;
    record_t r;
    memset(&r, 0, sizeof r);
    r.porosity0 = f->porosity;
    r.thickness0 = f->thickness;
    r.mass0 = f->mass;
    r.proj_kind = f->proj_kind;
    r.r_sigma = f->r_sigma;
    r.proj_mass = f->proj_mass;
    r.proj_count = f->proj_count;
    r.speed = f->speed;
    r.angle = f->angle;
    r.ke = f->ke;
    double cls = 0, dm = 0;
    /* The classifier saw every training row: its range is the domain. */
    ERR_TRY(predict_forest_one(&s->m[PF_CLASS], &r, &cls, &o->outside, e));
    o->gain = cls == PREDICT_GAIN_CLASS;
    ERR_TRY(predict_forest_one(&s->m[o->gain ? PF_GAIN : PF_LOSS], &r, &dm, NULL, e));
    /* Each class's regressor was trained on its own class only; keep the
     * sign the classifier chose. */
    o->dmass = o->gain ? fabs(dm) : -fabs(dm);
    ERR_TRY(predict_forest_one(&s->m[PF_THICK], &r, &o->dthickness, NULL, e));
    ERR_TRY(predict_forest_one(&s->m[PF_PORO], &r, &o->dporosity, NULL, e));
    return ERR_OK;
}

static int predict_constant_open(predict_model *m, const predict_params *p, err_t *e)
{
    (void)p;
    (void)e;
    m->state = NULL;
    return ERR_OK;
}

static int predict_constant_eval(const predict_model *m, const predict_features *f,
                                 predict_outcome *o, err_t *e)
{
    (void)f;
    (void)e;
    o->dmass = m->params.const_dmass;
    o->gain = o->dmass >= 0;
    o->dthickness = m->params.const_dthickness;
    o->dporosity = m->params.const_dporosity;
    o->outside = 0;  /* no training domain */
    return ERR_OK;
}

static void predict_constant_close(predict_model *m) { m->state = NULL; }

const predict_kind predict_kinds[] = {
    {"constant", "every collision changes the rim mass, thickness and porosity by the fixed "
                 "amounts predictor.dmass, predictor.dthickness, predictor.dporosity (tests, "
                 "and the placeholder until the forest exists)",
     0, predict_constant_open, predict_constant_eval, predict_constant_close},
    {"forest", "the random forests of forest.h5 (stage forest): the gain/loss classifier "
               "picks the class, that class's regressor the mass change, and two regressors "
               "the changes in thickness and porosity",
     1, predict_forest_open, predict_forest_eval, predict_forest_close},
};
const size_t predict_nkinds = sizeof predict_kinds / sizeof predict_kinds[0];

const predict_kind *predict_find(const char *name)
{
    for (size_t i = 0; i < predict_nkinds; i++)
        if (strcmp(predict_kinds[i].name, name) == 0) return &predict_kinds[i];
    return NULL;
}

void predict_names(char *buf, size_t n)
{
    size_t used = 0;
    if (n) buf[0] = '\0';
    for (size_t i = 0; i < predict_nkinds && used < n; i++)
        used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? "|" : "", predict_kinds[i].name);
}

int predict_open(predict_model *m, const char *name, const predict_params *p, err_t *e)
{
    memset(m, 0, sizeof *m);
    const predict_kind *k = predict_find(name);
    if (k == NULL) {
        char names[256];
        predict_names(names, sizeof names);
        return err_set(e, ERR_INPUT, "predictor.name: '%s' is not one of %s", name, names);
    }
    if (k->needs_forest && p->forest_path[0] == '\0')
        return err_set(e, ERR_INPUT, "predictor '%s' needs --forest FILE", name);
    m->kind = k;
    m->params = *p;
    return k->open(m, p, e);
}

int predict_eval(const predict_model *m, const predict_features *f, predict_outcome *o,
                 err_t *e)
{
    return m->kind->eval(m, f, o, e);
}

void predict_close(predict_model *m)
{
    if (m->kind) m->kind->close(m);
    m->kind = NULL;
}

void predict_features_from_record(const record_t *r, predict_features *f)
{
    f->porosity = r->porosity0;
    f->thickness = r->thickness0;
    f->mass = r->mass0;
    f->proj_kind = r->proj_kind;
    f->r_sigma = r->r_sigma;
    f->proj_mass = r->proj_mass;
    f->proj_count = r->proj_count;
    f->speed = r->speed;
    f->angle = r->angle;
    f->ke = r->ke;
}
