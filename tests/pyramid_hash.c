/* Prints one 64-bit hash of everything the pyramid computes on fixed synthetic animations:
 * the hierarchy, the relaxation weights, the analysis coefficients and the synthesised
 * positions in both modes, and the codec's quantised coefficients and decoded positions, with
 * the default parameters and then with the other start modes, relaxation step and the
 * bilateral rule. Builds at different optimisation levels must print the same hash
 * (DESIGN.md, decoder replicability rule 4): .ci/run compares -O0, -O2 and -O3 -march=native.
 * usage: pyramid_hash */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>

#include "common/kernels.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "encode/analysis.h"
#include "encode/decimate.h"
#include "synth.h"

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

/* The codec's pyramids (wavelet_only: the padded layout) with each kernel set, the C
 * reference only, the vector extensions only, and the best this CPU has (common/kernels.h),
 * give the full pyramid's quantised coefficients qc and reconstruction rec of frame f, bit
 * for bit. Checked here, not hashed (the hash stays comparable with builds that have one
 * kernel set only). 0 when they agree. */
static int same_kernels(const rpl_hierarchy *hi, const rpl_anim *a, const rpl_pyramid_params *pp,
                        const rpl_quantizer *q, uint32_t f, const int32_t *qc, const double *rec)
{
    const unsigned off[3] = {RPL_CPU_ALL, RPL_CPU_ALL & ~(unsigned)RPL_CPU_VEC, 0};
    const uint32_t nv = a->mesh.nverts;
    const float *x = a->frames + 3 * (size_t)nv * f;
    int bad = 0;
    for (int i = 0; i < 3 && !bad; i++) {
        rpl_pyramid_params wp;
        if (pp)
            wp = *pp;
        else
            rpl_pyramid_default_params(&wp);
        wp.wavelet_only = 1;
        wp.kernels_off = off[i];
        rpl_pyramid p;
        rpl_pyramid_work w;
        if (rpl_pyramid_build(&p, NULL, hi, a->frames, &wp) || rpl_pyramid_work_init(&w, NULL, &p))
            return 1;
        size_t nc = rpl_pyramid_ncoef(&p, RPL_MODE_WAVELET);
        int32_t *q2 = malloc(sizeof(int32_t) * 3 * nc);
        double *r2 = malloc(sizeof(double) * 3 * nv), *r3 = malloc(sizeof(double) * 3 * nv);
        if (!q2 || !r2 || !r3)
            return 1;
        rpl_pyramid_analyze_quantized(&p, &w, q, 0.2, x, q2, r2);
        rpl_pyramid_synthesize_quantized(&p, &w, q, q2, r3);
        bad = memcmp(q2, qc, sizeof(int32_t) * 3 * nc) || memcmp(r2, rec, sizeof(double) * 3 * nv) ||
              memcmp(r3, rec, sizeof(double) * 3 * nv);
        if (bad)
            fprintf(stderr, "pyramid_hash: kernels (all but %#x) differ from the reference\n", off[i]);
        free(q2);
        free(r2);
        free(r3);
        rpl_pyramid_work_free(&w);
        rpl_pyramid_free(&p);
    }
    return bad;
}

static int hash_anim(const rpl_anim *a, const rpl_pyramid_params *pp, uint64_t *h)
{
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.min_vertices = 8;
    rpl_hierarchy hi;
    rpl_pyramid p;
    rpl_pyramid_work w;
    if (rpl_decimate(&hi, a->mesh.tris, a->mesh.ntris, a->mesh.nverts, a->frames, &dp, NULL, NULL))
        return 1;
    if (rpl_pyramid_build(&p, NULL, &hi, a->frames, pp) || rpl_pyramid_work_init(&w, NULL, &p))
        return 1;
    for (uint32_t k = 0; k < hi.nlevels; k++) {
        *h = fnv(*h, hi.levels[k].vid, sizeof(uint32_t) * hi.levels[k].nverts);
        if (k + 1 < hi.nlevels) {
            const rpl_relax_rows *r = &p.relax[k].interp;
            *h = fnv(*h, r->w, sizeof(double) * r->start[hi.levels[k].nverts]);
        }
    }
    size_t nc = rpl_pyramid_ncoef(&p, RPL_MODE_EDITING);
    double *coef = malloc(sizeof(double) * 3 * nc), *out = malloc(sizeof(double) * 3 * a->mesh.nverts);
    if (!coef || !out)
        return 1;
    for (int m = 0; m < 2; m++) {
        rpl_pyramid_mode mode = m ? RPL_MODE_EDITING : RPL_MODE_WAVELET;
        size_t n = rpl_pyramid_ncoef(&p, mode);
        for (uint32_t f = 0; f < a->nframes; f++) {
            rpl_pyramid_analyze(&p, &w, mode, a->frames + 3 * (size_t)a->mesh.nverts * f, coef, NULL);
            rpl_pyramid_synthesize(&p, &w, mode, coef, out);
            *h = fnv(*h, coef, sizeof(double) * 3 * n);
            *h = fnv(*h, out, sizeof(double) * 3 * a->mesh.nverts);
        }
    }
    /* the codec's closed loop: quantised coefficients and the decoder's reconstruction */
    double steps[64];
    for (uint32_t k = 0; k + 1 < hi.nlevels && k < 64; k++)
        steps[k] = 2e-3 * (double)(k + 1);
    rpl_quantizer q = {.coarse_step = 1e-3, .step = steps, .tangent_ratio = 2.0};
    int32_t *qc = malloc(sizeof(int32_t) * 3 * nc);
    if (!qc || hi.nlevels > 64)
        return 1;
    for (uint32_t f = 0; f < a->nframes; f++) {
        rpl_pyramid_analyze_quantized(&p, &w, &q, 0.2, a->frames + 3 * (size_t)a->mesh.nverts * f,
                                      qc, NULL);
        rpl_pyramid_synthesize_quantized(&p, &w, &q, qc, out);
        *h = fnv(*h, qc, sizeof(int32_t) * 3 * rpl_pyramid_ncoef(&p, RPL_MODE_WAVELET));
        *h = fnv(*h, out, sizeof(double) * 3 * a->mesh.nverts);
        if (same_kernels(&hi, a, pp, &q, f, qc, out))
            return 1;
    }
    free(qc);
    free(coef);
    free(out);
    rpl_pyramid_work_free(&w);
    rpl_pyramid_free(&p);
    rpl_hierarchy_free(&hi);
    return 0;
}

