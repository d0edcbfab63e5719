/* The HIER chunk payload, encoder side (encode/payload_write.h, common/payload_hier.h). */
#include "encode/payload_write.h"

#include <stdlib.h>
#include <string.h>

#include <zstd.h>

#include "common/payload_hier.h"
#include "common/payload_mesh.h"

/* Level 19 keeps windowLog <= 23 = RPL_HIER_WINDOW_LOG_MAX (zstd's parameter table). */
#define PAYLOAD_ZSTD_LEVEL 19

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

int rpl_payload_hier_write(const rpl_hierarchy *h, uint8_t **out, size_t *size)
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
