/* Fuzz harness: every HDF5 reader of dustrim (piles_read, projectiles_read,
 * the outcomes reader with its record checks, snap_open and the outcome
 * analysis's reader of a collision file, forest_load of two models) on
 * arbitrary bytes.  Any input must give ERR_OK or an ERR_INPUT
 * with a one-line message, never a crash or a sanitizer report in dustrim's
 * code.  Built with libFuzzer by make fuzz; replayed over
 * tests/fuzz/corpus/h5 by make check (tests/fuzz/replay.c). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "forest.h"
#include "outcome.h"
#include "piles.h"
#include "projectiles.h"
#include "snap.h"
#include "stats.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void fuzz_h5_expect(int st, const err_t *e)
{
    if (st != ERR_OK && (st != ERR_INPUT || strchr(e->msg, '\n') || e->msg[0] == '\0')) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[] = "/tmp/dustrim-fuzz-h5-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) return 0;
    if (write(fd, data, size) != (ssize_t)size) {
        close(fd);
        unlink(path);
        return 0;
    }
    close(fd);
    err_t e = {0};
    piles_t pl;
    int st = piles_read(&pl, path, &e);
    fuzz_h5_expect(st, &e);
    if (st == ERR_OK) piles_free(&pl);
    err_clear(&e);
    projectiles_t pr;
    st = projectiles_read(&pr, path, &e);
    fuzz_h5_expect(st, &e);
    if (st == ERR_OK) projectiles_free(&pr);
    err_clear(&e);
    record_t *rows = NULL;
    size_t n = 0;
    st = stats_read_outcomes(path, &rows, &n, &e);
    fuzz_h5_expect(st, &e);
    free(rows);
    err_clear(&e);
    snap_t s;
    st = snap_open(&s, path, &e);
    fuzz_h5_expect(st, &e);
    if (st == ERR_OK) snap_close(&s);
    err_clear(&e);
    outcome_loaded L;
    st = outcome_load_collision(path, &L, &e);
    fuzz_h5_expect(st, &e);
    if (st == ERR_OK) outcome_loaded_free(&L);
    const char *models[] = {"gain_loss", "dmass_gain"};
    for (size_t k = 0; k < sizeof models / sizeof models[0]; k++) {
        err_clear(&e);
        forest_model m;
        st = forest_load(path, models[k], &m, &e);
        fuzz_h5_expect(st, &e);
        if (st == ERR_OK) forest_free(&m);
    }
    unlink(path);
    return 0;
}
