/* Coding a block plan into BLCK and FRAM chunks, with candidate cuts decided by trial
 * encodes; see blockcode.h. */
#include "encode/blockcode.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/bytes.h"
#include "common/diag.h"
#include "common/kernels.h"
#include "common/normals.h"
#include "common/pyramid.h"
#include "common/quant.h"
#include "encode/payload_write.h"

typedef struct rpl_frame_run frame_run;

/* The counters of a run, saved before a trial so that its frames can be taken back. */
typedef struct rpl_run_mark run_mark;
typedef struct rpl_window_aside window_aside;

static void run_free(frame_run *r)
{
    free(r->data);
    free(r->end);
    free(r->hash);
    free(r->rec);
    memset(r, 0, sizeof *r);
}

static void run_clear(frame_run *r)
{
    r->size = 0;
    r->n = 0;
    r->nchunks = 0;
    r->sq_err = 0;
    r->angle = 0;
    r->iframes_bytes = 0;
    r->coarse_bits = 0;
    r->win_dev = 0;
    memset(r->bands, 0, sizeof r->bands);
    r->other_basis = 0;
    r->learned = 0;
    r->learned_detail = 0;
}

static run_mark run_get_mark(const frame_run *r)
{
    run_mark m = {r->n,        r->nchunks, r->size,    r->iframes_bytes, r->coarse_bits,
                  r->sq_err,   r->angle,   r->win_dev, {0},           r->other_basis,
                  r->learned,  r->learned_detail};
    memcpy(m.bands, r->bands, sizeof m.bands);
    return m;
}

static void run_back_to(frame_run *r, const run_mark *m)
{
    r->n = m->n;
    r->nchunks = m->nchunks;
    r->size = m->size;
    r->iframes_bytes = m->iframes_bytes;
    r->coarse_bits = m->coarse_bits;
    r->sq_err = m->sq_err;
    r->angle = m->angle;
    r->win_dev = m->win_dev;
    memcpy(r->bands, m->bands, sizeof r->bands);
    r->other_basis = m->other_basis;
    r->learned = m->learned;
    r->learned_detail = m->learned_detail;
}

/* Room for one more chunk of `bytes` payload bytes holding `frames` frames (their hashes
 * and, with rec, their reconstructions). */
static int run_reserve(frame_run *r, size_t bytes, uint32_t frames, size_t n3, int hashes,
                       int rec)
{
    if (r->size + bytes > r->cap) {
        size_t cap = r->cap ? r->cap : 4096;
        while (cap < r->size + bytes)
            cap *= 2;
        uint8_t *d = realloc(r->data, cap);
        if (!d)
            return RPL_ERR_NOMEM;
        r->data = d;
        r->cap = cap;
    }
    if (r->nchunks == r->ccap) {
        uint32_t cap = r->ccap ? 2 * r->ccap : 32;
        size_t *e = realloc(r->end, sizeof *e * cap);
        if (!e)
            return RPL_ERR_NOMEM;
        r->end = e;
        r->ccap = cap;
    }
    if (r->n + frames > r->ncap) {
        uint32_t cap = r->ncap ? 2 * r->ncap : 32;
        while (cap < r->n + frames)
            cap *= 2;
        if (hashes) {
            uint64_t *h = realloc(r->hash, sizeof *h * 2 * cap);
            if (!h)
                return RPL_ERR_NOMEM;
            r->hash = h;
        }
        r->ncap = cap;
    }
    if (rec && r->n + frames > r->rec_cap) {
        uint32_t cap = r->rec_cap ? 2 * r->rec_cap : 8;
        while (cap < r->n + frames)
            cap *= 2;
        float *x = realloc(r->rec, sizeof *x * n3 * cap);
        if (!x)
            return RPL_ERR_NOMEM;
        r->rec = x;
        r->rec_cap = cap;
    }
    return RPL_OK;
}

/* Payload bytes of chunks i .. nchunks-1 of a run (from byte start), framing included. */
static uint64_t run_bytes_from(const frame_run *r, uint32_t i, size_t start)
{
    return (uint64_t)(r->size - start) + (uint64_t)(r->nchunks - i) * RPL_CHUNK_OVERHEAD;
}

/* The analysis' band coder (rpl_band_quantizer): the coefficient encoder, with the bits of
 * band 0 (the coarsest positions) counted into the run being coded. */
typedef struct band_ctx {
    rpl_coef_encoder *ce;
    rpl_rc_enc *e;
    double coarse_bits;
} band_ctx;

static void encode_band(void *user, uint32_t b, const double *u, size_t count, int32_t *q)
{
    band_ctx *bx = user;
    const double before = b == 0 ? rpl_rc_enc_bits(bx->e) : 0;
    rpl_coef_encode_band(bx->ce, b, u, count, q);
    if (b == 0)
        bx->coarse_bits += rpl_rc_enc_bits(bx->e) - before;
}

/* The error of a trial's frame f, reconstructed as rec, into r: the squared position errors,
 * and the normal error as the chord |u - v| between the unit normals (2 sin(angle / 2): the
 * angle for small angles, monotone, and exact in IEEE arithmetic, so the decisions are the
 * same on every build) of the vertices whose input normal is not degenerate (common/
 * normals.h), sqrt(2) (90 degrees) where only the reconstruction's is (encode/measure.h:
 * every version the same sum). The input's unit normals are kept (a slot per frame of a
 * window: bc->vn0) for the other codings of frame f: the other branch's, the window search's
 * other candidate. */
static void measure(rpl_block_coder *bc, uint32_t f, const float *rec, frame_run *r)
{
    const rpl_anim *a = bc->cfg.a;
    const uint32_t nv = a->mesh.nverts;
    const float *x = a->frames + 3 * (size_t)nv * f;
    const double se = bc->measure_sq_err(rec, x, 3 * (size_t)nv);
    const double thr = rpl_normal_threshold(bc->cfg.diagonal);
    const uint32_t slot = f % bc->nvn0;
    double *vn0 = bc->vn0 + RPL_MEASURE_STRIDE * (size_t)nv * slot;
    if (bc->vn0_frame[slot] != f) {
        bc->measure_unit(a->mesh.tris, a->mesh.ntris, nv, x, thr, vn0);
        bc->vn0_frame[slot] = f;
    }
    r->sq_err += se;
    r->angle += bc->measure_chords(a->mesh.tris, a->mesh.ntris, nv, rec, thr, vn0, bc->vn1);
}

