/* dustrim-pile: build the library of porous dust piles (rim patches) on the
 * chondrule surface by ballistic deposition (src/pack/deposit.h, docs/piles.md)
 * and write data/RUN/piles.h5 (docs/data.md) and a text table for gnuplot.
 *
 * Pile k uses method methods[k mod M] of the configured cycle and its own
 * random stream rng_stream(seed, "pile", k); its target thickness is the
 * j-th point of a prefix-stable sequence over the method's thickness range
 * (j = how many earlier piles used the same method): the range ends first,
 * then the base-2 van der Corput points in between.  So adding piles never
 * changes earlier ones. */
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <omp.h>

#include "cli.h"
#include "collide.h"
#include "conf.h"
#include "deposit.h"
#include "h5io.h"
#include "lammps.h"
#include "outcome.h"
#include "piles.h"
#include "progress.h"
#include "rng.h"

#define PROGRAM "dustrim-pile"
#define PILE_MAX_CYCLE 64  /* entries in library.methods */
/* --from-lammps: a grain may reach this fraction of its radius below the
 * box floor (the round-off of a data file's printed digits) */
#define PILE_FLOOR_TOL 1e-9

typedef struct {
    long seed;                                /* 1, run seed */
    double chondrule_radius;                  /* m */
    double pile_radius;                       /* m */
    double density;                           /* kg/m^3 */
    double r_min, r_max;                      /* m */
    double slope;                             /* 1 */
    long count;                               /* 1, piles in the library */
    char methods[CONF_STR_MAX];               /* comma-separated method cycle */
    double tmin[DEPOSIT_NMETHODS];            /* m, per method: thinnest target */
    double tmax[DEPOSIT_NMETHODS];            /* m, per method: thickest target */
    long agg_monomers;                        /* 1 */
    long fluffy_monomers;                     /* 1 */
    double mass_fraction;                     /* 1 */
    double core_fraction;                     /* 1 */
    long samples;                             /* 1 */
    long max_grains;                          /* 1 */
} pile_conf;

#define TKEYS(sec, idx, lo, hi)                                                               \
    {sec, "thickness_min", CONF_REAL, "m", lo, 1e-6, 1e-3, NULL,                              \
     offsetof(pile_conf, tmin[idx]), "target thickness of the thinnest " sec " pile"},        \
    {sec, "thickness_max", CONF_REAL, "m", hi, 1e-6, 1e-3, NULL,                              \
     offsetof(pile_conf, tmax[idx]), "target thickness of the thickest " sec " pile"}

