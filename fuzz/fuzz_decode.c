/* Fuzz target: the streaming decoder (include/ripple/decoder.h). The input is a .rpl stream;
 * its CRCs are recomputed where its framing puts them (fuzz_repair.h), so that every
 * mutation reaches the payloads behind them, and it is pushed in one piece (an exact-size
 * copy), every frame decoded into an exact-size buffer, then rpl_decoder_finish(), with the
 * invariants of fuzz_decode.h. Under libFuzzer the mutations are .rpl-aware (fuzz_mutate.h:
 * one chunk's payload at a time with its length, the index and the CRCs following; chunks
 * dropped, repeated, swapped; chunks and coder parameters crossed between streams).
 * Seed corpus (fuzz/corpus/decode/, fuzz/make_decode_corpus.c): small valid streams of every
 * block kind and coder version, truncations of them, and reproducers. */
#include "fuzz_decode.h"
#include "fuzz_mutate.h"
#include "fuzz_repair.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *s = fuzz_copy(data, size);
    fuzz_repair_crcs(s, size);
    dec_result r;
    dec_run(s, size, NULL, &r);
    dec_result_free(&r);
    free(s);
    return 0;
}

#ifdef RPL_LIBFUZZER
size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned seed)
{
    return fuzz_mutate_stream(data, size, max_size, seed);
}

size_t LLVMFuzzerCustomCrossOver(const uint8_t *a, size_t na, const uint8_t *b, size_t nb,
                                 uint8_t *out, size_t max_out, unsigned seed)
{
    return fuzz_cross_stream(a, na, b, nb, out, max_out, seed);
}
#endif
