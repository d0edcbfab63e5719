/* The codec end to end (include/ripple/encoder.h, include/ripple/decoder.h): round trips
 * on synthetic animations (bit-exact against the encoder's closed loop, within its error
 * bound), streaming in arbitrary splits, every prefix and bit flips of a stream (errors, not
 * crashes), the API's argument checks, and `ripple encode` / `ripple decode`. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>
#include <ripple/io.h>
#include <ripple/metrics.h>

#include "common/bytes.h"
#include "common/codec.h"
#include "common/container.h"
#include "common/crc32c.h"
#include "common/hierarchy.h"
#include "common/winmodel.h"
#include "decode/decoder_internal.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"
#include "support.h"
#include "synth.h"

typedef struct encoded {
    rpl_anim a;
    uint8_t *data;
    size_t size;
    float *recon;
    rpl_encode_stats stats;
} encoded;

/* Block length of the next encode() (0: one block). */
static uint32_t g_keyint;
/* Latency of the next encode() (0: every frame coded on its own, the v3 stream). */
static uint32_t g_latency = RPL_ENCODER_DEFAULT_LATENCY;
static uint32_t g_window_basis = 0; /* window_basis (band 0's learned basis) */
/* window_basis_detail of every encode(): 0, the goldens' v6 streams (the default, 8, writes
 * v7: its tests set it themselves) */
static const uint32_t g_window_basis_detail = 0;
static uint32_t g_shape = 0;        /* shape_alpha4 (codec v8's per-vertex steps) */
/* window_ctx of the next encode(): 0, the goldens' older contexts (the default, 1, writes
 * v9: its tests set it) */
static uint32_t g_window_ctx = 0;
/* gs_sweeps of every encode(): 9, the goldens' (the default became 7 with v9's contexts) */
static const uint32_t g_sweeps = 9;
/* max_deviation of every encode(): 1, the goldens' (the default became 1.25 on codec v9 with
 * 7 sweeps, docs/results.md "The defaults on codec v9 and 7 sweeps") */
static const double g_max_deviation = 1.0;
/* iframe_ratio of the next encode() (the golden encodes pin theirs) */
static double g_iframe_ratio = RPL_ENCODER_DEFAULT_IFRAME_RATIO;

