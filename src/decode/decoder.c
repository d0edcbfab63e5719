/* The streaming codec decoder (include/ripple/decoder.h): container events in, frames out.
 * Mirrors src/encode/encoder.c symbol for symbol. Reads codec v2 and v1 (docs/bitstream.md). */
#include <ripple/decoder.h>

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/codec.h"
#include "common/codec_state.h"
#include "common/params.h"
#include "common/coefmodel.h"
#include "common/container.h"
#include "common/diag.h"
#include "common/mem.h"
#include "common/normals.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "common/rangedec.h"
#include "common/transition.h"
#include "common/winmodel.h"
#include "decode/decoder_internal.h"
#include "decode/memory.h"

_Static_assert(RPL_FRAME_MIN_BYTES == RPL_CHUNK_OVERHEAD, "a frame is one chunk (FRAM)");

/* RPL_STEP_LIMIT as the messages write it ("1e30"). */
#define STEP_LIMIT_TEXT2(x) #x
#define STEP_LIMIT_TEXT1(x) STEP_LIMIT_TEXT2(x)
#define STEP_LIMIT_TEXT STEP_LIMIT_TEXT1(RPL_STEP_LIMIT)

/* Slots of the window chunks' offsets (win_at). */
#define WIN_AT_SLOTS (2 * RPL_WIN_MAX + 1)

/* Reading ahead across a block start (xs): the next block's BLCK is expected; its BLCK is
 * held and its I-frame expected; both held and its first window expected; nothing more is
 * read until that block starts (the held chunks are then handled as if read now). */
enum { XS_NONE, XS_BLCK, XS_IFRAME, XS_WINDOW, XS_HELD };

/* What the decoder waits for next. */
enum { ST_HEADER, ST_MESH, ST_HIER, ST_INDX, ST_BLCK, ST_FRAMES, ST_ENDED };

struct rpl_decoder {
    rpl_mem mem;         /* every allocation below, the struct's own included: the params'
                            allocator, counted, capped by max_memory */
    rpl_decoder_params params;
    rpl_container_reader cr;
    int stage;
    int err;             /* 0 or the sticky error */
    int64_t err_offset;
    char err_msg[600];
    rpl_stream_header hdr;
    rpl_coder_block cb;
    rpl_mesh mesh;       /* the MESH chunk's, in the stream's order */
    uint32_t *vertex_ids; /* renumbered streams that carry them: input id of each vertex */
    uint8_t mesh_flags;  /* the MESH payload's flags */
    uint32_t mem_uvs;    /* its texture coordinates, for the memory model (0 before MESH) */
    uint32_t mem_mesh;   /* its payload's form, for the memory model (0 before MESH) */
    uint64_t mem_hier;   /* the form of the HIER payload read last (memory.h: hier_form) */
    uint64_t mem_hier0;  /* HIER's own (the estimate's; 0 before it) */
    const uint32_t *tris; /* the mesh's triangles: mesh.tris, or (memory) level 0's equal array
                             when HIER made one (mesh.tris is then freed) */
    rpl_hierarchy h;     /* the HIER chunk's hierarchy (kept: level 0 may hold the triangles) */
    rpl_codec c;         /* the block and frame state machine the encoder runs too: the
                            current block's hierarchy, pyramids, model, reconstruction */
    uint32_t n;          /* levels - 1 */
    size_t nc;           /* 3-vector coefficients per frame */
    rpl_block_entry *blocks; /* cb.blocks entries of INDX */
    uint32_t block;       /* the current (or next) block */
    uint32_t in_block;    /* frames of the current block decoded */
    uint32_t frames_done; /* frames decoded (index of the next frame) */
    uint32_t skip;        /* frames still to decode without handing out (after a seek) */
    uint32_t seek_block;  /* v3, a seek before the first frame was decoded: the block it goes
                             to; the frames before it, but the first, are not decoded */
    uint32_t delivered;   /* frames handed out */
    int ready;            /* a decoded frame waits in c.recf (or lodf), or (lazy) in the
                             window buffer, to be synthesised when it is read */
    int lazy;             /* the waiting frame is the next of the window, not produced yet */
    int64_t win_at[WIN_AT_SLOTS]; /* frame f's window chunk's payload offset (errors), at
                             f mod WIN_AT_SLOTS: the frames queued unplayed span at most
                             2 W + 1 (a block's last windows, the next one's I-frame and
                             first window) */
    /* lookahead (codec_state.h): the block's next window chunk, read while the frames of the
     * window before it wait, decoded a slice per frame handed out, so that no frame pays
     * for a whole window's coefficients */
    uint8_t *abuf;        /* its payload, copied (the stream's largest chunk); NULL: no
                             lookahead (no windows, or a format-1.0 header) */
    int ahead;            /* 0; 1 a window chunk is held in abuf, waiting for room in the
                             window buffer; 2 a window is being decoded into it */
    uint32_t alen;        /* its frames */
    uint32_t asize;       /* its payload's bytes (the length byte first) */
    int64_t aat;          /* its payload's stream offset */
    rpl_rc_dec ard;       /* its range decoder, over abuf or the chunk */
    rpl_win_cursor acur;  /* how far its decoding is */
    int alok;             /* long modes may be coded in it */
    uint32_t afirst;      /* its first frame */
    int across;           /* it is the next block's first window (read across the start) */
    /* across a block start (a random-access block on HIER's hierarchy after one: the
     * keyframe interval's blocks): its BLCK and I-frame chunks read and held while the
     * current block's last frames wait, then its first window read and entropy-decoded a
     * slice per frame, as a window of the block is (codec_state.h rpl_codec_cross()) */
    int xs;               /* XS_*: what is read next */
    int xb_held;          /* the BLCK is held: 1 in xblck (RPL_BLCK_STREAM), 2 in bbuf (another
                             kind: nothing after it is read ahead) */
    int xi_held;          /* its I-frame is held in bbuf */
    uint32_t xi_level;    /* the level it was decoded ahead at (its positions there in lodf) */
    int started;          /* a held block start was handled since the last frame out (its
                             I-frame re-analysed or decoded: that frame's turn decodes no
                             slice of a window while frames before it remain to share it) */
    int xi_tried;         /* 3 the first part of its coefficients was decoded ahead
                             (rpl_codec_iframe_coefs_ahead(), with xrd), 1 all of them, 2 it
                             was synthesised too, or that failed and it is decoded when the
                             block starts */
    rpl_rc_dec xrd;       /* xi_tried 3: its range decoder, over bbuf */
    uint64_t xb_at, xi_at; /* their chunks' offsets */
    uint32_t xb_size, xi_size; /* their payloads' bytes */
    uint8_t xblck[RPL_BLCK_HEAD_SIZE + 8 * RPL_HIER_MAX_LEVELS];
    uint8_t *bbuf;        /* the stream's largest chunk: the held I-frame (or BLCK) */
    uint32_t windows_crossed; /* windows read across a block start (tests) */
    uint32_t iframes_ahead; /* I-frames decoded before their block started (tests) */
    int in_ahead;         /* fail() defers the error: frames before it still wait */
    uint32_t windows_ahead, windows_at_once; /* window chunks decoded each way (tests) */
    uint32_t windows_prepared; /* of those ahead, decoded whole by prepare (tests) */
    int later;            /* a deferred error: raised once the frames before it are out
                             (its message and offset are in err_msg, err_offset) */
    int decoded_any;      /* a frame was decoded (the state hashes are set) */
    uint32_t level;       /* the level of detail of the frames decoded from now on */
    uint32_t frame_level; /* the waiting frame's (0: in c.recf; else in lodf) */
    float *lodf;          /* 3 * levels[1].nverts: the waiting frame at a level > 0 */
    /* memory (decode/memory.h): HIER's level sizes, the largest need checked so far */
    rpl_mem_levels mem_h;
    uint64_t mem_need;
    rpl_sizes sizes;      /* the header's size announcement (0 levels: none, before 1.2) */
    uint32_t sizes_at;    /* its header byte */
    uint64_t promised;    /* the heap it allows (the estimate from what is known of the
                             stream), the allocation cap when below max_memory; 0: none */
    /* measurements only (decoder_internal.h): the residuals of every frame */
    rpl_symbol_sink sink;
    void *sink_user;
    int32_t *sink_resid;
};

_Static_assert(sizeof(struct rpl_decoder) <= RPL_MEM_DECODER_STRUCT,
               "memory model: RPL_MEM_DECODER_STRUCT");

void rpl_decoder_params_init(rpl_decoder_params *p, uint32_t layout)
{
    if (!p)
        return;
    if (!rpl_params_layout_known(layout, RPL_DECODER_PARAMS_LAYOUT)) {
        p->layout = layout; /* only the stamp (in every layout): create refuses it */
        return;
    }
    memset(p, 0, sizeof *p);
    p->layout = layout;
    p->max_vertices = RPL_DEFAULT_MAX_VERTICES;
    p->max_triangles = RPL_DEFAULT_MAX_TRIANGLES;
    p->max_frames = RPL_DEFAULT_MAX_FRAMES;
    p->max_chunk_size = RPL_CONTAINER_DEFAULT_MAX_CHUNK;
    p->max_memory = RPL_DEFAULT_MAX_MEMORY;
    p->level = 0;
}

uint64_t rpl_decoder_memory_floor(const rpl_decoder_params *p)
{
    (void)p; /* the container's buffers come with the stream's header, whatever p says */
    return rpl_mem_decoder(NULL);
}

int rpl_decoder_params_check(const rpl_decoder_params *p, rpl_diag *diag)
{
    if (!p)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "decoder: params NULL");
    RPL_TRY(RPL_PARAMS_CHECK_LAYOUT("decoder: rpl_decoder_params", "rpl_decoder_default_params",
                                    p, RPL_DECODER_PARAMS_LAYOUT, diag));
    if (!p->max_vertices || !p->max_triangles || !p->max_frames)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "decoder: a zero limit (max_vertices %u, max_triangles %u, max_frames "
                        "%u)", p->max_vertices, p->max_triangles, p->max_frames);
    if (p->max_chunk_size < 64)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "decoder: max_chunk_size %u is below 64", p->max_chunk_size);
    const uint64_t floor = rpl_decoder_memory_floor(p);
    if (p->max_memory && p->max_memory < floor) /* not even the decoder's struct fits */
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "decoder: max_memory %llu is below the decoder's own %llu bytes",
                        (unsigned long long)p->max_memory, (unsigned long long)floor);
    if (!p->allocator.alloc != !p->allocator.free)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "decoder: the allocator needs both functions or neither");
    return RPL_OK;
}

int rpl_decoder_create(rpl_decoder **out, const rpl_decoder_params *params)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    rpl_decoder_params p;
    if (params)
        p = *params;
    else
        rpl_decoder_default_params(&p);
    if (rpl_decoder_params_check(&p, NULL) < 0)
        return RPL_ERR_INVALID_ARG;
    rpl_mem mem;
    if (rpl_mem_init(&mem, &p.allocator, p.max_memory) < 0)
        return RPL_ERR_INVALID_ARG;
    rpl_decoder *d = rpl_calloc(&mem, 1, sizeof *d);
    if (!d)
        return RPL_ERR_NOMEM;
    d->mem = mem; /* the struct's own block counted: from here on every block is d->mem's */
    d->params = p;
    d->err_offset = -1;
    d->level = p.level;
    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.counts.max_vertices = p.max_vertices;
    lim.counts.max_triangles = p.max_triangles;
    lim.counts.max_frames = p.max_frames;
    lim.max_chunk_size = p.max_chunk_size;
    int st = rpl_container_reader_init(&d->cr, &d->mem, &lim); /* allocates nothing */
    if (st < 0) {
        rpl_free(&mem, d);
        return st;
    }
    *out = d;
    return RPL_OK;
}

/* Frees what the stream made the decoder allocate (everything but the container reader). */
static void free_stream(rpl_decoder *d)
{
    rpl_payload_mesh_free(&d->mesh, &d->mem);
    rpl_free(&d->mem, d->vertex_ids);
    rpl_codec_free(&d->c); /* before h: it may refer to it */
    rpl_hierarchy_free(&d->h);
    rpl_free(&d->mem, d->blocks);
    rpl_free(&d->mem, d->sink_resid);
    rpl_free(&d->mem, d->lodf);
    rpl_free(&d->mem, d->abuf);
    rpl_free(&d->mem, d->bbuf);
}

