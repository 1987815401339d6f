/* dustrim-export: one stored frame of a collision as XDMF + HDF5 (ParaView)
 * and a LAMMPS text dump (OVITO), with radius, velocity and fate per grain.
 *
 *   dustrim-export [--config export.conf] [--set export.frame=end] [--campaign campaign.conf]
 *                  -o STEM COLLISION.h5
 *   dustrim-export --list COLLISION.h5     print the stored frames and times
 * writes STEM.h5, STEM.xdmf and STEM.dump (src/render/export.h).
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
    char series[CONF_STR_MAX];
} xc;

static const conf_key xc_keys[] = {
    {"export", "frame", CONF_STR, "", "end", 0, 0, NULL, offsetof(xc, frame),
     "stored frame to export: initial, a /frames member (first_contact, mid, end, ...) or final"},
    {"export", "series", CONF_STR, "", "none", 0, 0, NULL, offsetof(xc, series),
     "a time series instead of one frame: every frame whose name starts with this (seq_: the "
     "frames of dustrim-collide --frames N; *: every stored frame), as an XDMF temporal "
     "collection and a multi-frame LAMMPS dump; none: export.frame alone"},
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
               "of one stored frame, with radius, velocity, fate and contact count per grain;\n"
               "with export.series = PREFIX (e.g. --set export.series=seq_) the frames whose\n"
               "names start with PREFIX as a time series (XDMF temporal collection, one HDF5\n"
               "file, a multi-frame dump with ITEM: TIME).  The fate is the outcome analysis's\n"
               "class (docs/analysis.md) with the [outcome] thresholds of --campaign (default:\n"
               "the keys' defaults), the classes the campaign's record counts.\n"
               "Exit status: 0 ok, 1 runtime failure, 2 bad input.\n");
}

int main(int argc, char **argv)
{
    int begin = cli_begin(PROG, &argc, &argv); /* --version, --opt=value */
    if (begin >= 0) return begin;
    const char *conf_path = NULL, *out = NULL, *input = NULL, *campaign = NULL;
    int list = 0;
    cli_sets sets = {0};
    err_t e = CLI_ERR(PROG);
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
    int series = strcmp(c.series, "none") != 0;
    long k = series ? 0 : snap_find(&s, c.frame);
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
    /* the seed is stored as text (docs/data.md): read it as such */
    char seedtxt[32] = "";
    unsigned long long seed = 0;
    if (h5io_get_attr_str(&s.f, "/", "seed", seedtxt, sizeof seedtxt, &tmp) == ERR_OK) {
        char *end;
        seed = strtoull(seedtxt, &end, 10);
        if (end == seedtxt || *end) seed = 0;
    }
    h5io_prov prov = {PROG, hash, text, (uint64_t)seed, inputs};
    int st = ERR_OK;
    if (series) {
        const char *prefix = strcmp(c.series, "*") ? c.series : "";
        size_t plen = strlen(prefix), nk = 0;
        size_t *ks = malloc((s.nframes ? s.nframes : 1) * sizeof *ks);
        if (!ks) st = err_set(&e, ERR_RUNTIME, "out of memory");
        for (size_t q = 0; ks && q < s.nframes; q++)
            if (!strncmp(s.frames[q].name, prefix, plen)) ks[nk++] = q;
        if (st == ERR_OK && nk == 0) {
            char names[1024];
            snap_names(&s, names, sizeof names);
            if (strlen(names) > 200) strcpy(names + 196, "...");
            st = err_set(&e, ERR_INPUT, "%s: export.series: no frame of %s starts with '%s' (it "
                         "has: %s; dustrim-collide --frames N keeps seq_...)",
                         conf_path ? conf_path : "(defaults or --set)", input, c.series, names);
        }
        if (st == ERR_OK) st = export_series(&s, ks, nk, &C.outcome, out, &prov, &e);
        if (st == ERR_OK)
            fprintf(stderr, PROG ": %zu frames, %.3g to %.3g s -> %s.{h5,xdmf,dump}\n", nk,
                    s.frames[ks[0]].time, s.frames[ks[nk - 1]].time, out);
        free(ks);
    } else {
        st = export_frame(&s, (size_t)k, &C.outcome, out, &prov, &e);
    }
    free(text);
    snap_close(&s);
    if (st) return cli_fail(PROG, &e);
    return 0;
}