/* The range coder's payload as run r's next chunk, of `frames` frames (first f) coded on
 * state `which`: a window's (window) after a byte holding its length (docs/bitstream.md
 * "Codec v4"). *size: the chunk's payload bytes. */
static int append_chunk(rpl_block_coder *bc, int which, uint32_t f, uint32_t frames,
                        int window, frame_run *r, size_t *size, rpl_diag *diag)
{
    const rpl_encoder_params *par = bc->cfg.params;
    const size_t n3 = 3 * (size_t)bc->cfg.a->mesh.nverts;
    const uint8_t *buf;
    size_t fsize;
    int st = rpl_rc_enc_finish(&bc->e, &buf, &fsize);
    if (st >= 0)
        st = run_reserve(r, fsize + (size_t)window, frames, n3, par->state_hashes != NULL,
                         which != bc->cur && par->reconstruction != NULL);
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: frame %u: %s", f, rpl_strerror(st));
    if (window)
        r->data[r->size++] = (uint8_t)frames;
    if (fsize)
        memcpy(r->data + r->size, buf, fsize);
    r->size += fsize;
    r->end[r->nchunks++] = r->size;
    *size = fsize + (size_t)window;
    return RPL_OK;
}

/* Ends frame f, begun on codec state `which` (rpl_codec_frame()) and coded into run r, whose
 * level-0 reconstruction is rec: the state's end of frame, the checks (block_iframe: a later
 * random-access block's I-frame, coded at block_iframe_ratio x the steps; q the frame's
 * quantiser, for the message), then what the caller wants of it. */
static int end_frame(rpl_block_coder *bc, int which, uint32_t f, const double *rec,
                     int block_iframe, const rpl_quantizer *q, frame_run *r, int measured,
                     rpl_diag *diag)
{
    const rpl_encoder_params *par = bc->cfg.params;
    const rpl_anim *a = bc->cfg.a;
    const uint32_t nv = a->mesh.nverts;
    const size_t n3 = 3 * (size_t)nv;
    const int trial = which != bc->cur;
    rpl_codec *c = &bc->cs[which];
    const float *x = a->frames + n3 * f;
    size_t bad = 0;
    rpl_diag fd;
    rpl_diag_clear(&fd);
    int st = rpl_codec_end_frame(c, rec, &bad, &fd);
    if (st < 0)
        return rpl_frame_check_end_failed(f, st, bad, &fd, diag);
    if ((st = rpl_frame_check_bound(bc->cfg.check, f, block_iframe, x, c->recf, nv, q, diag)) < 0)
        return st;
    if (par->reconstruction)
        memcpy(trial ? r->rec + n3 * r->n : par->reconstruction + n3 * f, c->recf,
               sizeof(float) * n3);
    if (measured)
        measure(bc, f, c->recf, r);
    if (par->state_hashes) {
        uint64_t *h = trial ? r->hash + 2 * (size_t)r->n : par->state_hashes + 2 * (size_t)f;
        rpl_codec_state_hash(c, &h[0], &h[1]);
        if (bc->aside.on)
            memcpy(bc->aside.hash + 2 * (size_t)bc->aside.n, h, 2 * sizeof *h);
    }
    if (bc->aside.on) /* a window search's one window (code_searched()) */
        memcpy(bc->aside.rec + n3 * bc->aside.n++, c->recf, sizeof(float) * n3);
    r->n++;
    if (!trial && !bc->searching && par->progress)
        par->progress(par->progress_user, f + 1, a->nframes);
    return RPL_OK;
}

/* Codes frame f on codec state `which` into run r: its FRAM payload, its counters, and its
 * reconstruction and state hash (into the caller's arrays for the stream's state, else into
 * the run, to be copied when the trial's cut is taken). */
static int code_frame(rpl_block_coder *bc, int which, uint32_t f, frame_run *r, int measured,
                      rpl_diag *diag)
{
    const rpl_anim *a = bc->cfg.a;
    const size_t n3 = 3 * (size_t)a->mesh.nverts;
    rpl_codec *c = &bc->cs[which];
    rpl_coef_encoder *ce = &bc->ce[which];
    const rpl_pyramid *pf;
    const rpl_quantizer *q;
    const int iframe = rpl_codec_frame(c, &pf, &q);
    rpl_rc_enc_reset(&bc->e);
    ce->rc = &bc->e;
    ce->iframe = iframe;
    uint64_t bands0[RPL_COEF_NMODES];
    memcpy(bands0, ce->bands, sizeof bands0);
    band_ctx bx = {ce, &bc->e, 0};
    const float *x = a->frames + n3 * f;
    const uint64_t clamped = rpl_pyramid_analyze_banded(pf, &c->w, q, bc->cfg.deadzone, x,
                                                        encode_band, &bx, c->qc, NULL);
    int st = rpl_frame_check_clamped(bc->cfg.check, f, clamped, diag);
    if (st < 0)
        return st;
    size_t fsize = 0;
    if ((st = append_chunk(bc, which, f, 1, 0, r, &fsize, diag)) < 0)
        return st;
    if (iframe)
        r->iframes_bytes += fsize + RPL_CHUNK_OVERHEAD;
    r->coarse_bits += bx.coarse_bits;
    for (int i = 0; i < RPL_COEF_NMODES; i++)
        r->bands[i] += ce->bands[i] - bands0[i];
    /* the reconstruction stays in the work's level-0 array */
    return end_frame(bc, which, f, c->w.x[0], iframe && rpl_codec_fixed_weights(c), q, r,
                     measured, diag);
}

/* Codes the window of frames f .. f + len - 1 (rpl_codec_windowed(); 1 <= len <= W) on
 * codec state `which` into one chunk of run r: band by band, each band of every frame
 * analysed from that frame's reconstructed coarser levels (common/quant.h, a pyramid work
 * per frame), then coded across the window (encode/winenc.h); then each frame ends as a
 * frame coded on its own does (end_frame()). */
