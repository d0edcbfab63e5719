/* Internal: what the sections of the coded MESH payload share (common/meshcode.h): the
 * contexts, the walker's state and the sections themselves, one file each
 * (meshcode_conn.c, meshcode_labels.c, meshcode_order.c, meshcode_uv.c; meshcode.c runs
 * them in order and hands the result out). */
#ifndef RPL_COMMON_MESHCODE_INTERNAL_H
#define RPL_COMMON_MESHCODE_INTERNAL_H

#include <stdint.h>
#include <stdio.h>

#include "common/diag.h"
#include "common/meshcode.h"
#include "common/meshtrav.h"

#define NONE UINT32_MAX
#define FAN_CTX 9       /* triangles around a vertex: 0 .. 7 and more */
#define SYM_CTX 4       /* the previous gate symbol: C, L, R, S */
#define LABEL_RECENT 32 /* labelled vertices whose neighbours are label candidates */
#define LABEL_CANDS 64  /* at most this many label candidates ... */
#define LABEL_SCAN 1024  /* ... from at most this many neighbour entries */
#define ORDER_RECENT 32 /* recent first corners of the order section */
#define ORDER_CANDS 16  /* first-corner candidates */
#define ORDER_OPTS 16   /* triangles of a vertex offered before an escape */
#define UV_MRU 4        /* texture coordinates remembered per vertex */
#define UV_RAW 15u      /* the value mode of float bits (0 .. 9: decimal digits) */

typedef struct mc_ctx {
    rpl_rc_prob ndeg[RPL_RC_UINT_CTX];
    rpl_rc_prob border[2][4][4];
    rpl_rc_prob sym[SYM_CTX][FAN_CTX][FAN_CTX][4][3]; /* exists, is L, is R */
    rpl_rc_prob split_found, split_dir, split_dist[RPL_RC_UINT_CTX];
    rpl_rc_prob fresh_new[2][3];
    /* labels */
    rpl_rc_prob unref_gap[RPL_RC_UINT_CTX];
    rpl_rc_prob lab_hit[2], lab_idx[2][RPL_RC_UINT_CTX];
    rpl_rc_sctx lab_esc;
    /* order */
    rpl_rc_prob ord_hit[2], ord_cand[ORDER_CANDS], ord_opt[4][ORDER_OPTS], ord_rot[2];
    rpl_rc_sctx ord_esc;
    /* texture coordinates */
    rpl_rc_sctx uv_val[2];
    rpl_rc_prob uv_same[2], uv_other, uv_oidx[UV_MRU], uv_fresh;
    rpl_rc_sctx uv_fresh_d;
    /* polygons */
    rpl_rc_prob poly[2][2];
} mc_ctx;

_Static_assert(sizeof(mc_ctx) <= RPL_MESHCODE_CTX_BYTES, "memory model: RPL_MESHCODE_CTX_BYTES");

typedef struct mc_state {
    const rpl_rc_io *io;
    const rpl_mesh_head *hd;
    const rpl_mesh *src; /* encoding only */
    rpl_diag *diag;
    rpl_mem *mem;        /* every array's allocation context, out's included */
    mc_ctx *cx;
    rpl_mtrav t;
    uint32_t ntrav;      /* triangles with three distinct corners (the traversal's) */
    /* encoding only: the input behind the traversal */
    uint32_t *tid;       /* nverts: traversal id of each input vertex (NONE before) */
    uint32_t *oid;       /* nverts: input vertex of each traversal id */
    uint32_t *tsrc;      /* ntris: 3 * input triangle + k: traversal corners 0, 1, 2 are the
                            input's corners k, k + 1, k + 2 */
    uint8_t *done;       /* ntris: input triangle coded */
    uint32_t *shead, *snext, smask; /* input half-edges by (tail, head) */
    uint32_t next_fresh, next_degen; /* input triangles scanned for fresh starts */
    /* both sides */
    uint32_t *label;     /* nverts: input id of each traversal vertex (LABELS) */
    uint32_t *ocorner;   /* 3 * ntris: the traversal corner of every stream corner (ORDER) */
    uint32_t *otris;     /* 3 * ntris: stream triangles (ORDER) */
    float *uvs;          /* 2 * nuvs (UVS) */
    unsigned uv_mode;    /* their value mode: decimal digits 0 .. 9, or UV_RAW */
    uint32_t *tuv;       /* 3 * ntris: texture coordinate of every traversal corner (UVS) */
} mc_state;


static inline int bad(mc_state *s, const char *fmt, uint64_t a, uint64_t b)
{
    char msg[160];
    snprintf(msg, sizeof msg, fmt, (unsigned long long)a, (unsigned long long)b);
    return rpl_fail(s->diag, RPL_ERR_FORMAT, RPL_NOWHERE, "MESH: %s", msg);
}

/* The coder's sticky error: a stream that ran out stops the walk (the caller reports it). */
static inline int io_failed(const mc_state *s)
{
    return s->io->error(s->io->self) != 0;
}

static inline uint32_t clampu(uint32_t v, uint32_t hi)
{
    return v < hi ? v : hi;
}

static inline int degenerate(const uint32_t *v)
{
    return v[0] == v[1] || v[1] == v[2] || v[2] == v[0];
}

/* The sections, in stream order. Each returns RPL_OK, RPL_ERR_FORMAT (diag filled),
 * RPL_ERR_TRUNCATED (the stream ran out), RPL_ERR_INVALID_ARG (encoding: a bad input) or
 * RPL_ERR_NOMEM; what they build stays in s (freed by the caller). */
int mc_src_build(mc_state *s);             /* encoding: the input's half-edges (shead) */
int mc_code_traversal(mc_state *s);        /* 1: s->t, and when encoding tid, oid, tsrc */
int mc_code_labels(mc_state *s);           /* 2: s->label */
int mc_code_order(mc_state *s, const uint32_t *lt); /* 3: s->otris, s->ocorner */
int mc_code_uvs(mc_state *s);              /* 4: s->uvs, s->tuv, s->uv_mode */
int mc_code_polygons(mc_state *s, uint8_t *start); /* 5 */

#endif
