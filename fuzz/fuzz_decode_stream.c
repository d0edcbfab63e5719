/* Fuzz target: the streaming decoder's split independence (include/ripple/decoder.h). The
 * first 4 input bytes choose the sizes of the pieces the rest is pushed in (cycled, 0 = an
 * empty push; all 0 = one piece), as in fuzz_container.c; the rest is the stream, whose CRCs
 * are recomputed first (fuzz_repair.h) so that mutations reach the decoder behind them.
 * Decoding in those pieces and in one piece must agree exactly: the same frames (bit for
 * bit), the same final status, error offset and message. Every invariant of fuzz_decode.h
 * is checked on both runs. Under libFuzzer the stream's mutations are fuzz_decode's
 * (fuzz_mutate.h); one in eight changes the split bytes instead.
 * Seed corpus (fuzz/corpus/decode_stream/): 4 split bytes + the fuzz_decode seeds. */
#include "fuzz_decode.h"
#include "fuzz_mutate.h"
#include "fuzz_repair.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 4)
        return 0;
    uint8_t splits[4];
    memcpy(splits, data, 4);
    size_t n = size - 4;
    uint8_t *s = fuzz_copy(data + 4, n);
    fuzz_repair_crcs(s, n);
    dec_result a, b;
    dec_run(s, n, splits, &a);
    dec_run(s, n, NULL, &b);
    FUZZ_CHECK(a.st == b.st);
    /* Whether the info was seen before an error depends on where the pieces end (one-shot
     * input can run from BLCK into a bad frame within one push), so only with frames. */
    FUZZ_CHECK(a.frames == 0 || (a.have_info && b.have_info && a.nv == b.nv));
    FUZZ_CHECK(a.frames == b.frames);
    FUZZ_CHECK(a.frames == 0 ||
               !memcmp(a.out, b.out, sizeof(float) * 3 * (size_t)a.nv * a.frames));
    FUZZ_CHECK(a.err_off == b.err_off);
    FUZZ_CHECK(!strcmp(a.msg, b.msg));
    dec_result_free(&a);
    dec_result_free(&b);
    free(s);
    return 0;
}

#ifdef RPL_LIBFUZZER
size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned seed)
{
    if (size < 4 || max_size < 8)
        return LLVMFuzzerMutate(data, size, max_size);
    if (seed % 8 == 0) { /* the split bytes */
        uint8_t t[4];
        memcpy(t, data, 4);
        size_t k = LLVMFuzzerMutate(t, 4, 4);
        memcpy(data, t, k);
        return size;
    }
    return 4 + fuzz_mutate_stream(data + 4, size - 4, max_size - 4, seed / 8);
}

size_t LLVMFuzzerCustomCrossOver(const uint8_t *a, size_t na, const uint8_t *b, size_t nb,
                                 uint8_t *out, size_t max_out, unsigned seed)
{
    if (na < 4 || nb < 4 || max_out < 8) {
        size_t k = na < max_out ? na : max_out;
        memcpy(out, a, k);
        return k;
    }
    memcpy(out, a, 4);
    return 4 + fuzz_cross_stream(a + 4, na - 4, b + 4, nb - 4, out + 4, max_out - 4, seed);
}
#endif