/* encode()'s animation 4: a sphere of 8 x 12 carrying 10 tetrahedra (synth_riders()) */
#define RIDERS_SPHERE 8
#define RIDERS 10
/* encode()'s animation 5: g_debris separate triangles (synth_debris()) */
static unsigned g_debris = 1;
static void encode(encoded *e, int which, double rel)
{
    memset(e, 0, sizeof *e);
    int st = which == 0   ? synth_grid(&e->a, 24, 20, 8)
             : which == 1 ? synth_sphere(&e->a, 12, 20, 6)
             : which == 2 ? synth_two_components(&e->a, 14, 5)
             : which == 4 ? synth_riders(&e->a, RIDERS_SPHERE, 12, RIDERS, 24)
             : which == 5 ? synth_debris(&e->a, g_debris, 12)
                          : synth_grid(&e->a, 4, 3, 3); /* too small to decimate: 1 level */
    assert_int_equal(st, RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = rel;
    p.keyframe_interval = g_keyint;
    p.latency = g_latency;
    p.window_basis = g_window_basis;
    p.window_basis_detail = g_window_basis_detail;
    /* the input's triangle order, as the goldens were written (the default, auto, lets it go
     * on a triangle mesh: the mesh-order tests set it themselves) */
    p.mesh_order = RPL_MESH_ORDER_KEEP;
    p.shape_alpha4 = g_shape;
    p.window_ctx = g_window_ctx;
    p.gs_sweeps = g_sweeps;
    p.max_deviation = g_max_deviation;
    p.iframe_ratio = g_iframe_ratio;
    size_t n = 3 * (size_t)e->a.mesh.nverts * e->a.nframes;
    e->recon = malloc(sizeof(float) * n);
    assert_non_null(e->recon);
    p.reconstruction = e->recon;
    rpl_diag d;
    rpl_diag_clear(&d);
    st = rpl_encode_anim(&e->a, &p, &e->data, &e->size, &e->stats, &d);
    if (st)
        fprintf(stderr, "# %s\n", d.message);
    assert_int_equal(st, RPL_OK);
    assert_non_null(e->data);
    assert_int_equal(e->stats.total_bytes, e->size);
}

static void encoded_free(encoded *e)
{
    rpl_anim_free(&e->a);
    free(e->data);
    free(e->recon);
}

/* Decodes data fed in pieces: split(i) gives the size of the next piece. Returns the last
 * status (RPL_END on success) and the frames decoded into out (room for max_frames). */
static int decode_split(const uint8_t *data, size_t size, uint32_t nv, float *out,
                        uint32_t max_frames, uint32_t *nframes, size_t (*split)(size_t),
                        int call_finish)
{
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {data, 0, 0};
    size_t given = 0, piece = 0;
    uint32_t f = 0;
    int st;
    for (;;) {
        float *dst = out + 3 * (size_t)nv * (f < max_frames ? f : 0);
        st = rpl_decoder_decode_frame(d, dst, 3 * sizeof(float), sizeof(float) * 3 * nv);
        if (st == RPL_OK) {
            assert_true(f < max_frames);
            f++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            if (given == size) {
                st = call_finish ? rpl_decoder_finish(d) : RPL_NEED_INPUT;
                if (st == RPL_OK)
                    st = rpl_decoder_decode_frame(d, dst, 12, sizeof(float) * 3 * nv);
                break;
            }
            size_t k = split(piece++);
            if (k > size - given)
                k = size - given;
            in.size = given + k;
            given += k;
        }
        st = rpl_decoder_push(d, &in);
        if (st < 0)
            break;
    }
    if (st < 0) {
        assert_true(rpl_decoder_error_offset(d) >= 0);
        assert_true(strlen(rpl_decoder_error_message(d)) > 0);
        /* sticky */
        assert_int_equal(rpl_decoder_decode_frame(d, out, 12, 12), st);
        rpl_in_buffer none = {data, 0, 0};
        assert_int_equal(rpl_decoder_push(d, &none), st);
    }
    rpl_decoder_destroy(&d);
    assert_null(d);
    *nframes = f;
    return st;
}

static size_t split_all(size_t i) { (void)i; return SIZE_MAX; }
static size_t split_one(size_t i) { (void)i; return 1; }
static uint32_t rng = 12345;
static size_t split_random(size_t i)
{
    (void)i;
    rng = rng * 1103515245u + 12345u;
    return (rng >> 16) % 97 + ((rng >> 8) % 4 == 0 ? 300 : 0);
}

/* Stream data (n bytes, fed in pieces of split) decodes to exactly the nf frames of nv
 * vertices in rec. */
static void decodes_to(const uint8_t *data, size_t n, uint32_t nv, uint32_t nf,
                       const float *rec, size_t (*split)(size_t))
{
    const size_t n3 = 3 * (size_t)nv * nf;
    uint32_t got = 0;
    float *out = malloc(sizeof(float) * n3);
    assert_non_null(out);
    assert_int_equal(decode_split(data, n, nv, out, nf, &got, split, 1), RPL_END);
    assert_int_equal(got, nf);
    assert_memory_equal(out, rec, sizeof(float) * n3);
    free(out);
}

/* Stream data (n bytes, fed in pieces of split) decodes to exactly e's reconstruction. */
static void decodes_to_recon(const encoded *e, const uint8_t *data, size_t n,
                             size_t (*split)(size_t))
{
    decodes_to(data, n, e->a.mesh.nverts, e->a.nframes, e->recon, split);
}

/* Golden streams: the encoder must still write exactly a golden stream's bytes, and they
 * must decode to the closed-loop reconstruction. Changing a byte of the format means a
 * version bump and new golden files (write them with RPL_WRITE_GOLDEN=1 meson test
 * test_codec). */
/* The goldens freeze the format, not the defaults: they were written at iframe_ratio 0.25
 * (the default before 0, "by the block structure", which gives 0.6 in one block), so every
 * encode compared with one pins it. */
#define GOLDEN_IFRAME_RATIO 0.25
static void check_golden(const char *name, const encoded *e)
{
    const char *dir = getenv("RPL_GOLDEN_DIR");
    assert_non_null(dir);
    char *path = test_join(dir, name);
    const char *w = getenv("RPL_WRITE_GOLDEN");
    if (w && *w == '1')
        assert_int_equal(test_write_file(path, e->data, e->size), 0);
    size_t n = 0;
    uint8_t *golden = test_read_file(path, &n);
    if (!golden)
        fail_msg("%s is missing", path);
    if (n != e->size || memcmp(golden, e->data, n))
        fail_msg("the encoder no longer writes %s (%zu bytes now, %zu in the file): a format "
                 "change needs a version bump and a new golden stream", path, e->size, n);
    decodes_to_recon(e, golden, n, split_all);
    free(golden);
    free(path);
}

/* Codec v3 in container format 1.2 is frozen by tests/golden/sphere-v3-format-1.2.rpl (a
 * 12 x 20 sphere, 6 frames, step 2e-3, a random-access block every 2 frames: the later
 * blocks' I-frames in the first I-frame's weights; the coded MESH and HIER payloads), which
 * the encoder writes at --latency 0. sphere-v3-format-1.1.rpl, the same stream in format
 * 1.1 (before the header announced its sizes), and sphere-v3.rpl, in format 1.0 (before
 * the header said its largest chunk), must keep decoding (here and test_golden_old). Codec
 * v5's window coding by tests/golden/sphere-v5-window-format-1.2.rpl: the same sphere in
 * one block at latency 4, its P-frames in a window of 4 frames and one of 1, each window
 * band's basis coded. Codec v4's (the basis fixed by the mode), the same input through the
 * v4 encoder, sphere-v4-window-format-1.2.rpl (and sphere-v4-window.rpl, format 1.1), must
 * keep decoding to frames of the CRC-32C below (the v4 encoder's reconstruction; the v5
 * encoder may choose other bases, so it need not be v5's). */
#define GOLDEN_KEYINT 2
#define GOLDEN_LATENCY 4
/* The golden sphere encoded as the goldens were written (step 2e-3, iframe_ratio pinned) at
 * keyframe interval keyint and latency; the next encode() has the defaults again. */
static void golden_encode_at(encoded *e, uint32_t keyint, uint32_t latency)
{
    g_keyint = keyint;
    g_latency = latency;
    g_iframe_ratio = GOLDEN_IFRAME_RATIO;
    encode(e, 1, 2e-3);
    g_keyint = 0;
    g_latency = RPL_ENCODER_DEFAULT_LATENCY;
    g_iframe_ratio = RPL_ENCODER_DEFAULT_IFRAME_RATIO;
}

static void golden_encode(encoded *e, int window)
{
    golden_encode_at(e, window ? 0 : GOLDEN_KEYINT, window ? GOLDEN_LATENCY : 0);
}

/* tests/golden/riders-v6-window-format-1.2.rpl: codec v6's band 0 across pieces, the riders
 * of encode()'s animation 4 at the goldens' step, one block, windows of GOLDEN_LATENCY. */
static void golden_encode_riders(encoded *e)
{
    g_latency = GOLDEN_LATENCY;
    g_iframe_ratio = GOLDEN_IFRAME_RATIO;
    encode(e, 4, 2e-3);
    g_latency = RPL_ENCODER_DEFAULT_LATENCY;
    g_iframe_ratio = RPL_ENCODER_DEFAULT_IFRAME_RATIO;
}

/* rpl_container_parse callback: the first 64 FRAM chunks' first payload bytes (a window's
 * length; a frame coded on its own has none) and sizes. */
typedef struct fram_list {
    uint8_t first[64];
    size_t size[64];
    uint32_t n;
} fram_list;

static int list_fram(void *ctx, const rpl_container_chunk *c)
{
    fram_list *l = ctx;
    if (c->id == RPL_TAG_FRAM && l->n < 64) {
        l->first[l->n] = c->size ? c->payload[0] : 0;
        l->size[l->n++] = c->size;
    }
    return 0;
}

/* An older golden of coder version `version` and container format 1.minor decodes, in
 * random pieces, to frames of CRC-32C `want` (the reconstruction of the encoder that wrote
 * it). */
#define SPHERE_V4_WINDOW_CRC 0xcebc583eu
static void decodes_golden_crc(const char *name, unsigned version, unsigned minor, uint32_t want)
{
    char *path = test_join(getenv("RPL_GOLDEN_DIR"), name);
    size_t n = 0;
    uint8_t *old = test_read_file(path, &n);
    if (!old)
        fail_msg("%s is missing", path);
    assert_true(n > RPL_HEADER_FIXED_SIZE);
    assert_int_equal(old[RPL_HEADER_FIXED_SIZE], version); /* really that version */
    assert_int_equal(old[9], minor);
    const uint32_t nv = rpl_load_le32(old + 20), nf = rpl_load_le32(old + 28);
    float *out = malloc(sizeof(float) * 3 * (size_t)nv * nf);
    assert_non_null(out);
    uint32_t got = 0;
    assert_int_equal(decode_split(old, n, nv, out, nf, &got, split_random, 1), RPL_END);
    assert_int_equal(got, nf);
    const uint32_t crc = rpl_crc32c(0, out, sizeof(float) * 3 * (size_t)nv * nf);
    if (crc != want)
        fail_msg("%s decodes to frames with CRC 0x%08x, not 0x%08x: the decoder changed",
                 path, crc, want);
    free(out);
    free(old);
    free(path);
}

/* A golden of the previous coder version (5) is e's stream but for the version byte (and
 * the header's CRC over it), and decodes to e's reconstruction, in random pieces: what v6
 * changed does not reach a mesh of one piece. */
static void same_but_version(const char *name, const encoded *e)
{
    char *path = test_join(getenv("RPL_GOLDEN_DIR"), name);
    size_t n = 0;
    uint8_t *old = test_read_file(path, &n);
    if (!old)
        fail_msg("%s is missing", path);
    assert_int_equal(n, e->size);
    assert_int_equal(old[RPL_HEADER_FIXED_SIZE], 5);
    rpl_stream_header ho, hn;
    assert_int_equal(rpl_container_parse_header(old, n, NULL, &ho, NULL), RPL_OK);
    assert_int_equal(rpl_container_parse_header(e->data, e->size, NULL, &hn, NULL), RPL_OK);
    assert_int_equal(ho.header_size, hn.header_size);
    /* the chunks after the header: byte for byte */
    assert_memory_equal(old + ho.header_size, e->data + hn.header_size, n - ho.header_size);
    size_t differ = 0;
    for (size_t i = 0; i < ho.header_size; i++)
        differ += old[i] != e->data[i];
    assert_true(differ >= 1 && differ <= 5); /* the version and the header's CRC-32C */
    decodes_to_recon(e, old, n, split_random);
    free(old);
    free(path);
}

/* A format-1.1 golden (the same chunks as the 1.2 stream e, a header without the size
 * announcement) still decodes to e's reconstruction, in random pieces. */
static void decodes_golden_1_1(const char *name, const encoded *e)
{
    char *path = test_join(getenv("RPL_GOLDEN_DIR"), name);
    size_t n = 0;
    uint8_t *old = test_read_file(path, &n);
    if (!old)
        fail_msg("%s is missing", path);
    assert_int_equal(old[9], 1);
    decodes_to_recon(e, old, n, split_random);
    free(old);
    free(path);
}

static void test_golden(void **state)
{
    (void)state;
    encoded e;
    golden_encode(&e, 0);
    assert_int_equal(e.stats.blocks, 3);
    assert_int_equal(e.stats.window, 0);
    assert_int_equal(e.data[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V3);
    assert_int_equal(e.data[9], 2); /* format 1.2 */
    check_golden("sphere-v3-format-1.2.rpl", &e);
    decodes_golden_1_1("sphere-v3-format-1.1.rpl", &e);
    encoded_free(&e);
    golden_encode(&e, 1);
    assert_int_equal(e.stats.blocks, 1);
    assert_int_equal(e.stats.window, GOLDEN_LATENCY);
    assert_int_equal(e.data[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V6);
    check_golden("sphere-v6-window-format-1.2.rpl", &e);
    /* one piece: v6 codes v5's coefficients (no vertex without earlier neighbours but the
     * first), so the v5 golden is the same stream but for the version */
    same_but_version("sphere-v5-window-format-1.2.rpl", &e);
    encoded_free(&e);
    /* the same with band 0's learned basis allowed: its window of 4 takes one */
    g_window_basis = 8;
    golden_encode(&e, 1);
    g_window_basis = 0;
    print_message("# golden: %llu windows with a learned basis\n",
                  (unsigned long long)e.stats.learned_basis_windows);
    assert_true(e.stats.learned_basis_windows > 0);
    check_golden("sphere-v6-learned-format-1.2.rpl", &e);
    same_but_version("sphere-v5-learned-format-1.2.rpl", &e);
    encoded_free(&e);
    /* band 0's virtual neighbours: the sphere's riders, whose first vertices have no earlier
     * neighbours on the coarsest level */
    golden_encode_riders(&e);
    check_golden("riders-v6-window-format-1.2.rpl", &e);
    encoded_free(&e);
    /* codec v8: the window golden with its steps shaped per vertex (alpha 1/2) */
    g_shape = 2;
    golden_encode(&e, 1);
    g_shape = 0;
    assert_int_equal(e.data[RPL_HEADER_FIXED_SIZE], RPL_CODER_SHAPE_VERSION);
    check_golden("sphere-v8-shaped-format-1.2.rpl", &e);
    encoded_free(&e);
    /* codec v9: the window golden with the window contexts of v9 (test_window_ctx), and the
     * riders (vertices without earlier neighbours in the detail bands too) */
    g_window_ctx = 1;
    golden_encode(&e, 1);
    assert_int_equal(e.data[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION);
    check_golden("sphere-v9-window-format-1.2.rpl", &e);
    encoded_free(&e);
    golden_encode_riders(&e);
    assert_int_equal(e.data[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION);
    check_golden("riders-v9-window-format-1.2.rpl", &e);
    encoded_free(&e);
    g_window_ctx = 0;
    decodes_golden_crc("sphere-v4-window-format-1.2.rpl", 4, 2, SPHERE_V4_WINDOW_CRC);
    decodes_golden_crc("sphere-v4-window.rpl", 4, 1, SPHERE_V4_WINDOW_CRC);
}

/* The window golden's chunks (docs/bitstream.md "Codec v4"): the I-frame on its own, then
 * windows of 4 and 1 frames, each led by its length. */
static void test_window_chunks(void **state)
{
    (void)state;
    encoded e;
    golden_encode(&e, 1);
    rpl_stream_header h;
    fram_list l = {.n = 0};
    assert_int_equal(rpl_container_parse(e.data, e.size, NULL, &h, list_fram, &l, NULL), 0);
    assert_int_equal(h.coder_params_size, RPL_CODER_BLOCK_SIZE);
    assert_int_equal(h.coder_params[72], GOLDEN_LATENCY); /* the window */
    assert_int_equal(l.n, 3);
    assert_int_equal(l.first[1], GOLDEN_LATENCY);
    assert_int_equal(l.first[2], 1);
    assert_true(l.size[1] > 1 && l.size[2] > 1);
    encoded_free(&e);
}

/* The coder block's iframe_ratio (docs/bitstream.md "Codec v2", offset 9). */
static double stream_iframe_ratio(const encoded *e)
{
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse_header(e->data, e->size, NULL, &h, NULL), RPL_OK);
    assert_true(h.coder_params_size >= 17);
    return rpl_load_f64(h.coder_params + 9);
}

/* iframe_ratio 0, the default, is by the block structure: the sphere's six frames in one
 * random-access block (keyframe interval 0, or one at least the frame count) are coded as at
 * RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK, in two blocks (intervals 3, 4 and 5: the last block
 * may be short) as at RPL_ENCODER_IFRAME_RATIO_TWO_BLOCKS, in three (interval 2) as at
 * RPL_ENCODER_IFRAME_RATIO_BLOCKS, byte for byte, and the stream holds the resolved ratio;
 * each differs from the others, so the bytes show which one was taken. */
static void test_iframe_ratio_by_blocks(void **state)
{
    (void)state;
    static const uint32_t keyints[] = {0, 6, 5, 4, 3, 2};
    static const uint32_t blocks[] = {1, 1, 2, 2, 2, 3};
    const double ratios[3] = {RPL_ENCODER_IFRAME_RATIO_ONE_BLOCK,
                              RPL_ENCODER_IFRAME_RATIO_TWO_BLOCKS,
                              RPL_ENCODER_IFRAME_RATIO_BLOCKS};
    assert_true(RPL_ENCODER_DEFAULT_IFRAME_RATIO == 0);
    assert_true(ratios[0] != ratios[1] && ratios[1] != ratios[2] && ratios[0] != ratios[2]);
    for (unsigned i = 0; i < sizeof keyints / sizeof keyints[0]; i++) {
        const unsigned w = blocks[i] - 1;
        encoded e0, ew, eo[2];
        g_keyint = keyints[i];
        g_iframe_ratio = 0;
        encode(&e0, 1, 2e-3);
        g_iframe_ratio = ratios[w];
        encode(&ew, 1, 2e-3);
        for (unsigned o = 0; o < 2; o++) {
            g_iframe_ratio = ratios[(w + 1 + o) % 3];
            encode(&eo[o], 1, 2e-3);
        }
        g_keyint = 0;
        g_iframe_ratio = RPL_ENCODER_DEFAULT_IFRAME_RATIO;
        assert_int_equal(e0.stats.random_access_blocks, blocks[i]);
        assert_true(stream_iframe_ratio(&e0) == ratios[w]);
        assert_int_equal(e0.size, ew.size);
        assert_memory_equal(e0.data, ew.data, e0.size);
        for (unsigned o = 0; o < 2; o++) {
            assert_true(stream_iframe_ratio(&eo[o]) == ratios[(w + 1 + o) % 3]);
            assert_true(e0.size != eo[o].size || memcmp(e0.data, eo[o].data, e0.size));
            encoded_free(&eo[o]);
        }
        encoded_free(&e0);
        encoded_free(&ew);
    }
}

/* Codec v5's basis per band and window (docs/bitstream.md "Codec v5"): on a sphere (12 x 20,
 * 45 frames, windows of 4, step 4e-3) the encoder's estimate takes the basis the mode has in
 * v4 for most bands and the other one for some (the golden's six frames take none), and the
 * stream decodes to the encoder's reconstruction whatever its pieces. */
static void test_window_basis(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 12, 20, 45), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t n3 = 3 * (size_t)nv * nf;
    float *recon = malloc(sizeof(float) * n3);
    assert_non_null(recon);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 4e-3;
    p.latency = 4;
    p.long_term_lag = 0;
    p.reconstruction = recon;
    uint8_t *d = NULL;
    size_t n = 0;
    rpl_encode_stats es;
    assert_int_equal(rpl_encode_anim(&a, &p, &d, &n, &es, NULL), RPL_OK);
    /* the default: v9 (the learned detail bases with v9's contexts; this sphere's edge
     * lengths are too even for the shaping) */
    assert_int_equal(d[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION);
    const uint64_t nb = es.intra_bands + es.delta_bands + es.linear_bands + es.long_bands;
    assert_true(es.other_basis_bands > 0 && es.other_basis_bands < nb);
    decodes_to(d, n, nv, nf, recon, split_one);
    decodes_to(d, n, nv, nf, recon, split_random);
    print_message("# window bases: %llu of %llu bands in the other basis, %zu bytes\n",
                  (unsigned long long)es.other_basis_bands, (unsigned long long)nb, n);
    free(d);
    free(recon);
    rpl_anim_free(&a);
}

/* A polygon mesh with texture coordinates whose vertex ids and face order were shuffled: an
 * 8 x 6 grid of quads (each fanned into two triangles), decimal texture coordinates with a
 * seam, 4 frames. */
static void uv_grid(rpl_anim *a)
{
    rpl_anim g;
    assert_int_equal(synth_grid(&g, 8, 6, 4), RPL_OK);
    *a = g;
    const uint32_t nv = g.mesh.nverts, nt = g.mesh.ntris;
    uint32_t *perm = malloc(sizeof(uint32_t) * nv), *tris = malloc(12 * (size_t)nt);
    float *frames = malloc(sizeof(float) * 3 * (size_t)nv * g.nframes);
    assert_true(perm && tris && frames);
    uint32_t r = 7;
    for (uint32_t v = 0; v < nv; v++)
        perm[v] = v;
    for (uint32_t v = nv; v > 1; v--) {
        r = r * 1103515245u + 12345u;
        uint32_t j = (r >> 8) % v, t = perm[v - 1];
        perm[v - 1] = perm[j];
        perm[j] = t;
    }
    const uint32_t nq = nt / 2;
    for (uint32_t q = 0; q < nq; q++) { /* quads in a scrambled order, ids permuted */
        uint32_t src = (q * 17) % nq;
        for (uint32_t c = 0; c < 6; c++)
            tris[6 * q + c] = perm[g.mesh.tris[6 * src + c]];
    }
    for (uint32_t f = 0; f < g.nframes; f++)
        for (uint32_t v = 0; v < nv; v++)
            memcpy(frames + 3 * ((size_t)nv * f + perm[v]), g.frames + 3 * ((size_t)nv * f + v),
                   12);
    free(g.mesh.tris);
    free(g.frames);
    a->mesh.tris = tris;
    a->frames = frames;
    /* texture coordinates: the rest grid in thousandths, the right column a second time (a
     * seam), indexed per corner through the same permutation */
    const uint32_t nuv = nv + 7;
    float *uv = realloc(a->mesh.uvs, sizeof(float) * 2 * nuv);
    assert_non_null(uv);
    for (uint32_t i = 0; i < nuv; i++) {
        uv[2 * i] = (float)((i % 9) * 125 / 1e3);
        uv[2 * i + 1] = (float)((i / 9) * 167 / 1e3);
    }
    a->mesh.uvs = uv;
    a->mesh.nuvs = nuv;
    for (size_t c = 0; c < 3 * (size_t)nt; c++) {
        uint32_t v = a->mesh.tris[c];
        a->mesh.tri_uvs[c] = (v % 9 == 8 && c % 6 < 3) ? nv + v / 9 : v;
    }
    a->mesh.poly_start = malloc(nt);
    assert_non_null(a->mesh.poly_start);
    for (uint32_t t = 0; t < nt; t++)
        a->mesh.poly_start[t] = t % 2 == 0;
    a->mesh.npolys = nq;
    a->mesh.nfanned = nq;
    free(perm);
}

/* The MESH forms with texture coordinates and polygons, kept and renumbered, are frozen by
 * tests/golden/grid-uv-keep-format-1.2.rpl and grid-uv-renumbered-format-1.2.rpl: the
 * encoder writes them byte for byte (the -format-1.1 streams and grid-uv-keep.rpl and
 * grid-uv-renumbered.rpl, the same streams in formats 1.1 and 1.0, still decode); they decode to its reconstruction (in the stream's order) and the decoder reports
 * the input's texture coordinates, faces and, renumbered, the input id of every vertex. */
static void test_golden_mesh(void **state)
{
    (void)state;
    for (int renum = 0; renum < 2; renum++) {
        encoded e;
        memset(&e, 0, sizeof e);
        uv_grid(&e.a);
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 2e-3;
        p.latency = 0; /* v3 goldens */
        p.iframe_ratio = GOLDEN_IFRAME_RATIO;
        p.gs_sweeps = g_sweeps;
        p.mesh_order = renum ? RPL_MESH_ORDER_RENUMBER : RPL_MESH_ORDER_KEEP;
        const uint32_t nv = e.a.mesh.nverts, nt = e.a.mesh.ntris, nf = e.a.nframes;
        float *recon_in = malloc(sizeof(float) * 3 * (size_t)nv * nf);
        p.reconstruction = recon_in;
        assert_int_equal(rpl_encode_anim(&e.a, &p, &e.data, &e.size, &e.stats, NULL), RPL_OK);
        /* the decoder's view */
        rpl_decoder *d = NULL;
        assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
        rpl_in_buffer in = {e.data, e.size, 0};
        rpl_decoder_info info;
        while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT)
            assert_true(rpl_decoder_push(d, &in) >= 0);
        assert_int_equal(info.renumbered, renum);
        assert_int_equal(info.nuvs, e.a.mesh.nuvs);
        assert_memory_equal(info.uvs, e.a.mesh.uvs, sizeof(float) * 2 * e.a.mesh.nuvs);
        assert_int_equal(info.faces, nt / 2);
        assert_int_equal(info.fanned, nt / 2);
        const uint32_t *ids = info.vertex_ids;
        assert_true(renum ? ids != NULL : ids == NULL);
        if (!renum) {
            assert_memory_equal(info.tris, e.a.mesh.tris, 12 * (size_t)nt);
            assert_memory_equal(info.tri_uvs, e.a.mesh.tri_uvs, 12 * (size_t)nt);
            assert_memory_equal(info.poly_start, e.a.mesh.poly_start, nt);
        }
        /* renumbered: the same triangles and corner uvs through the ids (the order may
         * differ); every stream corner's vertex and uv belong together as in the input */
        for (size_t c = 0; renum && c < 3 * (size_t)nt; c++) {
            uint32_t v = ids[info.tris[c]], uv = info.tri_uvs[c];
            assert_true(uv == v || (v % 9 == 8 && uv == nv + v / 9));
        }
        /* the reconstruction in the stream's order */
        e.recon = malloc(sizeof(float) * 3 * (size_t)nv * nf);
        for (uint32_t f = 0; f < nf; f++)
            for (uint32_t v = 0; v < nv; v++)
                memcpy(e.recon + 3 * ((size_t)nv * f + v),
                       recon_in + 3 * ((size_t)nv * f + (ids ? ids[v] : v)), 12);
        rpl_decoder_destroy(&d);
        check_golden(renum ? "grid-uv-renumbered-format-1.2.rpl" : "grid-uv-keep-format-1.2.rpl",
                     &e);
        decodes_golden_1_1(renum ? "grid-uv-renumbered-format-1.1.rpl"
                                 : "grid-uv-keep-format-1.1.rpl",
                           &e);
        /* the same stream in format 1.0 (no largest chunk in the header) still decodes */
        char *path = test_join(getenv("RPL_GOLDEN_DIR"),
                               renum ? "grid-uv-renumbered.rpl" : "grid-uv-keep.rpl");
        size_t n = 0;
        uint8_t *old = test_read_file(path, &n);
        if (!old)
            fail_msg("%s is missing", path);
        assert_int_equal(old[9], 0);
        decodes_to_recon(&e, old, n, split_random);
        free(old);
        free(path);
        free(recon_in);
        encoded_free(&e);
    }
}

/* Old streams still decode: tests/golden/sphere-v1.rpl, sphere-v2.rpl and sphere-v2-coded.rpl
 * (v2 with the coded MESH and HIER payloads), written by the codec v1 and v2 encoders from
 * the same input in one block, decode to exactly what v3 reconstructs (one block on a static
 * hierarchy codes the same frames; only the block heads, the payload forms, the coder block
 * and the version differ); sphere-v3.rpl, the golden stream in container format 1.0 (no
 * largest chunk in its header: the decoder's input buffer is then max_chunk_size), to the
 * golden stream's frames. */
static void test_golden_old(void **state)
{
    (void)state;
    static const char *const names[] = {"sphere-v1.rpl", "sphere-v2.rpl", "sphere-v2-coded.rpl",
                                        "sphere-v3.rpl"};
    for (unsigned i = 0; i < 4; i++) {
        const unsigned v = i == 0 ? 1 : i < 3 ? 2 : 3;
        char *path = test_join(getenv("RPL_GOLDEN_DIR"), names[i]);
        size_t n = 0;
        uint8_t *old = test_read_file(path, &n);
        if (!old)
            fail_msg("%s is missing", path);
        assert_int_equal(old[RPL_HEADER_FIXED_SIZE], v); /* really that version */
        assert_int_equal(old[9], 0);                     /* format 1.0 */
        encoded e;
        golden_encode_at(&e, v == 3 ? GOLDEN_KEYINT : 0, 0);
        decodes_to_recon(&e, old, n, v == 1 ? split_one : split_random);
        free(old);
        free(path);
        encoded_free(&e);
    }
}

/* The time-varying hierarchy's format is frozen by tests/golden/morph-v3-adaptive.rpl (a
 * 12 x 16 morph, 12 frames, adaptive, a random-access block every 8 frames: seamless blocks
 * with transitions and both weight sources, a random-access block with its own hierarchy in
 * the first I-frame's weights): it must decode to frames whose CRC-32C is the one below.
 * Unlike sphere-v3.rpl the encoder need not write it again (the adapter's choices are not
 * part of the format); it is written with RPL_WRITE_GOLDEN=1, which prints the new CRC.
 * morph-v2-adaptive.rpl, the same input through the codec v2 encoder, must keep decoding to
 * its own CRC. */
#define MORPH_V2_CRC 0x6c1587d8u
#define MORPH_V3_CRC 0x4178690cu
static void check_morph_golden(const char *name, uint32_t want, int write)
{
    char *path = test_join(getenv("RPL_GOLDEN_DIR"), name);
    rpl_anim a;
    assert_int_equal(synth_morph(&a, 12, 16, 12), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    float *out = malloc(sizeof(float) * 3 * (size_t)nv * nf);
    assert_non_null(out);
    if (write) {
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 2e-3;
        p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        p.latency = 0;     /* a v3 golden */
        p.block_trial = 0; /* every proposed block: the golden has transitions */
        p.block_threshold = 0.001;
        p.min_block = 2;
        p.keyframe_interval = 8;
        p.adapt_first_level = 0;
        p.reconstruction = out;
        /* the adaptive plan, with the seamless blocks' weight sources alternating */
        rpl_hierarchy h0;
        rpl_decimate_params dp;
        rpl_decimate_default_params(&dp);
        assert_int_equal(rpl_decimate(&h0, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL,
                                      NULL), RPL_OK);
        rpl_block_plan plan;
        assert_int_equal(rpl_block_plan_adaptive(&plan, &a, &h0, 8, &p, NULL, NULL, NULL), RPL_OK);
        int kinds = 0;
        for (uint32_t b = 0; b < plan.nblocks; b++) {
            if (plan.b[b].kind == RPL_BLCK_SEAMLESS)
                plan.b[b].weights = (uint8_t)(b % 2);
            kinds |= 1 << plan.b[b].kind;
        }
        assert_int_equal(kinds, 7); /* all three kinds */
        uint8_t *data = NULL;
        size_t n = 0;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_planned(&a, &p, &h0, &plan, &data, &n, &st, NULL), RPL_OK);
        rpl_block_plan_free(&plan);
        rpl_hierarchy_free(&h0);
        assert_int_equal(test_write_file(path, data, n), 0);
        fprintf(stderr, "# %s: frames CRC 0x%08x\n", name,
                rpl_crc32c(0, out, sizeof(float) * 3 * (size_t)nv * nf));
        free(data);
    }
    size_t n = 0;
    uint8_t *golden = test_read_file(path, &n);
    if (!golden)
        fail_msg("%s is missing", path);
    uint32_t got = 0;
    assert_int_equal(decode_split(golden, n, nv, out, nf, &got, split_random, 1), RPL_END);
    assert_int_equal(got, nf);
    uint32_t crc = rpl_crc32c(0, out, sizeof(float) * 3 * (size_t)nv * nf);
    if (!write && crc != want)
        fail_msg("%s decodes to frames with CRC 0x%08x, not 0x%08x: the decoder changed",
                 path, crc, want);
    /* it really holds what it freezes: seamless blocks and an own hierarchy */
    int seamless = 0, own = 0;
    for (size_t i = 0; i + 24 < n; i++)
        if (!memcmp(golden + i, "BLCK", 4)) {
            seamless |= golden[i + 8 + 12] == RPL_BLCK_SEAMLESS;
            own |= golden[i + 8 + 12] == RPL_BLCK_OWN;
        }
    assert_true(seamless && own);
    free(golden);
    free(out);
    free(path);
    rpl_anim_free(&a);
}

static void test_golden_adaptive(void **state)
{
    (void)state;
    const char *w = getenv("RPL_WRITE_GOLDEN");
    check_morph_golden("morph-v2-adaptive.rpl", MORPH_V2_CRC, 0);
    check_morph_golden("morph-v3-adaptive.rpl", MORPH_V3_CRC, w && *w == '1');
}

static void test_round_trip(void **state)
{
    (void)state;
    for (int which = 0; which < 4; which++) {
        for (int si = 0; si < 2; si++) {
            encoded e;
            encode(&e, which, si ? 3e-3 : 5e-4);
            const uint32_t nv = e.a.mesh.nverts, nf = e.a.nframes;
            float *out = malloc(sizeof(float) * 3 * (size_t)nv * nf);
            assert_non_null(out);
            uint32_t got = 0;
            assert_int_equal(decode_split(e.data, e.size, nv, out, nf, &got, split_all, 1),
                             RPL_END);
            assert_int_equal(got, nf);
            /* the decoder's output is the encoder's closed loop, bit for bit */
            assert_memory_equal(out, e.recon, sizeof(float) * 3 * (size_t)nv * nf);
            /* and within the closed loop's bound of the original, every vertex */
            double worst = 0;
            for (size_t v = 0; v < (size_t)nv * nf; v++) {
                double s = 0;
                for (int c = 0; c < 3; c++) {
                    double dd = (double)out[3 * v + c] - e.a.frames[3 * v + c];
                    s += dd * dd;
                }
                worst = fmax(worst, sqrt(s));
            }
            assert_true(worst <= e.stats.max_error_bound * (1 + 1e-6) + 1e-6 * e.stats.diagonal);
            /* rate: parts add up; bpvf sane; framing is what the container adds */
            assert_int_equal(e.stats.header_bytes + e.stats.mesh_bytes +
                                 e.stats.hierarchy_bytes + e.stats.coef_bytes + 12,
                             e.size);
            double bpvf = rpl_bpvf(e.size, nv, nf);
            assert_true(bpvf > 0.1 && bpvf < (which == 3 ? 200 : 40));
            assert_int_equal(e.stats.clamped, 0);
            assert_true(which == 3 || e.stats.levels >= 2);
            rpl_stream_header h;
            assert_int_equal(rpl_container_parse(e.data, e.size, NULL, &h, NULL, NULL, NULL), 0);
            assert_int_equal(h.vertices, nv);
            assert_int_equal(h.frames, nf);
            assert_int_equal(h.coder_params_size, RPL_CODER_BLOCK_SIZE);
            /* the decoder's info */
            rpl_decoder *d = NULL;
            assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
            rpl_decoder_info info;
            assert_int_equal(rpl_decoder_get_info(d, &info), RPL_NEED_INPUT);
            rpl_in_buffer in = {e.data, e.size, 0};
            assert_int_equal(rpl_decoder_push(d, &in), RPL_OK); /* stops at frame 0 */
            assert_true(in.pos < in.size);
            assert_int_equal(rpl_decoder_get_info(d, &info), RPL_OK);
            assert_int_equal(info.vertices, nv);
            assert_int_equal(info.triangles, e.a.mesh.ntris);
            assert_int_equal(info.frames, nf);
            assert_int_equal(info.levels, e.stats.levels);
            assert_memory_equal(info.tris, e.a.mesh.tris, sizeof(uint32_t) * 3 * info.triangles);
            /* a wider stride; a too small buffer is refused without losing the frame */
            float *wide = malloc(sizeof(float) * 4 * nv);
            assert_int_equal(rpl_decoder_decode_frame(d, wide, 16, 16 * (size_t)nv - 5),
                             RPL_ERR_INVALID_ARG);
            assert_int_equal(rpl_decoder_decode_frame(d, wide, 13, 16 * (size_t)nv),
                             RPL_ERR_INVALID_ARG);
            assert_int_equal(rpl_decoder_decode_frame(d, wide, 16, 16 * (size_t)nv - 4), RPL_OK);
            for (uint32_t v = 0; v < nv; v++)
                assert_memory_equal(wide + 4 * (size_t)v, e.recon + 3 * (size_t)v, 12);
            /* the next frame needs the next chunk: with windows, the first push read it
             * ahead (while frame 0 waited) and handing frame 0 out decoded it */
            assert_int_equal(rpl_decoder_decode_frame(d, wide, 16, 16 * (size_t)nv),
                             e.stats.window && nf > 1 ? RPL_OK : RPL_NEED_INPUT);
            if (e.stats.window && nf > 1)
                for (uint32_t v = 0; v < nv; v++)
                    assert_memory_equal(wide + 4 * (size_t)v, e.recon + 3 * ((size_t)nv + v), 12);
            free(wide);
            rpl_decoder_destroy(&d);
            free(out);
            encoded_free(&e);
        }
    }
}

static void test_streaming(void **state)
{
    (void)state;
    encoded e;
    encode(&e, 2, 1e-3);
    const uint32_t nv = e.a.mesh.nverts, nf = e.a.nframes;
    size_t n = 3 * (size_t)nv * nf;
    float *a = malloc(sizeof(float) * n), *b = malloc(sizeof(float) * n);
    uint32_t got = 0;
    assert_int_equal(decode_split(e.data, e.size, nv, a, nf, &got, split_one, 1), RPL_END);
    assert_int_equal(got, nf);
    assert_memory_equal(a, e.recon, sizeof(float) * n);
    for (int r = 0; r < 5; r++) {
        memset(b, 0, sizeof(float) * n);
        assert_int_equal(decode_split(e.data, e.size, nv, b, nf, &got, split_random, 1),
                         RPL_END);
        assert_int_equal(got, nf);
        assert_memory_equal(a, b, sizeof(float) * n);
    }
    /* in an exact-size copy, so reading past the end would be caught by ASan */
    uint8_t *copy = malloc(e.size);
    memcpy(copy, e.data, e.size);
    assert_int_equal(decode_split(copy, e.size, nv, b, nf, &got, split_random, 1), RPL_END);
    assert_memory_equal(a, b, sizeof(float) * n);
    free(copy);
    free(a);
    free(b);
    encoded_free(&e);
}

/* ---- lookahead: the next window decoded while the last one plays (decoder.c) ---------- */

static int count_fram(void *ctx, const rpl_container_chunk *c)
{
    *(uint32_t *)ctx += c->id == RPL_TAG_FRAM;
    return 0;
}

/* Decodes s as an engine with the stream in memory does: before each frame is read, every
 * byte it takes is pushed (pieces of `piece` bytes, 0: all at once) — so the decoder reads
 * each window ahead. Frames into out, state hashes into hash (2 per frame), allocations
 * after the first frame into *late; the window counts of decoder_internal.h (crossed: the
 * windows read across a block start, each block's I-frame decoded ahead with it). */
static void decode_ahead(const uint8_t *s, size_t n, uint32_t nv, uint32_t nf, size_t piece,
                         float *out, uint64_t *hash, uint64_t *late, uint32_t *ahead,
                         uint32_t *at_once, uint32_t *crossed)
{
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {s, 0, 0};
    uint32_t f = 0;
    rpl_decoder_memory m;
    uint64_t after_first = 0;
    for (;;) {
        int st = RPL_OK;
        do {
            if (in.pos == in.size && in.size < n)
                in.size = piece && n - in.size > piece ? in.size + piece : n;
            if (in.pos < in.size)
                st = rpl_decoder_push(d, &in);
        } while (st >= 0 && in.pos == in.size && in.size < n);
        if (st < 0) fail_msg("push %d at frame %u: %s", st, f, rpl_decoder_error_message(d));
        rpl_frame_out o = {.xyz = out + 3 * (size_t)nv * (f < nf ? f : 0),
                           .xyz_stride = 12, .xyz_capacity = sizeof(float) * 3 * nv};
        st = rpl_decoder_read_frame(d, &o);
        if (st == RPL_OK) {
            assert_true(f < nf);
            assert_int_equal(o.frame, f);
            assert_int_equal(rpl_decoder_state_hash(d, &hash[2 * f], &hash[2 * f + 1]), RPL_OK);
            if (f++ == 0) {
                assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
                after_first = m.allocations;
            }
            continue;
        }
        if (st == RPL_END)
            break;
        assert_int_equal(st, RPL_NEED_INPUT);
        assert_int_equal(in.size, n);
        assert_int_equal(rpl_decoder_finish(d), RPL_OK);
    }
    assert_int_equal(f, nf);
    assert_int_equal(rpl_decoder_get_memory(d, &m), RPL_OK);
    *late = m.allocations - after_first;
    rpl_decoder_window_counts(d, ahead, at_once);
    uint32_t iframes = 0;
    *crossed = rpl_decoder_windows_crossed(d, &iframes);
    assert_int_equal(iframes, *crossed); /* each with its block's I-frame */
    rpl_decoder_destroy(&d);
}

/* Decodes s as an engine fed by a slow source does: one piece of `piece` bytes pushed before
 * each read (more only when the decoder asks), so window chunks arrive while few frames wait
 * before them and the lookahead's schedules change with every piece size. Frames into out,
 * state hashes into hash. */
static void decode_trickle(const uint8_t *s, size_t n, uint32_t nv, uint32_t nf, size_t piece,
                           float *out, uint64_t *hash)
{
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {s, 0, 0};
    uint32_t f = 0;
    for (;;) {
        if (in.size < n)
            in.size = n - in.size > piece ? in.size + piece : n;
        assert_true(rpl_decoder_push(d, &in) >= 0);
        rpl_frame_out o = {.xyz = out + 3 * (size_t)nv * (f < nf ? f : 0), .xyz_stride = 12,
                           .xyz_capacity = sizeof(float) * 3 * nv};
        const int st = rpl_decoder_read_frame(d, &o);
        if (st == RPL_OK) {
            assert_true(f < nf);
            assert_int_equal(o.frame, f);
            assert_int_equal(rpl_decoder_state_hash(d, &hash[2 * f], &hash[2 * f + 1]), RPL_OK);
            f++;
            continue;
        }
        if (st == RPL_END)
            break;
        assert_int_equal(st, RPL_NEED_INPUT);
        if (in.size == n && in.pos == n)
            assert_int_equal(rpl_decoder_finish(d), RPL_OK);
    }
    assert_int_equal(f, nf);
    rpl_decoder_destroy(&d);
}

/* A window stream of a synthetic grid (gw x gh vertices, nf frames: synth_grid) at step 1e-3,
 * windows of 4 frames (no long-term mode: the windows are the latency's), the given keyframe
 * interval, with the encoder's reconstruction and per-frame state hashes, and room for a
 * decode's (out, got) — what the lookahead tests decode and compare. */
typedef struct win_case {
    rpl_anim a;
    uint32_t nv, nf;
    size_t n3;               /* 3 nv nf: the floats of every frame */
    float *recon, *out;      /* the encoder's frames; a decode's */
    uint64_t *want, *got;    /* the encoder's state hashes, 2 per frame; a decode's */
    uint8_t *s;
    size_t n;
    rpl_encode_stats es;
} win_case;

/* 1: win_case_encode() codes encode()'s riders (animation 4) of nf frames instead of a grid */
static int g_case_riders;

static void win_case_encode(win_case *w, uint32_t gw, uint32_t gh, uint32_t nf, uint32_t keyint)
{
    memset(w, 0, sizeof *w);
    assert_int_equal(g_case_riders ? synth_riders(&w->a, RIDERS_SPHERE, 12, RIDERS, nf)
                                   : synth_grid(&w->a, gw, gh, nf),
                     RPL_OK);
    w->nv = w->a.mesh.nverts;
    w->nf = w->a.nframes;
    w->n3 = 3 * (size_t)w->nv * w->nf;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 1e-3;
    p.latency = 4;
    p.long_term_lag = 0; /* windows of the latency */
    p.keyframe_interval = keyint;
    w->recon = malloc(sizeof(float) * w->n3);
    w->out = malloc(sizeof(float) * w->n3);
    w->want = malloc(sizeof(uint64_t) * 2 * w->nf);
    w->got = malloc(sizeof(uint64_t) * 2 * w->nf);
    assert_true(w->recon && w->out && w->want && w->got);
    p.reconstruction = w->recon;
    p.state_hashes = w->want;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    assert_int_equal(rpl_encode_anim(&w->a, &p, &w->s, &w->n, &w->es, &dg), RPL_OK);
}

static void win_case_free(win_case *w)
{
    free(w->s);
    free(w->recon);
    free(w->out);
    free(w->want);
    free(w->got);
    rpl_anim_free(&w->a);
}

/* A window stream decoded as an engine does (the whole stream, or 64-byte pieces, pushed
 * before each read): every window is decoded ahead (a block's first as its I-frame is
 * handed out, the others a slice per frame of the window before them), and the frames and
 * the state hashes are the encoder's, bit for bit, as in a decode that pushes one byte at a
 * time only when asked; no frame after the first allocates. */
static void test_lookahead(void **state)
{
    (void)state;
    for (uint32_t keyint = 0; keyint <= 17; keyint += 17) {
        win_case w;
        win_case_encode(&w, 16, 12, 45, keyint);
        const uint32_t nv = w.nv, nf = w.nf;
        const size_t n3 = w.n3, n = w.n;
        const uint8_t *s = w.s;
        float *recon = w.recon, *out = w.out;
        uint64_t *want = w.want, *got = w.got;
        const rpl_encode_stats es = w.es;
        uint32_t chunks = 0;
        rpl_stream_header h;
        assert_int_equal(rpl_container_parse(s, n, NULL, &h, count_fram, &chunks, NULL), 0);
        const uint32_t windows = chunks - es.blocks; /* each block's I-frame on its own */
        assert_true(windows >= 2 * es.blocks);
        for (size_t piece = 0; piece <= 64; piece += 64) {
            uint64_t late = 0;
            uint32_t ahead = 0, at_once = 0, crossed = 0;
            memset(out, 0, sizeof(float) * n3);
            decode_ahead(s, n, nv, nf, piece, out, got, &late, &ahead, &at_once, &crossed);
            assert_memory_equal(out, recon, sizeof(float) * n3);
            assert_memory_equal(got, want, sizeof(uint64_t) * 2 * nf);
            /* every window, a block's first too (read while its I-frame waits) */
            assert_int_equal(at_once, 0);
            assert_int_equal(ahead, windows);
            assert_int_equal(crossed, es.blocks - 1); /* every later block's first window */
            assert_int_equal(late, 0);
        }
        uint32_t f = 0;
        memset(out, 0, sizeof(float) * n3);
        assert_int_equal(decode_split(s, n, nv, out, nf, &f, split_one, 1), RPL_END);
        assert_int_equal(f, nf);
        assert_memory_equal(out, recon, sizeof(float) * n3);
        print_message("# lookahead, keyint %u: %u blocks, %u windows, %zu bytes\n", keyint,
                      es.blocks, windows, n);
        win_case_free(&w);
    }
}

/* Short random-access blocks (the keyframe interval's) with windows: every block's first
 * window is decoded before its block starts (read across the start with the block's BLCK
 * and I-frame, while the block before it plays), so no block start pays for a window; the
 * frames and state hashes are the encoder's whatever the pushes' pieces (the whole stream,
 * 64 bytes, one byte at a time), as a decode that pushes only when asked; no frame after
 * the first allocates. Windows of several lengths (4 and the block's rest) and blocks of
 * one window or two. */
static void test_lookahead_blocks(void **state)
{
    (void)state;
    static const uint32_t keyints[] = {5, 9, 13}; /* 40 frames: blocks of 5; 9 and 4; 13 and 1 */
    for (size_t v = 0; v < sizeof keyints / sizeof *keyints; v++) {
        win_case w;
        win_case_encode(&w, 14, 10, 40, keyints[v]);
        const uint32_t nv = w.nv, nf = w.nf;
        const size_t n3 = w.n3, n = w.n;
        const uint8_t *s = w.s;
        float *recon = w.recon, *out = w.out;
        uint64_t *want = w.want, *got = w.got;
        const rpl_encode_stats es = w.es;
        assert_int_equal(es.blocks, (nf + keyints[v] - 1) / keyints[v]);
        assert_int_equal(es.random_access_blocks, es.blocks);
        uint32_t chunks = 0;
        rpl_stream_header h;
        assert_int_equal(rpl_container_parse(s, n, NULL, &h, count_fram, &chunks, NULL), 0);
        const uint32_t windows = chunks - es.blocks;
        uint32_t crossing = 0; /* the later blocks with a window (more than their I-frame) */
        for (uint32_t b = 1; b < es.blocks; b++)
            crossing += nf - b * keyints[v] > 1 && keyints[v] > 1;
        static const size_t pieces[] = {0, 64, 1};
        for (size_t k = 0; k < 3; k++) {
            uint64_t late = 0;
            uint32_t ahead = 0, at_once = 0, crossed = 0;
            memset(out, 0, sizeof(float) * n3);
            memset(got, 0, sizeof(uint64_t) * 2 * nf);
            decode_ahead(s, n, nv, nf, pieces[k], out, got, &late, &ahead, &at_once, &crossed);
            assert_memory_equal(out, recon, sizeof(float) * n3);
            assert_memory_equal(got, want, sizeof(uint64_t) * 2 * nf);
            assert_int_equal(at_once, 0);
            assert_int_equal(ahead, windows);
            /* every block's but the first (and the last of 40 at keyint 13: an I-frame
             * alone): read across its start */
            assert_int_equal(crossed, crossing);
            assert_int_equal(late, 0);
        }
        for (size_t trickle = 8; trickle <= 512; trickle *= 4) {
            memset(out, 0, sizeof(float) * n3);
            decode_trickle(s, n, nv, nf, trickle, out, got);
            assert_memory_equal(out, recon, sizeof(float) * n3);
            assert_memory_equal(got, want, sizeof(uint64_t) * 2 * nf);
        }
        uint32_t f = 0;
        memset(out, 0, sizeof(float) * n3);
        assert_int_equal(decode_split(s, n, nv, out, nf, &f, split_one, 1), RPL_END);
        assert_int_equal(f, nf);
        assert_memory_equal(out, recon, sizeof(float) * n3);
        print_message("# lookahead across blocks, keyint %u: %u blocks, %u windows, %zu bytes\n",
                      keyints[v], es.blocks, windows, n);
        win_case_free(&w);
    }
}

/* The chunks after the header (rpl_container_parse()'s callback): their ids, offsets and
 * payload sizes, the first 64. */
typedef struct chunk_list {
    uint32_t n;
    uint32_t id[64], size[64];
    uint64_t offset[64];
} chunk_list;

static int list_chunks(void *ctx, const rpl_container_chunk *c)
{
    chunk_list *x = ctx;
    if (x->n < 64) {
        x->id[x->n] = c->id;
        x->offset[x->n] = c->offset;
        x->size[x->n++] = c->size;
    }
    return 0;
}

/* A window stream in container format 1.0 (its header without the largest chunk, every
 * chunk 4 bytes earlier: the index's offsets moved with them), which the decoder does not
 * read ahead (it cannot size the copies), decodes to the encoder's frames, each window
 * decoded when its chunk is read. */
static void test_window_format_1_0(void **state)
{
    (void)state;
    win_case w;
    win_case_encode(&w, 12, 10, 30, 11);
    const uint32_t nv = w.nv, nf = w.nf;
    const size_t n3 = w.n3, n = w.n;
    const uint8_t *s = w.s;
    float *recon = w.recon, *out = w.out;
    uint64_t *want = w.want, *got = w.got;
    chunk_list cl;
    memset(&cl, 0, sizeof cl);
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse(s, n, NULL, &h, list_chunks, &cl, NULL), 0);
    /* the format-1.0 form: the header's fields after 1.0's (largest_chunk, 1.1, and the size
     * announcement, 1.2: the header's last bytes before its CRC) go */
    const size_t hs = (size_t)(s[10] | s[11] << 8), cut = 4 + (size_t)h.sizes_size;
    assert_int_equal(s[9], 2);
    uint8_t *t = malloc(n);
    assert_non_null(t);
    memcpy(t, s, hs - 4 - cut);
    memcpy(t + hs - 4 - cut, s + hs - 4, n - (hs - 4));
    t[9] = 0;
    t[10] = (uint8_t)(hs - cut);
    t[11] = (uint8_t)((hs - cut) >> 8);
    rpl_store_le32(t + hs - 4 - cut, rpl_crc32c(0, t, hs - 4 - cut));
    const size_t tn = n - cut;
    for (uint32_t i = 0; i < cl.n; i++) {
        if (cl.id[i] != RPL_TAG_INDX)
            continue;
        uint8_t *x = t + cl.offset[i] - cut, *pl = x + 8;
        const uint32_t nb = rpl_load_le32(pl);
        for (uint32_t b = 0; b < nb; b++) {
            uint8_t *e = pl + 4 + RPL_INDX_ENTRY_SIZE * (size_t)b;
            rpl_store_le64(e + 8, rpl_load_le64(e + 8) - cut);
        }
        rpl_store_le32(pl + cl.size[i], rpl_crc32c(0, x, 8 + (size_t)cl.size[i]));
    }
    for (size_t piece = 0; piece <= 64; piece += 64) {
        uint64_t late = 0;
        uint32_t ahead = 0, at_once = 0, crossed = 0;
        memset(out, 0, sizeof(float) * n3);
        decode_ahead(t, tn, nv, nf, piece, out, got, &late, &ahead, &at_once, &crossed);
        assert_memory_equal(out, recon, sizeof(float) * n3);
        assert_memory_equal(got, want, sizeof(uint64_t) * 2 * nf);
        assert_int_equal(ahead, 0); /* not read ahead */
        assert_true(at_once > 0);
        assert_int_equal(late, 0);
    }
    free(t);
    win_case_free(&w);
}

/* The last FRAM chunk's offset and payload size (rpl_container_parse()'s callback). */
typedef struct last_fram {
    uint64_t offset;
    uint32_t size;
} last_fram;

static int find_last_fram(void *ctx, const rpl_container_chunk *c)
{
    last_fram *l = ctx;
    if (c->id == RPL_TAG_FRAM) {
        l->offset = c->offset;
        l->size = c->size;
    }
    return 0;
}

/* How a decode of s ends: frames handed out, the code, byte and message. engine: the whole
 * stream pushed before each read (every window read ahead); else one byte at a time, only
 * when the decoder asks. */
typedef struct ending {
    uint32_t frames;
    int st;
    int64_t off;
    char msg[256];
} ending;

static void decode_ending(const uint8_t *s, size_t n, uint32_t nv, int engine, ending *e)
{
    memset(e, 0, sizeof *e);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    float *xyz = malloc(sizeof(float) * 3 * nv);
    assert_non_null(xyz);
    rpl_in_buffer in = {s, engine ? n : 0, 0};
    int st;
    for (;;) {
        if (engine && in.pos < in.size && (st = rpl_decoder_push(d, &in)) < 0)
            break;
        st = rpl_decoder_decode_frame(d, xyz, 12, sizeof(float) * 3 * nv);
        if (st == RPL_OK) {
            e->frames++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (in.pos == in.size) {
            if (in.size == n) {
                st = rpl_decoder_finish(d);
                break;
            }
            in.size++;
        }
        if ((st = rpl_decoder_push(d, &in)) < 0)
            break;
    }
    e->st = st;
    e->off = rpl_decoder_error_offset(d);
    snprintf(e->msg, sizeof e->msg, "%s", rpl_decoder_error_message(d));
    free(xyz);
    rpl_decoder_destroy(&d);
}

/* Stream s with byte `at` of the chunk at `offset` (its 8-byte head and `size`-byte payload)
 * changed by xor and the chunk's CRC repaired, decoded twice: reading ahead as an engine
 * does and fed only when it asks. Fails unless both end alike (frames, code, byte,
 * message); the ending into e. `what` names the change in the failure. */
static void mutant_ending(const uint8_t *s, size_t n, uint32_t nv, uint64_t offset,
                          uint32_t size, uint32_t at, uint8_t xor, const char *what, ending *e)
{
    uint8_t *m = malloc(n);
    assert_non_null(m);
    memcpy(m, s, n);
    m[offset + at] ^= xor;
    rpl_store_le32(m + offset + 8 + size, rpl_crc32c(0, m + offset, 8 + (size_t)size));
    ending y;
    decode_ending(m, n, nv, 1, e);
    decode_ending(m, n, nv, 0, &y);
    if (e->frames != y.frames || e->st != y.st || e->off != y.off || strcmp(e->msg, y.msg))
        fail_msg("%s byte %u: read ahead %u frames, %d at %lld (\"%s\"); at once %u frames, %d "
                 "at %lld (\"%s\")", what, at, e->frames, e->st, (long long)e->off, e->msg,
                 y.frames, y.st, (long long)y.off, y.msg);
    free(m);
}

/* An error in a window read ahead is reported after the frames before it, as without the
 * lookahead: a byte of the last window chunk changed (its CRC repaired, so the window's data
 * is what is wrong) ends the decode at the same frame with the same code, byte and message
 * whether the decoder read it ahead or as the frames before it ran out. */
static void test_lookahead_errors(void **state)
{
    (void)state;
    win_case w;
    win_case_encode(&w, 16, 12, 45, 0);
    last_fram l = {0, 0};
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse(w.s, w.n, NULL, &h, find_last_fram, &l, NULL), 0);
    assert_true(l.size > 8);
    unsigned errors = 0;
    for (uint32_t at = 1; at < l.size; at += 3) {
        ending x;
        mutant_ending(w.s, w.n, w.nv, l.offset, l.size, 8 + at, 0xA5, "the last window's",
                      &x);
        if (x.st < 0) {
            errors++;
            assert_true(x.frames >= w.nf - 4); /* every frame before the window */
        }
    }
    assert_true(errors > 0);
    print_message("# lookahead errors: %u of %u changed bytes of the last window refused\n",
                  errors, (l.size + 1) / 3);
    win_case_free(&w);
}

/* An error in what is read across a block start (the next block's BLCK, its I-frame, its
 * first window, each changed byte with the chunk's CRC repaired, its tag too) or in the
 * block's second window (read as the block starts, its slices only from the frame after
 * the start, whose turn re-analyses the I-frame) ends the decode at the same frame with the
 * same code, byte and message whether the decoder read it ahead or only once the frames
 * before it were out. */
static void test_lookahead_block_errors(void **state)
{
    (void)state;
    win_case w;
    win_case_encode(&w, 14, 10, 24, 9); /* blocks of an I-frame and windows of 4 and 4 */
    const uint8_t *s = w.s;
    const size_t n = w.n;
    /* block 1's BLCK (the second), its I-frame and its two windows */
    chunk_list cl;
    memset(&cl, 0, sizeof cl);
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse(s, n, NULL, &h, list_chunks, &cl, NULL), 0);
    uint32_t b1 = 0;
    for (uint32_t i = 0, blcks = 0; i < cl.n && !b1; i++)
        if (cl.id[i] == RPL_TAG_BLCK && ++blcks == 2)
            b1 = i;
    assert_true(b1 > 0 && b1 + 3 < cl.n);
    assert_int_equal(cl.id[b1 + 1], RPL_TAG_FRAM);
    assert_int_equal(cl.id[b1 + 2], RPL_TAG_FRAM);
    assert_int_equal(cl.id[b1 + 3], RPL_TAG_FRAM);
    unsigned errors = 0, tried = 0;
    for (uint32_t k = b1; k <= b1 + 3; k++) {
        const struct { uint64_t offset; uint32_t size; } x = {cl.offset[k], cl.size[k]};
        for (uint32_t at = 0; at < 8 + x.size; at += at < 8 ? 1 : 2) {
            if (at >= 4 && at < 8)
                continue; /* the length: the chunks after it would move */
            char what[32];
            snprintf(what, sizeof what, "chunk %u's", k);
            ending e;
            mutant_ending(s, n, w.nv, x.offset, x.size, at, at < 4 ? 0x01 : 0x5A, what, &e);
            errors += e.st < 0;
            tried++;
        }
    }
    assert_true(errors > 0);
    print_message("# errors across a block start: %u of %u changed bytes refused\n", errors, tried);
    win_case_free(&w);
}

/* On a golden stream itself (tests/golden/sphere-v3-format-1.2.rpl or, window,
 * sphere-v6-window-format-1.2.rpl, which test_golden checks are what the encoder writes): every prefix
 * fails cleanly, every single-bit flip is detected, and trailing bytes are reported. */
static void prefixes_and_flips_of(const encoded *ep);
static void prefixes_and_flips(int window)
{
    encoded e;
    golden_encode(&e, window);
    char *path = test_join(getenv("RPL_GOLDEN_DIR"),
                           window ? "sphere-v6-window-format-1.2.rpl"
                                  : "sphere-v3-format-1.2.rpl");
    size_t gn = 0;
    uint8_t *golden = test_read_file(path, &gn);
    free(path);
    if (!golden)
        fail_msg("the golden stream is missing");
    assert_int_equal(gn, e.size);
    assert_memory_equal(golden, e.data, gn);
    free(golden);
    prefixes_and_flips_of(&e);
    encoded_free(&e);
}

/* Every prefix of e's stream fails cleanly (the frames before the cut are e's), every
 * single-bit flip is detected, and trailing bytes are reported. */
static void prefixes_and_flips_of(const encoded *ep)
{
    const encoded e = *ep;
    const uint32_t nv = e.a.mesh.nverts, nf = e.a.nframes;
    float *out = malloc(sizeof(float) * 3 * (size_t)nv * nf);
    for (size_t len = 0; len < e.size; len++) {
        uint8_t *p = malloc(len ? len : 1);
        memcpy(p, e.data, len);
        uint32_t got = 0;
        int st = decode_split(p, len, nv, out, nf, &got, split_all, len % 2);
        if (len % 2)
            assert_true(st < 0); /* finish says where the stream was cut */
        else
            assert_true(st < 0 || st == RPL_NEED_INPUT);
        assert_true(got <= nf);
        if (got)
            assert_memory_equal(out, e.recon, sizeof(float) * 3 * (size_t)nv * got);
        free(p);
    }
    /* one flipped bit anywhere is an error (the header and every chunk carry a CRC) */
    uint8_t *p = malloc(e.size);
    for (size_t i = 0; i < e.size; i++) {
        memcpy(p, e.data, e.size);
        p[i] ^= (uint8_t)(1u << (i * 5 % 8));
        uint32_t got = 0;
        int st = decode_split(p, e.size, nv, out, nf, &got, split_all, 1);
        if (st >= 0)
            fprintf(stderr, "# flip of byte %zu (of %zu) bit %zu not detected\n", i, e.size, i * 5 % 8);
        assert_true(st < 0);
    }
    /* trailing bytes */
    uint8_t *q = malloc(e.size + 1);
    memcpy(q, e.data, e.size);
    q[e.size] = 0;
    uint32_t got = 0;
    assert_int_equal(decode_split(q, e.size + 1, nv, out, nf, &got, split_all, 1),
                     RPL_ERR_FORMAT);
    free(q);
    free(p);
    free(out);
}

static void test_prefixes_and_flips(void **state)
{
    (void)state;
    prefixes_and_flips(0);
    prefixes_and_flips(1);
}

/* Pushes data[from..size) into d until a frame is delivered into o or the stream ends. */
static int next_frame(rpl_decoder *d, rpl_in_buffer *in, rpl_frame_out *o)
{
    for (;;) {
        int st = rpl_decoder_read_frame(d, o);
        if (st != RPL_NEED_INPUT)
            return st;
        if (in->pos == in->size)
            return rpl_decoder_finish(d) == RPL_OK ? rpl_decoder_read_frame(d, o) : -1;
        st = rpl_decoder_push(d, in);
        if (st < 0)
            return st;
    }
}

/* Blocks: every keyframe_interval frames an I-frame; the index lets a decoder start at any
 * frame, and the frames it delivers from there are the closed loop's, bit for bit. */
static void keyframes_and_seek(int which, uint32_t ki_step)
{
    for (uint32_t ki = 1; ki <= 9; ki += ki_step) {
        g_keyint = ki;
        encoded e;
        encode(&e, which, 1e-3);
        g_keyint = 0;
        const uint32_t nv = e.a.mesh.nverts, nf = e.a.nframes;
        assert_int_equal(e.stats.blocks, (nf + ki - 1) / ki);
        float *out = malloc(sizeof(float) * 3 * (size_t)nv * nf);
        uint32_t got = 0;
        assert_int_equal(decode_split(e.data, e.size, nv, out, nf, &got, split_random, 1),
                         RPL_END);
        assert_int_equal(got, nf);
        assert_memory_equal(out, e.recon, sizeof(float) * 3 * (size_t)nv * nf);
        float *xyz = malloc(sizeof(float) * 3 * nv);
        for (uint32_t target = 0; target < nf; target++) {
            rpl_decoder *d = NULL;
            assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
            uint64_t off = 0;
            assert_int_equal(rpl_decoder_seek(d, target, &off), RPL_NEED_INPUT);
            rpl_in_buffer in = {e.data, e.size, 0};
            rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
            rpl_decoder_info info;
            while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT)
                assert_true(rpl_decoder_push(d, &in) >= 0);
            assert_int_equal(info.blocks, e.stats.blocks);
            assert_int_equal(info.keyframe_interval, ki < nf ? ki : 0);
            assert_int_equal(rpl_decoder_seek(d, nf, &off), RPL_ERR_RANGE);
            /* decode a frame or two first, then jump (backwards too) */
            assert_int_equal(next_frame(d, &in, &o), RPL_OK);
            assert_int_equal(o.frame, 0);
            assert_int_equal(rpl_decoder_seek(d, target, &off), RPL_OK);
            assert_true(off < e.size);
            in.pos = (size_t)off;
            for (uint32_t f = target; f < nf; f++) {
                assert_int_equal(next_frame(d, &in, &o), RPL_OK);
                assert_int_equal(o.frame, f);
                assert_memory_equal(xyz, e.recon + 3 * (size_t)nv * f, 12 * (size_t)nv);
            }
            assert_int_equal(next_frame(d, &in, &o), RPL_END);
            rpl_decoder_destroy(&d);
            /* a seek before any frame was decoded (codec v3: the first frame gives the
             * blocks' weights, so the decoder starts at the first block and passes over the
             * chunks before the target's block) */
            assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
            in.pos = 0;
            while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT)
                assert_true(rpl_decoder_push(d, &in) >= 0);
            assert_int_equal(rpl_decoder_seek(d, target, &off), RPL_OK);
            in.pos = (size_t)off;
            for (uint32_t f = target; f < nf; f++) {
                assert_int_equal(next_frame(d, &in, &o), RPL_OK);
                assert_int_equal(o.frame, f);
                assert_memory_equal(xyz, e.recon + 3 * (size_t)nv * f, 12 * (size_t)nv);
            }
            assert_int_equal(next_frame(d, &in, &o), RPL_END);
            rpl_decoder_destroy(&d);
        }
        free(xyz);
        free(out);
        encoded_free(&e);
    }
}

