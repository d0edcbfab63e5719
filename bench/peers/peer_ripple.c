/* ripple through its public API: rpl_encode_anim() at a relative step (encoder.h), decoded
 * with the streaming decoder (decoder.h) from one in-memory window, as an application
 * holding the stream would. Verification: the decoded frames equal the encoder's closed-loop
 * reconstruction bit for bit. The decoder's peak heap is measured on every decode (heap.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/decoder.h>
#include <ripple/encoder.h>

#include "heap.h"
#include "peers.h"

typedef struct rp_state {
    float *rec; /* the encoder's reconstruction of the last encode */
} rp_state;

static int rp_prepare(bp_peer *p, const bp_seq *s, char *msg, size_t len)
{
    rp_state *st = p->state;
    free(st->rec);
    st->rec = malloc(sizeof(float) * 3 * (size_t)s->nv * s->nf);
    if (!st->rec) {
        snprintf(msg, len, "out of memory");
        return -1;
    }
    return 0;
}

static int rp_encode(bp_peer *p, const bp_seq *s, double v, uint8_t **out, size_t *size,
                     size_t *conn_bytes, char *msg, size_t len)
{
    rp_state *st = p->state;
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    ep.rel_step = v;
    ep.reconstruction = st->rec;
    rpl_encode_stats stats;
    rpl_diag d;
    rpl_diag_clear(&d);
    int e = rpl_encode_anim(s->anim, &ep, out, size, &stats, &d);
    if (e < 0) {
        snprintf(msg, len, "rpl_encode_anim: %s: %s", rpl_strerror(e), d.message);
        return -1;
    }
    *conn_bytes = stats.mesh_bytes;
    return 0;
}

static int rp_decode(bp_peer *p, const bp_seq *s, double v, const uint8_t *in, size_t size,
                     float *frames, char *msg, size_t len)
{
    rpl_decoder *d = NULL;
    rpl_in_buffer win = {in, size, 0};
    const size_t fsize = 3 * (size_t)s->nv;
    uint32_t f = 0;
    int st;
    bp_heap_start();
    st = rpl_decoder_create(&d, NULL);
    while (st >= 0) {
        if (f < s->nf)
            st = rpl_decoder_decode_frame(d, frames + fsize * f, 3 * sizeof(float),
                                          sizeof(float) * fsize);
        else
            st = rpl_decoder_decode_frame(d, frames, 3 * sizeof(float), sizeof(float) * fsize);
        if (st == RPL_OK) {
            if (f >= s->nf) {
                st = RPL_ERR_MISMATCH; /* more frames than the sequence has */
                break;
            }
            f++;
            continue;
        }
        if (st != RPL_NEED_INPUT)
            break;
        if (win.pos == win.size) {
            st = rpl_decoder_finish(d);
            if (st == RPL_OK)
                st = RPL_END;
            break;
        }
        st = rpl_decoder_push(d, &win);
    }
    p->heap_peak = bp_heap_stop();
    if (st != RPL_END || f != s->nf) {
        snprintf(msg, len, "decoder: %s after %u frames (%s)", rpl_strerror(st), f,
                 d ? rpl_decoder_error_message(d) : "");
        rpl_decoder_destroy(&d);
        return -1;
    }
    rpl_decoder_destroy(&d);
    return 0;
}

static int rp_verify(bp_peer *p, const bp_seq *s, double v, const float *frames, char *msg,
                     size_t len)
{
    rp_state *st = p->state;
    if (memcmp(frames, st->rec, sizeof(float) * 3 * (size_t)s->nv * s->nf)) {
        snprintf(msg, len, "decoded frames differ from the encoder's reconstruction");
        return -1;
    }
    snprintf(msg, len, "closed_loop_exact");
    return 0;
}

static void rp_release(bp_peer *p)
{
    rp_state *st = p->state;
    if (st)
        free(st->rec);
    free(st);
    p->state = NULL;
}

int bp_peer_ripple(bp_peer *p, int quick)
{
    /* factor 2 apart, down to where the finest KG and normal targets are reached on every
     * shared sequence (chicken-crossing needs the smallest steps) */
    static const double full[] = {3.125e-5, 6.25e-5, 1.25e-4, 2.5e-4, 5e-4, 1e-3, 2e-3, 4e-3};
    static const double q[] = {2.5e-4, 1e-3, 4e-3};
    memset(p, 0, sizeof *p);
    rp_state *st = calloc(1, sizeof *st);
    if (!st)
        return -1;
    p->state = st;
    p->name = "ripple";
    p->param = "rel_step";
    p->family = BP_FAMILY_RIPPLE;
    p->nset = quick ? 3 : 8;
    memcpy(p->set, quick ? q : full, sizeof(double) * p->nset);
    p->prepare = rp_prepare;
    p->encode = rp_encode;
    p->decode = rp_decode;
    p->verify = rp_verify;
    p->release = rp_release;
    return 0;
}
