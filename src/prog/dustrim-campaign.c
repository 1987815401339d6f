/* dustrim-campaign: the collide stage.  Runs (or resumes) shard k of the
 * collision campaign: draws each collision's pile, projectile, speed, angle
 * and aim point (src/campaign/campaign.h), integrates it with the engine
 * (src/engine/collide.h), analyses the outcome (src/analysis/outcome.h) and writes one
 * record per collision to an HDF5 shard (schema dustrim-shard v1). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "cli.h"
#include "h5io.h"

static const char *PROG = "dustrim-campaign";

static void usage(void)
{
    printf("usage: %s --config collide.conf --campaign campaign.conf --piles piles.h5\n"
           "          --projectiles projectiles.h5 --shard K -o shard-K.h5\n"
           "          [--plan plan.txt] [--set key=value ...] [--stop-after N]\n"
           "       %s --config collide.conf --campaign campaign.conf --piles piles.h5\n"
           "          --projectiles projectiles.h5 --make-plan -o plan.txt [--model cost.conf]\n"
           "       %s --config collide.conf --campaign campaign.conf --print-make\n"
           "       %s --config collide.conf --campaign campaign.conf --piles piles.h5\n"
           "          --projectiles projectiles.h5 --print-args I\n"
           "       %s --config-doc | --help\n\n"
           "Runs shard K of the campaign: the collisions the plan (dustrim-cost --plan) gives\n"
           "it; without --plan (only with campaign.balance = interleave) collisions K,\n"
           "K + shards, K + 2 shards, ...\n"
           "--make-plan prices every collision with the cost model (campaign.cost_model,\n"
           "or --model) and splits the campaign into shards by campaign.balance.\n"
           "--print-make prints the make variables of the collide stage (NSHARDS, SHARD_IDS,\n"
           "COLLIDE_MATERIAL, COST_MODEL), so that make never reads a config itself.\n"
           "After every collision its record is appended to OUT.part; an interrupted shard\n"
           "resumes from there, and OUT is written only when the shard is complete.\n"
           "--set goes to campaign.conf when the key is one of its keys, else to the collide\n"
           "config or the material. --stop-after N stops (resumably) after N new collisions.\n"
           "--print-args I prints the dustrim-collide options that replay collision I bit for\n"
           "bit (reals as C99 hexadecimal floats, the angle in radians).\n"
           "Threads: OMP_NUM_THREADS (results do not depend on it).\n"
           "Exit status: 0 ok (or stopped on request), 1 runtime failure, 2 bad input.\n",
           PROG, PROG, PROG, PROG, PROG);
}

typedef struct {
    const char *config, *campaign, *piles, *projs, *out, *plan, *model;
    long shard, stop_after, print_args;
    int have_shard, have_print, print_make, make_plan;
    cli_sets camp_sets, coll_sets;
} opts;

/* Where one --set goes: campaign.conf when the key is one of its keys, else
 * the collide config or the material. */
typedef struct {
    const conf_schema *cs;
    opts *o;
} set_route;

static int route_set(void *target, const char *v, err_t *e)
{
    set_route *r = target;
    char key[256];
    snprintf(key, sizeof key, "%s", v);
    char *eq = strchr(key, '=');
    if (eq) *eq = '\0';
    return cli_add_set(conf_find(r->cs, key) ? &r->o->camp_sets : &r->o->coll_sets, v, e);
}

static int parse(int argc, char **argv, opts *o, int *done, err_t *e)
{
    memset(o, 0, sizeof *o);
    *done = 0;
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    set_route route = {&cs, o};
    int act = CLI_RUN;
    const cli_opt table[] = {
        {"--help", CLI_ACTION, &act, .min = CLI_HELP},
        {"--config-doc", CLI_ACTION, &act, .min = CLI_DOC},
        {"--config", CLI_STR, .target = &o->config},
        {"--campaign", CLI_STR, .target = &o->campaign},
        {"--piles", CLI_STR, .target = &o->piles},
        {"--projectiles", CLI_STR, .target = &o->projs},
        {"-o", CLI_STR, .target = &o->out},
        {"--shard", CLI_LONG, &o->shard, .min = 0, .max = 1L << 30, .seen = &o->have_shard},
        {"--stop-after", CLI_LONG, &o->stop_after, .min = 1, .max = 1L << 40},
        {"--print-args", CLI_LONG, &o->print_args, .min = 0, .max = 1L << 40, .seen = &o->have_print},
        {"--set", CLI_CALL, &route, .call = route_set},
        {"--plan", CLI_STR, .target = &o->plan},
        {"--print-make", CLI_FLAG, .target = &o->print_make},
        {"--make-plan", CLI_FLAG, .target = &o->make_plan},
        {"--model", CLI_STR, .target = &o->model},
        CLI_END,
    };
    ERR_TRY(cli_parse(table, argc, argv, NULL, e));
    if (act == CLI_HELP) usage();
    if (act == CLI_DOC) conf_doc_markdown(&cs, stdout);
    if (act != CLI_RUN) {
        *done = 1;
        return ERR_OK;
    }
    /* -o and --shard are not needed to print a collision's arguments */
    const char *miss = !o->campaign ? "--campaign" : o->print_make ? NULL : !o->piles ? "--piles"
                     : !o->projs ? "--projectiles"
                     : o->have_print ? NULL
                     : !o->out ? "-o" : o->make_plan ? NULL : !o->have_shard ? "--shard" : NULL;
    if (miss) return err_set(e, ERR_INPUT, "%s is required (see --help)", miss);
    return ERR_OK;
}

