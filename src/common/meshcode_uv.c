/* The coded MESH payload, sections 4 and 5: texture coordinates and polygons
 * (common/meshcode_internal.h). */
#include "common/meshcode_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- 4. texture coordinates ----------------------------------------------------------- */

static const double pow10_table[10] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};

/* Float bits as an ordered integer: a bijection from the 2^32 bit patterns onto
 * [-2^31, 2^31), increasing with the value (-0 is -1, +0 is 0). */
static int64_t float_order(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return (b >> 31) ? -(int64_t)(b & 0x7fffffffu) - 1 : (int64_t)b;
}

static float float_unorder(int64_t o)
{
    uint32_t b = o >= 0 ? (uint32_t)o : 0x80000000u | (uint32_t)(-1 - o);
    float f;
    memcpy(&f, &b, 4);
    return f;
}

/* The decimal digits of the input's values: the smallest D <= 9 with every value exactly
 * (float)(k / 10^D) for an integer |k| < 2^31, else UV_RAW. */
static unsigned uv_digits(const float *uv, size_t n)
{
    for (unsigned D = 0; D < 10; D++) {
        size_t i = 0;
        for (; i < n; i++) {
            double k = nearbyint((double)uv[i] * pow10_table[D]);
            float back = (float)(k / pow10_table[D]);
            if (!(fabs(k) < 2147483648.0) || memcmp(&back, &uv[i], 4))
                break;
        }
        if (i == n)
            return D;
    }
    return UV_RAW;
}

int mc_code_uvs(mc_state *s)
{
    const rpl_rc_io *io = s->io;
    mc_ctx *cx = s->cx;
    const uint32_t U = s->hd->nuvs, T = s->hd->ntris, R = s->t.nv;
    const size_t n = 2 * (size_t)U;
    float *uvs = rpl_alloc(s->mem, sizeof(float) * (n ? n : 1));
    uint32_t *tuv = rpl_alloc(s->mem, sizeof(uint32_t) * (3 * (size_t)T + 1)); /* per traversal corner */
    uint32_t *mru = rpl_alloc(s->mem, sizeof(uint32_t) * UV_MRU * (R ? R : 1));
    uint8_t *used = rpl_calloc(s->mem, U ? U : 1, 1);
    int st = RPL_ERR_NOMEM;
    if (!uvs || !tuv || !mru || !used)
        goto done;
    memset(mru, 0xff, sizeof(uint32_t) * UV_MRU * (R ? R : 1));
    unsigned D = s->src ? uv_digits(s->src->uvs, n) : 0;
    D = io->bypass(io->self, D, 4);
    if (D > 9 && D != UV_RAW) {
        st = bad(s, "texture coordinates: value mode %llu%.0llu", D, 0);
        goto done;
    }
    s->uv_mode = D;
    int64_t prev[2] = {0, 0};
    for (size_t i = 0; i < n && !io_failed(s); i++) {
        const int c = (int)(i & 1);
        int64_t v = 0;
        if (s->src)
            v = D == UV_RAW ? float_order(s->src->uvs[i])
                            : (int64_t)nearbyint((double)s->src->uvs[i] * pow10_table[D]);
        const int64_t d = rpl_rc_io_sint(io, &cx->uv_val[c], v - prev[c]);
        if (d != INT64_MIN) /* |prev| < 2^31 and |d| < 2^32: no overflow */
            v = prev[c] + d;
        if (d == INT64_MIN || v < -(int64_t)2147483648 || v > 2147483647) {
            st = bad(s, "texture coordinate %llu: value out of range%.0llu", i / 2, 0);
            goto done;
        }
        prev[c] = v;
        uvs[i] = D == UV_RAW ? float_unorder(v) : (float)((double)v / pow10_table[D]);
        if (!isfinite(uvs[i])) {
            st = bad(s, "texture coordinate %llu is not finite%.0llu", i / 2, 0);
            goto done;
        }
    }
    /* every corner, in traversal order */
    uint32_t last_fresh = NONE;
    for (size_t c = 0; c < 3 * (size_t)T && !io_failed(s); c++) {
        uint32_t *list = mru + UV_MRU * (size_t)s->t.tris[c];
        uint32_t want = 0;
        if (s->src) {
            uint32_t in = s->tsrc[c / 3];
            want = s->src->tri_uvs[in - in % 3 + (in % 3 + c % 3) % 3];
        }
        uint32_t nl = 0, pos = NONE;
        while (nl < UV_MRU && list[nl] != NONE)
            nl++;
        for (uint32_t k = 0; s->src && k < nl; k++)
            if (list[k] == want)
                pos = k;
        uint32_t uv;
        if (nl && io->bit(io->self, &cx->uv_same[nl > 1], pos == 0)) {
            uv = list[0];
        } else if (nl > 1 && io->bit(io->self, &cx->uv_other, pos != NONE)) {
            pos = 1 + rpl_rc_io_index(io, cx->uv_oidx, UV_MRU, nl - 1, pos - 1);
            uv = list[pos];
        } else if (io->bit(io->self, &cx->uv_fresh, s->src && !used[want])) {
            const int64_t ref = last_fresh == NONE ? 0 : (int64_t)last_fresh + 1;
            int64_t d = rpl_rc_io_sint(io, &cx->uv_fresh_d, (int64_t)want - ref);
            if (d == INT64_MIN || ref + d < 0 || ref + d >= U || used[ref + d]) {
                st = bad(s, "texture coordinates: corner %llu: no unused index %llu", c,
                         (uint64_t)(ref + d));
                goto done;
            }
            uv = (uint32_t)(ref + d);
            last_fresh = uv;
        } else {
            uv = io->bypass(io->self, want, rpl_rc_bits_for(U));
            if (uv >= U) {
                st = bad(s, "texture coordinates: corner %llu: index %llu out of range", c, uv);
                goto done;
            }
        }
        used[uv] = 1;
        tuv[c] = uv;
        /* move to front */
        uint32_t k = 0;
        while (k < UV_MRU - 1 && list[k] != NONE && list[k] != uv)
            k++;
        memmove(list + 1, list, sizeof *list * k);
        list[0] = uv;
    }
    if (io_failed(s)) {
        st = RPL_ERR_TRUNCATED;
        goto done;
    }
    s->uvs = uvs;
    s->tuv = tuv;
    uvs = NULL;
    tuv = NULL;
    st = RPL_OK;
done:
    rpl_free(s->mem, uvs);
    rpl_free(s->mem, tuv);
    rpl_free(s->mem, mru);
    rpl_free(s->mem, used);
    return st;
}


