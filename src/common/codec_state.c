/* The block and frame state machine of codec v2, shared by the encoder and the decoder; see
 * codec_state.h. */
#include "common/codec_state.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "common/quant.h"

void rpl_codec_config_from_block(rpl_codec_config *cfg, const rpl_coder_block *cb)
{
    memset(cfg, 0, sizeof *cfg);
    rpl_pyramid_default_params(&cfg->pp);
    cfg->pp.gs_sweeps = cb->gs_sweeps;
    cfg->pp.gs_step = cb->gs_step;
    cfg->pp.start = (rpl_sweep_start)cb->start;
    cfg->pp.even_first = cb->even_first;
    cfg->pp.relax.rule = (rpl_relax_rule)cb->relax_rule;
    cfg->pp.relax.feature_sigma = cb->feature_sigma;
    cfg->pp.wavelet_only = 1; /* memory: only what wavelet mode reads */
    cfg->ppu = cfg->pp;
    /* v8: the block pyramids' steps shaped per vertex (the I-frame pyramid's weights are
     * geometry-free: it has no lengths to shape by) */
    cfg->pp.shape.alpha4 = cb->shape_alpha4;
    cfg->pp.shape.clamp = cb->shape_clamp;
    cfg->pp.shape.tangent = cb->shape_tangent;
    cfg->pp.shape.levels = cb->shape_levels;
    cfg->ppu.relax.rule = (rpl_relax_rule)cb->iframe_rule;
    cfg->deadzone = cb->deadzone;
    cfg->iframe_ratio = cb->iframe_ratio;
    cfg->tangent_ratio = cb->tangent_ratio;
    cfg->long_lag = cb->long_lag;
    cfg->version = cb->version;
    cfg->block_iframe_ratio = cb->block_iframe_ratio;
    cfg->window = cb->window;
    cfg->lookahead = 0;
    cfg->check = 1; /* a stream's hierarchies: validated before anything is built on them */
}

void rpl_codec_free(rpl_codec *c)
{
    if (!c)
        return;
    rpl_pyramid_free(&c->pd);
    rpl_pyramid_free(&c->pu);
    rpl_pyramid_work_free(&c->w);
    rpl_coef_model_free(&c->m);
    rpl_win_model_free(&c->wm);
    rpl_free(c->mem, c->wbuf);
    rpl_win_store_free(&c->ws[0], c->mem);
    rpl_win_store_free(&c->ws[1], c->mem);
    rpl_free(c->mem, c->rows[0]);
    rpl_free(c->mem, c->rows[1]);
    rpl_free(c->mem, c->xf);
    rpl_hierarchy_free(&c->own);
    rpl_free(c->mem, c->qc);
    rpl_free(c->mem, c->recf);
    rpl_free(c->mem, c->reff);
    memset(c, 0, sizeof *c);
}

static int build(rpl_codec *c, rpl_pyramid *p, const float *ref, const rpl_pyramid_params *pp,
                 rpl_topology *topo, const char *what, rpl_diag *dg);

