/* The .rpl-aware mutations of the decode fuzz targets (libFuzzer's custom mutator and
 * crossover, built only with -Dfuzz=true: RPL_LIBFUZZER). libFuzzer's own mutations of a
 * whole stream mostly break its framing: a byte inserted into HIER moves every later chunk
 * away from where its length field and the INDX offsets say it is, so the decoder stops at
 * the next tag or at the first BLCK, and the payload parsers behind them see only
 * same-length changes. Here a mutation works on one part of the stream and the framing
 * follows it (fuzz_repair.h): the chunk's length, the INDX offsets behind it and every CRC.
 * The parts are weighted by kind (each chunk tag present is as likely as any other,
 * whatever the number of FRAM chunks), so MESH, HIER, INDX and BLCK get their share. Every
 * mutation's output is a repaired stream: a crash input is a stream `ripple decode` can be
 * given as it is. */
#ifndef RPL_FUZZ_FUZZ_MUTATE_H
#define RPL_FUZZ_FUZZ_MUTATE_H

#ifdef RPL_LIBFUZZER

#include <stdlib.h>

#include "fuzz.h"
#include "fuzz_repair.h"

/* libFuzzer's: its own mutations, and the hooks a target defines to replace them. */
size_t LLVMFuzzerMutate(uint8_t *data, size_t size, size_t max_size);
size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned seed);
size_t LLVMFuzzerCustomCrossOver(const uint8_t *a, size_t na, const uint8_t *b, size_t nb,
                                 uint8_t *out, size_t max_out, unsigned seed);

typedef struct fuzz_rng {
    uint32_t s;
} fuzz_rng;

static inline uint32_t fuzz_next(fuzz_rng *r, uint32_t n)
{
    r->s ^= r->s << 13;
    r->s ^= r->s >> 17;
    r->s ^= r->s << 5;
    return n ? r->s % n : 0;
}

/* A stream's parts: the header's size and each chunk's tag offset and payload length, as far
 * as the framing holds. */
typedef struct fuzz_parts {
    size_t hs, n;
    struct {
        size_t at, len;
    } *c;
} fuzz_parts;

static inline void fuzz_parts_get(fuzz_parts *p, const uint8_t *s, size_t n)
{
    p->hs = fuzz_header_size(s, n);
    p->n = 0;
    p->c = malloc(sizeof *p->c * (n / RPL_CHUNK_OVERHEAD + 1));
    FUZZ_CHECK(p->c != NULL);
    size_t len;
    for (size_t off = p->hs; p->hs && fuzz_chunk_at(s, n, off, &len);
         off += RPL_CHUNK_OVERHEAD + len) {
        p->c[p->n].at = off;
        p->c[p->n++].len = len;
    }
}

/* A chunk chosen by kind: a tag among those present (with a payload when nonempty is set),
 * then one chunk of that tag; -1 when there is none. */
static inline long fuzz_pick(const fuzz_parts *p, const uint8_t *s, int nonempty, fuzz_rng *r)
{
    size_t kinds = 0, first[64];
    for (size_t i = 0; i < p->n && kinds < 64; i++) {
        if (nonempty && !p->c[i].len)
            continue;
        size_t k = 0;
        while (k < kinds && memcmp(s + p->c[first[k]].at, s + p->c[i].at, 4))
            k++;
        if (k == kinds)
            first[kinds++] = i;
    }
    if (!kinds)
        return -1;
    const uint8_t *tag = s + p->c[first[fuzz_next(r, (uint32_t)kinds)]].at;
    size_t count = 0;
    for (size_t i = 0; i < p->n; i++)
        count += (!nonempty || p->c[i].len) && !memcmp(s + p->c[i].at, tag, 4);
    size_t pick = fuzz_next(r, (uint32_t)count);
    for (size_t i = 0; i < p->n; i++)
        if ((!nonempty || p->c[i].len) && !memcmp(s + p->c[i].at, tag, 4) && !pick--)
            return (long)i;
    return -1;
}

/* Replaces s[at .. at + old) with the new bytes src[0 .. len) (src NULL: len bytes left
 * uninitialised for the caller) in a buffer of capacity max; returns the new size, or 0
 * when it would not fit (s unchanged). src must not point into s. */
static inline size_t fuzz_splice(uint8_t *s, size_t n, size_t max, size_t at, size_t old,
                                 const uint8_t *src, size_t len)
{
    if (n - old + len > max)
        return 0;
    memmove(s + at + len, s + at + old, n - at - old);
    if (src)
        memcpy(s + at, src, len);
    return n - old + len;
}

