/* A first rate estimate of the static-hierarchy wavelet codec, before the stream format
 * exists: closed-loop quantisation (rpl_pyramid_analyze_quantized), temporal deltas of the
 * quantised coefficients, coded with the range coder (one stream per frame), plus the MESH
 * and HIER payloads. It prints bpvf, KG and normal error for a range of steps, so the codec
 * issue starts from measured numbers. What it leaves out, and so underestimates: the stream
 * header and chunk framing (~16 bytes per frame), and that the real decoder must take the
 * relaxation weights from decoded geometry (here: from the original frame 0).
 *
 * usage: proto_rate [OPTIONS] ANIM [STEP...]   (steps relative to the bounding-box diagonal)
 *   --sweeps N     Gauss-Seidel sweeps of σ (default 15)
 *   --step W       their relaxation step (1 = Gauss-Seidel, > 1 over-relaxation; default 1)
 *   --start S      cluster | even-row | even-mean | propagate (default cluster)
 *   --rule R       gss99 | bilateral | uniform: the block pyramid's weights (default gss99;
 *                  the I-frame pyramid of the decoder variants is always uniform)
 *   --sigma X      feature_sigma of the bilateral rule
 *   --even-first B 1: row sums start from their even part, computed once per σ (default 0)
 *   --variant V    oracle | decoder | fine | all (default all)
 *   --first F      drop the first F frames: frame F becomes the reference / I-frame (a block
 *                  that starts later; e.g. a cloth that is flat at frame 0)
 * Every output line starts with the variant and ends with the parameters. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>
#include <ripple/metrics.h>

#include "common/pyramid.h"
#include "encode/analysis.h"
#include "encode/decimate.h"
#include "encode/payload_write.h"
#include "encode/rangeenc.h"

enum { NCLASS = 3 };

static int usage(const char *argv0)
{
    fprintf(stderr,
            "usage: %s [--sweeps N] [--step W] [--start cluster|even-row|even-mean|propagate]\n"
            "       [--rule gss99|bilateral|uniform] [--sigma X] [--even-first 0|1] [--first F]\n"
            "       [--variant oracle|decoder|fine|all]\n"
            "       ANIM [STEP...]\n",
            argv0);
    return 2;
}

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
    static const char *const variant_names[] = {"oracle", "decoder", "fine", "all"};
    rpl_pyramid_params pp;
    rpl_pyramid_default_params(&pp);
    int only = 3;
    long first = 0;
    int ai = 1;
    for (; ai < argc && !strncmp(argv[ai], "--", 2); ai += 2) {
        if (ai + 1 >= argc)
            return usage(argv[0]);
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
        else if (!strcmp(o, "--sigma") && atof(v) > 0)
            pp.relax.feature_sigma = atof(v);
        else if (!strcmp(o, "--first") && atol(v) >= 0)
            first = atol(v);
        else if (!strcmp(o, "--variant") && (x = pick(v, variant_names, 4)) >= 0)
            only = x;
        else
            return usage(argv[0]);
    }
    if (ai >= argc)
        return usage(argv[0]);
    argv += ai - 1;
    argc -= ai - 1;
    char ptag[160];
    snprintf(ptag, sizeof ptag, "sweeps=%u step=%g start=%s rule=%s sigma=%g even_first=%u first=%ld",
             pp.gs_sweeps, pp.gs_step, start_names[pp.start], rule_names[pp.relax.rule],
             pp.relax.feature_sigma, pp.even_first, first);
    rpl_anim a;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_anim_load(&a, argv[1], NULL, &d)) {
        fprintf(stderr, "%s\n", d.message);
        return 1;
    }
    if (first >= (long)a.nframes) {
        fprintf(stderr, "%s: --first %ld: only %u frames\n", argv[1], first, a.nframes);
        return 2;
    }
    if (first > 0) {
        size_t fsz = 3 * (size_t)a.mesh.nverts;
        memmove(a.frames, a.frames + fsz * (size_t)first,
                sizeof(float) * fsz * (a.nframes - (size_t)first));
        a.nframes -= (uint32_t)first;
    }
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < 3 * (size_t)nv * nf; i++) {
        lo[i % 3] = fmin(lo[i % 3], a.frames[i]);
        hi[i % 3] = fmax(hi[i % 3], a.frames[i]);
    }
    double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       (hi[2] - lo[2]) * (hi[2] - lo[2]));
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    rpl_hierarchy h;
    if (rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL, &d))
        return 1;
    rpl_pyramid p;
    rpl_pyramid_work w;
    if (rpl_pyramid_build(&p, NULL, &h, a.frames, &pp) || rpl_pyramid_work_init(&w, NULL, &p))
        return 1;
    uint8_t *mesh_pl = NULL, *hier_pl = NULL;
    size_t mesh_bytes = 0, hier_bytes = 0;
    if (rpl_payload_mesh_write(&a.mesh, RPL_MESH_ORDER_KEEP, &mesh_pl, &mesh_bytes, NULL) ||
        rpl_payload_hier_write(&h, &hier_pl, &hier_bytes))
        return 1;
    free(mesh_pl);
    free(hier_pl);
    const uint32_t n = h.nlevels - 1;
    size_t nc = rpl_pyramid_ncoef(&p, RPL_MODE_WAVELET);
    int32_t *qc = malloc(sizeof(int32_t) * 3 * nc), *prev = malloc(sizeof(int32_t) * 3 * nc);
    uint8_t *cls = malloc(3 * nc); /* per coefficient: class of its previous residual */
    uint32_t *level_of = malloc(sizeof(uint32_t) * nc);
    double *rec = malloc(sizeof(double) * 3 * nv);
    float *recf = malloc(sizeof(float) * 3 * nv);
    if (!qc || !prev || !cls || !level_of || !rec || !recf)
        return 1;
    for (uint32_t k = 0; k <= n; k++) {
        size_t off = rpl_pyramid_coef_offset(&p, RPL_MODE_WAVELET, k);
        size_t cnt = k == n ? h.levels[n].nverts : p.nodd[k];
        for (size_t i = 0; i < cnt; i++)
            level_of[off + i] = k;
    }
    printf("# %s: %u vertices, %u frames, %u levels; MESH %zu bytes, HIER %zu bytes\n", argv[1],
           nv, nf, h.nlevels, mesh_bytes, hier_bytes);
    printf("# variant  step/diag  bpvf  (coef bpvf)  (frame-0 bpv)  kg  normal_mean_deg  normal_p95_deg\n");
    static const double default_steps[] = {5e-4, 1e-3, 2e-3};
    int nsteps = argc > 2 ? argc - 2 : 3;
    /* The decoder-side variant's I-frame pyramid: geometry-free weights. */
    rpl_pyramid pu;
    rpl_pyramid_params ppu = pp;
    ppu.relax.rule = RPL_RELAX_UNIFORM;
    if (rpl_pyramid_build(&pu, NULL, &h, a.frames, &ppu))
        return 1;
    for (int si = 0; si < nsteps; si++) {
        double rel = argc > 2 ? atof(argv[2 + si]) : default_steps[si];
        double steps[64];
        for (uint32_t k = 0; k < n; k++)
            steps[k] = rel * diag * pow(0.8, (double)(n - 1 - k)); /* coarse levels finer */
        rpl_quantizer q = {.coarse_step = 0.5 * rel * diag, .step = steps, .tangent_ratio = 2.0};
        /* the I-frame's finer quantiser (variant 2): its decoded geometry makes the weights */
        double isteps[64];
        for (uint32_t k = 0; k < n; k++)
            isteps[k] = 0.25 * steps[k];
        rpl_quantizer qi = {.coarse_step = 0.25 * q.coarse_step, .step = isteps,
                            .tangent_ratio = 2.0};
        for (int variant = 0; variant < 3; variant++) {
            if (only != 3 && only != variant)
                continue;
            /* variant 0 ("oracle"): weights from the original frame 0 for every frame.
             * variant 1 ("decoder"): frame 0 with geometry-free weights; the other frames
             * with weights from the *decoded* frame 0, and frame 1 predicted from frame 0
             * re-analysed (and requantised) in that pyramid: all of it the decoder can do. */
            rpl_pyramid pd;
            const rpl_pyramid *pf = &p;
            size_t nctx = (size_t)(n + 1) * 2 * NCLASS;
            rpl_rc_sint_ctx *ctx = malloc(sizeof *ctx * nctx);
            rpl_rc_sint_ctx_init_array(ctx, nctx);
            memset(prev, 0, sizeof(int32_t) * 3 * nc);
            memset(cls, 0, 3 * nc);
            rpl_rc_enc e;
            rpl_rc_enc_init(&e);
            rpl_metrics *m;
            rpl_metrics_create(&m, &a.mesh, 0);
            for (uint32_t f = 0; f < nf; f++)
                rpl_metrics_add_reference(m, a.frames + 3 * (size_t)nv * f);
            uint64_t bytes = 0, bytes0 = 0;
            for (uint32_t f = 0; f < nf; f++) {
                const float *x = a.frames + 3 * (size_t)nv * f;
                const rpl_pyramid *pc = variant && f == 0 ? &pu : pf;
                const rpl_quantizer *qf = variant == 2 && f == 0 ? &qi : &q;
                rpl_pyramid_analyze_quantized(pc, &w, qf, 0.2, x, qc, rec);
                rpl_rc_enc_reset(&e);
                for (size_t i = 0; i < 3 * nc; i++) {
                    int32_t r = qc[i] - prev[i];
                    size_t c = ((size_t)level_of[i / 3] * 2 + (i % 3 != 0)) * NCLASS + cls[i];
                    rpl_rc_enc_sint(&e, &ctx[c], r);
                    cls[i] = r == 0 ? 0 : (r == 1 || r == -1) ? 1 : 2;
                    prev[i] = qc[i];
                }
                const uint8_t *buf;
                size_t size;
                rpl_rc_enc_finish(&e, &buf, &size);
                bytes += size;
                if (f == 0)
                    bytes0 = size;
                for (size_t i = 0; i < 3 * (size_t)nv; i++)
                    recf[i] = (float)rec[i];
                rpl_metrics_add_frame(m, x, recf);
                if (variant && f == 0) {
                    /* the block's pyramid from the decoded I-frame, and the prediction of
                     * frame 1: the decoded frame 0 analysed in it */
                    if (rpl_pyramid_build(&pd, NULL, &h, recf, &pp))
                        return 1;
                    pf = &pd;
                    rpl_pyramid_analyze_quantized(pf, &w, &q, 0.2, recf, prev, NULL);
                }
            }
            rpl_metrics_result r;
            rpl_metrics_finish(m, &r);
            uint64_t total = bytes + mesh_bytes + hier_bytes;
            static const char *const names[3] = {"oracle ", "decoder", "dec+fineI"};
            printf("%s %g %.4f (%.4f) (%.2f) %.5f %.4f %.4f %s\n", names[variant],
                   rel, rpl_bpvf(total, nv, nf), rpl_bpvf(bytes, nv, nf),
                   8.0 * (double)bytes0 / nv, r.kg, r.normal_mean_deg, r.normal_p95_deg, ptag);
            if (variant)
                rpl_pyramid_free(&pd);
            rpl_metrics_destroy(&m);
            rpl_rc_enc_free(&e);
            free(ctx);
        }
    }
    rpl_pyramid_free(&pu);
    return 0;
}
