/* Internal to the adapter (adapt.c, teleport.c): its state and one level's pass. Not for
 * other modules: use encode/adapt.h. */
#ifndef RPL_ENCODE_ADAPT_INTERNAL_H
#define RPL_ENCODE_ADAPT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "common/hierarchy.h"
#include "common/topology.h"
#include "encode/adapt.h"
#include "encode/heap.h"
#include "encode/quadric.h"

struct rpl_adapter {
    uint32_t n0, ntris0;
    uint32_t *tris0;          /* 3*ntris0: the input triangles as given */
    rpl_decimate_params dp;
    rpl_adapt_params ap;
    uint8_t *lock;            /* n0: RPL_LOCK_* of each input vertex (reference frame) */
    rpl_topology t0;          /* level 0 */
    uint32_t nlevels;
    uint32_t *size;           /* nlevels: level sizes (constant) */
    size_t *off;              /* nlevels+1: offsets of each level in Qw, vw */
    uint32_t **par, **bpar;   /* steps 0..L-2: the compact form and its backup for undo */
    uint8_t **isr, **bisr;
    rpl_hierarchy H;          /* built from par / isr */
    int stale;                /* H (or tl) could not be rebuilt: rebuild before use */
    rpl_topology *tl;         /* nlevels: tl[j] the topology of H.levels[j], j >= 1 */
    /* the current frame */
    double *P, *VN;           /* 3*n0: centred positions, unit vertex normals */
    rpl_quadric *Q0;          /* n0: M_0 quadrics */
    rpl_quadric *Qe;          /* n0: rpl_adapter_error's scratch */
    float *frame;             /* 3*n0: the frame P, VN, Q0 are of (when have_frame) */
    int have_frame;
    double area;
    rpl_quadric *Qw;          /* per level and node: cluster quadrics (sum of M_0 below) */
    uint32_t *vw;             /* per level and node: original index of its position */
    /* pass scratch */
    uint32_t *crep, *mhead, *mnext, *mprev, *cbnd;
    uint8_t *frozen;
    uint32_t *stamp;          /* 2*n0: heap entry versions (vertices, then clusters) */
    uint32_t *mark1, *mark2, *mark3, tok1, tok2, tok3;
    uint32_t *runs;
    rpl_cand *cands;
    uint32_t *scratch;        /* 3*n0 + 6*ntris0 */
    uint32_t *moves;          /* 2*n0: a teleport's member moves (vertex, from), for undo */
    uint32_t *touch;          /* n0: rpl_pass.touch */
    uint8_t *pinned;          /* n0: teleport's split candidates */
    rpl_cand_heap heap;
};

/* One level's pass: level-k vertices clustered into level-(k+1) nodes. */
typedef struct rpl_pass {
    rpl_adapter *a;
    rpl_adapt_stats *st;
    uint32_t k, n, nc;
    const uint32_t *vid, *tris; /* level k */
    const rpl_topology *T;      /* level k */
    uint32_t *lab;              /* n: node of each vertex (a->par[k]) */
    rpl_quadric *Qk;            /* n: quadrics of the level-k vertices */
    uint32_t *crep;             /* nc: representative (level-k vertex) of each node */
    uint32_t *mhead, *mnext, *mprev; /* member lists */
    uint32_t *cbnd;             /* nc: boundary members per node */
    uint8_t *frozen;            /* nc: holds a non-manifold vertex (or is next to one) */
    uint32_t *touch;            /* nc: epoch of the node's last change */
    uint32_t epoch, since;      /* current epoch; changes from `since` on are new */
    double thr;                 /* minimum gain */
} rpl_pass;

/* Position (centred, double) of level-k vertex x; of node c's representative. */
static inline const double *rpl_adapt_pos(const rpl_pass *p, uint32_t x)
{
    return p->a->P + 3 * (size_t)p->vid[x];
}

static inline const double *rpl_adapt_cpos(const rpl_pass *p, uint32_t c)
{
    return rpl_adapt_pos(p, p->crep[c]);
}

/* Is level-k vertex x on a boundary? */
static inline int rpl_adapt_bnd(const rpl_pass *p, uint32_t x)
{
    return (p->T->vflags[x] & RPL_VF_BOUNDARY) != 0;
}

/* The node of level-k vertex y once u has moved to B (B == UINT32_MAX: no move). */
static inline uint32_t rpl_adapt_lab_after(const rpl_pass *p, uint32_t y, uint32_t u, uint32_t B)
{
    return (y == u && B != UINT32_MAX) ? B : p->lab[y];
}

/* Counts a refusal by rule; returns 0. */
static inline int rpl_adapt_reject(uint64_t *counter)
{
    (*counter)++;
    return 0;
}

uint32_t rpl_adapt_token(uint32_t *tok, uint32_t *mark, size_t n);
double rpl_adapt_gain_swap(const rpl_pass *p, uint32_t u, uint32_t A, uint32_t B);
int rpl_adapt_swap_ok(rpl_pass *p, uint32_t u, uint32_t B);
int rpl_adapt_rep_ok(const rpl_pass *p, uint32_t C, uint32_t r2);
void rpl_adapt_member_remove(rpl_pass *p, uint32_t x);
void rpl_adapt_member_add(rpl_pass *p, uint32_t x, uint32_t c);
void rpl_adapt_move_quadric(rpl_pass *p, const rpl_quadric *q, uint32_t x, uint32_t y);
void rpl_adapt_set_rep(rpl_pass *p, uint32_t C, uint32_t r2);
void rpl_adapt_pass_finish(rpl_pass *p);
/* The rules of adapt_valid.c, shared by adapt.c and teleport.c. */
int rpl_adapt_movable(const rpl_pass *p, uint32_t u);
int rpl_adapt_ring_runs(rpl_pass *p, uint32_t x, uint32_t u, uint32_t B, const uint32_t *only,
                        uint32_t *R, uint32_t *m);
int rpl_adapt_link_ok(rpl_pass *p, uint32_t u, uint32_t X, const uint32_t *R, uint32_t m,
                      int ub, uint32_t *opp);
int rpl_adapt_tri_ok(const rpl_pass *p, const double *const *o, const double *const *nw,
                     const uint32_t *vv, double *qmin);
int rpl_adapt_swap_geometry_ok(const rpl_pass *p, uint32_t u, uint32_t A, uint32_t B);
uint32_t rpl_adapt_degree_after(rpl_pass *p, uint32_t X, uint32_t u, uint32_t A, uint32_t B,
                                int *b);
int rpl_adapt_run_pass(rpl_pass *p, int full);

#endif
