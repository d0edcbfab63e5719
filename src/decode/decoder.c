/* The streaming v0 decoder (include/ripple/decoder.h): container events in, frames out.
 * Mirrors src/encode/encoder.c symbol for symbol. */
#include <ripple/decoder.h>

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/codec_v0.h"
#include "common/container.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "common/rangedec.h"

/* What the decoder waits for next. */
enum { ST_HEADER, ST_MESH, ST_HIER, ST_BLCK, ST_FRAMES, ST_ENDED };

struct rpl_decoder {
    rpl_decoder_params params;
    rpl_container_reader cr;
    int stage;
    int err;             /* 0 or the sticky error */
    int64_t err_offset;
    char err_msg[600];
    rpl_stream_header hdr;
    rpl_coder_block cb;
    rpl_mesh mesh;
    rpl_hierarchy h;
    rpl_pyramid pu, pd; /* I-frame (geometry-free weights), block (decoded I-frame weights) */
    rpl_pyramid_params pp;
    rpl_pyramid_work w;
    uint32_t n;          /* levels - 1 */
    size_t nc;           /* 3-vector coefficients per frame */
    double steps[RPL_HIER_MAX_LEVELS], isteps[RPL_HIER_MAX_LEVELS];
    rpl_quantizer q, qi;
    rpl_rc_sint_ctx *ctx;
    int32_t *qc, *prev;
    uint8_t *cls;
    uint32_t *level_of;
    double *rec;
    float *recf;
    uint32_t frames_done; /* FRAM chunks decoded */
    uint32_t delivered;   /* frames handed out */
    int ready;            /* a decoded frame waits in recf */
};

void rpl_decoder_default_params(rpl_decoder_params *p)
{
    if (!p)
        return;
    p->max_vertices = RPL_DEFAULT_MAX_VERTICES;
    p->max_triangles = RPL_DEFAULT_MAX_TRIANGLES;
    p->max_frames = RPL_DEFAULT_MAX_FRAMES;
    p->max_chunk_size = RPL_CONTAINER_DEFAULT_MAX_CHUNK;
}

int rpl_decoder_create(rpl_decoder **out, const rpl_decoder_params *params)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    rpl_decoder_params p;
    if (params)
        p = *params;
    else
        rpl_decoder_default_params(&p);
    if (!p.max_vertices || !p.max_triangles || !p.max_frames || p.max_chunk_size < 64)
        return RPL_ERR_INVALID_ARG;
    rpl_decoder *d = calloc(1, sizeof *d);
    if (!d)
        return RPL_ERR_NOMEM;
    d->params = p;
    d->err_offset = -1;
    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.counts.max_vertices = p.max_vertices;
    lim.counts.max_triangles = p.max_triangles;
    lim.counts.max_frames = p.max_frames;
    lim.max_chunk_size = p.max_chunk_size;
    int st = rpl_container_reader_init(&d->cr, &lim);
    if (st < 0) {
        free(d);
        return st;
    }
    *out = d;
    return RPL_OK;
}

void rpl_decoder_destroy(rpl_decoder **dp)
{
    if (!dp || !*dp)
        return;
    rpl_decoder *d = *dp;
    rpl_container_reader_free(&d->cr);
    rpl_mesh_free(&d->mesh);
    rpl_pyramid_free(&d->pd);
    rpl_pyramid_free(&d->pu);
    rpl_pyramid_work_free(&d->w);
    rpl_hierarchy_free(&d->h);
    free(d->ctx);
    free(d->qc);
    free(d->prev);
    free(d->cls);
    free(d->level_of);
    free(d->rec);
    free(d->recf);
    free(d);
    *dp = NULL;
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static int fail(rpl_decoder *d, int code, int64_t offset, const char *fmt, ...)
{
    d->err = code;
    d->err_offset = offset;
    int k = snprintf(d->err_msg, sizeof d->err_msg, "byte %lld: ", (long long)offset);
    if (k < 0)
        k = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->err_msg + k, sizeof d->err_msg - (size_t)k, fmt, ap);
    va_end(ap);
    return code;
}

