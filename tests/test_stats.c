/* Statistics: bin edges and lookup, moments and binned means against hand
 * values on tiny tables, shard merging with duplicates, conflicts and gaps,
 * the summary numbers (crossing KE, high-energy shares, height loss), the
 * written tables, and the outcomes.h5 round trip. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "h5io.h"
#include "stats.h"

static record_t row(int64_t index, double ke, long npile, long disp, long lost)
{
    record_t r;
    memset(&r, 0, sizeof r);
    r.index = index;
    r.ke = ke;
    r.pile_count = npile;
    r.displaced_pile = disp;
    r.lost_pile = lost;
    r.thickness0 = 50e-6;
    r.thickness1 = 40e-6;
    r.porosity0 = 0.9;
    r.porosity1 = 0.88;
    r.mean_r_kept = 1e-6;
    r.mean_r_lost = lost ? 2e-6 : NAN;
    r.r_sigma = 1e-6;
    r.stratum = -1;
    r.w_log = 1;
    r.w_uniform = 1;
    /* inputs a reader checks (record_read): one monomer at 1 m/s */
    r.proj_count = 1;
    r.speed = 1;
    r.proj_mass = ke > 0 ? 2 * ke : 1e-15;
    return r;
}

/* The numbers of one data line of a table (comments skipped): line-th. */
static int table_line(const char *path, int line, double *v, int nmax)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char buf[8192];
    int k = 0, n = -1;
    while (fgets(buf, sizeof buf, f)) {
        if (buf[0] == '#' || buf[0] == '\n') continue;
        if (k++ != line) continue;
        n = 0;
        for (char *s = strtok(buf, " \n"); s && n < nmax; s = strtok(NULL, " \n"))
            v[n++] = strtod(s, NULL);
        break;
    }
    fclose(f);
    return n;
}