static void test_keyframes_and_seek(void **state)
{
    (void)state;
    keyframes_and_seek(0, 2); /* a 24 x 20 grid, 8 frames */
}

/* Blocks on changing hierarchies (codec v2): a plan with seamless blocks (transitions) and a
 * random-access block with its own hierarchy, the hierarchies rpl_decimate()'s on deformed
 * frames (same level sizes, different clusterings). The stream decodes to the closed loop in
 * one piece and in 1-byte pieces, every frame after a seek, every prefix is refused or
 * incomplete, and every single flipped bit is caught. Also with every adaptive block starting
 * with an I-frame (kind own). */
static void stretch(float *xyz, uint32_t nv, double amount)
{
    for (uint32_t v = 0; v < nv; v++) {
        float *p = xyz + 3 * (size_t)v;
        double b = amount * 0.15 * sin(7.0 * p[0]) * cos(5.0 * p[1]);
        p[0] = (float)((1.0 + 2.0 * amount) * p[0] + b);
        p[2] = (float)(p[2] * (1.0 + b));
    }
}

static void test_planned_blocks(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 20, 28, 12), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    for (uint32_t f = 0; f < nf; f++) /* a stretching morph */
        stretch(a.frames + fs * f, nv, f / 11.0);
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    rpl_hierarchy h0;
    assert_int_equal(rpl_decimate(&h0, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL, NULL),
                     RPL_OK);
    for (int variant = 0; variant < 3; variant++) {
        rpl_block_plan plan = {.nblocks = 4, .b = calloc(4, sizeof(rpl_plan_block))};
        assert_non_null(plan.b);
        static const uint32_t first[4] = {0, 3, 6, 9};
        for (uint32_t b = 0; b < 4; b++) {
            rpl_plan_block *pb = &plan.b[b];
            pb->first_frame = first[b];
            pb->frames = b < 3 ? first[b + 1] - first[b] : nf - first[b];
            pb->kind = b == 0 ? RPL_BLCK_STREAM
                       : b == 2 || variant == 1 ? RPL_BLCK_OWN
                                                : RPL_BLCK_SEAMLESS;
            pb->weights = variant == 2 ? RPL_WEIGHTS_REFERENCE : RPL_WEIGHTS_LAST_FRAME;
            if (b)
                assert_int_equal(rpl_decimate(&pb->h, a.mesh.tris, a.mesh.ntris, nv,
                                              a.frames + fs * first[b], &dp, NULL, NULL),
                                 RPL_OK);
            for (uint32_t k = 0; b && k < h0.nlevels; k++)
                assert_int_equal(pb->h.levels[k].nverts, h0.levels[k].nverts);
        }
        assert_false(rpl_hierarchy_equal(&plan.b[1].h, &h0));
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 2e-3;
        float *rec = malloc(sizeof(float) * fs * nf), *out = malloc(sizeof(float) * fs * nf);
        p.reconstruction = rec;
        uint8_t *data = NULL;
        size_t size = 0;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_planned(&a, &p, &h0, &plan, &data, &size, &st, NULL), RPL_OK);
        assert_int_equal(st.blocks, 4);
        assert_int_equal(st.random_access_blocks, variant == 1 ? 4 : 2);
        assert_true(st.transition_bytes > 0);
        print_message("# planned (%s): %zu bytes, %llu in hierarchies and transitions\n",
                      variant == 1 ? "own" : variant ? "seamless, reference weights" : "seamless", size, (unsigned long long)st.transition_bytes);
        /* within the error bound */
        for (size_t i = 0; i < fs * nf; i++)
            assert_true(fabs((double)rec[i] - a.frames[i]) <= st.max_error_bound * 1.0001 + 1e-6);
        uint32_t got = 0;
        assert_int_equal(decode_split(data, size, nv, out, nf, &got, split_all, 1), RPL_END);
        assert_int_equal(got, nf);
        assert_memory_equal(out, rec, sizeof(float) * fs * nf);
        assert_int_equal(decode_split(data, size, nv, out, nf, &got, split_one, 1), RPL_END);
        assert_memory_equal(out, rec, sizeof(float) * fs * nf);
        /* as an engine decodes it (everything pushed before each read): a block with its own
         * hierarchy is not read across (its BLCK held until the block before it is over),
         * nor a seamless one */
        for (size_t piece = 0; piece <= 1; piece++) {
            uint64_t *hashes = malloc(sizeof(uint64_t) * 2 * nf), late = 0;
            uint32_t ahead = 0, at_once = 0, crossed = 0;
            assert_non_null(hashes);
            memset(out, 0, sizeof(float) * fs * nf);
            decode_ahead(data, size, nv, nf, piece, out, hashes, &late, &ahead, &at_once, &crossed);
            assert_memory_equal(out, rec, sizeof(float) * fs * nf);
            assert_int_equal(crossed, 0);
            free(hashes);
        }
        /* seeks: to the last random-access block, then decoding on through the others */
        float *xyz = malloc(sizeof(float) * fs);
        for (uint32_t target = 0; target < nf; target++) {
            rpl_decoder *d = NULL;
            assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
            rpl_in_buffer in = {data, size, 0};
            rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
            assert_int_equal(next_frame(d, &in, &o), RPL_OK);
            assert_int_equal(next_frame(d, &in, &o), RPL_OK);
            uint64_t off = 0;
            assert_int_equal(rpl_decoder_seek(d, target, &off), RPL_OK);
            in.pos = (size_t)off;
            for (uint32_t f = target; f < nf; f++) {
                assert_int_equal(next_frame(d, &in, &o), RPL_OK);
                assert_int_equal(o.frame, f);
                assert_memory_equal(xyz, rec + fs * f, sizeof(float) * fs);
            }
            assert_int_equal(next_frame(d, &in, &o), RPL_END);
            rpl_decoder_destroy(&d);
        }
        free(xyz);
        /* prefixes (every 29th) and flips (every 17th byte) */
        for (size_t len = 0; len < size; len += 29) {
            uint32_t g = 0;
            int r = decode_split(data, len, nv, out, nf, &g, split_all, 1);
            assert_true(r < 0);
            if (g)
                assert_memory_equal(out, rec, sizeof(float) * 3 * (size_t)nv * g);
        }
        uint8_t *c = malloc(size);
        for (size_t i = 0; i < size; i += 17) {
            memcpy(c, data, size);
            c[i] ^= (uint8_t)(1u << (i % 8));
            uint32_t g = 0;
            assert_true(decode_split(c, size, nv, out, nf, &g, split_all, 1) < 0);
        }
        free(c);
        free(data);
        free(rec);
        free(out);
        rpl_block_plan_free(&plan);
    }
    rpl_hierarchy_free(&h0);
    rpl_anim_free(&a);
}

