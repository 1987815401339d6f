/* Fuzz harness: the config parser (conf_load) on arbitrary bytes, with the
 * schemas of stats.conf (integers, reals, bounds), campaign.conf (the keys
 * of two sections) and the material (reals with units).  Any input must
 * give ERR_OK or a one-line ERR_INPUT, never a crash or a sanitizer report.
 * Built with libFuzzer by make fuzz; replayed over tests/fuzz/corpus/conf
 * by make check (tests/fuzz/replay.c). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "campaign.h"
#include "conf.h"
#include "material.h"
#include "stats.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[] = "/tmp/dustrim-fuzz-conf-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) return 0;
    if (write(fd, data, size) != (ssize_t)size) {
        close(fd);
        unlink(path);
        return 0;
    }
    close(fd);
    stats_params sp;
    campaign_params cp;
    material_t mp;
    campaign_keyset ks;
    conf_schema cs = campaign_schema(&ks);
    const conf_schema *schemas[3] = {&stats_schema, &cs, &material_schema};
    void *targets[3] = {&sp, &cp, &mp};
    for (int k = 0; k < 3; k++) {
        err_t e = {0};
        int st = conf_load(schemas[k], path, targets[k], &e);
        if (st != ERR_OK && (st != ERR_INPUT || strchr(e.msg, '\n') || e.msg[0] == '\0')) abort();
    }
    unlink(path);
    return 0;
}