int main(void)
{
    err_t e = {0};
    stats_params p;
    CHECK(conf_defaults(&stats_schema, &p, &e) == ERR_OK && stats_check(&p, &e) == ERR_OK,
          "defaults load and pass the cross checks");

    /* Edges and lookup. */
    double ed[10];
    stats_log_edges(1e-16, 1e-7, 9, ed);
    CHECK(ed[0] == 1e-16 && ed[9] == 1e-7 && fabs(ed[3] / 1e-13 - 1) < 1e-12,
          "log edges: one per decade");
    CHECK(stats_bin(ed, 9, 1e-16) == 0 && stats_bin(ed, 9, 9.99e-16) == 0 &&
              stats_bin(ed, 9, 1e-7) == 8 && stats_bin(ed, 9, 5e-8) == 8 &&
              stats_bin(ed, 9, 2e-7) == -1 && stats_bin(ed, 9, 5e-17) == -1 &&
              stats_bin(ed, 9, NAN) == -1 && stats_bin(ed, 9, 3e-12) == 4,
          "bin lookup: lower edge in, top edge in the last bin, outside and NaN -1");
    double el[4];
    stats_lin_edges(0.7, 1.0, 3, el);
    CHECK(fabs(el[1] - 0.8) < 1e-15 && el[3] == 1.0, "linear edges");

    /* Moments: 1 2 3 4 (and a NaN that is ignored). */
    double v[5] = {4, NAN, 1, 3, 2};
    stats_moment m;
    stats_moments(v, 5, &m);
    CHECK(m.n == 4, "moments ignore NaN (n = %zu)", m.n);
    CHECK_CLOSE(m.mean, 2.5, 1e-15, 0, "mean of 1..4");
    CHECK_CLOSE(m.sem, sqrt(5.0 / 3.0) / 2, 1e-14, 0, "standard error sd/sqrt(n)");
    CHECK_CLOSE(m.p16, 1.48, 1e-14, 0, "16th percentile (linear between order statistics)");
    CHECK_CLOSE(m.median, 2.5, 1e-15, 0, "median");
    CHECK_CLOSE(m.p84, 3.52, 1e-14, 0, "84th percentile");
    double one = 7;
    stats_moments(&one, 1, &m);
    CHECK(m.n == 1 && m.mean == 7 && m.sem == 0 && m.p16 == 7 && m.p84 == 7,
          "one value: sem 0, percentiles = value");

    /* Binned means on a tiny table. */
    double x[7] = {1.5e-16, 2e-16, 5e-15, 6e-15, 7e-15, 1e-10, 5e-3};
    double y[7] = {1, 3, 10, 20, 60, 5, 99};
    unsigned char mask[7] = {1, 1, 1, 1, 0, 1, 1};
    stats_moment bm[9];
    CHECK(stats_binned(x, y, NULL, mask, 7, ed, 9, 2, bm, &e) == ERR_OK, "binned call");
    CHECK(bm[0].n == 2 && bm[0].mean == 2, "bin 0: mean of 1 and 3 = 2 (got %g)", bm[0].mean);
    CHECK(bm[1].n == 2 && bm[1].mean == 15, "bin 1: masked row left out, mean 15 (got %g)",
          bm[1].mean);
    CHECK_CLOSE(bm[1].sem, 5, 1e-14, 0, "bin 1: sem of 10, 20 = 5");
    CHECK(bm[6].n == 1 && isnan(bm[6].mean), "bin 6: 1 value < min_count 2 -> NaN, n kept");
    CHECK(bm[3].n == 0 && isnan(bm[3].mean), "empty bin -> NaN");

    /* Weighted moments: every weight 1 gives the unweighted moments. */
    {
        double u[6] = {4, -1, 2.5, 9, 3, 7};
        stats_vw pw[6];
        for (int i = 0; i < 6; i++) pw[i].v = u[i], pw[i].w = 1;
        stats_moment mu, mw;
        stats_moments(u, 6, &mu);
        stats_wmoments(pw, 6, &mw);
        CHECK(mw.n == 6 && mw.n_eff == 6 && mw.mean == mu.mean && mw.p16 == mu.p16 &&
                  mw.median == mu.median && mw.p84 == mu.p84,
              "weights 1: n, n_eff, mean and percentiles are the unweighted ones");
        CHECK_CLOSE(mw.sem, mu.sem, 1e-14, 0, "weights 1: the unweighted standard error");
        /* Known answers: weights 3 and 1 on values 0 and 4: mean 1, n_eff 16/10;
         * a weight of 2 is the value written twice. */
        stats_vw a[2] = {{0, 3}, {4, 1}};
        stats_wmoments(a, 2, &mw);
        CHECK(mw.mean == 1 && fabs(mw.n_eff - 1.6) < 1e-15, "weights 3:1 on 0, 4: mean 1, n_eff 1.6");
        stats_vw b[3] = {{1, 2}, {5, 1}, {NAN, 4}};
        double c[3] = {1, 1, 5};
        stats_wmoments(b, 3, &mw);
        stats_moments(c, 3, &mu);
        CHECK(mw.n == 2 && fabs(mw.mean - mu.mean) < 1e-15,
              "weight 2 = the value twice for the mean (%g); NaN left out", mw.mean);
        double yw[7] = {1, 3, 10, 20, 60, 5, 99}, ww[7] = {1, 3, 1, 1, 1, 1, 1};
        CHECK(stats_binned(x, yw, ww, mask, 7, ed, 9, 2, bm, &e) == ERR_OK &&
                  bm[0].mean == 2.5 && fabs(bm[0].n_eff - 1.6) < 1e-15,
              "weighted bins: bin 0 mean (1 + 9) / 4 = 2.5 (got %g), n_eff 1.6", bm[0].mean);
    }

    /* Merging: duplicates (one conflicting), gaps. */
    record_t rows[6] = {row(3, 1, 10, 1, 1), row(1, 1, 10, 1, 1), row(2, 1, 10, 1, 1),
                        row(1, 1, 10, 1, 1), row(7, 1, 10, 1, 1), row(3, 1, 10, 2, 2)};
    record_t copy[6];
    memcpy(copy, rows, sizeof rows);
    size_t nout;
    stats_merge_report rep;
    CHECK(stats_merge(copy, 6, 0, &nout, &rep, &e) == ERR_OK, "merge call");
    CHECK(nout == 4 && copy[0].index == 1 && copy[1].index == 2 && copy[2].index == 3 &&
              copy[3].index == 7,
          "merged rows sorted by index, one per index");
    CHECK(copy[2].displaced_pile == 1, "the first row of a duplicated index is kept");
    CHECK(rep.duplicates == 2 && rep.conflicts == 1 && rep.first_conflict == 3,
          "2 duplicates, 1 conflicting, at index 3 (got %zu, %zu, %lld)", rep.duplicates,
          rep.conflicts, rep.first_conflict);
    CHECK(rep.missing == 3 && rep.nmiss_list == 1 && rep.miss_lo[0] == 4 && rep.miss_hi[0] == 6,
          "gap 4-6 between smallest and largest index (got %zu)", rep.missing);
    /* A rerun of one collision differs in cpu_s alone: not a conflict
     * (dustrim-stats refuses conflicts unless --allow-mixed). */
    record_t twice[2] = {row(4, 1, 10, 1, 1), row(4, 1, 10, 1, 1)};
    twice[1].cpu_s = twice[0].cpu_s + 1.5;
    CHECK(stats_merge(twice, 2, 0, &nout, &rep, &e) == ERR_OK && rep.duplicates == 1 &&
              rep.conflicts == 0 && rep.first_conflict == -1,
          "duplicates differing only in cpu_s are no conflict");
    memcpy(copy, rows, sizeof rows);
    CHECK(stats_merge(copy, 6, 10, &nout, &rep, &e) == ERR_OK && rep.missing == 6 &&
              rep.nmiss_list == 3 && rep.miss_lo[0] == 0 && rep.miss_hi[2] == 9,
          "with expected = 10: missing 0, 4-6, 8-9 (got %zu)", rep.missing);
    memcpy(copy, rows, sizeof rows);
    CHECK(stats_merge(copy, 6, 5, &nout, &rep, &e) == ERR_OK && rep.out_of_range == 1 &&
              rep.missing == 2,
          "with expected = 5: index 7 out of range, 0 and 4 missing (got %zu, %zu)", rep.out_of_range,
          rep.missing);

    /* Summary on a constructed campaign: per decade bin k (centre
     * 10^(-15.5 + k)) two rows with displaced/lost fractions; displaced
     * below lost up to bin 5 (difference -0.1), above from bin 6 (+0.3). */
    p.ke_bins = 9;
    p.min_count = 1;
    record_t camp[20];
    size_t nc = 0;
    for (int k = 0; k < 9; k++)
        for (int j = 0; j < 2; j++) {
            double ke = pow(10, -15.5 + k + (j ? 0.1 : -0.1));
            long d = k <= 5 ? 10 : 40, l = k <= 5 ? 20 : 10;
            camp[nc] = row((int64_t)nc, ke, 100, d, l);
            if (k >= 8) camp[nc].thickness1 = 5e-6;     /* 90 % height loss above 1e-8 J */
            if (k == 5 && j == 0) camp[nc].porosity1 = 0.95; /* one porosity increase */
            nc++;
        }
    camp[nc] = row((int64_t)nc, 1e-9, 100, 90, 0);
    camp[nc].status = 4;   /* excluded: would flip bin 6 */
    nc++;
    stats_summary s;
    CHECK(stats_summarise(&p, camp, nc, &s, &e) == ERR_OK, "summary call");
    CHECK(s.collisions == 19 && s.used == 18 && s.excluded == 1, "status != 0 excluded and counted");
    CHECK(s.stops[STATS_STOP_OVERLAP] == 1 && s.stops[STATS_STOP_NAN] == 0 &&
              s.stops[STATS_STOP_DT] == 0 && s.stops[STATS_STOP_ENERGY] == 0 &&
              s.stops[STATS_STOP_OTHER] == 0 && s.stop_ke_max == 1e-9,
          "the stop is counted by kind (overlap) with its KE (%g J)", s.stop_ke_max);
    {
        /* every kind, and an unknown status as 'other' */
        record_t k6[6];
        int64_t codes[6] = {3, 4, 5, 6, 6, 9};
        for (int i = 0; i < 6; i++) {
            k6[i] = row(i, 1e-12 * (i + 1), 100, 0, 0);
            k6[i].status = codes[i];
        }
        stats_summary sk;
        stats_summarise(&p, k6, 6, &sk, &e);
        CHECK(sk.excluded == 6 && sk.used == 0 && sk.stops[STATS_STOP_NAN] == 1 &&
                  sk.stops[STATS_STOP_OVERLAP] == 1 && sk.stops[STATS_STOP_DT] == 1 &&
                  sk.stops[STATS_STOP_ENERGY] == 2 && sk.stops[STATS_STOP_OTHER] == 1 &&
                  fabs(sk.stop_ke_max - 6e-12) < 1e-24,
              "stops by kind: nan 1, overlap 1, dt 1, energy 2, other 1 (KE max %g J)",
              sk.stop_ke_max);
    }
    CHECK_CLOSE(s.ke_cross, pow(10, -10.5 + 0.25), 1e-9, 0,
                "KE where displaced overtake lost: log-linear between bins 5 and 6");
    /* KE > 1e-11 J: bins 4.5.. -> rows with ke > 1e-11: k = 5 (both), 6, 7, 8. */
    CHECK(s.high_count == 8, "rows above 1e-11 J: 8 (got %zu)", s.high_count);
    CHECK_CLOSE(s.high_porosity_up, 1.0 / 8, 1e-15, 0, "share raising porosity 1/8");
    CHECK_CLOSE(s.high_height_up, 0, 0, 0, "share raising height 0");
    CHECK(s.crush_count == 2, "rows above 2e-8 J: 2 (got %zu)", s.crush_count);
    CHECK_CLOSE(s.crush_height_loss, 90, 1e-12, 0, "mean height loss above 2e-8 J: 90 %%");
    CHECK_CLOSE(s.lost_over_kept, 2, 1e-15, 0, "lost / kept radius 2");
    CHECK_CLOSE(stats_thickness_change_pct(&camp[0]), -20, 1e-12, 0, "thickness change (%)");

    /* Tables and the text outputs. */
    char dir[] = "/tmp/dustrim-test-stats-XXXXXX";
    CHECK(mkdtemp(dir) != NULL, "temporary folder");
    char tdir[256], path[300];
    snprintf(tdir, sizeof tdir, "%s/tables", dir);
    CHECK(stats_write_tables(&p, camp, nc, tdir, "test label", &e) == ERR_OK, "write tables (%s)",
          e.msg);
    double vals[64];
    snprintf(path, sizeof path, "%s/affected.dat", tdir);
    int nv = table_line(path, 5, vals, 64);
    CHECK(nv == 31, "affected.dat: 3 + 4 x 6 columns + 4 effective sizes (got %d)", nv);
    CHECK(nv == 31 && vals[30] == 2 && vals[3] == 2 && fabs(vals[4] - 0.1) < 1e-12 && fabs(vals[10] - 0.2) < 1e-12,
          "affected.dat bin 5: n 2, displaced 0.1, lost 0.2");
    nv = table_line(path, 6, vals, 64);
    CHECK(nv == 31 && vals[3] == 2 && fabs(vals[4] - 0.4) < 1e-12,
          "affected.dat bin 6: the failed row is excluded (n 2, displaced 0.4)");
    snprintf(path, sizeof path, "%s/rim-points.dat", tdir);
    nv = table_line(path, 17, vals, 64);
    CHECK(nv == 12 && table_line(path, 18, vals, 64) == -1, "rim-points.dat: 18 used rows");
    const char *names[] = {"range", "monomer-aggregate", "range-normalised", "rim-change",
                           "lost-kept-size", "map-ke-porosity", "map-ke-thickness",
                           "incidence-angle"};
    int all = 1;
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        snprintf(path, sizeof path, "%s/%s.dat", tdir, names[k]);
        if (access(path, R_OK) != 0) all = 0;
        char tmp[320];
        snprintf(tmp, sizeof tmp, "%s.tmp", path);
        if (access(tmp, F_OK) == 0) all = 0;
    }
    CHECK(all, "every table written, no .tmp left");
    snprintf(path, sizeof path, "%s/macros.tex", dir);
    CHECK(stats_write_macros(&p, &s, 0, NULL, NULL, path, &e) == ERR_OK, "write macros");
    {
        FILE *f = fopen(path, "r");
        char buf[4096] = {0};
        size_t got = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
        if (f) fclose(f);
        CHECK(got > 0 && strstr(buf, "\\newcommand{\\NCollisions}{18}") &&
                  strstr(buf, "\\newcommand{\\PctHighKEPorosityUp}{12}") &&
                  strstr(buf, "\\newcommand{\\PctCrushHeightLoss}{90}") &&
                  strstr(buf, "\\newcommand{\\KEDisplacedOverLost}{\\ensuremath{5.6\\times10^{-11}}}"),
              "macros hold the summary numbers");
    }

    /* outcomes.h5 round trip. */
    snprintf(path, sizeof path, "%s/outcomes.h5", dir);
    h5io_prov prov = {"test_stats", "0123456789abcdef", NULL, 0, NULL};
    h5io_file f;
    int st = h5io_create(&f, path, STATS_OUTCOMES_SCHEMA, STATS_OUTCOMES_VERSION, &prov, &e);
    if (st == ERR_OK) st = record_write(&f, camp, nc, &e);
    if (st == ERR_OK) st = h5io_commit(&f, &e);
    CHECK(st == ERR_OK, "write outcomes.h5 (%s)", e.msg);
    record_t *back = NULL;
    size_t nb = 0;
    CHECK(stats_read_outcomes(path, &back, &nb, &e) == ERR_OK && nb == nc, "read outcomes.h5 (%s)", e.msg);
    int same = back != NULL;
    for (size_t i = 0; same && i < nc; i++)
        for (size_t c = 0; c < record_ncolumns; c++) {
            double a = record_get(&camp[i], &record_columns[c]);
            double b = record_get(&back[i], &record_columns[c]);
            if (!(a == b || (isnan(a) && isnan(b)))) same = 0;
        }
    CHECK(same, "outcomes.h5 round trip: every column of every row");
    free(back);
    err_clear(&e);
    char shard[300];
    snprintf(shard, sizeof shard, "%s/shard-0.h5", dir);
    st = h5io_create(&f, shard, STATS_SHARD_SCHEMA, STATS_SHARD_VERSION, &prov, &e);
    if (st == ERR_OK) st = record_write(&f, camp, 2, &e);
    if (st == ERR_OK) st = h5io_commit(&f, &e);
    CHECK(stats_read_outcomes(shard, &back, &nb, &e) == ERR_INPUT &&
              strstr(e.msg, "expected 'dustrim-outcomes'"),
          "a shard is refused as outcomes.h5 (%s)", e.msg);

    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    CHECK(system(cmd) == 0, "clean up");
    CHECK_DONE();
}