static int code_window(rpl_block_coder *bc, int which, uint32_t f, uint32_t len, frame_run *r,
                       int measured, rpl_diag *diag)
{
    const rpl_anim *a = bc->cfg.a;
    const size_t n3 = 3 * (size_t)a->mesh.nverts;
    rpl_codec *c = &bc->cs[which];
    rpl_win_encoder *we = &bc->we[which];
    we->learn = bc->cfg.params->window_basis; /* band 0's learned basis (winenc.h) */
    we->learn_detail = bc->cfg.params->window_basis_detail; /* the detail bands' (v7) */
    const rpl_pyramid *pf;
    const rpl_quantizer *q;
    rpl_codec_window(c, len, &pf, &q);
    rpl_rc_enc_reset(&bc->e);
    we->rc = &bc->e;
    uint64_t bands0[RPL_COEF_NMODES];
    memcpy(bands0, we->bands, sizeof bands0);
    const uint64_t other0 = we->other_basis, learned0 = we->learned,
                   detail0 = we->learned_detail;
    const size_t row = 3 * c->nc;
    const double *u[RPL_WIN_MAX];
    int32_t *out[RPL_WIN_MAX];
    uint64_t clamped[RPL_WIN_MAX] = {0};
    double coarse_bits = 0, dev = 0;
    for (uint32_t b = 0; b <= c->n; b++) {
        size_t count = 0;
        for (uint32_t t = 0; t < len; t++) {
            count = rpl_analysis_band_values(pf, &bc->ww[t], q, a->frames + n3 * (f + t), b);
            u[t] = bc->ww[t].tmp;
            out[t] = rpl_codec_window_rows(c) + row * t + 3 * (size_t)c->m.band_start[b];
        }
        const double before = b == 0 ? rpl_rc_enc_bits(&bc->e) : 0;
        dev = fmax(dev, rpl_win_encode_band(we, b, u, count, out));
        if (b == 0)
            coarse_bits = rpl_rc_enc_bits(&bc->e) - before;
        for (uint32_t t = 0; t < len; t++)
            clamped[t] += rpl_analysis_band_apply(pf, &bc->ww[t], q, b, out[t]);
    }
    int st = RPL_OK;
    for (uint32_t t = 0; t < len; t++)
        if ((st = rpl_frame_check_clamped(bc->cfg.check, f + t, clamped[t], diag)) < 0)
            return st;
    size_t fsize = 0;
    if ((st = append_chunk(bc, which, f, len, 1, r, &fsize, diag)) < 0)
        return st;
    r->coarse_bits += coarse_bits;
    r->win_dev = fmax(r->win_dev, dev);
    rpl_codec_window_end(c); /* the window's frames into the model: they predict the next */
    for (int i = 0; i < RPL_COEF_NMODES; i++)
        r->bands[i] += we->bands[i] - bands0[i];
    r->other_basis += we->other_basis - other0;
    r->learned += we->learned - learned0;
    r->learned_detail += we->learned_detail - detail0;
    for (uint32_t t = 0; t < len; t++) {
        const rpl_pyramid *pt;
        const rpl_quantizer *qt;
        (void)rpl_codec_frame(c, &pt, &qt); /* frame t's values from the window */
        if ((st = end_frame(bc, which, f + t, bc->ww[t].x[0], 0, bc->cfg.q, r, measured,
                            diag)) < 0)
            return st;
    }
    return RPL_OK;
}

/* The rate-distortion slopes of the shared sequences (docs/adapt.md): at equal error the rate
 * is about 0.8 % lower per 1 % more mean normal error and 0.4 % lower per 1 % more squared
 * position error (0.6-0.9 and 0.3-0.4 between steps 2.5e-4 and 1e-3). */
#define NORMAL_SLOPE 0.8
#define SQERR_SLOPE 0.4

/* The factor that takes the cut's bytes to the open block's errors over the same frames: the
 * worse of the two errors' ratios, to first order (exact arithmetic: the same decision on
 * every build). Below 1 when the cut's frames are better in both. */
static double equal_error(double ang_cut, double se_cut, double ang_on, double se_on)
{
    double f = 0, g = 0;
    int any = 0;
    if (ang_on > 0) {
        f = 1 + NORMAL_SLOPE * (ang_cut / ang_on - 1);
        any = 1;
    }
    if (se_on > 0) {
        g = 1 + SQERR_SLOPE * (se_cut / se_on - 1);
        f = any && f > g ? f : g;
        any = 1;
    }
    return any && f > 0 ? f : 1;
}

/* The same for a trial: the cut's run against the open block's frames since mark m. */
static double equal_error_factor(const frame_run *cut, const frame_run *on, const run_mark *m)
{
    return equal_error(cut->angle, cut->sq_err, on->angle - m->angle, on->sq_err - m->sq_err);
}

/* The progress of the stream's frames f .. f + L - 1 on state `which`, not reported while
 * they were candidates (bc->searching). */
static void report_frames(const rpl_block_coder *bc, int which, uint32_t f, uint32_t L)
{
    const rpl_encoder_params *par = bc->cfg.params;
    if (which == bc->cur)
        for (uint32_t t = 1; par->progress && t <= L; t++)
            par->progress(par->progress_user, f + t, bc->cfg.a->nframes);
}

/* Holder `which` of an array of two (the window search's snapshots), on first use: a codec
 * state on the stream's hierarchy that only ever receives and gives back a fork. */
static int holder(rpl_block_coder *bc, rpl_codec *hold, int *have, int which)
{
    if (have[which])
        return RPL_OK;
    int st = rpl_codec_init(&hold[which], bc->cfg.codec, bc->cfg.h0, NULL);
    if (st >= 0)
        have[which] = 1;
    return st;
}

/* The window search's cue (measured on the shared sequences at --bpvf 1 and 4, every rate
 * control pass: the windows where the halves won, and those where they lost): they win where
 * the motion changes within the window (the cloth settling, a jump, a bounce), which shows
 * as a window whose bytes per frame differ from the last window's on the state by more than
 * a factor e^0.2 (bpf, last_bpf; no last window: a try), or whose detail residuals reach the
 * window's highest frequency group (nz_top of nz nonzero residuals) in more than 2 %. The
 * windows without either cue were 46 % of cloth-flag's, 40 % of dance's, 21 % of
 * cloth-drape's, 17 % of elastic-cow's, 12 % of chicken-crossing's; the halves had won in 6
 * of them (two each of chicken-crossing's, cloth-flag's, elastic-cow's: at most 0.015 % of a
 * sequence's bytes). */
#define CUE_BYTES 1.2214027581601699 /* e^0.2 */
#define CUE_TOP 0.02

/* Whether the halves of a window are worth a trial, from the one window's coding (its bytes
 * per frame bpf, its detail residuals' nonzeros nz, nz_top of them in its highest frequency
 * group) and the last window's bytes per frame on the state (last_bpf; 0: none). Products
 * and comparisons only (no libm): the same decision on every build. */
