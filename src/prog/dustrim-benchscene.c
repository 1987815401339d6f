/* dustrim-benchscene: a standard benchmark / test scene when no library is at
 * hand: one porous pile by ballistic hit-and-stick deposition
 * (deposit_test_pile) and a small projectile library (a monomer and a compact
 * 7-monomer cluster), written as piles.h5 and projectiles.h5. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "collide.h"
#include "deposit.h"
#include "h5io.h"

static const char *PROG = "dustrim-benchscene";

typedef struct {
    long n;              /* 1, pile grains */
    double rmin, rmax;   /* m, radius range of n(r) ~ r^-3.5 */
    double pile_radius;  /* m */
    double rch;          /* m, chondrule radius */
    double proj_radius;  /* m, radius of the projectile monomers */
    long seed;           /* 1 */
} scene_conf;

static const conf_key keys[] = {
    {"", "n", CONF_INT, "1", "5000", 1, 1e7, NULL, offsetof(scene_conf, n), "pile grains"},
    {"", "rmin", CONF_REAL, "m", "0.5e-6", 1e-8, 1e-3, NULL, offsetof(scene_conf, rmin),
     "smallest radius (paper: 0.5 um)"},
    {"", "rmax", CONF_REAL, "m", "10e-6", 1e-8, 1e-3, NULL, offsetof(scene_conf, rmax),
     "largest radius (paper: 10 um)"},
    {"", "pile_radius", CONF_REAL, "m", "50e-6", 1e-7, 1e-2, NULL,
     offsetof(scene_conf, pile_radius), "pile radius (paper: 50 um)"},
    {"", "chondrule_radius", CONF_REAL, "m", "500e-6", 1e-6, 1, NULL, offsetof(scene_conf, rch),
     "chondrule radius (paper: 500 um)"},
    {"", "proj_radius", CONF_REAL, "m", "1e-6", 1e-8, 1e-3, NULL,
     offsetof(scene_conf, proj_radius), "radius of the projectile monomers"},
    {"", "seed", CONF_INT, "1", "1", 0, 1e18, NULL, offsetof(scene_conf, seed), "run seed"},
};
static const conf_schema schema = {"benchscene",
                                   "dustrim-benchscene: benchmark pile and projectiles.", keys,
                                   sizeof keys / sizeof keys[0]};

/* Write the initial state of a collision file as a LAMMPS data file
 * (PATH.data, atom_style sphere) and the matching pair_coeff / wall lines
 * (PATH.coeff) for pair_style granular: dmt normal with the viscoelastic
 * damping eta_n0 = (4/3) M A / m_eff per pair of radius classes, the
 * closest no-history tangential model, sds rolling and twisting.  Radii are
 * binned into ntypes log classes (LAMMPS needs one coefficient set per type
 * pair; every pair is set explicitly: Debian's 2021 LAMMPS gives a pair left
 * to mixing no contact model).  The wall gets E / (1 + nu): that LAMMPS's
 * wall uses E / (2 (1 - nu)) where E / (2 (1 - nu^2)) is meant. */
