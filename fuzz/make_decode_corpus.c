/* Writes the seed corpora of the decoder's fuzz targets from the synthetic animations of
 * tests/synth.h. Run after a format change:
 *     build/fuzz/make_decode_corpus fuzz/corpus
 * The output is checked in (the golden_* and repro_* seeds beside it are added by hand).
 * - decode/ (fuzz_decode) and decode_stream/ (fuzz_decode_stream: 4 split bytes first, none
 *   and a cycle): small valid streams covering every block kind (random access on the HIER
 *   hierarchy, random access with its own hierarchy, seamless with either weight source),
 *   codec v3 and its v2 and v1 forms, one to several levels, keyframe intervals, a long-term
 *   lag, one and two components, open and closed meshes, texture coordinates, both
 *   relaxation rules the encoder writes, every subdivision start, a meta chunk; truncations
 *   of some. Variants: "_v2", the stream converted to codec v2 (a v3 stream with one
 *   random-access block codes the same frames as v2: its coder block loses
 *   block_iframe_ratio), and "_v1" from that (a static v2 stream's blocks are v1's but for
 *   their 4 head bytes and the version); "_raw", its MESH and HIER payloads (and the blocks'
 *   own hierarchies) rewritten in their first forms with their zstd frames stored as raw
 *   blocks, so that a mutation lands on the varints themselves instead of in an
 *   entropy-coded frame (where almost every change is a zstd error); the cases with "_raw"
 *   are encoded without texture coordinates, which only the coded MESH form holds. Every
 *   variant must decode to exactly its base stream's frames, and the set must hold every
 *   block kind and weight source and v1; else the program fails. sphere12x20_f6 is
 *   tests/golden/sphere-v3.rpl's case (the goldens are copied in by hand as golden_*). The
 *   cases without _v2 / _v1 variants are streams of the encoder's coder version (codec v6
 *   since it was made; the seeds checked in before are v5, kept as they are: the decoder
 *   reads both) at the default latency (P-frames
 *   in windows: windows of every length up to the block's, a lag-limited window, windows in
 *   seamless and own-hierarchy blocks, windows of 4 with bands in either basis, windows
 *   of 8 whose band 0 has a learned basis, and tetrahedra riding a sphere whose first
 *   vertices take codec v6's virtual neighbours; one codec v7 stream, windows of 8 whose
 *   detail bands have learned bases too; one codec v8 stream, its steps shaped per vertex;
 *   two codec v9 streams, the window contexts of v9: "_v9"),
 *   the
 *   others v3 (latency 0).
 * - mesh_payload/: the MESH payloads of those streams, plain and stored.
 * - hier_payload/: 4 mesh bytes + HIER payloads of rpl_decimate() hierarchies of the grids
 *   fuzz_hier_payload builds (fuzz_grid.h): the first form plain and stored, the coded form.
 * - roundtrip/: fuzz_roundtrip control bytes for each hierarchy mode and block start. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <zstd.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/bytes.h"
#include "common/codec.h"
#include "common/container.h"
#include "common/crc32c.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "fuzz_grid.h"
#include "fuzz_repair.h"
#include "synth.h"

static const char *g_dir;
static int g_bad;

static void put(const char *kind, const char *name, const char *suffix, const uint8_t *pre,
                size_t npre, const uint8_t *d, size_t n)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", g_dir, kind);
    mkdir(path, 0777); /* an existing folder is fine */
    snprintf(path, sizeof path, "%s/%s/%s%s", g_dir, kind, name, suffix);
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(pre, 1, npre, f) != npre || fwrite(d, 1, n, f) != n || fclose(f)) {
        fprintf(stderr, "cannot write %s\n", path);
        g_bad = 1;
    }
}

/* A growable byte buffer. */
typedef struct buf {
    uint8_t *d;
    size_t n, cap;
} buf;

static void add(buf *b, const void *p, size_t n)
{
    if (b->n + n > b->cap) {
        b->cap = 2 * (b->n + n) + 256;
        b->d = realloc(b->d, b->cap);
        if (!b->d) {
            fprintf(stderr, "out of memory\n");
            exit(1);
        }
    }
    memcpy(b->d + b->n, p, n);
    b->n += n;
}