int rpl_codec_init(rpl_codec *c, const rpl_codec_config *cfg, const rpl_hierarchy *hs,
                   rpl_diag *dg)
{
    memset(c, 0, sizeof *c);
    if (!cfg || !hs || hs->nlevels < 1 || hs->nlevels > RPL_HIER_MAX_LEVELS)
        return rpl_fail(dg, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "no hierarchy");
    c->mem = cfg->mem;
    c->pp = cfg->pp;
    c->ppu = cfg->ppu;
    /* the I-frame's pyramid keeps its level topologies for the block's pyramid that follows
     * it on the same hierarchy (rpl_codec_end_frame()): the same connectivity is not built
     * twice */
    c->ppu.keep_topology = c->ppu.wavelet_only;
    c->deadzone = cfg->deadzone;
    c->iframe_ratio = cfg->iframe_ratio;
    c->tangent_ratio = cfg->tangent_ratio;
    c->version = cfg->version;
    c->block_iframe_ratio = cfg->block_iframe_ratio;
    c->check = cfg->check;
    c->record = cfg->record;
    c->promise = cfg->promise;
    c->promise_at = cfg->promise_at;
    c->window = cfg->window;
    c->lookahead = cfg->window && cfg->lookahead;
    c->hs = c->cur = hs;
    c->nverts = hs->levels[0].nverts;
    c->n = hs->nlevels - 1;
    c->kind = RPL_BLCK_STREAM;
    const size_t nv = c->nverts ? c->nverts : 1;
    c->recf = rpl_calloc(c->mem, 3 * nv, sizeof(float));
    c->reff = rpl_calloc(c->mem, 3 * nv, sizeof(float));
    int st = RPL_ERR_NOMEM;
    if (!c->recf || !c->reff) {
        rpl_fail(dg, st, RPL_NOWHERE, "out of memory");
        goto fail;
    }
    /* geometry-free weights: the positions (zeros) are not read; the hierarchy is validated
     * as the pyramid is built on it, before it is used */
    if ((st = build(c, &c->pu, c->recf, &c->ppu, NULL, "the pyramid", dg)) < 0)
        goto fail;
    if ((st = rpl_pyramid_work_init(&c->w, c->mem, &c->pu)) < 0 ||
        (cfg->keep_frames && (st = rpl_pyramid_work_add_frames(&c->w, &c->pu)) < 0) ||
        (st = rpl_coef_model_init(&c->m, c->mem, &c->pu, cfg->long_lag)) < 0) {
        rpl_fail(dg, st, RPL_NOWHERE, "the pyramid's work and model: %s", rpl_strerror(st));
        goto fail;
    }
    c->nc = rpl_pyramid_ncoef(&c->pu, RPL_MODE_WAVELET);
    const size_t rsize = sizeof(int32_t) * 3 * (c->nc ? c->nc : 1);
    if (!(c->qc = rpl_alloc(c->mem, rsize)) ||
        (c->window && !c->lookahead && !(c->wbuf = rpl_alloc(c->mem, rsize * c->window))) ||
        (c->lookahead && (rpl_win_store_init(&c->ws[0], c->mem, c->nc, c->window) < 0 ||
                          rpl_win_store_init(&c->ws[1], c->mem, c->nc, c->window) < 0 ||
                          !(c->rows[0] = rpl_alloc(c->mem, rsize)) ||
                          !(c->rows[1] = rpl_alloc(c->mem, rsize)) ||
                          !(c->xf = rpl_alloc(c->mem, sizeof(float) * 3 * nv)))) ||
        (c->window && (rpl_win_model_init(&c->wm, c->mem, c->n + 1, c->nc, c->version) < 0 ||
                       rpl_win_model_bind_topo(&c->wm, hs, c->pu.topo) < 0))) {
        st = rpl_fail(dg, RPL_ERR_NOMEM, RPL_NOWHERE, "out of memory");
        goto fail;
    }
    c->wplay = c->wbuf;
    c->sfill = c->sdec = &c->ws[0];
    c->splay = &c->ws[1];
    c->fq = rpl_coef_model_frame(&c->m);
    return RPL_OK;
fail:
    rpl_codec_free(c);
    return st;
}

/* Builds pyramid p of the current hierarchy with weights from ref, on its level topologies
 * topo when not NULL (taken: rpl_pyramid_take_topology() of a pyramid on the same
 * hierarchy, so the hierarchy was checked already): with c->check, the
 * hierarchy's every level is validated by the first pyramid built on it
 * (rpl_pyramid_build_checked()), so a stream's hierarchy is never used unchecked; the later
 * ones on the same hierarchy (HIER's: for the codec's life) skip the check, which depends on
 * the hierarchy alone (not on ref) and so would pass again: the same pyramid (pyramid.h),
 * the same errors, fewer instructions. Failures fill dg ("what: ..."). */
static int build(rpl_codec *c, rpl_pyramid *p, const float *ref, const rpl_pyramid_params *pp,
                 rpl_topology *topo, const char *what, rpl_diag *dg)
{
    const int checked = c->check && !c->cur_checked;
    if (checked) /* not reached: topologies come from a build on the same, checked hierarchy */
        rpl_pyramid_free_topology(c->mem, topo, c->cur->nlevels);
    int st = checked ? rpl_pyramid_build_checked(p, c->mem, c->cur, ref, pp, dg)
                     : rpl_pyramid_build_from(p, c->mem, c->cur, ref, pp, topo);
    if (st >= 0 && checked) {
        c->cur_checked = 1;
        c->hs_checked |= c->cur == c->hs;
    }
    if (st < 0 && !(st == RPL_ERR_FORMAT && checked))
        rpl_fail(dg, st, RPL_NOWHERE, "%s: %s", what, rpl_strerror(st));
    if (st < 0 || (!c->record && !c->promise))
        return st;
    /* the size announcement: what the encoder's closed loop builds, the decoder builds
     * (the same hierarchies and reference frames), so the counts recorded here bound it */
    rpl_sizes z;
    rpl_pyramid_sizes(p, &z);
    if (c->record && rpl_sizes_fold(c->record, &z) < 0)
        st = rpl_fail(dg, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "%s: a hierarchy of %u levels",
                      what, z.nlevels);
    if (st >= 0 && c->promise && (st = rpl_sizes_check(c->promise, &z, c->promise_at, dg)) < 0)
        rpl_pyramid_free(p);
    return st;
}