static int halves_worth_trying(double bpf, double last_bpf, uint64_t nz, uint64_t nz_top)
{
    if (!(last_bpf > 0) || bpf >= CUE_BYTES * last_bpf || bpf * CUE_BYTES <= last_bpf)
        return 1;
    return (double)nz_top >= CUE_TOP * (double)nz && nz_top > 0;
}

/* The halves must win by this factor: a cut also changes what the next windows are coded
 * from (their prediction and contexts), which the window's own bytes do not see. Measured
 * with the peer harness on the shared sequences: at 1 (no margin) cloth-flag's rate at KG 0.25
 * came out 0.6 % above the default's; at 1.02 it is the default's, and the five sequences
 * where cuts pay keep all of their gain (docs/results.md, "Window coding"). */
#define SPLIT_MARGIN 1.02

/* A window's length (code_chunk()): chosen by the window search, or given: one window of L
 * frames or two of L / 2 and L - L / 2. */
enum { SPLIT_SEARCH = -1, SPLIT_NO = 0, SPLIT_YES = 1 };

/* The error of the frames just put aside (aside.rec, aside.n of them, the first aside.f), as
 * measure() would have summed it while they were coded: into *ang and *se. */
static void measure_aside(rpl_block_coder *bc, double *ang, double *se)
{
    frame_run acc = {0};
    const size_t n3 = 3 * (size_t)bc->cfg.a->mesh.nverts;
    for (uint32_t t = 0; t < bc->aside.n; t++)
        measure(bc, bc->aside.f + t, bc->aside.rec + n3 * t, &acc);
    *ang = acc.angle;
    *se = acc.sq_err;
}

/* Puts the one window's coding back after the halves were tried (code_searched()): the
 * state after it (from its holder), its chunk into run r from mark m on, the run's counters
 * as they were after it, and its frames' reconstructions and state hashes where end_frame()
 * wrote them (the halves overwrote them). */
static int restore_aside(rpl_block_coder *bc, int which, frame_run *r, const run_mark *m)
{
    int st = rpl_codec_fork(&bc->cs[which], &bc->kept[which]);
    if (st < 0)
        return st;
    const window_aside *x = &bc->aside;
    /* the run held it before: its arrays have the room */
    memcpy(r->data + m->size, x->chunk, x->size);
    r->end[m->nchunks] = m->size + x->size;
    run_back_to(r, &x->after);
    const rpl_encoder_params *par = bc->cfg.params;
    const size_t n3 = 3 * (size_t)bc->cfg.a->mesh.nverts;
    const int trial = which != bc->cur;
    for (uint32_t t = 0; t < x->n; t++) {
        const uint32_t f = x->f + t, i = m->n + t;
        if (par->reconstruction)
            memcpy(trial ? r->rec + n3 * i : par->reconstruction + n3 * f, x->rec + n3 * t,
                   sizeof(float) * n3);
        if (par->state_hashes)
            memcpy(trial ? r->hash + 2 * (size_t)i : par->state_hashes + 2 * (size_t)f,
                   x->hash + 2 * (size_t)t, 2 * sizeof *x->hash);
    }
    return RPL_OK;
}

/* Keeps the one window's coding aside (its chunk, the state after it, the run's counters)
 * while code_searched() tries the halves. */
static int put_aside(rpl_block_coder *bc, int which, const frame_run *r, const run_mark *m)
{
    window_aside *x = &bc->aside;
    int st = holder(bc, bc->kept, bc->have_kept, which);
    if (st >= 0)
        st = rpl_codec_fork(&bc->kept[which], &bc->cs[which]);
    if (st < 0)
        return st;
    const size_t size = r->size - m->size;
    if (size > x->cap) {
        uint8_t *d = realloc(x->chunk, size);
        if (!d)
            return RPL_ERR_NOMEM;
        x->chunk = d;
        x->cap = size;
    }
    memcpy(x->chunk, r->data + m->size, size);
    x->size = size;
    x->after = run_get_mark(r);
    return RPL_OK;
}

/* The window search's choice for the L frames from f on state `which` (blockcode.h): the
 * state before them is saved (rpl_codec_fork()) in its snapshot holder; one window of L is
 * coded, its frames' reconstructions and hashes recorded (bc->aside); when the halves are
 * worth a try (halves_worth_trying()), its coding is put aside (put_aside()), the state
 * restored, two windows of L / 2 and L - L / 2 coded and measured, and the halves win when
 * their bytes scaled by equal_error() against the one window's errors (measured from what
 * was recorded) are fewer than its bytes by SPLIT_MARGIN; else the one window's coding is
 * put back (restore_aside()): no window is coded a third time. Halves whose frame fails the
 * checks (RPL_ERR_RANGE) are not taken; the one window's failure is the chunk's. The run's
 * error sums hold the winner's only when `measured`. *split: whether the halves won. */
