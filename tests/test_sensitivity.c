/* test_sensitivity: which claims survive a model variant (src/analysis/
 * sensitivity.h), on hand-built runs with known answers: a constant
 * per-case shift moves the claim's statistic by exactly that much with a
 * zero-width interval, a large shift flips a verdict and a zero one keeps
 * it, too few measured cases (runs a safety check stopped are left out)
 * make a row unmeasured, the quadrature widening and the share and energy
 * rules of sensitivity_apply give their closed-form values, and the file,
 * table and macros carry what was computed. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "sensitivity.h"

/* A record at KE ke with thickness change dh (%) and porosity change dp. */
static record_t mk(int64_t i, double ke, double dh, double dp)
{
    record_t r;
    memset(&r, 0, sizeof r);
    r.index = i;
    r.ke = ke;
    r.pile_count = 1000;
    r.thickness0 = 5e-5;
    r.thickness1 = 5e-5 * (1 + dh / 100);
    r.porosity0 = 0.85;
    r.porosity1 = 0.85 + dp;
    r.mean_r_kept = 1e-6;
    r.mean_r_lost = NAN;
    r.stratum = -1;
    r.w_log = r.w_uniform = 1;
    r.thickness1_pile = r.thickness1;
    r.porosity1_pile = r.porosity1;
    return r;
}

static size_t row_of(const claims_row *r, size_t n, const char *id)
{
    for (size_t k = 0; k < n; k++)
        if (!strcmp(r[k].id, id)) return k;
    return (size_t)-1;
}

static int file_has(const char *path, const char *what)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    return strstr(buf, what) != NULL;
}

