/* The codec v2 encoder (include/ripple/encoder.h, docs/bitstream.md "Codec v2"). Symbol for
 * symbol what the decoder (src/decode/decoder.c) reads back: the same pyramids, the same
 * closed loop (common/quant.h), the same coefficient model (common/coefmodel.h). */
#include <ripple/encoder.h>
#include <ripple/io.h>

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/codec.h"
#include "common/codec_state.h"
#include "common/diag.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "encode/coefenc.h"
#include "encode/container_write.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"
#include "encode/payload_write.h"
#include "encode/rangeenc.h"
#include "encode/ratecontrol.h"
#include "encode/winenc.h"

void rpl_encoder_default_params(rpl_encoder_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->rel_step = 1e-3;
    p->rdo_lambda = RPL_ENCODER_DEFAULT_LAMBDA;
    p->max_deviation = RPL_ENCODER_DEFAULT_MAX_DEVIATION;
    p->tangent_ratio = RPL_ENCODER_DEFAULT_TANGENT_RATIO;
    p->iframe_ratio = RPL_ENCODER_DEFAULT_IFRAME_RATIO;
    p->block_iframe_ratio = RPL_ENCODER_DEFAULT_BLOCK_IFRAME_RATIO;
    p->level_ratio = RPL_ENCODER_DEFAULT_LEVEL_RATIO;
    p->relax_rule = RPL_RELAX_BILATERAL;
    p->feature_sigma = RPL_RELAX_DEFAULT_FEATURE_SIGMA;
    p->gs_sweeps = 9;
    p->gs_step = 1.3;
    p->sweep_start = RPL_START_EVEN_MEAN;
    p->even_first = 1;
    p->long_term_lag = -1;
    p->latency = RPL_ENCODER_DEFAULT_LATENCY;
    p->hierarchy = RPL_HIERARCHY_STATIC;
    p->teleport = 1;
    p->block_start = RPL_BLOCK_START_SEAMLESS;
    p->block_threshold = RPL_ENCODER_DEFAULT_BLOCK_THRESHOLD;
    p->min_block = 20;
    p->adapt_first_level = 1;
    p->threads = 1;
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

/* The closed-loop error bound of quantiser q (common/quant.h) when every coefficient is off
 * by at most dev steps (encode/coefenc.h). */
static double error_bound(const rpl_quantizer *q, uint32_t n, double dev)
{
    double b = dev * sqrt(3.0) * q->coarse_step;
    for (uint32_t k = 0; k < n; k++) {
        double s = q->step[k], t = q->tangent_ratio * s;
        double e = dev * sqrt(s * s + 2 * t * t);
        if (e > b)
            b = e;
    }
    return b;
}

/* Everything the encoder allocates, freed in one place. */
typedef struct encoder_state {
    const rpl_hierarchy *h; /* the stream's (HIER) hierarchy, borrowed */
    rpl_codec c;           /* the block and frame state machine the decoder runs too */
    rpl_container_writer cw;
    rpl_rc_enc e;
    rpl_coef_encoder ce;
    rpl_win_encoder we;
    rpl_pyramid_work *ww;   /* window: one work per frame of the window */
    uint32_t nww;
    const rpl_encoder_params *params;
    uint32_t nv, nf;
    uint8_t *mesh_pl, *hier_pl, *indx;
    rpl_block_entry *blocks;
} encoder_state;

static void encoder_state_free(encoder_state *s)
{
    rpl_container_writer_free(&s->cw);
    rpl_rc_enc_free(&s->e);
    rpl_codec_free(&s->c);
    for (uint32_t t = 0; t < s->nww; t++)
        rpl_pyramid_work_free(&s->ww[t]);
    free(s->ww);
    rpl_win_encoder_free(&s->we);
    free(s->mesh_pl);
    free(s->hier_pl);
    free(s->indx);
    free(s->blocks);
}

/* Checks the parameters and the animation; *dgn receives the bounding-box diagonal. */
static int check_input(const rpl_anim *a, const rpl_encoder_params *params, double *dgn,
                       rpl_diag *diag)
{
    const double rel = params->rel_step;
    if (!(rel > 0) || !(rel <= 1))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: the relative step must be in (0, 1], not %g", rel);
    if (!(params->rdo_lambda >= 0) || !(params->rdo_lambda < 1e6))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: rdo_lambda must be finite and >= 0, not %g", params->rdo_lambda);
    if (!(params->max_deviation >= 0.5) || !(params->max_deviation <= 4))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: max_deviation must be in [0.5, 4], not %g",
                        params->max_deviation);
    if (!(params->tangent_ratio > 0) || !(params->tangent_ratio <= 100))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: tangent_ratio must be in (0, 100], not %g",
                        params->tangent_ratio);
    if ((params->relax_rule != RPL_RELAX_GSS99 && params->relax_rule != RPL_RELAX_BILATERAL) ||
        !(params->feature_sigma > 0 && params->feature_sigma < 1e6) ||
        params->gs_sweeps > RPL_CODEC_MAX_SWEEPS || !(params->gs_step > 0 && params->gs_step < 2) ||
        params->sweep_start >= RPL_START_COUNT || params->even_first > 1)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: bad subdivision parameters (rule %u, feature_sigma %g, %u sweeps, "
                        "step %g, start %u, even_first %u)",
                        params->relax_rule, params->feature_sigma, params->gs_sweeps,
                        params->gs_step, params->sweep_start, params->even_first);
    if (params->long_term_lag < -1 || params->long_term_lag == 1 ||
        params->long_term_lag > RPL_COEF_MAX_LAG)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: long_term_lag must be -1, 0 or 2..%d, not %d", RPL_COEF_MAX_LAG,
                        params->long_term_lag);
    if (params->latency == 1 || params->latency > RPL_ENCODER_MAX_LATENCY)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: latency must be 0 or 2..%d frames, not %u",
                        RPL_ENCODER_MAX_LATENCY, params->latency);
    if (params->metadata && strlen(params->metadata) > RPL_ENCODER_MAX_METADATA)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: metadata of %zu bytes (at most %d)", strlen(params->metadata),
                        RPL_ENCODER_MAX_METADATA);
    if (!(params->level_ratio > 0) || !(params->level_ratio <= 4))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: level_ratio must be in (0, 4], not %g", params->level_ratio);
    if (params->hierarchy > RPL_HIERARCHY_ADAPTIVE || params->teleport > 1 ||
        params->block_start > RPL_BLOCK_START_IFRAME || !(params->block_threshold >= 0) ||
        !(params->block_threshold < 1) || params->min_block < 1 || params->threads > 256 ||
        params->adapt_first_level > 64 ||
        params->block_start > RPL_BLOCK_START_IFRAME)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: bad hierarchy options (hierarchy %u, teleport %u, block start "
                        "%u, block threshold %g, min block %u, adapt first level %u, threads %u)",
                        params->hierarchy, params->teleport, params->block_start,
                        params->block_threshold, params->min_block, params->adapt_first_level,
                        params->threads);
    if (!(params->iframe_ratio > 0) || !(params->iframe_ratio <= 1))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: iframe_ratio must be in (0, 1], not %g", params->iframe_ratio);
    if (!(params->block_iframe_ratio > 0) || !(params->block_iframe_ratio <= 16))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "encode: block_iframe_ratio must be in (0, 16], not %g",
                        params->block_iframe_ratio);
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
    double d = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                    (hi[2] - lo[2]) * (hi[2] - lo[2]));
    *dgn = d > 0 && isfinite(d) ? d : 1.0; /* a single point: any step works */
    return RPL_OK;
}