void rpl_decoder_destroy(rpl_decoder **dp)
{
    if (!dp || !*dp)
        return;
    rpl_decoder *d = *dp;
    rpl_container_reader_free(&d->cr);
    free_stream(d);
    rpl_mem mem = d->mem; /* the struct's own block goes last, out of a copy */
    rpl_free(&mem, d);
    *dp = NULL;
}

int rpl_decoder_reset(rpl_decoder *d)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    free_stream(d);
    rpl_container_reader_reset(&d->cr); /* its buffers too: the next stream sizes them */
    /* everything after the reader back to its state after create; the allocation context
     * keeps counting (its peak restarts) */
    const rpl_decoder_params p = d->params;
    rpl_container_reader cr = d->cr;
    rpl_mem mem = d->mem;
    const uint32_t level = d->level;
    memset(d, 0, sizeof *d);
    d->mem = mem;
    d->mem.peak = d->mem.live;
    d->mem.refused = 0;
    d->mem.cap = p.max_memory; /* a stream's announcement may have lowered it */
    d->params = p;
    d->cr = cr;
    d->level = level;
    d->err_offset = -1;
    return RPL_OK;
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(rpl_decoder *d, int code, int64_t offset, const char *fmt, ...)
{
    /* not the allocator but the cap refused an allocation: the cap of the stream's size
     * announcement (the stream needs more than it announced: its hierarchies and pyramids
     * are checked against the announcement too, this catches what exceeds it while it is
     * built), or max_memory (a bound below the real need would do that; the model's checks
     * before each phase normally come first) */
    const int refused = code == RPL_ERR_NOMEM && d->mem.refused;
    const int promise = refused && d->promised && d->mem.cap == d->promised;
    if (refused)
        code = promise ? RPL_ERR_FORMAT : RPL_ERR_LIMIT;
    /* reading or decoding ahead, the error is the frames' after those that wait: they are
     * handed out first (read_frame() raises it after them, raise_later()) */
    if (d->in_ahead)
        d->later = code;
    else
        d->err = code;
    d->err_offset = offset;
    int k = snprintf(d->err_msg, sizeof d->err_msg, "byte %lld: ", (long long)offset);
    if (k < 0)
        k = 0;
    char *const msg = d->err_msg + k;
    const size_t room = sizeof d->err_msg - (size_t)k;
    if (promise) {
        snprintf(msg, room,
                 "an allocation of %llu bytes would take the decoder's heap past the %llu "
                 "bytes the stream's size announcement allows (byte %u)",
                 (unsigned long long)d->mem.refused, (unsigned long long)d->promised,
                 d->sizes_at);
        return code;
    }
    if (refused) {
        snprintf(msg, room,
                 "an allocation of %llu bytes would take the decoder's heap past the limit "
                 "(max_memory) of %llu bytes", (unsigned long long)d->mem.refused,
                 (unsigned long long)d->params.max_memory);
        return code;
    }
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, room, fmt, ap);
    va_end(ap);
    return code;
}

/* The text of a reader's message (a payload reader's, the hierarchy checks', the
 * container's) for the decoder's own "byte N: WHAT: ", which names the stream byte: without
 * the reader's "MESH: ", "HIER: ", "hierarchy: " or "transition: " (WHAT says it) and its own
 * "byte N: " (a payload offset, or the same stream byte), so the byte is said once. */
static const char *reader_text(const char *m)
{
    static const char *const who[] = {"MESH: ", "HIER: ", "hierarchy: ", "transition: "};
    for (size_t i = 0; i < sizeof who / sizeof *who; i++) {
        size_t n = strlen(who[i]);
        if (!strncmp(m, who[i], n)) {
            m += n;
            break;
        }
    }
    if (!strncmp(m, "byte ", 5)) {
        const char *p = m + 5;
        while (*p >= '0' && *p <= '9')
            p++;
        if (p > m + 5 && p[0] == ':' && p[1] == ' ')
            m = p + 2;
    }
    return m;
}

/* A reader's failure: the stream byte is base (where its input starts) plus the byte its
 * diag names, if any. */
static int fail_reader(rpl_decoder *d, int st, int64_t base, const rpl_diag *dg,
                       const char *what)
{
    return fail(d, st, base + (dg->byte >= 0 ? dg->byte : 0), "%s: %s", what,
                reader_text(dg->message));
}

/* ---- memory (decode/memory.h): each check before what it is about is allocated ------- */

static rpl_mem_stream mem_stream(const rpl_decoder *d)
{
    rpl_mem_stream s = {d->hdr.vertices, d->hdr.triangles, d->cb.blocks, d->cb.long_lag,
                        d->cr.header_size, d->cr.chunkbuf_size, d->mem_uvs,
                        d->mem_hier ? d->mem_hier : RPL_MEM_HIER_LEAST /* before HIER */,
                        d->cb.window,
                        d->cb.window && d->cr.header.largest_chunk != RPL_LARGEST_CHUNK_UNKNOWN,
                        d->mem_mesh ? d->mem_mesh : RPL_MEM_MESH_LEAST /* before MESH */,
                        d->cb.version, d->cb.shape_alpha4 ? d->cb.shape_levels : 0};
    return s;
}

/* 1 when need exceeds max_memory (0: no cap); records the largest need seen. */
static int mem_over(rpl_decoder *d, uint64_t need)
{
    if (need > d->mem_need)
        d->mem_need = need;
    return d->params.max_memory && need > d->params.max_memory;
}

#define MEM_FMT "decoding needs up to %llu bytes; the limit (max_memory) is %llu"
#define MEM_ARGS(need, d) (unsigned long long)(need), (unsigned long long)(d)->params.max_memory

static int fail_memory(rpl_decoder *d, int64_t at, const char *what, uint64_t need)
{
    return fail(d, RPL_ERR_LIMIT, at, "%s: " MEM_FMT, what, MEM_ARGS(need, d));
}

/* The hierarchy the memory checks before HIER assume: the announced one (format 1.2),
 * else the least of the header's counts (level 0 alone: a lower bound). */
static void header_levels(const rpl_decoder *d, rpl_mem_levels *l)
{
    if (d->sizes.nlevels) {
        rpl_mem_levels_announced(l, &d->sizes);
        return;
    }
    memset(l, 0, sizeof *l);
    l->nlevels = 1;
    l->nverts[0] = d->hdr.vertices;
    l->ntris[0] = d->hdr.triangles;
}

static uint64_t stream_estimate(const rpl_decoder *d);

/* Format 1.2: the heap the announcement allows, from what is known of the stream so far
 * (MESH's head: its form and texture coordinates; HIER's form once it is read), becomes the
 * allocation cap when it is below max_memory: whatever the stream does, the decoder then
 * never holds more than rpl_decoder_memory_estimate() of its head (an allocation past it
 * is RPL_ERR_FORMAT, fail()). It only falls as more is known. */
static void promise_cap(rpl_decoder *d)
{
    if (!d->sizes.nlevels)
        return;
    d->promised = stream_estimate(d);
    if (!d->params.max_memory || d->promised < d->params.max_memory)
        d->mem.cap = d->promised;
}

/* rpl_payload_hier_read_checked()'s callback: a block's own hierarchy must have HIER's level
 * sizes; every level is checked against max_memory before it is built. */
typedef struct level_check {
    rpl_decoder *d;
    int own;
    rpl_mem_levels r; /* the levels read so far, then the one being read */
} level_check;

static int check_level(void *user, uint32_t k, uint32_t nverts, uint32_t ntris_bound,
                       rpl_diag *dg)
{
    level_check *c = user;
    rpl_decoder *d = c->d;
    if (c->own && (k >= d->mem_h.nlevels || nverts != d->mem_h.nverts[k]))
        return rpl_fail(dg, RPL_ERR_FORMAT, RPL_NOWHERE,
                        "level %u has %u vertices, HIER's %u (a block's hierarchy has HIER's "
                        "level sizes)", k, nverts, k < d->mem_h.nlevels ? d->mem_h.nverts[k] : 0);
    const rpl_sizes *z = &d->sizes;
    if (z->nlevels && (k >= z->nlevels || nverts != z->level[k].nverts))
        return rpl_fail(dg, RPL_ERR_FORMAT, RPL_NOWHERE,
                        "level %u has %u vertices; the header announces %u (byte %u)", k,
                        nverts, k < z->nlevels ? z->level[k].nverts : 0,
                        d->sizes_at + (k < z->nlevels ? 4 + 4 * RPL_SIZES_FIELDS * k : 0));
    c->r.ntris[k - 1] = ntris_bound; /* level k - 1's own count */
    c->r.nverts[k] = nverts;
    c->r.ntris[k] = ntris_bound;
    c->r.nlevels = k + 1;
    rpl_mem_stream ms = mem_stream(d);
    rpl_mem_levels whole;
    if (z->nlevels)
        header_levels(d, &whole);
    uint64_t need = rpl_mem_reading(&ms, &c->r, c->own, &d->mem_h, z->nlevels ? &whole : NULL);
    if (mem_over(d, need))
        return rpl_fail(dg, RPL_ERR_LIMIT, RPL_NOWHERE, "level %u of %u vertices: " MEM_FMT, k,
                        nverts, MEM_ARGS(need, d));
    return RPL_OK;
}

/* Reads a HIER payload (HIER's, or a block's own: own) with the level checks. */
static int read_hierarchy(rpl_decoder *d, rpl_hierarchy *h, const uint8_t *pl, size_t size,
                          int own, rpl_diag *dg)
{
    level_check c;
    memset(&c, 0, sizeof c);
    c.d = d;
    c.own = own;
    c.r.nlevels = 1;
    c.r.nverts[0] = d->hdr.vertices;
    c.r.ntris[0] = d->hdr.triangles;
    const uint32_t *tris = own ? d->tris : d->mesh.tris;
    d->mem_hier = rpl_mem_hier_form(pl, size); /* the reading's checks count its scratch */
    if (!own)
        d->mem_hier0 = d->mem_hier;
    return rpl_payload_hier_read_checked(h, &d->mem, pl, size, tris, d->mesh.ntris,
                                         d->mesh.nverts, check_level, &c, dg);
}

/* A coder-block field that fails its check: the error at the field's own byte. */
#define CODER_CHECK(ok, code, field_off, ...)                                                   \
    do {                                                                                      \
        if (!(ok))                                                                            \
            return fail(d, code, RPL_HEADER_FIXED_SIZE + (field_off), __VA_ARGS__);           \
    } while (0)

/* v8's shaping bytes (docs/bitstream.md "Codec v8"): alpha4 0 (none: then the others 0
 * too) or 1 .. RPL_SHAPE_MAX_ALPHA4, clamp 1 .. RPL_SHAPE_MAX_CLAMP, tangent 0 or 1, levels
 * >= 1. */
static int check_shape(rpl_decoder *d, const rpl_coder_block *b)
{
    const int F = RPL_ERR_FORMAT;
    if (b->shape_alpha4 == 0) {
        CODER_CHECK(b->shape_clamp == 0 && b->shape_tangent == 0 && b->shape_levels == 0, F, 74,
                    "shaping bytes %u %u %u without shape_alpha4 (all 0)", b->shape_clamp,
                    b->shape_tangent, b->shape_levels);
        return RPL_OK;
    }
    CODER_CHECK(b->shape_alpha4 <= RPL_SHAPE_MAX_ALPHA4, F, 73, "shape_alpha4 %u (0..%u)",
                b->shape_alpha4, RPL_SHAPE_MAX_ALPHA4);
    CODER_CHECK(b->shape_clamp >= 1 && b->shape_clamp <= RPL_SHAPE_MAX_CLAMP, F, 74,
                "shape_clamp %u (1..%u)", b->shape_clamp, RPL_SHAPE_MAX_CLAMP);
    CODER_CHECK(b->shape_tangent <= 1, F, 75, "shape_tangent %u (0 or 1)", b->shape_tangent);
    CODER_CHECK(b->shape_levels >= 1, F, 76, "shape_levels 0 (1..255)");
    return RPL_OK;
}

