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
#include "common/fraction.h"
#include "common/params.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "common/wintransform.h"
#include "encode/blockcode.h"
#include "encode/blockplan.h"
#include "encode/coefenc.h"
#include "encode/container_write.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"
#include "encode/payload_write.h"
#include "encode/rangeenc.h"
#include "encode/ratecontrol.h"
#include "encode/steps.h"
#include "encode/stream_anim.h"

void rpl_encoder_params_init(rpl_encoder_params *p, uint32_t layout)
{
    if (!p)
        return;
    if (!rpl_params_layout_known(layout, RPL_ENCODER_PARAMS_LAYOUT)) {
        p->layout = layout; /* only the stamp (in every layout): the encode says why */
        return;
    }
    memset(p, 0, sizeof *p);
    p->layout = layout;
    p->rel_step = 1e-3;
    p->rdo_lambda = RPL_ENCODER_DEFAULT_LAMBDA;
    p->max_deviation = RPL_ENCODER_DEFAULT_MAX_DEVIATION;
    p->tangent_ratio = RPL_ENCODER_DEFAULT_TANGENT_RATIO;
    p->iframe_ratio = RPL_ENCODER_DEFAULT_IFRAME_RATIO;
    p->block_iframe_ratio = RPL_ENCODER_DEFAULT_BLOCK_IFRAME_RATIO;
    p->level_ratio = RPL_ENCODER_DEFAULT_LEVEL_RATIO;
    p->relax_rule = RPL_RELAX_BILATERAL;
    p->feature_sigma = RPL_RELAX_DEFAULT_FEATURE_SIGMA;
    p->gs_sweeps = RPL_ENCODER_DEFAULT_SWEEPS;
    p->gs_step = 1.3;
    p->sweep_start = RPL_START_EVEN_MEAN;
    p->even_first = 1;
    p->long_term_lag = -1;
    p->latency = RPL_ENCODER_DEFAULT_LATENCY;
    p->window_search = 1;
    p->window_basis = RPL_ENCODER_DEFAULT_WINDOW_BASIS;
    p->window_basis_detail = RPL_ENCODER_DEFAULT_WINDOW_BASIS_DETAIL;
    p->shape_alpha4 = RPL_ENCODER_DEFAULT_SHAPE_ALPHA4;
    p->window_ctx = RPL_ENCODER_DEFAULT_WINDOW_CTX;
    p->hierarchy = RPL_HIERARCHY_AUTO;
    p->mesh_order = RPL_MESH_ORDER_AUTO;
    p->teleport = 1;
    p->block_start = RPL_BLOCK_START_SEAMLESS;
    p->block_threshold = RPL_ENCODER_DEFAULT_BLOCK_THRESHOLD;
    p->min_block = 20;
    p->adapt_first_level = 1;
    p->block_trial = 1;
    p->trial_frames = 20;
    p->threads = 1;
    rpl_limits_default(&p->limits);
}

/* Level k of h's odd vertices (increasing, as the pyramids list them: common/pyramid.c) into
 * odd, their count returned. */
static uint32_t level_odd(const rpl_hierarchy *h, uint32_t k, uint32_t *odd)
{
    uint32_t nodd = 0;
    for (uint32_t v = 0; v < h->levels[k].nverts; v++)
        if (!rpl_hierarchy_is_even(h, k + 1, v))
            odd[nodd++] = v;
    return nodd;
}

/* The coefficient of variation (standard deviation over mean) of the positive entries of
 * len[0 .. n-1]; 0 when fewer than two are positive. sqrt only (no libm beyond it). */
static double variation(const double *len, uint32_t n)
{
    double s = 0, s2 = 0;
    uint32_t m = 0;
    for (uint32_t i = 0; i < n; i++)
        if (len[i] > 0) {
            s += len[i];
            s2 += len[i] * len[i];
            m++;
        }
    if (m < 2 || !(s > 0))
        return 0.0;
    const double mean = s / m, var = s2 / m - mean * mean;
    return var > 0 ? sqrt(var) / mean : 0.0;
}

