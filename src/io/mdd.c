/* MDD header and time table: big-endian int32 frame count, int32 point count, then one
 * float32 time per frame; an optional rest frame of positions precedes the frames. */
#include <math.h>
#include <string.h>

#include "common/diag.h"
#include "io/cache.h"

int rpl_mdd_parse_head(rpl_cache *c, const uint8_t *head, size_t n, uint64_t file_size,
                       const char *name, const rpl_limits *lim, rpl_diag *diag)
{
    memset(c, 0, sizeof *c);
    c->format = RPL_FORMAT_MDD;
    c->file_size = file_size;
    rpl_place at = RPL_NOWHERE;
    if (file_size == 0)
        return rpl_fail(diag, RPL_ERR_EMPTY, at, "%s: empty file", name);
    if (file_size < RPL_MDD_HEADER_BYTES || n < RPL_MDD_HEADER_BYTES) {
        at.byte = (int64_t)file_size;
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "%s: byte %llu: the file ends inside the 8-byte MDD header", name,
                        (unsigned long long)file_size);
    }
    int32_t frames = (int32_t)rpl_load_be32(head);
    int32_t points = (int32_t)rpl_load_be32(head + 4);
    if (frames <= 0) {
        at.byte = 0;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte 0: the frame count is %ld; it must be positive (is this an "
                        "MDD file?)",
                        name, (long)frames);
    }
    if (points <= 0) {
        at.byte = 4;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte 4: the point count is %ld; it must be positive", name,
                        (long)points);
    }
    if ((uint32_t)frames > lim->max_frames) {
        at.byte = 0;
        return rpl_fail(diag, RPL_ERR_LIMIT, at,
                        "%s: byte 0: %ld frames exceed the limit max_frames = %lu", name,
                        (long)frames, (unsigned long)lim->max_frames);
    }
    if ((uint32_t)points > lim->max_vertices) {
        at.byte = 4;
        return rpl_fail(diag, RPL_ERR_LIMIT, at,
                        "%s: byte 4: %ld points exceed the limit max_vertices = %lu", name,
                        (long)points, (unsigned long)lim->max_vertices);
    }
    uint64_t F = (uint64_t)frames, fb = 12 * (uint64_t)points;
    uint64_t hdr = RPL_MDD_HEADER_BYTES + 4 * F;
    double expect = (double)hdr + (double)fb * (double)F;
    if (file_size < hdr) {
        at.byte = (int64_t)file_size;
        at.frame = (int64_t)((file_size - RPL_MDD_HEADER_BYTES) / 4);
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "%s: byte %llu: the file ends inside the time table (time of frame "
                        "%lld); the header announces %ld frames of %ld points (%.0f bytes)",
                        name, (unsigned long long)file_size, (long long)at.frame,
                        (long)frames, (long)points, expect);
    }
    uint64_t data = file_size - hdr, whole = data / fb, rest = data % fb;
    if (whole < F) {
        at.byte = (int64_t)file_size;
        at.frame = (int64_t)whole;
        at.vertex = (int64_t)(rest / 12);
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "%s: byte %llu (frame %lld, vertex %lld): the file ends here, but the "
                        "header announces %ld frames of %ld points (%.0f bytes)",
                        name, (unsigned long long)file_size, (long long)at.frame,
                        (long long)at.vertex, (long)frames, (long)points, expect);
    }
    if (rest != 0 || whole > F + 1) {
        /* whole <= F + 1 here unless trailing; products are bounded by data */
        uint64_t keep = whole > F + 1 ? F + 1 : whole;
        uint64_t used = hdr + fb * keep;
        at.byte = (int64_t)used;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte %llu: %llu trailing bytes after %llu frames of %ld points "
                        "(the header announces %ld frames: %.0f bytes, or %.0f with a rest "
                        "frame; the file has %llu)",
                        name, (unsigned long long)used, (unsigned long long)(file_size - used),
                        (unsigned long long)keep, (long)points, (long)frames, expect,
                        expect + (double)fb, (unsigned long long)file_size);
    }
    c->npoints = (uint32_t)points;
    c->nframes = (uint32_t)frames;
    c->rest_frame = whole == F + 1;
    c->frame_bytes = fb;
    c->times_offset = RPL_MDD_HEADER_BYTES;
    c->data_offset = hdr + (c->rest_frame ? fb : 0); /* the rest frame is skipped */
    return RPL_OK;
}

static float be_float(const uint8_t *p)
{
    uint32_t u = rpl_load_be32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

void rpl_mdd_parse_times(rpl_cache *c, const uint8_t *times)
{
    c->start_time = 0.0;
    c->frame_rate = 0.0;
    float t0 = be_float(times);
    if (!isfinite(t0))
        return;
    c->start_time = t0;
    if (c->nframes < 2)
        return;
    float prev = t0;
    for (uint32_t f = 1; f < c->nframes; f++) {
        float t = be_float(times + 4 * (size_t)f);
        if (!isfinite(t) || !(t > prev))
            return; /* zeros or garbage: some exporters do not fill the times */
        prev = t;
    }
    double rate = (double)(c->nframes - 1) / ((double)prev - (double)t0);
    if (!isfinite(rate) || rate <= 0)
        return;
    /* float32 times give the rate to about 1e-7 (a relative step of their last time): the
     * rate the exporter meant is an integer, an NTSC rate (n / 1001) or a short decimal when
     * one lies that close (29.97 and 30000/1001 are 1e-6 apart) */
    static const double dens[] = {1, 1001, 10, 100, 1000};
    c->frame_rate = rate;
    for (size_t i = 0; i < sizeof dens / sizeof *dens; i++) {
        double n = round(rate * dens[i]);
        if (n > 0 && fabs(n / dens[i] - rate) <= 2e-7 * rate) {
            c->frame_rate = n / dens[i];
            break;
        }
    }
}

float rpl_mdd_time(double start_time, double frame_rate, uint32_t f)
{
    return (float)(start_time + (frame_rate > 0 ? (double)f / frame_rate : (double)f));
}
