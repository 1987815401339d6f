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
    /* the alternative readings equal the default unless a case sets them */
    r.lost_pile_isolated = r.lost_pile;
    r.displaced_pile_radial = r.displaced_pile;
    r.thickness1_pile = r.thickness1;
    r.porosity1_pile = r.porosity1;
    return r;
}

static const claims_row *find_n(const claims_row *r, size_t n, const char *id)
{
    for (size_t c = 0; c < n; c++)
        if (strcmp(r[c].id, id) == 0) return &r[c];
    return NULL;
}

static const claims_row *find(const claims_row *r, const char *id)
{
    for (size_t c = 0; c < claims_ndefs; c++)
        if (strcmp(r[c].def->id, id) == 0) return &r[c];
    return NULL;
}

/* The reason of a row (claims_diagnose): reasons[] named per row of a
 * hand-built table of verdicts, in the order of precedence. */
static void test_diagnose(const stats_params *p)
{
    const claims_def *d = &claims_defs[9];          /* HeightUp (its PileOnly row is 21) */
    claims_row r[3];
    memset(r, 0, sizeof r);
    for (int k = 0; k < 3; k++) {
        r[k].def = d;
        r[k].reading = &claims_readings[k ? 3 : 0];  /* default, PileOnly, PileOnly */
        r[k].n = 100;
        r[k].ours = 0.4;
        r[k].lo = 0.3;
        r[k].hi = 0.5;
        r[k].verdict = "disagrees";
        r[k].law = "uniform";
        r[k].law_verdict = "disagrees";
        r[k].t_sim = 5e-6;
        r[k].t_paper = p->claims_paper_t_end;
    }
    /* a disagreeing row whose every check fails: stands */
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "stands") && r[0].agrees_under == NULL,
          "disagrees, no reading or law or time explains it: stands (%s)", r[0].reason);
    /* the simulated time shorter than the paper's: duration */
    r[0].t_sim = 2e-7;
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "duration"), "impacts followed for 0.2 us of 5: duration (%s)",
          r[0].reason);
    /* agrees under the other law: population, before duration */
    r[0].law_verdict = "agrees";
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "population"), "agrees under uniform speeds: population (%s)",
          r[0].reason);
    /* agrees counting only rises beyond the resolution: resolution, after
     * population and before duration */
    r[0].law_verdict = "disagrees";
    r[0].res_verdict = "agrees";
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "resolution"), "agrees without sub-grain rises: resolution (%s)",
          r[0].reason);
    r[0].law_verdict = "agrees";
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "population"), "and under uniform speeds: population first (%s)",
          r[0].reason);
    r[0].res_verdict = NULL;
    /* another reading of the claim agrees: reading, before population */
    r[1].verdict = "agrees";
    claims_diagnose(p, r, 2);
    CHECK(!strcmp(r[0].reason, "reading") && r[0].agrees_under &&
              !strcmp(r[0].agrees_under, "PileOnly") && !strcmp(r[1].reason, "agrees"),
          "the PileOnly reading agrees: reading, agrees_under PileOnly (%s, %s)", r[0].reason,
          r[0].agrees_under ? r[0].agrees_under : "-");
    /* an untestable reading does not explain a disagreement */
    r[1].verdict = "untestable";
    r[0].law_verdict = "untestable";
    claims_diagnose(p, r, 2);
    CHECK(!strcmp(r[0].reason, "duration"),
          "an untestable reading or law explains nothing: duration (%s)", r[0].reason);
    /* the other reading agrees only without sub-grain rises: reading_resolution */
    r[1].res_verdict = "agrees";
    claims_diagnose(p, r, 2);
    CHECK(!strcmp(r[0].reason, "reading_resolution"),
          "the PileOnly reading agrees without sub-grain rises: reading_resolution (%s)",
          r[0].reason);
    r[1].res_verdict = NULL;
    /* untestable rows: few, straddles, undefined */
    r[0].verdict = "untestable";
    r[0].n = (size_t)p->claims_min_n - 1;
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "few"), "n below min_n: few (%s)", r[0].reason);
    r[0].n = 100;
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "straddles"), "an interval round the bound: straddles (%s)",
          r[0].reason);
    r[0].lo = NAN;
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "undefined"), "no interval: undefined (%s)", r[0].reason);
    r[0].verdict = "agrees";
    claims_diagnose(p, r, 1);
    CHECK(!strcmp(r[0].reason, "agrees"), "an agreeing row: agrees (%s)", r[0].reason);
    int known = 1;
    const char *codes[] = {"agrees", "few", "undefined", "straddles", "reading", "population",
                           "resolution", "reading_resolution", "duration", "size", "proxy",
                           "library", "domain",
                           "stands"};
    for (size_t k = 0; k < sizeof codes / sizeof codes[0]; k++)
        known &= claims_reason_find(codes[k]) != NULL;
    CHECK(known && claims_nreasons == sizeof codes / sizeof codes[0] &&
              claims_reason_find("bogus") == NULL,
          "claims_reasons holds every code once, and only those");
}

