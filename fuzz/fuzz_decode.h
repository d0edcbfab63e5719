/* Shared by the decode fuzz targets (fuzz_decode, fuzz_decode_stream, fuzz_roundtrip):
 * dec_run(), one full decode of a .rpl stream through the public API (include/ripple/
 * decoder.h) with tight limits, checking the decoder's always-on invariants on the way: no
 * crash or hang; only the documented statuses; errors are sticky (every later call returns
 * the same code, the error offset lies in the input, the message is not empty); the info
 * never exceeds the limits and its triangles index real vertices; decoded coordinates are
 * finite; no more frames than the stream announces, and exactly that many when it ends with
 * RPL_END; bytes pushed after END are RPL_ERR_FORMAT; after each frame the hierarchy hook
 * (decode/decoder_internal.h) names a hierarchy of the mesh and a block start <= the frame. */
#ifndef RPL_FUZZ_FUZZ_DECODE_H
#define RPL_FUZZ_FUZZ_DECODE_H

#include "fuzz.h"

#include <math.h>

#include <ripple/decoder.h>

#include "decode/decoder_internal.h"

#define FUZZ_MAX_VERTICES 2048u
#define FUZZ_MAX_TRIANGLES 4096u
#define FUZZ_MAX_FRAMES 64u
#define FUZZ_MAX_CHUNK 8192u

typedef struct {
    int st;           /* RPL_END or the sticky error */
    int have_info;
    uint32_t nv;      /* vertices, once the info is known */
    uint32_t frames;  /* frames delivered */
    float *out;       /* frames * 3 * nv floats */
    int64_t err_off;
    char msg[512];
} dec_result;

static inline void dec_result_free(dec_result *r)
{
    free(r->out);
    r->out = NULL;
}

/* Decodes s[0..n) pushed in pieces: splits NULL (or all zero) = one piece, else the sizes
 * splits[0..3] cycled (0 = an empty push). Every piece is an exact-size copy. */
