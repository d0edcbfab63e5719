/* The stream's size announcement (sizes.h). */
#include "common/sizes.h"

#include <string.h>

#include "common/bytes.h"

/* The fields in byte order; a level's record is these, each a u32. */
static uint32_t *field(rpl_level_sizes *l, uint32_t f)
{
    uint32_t *a[RPL_SIZES_FIELDS] = {&l->nverts,   &l->ntris, &l->edges,   &l->ring_max,
                                     &l->odd_ring, &l->rows,  &l->start,   &l->nm_tris,
                                     &l->sweep_rows, &l->sweep_groups, &l->sweep_fixed};
    return a[f];
}

static uint32_t get(const rpl_level_sizes *l, uint32_t f)
{
    return *field((rpl_level_sizes *)l, f);
}

const char *rpl_sizes_field_name(uint32_t f)
{
    static const char *const names[RPL_SIZES_FIELDS] = {
        "vertices",
        "triangles",
        "edges",
        "neighbours in its longest 1-ring",
        "1-ring entries at odd vertices",
        "interp row entries",
        "start row entries",
        "triangles at non-manifold odd vertices",
        "sweep entry rows",
        "sweep groups",
        "sweep fixed entries"};
    return f < RPL_SIZES_FIELDS ? names[f] : "?";
}

int rpl_sizes_fold(rpl_sizes *into, const rpl_sizes *s)
{
    if (!s->nlevels)
        return RPL_OK;
    if (into->nlevels && into->nlevels != s->nlevels)
        return RPL_ERR_INVALID_ARG;
    if (!into->nlevels) {
        *into = *s;
        return RPL_OK;
    }
    for (uint32_t k = 0; k < s->nlevels; k++)
        for (uint32_t f = 0; f < RPL_SIZES_FIELDS; f++) {
            uint32_t *a = field(&into->level[k], f);
            const uint32_t b = get(&s->level[k], f);
            if (b > *a)
                *a = b;
        }
    return RPL_OK;
}

int rpl_sizes_check(const rpl_sizes *announced, const rpl_sizes *got, uint32_t field_at,
                    rpl_diag *dg)
{
    if (got->nlevels != announced->nlevels)
        return rpl_fail(dg, RPL_ERR_FORMAT, RPL_NOWHERE,
                        "a hierarchy of %u levels; the header announces %u (byte %u)",
                        got->nlevels, announced->nlevels, field_at);
    for (uint32_t k = 0; k < got->nlevels; k++)
        for (uint32_t f = 0; f < RPL_SIZES_FIELDS; f++) {
            const uint32_t g = get(&got->level[k], f), a = get(&announced->level[k], f);
            if (f == 0 ? g == a : g <= a)
                continue;
            return rpl_fail(dg, RPL_ERR_FORMAT, RPL_NOWHERE,
                            "level %u has %u %s; the header announces %s%u (byte %u)", k, g,
                            rpl_sizes_field_name(f), f == 0 ? "" : "at most ", a,
                            field_at + 4 + 4 * (RPL_SIZES_FIELDS * k + f));
        }
    return RPL_OK;
}

void rpl_sizes_write(const rpl_sizes *s, uint8_t *out)
{
    rpl_store_le32(out, s->nlevels);
    for (uint32_t k = 0; k < s->nlevels; k++)
        for (uint32_t f = 0; f < RPL_SIZES_FIELDS; f++)
            rpl_store_le32(out + 4 + 4 * (RPL_SIZES_FIELDS * k + f), get(&s->level[k], f));
}

int rpl_sizes_read(rpl_sizes *s, const uint8_t *p, size_t size, uint32_t vertices,
                   uint32_t triangles, uint32_t *bad)
{
    memset(s, 0, sizeof *s);
    *bad = 0;
    if (size < 4)
        return RPL_ERR_FORMAT;
    const uint32_t L = rpl_load_le32(p);
    if (L < 1 || L > RPL_HIER_MAX_LEVELS || size != RPL_SIZES_BYTES(L))
        return RPL_ERR_FORMAT;
    s->nlevels = L;
    for (uint32_t k = 0; k < L; k++)
        for (uint32_t f = 0; f < RPL_SIZES_FIELDS; f++) {
            const uint32_t at = 4 + 4 * (RPL_SIZES_FIELDS * k + f), v = rpl_load_le32(p + at);
            if (k + 1 == L && f >= 4 && v) { /* the coarsest level has no odd vertices */
                memset(s, 0, sizeof *s);
                *bad = at;
                return RPL_ERR_FORMAT;
            }
            *field(&s->level[k], f) = v;
        }
    /* what the header's counts allow: level 0 has the stream's vertices, each level at
     * most its predecessor's, no level more triangles than the stream; a level's odd
     * vertices are those it has more than the next */
    for (uint32_t k = 0; k < L; k++) {
        const rpl_level_sizes *l = &s->level[k];
        const uint32_t at = 4 + 4 * RPL_SIZES_FIELDS * k;
        if (k == 0 ? l->nverts != vertices : l->nverts > s->level[k - 1].nverts || !l->nverts)
            *bad = at;
        else if (l->ntris > triangles)
            *bad = at + 4;
        else
            continue;
        memset(s, 0, sizeof *s);
        return RPL_ERR_FORMAT;
    }
    return RPL_OK;
}
