/* Fuzz target: encode -> decode round trip (include/ripple/encoder.h, decoder.h). The input
 * builds a small animation: byte 0 chooses the shape (a grid of 2..9 x 2..9 vertices, a
 * sphere, or two components), byte 1 the frames (1..8; bits 3..7: the adaptive hierarchy on,
 * its block start, teleportation, the first adapted level), byte 2 the step (2^-(4 + b % 12)),
 * byte 3 the keyframe interval (0..7) and the long-term lag, byte 4 lambda and the maximum
 * deviation; the rest
 * displaces vertices (one signed byte per coordinate, cycled, scaled to the shape's size), so
 * the fuzzer explores folded, degenerate and jumping geometry. Always-on invariants: the
 * encoder succeeds on any finite animation; the stream decodes in one piece and in 1-byte
 * pieces to exactly the encoder's closed-loop reconstruction; every vertex is within the
 * encoder's error bound of the input; seeking to any frame gives the same frames. Then the
 * stream, a real one of whatever block kinds the input chose, is damaged: one bit flipped in
 * one chunk of each tag (the byte and the bit from a CRC of the input), the CRCs repaired
 * (fuzz_repair.h), each mutant decoded with the invariants of fuzz_decode.h. */
#include "fuzz.h"

#include <math.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/crc32c.h"
#include "fuzz_decode.h"
#include "fuzz_repair.h"
#include "synth.h"

/* Decodes s in pieces of `piece` bytes from frame `from` on (seeking when from > 0); the
 * frames land in out[from ..]. Returns the final status. */
