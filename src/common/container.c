/* The .rpl container reader (container.h, docs/bitstream.md "Container").
 *
 * Split invariance: every check looks only at bytes of the unit it belongs to (header prefix,
 * header, chunk head, payload + CRC), and runs at the moment a fixed number of that unit's
 * bytes is available: magic bytes one by one, the version at byte 9, header_size at byte 12,
 * the rest of the header when it is complete; a tag after its 4th byte, the length after the
 * 8th, the CRC when the payload's CRC is complete. Fixed-size units are taken byte by byte,
 * so the only split-dependent choice is where a payload is kept (caller's buffer or ours),
 * which changes a pointer, not an event, an offset or a message. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/bytes.h"
#include "common/container.h"
#include "common/crc32c.h"
#include "common/diag.h"
#include "common/sizes.h"

enum {
    ST_HDR_FIXED, /* magic, versions, header_size: byte by byte into fixed[] */
    ST_HDR_REST,  /* the rest of the header */
    ST_HEAD,      /* a chunk's tag + length: byte by byte into head[] */
    ST_PAYLOAD,   /* a chunk's payload, gathered into chunkbuf */
    ST_CRC,       /* a chunk's CRC, gathered byte by byte into crcb[] */
    ST_DONE,      /* END was read: any further byte is trailing garbage */
};

static const uint8_t rpl_magic[RPL_MAGIC_SIZE] = {0x89, 'R', 'P', 'L', '\r', '\n', 0x1a, '\n'};

static uint16_t rd16(const uint8_t *p)
{
    return (uint16_t)(p[0] | p[1] << 8);
}

void rpl_container_limits_default(rpl_container_limits *l)
{
    if (!l)
        return;
    rpl_limits_default(&l->counts);
    l->max_chunk_size = RPL_CONTAINER_DEFAULT_MAX_CHUNK;
    l->max_header_size = RPL_CONTAINER_DEFAULT_MAX_HEADER;
}

int rpl_container_tag_valid(const uint8_t tag[4])
{
    for (int i = 0; i < 4; i++) {
        uint8_t c = tag[i];
        int letter = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
        int other = (c >= '0' && c <= '9') || c == ' ';
        if (!letter && (i == 0 || !other))
            return 0;
    }
    return 1;
}

int rpl_container_tag_known(uint32_t id)
{
    switch (id) {
    case RPL_TAG_MESH:
    case RPL_TAG_HIER:
    case RPL_TAG_BLCK:
    case RPL_TAG_FRAM:
    case RPL_TAG_INDX:
    case RPL_TAG_META:
    case RPL_TAG_END:
        return 1;
    default:
        return 0;
    }
}

/* Records the sticky error: code, offset, message "byte N: ..." or "truncated: ...". */
static int fail(rpl_container_reader *r, int code, uint64_t at, const char *fmt, ...)
    RPL_PRINTF(4, 5);

static int fail(rpl_container_reader *r, int code, uint64_t at, const char *fmt, ...)
{
    r->status = code;
    r->err_offset = (int64_t)at;
    rpl_diag_clear(&r->diag);
    r->diag.code = code;
    r->diag.byte = (int64_t)at;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->diag.message, sizeof r->diag.message, fmt, ap);
    va_end(ap);
    return code;
}

static int limits_ok(const rpl_container_limits *l)
{
    return l->max_header_size >= RPL_HEADER_MIN_SIZE && l->max_header_size <= UINT16_MAX;
}

/* The buffers of the current stream. */
static void free_buffers(rpl_container_reader *r)
{
    rpl_free(r->mem, r->hdrbuf);
    rpl_free(r->mem, r->chunkbuf);
    r->hdrbuf = r->chunkbuf = NULL;
    r->chunkbuf_size = 0;
    r->chunkbuf_ready = 0;
}

