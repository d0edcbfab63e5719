/* Fuzz target: the .rpl container (src/common/container.h). The first 4 input bytes choose
 * the sizes of the pieces the rest is pushed in (cycled, 0 = an empty push; all 0 = one
 * piece), and the top bit of the first one asks for the stream's CRCs to be recomputed first
 * (so that mutations reach the checks behind the CRCs); the rest is the stream. The
 * incremental reader and the one-shot parser must agree exactly: the same events, offsets,
 * payload bytes, status, error offset and message. Tight limits.
 * Seed corpus (fuzz/corpus/container/): 4 split bytes + a stream, valid ones (minimal, every
 * tag, a minor-1 header extension) and one per error class; the repair_* seeds carry zero
 * CRCs and the repair bit. */
#include "fuzz.h"

#include "common/container.h"
#include "fuzz_repair.h"

typedef struct {
    int kind;
    uint32_t id, size;
    uint64_t offset;
    int known;
} fuzz_event;

typedef struct {
    const uint8_t *stream;
    size_t size;
    fuzz_event *ev;
    int n, cap;
} fuzz_log;

static rpl_container_limits limits(void)
{
    rpl_container_limits l;
    rpl_container_limits_default(&l);
    l.counts = fuzz_limits();
    l.max_chunk_size = 4096;
    l.max_header_size = 512;
    return l;
}

/* A chunk's payload is exactly the stream's bytes after its tag and length. */
static void log_chunk(fuzz_log *g, int kind, const rpl_container_chunk *c)
{
    FUZZ_CHECK(c->offset + RPL_CHUNK_OVERHEAD + c->size <= g->size);
    FUZZ_CHECK(c->size == 0 || !memcmp(c->payload, g->stream + c->offset + 8, c->size));
    FUZZ_CHECK(c->size != 0 || c->payload == NULL);
    FUZZ_CHECK(rpl_container_tag_valid((const uint8_t *)c->tag) && c->tag[4] == '\0');
    FUZZ_CHECK(g->n < g->cap); /* a chunk takes at least 12 bytes */
    g->ev[g->n++] = (fuzz_event){kind, c->id, c->size, c->offset, c->known};
}

/* Field by field (struct padding is unspecified); doubles compared as bits. */
static int same_header(const rpl_stream_header *x, const rpl_stream_header *y)
{
    return x->format_major == y->format_major && x->format_minor == y->format_minor &&
           x->header_size == y->header_size && x->required_features == y->required_features &&
           x->optional_features == y->optional_features && x->vertices == y->vertices &&
           x->triangles == y->triangles && x->frames == y->frames &&
           x->rate_num == y->rate_num && x->rate_den == y->rate_den &&
           !memcmp(x->offset, y->offset, sizeof x->offset) &&
           !memcmp(&x->scale, &y->scale, sizeof x->scale) &&
           x->coder_params_size == y->coder_params_size;
}

static int oneshot_chunk(void *ctx, const rpl_container_chunk *c)
{
    fuzz_log *g = ctx;
    /* One-shot payloads point into the caller's buffer, never a copy. */
    FUZZ_CHECK(c->size == 0 || c->payload == g->stream + c->offset + 8);
    log_chunk(g, RPL_CONTAINER_EV_CHUNK, c);
    return 0;
}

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
    rpl_container_limits lim = limits();

    /* Incremental, in input-chosen pieces, each an exact-size copy. */
    int cap = (int)(n / RPL_CHUNK_OVERHEAD) + 1;
    fuzz_event *ev_a = calloc((size_t)cap, sizeof *ev_a);
    fuzz_event *ev_b = calloc((size_t)cap, sizeof *ev_b);
    FUZZ_CHECK(ev_a && ev_b);
    fuzz_log a = {s, n, ev_a, 0, cap}, b = {s, n, ev_b, 0, cap};
    rpl_container_reader r;
    FUZZ_CHECK(rpl_container_reader_init(&r, NULL, &lim) == 0);
    rpl_stream_header ha;
    memset(&ha, 0, sizeof ha);
    int have_header = 0, ended = 0, st = 0;
    int all_zero = !(splits[0] | splits[1] | splits[2] | splits[3]);
    size_t at = 0;
    for (unsigned piece = 0; st >= 0 && at < n; piece++) {
        size_t k = all_zero ? n : splits[piece % 4]; /* 0: an empty push, which must be a no-op */
        if (k > n - at)
            k = n - at;
        uint8_t *buf = fuzz_copy(s + at, k);
        rpl_container_input in = {buf, k, 0};
        rpl_container_event ev;
        while ((st = rpl_container_push(&r, &in, &ev)) > 0) {
            FUZZ_CHECK(!ended); /* nothing after END */
            if (ev.kind == RPL_CONTAINER_EV_HEADER) {
                FUZZ_CHECK(!have_header && a.n == 0);
                have_header = 1;
                ha = *ev.header;
                FUZZ_CHECK(ha.header_size <= n);
                FUZZ_CHECK(ha.coder_params_size == 0 ||
                           !memcmp(ha.coder_params, s + RPL_HEADER_FIXED_SIZE,
                                   ha.coder_params_size));
            } else {
                FUZZ_CHECK(have_header);
                FUZZ_CHECK(ev.kind == RPL_CONTAINER_EV_CHUNK || ev.kind == RPL_CONTAINER_EV_END);
                ended = ev.kind == RPL_CONTAINER_EV_END;
                if (!ended)
                    log_chunk(&a, ev.kind, &ev.chunk);
            }
        }
        FUZZ_CHECK(in.pos <= k);
        FUZZ_CHECK(st < 0 || in.pos == k);
        free(buf);
        at += k;
    }
    if (st == 0)
        st = rpl_container_finish(&r);
    FUZZ_CHECK(st <= 0);
    FUZZ_CHECK(st != 0 || ended); /* success means END was read (an error may follow END) */
    int64_t off_a = rpl_container_error_offset(&r);
    FUZZ_CHECK(st == 0 ? off_a == -1 : off_a >= 0 && (uint64_t)off_a <= n);
    FUZZ_CHECK(st == 0 || rpl_container_error_message(&r)[0] != '\0');

    /* One-shot over the same bytes. */
    rpl_stream_header hb;
    memset(&hb, 0, sizeof hb);
    rpl_diag d;
    int st_b = rpl_container_parse(s, n, &lim, &hb, oneshot_chunk, &b, &d);
    FUZZ_CHECK(st_b == st);
    FUZZ_CHECK((hb.header_size != 0) == have_header);
    if (have_header) {
        FUZZ_CHECK(hb.coder_params_size == 0 || hb.coder_params == s + RPL_HEADER_FIXED_SIZE);
        FUZZ_CHECK(same_header(&ha, &hb));
    }
    FUZZ_CHECK(a.n == b.n);
    for (int i = 0; i < a.n; i++)
        FUZZ_CHECK(a.ev[i].kind == b.ev[i].kind && a.ev[i].id == b.ev[i].id &&
                   a.ev[i].size == b.ev[i].size && a.ev[i].offset == b.ev[i].offset &&
                   a.ev[i].known == b.ev[i].known);
    if (st < 0) {
        fuzz_check_diag(&d, st, "");
        FUZZ_CHECK(d.byte == off_a);
        FUZZ_CHECK(!strcmp(d.message, rpl_container_error_message(&r)));
    }
    rpl_container_reader_free(&r);
    free(ev_a);
    free(ev_b);
    free(s);
    return 0;
}