/* The long-term lag the encoder uses on its own (params->long_term_lag -1): the lag L in
 * 2 .. 64 (and at most half the frames) minimising the mean distance between frame t and
 * frame t - L with each frame's centroid removed, if that is below a quarter of the same
 * distance at lag 1 (the motion loops: the previous cycle predicts far better than the
 * previous frame); else 0. Sampled on at most 256 vertices, so it costs little. */
uint32_t rpl_encode_loop_lag(const rpl_anim *a)
{
    const uint32_t nv = a->mesh.nverts, nf = a->nframes;
    const uint32_t maxl = nf / 2 < RPL_COEF_MAX_LAG ? nf / 2 : RPL_COEF_MAX_LAG;
    if (maxl < 2)
        return 0;
    const uint32_t stride = nv > 256 ? nv / 256 : 1;
    double *cen = malloc(sizeof(double) * 3 * nf);
    if (!cen)
        return 0;
    for (uint32_t f = 0; f < nf; f++) {
        double c[3] = {0, 0, 0};
        const float *x = a->frames + 3 * (size_t)nv * f;
        for (uint32_t v = 0; v < nv; v++)
            for (int k = 0; k < 3; k++)
                c[k] += x[3 * (size_t)v + k];
        for (int k = 0; k < 3; k++)
            cen[3 * f + k] = c[k] / nv;
    }
    double d1 = 0, best = 0;
    uint32_t lag = 0;
    for (uint32_t L = 1; L <= maxl; L++) {
        double sum = 0;
        uint64_t cnt = 0;
        for (uint32_t f = L; f < nf; f++) {
            const float *x = a->frames + 3 * (size_t)nv * f, *y = x - 3 * (size_t)nv * L;
            for (uint32_t v = 0; v < nv; v += stride) {
                double e = 0;
                for (int k = 0; k < 3; k++) {
                    double dd = ((double)x[3 * (size_t)v + k] - cen[3 * f + k]) -
                                ((double)y[3 * (size_t)v + k] - cen[3 * (f - L) + k]);
                    e += dd * dd;
                }
                sum += sqrt(e);
                cnt++;
            }
        }
        double m = cnt ? sum / (double)cnt : 0;
        if (L == 1)
            d1 = m;
        else if (lag == 0 || m < best) {
            best = m;
            lag = L;
        }
    }
    free(cen);
    return lag && best < 0.25 * d1 ? lag : 0;
}