int rpl_encode_shape(const rpl_encoder_params *p, const rpl_hierarchy *h, const float *frame0,
                     rpl_shape *sh, double *gain)
{
    const uint32_t n = h->nlevels ? h->nlevels - 1 : 0; /* detail levels */
    memset(sh, 0, sizeof *sh);
    for (uint32_t k = 0; k < n; k++)
        gain[k] = 1.0;
    if (!p->shape_alpha4 || !n)
        return RPL_OK;
    const int automatic = p->shape_alpha4 == RPL_ENCODER_SHAPE_AUTO;
    sh->alpha4 = (uint8_t)(automatic ? RPL_ENCODER_SHAPE_AUTO_ALPHA4 : p->shape_alpha4);
    sh->clamp = RPL_ENCODER_SHAPE_CLAMP;
    sh->tangent = RPL_ENCODER_SHAPE_TANGENT;
    sh->levels = RPL_ENCODER_SHAPE_LEVELS;
    if (!automatic)
        return RPL_OK; /* as asked: the level steps as planned */
    const uint32_t nv0 = h->levels[0].nverts;
    uint32_t *odd = malloc(sizeof(uint32_t) * (nv0 ? nv0 : 1));
    double *pos = malloc(sizeof(double) * 3 * (nv0 ? nv0 : 1));
    double *buf = malloc(sizeof(double) * (nv0 ? nv0 : 1));
    int st = odd && pos && buf ? RPL_OK : RPL_ERR_NOMEM;
    for (uint32_t k = 0; st >= 0 && k < n && rpl_shape_level(sh, k); k++) {
        const rpl_level *L = &h->levels[k];
        rpl_topology T;
        if ((st = rpl_topology_build(&T, NULL, L->tris, L->ntris, L->nverts, NULL)) < 0)
            break;
        for (uint32_t v = 0; v < L->nverts; v++)
            for (int c = 0; c < 3; c++)
                pos[3 * (size_t)v + c] = frame0[3 * (size_t)L->vid[v] + c];
        const uint32_t nodd = level_odd(h, k, odd);
        if (k == 0) {
            rpl_shape_lengths(&T, pos, odd, nodd, buf);
            if (variation(buf, nodd) < RPL_ENCODER_SHAPE_MIN_VARIATION) {
                rpl_topology_free(&T);
                memset(sh, 0, sizeof *sh); /* uniform lengths: nothing to shape */
                break;
            }
        }
        rpl_shape_scales(sh, &T, pos, odd, nodd, buf);
        rpl_topology_free(&T);
        double sum = 0;
        for (uint32_t i = 0; i < nodd; i++)
            sum += buf[i];
        if (nodd)
            gain[k] = sum / (double)nodd;
    }
    free(odd);
    free(pos);
    free(buf);
    if (st < 0) {
        memset(sh, 0, sizeof *sh);
        for (uint32_t k = 0; k < n; k++)
            gain[k] = 1.0;
    }
    return st;
}

/* The closed-loop error bound of quantiser q (common/quant.h) when every coefficient is off
 * by at most dev steps (encode/coefenc.h), the detail levels' steps shaped by sh (each
 * vertex's at most sh->clamp times its level's). */
static double error_bound(const rpl_quantizer *q, uint32_t n, double dev, const rpl_shape *sh)
{
    double b = dev * sqrt(3.0) * q->coarse_step;
    for (uint32_t k = 0; k < n; k++) {
        const double g = rpl_shape_level(sh, k) ? (double)sh->clamp : 1.0;
        double s = q->step[k] * g, t = q->tangent_ratio * q->step[k] * (sh->tangent ? g : 1.0);
        double e = dev * sqrt(s * s + 2 * t * t);
        if (e > b)
            b = e;
    }
    return b;
}

/* Everything the encoder allocates, freed in one place. */
typedef struct encoder_state {
    const rpl_hierarchy *h; /* the stream's (HIER) hierarchy, borrowed */
    rpl_container_writer cw;
    rpl_block_coder bc;     /* the blocks and frames */
    uint8_t *mesh_pl, *hier_pl, *indx;
    rpl_sizes sizes;        /* the size announcement: every pyramid the coding built */
} encoder_state;

static void encoder_state_free(encoder_state *s)
{
    rpl_container_writer_free(&s->cw);
    rpl_block_coder_free(&s->bc);
    free(s->mesh_pl);
    free(s->hier_pl);
    free(s->indx);
}

/* What the steps depend on (check_input() measures it). */
typedef struct extent {
    double diagonal; /* of the bounding box of every frame; 1 when it is 0 (one point) */
    double max_abs;  /* the largest |coordinate| */
} extent;

/* Checks the animation (the parameters are rpl_encoder_params_check()'s); *ext receives its
 * extent. */