static int decode(const uint8_t *s, size_t n, size_t piece, uint32_t from, uint32_t nv,
                  float *out)
{
    rpl_decoder *d = NULL;
    FUZZ_CHECK(rpl_decoder_create(&d, NULL) == RPL_OK);
    rpl_in_buffer in = {s, 0, 0};
    uint32_t f = from;
    int seeked = from == 0, st;
    for (;;) {
        rpl_decoder_info info;
        if (!seeked && rpl_decoder_get_info(d, &info) == RPL_OK) {
            /* as soon as the index is known (a frame may already wait: seeking drops it) */
            uint64_t off = 0;
            FUZZ_CHECK(rpl_decoder_seek(d, from, &off) == RPL_OK);
            FUZZ_CHECK(off < n);
            in.pos = in.size = (size_t)off;
            seeked = 1;
        }
        rpl_frame_out o = {.xyz = out + 3 * (size_t)nv * f, .xyz_stride = 12,
                           .xyz_capacity = 12 * (size_t)nv};
        st = rpl_decoder_read_frame(d, &o);
        if (st == RPL_OK) {
            FUZZ_CHECK(seeked && o.frame == f);
            f++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            if (in.size == n) {
                st = rpl_decoder_finish(d);
                if (st == RPL_OK)
                    st = rpl_decoder_read_frame(
                        d, &(rpl_frame_out){.xyz = out, .xyz_stride = 12,
                                            .xyz_capacity = 12 * (size_t)nv});
                break;
            }
            in.size = n - in.size < piece ? n : in.size + piece;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    rpl_decoder_destroy(&d);
    return st;
}

/* One mutant per chunk tag of s: a bit of one of its chunks flipped (chosen by h), the CRCs
 * repaired, decoded with fuzz_decode.h's checks. */
static void damage(const uint8_t *s, size_t n, uint32_t h)
{
    static const char tags[][5] = {"MESH", "HIER", "INDX", "BLCK", "FRAM", "END "};
    uint8_t *m = malloc(n);
    FUZZ_CHECK(m != NULL);
    const size_t hs = fuzz_header_size(s, n);
    for (int t = 0; t < 6; t++) {
        size_t count = 0, len, pick;
        for (size_t off = hs; fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len)
            count += !memcmp(s + off, tags[t], 4);
        FUZZ_CHECK(count > 0); /* every tag is in every stream */
        h = h * 1103515245u + 12345u;
        pick = (h >> 8) % count;
        for (size_t off = hs; fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len)
            if (!memcmp(s + off, tags[t], 4) && !pick--) {
                h = h * 1103515245u + 12345u;
                memcpy(m, s, n);
                m[off + (h >> 8) % (RPL_CHUNK_OVERHEAD + len)] ^= (uint8_t)(1u << (h >> 4) % 8);
                fuzz_repair_crcs(m, n);
                dec_result r;
                dec_run(m, n, NULL, &r);
                dec_result_free(&r);
                break;
            }
    }
    free(m);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 5)
        return 0;
    rpl_anim a;
    unsigned shape = data[0] % 3, nf = 1 + data[1] % 8;
    int st = shape == 0   ? synth_grid(&a, 2 + (data[0] / 3) % 8, 2 + (data[0] / 24) % 8, nf)
             : shape == 1 ? synth_sphere(&a, 2 + (data[0] / 3) % 5, 3 + (data[0] / 15) % 5, nf)
                          : synth_two_components(&a, 3 + (data[0] / 3) % 4, nf);
    FUZZ_CHECK(st == RPL_OK);
    const uint32_t nv = a.mesh.nverts;
    const size_t nc = 3 * (size_t)nv * nf;
    const uint8_t *rest = data + 5;
    const size_t nrest = size - 5;
    for (size_t i = 0; nrest && i < nc; i++)
        a.frames[i] += (float)((int8_t)rest[i % nrest] / 64.0);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = ldexp(1.0, -(4 + data[2] % 12));
    p.keyframe_interval = data[3] % 8;
    p.rdo_lambda = (data[4] & 15) / 16.0;
    p.max_deviation = 0.5 + (data[4] >> 4) / 8.0;
    /* byte 3's high bits: the long-term lag (auto, off, 2, 3) */
    p.long_term_lag = (data[3] >> 6) == 0 ? -1 : (data[3] >> 6) == 1 ? 0 : (data[3] >> 6);
    /* byte 1's high bits: the adaptive hierarchy, eager to start blocks */
    if (data[1] & 8) {
        p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        p.block_start = (uint8_t)((data[1] >> 4) % 3);
        p.teleport = (data[1] >> 6) & 1;
        p.block_threshold = 0.001;
        p.min_block = 1;
        p.adapt_first_level = (data[1] >> 7) & 1;
    }
    float *rec = malloc(sizeof(float) * nc), *out = malloc(sizeof(float) * nc);
    FUZZ_CHECK(rec && out);
    p.reconstruction = rec;
    uint8_t *s = NULL;
    size_t n = 0;
    rpl_encode_stats es;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    st = rpl_encode_anim(&a, &p, &s, &n, &es, &dg);
    if (st)
        fprintf(stderr, "encode: %s\n", dg.message);
    FUZZ_CHECK(st == RPL_OK);
    FUZZ_CHECK(decode(s, n, SIZE_MAX, 0, nv, out) == RPL_END);
    FUZZ_CHECK(!memcmp(out, rec, sizeof(float) * nc));
    for (size_t v = 0; v < nc / 3; v++) {
        double e2 = 0;
        for (int c = 0; c < 3; c++) {
            double d = (double)rec[3 * v + c] - a.frames[3 * v + c];
            e2 += d * d;
        }
        /* float rounding of the output on top of the closed loop's bound */
        FUZZ_CHECK(sqrt(e2) <= es.max_error_bound * (1 + 1e-9) + 1e-6 * es.diagonal);
    }
    memset(out, 0, sizeof(float) * nc);
    FUZZ_CHECK(decode(s, n, 1, 0, nv, out) == RPL_END);
    FUZZ_CHECK(!memcmp(out, rec, sizeof(float) * nc));
    uint32_t from = data[1] / 8 % nf;
    memset(out, 0, sizeof(float) * nc);
    FUZZ_CHECK(decode(s, n, 97, from, nv, out) == RPL_END);
    FUZZ_CHECK(!memcmp(out + 3 * (size_t)nv * from, rec + 3 * (size_t)nv * from,
                       sizeof(float) * 3 * nv * (nf - from)));
    damage(s, n, rpl_crc32c(0, data, size));
    free(s);
    free(rec);
    free(out);
    rpl_anim_free(&a);
    return 0;
}