static int lammps_scene(const char *from, const char *path, long nt, err_t *e)
{
    h5io_file f;
    ERR_TRY(h5io_open(&f, from, "dustrim-collision", 1, e));
    size_t dims[3];
    double *r = NULL, *m = NULL, *x = NULL, *v = NULL;
    int st = h5io_read(&f, "/grains/radius", H5IO_F64, 1, dims, (void **)&r, "m", e);
    size_t n = dims[0];
    if (!st) st = h5io_read(&f, "/grains/mass", H5IO_F64, 1, dims, (void **)&m, "kg", e);
    if (!st) st = h5io_read(&f, "/grains/initial_position", H5IO_F64, 2, dims, (void **)&x, "m", e);
    if (!st) st = h5io_read(&f, "/grains/initial_velocity", H5IO_F64, 2, dims, (void **)&v, "m/s", e);
    double rch = 500e-6;
    if (!st) st = h5io_get_attr_f64(&f, "/", "chondrule_radius", &rch, e);
    h5io_close(&f);
    material_t mat;
    conf_defaults(&material_schema, &mat, e);
    char p1[4200], p2[4200];
    snprintf(p1, sizeof p1, "%s.data", path);
    snprintf(p2, sizeof p2, "%s.coeff", path);
    ofile_t od, oc; /* locked unique temporaries, renamed at the end (src/core/ofile.h) */
    int have_d = !st && ofile_open(&od, p1, e) == ERR_OK;
    int have_c = have_d && ofile_open(&oc, p2, e) == ERR_OK;
    if (!st && !have_c) st = e->code;
    FILE *d = have_d ? od.fp : NULL, *c = have_c ? oc.fp : NULL;
    if (!st) {
        double rmin = INFINITY, rmax = 0, lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (size_t i = 0; i < n; i++) {
            rmin = fmin(rmin, r[i]), rmax = fmax(rmax, r[i]);
            for (int a = 0; a < 3; a++) lo[a] = fmin(lo[a], x[3 * i + a]), hi[a] = fmax(hi[a], x[3 * i + a]);
        }
        double span = log(rmax / rmin) * (1 + 1e-9) + 1e-300;
        fprintf(d, "dustrim collision scene\n\n%zu atoms\n%ld atom types\n\n", n, nt);
        double pad = 200e-6;
        fprintf(d, "%.10g %.10g xlo xhi\n%.10g %.10g ylo yhi\n%.10g %.10g zlo zhi\n\nAtoms # sphere\n\n",
                lo[0] - pad, hi[0] + pad, lo[1] - pad, hi[1] + pad, lo[2] - 20e-6, hi[2] + pad);
        double rep[64];
        for (long t = 0; t < nt; t++) rep[t] = rmin * exp(span * (t + 0.5) / nt);
        for (size_t i = 0; i < n; i++) {
            long t = nt > 1 ? (long)(log(r[i] / rmin) / span * nt) : 0;
            if (t >= nt) t = nt - 1;
            double rho = m[i] / (4.0 / 3.0 * M_PI * r[i] * r[i] * r[i]);
            fprintf(d, "%zu %ld %.12g %.12g %.12g %.12g %.12g\n", i + 1, t + 1, 2 * r[i], rho,
                    x[3 * i], x[3 * i + 1], x[3 * i + 2]);
        }
        fprintf(d, "\nVelocities\n\n");
        for (size_t i = 0; i < n; i++)
            fprintf(d, "%zu %.12g %.12g %.12g 0 0 0\n", i + 1, v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        double M = material_M(&mat);
        for (long a = 0; a < nt; a++)
            for (long b = a; b < nt; b++) {
                double ma = 4.0 / 3.0 * M_PI * pow(rep[a], 3) * mat.rho, mb = 4.0 / 3.0 * M_PI * pow(rep[b], 3) * mat.rho;
                double meff = ma * mb / (ma + mb), eta = 4.0 / 3.0 * M * mat.A / meff;
                fprintf(c, "pair_coeff %ld %ld dmt %.6g %.6g %.4g %.6g damping viscoelastic "
                        "tangential linear_nohistory 1.0 0.5 rolling sds 1e3 1e-9 0.1 "
                        "twisting sds 1e3 1e-9 0.1\n", a + 1, b + 1, mat.Y, eta, mat.nu,
                        2 * mat.gamma);
            }
        double mw = 4.0 / 3.0 * M_PI * pow(rep[0], 3) * mat.rho;
        fprintf(c, "region chondrule sphere 0 0 %.10g %.10g side out\n", -rch, rch);
        fprintf(c, "fix wall all wall/gran/region granular dmt %.6g %.6g %.4g %.6g damping "
                "viscoelastic tangential linear_nohistory 1.0 0.5 region chondrule\n",
                mat.Y / (1 + mat.nu), 4.0 / 3.0 * M * mat.A / mw, mat.nu, 2 * mat.gamma);
    }
    if (st == ERR_OK) st = ofile_commit(&od, e);
    else if (have_d) ofile_abort(&od);
    if (st == ERR_OK) st = ofile_commit(&oc, e);
    else if (have_c) ofile_abort(&oc);
    free(r), free(m), free(x), free(v);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *config = NULL, *out = NULL, *out2 = NULL, *from = NULL, *ldata = NULL;
    long ntypes = 8;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
    int act = CLI_RUN;
    const cli_opt opts[] = {
        CLI_COMMON_ROWS(&act, &config, &sets),
        {"-o", CLI_STR, .target = &out},
        {"--projectiles-out", CLI_STR, .target = &out2},
        {"--from-collision", CLI_STR, .target = &from},
        {"--lammps", CLI_STR, .target = &ldata},
        {"--types", CLI_LONG, &ntypes, .min = 1, .max = 64},
        CLI_END,
    };
    if (cli_parse(opts, argc, argv, NULL, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP)
        printf("usage: %s [--config FILE] [--set key=value ...] -o PILES.h5 "
               "--projectiles-out PROJ.h5\n"
               "       %s --from-collision COLLISION.h5 --lammps STEM [--types N]\n"
               "The benchmark scene (a BPD pile and projectiles), or a collision's initial state\n"
               "as a LAMMPS data file STEM.data and pair coefficients STEM.coeff (N radius types).\n"
               "Exit status: 0 ok, 1 runtime failure, 2 bad input.\n", PROG, PROG);
    if (act == CLI_DOC) conf_doc_markdown(&schema, stdout);
    if (act != CLI_RUN) return 0;
    if (from && ldata) {
        if (lammps_scene(from, ldata, ntypes, &e)) return cli_fail(PROG, &e);
        return 0;
    }
    if (!out || !out2) {
        err_set(&e, ERR_INPUT, "-o and --projectiles-out are required");
        return cli_fail(PROG, &e);
    }
    scene_conf c;
    if (cli_config(&schema, config, &sets, &c, &e)) return cli_fail(PROG, &e);
    material_t mat;
    conf_defaults(&material_schema, &mat, &e);
    piles_t pl;
    projectiles_t pr;
    piles_init(&pl);
    projectiles_init(&pr);
    int st = deposit_test_pile(&pl, (size_t)c.n, c.rmin, c.rmax, c.pile_radius, c.rch, &mat,
                              (uint64_t)c.seed, &e);
    double rm = c.proj_radius, s = 2 * rm * 0.999, m1 = 4.0 / 3.0 * M_PI * rm * rm * rm * mat.rho;
    double q[21] = {0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s, 0, 0, 0, s, 0, 0, -s};
    double rr[7] = {rm, rm, rm, rm, rm, rm, rm}, zero[3] = {0, 0, 0};
    if (!st) st = projectiles_append(&pr, zero, rr, 1, PROJ_MONOMER, 1, m1, rm, 0, &e);
    if (!st) st = projectiles_append(&pr, q, rr, 7, PROJ_COMPACT, 2, 7 * m1, 1.9 * rm, 1.0 * rm, &e);
    pr.density = mat.rho;
    char hash[17];
    conf_hash_hex(&schema, &c, hash);
    char *canon = conf_canonical(&schema, &c);
    h5io_prov prov = {PROG, hash, canon, (uint64_t)c.seed, NULL};
    if (!st) st = piles_write(&pl, out, &prov, &e);
    if (!st) st = projectiles_write(&pr, out2, &prov, &e);
    free(canon);
    if (!st)
        printf("pile: %ld grains, porosity %.3f, thickness %.3g m\n", c.n, pl.porosity[0],
               pl.thickness[0]);
    piles_free(&pl);
    projectiles_free(&pr);
    return st ? cli_fail(PROG, &e) : 0;
}