static int code_searched(rpl_block_coder *bc, int which, uint32_t f, uint32_t L, frame_run *r,
                         int measured, int *split, rpl_diag *diag)
{
    rpl_codec *c = &bc->cs[which];
    int st = holder(bc, bc->snap, bc->have_snap, which);
    if (st >= 0)
        st = rpl_codec_fork(&bc->snap[which], c); /* the state before the frames */
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: window search at frame %u: %s", f,
                        rpl_strerror(st));
    const run_mark mark = run_get_mark(r);
    const uint32_t h = L / 2;
    /* one window, its frames recorded */
    bc->searching = 1;
    bc->aside.f = f;
    bc->aside.n = 0;
    bc->aside.on = 1;
    const uint64_t nz0 = bc->we[which].nz, nz_top0 = bc->we[which].nz_top;
    st = code_window(bc, which, f, L, r, 0, diag);
    bc->aside.on = 0;
    if (st < 0) {
        bc->searching = 0;
        return st;
    }
    bc->stats.searches++;
    double ang1 = 0, se1 = 0;
    int halves = 0, tried = 0;
    const double bytes1 = (double)run_bytes_from(r, mark.nchunks, mark.size);
    if (halves_worth_trying(bytes1 / L, bc->last_bpf[which], bc->we[which].nz - nz0,
                            bc->we[which].nz_top - nz_top0)) {
        tried = 1;
        measure_aside(bc, &ang1, &se1);
        if ((st = put_aside(bc, which, r, &mark)) >= 0) {
            run_back_to(r, &mark);
            st = rpl_codec_fork(c, &bc->snap[which]);
        }
        if (st < 0) {
            bc->searching = 0;
            return rpl_fail(diag, st, RPL_NOWHERE, "encode: window search at frame %u: %s", f,
                            rpl_strerror(st));
        }
        /* two halves */
        rpl_diag hd;
        rpl_diag_clear(&hd);
        st = code_window(bc, which, f, h, r, 1, &hd);
        if (st >= 0)
            st = code_window(bc, which, f + h, L - h, r, 1, &hd);
        if (st < 0 && st != RPL_ERR_RANGE) {
            bc->searching = 0;
            if (diag)
                *diag = hd;
            return st;
        }
        const double bytes2 = (double)run_bytes_from(r, mark.nchunks, mark.size);
        halves = st >= 0 && bytes2 * SPLIT_MARGIN *
                                    equal_error(r->angle - mark.angle, r->sq_err - mark.sq_err,
                                                ang1, se1) < bytes1;
        if (!halves && (st = restore_aside(bc, which, r, &mark)) < 0) {
            bc->searching = 0;
            return rpl_fail(diag, st, RPL_NOWHERE, "encode: window search at frame %u: %s", f,
                            rpl_strerror(st));
        }
    }
    bc->searching = 0;
    *split = halves;
    if (halves) {
        bc->stats.splits++;
        if (!measured) {
            r->angle = mark.angle;
            r->sq_err = mark.sq_err;
        }
    } else if (measured) {
        if (!tried) /* the one window's errors, not measured yet */
            measure_aside(bc, &ang1, &se1);
        r->angle = mark.angle + ang1;
        r->sq_err = mark.sq_err + se1;
    }
    report_frames(bc, which, f, L);
    return RPL_OK;
}

/* Codes the L frames from f on state `which` as two windows of L / 2 and L - L / 2 (a window
 * search's decision taken elsewhere: code_chunk()), or, when a frame of the halves fails the
 * checks, as one window (the state restored from its snapshot holder first). *split: which
 * of the two it was. */
static int code_halves(rpl_block_coder *bc, int which, uint32_t f, uint32_t L, frame_run *r,
                       int measured, int *split, rpl_diag *diag)
{
    int st = holder(bc, bc->snap, bc->have_snap, which);
    if (st >= 0)
        st = rpl_codec_fork(&bc->snap[which], &bc->cs[which]);
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: window at frame %u: %s", f,
                        rpl_strerror(st));
    const run_mark mark = run_get_mark(r);
    const uint32_t h = L / 2;
    rpl_diag hd;
    rpl_diag_clear(&hd);
    bc->searching = 1; /* the frames are reported once they stand */
    st = code_window(bc, which, f, h, r, measured, &hd);
    if (st >= 0)
        st = code_window(bc, which, f + h, L - h, r, measured, &hd);
    bc->searching = 0;
    *split = st >= 0;
    if (st == RPL_ERR_RANGE) { /* one window instead */
        run_back_to(r, &mark);
        if ((st = rpl_codec_fork(&bc->cs[which], &bc->snap[which])) < 0)
            return rpl_fail(diag, st, RPL_NOWHERE, "encode: window at frame %u: %s", f,
                            rpl_strerror(st));
        return code_window(bc, which, f, L, r, measured, diag);
    }
    if (st < 0) {
        if (diag)
            *diag = hd;
        return st;
    }
    report_frames(bc, which, f, L);
    return RPL_OK;
}

/* Codes the next chunk of the block on state `which`, from frame f, at most `most` frames
 * (>= 1): a window of up to W frames, or one frame. *done: its frames. With the window
 * search, a window of L = min(W, most) >= 4 frames is that window or two halves of it:
 * *split is the choice, made here when it is SPLIT_SEARCH on entry (code_searched()), else
 * the caller's (SPLIT_NO, SPLIT_YES: a block trial's other branch decided the same frames)
 * and set to what was coded. */
static int code_chunk(rpl_block_coder *bc, int which, uint32_t f, uint32_t most, frame_run *r,
                      int measured, int *split, uint32_t *done, rpl_diag *diag)
{
    const rpl_codec *c = &bc->cs[which];
    const int ask = *split;
    *split = SPLIT_NO;
    if (!rpl_codec_windowed(c)) {
        *done = 1;
        return code_frame(bc, which, f, r, measured, diag);
    }
    *done = most < c->window ? most : c->window;
    const uint32_t nchunks = r->nchunks;
    const size_t size = r->size;
    int st;
    if (!bc->cfg.window_search || *done < 4 || ask == SPLIT_NO)
        st = code_window(bc, which, f, *done, r, measured, diag);
    else if (ask == SPLIT_YES)
        st = code_halves(bc, which, f, *done, r, measured, split, diag);
    else
        st = code_searched(bc, which, f, *done, r, measured, split, diag);
    /* the search's cue for the state's next window */
    if (st >= 0)
        bc->last_bpf[which] = (double)run_bytes_from(r, nchunks, size) / *done;
    return st;
}

/* The BLCK tail of a block of kind `kind` on hierarchy h after hierarchy prev. */
static int make_tail(unsigned kind, const rpl_hierarchy *prev, const rpl_hierarchy *h,
                     uint8_t **tail, size_t *size)
{
    *tail = NULL;
    *size = 0;
    if (kind == RPL_BLCK_OWN)
        return rpl_payload_hier_write(h, tail, size);
    if (kind == RPL_BLCK_SEAMLESS)
        return rpl_transition_write(prev, h, tail, size);
    return RPL_OK;
}

/* Size of the open block's BLCK chunk, framing included, with a tail of tsize bytes. */
static size_t blck_chunk_size(const rpl_block_coder *bc, size_t tsize)
{
    return rpl_blck_size(bc->cfg.h0->nlevels, RPL_CODER_VERSION) + tsize + RPL_CHUNK_OVERHEAD;
}