/* Codes frame x into one FRAM chunk with the pyramid and quantiser the codec state picks;
 * the state then holds the decoder's reconstruction (s->c.recf). */
static int encode_frame(encoder_state *s, double dz, const float *x, uint64_t *clamped,
                        uint64_t *bytes, int *was_iframe, rpl_diag *diag, uint32_t f)
{
    const rpl_pyramid *pf;
    const rpl_quantizer *q;
    const int iframe = rpl_codec_frame(&s->c, &pf, &q);
    rpl_rc_enc_reset(&s->e);
    s->ce.rc = &s->e;
    s->ce.iframe = iframe;
    *was_iframe = iframe;
    *clamped += rpl_pyramid_analyze_banded(pf, &s->c.w, q, dz, x, rpl_coef_encode_band, &s->ce,
                                           s->c.qc, NULL);
    const uint8_t *buf;
    size_t fsize;
    int st = rpl_rc_enc_finish(&s->e, &buf, &fsize);
    if (st < 0 || (st = rpl_container_write_chunk(&s->cw, "FRAM", buf, fsize)) < 0)
        return st;
    *bytes = fsize + RPL_CHUNK_OVERHEAD;
    size_t bad = 0;
    rpl_diag fd;
    rpl_diag_clear(&fd);
    /* the reconstruction stays in the work's level-0 array */
    if ((st = rpl_codec_end_frame(&s->c, s->c.w.x[0], &bad, &fd)) < 0) {
        rpl_place at = RPL_NOWHERE;
        at.frame = f;
        if (st != RPL_ERR_FORMAT)
            return rpl_fail(diag, st, at, "encode: frame %u: %s", f, fd.message);
        /* the decoder would refuse the stream: so does the encoder */
        at.vertex = (int64_t)bad;
        return rpl_fail(diag, RPL_ERR_RANGE, at,
                        "encode: frame %u, vertex %zu: the reconstruction is not finite as a "
                        "float (coordinates too large)", f, bad);
    }
    return RPL_OK;
}

/* What the caller asked to see of frame f, once it is coded: its reconstruction, the state
 * hashes, progress. */
static void emit_frame(encoder_state *s, uint32_t f)
{
    const rpl_encoder_params *params = s->params;
    if (params->reconstruction)
        memcpy(params->reconstruction + 3 * (size_t)s->nv * f, s->c.recf,
               sizeof(float) * 3 * s->nv);
    if (params->state_hashes) {
        params->state_hashes[2 * (size_t)f] = s->c.coef_hash;
        params->state_hashes[2 * (size_t)f + 1] = s->c.frame_hash;
    }
    if (params->progress)
        params->progress(params->progress_user, f + 1, s->nf);
}

/* Codes the window of frames x[t] = a's frame f + t (t < the window's L) into one FRAM
 * chunk: band by band, each band of every frame of the window analysed from the frames'
 * reconstructed coarser levels (common/quant.h), then coded across the window
 * (encode/winenc.h); then each frame ends as any other (the state then holds its
 * reconstruction), the callers' per-frame outputs done by emit. */
static int encode_window(encoder_state *s, const rpl_anim *a, uint32_t f, uint64_t *clamped,
                         uint64_t *bytes, rpl_diag *diag)
{
    const rpl_pyramid *pf;
    const rpl_quantizer *q;
    uint32_t L = 0;
    rpl_codec_window(&s->c, &pf, &q, &L);
    const uint32_t nv = a->mesh.nverts, n = s->c.n;
    const size_t row = 3 * s->c.nc;
    rpl_rc_enc_reset(&s->e);
    s->we.rc = &s->e;
    const double *u[RPL_WIN_MAX];
    int32_t *out[RPL_WIN_MAX];
    for (uint32_t b = 0; b <= n; b++) {
        size_t count = 0;
        for (uint32_t t = 0; t < L; t++) {
            count = rpl_analysis_band_values(pf, &s->ww[t], q, a->frames + 3 * (size_t)nv * (f + t),
                                             b);
            u[t] = s->ww[t].tmp;
            out[t] = s->c.wbuf + row * t + 3 * s->c.m.band_start[b];
        }
        rpl_win_encode_band(&s->we, b, u, count, out);
        for (uint32_t t = 0; t < L; t++)
            *clamped += rpl_analysis_band_apply(pf, &s->ww[t], q, b, out[t]);
    }
    const uint8_t *buf;
    size_t fsize;
    int st = rpl_rc_enc_finish(&s->e, &buf, &fsize);
    if (st < 0 || (st = rpl_container_write_chunk(&s->cw, "FRAM", buf, fsize)) < 0)
        return st;
    *bytes = fsize + RPL_CHUNK_OVERHEAD;
    for (uint32_t t = 0; t < L; t++) {
        const rpl_pyramid *pt;
        const rpl_quantizer *qt;
        (void)rpl_codec_frame(&s->c, &pt, &qt); /* frame t's values from the window */
        size_t bad = 0;
        rpl_diag fd;
        rpl_diag_clear(&fd);
        if ((st = rpl_codec_end_frame(&s->c, s->ww[t].x[0], &bad, &fd)) < 0) {
            rpl_place at = RPL_NOWHERE;
            at.frame = f + t;
            if (st != RPL_ERR_FORMAT)
                return rpl_fail(diag, st, at, "encode: frame %u: %s", f + t, fd.message);
            at.vertex = (int64_t)bad;
            return rpl_fail(diag, RPL_ERR_RANGE, at,
                            "encode: frame %u, vertex %zu: the reconstruction is not finite as "
                            "a float (coordinates too large)", f + t, bad);
        }
        emit_frame(s, f + t);
    }
    return RPL_OK;
}