static int on_header(rpl_decoder *d, const rpl_stream_header *h)
{
    d->hdr = *h;
    d->hdr.coder_params = NULL;
    const uint8_t *c = h->coder_params;
    if (h->vertices == 0)
        return fail(d, RPL_ERR_FORMAT, 20, "a stream without vertices");
    if (h->triangles == 0)
        return fail(d, RPL_ERR_FORMAT, 24, "a stream without triangles");
    /* the header's coder block starts at byte RPL_HEADER_FIXED_SIZE, its size 2 bytes before;
     * its fields are checked in block order (docs/bitstream.md "Codec v2"), each error at
     * the field's byte */
    if (h->coder_params_size < 1)
        return fail(d, RPL_ERR_FORMAT, RPL_HEADER_FIXED_SIZE - 2, "no coder block");
    if (c[0] < RPL_CODER_VERSION_MIN || c[0] > RPL_CODER_VERSION)
        return fail(d, RPL_ERR_UNSUPPORTED, RPL_HEADER_FIXED_SIZE,
                    "coder version %u (this decoder knows %d to %d)", c[0],
                    RPL_CODER_VERSION_MIN, RPL_CODER_VERSION);
    if (h->coder_params_size != rpl_coder_block_size(c[0]))
        return fail(d, RPL_ERR_FORMAT, RPL_HEADER_FIXED_SIZE - 2,
                    "coder block of %u bytes (v%u has %u)", h->coder_params_size, c[0],
                    rpl_coder_block_size(c[0]));
    rpl_coder_block *b = &d->cb;
    rpl_coder_block_read(b, c);
    const int F = RPL_ERR_FORMAT, U = RPL_ERR_UNSUPPORTED;
    CODER_CHECK(b->rel_step > 0 && b->rel_step <= 1, F, 1, "rel_step %g (0 < rel_step <= 1)",
                b->rel_step);
    CODER_CHECK(b->iframe_ratio > 0 && b->iframe_ratio <= 1, F, 9,
                "iframe_ratio %g (0 < iframe_ratio <= 1)", b->iframe_ratio);
    CODER_CHECK(b->tangent_ratio > 0 && b->tangent_ratio <= 1e6, F, 17,
                "tangent_ratio %g (0 < tangent_ratio <= 1e6)", b->tangent_ratio);
    CODER_CHECK(b->deadzone >= 0 && b->deadzone < 0.5, F, 25, "deadzone %g (0 <= deadzone < 0.5)",
                b->deadzone);
    CODER_CHECK(b->gs_sweeps <= RPL_CODEC_MAX_SWEEPS, F, 33, "%u sweeps (at most %d)",
                b->gs_sweeps, RPL_CODEC_MAX_SWEEPS);
    CODER_CHECK(b->relax_rule <= RPL_RELAX_BILATERAL, U, 34,
                "relaxation rule %u (this decoder knows 0-2)", b->relax_rule);
    CODER_CHECK(b->iframe_rule == RPL_RELAX_UNIFORM, U, 35,
                "I-frame relaxation rule %u (this decoder knows 1)", b->iframe_rule);
    CODER_CHECK(b->start < RPL_START_COUNT, U, 36, "subdivision start %u (this decoder knows 0-%d)",
                b->start, RPL_START_COUNT - 1);
    CODER_CHECK(b->even_first <= 1, F, 37, "even_first %u (0 or 1)", b->even_first);
    CODER_CHECK(b->gs_step > 0 && b->gs_step < 2, F, 38, "gs_step %g (0 < gs_step < 2)",
                b->gs_step);
    CODER_CHECK(b->feature_sigma > 0 && b->feature_sigma < 1e6, F, 46,
                "feature_sigma %g (0 < feature_sigma < 1e6)", b->feature_sigma);
    CODER_CHECK(b->blocks >= 1 && b->blocks <= h->frames, F, 58, "%u blocks for %u frames",
                b->blocks, h->frames);
    CODER_CHECK(b->long_lag != 1 && b->long_lag <= RPL_COEF_MAX_LAG, F, 62,
                "long-term lag %u (0 or 2..%d)", b->long_lag, RPL_COEF_MAX_LAG);
    CODER_CHECK(b->block_iframe_ratio > 0 && b->block_iframe_ratio <= 16, F, 64,
                "block_iframe_ratio %g (0 < block_iframe_ratio <= 16)", b->block_iframe_ratio);
    CODER_CHECK(b->window != 1 && b->window <= RPL_WIN_MAX, F, 72, "window %u (0 or 2..%d)",
                b->window, RPL_WIN_MAX);
    if (b->version >= RPL_CODER_SHAPE_VERSION) {
        const int st = check_shape(d, b);
        if (st < 0)
            return st;
    }
    /* format 1.2: the size announcement, which every pyramid is checked against */
    memset(&d->sizes, 0, sizeof d->sizes);
    if (h->sizes) {
        uint32_t bad;
        d->sizes_at = RPL_HEADER_SIZES_AT(h->coder_params_size);
        d->hdr.sizes = NULL;
        if (rpl_sizes_read(&d->sizes, h->sizes, h->sizes_size, h->vertices, h->triangles,
                           &bad) < 0)
            return fail(d, RPL_ERR_FORMAT, d->sizes_at + bad,
                        "the size announcement does not fit the stream's %u vertices and %u "
                        "triangles (levels of at most the vertices of the level below)",
                        h->vertices, h->triangles);
    }
    /* Memory, before anything is allocated for the stream: the least any hierarchy of these
     * counts needs (its level 0 alone), or the announced hierarchy's whole decode, with
     * the stream's blocks and lag. */
    rpl_mem_stream ms = mem_stream(d);
    rpl_mem_levels l0;
    header_levels(d, &l0);
    uint64_t need = rpl_mem_peak(&ms, &l0, NULL);
    if (mem_over(d, need))
        return d->sizes.nlevels
                   ? fail(d, RPL_ERR_LIMIT, d->sizes_at,
                          "the announced sizes of %u levels: " MEM_FMT, d->sizes.nlevels,
                          MEM_ARGS(need, d))
                   : fail(d, RPL_ERR_LIMIT, 20, "%u vertices and %u triangles: " MEM_FMT,
                          h->vertices, h->triangles, MEM_ARGS(need, d));
    d->stage = ST_MESH;
    return RPL_OK;
}

#undef CODER_CHECK

static int on_mesh(rpl_decoder *d, const rpl_container_chunk *c)
{
    int64_t at = (int64_t)c->offset + 8;
    /* The payload's counts must be the header's, which the limits and the memory check
     * have seen: compared before the reader allocates anything from them. */
    if (c->size >= 8) {
        uint32_t nv = rpl_load_le32(c->payload), nt = rpl_load_le32(c->payload + 4);
        if (nv != d->hdr.vertices || nt != d->hdr.triangles)
            return fail(d, RPL_ERR_FORMAT, at + (nv != d->hdr.vertices ? 0 : 4),
                        "MESH: %u vertices, %u triangles; the header says %u, %u", nv, nt,
                        d->hdr.vertices, d->hdr.triangles);
    }
    rpl_limits lim = {d->hdr.vertices, d->hdr.triangles, d->params.max_frames};
    rpl_diag dg;
    rpl_diag_clear(&dg);
    /* the payload's form and texture coordinates are in its head: the memory they take is
     * checked before the reader allocates anything */
    rpl_mesh_head hd;
    if (rpl_mesh_head_parse(&hd, c->payload, c->size, NULL) == RPL_OK) {
        d->mem_uvs = hd.nuvs;
        d->mem_mesh = hd.flags & RPL_MESH_FLAG_CODED ? RPL_MEM_MESH_CODED : RPL_MEM_MESH_ZSTD;
        rpl_mem_stream ms = mem_stream(d);
        rpl_mem_levels l0;
        header_levels(d, &l0);
        uint64_t need = rpl_mem_peak(&ms, &l0, NULL);
        if (mem_over(d, need)) /* at the texture coordinates' count, or the form's flags */
            return fail_memory(d, at + (hd.nuvs ? 13 : 8),
                               hd.nuvs ? "MESH: texture coordinates" : "MESH", need);
        promise_cap(d);
    }
    rpl_stream_mesh sm;
    int st = rpl_payload_mesh_read(&sm, &d->mem, c->payload, c->size, &lim, &dg);
    if (st < 0)
        return fail_reader(d, st, at, &dg, "MESH");
    d->mesh = sm.mesh;
    d->vertex_ids = sm.vertex_ids;
    d->mesh_flags = sm.flags;
    d->stage = ST_HIER;
    return RPL_OK;
}

/* A hierarchy read from the stream (HIER's, a block's own, a transition's) against the
 * header's size announcement: its levels, their vertices and triangles (what the model
 * sizes the hierarchy by; its pyramids are checked as they are built). */
static int check_announced(rpl_decoder *d, const rpl_hierarchy *h, int64_t at, const char *what)
{
    rpl_sizes got;
    got.nlevels = h->nlevels;
    for (uint32_t k = 0; k < h->nlevels; k++) {
        memset(&got.level[k], 0, sizeof got.level[k]);
        got.level[k].nverts = h->levels[k].nverts;
        got.level[k].ntris = h->levels[k].ntris;
    }
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_sizes_check(&d->sizes, &got, d->sizes_at, &dg) < 0)
        return fail(d, RPL_ERR_FORMAT, at, "%s: %s", what, dg.message);
    return RPL_OK;
}

static int on_hier(rpl_decoder *d, const rpl_container_chunk *c)
{
    rpl_diag dg;
    rpl_diag_clear(&dg);
    int64_t at = (int64_t)c->offset + 8;
    int st = read_hierarchy(d, &d->h, c->payload, c->size, 0, &dg);
    if (st < 0)
        return fail_reader(d, st, at, &dg, "HIER");
    /* the announced sizes: the hierarchy's levels (its pyramids are checked as they are
     * built, rpl_codec_config.promise) */
    if (d->sizes.nlevels && (st = check_announced(d, &d->h, at, "HIER")) < 0)
        return st;
    promise_cap(d); /* HIER's form is known */
    /* the whole decode on this hierarchy (blocks with their own are checked at their BLCK) */
    rpl_mem_levels_of(&d->mem_h, &d->h);
    rpl_mem_levels_promise(&d->mem_h, &d->sizes);
    rpl_mem_stream ms = mem_stream(d);
    uint64_t need = rpl_mem_peak(&ms, &d->mem_h, NULL);
    if (mem_over(d, need))
        return fail_memory(d, at, "HIER", need);
    const uint32_t nv = d->mesh.nverts;
    d->tris = d->mesh.tris;
    const rpl_level *L0 = &d->h.levels[0];
    if (L0->ntris == d->mesh.ntris &&
        !memcmp(L0->tris, d->mesh.tris, sizeof(uint32_t) * 3 * (size_t)L0->ntris)) {
        /* no triangle dropped (hierarchy.h: level 0 keeps the input's order): one copy */
        rpl_free(&d->mem, d->mesh.tris);
        d->mesh.tris = NULL;
        d->tris = L0->tris;
    }
    d->n = d->h.nlevels - 1;
    (void)nv;
    /* the state machine: the geometry-free pyramid (the hierarchy validated as it is built,
     * before anything uses it), the work, the coefficient model */
    rpl_codec_config cfg;
    rpl_codec_config_from_block(&cfg, &d->cb);
    cfg.mem = &d->mem;
    /* windows go to the window stores (codec_state.h), and are read ahead (the next window
     * decoded while the last one's frames wait) when the header says how large a chunk can
     * be: the copies of a window chunk and of the next block's I-frame (abuf, bbuf) */
    cfg.lookahead = d->cb.window != 0;
    cfg.promise = d->sizes.nlevels ? &d->sizes : NULL;
    cfg.promise_at = d->sizes_at;
    rpl_diag_clear(&dg);
    if ((st = rpl_codec_init(&d->c, &cfg, &d->h, &dg)) < 0)
        return st == RPL_ERR_FORMAT ? fail_reader(d, st, at, &dg, "HIER")
                                    : fail(d, st, at, "HIER: %s", dg.message);
    d->nc = d->c.nc;
    const size_t cbs = d->cr.chunkbuf_size ? d->cr.chunkbuf_size : 1;
    if (mem_stream(d).lookahead && (!(d->abuf = rpl_alloc(&d->mem, cbs)) ||
                          !(d->bbuf = rpl_alloc(&d->mem, cbs))))
        return fail(d, RPL_ERR_NOMEM, at, "out of memory");
    /* a frame at a coarser level: level 1 is the largest (own and seamless hierarchies keep
     * HIER's level sizes) */
    if (d->h.nlevels > 1 &&
        !(d->lodf = rpl_alloc(&d->mem, sizeof(float) * 3 * (size_t)d->h.levels[1].nverts)))
        return fail(d, RPL_ERR_NOMEM, at, "out of memory");
    d->stage = ST_INDX;
    return RPL_OK;
}