/* Writes the open block: its BLCK chunk, then its frames; reports it. */
static int close_block(rpl_block_coder *bc, rpl_diag *diag)
{
    if (!bc->open)
        return RPL_OK;
    rpl_container_writer *cw = bc->cfg.cw;
    const rpl_quantizer *q = bc->cfg.q;
    const uint32_t n = bc->cfg.h0->nlevels - 1;
    frame_run *r = &bc->run[bc->cur];
    const size_t at = cw->size;
    const size_t fixed = rpl_blck_size(bc->cfg.h0->nlevels, RPL_CODER_VERSION);
    uint8_t *blck = malloc(fixed + bc->tail_size);
    if (!blck)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "encode: out of memory");
    memset(blck, 0, RPL_BLCK_HEAD_SIZE);
    rpl_store_le32(blck, bc->index);
    rpl_store_le32(blck + 4, bc->first_frame);
    rpl_store_le32(blck + 8, bc->frames);
    blck[12] = bc->kind;
    blck[13] = bc->kind == RPL_BLCK_SEAMLESS ? bc->weights : 0;
    rpl_store_f64(blck + RPL_BLCK_HEAD_SIZE, q->coarse_step);
    for (uint32_t k = 0; k < n; k++)
        rpl_store_f64(blck + RPL_BLCK_HEAD_SIZE + 8 * (1 + (size_t)k), q->step[k]);
    if (bc->tail_size)
        memcpy(blck + fixed, bc->tail, bc->tail_size);
    int st = rpl_container_write_chunk(cw, "BLCK", blck, fixed + bc->tail_size);
    free(blck);
    for (uint32_t i = 0; st >= 0 && i < r->nchunks; i++) {
        const size_t b0 = i ? r->end[i - 1] : 0;
        st = rpl_container_write_chunk(cw, "FRAM", r->data + b0, r->end[i] - b0);
        if (st >= 0 && bc->index == 0 && i == 0)
            bc->stats.iframe_bytes = r->end[0] + RPL_CHUNK_OVERHEAD;
    }
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: block %u: %s", bc->index,
                        rpl_strerror(st));
    bc->blocks[bc->nblocks++] =
        (rpl_block_entry){bc->first_frame, bc->frames, at - bc->cfg.indx_at, bc->kind};
    rpl_block_coder_stats *s = &bc->stats;
    s->iframes_bytes += r->iframes_bytes;
    s->transition_bytes += bc->tail_size;
    s->random_access += bc->kind != RPL_BLCK_SEAMLESS;
    s->coarse_bits += r->coarse_bits;
    s->win_dev = fmax(s->win_dev, r->win_dev);
    for (int i = 0; i < RPL_COEF_NMODES; i++)
        s->bands[i] += r->bands[i];
    s->other_basis += r->other_basis;
    s->learned += r->learned;
    s->learned_detail += r->learned_detail;
    const rpl_encoder_params *par = bc->cfg.params;
    if (par->block_report) {
        rpl_block_report rep = {
            .index = bc->index, .first_frame = bc->first_frame, .frames = bc->frames,
            .random_access = bc->kind != RPL_BLCK_SEAMLESS,
            .own_hierarchy = bc->kind != RPL_BLCK_STREAM, .swaps = bc->swaps,
            .rep_changes = bc->rep_changes, .teleports = bc->teleports,
            .hierarchy_bytes = bc->tail_size, .bytes = cw->size - at};
        par->block_report(par->block_report_user, &rep);
    }
    free(bc->tail);
    bc->tail = NULL;
    bc->tail_size = 0;
    bc->prev = bc->h;
    bc->index++;
    bc->open = 0;
    run_clear(r);
    return RPL_OK;
}

/* Makes plan block pb's head the open block's, with its tail (taken). */
static void set_open(rpl_block_coder *bc, const rpl_plan_block *pb, uint8_t *tail, size_t tsize)
{
    bc->open = 1;
    bc->first_frame = pb->first_frame;
    bc->frames = 0;
    bc->kind = pb->kind;
    bc->weights = pb->kind == RPL_BLCK_SEAMLESS ? pb->weights : 0;
    bc->h = pb->kind == RPL_BLCK_STREAM ? bc->cfg.h0 : &pb->h;
    bc->tail = tail;
    bc->tail_size = tsize;
    bc->swaps = pb->swaps;
    bc->rep_changes = pb->rep_changes;
    bc->teleports = pb->teleports;
}

/* Begins pb as a block on codec state `which`. */
static int begin(rpl_block_coder *bc, int which, const rpl_plan_block *pb, rpl_diag *diag)
{
    rpl_diag bd;
    rpl_diag_clear(&bd);
    const rpl_quantizer *q = bc->cfg.q;
    int st = rpl_codec_begin_block(&bc->cs[which], pb->kind, pb->weights,
                                   pb->kind == RPL_BLCK_STREAM ? NULL : &pb->h, NULL,
                                   q->coarse_step, q->step, bc->index == 0 && !bc->open, &bd);
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: block %u: %s", bc->index, bd.message);
    return RPL_OK;
}

/* Codes frames f .. f + cnt - 1 into the open block (with windows: in windows of W from f,
 * the last one shorter). */
static int code_frames(rpl_block_coder *bc, uint32_t f, uint32_t cnt, rpl_diag *diag)
{
    for (uint32_t i = 0; i < cnt;) {
        uint32_t done = 0;
        int split = SPLIT_SEARCH;
        int st = code_chunk(bc, bc->cur, f + i, cnt - i, &bc->run[bc->cur], 0, &split, &done,
                            diag);
        if (st < 0)
            return st;
        i += done;
    }
    bc->frames += cnt;
    return RPL_OK;
}

/* The second codec state, on first use. */
static int alt_state(rpl_block_coder *bc)
{
    if (bc->have_alt)
        return RPL_OK;
    const int alt = !bc->cur;
    int st = rpl_codec_init(&bc->cs[alt], bc->cfg.codec, bc->cfg.h0, NULL);
    if (st < 0)
        return st;
    rpl_coef_encoder_init(&bc->ce[alt], &bc->cs[alt].m, bc->cfg.lambda, bc->cfg.max_dev);
    if (bc->cs[alt].window &&
        (st = rpl_win_encoder_init(&bc->we[alt], &bc->cs[alt].wm, &bc->cs[alt].m,
                                   bc->cfg.lambda, bc->cfg.max_dev)) < 0) {
        rpl_codec_free(&bc->cs[alt]);
        return st;
    }
    bc->have_alt = 1;
    return RPL_OK;
}

/* How far a trial may run on when the cut's frames are cheaper but the transition has not
 * paid for itself yet: up to this many times its first window more (the cut's gain per
 * frame, where there is one, lasts as long as the block, while the transition is paid
 * once). */
#define TRIAL_EXTENSIONS 2