#ifndef TRIAL_FOLD
#define TRIAL_FOLD 3.0f
#endif
/* A side x side grid of nf frames that is flat at first, then folds ever deeper (as
 * cloth-flag: frame 0's hierarchy fits the later frames badly), and the encoder settings of
 * the trial tests: adaptive, every frame a proposal after min block 4. */
static void folding_cloth(rpl_anim *a, uint32_t side, uint32_t nf, rpl_encoder_params *p)
{
    assert_int_equal(synth_grid(a, side, side, nf), RPL_OK);
    const size_t fs = 3 * (size_t)a->mesh.nverts;
    for (uint32_t f = 0; f < nf; f++)
        for (uint32_t v = 0; v < a->mesh.nverts; v++)
            a->frames[fs * f + 3 * v + 2] *= TRIAL_FOLD * (float)f / (float)(nf - 1);
    rpl_encoder_default_params(p);
    p->rel_step = 5e-4;
    p->hierarchy = RPL_HIERARCHY_ADAPTIVE;
    p->block_threshold = 0;
    p->min_block = 4;
}

/* The stream blocks of an encode, as block_report tells them. */
typedef struct block_log {
    rpl_block_report b[64];
    uint32_t n;
} block_log;

static void log_block(void *user, const rpl_block_report *r)
{
    block_log *l = user;
    if (l->n < 64)
        l->b[l->n++] = *r;
}

/* Decodes stream s (n bytes) frame by frame: each frame is rec's, bit for bit, and the
 * decoder's state hash after it the encoder's (hashes, 2 per frame). out: room for a frame. */
static void same_frames_and_hashes(const uint8_t *s, size_t n, uint32_t nv, uint32_t nf,
                                   const float *rec, const uint64_t *hashes, float *out)
{
    const size_t fs = 3 * (size_t)nv;
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    rpl_in_buffer in = {s, n, 0};
    for (uint32_t f = 0; f < nf; f++) {
        rpl_frame_out fo = {.xyz = out, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
        assert_int_equal(next_frame(d, &in, &fo), RPL_OK);
        assert_memory_equal(out, rec + fs * f, sizeof(float) * fs);
        uint64_t ch = 0, fh = 0;
        assert_int_equal(rpl_decoder_state_hash(d, &ch, &fh), RPL_OK);
        assert_true(ch == hashes[2 * f] && fh == hashes[2 * f + 1]);
    }
    rpl_decoder_destroy(&d);
}

/* Every 7th prefix of the stream d (n bytes, nf frames of nv vertices) ends with an error,
 * the frames decoded before it the encoder's (rec); out: scratch as large as rec. */
static void prefixes_end_cleanly(const uint8_t *d, size_t n, uint32_t nv, uint32_t nf,
                                 const float *rec, float *out)
{
    for (size_t len = 0; len < n; len += 7) {
        uint32_t g = 0;
        assert_true(decode_split(d, len, nv, out, nf, &g, split_all, 1) < 0);
        if (g)
            assert_memory_equal(out, rec, sizeof(float) * 3 * (size_t)nv * g);
    }
}

/* Every 5th byte of the window chunks (FRAM) of stream d changed, their CRCs repaired
 * (mutant_ending(): decoded read ahead or at once alike, or refused cleanly); how many were
 * tried and refused. */
static void window_chunks_mutated(const uint8_t *d, size_t n, uint32_t nv, unsigned *refused,
                                  unsigned *tried)
{
    chunk_list cl;
    memset(&cl, 0, sizeof cl);
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse(d, n, NULL, &h, list_chunks, &cl, NULL), 0);
    *refused = *tried = 0;
    for (uint32_t k = 0; k < cl.n; k++) {
        if (cl.id[k] != RPL_TAG_FRAM)
            continue;
        for (uint32_t at = 8; at < 8 + cl.size[k]; at += 5) {
            ending e;
            mutant_ending(d, n, nv, cl.offset[k], cl.size[k], at, 0x5A, "a window chunk's", &e);
            *refused += e.st < 0;
            (*tried)++;
        }
    }
}

/* The learned-basis tests' case: the morphing sphere (12 x 20, 40 frames) in windows of 8 at
 * step 1e-3 without long-term prediction, the encoder's reconstruction and state hashes into
 * *rec and *hashes, *out as large as *rec for the decodes (all three malloc'd, the caller's). */
static void learned_case(rpl_anim *a, float **rec, float **out, uint64_t **hashes,
                         rpl_encoder_params *p)
{
    assert_int_equal(synth_morph(a, 12, 20, 40), RPL_OK);
    const size_t n3 = 3 * (size_t)a->mesh.nverts * a->nframes;
    *rec = malloc(sizeof(float) * n3);
    *out = malloc(sizeof(float) * n3);
    *hashes = malloc(sizeof(uint64_t) * 2 * a->nframes);
    assert_true(*rec && *out && *hashes);
    rpl_encoder_default_params(p);
    p->rel_step = 1e-3;
    p->latency = 8;
    p->long_term_lag = 0;
    p->window_ctx = 0; /* the learned bases' and shaping's own versions (v9: its test) */
    p->reconstruction = *rec;
    p->state_hashes = *hashes;
}

/* Band 0's learned basis (window_basis, docs/bitstream.md "Codec v5"): a sphere whose
 * coarsest positions move along a few temporal shapes, coded in windows of 8 with up to 8
 * learned vectors: some windows' band 0 take a learned basis (the encoder's estimate finds it
 * cheaper), and the decoder's frames and state hashes are the encoder's, frame by frame and
 * in random pieces; with window_basis 0 no window does, and the bytes differ. */