/* One mutation of the stream s[0..n) in a buffer of max bytes; returns the new size. */
static inline size_t fuzz_mutate_stream(uint8_t *s, size_t n, size_t max, unsigned seed)
{
    fuzz_rng r = {seed * 2654435761u | 1};
    fuzz_parts p;
    fuzz_parts_get(&p, s, n);
    unsigned op = fuzz_next(&r, 16);
    long k = fuzz_pick(&p, s, op < 10, &r);
    if (k < 0)
        op = 15;
    size_t m = n;
    if (op < 10) { /* one chunk's payload, any length: the framing follows */
        size_t at = p.c[k].at, len = p.c[k].len, tail = n - at - 8 - len;
        memmove(s + max - tail, s + at + 8 + len, tail); /* the CRC and the rest, out of the way */
        size_t nl = LLVMFuzzerMutate(s + at + 8, len, max - tail - at - 8);
        memmove(s + at + 8 + nl, s + max - tail, tail);
        m = n - len + nl;
        rpl_store_le32(s + at + 4, (uint32_t)nl);
        if (memcmp(s + at, "INDX", 4))
            fuzz_shift_index(s, m, at + 8 + len + 4, (int64_t)nl - (int64_t)len);
    } else if (op == 10 && p.hs > 12) { /* the header's fields, in place */
        size_t len = p.hs - 4 - 8;
        uint8_t *t = fuzz_copy(s + 8, len);
        size_t got = LLVMFuzzerMutate(t, len, len);
        memcpy(s + 8, t, got);
        free(t);
    } else if (op == 11) { /* a chunk dropped */
        size_t at = p.c[k].at, all = RPL_CHUNK_OVERHEAD + p.c[k].len;
        m = fuzz_splice(s, n, max, at, all, NULL, 0);
        fuzz_shift_index(s, m, at + all, -(int64_t)all);
    } else if (op == 12) { /* a chunk repeated */
        size_t at = p.c[k].at, all = RPL_CHUNK_OVERHEAD + p.c[k].len;
        uint8_t *t = fuzz_copy(s + at, all);
        size_t got = fuzz_splice(s, n, max, at + all, 0, t, all);
        free(t);
        if (got) {
            m = got;
            fuzz_shift_index(s, m, at + all, (int64_t)all);
        }
    } else if (op == 13 && (size_t)k + 1 < p.n) { /* two neighbours swapped */
        size_t at = p.c[k].at, a = RPL_CHUNK_OVERHEAD + p.c[k].len;
        size_t b = RPL_CHUNK_OVERHEAD + p.c[k + 1].len;
        uint8_t *t = fuzz_copy(s + at, a);
        memmove(s + at, s + at + a, b);
        memcpy(s + at + b, t, a);
        free(t);
    } else if (op == 14) { /* cut */
        m = fuzz_next(&r, (uint32_t)n);
    } else { /* anything, framing included */
        m = LLVMFuzzerMutate(s, n, max);
    }
    free(p.c);
    fuzz_repair_crcs(s, m);
    return m;
}

/* Offsets of the coder block's fields that shape the pyramids and the quantiser
 * (iframe_ratio ... feature_sigma, docs/bitstream.md "Codec v2"). */
#define FUZZ_CODER_MIX_FROM (RPL_HEADER_FIXED_SIZE + 9)
#define FUZZ_CODER_MIX_TO (RPL_HEADER_FIXED_SIZE + 54)

/* A crossover of streams a and b into out (max bytes): one chunk of a replaced by a chunk of
 * b with the same tag when b has one (another mesh's HIER, another block's BLCK), or, one
 * time in four, a's pyramid and quantiser parameters replaced by b's. Returns the size. */
static inline size_t fuzz_cross_stream(const uint8_t *a, size_t na, const uint8_t *b,
                                       size_t nb, uint8_t *out, size_t max, unsigned seed)
{
    fuzz_rng r = {seed * 2246822519u | 1};
    size_t m = na < max ? na : max;
    memcpy(out, a, m);
    fuzz_parts pa, pb;
    fuzz_parts_get(&pa, a, na);
    fuzz_parts_get(&pb, b, nb);
    long i = fuzz_pick(&pa, a, 0, &r), j = -1;
    if (i >= 0 && m == na && fuzz_next(&r, 4) == 0) {
        if (pa.hs >= FUZZ_CODER_MIX_TO + 4 && pb.hs >= FUZZ_CODER_MIX_TO + 4)
            memcpy(out + FUZZ_CODER_MIX_FROM, b + FUZZ_CODER_MIX_FROM,
                   FUZZ_CODER_MIX_TO - FUZZ_CODER_MIX_FROM);
    } else if (i >= 0 && m == na && pb.n) {
        size_t same = 0;
        for (size_t q = 0; q < pb.n; q++)
            same += !memcmp(b + pb.c[q].at, a + pa.c[i].at, 4);
        size_t pick = fuzz_next(&r, (uint32_t)(same ? same : pb.n));
        for (size_t q = 0; q < pb.n && j < 0; q++)
            if ((!same || !memcmp(b + pb.c[q].at, a + pa.c[i].at, 4)) && !pick--)
                j = (long)q;
        size_t at = pa.c[i].at, old = RPL_CHUNK_OVERHEAD + pa.c[i].len;
        size_t len = RPL_CHUNK_OVERHEAD + pb.c[j].len;
        size_t got = fuzz_splice(out, m, max, at, old, b + pb.c[j].at, len);
        if (got) {
            m = got;
            if (memcmp(out + at, "INDX", 4))
                fuzz_shift_index(out, m, at + old, (int64_t)len - (int64_t)old);
        }
    }
    free(pa.c);
    free(pb.c);
    fuzz_repair_crcs(out, m);
    return m;
}

#endif /* RPL_LIBFUZZER */

#endif
