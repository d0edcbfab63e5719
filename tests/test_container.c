/* The .rpl container: CRC-32C, writer, incremental reader and one-shot parser
 * (docs/bitstream.md, "Container"). Split invariance, every prefix, every bit flip, golden
 * bytes, and each error's code, offset and message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/bytes.h"
#include "common/container.h"
#include "common/sizes.h"
#include "common/crc32c.h"
#include "encode/container_write.h"

/* ---- helpers ---------------------------------------------------------------------------- */

/* After editing header fields: the CRC the header must then carry. */
static void fix_header_crc(uint8_t *s)
{
    uint32_t hs = (uint32_t)(s[10] | s[11] << 8);
    rpl_store_le32(s + hs - 4, rpl_crc32c(0, s, hs - 4));
}

/* t becomes the format-1.0 form of the format-1.1 stream s[0..n) (the header without its
 * largest_chunk); returns its size, n - 4. */
static size_t to_format_1_0(uint8_t *t, const uint8_t *s, size_t n)
{
    const size_t hs = (size_t)(s[10] | s[11] << 8);
    memcpy(t, s, hs - 8);
    memcpy(t + hs - 8, s + hs - 4, n - (hs - 4));
    t[9] = 0;
    t[10] = (uint8_t)(hs - 4);
    fix_header_crc(t);
    return n - 4;
}

/* After editing a chunk's payload at offset off: its CRC. */
static void fix_chunk_crc(uint8_t *s, size_t off)
{
    uint32_t len = rpl_load_le32(s + off + 4);
    rpl_store_le32(s + off + 8 + len, rpl_crc32c(0, s + off, 8 + (size_t)len));
}

static const uint8_t coder[3] = {7, 8, 9};

static rpl_stream_header sample_header(void)
{
    rpl_stream_header h;
    memset(&h, 0, sizeof h);
    h.optional_features = 0x80000001u;
    h.vertices = 1000;
    h.triangles = 1996;
    h.frames = 3;
    h.rate_num = 30000;
    h.rate_den = 1001;
    h.offset[0] = -1.5;
    h.offset[1] = 0.25;
    h.offset[2] = 1e10;
    h.scale = 1.0 / 65536;
    h.coder_params = coder;
    h.coder_params_size = sizeof coder;
    return h;
}

/* The sample stream's chunks (all but END). */
#define NCHUNKS 7
static const char *const chunk_tags[NCHUNKS] = {"MESH", "HIER", "xtra", "BLCK", "FRAM", "FRAM",
                                               "meta"};
static const uint32_t chunk_sizes[NCHUNKS] = {40, 0, 5, 9, 300, 0, 17};

static uint8_t chunk_byte(int c, uint32_t i)
{
    return (uint8_t)(c * 31 + i * 7 + 1);
}

static uint8_t *sample_stream(size_t *size)
{
    rpl_container_writer w;
    rpl_container_writer_init(&w);
    rpl_stream_header h = sample_header();
    assert_int_equal(rpl_container_write_header(&w, &h), 0);
    for (int c = 0; c < NCHUNKS; c++) {
        uint8_t buf[300];
        for (uint32_t i = 0; i < chunk_sizes[c]; i++)
            buf[i] = chunk_byte(c, i);
        if (c == 4) { /* built in pieces */
            assert_int_equal(rpl_container_chunk_begin(&w, chunk_tags[c]), 0);
            assert_int_equal(rpl_container_chunk_append(&w, buf, 100), 0);
            assert_int_equal(rpl_container_chunk_append(&w, NULL, 0), 0);
            assert_int_equal(rpl_container_chunk_append(&w, buf + 100, 200), 0);
            assert_int_equal(rpl_container_chunk_end(&w), 0);
        } else {
            assert_int_equal(
                rpl_container_write_chunk(&w, chunk_tags[c], chunk_sizes[c] ? buf : NULL,
                                          chunk_sizes[c]),
                0);
        }
    }
    assert_int_equal(rpl_container_write_end(&w), 0);
    uint8_t *s = rpl_container_writer_take(&w, size);
    assert_non_null(s);
    return s;
}

/* What a parse reported: the events with payload checksums, then the final status. */
#define MAX_EV 64
typedef struct {
    int kind;
    rpl_stream_header h;
    uint32_t coder_crc;
    uint32_t id, size, payload_crc;
    uint64_t offset;
    int known;
} rec_event;

typedef struct {
    rec_event ev[MAX_EV];
    int n;
    int status;
    int64_t offset;
    char message[512];
} record;

static void rec_add(record *r, const rpl_container_event *e)
{
    assert_true(r->n < MAX_EV);
    rec_event *x = &r->ev[r->n++];
    memset(x, 0, sizeof *x);
    x->kind = e->kind;
    if (e->kind == RPL_CONTAINER_EV_HEADER) {
        x->h = *e->header;
        x->coder_crc = rpl_crc32c(0, x->h.coder_params, x->h.coder_params_size);
        x->h.coder_params = NULL;
    } else {
        x->id = e->chunk.id;
        x->size = e->chunk.size;
        x->offset = e->chunk.offset;
        x->known = e->chunk.known;
        assert_true(e->chunk.size == 0 || e->chunk.payload != NULL);
        x->payload_crc = rpl_crc32c(0, e->chunk.payload, e->chunk.size);
        const char *t = e->chunk.tag;
        assert_int_equal(e->chunk.id, RPL_TAG(t[0], t[1], t[2], t[3]));
        assert_int_equal(t[4], '\0');
    }
}