void rpl_container_reader_reset(rpl_container_reader *r)
{
    if (!r)
        return;
    free_buffers(r);
    r->state = ST_HDR_FIXED;
    r->status = 0;
    r->pos = 0;
    r->have = 0;
    r->header_size = 0;
    r->crc = 0;
    memset(&r->cur, 0, sizeof r->cur);
    memset(&r->header, 0, sizeof r->header);
    r->err_offset = -1;
    rpl_diag_clear(&r->diag);
}

/* Sets r up without buffers (one-shot parsing: every unit is contiguous in the one input). */
static void reader_setup(rpl_container_reader *r, const rpl_container_limits *lim)
{
    memset(r, 0, sizeof *r);
    if (lim)
        r->lim = *lim;
    else
        rpl_container_limits_default(&r->lim);
    rpl_container_reader_reset(r);
}

int rpl_container_reader_init(rpl_container_reader *r, rpl_mem *mem,
                              const rpl_container_limits *lim)
{
    if (!r)
        return RPL_ERR_INVALID_ARG;
    reader_setup(r, lim);
    r->mem = mem;
    r->buffered = 1;
    return limits_ok(&r->lim) ? RPL_OK : RPL_ERR_INVALID_ARG;
}

void rpl_container_reader_free(rpl_container_reader *r)
{
    if (r)
        free_buffers(r);
}

int64_t rpl_container_error_offset(const rpl_container_reader *r)
{
    return r && r->status < 0 ? r->err_offset : -1;
}

const char *rpl_container_error_message(const rpl_container_reader *r)
{
    return r && r->status < 0 ? r->diag.message : "";
}

/* Checks a complete header h[0..header_size) (fixed fields already checked) and fills
 * r->header. Order: CRC first (damage is reported as damage), then layout, then support,
 * then limits and values. */
