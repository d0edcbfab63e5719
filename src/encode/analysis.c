/* Analysis: positions to coarsest positions + details; see analysis.h. */
#include "encode/analysis.h"

#include <math.h>
#include <string.h>

void rpl_pyramid_analyze(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                         const float *xyz, double *coef, double *frames)
{
    const uint32_t n = p->nlevels - 1;
    const size_t stride = p->stride; /* of the work's level arrays (pyramid.h, Layout) */
    /* Subset placement: every level's true geometry is a subset of the frame's positions. */
    for (uint32_t k = 0; k <= n; k++) {
        const rpl_level *L = &p->h->levels[k];
        double *x = w->x[k];
        for (uint32_t v = 0; v < L->nverts; v++) {
            const float *q = xyz + 3 * (size_t)L->vid[v];
            x[stride * v] = q[0];
            x[stride * v + 1] = q[1];
            x[stride * v + 2] = q[2];
        }
    }
    for (uint32_t v = 0; v < p->h->levels[n].nverts; v++)
        memcpy(coef + 3 * (size_t)v, w->x[n] + stride * v, sizeof(double) * 3);
    double *c = coef + 3 * (size_t)p->h->levels[n].nverts;
    double *fo = frames ? frames + 9 * (size_t)p->h->levels[n].nverts : NULL;
    for (uint32_t k = n; k >= 1; k--) {
        if (mode == RPL_MODE_WAVELET) {
            /* σ in place: the evens keep their true positions (σ never moves them), the odd
             * ones get theirs back from xyz once every frame is taken from σ */
            const rpl_level *F = &p->h->levels[k - 1];
            double *fine = w->x[k - 1];
            rpl_pyramid_subdivide(p, k, mode, w->x[k], fine, w->tmp);
            const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
            for (uint32_t i = 0; i < nodd; i++) {
                double f[9];
                uint32_t v = odd[i];
                const float *t = xyz + 3 * (size_t)F->vid[v];
                const double truth[3] = {t[0], t[1], t[2]};
                rpl_frame_of(&p->stencil[k - 1], fine, i, f);
                rpl_frame_to_local(truth, fine + stride * v, f, c + 3 * (size_t)i);
                if (fo)
                    memcpy(fo + 9 * (size_t)i, f, sizeof f);
            }
            for (uint32_t i = 0; i < nodd; i++) {
                const float *t = xyz + 3 * (size_t)F->vid[odd[i]];
                double *x = fine + stride * odd[i];
                x[0] = t[0];
                x[1] = t[1];
                x[2] = t[2];
            }
            c += 3 * (size_t)nodd;
            if (fo)
                fo += 9 * (size_t)nodd;
        } else {
            /* editing mode: a full pyramid (stride 3) */
            const double *truth = w->x[k - 1];
            double *sigma = w->sigma;
            rpl_pyramid_subdivide(p, k, mode, w->x[k], sigma, w->tmp);
            const uint32_t nv = p->h->levels[k - 1].nverts;
            rpl_frames_compute(&p->stencil_all[k - 1], sigma, w->frames);
            for (uint32_t v = 0; v < nv; v++)
                rpl_frame_to_local(truth + 3 * (size_t)v, sigma + 3 * (size_t)v,
                                   w->frames + 9 * (size_t)v, c + 3 * (size_t)v);
            c += 3 * (size_t)nv;
            if (fo) {
                memcpy(fo, w->frames, sizeof(double) * 9 * nv);
                fo += 9 * (size_t)nv;
            }
        }
    }
}