static inline void dec_run(const uint8_t *s, size_t n, const uint8_t *splits, dec_result *r)
{
    memset(r, 0, sizeof *r);
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.max_vertices = FUZZ_MAX_VERTICES;
    p.max_triangles = FUZZ_MAX_TRIANGLES;
    p.max_frames = FUZZ_MAX_FRAMES;
    p.max_chunk_size = FUZZ_MAX_CHUNK;
    /* the memory cap below the counts' limits, so that both refusals are reached: about the
     * estimate of a stream of FUZZ_MAX_VERTICES / 2 vertices (docs/results.md: 2-3 KB per
     * vertex) */
    p.max_memory = (uint64_t)3 << 20;
    rpl_decoder *d = NULL;
    FUZZ_CHECK(rpl_decoder_create(&d, &p) == RPL_OK && d != NULL);
    int one_piece = !splits || !(splits[0] | splits[1] | splits[2] | splits[3]);

    rpl_decoder_info info;
    memset(&info, 0, sizeof info);
    float *frame = NULL;
    size_t cap = 0;
    uint8_t *buf = NULL;
    rpl_in_buffer in = {NULL, 0, 0};
    size_t at = 0;
    unsigned piece = 0;
    int ended = 0, st;
    for (;;) {
        if (!r->have_info) {
            int gi = rpl_decoder_get_info(d, &info);
            FUZZ_CHECK(gi == RPL_OK || gi == RPL_NEED_INPUT);
            if (gi == RPL_OK) {
                FUZZ_CHECK(info.vertices >= 1 && info.vertices <= FUZZ_MAX_VERTICES);
                FUZZ_CHECK(info.triangles >= 1 && info.triangles <= FUZZ_MAX_TRIANGLES);
                FUZZ_CHECK(info.frames <= FUZZ_MAX_FRAMES);
                FUZZ_CHECK(info.tris != NULL);
                for (size_t i = 0; i < 3 * (size_t)info.triangles; i++)
                    FUZZ_CHECK(info.tris[i] < info.vertices);
                r->have_info = 1;
                r->nv = info.vertices;
                cap = sizeof(float) * 3 * (size_t)info.vertices;
                frame = malloc(cap);
                r->out = malloc(info.frames ? cap * info.frames : 1);
                FUZZ_CHECK(frame && r->out);
            }
        }
        if (frame) {
            st = rpl_decoder_decode_frame(d, frame, 3 * sizeof(float), cap);
            if (st == RPL_OK) {
                FUZZ_CHECK(!ended);
                FUZZ_CHECK(r->frames < info.frames); /* never more than announced */
                for (size_t i = 0; i < 3 * (size_t)r->nv; i++)
                    FUZZ_CHECK(isfinite(frame[i]));
                memcpy(r->out + 3 * (size_t)r->nv * r->frames, frame, cap);
                const rpl_hierarchy *fh = NULL;
                uint32_t first = UINT32_MAX;
                FUZZ_CHECK(rpl_decoder_frame_hierarchy(d, &fh, &first) == RPL_OK);
                FUZZ_CHECK(fh && fh->nlevels >= 1 && fh->levels[0].nverts == r->nv);
                FUZZ_CHECK(first <= r->frames);
                r->frames++;
                continue;
            }
            FUZZ_CHECK(st == RPL_NEED_INPUT || st == RPL_END || st < 0);
            if (st < 0)
                break;
            if (st == RPL_END) {
                FUZZ_CHECK(r->frames == info.frames);
                ended = 1;
            }
        }
        if (in.pos == in.size) {
            free(buf);
            buf = NULL;
            if (at == n) {
                st = rpl_decoder_finish(d);
                FUZZ_CHECK(st == RPL_OK || st < 0);
                if (st == RPL_OK) {
                    FUZZ_CHECK(frame != NULL);
                    st = rpl_decoder_decode_frame(d, frame, 3 * sizeof(float), cap);
                    FUZZ_CHECK(st == RPL_END);
                    FUZZ_CHECK(r->frames == info.frames);
                }
                break;
            }
            size_t k = one_piece ? n : splits[piece % 4];
            piece++;
            if (k > n - at)
                k = n - at;
            buf = fuzz_copy(s + at, k);
            in = (rpl_in_buffer){buf, k, 0};
            at += k;
        }
        size_t before = in.pos;
        st = rpl_decoder_push(d, &in);
        FUZZ_CHECK(in.pos >= before && in.pos <= in.size);
        if (ended && before < in.size)
            FUZZ_CHECK(st == RPL_ERR_FORMAT); /* bytes after END */
        if (st < 0)
            break;
        FUZZ_CHECK(st == RPL_OK || st == RPL_NEED_INPUT);
        FUZZ_CHECK(st == RPL_OK || in.pos == in.size);
        if (st == RPL_OK && !r->have_info) /* a frame waits or END was read: info is known */
            FUZZ_CHECK(rpl_decoder_get_info(d, &info) == RPL_OK);
    }
    r->st = st;
    FUZZ_CHECK(st == RPL_END || st < 0);
    if (st < 0) {
        /* sticky: every later call returns the same code */
        uint8_t z[16] = {0};
        rpl_in_buffer more = {z, sizeof z, 0};
        FUZZ_CHECK(rpl_decoder_push(d, &more) == st);
        rpl_in_buffer none = {z, 0, 0};
        FUZZ_CHECK(rpl_decoder_push(d, &none) == st);
        if (buf && in.pos < in.size)
            FUZZ_CHECK(rpl_decoder_push(d, &in) == st);
        float f3[3];
        FUZZ_CHECK(rpl_decoder_decode_frame(d, frame ? frame : f3, 12, frame ? cap : sizeof f3) ==
                   st);
        rpl_decoder_info i2;
        FUZZ_CHECK(rpl_decoder_get_info(d, &i2) == st);
        FUZZ_CHECK(rpl_decoder_finish(d) == st);
        FUZZ_CHECK(rpl_decoder_decode_frame(d, frame ? frame : f3, 12, frame ? cap : sizeof f3) ==
                   st);
        r->err_off = rpl_decoder_error_offset(d);
        FUZZ_CHECK(r->err_off >= 0 && (uint64_t)r->err_off <= n);
        const char *m = rpl_decoder_error_message(d);
        FUZZ_CHECK(m != NULL && m[0] != '\0');
        snprintf(r->msg, sizeof r->msg, "%s", m);
    } else {
        r->err_off = rpl_decoder_error_offset(d);
        FUZZ_CHECK(r->err_off == -1);
        FUZZ_CHECK(rpl_decoder_error_message(d)[0] == '\0');
        FUZZ_CHECK(rpl_decoder_finish(d) == RPL_OK);
    }
    free(buf);
    free(frame);
    rpl_decoder_destroy(&d);
    FUZZ_CHECK(d == NULL);
}

#endif