static int on_header(rpl_decoder *d, const rpl_stream_header *h)
{
    d->hdr = *h;
    d->hdr.coder_params = NULL;
    const uint8_t *c = h->coder_params;
    /* the header's coder block starts at byte RPL_HEADER_FIXED_SIZE */
    if (h->coder_params_size < 1)
        return fail(d, RPL_ERR_FORMAT, RPL_HEADER_FIXED_SIZE, "no coder block");
    if (c[0] != RPL_CODER_VERSION)
        return fail(d, RPL_ERR_UNSUPPORTED, RPL_HEADER_FIXED_SIZE,
                    "coder version %u (this decoder knows 0)", c[0]);
    if (h->coder_params_size != RPL_CODER_BLOCK_SIZE)
        return fail(d, RPL_ERR_FORMAT, RPL_HEADER_FIXED_SIZE - 2,
                    "coder block of %u bytes (v0 has %d)", h->coder_params_size,
                    RPL_CODER_BLOCK_SIZE);
    rpl_coder_block *b = &d->cb;
    b->version = c[0];
    b->rel_step = rpl_get_f64(c + 1);
    b->iframe_ratio = rpl_get_f64(c + 9);
    b->tangent_ratio = rpl_get_f64(c + 17);
    b->deadzone = rpl_get_f64(c + 25);
    b->gs_sweeps = c[33];
    if (!(b->rel_step > 0 && b->rel_step <= 1) || !(b->iframe_ratio > 0 && b->iframe_ratio <= 1) ||
        !(b->tangent_ratio > 0 && b->tangent_ratio <= 1e6) ||
        !(b->deadzone >= 0 && b->deadzone < 0.5) || b->gs_sweeps > RPL_CODEC_MAX_SWEEPS)
        return fail(d, RPL_ERR_FORMAT, RPL_HEADER_FIXED_SIZE, "coder parameters out of range");
    if (h->vertices == 0 || h->triangles == 0)
        return fail(d, RPL_ERR_FORMAT, 20, "a stream without vertices or triangles");
    d->stage = ST_MESH;
    return RPL_OK;
}

static int on_mesh(rpl_decoder *d, const rpl_container_chunk *c)
{
    rpl_limits lim = {d->params.max_vertices, d->params.max_triangles, d->params.max_frames};
    rpl_diag dg;
    rpl_diag_clear(&dg);
    int st = rpl_payload_mesh_read(&d->mesh, c->payload, c->size, &lim, &dg);
    int64_t at = (int64_t)c->offset + 8;
    if (st < 0)
        return fail(d, st, at + (dg.byte >= 0 ? dg.byte : 0), "MESH: %s", dg.message);
    if (d->mesh.nverts != d->hdr.vertices || d->mesh.ntris != d->hdr.triangles)
        return fail(d, RPL_ERR_FORMAT, at, "MESH: %u vertices, %u triangles; the header says %u, %u",
                    d->mesh.nverts, d->mesh.ntris, d->hdr.vertices, d->hdr.triangles);
    d->stage = ST_HIER;
    return RPL_OK;
}

static int on_hier(rpl_decoder *d, const rpl_container_chunk *c)
{
    rpl_diag dg;
    rpl_diag_clear(&dg);
    int64_t at = (int64_t)c->offset + 8;
    int st = rpl_payload_hier_read(&d->h, c->payload, c->size, d->mesh.tris, d->mesh.ntris,
                                   d->mesh.nverts, &dg);
    if (st < 0)
        return fail(d, st, at + (dg.byte >= 0 ? dg.byte : 0), "HIER: %s", dg.message);
    const uint32_t nv = d->mesh.nverts;
    d->n = d->h.nlevels - 1;
    rpl_pyramid_default_params(&d->pp);
    d->pp.gs_sweeps = d->cb.gs_sweeps;
    rpl_pyramid_params ppu = d->pp;
    ppu.relax.rule = RPL_RELAX_UNIFORM;
    d->recf = calloc(3 * (size_t)nv, sizeof(float));
    if (!d->recf)
        return fail(d, RPL_ERR_NOMEM, at, "out of memory");
    /* geometry-free weights: the positions are not read (zeros) */
    st = rpl_pyramid_build(&d->pu, &d->h, d->recf, &ppu);
    if (st >= 0)
        st = rpl_pyramid_work_init(&d->w, &d->pu);
    if (st < 0)
        return fail(d, st, at, "HIER: the pyramid: %s", rpl_strerror(st));
    d->nc = rpl_pyramid_ncoef(&d->pu, RPL_MODE_WAVELET);
    size_t nctx = (size_t)(d->n + 1) * 2 * RPL_CODEC_NCLASS;
    d->ctx = malloc(sizeof *d->ctx * nctx);
    d->qc = malloc(sizeof(int32_t) * 3 * d->nc);
    d->prev = calloc(3 * d->nc, sizeof(int32_t));
    d->cls = calloc(3 * d->nc, 1);
    d->level_of = malloc(sizeof(uint32_t) * d->nc);
    d->rec = malloc(sizeof(double) * 3 * (size_t)nv);
    if (!d->ctx || !d->qc || !d->prev || !d->cls || !d->level_of || !d->rec)
        return fail(d, RPL_ERR_NOMEM, at, "out of memory");
    rpl_rc_sint_ctx_init_array(d->ctx, nctx);
    for (uint32_t k = 0; k <= d->n; k++) {
        size_t off = rpl_pyramid_coef_offset(&d->pu, RPL_MODE_WAVELET, k);
        size_t cnt = k == d->n ? d->h.levels[d->n].nverts : d->pu.nodd[k];
        for (size_t i = 0; i < cnt; i++)
            d->level_of[off + i] = k;
    }
    d->stage = ST_BLCK;
    return RPL_OK;
}