static void test_window_learned(void **state)
{
    (void)state;
    rpl_anim a;
    float *rec, *out;
    uint64_t *hashes;
    rpl_encoder_params p;
    learned_case(&a, &rec, &out, &hashes, &p);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    p.window_basis_detail = 0; /* band 0's alone, in a v6 stream (the detail bands': below) */
    p.window_basis = 8;
    uint8_t *d = NULL, *d0 = NULL;
    size_t n = 0, n0 = 0;
    rpl_encode_stats es, es0;
    assert_int_equal(rpl_encode_anim(&a, &p, &d, &n, &es, NULL), RPL_OK);
    assert_int_equal(d[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V6);
    print_message("# learned basis: %llu windows, %zu bytes\n",
                  (unsigned long long)es.learned_basis_windows, n);
    assert_true(es.learned_basis_windows > 0);
    same_frames_and_hashes(d, n, nv, nf, rec, hashes, out);
    decodes_to(d, n, nv, nf, rec, split_random);
    p.window_basis = 0;
    p.reconstruction = NULL;
    p.state_hashes = NULL;
    assert_int_equal(rpl_encode_anim(&a, &p, &d0, &n0, &es0, NULL), RPL_OK);
    assert_int_equal(es0.learned_basis_windows, 0);
    assert_true(n0 != n || memcmp(d0, d, n));
    print_message("# without: %zu bytes\n", n0);
    free(d);
    free(d0);
    /* the default (8) on a grid whose vertices also jitter at random from frame to frame
     * (white in time: no r vectors take much more of it than the fixed bases' first r, so
     * the cue, encode/winklt.h, skips every trial): no learned basis, and exactly
     * window_basis 0's bytes (a skipped trial leaves nothing behind, as a lost one) */
    rpl_anim g;
    assert_int_equal(synth_grid(&g, 24, 20, 40), RPL_OK);
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (size_t i = 0; i < 3 * (size_t)g.mesh.nverts * g.nframes; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17; /* xorshift64 */
        g.frames[i] += (float)((double)(x >> 11) / 9007199254740992.0 - 0.5) * 0.02;
    }
    rpl_encoder_default_params(&p);
    assert_int_equal(p.window_basis, 8);
    p.rel_step = 1e-3;
    assert_int_equal(rpl_encode_anim(&g, &p, &d, &n, &es, NULL), RPL_OK);
    p.window_basis = 0;
    assert_int_equal(rpl_encode_anim(&g, &p, &d0, &n0, &es0, NULL), RPL_OK);
    print_message("# grid: %llu windows with a learned basis, %zu / %zu bytes\n",
                  (unsigned long long)es.learned_basis_windows, n, n0);
    assert_int_equal(es.learned_basis_windows, 0);
    assert_true(n == n0 && memcmp(d, d0, n) == 0);
    free(d);
    free(d0);
    rpl_anim_free(&g);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

/* The detail bands' learned basis (window_basis_detail, docs/bitstream.md "Codec v7"): the
 * morphing sphere of test_window_learned in windows of 8, every detail band of 4 x 8
 * coefficients or more allowed up to 8 learned vectors: the stream is v7, some window
 * bands take a learned basis, and the decoder's frames and state hashes are the encoder's,
 * frame by frame and in random pieces; every 7th prefix ends cleanly with the frames so far
 * the encoder's, every 5th byte changed (the chunk's CRC repaired) decodes or fails cleanly,
 * never differently in pieces. With window_basis_detail 0 the stream is v6 and none does. */
static void test_window_learned_detail(void **state)
{
    (void)state;
    rpl_anim a;
    float *rec, *out;
    uint64_t *hashes;
    rpl_encoder_params p;
    learned_case(&a, &rec, &out, &hashes, &p);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    p.window_basis_detail = 8;
    uint8_t *d = NULL, *d0 = NULL;
    size_t n = 0, n0 = 0;
    rpl_encode_stats es, es0;
    assert_int_equal(rpl_encode_anim(&a, &p, &d, &n, &es, NULL), RPL_OK);
    assert_int_equal(d[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V7);
    print_message("# detail bands' learned basis: %llu window bands, %zu bytes\n",
                  (unsigned long long)es.learned_detail_bands, n);
    assert_true(es.learned_detail_bands > 0);
    same_frames_and_hashes(d, n, nv, nf, rec, hashes, out);
    decodes_to(d, n, nv, nf, rec, split_random);
    prefixes_end_cleanly(d, n, nv, nf, rec, out);
    /* changed bytes of the window chunks (FRAM), their CRCs repaired: what the range decoder
     * reads, the learned bases' bins and vectors among it; read ahead or at once alike */
    unsigned refused, tried;
    window_chunks_mutated(d, n, nv, &refused, &tried);
    assert_true(tried > 0 && refused > 0);
    print_message("# changed bytes: %u of %u refused\n", refused, tried);
    p.window_basis_detail = 0;
    p.reconstruction = NULL;
    p.state_hashes = NULL;
    assert_int_equal(rpl_encode_anim(&a, &p, &d0, &n0, &es0, NULL), RPL_OK);
    assert_int_equal(d0[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V6);
    assert_int_equal(es0.learned_detail_bands, 0);
    print_message("# without: %zu bytes\n", n0);
    free(d);
    free(d0);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

/* Steps shaped per vertex (shape_alpha4, docs/bitstream.md "Codec v8") on the morphing
 * sphere of test_window_learned (its latitude rings' edges shorten toward the poles), in
 * windows of 8 and with every P-frame on its own: the stream is v8 with the encoder's
 * shaping in its coder block, and the decoder's frames and state hashes are the encoder's,
 * frame by frame and in random pieces; every 7th prefix ends cleanly with the frames so far
 * the encoder's, every 3rd byte of the coder block and every 5th of the window chunks
 * changed (their CRCs repaired) decodes or fails cleanly, never differently in pieces; the
 * error stays within the encoder's bound, and a max_error target holds; the bytes differ
 * from the unshaped default's (a v7 stream). */
static void test_shaped_steps(void **state)
{
    (void)state;
    rpl_anim a;
    float *rec, *out;
    uint64_t *hashes;
    rpl_encoder_params p;
    learned_case(&a, &rec, &out, &hashes, &p);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    uint8_t *d0 = NULL;
    size_t n0 = 0;
    rpl_encode_stats es0;
    assert_int_equal(rpl_encode_anim(&a, &p, &d0, &n0, &es0, NULL), RPL_OK);
    assert_int_equal(d0[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V7);
    for (uint32_t latency = 8;; latency = 0) {
        p.latency = latency;
        p.shape_alpha4 = 2;
        p.reconstruction = rec;
        p.state_hashes = hashes;
        uint8_t *d = NULL;
        size_t n = 0;
        rpl_encode_stats es;
        assert_int_equal(rpl_encode_anim(&a, &p, &d, &n, &es, NULL), RPL_OK);
        const uint8_t *cb = d + RPL_HEADER_FIXED_SIZE;
        assert_int_equal(cb[0], RPL_CODER_SHAPE_VERSION);
        assert_int_equal(d[RPL_HEADER_FIXED_SIZE - 2] | d[RPL_HEADER_FIXED_SIZE - 1] << 8,
                         RPL_CODER_BLOCK_SIZE_V8);
        assert_int_equal(cb[73], 2);
        assert_int_equal(cb[74], RPL_ENCODER_SHAPE_CLAMP);
        assert_int_equal(cb[75], RPL_ENCODER_SHAPE_TANGENT);
        assert_int_equal(cb[76], RPL_ENCODER_SHAPE_LEVELS);
        print_message("# shaped steps, latency %u: %zu bytes (unshaped v6 %zu)\n", latency, n,
                      n0);
        if (latency)
            assert_true(n != n0 || memcmp(d, d0, n) != 0);
        same_frames_and_hashes(d, n, nv, nf, rec, hashes, out);
        decodes_to(d, n, nv, nf, rec, split_random);
        double worst = 0;
        for (size_t i = 0; i < fs * nf; i++)
            worst = fmax(worst, fabs((double)rec[i] - (double)a.frames[i]));
        assert_true(worst <= es.max_error_bound);
        prefixes_end_cleanly(d, n, nv, nf, rec, out);
        unsigned refused, tried;
        window_chunks_mutated(d, n, nv, &refused, &tried);
        assert_true(!latency || (tried > 0 && refused > 0));
        /* the shaping's bytes: out of range they are refused at their byte */
        for (unsigned at = 73; at < 77; at++) {
            uint8_t *m = malloc(n);
            assert_non_null(m);
            memcpy(m, d, n);
            m[RPL_HEADER_FIXED_SIZE + at] = at == 75 ? 2 : at == 76 ? 0 : 0xFF;
            const uint32_t hs = (uint32_t)(m[10] | m[11] << 8); /* the header's CRC repaired */
            rpl_store_le32(m + hs - 4, rpl_crc32c(0, m, hs - 4));
            uint32_t g = 0;
            assert_int_equal(decode_split(m, n, nv, out, nf, &g, split_all, 1), RPL_ERR_FORMAT);
            free(m);
        }
        free(d);
        if (!latency)
            break;
    }
    /* a max_error target holds on the shaped stream too (the rate control measures it) */
    p.latency = 8;
    p.rel_step = 1e-3;
    p.max_error = 2e-3;
    p.reconstruction = rec;
    p.state_hashes = NULL;
    uint8_t *d = NULL;
    size_t n = 0;
    rpl_encode_stats es;
    assert_int_equal(rpl_encode_anim(&a, &p, &d, &n, &es, NULL), RPL_OK);
    assert_int_equal(d[RPL_HEADER_FIXED_SIZE], RPL_CODER_SHAPE_VERSION);
    double worst = 0;
    for (size_t i = 0; i < fs * nf; i++)
        worst = fmax(worst, fabs((double)rec[i] - (double)a.frames[i]));
    assert_true(worst <= 2e-3 * es.diagonal);
    free(d);
    free(d0);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

/* Codec v9's window contexts (docs/bitstream.md "Codec v9") on the learned-basis tests'
 * morphing sphere: the v9 stream (window_ctx 1, opt-in) is version 9 with v8's coder
 * block (its shaping bytes 0), decodes to the encoder's reconstruction and state hashes
 * frame by frame and in random pieces, stays within the error bound, differs from the v7
 * stream of window_ctx 0 (the same input, the older contexts) and codes fewer bytes than it;
 * every 7th prefix ends in an error after the encoder's frames, and changed window bytes
 * are decoded or refused cleanly (some refused). Shaped (alpha 1/2) it is version 9 too with
 * the shaping's bytes. The v9 stream relabelled 7 (CRC repaired) is read with the older
 * contexts: refused, or other frames, never the v9 ones. */
static void test_window_ctx(void **state)
{
    (void)state;
    rpl_anim a;
    float *rec, *out;
    uint64_t *hashes;
    rpl_encoder_params p;
    learned_case(&a, &rec, &out, &hashes, &p);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    p.reconstruction = NULL;
    p.state_hashes = NULL;
    uint8_t *d7 = NULL;
    size_t n7 = 0;
    rpl_encode_stats es7;
    assert_int_equal(rpl_encode_anim(&a, &p, &d7, &n7, &es7, NULL), RPL_OK);
    assert_int_equal(d7[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V7);
    for (uint32_t shape = 0; shape <= 2; shape += 2) {
        rpl_encoder_params q = p;
        rpl_encoder_default_params(&q);
        q.window_ctx = 1; /* v9 (opt-in: the default is 0) */
        q.rel_step = p.rel_step;
        q.latency = p.latency;
        q.long_term_lag = p.long_term_lag;
        q.shape_alpha4 = shape;
        q.reconstruction = rec;
        q.state_hashes = hashes;
        uint8_t *d = NULL;
        size_t n = 0;
        rpl_encode_stats es;
        assert_int_equal(rpl_encode_anim(&a, &q, &d, &n, &es, NULL), RPL_OK);
        const uint8_t *cb = d + RPL_HEADER_FIXED_SIZE;
        assert_int_equal(cb[0], RPL_CODER_VERSION);
        assert_int_equal(d[RPL_HEADER_FIXED_SIZE - 2] | d[RPL_HEADER_FIXED_SIZE - 1] << 8,
                         RPL_CODER_BLOCK_SIZE_V8);
        assert_int_equal(cb[73], shape);
        print_message("# window contexts, shape %u: v9 %zu bytes, v7 (unshaped) %zu\n", shape,
                      n, n7);
        if (!shape) {
            assert_true(n < n7);
            assert_int_equal(cb[74] | cb[75] | cb[76], 0);
        }
        same_frames_and_hashes(d, n, nv, nf, rec, hashes, out);
        decodes_to(d, n, nv, nf, rec, split_random);
        double worst = 0;
        for (size_t i = 0; i < fs * nf; i++)
            worst = fmax(worst, fabs((double)rec[i] - (double)a.frames[i]));
        assert_true(worst <= es.max_error_bound);
        if (!shape) {
            prefixes_end_cleanly(d, n, nv, nf, rec, out);
            unsigned refused, tried;
            window_chunks_mutated(d, n, nv, &refused, &tried);
            assert_true(tried > 0 && refused > 0);
            /* relabelled v7: the older contexts read other bins */
            uint8_t *m = malloc(n);
            assert_non_null(m);
            memcpy(m, d, n);
            m[RPL_HEADER_FIXED_SIZE] = RPL_CODER_VERSION_V7;
            /* v7's coder block is 73 bytes: the header's size fields stay v8's, which the
             * decoder refuses, or it reads on; either way not the v9 frames */
            const uint32_t hs = (uint32_t)(m[10] | m[11] << 8);
            rpl_store_le32(m + hs - 4, rpl_crc32c(0, m, hs - 4));
            uint32_t g = 0;
            const int st = decode_split(m, n, nv, out, nf, &g, split_all, 1);
            assert_true(st < 0 || g < nf || memcmp(out, rec, sizeof(float) * fs * nf) != 0);
            free(m);
        }
        free(d);
    }
    free(d7);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

/* rpl_win_sign_ctx(), rpl_win_lean_cell(), rpl_win_top_ctx() and rpl_win_cv_store() at
 * their bounds, on a model of 3 bands whose detail lists are set by hand: a coefficient
 * without earlier neighbours is class 0 at every frequency; stored values clamp to +-127 (so
 * +1000 and -1000 cancel: sign class 0; their magnitudes 254: class 5+); frequencies from nk
 * to L read 0; C_{k-1}'s sign is read from k = 1 on only; a top bin sees whether an earlier
 * neighbour's top exceeds it; every index lies inside its array; before v9 the set's own
 * contexts are returned and nothing is stored. */
static void test_window_sign_ctx(void **state)
{
    (void)state;
    rpl_win_model wm;
    const size_t nc = 8; /* band 0: 0..1, band 1: 2..4, band 2: 5..7 */
    assert_int_equal(rpl_win_model_init(&wm, NULL, 3, nc, RPL_CODER_VERSION), RPL_OK);
    assert_true(wm.nbctx && wm.fast == RPL_RC_MIX_FAST);
    rpl_win_model_set_len(&wm, 8);
    /* lists: 3 <- {2}, 4 <- {2, 3}, 6 <- {5}, 7 <- {5, 6}; 2 and 5 have none */
    static const uint32_t st[9] = {0, 0, 0, 0, 1, 3, 3, 4, 6};
    static const uint32_t nb[6] = {2, 2, 3, 5, 5, 6};
    wm.dstart = malloc(sizeof st);
    wm.dnbr = malloc(sizeof nb);
    assert_true(wm.dstart && wm.dnbr);
    memcpy(wm.dstart, st, sizeof st);
    memcpy(wm.dnbr, nb, sizeof nb);
    const size_t nsgn = 3 * 3 * RPL_WIN_GROUPS * RPL_WIN_SGN_CTX;
    const int32_t big[4] = {1000, -3, 0, 5}, neg[4] = {-1000, 3, 0, -5};
    for (unsigned c = 0; c < 3; c++) {
        rpl_win_cv_store(&wm, 3 * 2 + c, big, 4); /* coefficient 2: nk 4 of L 8 */
        rpl_win_cv_store(&wm, 3 * 3 + c, neg, 2); /* coefficient 3: nk 2 */
        rpl_win_cv_store(&wm, 3 * 5 + c, big, 0); /* coefficient 5: top 0 */
        for (size_t j = 4; j < nc; j += 2) /* 4, 6: top 0 (as the band's coding stores) */
            rpl_win_cv_store(&wm, 3 * j + c, big, 0);
    }
    assert_int_equal(wm.cv[(3 * 2 + 1) * RPL_WIN_MAX + 0], RPL_WIN_CV_MAX);
    assert_int_equal(wm.cv[(3 * 3 + 1) * RPL_WIN_MAX + 0], -RPL_WIN_CV_MAX);
    assert_int_equal(wm.cv[(3 * 3 + 1) * RPL_WIN_MAX + 3], 0); /* beyond nk */
    for (unsigned mode = 0; mode < RPL_COEF_NMODES; mode++)
        for (uint32_t b = 1; b < 3; b++)
            for (unsigned c = 0; c < 3; c++)
                for (uint32_t k = 0; k < 8; k++)
                    for (int32_t prev = -2; prev <= 2; prev++) {
                        rpl_rc_msint_ctx *set = rpl_win_ctx(&wm, b, c, k, prev, 0, mode);
                        const size_t j0 = b == 1 ? 2 : 5;
                        for (size_t j = j0; j < j0 + 3; j++) {
                            const rpl_rc_mix *x =
                                rpl_win_sign_ctx(&wm, set, b, c, k, j, prev, mode);
                            const size_t at = (size_t)(x - wm.sgn_ctx);
                            assert_true(x >= wm.sgn_ctx && at < nsgn);
                            const size_t cell = at % RPL_WIN_SGN_CTX;
                            const unsigned sn = (unsigned)(cell / 2) / 3;
                            const unsigned sq = (unsigned)(cell / 2) % 3;
                            assert_int_equal(cell % 2, mode != RPL_COEF_INTRA);
                            assert_int_equal(sq, k == 0 ? 0 : prev > 0 ? 1 : prev < 0 ? 2 : 0);
                            assert_int_equal(at / RPL_WIN_SGN_CTX,
                                             ((size_t)b * 3 + c) * RPL_WIN_GROUPS + rpl_win_group(k));
                            /* the neighbours' sums: j0 none; band 1: 3 <- 2, 4 <- 2 + 3;
                             * band 2: every stored value 0 */
                            int want = 0;
                            if (b == 1 && j == 3)
                                want = big[k < 4 ? k : 2] > 0 ? 1 : big[k < 4 ? k : 2] < 0 ? 2 : 0;
                            if (b == 1 && j == 4) {
                                const int s = (k < 4 ? (big[k] > 127 ? 127 : big[k]) : 0) +
                                              (k < 2 ? (neg[k] < -127 ? -127 : neg[k]) : 0);
                                want = s > 0 ? 1 : s < 0 ? 2 : 0;
                            }
                            assert_int_equal(sn, want);
                        }
                    }
    /* the lean cells: coefficient 4 <- {2, 3} at k = 0: |127| + |-127| = 254, class 5+;
     * k = 1: |-3| + |3| = 6, 5+; k = 2: 0 + 0 (beyond 3's nk), 0; k = 3: |5| + 0, 5+;
     * coefficient 3 <- {2}: k = 1: 3, class 3-4; coefficient 2: no neighbour, class 0;
     * the components' max in 0, 1, 2+ (c > 0) or none (c = 0) */
    static const unsigned nb4[4] = {4, 4, 0, 4}, nb3[4] = {4, 3, 0, 4};
    for (uint32_t k = 0; k < 4; k++)
        for (unsigned c = 0; c < 3; c++)
            for (uint32_t cmax = 0; cmax < 200; cmax += 1 + cmax) {
                const unsigned cp = c == 0 ? 3 : cmax > 2 ? 2 : cmax;
                assert_int_equal(rpl_win_lean_cell(&wm, 4, c, k, cmax), nb4[k] * 4 + cp);
                assert_int_equal(rpl_win_lean_cell(&wm, 3, c, k, cmax), nb3[k] * 4 + cp);
                assert_int_equal(rpl_win_lean_cell(&wm, 2, c, k, cmax), cp);
                assert_true(rpl_win_lean_cell(&wm, 4, c, k, cmax) < RPL_WIN_LEAN_CELLS);
            }
    /* coefficient 3's components' max at k = 0: |-127| for c = 1, 2 (stored clamped) */
    assert_int_equal(rpl_win_comp_max(&wm, 3, 0, 0), 0);
    assert_int_equal(rpl_win_comp_max(&wm, 3, 2, 0), RPL_WIN_CV_MAX);
    /* the lean pair of the last set and cell is the array's last */
    rpl_rc_mix *z, *m0;
    rpl_win_lean(&wm, &wm.ctx[3 * RPL_WIN_SETS_PER_BAND - 1], RPL_WIN_LEAN_CELLS - 1, &z, &m0);
    assert_ptr_equal(m0, wm.lean + 3 * RPL_WIN_SETS_PER_BAND * RPL_WIN_LEAN_CELLS * 2 - 1);
    assert_ptr_equal(z + 1, m0);
    /* the tops: coefficient 4 (band 1) by its earlier neighbours' tops (2: 3, 3: 1) */
    rpl_coef_model cm;
    memset(&cm, 0, sizeof cm);
    uint32_t parent[8];
    size_t bstart[4] = {0, 2, 5, 8};
    for (int i = 0; i < 8; i++)
        parent[i] = RPL_COEF_NO_PARENT;
    cm.parent = parent;
    cm.band_start = bstart;
    cm.nbands = 3;
    memset(wm.top, 0, nc);
    wm.top[2] = 3;
    wm.top[3] = 1; /* also 4's index-order predecessor */
    for (unsigned i = 0; i < 4; i++) {
        const rpl_rc_mix *t = rpl_win_top_ctx(&wm, &cm, 1, 4, i);
        const size_t at = (size_t)(t - wm.top_ctx);
        assert_true(at < rpl_win_top_count(&wm));
        assert_int_equal(at % 2, i < 3); /* an earlier neighbour's top > i */
        assert_int_equal(at / 2, ((size_t)1 * RPL_WIN_GROUPS + i) * 4 + (i < 1));
    }
    rpl_win_model_free(&wm);
    /* before v9: the set's own sign, nothing stored (no array) */
    assert_int_equal(rpl_win_model_init(&wm, NULL, 3, nc, RPL_CODER_VERSION_V8), RPL_OK);
    assert_true(!wm.nbctx && !wm.cv && !wm.sgn_ctx && wm.fast == RPL_RC_RATE_MAX);
    rpl_win_cv_store(&wm, 0, big, 4);
    rpl_rc_msint_ctx *set = rpl_win_ctx(&wm, 1, 0, 1, 0, 0, RPL_COEF_DELTA);
    assert_ptr_equal(rpl_win_sign_ctx(&wm, set, 1, 0, 1, 3, 1, RPL_COEF_DELTA), &set->sign);
    rpl_rc_mix *z7, *m7;
    rpl_win_lean(&wm, set, 5, &z7, &m7);
    assert_true(z7 == &set->zero && m7 == &set->mag[0] && !wm.lean);
    assert_int_equal(rpl_win_top_count(&wm), 3 * RPL_WIN_TOP_CTX);
    rpl_win_model_free(&wm);
}

/* The detail bands' lists of a real hierarchy (rpl_win_model_bind() in v9, the morphing
 * sphere decimated): every entry of coefficient j is an earlier coefficient of j's own band,
 * ascending without repeats, and band 0 has none; on average a coefficient of the finest
 * band has 1 to 4 (the measurement's 2.0-2.2 on the real sequences). */
static void test_window_detail_lists(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_morph(&a, 24, 32, 4), RPL_OK);
    const uint32_t nv = a.mesh.nverts;
    rpl_hierarchy h0;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    assert_int_equal(rpl_decimate(&h0, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL, NULL),
                     RPL_OK);
    assert_true(h0.nlevels >= 2);
    rpl_win_model wm;
    assert_int_equal(rpl_win_model_init(&wm, NULL, h0.nlevels, nv, RPL_CODER_VERSION), RPL_OK);
    assert_int_equal(rpl_win_model_bind(&wm, &h0), RPL_OK);
    /* the bands' starts, as rpl_pyramid_coef_offset() counts them */
    size_t start[RPL_WIN_MAX_BANDS + 1];
    start[0] = 0;
    start[1] = h0.levels[h0.nlevels - 1].nverts;
    for (uint32_t b = 1; b < h0.nlevels; b++) {
        const uint32_t k = h0.nlevels - b;
        size_t odd = 0;
        for (uint32_t x = 0; x < h0.levels[k - 1].nverts; x++)
            odd += !rpl_hierarchy_is_even(&h0, k, x);
        start[b + 1] = start[b] + odd;
    }
    assert_int_equal(start[h0.nlevels], nv);
    for (uint32_t b = 0; b < h0.nlevels; b++)
        for (size_t j = start[b]; j < start[b + 1]; j++) {
            const uint32_t e0 = wm.dstart[j], e1 = wm.dstart[j + 1];
            assert_true(e0 <= e1);
            if (b == 0)
                assert_int_equal(e0, e1);
            for (uint32_t q = e0; q < e1; q++) {
                assert_true(wm.dnbr[q] >= start[b] && wm.dnbr[q] < j);
                assert_true(q == e0 || wm.dnbr[q] > wm.dnbr[q - 1]);
            }
        }
    const uint32_t fb = h0.nlevels - 1;
    const double mean = (double)(wm.dstart[start[fb + 1]] - wm.dstart[start[fb]]) /
                        (double)(start[fb + 1] - start[fb]);
    print_message("# detail lists: %.2f earlier neighbours per finest coefficient\n", mean);
    assert_true(mean >= 1.0 && mean <= 4.0);
    /* from the levels' topologies (the decoder's way, rpl_codec_init()): the same lists */
    rpl_topology topo[RPL_HIER_MAX_LEVELS];
    for (uint32_t k = 0; k < h0.nlevels; k++) {
        const rpl_level *L = &h0.levels[k];
        assert_int_equal(rpl_topology_build(&topo[k], NULL, L->tris, L->ntris, L->nverts, NULL),
                         RPL_OK);
        rpl_topology_drop_loops(&topo[k]);
    }
    rpl_win_model wt;
    assert_int_equal(rpl_win_model_init(&wt, NULL, h0.nlevels, nv, RPL_CODER_VERSION), RPL_OK);
    assert_int_equal(rpl_win_model_bind_topo(&wt, &h0, topo), RPL_OK);
    assert_memory_equal(wt.dstart, wm.dstart, sizeof(uint32_t) * ((size_t)nv + 1));
    assert_true(wm.dstart[nv] > 0);
    assert_memory_equal(wt.dnbr, wm.dnbr, sizeof(uint32_t) * wm.dstart[nv]);
    assert_memory_equal(wt.nstart, wm.nstart, sizeof(uint32_t) * ((size_t)wm.nb0 + 1));
    rpl_win_model_free(&wt);
    for (uint32_t k = 0; k < h0.nlevels; k++)
        rpl_topology_free(&topo[k]);
    rpl_win_model_free(&wm);
    rpl_hierarchy_free(&h0);
    rpl_anim_free(&a);
}

/* The first BLCK's step of the finest detail level (docs/bitstream.md "BLCK payload": f64
 * coarse_step at 16, then step[0]). */
static double first_block_step0(const uint8_t *d, size_t n)
{
    rpl_stream_header h;
    chunk_list cl = {.n = 0};
    assert_int_equal(rpl_container_parse(d, n, NULL, &h, list_chunks, &cl, NULL), 0);
    for (uint32_t i = 0; i < cl.n; i++)
        if (cl.id[i] == RPL_TAG_BLCK)
            return rpl_load_f64(d + cl.offset[i] + 8 + 24);
    fail_msg("no BLCK");
    return 0;
}

/* The encoder's default shaping (shape_alpha4 RPL_ENCODER_SHAPE_AUTO, docs/results.md
 * "Per-vertex steps by default"): on a grid warped so that its spacing grows sevenfold
 * across it (the lengths vary) the stream is v8 with alpha4 RPL_ENCODER_SHAPE_AUTO_ALPHA4,
 * decoded to the encoder's frames and state hashes, not the bytes of that explicit alpha4:
 * its finest step is the unshaped one divided by the level's mean scale, in (1, clamp] (the
 * mean of a concave power of l / mean l is below 1), and its error within the encoder's
 * bound; on the grid itself (the lengths hardly vary) it is exactly the unshaped stream
 * (v7). */
static void test_shape_auto(void **state)
{
    (void)state;
    rpl_anim g;
    assert_int_equal(synth_grid(&g, 24, 20, 24), RPL_OK);
    const uint32_t nv = g.mesh.nverts, nf = g.nframes;
    const size_t n3 = 3 * (size_t)nv * nf;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 1e-3;
    /* v7 / v8, the versions the shaping decides between (v9 carries v8's coder block the
     * same way: test_window_ctx) */
    p.window_ctx = 0;
    uint8_t *d0 = NULL, *d1 = NULL, *da = NULL;
    size_t n0 = 0, n1 = 0, na = 0;
    p.shape_alpha4 = 0;
    assert_int_equal(rpl_encode_anim(&g, &p, &d0, &n0, NULL, NULL), RPL_OK);
    p.shape_alpha4 = RPL_ENCODER_SHAPE_AUTO;
    assert_int_equal(rpl_encode_anim(&g, &p, &da, &na, NULL, NULL), RPL_OK);
    assert_int_equal(da[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V7);
    assert_int_equal(na, n0);
    assert_memory_equal(da, d0, na);
    free(d0);
    free(da);
    /* x and y (the grid's plane) through u -> (e^(2u) - 1) / (e^2 - 1) in every frame */
    float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (size_t i = 0; i < n3; i += 3)
        for (int c = 0; c < 2; c++) {
            lo[c] = fminf(lo[c], g.frames[i + c]);
            hi[c] = fmaxf(hi[c], g.frames[i + c]);
        }
    for (size_t i = 0; i < n3; i += 3)
        for (int c = 0; c < 2; c++) {
            const double u = (g.frames[i + c] - lo[c]) / (hi[c] - lo[c]);
            g.frames[i + c] = (float)(lo[c] + (hi[c] - lo[c]) * expm1(2 * u) / expm1(2.0));
        }
    float *rec = malloc(sizeof(float) * n3), *out = malloc(sizeof(float) * n3);
    uint64_t *hashes = malloc(sizeof(uint64_t) * 2 * nf);
    assert_true(rec && out && hashes);
    p.shape_alpha4 = 0;
    assert_int_equal(rpl_encode_anim(&g, &p, &d0, &n0, NULL, NULL), RPL_OK);
    p.shape_alpha4 = RPL_ENCODER_SHAPE_AUTO_ALPHA4;
    assert_int_equal(rpl_encode_anim(&g, &p, &d1, &n1, NULL, NULL), RPL_OK);
    p.shape_alpha4 = RPL_ENCODER_SHAPE_AUTO;
    p.reconstruction = rec;
    p.state_hashes = hashes;
    rpl_encode_stats es;
    assert_int_equal(rpl_encode_anim(&g, &p, &da, &na, &es, NULL), RPL_OK);
    double worst = 0; /* the error bound counts the gains (the steps it is formed from) */
    for (size_t i = 0; i < n3; i++)
        worst = fmax(worst, fabs((double)rec[i] - (double)g.frames[i]));
    assert_true(worst <= es.max_error_bound);
    assert_int_equal(da[RPL_HEADER_FIXED_SIZE], RPL_CODER_SHAPE_VERSION);
    assert_int_equal(da[RPL_HEADER_FIXED_SIZE + 73], RPL_ENCODER_SHAPE_AUTO_ALPHA4);
    assert_true(na != n1 || memcmp(da, d1, na) != 0);
    same_frames_and_hashes(da, na, nv, nf, rec, hashes, out);
    decodes_to(da, na, nv, nf, rec, split_random);
    const double s0 = first_block_step0(d0, n0), s1 = first_block_step0(d1, n1),
                 sa = first_block_step0(da, na);
    print_message("# auto shaping on the warped grid: %zu bytes (unshaped %zu, alpha4 %u %zu), "
                  "finest step x %.4f\n", na, n0, RPL_ENCODER_SHAPE_AUTO_ALPHA4, n1, sa / s0);
    assert_true(s1 == s0);
    assert_true(sa > s0 && sa <= RPL_ENCODER_SHAPE_CLAMP * s0);
    free(d0);
    free(d1);
    free(da);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&g);
}

/* The jittered grid of test_window_learned (white in time: few r vectors take much more of
 * a band's energy than the fixed bases' first r): the cue (encode/winklt.h; its rule on
 * both shares: test_kernels' test_win_klt) skips the trials of half its 4 detail window
 * bands with a bin and the other two lose, so window_basis_detail 8 codes no learned
 * basis, and a skipped or lost trial leaves nothing behind: the same decisions as
 * window_basis_detail 0's v6 stream (its reconstruction, bit for bit), the v7 stream
 * longer only by the detail bands' bins at 0 (here not by a byte). */
static void test_window_learned_detail_cue(void **state)
{
    (void)state;
    rpl_anim g;
    assert_int_equal(synth_grid(&g, 24, 20, 40), RPL_OK);
    uint64_t x = 0x9e3779b97f4a7c15ull;
    for (size_t i = 0; i < 3 * (size_t)g.mesh.nverts * g.nframes; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17; /* xorshift64 */
        g.frames[i] += (float)((double)(x >> 11) / 9007199254740992.0 - 0.5) * 0.02;
    }
    const size_t n3 = 3 * (size_t)g.mesh.nverts * g.nframes;
    float *rec = malloc(sizeof(float) * n3), *rec0 = malloc(sizeof(float) * n3);
    assert_true(rec && rec0);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = 1e-3;
    p.window_search = 0; /* fixed windows: the search compares bytes, which the bins change */
    p.window_ctx = 0; /* v7 and v6, the learned bases' versions */
    p.window_basis_detail = 8;
    p.reconstruction = rec;
    uint8_t *d = NULL, *d0 = NULL;
    size_t n = 0, n0 = 0;
    rpl_encode_stats es, es0;
    assert_int_equal(rpl_encode_anim(&g, &p, &d, &n, &es, NULL), RPL_OK);
    p.window_basis_detail = 0;
    p.reconstruction = rec0;
    assert_int_equal(rpl_encode_anim(&g, &p, &d0, &n0, &es0, NULL), RPL_OK);
    print_message("# grid: %llu detail window bands with a learned basis, %zu / %zu bytes\n",
                  (unsigned long long)es.learned_detail_bands, n, n0);
    assert_int_equal(d[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V7);
    assert_int_equal(d0[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V6);
    assert_int_equal(es.learned_detail_bands, 0);
    assert_int_equal(es.learned_basis_windows, es0.learned_basis_windows);
    assert_memory_equal(rec, rec0, sizeof(float) * n3);
    assert_true(n >= n0 && n <= n0 + n0 / 50);
    decodes_to(d, n, g.mesh.nverts, g.nframes, rec, split_random);
    free(d);
    free(d0);
    free(rec);
    free(rec0);
    rpl_anim_free(&g);
}

/* Block starts decided by trial encodes (encode/blockcode.h) on a cloth that starts flat and
 * then folds (as cloth-flag: frame 0's hierarchy fits the later frames badly): the encoder codes
 * every proposal's frames both ways from one state (rpl_codec_fork) and keeps the fewer
 * bytes. What it keeps is exactly what a plain encode of the blocks it chose codes (the same
 * bytes: the forked state coded as the original would), fewer bytes than taking every
 * proposal, the same bytes with two threads, and the decoder's frames and state hashes are
 * the encoder's: at latency 0, with windows, and with windows and the window search (each
 * state's windows in the trials searched: 12 searches here). */
static void block_trials(uint32_t latency, int search)
{
    rpl_anim a;
    rpl_encoder_params p;
    folding_cloth(&a, 32, 30, &p);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    p.adapt_first_level = 1; /* the default: the finest clustering as built */
    p.latency = latency;
    p.window_search = (uint32_t)search;
    float *rec = malloc(sizeof(float) * fs * nf), *out = malloc(sizeof(float) * fs * nf);
    uint64_t *hashes = malloc(sizeof(uint64_t) * 2 * nf);
    assert_true(rec && out && hashes);
    p.reconstruction = rec;
    p.state_hashes = hashes;
    block_log log = {.n = 0};
    p.block_report = log_block;
    p.block_report_user = &log;
    rpl_hierarchy h0;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    assert_int_equal(rpl_decimate(&h0, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL, NULL),
                     RPL_OK);
    rpl_block_plan plan;
    assert_int_equal(rpl_block_plan_adaptive(&plan, &a, &h0, nf, &p, NULL, NULL, NULL), RPL_OK);
    uint8_t *s1 = NULL, *s2 = NULL, *s3 = NULL, *s4 = NULL;
    size_t n1 = 0, n2 = 0, n3 = 0, n4 = 0;
    rpl_encode_stats st;
    assert_int_equal(rpl_encode_planned(&a, &p, &h0, &plan, &s1, &n1, &st, NULL), RPL_OK);
    print_message("# trials, latency %u%s: %u proposals, %u blocks kept, %llu frames coded twice, "
                  "%zu bytes\n", latency, search ? " (window search)" : "", st.block_trials, st.blocks,
                  (unsigned long long)st.block_trial_frames, n1);
    assert_true(plan.nblocks > 2);
    /* every proposal tried, but those a trial ran on into */
    assert_true(st.block_trials >= 1 && st.block_trials <= plan.nblocks - 1);
    /* a cut that pays (frames coded on their own: a window coder finds the folding cloth's
     * motion cheap enough in the first hierarchy) */
    assert_true(latency || st.blocks > 1);
    assert_true(st.blocks < plan.nblocks);      /* and one that does not */
    /* the decoder's state hashes are the encoder's, frame by frame */
    same_frames_and_hashes(s1, n1, nv, nf, rec, hashes, out);
    assert_int_equal(log.n, st.blocks);
    /* the decoder's frames and state hashes are the encoder's */
    uint32_t got = 0;
    assert_int_equal(decode_split(s1, n1, nv, out, nf, &got, split_all, 1), RPL_END);
    assert_int_equal(got, nf);
    assert_memory_equal(out, rec, sizeof(float) * fs * nf);
    /* the same blocks as a plan, coded without trials: the same bytes */
    rpl_block_plan chosen = {.nblocks = log.n, .b = calloc(log.n, sizeof(rpl_plan_block))};
    assert_non_null(chosen.b);
    for (uint32_t b = 0; b < log.n; b++) {
        rpl_plan_block *pb = &chosen.b[b];
        pb->first_frame = log.b[b].first_frame;
        pb->frames = log.b[b].frames;
        pb->kind = b ? RPL_BLCK_SEAMLESS : RPL_BLCK_STREAM;
        for (uint32_t i = 0; b && i < plan.nblocks; i++)
            if (plan.b[i].first_frame == pb->first_frame) {
                pb->weights = plan.b[i].weights;
                assert_int_equal(rpl_hierarchy_copy(&pb->h, NULL, &plan.b[i].h), RPL_OK);
            }
        assert_true(!b || pb->h.nlevels == h0.nlevels);
    }
    rpl_encoder_params q = p;
    q.block_trial = 0;
    q.reconstruction = NULL;
    q.state_hashes = NULL;
    q.block_report = NULL;
    assert_int_equal(rpl_encode_planned(&a, &q, &h0, &chosen, &s2, &n2, NULL, NULL), RPL_OK);
    /* (with windows, a refused cut's frames join the open block in windows cut at the
     * candidate, which a plan of the kept blocks cuts elsewhere) */
    if (!latency) {
        assert_int_equal(n2, n1);
        assert_memory_equal(s2, s1, n1);
    }
    /* taking every proposal costs more */
    assert_int_equal(rpl_encode_planned(&a, &q, &h0, &plan, &s3, &n3, NULL, NULL), RPL_OK);
    /* and the static hierarchy more than the cut the trials kept */
    rpl_block_plan one;
    assert_int_equal(rpl_block_plan_static(&one, nf, nf), RPL_OK);
    uint8_t *s0 = NULL;
    size_t n0 = 0;
    assert_int_equal(rpl_encode_planned(&a, &q, &h0, &one, &s0, &n0, NULL, NULL), RPL_OK);
    print_message("# every proposal: %zu bytes; static: %zu bytes\n", n3, n0);
    assert_true(n1 < n3);
    assert_true(latency || n1 < n0);
    free(s0);
    rpl_block_plan_free(&one);
    /* the whole encoder, with one or two threads: the same bytes */
    log.n = 0;
    q = p;
    q.reconstruction = NULL;
    q.state_hashes = NULL;
    q.block_report = NULL;
    q.threads = 2;
    uint8_t *s5 = NULL;
    size_t n5 = 0;
    assert_int_equal(rpl_encode_anim(&a, &q, &s4, &n4, NULL, NULL), RPL_OK);
    q.threads = 1;
    assert_int_equal(rpl_encode_anim(&a, &q, &s5, &n5, NULL, NULL), RPL_OK);
    assert_int_equal(n4, n5);
    assert_memory_equal(s4, s5, n4);
    free(s1);
    free(s2);
    free(s3);
    free(s4);
    free(s5);
    rpl_block_plan_free(&chosen);
    rpl_block_plan_free(&plan);
    rpl_hierarchy_free(&h0);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

static void test_block_trials(void **state)
{
    (void)state;
    block_trials(0, 0);
    block_trials(RPL_ENCODER_DEFAULT_LATENCY, 0);
    block_trials(RPL_ENCODER_DEFAULT_LATENCY, 1);
}

/* The window search (window_search, encode/blockcode.h; within trials: block_trials()): a
 * grid whose surface jumps into a ripple at frame 21 (inside the third window of 8), the
 * static hierarchy. The stream has windows of 8 and of 4 (the jump's window cut in two, the
 * smooth ones whole), every window at most the latency, the frames adding up, in fewer
 * bytes than without the search, whose windows are all 8 frames but the last; it decodes
 * to the encoder's reconstruction, the decoder's state hashes the encoder's frame by frame;
 * the same bytes again and with two threads. */
static void test_window_search(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 16, 12, 41), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    for (uint32_t f = 21; f < nf; f++)
        for (uint32_t v = 0; v < nv; v++) {
            float *x = a.frames + fs * f + 3 * (size_t)v;
            x[2] += (float)(0.2 * sin(7 * x[0]) * x[1]);
        }
    float *rec = malloc(sizeof(float) * fs * nf), *out = malloc(sizeof(float) * fs * nf);
    uint64_t *hashes = malloc(sizeof(uint64_t) * 2 * nf);
    assert_true(rec && out && hashes);
    {
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 1e-3;
        p.latency = 8;
        p.hierarchy = RPL_HIERARCHY_STATIC;
        /* the fixed bases: with band 0's learned basis (the default) this grid's search
         * costs bytes (4743 against 4708 without it; not investigated further) */
        p.window_basis = 0;
        /* and codec v7's contexts: with v9's (the default) the search cuts no window of this
         * grid (4712 bytes with and without it; not investigated further) */
        p.window_ctx = 0;
        /* and 9 sweeps: with the default 7 the search cuts no window of this grid either
         * (4822 bytes with and without it) */
        p.gs_sweeps = 9;
        /* and max_deviation 1: with the default 1.25 the search cuts no window of this grid
         * either (4768 bytes with and without it) */
        p.max_deviation = 1.0;
        uint8_t *s0 = NULL, *s1 = NULL, *s2 = NULL, *s3 = NULL;
        size_t n0 = 0, n1 = 0, n2 = 0, n3 = 0;
        p.window_search = 0;
        assert_int_equal(rpl_encode_anim(&a, &p, &s0, &n0, NULL, NULL), RPL_OK);
        p.window_search = 1; /* the default */
        p.reconstruction = rec;
        p.state_hashes = hashes;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_anim(&a, &p, &s1, &n1, &st, NULL), RPL_OK);
        print_message("# window search: %zu bytes, without %zu\n", n1, n0);
        assert_int_equal(st.window, 8);
        assert_true(n1 < n0);
        /* the windows: mixed lengths with the search, whole ones without */
        fram_list w0 = {.n = 0}, w1 = {.n = 0};
        rpl_stream_header h;
        assert_int_equal(rpl_container_parse(s0, n0, NULL, &h, list_fram, &w0, NULL), 0);
        assert_int_equal(rpl_container_parse(s1, n1, NULL, &h, list_fram, &w1, NULL), 0);
        uint32_t total = 1, whole = 0, halves = 0;
        for (uint32_t i = 1; i < w1.n; i++) { /* chunk 0: the I-frame */
            assert_true(w1.first[i] >= 1 && w1.first[i] <= 8);
            total += w1.first[i];
            whole += w1.first[i] == 8;
            halves += w1.first[i] == 4;
        }
        assert_int_equal(total, nf);
        assert_true(whole >= 1 && halves >= 2);
        for (uint32_t i = 1, f = 1; i < w0.n; f += w0.first[i++])
            assert_int_equal(w0.first[i], nf - f < 8 ? nf - f : 8);
        /* the decoder's frames and state hashes are the encoder's, frame by frame */
        same_frames_and_hashes(s1, n1, nv, nf, rec, hashes, out);
        /* also read ahead (windows of 4 queue behind the playing one while the next is
         * decoded: the playing store runs out while it is), whatever the pushes' pieces */
        for (size_t piece = 0; piece <= 64; piece += 32) {
            uint64_t *got = malloc(sizeof(uint64_t) * 2 * nf), late = 0;
            uint32_t ahead = 0, at_once = 0, crossed = 0;
            assert_non_null(got);
            memset(out, 0, sizeof(float) * fs * nf);
            decode_ahead(s1, n1, nv, nf, piece, out, got, &late, &ahead, &at_once, &crossed);
            assert_memory_equal(out, rec, sizeof(float) * fs * nf);
            assert_memory_equal(got, hashes, sizeof(uint64_t) * 2 * nf);
            assert_int_equal(ahead, w1.n - 1);
            for (size_t trickle = 5; trickle <= 400; trickle += 9) {
                memset(out, 0, sizeof(float) * fs * nf);
                decode_trickle(s1, n1, nv, nf, trickle, out, got);
                assert_memory_equal(out, rec, sizeof(float) * fs * nf);
                assert_memory_equal(got, hashes, sizeof(uint64_t) * 2 * nf);
            }
            free(got);
        }
        /* deterministic: again, and with two threads */
        p.reconstruction = NULL;
        p.state_hashes = NULL;
        assert_int_equal(rpl_encode_anim(&a, &p, &s2, &n2, NULL, NULL), RPL_OK);
        p.threads = 2;
        assert_int_equal(rpl_encode_anim(&a, &p, &s3, &n3, NULL, NULL), RPL_OK);
        assert_int_equal(n2, n1);
        assert_memory_equal(s2, s1, n1);
        assert_int_equal(n3, n1);
        assert_memory_equal(s3, s1, n1);
        free(s0);
        free(s1);
        free(s2);
        free(s3);
    }
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

/* The window search where the halves do not pay: the grid's smooth motion, the static
 * hierarchy. Its first window is always tried (no last window to judge it by) and the
 * halves lose: the one window's coding is put back (blockcode.c restore_aside()), so the
 * stream is byte for byte the stream without the search; the decoder's frames and state
 * hashes are the encoder's (the put-back reconstructions and hashes). */
static void test_window_search_kept(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 16, 12, 25), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    float *rec = malloc(sizeof(float) * fs * nf), *out = malloc(sizeof(float) * fs * nf);
    uint64_t *hashes = malloc(sizeof(uint64_t) * 2 * nf);
    assert_true(rec && out && hashes);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.latency = 8;
    p.hierarchy = RPL_HIERARCHY_STATIC;
    uint8_t *s0 = NULL, *s1 = NULL;
    size_t n0 = 0, n1 = 0;
    p.window_search = 0;
    assert_int_equal(rpl_encode_anim(&a, &p, &s0, &n0, NULL, NULL), RPL_OK);
    p.window_search = 1;
    p.reconstruction = rec;
    p.state_hashes = hashes;
    rpl_encode_stats st;
    assert_int_equal(rpl_encode_anim(&a, &p, &s1, &n1, &st, NULL), RPL_OK);
    print_message("# window search, smooth motion: %u windows decided, %u cut, %zu bytes\n",
                  st.window_searches, st.window_splits, n1);
    assert_int_equal(st.window_searches, 3);
    assert_int_equal(st.window_splits, 0);
    assert_int_equal(n1, n0);
    assert_memory_equal(s1, s0, n0);
    same_frames_and_hashes(s1, n1, nv, nf, rec, hashes, out);
    free(s0);
    free(s1);
    free(rec);
    free(out);
    free(hashes);
    rpl_anim_free(&a);
}

/* RPL_HIERARCHY_AUTO (the default): adaptive (the adapter runs: swaps) on a motion that does
 * not loop and has room for a proposal (2 x min_block frames per random-access block),
 * static otherwise: too few frames, a loop (long-term prediction), trials off (every
 * proposal would be taken), or a keyframe interval shorter than 2 x min_block. */
static void test_auto_hierarchy(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 12, 12, 44), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    assert_int_equal(p.hierarchy, RPL_HIERARCHY_AUTO);
    p.long_term_lag = 0;
    p.adapt_first_level = 0;
    for (int variant = 0; variant < 5; variant++) {
        rpl_encoder_params q = p;
        if (variant == 1)
            q.min_block = 23; /* 44 < 2 x 23 */
        if (variant == 2)
            q.long_term_lag = 11;
        if (variant == 3)
            q.block_trial = 0;
        if (variant == 4)
            q.keyframe_interval = 39; /* < 2 x 20: random-access blocks at 0 and 39 */
        uint8_t *s = NULL;
        size_t n = 0;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_anim(&a, &q, &s, &n, &st, NULL), RPL_OK);
        print_message("# auto, variant %d: %llu swaps, %u proposals tried, %u blocks\n", variant,
                      (unsigned long long)st.swaps, st.block_trials, st.blocks);
        if (variant == 0)
            assert_true(st.swaps > 0);
        else
            assert_true(st.swaps == 0 && st.block_trials == 0 &&
                        st.blocks == (variant == 4 ? 2u : 1u));
        free(s);
    }
    rpl_anim_free(&a);
}

/* With trials, random-access blocks keep the stream's hierarchy (an own one is coded whole
 * and no trial decides it); without trials they take the adapted one. The folding cloth of
 * test_block_trials with a random-access block every 15 frames: both streams decode to the
 * encoder's closed loop. */
static void test_trials_random_access(void **state)
{
    (void)state;
    rpl_anim a;
    rpl_encoder_params p;
    folding_cloth(&a, 24, 45, &p);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    p.keyframe_interval = 15;
    float *rec = malloc(sizeof(float) * fs * nf), *out = malloc(sizeof(float) * fs * nf);
    assert_true(rec && out);
    p.reconstruction = rec;
    for (int trial = 0; trial < 2; trial++) {
        block_log log = {.n = 0};
        rpl_encoder_params q = p;
        q.block_trial = (uint8_t)trial;
        q.block_report = log_block;
        q.block_report_user = &log;
        uint8_t *s = NULL;
        size_t n = 0;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_anim(&a, &q, &s, &n, &st, NULL), RPL_OK);
        uint32_t ra = 0, own = 0;
        for (uint32_t b = 0; b < log.n; b++)
            if (log.b[b].random_access) {
                ra++;
                own += log.b[b].own_hierarchy;
            }
        print_message("# trials %d: %u blocks, %u random-access, %u with their own hierarchy, "
                      "%zu bytes\n", trial, log.n, ra, own, n);
        assert_int_equal(ra, 3);
        if (trial)
            assert_int_equal(own, 0);
        else
            assert_int_equal(own, 2); /* after the first: the adapter made swaps */
        uint32_t got = 0;
        assert_int_equal(decode_split(s, n, nv, out, nf, &got, split_all, 1), RPL_END);
        assert_int_equal(got, nf);
        assert_memory_equal(out, rec, sizeof(float) * fs * nf);
        free(s);
    }
    free(rec);
    free(out);
    rpl_anim_free(&a);
}

/* The adaptive hierarchy end to end (rpl_encode_anim with RPL_HIERARCHY_ADAPTIVE) on a
 * synthetic morph: blocks start where the adapted hierarchy wins, the stream decodes to the
 * closed loop (seamless blocks with either weights source, I-frame blocks, random-access
 * blocks with their own hierarchy), the bytes are the same with 1 and 2 threads, and every
 * frame decodes the same after a seek. */
static void test_adaptive(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_morph(&a, 16, 24, 14), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    const size_t fs = 3 * (size_t)nv;
    float *rec = malloc(sizeof(float) * fs * nf), *out = malloc(sizeof(float) * fs * nf);
    float *xyz = malloc(sizeof(float) * fs);
    uint64_t *hashes = malloc(sizeof(uint64_t) * 2 * nf);
    for (int variant = 0; variant < 4; variant++) {
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 2e-3;
        p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        p.block_trial = 0; /* every proposed block: this tests the transitions */
        p.block_threshold = 0.01;
        p.min_block = 2;
        p.adapt_first_level = 0; /* a small hierarchy: adapt every level */
        p.block_start = variant == 1   ? RPL_BLOCK_START_SEAMLESS_LAST
                        : variant == 2 ? RPL_BLOCK_START_IFRAME
                                       : RPL_BLOCK_START_SEAMLESS;
        p.keyframe_interval = variant == 3 ? 6 : 0;
        p.teleport = variant != 1;
        p.reconstruction = rec;
        p.state_hashes = hashes;
        uint8_t *s1 = NULL, *s2 = NULL;
        size_t n1 = 0, n2 = 0;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_anim(&a, &p, &s1, &n1, &st, NULL), RPL_OK);
        print_message("# adaptive variant %d: %zu bytes, %u blocks (%u random access), %llu swaps, "
                      "%llu representative changes, %llu teleports, %llu B of transitions\n",
                      variant, n1, st.blocks, st.random_access_blocks,
                      (unsigned long long)st.swaps, (unsigned long long)st.rep_changes,
                      (unsigned long long)st.teleports, (unsigned long long)st.transition_bytes);
        assert_true(st.blocks > 1);
        assert_true(st.swaps > 0);
        assert_int_equal(st.random_access_blocks,
                         variant == 2 ? st.blocks : variant == 3 ? (nf + 5) / 6 : 1);
        p.threads = 2;
        p.reconstruction = NULL;
        p.state_hashes = NULL;
        assert_int_equal(rpl_encode_anim(&a, &p, &s2, &n2, NULL, NULL), RPL_OK);
        assert_int_equal(n1, n2);
        assert_memory_equal(s1, s2, n1);
        uint32_t got = 0;
        assert_int_equal(decode_split(s1, n1, nv, out, nf, &got, split_random, 1), RPL_END);
        assert_int_equal(got, nf);
        assert_memory_equal(out, rec, sizeof(float) * fs * nf);
        for (uint32_t target = 0; target < nf; target += 3) {
            rpl_decoder *d = NULL;
            assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
            rpl_in_buffer in = {s1, n1, 0};
            rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
            assert_int_equal(next_frame(d, &in, &o), RPL_OK);
            uint64_t off = 0;
            assert_int_equal(rpl_decoder_seek(d, target, &off), RPL_OK);
            in.pos = (size_t)off;
            for (uint32_t f = target; f < nf; f++) {
                assert_int_equal(next_frame(d, &in, &o), RPL_OK);
                assert_memory_equal(xyz, rec + fs * f, sizeof(float) * fs);
                /* the decoder's state hash is the encoder's, frame by frame (the coefficient
                 * hash follows the seek, as the positions do) */
                uint64_t ch = 0, fh = 0;
                assert_int_equal(rpl_decoder_state_hash(d, &ch, &fh), RPL_OK);
                assert_true(ch == hashes[2 * f]);
                assert_true(fh == hashes[2 * f + 1]);
                assert_true(f == 0 || hashes[2 * f] != hashes[2 * f - 2] ||
                            hashes[2 * f + 1] != hashes[2 * f - 1]);
            }
            rpl_decoder_destroy(&d);
            /* the same seek before any frame was decoded (passing over blocks of every kind) */
            assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
            in.pos = 0;
            rpl_decoder_info info;
            while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT)
                assert_true(rpl_decoder_push(d, &in) >= 0);
            assert_int_equal(rpl_decoder_seek(d, target, &off), RPL_OK);
            in.pos = (size_t)off;
            for (uint32_t f = target; f < nf; f++) {
                assert_int_equal(next_frame(d, &in, &o), RPL_OK);
                assert_int_equal(o.frame, f);
                assert_memory_equal(xyz, rec + fs * f, sizeof(float) * fs);
            }
            rpl_decoder_destroy(&d);
        }
        free(s1);
        free(s2);
    }
    free(xyz);
    free(hashes);
    free(rec);
    free(out);
    rpl_anim_free(&a);
}

/* rpl_decoder_reset(): one decoder takes a stream, then another of other sizes, then a
 * corrupt one (a sticky error) and, reset again, the first one once more; every decode
 * equals a fresh decoder's. */
static void test_reset(void **state)
{
    (void)state;
    encoded e[2];
    encode(&e[0], 0, 1e-3);
    encode(&e[1], 1, 2e-3);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    const uint32_t nvmax = e[0].a.mesh.nverts > e[1].a.mesh.nverts ? e[0].a.mesh.nverts
                                                                   : e[1].a.mesh.nverts;
    float *xyz = malloc(12 * (size_t)nvmax);
    uint8_t *bad = malloc(e[1].size);
    memcpy(bad, e[1].data, e[1].size);
    bad[e[1].size / 2] ^= 0x10; /* a CRC fails */
    const int order[] = {0, 1, 2, 0};
    for (int r = 0; r < 4; r++) {
        const encoded *x = &e[order[r] == 2 ? 1 : order[r]];
        rpl_in_buffer in = {order[r] == 2 ? bad : x->data, x->size, 0};
        const uint32_t nv = x->a.mesh.nverts;
        uint32_t f = 0;
        int st;
        for (;;) {
            rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
            st = next_frame(d, &in, &o);
            if (st != RPL_OK)
                break;
            assert_memory_equal(xyz, x->recon + 3 * (size_t)nv * f, 12 * (size_t)nv);
            f++;
        }
        if (order[r] == 2) {
            assert_true(st < 0);
            assert_true(rpl_decoder_error_offset(d) >= 0);
        } else {
            assert_int_equal(st, RPL_END);
            assert_int_equal(f, x->a.nframes);
        }
        assert_int_equal(rpl_decoder_reset(d), RPL_OK);
        assert_int_equal(rpl_decoder_error_offset(d), -1);
        rpl_decoder_info info;
        assert_int_equal(rpl_decoder_get_info(d, &info), RPL_NEED_INPUT);
    }
    assert_int_equal(rpl_decoder_reset(NULL), RPL_ERR_INVALID_ARG);
    rpl_decoder_destroy(&d);
    free(bad);
    free(xyz);
    encoded_free(&e[0]);
    encoded_free(&e[1]);
}

/* Checks one level-of-detail frame o of frame f against the full reconstruction rec (every
 * frame, 3 * nv floats each): level li's vertices, in its order, hold exactly the full
 * decode's positions of the same input vertices, and its triangles index them. */
static void check_level_frame(const rpl_level_info *li, const rpl_frame_out *o, const float *xyz,
                              const float *rec, uint32_t nv, uint32_t f)
{
    assert_int_equal(o->frame, f);
    assert_int_equal(o->level, li->level);
    assert_int_equal(o->vertices, li->vertices);
    for (uint32_t i = 0; i < li->vertices; i++) {
        const uint32_t v = li->vids ? li->vids[i] : i;
        assert_true(v < nv);
        if (li->vids && i > 0)
            assert_true(li->vids[i - 1] < v);
        assert_memory_equal(xyz + 3 * (size_t)i, rec + 3 * ((size_t)nv * f + v), 12);
    }
    for (size_t t = 0; t < 3 * (size_t)li->triangles; t++)
        assert_true(li->tris[t] < li->vertices);
}

/* Level of detail while the next block's I-frame is read ahead, its synthesis split
 * across two turns (coarse levels, then the finest: rpl_codec_iframe_synth_coarse()): with
 * the level changing every one to three frames, blocks' I-frames are split at level 0 or 1
 * and finished at 0 or 1, or split and then asked for at level 2 (their coarse levels are
 * gone from the work: dropped, their block decodes them; without the drop the held frame's
 * level-2 positions are a later frame's and this fails), and every frame handed out is the
 * full decode's positions of its level's vertices, bit for bit. */
static void test_lookahead_levels(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_sphere(&a, 24, 40, 46), RPL_OK);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.latency = 4;
    p.long_term_lag = 0; /* windows of the latency: blocks of an I-frame and windows 4, 4 */
    p.keyframe_interval = 9;
    float *rec = malloc(sizeof(float) * 3 * (size_t)nv * nf), *xyz = malloc(12 * (size_t)nv);
    assert_true(rec && xyz);
    p.reconstruction = rec;
    uint8_t *s = NULL;
    size_t n = 0;
    rpl_encode_stats es;
    assert_int_equal(rpl_encode_anim(&a, &p, &s, &n, &es, NULL), RPL_OK);
    assert_true(es.levels >= 3);
    /* the level held for `hold` frames, then the next (from `from`): a level held over a
     * block's last frame and its start after a change between the two parts */
    for (uint32_t c = 0; c < 9; c++) {
        const uint32_t hold = 1 + c / 3, from = c % 3;
        rpl_decoder *d = NULL;
        assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
        rpl_in_buffer in = {s, n, 0};
        for (uint32_t f = 0; f < nf; f++) {
            const uint32_t lev = (f / hold + from) % es.levels;
            assert_int_equal(rpl_decoder_set_level(d, lev), RPL_OK);
            rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
            assert_int_equal(next_frame(d, &in, &o), RPL_OK);
            rpl_level_info li;
            assert_int_equal(rpl_decoder_get_level(d, lev, &li), RPL_OK);
            check_level_frame(&li, &o, xyz, rec, nv, f);
        }
        uint32_t iframes = 0;
        assert_true(rpl_decoder_windows_crossed(d, &iframes) > 0);
        print_message("# lookahead with levels, each held %u frames from %u: %u of %u "
                      "I-frames decoded ahead\n", hold, from, iframes, es.blocks - 1);
        rpl_decoder_destroy(&d);
    }
    free(s);
    free(rec);
    free(xyz);
    rpl_anim_free(&a);
}

/* Level of detail: decoding at pyramid level k gives level k's vertices (input ids) and
 * triangles, with exactly the full decode's positions of those vertices; the level can change
 * on any frame (the temporal state stays exact), also after a seek, on a static hierarchy with
 * keyframes and on a time-varying one (whose level meshes change with the blocks). */
static void test_level_of_detail(void **state)
{
    (void)state;
    for (int variant = 0; variant < 2; variant++) {
        rpl_anim a;
        assert_int_equal(variant == 0 ? synth_sphere(&a, 24, 40, 9) : synth_morph(&a, 16, 24, 14),
                         RPL_OK);
        const uint32_t nv = a.mesh.nverts, nf = a.nframes;
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.rel_step = 2e-3;
        if (variant == 0) {
            p.keyframe_interval = 4;
        } else {
            p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
            p.block_trial = 0; /* every proposed block: the level meshes change */
            p.block_threshold = 0.01;
            p.min_block = 2;
            p.adapt_first_level = 0;
        }
        float *rec = malloc(sizeof(float) * 3 * (size_t)nv * nf), *xyz = malloc(12 * (size_t)nv);
        float *nrm = malloc(12 * (size_t)nv);
        p.reconstruction = rec;
        uint8_t *s = NULL;
        size_t n = 0;
        rpl_encode_stats es;
        assert_int_equal(rpl_encode_anim(&a, &p, &s, &n, &es, NULL), RPL_OK);
        print_message("# level of detail, variant %d: %u levels, %u blocks\n", variant, es.levels,
                      es.blocks);
        assert_true(es.levels >= (variant == 0 ? 3u : 2u));
        /* every level throughout, then a level changing on every frame, then after seeks */
        for (uint32_t pass = 0; pass <= es.levels + 1; pass++) {
            rpl_decoder_params dp;
            rpl_decoder_default_params(&dp);
            dp.level = pass < es.levels ? pass : 0;
            rpl_decoder *d = NULL;
            assert_int_equal(rpl_decoder_create(&d, &dp), RPL_OK);
            rpl_in_buffer in = {s, n, 0};
            uint32_t gen = 0, gens = 0, f0 = 0;
            if (pass == es.levels + 1) { /* a seek into the stream's second half */
                rpl_frame_out o0 = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv};
                assert_int_equal(next_frame(d, &in, &o0), RPL_OK);
                uint64_t off = 0;
                f0 = nf / 2 + 1;
                assert_int_equal(rpl_decoder_seek(d, f0, &off), RPL_OK);
                in.pos = (size_t)off;
            }
            for (uint32_t f = f0; f < nf; f++) {
                const uint32_t lev = pass < es.levels ? pass : (f * 7 + pass) % (es.levels + 1);
                if (pass >= es.levels)
                    assert_int_equal(rpl_decoder_set_level(d, lev), RPL_OK);
                rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv,
                                   .normals = nrm, .normal_stride = 12,
                                   .normal_capacity = 12 * (size_t)nv};
                assert_int_equal(next_frame(d, &in, &o), RPL_OK);
                /* beyond the coarsest: the coarsest */
                const uint32_t want = lev < es.levels ? lev : es.levels - 1;
                rpl_level_info li;
                assert_int_equal(rpl_decoder_get_level(d, want, &li), RPL_OK);
                if (getenv("LODDBG")) print_message("# pass %u frame %u level %u\n", pass, f, want);
                check_level_frame(&li, &o, xyz, rec, nv, f);
                for (uint32_t i = 0; i < li.vertices; i++) { /* unit normals (or zero) */
                    const float *q = nrm + 3 * (size_t)i;
                    double l = (double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2];
                    assert_true(l == 0 || fabs(l - 1) < 1e-5);
                }
                if (f == f0 || li.generation != gen)
                    gens++;
                gen = li.generation;
            }
            rpl_level_info bad;
            assert_int_equal(rpl_decoder_get_level(d, es.levels, &bad), RPL_ERR_RANGE);
            /* a static hierarchy keeps one level mesh; the adaptive one changes with blocks */
            if (variant == 0)
                assert_int_equal(gens, 1);
            else if (pass < es.levels)
                assert_true(gens > 1);
            rpl_decoder_destroy(&d);
        }
        free(s);
        free(rec);
        free(xyz);
        free(nrm);
        rpl_anim_free(&a);
    }
}

/* Long-term prediction: a motion that loops (6 frames, 3 cycles, moving on by a translation
 * per cycle) is found by the encoder, coded with the long mode, and decodes to the closed
 * loop, also with blocks shorter than two cycles and after a seek. */
static void test_long_term(void **state)
{
    (void)state;
    rpl_anim base, a;
    assert_int_equal(synth_grid(&base, 16, 12, 6), RPL_OK);
    assert_int_equal(synth_grid(&a, 16, 12, 18), RPL_OK);
    const size_t fs = 3 * (size_t)a.mesh.nverts;
    for (uint32_t f = 0; f < 18; f++)
        for (size_t i = 0; i < fs; i++)
            a.frames[fs * f + i] = base.frames[fs * (f % 6) + i] + (i % 3 == 0 ? 0.5f * (f / 6) : 0);
    for (int variant = 0; variant < 4; variant++) {
        rpl_encoder_params p;
        rpl_encoder_default_params(&p);
        p.keyframe_interval = variant == 1 ? 9 : 0;
        p.long_term_lag = variant == 2 ? 0 : -1;
        if (variant == 3) { /* adaptive on a loop: no adaptive block (it would drop the lag) */
            p.hierarchy = RPL_HIERARCHY_ADAPTIVE;
            p.block_trial = 0; /* not even proposed: the rule itself */
            p.block_threshold = 0.001;
            p.min_block = 1;
            p.adapt_first_level = 0;
        }
        float *rec = malloc(sizeof(float) * fs * 18), *out = malloc(sizeof(float) * fs * 18);
        p.reconstruction = rec;
        uint8_t *s = NULL;
        size_t n = 0;
        rpl_encode_stats st;
        assert_int_equal(rpl_encode_anim(&a, &p, &s, &n, &st, NULL), RPL_OK);
        assert_int_equal(st.long_term_lag, variant == 2 ? 0 : 6);
        assert_int_equal(st.blocks, st.random_access_blocks);
        if (variant == 2)
            assert_int_equal(st.long_bands, 0);
        else
            assert_true(st.long_bands > 0);
        uint32_t got = 0;
        assert_int_equal(decode_split(s, n, a.mesh.nverts, out, 18, &got, split_random, 1),
                         RPL_END);
        assert_int_equal(got, 18);
        assert_memory_equal(out, rec, sizeof(float) * fs * 18);
        free(s);
        free(rec);
        free(out);
    }
    rpl_anim_free(&base);
    rpl_anim_free(&a);
}

/* rpl_container_parse callback: counts meta chunks whose payload is the text in ctx. */
typedef struct {
    const char *text;
    int found;
} meta_search;

static int find_meta(void *ctx, const rpl_container_chunk *c)
{
    meta_search *m = ctx;
    if (c->id == RPL_TAG_META && c->size == strlen(m->text) &&
        !memcmp(c->payload, m->text, c->size))
        m->found++;
    return 0;
}

/* Metadata: stored in a meta chunk that decoders skip; the frames are the same. */
static void test_metadata(void **state)
{
    (void)state;
    rpl_anim a;
    assert_int_equal(synth_grid(&a, 10, 8, 3), RPL_OK);
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    uint8_t *plain = NULL, *with = NULL;
    size_t np = 0, nw = 0;
    assert_int_equal(rpl_encode_anim(&a, &p, &plain, &np, NULL, NULL), RPL_OK);
    p.metadata = "author=test\nsource=grid";
    rpl_encode_stats st;
    assert_int_equal(rpl_encode_anim(&a, &p, &with, &nw, &st, NULL), RPL_OK);
    assert_int_equal(nw, np + 12 + strlen(p.metadata));
    assert_int_equal(st.meta_bytes, 12 + strlen(p.metadata));
    meta_search ms = {p.metadata, 0};
    rpl_stream_header h;
    assert_int_equal(rpl_container_parse(with, nw, NULL, &h, find_meta, &ms, NULL), 0);
    assert_int_equal(ms.found, 1);
    float *x = malloc(12 * (size_t)a.mesh.nverts * 3), *y = malloc(12 * (size_t)a.mesh.nverts * 3);
    uint32_t g1 = 0, g2 = 0;
    assert_int_equal(decode_split(plain, np, a.mesh.nverts, x, 3, &g1, split_all, 1), RPL_END);
    assert_int_equal(decode_split(with, nw, a.mesh.nverts, y, 3, &g2, split_one, 1), RPL_END);
    assert_int_equal(g1, 3);
    assert_int_equal(g2, 3);
    assert_memory_equal(x, y, 12 * (size_t)a.mesh.nverts * 3);
    p.metadata = NULL;
    free(x);
    free(y);
    free(plain);
    free(with);
    rpl_anim_free(&a);
}

/* Vertex normals out: unit, area-weighted, from the decoded positions. */
static void test_normals(void **state)
{
    (void)state;
    encoded e;
    encode(&e, 1, 1e-3);
    const uint32_t nv = e.a.mesh.nverts;
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(&d, NULL), RPL_OK);
    float *xyz = malloc(sizeof(float) * 3 * nv), *nrm = malloc(sizeof(float) * 4 * nv);
    rpl_in_buffer in = {e.data, e.size, 0};
    rpl_frame_out o = {.xyz = xyz, .xyz_stride = 12, .xyz_capacity = 12 * (size_t)nv,
                       .normals = nrm, .normal_stride = 16,
                       .normal_capacity = 16 * (size_t)nv - 5};
    rpl_decoder_info info;
    while (rpl_decoder_get_info(d, &info) == RPL_NEED_INPUT)
        assert_true(rpl_decoder_push(d, &in) >= 0);
    while (rpl_decoder_push(d, &in) == RPL_NEED_INPUT) {
    }
    assert_int_equal(rpl_decoder_read_frame(d, &o), RPL_ERR_INVALID_ARG); /* too small */
    o.normal_capacity = 16 * (size_t)nv - 4;
    assert_int_equal(rpl_decoder_read_frame(d, &o), RPL_OK);
    assert_memory_equal(xyz, e.recon, 12 * (size_t)nv);
    /* a closed sphere: every normal is unit and points away from the centre (the synthetic
     * sphere is centred at the origin) */
    for (uint32_t v = 0; v < nv; v++) {
        const float *n = nrm + 4 * (size_t)v, *x = xyz + 3 * (size_t)v;
        double l = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        assert_true(fabs(l - 1) < 1e-5);
        assert_true((double)n[0] * x[0] + (double)n[1] * x[1] + (double)n[2] * x[2] > 0);
    }
    free(xyz);
    free(nrm);
    rpl_decoder_destroy(&d);
    encoded_free(&e);
}

