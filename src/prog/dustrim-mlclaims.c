/* dustrim-mlclaims: the claims of the paper's learning section and its
 * conclusions, tested on the forest stage's models and the growth stage's
 * runs (src/analysis/mlclaims.h; docs/analysis.md).  Reads stats.conf (the claims'
 * bootstrap, seed and min_n), outcomes.h5 (the test rows' records),
 * forest.h5 (the models and the train/test split) and growth.h5 (the runs);
 * writes a claims table and its macros, each under a temporary name, then
 * renamed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "claims.h"
#include "cli.h"
#include "forest.h"
#include "grow.h"
#include "h5io.h"
#include "learn.h"
#include "mlclaims.h"
#include "ofile.h"
#include "record.h"
#include "stats.h"
#include "texnum.h"

static const char *PROG = "dustrim-mlclaims";
#define NG 1e12 /* kg -> ng */

static void usage(void)
{
    printf("usage: %s --stats stats.conf --outcomes outcomes.h5 --forest forest.h5\n"
           "          --growth growth.h5 --table mlclaims.dat --macros macros.tex\n"
           "       %s --help\n\n"
           "Tests the claims of the paper's learning section and conclusions (classifier\n"
           "accuracy, regressor errors, largest test changes, the importance of the impact\n"
           "energy, growth against alpha) with bootstrap intervals and verdicts\n"
           "(docs/analysis.md).  Exit status: 0 ok, 1 runtime failure, 2 bad input.\n",
           PROG, PROG);
}

typedef struct {
    const char *stats, *outcomes, *forest, *growth, *table, *macros;
} opts;

static int parse(int argc, char **argv, opts *o, int *done, err_t *e)
{
    memset(o, 0, sizeof *o);
    int act = CLI_RUN;
    /* --config-doc prints nothing: the keys are stats.conf's [claims] */
    const cli_opt table[] = {
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC},
        {"--stats", CLI_STR, &o->stats, .required = CLI_REQUIRED},
        {"--outcomes", CLI_STR, &o->outcomes, .required = CLI_REQUIRED},
        {"--forest", CLI_STR, &o->forest, .required = CLI_REQUIRED},
        {"--growth", CLI_STR, &o->growth, .required = CLI_REQUIRED},
        {"--table", CLI_STR, &o->table, .required = CLI_REQUIRED},
        {"--macros", CLI_STR, &o->macros, .required = CLI_REQUIRED},
        CLI_END,
    };
    ERR_TRY(cli_parse(table, argc, argv, NULL, e));
    if (act == CLI_HELP) usage();
    *done = act != CLI_RUN;
    return ERR_OK;
}

/* Everything the claims read, owned here. */
typedef struct {
    record_t *rows;
    size_t nrows;
    forest_model cls, gain, loss;
    int64_t *split_index;
    unsigned char *split_test, *correct;
    double *gy, *gyh, *ly, *lyh, *x;
    char names[FOREST_TEXT_MAX];
    const char *feature[FOREST_TEXT_MAX / 2];
    double *alpha, *rate, *late, *final;
    int64_t *off, *count;
    double *mass;
    /* the growth runs' series for the diagnosis and the mechanism (grow_mechanism) */
    double *run_n, *run_out;
    double *speed, *ke, *dmass, *dmass_pred, *porosity;
    int32_t *gainflag, *clip;
    int64_t *outside;
    grow_series *runs;
    char rim_model[64];
    mlclaims_input in;
} inputs;

static void inputs_free(inputs *s)
{
    free(s->rows);
    forest_free(&s->cls);
    forest_free(&s->gain);
    forest_free(&s->loss);
    free(s->split_index);
    free(s->split_test);
    free(s->correct);
    free(s->gy);
    free(s->gyh);
    free(s->ly);
    free(s->lyh);
    free(s->x);
    free(s->alpha);
    free(s->rate);
    free(s->late);
    free(s->final);
    free(s->off);
    free(s->count);
    free(s->mass);
    free(s->run_n);
    free(s->run_out);
    free(s->speed);
    free(s->ke);
    free(s->dmass);
    free(s->dmass_pred);
    free(s->porosity);
    free(s->gainflag);
    free(s->clip);
    free(s->outside);
    free(s->runs);   /* its arrays point into the columns above */
}