static int on_indx(rpl_decoder *d, const rpl_container_chunk *c)
{
    int64_t at = (int64_t)c->offset + 8;
    const uint32_t nb = d->cb.blocks;
    if (c->size != rpl_indx_size(nb)) /* at the chunk's length field */
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset + 4, "INDX: %u bytes; %u blocks need %zu",
                    c->size, nb, rpl_indx_size(nb));
    if (rpl_load_le32(c->payload) != nb)
        return fail(d, RPL_ERR_FORMAT, at, "INDX: %u blocks; the header says %u",
                    rpl_load_le32(c->payload), nb);
    d->blocks = rpl_alloc(&d->mem, sizeof *d->blocks * nb);
    if (!d->blocks)
        return fail(d, RPL_ERR_NOMEM, at, "out of memory");
    uint64_t frame = 0, min_offset = c->offset + RPL_CHUNK_OVERHEAD + c->size;
    for (uint32_t b = 0; b < nb; b++) {
        const uint8_t *e = c->payload + 4 + RPL_INDX_ENTRY_SIZE * (size_t)b;
        rpl_block_entry *x = &d->blocks[b];
        x->first_frame = rpl_load_le32(e);
        x->frames = rpl_load_le32(e + 4);
        x->offset = rpl_load_le64(e + 8);
        x->kind = RPL_BLCK_STREAM; /* or RPL_BLCK_OWN: BLCK says */
        int64_t eat = at + 4 + RPL_INDX_ENTRY_SIZE * (int64_t)b;
        if (d->cb.version >= 2 && (x->frames & RPL_INDX_CONTINUES)) {
            x->frames &= ~RPL_INDX_CONTINUES;
            x->kind = RPL_BLCK_SEAMLESS;
            if (b == 0)
                return fail(d, RPL_ERR_FORMAT, eat + 4, "INDX: block 0 continues nothing");
        }
        if (x->first_frame != frame)
            return fail(d, RPL_ERR_FORMAT, eat, "INDX: block %u starts at frame %u; expected %llu",
                        b, x->first_frame, (unsigned long long)frame);
        if (x->frames == 0 || x->frames > d->hdr.frames - frame)
            return fail(d, RPL_ERR_FORMAT, eat + 4,
                        "INDX: block %u holds %u frames; 1 to %llu are left", b, x->frames,
                        (unsigned long long)(d->hdr.frames - frame));
        if (x->offset < min_offset || x->offset > (uint64_t)INT64_MAX)
            return fail(d, RPL_ERR_FORMAT, eat + 8, "INDX: block %u at byte %llu, before %llu",
                        b, (unsigned long long)x->offset, (unsigned long long)min_offset);
        frame += x->frames;
        min_offset = x->offset + 2 * RPL_CHUNK_OVERHEAD; /* its BLCK and one FRAM at least */
    }
    if (frame != d->hdr.frames) /* at the last block's frame count */
        return fail(d, RPL_ERR_FORMAT, at + 4 + RPL_INDX_ENTRY_SIZE * (int64_t)(nb - 1) + 4,
                    "INDX: the blocks hold %llu frames, the header says %u",
                    (unsigned long long)frame, d->hdr.frames);
    d->stage = ST_BLCK;
    return RPL_OK;
}

/* The hierarchy a block starts on, into *nh (empty for HIER's): a seamless block's
 * transition from the current hierarchy, or a random-access block's own (a HIER payload with
 * HIER's level sizes, so the coefficient layout is unchanged). Memory: the current block's
 * pyramids go first (a transition reads only the current hierarchy; an own hierarchy
 * replaces the current one), and each need is checked against max_memory before what it is
 * about is allocated. The new hierarchy's topology is checked when the block's pyramid is
 * built on it (rpl_codec_begin_block()), before anything uses it. */
static int block_hierarchy(rpl_decoder *d, unsigned kind, const uint8_t *pl, size_t size,
                           int64_t at, rpl_hierarchy *nh)
{
    memset(nh, 0, sizeof *nh);
    if (kind == RPL_BLCK_STREAM)
        return RPL_OK;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    char what[48];
    rpl_mem_stream ms = mem_stream(d);
    rpl_mem_levels got;
    int st;
    if (kind == RPL_BLCK_SEAMLESS) {
        snprintf(what, sizeof what, "BLCK %u: transition", d->block);
        rpl_codec_release(&d->c, 0);
        rpl_mem_levels from, to;
        rpl_mem_levels_of(&from, d->c.cur);
        rpl_mem_levels_tris_bound(&to, &d->mem_h, d->mem_h.ntris[0]);
        uint64_t need = rpl_mem_transition(&ms, &d->mem_h, d->c.cur == &d->h ? NULL : &from, &to);
        if (mem_over(d, need))
            return fail_memory(d, at, what, need);
        st = rpl_transition_decode(d->c.cur, pl, size, nh, &d->mem, &dg);
    } else {
        snprintf(what, sizeof what, "BLCK %u: hierarchy", d->block);
        rpl_codec_release(&d->c, 1); /* the old block's hierarchy goes too */
        st = read_hierarchy(d, nh, pl, size, 1, &dg);
        if (st >= 0 && nh->nlevels != d->h.nlevels) { /* the level check saw every size */
            rpl_hierarchy_free(nh);
            return fail(d, RPL_ERR_FORMAT, at, "%s: %u levels, HIER's %u", what, nh->nlevels,
                        d->h.nlevels);
        }
    }
    if (st < 0)
        return fail_reader(d, st, at, &dg, what);
    if (d->sizes.nlevels && (st = check_announced(d, nh, at, what)) < 0) {
        rpl_hierarchy_free(nh);
        return st;
    }
    rpl_mem_levels_of(&got, nh);
    rpl_mem_levels_promise(&got, &d->sizes);
    uint64_t need = rpl_mem_peak(&ms, &d->mem_h, &got);
    if (mem_over(d, need)) {
        rpl_hierarchy_free(nh);
        return fail_memory(d, at, what, need);
    }
    return RPL_OK;
}

/* The frames and blocks a decoder that is seeking need not decode: v3, after a seek made
 * before the first frame was decoded, everything between that frame (the reference) and the
 * block the seek goes to. Their chunks are still read (checksums, order). */
static int passing_over(const rpl_decoder *d)
{
    return d->seek_block > d->block && d->c.have_ref;
}

/* A frame passed over: counted, not decoded. */
static int pass_frame(rpl_decoder *d)
{
    d->frames_done++;
    if (++d->in_block == d->blocks[d->block].frames) {
        d->block++;
        d->stage = ST_BLCK;
    }
    if (d->skip)
        d->skip--;
    return RPL_OK;
}

static int on_blck(rpl_decoder *d, const rpl_container_chunk *c)
{
    int64_t at = (int64_t)c->offset + 8;
    const unsigned ver = d->cb.version;
    const size_t fixed = rpl_blck_size(d->h.nlevels, ver);
    if (ver == 1 ? c->size != fixed : c->size < fixed) /* at the chunk's length field */
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset + 4, "BLCK: %u bytes, %u levels need %s%zu",
                    c->size, d->h.nlevels, ver == 1 ? "" : "at least ", fixed);
    if (d->block >= d->cb.blocks)
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset, "BLCK: more than the %u blocks of the index",
                    d->cb.blocks);
    const rpl_block_entry *x = &d->blocks[d->block];
    /* block index, first frame, frame count: each the index's, each at its byte */
    const uint32_t want[3] = {d->block, x->first_frame, x->frames};
    static const char *const field[3] = {"block index", "first frame", "frame count"};
    for (int i = 0; i < 3; i++)
        if (rpl_load_le32(c->payload + 4 * i) != want[i])
            return fail(d, RPL_ERR_FORMAT, at + 4 * i, "BLCK: %s %u; the index says %u",
                        field[i], rpl_load_le32(c->payload + 4 * i), want[i]);
    if (c->offset != x->offset)
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset,
                    "BLCK: block %u starts at byte %llu; the index says %llu", d->block,
                    (unsigned long long)c->offset, (unsigned long long)x->offset);
    unsigned kind = RPL_BLCK_STREAM;
    if (ver >= 2) {
        kind = c->payload[12];
        if (kind >= RPL_BLCK_KINDS)
            return fail(d, RPL_ERR_FORMAT, at + 12, "BLCK: block kind %u (0-2)", kind);
        if (c->payload[13] >= (kind == RPL_BLCK_SEAMLESS ? RPL_WEIGHTS_SOURCES : 1))
            return fail(d, RPL_ERR_FORMAT, at + 13,
                        "BLCK: weights %u for a block of kind %u (0-1 for kind 2, else 0)",
                        c->payload[13], kind);
        for (int i = 14; i < 16; i++)
            if (c->payload[i])
                return fail(d, RPL_ERR_FORMAT, at + i, "BLCK: reserved byte %d is %u, not 0", i,
                            c->payload[i]);
        if ((kind == RPL_BLCK_SEAMLESS) != (x->kind == RPL_BLCK_SEAMLESS))
            return fail(d, RPL_ERR_FORMAT, at + 12, "BLCK: block %u of kind %u; the index says it %s",
                        d->block, kind, x->kind == RPL_BLCK_SEAMLESS ? "continues" : "does not continue");
        if (kind == RPL_BLCK_STREAM && c->size != fixed)
            return fail(d, RPL_ERR_FORMAT, at + (int64_t)fixed, "BLCK: %zu bytes after the steps of a block on the HIER hierarchy",
                        c->size - fixed);
    }
    /* The steps, each positive, finite and below RPL_STEP_LIMIT (the I-frame's too:
     * iframe_ratio times it), at its byte: coarse_step, then step[k]. */
    const size_t head = ver == 1 ? RPL_BLCK_HEAD_SIZE_V1 : RPL_BLCK_HEAD_SIZE;
    const uint8_t *s = c->payload + head;
    for (uint32_t k = 0; k <= d->n; k++) {
        double v = rpl_load_f64(s + 8 * (size_t)k);
        if (v > 0 && v < RPL_STEP_LIMIT && d->cb.iframe_ratio * v > 0)
            continue;
        const int64_t vat = at + (int64_t)(head + 8 * (size_t)k);
        if (k == 0)
            return fail(d, RPL_ERR_FORMAT, vat, "BLCK: coarse step %g is not positive, finite "
                        "and below " STEP_LIMIT_TEXT, v);
        return fail(d, RPL_ERR_FORMAT, vat, "BLCK: step %u %g is not positive, finite and "
                    "below " STEP_LIMIT_TEXT, k - 1, v);
    }
    const uint8_t *tail = c->payload + fixed;
    if (passing_over(d)) { /* a block before the one a seek goes to */
        d->blocks[d->block].kind = (uint8_t)kind;
        d->in_block = 0;
        d->stage = ST_FRAMES;
        return RPL_OK;
    }
    if (d->block == d->seek_block)
        d->seek_block = 0;
    double coarse = rpl_load_f64(s), steps[RPL_HIER_MAX_LEVELS], isteps[RPL_HIER_MAX_LEVELS];
    for (uint32_t k = 0; k < d->n; k++) {
        steps[k] = rpl_load_f64(s + 8 * (1 + (size_t)k));
        isteps[k] = d->cb.iframe_ratio * steps[k];
    }
    /* the block's and the I-frame's quantisers must be usable */
    const rpl_quantizer q = {.coarse_step = coarse, .step = steps,
                             .tangent_ratio = d->cb.tangent_ratio};
    const rpl_quantizer qi = {.coarse_step = d->cb.iframe_ratio * coarse, .step = isteps,
                              .tangent_ratio = d->cb.tangent_ratio};
    const rpl_pyramid shape = {.nlevels = d->h.nlevels}; /* all the check reads */
    if (rpl_quantizer_check(&shape, &q) < 0 || rpl_quantizer_check(&shape, &qi) < 0)
        return fail(d, RPL_ERR_FORMAT, at + (int64_t)head, "BLCK: the steps do not make a quantiser");
    rpl_hierarchy nh;
    int st = block_hierarchy(d, kind, tail, c->size - fixed, at + (int64_t)fixed, &nh);
    if (st < 0)
        return st;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    st = rpl_codec_begin_block(&d->c, kind, ver >= 2 ? c->payload[13] : 0, NULL,
                               kind == RPL_BLCK_STREAM ? NULL : &nh, coarse, steps,
                               d->block == 0, &dg);
    if (st < 0) { /* a hierarchy that fails validation, or memory */
        char what[48];
        snprintf(what, sizeof what, "BLCK %u%s", d->block,
                 kind == RPL_BLCK_OWN ? ": hierarchy" : kind == RPL_BLCK_SEAMLESS ? ": transition" : "");
        return fail_reader(d, st, at + (int64_t)fixed, &dg, what);
    }
    d->blocks[d->block].kind = (uint8_t)kind;
    d->in_block = 0;
    d->stage = ST_FRAMES;
    return RPL_OK;
}

