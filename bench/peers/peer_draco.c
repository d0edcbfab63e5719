/* draco_edgebreaker: Google Draco per frame (draco_peer.h), position quantisation qbits. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"

#ifdef BP_HAVE_DRACO
#include "draco_peer.h"

typedef struct dr_state {
    int speed;
    bp_draco *d;
    uint32_t missing;
} dr_state;

static int dr_prepare(bp_peer *p, const bp_seq *s, char *msg, size_t len)
{
    dr_state *st = p->state;
    bp_draco_destroy(st->d);
    st->d = NULL;
    return bp_draco_create(&st->d, s->tris, s->ntris, s->nv, st->speed, msg, len);
}

static int dr_encode(bp_peer *p, const bp_seq *s, double v, uint8_t **out, size_t *size,
                     size_t *conn_bytes, char *msg, size_t len)
{
    dr_state *st = p->state;
    return bp_draco_encode(st->d, s->pos, s->nf, (int)v, out, size, conn_bytes, msg, len);
}

static int dr_decode(bp_peer *p, const bp_seq *s, double v, const uint8_t *in, size_t size,
                     float *frames, char *msg, size_t len)
{
    dr_state *st = p->state;
    if (bp_draco_decode(st->d, in, size, s->nf, frames, msg, len))
        return -1;
    st->missing = bp_fill_missing(s, frames);
    return 0;
}

static int dr_verify(bp_peer *p, const bp_seq *s, double v, const float *frames, char *msg,
                     size_t len)
{
    dr_state *st = p->state;
    for (uint32_t f = 0; f < s->nf; f++) {
        bp_seq one = *s;
        one.nf = 1;
        one.pos = s->pos + 3 * (size_t)f * s->nv;
        double bound = bp_draco_bound(one.pos, s->nv, (int)v);
        if (bp_check_bound(&one, frames + 3 * (size_t)f * s->nv, bound, msg, len)) {
            size_t n = strlen(msg);
            snprintf(msg + n, len - n, " (frame %u of the sequence)", f);
            return -1;
        }
    }
    if (st->missing)
        snprintf(msg, len, "map+bound_ok; %u vertices dropped by Draco, filled from the original",
                 st->missing);
    else
        snprintf(msg, len, "map+bound_ok");
    return 0;
}

static void dr_release(bp_peer *p)
{
    dr_state *st = p->state;
    if (st)
        bp_draco_destroy(st->d);
    free(st);
    p->state = NULL;
}

int bp_peer_draco(bp_peer *p, int quick, int speed)
{
    static const double full[] = {8, 9, 10, 11, 12, 14}, q[] = {8, 10, 12};
    memset(p, 0, sizeof *p);
    dr_state *st = calloc(1, sizeof *st);
    if (!st)
        return -1;
    st->speed = speed;
    p->state = st;
    p->name = "draco_edgebreaker";
    p->param = "qbits";
    p->family = BP_FAMILY_PEER;
    p->nset = quick ? 3 : 6;
    memcpy(p->set, quick ? q : full, sizeof(double) * p->nset);
    p->prepare = dr_prepare;
    p->encode = dr_encode;
    p->decode = dr_decode;
    p->verify = dr_verify;
    p->release = dr_release;
    return 0;
}
#else
int bp_peer_draco(bp_peer *p, int quick, int speed)
{
    (void)p;
    (void)quick;
    (void)speed;
    return -1;
}
#endif