/* Feeds s in pieces: split 0 = one buffer, 1 = byte by byte, else random sizes 0..split from
 * seed. Each piece is an exact-size copy, so ASan catches a read past it. With finish, ends
 * the input. */
static void feed(const uint8_t *s, size_t n, size_t split, unsigned seed,
                 const rpl_container_limits *lim, int finish, record *out)
{
    memset(out, 0, sizeof *out);
    rpl_container_reader r;
    assert_int_equal(rpl_container_reader_init(&r, NULL, lim), 0);
    srand(seed);
    size_t at = 0;
    int st = 0;
    while (st >= 0) {
        size_t k = split == 0 ? n - at : split == 1 ? 1 : (size_t)rand() % (split + 1);
        if (k > n - at)
            k = n - at;
        uint8_t *piece = malloc(k ? k : 1);
        assert_non_null(piece);
        memcpy(piece, s + at, k);
        rpl_container_input in = {piece, k, 0};
        rpl_container_event ev;
        while ((st = rpl_container_push(&r, &in, &ev)) > 0)
            rec_add(out, &ev);
        if (st == 0)
            assert_int_equal(in.pos, k);
        free(piece);
        at += k;
        if (at == n)
            break;
    }
    if (st == 0 && finish)
        st = rpl_container_finish(&r);
    out->status = st;
    out->offset = rpl_container_error_offset(&r);
    snprintf(out->message, sizeof out->message, "%s", rpl_container_error_message(&r));
    if (st < 0) { /* sticky */
        rpl_container_input in = {s, n, 0};
        rpl_container_event ev;
        assert_int_equal(rpl_container_push(&r, &in, &ev), st);
        assert_int_equal(rpl_container_finish(&r), st);
    }
    rpl_container_reader_free(&r);
}

static int oneshot_cb(void *ctx, const rpl_container_chunk *c)
{
    rpl_container_event e;
    memset(&e, 0, sizeof e);
    e.kind = RPL_CONTAINER_EV_CHUNK;
    e.chunk = *c;
    rec_add(ctx, &e);
    return 0;
}

static void oneshot(const uint8_t *s, size_t n, const rpl_container_limits *lim, record *out)
{
    memset(out, 0, sizeof *out);
    uint8_t *copy = malloc(n ? n : 1);
    assert_non_null(copy);
    memcpy(copy, s, n);
    rpl_stream_header h;
    memset(&h, 0, sizeof h);
    rpl_diag d;
    record chunks;
    memset(&chunks, 0, sizeof chunks);
    int st = rpl_container_parse(copy, n, lim, &h, oneshot_cb, &chunks, &d);
    if (h.header_size) {
        rpl_container_event e = {RPL_CONTAINER_EV_HEADER, &h, {0}};
        rec_add(out, &e);
    }
    for (int i = 0; i < chunks.n; i++)
        out->ev[out->n++] = chunks.ev[i];
    free(copy);
    out->status = st;
    out->offset = st < 0 ? d.byte : -1;
    snprintf(out->message, sizeof out->message, "%s", st < 0 ? d.message : "");
    if (st < 0)
        assert_int_equal(d.code, st);
}

static void assert_same_events(const record *a, const record *b, int n)
{
    for (int i = 0; i < n; i++) {
        const rec_event *x = &a->ev[i], *y = &b->ev[i];
        assert_int_equal(x->kind, y->kind);
        /* field by field: struct padding is unspecified */
        assert_int_equal(x->h.format_major, y->h.format_major);
        assert_int_equal(x->h.format_minor, y->h.format_minor);
        assert_int_equal(x->h.header_size, y->h.header_size);
        assert_int_equal(x->h.required_features, y->h.required_features);
        assert_int_equal(x->h.optional_features, y->h.optional_features);
        assert_int_equal(x->h.vertices, y->h.vertices);
        assert_int_equal(x->h.triangles, y->h.triangles);
        assert_int_equal(x->h.frames, y->h.frames);
        assert_int_equal(x->h.rate_num, y->h.rate_num);
        assert_int_equal(x->h.rate_den, y->h.rate_den);
        assert_memory_equal(x->h.offset, y->h.offset, sizeof x->h.offset);
        assert_memory_equal(&x->h.scale, &y->h.scale, sizeof x->h.scale);
        assert_int_equal(x->h.coder_params_size, y->h.coder_params_size);
        assert_int_equal(x->coder_crc, y->coder_crc);
        assert_int_equal(x->id, y->id);
        assert_int_equal(x->size, y->size);
        assert_int_equal(x->offset, y->offset);
        assert_int_equal(x->known, y->known);
        assert_int_equal(x->payload_crc, y->payload_crc);
    }
}

static void assert_same(const record *a, const record *b)
{
    assert_int_equal(a->n, b->n);
    assert_same_events(a, b, a->n);
    assert_int_equal(a->status, b->status);
    assert_int_equal(a->offset, b->offset);
    assert_string_equal(a->message, b->message);
}