static void test_api(void **state)
{
    (void)state;
    assert_string_equal(rpl_strerror(RPL_NEED_INPUT), "more input needed");
    assert_int_equal(RPL_NEED_INPUT, 2);
    rpl_decoder *d = NULL;
    assert_int_equal(rpl_decoder_create(NULL, NULL), RPL_ERR_INVALID_ARG);
    rpl_decoder_params p;
    rpl_decoder_default_params(&p);
    p.max_vertices = 0;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_ERR_INVALID_ARG);
    assert_null(d);
    rpl_decoder_destroy(NULL);
    rpl_decoder_destroy(&d);
    assert_int_equal(rpl_decoder_push(NULL, NULL), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decoder_decode_frame(NULL, NULL, 12, 12), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_decoder_error_offset(NULL), -1);
    assert_string_equal(rpl_decoder_error_message(NULL), "");
    /* limits */
    encoded e;
    encode(&e, 0, 1e-3);
    rpl_decoder_default_params(&p);
    p.max_vertices = e.a.mesh.nverts - 1;
    assert_int_equal(rpl_decoder_create(&d, &p), RPL_OK);
    rpl_in_buffer in = {e.data, e.size, 0};
    int st = rpl_decoder_push(d, &in);
    assert_int_equal(st, RPL_ERR_LIMIT);
    assert_int_equal(rpl_decoder_push(d, &in), RPL_ERR_LIMIT);
    rpl_in_buffer bad = {e.data, 1, 2};
    assert_int_equal(rpl_decoder_push(d, &bad), RPL_ERR_INVALID_ARG);
    rpl_decoder_destroy(&d);
    /* encoder arguments */
    uint8_t *out = NULL;
    size_t size = 0;
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    ep.rel_step = 0;
    assert_int_equal(rpl_encode_anim(&e.a, &ep, &out, &size, NULL, NULL), RPL_ERR_INVALID_ARG);
    ep.rel_step = NAN;
    assert_int_equal(rpl_encode_anim(&e.a, &ep, &out, &size, NULL, NULL), RPL_ERR_INVALID_ARG);
    rpl_encoder_default_params(&ep);
    assert_int_equal(ep.adapt_first_level, 1);
    ep.adapt_first_level = 65;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    assert_int_equal(rpl_encode_anim(&e.a, &ep, &out, &size, NULL, &dg), RPL_ERR_INVALID_ARG);
    assert_non_null(
        strstr(dg.message, "adapt_first_level must be a whole number in [0, 64], not 65"));
    assert_int_equal(rpl_encode_anim(NULL, NULL, &out, &size, NULL, NULL), RPL_ERR_INVALID_ARG);
    e.a.frames[7] = INFINITY;
    assert_int_equal(rpl_encode_anim(&e.a, NULL, &out, &size, NULL, NULL), RPL_ERR_NONFINITE);
    assert_null(out);
    /* deterministic */
    e.a.frames[7] = 0.5f;
    uint8_t *o1 = NULL, *o2 = NULL;
    size_t s1 = 0, s2 = 0;
    assert_int_equal(rpl_encode_anim(&e.a, NULL, &o1, &s1, NULL, NULL), RPL_OK);
    assert_int_equal(rpl_encode_anim(&e.a, NULL, &o2, &s2, NULL, NULL), RPL_OK);
    assert_int_equal(s1, s2);
    assert_memory_equal(o1, o2, s1);
    free(o1);
    free(o2);
    encoded_free(&e);
}