/* The block's hierarchy becomes borrowed or taken, or HIER's when both are NULL; the
 * pyramids refer to the old one, so they go first. */
static void switch_hierarchy(rpl_codec *c, const rpl_hierarchy *borrowed, rpl_hierarchy *taken)
{
    rpl_pyramid_free(&c->pd);
    rpl_pyramid_free(&c->pu);
    /* c->own may still be the current one: released only once nothing refers to it */
    rpl_hierarchy old = c->own;
    memset(&c->own, 0, sizeof c->own);
    if (taken) {
        c->own = *taken;
        memset(taken, 0, sizeof *taken);
        c->cur = &c->own;
    } else {
        c->cur = borrowed ? borrowed : c->hs;
    }
    rpl_hierarchy_free(&old);
    c->generation++;
    /* a new hierarchy: its first pyramid checks it (HIER's only once, memory.c counts it so) */
    c->cur_checked = c->cur == c->hs && c->hs_checked;
}

int rpl_codec_fixed_weights(const rpl_codec *c)
{
    return c->version >= 3 && c->have_ref && !c->first_block;
}

/* v6: band 0's virtual neighbours on the current hierarchy from the stream's reference
 * frame (none before it is known). After every rpl_win_model_bind() and once the reference
 * frame is decoded: both sides then hold the same lists before any window that reads them.
 * The reference frame, not the block's own I-frame: a decoder reading ahead decodes a
 * block's first window before its I-frame (rpl_codec_cross()). */
static void place_pieces(rpl_codec *c)
{
    if (c->window)
        rpl_win_model_place(&c->wm, c->cur, c->have_ref ? c->reff : NULL);
}

/* The I-frame's or the seamless start's reference: recf re-analysed in pd with the block's
 * quantiser predicts the next frame. */
static void set_reference(rpl_codec *c)
{
    rpl_pyramid_analyze_quantized(&c->pd, &c->w, &c->q, c->deadzone, c->recf, c->qc, NULL);
    if (c->window) /* the windows' values are fixed-point */
        for (size_t i = 0; i < 3 * c->nc; i++) {
            const int64_t v = (int64_t)c->qc[i] * (1 << RPL_WIN_FRAC);
            c->qc[i] = (int32_t)(v > RPL_QUANT_MAX ? RPL_QUANT_MAX : v < -RPL_QUANT_MAX ? -RPL_QUANT_MAX : v);
        }
    rpl_coef_model_set_reference(&c->m, c->qc);
}

static void keep_hash(rpl_codec *c);

/* A v3 block I-frame's quantiser (intra in pd) of a BLCK's steps: block_iframe_ratio times
 * them, into q (its steps in bsteps, c->n of them). */
static void block_iframe_quantizer(const rpl_codec *c, double coarse, const double *steps,
                                   rpl_quantizer *q, double *bsteps)
{
    q->coarse_step = c->block_iframe_ratio * coarse;
    for (uint32_t k = 0; k < c->n; k++)
        bsteps[k] = c->block_iframe_ratio * steps[k];
    q->step = bsteps;
    q->tangent_ratio = c->tangent_ratio;
}

/* No window plays or waits. */
static void win_clear(rpl_codec *c)
{
    c->win_len = c->win_pos = c->win_queued = 0;
    c->xheld = 0;
    c->xq = 0;
    c->xi_ready = 0;
    if (c->lookahead) {
        rpl_win_store_clear(c->sfill);
        rpl_win_store_clear(c->splay);
        c->pw = c->pt = 0;
    }
}