static const record_t *find_row(const inputs *s, int64_t index)
{
    size_t lo = 0, hi = s->nrows;   /* outcomes.h5 rows are sorted by index (stats_merge) */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (s->rows[mid].index < index) lo = mid + 1;
        else hi = mid;
    }
    return lo < s->nrows && s->rows[lo].index == index ? &s->rows[lo] : NULL;
}

/* A stored test metric of forest.h5 (/models/<model>/metrics/<name>). */
static int stored_metric(h5io_file *f, const char *model, const char *name, const char *units,
                         double *v, err_t *e)
{
    char path[128];
    snprintf(path, sizeof path, "/models/%s/metrics/%s", model, name);
    size_t d[1] = {0};
    void *buf = NULL;
    ERR_TRY(h5io_read(f, path, H5IO_F64, 1, d, &buf, units, e));
    int ok = d[0] == 1;
    if (ok) *v = *(double *)buf;
    free(buf);
    return ok ? ERR_OK : err_set(e, ERR_INPUT, "%s: %s has %zu values, expected 1", f->path, path,
                                 d[0]);
}

/* The recomputed metric equals the forest stage's own (the same models on
 * the same rows), else the inputs do not belong together. */
static int same_metric(const char *file, const char *what, double stored, double ours, err_t *e)
{
    if (fabs(stored - ours) <= 1e-9 * fmax(fabs(stored), fabs(ours)) + 1e-300) return ERR_OK;
    return err_set(e, ERR_INPUT, "%s: the stored %s %.9g differs from %.9g recomputed on the test "
                   "rows of the outcome table (forest.h5 of another outcome table?)", file, what,
                   stored, ours);
}

/* The test rows' predictions: the classifier on every test row, each
 * regressor on the test rows of its true class (as the forest stage
 * measures them, docs/forest.md). */