/* The one-shot parser's events (header + chunks, no END) equal the reader's without END. */
static void assert_oneshot_matches(const record *stream, const record *one)
{
    int n = stream->n;
    if (n && stream->ev[n - 1].kind == RPL_CONTAINER_EV_END)
        n--;
    assert_int_equal(one->n, n);
    assert_same_events(stream, one, n);
    assert_int_equal(one->status, stream->status);
    assert_int_equal(one->offset, stream->offset);
    assert_string_equal(one->message, stream->message);
}

/* Expects an error from both parsers (reader whole and byte by byte, and one-shot). */
static void expect_error(const uint8_t *s, size_t n, const rpl_container_limits *lim, int code,
                         int64_t offset, const char *msg)
{
    record a, b, c;
    feed(s, n, 0, 0, lim, 1, &a);
    feed(s, n, 1, 0, lim, 1, &b);
    oneshot(s, n, lim, &c);
    assert_same(&a, &b);
    assert_oneshot_matches(&a, &c);
    assert_int_equal(a.status, code);
    assert_int_equal(a.offset, offset);
    if (!strstr(a.message, msg))
        fail_msg("message \"%s\" lacks \"%s\"", a.message, msg);
}

/* ---- CRC-32C ---------------------------------------------------------------------------- */

static uint32_t crc_bitwise(const uint8_t *p, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0x82f63b78u & (0u - (c & 1u)));
    }
    return ~c;
}

static void test_crc32c(void **state)
{
    (void)state;
    assert_int_equal(rpl_crc32c(0, "123456789", 9), 0xe3069283u);
    assert_int_equal(rpl_crc32c(0, NULL, 0), 0);
    assert_int_equal(rpl_crc32c(rpl_crc32c(0, "1234", 4), "56789", 5), 0xe3069283u);
    /* The constant table against the definition: every byte value, and a longer input. */
    uint8_t buf[1000];
    for (int i = 0; i < 256; i++) {
        buf[0] = (uint8_t)i;
        assert_int_equal(rpl_crc32c(0, buf, 1), crc_bitwise(buf, 1));
    }
    for (int i = 0; i < 1000; i++)
        buf[i] = (uint8_t)(i * 131 + 7);
    assert_int_equal(rpl_crc32c(0, buf, sizeof buf), crc_bitwise(buf, sizeof buf));
    uint8_t zeros[32] = {0}; /* RFC 3720 B.4 test vector */
    assert_int_equal(rpl_crc32c(0, zeros, 32), 0x8a9136aau);
    /* Every length from 0 to 200 at every alignment 0 .. 7 (the 8-byte steps of the SSE4.2
     * path, where the CPU has it, and their byte-wise tail; the table below 16 bytes), whole
     * and chained in two pieces split anywhere: the definition's values. */
    uint32_t x = 12345;
    for (int i = 0; i < 1000; i++) {
        x = x * 1103515245u + 12345u;
        buf[i] = (uint8_t)(x >> 23);
    }
    for (size_t off = 0; off < 8; off++)
        for (size_t n = 0; n <= 200; n++) {
            const uint32_t want = crc_bitwise(buf + off, n);
            assert_int_equal(rpl_crc32c(0, buf + off, n), want);
            const size_t cut = (n * 7 + off) % (n + 1);
            assert_int_equal(rpl_crc32c(rpl_crc32c(0, buf + off, cut), buf + off + cut, n - cut),
                             want);
        }
}

/* ---- round trip, split invariance ------------------------------------------------------- */

static void test_roundtrip(void **state)
{
    (void)state;
    size_t n;
    uint8_t *s = sample_stream(&n);
    record whole;
    feed(s, n, 0, 0, NULL, 1, &whole);
    assert_int_equal(whole.status, 0);
    assert_int_equal(whole.n, 1 + NCHUNKS + 1);
    rpl_stream_header e = sample_header(), *h = &whole.ev[0].h;
    assert_int_equal(whole.ev[0].kind, RPL_CONTAINER_EV_HEADER);
    assert_int_equal(h->format_major, 1);
    assert_int_equal(h->format_minor, 1);
    assert_int_equal(h->header_size, RPL_HEADER_MIN_SIZE + sizeof coder + RPL_HEADER_EXT_1_1);
    assert_int_equal(h->largest_chunk, 300); /* the FRAM built in pieces */
    assert_int_equal(h->required_features, 0);
    assert_int_equal(h->optional_features, e.optional_features);
    assert_int_equal(h->vertices, e.vertices);
    assert_int_equal(h->triangles, e.triangles);
    assert_int_equal(h->frames, e.frames);
    assert_int_equal(h->rate_num, e.rate_num);
    assert_int_equal(h->rate_den, e.rate_den);
    for (int i = 0; i < 3; i++)
        assert_true(h->offset[i] == e.offset[i]);
    assert_true(h->scale == e.scale);
    assert_int_equal(h->coder_params_size, sizeof coder);
    assert_int_equal(whole.ev[0].coder_crc, rpl_crc32c(0, coder, sizeof coder));
    uint64_t off = h->header_size;
    for (int c = 0; c < NCHUNKS; c++) {
        const rec_event *x = &whole.ev[1 + c];
        assert_int_equal(x->kind, RPL_CONTAINER_EV_CHUNK);
        assert_int_equal(x->id, rpl_load_le32((const uint8_t *)chunk_tags[c]));
        assert_int_equal(x->size, chunk_sizes[c]);
        assert_int_equal(x->offset, off);
        assert_int_equal(x->known, strcmp(chunk_tags[c], "xtra") != 0); /* unknown optional */
        uint8_t buf[300];
        for (uint32_t i = 0; i < chunk_sizes[c]; i++)
            buf[i] = chunk_byte(c, i);
        assert_int_equal(x->payload_crc, rpl_crc32c(0, buf, chunk_sizes[c]));
        off += RPL_CHUNK_OVERHEAD + chunk_sizes[c];
    }
    assert_int_equal(whole.ev[1 + NCHUNKS].kind, RPL_CONTAINER_EV_END);
    assert_int_equal(whole.ev[1 + NCHUNKS].offset, off);
    assert_int_equal(off + RPL_CHUNK_OVERHEAD, n);

    record r;
    feed(s, n, 1, 0, NULL, 1, &r);
    assert_same(&whole, &r);
    for (unsigned seed = 1; seed <= 40; seed++) {
        feed(s, n, seed % 2 ? 7 : 97, seed, NULL, 1, &r);
        assert_same(&whole, &r);
    }
    oneshot(s, n, NULL, &r);
    assert_oneshot_matches(&whole, &r);
    free(s);
}