int rpl_codec_begin_block(rpl_codec *c, unsigned kind, unsigned weights,
                          const rpl_hierarchy *borrowed, rpl_hierarchy *taken, double coarse,
                          const double *steps, int first_block, rpl_diag *dg)
{
    const rpl_hierarchy *nh = taken ? taken : borrowed;
    if (c->in_frame || kind >= RPL_BLCK_KINDS || (borrowed && taken) ||
        (kind == RPL_BLCK_SEAMLESS && !nh) ||
        (kind == RPL_BLCK_STREAM && nh) || (c->n && !steps)) {
        rpl_hierarchy_free(taken); /* taken is consumed whatever happens */
        return rpl_fail(dg, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "a block begun wrongly");
    }
    keep_hash(c);
    c->q.coarse_step = coarse;
    c->qi.coarse_step = c->iframe_ratio * coarse;
    block_iframe_quantizer(c, coarse, steps, &c->qb, c->bsteps);
    for (uint32_t k = 0; k < c->n; k++) {
        c->steps[k] = steps[k];
        c->isteps[k] = c->iframe_ratio * steps[k];
    }
    /* the window frames' values are fixed-point: steps scaled by 2^-RPL_WIN_FRAC (exact) */
    const double wscale = 1.0 / (double)(1 << RPL_WIN_FRAC);
    c->qw.coarse_step = coarse * wscale;
    for (uint32_t k = 0; k < c->n; k++)
        c->wsteps[k] = steps[k] * wscale;
    c->q.step = c->steps;
    c->qi.step = c->isteps;
    c->qw.step = c->wsteps;
    c->q.tangent_ratio = c->qi.tangent_ratio = c->qw.tangent_ratio = c->tangent_ratio;
    const int held = c->xheld && kind == RPL_BLCK_STREAM; /* its first windows, decoded */
    if (held) {
        /* the last block's windows are over (win_pos == win_len, none queued); the held ones
         * play after its I-frame: next in the playing store when they are there (decoded
         * after windows queued in their store, which then played), else from the other */
        if (c->xstore == c->splay) {
            c->win_len += c->xq;
        } else {
            c->win_len = c->win_pos = 0;
            rpl_win_store_clear(c->splay);
            c->pw = c->pt = 0;
            c->win_queued = c->xq;
        }
        c->xheld = 0;
        c->xq = 0;
    } else {
        win_clear(c);
    }
    c->first_block = first_block;
    c->kind = kind;
    c->in_block = 0;
    int st;
    if (kind == RPL_BLCK_SEAMLESS) {
        if (!c->have_prev) {
            rpl_hierarchy_free(taken);
            return rpl_fail(dg, RPL_ERR_FORMAT, RPL_NOWHERE,
                            "it continues a block that was not decoded");
        }
        /* the transition's hierarchy, weights from the last frame (or the reference frame),
         * and the last frame re-analysed in them predicts the next one; contexts carry over */
        switch_hierarchy(c, borrowed, taken);
        st = build(c, &c->pd, weights == RPL_WEIGHTS_REFERENCE ? c->reff : c->recf, &c->pp,
                   NULL, "the block's pyramid", dg);
        if (st >= 0 && ((st = rpl_coef_model_rebind(&c->m, &c->pd)) < 0 ||
                        (c->window && (st = rpl_win_model_bind(&c->wm, c->cur)) < 0)))
            rpl_fail(dg, st, RPL_NOWHERE, "the coefficient model: %s", rpl_strerror(st));
        if (st < 0)
            return st;
        place_pieces(c);
        set_reference(c);
        return RPL_OK;
    }
    const rpl_hierarchy *target = nh ? nh : c->hs;
    const int moved = target != c->cur;
    if (moved)
        switch_hierarchy(c, borrowed, taken); /* the coefficient parents follow it (below) */
    if (rpl_codec_fixed_weights(c)) {
        /* v3, a later random-access block: the reference frame's weights on the block's
         * hierarchy; on HIER's (or the same own one) there is nothing to build */
        if (!c->pd.nlevels) {
            if ((st = build(c, &c->pd, c->reff, &c->pp, NULL, "the block's pyramid", dg)) < 0)
                return st;
        }
    } else if (!c->pu.nlevels) {
        /* the geometry-free pyramid of the I-frame (recf is not read). One pyramid at a
         * time (memory): the last block's pd goes first, as the I-frame rebuilds it anyway
         * (a v1 / v2 random-access block, or a seek back to the first block) */
        rpl_pyramid_free(&c->pd);
        if ((st = build(c, &c->pu, c->recf, &c->ppu, NULL, "the I-frame pyramid", dg)) < 0)
            return st;
    }
    if (moved && ((st = rpl_coef_model_rebind(&c->m, c->pd.nlevels ? &c->pd : &c->pu)) < 0 ||
                  (c->window && (st = rpl_win_model_bind(&c->wm, c->cur)) < 0)))
        return rpl_fail(dg, st, RPL_NOWHERE, "the coefficient model: %s", rpl_strerror(st));
    if (moved)
        place_pieces(c);
    rpl_coef_model_reset(&c->m);
    if (c->window && !held) /* else reset when its first window was begun (rpl_codec_cross) */
        rpl_win_model_reset(&c->wm);
    return RPL_OK;
}

void rpl_codec_cross(rpl_codec *c)
{
    rpl_win_model_reset(&c->wm);
    c->xheld = 1;
    c->xi_ready = 0;
}

