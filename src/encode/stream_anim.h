/* Internal (encoder only): the animation in the order the stream keeps it. The MESH payload
 * decides the order (encode/payload_write.h, rpl_encoder_params.mesh_order); everything
 * after it (hierarchy, coefficients) is coded on what the decoder will get from it, so the
 * encoder works on that: the stream's triangles and, when the vertices are renumbered, the
 * frames permuted into the stream's vertex order. */
#ifndef RPL_ENCODE_STREAM_ANIM_H
#define RPL_ENCODE_STREAM_ANIM_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/io.h>

typedef struct rpl_stream_anim {
    rpl_anim anim;        /**< mesh: the decoder's (owned); frames: the input's (borrowed)
                               or, renumbered, a permuted copy (owned) */
    uint32_t *vertex_ids; /**< NULL: the input's vertex order; else the input id of every
                               stream vertex */
    uint8_t *payload;     /**< the MESH payload */
    size_t size;
} rpl_stream_anim;

/** Writes a's MESH payload with `order` (RPL_MESH_ORDER_*) and builds s (zeroed first) from
 * it. a must be checked (indices in range). RPL_OK or the payload writer's errors
 * (RPL_ERR_NOMEM, RPL_ERR_RANGE, ...); on failure s holds nothing. Allocates the stream mesh
 * and, renumbered, a copy of the frames. */
int rpl_stream_anim_build(rpl_stream_anim *s, const rpl_anim *a, unsigned order);

void rpl_stream_anim_free(rpl_stream_anim *s);

/** Copies nframes frames in the stream's vertex order (src) to the input's (dst; may not
 * alias src). */
void rpl_stream_anim_to_input(const rpl_stream_anim *s, const float *src, float *dst,
                              uint32_t nframes);

#endif