/* ---- golden bytes ----------------------------------------------------------------------- */

/* Hand-checked (fields annotated; CRCs from an independent Python CRC-32C): the format is
 * frozen by these bytes. Changing them is a format change: bump the version. golden10 is
 * format 1.0 (written before 1.1 added largest_chunk), which readers keep reading. */
static const uint8_t golden[] = {
    0x89, 'R', 'P', 'L', 0x0d, 0x0a, 0x1a, 0x0a, /* magic */
    0x01, 0x01,                                  /* format 1.1 */
    0x54, 0x00,                                  /* header_size 84 */
    0x00, 0x00, 0x00, 0x00,                      /* required_features */
    0x02, 0x00, 0x00, 0x00,                      /* optional_features */
    0x03, 0x00, 0x00, 0x00,                      /* vertices 3 */
    0x01, 0x00, 0x00, 0x00,                      /* triangles 1 */
    0x02, 0x00, 0x00, 0x00,                      /* frames 2 */
    0x18, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, /* rate 24/1 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f, /* offset x 1.0 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xc0, /* offset y -2.0 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, /* offset z 0.0 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f, /* scale 0.5 */
    0x02, 0x00, 0xaa, 0xbb,                         /* coder block: 2 bytes */
    0x03, 0x00, 0x00, 0x00,                         /* largest_chunk 3 (MESH's) */
    0x19, 0xe3, 0x25, 0x10,                         /* header CRC-32C */
    'M', 'E', 'S', 'H', 0x03, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, /* MESH, 3 bytes */
    0x59, 0x63, 0x17, 0xad,                                       /* its CRC-32C */
    'E', 'N', 'D', ' ', 0x00, 0x00, 0x00, 0x00,                   /* END */
    0x51, 0x39, 0x2c, 0x18,                                       /* its CRC-32C */
};

static const uint8_t golden10[] = {
    0x89, 'R', 'P', 'L', 0x0d, 0x0a, 0x1a, 0x0a, /* magic */
    0x01, 0x00,                                  /* format 1.0 */
    0x50, 0x00,                                  /* header_size 80 */
    0x00, 0x00, 0x00, 0x00,                      /* required_features */
    0x02, 0x00, 0x00, 0x00,                      /* optional_features */
    0x03, 0x00, 0x00, 0x00,                      /* vertices 3 */
    0x01, 0x00, 0x00, 0x00,                      /* triangles 1 */
    0x02, 0x00, 0x00, 0x00,                      /* frames 2 */
    0x18, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, /* rate 24/1 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f, /* offset x 1.0 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xc0, /* offset y -2.0 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, /* offset z 0.0 */
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe0, 0x3f, /* scale 0.5 */
    0x02, 0x00, 0xaa, 0xbb,                         /* coder block: 2 bytes */
    0x4b, 0x35, 0x5f, 0xca,                         /* header CRC-32C */
    'M', 'E', 'S', 'H', 0x03, 0x00, 0x00, 0x00, 0x01, 0x02, 0x03, /* MESH, 3 bytes */
    0x59, 0x63, 0x17, 0xad,                                       /* its CRC-32C */
    'E', 'N', 'D', ' ', 0x00, 0x00, 0x00, 0x00,                   /* END */
    0x51, 0x39, 0x2c, 0x18,                                       /* its CRC-32C */
};