static const conf_key pile_keys[] = {
    {"run", "seed", CONF_INT, "1", "1", 0, 9e15, NULL, offsetof(pile_conf, seed),
     "run seed; pile k draws from rng_stream(seed, \"pile\", k)"},
    {"geometry", "chondrule_radius", CONF_REAL, "m", "500e-6", 1e-5, 1e-2, NULL,
     offsetof(pile_conf, chondrule_radius), "chondrule radius R_ch (paper: 500 um)"},
    {"geometry", "pile_radius", CONF_REAL, "m", "50e-6", 5e-6, 1e-3, NULL,
     offsetof(pile_conf, pile_radius), "radius of the pile cylinder (paper: 50 um)"},
    {"grains", "density", CONF_REAL, "kg/m^3", "1000", 100, 2e4, NULL,
     offsetof(pile_conf, density), "grain material density (paper: ice, 1000 kg/m^3)"},
    {"grains", "r_min", CONF_REAL, "m", "0.5e-6", 1e-8, 1e-3, NULL, offsetof(pile_conf, r_min),
     "smallest monomer radius (paper: 0.5 um)"},
    {"grains", "r_max", CONF_REAL, "m", "10e-6", 1e-8, 1e-3, NULL, offsetof(pile_conf, r_max),
     "largest monomer radius (paper: 10 um)"},
    {"grains", "slope", CONF_REAL, "1", "3.5", 0, 6, NULL, offsetof(pile_conf, slope),
     "q of the size distribution n(r) ~ r^-q (Mathis et al. 1977: 3.5)"},
    {"library", "count", CONF_INT, "1", "40", 0, 100000, NULL, offsetof(pile_conf, count),
     "number of piles in the library"},
    {"library", "methods", CONF_STR, "", "bpd, bam1, bam2, aggregate, fluffy", 0, 0, NULL,
     offsetof(pile_conf, methods),
     "comma-separated cycle of methods (bpd, bam1, bam2, aggregate, fluffy): pile k uses "
     "entry k mod length; repeat a name to weight it"},
    TKEYS("bpd", DEPOSIT_BPD, "10e-6", "118e-6"),
    TKEYS("bam1", DEPOSIT_BAM1, "10e-6", "118e-6"),
    TKEYS("bam2", DEPOSIT_BAM2, "10e-6", "118e-6"),
    TKEYS("aggregate", DEPOSIT_AGGREGATE, "10e-6", "118e-6"),
    {"aggregate", "monomers", CONF_INT, "1", "8", 2, 4096, NULL,
     offsetof(pile_conf, agg_monomers), "monomers per particle-cluster (BPCA) aggregate"},
    TKEYS("fluffy", DEPOSIT_FLUFFY, "40e-6", "118e-6"),
    {"fluffy", "monomers", CONF_INT, "1", "128", 2, 4096, NULL,
     offsetof(pile_conf, fluffy_monomers), "monomers per cluster-cluster (BCCA) aggregate"},
    {"measure", "mass_fraction", CONF_REAL, "1", "0.95", 0.5, 0.999, NULL,
     offsetof(pile_conf, mass_fraction), "share of the rim mass below the thickness (paper: 0.95)"},
    {"measure", "core_fraction", CONF_REAL, "1", "0.5", 0.05, 1, NULL,
     offsetof(pile_conf, core_fraction),
     "porosity cylinder radius / pile radius (paper: 0.5)"},
    {"measure", "samples", CONF_INT, "1", "131072", 1024, 1e8, NULL,
     offsetof(pile_conf, samples), "Sobol points for the porosity (2^17: error < 1e-3, rim.h)"},
    {"limits", "max_grains", CONF_INT, "1", "500000", 1, 1e8, NULL,
     offsetof(pile_conf, max_grains), "a pile needing more grains stops the run (runtime error)"},
};

static const conf_schema pile_schema = {
    "pile",
    "Read by `dustrim-pile`: the pile library (porous rim patches built by ballistic "
    "deposition; docs/piles.md).",
    pile_keys, sizeof pile_keys / sizeof pile_keys[0]};

static void usage(FILE *out)
{
    fprintf(out,
            "usage: " PROGRAM " [--config FILE] -o OUT.h5 [--table FILE] [--set key=value]...\n"
            "          [--seat-config COLLIDE.conf]\n"
            "       " PROGRAM " --from-lammps DATA [--lammps-units STYLE] [--config FILE] -o OUT.h5\n"
            "       " PROGRAM " --config-doc | --help\n\n"
            "Build the library of porous dust piles on the chondrule surface by ballistic\n"
            "deposition and write it to OUT.h5 (schema dustrim-piles, docs/data.md); with\n"
            "--table also a text table (one row per pile) for gnuplot.  Without --config the\n"
            "defaults are used.  Threads: OMP_NUM_THREADS (output independent of it).\n"
            "--seat-config: seat every pile as the collide stage does (pile.seat, with that\n"
            "config's law and material) and check that every grain stays linked to the\n"
            "chondrule surface by the outcome's touch rule (docs/piles.md, \"Seating\");\n"
            "the table gets the seating columns; a detached grain is an error.\n\n"
            "Methods (library.methods):\n");
    for (int i = 0; i < DEPOSIT_NMETHODS; i++)
        fprintf(out, "  %-10s %s\n", deposit_methods[i].name, deposit_methods[i].doc);
    fprintf(out, "\n--from-lammps DATA: import one pile from a LAMMPS data file of atom_style\n"
                 "sphere (positions, diameters, densities; docs/piles.md): the box's zlo is the\n"
                 "chondrule surface, its x-y centre the pile axis, half its smaller x-y extent\n"
                 "the pile radius; thickness and porosity are measured with the measure.* keys.\n"
                 "--lammps-units STYLE: the data file's LAMMPS units (default si):\n");
    for (size_t i = 0; i < lammps_nunit_styles; i++)
        fprintf(out, "  %-10s %s\n", lammps_unit_styles[i].name, lammps_unit_styles[i].doc);
    fprintf(out, "\nExit status: 0 ok, 1 runtime failure, 2 bad input.\n");
}

