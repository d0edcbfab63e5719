/* Shared by the payload fuzz targets (fuzz_hier_payload, fuzz_mesh_payload): what the
 * decoder does with a hierarchy once it has read one (src/decode/decoder.c: on_hier, an
 * I-frame in on_frame, a seamless block's start), run on every hierarchy a target's parser
 * accepts, so that a hierarchy that parses but breaks a later stage (the sweep plan, the
 * start plan, the frame stencils, the coefficient model) is found without a stream, a CRC or
 * an index in the way:
 * 1. the geometry-free I-frame pyramid (uniform rule, positions not read), built checked as
 *    the decoder builds every stream hierarchy (rpl_pyramid_build_checked: a hierarchy
 *    rpl_hierarchy_validate refuses is refused there with RPL_ERR_FORMAT, and only then),
 *    its work and the coefficient model, as on HIER;
 * 2. an I-frame's synthesis of a fixed pattern of quantised coefficients in it;
 * 3. the block pyramid from positions (the decoded I-frame's, as in the decoder, or the
 *    target's geometry), with the rule, start, sweeps and even_first the control word picks,
 *    and the closed loop in it: the quantised analysis of those positions, synthesised again,
 *    gives exactly the analysis's reconstruction (common/quant.h);
 * 4. the coefficient model rebound to the block pyramid and its reference set.
 * Always-on invariants: builds fail only with RPL_ERR_NOMEM, or RPL_ERR_FORMAT on exactly
 * the hierarchies validate refuses (then nothing further runs); one coefficient per vertex
 * (wavelet mode is critically sampled); the closed loop is bit-exact. */
#ifndef RPL_FUZZ_FUZZ_STAGES_H
#define RPL_FUZZ_FUZZ_STAGES_H

#include "fuzz.h"

#include <math.h>

#include "common/coefmodel.h"
#include "common/hierarchy.h"
#include "common/pyramid.h"
#include "common/quant.h"

/* xyz: 3 * levels[0].nverts finite floats; ctl: any bits (the pyramid and model parameters
 * within the ranges the coder block allows). */
static inline void fuzz_hier_stages(const rpl_hierarchy *h, const float *xyz, uint32_t ctl)
{
    const uint32_t nv = h->levels[0].nverts, n = h->nlevels - 1;
    rpl_pyramid_params pp;
    rpl_pyramid_default_params(&pp);
    pp.gs_sweeps = ctl & 15;
    pp.gs_step = 0.25 + 0.25 * ((ctl >> 4) & 7); /* in (0, 2) */
    pp.start = (rpl_sweep_start)((ctl >> 7) & 3);
    pp.even_first = (ctl >> 9) & 1;
    pp.relax.rule = (rpl_relax_rule)((ctl >> 10) % 3);
    pp.wavelet_only = 1;
    rpl_pyramid_params ppu = pp;
    ppu.relax.rule = RPL_RELAX_UNIFORM;
    const uint32_t lag = (ctl >> 12) & 1 ? 2 + ((ctl >> 13) & 7) : 0;
    double steps[RPL_HIER_MAX_LEVELS], isteps[RPL_HIER_MAX_LEVELS];
    for (uint32_t k = 0; k < n; k++) {
        steps[k] = ldexp(1e-3, (int)k);
        isteps[k] = 0.25 * steps[k];
    }
    const rpl_quantizer q = {0.5 * (n ? steps[n - 1] : 1e-3), steps, 1.5};
    const rpl_quantizer qi = {0.25 * q.coarse_step, isteps, 1.5};

    float *zero = calloc(3 * (size_t)nv, sizeof(float));
    float *rec = malloc(sizeof(float) * 3 * (size_t)nv);
    FUZZ_CHECK(zero && rec);
    rpl_pyramid pu, pd;
    rpl_pyramid_work w;
    rpl_coef_model m;
    rpl_diag d;
    const int valid = rpl_hierarchy_validate(h, &d) == RPL_OK;
    int st = rpl_pyramid_build_checked(&pu, NULL, h, zero, &ppu, &d);
    if (st == RPL_ERR_FORMAT)
        fuzz_check_diag(&d, st, "");
    FUZZ_CHECK(st == RPL_OK || st == RPL_ERR_NOMEM || (st == RPL_ERR_FORMAT && !valid));
    FUZZ_CHECK(st != RPL_OK || valid);
    if (st == RPL_OK) {
        FUZZ_CHECK(rpl_pyramid_work_init(&w, NULL, &pu) == RPL_OK);
        const size_t nc = rpl_pyramid_ncoef(&pu, RPL_MODE_WAVELET);
        FUZZ_CHECK(nc == nv);
        FUZZ_CHECK(rpl_coef_model_init(&m, NULL, &pu, lag) == RPL_OK);
        int32_t *qc = malloc(sizeof(int32_t) * 3 * nc);
        double *recon = malloc(sizeof(double) * 3 * (size_t)nv);
        FUZZ_CHECK(qc && recon);
        for (size_t i = 0; i < 3 * nc; i++) /* small residuals, as an I-frame's */
            qc[i] = (int32_t)((uint32_t)(i * 2654435761u + ctl) >> 28) - 8;
        /* the decoder's output of an I-frame: floats, all finite at these steps */
        FUZZ_CHECK(rpl_pyramid_synthesize_quantized_float(&pu, &w, &qi, qc, rec) == nv);
        rpl_pyramid_free(&pu);
        const float *ref = (ctl >> 16) & 1 ? rec : xyz; /* the decoded I-frame, or geometry */
        st = rpl_pyramid_build_checked(&pd, NULL, h, ref, &pp, &d);
        FUZZ_CHECK(st == RPL_OK || st == RPL_ERR_NOMEM);
        if (st == RPL_OK) {
            double *syn = malloc(sizeof(double) * 3 * (size_t)nv);
            FUZZ_CHECK(syn != NULL);
            rpl_pyramid_analyze_quantized(&pd, &w, &q, 0.2, ref, qc, recon);
            rpl_pyramid_synthesize_quantized(&pd, &w, &q, qc, syn);
            FUZZ_CHECK(!memcmp(syn, recon, sizeof(double) * 3 * (size_t)nv));
            free(syn);
            FUZZ_CHECK(rpl_coef_model_rebind(&m, &pd) == RPL_OK);
            rpl_coef_model_set_reference(&m, qc);
            rpl_pyramid_free(&pd);
        }
        free(qc);
        free(recon);
        rpl_coef_model_free(&m);
        rpl_pyramid_work_free(&w);
    }
    free(zero);
    free(rec);
}

#endif