static int check_input(const rpl_anim *a, const rpl_encoder_params *params, extent *ext,
                       rpl_diag *diag)
{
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
    /* (comparisons, not fmin() / fmax(): the same extremes of finite values, bar the sign of
     * a zero, which neither the diagonal nor max_abs sees) */
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t j = 0; j < (size_t)nv * nf; j++)
        for (int k = 0; k < 3; k++) {
            const float x = a->frames[3 * j + (size_t)k];
            if (!isfinite(x)) {
                rpl_place at = RPL_NOWHERE;
                at.frame = (int64_t)(j / nv);
                at.vertex = (int64_t)(j % nv);
                return rpl_fail(diag, RPL_ERR_NONFINITE, at,
                                "encode: frame %lld, vertex %lld: coordinate is not finite",
                                (long long)at.frame, (long long)at.vertex);
            }
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
        }
    /* in double: the extent of float coordinates is finite (at most 2 FLT_MAX per axis) */
    double d = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                    (hi[2] - lo[2]) * (hi[2] - lo[2]));
    ext->diagonal = d > 0 && isfinite(d) ? d : 1.0; /* a single point: any step works */
    ext->max_abs = 0;
    for (int k = 0; k < 3; k++)
        ext->max_abs = fmax(ext->max_abs, fmax(fabs(lo[k]), fabs(hi[k])));
    return RPL_OK;
}

/* RPL_HIERARCHY_AUTO's choice (params->long_term_lag resolved): the adaptive hierarchy when
 * it can propose a block start that may pay, i.e. the motion does not loop (a block start
 * would discard the long-term history: the plan makes none, docs/adapt.md) and a
 * random-access block (the whole sequence without a keyframe interval) has room for two
 * blocks of min_block frames; else the static one, which then costs no adaptation. Only
 * with trials (block_trial): a proposed start is then taken only when it codes in fewer
 * bytes, and random-access blocks keep the stream's hierarchy. */
uint8_t rpl_encode_auto_hierarchy(const rpl_anim *a, const rpl_encoder_params *params)
{
    const uint64_t need = 2 * (uint64_t)params->min_block;
    const uint32_t span = params->keyframe_interval && params->keyframe_interval < a->nframes
                              ? params->keyframe_interval
                              : a->nframes;
    return params->long_term_lag == 0 && span >= need && params->block_trial
               ? RPL_HIERARCHY_ADAPTIVE
               : RPL_HIERARCHY_STATIC;
}

/* The tests' switch (encoder_internal.h): 0 is the default. */
static unsigned g_window_version;

void rpl_encode_set_window_version(unsigned version)
{
    g_window_version = version == 5 ? version : 0;
}

unsigned rpl_encode_window_version(void)
{
    return g_window_version ? g_window_version : RPL_CODER_VERSION_V6;
}

/* The sum s plus sqrt(|a_i - b_i|^2) for the n sampled vertices i in order (a, b: a frame's
 * centred samples, x values then y then z; each squared distance (dx dx + dy dy) + dz dz). */
static double lag_terms_c(const double *a, const double *b, uint32_t n, double s)
{
    for (uint32_t i = 0; i < n; i++) {
        const double dx = a[i] - b[i], dy = a[n + i] - b[n + i], dz = a[2 * n + i] - b[2 * n + i];
        s += sqrt(dx * dx + dy * dy + dz * dz);
    }
    return s;
}

#if RPL_KERNELS_AVX2
#include <immintrin.h>

/* lag_terms_c() four samples at a time: the same differences, squares, sums and square roots
 * lane by lane, and the roots added to s one at a time in the samples' order. */
__attribute__((target("avx2"))) static double lag_terms_avx2(const double *a, const double *b,
                                                            uint32_t n, double s)
{
    uint32_t i = 0;
    for (; i + 4 <= n; i += 4) {
        const __m256d dx = _mm256_sub_pd(_mm256_loadu_pd(a + i), _mm256_loadu_pd(b + i));
        const __m256d dy = _mm256_sub_pd(_mm256_loadu_pd(a + n + i), _mm256_loadu_pd(b + n + i));
        const __m256d dz =
            _mm256_sub_pd(_mm256_loadu_pd(a + 2 * n + i), _mm256_loadu_pd(b + 2 * n + i));
        const __m256d e = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
        double r[4];
        _mm256_storeu_pd(r, _mm256_sqrt_pd(e));
        s += r[0];
        s += r[1];
        s += r[2];
        s += r[3];
    }
    for (; i < n; i++) {
        const double dx = a[i] - b[i], dy = a[n + i] - b[n + i], dz = a[2 * n + i] - b[2 * n + i];
        s += sqrt(dx * dx + dy * dy + dz * dz);
    }
    return s;
}
#endif