int main(void)
{
    err_t e = {0};
    stats_params p;
    CHECK(conf_defaults(&stats_schema, &p, &e) == ERR_OK, "stats defaults (%s)", e.msg);
    CHECK(p.claims_sens_min_n == 4, "claims.sensitivity_min_n defaults to 4");
    p.claims_bootstrap = 200;

    /* The campaign's rows: every claims row, with chosen values for two. */
    const size_t nr = claims_nrows();
    claims_row rows[CLAIMS_MAX];
    for (size_t k = 0; k < nr; k++) {
        memset(&rows[k], 0, sizeof rows[k]);
        claims_row_which(k, &rows[k].def, &rows[k].reading);
        snprintf(rows[k].id, sizeof rows[k].id, "%s%s", rows[k].def->id, rows[k].reading->name);
        rows[k].n = 100;
        rows[k].n_eff = 100;
        rows[k].ours = rows[k].lo = rows[k].hi = NAN;
        claims_judge(&p, &rows[k]);
    }
    size_t kh = row_of(rows, nr, "CompactHeight"), kl = row_of(rows, nr, "LittleChange");
    size_t kp = row_of(rows, nr, "CompactPorosity");
    CHECK(kh < nr && kl < nr && kp < nr, "the rows CompactHeight, LittleChange, CompactPorosity");
    /* CompactHeight: mean thickness change -5 [-6, -4] % below 0: agrees. */
    rows[kh].ours = -5, rows[kh].lo = -6, rows[kh].hi = -4;
    claims_judge(&p, &rows[kh]);
    /* LittleChange: mean |change| 0.5 [0.3, 0.7] % below 1 %: agrees. */
    rows[kl].ours = 0.5, rows[kl].lo = 0.3, rows[kl].hi = 0.7;
    claims_judge(&p, &rows[kl]);
    CHECK(!strcmp(rows[kh].verdict, "agrees") && !strcmp(rows[kl].verdict, "agrees"),
          "both agree on the campaign");

    /* ---- sensitivity_apply: closed forms ---- */
    claims_row m;
    sensitivity_apply(&p, &rows[kh], 0, 0, 0, 0, &m);
    CHECK(m.ours == -5 && m.lo == -6 && m.hi == -4 && !strcmp(m.verdict, "agrees"),
          "a zero shift keeps the row");
    sensitivity_apply(&p, &rows[kh], 1, 0.6, 1.3, 0, &m);
    CHECK_CLOSE(m.ours, -4, 0, 1e-12, "moved ours = -5 + 1");
    CHECK_CLOSE(m.lo, -4 - hypot(1, 0.4), 0, 1e-12, "lower side widened in quadrature");
    CHECK_CLOSE(m.hi, -4 + hypot(1, 0.3), 0, 1e-12, "upper side widened in quadrature");
    CHECK(!strcmp(m.verdict, "agrees"), "still below 0: agrees (%s)", m.verdict);
    sensitivity_apply(&p, &rows[kh], 4.5, 4.5, 4.5, 0, &m);
    CHECK(!strcmp(m.verdict, "untestable"), "moved to [-1.5, 0.5]: straddles 0 (%s)", m.verdict);
    sensitivity_apply(&p, &rows[kh], 10, 10, 10, 0, &m);
    CHECK(!strcmp(m.verdict, "disagrees"), "moved to [4, 6]: disagrees (%s)", m.verdict);
    /* The fates: holds, flips (the shift alone changes the verdict), unsure
     * (only its uncertainty does). */
    const char *pv = NULL;
    CHECK(sensitivity_classify(&p, &rows[kh], 0.1, 0, 0.2, 0, &m, &pv) == SENSITIVITY_HOLDS &&
              !strcmp(pv, "agrees"),
          "a small shift: holds");
    CHECK(sensitivity_classify(&p, &rows[kh], 10, 9, 11, 0, &m, &pv) == SENSITIVITY_FLIPS &&
              !strcmp(pv, "disagrees") && !strcmp(m.verdict, "disagrees"),
          "a shift of 10 [9, 11]: flips to disagrees (%s)", m.verdict);
    /* -5 + 3.5 = -1.5 [-2.5, -0.5] still below 0; widened, the upper end is
     * -1.5 + hypot(1, 3) > 0 */
    CHECK(sensitivity_classify(&p, &rows[kh], 3.5, 0.5, 6.5, 0, &m, &pv) == SENSITIVITY_UNSURE &&
              !strcmp(pv, "agrees") && !strcmp(m.verdict, "untestable"),
          "a shift of 3.5 [0.5, 6.5]: the shift alone keeps agrees, its uncertainty does not: "
          "unsure (%s, point %s)", m.verdict, pv);
    CHECK_CLOSE(m.hi, -1.5 + hypot(1, 3), 0, 1e-12, "the widened upper end");
    {
        sensitivity_cell u;
        memset(&u, 0, sizeof u);
        u.fate = SENSITIVITY_UNSURE;
        u.row = m;
        char wb[64];
        CHECK(!strcmp(sensitivity_word(&u, wb, sizeof wb), "unsure:untestable"), "its word (%s)", wb);
    }
    /* A share stays in [0, 1]. */
    size_t ks = row_of(rows, nr, "PorosityUp");
    claims_row share = rows[ks];
    share.ours = 0.3, share.lo = 0.2, share.hi = 0.4;
    claims_judge(&p, &share);
    sensitivity_apply(&p, &share, 0.9, 0.9, 0.9, 0, &m);
    CHECK(m.ours == 1 && m.lo == 1 && m.hi == 1,
          "a share moved by 0.9 (to 1.2 [1.1, 1.3]) is clamped to 1: ours %g [%g, %g]", m.ours,
          m.lo, m.hi);
    sensitivity_apply(&p, &share, -0.25, -0.3, -0.2, 0, &m);
    CHECK_CLOSE(m.lo, 0, 0, 0, "and the lower end to 0 (0.05 - hypot(0.1, 0.05) < 0)");
    CHECK_CLOSE(m.hi, 0.05 + hypot(0.1, 0.05), 0, 1e-12, "the upper end widened");
    CHECK(!strcmp(share.verdict, "agrees") && !strcmp(m.verdict, "disagrees"),
          "PorosityUp: 0.31 inside [0.2, 0.4] agrees, not inside the moved one (%s)", m.verdict);
    claims_row undef = share;
    undef.ours = undef.lo = undef.hi = NAN;
    claims_judge(&p, &undef);
    sensitivity_apply(&p, &undef, 0, 0, 0, 0, &m);
    CHECK(isnan(m.ours) && isnan(m.lo) && isnan(m.hi) && !strcmp(m.verdict, "untestable"),
          "an undefined share stays undefined (not clamped to 0): %s", m.verdict);
    /* An energy moves by a ratio. */
    size_t kc = row_of(rows, nr, "Crossover");
    claims_row cr = rows[kc];
    cr.ours = 1e-9, cr.lo = 5e-10, cr.hi = 2e-9;
    claims_judge(&p, &cr);
    sensitivity_apply(&p, &cr, log(5), log(5), log(5), 1, &m);
    CHECK_CLOSE(m.ours, 5e-9, 1e-12, 0, "an energy times 5");
    CHECK_CLOSE(m.lo, 2.5e-9, 1e-12, 0, "its lower end times 5");
    CHECK_CLOSE(m.hi, 1e-8, 1e-12, 0, "its upper end times 5");
    CHECK(claims_log_scale(cr.def) && !claims_log_scale(rows[kh].def),
          "only the energy claim is on a log scale");
    CHECK(!strcmp(cr.verdict, "disagrees") && !strcmp(m.verdict, "agrees"),
          "Crossover: 5e-9 J outside [5e-10, 2e-9] disagrees, inside the moved one agrees");

    /* ---- sensitivity_evaluate on hand-built runs ---- */
    enum { NC = 12, NV = 3 };
    sensitivity_runs R;
    sensitivity_init(&R);
    R.ncases = NC;
    R.nvar = NV;
    snprintf(R.name[0], sizeof R.name[0], "up");
    snprintf(R.sets[0], sizeof R.sets[0], "A=1");
    snprintf(R.name[1], sizeof R.name[1], "same");
    snprintf(R.sets[1], sizeof R.sets[1], "A=2");
    snprintf(R.name[2], sizeof R.name[2], "stopped");
    snprintf(R.sets[2], sizeof R.sets[2], "A=3");
    R.rec = calloc((1 + NV) * NC, sizeof *R.rec);
    R.weight = calloc(NC, sizeof *R.weight);
    /* Cases 0-5 at 1e-15 J (LittleChange's range), 6-11 at 1e-11 J
     * (CompactHeight's and CompactPorosity's); weights unequal. */
    for (int i = 0; i < NC; i++) {
        double ke = i < 6 ? 1e-15 : 1e-11;
        double dh = i < 6 ? 0.1 * (i + 1) : -3 - i;
        R.weight[i] = (1.0 + i) / 78.0;
        R.rec[i] = mk(i, ke, dh, -0.001 * i);
        R.rec[NC + i] = mk(i, ke, dh + 10, -0.001 * i);        /* up: +10 % everywhere */
        R.rec[2 * NC + i] = mk(i, ke, dh, -0.001 * i);         /* same */
        R.rec[3 * NC + i] = mk(i, ke, dh + 10, -0.001 * i);    /* up, but ... */
        if (i >= 8) R.rec[3 * NC + i].status = 3;              /* 4 of the 6 stopped */
    }
    sensitivity_cell cells[CLAIMS_MAX * NV];
    CHECK(sensitivity_evaluate(&p, rows, nr, &R, cells, &e) == ERR_OK, "evaluate (%s)", e.msg);
    const sensitivity_cell *c = &cells[kh * NV + 0];
    CHECK(c->m == 6, "CompactHeight, up: 6 cases measured (%zu)", c->m);
    CHECK_CLOSE(c->shift, 10, 0, 1e-9, "a constant +10 % per case shifts the mean by 10");
    CHECK(fabs(c->shift_lo - 10) < 1e-9 && fabs(c->shift_hi - 10) < 1e-9,
          "with a zero-width paired interval [%g, %g]", c->shift_lo, c->shift_hi);
    {
        double sw = 0, swy = 0;   /* the weighted mean of the base cases, by hand */
        for (int i = 6; i < NC; i++) {
            sw += R.weight[i];
            swy += R.weight[i] * (-3.0 - i);
        }
        CHECK_CLOSE(c->base, swy / sw, 1e-9, 0, "the base statistic is the weighted mean");
    }
    char w[64];
    CHECK(c->fate == SENSITIVITY_FLIPS && !strcmp(c->row.verdict, "disagrees") &&
              !strcmp(sensitivity_word(c, w, sizeof w), "flips:disagrees"),
          "CompactHeight flips to disagrees under up (%s)", w);
    c = &cells[kl * NV + 0];
    CHECK(c->m == 6 && fabs(c->shift - 10) < 1e-9 && c->fate == SENSITIVITY_FLIPS,
          "LittleChange: |change| up by 10: flips (m %zu, shift %g)", c->m, c->shift);
    c = &cells[kp * NV + 0];
    CHECK(c->m == 6 && fabs(c->shift) < 1e-15 && c->fate == SENSITIVITY_HOLDS,
          "CompactPorosity: porosity unchanged: holds (shift %g)", c->shift);
    c = &cells[kh * NV + 1];
    CHECK(c->fate == SENSITIVITY_HOLDS && c->shift == 0 && c->row.lo == -6 && c->row.hi == -4 &&
              !strcmp(sensitivity_word(c, w, sizeof w), "holds"),
          "same: identical runs, a zero shift: holds, interval unchanged");
    c = &cells[kh * NV + 2];
    CHECK(c->m == 2 && c->fate == SENSITIVITY_UNMEASURED &&
              !strcmp(sensitivity_word(c, w, sizeof w), "unmeasured"),
          "stopped: 2 cases left (< 4): unmeasured (m %zu)", c->m);
    c = &cells[kl * NV + 2];
    CHECK(c->m == 6 && c->fate == SENSITIVITY_FLIPS,
          "stopped: LittleChange's cases all ran: still measured and flips");
    size_t kd = row_of(rows, nr, "Disruption");
    CHECK(cells[kd * NV + 0].m == 0 && cells[kd * NV + 0].fate == SENSITIVITY_UNMEASURED,
          "Disruption: no case above 1e-8 J: unmeasured");
    /* The reading rows use their own columns: the pile-only height does not move. */
    for (int i = 0; i < NC; i++) R.rec[NC + i].thickness1_pile = R.rec[i].thickness1_pile;
    CHECK(sensitivity_evaluate(&p, rows, nr, &R, cells, &e) == ERR_OK, "evaluate again");
    size_t kpo = row_of(rows, nr, "CompactHeightPileOnly");
    CHECK(kpo < nr && cells[kpo * NV].m == 6 && fabs(cells[kpo * NV].shift) < 1e-12 &&
              fabs(cells[kh * NV].shift - 10) < 1e-9,
          "CompactHeightPileOnly reads the pile-only height: shift 0 (%g), the default 10",
          cells[kpo * NV].shift);
    /* Reproducible: the same inputs give the same shifts. */
    sensitivity_cell again[CLAIMS_MAX * NV];
    R.rec[NC + 7].thickness1 *= 1.01;   /* a case-dependent shift: a real interval */
    CHECK(sensitivity_evaluate(&p, rows, nr, &R, cells, &e) == ERR_OK &&
              sensitivity_evaluate(&p, rows, nr, &R, again, &e) == ERR_OK,
          "evaluate twice");
    CHECK(cells[kh * NV].shift_lo == again[kh * NV].shift_lo &&
              cells[kh * NV].shift_hi == again[kh * NV].shift_hi &&
              cells[kh * NV].shift_hi > cells[kh * NV].shift_lo,
          "the bootstrap is reproducible, its interval now of positive width [%g, %g]",
          cells[kh * NV].shift_lo, cells[kh * NV].shift_hi);

    /* ---- the file, the table, the macros ---- */
    char dir[] = "/tmp/dustrim-sens-XXXXXX";
    CHECK(mkdtemp(dir) != NULL, "scratch folder");
    char h5[128], dat[128], tex[128];
    snprintf(h5, sizeof h5, "%s/s.h5", dir);
    snprintf(dat, sizeof dat, "%s/c.dat", dir);
    snprintf(tex, sizeof tex, "%s/m.tex", dir);
    h5io_prov prov = {"test_sensitivity", "0000000000000000", NULL, 1, NULL};
    CHECK(sensitivity_write(h5, &R, &prov, &e) == ERR_OK, "write (%s)", e.msg);
    sensitivity_runs B;
    CHECK(sensitivity_read(h5, &B, &e) == ERR_OK, "read back (%s)", e.msg);
    int same = B.ncases == NC && B.nvar == NV && !strcmp(B.name[2], "stopped") &&
               !strcmp(B.sets[1], "A=2");
    for (size_t i = 0; same && i < (1 + NV) * NC; i++)
        same = B.rec[i].status == R.rec[i].status && B.rec[i].thickness1 == R.rec[i].thickness1;
    for (size_t i = 0; same && i < NC; i++) same = B.weight[i] == R.weight[i];
    CHECK(same, "the runs, names, assignments and weights come back");
    sensitivity_free(&B);
    err_t e2 = {0};
    CHECK(sensitivity_read(dat, &B, &e2) != ERR_OK && e2.msg[0],
          "a file that is not a sensitivity file is refused: %s", e2.msg);
    CHECK(sensitivity_write_table(rows, nr, &R, cells, 4, "test", dat, &e) == ERR_OK,
          "claims-sensitivity table");
    CHECK(file_has(dat, "CompactHeight up 6") && file_has(dat, "CompactHeight stopped 2") &&
              file_has(dat, "flips:disagrees") && file_has(dat, "# variant same: A=2"),
          "the table's rows");
    FILE *f = fopen(tex, "w");
    sensitivity_write_macros(rows, nr, &R, cells, 4, f);
    fclose(f);
    CHECK(file_has(tex, "\\newcommand{\\SensitivityNVariants}{3}") &&
              file_has(tex, "\\newcommand{\\SensitivityMinCases}{4}") &&
              file_has(tex, "\\newcommand{\\SensitivityTableSpec}{ccc}") &&
              file_has(tex, "& \\rotatebox{90}{\\scriptsize\\texttt{up}} & "
                            "\\rotatebox{90}{\\scriptsize\\texttt{same}}") &&
              file_has(tex, "\\texttt{CompactHeight} (\\texttt{up}: agrees to disagrees") &&
              file_has(tex, "& agrees\\newline {\\scriptsize rim without projectile: untestable} "
                            "& {\\scriptsize $\\to$d} & {\\scriptsize holds} & "
                            "{\\scriptsize n/m} \\\\"),
          "macros: counts, head, the claims that flip, the table's cells");
    /* up: LittleChange and CompactHeight flip; CompactPorosity, PorosityUp
     * and HeightUp hold (undefined on the campaign, they stay untestable);
     * Disruption and CrushHeight have no case, Crossover, LostLarger,
     * HeadOnCrush and AggregatesMore no defined statistic (nothing lost,
     * one angle, no aggregate): 3 hold, 2 flip, 6 not measurable. */
    CHECK(file_has(tex, "\\texttt{up}: 3 hold, 2 flip, 0 unsure, 6 not measurable"),
          "the summary counts the default rows");
    f = fopen(tex, "w");
    sensitivity_write_macros(rows, nr, NULL, NULL, 4, f);
    fclose(f);
    CHECK(file_has(tex, "\\newcommand{\\SensitivityNVariants}{0}") &&
              file_has(tex, "\\newcommand{\\SensitivityFlipList}{none}") &&
              file_has(tex, "\\ClaimsTableRows"),
          "without runs the macros are still defined");
    unlink(h5);
    unlink(dat);
    unlink(tex);
    rmdir(dir);
    sensitivity_free(&R);
    CHECK_DONE();
}