/* Parse the method cycle into codes. */
static int parse_methods(const pile_conf *c, const char *where, int *cycle, int *ncycle,
                         err_t *e)
{
    char buf[CONF_STR_MAX];
    snprintf(buf, sizeof buf, "%s", c->methods);
    *ncycle = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save)) {
        while (*tok == ' ' || *tok == '\t') tok++;
        size_t l = strlen(tok);
        while (l > 0 && (tok[l - 1] == ' ' || tok[l - 1] == '\t')) tok[--l] = '\0';
        int m = deposit_method_find(tok);
        if (m < 0)
            return err_set(e, ERR_INPUT, "%s: library.methods: unknown method '%s' (bpd, bam1, "
                           "bam2, aggregate, fluffy)", where, tok);
        if (*ncycle >= PILE_MAX_CYCLE)
            return err_set(e, ERR_INPUT, "%s: library.methods: more than %d entries", where,
                           PILE_MAX_CYCLE);
        cycle[(*ncycle)++] = m;
    }
    if (*ncycle == 0)
        return err_set(e, ERR_INPUT, "%s: library.methods: no method given", where);
    for (int i = 0; i < *ncycle; i++) {
        int m = cycle[i];
        if (c->tmin[m] > c->tmax[m])
            return err_set(e, ERR_INPUT, "%s: %s.thickness_min: %g m exceeds %s.thickness_max "
                           "%g m", where, deposit_methods[m].name, c->tmin[m],
                           deposit_methods[m].name, c->tmax[m]);
    }
    return ERR_OK;
}

/* Prefix-stable fractions in [0, 1]: 0, 1, then 1/2, 1/4, 3/4, 1/8, ... */
static double spread(long j)
{
    if (j == 0) return 0;
    if (j == 1) return 1;
    unsigned long n = (unsigned long)(j - 1);
    double f = 0, b = 0.5;
    for (; n; n >>= 1, b *= 0.5)
        if (n & 1) f += b;
    return f;
}

/* Can we create a file next to path (a probe: the output's lock and a
 * unique temporary, removed again; src/core/ofile.h)? */
static int probe_writable(const char *path, const char *what, err_t *e)
{
    ofile_t probe;
    if (ofile_open(&probe, path, e) != ERR_OK) return err_prefix(e, "%s: ", what);
    ofile_abort(&probe);
    return ERR_OK;
}

typedef struct {
    int method;         /* 1, code */
    double target;      /* m */
    uint64_t seed;      /* 1, stream seed */
    double *pos, *r, *m;/* m, m, kg */
    size_t n;           /* 1, grains */
    size_t units;       /* 1, deposited units */
    rim_state meas;     /* measured */
    double wall_s;      /* s, build time (not stored in the .h5) */
    err_t err;
} pile_out;

static int build_one(const pile_conf *c, const deposit_params *dp, long k, pile_out *o)
{
    err_t *e = &o->err;
    o->seed = rng_stream_seed((uint64_t)c->seed, "pile", (uint64_t)k);
    gsl_rng *rng = rng_stream((uint64_t)c->seed, "pile", (uint64_t)k, e);
    if (!rng) return e->code;
    deposit_pile pile;
    int st = deposit_pile_init(&pile, dp, e);
    if (st == ERR_OK) {
        double t0 = progress_now();
        st = deposit_build(dp, o->method, o->target, rng, &pile, &o->meas, e);
        o->wall_s = progress_now() - t0;
        if (st == ERR_OK) {
            o->pos = pile.pos;
            o->r = pile.r;
            o->m = pile.m;
            o->n = pile.n;
            o->units = pile.units;
            pile.pos = pile.r = pile.m = NULL;
        } else {
            err_prefix(e, "pile %ld (%s, target %g m): ", k, deposit_methods[o->method].name,
                       o->target);
        }
        deposit_pile_free(&pile);
    }
    gsl_rng_free(rng);
    return st;
}

