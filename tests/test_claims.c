/* test_claims: the paper's claims computed from an outcome table with known
 * answers: verdicts agree, disagree and untestable where the rows are made
 * to, intervals cover the true values, the bootstrap is reproducible, and
 * the weights behave as weights. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "claims.h"

/* A record at KE ke with thickness change dh (%) and porosity change dp. */
static record_t mk(int64_t i, double ke, double dh, double dp, int64_t lost, int agg)
{
    record_t r;
    memset(&r, 0, sizeof r);
    r.index = i;
    r.ke = ke;
    r.pile_count = 1000;
    r.lost_pile = lost;
    r.displaced_pile = lost + 5;
    r.thickness0 = 5e-5;
    r.thickness1 = 5e-5 * (1 + dh / 100);
    r.porosity0 = 0.85;
    r.porosity1 = 0.85 + dp;
    r.mean_r_kept = 1e-6;
    r.mean_r_lost = lost ? 1.3e-6 : NAN;
    r.proj_kind = agg;
    r.angle = (double)(i % 30) * M_PI / 180;
    r.stratum = -1;
    r.w_log = r.w_uniform = 1;
    return r;
}

static const claims_row *find(const claims_row *r, const char *id)
{
    for (size_t c = 0; c < claims_ndefs; c++)
        if (strcmp(r[c].def->id, id) == 0) return &r[c];
    return NULL;
}

int main(void)
{
    err_t e = {0};
    stats_params p;
    CHECK(conf_defaults(&stats_schema, &p, &e) == ERR_OK, "stats defaults (%s)", e.msg);
    CHECK(claims_ndefs <= CLAIMS_MAX, "%zu claims fit CLAIMS_MAX", claims_ndefs);

    enum { N = 600 };
    record_t *rows = calloc(N, sizeof *rows);
    size_t n = 0;
    /* 200 gentle impacts below 1e-12 J: |dh| 0.2 %. */
    for (int i = 0; i < 200; i++, n++) rows[n] = mk((int64_t)n, 1e-14, i % 2 ? 0.2 : -0.2, 0, 0, i % 2);
    /* 200 compacting impacts 1e-12 .. 1e-10 J: dh -5 %, dp -0.01; aggregates lose more. */
    for (int i = 0; i < 200; i++, n++)
        rows[n] = mk((int64_t)n, 1e-12 * (2 + 3 * (i % 3)), -5 + (i % 5), -0.01, i % 2 ? 4 : 0,
                     i % 2);
    /* 195 impacts at 3e-9 J where half raise the height: HeightUp disagrees. */
    for (int i = 0; i < 195; i++, n++)
        rows[n] = mk((int64_t)n, 3e-9, i % 2 ? 3 : -3, i % 3 ? -0.02 : 0.02, 2, 1);
    /* 5 above 2e-8 J: fewer than min_n. */
    for (int i = 0; i < 5; i++, n++) rows[n] = mk((int64_t)n, 5e-8, -90, -0.1, 50, 1);
    claims_row r[CLAIMS_MAX], r2[CLAIMS_MAX];
    CHECK(claims_evaluate(&p, rows, n, r, &e) == ERR_OK, "evaluate (%s)", e.msg);

    const claims_row *c = find(r, "LittleChange");
    CHECK(c && c->n == 200 && fabs(c->ours - 0.2) < 1e-12 && !strcmp(c->verdict, "agrees"),
          "below 1e-12 J: n 200, mean |dh| 0.2 %% < 1 %%: agrees (%s)", c ? c->verdict : "?");
    c = find(r, "CompactHeight");
    CHECK(c && c->n == 200 && c->lo < -3 && c->hi < 0 && !strcmp(c->verdict, "agrees"),
          "compaction: mean dh %.3f [%.3f, %.3f] below 0: agrees", c->ours, c->lo, c->hi);
    CHECK(c && c->lo <= c->ours && c->ours <= c->hi, "the interval holds the estimate");
    c = find(r, "HeightUp");
    CHECK(c && c->n == 195 + 5 && fabs(c->ours - 97.0 / 200) < 1e-12 && c->lo > 0.4 &&
              c->hi < 0.6 && !strcmp(c->verdict, "disagrees"),
          "above 1e-11 J, 97 of 200 raise the height: %.3f [%.3f, %.3f] excludes 3 %%: disagrees",
          c->ours, c->lo, c->hi);
    c = find(r, "CrushHeight");
    CHECK(c && c->n == 5 && !strcmp(c->verdict, "untestable") && c->n_needed == 10,
          "above 2e-8 J: 5 collisions < min_n: untestable, needs 10 (%s, %g)", c->verdict,
          c->n_needed);
    c = find(r, "LostLarger");
    CHECK(c && fabs(c->ours - 1.3) < 1e-9 && !strcmp(c->verdict, "agrees"),
          "lost grains 1.3x the kept ones: agrees");
    c = find(r, "AggregatesMore");
    CHECK(c && fabs(c->ours - 2) < 1e-9 && !strcmp(c->verdict, "agrees"),
          "below 1e-10 J aggregates lose 2 more grains on average (0 and 4 against 0): agrees (%g)", c->ours);

    /* Reproducible; doubling every weight changes nothing. */
    CHECK(claims_evaluate(&p, rows, n, r2, &e) == ERR_OK && memcmp(r, r2, sizeof r) == 0,
          "the same table twice: the same rows bit for bit");
    for (size_t i = 0; i < n; i++) rows[i].w_log = 2;
    claims_evaluate(&p, rows, n, r2, &e);
    int same = 1;
    for (size_t k = 0; k < claims_ndefs; k++)
        same &= (isnan(r[k].ours) && isnan(r2[k].ours)) || fabs(r[k].ours - r2[k].ours) <= 1e-12 * fabs(r[k].ours);
    CHECK(same, "every weight doubled: the same estimates");
    /* A weight of 0 under population.law = log is refused, naming the row. */
    rows[7].w_log = 0;
    err_clear(&e);
    CHECK(claims_evaluate(&p, rows, n, r2, &e) == ERR_INPUT && strstr(e.msg, "collision 7"),
          "a zero weight is refused (%s)", e.msg);
    rows[7].w_log = 2;

    /* Outputs: the table's rows and the macros (escaped for LaTeX). */
    char path[] = "/tmp/dustrim-test-claims-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0 && claims_write_table(r, claims_ndefs, "test", path, &e) == ERR_OK,
          "claims.dat written");
    FILE *f = fopen(path, "r");
    char line[1024];
    size_t data = 0;
    int has = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        data++;
        has |= strncmp(line, "HeightUp ", 9) == 0 && strstr(line, " disagrees ");
    }
    if (f) fclose(f);
    CHECK(data == claims_ndefs && has, "claims.dat: %zu rows, HeightUp disagrees", data);
    f = fopen(path, "w");
    claims_write_macros(r, claims_ndefs, f);
    fclose(f);
    f = fopen(path, "r");
    char buf[16384] = {0};
    size_t got = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f) fclose(f);
    CHECK(got > 0 && strstr(buf, "\\newcommand{\\ClaimHeightUpVerdict}{disagrees}") &&
              strstr(buf, "\\newcommand{\\ClaimCrushHeightN}{5}") &&
              strstr(buf, "80 \\% of the rim height") && strstr(buf, "\\ClaimsTableRows"),
          "macros: verdicts, counts, the table body with %% escaped");
    remove(path);
    free(rows);
    CHECK_DONE();
}
