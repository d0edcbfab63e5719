/* Point-cache frames: byte order and the finiteness check, shared by PC2 and MDD. */
#include <string.h>

#include "common/diag.h"
#include "io/cache.h"

int rpl_cache_parse_head(rpl_cache *c, rpl_format format, const uint8_t *head, size_t n,
                         uint64_t file_size, const char *name, const rpl_limits *lim,
                         rpl_diag *diag)
{
    if (format == RPL_FORMAT_MDD)
        return rpl_mdd_parse_head(c, head, n, file_size, name, lim, diag);
    return rpl_pc2_parse_head(c, head, n, file_size, name, lim, diag);
}

int rpl_cache_decode_frame(const rpl_cache *c, const uint8_t *src, float *xyz, uint32_t frame,
                           const char *name, rpl_diag *diag)
{
    size_t n = 3 * (size_t)c->npoints;
    int be = c->format == RPL_FORMAT_MDD;
    for (size_t i = 0; i < n; i++) {
        uint32_t u = be ? rpl_load_be32(src + 4 * i) : rpl_load_le32(src + 4 * i);
        if ((u & 0x7f800000u) == 0x7f800000u) {
            /* all exponent bits set: Inf or NaN */
            rpl_place at = RPL_NOWHERE;
            at.byte = (int64_t)(c->data_offset + frame * c->frame_bytes + 4 * i);
            at.frame = frame;
            at.vertex = (int64_t)(i / 3);
            return rpl_fail(diag, RPL_ERR_NONFINITE, at,
                            "%s: byte %lld (frame %lu, vertex %lld): coordinate %c is %s", name,
                            (long long)at.byte, (unsigned long)frame, (long long)at.vertex,
                            "xyz"[i % 3],
                            (u & 0x007fffffu) ? "NaN" : (u >> 31) ? "-Inf" : "+Inf");
        }
        float f;
        memcpy(&f, &u, sizeof f);
        xyz[i] = f;
    }
    return RPL_OK;
}

void rpl_cache_encode_frame(rpl_format format, const float *xyz, uint32_t npoints, uint8_t *dst)
{
    size_t n = 3 * (size_t)npoints;
    int be = format == RPL_FORMAT_MDD;
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        memcpy(&u, &xyz[i], sizeof u);
        if (be)
            rpl_store_be32(dst + 4 * i, u);
        else
            rpl_store_le32(dst + 4 * i, u);
    }
}

size_t rpl_cache_write_head(rpl_format format, uint32_t npoints, uint32_t nframes,
                            double start_time, uint8_t *out)
{
    if (format == RPL_FORMAT_MDD) {
        rpl_store_be32(out, nframes);
        rpl_store_be32(out + 4, npoints);
        return RPL_MDD_HEADER_BYTES;
    }
    float start = (float)start_time, rate = 1.0f;
    uint32_t us, ur;
    memcpy(&us, &start, sizeof us);
    memcpy(&ur, &rate, sizeof ur);
    memcpy(out, "POINTCACHE2", 12);
    rpl_store_le32(out + 12, 1);
    rpl_store_le32(out + 16, npoints);
    rpl_store_le32(out + 20, us);
    rpl_store_le32(out + 24, ur);
    rpl_store_le32(out + 28, nframes);
    return RPL_PC2_HEADER_BYTES;
}
