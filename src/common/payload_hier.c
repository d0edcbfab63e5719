/* The HIER chunk payload, decoder side (common/payload_hier.h). */
#include "common/payload_hier.h"

#include <stdlib.h>
#include <string.h>

#define ZSTD_STATIC_LINKING_ONLY /* ZSTD_createDStream_advanced: zstd's memory from mem */
#include <zstd.h>

#include "common/bytes.h"
#include "common/diag.h"
#include "common/hiercode.h"
#include "common/payload_mesh.h"
#include "common/rangedec.h"

/* The zstd content read as a byte stream through a fixed buffer. Errors are sticky: after
 * one, every read fails and st holds the code (the diag is already filled). */
typedef struct zreader {
    ZSTD_DStream *ds;
    ZSTD_inBuffer in;
    uint8_t buf[16384];
    size_t pos, len;
    uint64_t consumed; /* content bytes handed out before buf */
    int frame_done;
    int st;
    rpl_diag *diag;
} zreader;

_Static_assert(sizeof(zreader) <= RPL_HIER_READER_BYTES, "memory model: RPL_HIER_READER_BYTES");

static rpl_place at_byte(size_t byte)
{
    rpl_place at = RPL_NOWHERE;
    at.byte = (int64_t)byte;
    return at;
}

/* Refills buf; 1 when it holds a byte, 0 at the end of the frame or on error (st). */
static int zr_fill(zreader *r)
{
    if (r->st)
        return 0;
    if (r->pos < r->len)
        return 1;
    r->consumed += r->len;
    r->pos = r->len = 0;
    while (!r->frame_done) {
        ZSTD_outBuffer out = {r->buf, sizeof r->buf, 0};
        size_t in0 = r->in.pos;
        size_t ret = ZSTD_decompressStream(r->ds, &out, &r->in);
        if (ZSTD_isError(ret)) {
            r->st = rpl_fail(r->diag, RPL_ERR_FORMAT, at_byte(4 + r->in.pos),
                             "HIER: byte %zu: bad zstd frame: %s", 4 + r->in.pos,
                             ZSTD_getErrorName(ret));
            return 0;
        }
        if (ret == 0)
            r->frame_done = 1;
        r->len = out.pos;
        if (r->len)
            return 1;
        if (!r->frame_done && r->in.pos == in0) {
            r->st = rpl_fail(r->diag, RPL_ERR_TRUNCATED, at_byte(4 + r->in.size),
                             "HIER: byte %zu: truncated: the zstd frame ends early",
                             4 + r->in.size);
            return 0;
        }
    }
    return 0;
}

/* One varint (at most 5 bytes, < 2^32, canonical); what names the field in an error. */
static int zr_varint(zreader *r, uint32_t *v, uint32_t level, uint32_t vertex, const char *what)
{
    uint64_t z = 0;
    uint64_t start = r->consumed + r->pos;
    for (unsigned n = 0;; n++) {
        if (!zr_fill(r)) {
            if (!r->st) {
                rpl_place at = at_byte(4 + r->in.pos);
                at.vertex = vertex;
                r->st = rpl_fail(r->diag, RPL_ERR_TRUNCATED, at,
                                 "HIER: level %u vertex %u: %s: the zstd content ends early "
                                 "(content byte %llu)", level, vertex, what,
                                 (unsigned long long)start);
            }
            return r->st;
        }
        uint8_t b = r->buf[r->pos++];
        z |= (uint64_t)(b & 0x7f) << (7 * n);
        if (!(b & 0x80)) {
            if ((b == 0 && n > 0) || z > UINT32_MAX) {
                rpl_place at = at_byte(4 + r->in.pos);
                at.vertex = vertex;
                return r->st = rpl_fail(r->diag, RPL_ERR_FORMAT, at,
                                        "HIER: level %u vertex %u: %s: bad varint at content "
                                        "byte %llu", level, vertex, what,
                                        (unsigned long long)start);
            }
            *v = (uint32_t)z;
            return RPL_OK;
        }
        if (n == 4) {
            rpl_place at = at_byte(4 + r->in.pos);
            at.vertex = vertex;
            return r->st = rpl_fail(r->diag, RPL_ERR_FORMAT, at,
                                    "HIER: level %u vertex %u: %s: varint longer than 5 bytes "
                                    "at content byte %llu", level, vertex, what,
                                    (unsigned long long)start);
        }
    }
}

