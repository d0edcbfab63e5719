/* Fuzz target: the streaming decoder's split independence (include/ripple/decoder.h). The
 * first 4 input bytes choose the sizes of the pieces the rest is pushed in (cycled, 0 = an
 * empty push; all 0 = one piece), as in fuzz_container.c, and the top bit of the first one asks
 * for the stream's CRCs to be recomputed first (so that mutations reach the decoder behind
 * them); the rest is the stream. Decoding in those pieces and in one piece must agree exactly:
 * the same frames (bit for bit), the same final status, error offset and message. Every
 * invariant of fuzz_decode.c is checked on both runs.
 * Seed corpus (fuzz/corpus/decode_stream/): 4 split bytes + the fuzz_decode seeds. */
#define FUZZ_DECODE_NO_MAIN
#include "fuzz_decode.c"

#include "common/container.h"
#include "fuzz_repair.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 4)
        return 0;
    uint8_t splits[4];
    memcpy(splits, data, 4);
    size_t n = size - 4;
    uint8_t *s = fuzz_copy(data + 4, n);
    if (splits[0] & 0x80) {
        splits[0] &= 0x7f;
        fuzz_repair_crcs(s, n);
    }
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
