/* A C interface to Google Draco (C++), for the per-frame Draco peer: every frame is coded as
 * a complete mesh (edgebreaker connectivity + quantised positions), as a user of Draco would
 * do for an animation. */
#ifndef BENCH_DRACO_PEER_H
#define BENCH_DRACO_PEER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct bp_draco bp_draco;

/** Builds the Draco mesh of the connectivity (reused for every frame) and the map from
 * Draco's decoded point order to the original vertices. Edgebreaker numbers points by its
 * traversal, which depends only on the connectivity: one probe frame whose x coordinate is
 * the vertex id (exact at the probe's precision) is coded and decoded, and each decoded
 * point's x names its original vertex. The map is side information (not counted); every
 * decode is still checked against Draco's per-frame error bound, so a wrong map cannot pass.
 * speed < 0: Draco's default encoder / decoder speed (5).
 * Returns 0, or -1 with msg filled. Not thread-safe per object. */
int bp_draco_create(bp_draco **out, const uint32_t *tris, uint32_t ntris, uint32_t nv,
                    int speed, char *msg, size_t len);
void bp_draco_destroy(bp_draco *d);

/** Encodes nf frames (nf * nv * 3 floats) at qbits position bits: u32 per frame size + the
 * Draco bytes. *out malloc'd (free()). *conn_bytes: estimated connectivity share (nf times
 * the size of one frame whose positions are all equal). 0 ok, -1 with msg. */
int bp_draco_encode(bp_draco *d, const float *pos, uint32_t nf, int qbits, uint8_t **out,
                    size_t *size, size_t *conn_bytes, char *msg, size_t len);

/** Decodes into frames (original vertex order). Vertices Draco dropped are set to NaN
 * (bp_fill_missing() reports them). 0 ok, -1 with msg. */
int bp_draco_decode(bp_draco *d, const uint8_t *in, size_t size, uint32_t nf, float *frames,
                    char *msg, size_t len);

/** Draco's quantisation bound for frame xyz (nv * 3 floats) at qbits: sqrt(3)/2 of the step
 * (largest extent of the frame / (2^qbits - 1)). */
double bp_draco_bound(const float *xyz, uint32_t nv, int qbits);

#ifdef __cplusplus
}
#endif

#endif