/* The seating check of one pile (--seat-config). */
typedef struct {
    collide_seat_info si;  /* what the seating did */
    long loose_library;    /* 1, grains not linked to the surface in the library positions */
    long loose_seated;     /* 1, grains not linked to the surface after seating */
    err_t err;
} pile_seat;

/* Seat every pile of lib with the collide config at path (its speed.stiffness:
 * the softest contacts, the largest delta_eq, a run can seat with) and count
 * the grains the outcome's touch rule (outcome.contact_tol at its default)
 * finds unlinked before and after. */
static int seat_check(const char *path, const piles_t *lib, pile_seat *ps, err_t *e)
{
    collide_params P;
    material_t mat;
    ERR_TRY(collide_load(path, NULL, &P, &mat, e));
    outcome_params op;
    outcome_defaults(&op);
    long n = (long)lib->npiles, first_fail = n;
#pragma omp parallel for schedule(dynamic, 1)
    for (long k = 0; k < n; k++) {
        size_t np = (size_t)lib->count[k], off = (size_t)lib->offset[k];
        double *pos = malloc((np ? 3 * np : 1) * sizeof *pos);
        unsigned char *att = malloc(np ? np : 1);
        err_t *pe = &ps[k].err;
        int st = pos && att ? ERR_OK : err_set(pe, ERR_RUNTIME, "out of memory for pile %ld", k);
        if (st == ERR_OK)
            st = outcome_attached(&op, np, lib->pos + 3 * off, lib->radius + off,
                                  lib->chondrule_radius, att, pe);
        for (size_t i = 0; st == ERR_OK && i < np; i++) ps[k].loose_library += !att[i];
        if (st == ERR_OK)
            st = collide_seat(&P, &mat, P.stiffness, lib, (size_t)k, pos, &ps[k].si, pe);
        if (st == ERR_OK)
            st = outcome_attached(&op, np, pos, lib->radius + off, lib->chondrule_radius, att, pe);
        for (size_t i = 0; st == ERR_OK && i < np; i++) ps[k].loose_seated += !att[i];
        if (st == ERR_OK && (ps[k].loose_library || ps[k].loose_seated))
            st = err_set(pe, ERR_RUNTIME, "pile %ld: %ld grains unlinked from the chondrule "
                         "surface in the library, %ld after seating (%s)", k,
                         ps[k].loose_library, ps[k].loose_seated, path);
        free(pos);
        free(att);
        if (st != ERR_OK) {
#pragma omp critical(seat_fail)
            if (k < first_fail) first_fail = k;
        }
    }
    if (first_fail < n) {
        *e = ps[first_fail].err;
        return e->code;
    }
    return ERR_OK;
}

/* Write the table into tab's temporary (committed by the caller after the
 * library); ps (NULL: no seating check) adds the seating columns. */
static int write_table(ofile_t *tab, const char *path, const pile_out *o, long n,
                       const pile_conf *c, const char *hash, const pile_seat *ps, err_t *e)
{
    ERR_TRY(ofile_open(tab, path, e));
    FILE *f = tab->fp;
    fprintf(f, "# dustrim-pile library table, config %s, seed %ld\n", hash, c->seed);
    fprintf(f, "# thickness: height above the chondrule surface holding %.3g of the rim mass;\n"
               "# porosity: empty fraction of the coaxial cylinder of %.3g x the pile radius.\n",
            c->mass_fraction, c->core_fraction);
    fprintf(f, "# columns: pile method_code method porosity[1] thickness[um] target[um] "
               "mass[ng] grains[1] units[1] seed[1]%s\n",
            ps ? " seat_shift[nm] seat_contacts[1] seat_added[1] seat_sweeps[1] "
                 "seat_residual[1] seat_open[1] unlinked_library[1] unlinked_seated[1]" : "");
    for (long k = 0; k < n; k++) {
        fprintf(f, "%ld %d %s %.6f %.4f %.4f %.6g %zu %zu %llu", k, o[k].method,
                deposit_methods[o[k].method].name, o[k].meas.porosity, 1e6 * o[k].meas.thickness,
                1e6 * o[k].target, 1e12 * o[k].meas.mass, o[k].n, o[k].units,
                (unsigned long long)o[k].seed);
        if (ps)
            fprintf(f, " %.4f %ld %ld %ld %.4f %ld %ld %ld", 1e9 * ps[k].si.shift,
                    ps[k].si.contacts, ps[k].si.added, ps[k].si.sweeps, ps[k].si.residual,
                    ps[k].si.open, ps[k].loose_library, ps[k].loose_seated);
        fputc('\n', f);
    }
    return ERR_OK;
}