static void test_golden(void **state)
{
    (void)state;
    static const uint8_t cp[2] = {0xaa, 0xbb}, mesh[3] = {1, 2, 3};
    rpl_stream_header h;
    memset(&h, 0, sizeof h);
    h.optional_features = 2;
    h.vertices = 3;
    h.triangles = 1;
    h.frames = 2;
    h.rate_num = 24;
    h.rate_den = 1;
    h.offset[0] = 1.0;
    h.offset[1] = -2.0;
    h.scale = 0.5;
    h.coder_params = cp;
    h.coder_params_size = 2;
    rpl_container_writer w;
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &h), 0);
    assert_int_equal(rpl_container_write_chunk(&w, "MESH", mesh, 3), 0);
    assert_int_equal(rpl_container_write_end(&w), 0);
    size_t n;
    uint8_t *s = rpl_container_writer_take(&w, &n);
    assert_int_equal(n, sizeof golden);
    assert_memory_equal(s, golden, n);
    free(s);

    for (int v = 0; v < 2; v++) {
        const uint8_t *g0 = v ? golden10 : golden;
        const size_t gn = v ? sizeof golden10 : sizeof golden, hs = v ? 80 : 84;
        rpl_stream_header g;
        record rec;
        memset(&rec, 0, sizeof rec);
        assert_int_equal(rpl_container_parse(g0, gn, NULL, &g, oneshot_cb, &rec, NULL), 0);
        assert_int_equal(g.format_minor, v ? 0 : 1);
        assert_int_equal(g.header_size, hs);
        assert_int_equal(g.largest_chunk, v ? RPL_LARGEST_CHUNK_UNKNOWN : 3);
        assert_int_equal(g.vertices, 3);
        assert_true(g.offset[1] == -2.0 && g.scale == 0.5);
        assert_ptr_equal(g.coder_params, g0 + 74);
        assert_int_equal(rec.n, 1);
        assert_int_equal(rec.ev[0].id, RPL_TAG_MESH);
        assert_int_equal(rec.ev[0].offset, hs);
        /* the header alone: the estimate's parse */
        rpl_stream_header g2;
        assert_int_equal(rpl_container_parse_header(g0, hs - 1, NULL, &g2, NULL), RPL_NEED_INPUT);
        assert_int_equal(rpl_container_parse_header(g0, hs, NULL, &g2, NULL), RPL_OK);
        assert_int_equal(g2.largest_chunk, g.largest_chunk);
        assert_int_equal(rpl_container_parse_header((const uint8_t *)"GIF89a", 6, NULL, &g2, NULL),
                         RPL_ERR_FORMAT);
    }
}

/* ---- every prefix, every bit flip ------------------------------------------------------- */

static void test_prefixes(void **state)
{
    (void)state;
    size_t n;
    uint8_t *s = sample_stream(&n);
    record whole;
    feed(s, n, 0, 0, NULL, 1, &whole);
    for (size_t len = 0; len < n; len++) {
        record r, b, o;
        feed(s, len, 0, 0, NULL, 0, &r); /* no finish: still waiting */
        assert_int_equal(r.status, 0);
        assert_true(r.n <= whole.n - 1); /* END is the last byte's event */
        assert_same_events(&whole, &r, r.n);
        feed(s, len, 1, 0, NULL, 1, &b);
        assert_int_equal(b.status, RPL_ERR_TRUNCATED);
        assert_int_equal(b.offset, (int64_t)len);
        assert_int_equal(b.n, r.n);
        oneshot(s, len, NULL, &o);
        assert_oneshot_matches(&b, &o);
        assert_non_null(strstr(b.message, "truncated: the stream ends"));
    }
    /* The messages say where. */
    record r;
    oneshot(s, 5, NULL, &r);
    assert_string_equal(r.message, "truncated: the stream ends inside the header at byte 5");
    size_t hier = RPL_HEADER_MIN_SIZE + sizeof coder + RPL_HEADER_EXT_1_1 + RPL_CHUNK_OVERHEAD +
                  chunk_sizes[0];
    oneshot(s, hier + 6, NULL, &r);
    assert_int_equal(r.offset, (int64_t)hier + 6);
    char want[128];
    snprintf(want, sizeof want, "truncated: the stream ends inside chunk 'HIER' at byte %zu",
             hier + 6);
    assert_string_equal(r.message, want);
    free(s);
}

