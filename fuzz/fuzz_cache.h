/* The body of the PC2 and MDD fuzz targets: header validation, then every frame. */
#ifndef RPL_FUZZ_CACHE_H
#define RPL_FUZZ_CACHE_H

#include <math.h>

#include "fuzz.h"
#include "io/cache.h"

static inline int fuzz_cache(const uint8_t *data, size_t size, rpl_format fmt,
                             const char *name)
{
    uint8_t *buf = fuzz_copy(data, size);
    rpl_limits lim = fuzz_limits();
    rpl_cache c;
    rpl_diag d;
    rpl_diag_clear(&d);
    size_t head = size < RPL_CACHE_HEAD_BYTES ? size : RPL_CACHE_HEAD_BYTES;
    int st = rpl_cache_parse_head(&c, fmt, buf, head, size, name, &lim, &d);
    if (st != RPL_OK) {
        fuzz_check_diag(&d, st, name);
        free(buf);
        return 0;
    }
    /* The layout the header promised is exactly the bytes present. */
    FUZZ_CHECK(c.npoints > 0 && c.npoints <= lim.max_vertices);
    FUZZ_CHECK(c.nframes > 0 && c.nframes <= lim.max_frames);
    FUZZ_CHECK(c.frame_bytes == 12 * (uint64_t)c.npoints);
    FUZZ_CHECK(c.data_offset + c.nframes * c.frame_bytes == size);
    if (fmt == RPL_FORMAT_MDD) {
        FUZZ_CHECK(c.times_offset + 4 * (uint64_t)c.nframes <= c.data_offset);
        rpl_mdd_parse_times(&c, buf + c.times_offset);
        FUZZ_CHECK(isfinite(c.frame_rate) && c.frame_rate >= 0);
        FUZZ_CHECK(isfinite(c.start_time));
    } else {
        FUZZ_CHECK(c.rest_frame == 0 && c.frame_rate == 0);
    }
    float *xyz = malloc((size_t)c.frame_bytes);
    FUZZ_CHECK(xyz != NULL);
    for (uint32_t f = 0; f < c.nframes; f++) {
        const uint8_t *src = buf + c.data_offset + f * c.frame_bytes;
        st = rpl_cache_decode_frame(&c, src, xyz, f, name, &d);
        if (st != RPL_OK) {
            fuzz_check_diag(&d, st, name);
            FUZZ_CHECK(st == RPL_ERR_NONFINITE && d.frame == f);
            FUZZ_CHECK(d.vertex >= 0 && d.vertex < (int64_t)c.npoints);
            break;
        }
        uint8_t *again = malloc((size_t)c.frame_bytes);
        FUZZ_CHECK(again != NULL);
        rpl_cache_encode_frame(fmt, xyz, c.npoints, again);
        FUZZ_CHECK(!memcmp(again, src, (size_t)c.frame_bytes)); /* bit-exact both ways */
        free(again);
        for (size_t i = 0; i < 3 * (size_t)c.npoints; i++)
            FUZZ_CHECK(isfinite(xyz[i]));
    }
    free(xyz);
    free(buf);
    return 0;
}

#endif