static void frame_done(rpl_decoder *d, int iframe, uint32_t size, uint32_t lev);

/* The level a frame decoded now is handed out at: the level asked, at most the coarsest. */
static uint32_t out_level(const rpl_decoder *d)
{
    return d->level < d->h.nlevels ? d->level : d->h.nlevels - 1;
}

/* A frame whose coefficients are in the model's frame array (rpl_codec_frame() was called:
 * pyramid pf, quantiser qf): synthesised as far as it is handed out or the state needs it,
 * ended, counted; ready unless it is skipped after a seek. at: its chunk's payload offset
 * (for errors); size: that chunk's payload bytes (the symbol sink's). */
static int produce(rpl_decoder *d, const rpl_pyramid *pf, const rpl_quantizer *qf, int iframe,
                   int64_t at, uint32_t size)
{
    const uint32_t f = d->frames_done;
    /* What to synthesise: down to the frame's level when it is handed out, to level 0 when
     * the state needs the whole frame (an I-frame's geometry gives the block's weights; a
     * seamless block starts from the frame before it), nothing for a frame skipped after a
     * seek (the coefficients carry the temporal state). The synthesised doubles stay in
     * the work's arrays (no copy). */
    const rpl_block_entry *be = &d->blocks[d->block];
    const int last = d->in_block + 1 == be->frames;
    const int next_seamless =
        d->block + 1 < d->cb.blocks && d->blocks[d->block + 1].kind == RPL_BLCK_SEAMLESS;
    const int full = rpl_codec_needs_reconstruction(&d->c, iframe, last, next_seamless);
    const int deliver = d->skip == 0;
    const uint32_t lev = out_level(d);
    const int32_t *q = rpl_codec_frame_values(&d->c);
    if (full || (deliver && lev == 0))
        rpl_pyramid_synthesize_level(pf, &d->c.w, qf, q, 0);
    else if (deliver)
        rpl_pyramid_synthesize_level(pf, &d->c.w, qf, q, lev);
    if (deliver && lev > 0) {
        /* level lev's positions: the same doubles the full synthesis ends with for these
         * vertices (they are even below lev), so the same floats; taken before the end of
         * the frame (an I-frame's re-analysis reuses the work) */
        const rpl_level *L = &d->c.cur->levels[lev];
        const uint32_t bad_v = rpl_pyramid_level_float(pf, &d->c.w, lev, d->lodf);
        if (bad_v < L->nverts)
            return fail(d, RPL_ERR_FORMAT, at,
                        "frame %u: vertex %u decodes to a non-finite position", f,
                        L->vid[bad_v]);
    }
    rpl_diag dg;
    rpl_diag_clear(&dg);
    size_t bad = 0;
    int st = rpl_codec_end_frame(&d->c, full || (deliver && lev == 0) ? d->c.w.x[0] : NULL,
                                 &bad, &dg);
    if (st < 0)
        return fail(d, st, at, "frame %u: %s", f, dg.message);
    frame_done(d, iframe, size, deliver ? lev : 0);
    return RPL_OK;
}

/* The frame ended (in c.recf, or at level lev > 0 in lodf): counted, the block ended when it
 * was its last; it waits unless it is skipped after a seek. */
static void frame_done(rpl_decoder *d, int iframe, uint32_t size, uint32_t lev)
{
    const uint32_t f = d->frames_done;
    d->frame_level = lev;
    if (d->sink)
        d->sink(d->sink_user, f, iframe, size ? d->sink_resid : NULL, size ? 3 * d->nc : 0,
                size);
    d->decoded_any = 1;
    d->frames_done++;
    if (++d->in_block == d->blocks[d->block].frames) {
        d->block++;
        d->stage = ST_BLCK;
    }
    if (d->skip)
        d->skip--;
    else
        d->ready = 1;
}

/* The next frame of the committed windows (its values in the window buffer). */
static int produce_window_frame(rpl_decoder *d)
{
    const rpl_pyramid *pf;
    const rpl_quantizer *qf;
    (void)rpl_codec_frame(&d->c, &pf, &qf); /* the frame's values: its row of the window */
    return produce(d, pf, qf, 0, d->win_at[d->frames_done % WIN_AT_SLOTS], 0);
}

/* A window chunk of len frames (its payload, size bytes at stream offset at, the length
 * byte first) starts decoding into the codec's window buffer. */
static void window_begin(rpl_decoder *d, const uint8_t *payload, uint32_t size, uint32_t len,
                         int64_t at)
{
    const rpl_pyramid *pf;
    const rpl_quantizer *qf;
    /* its first frame and whether long modes can be coded in it, before it is queued: after
     * the frames queued, or the next block's second (the frames of this block before it
     * are not committed yet) */
    if (d->across) {
        d->afirst = d->blocks[d->block + 1].first_frame + 1;
        d->alok = rpl_win_long_ok_at(&d->c.m, 1, len);
    } else {
        d->afirst = d->frames_done + rpl_codec_window_left(&d->c);
        d->alok = rpl_codec_window_long_ok(&d->c, len);
    }
    rpl_codec_window(&d->c, len, &pf, &qf);
    rpl_rc_dec_init(&d->ard, payload + 1, size - 1); /* after the window's length */
    memset(&d->acur, 0, sizeof d->acur);
    d->alen = len;
    d->asize = size;
    d->aat = at;
    d->ahead = 2;
}

/* Decodes at most budget more coefficients of the window begun by window_begin(); once it
 * is complete, checks its end and commits it (it plays next). RPL_OK or the error. */
static int window_part(rpl_decoder *d, size_t budget)
{
    const uint32_t f = d->afirst, len = d->alen;
    size_t bad = 0;
    const int k = rpl_win_decode_part(&d->c.wm, &d->c.m, &d->ard, rpl_codec_window_store(&d->c),
                                      d->alok, &d->acur, budget, &bad);
    if (k == 0)
        return RPL_OK;
    d->ahead = 0;
    const int64_t at = d->aat + 1 + (int64_t)rpl_rc_dec_consumed(&d->ard);
    if (k < 0 && bad == RPL_WIN_BAD_BASIS)
        return fail(d, RPL_ERR_FORMAT, at,
                    "frames %u-%u: band 0's learned basis has more vectors than frames, an "
                    "entry beyond +-%d or a degenerate vector", f, f + len - 1,
                    1 << RPL_WIN_LEARN_BITS);
    if (k < 0)
        return fail(d, RPL_ERR_FORMAT, at,
                    "frames %u-%u: transform coefficient of coefficient %zu out of range", f,
                    f + len - 1, bad / 3);
    const int st = rpl_rc_dec_end(&d->ard);
    if (st < 0)
        return fail(d, st, at, "frames %u-%u: bad window data: %s", f, f + len - 1,
                    rpl_strerror(st));
    for (uint32_t t = 0; t < len; t++)
        d->win_at[(f + t) % WIN_AT_SLOTS] = d->aat + 1;
    rpl_codec_window_end(&d->c);
    return RPL_OK;
}

/* A window chunk read when no frame waits: its coefficients decoded at once; the frames
 * skipped after a seek are ended at once, the others one at a time as they are read
 * (rpl_decoder_read_frame()). */
static int on_window(rpl_decoder *d, const rpl_container_chunk *c, uint32_t len)
{
    d->windows_at_once++;
    window_begin(d, c->payload, c->size, len, (int64_t)c->offset + 8);
    int st = window_part(d, SIZE_MAX);
    if (st < 0)
        return st;
    while (rpl_codec_window_left(&d->c) && d->skip)
        if ((st = produce_window_frame(d)) < 0)
            return st;
    if (rpl_codec_window_left(&d->c)) {
        d->ready = 1;
        d->lazy = 1;
    }
    return RPL_OK;
}

/* A window chunk read ahead, while frames before it wait: its payload is copied (the
 * caller's buffer may change after the push), and read_frame() decodes it a slice per frame
 * handed out, once there is room for it in the window buffer (after the windows queued
 * there: at once, unless they and it make more than W frames). */
static int on_ahead(rpl_decoder *d, const rpl_container_chunk *c, uint32_t len)
{
    memcpy(d->abuf, c->payload, c->size); /* size <= the largest chunk: the reader checked */
    d->windows_ahead++;
    d->ahead = 1;
    d->alen = len;
    d->asize = c->size;
    d->aat = (int64_t)c->offset + 8;
    if (rpl_codec_window_fits(&d->c, len))
        window_begin(d, d->abuf, d->asize, len, d->aat);
    return RPL_OK;
}

/* 1 when the push should read the next chunk although a frame waits (a window's, or the
 * block's I-frame): no chunk is held or being decoded, and the block has frames after the
 * windows queued (so that chunk is a window), or every chunk of the block has been read
 * and the next block's first chunks can be read across its start (can_cross(); then xs
 * says which). The first window after an I-frame is decoded as that frame is handed out
 * (or, across, while the block before it plays): in a stream of one block, the frame after
 * the first is then as cheap as the others. */
static int can_cross(const rpl_decoder *d);

static int want_ahead(rpl_decoder *d)
{
    if (!d->ready || !d->abuf || d->ahead || d->later || d->skip || d->stage != ST_FRAMES)
        return 0;
    if (d->xs == XS_NONE && d->in_block + rpl_codec_window_left(&d->c) < d->blocks[d->block].frames)
        return 1;
    if (d->xs == XS_NONE && can_cross(d))
        d->xs = XS_BLCK;
    return d->xs != XS_NONE && d->xs != XS_HELD;
}

/* 1 when the next block's first chunks can be read while the current block's last frames
 * wait: every chunk of this block read and its windows decoded (queued or playing),
 * this block on HIER's hierarchy and the next a random-access block (a kind-0 BLCK, on the
 * same hierarchy, whose I-frame takes the first I-frame's weights: nothing the current
 * frames use changes before it starts), not passed over by a seek. A block of another kind
 * is held and not crossed (its hierarchy would replace the current one). */
static int can_cross(const rpl_decoder *d)
{
    const uint32_t nb = d->block + 1;
    return nb < d->cb.blocks && d->blocks[nb].kind != RPL_BLCK_SEAMLESS &&
           d->in_block + rpl_codec_window_left(&d->c) == d->blocks[d->block].frames &&
           d->c.cur == d->c.hs && d->c.version >= 3 && d->c.have_ref && d->seek_block == 0;
}

/* A chunk read across the block start (want_ahead()): the next block's BLCK, then its
 * I-frame, are copied and held; its first window is read ahead as a window of this block
 * is, into the window store after the current block's (rpl_codec_cross()). The errors
 * found are those the decoder would meet reading the chunks after the current block's
 * frames (deferred: the frames before them wait): a chunk out of order, a bad window
 * length; the held chunks' own are found when the block starts (start_held()). */