static void test_bit_flips(void **state)
{
    (void)state;
    size_t n;
    uint8_t *s = sample_stream(&n);
    uint8_t *t = malloc(n);
    assert_non_null(t);
    for (size_t bit = 0; bit < 8 * n; bit++) {
        memcpy(t, s, n);
        t[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        record a, o;
        oneshot(t, n, NULL, &o);
        /* Every byte is under a CRC or is the structure around it: no flip goes unnoticed. */
        if (o.status >= 0)
            fail_msg("flip of bit %zu not detected", bit);
        feed(t, n, bit % 3 == 0 ? 1 : 0, (unsigned)bit, NULL, 1, &a);
        assert_oneshot_matches(&a, &o);
    }
    free(t);
    free(s);
}

/* ---- errors: code, offset, message ------------------------------------------------------ */

static void test_header_errors(void **state)
{
    (void)state;
    size_t n;
    uint8_t *s = sample_stream(&n);
    uint8_t *t = malloc(n + RPL_SIZES_BYTES(1) + 8);
    assert_non_null(t);
    const size_t hs = RPL_HEADER_MIN_SIZE + sizeof coder + RPL_HEADER_EXT_1_1;
    record r;

    expect_error((const uint8_t *)"GIF89a", 6, NULL, RPL_ERR_FORMAT, 0,
                 "byte 0: not a ripple stream");
    memcpy(t, s, n);
    memmove(t + 4, t + 5, n - 5); /* text-mode damage: CRLF turned into LF */
    expect_error(t, n - 1, NULL, RPL_ERR_FORMAT, 0, "byte 0: not a ripple stream");

    memcpy(t, s, n);
    t[8] = 2;
    expect_error(t, n, NULL, RPL_ERR_UNSUPPORTED, 8, "byte 8: format major version 2");

    memcpy(t, s, n);
    t[14] = 0x10; /* required bit 16 */
    fix_header_crc(t);
    expect_error(t, n, NULL, RPL_ERR_UNSUPPORTED, 12,
                 "byte 12: unknown required feature bits 0x00100000");

    memcpy(t, s, n);
    t[16] = 0xff; /* optional bits are ignored */
    fix_header_crc(t);
    oneshot(t, n, NULL, &r);
    assert_int_equal(r.status, 0);

    memcpy(t, s, n);
    t[10] = RPL_HEADER_MIN_SIZE - 1;
    expect_error(t, n, NULL, RPL_ERR_FORMAT, 10, "byte 10: header_size 77 is too small");

    /* format 1.0, without largest_chunk: read, the largest chunk unknown */
    size_t n10 = to_format_1_0(t, s, n);
    oneshot(t, n10, NULL, &r);
    assert_int_equal(r.status, 0);
    assert_int_equal(r.ev[0].h.format_minor, 0);
    assert_int_equal(r.ev[0].h.largest_chunk, RPL_LARGEST_CHUNK_UNKNOWN);
    assert_int_equal(r.ev[1].offset, hs - 4);
    /* ... 1.1 or 1.2 without it, and 1.0 with 4 more bytes (CRCs valid): damage */
    t[9] = 1;
    fix_header_crc(t);
    expect_error(t, n10, NULL, RPL_ERR_FORMAT, 72, "byte 72: coder-parameter block of 3 bytes "
                 "does not fit in the 81-byte header with the fields of format 1.1");
    t[9] = 2;
    fix_header_crc(t);
    expect_error(t, n10, NULL, RPL_ERR_FORMAT, 72, "byte 72: coder-parameter block of 3 bytes");
    memcpy(t, s, n);
    t[9] = 0;
    fix_header_crc(t);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, 10,
                 "byte 10: header_size 85 is too large for format 1.0 (81 expected)");
    /* format 1.2: the size announcement after largest_chunk (its first u32 its levels),
     * which the reader hands on unread; a later minor's appended field after it, which
     * this reader skips */
    const size_t za = RPL_SIZES_BYTES(1);
    for (int extra = 0; extra <= 4; extra += 4) {
        memcpy(t, s, hs - 4);
        memset(t + hs - 4, 0, za + (size_t)extra);
        rpl_store_le32(t + hs - 4, 1);
        rpl_store_le32(t + hs, 1000); /* level 0's vertices */
        memcpy(t + hs + za + (size_t)extra, s + hs, n - hs);
        t[9] = extra ? 3 : 2;
        t[10] = (uint8_t)(hs + za + (size_t)extra);
        fix_header_crc(t);
        oneshot(t, n + za + (size_t)extra, NULL, &r);
        assert_int_equal(r.status, 0);
        assert_int_equal(r.ev[0].h.format_minor, extra ? 3 : 2);
        assert_int_equal(r.ev[0].h.header_size, hs + za + (size_t)extra);
        assert_int_equal(r.ev[0].h.largest_chunk, 300);
        assert_int_equal(r.ev[0].h.sizes_size, za);
        assert_int_equal(r.ev[1].offset, hs + za + (size_t)extra);
        if (extra)
            continue;
        /* 1.2 with 4 bytes more than its announcement: header_size is wrong */
        t[10] = (uint8_t)(hs + za + 4);
        memset(t + hs + za, 0, 4);
        memcpy(t + hs + za + 4, s + hs, n - hs);
        fix_header_crc(t);
        expect_error(t, n + za + 4, NULL, RPL_ERR_FORMAT, 10,
                     "header_size 137 is too large for format 1.2 (133 expected)");
        /* an announcement of 0 levels, or of more than fit */
        for (uint32_t L = 0; L <= 2; L += 2) {
            rpl_store_le32(t + hs - 4, L);
            fix_header_crc(t);
            expect_error(t, n + za + 4, NULL, RPL_ERR_FORMAT, (int64_t)hs - 4,
                         L ? "byte 81: a size announcement of 2 levels (1 to 64) does not fit"
                           : "byte 81: a size announcement of 0 levels");
        }
    }

    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.max_header_size = 84;
    expect_error(s, n, &lim, RPL_ERR_LIMIT, 10, "byte 10: header_size 85 exceeds the limit of 84");
    /* a stream whose largest chunk the reader would refuse: at the header */
    rpl_container_limits_default(&lim);
    lim.max_chunk_size = 299;
    expect_error(s, n, &lim, RPL_ERR_LIMIT, (int64_t)hs - 8,
                 "byte 77: the stream's largest chunk of 300 bytes exceeds the limit of 299");

    memcpy(t, s, n);
    t[20] ^= 1;
    expect_error(t, n, NULL, RPL_ERR_FORMAT, (int64_t)hs - 4, "header checksum mismatch");

    memcpy(t, s, n);
    t[72] = 4; /* the coder block overruns its header */
    fix_header_crc(t);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, 72, "byte 72: coder-parameter block of 4 bytes");

    lim.max_chunk_size = RPL_CONTAINER_DEFAULT_MAX_CHUNK;
    lim.counts.max_vertices = 999;
    expect_error(s, n, &lim, RPL_ERR_LIMIT, 20, "byte 20: 1000 vertices exceed the limit of 999");
    lim.counts.max_vertices = 1000;
    lim.counts.max_frames = 2;
    expect_error(s, n, &lim, RPL_ERR_LIMIT, 28, "byte 28: 3 frames exceed");

    memcpy(t, s, n);
    rpl_store_le32(t + 36, 0); /* 30000/0 */
    fix_header_crc(t);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, 32, "frame rate 30000/0 is invalid");

    memcpy(t, s, n);
    memset(t + 64, 0, 8); /* scale 0 */
    fix_header_crc(t);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, 64, "byte 64: coordinate scale 0");
    memcpy(t, s, n);
    memset(t + 48, 0xff, 8); /* offset y NaN */
    fix_header_crc(t);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, 48, "byte 48: coordinate offset is not finite");

    expect_error(s, 0, NULL, RPL_ERR_TRUNCATED, 0, "truncated: the stream ends inside the header");
    free(t);
    free(s);
}

