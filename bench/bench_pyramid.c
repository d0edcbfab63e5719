/* Pyramid speed: hierarchy build, operator build (relaxation weights, frame stencils), and
 * analysis / synthesis throughput in both modes, single-threaded, on one animation.
 *
 * usage: bench_pyramid [--sweeps N] [--step W] [--start S] [--rule R] [--even-first B]
 *                      ANIM [REPEATS=5] [RATIO=0.75]
 * (the σ parameters as in proto_rate: start cluster | even-row | even-mean | propagate, rule
 * gss99 | uniform | bilateral; defaults: format v0)
 *
 * Builds the hierarchy on frame 0 REPEATS times (median reported), then analyses and
 * synthesises every frame REPEATS times per mode and reports the median pass, as vertices per
 * second (input vertices x frames / time). Synthesis in wavelet mode bounds the decoder's
 * speed; the codec's own path, the closed-loop quantised analysis (encoder) and
 * rpl_pyramid_synthesize_quantized (decoder), is timed last (codec_*: step 1e-3 of the
 * bounding-box diagonal). Output: one "key value" per line, for scripts. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ripple/io.h>

#include "bench_time.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "encode/analysis.h"
#include "encode/decimate.h"

static int pick(const char *s, const char *const *names, int n)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(s, names[i]))
            return i;
    return -1;
}

int main(int argc, char **argv)
{
    static const char *const start_names[] = {"cluster", "even-row", "even-mean", "propagate"};
    static const char *const rule_names[] = {"gss99", "uniform", "bilateral"};
    rpl_pyramid_params pp;
    rpl_pyramid_default_params(&pp);
    int ai = 1;
    for (; ai + 1 < argc && !strncmp(argv[ai], "--", 2); ai += 2) {
        const char *o = argv[ai], *v = argv[ai + 1];
        int x;
        if (!strcmp(o, "--sweeps") && atoi(v) >= 0 && atoi(v) <= 1000)
            pp.gs_sweeps = (uint32_t)atoi(v);
        else if (!strcmp(o, "--step") && atof(v) > 0 && atof(v) < 2)
            pp.gs_step = atof(v);
        else if (!strcmp(o, "--start") && (x = pick(v, start_names, 4)) >= 0)
            pp.start = (rpl_sweep_start)x;
        else if (!strcmp(o, "--rule") && (x = pick(v, rule_names, 3)) >= 0)
            pp.relax.rule = (rpl_relax_rule)x;
        else if (!strcmp(o, "--even-first") && (!strcmp(v, "0") || !strcmp(v, "1")))
            pp.even_first = (uint8_t)atoi(v);
        else {
            fprintf(stderr, "%s: unknown option or value: %s %s\n", argv[0], o, v);
            return 2;
        }
    }
    argv += ai - 1;
    argc -= ai - 1;
    if (argc < 2 || argc > 4) {
        fprintf(stderr, "usage: %s ANIM [REPEATS=5] [RATIO=0.75]\n", argv[0]);
        return 2;
    }
    int reps = argc > 2 ? atoi(argv[2]) : 5;
    double ratio = argc > 3 ? atof(argv[3]) : 0.75;
    if (reps < 1 || reps > 1000 || !(ratio > 0 && ratio < 1)) {
        fprintf(stderr, "%s: REPEATS in 1..1000, RATIO in (0, 1)\n", argv[0]);
        return 2;
    }
    rpl_anim a;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_anim_load(&a, argv[1], NULL, &d)) {
        fprintf(stderr, "%s: %s\n", argv[0], d.message);
        return 1;
    }
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    dp.remove_fraction = ratio;
    double *t = malloc(sizeof(double) * (size_t)reps);
    rpl_hierarchy h;
    for (int i = 0; i < reps; i++) {
        double t0 = now_s();
        if (rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp, NULL, &d)) {
            fprintf(stderr, "%s: %s\n", argv[0], d.message);
            return 1;
        }
        t[i] = now_s() - t0;
        if (i + 1 < reps)
            rpl_hierarchy_free(&h);
    }
    printf("vertices %u\nframes %u\nlevels %u\n", a.mesh.nverts, a.nframes, h.nlevels);
    printf("hierarchy_ms %.3f\n", 1e3 * median(t, reps));
    rpl_pyramid p;
    for (int i = 0; i < reps; i++) {
        double t0 = now_s();
        if (rpl_pyramid_build(&p, NULL, &h, a.frames, &pp)) {
            fprintf(stderr, "%s: pyramid build failed\n", argv[0]);
            return 1;
        }
        t[i] = now_s() - t0;
        if (i + 1 < reps)
            rpl_pyramid_free(&p);
    }
    printf("operators_ms %.3f\n", 1e3 * median(t, reps));
    rpl_pyramid_work w;
    if (rpl_pyramid_work_init(&w, NULL, &p))
        return 1;
    size_t nc = rpl_pyramid_ncoef(&p, RPL_MODE_EDITING);
    double *coef = malloc(sizeof(double) * 3 * nc * a.nframes);
    double *out = malloc(sizeof(double) * 3 * a.mesh.nverts);
    if (!coef || !out || !t)
        return 1;
    double vf = (double)a.mesh.nverts * a.nframes;
    const char *names[2] = {"wavelet", "editing"};
    for (int m = 0; m < 2; m++) {
        rpl_pyramid_mode mode = m ? RPL_MODE_EDITING : RPL_MODE_WAVELET;
        size_t ncm = rpl_pyramid_ncoef(&p, mode);
        for (int i = 0; i < reps; i++) {
            double t0 = now_s();
            for (uint32_t f = 0; f < a.nframes; f++)
                rpl_pyramid_analyze(&p, &w, mode, a.frames + 3 * (size_t)a.mesh.nverts * f,
                                    coef + 3 * ncm * f, NULL);
            t[i] = now_s() - t0;
        }
        printf("analysis_%s_mverts_per_s %.3f\n", names[m], vf / median(t, reps) / 1e6);
        for (int i = 0; i < reps; i++) {
            double t0 = now_s();
            for (uint32_t f = 0; f < a.nframes; f++)
                rpl_pyramid_synthesize(&p, &w, mode, coef + 3 * ncm * f, out);
            t[i] = now_s() - t0;
        }
        printf("synthesis_%s_mverts_per_s %.3f\n", names[m], vf / median(t, reps) / 1e6);
    }
    /* The codec path: closed-loop quantised analysis, then the decoder's synthesis. */
    {
        double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
        for (size_t i = 0; i < 3 * (size_t)a.mesh.nverts; i++) {
            double v = a.frames[i];
            lo[i % 3] = v < lo[i % 3] ? v : lo[i % 3];
            hi[i % 3] = v > hi[i % 3] ? v : hi[i % 3];
        }
        double dg = 0;
        for (int c = 0; c < 3; c++)
            dg += (hi[c] - lo[c]) * (hi[c] - lo[c]);
        dg = dg > 0 ? sqrt(dg) : 1.0;
        double steps[64];
        for (uint32_t k = 0; k + 1 < p.nlevels && k < 64; k++)
            steps[k] = 1e-3 * dg;
        rpl_quantizer q = {.coarse_step = 5e-4 * dg, .step = steps, .tangent_ratio = 2.0};
        size_t ncw = rpl_pyramid_ncoef(&p, RPL_MODE_WAVELET);
        int32_t *qc = malloc(sizeof(int32_t) * 3 * ncw * a.nframes);
        if (!qc || p.nlevels > 64)
            return 1;
        for (int i = 0; i < reps; i++) {
            double t0 = now_s();
            for (uint32_t f = 0; f < a.nframes; f++)
                rpl_pyramid_analyze_quantized(&p, &w, &q, 0.2,
                                              a.frames + 3 * (size_t)a.mesh.nverts * f,
                                              qc + 3 * ncw * f, NULL);
            t[i] = now_s() - t0;
        }
        printf("codec_analysis_mverts_per_s %.3f\n", vf / median(t, reps) / 1e6);
        for (int i = 0; i < reps; i++) {
            double t0 = now_s();
            for (uint32_t f = 0; f < a.nframes; f++)
                rpl_pyramid_synthesize_quantized(&p, &w, &q, qc + 3 * ncw * f, out);
            t[i] = now_s() - t0;
        }
        printf("codec_synthesis_mverts_per_s %.3f\n", vf / median(t, reps) / 1e6);
        double best = t[0]; /* sorted by median() */
        printf("codec_synthesis_best_mverts_per_s %.3f\n", vf / best / 1e6);
        free(qc);
    }
    free(coef);
    free(out);
    free(t);
    rpl_pyramid_work_free(&w);
    rpl_pyramid_free(&p);
    rpl_hierarchy_free(&h);
    rpl_anim_free(&a);
    return 0;
}