static int parse_header(rpl_container_reader *r, const uint8_t *h)
{
    uint32_t hs = r->header_size;
    if (rpl_crc32c(0, h, hs - 4) != rpl_load_le32(h + hs - 4))
        return fail(r, RPL_ERR_FORMAT, hs - 4, "byte %u: header checksum mismatch", hs - 4);
    rpl_stream_header *o = &r->header;
    o->format_major = h[8];
    o->format_minor = h[9];
    o->header_size = (uint16_t)hs;
    o->coder_params_size = rd16(h + 72);
    /* After the coder block: nothing in 1.0, largest_chunk in 1.1; later minors may append
     * more before the CRC, which this reader skips. The coder block and the fields this
     * reader knows must fit (else the coder size is wrong); up to 1.2 exactly (else
     * header_size is). */
    const uint32_t ext = o->format_minor >= 1 ? RPL_HEADER_EXT_1_1 : 0;
    uint32_t need = RPL_HEADER_MIN_SIZE + (uint32_t)o->coder_params_size + ext;
    if (need > hs)
        return fail(r, RPL_ERR_FORMAT, 72,
                    "byte 72: coder-parameter block of %u bytes does not fit in the %u-byte "
                    "header%s",
                    o->coder_params_size, hs, ext ? " with the fields of format 1.1" : "");
    /* 1.2: the size announcement, whose first u32 gives its levels and so its size */
    o->sizes = NULL;
    o->sizes_size = 0;
    if (o->format_minor >= 2) {
        const uint32_t at = RPL_HEADER_SIZES_AT(o->coder_params_size);
        const uint32_t L = need + 4 <= hs ? rpl_load_le32(h + at) : 0;
        if (L < 1 || L > RPL_HIER_MAX_LEVELS || need + RPL_SIZES_BYTES(L) > hs)
            return fail(r, RPL_ERR_FORMAT, need + 4 <= hs ? at : 10,
                        "byte %u: a size announcement of %u levels (1 to %u) does not fit in "
                        "the %u-byte header", need + 4 <= hs ? at : 10, L, RPL_HIER_MAX_LEVELS,
                        hs);
        o->sizes = h + at;
        o->sizes_size = RPL_SIZES_BYTES(L);
        need += o->sizes_size;
    }
    if (o->format_minor <= 2 && need != hs)
        return fail(r, RPL_ERR_FORMAT, 10,
                    "byte 10: header_size %u is too large for format %u.%u (%u expected)", hs,
                    o->format_major, o->format_minor, need);
    o->required_features = rpl_load_le32(h + 12);
    o->optional_features = rpl_load_le32(h + 16);
    uint32_t unknown = o->required_features & ~RPL_REQUIRED_FEATURES_KNOWN;
    if (unknown)
        return fail(r, RPL_ERR_UNSUPPORTED, 12,
                    "byte 12: unknown required feature bits 0x%08x", unknown);
    o->vertices = rpl_load_le32(h + 20);
    o->triangles = rpl_load_le32(h + 24);
    o->frames = rpl_load_le32(h + 28);
    if (o->vertices > r->lim.counts.max_vertices)
        return fail(r, RPL_ERR_LIMIT, 20, "byte 20: %u vertices exceed the limit of %u",
                    o->vertices, r->lim.counts.max_vertices);
    if (o->triangles > r->lim.counts.max_triangles)
        return fail(r, RPL_ERR_LIMIT, 24, "byte 24: %u triangles exceed the limit of %u",
                    o->triangles, r->lim.counts.max_triangles);
    if (o->frames > r->lim.counts.max_frames)
        return fail(r, RPL_ERR_LIMIT, 28, "byte 28: %u frames exceed the limit of %u",
                    o->frames, r->lim.counts.max_frames);
    o->rate_num = rpl_load_le32(h + 32);
    o->rate_den = rpl_load_le32(h + 36);
    if ((o->rate_num == 0) != (o->rate_den == 0))
        return fail(r, RPL_ERR_FORMAT, 32,
                    "byte 32: frame rate %u/%u is invalid (0/0 means unknown)", o->rate_num,
                    o->rate_den);
    for (int i = 0; i < 3; i++) {
        o->offset[i] = rpl_load_f64(h + 40 + 8 * i);
        if (!isfinite(o->offset[i]))
            return fail(r, RPL_ERR_FORMAT, 40u + 8u * (unsigned)i,
                        "byte %u: coordinate offset is not finite", 40u + 8u * (unsigned)i);
    }
    o->scale = rpl_load_f64(h + 64);
    if (!isfinite(o->scale) || !(o->scale > 0))
        return fail(r, RPL_ERR_FORMAT, 64, "byte 64: coordinate scale %g is not finite and "
                    "positive", o->scale);
    o->coder_params = o->coder_params_size ? h + RPL_HEADER_FIXED_SIZE : NULL;
    o->largest_chunk = RPL_LARGEST_CHUNK_UNKNOWN;
    if (ext) {
        const uint32_t at = RPL_HEADER_FIXED_SIZE + o->coder_params_size; /* after the block */
        o->largest_chunk = rpl_load_le32(h + at);
        if (o->largest_chunk > r->lim.max_chunk_size)
            return fail(r, RPL_ERR_LIMIT, at,
                        "byte %u: the stream's largest chunk of %u bytes exceeds the limit of "
                        "%u", at, o->largest_chunk, r->lim.max_chunk_size);
    }
    return RPL_OK;
}

/* The buffer a payload split across pushes is assembled in: the stream's largest chunk
 * (capped by the limit), allocated once, as the first chunk's head arrives (after the
 * header event: the caller has seen the header, and may have refused the stream). */
static int alloc_chunkbuf(rpl_container_reader *r)
{
    const uint32_t n = r->header.largest_chunk < r->lim.max_chunk_size ? r->header.largest_chunk
                                                                         : r->lim.max_chunk_size;
    r->chunkbuf_ready = 1;
    if (!n)
        return RPL_OK; /* no chunk has a payload */
    r->chunkbuf = rpl_alloc(r->mem, n);
    if (!r->chunkbuf)
        return fail(r, RPL_ERR_NOMEM, r->pos, "byte %llu: out of memory for the %u-byte chunk "
                    "buffer", (unsigned long long)r->pos, n);
    r->chunkbuf_size = n;
    return RPL_OK;
}