static void test_chunk_errors(void **state)
{
    (void)state;
    size_t n;
    uint8_t *s = sample_stream(&n);
    uint8_t *t = malloc(n + 16);
    assert_non_null(t);
    const size_t hs = RPL_HEADER_MIN_SIZE + sizeof coder + RPL_HEADER_EXT_1_1;
    size_t off[NCHUNKS + 1];
    off[0] = hs;
    for (int c = 0; c < NCHUNKS; c++)
        off[c + 1] = off[c] + RPL_CHUNK_OVERHEAD + chunk_sizes[c];
    char want[128];

    /* A damaged FRAM payload. */
    memcpy(t, s, n);
    t[off[4] + 8 + 123] ^= 0x40;
    snprintf(want, sizeof want, "byte %zu: chunk 'FRAM' checksum mismatch", off[4]);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, (int64_t)off[4], want);
    /* A damaged CRC field of an empty chunk. */
    memcpy(t, s, n);
    t[off[1] + 8] ^= 1;
    snprintf(want, sizeof want, "byte %zu: chunk 'HIER' checksum mismatch", off[1]);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, (int64_t)off[1], want);

    /* Over the limit (a 1.0 stream, whose header does not say): refused at its length field,
     * before any byte of it is taken. */
    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.max_chunk_size = 299;
    size_t n10 = to_format_1_0(t, s, n);
    snprintf(want, sizeof want, "byte %zu: chunk 'FRAM' of 300 bytes exceeds the limit of 299",
             off[4] - 4 + 4);
    expect_error(t, n10, &lim, RPL_ERR_LIMIT, (int64_t)off[4] - 4 + 4, want);
    /* Larger than the header says: refused at its length field too. */
    memcpy(t, s, n);
    rpl_store_le32(t + hs - 8, 299);
    fix_header_crc(t);
    snprintf(want, sizeof want, "byte %zu: chunk 'FRAM' of 300 bytes is larger than the header's "
             "largest chunk (299 bytes)", off[4] + 4);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, (int64_t)off[4] + 4, want);
    memcpy(t, s, n);
    rpl_store_le32(t + off[0] + 4, 0xfffffff0u); /* a hostile length under the default limit */
    snprintf(want, sizeof want, "byte %zu: chunk 'MESH' of 4294967280 bytes exceeds", off[0] + 4);
    expect_error(t, n, NULL, RPL_ERR_LIMIT, (int64_t)off[0] + 4, want);

    /* Unknown required tag; an unknown optional one is reported with known = 0 (the
     * round trip checks 'xtra') and its CRC is still checked. */
    memcpy(t, s, n);
    memcpy(t + off[3], "ABCD", 4);
    fix_chunk_crc(t, off[3]);
    snprintf(want, sizeof want, "byte %zu: unknown required chunk 'ABCD'", off[3]);
    expect_error(t, n, NULL, RPL_ERR_UNSUPPORTED, (int64_t)off[3], want);
    memcpy(t, s, n);
    memcpy(t + off[3], "abcd", 4);
    fix_chunk_crc(t, off[3]);
    record r;
    oneshot(t, n, NULL, &r);
    assert_int_equal(r.status, 0);
    assert_int_equal(r.ev[4].id, RPL_TAG('a', 'b', 'c', 'd'));
    assert_int_equal(r.ev[4].known, 0);
    memcpy(t, s, n);
    memcpy(t + off[3], "B\x01" "CK", 4);
    snprintf(want, sizeof want, "byte %zu: invalid chunk tag 42 01 43 4b", off[3]);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, (int64_t)off[3], want);

    /* END: must be empty, must be last, must be there. */
    memcpy(t, s, n);
    t[off[NCHUNKS] + 4] = 1;
    snprintf(want, sizeof want, "byte %zu: END chunk has a 1-byte payload", off[NCHUNKS] + 4);
    expect_error(t, n, NULL, RPL_ERR_FORMAT, (int64_t)off[NCHUNKS] + 4, want);
    memcpy(t, s, n);
    memcpy(t + n, "junk", 4);
    snprintf(want, sizeof want, "byte %zu: trailing bytes after the END chunk", n);
    expect_error(t, n + 4, NULL, RPL_ERR_FORMAT, (int64_t)n, want);
    memcpy(t + n, s, n < 16 ? n : 16); /* a second stream glued on */
    expect_error(t, n + 16, NULL, RPL_ERR_FORMAT, (int64_t)n, want);
    snprintf(want, sizeof want, "truncated: the stream ends at byte %zu without an END chunk",
             off[NCHUNKS]);
    expect_error(s, off[NCHUNKS], NULL, RPL_ERR_TRUNCATED, (int64_t)off[NCHUNKS], want);
    snprintf(want, sizeof want, "truncated: the stream ends inside a chunk tag at byte %zu",
             off[2] + 2);
    expect_error(s, off[2] + 2, NULL, RPL_ERR_TRUNCATED, (int64_t)off[2] + 2, want);
    free(t);
    free(s);
}

