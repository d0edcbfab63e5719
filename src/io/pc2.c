/* PC2 (Point Cache 2) header: little-endian, char[12] "POINTCACHE2\0", int32 version (1),
 * int32 numPoints, float32 startFrame, float32 sampleRate, int32 numSamples. */
#include <math.h>
#include <string.h>

#include "common/diag.h"
#include "io/cache.h"

static const char pc2_magic[12] = "POINTCACHE2";

int rpl_pc2_parse_head(rpl_cache *c, const uint8_t *head, size_t n, uint64_t file_size,
                       const char *name, const rpl_limits *lim, rpl_diag *diag)
{
    memset(c, 0, sizeof *c);
    c->format = RPL_FORMAT_PC2;
    c->file_size = file_size;
    rpl_place at = RPL_NOWHERE;
    if (file_size == 0)
        return rpl_fail(diag, RPL_ERR_EMPTY, at, "%s: empty file", name);
    if (file_size < RPL_PC2_HEADER_BYTES || n < RPL_PC2_HEADER_BYTES) {
        at.byte = (int64_t)file_size;
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "%s: byte %llu: the file ends inside the 32-byte PC2 header", name,
                        (unsigned long long)file_size);
    }
    if (memcmp(head, pc2_magic, sizeof pc2_magic)) {
        at.byte = 0;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte 0: not a PC2 file (it does not start with \"POINTCACHE2\")",
                        name);
    }
    int32_t version = (int32_t)rpl_load_le32(head + 12);
    int32_t points = (int32_t)rpl_load_le32(head + 16);
    uint32_t ustart = rpl_load_le32(head + 20), urate = rpl_load_le32(head + 24);
    int32_t samples = (int32_t)rpl_load_le32(head + 28);
    if (version != 1) {
        at.byte = 12;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte 12: PC2 version %ld; only version 1 exists", name,
                        (long)version);
    }
    if (points <= 0) {
        at.byte = 16;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte 16: the point count is %ld; it must be positive", name,
                        (long)points);
    }
    if (samples <= 0) {
        at.byte = 28;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte 28: the sample (frame) count is %ld; it must be positive",
                        name, (long)samples);
    }
    if ((uint32_t)points > lim->max_vertices) {
        at.byte = 16;
        return rpl_fail(diag, RPL_ERR_LIMIT, at,
                        "%s: byte 16: %ld points exceed the limit max_vertices = %lu", name,
                        (long)points, (unsigned long)lim->max_vertices);
    }
    if ((uint32_t)samples > lim->max_frames) {
        at.byte = 28;
        return rpl_fail(diag, RPL_ERR_LIMIT, at,
                        "%s: byte 28: %ld samples exceed the limit max_frames = %lu", name,
                        (long)samples, (unsigned long)lim->max_frames);
    }
    uint64_t fb = 12 * (uint64_t)points; /* < 2^35 */
    uint64_t data = file_size - RPL_PC2_HEADER_BYTES;
    uint64_t whole = data / fb; /* divide instead of multiplying: no overflow */
    double expect = RPL_PC2_HEADER_BYTES + (double)fb * (double)samples;
    if (whole < (uint64_t)samples) {
        at.byte = (int64_t)file_size;
        at.frame = (int64_t)whole;
        at.vertex = (int64_t)((data % fb) / 12);
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "%s: byte %llu (frame %lld, vertex %lld): the file ends here, but the "
                        "header announces %ld frames of %ld points (%.0f bytes)",
                        name, (unsigned long long)file_size, (long long)at.frame,
                        (long long)at.vertex, (long)samples, (long)points, expect);
    }
    uint64_t used = RPL_PC2_HEADER_BYTES + fb * (uint64_t)samples; /* <= file_size */
    if (used != file_size) {
        at.byte = (int64_t)used;
        return rpl_fail(diag, RPL_ERR_FORMAT, at,
                        "%s: byte %llu: %llu trailing bytes after the last of %ld frames of "
                        "%ld points (the header announces %llu bytes, the file has %llu)",
                        name, (unsigned long long)used, (unsigned long long)(file_size - used),
                        (long)samples, (long)points, (unsigned long long)used,
                        (unsigned long long)file_size);
    }
    float start, rate;
    memcpy(&start, &ustart, sizeof start);
    memcpy(&rate, &urate, sizeof rate);
    c->npoints = (uint32_t)points;
    c->nframes = (uint32_t)samples;
    c->data_offset = RPL_PC2_HEADER_BYTES;
    c->frame_bytes = fb;
    c->start_time = isfinite(start) ? (double)start : 0.0;
    c->frame_rate = 0.0; /* PC2 counts in frames; it has no seconds */
    c->pc2_sample_rate = rate;
    return RPL_OK;
}