/* One step: reads the level-k size (into *ncp) and the parents and representative flags of
 * level k-1's vertices into lab / isrep (level c's size entries), checking what the coding
 * itself implies. */
static int read_step(zreader *r, uint32_t k, uint32_t nf, uint32_t *lab, uint8_t *isrep,
                     uint32_t *ncp)
{
    uint32_t nc;
    RPL_TRY(zr_varint(r, &nc, k, 0, "level size"));
    *ncp = nc;
    if (nc == 0 || nc >= nf) {
        rpl_place at = at_byte(4 + r->in.pos);
        return r->st = rpl_fail(r->diag, RPL_ERR_FORMAT, at,
                                "HIER: level %u has %u vertices; a level needs at least 1 and "
                                "fewer than level %u's %u", k, nc, k - 1, nf);
    }
    uint32_t reps = 0; /* r: representatives before x */
    for (uint32_t x = 0; x < nf; x++) {
        uint32_t sym;
        RPL_TRY(zr_varint(r, &sym, k - 1, x, "parent"));
        int64_t p = reps;
        isrep[x] = sym == 0;
        if (sym >= 2) {
            int64_t e = rpl_unzigzag(sym - 2);
            p += e < 0 ? e : e + 1;
        }
        if (p < 0 || p >= (int64_t)nc) {
            rpl_place at = at_byte(4 + r->in.pos);
            at.vertex = x;
            return r->st = rpl_fail(r->diag, RPL_ERR_FORMAT, at,
                                    "HIER: level %u vertex %u: parent %lld out of range (level "
                                    "%u has %u vertices)", k - 1, x, (long long)p, k, nc);
        }
        lab[x] = (uint32_t)p;
        reps += isrep[x];
    }
    if (reps != nc) {
        rpl_place at = at_byte(4 + r->in.pos);
        return r->st = rpl_fail(r->diag, RPL_ERR_FORMAT, at,
                                "HIER: level %u: %u clusters but %u representatives", k, nc,
                                reps);
    }
    return RPL_OK;
}

/* The coded form: u32 stream length, then the range-coder stream (common/hiercode.h) to the
 * end of the payload, consumed exactly. h holds level 0. */
static int read_coded(rpl_hierarchy *h, rpl_mem *mem, uint32_t nlevels, const uint8_t *buf,
                      size_t size, rpl_hier_level_check check, void *user, rpl_diag *diag)
{
    int st;
    if (size < 8) {
        st = rpl_fail(diag, RPL_ERR_TRUNCATED, at_byte(size),
                      "HIER: byte %zu: truncated: the coded form's head needs 8 bytes", size);
        goto fail;
    }
    const uint32_t n = rpl_load_le32(buf + 4);
    if (size - 8 != n) {
        st = rpl_fail(diag, size - 8 < n ? RPL_ERR_TRUNCATED : RPL_ERR_FORMAT, at_byte(size),
                      "HIER: byte %zu: the coded levels have %zu bytes, the head says %u", size,
                      size - 8, n);
        goto fail;
    }
    rpl_rc_dec rd;
    rpl_rc_dec_init(&rd, buf + 8, n);
    rpl_rc_io io = rpl_rc_io_decoder(&rd);
    st = rpl_hiercode(&io, NULL, nlevels, h, check, user, diag);
    if (st < 0 && diag && diag->code == st && diag->byte < 0) /* the caller's check said no */
        diag->byte = 8 + (int64_t)rpl_rc_dec_consumed(&rd);
    if (st == RPL_ERR_NOMEM || st == RPL_ERR_LIMIT)
        goto fail;
    int rst = rpl_rc_dec_error(&rd) ? rpl_rc_dec_error(&rd) : st < 0 ? st : rpl_rc_dec_end(&rd);
    if (rst < 0 && (st >= 0 || rpl_rc_dec_error(&rd))) {
        size_t at = 8 + rpl_rc_dec_consumed(&rd);
        st = rpl_fail(diag, rst, at_byte(at), "HIER: byte %zu: the coded levels %s", at,
                      rst == RPL_ERR_TRUNCATED ? "end early" : "do not end where the payload does");
    }
    if (st >= 0)
        return st;
fail:
    rpl_hierarchy_free(h);
    return st;
}