static int read_forest(const opts *o, inputs *s, err_t *e)
{
    ERR_TRY(stats_read_outcomes(o->outcomes, &s->rows, &s->nrows, e));
    ERR_TRY(forest_load(o->forest, "gain_loss", &s->cls, e));
    ERR_TRY(forest_load(o->forest, "dmass_gain", &s->gain, e));
    ERR_TRY(forest_load(o->forest, "dmass_loss", &s->loss, e));
    h5io_file f;
    ERR_TRY(h5io_open(&f, o->forest, "dustrim-forest", 2, e));
    size_t di[1] = {0}, dt[1] = {0};
    void *a = NULL, *b = NULL;
    double acc = NAN, gmae = NAN, lmae = NAN;
    int st = h5io_read(&f, "/split/index", H5IO_I64, 1, di, &a, "1", e);
    s->split_index = a;
    if (st == ERR_OK) st = h5io_read(&f, "/split/is_test", H5IO_U8, 1, dt, &b, "1", e);
    s->split_test = b;
    if (st == ERR_OK) st = stored_metric(&f, "gain_loss", "accuracy", "1", &acc, e);
    if (st == ERR_OK) st = stored_metric(&f, "dmass_gain", "mae", "kg", &gmae, e);
    if (st == ERR_OK) st = stored_metric(&f, "dmass_loss", "mae", "kg", &lmae, e);
    h5io_close(&f);
    if (st) return st;
    if (di[0] != dt[0])
        return err_set(e, ERR_INPUT, "%s: /split/index has %zu rows, /split/is_test %zu",
                       o->forest, di[0], dt[0]);
    size_t n = di[0], F = s->cls.n_features;
    s->correct = calloc(n ? n : 1, 1);
    s->gy = calloc(n ? n : 1, sizeof *s->gy);
    s->gyh = calloc(n ? n : 1, sizeof *s->gyh);
    s->ly = calloc(n ? n : 1, sizeof *s->ly);
    s->lyh = calloc(n ? n : 1, sizeof *s->lyh);
    s->x = calloc(F ? F : 1, sizeof *s->x);
    if (!s->correct || !s->gy || !s->gyh || !s->ly || !s->lyh || !s->x)
        return err_set(e, ERR_RUNTIME, "out of memory for %zu test rows", n);
    mlclaims_input *in = &s->in;
    for (size_t i = 0; i < n; i++) {
        if (!s->split_test[i]) continue;
        const record_t *r = find_row(s, s->split_index[i]);
        if (!r)
            return err_set(e, ERR_INPUT, "%s: the split names collision %lld, which %s lacks "
                           "(forest.h5 of another outcome table)", o->forest,
                           (long long)s->split_index[i], o->outcomes);
        int gain = r->dmass > 0;   /* the classifier's classes (docs/forest.md) */
        ERR_TRY(learn_x_from_record(&s->cls, r, s->x, e));
        s->correct[in->n_cls++] = (forest_predict(&s->cls, s->x) > 0.5) == gain;
        const forest_model *m = gain ? &s->gain : &s->loss;
        ERR_TRY(learn_x_from_record(m, r, s->x, e));
        double yhat = forest_predict(m, s->x) * NG, y = r->dmass * NG;
        if (gain) {
            s->gy[in->n_gain] = y;
            s->gyh[in->n_gain++] = yhat;
        } else {
            s->ly[in->n_loss] = y;
            s->lyh[in->n_loss++] = yhat;
        }
    }
    {
        double k = 0, eg = 0, el = 0;
        for (size_t i = 0; i < in->n_cls; i++) k += s->correct[i];
        for (size_t i = 0; i < in->n_gain; i++) eg += fabs(s->gyh[i] - s->gy[i]);
        for (size_t i = 0; i < in->n_loss; i++) el += fabs(s->lyh[i] - s->ly[i]);
        ERR_TRY(same_metric(o->forest, "classifier accuracy", acc,
                            in->n_cls ? k / (double)in->n_cls : NAN, e));
        ERR_TRY(same_metric(o->forest, "gain MAE (ng)", gmae * NG,
                            in->n_gain ? eg / (double)in->n_gain : NAN, e));
        ERR_TRY(same_metric(o->forest, "loss MAE (ng)", lmae * NG,
                            in->n_loss ? el / (double)in->n_loss : NAN, e));
    }
    in->correct = s->correct;
    in->gain_y = s->gy;
    in->gain_yhat = s->gyh;
    in->loss_y = s->ly;
    in->loss_yhat = s->lyh;
    /* the classifier's feature names, split at the commas */
    snprintf(s->names, sizeof s->names, "%s", s->cls.features);
    size_t k = 0;
    for (char *t = strtok(s->names, ","); t && k < F; t = strtok(NULL, ",")) s->feature[k++] = t;
    if (k != F)
        return err_set(e, ERR_INPUT, "%s: gain_loss names %zu features for %zu columns",
                       o->forest, k, F);
    for (size_t i = 0; i < s->nrows; i++) {
        if (s->rows[i].status != 0) continue;
        in->n_rows++;
        if (!(s->rows[i].proj_mass * NG <= in->proj_mass_max))
            in->proj_mass_max = s->rows[i].proj_mass * NG;
        if (s->rows[i].dmass > 0 && !(s->rows[i].dmass * NG <= in->gain_max_all))
            in->gain_max_all = s->rows[i].dmass * NG;
    }
    in->n_features = F;
    in->feature = s->feature;
    in->importance = s->cls.importance;
    in->n_train = s->cls.n_train;
    return ERR_OK;
}

/* Per growth run: the rim mass gained per collision over the whole run and
 * over its second half, and the final rim mass (ng). */