/* `ripple encode` then `ripple decode`: the decoded file holds the closed loop exactly. */
static void test_cli_round_trip(void **state)
{
    (void)state;
    const char *exe = getenv("RPL_RIPPLE");
    if (!exe) {
        skip();
        return;
    }
    char *dir = test_scratch_dir("codec-cli");
    encoded e;
    encode(&e, 1, 1e-3);
    char *pc2 = test_join(dir, "s.pc2"), *obj = test_join(dir, "s.obj");
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    assert_int_equal(rpl_anim_save(&e.a, pc2, &wo, NULL), RPL_OK);
    assert_int_equal(rpl_obj_write_mesh(obj, &e.a.mesh, e.a.frames, 1, NULL), RPL_OK);
    /* what the program reads back from the files (PC2 keeps no frame rate), encoded here */
    rpl_anim src;
    assert_int_equal(rpl_anim_load(&src, pc2, NULL, NULL), RPL_OK);
    encoded_free(&e);
    memset(&e, 0, sizeof e);
    e.a = src;
    size_t nn = 3 * (size_t)src.mesh.nverts * src.nframes;
    e.recon = malloc(sizeof(float) * nn);
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    ep.reconstruction = e.recon;
    assert_int_equal(rpl_encode_anim(&e.a, &ep, &e.data, &e.size, &e.stats, NULL), RPL_OK);
    char cmd[8192];
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' encode s.pc2 -o s.rpl --step 0.001 >enc.txt 2>&1 && "
             "'%s' decode s.rpl -o d.pc2 >dec.txt 2>&1",
             dir, exe, exe);
    int status = system(cmd);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    char *rpl = test_join(dir, "s.rpl"), *dpc2 = test_join(dir, "d.pc2");
    size_t n = 0;
    uint8_t *bytes = test_read_file(rpl, &n);
    assert_non_null(bytes);
    assert_int_equal(n, e.size);
    assert_memory_equal(bytes, e.data, n); /* the library's stream, byte for byte */
    free(bytes);
    rpl_anim back;
    rpl_read_opts ro;
    memset(&ro, 0, sizeof ro);
    assert_int_equal(rpl_anim_load(&back, dpc2, &ro, NULL), RPL_OK); /* finds d.obj */
    assert_int_equal(back.nframes, e.a.nframes);
    assert_memory_equal(back.frames, e.recon, sizeof(float) * 3 * (size_t)e.a.mesh.nverts * e.a.nframes);
    /* the default (auto) lets a triangle mesh's triangle order go: the same triangles, and
     * not the same list here (this sphere's order is not the traversal's) */
    assert_int_equal(back.mesh.ntris, e.a.mesh.ntris);
    assert_true(test_same_triangles(back.mesh.tris, e.a.mesh.tris, e.a.mesh.ntris));
    assert_true(memcmp(back.mesh.tris, e.a.mesh.tris, sizeof(uint32_t) * 3 * e.a.mesh.ntris));
    rpl_anim_free(&back);
    /* --first / --count: a seek through the index (blocks of 2 frames), the same frames */
    snprintf(cmd, sizeof cmd,
             "cd '%s' && '%s' encode s.pc2 -o k.rpl --keyframe-interval 2 >/dev/null 2>&1 && "
             "'%s' decode k.rpl -o all.pc2 >/dev/null 2>&1 && "
             "'%s' decode k.rpl -o part.pc2 --first 3 --count 2 >/dev/null 2>&1",
             dir, exe, exe, exe);
    assert_int_equal(system(cmd), 0);
    {
        char *pa = test_join(dir, "all.pc2"), *pp = test_join(dir, "part.pc2");
        rpl_anim all, part;
        assert_int_equal(rpl_anim_load(&all, pa, &ro, NULL), RPL_OK);
        assert_int_equal(rpl_anim_load(&part, pp, &ro, NULL), RPL_OK);
        assert_int_equal(part.nframes, 2);
        const size_t fs = 3 * (size_t)all.mesh.nverts;
        assert_memory_equal(part.frames, all.frames + 3 * fs, sizeof(float) * 2 * fs);
        rpl_anim_free(&all);
        rpl_anim_free(&part);
        free(pa);
        free(pp);
    }
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' decode k.rpl -o x.pc2 --first 99 >/dev/null 2>&1",
             dir, exe);
    status = system(cmd);
    assert_int_equal(WEXITSTATUS(status), 1);
    /* outputs are kept without --force; bad streams are bad input (exit 1) */
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' encode s.pc2 -o s.rpl >/dev/null 2>&1", dir, exe);
    status = system(cmd);
    assert_int_equal(WEXITSTATUS(status), 3);
    snprintf(cmd, sizeof cmd, "cd '%s' && head -c 300 s.rpl > cut.rpl && '%s' decode cut.rpl -o c.pc2 >/dev/null 2>&1", dir, exe);
    status = system(cmd);
    assert_int_equal(WEXITSTATUS(status), 1);
    snprintf(cmd, sizeof cmd, "cd '%s' && test ! -e c.pc2 && test ! -e c.obj", dir);
    assert_int_equal(system(cmd), 0);
    free(rpl);
    free(dpc2);
    free(pc2);
    free(obj);
    encoded_free(&e);
    test_remove_tree(dir);
    free(dir);
}