static int run(const opts *o, err_t *e)
{
    campaign_params C;
    collide_params P;
    material_t mat;
    ERR_TRY(campaign_load(o->campaign, &o->camp_sets, &C, e));
    ERR_TRY(collide_load(o->config, &o->coll_sets, &P, &mat, e));
    if (o->print_make) {
        /* Everything make needs from the configs, as make assignments. */
        printf("# made by %s --print-make from %s and %s\n", PROG, o->config ? o->config : "defaults",
               o->campaign);
        printf("NSHARDS := %ld\nSHARD_IDS :=", C.shards);
        for (long k = 0; k < C.shards; k++) printf(" %ld", k);
        /* The material as the program opens it (conf_resolve_path), so
         * that make's prerequisite is the file actually read. */
        char mpath[4096] = "";
        if (strcmp(P.material, "builtin"))
            ERR_TRY(conf_resolve_path(o->config, P.material, mpath, sizeof mpath, e));
        printf("\nCOLLIDE_MATERIAL := %s\nCOST_MODEL := %s\nCAMPAIGN_BALANCE := %s\n", mpath,
               C.cost_model, C.balance);
        return ferror(stdout) ? err_set(e, ERR_RUNTIME, "cannot write to stdout") : ERR_OK;
    }
    campaign_plan plan = {0};
    int64_t *members = NULL;
    double *pred = NULL;
    long nmembers = 0;
    if (!o->have_print && !o->make_plan) {
        char chash[17];
        ERR_TRY(campaign_config_hash(&P, &mat, &C, chash, e));
        if (o->plan) {
            ERR_TRY(campaign_plan_read(o->plan, chash, &C, &plan, e));
            int pst = campaign_plan_members(&plan, o->shard, &members, &pred, &nmembers, e);
            campaign_plan_free(&plan);
            if (pst) return pst;
        } else if (strcmp(C.balance, "interleave") != 0) {
            return err_set(e, ERR_INPUT, "%s: campaign.balance = %s needs the campaign's plan "
                           "(--plan, made by --make-plan)", o->campaign, C.balance);
        }
    }
    piles_t piles;
    projectiles_t proj;
    int st = piles_read(&piles, o->piles, e);
    if (st) {
        free(members);
        free(pred);
        return st;
    }
    st = projectiles_read(&proj, o->projs, e);
    if (st) {
        piles_free(&piles);
        free(members);
        free(pred);
        return st;
    }
    if (o->make_plan) {
        st = campaign_make_plan(&C, &P, &mat, &piles, &proj, o->model ? o->model : C.cost_model,
                                o->out, e);
        piles_free(&piles);
        projectiles_free(&proj);
        return st;
    }
    if (o->have_print) {
        /* The dustrim-collide options that replay collision I exactly: every
         * real as a C99 hexadecimal float, the angle in radians (a round trip
         * through degrees is off by an ulp in a third of the cases, and the
         * dynamics amplify that) */
        collide_input in;
        record_t rec;
        st = o->print_args < C.collisions
                 ? campaign_draw(&C, &P, &piles, &proj, o->print_args, &in, &rec, e)
                 : err_set(e, ERR_INPUT, "--print-args %ld: the campaign has %ld collisions",
                           o->print_args, C.collisions);
        if (st == ERR_OK)
            printf("--pile %zu --projectile %zu --speed %a --angle-rad %a --seed %llu "
                   "--impact-x %a --impact-y %a\n",
                   in.pile, in.projectile, in.speed, in.angle, (unsigned long long)in.seed,
                   in.impact_x, in.impact_y);
        piles_free(&piles);
        projectiles_free(&proj);
        return st;
    }
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    char *ccanon = collide_canonical(&P, &mat), *kcanon = conf_canonical(&cs, &C);
    char *all = NULL, hash[17], inputs[2 * H5IO_PATH_MAX + 128];
    if (ccanon && kcanon && (all = malloc(strlen(ccanon) + strlen(kcanon) + 2))) {
        sprintf(all, "%s%s", ccanon, kcanon);
        conf_hash_text_hex(all, hash);
        char ph[17] = "", qh[17] = "";
        err_t ign = {0};
        h5io_file f;
        if (h5io_open(&f, o->piles, "dustrim-piles", 1, &ign) == ERR_OK) {
            h5io_get_attr_str(&f, "/", "config_hash", ph, sizeof ph, &ign);
            h5io_close(&f);
        }
        if (h5io_open(&f, o->projs, "dustrim-projectiles", 1, &ign) == ERR_OK) {
            h5io_get_attr_str(&f, "/", "config_hash", qh, sizeof qh, &ign);
            h5io_close(&f);
        }
        snprintf(inputs, sizeof inputs, "%s %s; %s %s", o->piles, ph, o->projs, qh);
        h5io_prov prov = {PROG, hash, all, (uint64_t)C.seed, inputs};
        campaign_shard_run R = {&C, &P, &mat, &piles, &proj, o->shard, o->out, &prov, hash,
                                o->stop_after, members, nmembers, pred, stderr};
        int finished;
        st = campaign_shard(&R, &finished, e);
        if (st == ERR_OK && !finished)
            fprintf(stderr, "%s: %s: stopped after %ld new collisions as asked; run again to "
                            "resume\n", PROG, o->out, o->stop_after);
    } else {
        st = err_set(e, ERR_RUNTIME, "out of memory for the configuration text");
    }
    free(all);
    free(ccanon);
    free(kcanon);
    free(members);
    free(pred);
    piles_free(&piles);
    projectiles_free(&proj);
    return st;
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    err_t e = CLI_ERR(PROG);
    opts o;
    int done;
    if (parse(argc, argv, &o, &done, &e)) return cli_fail(PROG, &e);
    if (done) return 0;
    if (run(&o, &e)) return cli_fail(PROG, &e);
    return 0;
}