/* The BLCK payload of plan block pb (index b) after hierarchy `prev`: head, steps, then the
 * block's hierarchy (own) or the transition from prev (seamless). *tail_bytes: that part. */
static int write_blck(encoder_state *s, uint32_t b, const rpl_plan_block *pb,
                      const rpl_hierarchy *prev, const rpl_quantizer *q, uint32_t n,
                      uint64_t *tail_bytes)
{
    uint8_t *tail = NULL;
    size_t tsize = 0;
    int st = RPL_OK;
    if (pb->kind == RPL_BLCK_OWN)
        st = rpl_payload_hier_write(&pb->h, &tail, &tsize);
    else if (pb->kind == RPL_BLCK_SEAMLESS)
        st = rpl_transition_write(prev, &pb->h, &tail, &tsize);
    if (st < 0)
        return st;
    const size_t fixed = rpl_blck_size(s->h->nlevels, RPL_CODER_VERSION);
    uint8_t *blck = malloc(fixed + tsize);
    if (!blck) {
        free(tail);
        return RPL_ERR_NOMEM;
    }
    memset(blck, 0, RPL_BLCK_HEAD_SIZE);
    rpl_store_le32(blck, b);
    rpl_store_le32(blck + 4, pb->first_frame);
    rpl_store_le32(blck + 8, pb->frames);
    blck[12] = pb->kind;
    blck[13] = pb->kind == RPL_BLCK_SEAMLESS ? pb->weights : 0;
    rpl_store_f64(blck + RPL_BLCK_HEAD_SIZE, q->coarse_step);
    for (uint32_t k = 0; k < n; k++)
        rpl_store_f64(blck + RPL_BLCK_HEAD_SIZE + 8 * (1 + (size_t)k), q->step[k]);
    if (tsize)
        memcpy(blck + fixed, tail, tsize);
    free(tail);
    st = rpl_container_write_chunk(&s->cw, "BLCK", blck, fixed + tsize);
    free(blck);
    *tail_bytes = tsize;
    return st;
}

/* Block b of a plan, when the blocks before it end at frame `next` of nf: it starts there,
 * holds frames within the animation, block 0 is on the stream's hierarchy h0, and its own
 * hierarchy has h0's level sizes. */
static int block_ok(const rpl_plan_block *pb, uint32_t b, uint32_t next, uint32_t nf,
                    const rpl_hierarchy *h0)
{
    if (pb->first_frame != next || !pb->frames || pb->frames > nf - next ||
        (b == 0 && pb->kind != RPL_BLCK_STREAM) || pb->kind >= RPL_BLCK_KINDS ||
        pb->weights >= RPL_WEIGHTS_SOURCES)
        return 0;
    if (pb->kind == RPL_BLCK_STREAM)
        return 1;
    if (pb->h.nlevels != h0->nlevels)
        return 0;
    for (uint32_t k = 0; k < h0->nlevels; k++)
        if (pb->h.levels[k].nverts != h0->levels[k].nverts)
            return 0;
    return 1;
}

/* A caller's whole plan: every block as block_ok() says, every frame once. */
static int plan_ok(const rpl_block_plan *plan, const rpl_hierarchy *h0, uint32_t nf)
{
    if (!plan || !plan->nblocks || !plan->b)
        return 0;
    uint32_t f = 0;
    for (uint32_t b = 0; b < plan->nblocks; b++) {
        if (!block_ok(&plan->b[b], b, f, nf, h0))
            return 0;
        f += plan->b[b].frames;
    }
    return f == nf;
}