/* --from-lammps: one pile (method code "imported") from a LAMMPS data file. */
static int import_lammps(const pile_conf *c, const char *data, const char *units,
                         const char *out, const char *hash, const char *text, err_t *e)
{
    const lammps_units *u = lammps_units_find(units);
    if (!u)
        return err_set(e, ERR_INPUT, "--lammps-units: unknown style '%s' (si, cgs, micro, nano)",
                       units);
    lammps_data d;
    ERR_TRY(lammps_read(data, u, &d, e));
    double xc = 0.5 * (d.lo[0] + d.hi[0]), yc = 0.5 * (d.lo[1] + d.hi[1]);
    double prad = 0.5 * fmin(d.hi[0] - d.lo[0], d.hi[1] - d.lo[1]);
    double *m = malloc(d.n * sizeof *m);
    int st = ERR_OK;
    if (!m) {
        lammps_free(&d);
        return err_set(e, ERR_RUNTIME, "out of memory for %zu grains", d.n);
    }
    double mtot = 0, rho_m = 0;
    for (size_t i = 0; i < d.n; i++) {
        d.pos[3 * i] -= xc;
        d.pos[3 * i + 1] -= yc;
        d.pos[3 * i + 2] -= d.lo[2];
        m[i] = 4.0 / 3.0 * M_PI * pow(d.radius[i], 3) * d.density[i];
        mtot += m[i];
        rho_m += m[i] * d.density[i];
        if (d.pos[3 * i + 2] < d.radius[i] * (1 - PILE_FLOOR_TOL)) {
            st = err_set(e, ERR_INPUT, "%s: atom %ld reaches below the box floor zlo (the "
                         "chondrule surface): centre %g m above it, radius %g m", data, d.id[i],
                         d.pos[3 * i + 2], d.radius[i]);
            break;
        }
    }
    piles_t lib;
    piles_init(&lib);
    rim_state meas = {0};
    if (st == ERR_OK) {
        rim_geom g = {c->chondrule_radius, prad, c->mass_fraction, c->core_fraction, c->samples};
        st = rim_measure(&g, d.pos, d.radius, m, NULL, d.n, &meas, e);
    }
    if (st == ERR_OK) {
        lib.chondrule_radius = c->chondrule_radius;
        lib.pile_radius = prad;
        lib.density = rho_m / mtot; /* mass-weighted: the one value when all are equal */
        deposit_method_codes(lib.method_codes, sizeof lib.method_codes);
        size_t l = strlen(lib.method_codes);
        snprintf(lib.method_codes + l, sizeof lib.method_codes - l, ", %d imported",
                 DEPOSIT_NMETHODS);
        st = piles_append(&lib, d.pos, d.radius, m, d.n, DEPOSIT_NMETHODS, 0, meas.porosity,
                          meas.thickness, meas.mass, e);
    }
    if (st == ERR_OK) {
        char inputs[H5IO_PATH_MAX + 64];
        snprintf(inputs, sizeof inputs, "%s (LAMMPS data, units %s)", data, u->name);
        h5io_prov prov = {PROGRAM, hash, text, (uint64_t)c->seed, inputs};
        st = piles_write(&lib, out, &prov, e);
    }
    if (st == ERR_OK)
        fprintf(stderr, PROGRAM ": %zu grains from %s (units %s): pile radius %.3g m, porosity "
                "%.3f, thickness %.3g m, density %.4g kg/m^3 -> %s\n", d.n, data, u->name, prad,
                meas.porosity, meas.thickness, lib.density, out);
    piles_free(&lib);
    free(m);
    lammps_free(&d);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROGRAM, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *config = NULL, *out = NULL, *table = NULL, *lmp = NULL, *lunits = "si",
               *seat_config = NULL;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROGRAM);
    int act = CLI_RUN, doc = 0, lunits_seen = 0;
    /* --config-doc is a flag: the doc is printed once every argument is checked */
    const cli_opt opts[] = {
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        {"--config-doc", CLI_FLAG, .target = &doc},
        {"--config", CLI_STR, .target = &config},
        {"-o", CLI_STR, .target = &out},
        {"--table", CLI_STR, .target = &table},
        {"--from-lammps", CLI_STR, .target = &lmp},
        {"--lammps-units", CLI_STR, .target = &lunits, .seen = &lunits_seen},
        {"--seat-config", CLI_STR, .target = &seat_config},
        {"--set", CLI_SET, .target = &sets},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e)) return cli_fail(PROGRAM, &e);
    if (act == CLI_HELP) {
        usage(stdout);
        return 0;
    }
    if (doc) {
        conf_doc_markdown(&pile_schema, stdout);
        return 0;
    }
    pile_conf c;
    if (cli_config(&pile_schema, config, &sets, &c, &e)) return cli_fail(PROGRAM, &e);
    const char *where = config ? config : "(defaults and --set)";
    int cycle[PILE_MAX_CYCLE], ncycle;
    if (parse_methods(&c, where, cycle, &ncycle, &e)) return cli_fail(PROGRAM, &e);
    deposit_params dp = {c.chondrule_radius, c.pile_radius, c.density, c.r_min, c.r_max,
                         c.slope, c.agg_monomers, c.fluffy_monomers, c.max_grains,
                         {c.chondrule_radius, c.pile_radius, c.mass_fraction, c.core_fraction,
                          c.samples}};
    if (deposit_check(&dp, &e)) {
        err_prefix(&e, "%s: ", where);
        return cli_fail(PROGRAM, &e);
    }
    if (!out) {
        err_set(&e, ERR_INPUT, "no output file: give -o OUT.h5 (see --help)");
        return cli_fail(PROGRAM, &e);
    }
    if (lunits_seen && !lmp) {
        err_set(&e, ERR_INPUT, "--lammps-units: only with --from-lammps (see --help)");
        return cli_fail(PROGRAM, &e);
    }
    if (lmp) {
        if (table) {
            err_set(&e, ERR_INPUT, "--table: not with --from-lammps (see --help)");
            return cli_fail(PROGRAM, &e);
        }
        char lhash[17];
        conf_hash_hex(&pile_schema, &c, lhash);
        char *ltext = conf_canonical(&pile_schema, &c);
        if (!ltext) {
            err_set(&e, ERR_RUNTIME, "out of memory for the config text");
            return cli_fail(PROGRAM, &e);
        }
        int lst = import_lammps(&c, lmp, lunits, out, lhash, ltext, &e);
        free(ltext);
        return lst == ERR_OK ? 0 : cli_fail(PROGRAM, &e);
    }
    if (probe_writable(out, "the pile library", &e) ||
        (table && probe_writable(table, "the table", &e)))
        return cli_fail(PROGRAM, &e);

    long n = c.count;
    pile_out *o = calloc((size_t)(n > 0 ? n : 1), sizeof *o);
    if (!o) {
        err_set(&e, ERR_RUNTIME, "out of memory for %ld piles", n);
        return cli_fail(PROGRAM, &e);
    }
    long used[DEPOSIT_NMETHODS] = {0};
    for (long k = 0; k < n; k++) {
        int m = cycle[k % ncycle];
        o[k].method = m;
        o[k].target = c.tmin[m] + (c.tmax[m] - c.tmin[m]) * spread(used[m]++);
    }

    progress_t pr;
    progress_start(&pr, PROGRAM ": piles", n);
    long done = 0, first_fail = n;
    double t0 = progress_now();
    /* After a failure, piles past the first failing index are skipped; all
     * piles before it are still built, so the reported error (the lowest
     * failing index) is the same for any thread count. */
