/* The HIER chunk payload, encoder side (encode/payload_write.h, common/payload_hier.h). */
#include "encode/payload_write.h"

#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include "common/hiercode.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "encode/rangeenc.h"

/* Level 19 keeps windowLog <= 23 = RPL_HIER_WINDOW_LOG_MAX (zstd's parameter table). */
#define PAYLOAD_ZSTD_LEVEL 19

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* The first form: varints, zstd. */
static int write_zstd(const rpl_hierarchy *h, uint8_t **out, size_t *size)
{
    if (!out || !size || !h || h->nlevels < 1 || !h->levels)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    if (h->nlevels > RPL_HIER_MAX_LEVELS)
        return RPL_ERR_LIMIT;
    size_t cap = 1;
    for (uint32_t k = 1; k < h->nlevels; k++)
        cap += 5 + 5 * (size_t)h->levels[k - 1].nverts;
    uint8_t *raw = malloc(cap);
    if (!raw)
        return RPL_ERR_NOMEM;
    int st = RPL_OK;
    size_t n = 0;
    uint8_t *buf = NULL;
    for (uint32_t k = 1; k < h->nlevels && !st; k++) {
        const rpl_level *f = &h->levels[k - 1], *c = &h->levels[k];
        if (!f->parent || !c->rep || c->nverts == 0 || c->nverts >= f->nverts) {
            st = RPL_ERR_INVALID_ARG;
            break;
        }
        n += rpl_put_varint(raw + n, c->nverts);
        uint32_t reps = 0;
        for (uint32_t x = 0; x < f->nverts; x++) {
            uint32_t u = f->parent[x];
            int is_rep = u < c->nverts && c->rep[u] == x;
            uint64_t sym;
            if (u == reps) {
                sym = is_rep ? 0 : 1;
            } else if (is_rep) { /* not the canonical numbering */
                st = RPL_ERR_INVALID_ARG;
                break;
            } else {
                int64_t d = (int64_t)u - reps;
                sym = 2 + rpl_zigzag(d < 0 ? d : d - 1);
            }
            n += rpl_put_varint(raw + n, sym);
            reps += (uint32_t)is_rep;
        }
        if (!st && reps != c->nverts)
            st = RPL_ERR_INVALID_ARG;
    }
    if (st)
        goto done;
    size_t bound = ZSTD_compressBound(n);
    buf = malloc(4 + bound);
    ZSTD_CCtx *cctx = ZSTD_createCCtx();
    if (!buf || !cctx) {
        ZSTD_freeCCtx(cctx);
        st = RPL_ERR_NOMEM;
        goto done;
    }
    put_u32(buf, h->nlevels);
    size_t z = ZSTD_compressCCtx(cctx, buf + 4, bound, raw, n, PAYLOAD_ZSTD_LEVEL);
    ZSTD_freeCCtx(cctx);
    if (ZSTD_isError(z)) {
        st = RPL_ERR_LIMIT;
        goto done;
    }
    *out = buf;
    *size = 4 + z;
    buf = NULL;
done:
    free(buf);
    free(raw);
    return st;
}

/* The coded form (common/hiercode.h), checked by decoding it. */
static int write_coded(const rpl_hierarchy *h, uint8_t **out, size_t *size)
{
    const rpl_level *l0 = &h->levels[0];
    rpl_hierarchy built;
    int st = rpl_hierarchy_init(&built, NULL, l0->tris, l0->ntris, l0->nverts);
    if (st < 0)
        return st;
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    rpl_rc_io io = rpl_rc_io_encoder(&e);
    st = rpl_hiercode(&io, h, h->nlevels, &built, NULL, NULL, NULL);
    if (st < 0 && e.err)
        st = e.err;
    if (st >= 0 && !rpl_hierarchy_equal(&built, h))
        st = RPL_ERR_INVALID_ARG; /* not the canonical numbering */
    rpl_hierarchy_free(&built);
    const uint8_t *rc = NULL;
    size_t n = 0;
    if (st >= 0)
        st = rpl_rc_enc_finish(&e, &rc, &n);
    uint8_t *buf = st >= 0 ? malloc(8 + n) : NULL;
    if (st >= 0 && !buf)
        st = RPL_ERR_NOMEM;
    if (st >= 0) {
        put_u32(buf, h->nlevels | RPL_HIER_CODED << 8);
        put_u32(buf + 4, (uint32_t)n);
        if (n)
            memcpy(buf + 8, rc, n);
        rpl_hierarchy back;
        st = rpl_payload_hier_read(&back, NULL, buf, 8 + n, l0->tris, l0->ntris, l0->nverts, NULL);
        if (st >= 0) {
            if (!rpl_hierarchy_equal(&back, h))
                st = RPL_ERR_INVALID_ARG;
            rpl_hierarchy_free(&back);
        }
    }
    rpl_rc_enc_free(&e);
    if (st < 0) {
        free(buf);
        return st;
    }
    *out = buf;
    *size = 8 + n;
    return RPL_OK;
}

int rpl_payload_hier_write_form(const rpl_hierarchy *h, int coded, uint8_t **out, size_t *size)
{
    if (!coded)
        return write_zstd(h, out, size);
    if (!out || !size || !h || h->nlevels < 2 || !h->levels)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    if (h->nlevels > RPL_HIER_MAX_LEVELS)
        return RPL_ERR_LIMIT;
    return write_coded(h, out, size);
}

int rpl_payload_hier_write(const rpl_hierarchy *h, uint8_t **out, size_t *size)
{
    uint8_t *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;
    int st = write_zstd(h, &a, &na);
    if (st < 0)
        return st;
    if (h->nlevels > 1 && (st = write_coded(h, &b, &nb)) < 0) {
        free(a);
        return st;
    }
    if (b && nb < na) { /* the smaller form; the first one on a tie */
        free(a);
        a = b;
        na = nb;
    } else {
        free(b);
    }
    *out = a;
    *size = na;
    return RPL_OK;
}