static void add32(buf *b, uint32_t v)
{
    uint8_t t[4];
    rpl_store_le32(t, v);
    add(b, t, 4);
}

/* Appends the zstd frame z[0..n) (the rest of a payload) stored: one frame of raw blocks with
 * the same content (RFC 8878: single segment, 4-byte content size, blocks of at most
 * 128 KiB). */
static int store_frame(const uint8_t *z, size_t n, buf *out)
{
    unsigned long long cs = ZSTD_getFrameContentSize(z, n);
    if (cs == ZSTD_CONTENTSIZE_UNKNOWN || cs == ZSTD_CONTENTSIZE_ERROR || cs > UINT32_MAX)
        return -1;
    uint8_t *c = malloc(cs ? (size_t)cs : 1);
    if (!c || ZSTD_decompress(c, (size_t)cs, z, n) != cs) {
        free(c);
        return -1;
    }
    static const uint8_t magic[5] = {0x28, 0xb5, 0x2f, 0xfd, 0xa0}; /* FCS 4 bytes, single */
    add(out, magic, sizeof magic);
    add32(out, (uint32_t)cs);
    size_t at = 0;
    do {
        size_t k = cs - at < 131072 ? (size_t)cs - at : 131072;
        uint32_t h = (uint32_t)(k << 3) | (at + k == cs); /* raw block, last flag */
        uint8_t t[3] = {(uint8_t)h, (uint8_t)(h >> 8), (uint8_t)(h >> 16)};
        add(out, t, 3);
        add(out, c + at, k);
        at += k;
    } while (at < cs);
    free(c);
    return 0;
}

/* How a stream is rewritten: its payloads in their first (zstd) forms and stored, its
 * header made v2 (a v3 stream with one random-access block: the two versions then code the
 * same frames, docs/bitstream.md "Codec v3"), or its blocks made v1 (a static v2 stream). */
enum { TO_RAW, TO_V2, TO_V1 };

/* Appends HIER payload p[0..n) (either form, read against mesh m) in the first form with its
 * zstd frame stored. */
static int store_hier(const uint8_t *p, size_t n, const rpl_stream_mesh *m, buf *out)
{
    rpl_hierarchy h;
    uint8_t *f = NULL;
    size_t fn = 0;
    if (rpl_payload_hier_read(&h, NULL, p, n, m->mesh.tris, m->mesh.ntris, m->mesh.nverts, NULL))
        return -1;
    int st = rpl_payload_hier_write_form(&h, 0, &f, &fn);
    rpl_hierarchy_free(&h);
    if (st == RPL_OK && fn >= 4) {
        add(out, f, 4);
        st = store_frame(f + 4, fn - 4, out);
    }
    free(f);
    return st ? -1 : 0;
}

/* Appends MESH payload p[0..n) in the first form with its zstd frame stored, and reads it
 * into *m (for the hierarchies after it); -1 when the mesh has what only the coded form
 * holds (texture coordinates, polygons, a vertex order of its own). */
static int store_mesh(const uint8_t *p, size_t n, rpl_stream_mesh *m, buf *out)
{
    uint8_t *f = NULL;
    size_t fn = 0;
    if (rpl_payload_mesh_read(m, NULL, p, n, NULL, NULL))
        return -1;
    if (m->mesh.tri_uvs || m->mesh.npolys != m->mesh.ntris || m->vertex_ids ||
        (m->flags & RPL_MESH_FLAG_RENUMBERED) ||
        rpl_payload_mesh_write_form(&m->mesh, 0, &f, &fn, NULL) || fn < 9) {
        free(f);
        return -1;
    }
    add(out, f, 9);
    int st = store_frame(f + 9, fn - 9, out);
    free(f);
    return st;
}

/* The stream s[0..n) rewritten chunk by chunk into out; the INDX offsets are set to where its
 * BLCK chunks now start and the CRCs recomputed. */