/* Candidate pb: frames from its start coded on in the open block and as a cut on the other
 * state, chunk by chunk (frames, or windows of the same frames both ways: the open block's
 * window search decides each), the cheaper at equal error kept (its bytes, its BLCK and
 * transition included, scaled by equal_error_factor()). The window: the candidate's frames (at most
 * trial_frames), extended while the cut's frames alone are cheaper but the transition is not
 * yet paid, up to TRIAL_EXTENSIONS windows more, never into the next random-access block.
 * The window is not cut short when the cut starts badly: its first frames pay for the
 * prediction's restart in the new hierarchy (elastic-cow: +40 % on the first frame), its
 * gain comes after (-4 % a frame there). The rest of pb's frames are coded on the winner. */
static int trial(rpl_block_coder *bc, const rpl_plan_block *pb, rpl_diag *diag)
{
    const int main = bc->cur, alt = !main;
    const uint32_t f0 = pb->first_frame;
    const uint32_t w0 = bc->cfg.trial_frames && bc->cfg.trial_frames < pb->frames
                            ? bc->cfg.trial_frames
                            : pb->frames;
    uint32_t limit = bc->cfg.next_random_access(bc->cfg.user, f0);
    if ((uint64_t)f0 + (uint64_t)w0 * (1 + TRIAL_EXTENSIONS) < limit)
        limit = f0 + w0 * (1 + TRIAL_EXTENSIONS);
    uint8_t *tail = NULL;
    size_t tsize = 0;
    int st = alt_state(bc);
    if (st >= 0)
        st = make_tail(RPL_BLCK_SEAMLESS, bc->h, &pb->h, &tail, &tsize);
    if (st >= 0)
        st = rpl_codec_fork(&bc->cs[alt], &bc->cs[main]);
    if (st < 0) {
        free(tail);
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: block trial at frame %u: %s", f0,
                        rpl_strerror(st));
    }
    frame_run *rb = &bc->run[alt], *ra = &bc->run[main];
    run_clear(rb);
    const run_mark mark = run_get_mark(ra);
    const uint64_t head = blck_chunk_size(bc, tsize);
    /* the size announcement counts the trial's pyramids only if the cut is taken (the
     * decoder never builds the others) */
    rpl_sizes *announce = bc->cs[alt].record, tried;
    tried.nlevels = 0;
    bc->cs[alt].record = announce ? &tried : NULL;
    st = begin(bc, alt, pb, diag);
    uint32_t w = 0, end = f0 + w0;
    uint64_t cost_on = 0, cost_cut = 0;
    int cut = 0;
    while (st >= 0) {
        /* a cut frame the checks refuse is no error: the cut is not taken, and the open
         * block's frames coded so far stand */
        rpl_diag cd;
        rpl_diag_clear(&cd);
        /* the open block's window search decides the window for both branches (the same
         * frames either way; the stream mostly keeps the open block's: on the shared
         * sequences each branch searching its own agreed on 91 % of the windows, the others
         * at the margin) */
        uint32_t done = 0, done_cut = 0;
        int split = SPLIT_SEARCH;
        if ((st = code_chunk(bc, main, f0 + w, end - (f0 + w), ra, 1, &split, &done, diag)) < 0)
            break;
        w += done;
        if ((st = code_chunk(bc, alt, f0 + w - done, done, rb, 1, &split, &done_cut, &cd)) <
            0) {
            if (st == RPL_ERR_RANGE) {
                st = RPL_OK;
                bc->stats.refused_cuts++;
            } else if (diag) {
                *diag = cd;
            }
            break;
        }
        if (done_cut != done) { /* both states are windowed or neither */
            st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                          "encode: block trial at frame %u: chunks differ", f0);
            break;
        }
        if (f0 + w < end)
            continue;
        cost_on = run_bytes_from(ra, mark.nchunks, mark.size);
        cost_cut = run_bytes_from(rb, 0, 0) + head;
        const double fe = equal_error_factor(rb, ra, &mark);
        if ((double)cost_cut * fe < (double)cost_on) {
            cut = 1;
            break;
        }
        if (end >= limit || (double)(cost_cut - head) * fe >= (double)cost_on)
            break; /* the cut's frames alone cost as much: no gain to wait for */
        end = limit - end < w0 ? limit : end + w0; /* run on: the transition may yet pay */
    }
    bc->cs[alt].record = announce;
    if (st >= 0 && cut && announce && rpl_sizes_fold(announce, &tried) < 0)
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "encode: block trial at frame %u: a hierarchy of %u levels", f0,
                      tried.nlevels);
    if (st < 0) {
        free(tail);
        return st;
    }
    bc->stats.trials++;
    bc->stats.trial_frames += w;
    if (cut) {
        /* the cut: the open block ends before f0, the trial's frames open the next */
        run_back_to(ra, &mark);
        if ((st = close_block(bc, diag)) < 0) {
            free(tail);
            return st;
        }
        const rpl_encoder_params *par = bc->cfg.params;
        const size_t n3 = 3 * (size_t)bc->cfg.a->mesh.nverts;
        for (uint32_t i = 0; i < w; i++) {
            if (par->reconstruction)
                memcpy(par->reconstruction + n3 * (f0 + i), rb->rec + n3 * i,
                       sizeof(float) * n3);
            if (par->state_hashes)
                memcpy(par->state_hashes + 2 * (size_t)(f0 + i), rb->hash + 2 * (size_t)i,
                       2 * sizeof *rb->hash);
        }
        bc->cur = alt;
        set_open(bc, pb, tail, tsize);
        bc->frames = w;
        bc->stats.cuts++;
    } else {
        free(tail);
        bc->frames += w;
        bc->swaps += pb->swaps;
        bc->rep_changes += pb->rep_changes;
        bc->teleports += pb->teleports;
    }
    /* the rest of pb, on the winner */
    const uint32_t last = f0 + w > f0 + pb->frames ? f0 + w : f0 + pb->frames;
    bc->next_frame = last;
    return code_frames(bc, f0 + w, last - (f0 + w), diag);
}