/* Takes one byte of the header prefix (magic, versions, header_size). */
static int take_fixed(rpl_container_reader *r, uint8_t b)
{
    uint32_t i = r->have;
    if (i < RPL_MAGIC_SIZE && b != rpl_magic[i])
        return fail(r, RPL_ERR_FORMAT, 0, "byte 0: not a ripple stream (bad magic)");
    r->fixed[i] = b;
    r->have = ++i;
    r->pos++;
    if (i == 9 && b != RPL_FORMAT_MAJOR)
        return fail(r, RPL_ERR_UNSUPPORTED, 8,
                    "byte 8: format major version %u is not supported (this reader reads %u)",
                    b, RPL_FORMAT_MAJOR);
    if (i == 12) {
        uint32_t hs = rd16(r->fixed + 10);
        if (hs < RPL_HEADER_MIN_SIZE)
            return fail(r, RPL_ERR_FORMAT, 10, "byte 10: header_size %u is too small (at least "
                        "%u)", hs, (unsigned)RPL_HEADER_MIN_SIZE);
        if (hs > r->lim.max_header_size)
            return fail(r, RPL_ERR_LIMIT, 10, "byte 10: header_size %u exceeds the limit of %u",
                        hs, r->lim.max_header_size);
        r->header_size = hs;
        r->have = 0;
        if (r->buffered) {
            r->hdrbuf = rpl_alloc(r->mem, hs);
            if (!r->hdrbuf)
                return fail(r, RPL_ERR_NOMEM, 10, "byte 10: out of memory for the %u-byte header",
                            hs);
            memcpy(r->hdrbuf, r->fixed, sizeof r->fixed);
        }
        r->state = ST_HDR_REST;
    }
    return RPL_OK;
}

/* Takes one byte of a chunk's tag + length; at 4 bytes checks the tag, at 8 the length. */
static int take_head(rpl_container_reader *r, uint8_t b)
{
    uint32_t i = r->have;
    if (i == 0)
        r->cur.offset = r->pos;
    r->head[i] = b;
    r->have = ++i;
    r->pos++;
    rpl_container_chunk *c = &r->cur;
    if (i == 4) {
        c->id = rpl_load_le32(r->head);
        memcpy(c->tag, r->head, 4);
        c->tag[4] = '\0';
        if (!rpl_container_tag_valid(r->head))
            return fail(r, RPL_ERR_FORMAT, c->offset,
                        "byte %llu: invalid chunk tag %02x %02x %02x %02x (not ASCII letters)",
                        (unsigned long long)c->offset, r->head[0], r->head[1], r->head[2],
                        r->head[3]);
        c->known = rpl_container_tag_known(c->id);
        if (!c->known && rpl_container_tag_required(c->id))
            return fail(r, RPL_ERR_UNSUPPORTED, c->offset,
                        "byte %llu: unknown required chunk '%s'", (unsigned long long)c->offset,
                        c->tag);
    }
    if (i == 8) {
        c->size = rpl_load_le32(r->head + 4);
        if (c->id == RPL_TAG_END && c->size != 0)
            return fail(r, RPL_ERR_FORMAT, c->offset + 4,
                        "byte %llu: END chunk has a %u-byte payload (must be empty)",
                        (unsigned long long)c->offset + 4, c->size);
        if (c->size > r->lim.max_chunk_size)
            return fail(r, RPL_ERR_LIMIT, c->offset + 4,
                        "byte %llu: chunk '%s' of %u bytes exceeds the limit of %u",
                        (unsigned long long)c->offset + 4, c->tag, c->size,
                        r->lim.max_chunk_size);
        if (c->size > r->header.largest_chunk)
            return fail(r, RPL_ERR_FORMAT, c->offset + 4,
                        "byte %llu: chunk '%s' of %u bytes is larger than the header's largest "
                        "chunk (%u bytes)", (unsigned long long)c->offset + 4, c->tag, c->size,
                        r->header.largest_chunk);
        r->crc = rpl_crc32c(0, r->head, 8);
        r->have = 0;
        r->state = ST_PAYLOAD;
    }
    return RPL_OK;
}