static int on_ahead(rpl_decoder *d, const rpl_container_chunk *c, uint32_t len);

static int on_cross(rpl_decoder *d, const rpl_container_chunk *c)
{
    const uint32_t nb = d->block + 1;
    if (c->id != (d->xs == XS_BLCK ? RPL_TAG_BLCK : RPL_TAG_FRAM)) {
        d->xs = XS_HELD;
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset, "chunk %s out of order", c->tag);
    }
    if (d->xs == XS_BLCK) {
        d->xb_at = c->offset;
        d->xb_size = c->size;
        if (d->cb.version >= 2 && c->size > 12 && c->size <= sizeof d->xblck &&
            c->payload[12] == RPL_BLCK_STREAM) {
            memcpy(d->xblck, c->payload, c->size);
            d->xb_held = 1;
            d->xs = XS_IFRAME;
        } else { /* <= the largest chunk: the reader checked */
            memcpy(d->bbuf, c->payload, c->size);
            d->xb_held = 2;
            d->xs = XS_HELD;
        }
        return RPL_OK;
    }
    if (d->xs == XS_IFRAME) {
        memcpy(d->bbuf, c->payload, c->size);
        d->xi_held = 1;
        d->xi_at = c->offset;
        d->xi_size = c->size;
        d->xs = d->blocks[nb].frames > 1 ? XS_WINDOW : XS_HELD;
        return RPL_OK;
    }
    /* the block's first window (chunk_frames()' checks, as it would make them then) */
    d->xs = XS_HELD;
    const uint32_t left = d->blocks[nb].frames - 1, len = c->size ? c->payload[0] : 0;
    if (len < 1 || len > d->cb.window || len > left)
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset + 8,
                    "frame %u: a window of %u frames (1..%u, at most the %u left in block %u)",
                    d->blocks[nb].first_frame + 1, len, (unsigned)d->cb.window, left, nb);
    rpl_codec_cross(&d->c);
    d->across = 1;
    d->windows_crossed++;
    return on_ahead(d, c, len);
}

static int on_blck(rpl_decoder *d, const rpl_container_chunk *c);
static int on_frame(rpl_decoder *d, const rpl_container_chunk *c);

/* No frame waits, so the current block is over: the chunks held across its end are
 * handled as if read now (the BLCK, then the I-frame, decoded: it waits), and reading goes
 * on from where it stopped. */
static int start_held(rpl_decoder *d)
{
    const int xb = d->xb_held, xi = d->xi_held;
    d->xs = XS_NONE;
    d->xb_held = d->xi_held = d->xi_tried = 0;
    d->across = 0; /* its window is this block's now */
    if (!xb)
        return RPL_OK;
    d->started = 1;
    const rpl_container_chunk b = {RPL_TAG_BLCK, "BLCK", 1, d->xb_at, d->xb_size,
                                   xb == 1 ? d->xblck : d->bbuf};
    int st = on_blck(d, &b);
    if (st < 0 || !xi)
        return st;
    if (rpl_codec_iframe_held(&d->c) == 2 && d->level == d->xi_level &&
        rpl_codec_held_iframe(&d->c) == RPL_OK) { /* decoded ahead: it begins the block */
        frame_done(d, 1, d->xi_size, out_level(d));
        d->iframes_ahead++;
        return RPL_OK;
    }
    rpl_codec_drop_iframe(&d->c); /* else it is decoded now */
    const rpl_container_chunk f = {RPL_TAG_FRAM, "FRAM", 1, d->xi_at, d->xi_size, d->bbuf};
    return on_frame(d, &f);
}

/* The work done on the window being decoded ahead, and its whole, in units that track
 * the decoder's time: a coefficient (its top, prediction and inverse transform over the
 * window) and a byte of payload (the values coded in it) count one each. By coefficients
 * alone the first slices, which hold the coarse bands and most of the bits, cost several
 * times the last ones. */
static uint64_t ahead_done(const rpl_decoder *d)
{
    return d->acur.coef + rpl_rc_dec_consumed(&d->ard);
}

static uint64_t ahead_total(const rpl_decoder *d)
{
    return d->nc + d->asize - 1; /* the coded bytes: after the length */
}

/* The next block's I-frame, held, decoded once the block before it has two frames left and
 * its first window is decoded (iframe_coefs_ahead(): rpl_codec_iframe_begin_ahead(), then
 * its coefficients in two parts, iframe_coefs_rest()), synthesised once those frames are out
 * too (iframe_synth_ahead()): its block's start then only re-analyses it. A BLCK whose steps
 * on_blck() would refuse, or an error in the I-frame, leaves it to the block's start, which
 * finds the error as it would without the lookahead. With `half`, the first part: the
 * coefficients until those decoded and the payload's bytes read reach half of the I-frame's
 * (the units of ahead_done(): a coarse band's coefficient holds tens of bytes, the finest
 * band's about one); else all of them. */
static void iframe_coefs_rest(rpl_decoder *d);

static void iframe_coefs_ahead(rpl_decoder *d, int half)
{
    d->xi_tried = 2; /* unless the coefficients are decoded below */
    if (d->xb_held != 1 || d->xb_size != rpl_blck_size(d->h.nlevels, d->cb.version))
        return;
    const uint8_t *s = d->xblck + RPL_BLCK_HEAD_SIZE;
    double steps[RPL_HIER_MAX_LEVELS];
    const double coarse = rpl_load_f64(s);
    for (uint32_t k = 0; k <= d->n; k++) {
        const double v = rpl_load_f64(s + 8 * (size_t)k);
        if (!(v > 0 && v < RPL_STEP_LIMIT && d->cb.iframe_ratio * v > 0))
            return;
        if (k)
            steps[k - 1] = v;
    }
    rpl_rc_dec_init(&d->xrd, d->bbuf, d->xi_size);
    if (rpl_codec_iframe_begin_ahead(&d->c, coarse, steps) < 0)
        return;
    d->xi_tried = 3;
    if (!half) {
        iframe_coefs_rest(d);
        return;
    }
    const size_t goal = (d->c.m.ncoef + d->xi_size) / 2;
    for (size_t done = 0; done < goal; done = d->c.xi_at + rpl_rc_dec_consumed(&d->xrd)) {
        const size_t step = goal - done < 64 ? goal - done : 64; /* entries: >= 1 unit each */
        if (rpl_codec_iframe_coefs_ahead(&d->c, &d->xrd, d->c.xi_at + step, d->sink_resid) < 0) {
            d->xi_tried = 2;
            return;
        }
        if (rpl_codec_iframe_held(&d->c) == 1) { /* all decoded (a short I-frame) */
            d->xi_tried = 1;
            return;
        }
    }
}

/* The rest of its coefficients (after iframe_coefs_ahead()'s first part). */
static void iframe_coefs_rest(rpl_decoder *d)
{
    d->xi_tried = 2;
    if (rpl_codec_iframe_coefs_ahead(&d->c, &d->xrd, SIZE_MAX, d->sink_resid) == RPL_OK &&
        rpl_codec_iframe_held(&d->c) == 1)
        d->xi_tried = 1;
}

/* Its synthesis, in two parts when it can be (rpl_codec_iframe_synth_coarse(): the coarse
 * levels, the rest in iframe_synth_ahead()); at a level of detail its positions there go to lodf (the last frame's are
 * out), and the block decodes it again when it starts at another level. */
static void iframe_synth_ahead(rpl_decoder *d)
{
    d->xi_tried = 2;
    const uint32_t lev = out_level(d);
    if (lev > 1 && rpl_codec_iframe_held(&d->c) == 3) {
        /* split, and the level went up since: its levels above 1 are gone from the work
         * (the frame between the parts was synthesised there) */
        rpl_codec_drop_iframe(&d->c);
        return;
    }
    if (rpl_codec_iframe_synth_ahead(&d->c) < 0)
        return;
    d->xi_level = d->level;
    if (lev > 0 && rpl_pyramid_level_float(&d->c.pd, &d->c.w, lev, d->lodf) <
                       d->c.cur->levels[lev].nverts)
        rpl_codec_drop_iframe(&d->c); /* not finite: the block's start says where */
}

/* After a frame was handed out: a slice of the window being decoded ahead (all of it when
 * no frame waits before it); then the next frame waits if one is committed. An error is
 * deferred to after the waiting frames. */
static void after_frame(rpl_decoder *d)
{
    if (d->ahead == 1 && rpl_codec_window_fits(&d->c, d->alen)) /* room now */
        window_begin(d, d->abuf, d->asize, d->alen, d->aat);
    if (d->ahead == 2) {
        /* the window's share per frame of its own (decoding as fast as frames play, so that
         * a short window leaves the frames before it to the long one after it), or more
         * when fewer frames than that wait before it; across a block start, the frames
         * before it but the block's last three, whose turns decode the next block's I-frame
         * (iframe_coefs_ahead()). None on a block start's turn, which re-analysed the
         * block's I-frame (about a frame and a half of work), while frames after it remain
         * to share the window. */
        uint32_t left = rpl_codec_window_left(&d->c);
        if (d->across)
            left = left > 3 ? left - 3 : 0;
        const int skip = d->started && left > 0;
        const uint64_t done = ahead_done(d), total = ahead_total(d);
        const uint64_t rest = total > done ? total - done : 0;
        const uint64_t own = (total + d->alen - 1) / d->alen, even = (rest + left) / (left + 1);
        const uint64_t goal = done + (own > even ? own : even);
        d->in_ahead = 1;
        /* in steps of one coefficient, until the goal: the last step passes it by at most
         * one coefficient's work (a coarse band's holds tens of bytes: a step of 64 passed
         * the goal by twice a frame's share, chicken-crossing's frame 307) */
        for (uint64_t at = ahead_done(d); !skip && d->ahead && (left == 0 || at < goal);
             at = ahead_done(d)) {
            const uint64_t step = (goal - at) / 128;
            if (window_part(d, left == 0 ? SIZE_MAX : step < 1 ? 1 : step > 64 ? 64 : step) < 0)
                break;
        }
        d->in_ahead = 0;
    }
    /* the next block's I-frame: the first half of its coefficients' work on the turn of
     * this block's third frame from the end, the rest and its synthesis' coarse levels on the
     * second's, the rest of it (the finest level, three quarters) on the last one's (those
     * left all then when the window came late): no turn carries more than about a frame's
     * work besides its own frame (the coefficients in one turn: 1.1 frames of
     * chicken-crossing's, docs/results.md "Block starts of shaped streams") */
    if (d->xi_held && !d->ahead && !d->later) {
        const uint32_t rest = rpl_codec_window_left(&d->c);
        if (rest <= 2 && d->xi_tried == 0)
            iframe_coefs_ahead(d, rest == 2);
        if (rest <= 1 && d->xi_tried == 3)
            iframe_coefs_rest(d);
        if (rest <= 1 && d->xi_tried == 1 && rpl_codec_iframe_held(&d->c) == 1 &&
            out_level(d) <= 1) /* (iframe_synth_ahead()) */
            (void)rpl_codec_iframe_synth_coarse(&d->c); /* RPL_OK: after the coefficients */
        if (rest == 0 && d->xi_tried == 1)
            iframe_synth_ahead(d);
    }
    d->started = 0;
    if (rpl_codec_window_left(&d->c))
        d->ready = d->lazy = 1;
}

/* The deferred error, now that no frame before it waits. */
static int raise_later(rpl_decoder *d)
{
    d->err = d->later;
    d->later = 0;
    return d->err;
}

/* The frames of chunk c, the block's next (its payload checked for the window's length when
 * the chunk is a window): 1 for a frame coded on its own, else the window's L. 0 and the
 * decoder failed on a bad length. */
