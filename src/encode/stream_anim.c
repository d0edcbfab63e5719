/* The animation in the stream's order (encode/stream_anim.h). */
#include "encode/stream_anim.h"

#include <stdlib.h>
#include <string.h>

#include "encode/payload_write.h"

int rpl_stream_anim_build(rpl_stream_anim *s, const rpl_anim *a, unsigned order)
{
    memset(s, 0, sizeof *s);
    rpl_stream_mesh sm;
    int st = rpl_payload_mesh_write(&a->mesh, order, &s->payload, &s->size, &sm);
    if (st < 0)
        return st;
    s->anim.mesh = sm.mesh;
    s->anim.nframes = a->nframes;
    s->anim.frame_rate = a->frame_rate;
    s->vertex_ids = sm.vertex_ids;
    if (!s->vertex_ids) {
        s->anim.frames = a->frames;
        return RPL_OK;
    }
    const uint32_t nv = a->mesh.nverts;
    const size_t fsize = 3 * (size_t)nv;
    s->anim.frames = malloc(sizeof(float) * fsize * a->nframes);
    if (!s->anim.frames) {
        rpl_stream_anim_free(s);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t f = 0; f < a->nframes; f++) {
        const float *in = a->frames + fsize * f;
        float *out = s->anim.frames + fsize * f;
        for (uint32_t x = 0; x < nv; x++)
            memcpy(out + 3 * (size_t)x, in + 3 * (size_t)s->vertex_ids[x], 3 * sizeof(float));
    }
    return RPL_OK;
}

void rpl_stream_anim_free(rpl_stream_anim *s)
{
    if (!s)
        return;
    if (s->vertex_ids)
        free(s->anim.frames);
    rpl_mesh_free(&s->anim.mesh);
    free(s->vertex_ids);
    free(s->payload);
    memset(s, 0, sizeof *s);
}

void rpl_stream_anim_to_input(const rpl_stream_anim *s, const float *src, float *dst,
                              uint32_t nframes)
{
    const uint32_t nv = s->anim.mesh.nverts;
    const size_t fsize = 3 * (size_t)nv;
    for (uint32_t f = 0; f < nframes; f++) {
        if (!s->vertex_ids) {
            memcpy(dst + fsize * f, src + fsize * f, sizeof(float) * fsize);
            continue;
        }
        for (uint32_t x = 0; x < nv; x++)
            memcpy(dst + fsize * f + 3 * (size_t)s->vertex_ids[x], src + fsize * f + 3 * (size_t)x,
                   3 * sizeof(float));
    }
}
