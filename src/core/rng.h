/* rng: independent random streams for items of a stage.
 *
 * Every item (pile k, projectile k, collision k, growth realisation k) draws
 * from its own GSL generator whose seed is a hash of (run seed, stage name, k).
 * Adding items never changes earlier ones, and any one item can be regenerated
 * alone.  Generator: GSL's MT19937 (gsl_rng_mt19937), seeded with the low
 * 32 bits that GSL uses of the mixed seed.
 */
#ifndef DUSTRIM_RNG_H
#define DUSTRIM_RNG_H

#include <stdint.h>
#include <gsl/gsl_rng.h>

#include "err.h"

/* The seed of stream k of stage under run_seed (SplitMix64 finaliser over
 * the FNV-1a hash of the stage name, the run seed and k). */
uint64_t rng_stream_seed(uint64_t run_seed, const char *stage, uint64_t k);

/* A new generator for that stream; free with gsl_rng_free. */
gsl_rng *rng_stream(uint64_t run_seed, const char *stage, uint64_t k, err_t *e);

/* Re-seed an existing generator to that stream (no allocation). */
void rng_reseed(gsl_rng *r, uint64_t run_seed, const char *stage, uint64_t k);

#endif
