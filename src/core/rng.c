#include <string.h>

#include "conf.h"
#include "rng.h"

static uint64_t rng_mix(uint64_t z)
{
    /* SplitMix64 finaliser (Steele, Lea & Flood 2014). */
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

uint64_t rng_stream_seed(uint64_t run_seed, const char *stage, uint64_t k)
{
    uint64_t h = conf_hash_bytes(CONF_HASH_BASIS, stage, strlen(stage));
    return rng_mix(rng_mix(rng_mix(run_seed) ^ h) ^ k);
}

void rng_reseed(gsl_rng *r, uint64_t run_seed, const char *stage, uint64_t k)
{
    uint64_t s = rng_stream_seed(run_seed, stage, k);
    /* MT19937 uses 32 seed bits; fold the high half in so both halves count.
     * GSL maps seed 0 to its default seed, so avoid it. */
    unsigned long s32 = (unsigned long)((s ^ (s >> 32)) & 0xffffffffULL);
    gsl_rng_set(r, s32 ? s32 : 1UL);
}

gsl_rng *rng_stream(uint64_t run_seed, const char *stage, uint64_t k, err_t *e)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r == NULL) {
        err_set(e, ERR_RUNTIME, "cannot allocate a random generator");
        return NULL;
    }
    rng_reseed(r, run_seed, stage, k);
    return r;
}