int rpl_encode_loop_lag_means(const rpl_anim *a, unsigned flags,
                              double *means)
{
    const uint32_t nv = a->mesh.nverts, nf = a->nframes;
    const uint32_t maxl = nf / 2 < RPL_COEF_MAX_LAG ? nf / 2 : RPL_COEF_MAX_LAG;
    for (uint32_t L = 0; L <= RPL_COEF_MAX_LAG; L++)
        means[L] = 0;
    if (maxl < 2)
        return 0;
    const uint32_t stride = nv > 256 ? nv / 256 : 1;
    const uint32_t ns = (nv + stride - 1) / stride; /* the samples v = 0, stride, ... < nv */
    double (*terms)(const double *, const double *, uint32_t, double) = lag_terms_c;
#if RPL_KERNELS_AVX2
    if (flags & rpl_cpu_flags() & RPL_CPU_AVX2)
        terms = lag_terms_avx2;
#endif
    (void)flags;
    /* the last maxl + 1 frames' centred samples (a ring: frame f in slot f % (maxl + 1)) */
    const uint32_t nring = maxl + 1;
    double *ring = malloc(sizeof(double) * 3 * (size_t)ns * nring);
    if (!ring)
        return -1;
    double sum[RPL_COEF_MAX_LAG + 1] = {0};
    for (uint32_t f = 0; f < nf; f++) {
        double c[3] = {0, 0, 0};
        const float *x = a->frames + 3 * (size_t)nv * f;
        for (uint32_t v = 0; v < nv; v++)
            for (int k = 0; k < 3; k++)
                c[k] += x[3 * (size_t)v + k];
        double *r = ring + 3 * (size_t)ns * (f % nring);
        for (int k = 0; k < 3; k++) {
            const double cen = c[k] / nv;
            for (uint32_t i = 0; i < ns; i++)
                r[(size_t)k * ns + i] = (double)x[3 * (size_t)i * stride + k] - cen;
        }
        /* each lag's sum takes its terms in the order of f, then of the samples */
        for (uint32_t L = 1; L <= maxl && L <= f; L++)
            sum[L] = terms(r, ring + 3 * (size_t)ns * ((f - L) % nring), ns, sum[L]);
    }
    free(ring);
    for (uint32_t L = 1; L <= maxl; L++) {
        const uint64_t cnt = (uint64_t)(nf - L) * ns;
        means[L] = cnt ? sum[L] / (double)cnt : 0;
    }
    return (int)maxl;
}

/* The long-term lag the encoder uses on its own (params->long_term_lag -1): the lag L in
 * 2 .. 64 (and at most half the frames) minimising the mean distance between frame t and
 * frame t - L with each frame's centroid removed, if that is below a quarter of the same
 * distance at lag 1 (the motion loops: the previous cycle predicts far better than the
 * previous frame); else 0. Sampled on at most 256 vertices (about: every (nv / 256)-th), so
 * it costs little: the frames' centred samples are made once (a ring of the last 65 frames'),
 * the means by rpl_encode_loop_lag_means(). */