static int rewrite(const uint8_t *s, size_t n, int how, buf *out)
{
    size_t hs = fuzz_header_size(s, n), len;
    if (!hs)
        return -1;
    out->n = 0;
    const unsigned ver = s[RPL_HEADER_FIXED_SIZE];
    if (how == TO_V2) { /* the coder block without block_iframe_ratio (its last 8 bytes) */
        if (ver != 3 || (s[72] | s[73] << 8) != RPL_CODER_BLOCK_SIZE_V3)
            return -1;
        add(out, s, RPL_HEADER_FIXED_SIZE + RPL_CODER_BLOCK_SIZE_V2);
        add(out, s + RPL_HEADER_FIXED_SIZE + RPL_CODER_BLOCK_SIZE_V3,
            hs - RPL_HEADER_FIXED_SIZE - RPL_CODER_BLOCK_SIZE_V3);
        out->d[10] = (uint8_t)(hs - 8), out->d[11] = (uint8_t)((hs - 8) >> 8);
        out->d[72] = RPL_CODER_BLOCK_SIZE_V2, out->d[73] = 0;
        out->d[RPL_HEADER_FIXED_SIZE] = 2;
    } else {
        add(out, s, hs);
    }
    if (how == TO_V1)
        out->d[RPL_HEADER_FIXED_SIZE] = 1;
    uint32_t nlevels = 0, nrandom = 0;
    uint64_t blocks[4096];
    size_t nb = 0, indx = 0;
    rpl_stream_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    int bad = 0;
    uint32_t largest = 0; /* the largest payload written: format 1.1's header field */
    for (size_t off = hs; !bad && fuzz_chunk_at(s, n, off, &len);
         off += RPL_CHUNK_OVERHEAD + len) {
        const uint8_t *p = s + off + 8;
        buf pl = {NULL, 0, 0};
        int own = 0;
        if (!memcmp(s + off, "HIER", 4))
            nlevels = rpl_load_le32(p) & 255; /* the coded form: L + 256 */
        if (!memcmp(s + off, "BLCK", 4)) {
            if (nb == 4096)
                return -1;
            blocks[nb++] = out->n;
            own = ver >= 2 && p[12] == RPL_BLCK_OWN;
            nrandom += ver < 2 || p[12] != RPL_BLCK_SEAMLESS;
            if (how == TO_V1 && (ver != 2 || p[12] != RPL_BLCK_STREAM))
                bad = 1; /* only static v2 streams convert */
            if (how == TO_V2 && nrandom > 1)
                bad = 1;
        }
        const size_t bs = own ? rpl_blck_size(nlevels, 2) : 0;
        if (!memcmp(s + off, "INDX", 4))
            indx = out->n;
        if (how == TO_RAW && !memcmp(s + off, "MESH", 4)) {
            bad = store_mesh(p, len, &mesh, &pl) < 0;
        } else if (how == TO_RAW && (!memcmp(s + off, "HIER", 4) || (own && bs < len))) {
            add(&pl, p, bs);
            bad = store_hier(p + bs, len - bs, &mesh, &pl) < 0;
        } else if (how == TO_V1 && !memcmp(s + off, "BLCK", 4)) {
            add(&pl, p, 12); /* block, first frame, frames; no kind, weights, zeros */
            add(&pl, p + RPL_BLCK_HEAD_SIZE, len - RPL_BLCK_HEAD_SIZE);
        } else {
            add(&pl, p, len);
        }
        add(out, s + off, 4);
        add32(out, (uint32_t)pl.n);
        if (pl.n > largest)
            largest = (uint32_t)pl.n;
        if (pl.n)
            add(out, pl.d, pl.n);
        add32(out, 0); /* CRC below */
        free(pl.d);
    }
    rpl_stream_mesh_free(&mesh);
    if (bad)
        return -1;
    if (indx && rpl_load_le32(out->d + indx + 8) == nb)
        for (size_t b = 0; b < nb; b++)
            rpl_store_le64(out->d + indx + 8 + 4 + 16 * b + 8, blocks[b]);
    /* a format-1.1 header announces the largest chunk (after the coder block; in 1.2 the
     * size announcement follows it, unchanged: the same pyramids): the rewritten payloads
     * (the first MESH and HIER forms are larger) change it */
    const size_t lat = RPL_HEADER_FIXED_SIZE + (size_t)(out->d[72] | out->d[73] << 8);
    if (out->d[9] >= 1 && lat + 8 <= (size_t)(out->d[10] | out->d[11] << 8))
        rpl_store_le32(out->d + lat, largest);
    fuzz_repair_crcs(out->d, out->n);
    return 0;
}