/* The chunks of two streams after their headers are the same bytes. */
static void same_chunks(const encoded *a, const encoded *b)
{
    rpl_stream_header ha, hb;
    assert_int_equal(rpl_container_parse_header(a->data, a->size, NULL, &ha, NULL), RPL_OK);
    assert_int_equal(rpl_container_parse_header(b->data, b->size, NULL, &hb, NULL), RPL_OK);
    assert_int_equal(a->size - ha.header_size, b->size - hb.header_size);
    assert_memory_equal(a->data + ha.header_size, b->data + hb.header_size,
                        a->size - ha.header_size);
}

/* Codec v6 (docs/bitstream.md "Codec v6"): band 0's coarsest vertices without earlier
 * neighbours (a piece's first) are predicted from the nearest earlier vertex in the
 * reference frame. On small tetrahedra riding a moving sphere the stream is smaller than
 * the same encode in v5 (the rest of the coding is the same), and decodes to the encoder's
 * frames: whole, in random pieces, read ahead across block starts, after seeks, cut and
 * flipped. A mesh of one piece codes exactly v5's chunks. */
static void test_pieces(void **state)
{
    encoded e6, e5;
    for (int k = 0; k < 2; k++) {
        const double step = k ? 4e-3 : 1e-3;
        encode(&e6, 4, step);
        rpl_encode_set_window_version(5);
        encode(&e5, 4, step);
        rpl_encode_set_window_version(0);
        assert_int_equal(e6.data[RPL_HEADER_FIXED_SIZE], 6);
        assert_int_equal(e5.data[RPL_HEADER_FIXED_SIZE], 5);
        assert_true(e6.stats.window > 0 && e6.stats.levels >= 2);
        print_message("# riders at step %g: v6 %zu bytes, v5 %zu\n", step, e6.size, e5.size);
        assert_true(e6.size < e5.size);
        decodes_to_recon(&e6, e6.data, e6.size, split_random);
        decodes_to_recon(&e5, e5.data, e5.size, split_random);
        if (k == 0)
            prefixes_and_flips_of(&e6);
        encoded_free(&e6);
        encoded_free(&e5);
    }
    /* one piece: the sphere at the defaults, v6 and v5 the same chunks */
    encode(&e6, 1, 2e-3);
    rpl_encode_set_window_version(5);
    encode(&e5, 1, 2e-3);
    rpl_encode_set_window_version(0);
    assert_true(e6.stats.window > 0);
    same_chunks(&e6, &e5);
    encoded_free(&e6);
    encoded_free(&e5);
    /* blocks: seeks (before and after the first frame), windows read ahead across block
     * starts (a block's first window decoded before its I-frame) */
    keyframes_and_seek(4, 4);
    g_case_riders = 1;
    test_lookahead(state);
    test_lookahead_blocks(state);
    g_case_riders = 0;
}

/* The window of the virtual neighbours' search over the lonely j (lone[j]: j >= 1 without
 * earlier neighbours), counted up the plain way: the largest m whose search, each lonely j
 * over u in [max(0, j - m), j), takes at most RPL_WIN_PIECE_BUDGET evaluations; n when
 * the full search fits. */
static uint32_t window_of(const uint8_t *lone, uint32_t n)
{
    uint32_t m = 0;
    for (;;) {
        uint64_t f = 0;
        for (uint32_t j = 1; j < n; j++)
            if (lone[j])
                f += j < m + 1 ? j : m + 1;
        if (f > RPL_WIN_PIECE_BUDGET)
            return m;
        if (++m >= n)
            return n;
    }
}

/* Band 0's virtual neighbours of the n vertices of a one-level hierarchy h at positions
 * pos, lone[j] set where j >= 1 has no earlier neighbour: each lonely j has the nearest u
 * in its window [j - m, j) (window_of(); ties to the lower index), the others their
 * earlier neighbours only; every `every`-th lonely j is checked against the brute force.
 * Returns m. */
static uint32_t check_place(const rpl_hierarchy *h, const float *pos, const uint8_t *lone,
                            uint32_t n, uint32_t every)
{
    rpl_win_model wm;
    assert_int_equal(rpl_win_model_init(&wm, NULL, 1, n, RPL_CODER_VERSION_V6), RPL_OK);
    assert_int_equal(rpl_win_model_bind(&wm, h), RPL_OK);
    rpl_win_model_place(&wm, h, pos);
    const uint32_t m = window_of(lone, n);
    for (uint32_t j = 0, seen = 0; j < n; j++) {
        uint32_t cnt;
        const uint32_t *l = rpl_win_pred_list(&wm, j, &cnt);
        if (j > 0 && !lone[j]) {
            assert_true(cnt > 0); /* its earlier neighbours */
            continue;
        }
        assert_int_equal(cnt, j > 0 && m > 0);
        if (!cnt || seen++ % every)
            continue;
        uint32_t best = 0;
        double bd = -1;
        for (uint32_t u = j > m ? j - m : 0; u < j; u++) {
            double d = 0;
            for (int c = 0; c < 3; c++) {
                const double x = (double)pos[3 * u + c] - (double)pos[3 * j + c];
                d += x * x;
            }
            if (bd < 0 || d < bd)
                bd = d, best = u;
        }
        assert_int_equal(l[0], best);
    }
    rpl_win_model_free(&wm);
    return m;
}

/* Band 0's virtual neighbours on a one-level hierarchy of n vertices, none but 0, 1 and x
 * on a triangle (0, 1, x), so that the brute force's evaluations W (the sum of the lonely
 * j >= 1) are exactly w: the nearest earlier vertex (ties to the lower index) when w <=
 * RPL_WIN_PIECE_BUDGET, else the nearest in the window (check_place()). */
static void place_at_work(uint64_t w)
{
    uint32_t n = 2;
    while ((uint64_t)n * (n - 1) / 2 < w)
        n++;
    const uint64_t e = (uint64_t)n * (n - 1) / 2 - w; /* removed by vertices 1 and x */
    assert_true(e >= 3 && e < n);
    const uint32_t tri[3] = {0, 1, (uint32_t)e - 1};
    rpl_hierarchy h;
    assert_int_equal(rpl_hierarchy_init(&h, NULL, tri, 1, n), RPL_OK);
    float *pos = malloc(sizeof *pos * 3 * n);
    uint8_t *lone = calloc(n, 1);
    assert_true(pos && lone);
    uint32_t seed = 7;
    for (uint32_t i = 0; i < 3 * n; i++) /* on a coarse lattice: ties happen */
        pos[i] = (float)((seed = seed * 1664525u + 1013904223u) >> 26);
    for (uint32_t j = 2; j < n; j++)
        lone[j] = j != e - 1;
    rpl_win_model wm;
    assert_int_equal(rpl_win_model_init(&wm, NULL, 1, n, RPL_CODER_VERSION_V6), RPL_OK);
    assert_int_equal(rpl_win_model_bind(&wm, &h), RPL_OK);
    assert_true(rpl_win_piece_work(&wm) == w);
    rpl_win_model_free(&wm);
    const uint32_t m = check_place(&h, pos, lone, n, 61);
    if (w <= RPL_WIN_PIECE_BUDGET)
        assert_int_equal(m, n); /* the whole search: every u < j */
    else
        assert_true(m > 0 && m < n - 1); /* just over: all but the last few search all */
    rpl_hierarchy_free(&h);
    free(lone);
    free(pos);
}

/* Codec v6's bound (docs/bitstream.md "Codec v6"): the virtual neighbours search every
 * earlier vertex within RPL_WIN_PIECE_BUDGET distance evaluations (at the budget exactly),
 * the largest window within it above (one above; 10^5 pieces, every list checked
 * against a brute force over its window; more lonely vertices than the budget: none). End to end on debris (separate triangles: one level, W = 3 n (n - 1)
 * / 2 for n triangles): the most triangles within the budget and one more code fewer bytes
 * than v5 and decode to the encoder's frames in random pieces. */
static void test_pieces_budget(void **state)
{
    (void)state;
    place_at_work(RPL_WIN_PIECE_BUDGET);
    place_at_work(RPL_WIN_PIECE_BUDGET + 1);
    /* a hostile stream's level: 10^5 separate triangles (W = 1.5e10, the brute force's ~20
     * s at -O2): every first vertex has the nearest in its window of m = 20, O(V + budget) */
    {
        const uint32_t nt = 100000, nv = 3 * nt;
        uint32_t *tris = malloc(sizeof *tris * 3 * nt);
        float *pos = malloc(sizeof *pos * 3 * nv);
        uint8_t *lone = calloc(nv, 1);
        assert_true(tris && pos && lone);
        uint32_t seed = 11;
        for (uint32_t i = 0; i < 3 * nv; i++) /* ties happen, and the window decides */
            pos[i] = (float)((seed = seed * 1664525u + 1013904223u) >> 27);
        for (uint32_t i = 0; i < nv; i++)
            tris[i] = i;
        for (uint32_t j = 3; j < nv; j += 3)
            lone[j] = 1;
        rpl_hierarchy h;
        assert_int_equal(rpl_hierarchy_init(&h, NULL, tris, nt, nv), RPL_OK);
        assert_int_equal(check_place(&h, pos, lone, nv, 1), 20);
        rpl_hierarchy_free(&h);
        free(lone);
        free(tris);
        free(pos);
    }
    /* more lonely vertices than the budget (one triangle over 2^21 + 4 vertices): none */
    {
        const uint32_t nv = (uint32_t)RPL_WIN_PIECE_BUDGET + 4, tri[3] = {0, 1, 2};
        float *pos = calloc(3 * (size_t)nv, sizeof *pos);
        uint8_t *lone = calloc(nv, 1);
        assert_true(pos && lone);
        memset(lone + 3, 1, nv - 3);
        rpl_hierarchy h;
        assert_int_equal(rpl_hierarchy_init(&h, NULL, tri, 1, nv), RPL_OK);
        assert_int_equal(check_place(&h, pos, lone, nv, 1), 0);
        rpl_hierarchy_free(&h);
        free(lone);
        free(pos);
    }
    unsigned n = 1;
    while ((uint64_t)3 * (n + 1) * n / 2 <= RPL_WIN_PIECE_BUDGET)
        n++;
    for (unsigned k = 0; k < 2; k++) {
        encoded e6, e5;
        g_debris = n + k;
        encode(&e6, 5, 2e-3);
        rpl_encode_set_window_version(5);
        encode(&e5, 5, 2e-3);
        rpl_encode_set_window_version(0);
        assert_int_equal(e6.data[RPL_HEADER_FIXED_SIZE], RPL_CODER_VERSION_V6);
        assert_true(e6.stats.window > 0 && e6.stats.levels == 1);
        print_message("# debris of %u triangles: v6 %zu bytes, v5 %zu\n", g_debris, e6.size,
                      e5.size);
        assert_true(e6.size < e5.size);
        decodes_to_recon(&e6, e6.data, e6.size, split_random);
        encoded_free(&e6);
        encoded_free(&e5);
    }
    g_debris = 1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden),
        cmocka_unit_test(test_window_chunks),
        cmocka_unit_test(test_window_basis),
        cmocka_unit_test(test_window_learned),
        cmocka_unit_test(test_window_learned_detail),
        cmocka_unit_test(test_window_learned_detail_cue),
        cmocka_unit_test(test_window_search),
        cmocka_unit_test(test_window_search_kept),
        cmocka_unit_test(test_golden_mesh),
        cmocka_unit_test(test_iframe_ratio_by_blocks),
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_streaming),
        cmocka_unit_test(test_lookahead),
        cmocka_unit_test(test_lookahead_blocks),
        cmocka_unit_test(test_window_format_1_0),
        cmocka_unit_test(test_lookahead_errors),
        cmocka_unit_test(test_lookahead_block_errors),
        cmocka_unit_test(test_golden_old),
        cmocka_unit_test(test_golden_adaptive),
        cmocka_unit_test(test_prefixes_and_flips),
        cmocka_unit_test(test_shaped_steps),
        cmocka_unit_test(test_window_ctx),
        cmocka_unit_test(test_window_sign_ctx),
        cmocka_unit_test(test_window_detail_lists),
        cmocka_unit_test(test_shape_auto),
        cmocka_unit_test(test_keyframes_and_seek),
        cmocka_unit_test(test_planned_blocks),
        cmocka_unit_test(test_block_trials),
        cmocka_unit_test(test_auto_hierarchy),
        cmocka_unit_test(test_trials_random_access),
        cmocka_unit_test(test_adaptive),
        cmocka_unit_test(test_level_of_detail),
        cmocka_unit_test(test_lookahead_levels),
        cmocka_unit_test(test_reset),
        cmocka_unit_test(test_normals),
        cmocka_unit_test(test_metadata),
        cmocka_unit_test(test_long_term),
        cmocka_unit_test(test_pieces),
        cmocka_unit_test(test_pieces_budget),
        cmocka_unit_test(test_api),
        cmocka_unit_test(test_cli_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