int rpl_codec_iframe_begin_ahead(rpl_codec *c, double coarse, const double *steps)
{
    if (!c->lookahead || !c->xheld || c->in_frame || c->version < 3 || !c->have_ref ||
        !c->pd.nlevels || c->cur != c->hs)
        return RPL_ERR_INVALID_ARG;
    c->xi_ready = 0;
    block_iframe_quantizer(c, coarse, steps, &c->xqb, c->xbsteps);
    if (rpl_quantizer_check(&c->pd, &c->xqb) < 0)
        return RPL_ERR_INVALID_ARG;
    rpl_coef_model_reset_contexts(&c->m);
    c->xi_at = 0;
    c->xi_ready = 4;
    return RPL_OK;
}

int rpl_codec_iframe_coefs_ahead(rpl_codec *c, rpl_rc_dec *rd, size_t end, int32_t *resid)
{
    if (c->xi_ready != 4 || c->in_frame)
        return RPL_ERR_INVALID_ARG;
    size_t bad = 0;
    int st = rpl_coef_decode_iframe_span(&c->m, rd, c->qc, &c->xi_at, end, &bad, resid);
    if (st >= 0 && c->xi_at == c->m.ncoef)
        st = rpl_rc_dec_end(rd);
    if (st < 0) {
        c->xi_ready = 0; /* nothing held: the block decodes it when it starts */
        return st;
    }
    if (c->xi_at == c->m.ncoef)
        c->xi_ready = 1;
    return RPL_OK;
}

int rpl_codec_iframe_ahead(rpl_codec *c, rpl_rc_dec *rd, double coarse, const double *steps,
                           int32_t *resid)
{
    const int st = rpl_codec_iframe_begin_ahead(c, coarse, steps);
    return st < 0 ? st : rpl_codec_iframe_coefs_ahead(c, rd, SIZE_MAX, resid);
}

/* Bytes of level 1's positions in the work (the coarse part of a split synthesis), or 0
 * when there is no level 1 or they do not fit in xf, the held I-frame's positions, which
 * keep them between the two parts (xf is written only by the second). */
static size_t coarse_part_bytes(const rpl_codec *c)
{
    if (c->n == 0)
        return 0;
    const size_t b = sizeof(double) * c->pd.stride * c->pd.h->levels[1].nverts;
    return b <= sizeof(float) * 3 * (size_t)c->nverts ? b : 0;
}

int rpl_codec_iframe_synth_coarse(rpl_codec *c)
{
    if (c->xi_ready != 1 || c->in_frame)
        return RPL_ERR_INVALID_ARG;
    const size_t b = coarse_part_bytes(c);
    if (!b)
        return RPL_OK; /* all of it in rpl_codec_iframe_synth_ahead() */
    rpl_pyramid_synthesize_level(&c->pd, &c->w, &c->xqb, c->qc, 1);
    memcpy(c->xf, c->w.x[1], b);
    c->xi_ready = 3;
    return RPL_OK;
}

int rpl_codec_iframe_synth_ahead(rpl_codec *c)
{
    if ((c->xi_ready != 1 && c->xi_ready != 3) || c->in_frame)
        return RPL_ERR_INVALID_ARG;
    if (c->xi_ready == 3) { /* the finest level from level 1's positions, put back */
        memcpy(c->w.x[1], c->xf, coarse_part_bytes(c));
        rpl_pyramid_synthesize_from(&c->pd, &c->w, &c->xqb, c->qc, 1, 0);
    } else {
        rpl_pyramid_synthesize_level(&c->pd, &c->w, &c->xqb, c->qc, 0);
    }
    c->xi_ready = 0;
    if (c->pd.kern.to_float(c->w.x[0], c->nverts, c->xf) < c->nverts)
        return RPL_ERR_FORMAT;
    /* its state hash now: the re-analysis at the block's start overwrites qc */
    c->xi_coef_hash = rpl_state_hash_i32(RPL_STATE_HASH_SEED, c->qc, 3 * c->nc);
    c->xi_frame_hash = rpl_state_hash_f32(RPL_STATE_HASH_SEED, c->xf, 3 * (size_t)c->nverts);
    c->xi_ready = 2;
    return RPL_OK;
}