uint32_t rpl_encode_loop_lag(const rpl_anim *a)
{
    double m[RPL_COEF_MAX_LAG + 1];
    const int maxl = rpl_encode_loop_lag_means(a, RPL_CPU_ALL, m);
    if (maxl < 2)
        return 0;
    const double d1 = m[1];
    double best = 0;
    uint32_t lag = 0;
    for (uint32_t L = 2; L <= (uint32_t)maxl; L++)
        if (lag == 0 || m[L] < best) {
            best = m[L];
            lag = L;
        }
    return lag && best < 0.25 * d1 ? lag : 0;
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

static int encode_feed(const rpl_anim *a, const rpl_encoder_params *params, const extent *ext,
                       const rpl_hierarchy *h0, plan_feed *feed, const uint8_t *mesh_pl,
                       size_t mesh_n, uint8_t **out, size_t *size, rpl_encode_stats *stats,
                       rpl_diag *diag);

static int encode_stream(const rpl_anim *a, const rpl_encoder_params *params, const extent *ext,
                         const uint8_t *mesh_pl, size_t mesh_n, uint8_t **out, size_t *size,
                         rpl_encode_stats *stats, rpl_diag *diag);

/* The first frame after f where a random-access block starts (the block coder's trials stop
 * there): from the plan when it is complete, else every kint frames (the adaptive plan's
 * random-access points). */
static uint32_t feed_next_ra(void *user, uint32_t f)
{
    const plan_feed *fd = user;
    const uint32_t nf = fd->a->nframes;
    if (!fd->threaded) {
        for (uint32_t b = 0; b < fd->plan.nblocks; b++)
            if (fd->plan.b[b].first_frame > f && fd->plan.b[b].kind != RPL_BLCK_SEAMLESS)
                return fd->plan.b[b].first_frame;
        return nf;
    }
    const uint64_t r = ((uint64_t)f / fd->kint + 1) * fd->kint;
    return r < nf ? (uint32_t)r : nf;
}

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
    if (params) { /* the defaults pass: only a caller's params are checked */
        int st = rpl_encoder_params_check(params, diag);
        if (st < 0)
            return st;
    }
    if (params && rpl_ratectl_has_target(params)) /* rate control re-enters with the target off */
        return rpl_encode_rate_controlled(a, params, out, size, stats, diag);
    rpl_encoder_params defp;
    if (!params) {
        rpl_encoder_default_params(&defp);
        params = &defp;
    }
    if (!a || !out || !size)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: NULL argument");
    extent ext;
    int st = check_input(a, params, &ext, diag);
    if (st < 0)
        return st;
    /* everything after MESH is coded on what the decoder gets from it */
    rpl_stream_anim sa;
    if ((st = rpl_stream_anim_build(&sa, a, params->mesh_order)) < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: the MESH payload: %s",
                        rpl_strerror(st));
    rpl_encoder_params ps = *params;
    float *recon = NULL; /* renumbered: the reconstruction in the stream's order */
    if (params->reconstruction && sa.vertex_ids) {
        recon = malloc(sizeof(float) * 3 * (size_t)a->mesh.nverts * a->nframes);
        if (!recon) {
            rpl_stream_anim_free(&sa);
            return RPL_ERR_NOMEM;
        }
        ps.reconstruction = recon;
    }
    st = encode_stream(&sa.anim, &ps, &ext, sa.payload, sa.size, out, size, stats, diag);
    if (st >= 0 && recon)
        rpl_stream_anim_to_input(&sa, recon, params->reconstruction, a->nframes);
    free(recon);
    rpl_stream_anim_free(&sa);
    return st;
}

/* rpl_encode_anim() on the animation in the stream's order (its MESH payload mesh_pl; the
 * extent ext of the input's, which renumbering does not change). */
static int encode_stream(const rpl_anim *a, const rpl_encoder_params *params, const extent *ext,
                         const uint8_t *mesh_pl, size_t mesh_n, uint8_t **out, size_t *size,
                         rpl_encode_stats *stats, rpl_diag *diag)
{
    int st = RPL_OK;
    /* the loop's lag found once, for the planner and the coder */
    rpl_encoder_params resolved = *params;
    if (resolved.long_term_lag < 0)
        resolved.long_term_lag = (int32_t)rpl_encode_loop_lag(a);
    if (resolved.hierarchy == RPL_HIERARCHY_AUTO)
        resolved.hierarchy = rpl_encode_auto_hierarchy(a, &resolved);
    params = &resolved;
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
        st = encode_feed(a, params, ext, &h0, &feed, mesh_pl, mesh_n, out, size, stats, diag);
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
    extent ext;
    int st = check_input(a, params, &ext, diag);
    if (st < 0)
        return st;
    if (!plan_ok(plan, h0, a->nframes))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: a bad block plan");
    plan_feed feed;
    memset(&feed, 0, sizeof feed);
    feed.plan = *plan; /* borrowed: not freed here */
    feed.a = a;
    feed.kint = a->nframes;
    feed.ready = plan->nblocks;
    feed.done = 1;
    return encode_feed(a, params, &ext, h0, &feed, NULL, 0, out, size, stats, diag);
}

/* The encode proper, on a checked animation (check_input() gave its extent ext) in the
 * stream's order, whose MESH payload is mesh_pl (borrowed; NULL: a's connectivity, kept). */