#pragma omp parallel for schedule(dynamic, 1)
    for (long k = 0; k < n; k++) {
        long ff;
#pragma omp atomic read
        ff = first_fail;
        if (k > ff) continue;
        if (build_one(&c, &dp, k, &o[k]) != ERR_OK) {
#pragma omp critical(pile_fail)
            {
                if (k < first_fail) {
#pragma omp atomic write
                    first_fail = k;
                }
            }
        }
#pragma omp critical(pile_progress)
        progress_step(&pr, ++done);
    }
    progress_end(&pr);
    double wall = progress_now() - t0;

    int st = ERR_OK;
    piles_t lib;
    piles_init(&lib);
    lib.chondrule_radius = c.chondrule_radius;
    lib.pile_radius = c.pile_radius;
    lib.density = c.density;
    deposit_method_codes(lib.method_codes, sizeof lib.method_codes);
    size_t grains = 0;
    for (long k = 0; k < n && st == ERR_OK; k++) {
        if (o[k].err.code) {
            e = o[k].err;
            st = e.code;
            break;
        }
        grains += o[k].n;
        st = piles_append(&lib, o[k].pos, o[k].r, o[k].m, o[k].n, o[k].method,
                          (int64_t)o[k].seed, o[k].meas.porosity, o[k].meas.thickness,
                          o[k].meas.mass, &e);
    }
    pile_seat *ps = NULL;
    if (st == ERR_OK && seat_config) {
        ps = calloc((size_t)(n > 0 ? n : 1), sizeof *ps);
        st = ps ? seat_check(seat_config, &lib, ps, &e)
                : err_set(&e, ERR_RUNTIME, "out of memory for %ld piles", n);
    }
    char hash[17];
    conf_hash_hex(&pile_schema, &c, hash);
    char *text = NULL;
    if (st == ERR_OK) {
        text = conf_canonical(&pile_schema, &c);
        if (!text) st = err_set(&e, ERR_RUNTIME, "out of memory for the config text");
    }
    ofile_t tab;
    int have_tab = 0;
    if (st == ERR_OK && table) {
        st = write_table(&tab, table, o, n, &c, hash, ps, &e);
        have_tab = st == ERR_OK;
    }
    if (st == ERR_OK) {
        h5io_prov prov = {PROGRAM, hash, text, (uint64_t)c.seed, NULL};
        st = piles_write(&lib, out, &prov, &e);
    }
    if (have_tab) {
        if (st != ERR_OK) ofile_abort(&tab);
        else if ((st = ofile_commit(&tab, &e)) != ERR_OK) remove(out);
    }
    if (st == ERR_OK && n == 0) {
        fprintf(stderr, PROGRAM ": empty library (library.count = 0) -> %s\n", out);
    } else if (st == ERR_OK) {
        double pmin = 1, pmax = 0, tlo = HUGE_VAL, thi = 0;
        for (long k = 0; k < n; k++) {
            pmin = fmin(pmin, o[k].meas.porosity);
            pmax = fmax(pmax, o[k].meas.porosity);
            tlo = fmin(tlo, o[k].meas.thickness);
            thi = fmax(thi, o[k].meas.thickness);
        }
        fprintf(stderr, PROGRAM ": %ld piles, %zu grains in %.1f s (%.3g grains/s, %d threads); "
                "porosity %.3f-%.3f, thickness %.1f-%.1f um -> %s\n", n, grains, wall,
                wall > 0 ? (double)grains / wall : 0.0, omp_get_max_threads(), pmin, pmax,
                1e6 * tlo, 1e6 * thi, out);
        if (ps) {
            long sweeps = 0, open = 0, contacts = 0;
            double shift = 0, res = 0;
            for (long k = 0; k < n; k++) {
                contacts += ps[k].si.contacts;
                open += ps[k].si.open;
                if (ps[k].si.sweeps > sweeps) sweeps = ps[k].si.sweeps;
                shift = fmax(shift, ps[k].si.shift);
                res = fmax(res, ps[k].si.residual);
            }
            fprintf(stderr, PROGRAM ": seated (%s): %ld contacts, every grain linked to the "
                    "surface before and after; largest move %.3g nm, up to %ld sweeps, worst "
                    "contact %.3g delta_eq off, %ld contacts open\n", seat_config, contacts,
                    1e9 * shift, sweeps, res, open);
        }
    }
    free(ps);
    free(text);
    piles_free(&lib);
    for (long k = 0; k < n; k++) {
        free(o[k].pos);
        free(o[k].r);
        free(o[k].m);
    }
    free(o);
    return st == ERR_OK ? 0 : cli_fail(PROGRAM, &e);
}