/* Decodes s in one piece: RPL_END and the CRC-32C of its frames in *crc, or a negative code. */
static int decode(const uint8_t *s, size_t n, uint32_t *crc)
{
    rpl_decoder *d = NULL;
    if (rpl_decoder_create(&d, NULL) < 0)
        return RPL_ERR_NOMEM;
    rpl_in_buffer in = {s, n, 0};
    float *xyz = NULL;
    size_t cap = 0;
    int st = RPL_ERR_NOMEM;
    *crc = 0;
    for (;;) {
        rpl_decoder_info info;
        if (!xyz && rpl_decoder_get_info(d, &info) == RPL_OK) {
            cap = sizeof(float) * 3 * (size_t)info.vertices;
            if (!(xyz = malloc(cap)))
                break;
        }
        st = xyz ? rpl_decoder_decode_frame(d, xyz, 12, cap) : RPL_NEED_INPUT;
        if (st == RPL_OK) {
            *crc = rpl_crc32c(*crc, xyz, cap);
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            st = rpl_decoder_finish(d);
            st = st == RPL_OK ? RPL_END : st;
            break;
        }
        if ((st = rpl_decoder_push(d, &in)) < 0)
            break;
    }
    free(xyz);
    rpl_decoder_destroy(&d);
    return st;
}

/* The block kinds (and seamless weight sources) a stream holds, as bits: 1 << kind, and
 * 8 << weights for seamless blocks; 64 for a v1 stream. */
static unsigned kinds_of(const uint8_t *s, size_t n)
{
    size_t hs = fuzz_header_size(s, n), len;
    unsigned k = 0;
    for (size_t off = hs; hs && fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len)
        if (!memcmp(s + off, "BLCK", 4)) {
            if (s[RPL_HEADER_FIXED_SIZE] == 1)
                k |= 64;
            else if (len >= 16) {
                const uint8_t kind = s[off + 8 + 12], weights = s[off + 8 + 13];
                k |= 1u << kind | (kind == RPL_BLCK_SEAMLESS ? 8u << weights : 0);
            }
        }
    return k;
}

static const uint8_t one[4] = {0, 0, 0, 0}, splits[4] = {7, 0, 13, 64};

/* Writes a variant of a base stream (decode/ and decode_stream/) after checking that it
 * decodes to the base's frames. */
static void put_variant(const char *name, const char *suffix, const buf *v, uint32_t crc)
{
    uint32_t got = 0;
    int st = decode(v->d, v->n, &got);
    if (st != RPL_END || got != crc) {
        fprintf(stderr, "%s%s: decodes to %d, frames CRC %08x (the base: %08x)\n", name,
                suffix, st, got, crc);
        g_bad = 1;
        return;
    }
    char suf[64];
    put("decode", name, suffix, NULL, 0, v->d, v->n);
    snprintf(suf, sizeof suf, "%s_one", suffix);
    put("decode_stream", name, suf, one, 4, v->d, v->n);
}

/* The MESH payload of a stream (mesh_payload/), unless an earlier stream had the same. */
static void put_mesh(const char *name, const char *suffix, const uint8_t *s, size_t n)
{
    static uint32_t seen[64];
    static int nseen;
    size_t hs = fuzz_header_size(s, n), len;
    for (size_t off = hs; hs && fuzz_chunk_at(s, n, off, &len); off += RPL_CHUNK_OVERHEAD + len) {
        if (memcmp(s + off, "MESH", 4))
            continue;
        uint32_t c = rpl_crc32c(0, s + off, 8 + len);
        for (int i = 0; i < nseen; i++)
            if (seen[i] == c)
                return;
        if (nseen < 64)
            seen[nseen++] = c;
        put("mesh_payload", name, suffix, NULL, 0, s + off + 8, len);
    }
}