/* ---- API -------------------------------------------------------------------------------- */

static void test_api(void **state)
{
    (void)state;
    rpl_container_reader r;
    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.max_header_size = 77;
    assert_int_equal(rpl_container_reader_init(&r, NULL, &lim), RPL_ERR_INVALID_ARG);
    rpl_container_reader_free(&r);
    rpl_container_reader_free(NULL);
    assert_int_equal(rpl_container_reader_init(&r, NULL, NULL), 0);
    rpl_container_event ev;
    rpl_container_input in = {NULL, 0, 0};
    assert_int_equal(rpl_container_push(&r, &in, &ev), 0); /* empty input: need more */
    in.pos = 1;
    assert_int_equal(rpl_container_push(&r, &in, &ev), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_container_error_offset(&r), -1); /* misuse is not sticky */
    assert_string_equal(rpl_container_error_message(&r), "");
    /* reset: a new stream after an error (the buffers of the stream freed). */
    in = (rpl_container_input){(const uint8_t *)"x", 1, 0};
    assert_int_equal(rpl_container_push(&r, &in, &ev), RPL_ERR_FORMAT);
    rpl_container_reader_reset(&r);
    in = (rpl_container_input){golden, sizeof golden, 0};
    int kinds[4], k = 0, st;
    while ((st = rpl_container_push(&r, &in, &ev)) > 0 && k < 4)
        kinds[k++] = ev.kind;
    assert_int_equal(st, 0);
    assert_int_equal(k, 3);
    assert_int_equal(kinds[0], RPL_CONTAINER_EV_HEADER);
    assert_int_equal(kinds[2], RPL_CONTAINER_EV_END);
    assert_int_equal(rpl_container_finish(&r), 0);
    rpl_container_reader_free(&r);
    assert_true(rpl_container_tag_required(RPL_TAG_FRAM));
    assert_false(rpl_container_tag_required(RPL_TAG_META));

    /* Writer misuse: sticky INVALID_ARG, and no stream handed out. */
    rpl_container_writer w;
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_chunk(&w, "MESH", NULL, 0), RPL_ERR_INVALID_ARG);
    assert_int_equal(rpl_container_write_end(&w), RPL_ERR_INVALID_ARG);
    size_t n;
    assert_null(rpl_container_writer_take(&w, &n));
    rpl_stream_header h = sample_header();
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &h), 0);
    assert_int_equal(rpl_container_write_chunk(&w, "END ", NULL, 0), RPL_ERR_INVALID_ARG);
    rpl_container_writer_free(&w);
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &h), 0);
    assert_int_equal(rpl_container_write_chunk(&w, "MES", NULL, 0), RPL_ERR_INVALID_ARG);
    rpl_container_writer_free(&w);
    const char *bad[] = {"1ESH", "ME\nH", "MESHX"};
    for (int i = 0; i < 3; i++) {
        rpl_container_writer_init(&w);
        assert_int_equal(rpl_container_write_header(&w, &h), 0);
        assert_int_equal(rpl_container_chunk_begin(&w, bad[i]), RPL_ERR_INVALID_ARG);
        rpl_container_writer_free(&w);
    }
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &h), 0);
    assert_int_equal(rpl_container_write_end(&w), 0);
    assert_int_equal(rpl_container_write_chunk(&w, "MESH", NULL, 0), RPL_ERR_INVALID_ARG);
    rpl_container_writer_free(&w);
    rpl_stream_header hb = h;
    hb.required_features = 1;
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &hb), RPL_ERR_INVALID_ARG);
    rpl_container_writer_free(&w);
    hb = h;
    hb.scale = -1;
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &hb), RPL_ERR_INVALID_ARG);
    rpl_container_writer_free(&w);
    hb = h;
    hb.rate_den = 0;
    rpl_container_writer_init(&w);
    assert_int_equal(rpl_container_write_header(&w, &hb), RPL_ERR_INVALID_ARG);
    rpl_container_writer_free(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32c),        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_golden),        cmocka_unit_test(test_prefixes),
        cmocka_unit_test(test_bit_flips),     cmocka_unit_test(test_header_errors),
        cmocka_unit_test(test_chunk_errors),  cmocka_unit_test(test_api),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
