/* Analysis: positions to coarsest positions + details; see analysis.h. */
#include "encode/analysis.h"

#include <math.h>
#include <string.h>

void rpl_pyramid_analyze(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                         const float *xyz, double *coef, double *frames)
{
    const uint32_t n = p->nlevels - 1;
    /* Subset placement: every level's true geometry is a subset of the frame's positions. */
    for (uint32_t k = 0; k <= n; k++) {
        const rpl_level *L = &p->h->levels[k];
        double *x = w->x[k];
        for (uint32_t v = 0; v < L->nverts; v++) {
            const float *q = xyz + 3 * (size_t)L->vid[v];
            x[3 * v] = q[0];
            x[3 * v + 1] = q[1];
            x[3 * v + 2] = q[2];
        }
    }
    memcpy(coef, w->x[n], sizeof(double) * 3 * p->h->levels[n].nverts);
    double *c = coef + 3 * (size_t)p->h->levels[n].nverts;
    double *fo = frames ? frames + 9 * (size_t)p->h->levels[n].nverts : NULL;
    for (uint32_t k = n; k >= 1; k--) {
        const double *truth = w->x[k - 1];
        double *sigma = w->sigma;
        rpl_pyramid_subdivide(p, k, mode, w->x[k], sigma, w->tmp);
        if (mode == RPL_MODE_WAVELET) {
            const uint32_t *odd = p->odd[k - 1], nodd = p->nodd[k - 1];
            for (uint32_t i = 0; i < nodd; i++) {
                double f[9];
                uint32_t v = odd[i];
                rpl_frame_of(&p->stencil[k - 1], sigma, i, f);
                rpl_frame_to_local(truth + 3 * (size_t)v, sigma + 3 * (size_t)v, f,
                                   c + 3 * (size_t)i);
                if (fo)
                    memcpy(fo + 9 * (size_t)i, f, sizeof f);
            }
            c += 3 * (size_t)nodd;
            if (fo)
                fo += 9 * (size_t)nodd;
        } else {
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