/* The chunk's CRC (stored, little-endian) is complete: verify and report. */
static int chunk_done(rpl_container_reader *r, uint32_t stored, rpl_container_event *ev)
{
    rpl_container_chunk *c = &r->cur;
    if (stored != r->crc)
        return fail(r, RPL_ERR_FORMAT, c->offset, "byte %llu: chunk '%s' checksum mismatch",
                    (unsigned long long)c->offset, c->tag);
    if (c->size == 0)
        c->payload = NULL;
    ev->chunk = *c;
    r->have = 0;
    if (c->id == RPL_TAG_END) {
        ev->kind = RPL_CONTAINER_EV_END;
        r->state = ST_DONE;
    } else {
        ev->kind = RPL_CONTAINER_EV_CHUNK;
        r->state = ST_HEAD;
    }
    return 1;
}

int rpl_container_reader_seek(rpl_container_reader *r, uint64_t offset)
{
    if (!r || r->status < 0 || r->state == ST_HDR_FIXED || r->state == ST_HDR_REST ||
        offset < r->header_size)
        return RPL_ERR_INVALID_ARG;
    r->state = ST_HEAD;
    r->have = 0;
    r->pos = offset;
    return RPL_OK;
}

int rpl_container_push(rpl_container_reader *r, rpl_container_input *in,
                       rpl_container_event *ev)
{
    if (!r || !in || !ev || in->pos > in->size || (!in->src && in->size))
        return RPL_ERR_INVALID_ARG;
    memset(ev, 0, sizeof *ev);
    if (r->status < 0)
        return r->status;
    while (in->pos < in->size) {
        const uint8_t *p = in->src + in->pos;
        size_t avail = in->size - in->pos;
        int st = RPL_OK;
        switch (r->state) {
        case ST_HDR_FIXED:
            st = take_fixed(r, *p);
            in->pos++;
            break;
        case ST_HDR_REST: {
            /* Invariant: 12 <= 12 + have < header_size. */
            uint32_t want = r->header_size - 12 - r->have;
            size_t n = avail < want ? avail : want;
            const uint8_t *h = NULL;
            if (r->hdrbuf) {
                memcpy(r->hdrbuf + 12 + r->have, p, n);
                h = r->hdrbuf;
            } else if (!r->buffered && r->have == 0 && n == want && in->pos >= 12) {
                /* One-shot: the whole header is in this buffer, starting 12 bytes back. */
                h = p - 12;
            }
            r->have += (uint32_t)n;
            r->pos += n;
            in->pos += n;
            if (n < want)
                break;
            if (!h)
                return fail(r, RPL_ERR_INVALID_ARG, r->pos, "internal: header not contiguous");
            st = parse_header(r, h);
            if (st < 0)
                return st;
            r->have = 0;
            r->state = ST_HEAD;
            ev->kind = RPL_CONTAINER_EV_HEADER;
            ev->header = &r->header;
            return 1;
        }
        case ST_HEAD:
            if (r->buffered && !r->chunkbuf_ready && (st = alloc_chunkbuf(r)) < 0)
                return st;
            st = take_head(r, *p);
            in->pos++;
            break;
        case ST_PAYLOAD: {
            rpl_container_chunk *c = &r->cur;
            if (r->have == 0 && avail >= 4 && avail - 4 >= c->size) {
                /* Payload and CRC in the caller's buffer: no copy. */
                c->payload = p;
                r->crc = rpl_crc32c(r->crc, p, c->size);
                r->pos += (uint64_t)c->size + 4;
                in->pos += (size_t)c->size + 4;
                return chunk_done(r, rpl_load_le32(p + c->size), ev);
            }
            uint32_t want = c->size - r->have;
            size_t n = avail < want ? avail : want;
            r->crc = rpl_crc32c(r->crc, p, n);
            if (r->chunkbuf)
                memcpy(r->chunkbuf + r->have, p, n);
            r->have += (uint32_t)n;
            r->pos += n;
            in->pos += n;
            if (r->have == c->size) {
                c->payload = r->chunkbuf;
                r->have = 0;
                r->state = ST_CRC;
            }
            break;
        }
        case ST_CRC:
            r->crcb[r->have++] = *p;
            r->pos++;
            in->pos++;
            if (r->have == 4) {
                if (!r->cur.payload && r->cur.size)
                    return fail(r, RPL_ERR_INVALID_ARG, r->pos, "internal: payload not kept");
                return chunk_done(r, rpl_load_le32(r->crcb), ev);
            }
            break;
        case ST_DONE:
        default:
            return fail(r, RPL_ERR_FORMAT, r->pos, "byte %llu: trailing bytes after the END chunk",
                        (unsigned long long)r->pos);
        }
        if (st < 0)
            return st;
    }
    return 0;
}