static uint32_t chunk_frames(rpl_decoder *d, const rpl_container_chunk *c, int *window)
{
    const rpl_block_entry *be = &d->blocks[d->block];
    /* a window: every chunk of a windowed stream but a random-access block's I-frame (the
     * state's rpl_codec_windowed(), which a block passed over does not run) */
    *window = d->cb.window && !(d->in_block == 0 && be->kind != RPL_BLCK_SEAMLESS);
    if (!*window)
        return 1;
    const uint32_t left = be->frames - d->in_block - rpl_codec_window_left(&d->c),
                   len = c->size ? c->payload[0] : 0;
    if (len < 1 || len > d->cb.window || len > left) {
        fail(d, RPL_ERR_FORMAT, (int64_t)c->offset + 8,
             "frame %u: a window of %u frames (1..%u, at most the %u left in block %u)",
             d->frames_done + rpl_codec_window_left(&d->c), len, (unsigned)d->cb.window, left,
             d->block);
        return 0;
    }
    return len;
}

static int on_frame(rpl_decoder *d, const rpl_container_chunk *c)
{
    int window = 0;
    const uint32_t len = chunk_frames(d, c, &window);
    if (!len)
        return d->err;
    if (passing_over(d)) {
        for (uint32_t t = 0; t < len; t++)
            pass_frame(d);
        return RPL_OK;
    }
    if (window)
        return d->ready ? on_ahead(d, c, len) : on_window(d, c, len);
    int64_t at = (int64_t)c->offset + 8;
    const uint32_t f = d->frames_done;
    const rpl_pyramid *pf;
    const rpl_quantizer *qf;
    const int iframe = rpl_codec_frame(&d->c, &pf, &qf);
    rpl_rc_dec rd;
    rpl_rc_dec_init(&rd, c->payload, c->size);
    size_t bad = 0;
    /* the frame's coefficients stay in the model's frame array: no copy */
    if (rpl_coef_decode_frame(&d->c.m, &rd, iframe, NULL, &bad, d->sink_resid) < 0)
        return fail(d, RPL_ERR_FORMAT, at + (int64_t)rpl_rc_dec_consumed(&rd),
                    "frame %u: coefficient %zu out of range", f, bad / 3);
    int st = rpl_rc_dec_end(&rd);
    if (st < 0)
        return fail(d, st, at + (int64_t)rpl_rc_dec_consumed(&rd), "frame %u: bad coefficient data: %s", f,
                    rpl_strerror(st));
    return produce(d, pf, qf, iframe, at, c->size);
}

/* What waits for the frames before it to be out, once they are (no frame waits): the block
 * start held across (start_held()), the deferred error, the rest of the window decoded
 * ahead. RPL_OK or the error. */
static int catch_up(rpl_decoder *d)
{
    int st;
    if (d->xs && !d->ready && (st = start_held(d)) < 0)
        return st;
    if (d->later && !d->ready)
        return raise_later(d);
    if (d->ahead && !d->ready) /* the frames before it are out: the rest now */
        after_frame(d);
    return RPL_OK;
}

int rpl_decoder_push(rpl_decoder *d, rpl_in_buffer *in)
{
    if (!d || !in || in->pos > in->size || (!in->src && in->size))
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    const int st0 = catch_up(d);
    if (st0 < 0)
        return st0;
    /* after END, bytes in the window are pushed on: the reader refuses them. While a frame
     * waits, only the block's next window is read (want_ahead()), its errors deferred */
    while ((!d->ready || want_ahead(d)) && (d->stage != ST_ENDED || in->pos < in->size)) {
        rpl_container_input ci = {(const uint8_t *)in->src, in->size, in->pos};
        rpl_container_event ev;
        int k = rpl_container_push(&d->cr, &ci, &ev);
        in->pos = ci.pos;
        d->in_ahead = d->ready; /* until the end of this event */
        if (k < 0) {
            k = fail(d, k, rpl_container_error_offset(&d->cr), "%s",
                     reader_text(rpl_container_error_message(&d->cr)));
            d->in_ahead = 0;
            return d->ready ? RPL_OK : k;
        }
        if (k == 0) {
            d->in_ahead = 0;
            return d->ready ? RPL_OK : RPL_NEED_INPUT;
        }
        int st = RPL_OK;
        if (ev.kind == RPL_CONTAINER_EV_HEADER) {
            st = on_header(d, ev.header);
        } else if (ev.kind == RPL_CONTAINER_EV_END) {
            if (d->xs)
                st = fail(d, RPL_ERR_FORMAT, (int64_t)ev.chunk.offset,
                          "END after %u of %u frames", d->frames_done +
                          rpl_codec_window_left(&d->c) + (uint32_t)d->xi_held, d->hdr.frames);
            else if (d->stage != ST_BLCK || d->frames_done != d->hdr.frames)
                st = fail(d, RPL_ERR_FORMAT, (int64_t)ev.chunk.offset,
                          "END after %u of %u frames",
                          d->frames_done + rpl_codec_window_left(&d->c), d->hdr.frames);
            else
                d->stage = ST_ENDED;
        } else if (ev.kind == RPL_CONTAINER_EV_CHUNK) {
            const rpl_container_chunk *c = &ev.chunk;
            uint32_t id = c->id;
            if (!c->known || id == RPL_TAG_META)
                continue; /* optional */
            if (d->xs) {
                st = on_cross(d, c);
                d->in_ahead = 0;
                if (st < 0)
                    return RPL_OK; /* deferred: a frame waits */
                continue;
            }
            uint32_t want = d->stage == ST_MESH   ? RPL_TAG_MESH
                            : d->stage == ST_HIER ? RPL_TAG_HIER
                            : d->stage == ST_INDX ? RPL_TAG_INDX
                            : d->stage == ST_BLCK ? RPL_TAG_BLCK
                                                  : RPL_TAG_FRAM;
            if (id != want && d->stage == ST_BLCK && d->frames_done == d->hdr.frames)
                st = fail(d, RPL_ERR_FORMAT, (int64_t)c->offset,
                          "chunk %s after the last frame (END expected)", c->tag);
            else if (id != want)
                st = fail(d, RPL_ERR_FORMAT, (int64_t)c->offset, "chunk %s out of order", c->tag);
            else if (id == RPL_TAG_MESH)
                st = on_mesh(d, c);
            else if (id == RPL_TAG_HIER)
                st = on_hier(d, c);
            else if (id == RPL_TAG_INDX)
                st = on_indx(d, c);
            else if (id == RPL_TAG_BLCK)
                st = on_blck(d, c);
            else
                st = on_frame(d, c);
        }
        d->in_ahead = 0;
        if (st < 0)
            return d->ready ? RPL_OK : st;
    }
    d->in_ahead = 0;
    return RPL_OK;
}

void rpl_decoder_window_counts(const rpl_decoder *d, uint32_t *ahead, uint32_t *at_once)
{
    *ahead = d->windows_ahead;
    *at_once = d->windows_at_once;
}

uint32_t rpl_decoder_windows_prepared(const rpl_decoder *d)
{
    return d->windows_prepared;
}

uint32_t rpl_decoder_windows_crossed(const rpl_decoder *d, uint32_t *iframes)
{
    if (iframes)
        *iframes = d->iframes_ahead;
    return d->windows_crossed;
}

int rpl_decoder_frame_hierarchy(const rpl_decoder *d, const rpl_hierarchy **h,
                                uint32_t *first_frame)
{
    if (!d || !h)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    if (d->frames_done == 0 || !d->c.cur || !d->blocks)
        return RPL_ERR_INVALID_ARG;
    /* push stops at each decoded frame (ready), so no BLCK chunk has been read since the
     * last one: cur is still its block's. d->block moved on if that frame ended its block. */
    const uint32_t f = d->frames_done - 1;
    uint32_t b = d->block < d->cb.blocks ? d->block : d->cb.blocks - 1;
    while (b > 0 && d->blocks[b].first_frame > f)
        b--;
    *h = d->c.cur;
    if (first_frame)
        *first_frame = d->blocks[b].first_frame;
    return RPL_OK;
}

/* What the calls that need the stream's head (MESH, HIER and INDX read) return before it:
 * the sticky error, else RPL_NEED_INPUT until the head is in; RPL_OK after. */
static int head_status(const rpl_decoder *d)
{
    if (d->err)
        return d->err;
    return d->stage < ST_BLCK ? RPL_NEED_INPUT : RPL_OK;
}

int rpl_decoder_get_info(const rpl_decoder *d, rpl_decoder_info *info)
{
    if (!d || !info)
        return RPL_ERR_INVALID_ARG;
    const int hs = head_status(d);
    if (hs != RPL_OK)
        return hs;
    memset(info, 0, sizeof *info);
    info->vertices = d->mesh.nverts;
    info->triangles = d->mesh.ntris;
    info->frames = d->hdr.frames;
    info->rate_num = d->hdr.rate_num;
    info->rate_den = d->hdr.rate_den;
    info->frame_rate = d->hdr.rate_den ? (double)d->hdr.rate_num / d->hdr.rate_den : 0.0;
    info->levels = d->h.nlevels;
    info->rel_step = d->cb.rel_step;
    info->tris = d->tris;
    info->blocks = d->cb.blocks;
    info->keyframe_interval = d->cb.keyframe_interval;
    info->nuvs = d->mesh.tri_uvs ? d->mesh.nuvs : 0;
    info->uvs = d->mesh.tri_uvs ? d->mesh.uvs : NULL;
    info->tri_uvs = d->mesh.tri_uvs;
    info->uv_decimals = d->mesh.uv_decimals;
    info->renumbered = (d->mesh_flags & RPL_MESH_FLAG_RENUMBERED) != 0;
    info->triangles_reordered = d->mesh_flags && !(d->mesh_flags & RPL_MESH_FLAG_ORDER);
    info->vertex_ids = d->vertex_ids;
    info->faces = d->mesh.npolys;
    info->fanned = d->mesh.nfanned;
    info->poly_start = d->mesh.poly_start;
    return RPL_OK;
}

/* 1 when `count` records of 3 floats at `stride` bytes fit in `cap` bytes. */
static int layout_ok(const float *p, size_t stride, size_t cap, uint32_t count)
{
    return p && stride >= 3 * sizeof(float) && stride % sizeof(float) == 0 &&
           cap >= 3 * sizeof(float) && (cap - 3 * sizeof(float)) / stride >= (size_t)count - 1;
}

int rpl_decoder_read_frame(rpl_decoder *d, rpl_frame_out *o)
{
    if (!d || !o)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    int st0;
    if (d->xs && !d->ready && (st0 = start_held(d)) < 0)
        return st0;
    if (!d->ready && d->later)
        return raise_later(d);
    if (!d->ready)
        return d->stage == ST_ENDED ? RPL_END : RPL_NEED_INPUT;
    if (d->lazy) { /* the next frame of the window: synthesised now */
        d->lazy = 0;
        d->ready = 0;
        int st = produce_window_frame(d);
        if (st < 0)
            return st;
    }
    const uint32_t lev = d->frame_level;
    const rpl_level *L = &d->c.cur->levels[lev];
    const uint32_t nv = lev ? L->nverts : d->mesh.nverts;
    const float *pos = lev ? d->lodf : d->c.recf;
    if (!layout_ok(o->xyz, o->xyz_stride, o->xyz_capacity, nv) ||
        (o->normals && !layout_ok(o->normals, o->normal_stride, o->normal_capacity, nv)))
        return RPL_ERR_INVALID_ARG;
    const size_t step = o->xyz_stride / sizeof(float);
    if (step == 3)
        memcpy(o->xyz, pos, sizeof(float) * 3 * (size_t)nv);
    else
        for (uint32_t v = 0; v < nv; v++)
            memcpy(o->xyz + step * v, pos + 3 * (size_t)v, 3 * sizeof(float));
    if (o->normals) {
        /* the work's level-0 array (4 doubles per vertex: the codec's pyramids are
         * wavelet_only) is free until the next frame: the normals' scratch */
        rpl_vertex_normals_unit(lev ? L->tris : d->tris, lev ? L->ntris : d->mesh.ntris, nv, pos,
                                d->c.w.x[0], o->normals, o->normal_stride / sizeof(float));
    }
    o->frame = d->frames_done - 1;
    o->level = lev;
    o->vertices = nv;
    d->ready = 0;
    d->delivered++;
    after_frame(d); /* a slice of the next window; the window's next frame waits */
    return RPL_OK;
}

int rpl_decoder_decode_frame(rpl_decoder *d, float *dst, size_t stride_bytes,
                             size_t capacity_bytes)
{
    rpl_frame_out o = {.xyz = dst, .xyz_stride = stride_bytes, .xyz_capacity = capacity_bytes};
    return rpl_decoder_read_frame(d, &o);
}