int rpl_payload_hier_read(rpl_hierarchy *h, rpl_mem *mem, const uint8_t *buf, size_t size,
                          const uint32_t *tris0, uint32_t ntris0, uint32_t nverts0,
                          rpl_diag *diag)
{
    return rpl_payload_hier_read_checked(h, mem, buf, size, tris0, ntris0, nverts0, NULL, NULL,
                                         diag);
}

int rpl_payload_hier_read_checked(rpl_hierarchy *h, rpl_mem *mem, const uint8_t *buf,
                                  size_t size, const uint32_t *tris0, uint32_t ntris0,
                                  uint32_t nverts0, rpl_hier_level_check check, void *user,
                                  rpl_diag *diag)
{
    if (!h)
        return RPL_ERR_INVALID_ARG;
    memset(h, 0, sizeof *h);
    if (!buf && size)
        return RPL_ERR_INVALID_ARG;
    if (size < 4)
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at_byte(size),
                        "HIER: byte %zu: truncated: the level count needs 4 bytes, %zu "
                        "present", size, size);
    const uint32_t word = rpl_load_le32(buf), method = word >> 8;
    const uint32_t nlevels = method == RPL_HIER_CODED ? word & 0xff : word;
    if (method > RPL_HIER_CODED || nlevels < 1 || nlevels > RPL_HIER_MAX_LEVELS)
        return rpl_fail(diag, RPL_ERR_FORMAT, at_byte(0),
                        "HIER: byte 0: level count %u (1 to %u allowed)", word,
                        RPL_HIER_MAX_LEVELS);
    int st = rpl_hierarchy_init(h, mem, tris0, ntris0, nverts0);
    if (st)
        return st;
    if (method == RPL_HIER_CODED)
        return read_coded(h, mem, nlevels, buf, size, check, user, diag);
    zreader *r = rpl_calloc(mem, 1, sizeof *r); /* zeroed: r->ds is freed on every path */
    uint32_t *lab = rpl_alloc(mem, sizeof(uint32_t) * (nverts0 ? nverts0 : 1));
    uint8_t *isrep = rpl_alloc(mem, nverts0 ? nverts0 : 1);
    if (!r || !lab || !isrep) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    memset(r, 0, sizeof *r);
    r->diag = diag;
    r->in = (ZSTD_inBuffer){buf + 4, size - 4, 0};
    r->ds = ZSTD_createDStream_advanced(
        (ZSTD_customMem){rpl_mem_zstd_alloc, rpl_mem_zstd_free, mem});
    if (!r->ds ||
        ZSTD_isError(ZSTD_DCtx_setParameter(r->ds, ZSTD_d_windowLogMax,
                                            RPL_HIER_WINDOW_LOG_MAX))) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    for (uint32_t k = 1; k < nlevels; k++) {
        uint32_t nf = h->levels[k - 1].nverts;
        uint32_t nc;
        st = read_step(r, k, nf, lab, isrep, &nc);
        if (st)
            goto done;
        /* the level's size is known, nothing is allocated for it yet */
        if (check && (st = check(user, k, nc, h->levels[k - 1].ntris, diag)) < 0) {
            if (diag && diag->byte < 0)
                diag->byte = 4 + (int64_t)r->in.pos;
            goto done;
        }
        st = rpl_hierarchy_push_level(h, lab, isrep, diag);
        if (st)
            goto done;
    }
    /* The content and the frame must end here, and the payload with them. */
    if (zr_fill(r)) {
        st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(4 + r->in.pos),
                      "HIER: trailing bytes in the zstd content after level %u", nlevels - 1);
        goto done;
    }
    if (r->st) {
        st = r->st;
        goto done;
    }
    if (r->in.pos != r->in.size) {
        st = rpl_fail(diag, RPL_ERR_FORMAT, at_byte(4 + r->in.pos),
                      "HIER: byte %zu: %zu trailing bytes after the zstd frame", 4 + r->in.pos,
                      r->in.size - r->in.pos);
        goto done;
    }
done:
    if (r)
        ZSTD_freeDStream(r->ds);
    rpl_free(mem, r);
    rpl_free(mem, lab);
    rpl_free(mem, isrep);
    if (st)
        rpl_hierarchy_free(h);
    return st;
}