typedef struct stream_case {
    const char *name;
    int shape; /* 0 grid, 1 sphere, 2 two components, 3 morph, 4 riders (a = the riders) */
    unsigned a, b, frames, keyint;
    int adaptive; /* 0 static, else 1 + the block start (RPL_BLOCK_START_*) */
    int lag;      /* long_term_lag: 0 off (these short clips have no loop to find) */
    int rule, start, even_first, sweeps; /* -1: the default */
    int variants; /* 1: _v2 and _v1, 2: _raw, 4: truncations, 8: no plain, _v2, _v1 (golden) */
    unsigned latency; /* 0: the default's (or 0 for the v3 cases: variants 1 or 8) */
    double step;      /* 0: 2e-3 */
    unsigned learn;   /* window_basis: band 0's learned basis, its most vectors (0 off) */
    unsigned learn_detail; /* window_basis_detail: the detail bands' (0 off; else codec v7) */
    unsigned shaped;       /* shape_alpha4: per-vertex steps (0 off; else codec v8) */
    unsigned ctx;          /* window_ctx: codec v9's window contexts (0: the older ones) */
} stream_case;

static void stream_seeds(unsigned *kinds, uint64_t *other_basis, uint64_t *learned,
                         uint64_t *learned_detail)
{
    static const stream_case cases[] = {
        {"grid2x2_f1", 0, 2, 2, 1, 0, 0, 0, -1, -1, -1, -1, 4, 0, 0, 0, 0, 0, 0},
        {"grid4x3_f5", 0, 4, 3, 5, 0, 0, 0, -1, -1, -1, -1, 1 | 4, 0, 0, 0, 0, 0, 0},
        {"grid6x5_f4_k2", 0, 6, 5, 4, 2, 0, 0, -1, -1, -1, -1, 2 | 4, 0, 0, 0, 0, 0, 0},
        {"sphere4x6_f3", 1, 4, 6, 3, 0, 0, 0, -1, -1, -1, -1, 2 | 4, 0, 0, 0, 0, 0, 0},
        {"two3_f2", 2, 3, 0, 2, 0, 0, 0, -1, -1, -1, -1, 1 | 2 | 4, 0, 0, 0, 0, 0, 0},
        {"grid8x6_f6_k3", 0, 8, 6, 6, 3, 0, 0, -1, -1, -1, -1, 4, 0, 0, 0, 0, 0, 0},
        {"grid7x6_f8_lag3_evenrow", 0, 7, 6, 8, 0, 0, 3, -1, 1, -1, -1, 1 | 2, 0, 0, 0, 0, 0, 0},
        {"sphere6x8_f4_gss_cluster", 1, 6, 8, 4, 0, 0, 0, 0, 0, 0, 3, 2, 0, 0, 0, 0, 0, 0},
        /* windows of the lag (3) with long-term prediction in them */
        {"grid7x6_f12_lag3_window", 0, 7, 6, 12, 0, 0, 3, -1, -1, -1, -1, 4, 0, 0, 0, 0, 0, 0},
        /* tests/golden/sphere-v3.rpl's case (golden_v3) */
        {"sphere12x20_f6", 1, 12, 20, 6, 0, 0, 0, -1, -1, -1, -1, 1 | 2 | 8, 0, 0, 0, 0, 0, 0},
        /* the time-varying hierarchy: transitions, own hierarchies, both weight sources */
        {"morph12x16_f4_seamless", 3, 12, 16, 4, 0, 1, 0, -1, -1, -1, -1, 2 | 4, 0, 0, 0, 0, 0, 0},
        {"morph12x16_f5_last_k3", 3, 12, 16, 5, 3, 2, 0, -1, -1, -1, -1, 4, 0, 0, 0, 0, 0, 0},
        {"morph12x16_f3_iframe", 3, 12, 16, 3, 0, 3, 0, -1, -1, -1, -1, 2, 0, 0, 0, 0, 0, 0},
        {"morph12x14_f3_last_gss_propagate", 3, 12, 14, 3, 0, 2, 0, 0, 3, 1, 5, 2,
         0, 0, 0, 0, 0, 0},
        {"two4_f6_own_k3", 2, 4, 0, 6, 3, 3, 0, -1, 1, -1, -1, 2, 0, 0, 0, 0, 0, 0},
        /* codec v5's basis bin at both values (windows of 4: bands in the basis their mode
         * does not have in v4; test_window_basis's case) */
        {"sphere12x20_f45_w4_basis", 1, 12, 20, 45, 0, 0, 0, -1, -1, -1, -1, 0,
         4, 4e-3, 0, 0, 0, 0},
        /* band 0's learned basis in some windows of 8 (test_window_learned's case) */
        {"morph12x20_f40_w8_learned", 3, 12, 20, 40, 0, 0, 0, -1, -1, -1, -1, 0,
         8, 1e-3, 8, 0, 0, 0},
        /* codec v6's virtual neighbours: 6 tetrahedra riding a sphere of 6 x 8 (the first
         * vertex of each has no earlier neighbour on the coarsest level), windows of 4 in
         * random-access blocks of 6 */
        {"riders6_f12_w4_k6", 4, 6, 8, 12, 6, 0, 0, -1, -1, -1, -1, 4, 4, 2e-3, 0, 0, 0, 0},
        /* codec v7: detail bands' learned bases in some windows of 8 as well
         * (test_window_learned_detail's case) */
        {"morph12x20_f40_w8_learned_v7", 3, 12, 20, 40, 0, 0, 0, -1, -1, -1, -1, 0, 8, 1e-3, 8,
         8, 0, 0},
        /* codec v8: steps shaped per vertex (alpha 1/2) in windows of 8, random-access
         * blocks of 20 (test_shaped_steps' case) */
        {"morph12x20_f40_w8_k20_shaped_v8", 3, 12, 20, 40, 20, 0, 0, -1, -1, -1, -1, 0, 8,
         1e-3, 0, 0, 2, 0},
        /* codec v9: the window contexts (two rates, the detail signs by the neighbours') in
         * windows of 8 with both learned bases, random-access blocks of 20; and the riders
         * (detail coefficients without earlier neighbours) in windows of 4 */
        {"morph12x20_f40_w8_k20_ctx_v9", 3, 12, 20, 40, 20, 0, 0, -1, -1, -1, -1, 0, 8, 1e-3,
         8, 8, 0, 1},
        {"riders6_f12_w4_k6_v9", 4, 6, 8, 12, 6, 0, 0, -1, -1, -1, -1, 4, 4, 2e-3, 0, 0, 0, 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const stream_case *c = &cases[i];
        rpl_anim a;
        int st = c->shape == 0   ? synth_grid(&a, c->a, c->b, c->frames)
                 : c->shape == 1 ? synth_sphere(&a, c->a, c->b, c->frames)
                 : c->shape == 3 ? synth_morph(&a, c->a, c->b, c->frames)
                 : c->shape == 4 ? synth_riders(&a, 6, c->b, c->a, c->frames)
                                 : synth_two_components(&a, c->a, c->frames);
        if (st) {
            g_bad = 1;
            return;
        }
        if (c->variants & 2) { /* the first MESH form, stored in _raw, holds no uvs */
            free(a.mesh.uvs);
            free(a.mesh.tri_uvs);
            a.mesh.uvs = NULL;
            a.mesh.tri_uvs = NULL;
            a.mesh.nuvs = 0;
        }
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = c->step > 0 ? c->step : 2e-3;
        p.keyframe_interval = c->keyint;
        p.long_term_lag = c->lag;
        p.window_basis = c->learn;
        p.window_basis_detail = c->learn_detail;
        p.shape_alpha4 = c->shaped;
        p.window_ctx = c->ctx;
        /* codec v5's windows (the default latency) but where the case is converted to v2 and
         * v1 or is the v3 golden's: those are v3 streams (latency 0) */
        p.latency = c->variants & (1 | 8)  ? 0
                    : c->latency           ? c->latency
                                           : RPL_ENCODER_DEFAULT_LATENCY;
        if (c->rule >= 0)
            p.relax_rule = (uint8_t)c->rule;
        if (c->start >= 0)
            p.sweep_start = (uint8_t)c->start;
        if (c->even_first >= 0)
            p.even_first = (uint8_t)c->even_first;
        if (c->sweeps >= 0)
            p.gs_sweeps = (uint32_t)c->sweeps;
        if (c->adaptive) {
            p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
            p.block_start = (uint8_t)(c->adaptive - 1);
            p.block_threshold = 0.001;
            p.min_block = 1;
            p.adapt_first_level = 0;
            /* every proposal taken: trials would refuse most cuts of these short
             * animations and keep random-access blocks on the stream's hierarchy */
            p.block_trial = 0;
        }
        if (i == 0)
            p.metadata = "source=make_decode_corpus\n";
        uint8_t *d = NULL;
        size_t n = 0;
        rpl_diag dg;
        rpl_diag_clear(&dg);
        uint32_t crc = 0;
        rpl_encode_stats es;
        if (rpl_encode_anim(&a, &p, &d, &n, &es, &dg) || decode(d, n, &crc) != RPL_END) {
            fprintf(stderr, "%s: %s\n", c->name, dg.message);
            g_bad = 1;
            rpl_anim_free(&a);
            continue;
        }
        *kinds |= kinds_of(d, n);
        *other_basis += es.other_basis_bands;
        *learned += es.learned_basis_windows;
        *learned_detail += es.learned_detail_bands;
        if (!(c->variants & 8)) { /* else the stream is a golden one */
            put("decode", c->name, "", NULL, 0, d, n);
            put("decode_stream", c->name, "_one", one, 4, d, n);
            put("decode_stream", c->name, "_splits", splits, 4, d, n);
            put_mesh(c->name, "", d, n);
        }
        buf v = {NULL, 0, 0}, w = {NULL, 0, 0};
        if (c->variants & 1) { /* v3 -> v2 -> v1 */
            buf v2 = {NULL, 0, 0};
            if (rewrite(d, n, TO_V2, &v2) < 0 || rewrite(v2.d, v2.n, TO_V1, &v) < 0) {
                fprintf(stderr, "%s: no v2 / v1 form\n", c->name);
                g_bad = 1;
            } else {
                *kinds |= kinds_of(v.d, v.n);
                if (!(c->variants & 8)) {
                    put_variant(c->name, "_v2", &v2, crc);
                    put_variant(c->name, "_v1", &v, crc);
                }
                if ((c->variants & 2) && rewrite(v.d, v.n, TO_RAW, &w) == 0)
                    put_variant(c->name, "_v1_raw", &w, crc);
            }
            free(v2.d);
        }
        if (c->variants & 2) {
            if (rewrite(d, n, TO_RAW, &w) < 0) {
                fprintf(stderr, "%s: no stored form\n", c->name);
                g_bad = 1;
            } else {
                put_variant(c->name, "_raw", &w, crc);
                put_mesh(c->name, "_raw", w.d, w.n);
            }
        }
        if (c->variants & 4) {
            size_t cuts[3] = {20, n / 2, n - 1};
            for (int k = 0; k < 3; k++) {
                char suf[32];
                snprintf(suf, sizeof suf, "_cut%zu", cuts[k]);
                put("decode", c->name, suf, NULL, 0, d, cuts[k]);
                snprintf(suf, sizeof suf, "_cut%zu_s", cuts[k]);
                put("decode_stream", c->name, suf, splits, 4, d, cuts[k]);
            }
        }
        free(v.d);
        free(w.d);
        free(d);
        rpl_anim_free(&a);
    }
}

/* HIER payloads of the grids fuzz_hier_payload reads against: w x h, extra unreferenced
 * vertices, holes (the target's two bytes), the hierarchy decimated on that very mesh. */
static void hier_seeds(void)
{
    static const unsigned grids[][4] = {{5, 4, 0, 0}, {9, 9, 2, 0}, {17, 12, 0, 0},
                                        {12, 10, 1, 0}, {10, 8, 0, 5}, {16, 16, 3, 9}};
    for (size_t i = 0; i < sizeof grids / sizeof grids[0]; i++) {
        const unsigned w = grids[i][0], h = grids[i][1], extra = grids[i][2], holes = grids[i][3];
        const uint32_t nv = w * h + extra;
        uint32_t *tris = malloc(sizeof(uint32_t) * 6 * (w - 1) * (h - 1));
        float *xyz = malloc(sizeof(float) * 3 * nv);
        if (!tris || !xyz) {
            g_bad = 1;
            return;
        }
        uint32_t nt = fuzz_grid_tris(tris, w, h, holes);
        fuzz_grid_positions(xyz, w, nv);
        rpl_hierarchy hr;
        rpl_decimate_params dp;
        rpl_decimate_default_params(&dp);
        dp.min_vertices = 4;
        dp.remove_fraction = 0.5; /* more levels */
        uint8_t *pl = NULL;
        size_t n = 0;
        if (rpl_decimate(&hr, tris, nt, nv, xyz, &dp, NULL, NULL) ||
            rpl_payload_hier_write_form(&hr, 0, &pl, &n)) {
            fprintf(stderr, "grid %ux%u: no hierarchy\n", w, h);
            g_bad = 1;
        } else {
            const uint8_t pre[4] = {(uint8_t)((w - 2) | extra << 4),
                                    (uint8_t)((h - 2) | holes << 4), 0, 0};
            char name[64];
            snprintf(name, sizeof name, "dec%ux%u_extra%u_holes%u", w, h, extra, holes);
            put("hier_payload", name, "", pre, 4, pl, n);
            buf st = {NULL, 0, 0};
            add(&st, pl, 4);
            if (store_frame(pl + 4, n - 4, &st) == 0)
                put("hier_payload", name, "_raw", pre, 4, st.d, st.n);
            else
                g_bad = 1;
            free(st.d);
            uint8_t *cp = NULL; /* the coded form (common/hiercode.h) */
            size_t cn = 0;
            if (rpl_payload_hier_write_form(&hr, 1, &cp, &cn) == RPL_OK)
                put("hier_payload", name, "_coded", pre, 4, cp, cn);
            else
                g_bad = 1;
            free(cp);
            rpl_hierarchy_free(&hr);
        }
        free(pl);
        free(tris);
        free(xyz);
    }
}

/* fuzz_roundtrip's control bytes: shape, frames and hierarchy flags, step, keyframes and
 * lag, lambda and deviation; then a few displacement bytes. */
static void roundtrip_seeds(void)
{
    static const struct {
        const char *name;
        size_t n;
        uint8_t b[8];
    } seeds[] = {
        {"rt_static_grid_k3_lag2", 8, {0x12, 0x05, 0x03, 0x83, 0x48, 0x10, 0xf0, 0x05}},
        {"rt_static_sphere_lag3", 6, {0x10, 0x07, 0x05, 0xc0, 0x20, 0x08}},
        {"rt_static_two_k2", 6, {0x05, 0x04, 0x02, 0x42, 0x33, 0x81}},
        {"rt_seamless_grid", 7, {0x1b, 0x0f, 0x04, 0x40, 0x24, 0x30, 0xd0}},
        {"rt_seamless_last_sphere", 7, {0x0d, 0x1f, 0x06, 0x44, 0x11, 0x7f, 0x80}},
        {"rt_iframe_two_k3", 6, {0x0b, 0x2f, 0x03, 0x43, 0x51, 0x22}},
        {"rt_teleport_first1_grid", 8, {0x21, 0xcf, 0x05, 0x40, 0x42, 0x90, 0x10, 0x70}},
    };
    for (size_t i = 0; i < sizeof seeds / sizeof seeds[0]; i++)
        put("roundtrip", seeds[i].name, "", NULL, 0, seeds[i].b, seeds[i].n);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
        return 2;
    }
    g_dir = argv[1];
    unsigned kinds = 0;
    uint64_t other_basis = 0, learned = 0, learned_detail = 0;
    stream_seeds(&kinds, &other_basis, &learned, &learned_detail);
    hier_seeds();
    roundtrip_seeds();
    /* every block kind, both weight sources, v1 */
    const unsigned want = 1u << RPL_BLCK_STREAM | 1u << RPL_BLCK_OWN | 1u << RPL_BLCK_SEAMLESS |
                          8u << RPL_WEIGHTS_LAST_FRAME | 8u << RPL_WEIGHTS_REFERENCE | 64;
    if ((kinds & want) != want) {
        fprintf(stderr, "the streams miss block kinds: have %#x, want %#x\n", kinds, want);
        g_bad = 1;
    }
    if (!other_basis) { /* codec v5's basis bin at 1 where v4 has 0 and the reverse */
        fprintf(stderr, "no window band in the other basis\n");
        g_bad = 1;
    }
    if (!learned) { /* codec v5's learned basis of band 0 */
        fprintf(stderr, "no window with a learned basis\n");
        g_bad = 1;
    }
    if (!learned_detail) { /* codec v7's learned bases of the detail bands */
        fprintf(stderr, "no detail band with a learned basis\n");
        g_bad = 1;
    }
    return g_bad;
}