/* 1 when the frame after the waiting one needs a window chunk not read yet: a windowed
 * stream whose block has frames after the windows queued, none queued after the waiting
 * frame and none read ahead. (A format-1.0 stream reads no window ahead: its next window is
 * decoded when the chunk is pushed after the waiting frame is out.) */
static int next_window_unread(const rpl_decoder *d)
{
    const uint32_t queued = rpl_codec_window_left(&d->c) - (d->lazy ? 1u : 0u);
    return d->cb.window && d->abuf && !d->ahead && !d->later && d->stage == ST_FRAMES &&
           queued == 0 &&
           d->in_block + rpl_codec_window_left(&d->c) < d->blocks[d->block].frames;
}

int rpl_decoder_prepare(rpl_decoder *d)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    /* as a push would before it reads: a block start held across begins (its I-frame
     * waits), a deferred error is raised */
    const int st = catch_up(d);
    if (st < 0)
        return st;
    if (!d->ready)
        return d->stage == ST_ENDED ? RPL_OK : RPL_NEED_INPUT;
    /* the window read ahead, decoded whole now rather than a slice per frame handed out
     * (the same calls in the same order as after_frame() makes them, earlier: the frames
     * decode the same); an error in it stays deferred to after the frames that wait */
    if (d->ahead == 1 && rpl_codec_window_fits(&d->c, d->alen))
        window_begin(d, d->abuf, d->asize, d->alen, d->aat);
    if (d->ahead == 2) {
        d->in_ahead = 1;
        (void)window_part(d, SIZE_MAX); /* complete: ahead is 0 after it */
        d->in_ahead = 0;
        d->windows_prepared++;
    }
    return next_window_unread(d) ? RPL_NEED_INPUT : RPL_OK;
}

int rpl_decoder_seek(rpl_decoder *d, uint32_t frame, uint64_t *offset)
{
    if (!d || !offset)
        return RPL_ERR_INVALID_ARG;
    const int hs = head_status(d);
    if (hs != RPL_OK)
        return hs;
    if (frame >= d->hdr.frames)
        return RPL_ERR_RANGE;
    uint32_t lo = 0, hi = d->cb.blocks - 1; /* the last block whose first frame <= frame */
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo + 1) / 2;
        if (d->blocks[mid].first_frame <= frame)
            lo = mid;
        else
            hi = mid - 1;
    }
    while (lo > 0 && d->blocks[lo].kind == RPL_BLCK_SEAMLESS) /* back to a seek point */
        lo--;
    d->seek_block = 0;
    if (d->cb.version >= 3 && !d->c.have_ref && lo > 0) {
        /* v3: the blocks take their weights from the first frame, not decoded yet: start at
         * the first block, decode that frame, pass over the chunks up to block lo */
        d->seek_block = lo;
        lo = 0;
    }
    const rpl_block_entry *x = &d->blocks[lo];
    if (rpl_container_reader_seek(&d->cr, x->offset) < 0)
        return RPL_ERR_INVALID_ARG;
    d->block = lo;
    d->in_block = 0;
    d->frames_done = x->first_frame;
    d->skip = frame - x->first_frame;
    d->ready = 0;
    d->lazy = 0;
    d->ahead = 0;
    d->later = 0;
    d->xs = XS_NONE;
    d->xb_held = d->xi_held = d->xi_tried = d->started = 0;
    d->across = 0;
    rpl_codec_forget_previous(&d->c);
    d->stage = ST_BLCK;
    *offset = x->offset;
    return RPL_OK;
}

int rpl_decoder_get_level(const rpl_decoder *d, uint32_t level, rpl_level_info *li)
{
    if (!d || !li)
        return RPL_ERR_INVALID_ARG;
    const int hs = head_status(d);
    if (hs != RPL_OK)
        return hs;
    if (level >= d->h.nlevels)
        return RPL_ERR_RANGE;
    const rpl_level *L = &d->c.cur->levels[level];
    memset(li, 0, sizeof *li);
    li->level = level;
    li->vertices = L->nverts;
    li->vids = level ? L->vid : NULL;
    li->triangles = level ? L->ntris : d->mesh.ntris;
    li->tris = level ? L->tris : d->tris;
    li->generation = d->c.generation;
    return RPL_OK;
}

int rpl_decoder_set_level(rpl_decoder *d, uint32_t level)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    d->level = level;
    return RPL_OK;
}

int rpl_decoder_state_hash(const rpl_decoder *d, uint64_t *coef_hash, uint64_t *frame_hash)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    if (!d->decoded_any)
        return RPL_NEED_INPUT;
    uint64_t ch, fh;
    rpl_codec_state_hash(&d->c, &ch, &fh);
    if (coef_hash)
        *coef_hash = ch;
    if (frame_hash)
        *frame_hash = fh;
    return RPL_OK;
}

int rpl_decoder_finish(rpl_decoder *d)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    int st0;
    if (d->xs && !d->ready && (st0 = start_held(d)) < 0)
        return st0;
    if (d->later && !d->ready)
        return raise_later(d);
    if (d->stage == ST_ENDED)
        return RPL_OK;
    int st = rpl_container_finish(&d->cr);
    if (st == 0)
        st = RPL_ERR_TRUNCATED;
    return fail(d, st, (int64_t)d->cr.pos, "the stream ends before its END chunk (%u of %u frames)",
                d->frames_done, d->hdr.frames);
}

int64_t rpl_decoder_error_offset(const rpl_decoder *d)
{
    return d && d->err ? d->err_offset : -1;
}

const char *rpl_decoder_error_message(const rpl_decoder *d)
{
    return d && d->err ? d->err_msg : "";
}

int rpl_decoder_set_symbol_sink(rpl_decoder *d, rpl_symbol_sink fn, void *user)
{
    if (!d || d->stage < ST_INDX || d->sink_resid)
        return RPL_ERR_INVALID_ARG;
    const size_t n = sizeof(int32_t) * 3 * (d->nc ? d->nc : 1);
    if (d->promised && d->mem.cap == d->promised) /* a measurement's, beyond the stream's */
        d->mem.cap = d->promised += RPL_MEM_ALLOC(n);
    d->sink_resid = rpl_alloc(&d->mem, n);
    if (!d->sink_resid)
        return RPL_ERR_NOMEM;
    d->sink = fn;
    d->sink_user = user;
    return RPL_OK;
}

/* What the estimate knows from a stream's header and coder block (h, cb: checked). */
static rpl_mem_stream estimate_stream(const rpl_decoder_params *p, const rpl_stream_header *h,
                                      const rpl_coder_block *cb)
{
    rpl_mem_stream ms = {h->vertices, h->triangles, cb->blocks, cb->long_lag, h->header_size,
                         h->largest_chunk < p->max_chunk_size ? h->largest_chunk
                                                              : p->max_chunk_size,
                         0, RPL_MEM_HIER_ANY, cb->window,
                         cb->window && h->largest_chunk != RPL_LARGEST_CHUNK_UNKNOWN,
                         RPL_MEM_MESH_ANY, cb->version, cb->shape_alpha4 ? cb->shape_levels : 0};
    return ms;
}

/* The estimate for ms: the announced hierarchy (z, format 1.2: every pyramid the decoder
 * builds is checked against it) or, without one, the hierarchy class's sizes (memory.h:
 * levels that halve); blocks with their own hierarchies or transitions included. */
static uint64_t estimate_of(const rpl_mem_stream *ms, const rpl_sizes *z)
{
    rpl_mem_levels l;
    if (z->nlevels)
        rpl_mem_levels_announced(&l, z);
    else
        rpl_mem_levels_halving(&l, ms->vertices, ms->triangles);
    return rpl_mem_peak(ms, &l, &l);
}

/* What the chunks after the header in head[0..size) (as many as there are: they are not
 * verified, the decoder does that) tell the estimate: MESH's texture coordinates (its
 * payload's head), the form of HIER's payload (its first bytes; the zstd frame's header).
 * Stops at HIER, at a chunk that cannot come before it, or where the bytes end. */
static void estimate_head_chunks(rpl_mem_stream *ms, const uint8_t *p, size_t n,
                                 const rpl_decoder_params *dp)
{
    size_t at = 0;
    while (n - at >= 8) {
        const uint8_t *tag = p + at;
        const uint32_t len = rpl_load_le32(p + at + 4);
        const uint8_t *pl = p + at + 8;
        const size_t have = n - at - 8 < len ? n - at - 8 : len;
        if (!memcmp(tag, "MESH", 4)) {
            rpl_mesh_head hd;
            if (rpl_mesh_head_parse(&hd, pl, have, NULL) == RPL_OK &&
                hd.nuvs <= 3 * (uint64_t)dp->max_triangles) {
                ms->uvs = hd.nuvs;
                ms->mesh_form = hd.flags & RPL_MESH_FLAG_CODED ? RPL_MEM_MESH_CODED
                                                               : RPL_MEM_MESH_ZSTD;
            }
        } else if (!memcmp(tag, "HIER", 4)) {
            ms->hier_form = rpl_mem_hier_form(pl, have);
            return;
        } else if (tag[0] >= 'A' && tag[0] <= 'Z') {
            return; /* a required chunk after HIER (INDX, BLCK, END) or damage */
        }
        if (have < len)
            return;
        at += 12 + (size_t)len;
        if (at > n)
            return;
    }
}

uint64_t rpl_decoder_memory_estimate(const rpl_decoder_params *p, const void *head, size_t size)
{
    rpl_decoder_params dp;
    if (!p) {
        rpl_decoder_default_params(&dp);
        p = &dp;
    }
    if (rpl_decoder_params_check(p, NULL) < 0)
        return 0;
    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.counts.max_vertices = p->max_vertices;
    lim.counts.max_triangles = p->max_triangles;
    lim.counts.max_frames = p->max_frames;
    lim.max_chunk_size = p->max_chunk_size;
    rpl_stream_header h;
    if (rpl_container_parse_header(head, size, &lim, &h, NULL) != RPL_OK)
        return 0;
    /* the coder block's counts that size the decoder (on_header() checks them all) */
    const uint8_t *c = h.coder_params;
    rpl_coder_block cb;
    if (h.coder_params_size < 1 || c[0] < RPL_CODER_VERSION_MIN || c[0] > RPL_CODER_VERSION ||
        h.coder_params_size != rpl_coder_block_size(c[0]))
        return 0;
    rpl_coder_block_read(&cb, c);
    if (!h.vertices || !h.triangles || cb.blocks < 1 || cb.blocks > h.frames ||
        cb.long_lag == 1 || cb.long_lag > RPL_COEF_MAX_LAG)
        return 0;
    rpl_sizes z;
    uint32_t bad;
    memset(&z, 0, sizeof z);
    if (h.sizes && rpl_sizes_read(&z, h.sizes, h.sizes_size, h.vertices, h.triangles, &bad) < 0)
        return 0; /* the decoder refuses the header */
    rpl_mem_stream ms = estimate_stream(p, &h, &cb);
    estimate_head_chunks(&ms, (const uint8_t *)head + h.header_size, size - h.header_size, p);
    return estimate_of(&ms, &z);
}

/* rpl_decoder_memory_estimate() of the stream from what the decoder has read of it. */
static uint64_t stream_estimate(const rpl_decoder *d)
{
    rpl_mem_stream ms = estimate_stream(&d->params, &d->hdr, &d->cb);
    ms.uvs = d->mem_uvs;
    ms.mesh_form = d->mem_mesh;
    ms.hier_form = d->mem_hier0;
    return estimate_of(&ms, &d->sizes);
}

int rpl_decoder_get_memory(const rpl_decoder *d, rpl_decoder_memory *m)
{
    if (!d || !m)
        return RPL_ERR_INVALID_ARG;
    memset(m, 0, sizeof *m);
    m->live = d->mem.live;
    m->peak = d->mem.peak;
    m->bound = d->mem_need;
    m->allocations = d->mem.count;
    if (d->stage > ST_HEADER) /* the header and its coder block have been checked */
        m->estimate = stream_estimate(d);
    return RPL_OK;
}
