/* The v0 encoder (include/ripple/encoder.h): the codec of bench/proto_rate.c, variant
 * "dec+fineI", written as a .rpl stream. Symbol for symbol what the decoder
 * (src/decode/decoder.c) reads back. */
#include <ripple/encoder.h>
#include <ripple/io.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/codec_v0.h"
#include "common/diag.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "encode/container_write.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "encode/rangeenc.h"
#include "encode/ratecontrol.h"

void rpl_encoder_default_params(rpl_encoder_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->rel_step = 1e-3;
    rpl_limits_default(&p->limits);
}

static uint64_t gcd64(uint64_t a, uint64_t b)
{
    while (b) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* The closed-loop error bound of quantiser q (common/quant.h). */
static double error_bound(const rpl_quantizer *q, uint32_t n, double z)
{
    double b = sqrt(3.0) / 2 * q->coarse_step;
    for (uint32_t k = 0; k < n; k++) {
        double s = q->step[k], t = q->tangent_ratio * s;
        double e = (0.5 + z) * sqrt(s * s + 2 * t * t);
        if (e > b)
            b = e;
    }
    return b;
}

int rpl_encode_anim(const rpl_anim *a, const rpl_encoder_params *params, uint8_t **out,
                    size_t *size, rpl_encode_stats *stats, rpl_diag *diag)
{
    if (out)
        *out = NULL;
    if (size)
        *size = 0;
    if (params && rpl_rc_has_target(params)) /* rate control re-enters with the target off */
        return rpl_encode_rate_controlled(a, params, out, size, stats, diag);
    rpl_encoder_params defp;
    if (!params) {
        rpl_encoder_default_params(&defp);
        params = &defp;
    }
    if (!a || !out || !size)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: NULL argument");
    const double rel = params->rel_step;
    if (!(rel > 0) || !(rel <= 1))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: the relative step must be in (0, 1], not %g", rel);
    const uint32_t nv = a->mesh.nverts, nt = a->mesh.ntris, nf = a->nframes;
    if (!nv || !nt || !nf || !a->frames || !a->mesh.tris)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: empty animation (%u vertices, %u triangles, %u frames)", nv,
                        nt, nf);
    rpl_limits lim = params->limits;
    rpl_limits dl;
    rpl_limits_default(&dl);
    if (!lim.max_vertices)
        lim.max_vertices = dl.max_vertices;
    if (!lim.max_triangles)
        lim.max_triangles = dl.max_triangles;
    if (!lim.max_frames)
        lim.max_frames = dl.max_frames;
    if (nv > lim.max_vertices || nt > lim.max_triangles || nf > lim.max_frames)
        return rpl_fail(diag, RPL_ERR_LIMIT, RPL_NOWHERE,
                        "encode: %u vertices, %u triangles, %u frames exceed the limits", nv,
                        nt, nf);
    for (size_t i = 0; i < 3 * (size_t)nt; i++)
        if (a->mesh.tris[i] >= nv)
            return rpl_fail(diag, RPL_ERR_RANGE, RPL_NOWHERE,
                            "encode: triangle %zu uses vertex %u of %u", i / 3,
                            a->mesh.tris[i], nv);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < 3 * (size_t)nv * nf; i++) {
        if (!isfinite(a->frames[i])) {
            rpl_place at = RPL_NOWHERE;
            at.frame = (int64_t)(i / (3 * (size_t)nv));
            at.vertex = (int64_t)(i / 3 % nv);
            return rpl_fail(diag, RPL_ERR_NONFINITE, at,
                            "encode: frame %lld, vertex %lld: coordinate is not finite",
                            (long long)at.frame, (long long)at.vertex);
        }
        lo[i % 3] = fmin(lo[i % 3], a->frames[i]);
        hi[i % 3] = fmax(hi[i % 3], a->frames[i]);
    }
    double dgn = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                      (hi[2] - lo[2]) * (hi[2] - lo[2]));
    if (!(dgn > 0) || !isfinite(dgn))
        dgn = 1.0; /* a single point: any step works */

    int st = RPL_OK;
    rpl_hierarchy h;
    memset(&h, 0, sizeof h);
    rpl_pyramid pu, pd;
    memset(&pu, 0, sizeof pu);
    memset(&pd, 0, sizeof pd);
    rpl_pyramid_work w;
    memset(&w, 0, sizeof w);
    rpl_container_writer cw;
    rpl_container_writer_init(&cw);
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    uint8_t *mesh_pl = NULL, *hier_pl = NULL, *blck = NULL;
    size_t mesh_bytes = 0, hier_bytes = 0;
    int32_t *qc = NULL, *prev = NULL;
    uint8_t *cls = NULL;
    uint32_t *level_of = NULL;
    double *rec = NULL;
    float *recf = NULL;
    rpl_rc_sint_ctx *ctx = NULL;
    uint64_t clamped = 0, iframe_bytes = 0;

    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    st = rpl_decimate(&h, a->mesh.tris, nt, nv, a->frames, &dp, NULL, diag);
    if (st < 0)
        goto done;
    rpl_pyramid_params pp;
    rpl_pyramid_default_params(&pp);
    pp.gs_sweeps = 15;
    rpl_pyramid_params ppu = pp;
    ppu.relax.rule = RPL_RELAX_UNIFORM;
    if ((st = rpl_pyramid_build(&pu, &h, a->frames, &ppu)) < 0 ||
        (st = rpl_pyramid_work_init(&w, &pu)) < 0)
        goto done;
    if ((st = rpl_payload_mesh_write(a->mesh.tris, nt, nv, &mesh_pl, &mesh_bytes)) < 0 ||
        (st = rpl_payload_hier_write(&h, &hier_pl, &hier_bytes)) < 0)
        goto done;

    const uint32_t n = h.nlevels - 1;
    const size_t nc = rpl_pyramid_ncoef(&pu, RPL_MODE_WAVELET);
    double steps[64], isteps[64];
    for (uint32_t k = 0; k < n; k++) {
        steps[k] = rel * dgn * pow(0.8, (double)(n - 1 - k)); /* coarse levels finer */
        isteps[k] = 0.25 * steps[k];
    }
    rpl_quantizer q = {.coarse_step = 0.5 * rel * dgn, .step = steps, .tangent_ratio = 2.0};
    rpl_quantizer qi = {.coarse_step = 0.25 * q.coarse_step, .step = isteps,
                        .tangent_ratio = 2.0};
    const double dz = 0.2;
    if (rpl_quantizer_check(&pu, &q) < 0 || rpl_quantizer_check(&pu, &qi) < 0) {
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "encode: step %g of a diagonal %g gives unusable steps", rel, dgn);
        goto done;
    }
    const size_t nctx = (size_t)(n + 1) * 2 * RPL_CODEC_NCLASS;
    qc = malloc(sizeof(int32_t) * 3 * nc);
    prev = calloc(3 * nc, sizeof(int32_t));
    cls = calloc(3 * nc, 1);
    level_of = malloc(sizeof(uint32_t) * nc);
    rec = malloc(sizeof(double) * 3 * nv);
    recf = malloc(sizeof(float) * 3 * nv);
    ctx = malloc(sizeof *ctx * nctx);
    blck = malloc(8 * ((size_t)n + 1));
    if (!qc || !prev || !cls || !level_of || !rec || !recf || !ctx || !blck) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    rpl_rc_sint_ctx_init_array(ctx, nctx);
    for (uint32_t k = 0; k <= n; k++) {
        size_t off = rpl_pyramid_coef_offset(&pu, RPL_MODE_WAVELET, k);
        size_t cnt = k == n ? h.levels[n].nverts : pu.nodd[k];
        for (size_t i = 0; i < cnt; i++)
            level_of[off + i] = k;
    }

    /* header, MESH, HIER, BLCK */
    rpl_coder_block cb = {.version = RPL_CODER_VERSION, .rel_step = rel, .iframe_ratio = 0.25,
                          .tangent_ratio = 2.0, .deadzone = dz, .gs_sweeps = 15};
    uint8_t cbytes[RPL_CODER_BLOCK_SIZE];
    rpl_coder_block_write(&cb, cbytes);
    rpl_stream_header hd;
    memset(&hd, 0, sizeof hd);
    hd.vertices = nv;
    hd.triangles = nt;
    hd.frames = nf;
    if (a->frame_rate > 0 && a->frame_rate < 1e6) {
        uint64_t num = (uint64_t)llround(a->frame_rate * 1000.0), den = 1000;
        uint64_t g = gcd64(num, den);
        if (num > 0 && g) {
            hd.rate_num = (uint32_t)(num / g);
            hd.rate_den = (uint32_t)(den / g);
        }
    }
    hd.scale = 1.0;
    hd.coder_params = cbytes;
    hd.coder_params_size = RPL_CODER_BLOCK_SIZE;
    rpl_put_f64(blck, q.coarse_step);
    for (uint32_t k = 0; k < n; k++)
        rpl_put_f64(blck + 8 * (1 + (size_t)k), steps[k]);
    if ((st = rpl_container_write_header(&cw, &hd)) < 0)
        goto done;
    size_t header_bytes = cw.size;
    if ((st = rpl_container_write_chunk(&cw, "MESH", mesh_pl, mesh_bytes)) < 0 ||
        (st = rpl_container_write_chunk(&cw, "HIER", hier_pl, hier_bytes)) < 0 ||
        (st = rpl_container_write_chunk(&cw, "BLCK", blck, 8 * ((size_t)n + 1))) < 0)
        goto done;

    /* the frames: frame 0 with geometry-free weights at the finer step; the block's pyramid
     * from the decoded frame 0, which (re-analysed in it) predicts frame 1 */
    const rpl_pyramid *pf = &pu;
    for (uint32_t f = 0; f < nf; f++) {
        const float *x = a->frames + 3 * (size_t)nv * f;
        clamped += rpl_pyramid_analyze_quantized(pf, &w, f == 0 ? &qi : &q, dz, x, qc, rec);
        rpl_rc_enc_reset(&e);
        for (size_t i = 0; i < 3 * nc; i++) {
            int32_t r = qc[i] - prev[i];
            rpl_rc_enc_sint(&e, &ctx[rpl_codec_ctx_index(level_of[i / 3], i, cls[i])], r);
            cls[i] = rpl_codec_class(r);
            prev[i] = qc[i];
        }
        const uint8_t *buf;
        size_t fsize;
        if ((st = rpl_rc_enc_finish(&e, &buf, &fsize)) < 0)
            goto done;
        if ((st = rpl_container_write_chunk(&cw, "FRAM", buf, fsize)) < 0)
            goto done;
        if (f == 0)
            iframe_bytes = fsize + RPL_CHUNK_OVERHEAD;
        for (size_t i = 0; i < 3 * (size_t)nv; i++)
            recf[i] = (float)rec[i];
        if (params->reconstruction)
            memcpy(params->reconstruction + 3 * (size_t)nv * f, recf, sizeof(float) * 3 * nv);
        if (f == 0) {
            if ((st = rpl_pyramid_build(&pd, &h, recf, &pp)) < 0)
                goto done;
            pf = &pd;
            rpl_pyramid_analyze_quantized(pf, &w, &q, dz, recf, prev, NULL);
        }
    }
    if ((st = rpl_container_write_end(&cw)) < 0)
        goto done;
    size_t total = 0;
    *out = rpl_container_writer_take(&cw, &total);
    if (!*out) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    *size = total;
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->total_bytes = total;
        stats->header_bytes = header_bytes;
        stats->mesh_bytes = mesh_bytes + RPL_CHUNK_OVERHEAD;
        stats->hierarchy_bytes = hier_bytes + RPL_CHUNK_OVERHEAD;
        stats->coef_bytes = total - header_bytes - stats->mesh_bytes - stats->hierarchy_bytes -
                            RPL_CHUNK_OVERHEAD;
        stats->iframe_bytes = iframe_bytes;
        stats->levels = h.nlevels;
        stats->clamped = clamped;
        stats->diagonal = dgn;
        stats->max_error_bound = error_bound(&q, n, dz);
    }
done:
    if (st < 0 && diag && diag->code == 0)
        rpl_fail(diag, st, RPL_NOWHERE, "encode: %s", rpl_strerror(st));
    rpl_container_writer_free(&cw);
    rpl_rc_enc_free(&e);
    rpl_pyramid_free(&pd);
    rpl_pyramid_free(&pu);
    rpl_pyramid_work_free(&w);
    rpl_hierarchy_free(&h);
    free(mesh_pl);
    free(hier_pl);
    free(blck);
    free(qc);
    free(prev);
    free(cls);
    free(level_of);
    free(rec);
    free(recf);
    free(ctx);
    return st;
}
