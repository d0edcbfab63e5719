/* What the coefficient rate depends on: the static hierarchy against the adapted one (the
 * adapter run over the frames as blockification runs it), frame by frame, on the quantities
 * the codec codes.
 *
 * usage: bench_fit ANIM [EVERY [REL_STEP [FIRST_LEVEL]]]
 *
 * On every EVERY-th frame f >= 1 (default 10) both hierarchies get a pyramid with the codec's
 * default σ parameters and relaxation weights from frame 0 (as a block's weights come from the
 * random-access I-frame), and frames f-1 and f are analysed (unquantised) with each. Printed
 * per frame and as means of the per-frame ratios adapted / static:
 *   E      the total quadric error on frame f (what the adapter minimises and the block cut
 *          rule compares);
 *   intra  a rate proxy of frame f's coefficients coded as they are: the sum over components
 *          of log2(1 + |c| / s), s the codec's step for the component (normal step
 *          REL_STEP * diagonal on the finest level, times level_ratio per coarser level,
 *          tangent_ratio times that for the tangential components, half the coarsest detail
 *          step for the coarsest positions; default REL_STEP 1e-3);
 *   delta  the same proxy of c_f - c_{f-1}, the residual a P-frame band codes as a delta
 *          (most bands, see bench_blocks' band counts);
 *   |dn|, |dt|  mean magnitude (in steps) of the normal / tangential detail components.
 * FIRST_LEVEL (default 0): the adapter's first_level (adapt only the steps k >= it).
 * The proxies ignore the range coder's contexts; they rank hierarchies, not predict bytes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>

#include "common/pyramid.h"
#include "encode/adapt.h"
#include "encode/analysis.h"
#include "encode/decimate.h"

typedef struct proxy {
    double intra, delta, dn, dt;
} proxy;

/* Rate proxies of frame cf (and its delta from cp) under pyramid p; steps per level. */
static proxy measure(const rpl_pyramid *p, const double *cf, const double *cp,
                     const double *step, double coarse_step, double tangent_ratio)
{
    proxy r = {0, 0, 0, 0};
    const uint32_t n = p->nlevels - 1;
    size_t ndet = 0;
    for (uint32_t k = 0; k <= n; k++) {
        const size_t off = rpl_pyramid_coef_offset(p, RPL_MODE_WAVELET, k);
        const size_t cnt = k == n ? p->h->levels[n].nverts : p->nodd[k];
        for (size_t i = 0; i < cnt; i++) {
            for (int c = 0; c < 3; c++) {
                const double s = k == n ? coarse_step : c ? tangent_ratio * step[k] : step[k];
                const double v = cf[3 * (off + i) + c], d = v - cp[3 * (off + i) + c];
                r.intra += log2(1.0 + fabs(v) / s);
                r.delta += log2(1.0 + fabs(d) / s);
                if (k < n) {
                    if (c)
                        r.dt += fabs(v) / s;
                    else
                        r.dn += fabs(v) / s;
                }
            }
            ndet += k < n;
        }
    }
    if (ndet) {
        r.dn /= (double)ndet;
        r.dt /= 2.0 * (double)ndet;
    }
    return r;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_fit ANIM [EVERY [REL_STEP [FIRST_LEVEL]]]\n");
        return 2;
    }
    const uint32_t every = argc > 2 ? (uint32_t)atoi(argv[2]) : 10;
    const double rel = argc > 3 ? atof(argv[3]) : 1e-3;
    rpl_adapt_params ap;
    rpl_adapt_default_params(&ap);
    ap.first_level = argc > 4 ? (uint32_t)atoi(argv[4]) : 0;
    if (!every || !(rel > 0)) {
        fprintf(stderr, "bench_fit: bad EVERY or REL_STEP\n");
        return 2;
    }
    rpl_anim a;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_anim_load(&a, argv[1], NULL, &dg) < 0) {
        fprintf(stderr, "bench_fit: %s\n", dg.message);
        return 1;
    }
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < (size_t)nv * nf; i++)
        for (int c = 0; c < 3; c++) {
            const double v = a.frames[3 * i + c];
            lo[c] = v < lo[c] ? v : lo[c];
            hi[c] = v > hi[c] ? v : hi[c];
        }
    const double diag = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
                             (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                             (hi[2] - lo[2]) * (hi[2] - lo[2]));
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    rpl_pyramid_params pp; /* the codec's (encoder.c) */
    rpl_pyramid_default_params(&pp);
    pp.gs_sweeps = ep.gs_sweeps;
    pp.gs_step = ep.gs_step;
    pp.start = (rpl_sweep_start)ep.sweep_start;
    pp.even_first = ep.even_first;
    pp.relax.rule = (rpl_relax_rule)ep.relax_rule;
    pp.relax.feature_sigma = ep.feature_sigma;
    pp.wavelet_only = 1;

    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    rpl_hierarchy h0;
    rpl_adapter *ad = NULL;
    rpl_pyramid p0;
    rpl_pyramid_work w0;
    if (rpl_decimate(&h0, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, NULL, &dg) < 0 ||
        rpl_adapter_create(&ad, &h0, a.mesh.tris, a.mesh.ntris, nv, a.frames, &dp, &ap, &dg) <
            0 ||
        rpl_pyramid_build(&p0, NULL, &h0, a.frames, &pp) < 0 || rpl_pyramid_work_init(&w0, NULL, &p0) < 0) {
        fprintf(stderr, "bench_fit: setup failed: %s\n", dg.message);
        return 3;
    }
    const uint32_t n = h0.nlevels - 1;
    double step[64];
    for (uint32_t k = 0; k < n && k < 64; k++)
        step[k] = rel * diag * pow(ep.level_ratio, (double)k);
    const double coarse_step = 0.5 * step[n - 1];
    const size_t nc = rpl_pyramid_ncoef(&p0, RPL_MODE_WAVELET);
    double *c0f = malloc(sizeof(double) * 3 * nc), *c0p = malloc(sizeof(double) * 3 * nc);
    double *caf = malloc(sizeof(double) * 3 * nc), *cap = malloc(sizeof(double) * 3 * nc);
    if (!c0f || !c0p || !caf || !cap)
        return 3;
    printf("%s: %u vertices, %u frames, %u levels, rel step %g\n", argv[1], nv, nf, h0.nlevels,
           rel);
    printf("frame  E static  E adapted  ratio | intra ratio | delta ratio | |dn| st/ad | |dt| st/ad\n");
    double sE = 0, sI = 0, sD = 0, sdn0 = 0, sdna = 0, sdt0 = 0, sdta = 0;
    uint32_t cnt = 0;
    rpl_adapt_stats as;
    memset(&as, 0, sizeof as);
    for (uint32_t f = 1; f < nf; f++) {
        const float *x = a.frames + 3 * (size_t)nv * f, *xp = x - 3 * (size_t)nv;
        if (rpl_adapter_improve(ad, x, &as) < 0)
            return 3;
        if (f % every)
            continue;
        rpl_hierarchy ha;
        rpl_pyramid pa;
        rpl_pyramid_work wa;
        double e0 = 0, ea = 0;
        if (rpl_adapter_get(ad, &ha, &dg) < 0 || rpl_adapter_error(ad, &h0, x, &e0) < 0 ||
            rpl_adapter_error(ad, &ha, x, &ea) < 0 || rpl_pyramid_build(&pa, NULL, &ha, a.frames, &pp) < 0 ||
            rpl_pyramid_work_init(&wa, NULL, &pa) < 0)
            return 3;
        rpl_pyramid_analyze(&p0, &w0, RPL_MODE_WAVELET, x, c0f, NULL);
        rpl_pyramid_analyze(&p0, &w0, RPL_MODE_WAVELET, xp, c0p, NULL);
        rpl_pyramid_analyze(&pa, &wa, RPL_MODE_WAVELET, x, caf, NULL);
        rpl_pyramid_analyze(&pa, &wa, RPL_MODE_WAVELET, xp, cap, NULL);
        const proxy r0 = measure(&p0, c0f, c0p, step, coarse_step, ep.tangent_ratio);
        const proxy ra = measure(&pa, caf, cap, step, coarse_step, ep.tangent_ratio);
        printf("%5u  %9.4g  %9.4g  %.3f | %.3f (%.0f/%.0f) | %.3f (%.0f/%.0f) | %.2f/%.2f | "
               "%.2f/%.2f\n",
               f, e0, ea, ea / e0, ra.intra / r0.intra, r0.intra, ra.intra, ra.delta / r0.delta,
               r0.delta, ra.delta, r0.dn, ra.dn, r0.dt, ra.dt);
        sE += ea / e0;
        sI += ra.intra / r0.intra;
        sD += ra.delta / r0.delta;
        sdn0 += r0.dn;
        sdna += ra.dn;
        sdt0 += r0.dt;
        sdta += ra.dt;
        cnt++;
        rpl_pyramid_work_free(&wa);
        rpl_pyramid_free(&pa);
        rpl_hierarchy_free(&ha);
    }
    if (cnt)
        printf("mean ratio adapted/static: E %.3f  intra %.3f  delta %.3f  |dn| %.2f/%.2f  "
               "|dt| %.2f/%.2f  (%u frames)\n",
               sE / cnt, sI / cnt, sD / cnt, sdn0 / cnt, sdna / cnt, sdt0 / cnt, sdta / cnt, cnt);
    free(c0f);
    free(c0p);
    free(caf);
    free(cap);
    rpl_pyramid_work_free(&w0);
    rpl_pyramid_free(&p0);
    rpl_adapter_free(ad);
    rpl_hierarchy_free(&h0);
    rpl_anim_free(&a);
    return 0;
}