/* The whole codec with its default parameters (and blocks of 2 frames; and the adaptive
 * hierarchy): the stream's bytes (the encoder, the adapter included, is deterministic across
 * builds too) and every decoded frame. */
static int hash_codec(const rpl_anim *a, uint32_t keyint, int adaptive, uint64_t *h)
{
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    ep.keyframe_interval = keyint;
    if (adaptive) {
        ep.hierarchy = RPL_HIERARCHY_ADAPTIVE;
        ep.block_threshold = 0.001;
        ep.min_block = 2;
        ep.block_start = (uint8_t)(adaptive - 1);
        ep.adapt_first_level = 0; /* a small hierarchy: adapt every level */
        ep.block_trial = adaptive == 2; /* every proposal, or the trials' choices */
    }
    uint8_t *s = NULL;
    size_t n = 0;
    if (rpl_encode_anim(a, &ep, &s, &n, NULL, NULL))
        return 1;
    *h = fnv(*h, s, n);
    rpl_decoder *d = NULL;
    if (rpl_decoder_create(&d, NULL))
        return 1;
    float *xyz = malloc(12 * (size_t)a->mesh.nverts);
    rpl_in_buffer in = {s, n, 0};
    int st, frames = 0;
    for (;;) {
        st = rpl_decoder_decode_frame(d, xyz, 12, 12 * (size_t)a->mesh.nverts);
        if (st == RPL_OK) {
            *h = fnv(*h, xyz, 12 * (size_t)a->mesh.nverts);
            frames++;
            continue;
        }
        if (st != RPL_NEED_INPUT || rpl_decoder_push(d, &in) < 0)
            break;
    }
    rpl_decoder_destroy(&d);
    free(xyz);
    free(s);
    return st != RPL_END || frames != (int)a->nframes;
}

int main(void)
{
    uint64_t h = 14695981039346656037ull;
    for (int which = 0; which < 3 * (1 + RPL_START_COUNT); which++) {
        rpl_anim a;
        int m = which % 3, variant = which / 3;
        int st = m == 0 ? synth_grid(&a, 30, 24, 4)
                 : m == 1 ? synth_sphere(&a, 24, 32, 4)
                          : synth_two_components(&a, 14, 3);
        /* variant 0: the defaults; then each start mode with 3 sweeps, one of them
         * over-relaxed, two with the bilateral rule, one of those even_first */
        rpl_pyramid_params pp;
        rpl_pyramid_default_params(&pp);
        if (variant > 0) {
            pp.start = (rpl_sweep_start)(variant - 1);
            pp.gs_sweeps = 3;
            pp.gs_step = variant == 2 ? 1.3 : 1.0;
            if (variant >= 3)
                pp.relax.rule = RPL_RELAX_BILATERAL;
            pp.even_first = variant >= 4;
        }
        if (st || hash_anim(&a, variant ? &pp : NULL, &h) ||
            (variant == 0 && (hash_codec(&a, 0, 0, &h) || hash_codec(&a, 2, 0, &h)))) {
            fprintf(stderr, "pyramid_hash: failed\n");
            return 1;
        }
        rpl_anim_free(&a);
    }
    /* the time-varying hierarchy on a morph: both seamless weight sources, with keyframes */
    rpl_anim a;
    if (synth_morph(&a, 16, 24, 10) || hash_codec(&a, 0, 1, &h) || hash_codec(&a, 6, 2, &h)) {
        fprintf(stderr, "pyramid_hash: adaptive failed\n");
        return 1;
    }
    rpl_anim_free(&a);
    printf("%016llx\n", (unsigned long long)h);
    return 0;
}