int rpl_block_coder_add(rpl_block_coder *bc, const rpl_plan_block *pb, rpl_diag *diag)
{
    const uint32_t end = pb->first_frame + pb->frames;
    if (bc->open && pb->first_frame < bc->next_frame) {
        if (pb->kind != RPL_BLCK_SEAMLESS) /* next_random_access() said otherwise */
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "encode: a trial ran into the random-access block at frame %u",
                            pb->first_frame);
        /* a trial ran on into this block: its frames up to next_frame are coded, in the
         * open block, and its proposal is past */
        bc->swaps += pb->swaps;
        bc->rep_changes += pb->rep_changes;
        bc->teleports += pb->teleports;
        if (end <= bc->next_frame)
            return RPL_OK;
        const uint32_t f = bc->next_frame;
        bc->next_frame = end;
        return code_frames(bc, f, end - f, diag);
    }
    if (bc->cfg.trials && bc->open && pb->kind == RPL_BLCK_SEAMLESS)
        return trial(bc, pb, diag);
    uint8_t *tail = NULL;
    size_t tsize = 0;
    int st = make_tail(pb->kind, bc->open ? bc->h : bc->prev, &pb->h, &tail, &tsize);
    if (st < 0)
        return rpl_fail(diag, st, RPL_NOWHERE, "encode: block at frame %u: %s",
                        pb->first_frame, rpl_strerror(st));
    if ((st = close_block(bc, diag)) < 0 || (st = begin(bc, bc->cur, pb, diag)) < 0) {
        free(tail);
        return st;
    }
    set_open(bc, pb, tail, tsize);
    bc->next_frame = end;
    return code_frames(bc, pb->first_frame, pb->frames, diag);
}

int rpl_block_coder_finish(rpl_block_coder *bc, rpl_diag *diag)
{
    return close_block(bc, diag);
}

int rpl_block_coder_init(rpl_block_coder *bc, const rpl_block_coder_config *cfg,
                         rpl_diag *diag)
{
    memset(bc, 0, sizeof *bc);
    if (!cfg || !cfg->a || !cfg->h0 || !cfg->codec || !cfg->q || !cfg->cw || !cfg->params ||
        !cfg->check || (cfg->trials && !cfg->next_random_access))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "encode: block coder: NULL");
    bc->cfg = *cfg;
    rpl_rc_enc_init(&bc->e);
    bc->prev = cfg->h0;
    int st = rpl_codec_init(&bc->cs[0], cfg->codec, cfg->h0, diag);
    if (st >= 0 && !(bc->blocks = calloc(cfg->a->nframes ? cfg->a->nframes : 1,
                                         sizeof *bc->blocks)))
        st = RPL_ERR_NOMEM;
    /* a window holds at most W frames, and no more than the animation has */
    const uint32_t W = bc->cs[0].window < cfg->a->nframes ? bc->cs[0].window : cfg->a->nframes;
    if (st >= 0 && (cfg->trials || cfg->window_search)) {
        /* the input's normals of a window's frames (one frame without windows): a trial's
         * two branches and a search's candidates code the same frames, chunk by chunk */
        const size_t n4 =
            RPL_MEASURE_STRIDE * (size_t)(cfg->a->mesh.nverts ? cfg->a->mesh.nverts : 1);
        bc->nvn0 = W ? W : 1;
        bc->vn0 = malloc(sizeof *bc->vn0 * n4 * bc->nvn0);
        bc->vn0_frame = malloc(sizeof *bc->vn0_frame * bc->nvn0);
        bc->vn1 = malloc(sizeof *bc->vn1 * n4);
        bc->measure_sq_err = rpl_measure_sq_err_get(RPL_CPU_ALL);
        bc->measure_unit = rpl_measure_unit_get(RPL_CPU_ALL);
        bc->measure_chords = rpl_measure_chords_get(RPL_CPU_ALL);
        if (!bc->vn0 || !bc->vn0_frame || !bc->vn1)
            st = RPL_ERR_NOMEM;
        for (uint32_t i = 0; st >= 0 && i < bc->nvn0; i++)
            bc->vn0_frame[i] = UINT32_MAX;
    }
    if (st >= 0 && cfg->window_search && W) {
        const size_t n3 = 3 * (size_t)(cfg->a->mesh.nverts ? cfg->a->mesh.nverts : 1);
        bc->aside.rec = malloc(sizeof *bc->aside.rec * n3 * W);
        bc->aside.hash = malloc(sizeof *bc->aside.hash * 2 * W);
        if (!bc->aside.rec || !bc->aside.hash)
            st = RPL_ERR_NOMEM;
    }
    if (st >= 0 && W) {
        /* the window encoder, and a work per frame of a window (every pyramid of the stream
         * has HIER's level sizes: the geometry-free one sizes them) */
        if ((st = rpl_win_encoder_init(&bc->we[0], &bc->cs[0].wm, &bc->cs[0].m, cfg->lambda,
                                       cfg->max_dev)) >= 0 &&
            !(bc->ww = calloc(W, sizeof *bc->ww)))
            st = RPL_ERR_NOMEM;
        while (st >= 0 && bc->nww < W) {
            rpl_pyramid_work *w = &bc->ww[bc->nww];
            if ((st = rpl_pyramid_work_init(w, bc->cs[0].mem, &bc->cs[0].pu)) < 0 ||
                (st = rpl_pyramid_work_add_frames(w, &bc->cs[0].pu)) < 0)
                rpl_pyramid_work_free(w);
            else
                bc->nww++;
        }
    }
    if (st < 0) {
        rpl_block_coder_free(bc);
        if (diag && !diag->code)
            rpl_fail(diag, st, RPL_NOWHERE, "encode: %s", rpl_strerror(st));
        return st;
    }
    rpl_coef_encoder_init(&bc->ce[0], &bc->cs[0].m, cfg->lambda, cfg->max_dev);
    return RPL_OK;
}

void rpl_block_coder_free(rpl_block_coder *bc)
{
    if (!bc)
        return;
    rpl_codec_free(&bc->cs[0]);
    rpl_codec_free(&bc->cs[1]);
    rpl_codec_free(&bc->snap[0]);
    rpl_codec_free(&bc->snap[1]);
    rpl_codec_free(&bc->kept[0]);
    rpl_codec_free(&bc->kept[1]);
    free(bc->aside.rec);
    free(bc->aside.hash);
    free(bc->aside.chunk);
    rpl_win_encoder_free(&bc->we[0]);
    rpl_win_encoder_free(&bc->we[1]);
    for (uint32_t t = 0; t < bc->nww; t++)
        rpl_pyramid_work_free(&bc->ww[t]);
    free(bc->ww);
    rpl_rc_enc_free(&bc->e);
    run_free(&bc->run[0]);
    run_free(&bc->run[1]);
    free(bc->tail);
    free(bc->blocks);
    free(bc->vn0);
    free(bc->vn0_frame);
    free(bc->vn1);
    memset(bc, 0, sizeof *bc);
}