int rpl_codec_held_iframe(rpl_codec *c)
{
    if (c->xi_ready != 2 || c->in_frame || c->in_block || c->kind != RPL_BLCK_STREAM ||
        !rpl_codec_fixed_weights(c) || !c->window)
        return RPL_ERR_INVALID_ARG;
    c->xi_ready = 0;
    /* rpl_codec_end_frame() of a block I-frame: its coefficients would become q1 and enter
     * the history, which the re-analysis then restarts (rpl_coef_model_set_reference()), so
     * only the hash keeps them */
    c->in_block = 1;
    memcpy(c->recf, c->xf, sizeof(float) * 3 * (size_t)c->nverts);
    c->have_prev = 1;
    c->synth = 1;
    c->coef_hash = c->xi_coef_hash;
    c->frame_hash = c->xi_frame_hash;
    c->hashed = 1;
    c->fp = &c->pd;
    set_reference(c);
    return RPL_OK;
}

int rpl_codec_windowed(const rpl_codec *c)
{
    return c->window && !(c->in_block == 0 && c->kind != RPL_BLCK_SEAMLESS);
}

void rpl_codec_window(rpl_codec *c, uint32_t len, const rpl_pyramid **p,
                      const rpl_quantizer **q)
{
    rpl_win_model_set_len(&c->wm, len);
    c->wlen = len;
    c->wfill = c->win_queued; /* after the windows queued in wbuf */
    if (c->lookahead) {
        c->sdec = c->sfill;
        rpl_win_store_begin(c->sdec, len);
    }
    *p = &c->pd;
    *q = &c->qw;
}

/* The windows queued start playing (the playing ones are over): with lookahead their
 * store becomes the playing one (wbuf without: it is both). */
static void play_queued(rpl_codec *c)
{
    if (c->lookahead) {
        rpl_win_store *x = c->splay;
        c->splay = c->sfill;
        c->sfill = x;
        rpl_win_store_clear(x);
        c->pw = c->pt = 0;
    }
    c->win_len = c->win_queued;
    c->win_pos = 0;
    c->win_queued = 0;
}

void rpl_codec_window_end(rpl_codec *c)
{
    /* its frames enter the model one at a time as they end (rpl_codec_end_frame()) */
    if (c->xheld) { /* the next block's: they wait for its start (rpl_codec_begin_block()) */
        c->xq += c->wlen;
        c->xstore = c->sdec;
        return;
    }
    if (c->lookahead && c->sdec == c->splay) {
        /* its store began playing meanwhile (the windows queued before it): it plays after
         * them, in that store */
        c->win_len += c->wlen;
        return;
    }
    c->win_queued += c->wlen;
    if (c->win_pos == c->win_len) /* nothing plays: it plays now (else after the playing) */
        play_queued(c);
}

/* The values of the next frame of the playing windows into c->fq: wbuf's row, or (with
 * lookahead) its prediction plus its row of the store. */
static void window_frame(rpl_codec *c)
{
    c->fq_prev = c->fq;
    if (!c->lookahead) {
        c->fq = c->wplay + (size_t)c->win_pos * 3 * c->nc;
        c->fw_len = c->win_len; /* one window at a time */
        c->fw_last = c->win_pos + 1 == c->win_len;
        return;
    }
    const rpl_win_store *s = c->splay;
    if (c->pt == s->win[c->pw].len) {
        c->pw++;
        c->pt = 0;
    }
    const uint32_t len = s->win[c->pw].len;
    c->row_sel ^= 1;
    rpl_win_frame(&c->wm.kern, s, c->pw, c->pt, &c->m, c->rows[c->row_sel]);
    c->fq = c->rows[c->row_sel];
    c->fw_len = len;
    c->fw_last = ++c->pt == len;
}

/* A window's frame ends: into the long-term history, and after the window's last frame its
 * last two frames become q1 and q2 (the old q1 q2 when the window has one frame). */
static void window_commit(rpl_codec *c)
{
    rpl_coef_model *m = &c->m;
    rpl_coef_model_end_frame(m, c->fq);
    if (!c->fw_last)
        return;
    const size_t bytes = sizeof(int32_t) * 3 * c->nc;
    int32_t *q1 = m->prev;
    if (c->fw_len >= 2) {
        memcpy(m->prev2, c->fq_prev, bytes);
    } else {
        m->prev = m->prev2;
        m->prev2 = q1;
    }
    memcpy(m->prev, c->fq, bytes);
}

void rpl_codec_release(rpl_codec *c, int drop_own)
{
    keep_hash(c);
    rpl_pyramid_free(&c->pd);
    rpl_pyramid_free(&c->pu);
    if (drop_own && c->cur != c->hs)
        switch_hierarchy(c, NULL, NULL);
}

