/* dustrim-export: one stored frame of a collision as XDMF + HDF5 (ParaView)
 * and a LAMMPS text dump (OVITO), with radius, velocity and fate per grain.
 *
 *   dustrim-export [--config export.conf] [--set export.frame=end] [--campaign campaign.conf]
 *                  -o STEM COLLISION.h5
 *   dustrim-export --list COLLISION.h5     print the stored frames and times
 * writes STEM.h5, STEM.xdmf and STEM.dump (src/export.h).
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "conf.h"
#include "campaign.h"
#include "export.h"
#include "snap.h"

#define PROG "dustrim-export"

typedef struct {
    char frame[CONF_STR_MAX];
} xc;

static const conf_key xc_keys[] = {
    {"export", "frame", CONF_STR, "", "end", 0, 0, NULL, offsetof(xc, frame),
     "stored frame to export: initial, a /frames member (first_contact, mid, end, ...) or final"},
};
static const conf_schema xc_schema = {"export",
                                      "dustrim-export: one collision frame for OVITO (LAMMPS dump) "
                                      "and ParaView (XDMF + HDF5)",
                                      xc_keys, sizeof xc_keys / sizeof xc_keys[0]};

static void usage(FILE *o)
{
    fprintf(o, "usage: " PROG " [--config export.conf] [--set key=value]... -o STEM COLLISION.h5\n"
               "       " PROG " --list COLLISION.h5 | --config-doc | --help\n"
               "Writes STEM.h5, STEM.xdmf (ParaView) and STEM.dump (LAMMPS text dump, OVITO)\n"
               "of one stored frame, with radius, velocity and fate per grain: the outcome\n"
               "analysis's class (docs/analysis.md) with the [outcome] thresholds of --campaign\n"
               "(default: the keys' defaults), the classes the campaign's record counts.\n");
}

int main(int argc, char **argv)
{
    const char *conf_path = NULL, *out = NULL, *input = NULL, *campaign = NULL;
    int list = 0;
    cli_sets sets = {0};
    err_t e = {0};
    int act = CLI_RUN;
    const cli_opt opts[] = {
        CLI_COMMON_ROWS(&act, &conf_path, &sets),
        {"-h", CLI_ACTION, &act, .min = CLI_HELP},
        {"-o", CLI_STR, .target = &out},
        {"--campaign", CLI_STR, .target = &campaign},
        {"--list", CLI_FLAG, .target = &list},
        CLI_END,
    };
    cli_pos pos = {&input, 1, 0};
    if (cli_parse(opts, argc, argv, &pos, &e)) return cli_fail(PROG, &e);
    if (act == CLI_HELP) usage(stdout);
    if (act == CLI_DOC) conf_doc_markdown(&xc_schema, stdout);
    if (act != CLI_RUN) return 0;
    xc c;
    if (cli_config(&xc_schema, conf_path, &sets, &c, &e)) return cli_fail(PROG, &e);
    campaign_params C;
    if (campaign_load(campaign, NULL, &C, &e)) return cli_fail(PROG, &e);
    if (!input || (!out && !list)) {
        err_set(&e, ERR_INPUT, "need a collision file and an output stem (-o STEM)");
        return cli_fail(PROG, &e);
    }
    snap_t s;
    if (snap_open(&s, input, &e)) return cli_fail(PROG, &e);
    if (list) {
        for (size_t k = 0; k < s.nframes; k++) printf("%s %.9g\n", s.frames[k].name, s.frames[k].time);
        snap_close(&s);
        return 0;
    }
    long k = snap_find(&s, c.frame);
    if (k < 0) {
        char names[1024];
        snap_names(&s, names, sizeof names);
        if (strlen(names) > 200) strcpy(names + 196, "...");
        err_set(&e, ERR_INPUT, "%s: export.frame: no frame '%s' in %s (it has: %s)",
                conf_path ? conf_path : "(defaults or --set)", c.frame, input, names);
        snap_close(&s);
        return cli_fail(PROG, &e);
    }
    char hash[17], inputs[H5IO_PATH_MAX + 64], src_hash[64] = "unknown";
    conf_hash_hex(&xc_schema, &c, hash);
    err_t tmp = {0};
    h5io_get_attr_str(&s.f, "/", "config_hash", src_hash, sizeof src_hash, &tmp);
    snprintf(inputs, sizeof inputs, "%s %s", input, src_hash);
    char *text = conf_canonical(&xc_schema, &c);
    int64_t seed = 0;
    h5io_get_attr_i64(&s.f, "/", "seed", &seed, &tmp);
    h5io_prov prov = {PROG, hash, text, (uint64_t)seed, inputs};
    int st = export_frame(&s, (size_t)k, &C.outcome, out, &prov, &e);
    free(text);
    snap_close(&s);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