int rpl_container_finish(rpl_container_reader *r)
{
    if (!r)
        return RPL_ERR_INVALID_ARG;
    if (r->status < 0)
        return r->status;
    unsigned long long at = (unsigned long long)r->pos;
    switch (r->state) {
    case ST_DONE:
        return RPL_OK;
    case ST_HDR_FIXED:
    case ST_HDR_REST:
        return fail(r, RPL_ERR_TRUNCATED, r->pos,
                    "truncated: the stream ends inside the header at byte %llu", at);
    case ST_HEAD:
        if (r->have == 0)
            return fail(r, RPL_ERR_TRUNCATED, r->pos,
                        "truncated: the stream ends at byte %llu without an END chunk", at);
        if (r->have < 4)
            return fail(r, RPL_ERR_TRUNCATED, r->pos,
                        "truncated: the stream ends inside a chunk tag at byte %llu", at);
        break;
    default:
        break;
    }
    return fail(r, RPL_ERR_TRUNCATED, r->pos,
                "truncated: the stream ends inside chunk '%s' at byte %llu", r->cur.tag, at);
}

int rpl_container_parse(const uint8_t *data, size_t size, const rpl_container_limits *lim,
                        rpl_stream_header *hdr, rpl_container_chunk_fn fn, void *ctx,
                        rpl_diag *diag)
{
    rpl_diag_clear(diag);
    if ((!data && size) || (lim && !limits_ok(lim)))
        return RPL_ERR_INVALID_ARG;
    /* No buffers: the whole stream is one input, so every complete unit is contiguous in
     * data and the reader points into it (an incomplete one means truncation anyway). */
    rpl_container_reader r;
    reader_setup(&r, lim);
    rpl_container_input in = {data, size, 0};
    rpl_container_event ev;
    int st;
    while ((st = rpl_container_push(&r, &in, &ev)) > 0) {
        if (ev.kind == RPL_CONTAINER_EV_HEADER && hdr)
            *hdr = *ev.header;
        if (ev.kind == RPL_CONTAINER_EV_CHUNK && fn) {
            int cs = fn(ctx, &ev.chunk);
            if (cs < 0)
                return cs;
        }
    }
    if (st == 0)
        st = rpl_container_finish(&r);
    if (st < 0 && diag)
        *diag = r.diag;
    return st;
}

int rpl_container_parse_header(const uint8_t *data, size_t size, const rpl_container_limits *lim,
                               rpl_stream_header *hdr, rpl_diag *diag)
{
    rpl_diag_clear(diag);
    if ((!data && size) || !hdr || (lim && !limits_ok(lim)))
        return RPL_ERR_INVALID_ARG;
    rpl_container_reader r;
    reader_setup(&r, lim);
    rpl_container_input in = {data, size, 0};
    rpl_container_event ev;
    int st = rpl_container_push(&r, &in, &ev);
    if (st > 0) { /* the first event is the header's */
        *hdr = *ev.header;
        return RPL_OK;
    }
    if (st == 0)
        return RPL_NEED_INPUT;
    if (diag)
        *diag = r.diag;
    return st;
}