/* The block plan as the coder reads it: complete (static plan, a caller's plan), or filled
 * by the planner thread while the blocks are coded (adaptive with threads): the coder waits
 * for each block to be final. The plan's array never moves (blockplan.h), and a published
 * entry is never written again, so only `ready` and `done` need the lock. */
typedef struct plan_feed {
    rpl_block_plan plan;
    uint32_t ready;  /* blocks final */
    int done;        /* the planner ended (ready is then every block) */
    int status;      /* its result */
    rpl_diag diag;   /* its error */
    int threaded;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    /* the planner's inputs */
    const rpl_anim *a;
    const rpl_hierarchy *h0;
    uint32_t kint;
    const rpl_encoder_params *params;
} plan_feed;

static void feed_publish(void *user, uint32_t ready)
{
    plan_feed *f = user;
    if (!f->threaded) {
        f->ready = ready;
        return;
    }
    pthread_mutex_lock(&f->mu);
    f->ready = ready;
    pthread_cond_broadcast(&f->cv);
    pthread_mutex_unlock(&f->mu);
}

static void *planner_main(void *user)
{
    plan_feed *f = user;
    int st = rpl_block_plan_adaptive(&f->plan, f->a, f->h0, f->kint, f->params, feed_publish, f,
                                     &f->diag);
    pthread_mutex_lock(&f->mu);
    f->status = st;
    f->done = 1;
    pthread_cond_broadcast(&f->cv);
    pthread_mutex_unlock(&f->mu);
    return NULL;
}

/* Block b of the plan once it is final; NULL past the last block, or when planning failed
 * (*st then holds its error). */
static const rpl_plan_block *feed_get(plan_feed *f, uint32_t b, int *st)
{
    *st = RPL_OK;
    if (!f->threaded) {
        if (b < f->ready)
            return &f->plan.b[b];
        *st = f->status;
        return NULL;
    }
    pthread_mutex_lock(&f->mu);
    while (!f->done && f->ready <= b)
        pthread_cond_wait(&f->cv, &f->mu);
    const int ok = b < f->ready && (!f->done || f->status >= 0);
    *st = f->done && f->status < 0 ? f->status : RPL_OK;
    pthread_mutex_unlock(&f->mu);
    return ok ? &f->plan.b[b] : NULL;
}

static int encode_feed(const rpl_anim *a, const rpl_encoder_params *params, double dgn,
                       const rpl_hierarchy *h0, plan_feed *feed, uint8_t **out, size_t *size,
                       rpl_encode_stats *stats, rpl_diag *diag);

/* The number of threads `threads` asks for (0: the machine's cores). */
static uint32_t thread_count(uint32_t threads)
{
    if (threads)
        return threads;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (uint32_t)n : 1;
}

int rpl_encode_anim(const rpl_anim *a, const rpl_encoder_params *params, uint8_t **out,
                    size_t *size, rpl_encode_stats *stats, rpl_diag *diag)
{
    if (out)
        *out = NULL;
    if (size)
        *size = 0;
    if (params && rpl_ratectl_has_target(params)) /* rate control re-enters with the target off */
        return rpl_encode_rate_controlled(a, params, out, size, stats, diag);
    rpl_encoder_params defp;
    if (!params) {
        rpl_encoder_default_params(&defp);
        params = &defp;
    }
    if (!a || !out || !size)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: NULL argument");
    double dgn = 1.0;
    int st = check_input(a, params, &dgn, diag);
    if (st < 0)
        return st;
    const uint32_t nv = a->mesh.nverts, nt = a->mesh.ntris, nf = a->nframes;
    const uint32_t kint = params->keyframe_interval && params->keyframe_interval < nf
                              ? params->keyframe_interval
                              : nf;
    rpl_hierarchy h0;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    st = rpl_decimate(&h0, a->mesh.tris, nt, nv, a->frames, &dp, NULL, diag);
    if (st < 0)
        return st;
    plan_feed feed;
    memset(&feed, 0, sizeof feed);
    feed.a = a;
    feed.h0 = &h0;
    feed.kint = kint;
    feed.params = params;
    pthread_t planner;
    int started = 0;
    if (params->hierarchy != RPL_HIERARCHY_ADAPTIVE) {
        st = rpl_block_plan_static(&feed.plan, nf, kint);
        feed.ready = feed.plan.nblocks;
        feed.done = 1;
        feed.status = st;
    } else if (thread_count(params->threads) < 2) {
        st = rpl_block_plan_adaptive(&feed.plan, a, &h0, kint, params, feed_publish, &feed,
                                     diag);
        feed.done = 1;
        feed.status = st;
    } else {
        /* the planner runs ahead on a second thread; the bytes are the same */
        feed.threaded = 1;
        rpl_diag_clear(&feed.diag);
        if (pthread_mutex_init(&feed.mu, NULL))
            st = RPL_ERR_NOMEM;
        else if (pthread_cond_init(&feed.cv, NULL)) {
            pthread_mutex_destroy(&feed.mu);
            st = RPL_ERR_NOMEM;
        } else if (pthread_create(&planner, NULL, planner_main, &feed)) {
            pthread_cond_destroy(&feed.cv);
            pthread_mutex_destroy(&feed.mu);
            st = RPL_ERR_NOMEM;
        } else {
            started = 1;
        }
    }
    if (st >= 0)
        st = encode_feed(a, params, dgn, &h0, &feed, out, size, stats, diag);
    if (started) {
        pthread_join(planner, NULL);
        pthread_cond_destroy(&feed.cv);
        pthread_mutex_destroy(&feed.mu);
        if (feed.status < 0 && diag && feed.diag.code)
            *diag = feed.diag;
    }
    if (st >= 0 && stats) {
        stats->swaps = feed.plan.swaps;
        stats->rep_changes = feed.plan.rep_changes;
        stats->teleports = feed.plan.teleports;
    }
    rpl_block_plan_free(&feed.plan);
    rpl_hierarchy_free(&h0);
    return st;
}