/* The same reasons from outcome tables through claims_evaluate: HeightUp
 * (the share of impacts above 1e-11 J that raise the height; paper 3 %). */
static void test_reasons_evaluate(const stats_params *p0)
{
    err_t e = {0};
    stats_params p = *p0;
    enum { M = 200 };
    record_t *rows = calloc(M, sizeof *rows);
    claims_row r[CLAIMS_MAX];
    /* half the impacts raise the height under every reading; towards
     * uniform speeds those carry a thousandth of the weight of the others,
     * so that the uniform law's share is 0.1 %: population */
    for (int i = 0; i < M; i++) {
        rows[i] = mk(i, 3e-9, i % 2 ? 3 : -3, 0, 2, 1);
        rows[i].w_uniform = i % 2 ? 1e-3 : 1;
        rows[i].t_stop = 5e-6;
    }
    const claims_row *c = NULL;
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    c = find(r, "HeightUp");
    CHECK(c && !strcmp(c->verdict, "disagrees") && c->law && !strcmp(c->law, "uniform") &&
              !strcmp(c->law_verdict, "agrees") && c->law_ours < 0.01 &&
              !strcmp(c->reason, "population"),
          "half raise the height, 0.1 %% towards uniform speeds: population (%s; uniform %g %s)",
          c ? c->reason : "?", c ? c->law_ours : NAN, c ? c->law_verdict : "?");
    CHECK(c && fabs(c->t_sim - 5e-6) < 1e-18, "t_sim is the longest impact (%g s)",
          c ? c->t_sim : NAN);
    /* the same weights for both laws: the law explains nothing; 5 us: stands */
    for (int i = 0; i < M; i++) rows[i].w_uniform = 1;
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    c = find(r, "HeightUp");
    CHECK(c && !strcmp(c->reason, "stands") && !strcmp(c->law_verdict, "disagrees"),
          "the same share under both laws, 5 us: stands (%s)", c ? c->reason : "?");
    /* the rises are 0.5 %, below the 1 % resolution, except 6 of 3 %:
     * resolution (3 %) */
    for (int i = 0; i < M; i++)
        if (i % 2) rows[i].thickness1 = rows[i].thickness0 * (i < 12 ? 1.03 : 1.005);
    for (int i = 0; i < M; i++) rows[i].thickness1_pile = rows[i].thickness1;
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    c = find(r, "HeightUp");
    CHECK(c && !strcmp(c->verdict, "disagrees") && fabs(c->res_ours - 0.03) < 1e-12 &&
              !strcmp(c->res_verdict, "agrees") && !strcmp(c->reason, "resolution"),
          "94 of 100 rises are 0.5 %%: 3 %% beyond 1 %%: resolution (%s, %g)",
          c ? c->reason : "?", c ? c->res_ours : NAN);
    c = find(r, "LittleChange");
    CHECK(c && c->res_verdict == NULL && isnan(c->res_ours),
          "a claim without a resolution check has none");
    for (int i = 0; i < M; i++) rows[i] = (record_t){0};
    for (int i = 0; i < M; i++) {
        rows[i] = mk(i, 3e-9, i % 2 ? 3 : -3, 0, 2, 1);
        rows[i].t_stop = 5e-6;
    }
    /* followed for 0.2 us only: duration */
    for (int i = 0; i < M; i++) rows[i].t_stop = i % 3 ? 1e-7 : 2e-7;
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    c = find(r, "HeightUp");
    CHECK(c && !strcmp(c->reason, "duration") && fabs(c->t_sim - 2e-7) < 1e-20,
          "impacts of 0.2 us at most: duration (%s, t_sim %g)", c ? c->reason : "?",
          c ? c->t_sim : NAN);
    /* without the projectile's grains 6 of 200 raise the height: reading */
    for (int i = 0; i < M; i++)
        rows[i].thickness1_pile = rows[i].thickness0 * (i < 6 ? 1.01 : 0.97);
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    c = find(r, "HeightUp");
    CHECK(c && !strcmp(c->reason, "reading") && !strcmp(c->agrees_under, "PileOnly"),
          "the PileOnly reading agrees: reading (%s)", c ? c->reason : "?");
    /* population.law = design: no other law to weigh by */
    snprintf(p.population, sizeof p.population, "design");
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    c = find(r, "HeightUp");
    CHECK(c && c->law == NULL && c->law_verdict == NULL && isnan(c->law_ours),
          "population.law = design: no other law evaluated");
    /* the macros: a paragraph for each disagreeing default row only */
    snprintf(p.population, sizeof p.population, "log");
    for (int i = 0; i < M; i++) rows[i].thickness1_pile = rows[i].thickness1;
    CHECK(claims_evaluate(&p, rows, M, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    claims_write_macros(r, claims_nrows(), f);
    fclose(f);
    const char *why = buf ? strstr(buf, "\\newcommand{\\ClaimsWhy}{") : NULL;
    size_t paras = 0, disagree = 0;
    for (const char *q = why; q && (q = strstr(q, "\\paragraph{")); q++) paras++;
    for (size_t k = 0; k < claims_ndefs; k++) disagree += r[k].verdict[0] == 'd';
    CHECK(why && paras == disagree && disagree >= 1,
          "\\ClaimsWhy: %zu paragraphs for %zu disagreeing claims", paras, disagree);
    CHECK(why && strstr(why, "\\ClaimHeightUpLawOurs") && strstr(why, "\\ClaimsTSimUs") &&
              strstr(buf, "\\newcommand{\\ClaimHeightUpReason}{duration}") &&
              strstr(buf, "\\newcommand{\\ClaimsTSimUs}{0.2}"),
          "the HeightUp paragraph cites the uniform law's value and the simulated time, as "
          "macros; \\ClaimHeightUpReason is duration");
    free(buf);
    free(rows);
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
    /* 195 impacts at 3e-9 J where half raise the height: HeightUp disagrees.
     * Without the projectile's grains only 6 of the 200 above 1e-11 J do:
     * HeightUpPileOnly agrees (3 %). */
    for (int i = 0; i < 195; i++, n++) {
        rows[n] = mk((int64_t)n, 3e-9, i % 2 ? 3 : -3, i % 3 ? -0.02 : 0.02, 2, 1);
        rows[n].thickness1_pile = rows[n].thickness0 * (i < 6 ? 1.01 : 0.97);
    }
    /* 5 above 2e-8 J: fewer than min_n. */
    for (int i = 0; i < 5; i++, n++) rows[n] = mk((int64_t)n, 5e-8, -90, -0.1, 50, 1);
    /* Under the literal reading of lost no grain is lost below 1e-10 J. */
    for (size_t i = 0; i < n; i++)
        if (rows[i].ke < 1e-10) rows[i].lost_pile_isolated = 0;
    claims_row r[CLAIMS_MAX], r2[CLAIMS_MAX];
    const size_t nr = claims_nrows();
    CHECK(nr == 23 && nr <= CLAIMS_MAX,
          "11 claims under the default reading and 12 (claim, other reading) rows: %zu", nr);
    CHECK(claims_evaluate(&p, rows, n, r, &e) == ERR_OK, "evaluate (%s)", e.msg);
    {
        int order = 1;
        for (size_t k = 0; k < claims_ndefs; k++)
            order &= r[k].def == &claims_defs[k] && r[k].reading == &claims_readings[0] &&
                     !strcmp(r[k].id, claims_defs[k].id);
        for (size_t k = claims_ndefs; k < nr; k++)
            order &= r[k].reading != &claims_readings[0] &&
                     (r[k].reading->concerns & r[k].def->uses) != 0;
        CHECK(order, "the default rows first, in claims_defs order; then only readings that "
                     "concern their claim");
    }
    /* The readings: HeightUp depends on whether the projectile's grains are
     * part of the rim after; AggregatesMore on whether detached clusters are
     * lost. */
    const claims_row *c = find_n(r, nr, "HeightUpPileOnly");
    CHECK(c && c->n == 200 && fabs(c->ours - 0.03) < 1e-12 && !strcmp(c->verdict, "agrees"),
          "HeightUpPileOnly: 6 of 200 raise the height: agrees (%s, %g)", c ? c->verdict : "?",
          c ? c->ours : NAN);
    c = find_n(r, nr, "AggregatesMoreLostIsolated");
    CHECK(c && c->ours == 0 && strcmp(c->verdict, "agrees") != 0,
          "AggregatesMoreLostIsolated: no lone grain lost below 1e-10 J: 0, not agrees (%s)",
          c ? c->verdict : "?");
    CHECK(find_n(r, nr, "LostLargerPileOnly") == NULL && find_n(r, nr, "HeightUpCounts") == NULL,
          "no row for a reading that does not concern the claim");
    /* The default rows read only the default columns. */
    {
        record_t *alt = malloc(n * sizeof *alt);
        memcpy(alt, rows, n * sizeof *alt);
        for (size_t i = 0; i < n; i++) {
            alt[i].lost_pile_isolated = 7;
            alt[i].displaced_pile_cluster = 3;
            alt[i].displaced_pile_radial = 0;
            alt[i].thickness1_pile = 2 * alt[i].thickness0;
            alt[i].porosity1_pile = 0.5;
        }
        CHECK(claims_evaluate(&p, alt, n, r2, &e) == ERR_OK, "evaluate with other alt columns");
        int same = 1, moved = 0;
        for (size_t k = 0; k < nr; k++) {
            int eq = (r[k].ours == r2[k].ours || (isnan(r[k].ours) && isnan(r2[k].ours))) &&
                     (r[k].lo == r2[k].lo || (isnan(r[k].lo) && isnan(r2[k].lo)));
            if (k < claims_ndefs) same &= eq;
            else moved += !eq;
        }
        CHECK(same && moved >= 7, "changing the alternative columns moves %d alternative rows (the seven rim rows at least) "
                                  "and no default row", moved);
        free(alt);
    }

    c = find(r, "LittleChange");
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

    /* The crossover in fractions and in counts: at 1e-9 J a small pile
     * (100 grains) has 50 displaced and none lost, a large one (10000) none
     * displaced and 1000 lost; at 1e-14 J one grain is lost and none
     * displaced.  Mean fractions: 0.25 displaced > 0.05 lost at 1e-9 J, a
     * crossover between the two bins; mean counts: 25 < 500, none.  Under
     * the radial reading nothing is displaced: no crossover either. */
    {
        record_t x[16];
        size_t m = 0;
        for (int i = 0; i < 8; i++, m++) {
            x[m] = mk((int64_t)m, 1e-14, 0, 0, 1, 0);
            x[m].displaced_pile = x[m].displaced_pile_radial = 0;
        }
        for (int i = 0; i < 8; i++, m++) {
            int small = i % 2 == 0;
            x[m] = mk((int64_t)m, 1e-9, 0, 0, small ? 0 : 1000, 0);
            x[m].pile_count = small ? 100 : 10000;
            x[m].displaced_pile = small ? 50 : 0;
            x[m].displaced_pile_radial = 0;
        }
        claims_row xr[CLAIMS_MAX];
        CHECK(claims_evaluate(&p, x, m, xr, &e) == ERR_OK, "evaluate the crossover table");
        const claims_row *f_ = find_n(xr, nr, "Crossover"), *c_ = find_n(xr, nr, "CrossoverCounts");
        const claims_row *r_ = find_n(xr, nr, "CrossoverRadial");
        CHECK(f_ && c_ && r_ && f_->ours > 1e-14 && f_->ours < 1e-9 && isnan(c_->ours) &&
                  isnan(r_->ours),
              "crossover: fractions %g J (between the bins), counts and radial none (%g, %g)",
              f_ ? f_->ours : NAN, c_ ? c_->ours : NAN, r_ ? r_->ours : NAN);
    }

    /* Shares take the Wilson interval on n_eff: no impact of 100 above
     * 1e-11 J raises the height, which still holds the paper's 3 % (the
     * bootstrap would give [0, 0] and "disagrees"); 12 of 12 above 1e-8 J
     * lose grains: above one half. */
    {
        record_t x[112];
        size_t m = 0;
        for (int i = 0; i < 100; i++, m++) x[m] = mk((int64_t)m, 1e-10, -2, -0.01, 1, 1);
        for (int i = 0; i < 12; i++, m++) x[m] = mk((int64_t)m, 5e-8, -90, -0.1, 50, 1);
        claims_row xr[CLAIMS_MAX];
        CHECK(claims_evaluate(&p, x, m, xr, &e) == ERR_OK, "evaluate the share table");
        const claims_row *h = find(xr, "HeightUp"), *dz = find(xr, "Disruption");
        double lo, hi;
        claims_wilson(0, 112, &lo, &hi);
        CHECK(h && h->ours == 0 && h->lo == 0 && fabs(h->hi - hi) < 1e-15 && hi > 0.03 &&
                  hi < 0.04 && !strcmp(h->verdict, "agrees"),
              "0 of 112 raise the height: Wilson [0, %.4f] holds 3 %%: agrees (%s)", hi,
              h ? h->verdict : "?");
        claims_wilson(1, 12, &lo, &hi);
        CHECK(dz && dz->ours == 1 && fabs(dz->lo - lo) < 1e-15 && lo > 0.7 && lo < 0.8 &&
                  !strcmp(dz->verdict, "agrees"),
              "12 of 12 above 1e-8 J lose grains: Wilson [%.3f, 1] above 0.5: agrees", lo);
        claims_wilson(0.5, 100, &lo, &hi);
        CHECK(fabs(lo - 0.4038) < 1e-4 && fabs(hi - 0.5962) < 1e-4,
              "Wilson of 50 in 100: [%.4f, %.4f] (by hand 0.4038, 0.5962)", lo, hi);
    }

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
    CHECK(claims_write_table(r, nr, "test", path, &e) == ERR_OK, "claims.dat with the readings");
    f = fopen(path, "r");
    data = 0;
    has = 0;
    while (f && fgets(line, sizeof line, f)) {
        if (line[0] == '#') continue;
        data++;
        /* columns 13 (reading), 14 (reason), 15 (the other law), 21 (agrees under) */
        char *tok[32] = {0}, *save = NULL;
        int nt = 0;
        for (char *t = strtok_r(line, " \n", &save); t && nt < 32; t = strtok_r(NULL, " \n", &save))
            tok[nt++] = t;
        if (nt != 27) continue;
        has += !strcmp(tok[0], "HeightUpPileOnly") && !strcmp(tok[10], "agrees") &&
               !strcmp(tok[12], "PileOnly") && !strcmp(tok[13], "agrees");
        has += !strcmp(tok[0], "HeightUp") && !strcmp(tok[12], "default") &&
               !strcmp(tok[13], "reading") && !strcmp(tok[14], "uniform") &&
               !strcmp(tok[20], "PileOnly");
    }
    if (f) fclose(f);
    CHECK(data == nr && has == 2, "claims.dat: %zu rows of 27 columns, the reading in column 13, "
                                  "the reason in 14, the other law in 15, the agreeing reading "
                                  "in 21", data);
    {
        /* Extra columns (the sensitivity stage's) follow the 27 as 28, 29. */
        const char *xname[] = {"va", "vb"}, *xdoc[] = {"doc a", "doc b"};
        const char **cell = calloc(2 * nr + 1, sizeof *cell);
        for (size_t k = 0; cell && k < 2 * nr; k++) cell[k] = k % 2 ? "right" : "left";
        claims_cols x = {2, xname, xdoc, cell, NULL};
        CHECK(cell && claims_write_table_cols(r, nr, "test", path, &x, &e) == ERR_OK,
              "claims.dat with two extra columns");
        f = fopen(path, "r");
        size_t rows29 = 0, other = 0;
        int head = 0;
        while (f && fgets(line, sizeof line, f)) {
            head += !strcmp(line, "# 28 va: doc a\n") || !strcmp(line, "# 29 vb: doc b\n");
            if (line[0] == '#') continue;
            char *tok[40] = {0}, *save = NULL;
            int nt = 0;
            for (char *t = strtok_r(line, " \n", &save); t && nt < 40; t = strtok_r(NULL, " \n", &save))
                tok[nt++] = t;
            if (nt == 29 && !strcmp(tok[27], "left") && !strcmp(tok[28], "right") &&
                strchr("-adu", tok[26][0]))
                rows29++;
            else
                other++;
        }
        if (f) fclose(f);
        CHECK(head == 2 && rows29 == nr && other == 0,
              "extra columns: headed 28 and 29, every row 29 words with the 27th a verdict "
              "(%zu of %zu rows, %d head lines)", rows29, nr, head);
        free(cell);
    }
    f = fopen(path, "w");
    claims_write_macros(r, nr, f);
    fclose(f);
    f = fopen(path, "r");
    char buf[16384] = {0};
    size_t got = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f) fclose(f);
    CHECK(got > 0 && strstr(buf, "\\newcommand{\\ClaimHeightUpVerdict}{disagrees}") &&
              strstr(buf, "\\newcommand{\\ClaimCrushHeightN}{5}") &&
              strstr(buf, "80 \\% of the rim height") && strstr(buf, "\\ClaimsTableRows"),
          "macros: verdicts, counts, the table body with %% escaped");
    CHECK(strstr(buf, "\\newcommand{\\ClaimHeightUpPileOnlyVerdict}{agrees}") &&
              strstr(buf, "rim without projectile: agrees}") &&
              strstr(buf, "\\newcommand{\\ClaimsAgree}{"),
          "macros: the readings' rows and their verdicts in the table body");
    {
        /* HeightUp and AggregatesMore change verdict with the reading; the
         * table body has one line per claim. */
        const char *m = strstr(buf, "\\ClaimsReadingDependent}{");
        CHECK(m && atoi(m + strlen("\\ClaimsReadingDependent}{")) >= 2,
              "\\ClaimsReadingDependent counts the claims whose verdict depends on the reading");
        const char *t = strstr(buf, "\\ClaimsTableRows");
        size_t lines = 0;
        for (const char *q = t; q && *q; q++) lines += q[0] == '\\' && q[1] == '\\' && q[2] == '\n';
        CHECK(lines == claims_ndefs, "the table body: %zu lines, one per claim", lines);
    }
    remove(path);
    free(rows);
    test_diagnose(&p);
    test_reasons_evaluate(&p);
    CHECK_DONE();
}