int rpl_codec_frame(rpl_codec *c, const rpl_pyramid **p, const rpl_quantizer **q)
{
    const int iframe = c->in_block == 0 && c->kind != RPL_BLCK_SEAMLESS;
    if (!iframe && c->win_pos == c->win_len && c->win_queued)
        play_queued(c);
    if (!iframe && c->win_pos < c->win_len) {
        /* a frame of the window: its values are its row */
        window_frame(c);
        if (++c->win_pos == c->win_len && !c->win_queued)
            c->win_len = c->win_pos = 0;
        *p = c->fp = &c->pd;
        *q = &c->qw;
        c->in_frame = 4;
        return 0;
    }
    c->fq = rpl_coef_model_frame(&c->m);
    *p = iframe ? &c->pu : &c->pd;
    *q = iframe ? &c->qi : &c->q;
    c->in_frame = 1 + iframe;
    if (iframe && rpl_codec_fixed_weights(c)) {
        *p = &c->pd; /* intra, in the first I-frame's weights */
        *q = &c->qb;
        c->in_frame = 3;
    }
    c->fp = *p;
    return iframe;
}

int rpl_codec_needs_reconstruction(const rpl_codec *c, int iframe, int last_of_block,
                                   int next_seamless)
{
    /* an I-frame coded in pu gives the block's weights; one coded in pd (v3) gives nothing
     * but, with windows, the reference of the first window (its re-analysis) */
    return (iframe && (c->in_frame != 3 || c->window)) || (last_of_block && next_seamless);
}

int rpl_codec_end_frame(rpl_codec *c, const double *rec, size_t *bad_vertex, rpl_diag *dg)
{
    const int iframe = c->in_frame == 2, block_iframe = c->in_frame == 3;
    const int windowed = c->in_frame == 4;
    if (!c->in_frame || ((iframe || (block_iframe && c->window)) && !rec))
        return rpl_fail(dg, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "a frame ended wrongly");
    c->in_frame = 0;
    /* the frame's coefficients (both sides put them there) become q1 for the next frame
     * (a window's once the window is over) and join the long-term history; c->fq still
     * points at them (rpl_codec_state_hash() hashes them when asked) */
    if (windowed)
        window_commit(c);
    else
        rpl_coef_model_commit_frame(&c->m);
    c->in_block++;
    c->hashed = 0;
    c->synth = 0;
    c->have_prev = 0;
    if (!rec)
        return RPL_OK;
    /* the positions rounded to float from the frame pyramid's layout */
    const uint32_t bad = c->fp->kern.to_float(rec, c->nverts, c->recf);
    if (bad < c->nverts) {
        if (bad_vertex)
            *bad_vertex = bad;
        return rpl_fail(dg, RPL_ERR_FORMAT, RPL_NOWHERE,
                        "vertex %u decodes to a non-finite position", bad);
    }
    const size_t n3 = 3 * (size_t)c->nverts;
    c->have_prev = 1;
    c->synth = 1;
    if (iframe || (block_iframe && c->window)) {
        /* the re-analysis below overwrites q1, where the frame's coefficients are: hashed
         * now */
        rpl_codec_state_hash(c, &c->coef_hash, &c->frame_hash);
        c->hashed = 1;
    }
    if (iframe) {
        /* the block's weights from its decoded I-frame, and the prediction of the next
         * frame: this one re-analysed in them. One pyramid at a time (memory): the
         * geometry-free one goes first (a later random-access block builds it again; in v3
         * only a seek back to the first block does), but for its level topologies: the
         * same hierarchy's, which the block's pyramid takes instead of building them */
        memcpy(c->reff, c->recf, sizeof(float) * n3);
        rpl_pyramid_free(&c->pd);
        rpl_topology *topo = rpl_pyramid_take_topology(&c->pu);
        rpl_pyramid_free(&c->pu);
        int st = build(c, &c->pd, c->recf, &c->pp, topo, "the block's pyramid", dg);
        if (st < 0)
            return st;
        set_reference(c);
        if (c->version >= 3 && c->first_block) {
            c->have_ref = 1; /* v3: every later random-access block's weights */
            place_pieces(c);
        }
    } else if (block_iframe && c->window) {
        /* v4 windows: the I-frame coded in pd predicts the first window through its
         * re-analysis with the block's quantiser (its own steps are block_iframe_ratio's) */
        set_reference(c);
    }
    return RPL_OK;
}