/* ---- 5. polygons ---------------------------------------------------------------------- */

/* Whether each stream triangle after the first starts a face; the counts must be the
 * head's. Context: the triangle continues the previous one's fan (same first corner, its
 * second corner the previous one's third) and whether the previous one started a face. */
int mc_code_polygons(mc_state *s, uint8_t *start)
{
    const rpl_rc_io *io = s->io;
    const uint32_t T = s->hd->ntris, *tr = s->otris;
    uint32_t faces = T ? 1 : 0, fanned = 0;
    int prev_start = 1, counted = 0; /* counted: the current face is already in `fanned` */
    if (T)
        start[0] = 1;
    for (uint32_t i = 1; i < T && !io_failed(s); i++) {
        const uint32_t *a = tr + 3 * (size_t)(i - 1), *b = a + 3;
        const unsigned fan = b[0] == a[0] && b[1] == a[2];
        unsigned st = io->bit(io->self, &s->cx->poly[fan][prev_start],
                              s->src ? s->src->poly_start[i] != 0 : 0);
        start[i] = (uint8_t)st;
        if (st) {
            faces++;
            counted = 0;
        } else if (!counted) {
            fanned++;
            counted = 1;
        }
        prev_start = (int)st;
    }
    if (io_failed(s))
        return RPL_ERR_TRUNCATED;
    if (faces != s->hd->npolys || fanned != s->hd->nfanned)
        return bad(s, "polygons: the marks make %llu faces, %llu fanned; the head says otherwise",
                   faces, fanned);
    return RPL_OK;
}