static int on_blck(rpl_decoder *d, const rpl_container_chunk *c)
{
    int64_t at = (int64_t)c->offset + 8;
    if (c->size != 8 * ((size_t)d->n + 1))
        return fail(d, RPL_ERR_FORMAT, at, "BLCK: %u bytes, %u levels need %zu", c->size,
                    d->h.nlevels, 8 * ((size_t)d->n + 1));
    d->q.coarse_step = rpl_get_f64(c->payload);
    for (uint32_t k = 0; k < d->n; k++) {
        d->steps[k] = rpl_get_f64(c->payload + 8 * (1 + (size_t)k));
        d->isteps[k] = d->cb.iframe_ratio * d->steps[k];
    }
    d->q.step = d->steps;
    d->q.tangent_ratio = d->cb.tangent_ratio;
    d->qi.coarse_step = d->cb.iframe_ratio * d->q.coarse_step;
    d->qi.step = d->isteps;
    d->qi.tangent_ratio = d->cb.tangent_ratio;
    if (rpl_quantizer_check(&d->pu, &d->q) < 0 || rpl_quantizer_check(&d->pu, &d->qi) < 0 ||
        !(d->q.coarse_step < 1e30))
        return fail(d, RPL_ERR_FORMAT, at, "BLCK: a step is not positive and finite");
    for (uint32_t k = 0; k < d->n; k++)
        if (!(d->steps[k] < 1e30))
            return fail(d, RPL_ERR_FORMAT, at, "BLCK: step %u too large", k);
    d->stage = ST_FRAMES;
    return RPL_OK;
}

static int on_frame(rpl_decoder *d, const rpl_container_chunk *c)
{
    int64_t at = (int64_t)c->offset + 8;
    const uint32_t f = d->frames_done, nv = d->mesh.nverts;
    if (f >= d->hdr.frames)
        return fail(d, RPL_ERR_FORMAT, (int64_t)c->offset, "FRAM: more frames than the %u announced",
                    d->hdr.frames);
    rpl_rc_dec rd;
    rpl_rc_dec_init(&rd, c->payload, c->size);
    for (size_t i = 0; i < 3 * d->nc; i++) {
        int32_t r = rpl_rc_dec_sint(&rd, &d->ctx[rpl_codec_ctx_index(d->level_of[i / 3], i,
                                                                    d->cls[i])]);
        int64_t v = (int64_t)d->prev[i] + r;
        if (v > RPL_QUANT_MAX || v < -RPL_QUANT_MAX)
            return fail(d, RPL_ERR_FORMAT, at + (int64_t)rpl_rc_dec_consumed(&rd),
                        "frame %u: coefficient %zu out of range", f, i);
        d->cls[i] = rpl_codec_class(r);
        d->qc[i] = (int32_t)v;
        d->prev[i] = (int32_t)v;
    }
    int st = rpl_rc_dec_end(&rd);
    if (st < 0)
        return fail(d, st, at + (int64_t)rpl_rc_dec_consumed(&rd), "frame %u: bad coefficient data: %s", f,
                    rpl_strerror(st));
    const rpl_pyramid *pf = f == 0 ? &d->pu : &d->pd;
    rpl_pyramid_synthesize_quantized(pf, &d->w, f == 0 ? &d->qi : &d->q, d->qc, d->rec);
    for (size_t i = 0; i < 3 * (size_t)nv; i++) {
        d->recf[i] = (float)d->rec[i];
        if (!isfinite(d->recf[i]))
            return fail(d, RPL_ERR_FORMAT, at, "frame %u: vertex %zu decodes to a non-finite position",
                        f, i / 3);
    }
    if (f == 0) {
        /* the block's weights from the decoded I-frame (the one allocation after HIER), and
         * the prediction of frame 1: frame 0 re-analysed in that pyramid */
        st = rpl_pyramid_build(&d->pd, &d->h, d->recf, &d->pp);
        if (st < 0)
            return fail(d, st, at, "frame 0: the block's pyramid: %s", rpl_strerror(st));
        rpl_pyramid_analyze_quantized(&d->pd, &d->w, &d->q, d->cb.deadzone, d->recf, d->prev,
                                      NULL);
    }
    d->frames_done++;
    d->ready = 1;
    return RPL_OK;
}