static int read_growth(const opts *o, inputs *s, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_open(&f, o->growth, "dustrim-growth", 1, e));
    size_t da[1] = {0}, doff[1] = {0}, dc[1] = {0}, dm[1] = {0};
    void *a = NULL, *b = NULL, *c = NULL, *m = NULL;
    int st = h5io_read(&f, "/runs/alpha", H5IO_F64, 1, da, &a, "1", e);
    s->alpha = a;
    if (st == ERR_OK) st = h5io_read(&f, "/runs/offset", H5IO_I64, 1, doff, &b, "1", e);
    s->off = b;
    if (st == ERR_OK) st = h5io_read(&f, "/runs/count", H5IO_I64, 1, dc, &c, "1", e);
    s->count = c;
    if (st == ERR_OK) st = h5io_read(&f, "/series/rim_mass", H5IO_F64, 1, dm, &m, "kg", e);
    s->mass = m;
    h5io_close(&f);
    if (st) return st;
    size_t n = da[0];
    if (doff[0] != n || dc[0] != n)
        return err_set(e, ERR_INPUT, "%s: /runs/alpha, /runs/offset and /runs/count differ in "
                       "length", o->growth);
    s->rate = calloc(n ? n : 1, sizeof *s->rate);
    s->late = calloc(n ? n : 1, sizeof *s->late);
    s->final = calloc(n ? n : 1, sizeof *s->final);
    if (!s->rate || !s->late || !s->final)
        return err_set(e, ERR_RUNTIME, "out of memory for %zu growth runs", n);
    for (size_t i = 0; i < n; i++) {
        int64_t o0 = s->off[i], cnt = s->count[i];
        if (o0 < 0 || cnt < 0 || (uint64_t)(o0 + cnt) > dm[0] || !(s->alpha[i] > 0))
            return err_set(e, ERR_INPUT, "%s: run %zu: offset %lld, count %lld, alpha %g do not "
                           "fit /series (%zu rows)", o->growth, i, (long long)o0, (long long)cnt,
                           s->alpha[i], dm[0]);
        /* a run starts from a bare chondrule (rim mass 0) */
        double last = cnt ? s->mass[o0 + cnt - 1] * NG : 0;
        int64_t half = cnt / 2;
        double mid = half ? s->mass[o0 + half - 1] * NG : 0;
        s->final[i] = last;
        s->rate[i] = cnt ? last / (double)cnt : NAN;
        s->late[i] = cnt > half ? (last - mid) / (double)(cnt - half) : NAN;
    }
    /* the columns of the mechanism and the diagnosis, one grow_series per run
     * pointing into them */
    s->run_n = calloc(n ? n : 1, sizeof *s->run_n);
    s->run_out = calloc(n ? n : 1, sizeof *s->run_out);
    s->runs = calloc(n ? n : 1, sizeof *s->runs);
    if (!s->run_n || !s->run_out || !s->runs)
        return err_set(e, ERR_RUNTIME, "out of memory for %zu growth runs", n);
    ERR_TRY(h5io_open(&f, o->growth, "dustrim-growth", 1, e));
    struct { const char *path; h5io_type t; const char *units; void **dst; } col[] = {
        {"/series/speed", H5IO_F64, "m/s", (void **)&s->speed},
        {"/series/ke", H5IO_F64, "J", (void **)&s->ke},
        {"/series/dmass", H5IO_F64, "kg", (void **)&s->dmass},
        {"/series/dmass_predicted", H5IO_F64, "kg", (void **)&s->dmass_pred},
        {"/series/porosity", H5IO_F64, "1", (void **)&s->porosity},
        {"/series/gain", H5IO_I32, "1", (void **)&s->gainflag},
        {"/series/clipped", H5IO_I32, "1", (void **)&s->clip},
        {"/series/outside", H5IO_I64, "1", (void **)&s->outside},
    };
    for (size_t q = 0; q < sizeof col / sizeof col[0] && st == ERR_OK; q++) {
        size_t d[1] = {0};
        st = h5io_read(&f, col[q].path, col[q].t, 1, d, col[q].dst, col[q].units, e);
        if (st == ERR_OK && d[0] != dm[0])
            st = err_set(e, ERR_INPUT, "%s: %s has %zu rows, /series/rim_mass %zu", o->growth,
                         col[q].path, d[0], dm[0]);
    }
    if (st == ERR_OK)
        st = h5io_get_attr_str(&f, "/", "rim_model", s->rim_model, sizeof s->rim_model, e);
    h5io_close(&f);
    if (st) return st;
    for (size_t i = 0; i < n; i++) {
        grow_series *g = &s->runs[i];
        size_t o0 = (size_t)s->off[i];
        g->alpha = s->alpha[i];
        g->n = (size_t)s->count[i];
        g->speed = s->speed + o0;
        g->ke = s->ke + o0;
        g->dmass = s->dmass + o0;
        g->dmass_pred = s->dmass_pred + o0;
        g->porosity = s->porosity + o0;
        g->gain = s->gainflag + o0;
        g->clip = s->clip + o0;
        g->outside_mask = s->outside + o0;
        s->run_n[i] = (double)g->n;
        for (size_t k = 0; k < g->n; k++) s->run_out[i] += g->outside_mask[k] != 0;
    }
    s->in.run_collisions = s->run_n;
    s->in.run_outside = s->run_out;
    s->in.n_runs = n;
    s->in.alpha = s->alpha;
    s->in.rate = s->rate;
    s->in.late_rate = s->late;
    s->in.final_mass = s->final;
    return ERR_OK;
}