static int encode_feed(const rpl_anim *a, const rpl_encoder_params *params, const extent *ext,
                       const rpl_hierarchy *h0, plan_feed *feed, const uint8_t *mesh_pl,
                       size_t mesh_n, uint8_t **out, size_t *size, rpl_encode_stats *stats,
                       rpl_diag *diag)
{
    if (out)
        *out = NULL;
    if (size)
        *size = 0;
    int st = RPL_OK;
    const double rel = params->rel_step;
    const uint32_t nv = a->mesh.nverts, nt = a->mesh.ntris, nf = a->nframes;

    encoder_state S;
    memset(&S, 0, sizeof S);
    encoder_state *s = &S;
    s->h = h0;
    rpl_container_writer_init(&s->cw);
    size_t mesh_bytes = 0, hier_bytes = 0;

    const uint32_t lag = params->long_term_lag >= 0 ? (uint32_t)params->long_term_lag
                                                    : rpl_encode_loop_lag(a);
    /* the window: the latency, at most the lag when there is one (the long-term prediction
     * of a window needs the lag frames before it) */
    uint32_t window = lag >= 2 && lag < params->latency ? lag : params->latency;
    const double tratio = params->tangent_ratio, bratio = params->block_iframe_ratio;
    const double dz = 0.2;
    const uint32_t kint = params->keyframe_interval && params->keyframe_interval < nf
                              ? params->keyframe_interval
                              : 0;
    /* the steps first: their plan may raise the I-frame ratio the coder block carries (the
     * ratio asked, or by the block structure when 0: the stream holds the resolved one) */
    const uint32_t n = s->h->nlevels - 1;
    const double dgn = ext->diagonal;
    rpl_step_plan sp;
    rpl_encode_steps(n, rel, dgn, params->level_ratio,
                     rpl_encode_iframe_ratio(params->iframe_ratio,
                                             kint ? rpl_block_count(nf, kint) : 1),
                     ext->max_abs, &sp);
    const double iratio = sp.iframe_ratio;
    /* v8's per-vertex steps (or none), and each shaped level's steps divided by the mean of
     * its scales on frame 0, so that shaping moves step between the level's vertices and
     * not between the levels (the level ratio's balance) */
    rpl_shape shape;
    double gain[RPL_ENCODE_MAX_STEPS];
    if ((st = rpl_encode_shape(params, s->h, a->frames, &shape, gain)) < 0)
        goto done;
    for (uint32_t k = 0; k < n; k++) {
        sp.step[k] = fmin(sp.step[k] / gain[k], RPL_ENCODE_STEP_MAX);
        sp.asked[k] = sp.asked[k] / gain[k];
    }
    /* a window's values are fixed-point (2^RPL_WIN_FRAC per step, common/wintransform.h):
     * coordinates so far from the origin that its coarsest positions would not fit in
     * 2^RPL_ENCODE_COARSE_BITS of its steps are coded without windows (as v3) */
    if (window && ldexp(sp.coarse_step, -RPL_WIN_FRAC) < ldexp(ext->max_abs, -RPL_ENCODE_COARSE_BITS))
        window = 0;
    double *steps = sp.step, isteps[RPL_ENCODE_MAX_STEPS], bsteps[RPL_ENCODE_MAX_STEPS];
    double basked[RPL_ENCODE_MAX_STEPS];
    for (uint32_t k = 0; k < n; k++) {
        isteps[k] = iratio * steps[k];
        bsteps[k] = bratio * steps[k];
        basked[k] = bratio * sp.asked[k];
    }
    rpl_quantizer q = {.coarse_step = sp.coarse_step, .step = steps, .tangent_ratio = tratio};
    rpl_quantizer qi = {.coarse_step = iratio * q.coarse_step, .step = isteps,
                        .tangent_ratio = tratio};
    /* v3: the I-frames of the random-access blocks after the first */
    const rpl_quantizer qb = {.coarse_step = bratio * q.coarse_step, .step = bsteps,
                              .tangent_ratio = tratio};
    /* the bounds the asked steps give (those I-frames': at bratio x them); checked on every
     * frame when the coarse step was raised above them */
    const rpl_quantizer qa = {.coarse_step = sp.asked_coarse, .step = sp.asked,
                              .tangent_ratio = tratio};
    const rpl_quantizer qab = {.coarse_step = bratio * sp.asked_coarse, .step = basked,
                               .tangent_ratio = tratio};
    const double dev = params->max_deviation, asked = error_bound(&qa, n, dev, &shape);
    const double asked_block = fmax(asked, error_bound(&qab, n, dev, &shape));
    const int check = sp.floored && (error_bound(&q, n, dev, &shape) > asked ||
                                     error_bound(&qi, n, dev, &shape) > asked ||
                                     error_bound(&qb, n, dev, &shape) > asked_block);
    const rpl_frame_check chk = {.rel = rel,
                                 .bound = check ? asked : 0,
                                 .bound_block = check ? asked_block : 0,
                                 .max_abs = ext->max_abs};
    /* the coder block: the codec state the decoder will run is configured from it */
    /* v4 only with windows: without, the stream is v3's, byte for byte */
    /* v7 only where the detail bands may learn a basis: without, the stream is v6's */
    /* v8 only where the steps are shaped: without, the stream is v7's or v6's */
    /* v9 (v8's coder block, shaped or not) only with windows and window_ctx */
    const unsigned version = window && params->window_ctx ? RPL_CODER_VERSION
                             : shape.alpha4                ? RPL_CODER_SHAPE_VERSION
                             : !window                     ? RPL_CODER_VERSION_V3
                             : params->window_basis_detail ? RPL_CODER_VERSION_V7
                                                           : rpl_encode_window_version();
    rpl_coder_block cb = {.version = version, .rel_step = rel, .iframe_ratio = iratio,
                          .tangent_ratio = tratio, .deadzone = dz,
                          .gs_sweeps = (uint8_t)params->gs_sweeps,
                          .relax_rule = (uint8_t)params->relax_rule,
                          .iframe_rule = (uint8_t)RPL_RELAX_UNIFORM,
                          .start = (uint8_t)params->sweep_start,
                          .even_first = params->even_first, .gs_step = params->gs_step,
                          .feature_sigma = params->feature_sigma,
                          .keyframe_interval = kint, .blocks = 0,
                          .long_lag = (uint16_t)lag,
                          .block_iframe_ratio = bratio, .window = (uint8_t)window,
                          .shape_alpha4 = shape.alpha4, .shape_clamp = shape.clamp,
                          .shape_tangent = shape.tangent, .shape_levels = shape.levels};
    rpl_codec_config cfg;
    rpl_codec_config_from_block(&cfg, &cb);
    cfg.keep_frames = 1; /* speed: each local frame computed once per analysis */
    cfg.check = 0;       /* the encoder's hierarchies are valid by construction */
    cfg.record = &s->sizes; /* the header's size announcement (format 1.2) */
    if (!mesh_pl) {
        if ((st = rpl_payload_mesh_write(&a->mesh, RPL_MESH_ORDER_KEEP, &s->mesh_pl, &mesh_n,
                                         NULL)) < 0)
            goto done;
        mesh_pl = s->mesh_pl;
    }
    mesh_bytes = mesh_n;
    if ((st = rpl_payload_hier_write(s->h, &s->hier_pl, &hier_bytes)) < 0)
        goto done;
    /* header, MESH, HIER, (meta), then the blocks; INDX goes in before the blocks once their
     * number and offsets are known (the plan may still be growing while they are coded).
     * The coder block's block count is written then too. */
    uint8_t cbytes[RPL_CODER_BLOCK_SIZE_V8];
    const unsigned cbsize = rpl_coder_block_size(version);
    rpl_coder_block_write(&cb, cbytes);
    rpl_stream_header hd;
    memset(&hd, 0, sizeof hd);
    hd.vertices = nv;
    hd.triangles = nt;
    hd.frames = nf;
    /* the rate as the simplest fraction within 1e-9 of it (30000/1001 stays 30000/1001) */
    if (a->frame_rate > 0 && a->frame_rate <= 1e6 &&
        !rpl_fraction(a->frame_rate, 1e-9, 1000000, &hd.rate_num, &hd.rate_den))
        hd.rate_num = hd.rate_den = 0;
    hd.scale = 1.0;
    hd.coder_params = cbytes;
    hd.coder_params_size = cbsize;
    hd.sizes_levels = s->h->nlevels;
    if ((st = rpl_container_write_header(&s->cw, &hd)) < 0)
        goto done;
    size_t header_bytes = s->cw.size;
    if ((st = rpl_container_write_chunk(&s->cw, "MESH", mesh_pl, mesh_bytes)) < 0 ||
        (st = rpl_container_write_chunk(&s->cw, "HIER", s->hier_pl, hier_bytes)) < 0)
        goto done;
    if (params->metadata && *params->metadata &&
        (st = rpl_container_write_chunk(&s->cw, "meta", params->metadata,
                                        strlen(params->metadata))) < 0)
        goto done;
    const size_t indx_at = s->cw.size;

    const rpl_block_coder_config bcfg = {
        .a = a, .h0 = h0, .codec = &cfg, .q = &q, .deadzone = dz, .lambda = params->rdo_lambda,
        .max_dev = params->max_deviation, .check = &chk,
        .trials = params->hierarchy == RPL_HIERARCHY_ADAPTIVE && params->block_trial,
        .window_search = params->window_search && cfg.window,
        .trial_frames = params->trial_frames, .next_random_access = feed_next_ra,
        .user = feed, .diagonal = dgn, .cw = &s->cw, .indx_at = indx_at,
        .params = params};
    if ((st = rpl_block_coder_init(&s->bc, &bcfg, diag)) < 0)
        goto done;
    if (rpl_quantizer_check(&s->bc.cs[0].pu, &q) < 0 ||
        rpl_quantizer_check(&s->bc.cs[0].pu, &qi) < 0) {
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "encode: step %g of a diagonal %g gives unusable steps", rel, dgn);
        goto done;
    }
    uint32_t next = 0; /* the first frame of the next block */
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
        if ((st = rpl_block_coder_add(&s->bc, pb, diag)) < 0)
            goto done;
    }
    if ((st = rpl_block_coder_finish(&s->bc, diag)) < 0)
        goto done;
    /* the index: block offsets were taken relative to where it goes */
    const rpl_block_entry *blocks = s->bc.blocks;
    const uint32_t nblocks = s->bc.nblocks;
    const size_t indx_size = rpl_indx_size(nblocks);
    if (!(s->indx = calloc(indx_size, 1))) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    for (uint32_t b = 0; b < nblocks; b++) {
        uint8_t *e = s->indx + 4 + RPL_INDX_ENTRY_SIZE * (size_t)b;
        rpl_store_le32(e, blocks[b].first_frame);
        rpl_store_le32(e + 4, blocks[b].frames |
                                  (blocks[b].kind == RPL_BLCK_SEAMLESS ? RPL_INDX_CONTINUES : 0));
        rpl_store_le64(e + 8, indx_at + RPL_CHUNK_OVERHEAD + indx_size + blocks[b].offset);
    }
    rpl_store_le32(s->indx, nblocks);
    cb.blocks = nblocks;
    rpl_coder_block_write(&cb, cbytes);
    if ((st = rpl_container_insert_chunk(&s->cw, indx_at, "INDX", s->indx, indx_size)) < 0 ||
        (st = rpl_container_patch_header_coder(&s->cw, cbytes, cbsize)) < 0 ||
        (st = rpl_container_patch_header_sizes(&s->cw, &s->sizes)) < 0 ||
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
        const rpl_block_coder_stats *bs = &s->bc.stats;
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
        stats->iframe_bytes = bs->iframe_bytes;
        stats->levels = s->h->nlevels;
        stats->clamped = 0; /* the frame checks refuse clamping (encode/framecheck.h) */
        stats->diagonal = dgn;
        /* P-frames, I-frames, and (v3) the later random-access blocks' I-frames */
        stats->max_error_bound = fmax(error_bound(&q, n, dev, &shape), error_bound(&qi, n, dev, &shape));
        if (bs->random_access > 1)
            stats->max_error_bound = fmax(stats->max_error_bound, error_bound(&qb, n, dev, &shape));
        /* window frames: the largest deviation the windows gave a value (a bound as
         * max_deviation is for frames coded on their own) */
        stats->max_error_bound = fmax(stats->max_error_bound, error_bound(&q, n, bs->win_dev, &shape));
        stats->blocks = nblocks;
        stats->random_access_blocks = bs->random_access;
        stats->transition_bytes = bs->transition_bytes;
        stats->iframes_bytes = bs->iframes_bytes;
        stats->intra_bands = bs->bands[RPL_COEF_INTRA];
        stats->delta_bands = bs->bands[RPL_COEF_DELTA];
        stats->linear_bands = bs->bands[RPL_COEF_LINEAR];
        stats->long_bands = bs->bands[RPL_COEF_LONG];
        stats->other_basis_bands = bs->other_basis;
        stats->learned_basis_windows = bs->learned;
        stats->learned_detail_bands = bs->learned_detail;
        stats->long_term_lag = lag;
        stats->window = window;
        stats->coarse_bytes = bs->coarse_bits / 8;
        stats->block_trials = bs->trials;
        stats->block_trial_frames = bs->trial_frames;
        stats->window_searches = bs->searches;
        stats->window_splits = bs->splits;
    }
done:
    if (st < 0 && diag && diag->code == 0)
        rpl_fail(diag, st, RPL_NOWHERE, "encode: %s", rpl_strerror(st));
    encoder_state_free(s);
    return st;
}