int rpl_encode_planned(const rpl_anim *a, const rpl_encoder_params *params,
                       const rpl_hierarchy *h0, const rpl_block_plan *plan, uint8_t **out,
                       size_t *size, rpl_encode_stats *stats, rpl_diag *diag)
{
    if (out)
        *out = NULL;
    if (size)
        *size = 0;
    if (!a || !params || !h0 || !out || !size)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: NULL argument");
    double dgn = 1.0;
    int st = check_input(a, params, &dgn, diag);
    if (st < 0)
        return st;
    if (!plan_ok(plan, h0, a->nframes))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: a bad block plan");
    plan_feed feed;
    memset(&feed, 0, sizeof feed);
    feed.plan = *plan; /* borrowed: not freed here */
    feed.ready = plan->nblocks;
    feed.done = 1;
    return encode_feed(a, params, dgn, h0, &feed, out, size, stats, diag);
}

/* The encode proper, on a checked animation (check_input() gave its diagonal dgn). */
static int encode_feed(const rpl_anim *a, const rpl_encoder_params *params, double dgn,
                       const rpl_hierarchy *h0, plan_feed *feed, uint8_t **out, size_t *size,
                       rpl_encode_stats *stats, rpl_diag *diag)
{
    if (out)
        *out = NULL;
    if (size)
        *size = 0;
    int st = RPL_OK;
    const double rel = params->rel_step;
    const uint32_t nv = a->mesh.nverts, nt = a->mesh.ntris, nf = a->nframes;
    uint32_t nblocks = 0;

    encoder_state S;
    memset(&S, 0, sizeof S);
    encoder_state *s = &S;
    s->h = h0;
    rpl_container_writer_init(&s->cw);
    rpl_rc_enc_init(&s->e);
    uint64_t clamped = 0, iframe_bytes = 0, iframes_bytes = 0, transition_bytes = 0;
    size_t mesh_bytes = 0, hier_bytes = 0;
    uint32_t ra_blocks = 0;

    const uint32_t lag = params->long_term_lag >= 0 ? (uint32_t)params->long_term_lag
                                                    : rpl_encode_loop_lag(a);
    /* the window: the latency, at most the lag when there is one (the long-term prediction
     * of a window needs the lag frames before it) */
    const uint32_t window = lag >= 2 && lag < params->latency ? lag : params->latency;
    s->params = params;
    s->nv = nv;
    s->nf = nf;
    const double iratio = params->iframe_ratio, tratio = params->tangent_ratio;
    const double dz = 0.2;
    const uint32_t kint = params->keyframe_interval && params->keyframe_interval < nf
                              ? params->keyframe_interval
                              : 0;
    /* the coder block first: the codec state the decoder will run is configured from it */
    rpl_coder_block cb = {.version = RPL_CODER_VERSION, .rel_step = rel, .iframe_ratio = iratio,
                          .tangent_ratio = tratio, .deadzone = dz,
                          .gs_sweeps = (uint8_t)params->gs_sweeps,
                          .relax_rule = (uint8_t)params->relax_rule,
                          .iframe_rule = (uint8_t)RPL_RELAX_UNIFORM,
                          .start = (uint8_t)params->sweep_start,
                          .even_first = params->even_first, .gs_step = params->gs_step,
                          .feature_sigma = params->feature_sigma,
                          .keyframe_interval = kint, .blocks = 0,
                          .long_lag = (uint16_t)lag,
                          .block_iframe_ratio = params->block_iframe_ratio,
                          .window = (uint8_t)window};
    rpl_codec_config cfg;
    rpl_codec_config_from_block(&cfg, &cb);
    cfg.keep_frames = 1; /* speed: each local frame computed once per analysis */
    cfg.check = 0;       /* the encoder's hierarchies are valid by construction */
    if ((st = rpl_codec_init(&s->c, &cfg, s->h, diag)) < 0)
        goto done;
    rpl_coef_encoder_init(&s->ce, &s->c.m, params->rdo_lambda, params->max_deviation);
    if (window) {
        /* a work per frame of the window (every pyramid of the stream has HIER's level
         * sizes: the geometry-free one sizes them) */
        if ((st = rpl_win_encoder_init(&s->we, &s->c.wm, &s->c.m, params->rdo_lambda,
                                       params->max_deviation)) < 0 ||
            !(s->ww = calloc(window, sizeof *s->ww))) {
            st = RPL_ERR_NOMEM;
            goto done;
        }
        for (; s->nww < window; s->nww++)
            if ((st = rpl_pyramid_work_init(&s->ww[s->nww], &s->c.pu)) < 0 ||
                (st = rpl_pyramid_work_add_frames(&s->ww[s->nww], &s->c.pu)) < 0) {
                rpl_pyramid_work_free(&s->ww[s->nww]);
                goto done;
            }
    }
    if ((st = rpl_payload_mesh_write(a->mesh.tris, nt, nv, &s->mesh_pl, &mesh_bytes)) < 0 ||
        (st = rpl_payload_hier_write(s->h, &s->hier_pl, &hier_bytes)) < 0)
        goto done;

    const uint32_t n = s->h->nlevels - 1;
    double steps[RPL_HIER_MAX_LEVELS], isteps[RPL_HIER_MAX_LEVELS];
    for (uint32_t k = 0; k < n; k++) {
        steps[k] = rel * dgn * pow(params->level_ratio, (double)k); /* finest: rel * dgn */
        isteps[k] = iratio * steps[k];
    }
    /* the coarsest positions: half the coarsest detail step (one level: half the step) */
    const double cstep = (getenv("RPL_X_CSTEP") ? atof(getenv("RPL_X_CSTEP")) : 0.5) * (n ? steps[n - 1] : rel * dgn);
    rpl_quantizer q = {.coarse_step = cstep, .step = steps, .tangent_ratio = tratio};
    rpl_quantizer qi = {.coarse_step = iratio * q.coarse_step, .step = isteps,
                        .tangent_ratio = tratio};
    if (rpl_quantizer_check(&s->c.pu, &q) < 0 || rpl_quantizer_check(&s->c.pu, &qi) < 0) {
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "encode: step %g of a diagonal %g gives unusable steps", rel, dgn);
        goto done;
    }
    s->blocks = calloc(nf, sizeof *s->blocks); /* at most a block per frame */
    if (!s->blocks) {
        st = RPL_ERR_NOMEM;
        goto done;
    }

    /* header, MESH, HIER, (meta), then the blocks; INDX goes in before the blocks once their
     * number and offsets are known (the plan may still be growing while they are coded).
     * The coder block's block count is written then too. */
    uint8_t cbytes[RPL_CODER_BLOCK_SIZE]; /* v4's */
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
    if ((st = rpl_container_write_header(&s->cw, &hd)) < 0)
        goto done;
    size_t header_bytes = s->cw.size;
    if ((st = rpl_container_write_chunk(&s->cw, "MESH", s->mesh_pl, mesh_bytes)) < 0 ||
        (st = rpl_container_write_chunk(&s->cw, "HIER", s->hier_pl, hier_bytes)) < 0)
        goto done;
    if (params->metadata && *params->metadata &&
        (st = rpl_container_write_chunk(&s->cw, "meta", params->metadata,
                                        strlen(params->metadata))) < 0)
        goto done;
    const size_t indx_at = s->cw.size;

    uint32_t next = 0; /* the first frame of the next block */
    const rpl_hierarchy *prev_h = s->h; /* the hierarchy of the block before */
    for (uint32_t b = 0;; b++) {
        const rpl_plan_block *pb = feed_get(feed, b, &st);
        if (!pb) {
            if (st >= 0 && next != nf)
                st = RPL_ERR_INVALID_ARG;
            if (st < 0)
                goto done;
            break;
        }
        if (!block_ok(pb, b, next, nf, h0)) {
            st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: a bad block plan");
            goto done;
        }
        next += pb->frames;
        nblocks = b + 1;
        const uint32_t f0 = pb->first_frame, cnt = pb->frames;
        const int seamless = pb->kind == RPL_BLCK_SEAMLESS;
        s->blocks[b] = (rpl_block_entry){f0, cnt, s->cw.size - indx_at, pb->kind};
        uint64_t tb = 0;
        if ((st = write_blck(s, b, pb, prev_h, &q, n, &tb)) < 0)
            goto done;
        transition_bytes += tb;
        rpl_diag bd;
        rpl_diag_clear(&bd);
        st = rpl_codec_begin_block(&s->c, pb->kind, pb->weights,
                                   pb->kind == RPL_BLCK_STREAM ? NULL : &pb->h, NULL, q.coarse_step,
                                   steps, cnt, b == 0, &bd);
        if (st < 0) {
            rpl_fail(diag, st, RPL_NOWHERE, "encode: block %u: %s", b, bd.message);
            goto done;
        }
        prev_h = s->c.cur;
        ra_blocks += !seamless;
        for (uint32_t f = f0; f < f0 + cnt;) {
            const float *x = a->frames + 3 * (size_t)nv * f;
            uint64_t fb = 0;
            int iframe = 0;
            const uint32_t wl = rpl_codec_chunk_frames(&s->c);
            if (wl) { /* a window of wl frames */
                if ((st = encode_window(s, a, f, &clamped, &fb, diag)) < 0)
                    goto done;
                f += wl;
                continue;
            }
            if ((st = encode_frame(s, dz, x, &clamped, &fb, &iframe, diag, f)) < 0)
                goto done;
            emit_frame(s, f);
            if (f == 0)
                iframe_bytes = fb;
            if (iframe)
                iframes_bytes += fb;
            f++;
        }
        if (params->block_report) {
            rpl_block_report r = {
                .index = b, .first_frame = f0, .frames = cnt,
                .random_access = !seamless, .own_hierarchy = pb->kind != RPL_BLCK_STREAM,
                .swaps = pb->swaps, .rep_changes = pb->rep_changes, .teleports = pb->teleports,
                .hierarchy_bytes = tb, .bytes = s->cw.size - indx_at - s->blocks[b].offset};
            params->block_report(params->block_report_user, &r);
        }
    }
    /* the index: block offsets were taken relative to where it goes */
    const size_t indx_size = rpl_indx_size(nblocks);
    if (!(s->indx = calloc(indx_size, 1))) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    for (uint32_t b = 0; b < nblocks; b++) {
        uint8_t *e = s->indx + 4 + RPL_INDX_ENTRY_SIZE * (size_t)b;
        rpl_store_le32(e, s->blocks[b].first_frame);
        rpl_store_le32(e + 4, s->blocks[b].frames |
                                  (s->blocks[b].kind == RPL_BLCK_SEAMLESS ? RPL_INDX_CONTINUES : 0));
        rpl_store_le64(e + 8, indx_at + RPL_CHUNK_OVERHEAD + indx_size + s->blocks[b].offset);
    }
    rpl_store_le32(s->indx, nblocks);
    cb.blocks = nblocks;
    rpl_coder_block_write(&cb, cbytes);
    if ((st = rpl_container_insert_chunk(&s->cw, indx_at, "INDX", s->indx, indx_size)) < 0 ||
        (st = rpl_container_patch_header_coder(&s->cw, cbytes, RPL_CODER_BLOCK_SIZE)) < 0 ||
        (st = rpl_container_write_end(&s->cw)) < 0)
        goto done;
    size_t total = 0;
    *out = rpl_container_writer_take(&s->cw, &total);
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
        stats->meta_bytes = params->metadata && *params->metadata
                                ? strlen(params->metadata) + RPL_CHUNK_OVERHEAD
                                : 0;
        stats->coef_bytes = total - header_bytes - stats->mesh_bytes - stats->hierarchy_bytes -
                            stats->meta_bytes - RPL_CHUNK_OVERHEAD;
        stats->iframe_bytes = iframe_bytes;
        stats->levels = s->h->nlevels;
        stats->clamped = clamped;
        stats->diagonal = dgn;
        stats->max_error_bound = error_bound(&q, n, params->max_deviation);
        double ib = error_bound(&qi, n, params->max_deviation);
        if (ib > stats->max_error_bound)
            stats->max_error_bound = ib;
        stats->blocks = nblocks;
        stats->random_access_blocks = ra_blocks;
        stats->transition_bytes = transition_bytes;
        stats->iframes_bytes = iframes_bytes;
        stats->intra_bands = s->ce.bands[RPL_COEF_INTRA] + s->we.bands[RPL_COEF_INTRA];
        stats->delta_bands = s->ce.bands[RPL_COEF_DELTA] + s->we.bands[RPL_COEF_DELTA];
        stats->linear_bands = s->ce.bands[RPL_COEF_LINEAR] + s->we.bands[RPL_COEF_LINEAR];
        stats->long_bands = s->ce.bands[RPL_COEF_LONG] + s->we.bands[RPL_COEF_LONG];
        stats->long_term_lag = lag;
        stats->window = window;
    }
done:
    if (st < 0 && diag && diag->code == 0)
        rpl_fail(diag, st, RPL_NOWHERE, "encode: %s", rpl_strerror(st));
    encoder_state_free(s);
    return st;
}