/* The numbers the learning claims' reasons cite (claims.c's \MLClaimsWhy)
 * and those of the growth mechanism (docs/growth.md, "What drives growth and
 * erosion"): per alpha in the runs' order, grow_mechanism over its runs; the
 * paper quotes the smallest and largest alpha, the first alpha whose impacts
 * the forest calls losses more often than not, and the first whose mean
 * predicted change per collision is negative. */
static const texnum_style MECH_STYLE = {"%.3g", 1e-3, 1e4, "%.2g", 0, 1, "n/a"};

static int write_extra_macros(const stats_params *sp, const inputs *s, FILE *f, err_t *e)
{
    const mlclaims_input *in = &s->in;
    fprintf(f, "\\newcommand{\\MLClaimsRows}{%zu}\n", in->n_rows);
    fprintf(f, "\\newcommand{\\MLClaimsPaperCollisions}{%ld}\n", sp->claims_paper_collisions);
    texnum_macro(f, "MLClaimsProjMassMaxNg", in->proj_mass_max, &MECH_STYLE);
    texnum_macro(f, "MLClaimsMaxOutsidePct", 100 * sp->claims_max_outside, &MECH_STYLE);
    fprintf(f, "\\newcommand{\\MLClaimsRimModel}{%s}\n", s->rim_model);
    texnum_macro(f, "MLClaimsGainMaxAllNg", in->gain_max_all, &MECH_STYLE);
    {
        /* the classifier's most important feature and the energy's importance */
        size_t top = 0;
        double ke = NAN;
        for (size_t k = 0; k < in->n_features; k++) {
            if (in->importance[k] > in->importance[top]) top = k;
            if (strcmp(in->feature[k], "ke") == 0) ke = in->importance[k];
        }
        /* a record column's name into LaTeX text: underscores escaped */
        fprintf(f, "\\newcommand{\\MLClaimsTopFeature}{");
        for (const char *c = in->n_features ? in->feature[top] : "none"; *c; c++)
            if (*c == '_') fputs("\\_", f);
            else fputc(*c, f);
        fprintf(f, "}\n");
        texnum_macro(f, "MLClaimsTopImportance", in->n_features ? in->importance[top] : NAN,
                     &MECH_STYLE);
        texnum_macro(f, "MLClaimsKEImportance", ke, &MECH_STYLE);
    }
    /* distinct alphas in run order (runs are alpha-major) */
    double alphas[GROW_MAX_ALPHA];
    size_t na = 0;
    for (size_t i = 0; i < in->n_runs; i++)
        if ((na == 0 || alphas[na - 1] != in->alpha[i]) && na < GROW_MAX_ALPHA)
            alphas[na++] = in->alpha[i];
    grow_mech m[GROW_MAX_ALPHA];
    size_t nc = 0, no = 0;
    for (size_t a = 0; a < na; a++) {
        ERR_TRY(grow_mechanism(s->runs, in->n_runs, alphas[a], &m[a], e));
        nc += m[a].collisions;
        no += (size_t)(m[a].outside_share * (double)m[a].collisions + 0.5);
    }
    long half = -1, neg = -1;
    for (size_t a = 0; a < na; a++) {
        if (half < 0 && m[a].loss_share > 0.5) half = (long)a;
        if (neg < 0 && m[a].net_mean < 0) neg = (long)a;
    }
    const grow_mech none = {.alpha = NAN, .speed_mean = NAN, .loss_share = NAN,
                            .gain_mean = NAN, .loss_mean = NAN, .net_mean = NAN,
                            .clipped_share = NAN, .porosity_mean = NAN, .ke_median = NAN};
    struct { const char *tag; const grow_mech *g; } at[] = {
        {"Low", na ? &m[0] : &none}, {"High", na ? &m[na - 1] : &none},
        {"LossHalf", half >= 0 ? &m[half] : &none}, {"NetNeg", neg >= 0 ? &m[neg] : &none},
    };
    for (size_t k = 0; k < sizeof at / sizeof at[0]; k++) {
        const grow_mech *g = at[k].g;
        char name[64];
#define MECH(what, v)                                                                         \
    do {                                                                                      \
        snprintf(name, sizeof name, "GrowMech%s%s", at[k].tag, what);                         \
        texnum_macro(f, name, v, &MECH_STYLE);                                                \
    } while (0)
        snprintf(name, sizeof name, "GrowMech%sAlphaExp", at[k].tag);
        texnum_macro_fmt(f, name, "%.0f", g->alpha > 0 ? log10(g->alpha) : NAN);
        MECH("Speed", g->speed_mean);
        MECH("KEMedian", g->ke_median);
        MECH("LossPct", 100 * g->loss_share);
        MECH("GainNg", g->gain_mean * NG);
        MECH("LossNg", -g->loss_mean * NG);
        MECH("NetNg", g->net_mean * NG);
        MECH("ClippedPct", 100 * g->clipped_share);
        MECH("Porosity", g->porosity_mean);
#undef MECH
    }
    texnum_macro(f, "GrowMechOutsidePct", nc ? 100.0 * (double)no / (double)nc : NAN, &MECH_STYLE);
    return ERR_OK;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = {0};
    opts o;
    int done;
    if (parse(argc, argv, &o, &done, &e)) return cli_fail(PROG, &e);
    if (done) return 0;
    stats_params sp;
    inputs s;
    memset(&s, 0, sizeof s);
    forest_init(&s.cls);
    forest_init(&s.gain);
    forest_init(&s.loss);
    int st = cli_config(&stats_schema, o.stats, NULL, &sp, &e);
    if (st == ERR_OK) st = read_forest(&o, &s, &e);
    if (st == ERR_OK) st = read_growth(&o, &s, &e);
    claims_row rows[CLAIMS_MAX];
    if (st == ERR_OK && mlclaims_ndefs > CLAIMS_MAX)
        st = err_set(&e, ERR_RUNTIME, "%zu claims exceed CLAIMS_MAX", mlclaims_ndefs);
    if (st == ERR_OK) st = mlclaims_evaluate(&sp, &s.in, rows, &e);
    char label[1024];
    snprintf(label, sizeof label, "dustrim-mlclaims %s (git %s): the learning section's and "
             "conclusions' claims from %s, %s and %s", h5io_version(), h5io_git(), o.outcomes,
             o.forest, o.growth);
    if (st == ERR_OK) st = claims_write_table(rows, mlclaims_ndefs, label, o.table, &e);
    if (st == ERR_OK) {
        ofile_t out;
        st = ofile_open(&out, o.macros, &e);
        if (st == ERR_OK) {
            fprintf(out.fp, "%% %s\n", label);
            claims_write_macros_set(rows, mlclaims_ndefs, "MLClaims", out.fp);
            st = write_extra_macros(&sp, &s, out.fp, &e);
            if (st == ERR_OK) st = ofile_commit(&out, &e);
            else ofile_abort(&out);
        }
    }
    inputs_free(&s);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