int rpl_decoder_push(rpl_decoder *d, rpl_in_buffer *in)
{
    if (!d || !in || in->pos > in->size || (!in->src && in->size))
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    /* after END, bytes in the window are pushed on: the reader refuses them */
    while (!d->ready && (d->stage != ST_ENDED || in->pos < in->size)) {
        rpl_container_input ci = {(const uint8_t *)in->src, in->size, in->pos};
        rpl_container_event ev;
        int k = rpl_container_push(&d->cr, &ci, &ev);
        in->pos = ci.pos;
        if (k < 0)
            return fail(d, k, rpl_container_error_offset(&d->cr), "%s",
                        rpl_container_error_message(&d->cr));
        if (k == 0)
            return RPL_NEED_INPUT;
        int st = RPL_OK;
        if (ev.kind == RPL_CONTAINER_EV_HEADER) {
            st = on_header(d, ev.header);
        } else if (ev.kind == RPL_CONTAINER_EV_END) {
            if (d->stage != ST_FRAMES || d->frames_done != d->hdr.frames)
                st = fail(d, RPL_ERR_FORMAT, (int64_t)ev.chunk.offset,
                          "END after %u of %u frames", d->frames_done, d->hdr.frames);
            else
                d->stage = ST_ENDED;
        } else if (ev.kind == RPL_CONTAINER_EV_CHUNK) {
            const rpl_container_chunk *c = &ev.chunk;
            uint32_t id = c->id;
            if (!c->known || id == RPL_TAG_META || id == RPL_TAG_INDX)
                continue; /* optional or not needed for sequential decoding */
            uint32_t want = d->stage == ST_MESH   ? RPL_TAG_MESH
                            : d->stage == ST_HIER ? RPL_TAG_HIER
                            : d->stage == ST_BLCK ? RPL_TAG_BLCK
                                                  : RPL_TAG_FRAM;
            if (id != want)
                st = fail(d, RPL_ERR_FORMAT, (int64_t)c->offset, "chunk %s out of order", c->tag);
            else if (id == RPL_TAG_MESH)
                st = on_mesh(d, c);
            else if (id == RPL_TAG_HIER)
                st = on_hier(d, c);
            else if (id == RPL_TAG_BLCK)
                st = on_blck(d, c);
            else
                st = on_frame(d, c);
        }
        if (st < 0)
            return st;
    }
    return RPL_OK;
}

int rpl_decoder_get_info(const rpl_decoder *d, rpl_decoder_info *info)
{
    if (!d || !info)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    if (d->stage < ST_FRAMES)
        return RPL_NEED_INPUT;
    memset(info, 0, sizeof *info);
    info->vertices = d->mesh.nverts;
    info->triangles = d->mesh.ntris;
    info->frames = d->hdr.frames;
    info->rate_num = d->hdr.rate_num;
    info->rate_den = d->hdr.rate_den;
    info->frame_rate = d->hdr.rate_den ? (double)d->hdr.rate_num / d->hdr.rate_den : 0.0;
    info->levels = d->h.nlevels;
    info->rel_step = d->cb.rel_step;
    info->tris = d->mesh.tris;
    return RPL_OK;
}

int rpl_decoder_decode_frame(rpl_decoder *d, float *dst, size_t stride_bytes,
                             size_t capacity_bytes)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    if (!d->ready)
        return d->stage == ST_ENDED ? RPL_END : RPL_NEED_INPUT;
    const uint32_t nv = d->mesh.nverts;
    if (!dst || stride_bytes < 3 * sizeof(float) || stride_bytes % sizeof(float) ||
        (capacity_bytes - 3 * sizeof(float)) / stride_bytes < (size_t)nv - 1 ||
        capacity_bytes < 3 * sizeof(float))
        return RPL_ERR_INVALID_ARG;
    const size_t step = stride_bytes / sizeof(float);
    for (uint32_t v = 0; v < nv; v++)
        memcpy(dst + step * v, d->recf + 3 * (size_t)v, 3 * sizeof(float));
    d->ready = 0;
    d->delivered++;
    return RPL_OK;
}

int rpl_decoder_finish(rpl_decoder *d)
{
    if (!d)
        return RPL_ERR_INVALID_ARG;
    if (d->err)
        return d->err;
    if (d->stage == ST_ENDED)
        return RPL_OK;
    int st = rpl_container_finish(&d->cr);
    if (st == 0)
        st = RPL_ERR_TRUNCATED;
    return fail(d, st, (int64_t)d->cr.pos, "the stream ends before its END chunk (%u of %u frames)",
                d->frames_done, d->hdr.frames);
}

int64_t rpl_decoder_error_offset(const rpl_decoder *d)
{
    return d && d->err ? d->err_offset : -1;
}

const char *rpl_decoder_error_message(const rpl_decoder *d)
{
    return d && d->err ? d->err_msg : "";
}