int rpl_codec_fork(rpl_codec *dst, const rpl_codec *src)
{
    if (!dst || !src || dst == src || dst->hs != src->hs || dst->nverts != src->nverts ||
        dst->nc != src->nc || dst->in_frame || src->in_frame)
        return RPL_ERR_INVALID_ARG;
    int st = rpl_coef_model_copy(&dst->m, &src->m);
    if (st < 0)
        return st;
    const size_t n3 = 3 * (size_t)src->nverts;
    memcpy(dst->recf, src->recf, sizeof(float) * n3);
    memcpy(dst->reff, src->reff, sizeof(float) * n3);
    memcpy(dst->qc, src->qc, sizeof(int32_t) * 3 * src->nc);
    memcpy(dst->steps, src->steps, sizeof dst->steps);
    memcpy(dst->isteps, src->isteps, sizeof dst->isteps);
    memcpy(dst->bsteps, src->bsteps, sizeof dst->bsteps);
    dst->q = src->q;
    dst->qi = src->qi;
    dst->qb = src->qb;
    dst->q.step = dst->steps;
    dst->qi.step = dst->isteps;
    dst->qb.step = dst->bsteps;
    if (src->window) {
        rpl_win_model_copy(&dst->wm, &src->wm);
        memcpy(dst->wsteps, src->wsteps, sizeof dst->wsteps);
        dst->qw = src->qw;
        dst->qw.step = dst->wsteps;
    }
    win_clear(dst);
    dst->fq = rpl_coef_model_frame(&dst->m);
    dst->first_block = src->first_block;
    dst->kind = src->kind;
    dst->in_block = src->in_block;
    dst->have_prev = src->have_prev;
    dst->have_ref = src->have_ref;
    place_pieces(dst); /* its lists on its hierarchy, from the reference frame just copied */
    rpl_codec_state_hash(src, &dst->coef_hash, &dst->frame_hash);
    dst->hashed = 1;
    return RPL_OK;
}

void rpl_codec_forget_previous(rpl_codec *c)
{
    keep_hash(c);
    c->have_prev = 0;
    c->in_frame = 0;
    win_clear(c);
}

/* A 64-bit multiply-xorshift mix of a 32-bit word into a state (exact integer arithmetic:
 * the same on every platform). */
static inline uint64_t mix(uint64_t h, uint32_t v)
{
    h ^= v;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 32;
    return h;
}

/* The n 32-bit words at v (any alignment) into h. Four lanes take every fourth word each, so
 * that four multiply chains run at once (one chain waits on each multiply: a third of the
 * time per word); the tail words and the count go into lane 0, then the lanes into one. */
static uint64_t hash_words(uint64_t h, const void *v, size_t n)
{
    const unsigned char *p = v;
    uint64_t l0 = h, l1 = h ^ 0x632be59bd9b4e019ull, l2 = h ^ 0xc2b2ae3d27d4eb4full,
             l3 = h ^ 0x165667b19e3779f9ull;
    size_t i = 0;
    for (; i + 4 <= n; i += 4) {
        uint32_t w[4];
        memcpy(w, p + 4 * i, sizeof w);
        l0 = mix(l0, w[0]);
        l1 = mix(l1, w[1]);
        l2 = mix(l2, w[2]);
        l3 = mix(l3, w[3]);
    }
    for (; i < n; i++) {
        uint32_t w;
        memcpy(&w, p + 4 * i, sizeof w);
        l0 = mix(l0, w);
    }
    l0 = mix(l0, (uint32_t)n);
    l0 = mix(mix(l0, (uint32_t)l1), (uint32_t)(l1 >> 32));
    l0 = mix(mix(l0, (uint32_t)l2), (uint32_t)(l2 >> 32));
    return mix(mix(l0, (uint32_t)l3), (uint32_t)(l3 >> 32));
}

void rpl_codec_state_hash(const rpl_codec *c, uint64_t *coef_hash, uint64_t *frame_hash)
{
    if (c->hashed) {
        *coef_hash = c->coef_hash;
        *frame_hash = c->frame_hash;
        return;
    }
    *coef_hash = rpl_state_hash_i32(RPL_STATE_HASH_SEED, c->fq, 3 * c->nc);
    *frame_hash = c->synth ? rpl_state_hash_f32(RPL_STATE_HASH_SEED, c->recf,
                                                3 * (size_t)c->nverts)
                           : 0;
}

/* The last frame's hashes into coef_hash / frame_hash, before what they are computed from
 * may change (a block start resets or re-analyses q1; a seek forgets). */
static void keep_hash(rpl_codec *c)
{
    if (!c->hashed) {
        rpl_codec_state_hash(c, &c->coef_hash, &c->frame_hash);
        c->hashed = 1;
    }
}

uint64_t rpl_state_hash_i32(uint64_t h, const int32_t *v, size_t n)
{
    return hash_words(h, v, n);
}

uint64_t rpl_state_hash_f32(uint64_t h, const float *v, size_t n)
{
    return hash_words(h, v, n); /* the floats' bits */
}
