/* Internal: local frames of the vertices of a mesh (paper §3.1; ALGORITHMS.md §5): the normal
 * is the average normal of the vertex's 1-ring triangles (the normalised sum of their
 * unnormalised normals (a - v) x (b - v), i.e. area-weighted; front side = counter-clockwise),
 * the first tangent one Loop-subdivision tangent of its 1-ring taken from the canonical first
 * neighbour (rpl_topology ring order), made orthogonal to the normal; the second tangent
 * completes a right-handed orthonormal frame.
 *
 * The Loop tangent t1 = sum_j tw_j (p_j - v) (differences from v: translation invariant in
 * floating point too):
 * - interior vertex of valence n, ring p_0 .. p_{n-1} CCW from the lowest-index neighbour:
 *   tw_j = cos(2 pi j / n);
 * - manifold boundary vertex with m neighbours (p_0 where the boundary loop leaves v, p_{m-1}
 *   where it arrives): t_along = p_{m-1} - p_0 (tw = -1, 0, ..., 0, +1). Along the boundary
 *   rather than across it: it exists for every m, needs no normal, and keeps tangential
 *   details along the boundary in t. It points against the loop direction, so with the
 *   front-side normal b = n x t points away from the surface, across the boundary;
 * - non-manifold vertex (ring sorted by index, no geometric order): the direction to its
 *   first (lowest-index) neighbour, tw = 1, 0, ..., 0.
 * The second Loop tangent tw2 only feeds the normal fallback: interior sin(2 pi j / n);
 * boundary the Loop t_across stencil (pbrt-v3) negated, so that t1 x t2 is the front-side
 * normal in both cases; non-manifold 0 (no Loop normal).
 *
 * A frame is 9 doubles: n[3], t[3], b[3] with b = n x t. A detail d in local coordinates
 * (d_n, d_t, d_b) is the global vector d_n n + d_t t + d_b b; the local coordinates of a global
 * vector g are (g.n, g.t, g.b). Frames are orthonormal and right-handed (det [n t b] = +1) to
 * rounding: t is projected off n twice (Gram-Schmidt twice), b = n x t.
 *
 * Fallbacks, with fixed thresholds relative to the ring's mean squared edge length
 * l2 = (sum_j |p_j - v|^2) / m, so both sides take the same branch (ALGORITHMS.md §8):
 * - normal: the triangle sum N if |N| > RPL_FRAME_EPS_NORMAL * l2; else the Loop normal
 *   t1 x t2 under the same test; else +z;
 * - tangent: t1 projected off n if its length is > RPL_FRAME_EPS_TANGENT * sqrt(l2); else the
 *   direction to the first ring neighbour projected off n, same test; else the global axis
 *   least aligned with n (smallest |n_k|, lowest k on ties), projected off n.
 * Every test is written so that NaN fails it (NaN positions end in the +z / axis frame).
 * Isolated vertices get the identity frame (n = +z, t = +x, b = +y).
 *
 * Determinism: the stencil's cos / sin values are computed once per vertex with +, -, *, /
 * only (an octant reduction on the integer fraction j/n and fixed Taylor polynomials), and
 * frames use only +, -, *, / and sqrt, so frames are the same bits on every platform and C
 * library. The result depends only on the set of triangles (not their order or corner
 * rotation): non-manifold vertices' triangles are summed in (a, b) order.
 *
 * The stencil (ring order, Loop tangent coefficients, triangle corner pairs) depends only on
 * connectivity and is built once per level; computing frames for a frame's geometry is then
 * one pass without trigonometry or allocation.
 */
#ifndef RPL_COMMON_FRAMES_H
#define RPL_COMMON_FRAMES_H

#include <stdint.h>

#include "common/topology.h"

/** Normal fallback threshold: |sum of triangle normals| (twice the ring's vector area) must
 * exceed RPL_FRAME_EPS_NORMAL * l2. Part of the decoded bits, like every branch threshold. */
#define RPL_FRAME_EPS_NORMAL 1e-10
/** Tangent fallback threshold: |projected tangent| must exceed RPL_FRAME_EPS_TANGENT *
 * sqrt(l2). */
#define RPL_FRAME_EPS_TANGENT 1e-10

/** Stencil kinds (rpl_frame_stencil.flags). */
enum {
    RPL_FRAME_INTERIOR = 0,
    RPL_FRAME_BOUNDARY = 1,    /**< manifold boundary vertex */
    RPL_FRAME_NONMANIFOLD = 2,
    RPL_FRAME_ISOLATED = 3,    /**< empty ring: identity frame */
};

/** Longest ring a batched entry has (longer rings are computed one at a time). */
#define RPL_FRAME_BATCH_RING 16
/** Batch classes: (interior or boundary, ring length 0 .. RPL_FRAME_BATCH_RING). */
#define RPL_FRAME_BATCH_CLASSES (2 * (RPL_FRAME_BATCH_RING + 1))
/** The most offsets the tail batches' repeated lanes add to boff (3 lanes of (m + 1) offsets
 * per class): what a stencil's boff holds beyond one per entry and ring entry. */
#define RPL_FRAME_TAIL_OFFSETS (3 * 2 * (RPL_FRAME_BATCH_RING + 1) * (RPL_FRAME_BATCH_RING + 2) / 2)

/** The stencil of a set of vertices of one mesh: every array below is indexed by entry e,
 * 0 <= e < nverts, the frame of vertex vert[e] (vert NULL: of vertex e, every vertex of the
 * mesh). Ring and triangle entries are mesh vertex indices. */
typedef struct rpl_frame_stencil {
    rpl_mem *mem;    /**< the arrays' allocation context (common/mem.h) */
    uint32_t nverts; /**< entries */
    uint32_t stride; /**< doubles per vertex of the position arrays frames are computed on: 3
                          as built, 4 after rpl_frame_stencil_set_stride(s, 4) (the pyramid's
                          padded layout) */
    uint32_t *vert;  /**< nverts: each entry's vertex; NULL when entry e is vertex e */
    uint32_t *start; /**< nverts + 1: entry e's ring is ring[start[e] .. start[e+1]) */
    uint32_t *ring;  /**< neighbours in canonical order (as rpl_topology) */
    uint32_t *twoff; /**< nverts: where entry e's Loop coefficients start in tw / tw2 (one
                          per ring entry, in ring order; rpl_frame_tw()) */
    uint32_t ntw;    /**< length of tw and tw2 */
    double *tw;      /**< Loop tangent coefficients (t1 = sum tw_j (p_j - v)), one row per
                          (kind, ring length) that occurs: they depend on nothing else, so
                          the entries share them (memory) */
    double *tw2;     /**< second Loop tangent (t2, normal fallback only), same layout */
    uint32_t *tri_start; /**< nverts + 1: a non-manifold entry's triangles as corner pairs in
                              tri_ab (manifold entries have none there: their triangles are
                              (v, ring_j, ring_{j+1 mod m}), j < m interior, j < m - 1
                              boundary) */
    uint32_t *tri_ab;    /**< 2 per triangle (v, a, b) around a non-manifold v: a, b (wound
                              as the mesh), sorted by (a, b) */
    uint8_t *flags;      /**< nverts: RPL_FRAME_* kind */
    /* Batches for the vector kernels (common/kernels.h): order[4 g .. 4 g + 4) for g <
     * nbatch are four entries of one fan kind (interior or boundary) and one ring length <=
     * RPL_FRAME_BATCH_RING, whose frames are computed side by side with the scalar
     * operations of one entry in each lane. The one to three entries of a class left over
     * are order[4 nbatch .. nbatched), class by class, and make the ntail tail batches
     * tail[4 t .. 4 t + 4): a class's entries, its last one repeated in the lanes beyond
     * them (such a lane computes the frame of the entry it repeats: the same values,
     * written twice). order[nbatched .. nverts) are the other entries (nonmanifold,
     * isolated, longer rings), in entry order. Every entry appears once in order. */
    uint32_t nbatch;
    uint32_t *order;     /**< nverts */
    uint32_t ntail, nbatched;
    uint32_t tail[4 * RPL_FRAME_BATCH_CLASSES];
    /* With stride 4: the batches' vertices as offsets (4 * index) in the order the vector
     * kernels read them, batch after batch, then the tail batches: the four entries' own
     * vertices, then for each ring position i the four entries' ring_i. NULL with stride
     * 3. */
    uint32_t *boff;
} rpl_frame_stencil;

/** Entry e's Loop tangent coefficients, one per ring entry: t1 = sum_j tw[j] (ring_j - v). */
static inline const double *rpl_frame_tw(const rpl_frame_stencil *s, uint32_t e)
{
    return s->tw + s->twoff[e];
}

/** Entry e's second Loop tangent coefficients (same layout). */
static inline const double *rpl_frame_tw2(const rpl_frame_stencil *s, uint32_t e)
{
    return s->tw2 + s->twoff[e];
}

/** Builds the stencil (zeroed first) of the vertices verts[0 .. nsel) of mesh t (copied into
 * s->vert), or of every vertex of t when verts is NULL (nsel ignored): a vertex's entry is the
 * same bits either way, so the codec keeps only its odd vertices' (wavelet mode needs no
 * other frame). RPL_OK, RPL_ERR_INVALID_ARG (s or t NULL, a vertex out of range) or
 * RPL_ERR_NOMEM (then s holds nothing). Linear time (plus a sort of the triangles of each
 * non-manifold vertex); thread-safe. */
int rpl_frame_stencil_build(rpl_frame_stencil *s, rpl_mem *mem, const rpl_topology *t,
                            const uint32_t *verts, uint32_t nsel);

/** Frees s and zeroes it; NULL is ignored. */
void rpl_frame_stencil_free(rpl_frame_stencil *s);

/** Sets the stride (3 or 4) of the position arrays s's frames are computed on (stride 4 also
 * makes boff). RPL_OK, RPL_ERR_INVALID_ARG (another stride) or RPL_ERR_NOMEM (s unchanged;
 * also when an offset would not fit 32 bits). */
int rpl_frame_stencil_set_stride(rpl_frame_stencil *s, uint32_t stride);

/** Frames of every entry for positions xyz (s->stride doubles per mesh vertex) into frames
 * (9 * s->nverts, in entry order). No allocation; deterministic. The C reference (the
 * vector kernels of common/kernels.h give the same bits). */
void rpl_frames_compute(const rpl_frame_stencil *s, const double *xyz, double *frames);

/** The frames of the entries s->order[from .. from + count) (the batches' order, then the
 * rest: frames.h's batches) into frames (9 each, in that order), for a caller that handles
 * the entries a chunk at a time without an array of every frame. A chunk starts and ends on
 * a batch's boundary (from and count multiples of 4) while it is within the batches (before
 * 4 * nbatch); the chunks go in order from 0, with *off (the vector kernels' cursor in
 * boff) set to s->boff before the first and passed on. No allocation; the same bits as
 * rpl_frame_of(). The C reference (common/kernels.h). */
void rpl_frames_chunk(const rpl_frame_stencil *s, const double *xyz, uint32_t from,
                      uint32_t count, const uint32_t **off, double *frames);

/** Frame of entry e (the same computation, the same bits). */
void rpl_frame_of(const rpl_frame_stencil *s, const double *xyz, uint32_t e, double frame[9]);

/** The dequantised global details of every entry: g[stride e ..] =
 * rpl_frame_local_to_global(frame of e, (q[3e] * sn_e, q[3e+1] * st_e, q[3e+2] * st_e))
 * with stride = s->stride (with stride 4, g[4e + 3] = 0), where sn_e, st_e are sn, st, or
 * with scale (a codec-v8 level's per-vertex steps, common/shape.h) rpl_shape_steps(sn, st,
 * scale[e], tangent). The decoder's synthesis of a level; no allocation. The C reference. */
void rpl_frames_details(const rpl_frame_stencil *s, const double *xyz, const int32_t *q,
                        double sn, double st, const double *scale, int tangent, double *g);

/** g = d_n n + d_t t + d_b b for frame f: a local detail as a global vector. The one place
 * this sum is written, so the encoder's closed-loop reconstruction and the decoder's agree
 * bit for bit. */
static inline void rpl_frame_local_to_global(const double *f, const double *d, double *g)
{
    g[0] = d[0] * f[0] + d[1] * f[3] + d[2] * f[6];
    g[1] = d[0] * f[1] + d[1] * f[4] + d[2] * f[7];
    g[2] = d[0] * f[2] + d[1] * f[5] + d[2] * f[8];
}

/** x += rpl_frame_local_to_global(f, d): adding a local detail (x + g with g rounded as
 * above: the same bits whether g is added at once or stored and added later). */
static inline void rpl_frame_add_local(double *x, const double *f, const double *d)
{
    double g[3];
    rpl_frame_local_to_global(f, d, g);
    x[0] += g[0];
    x[1] += g[1];
    x[2] += g[2];
}

/** x += g for the 3-vectors x and g (a stored global detail). */
static inline void rpl_frame_add_global(double *x, const double *g)
{
    x[0] += g[0];
    x[1] += g[1];
    x[2] += g[2];
}

/** d = ((x - s).n, (x - s).t, (x - s).b): the local detail of x against the prediction s. */
static inline void rpl_frame_to_local(const double *x, const double *s, const double *f,
                                      double *d)
{
    double g0 = x[0] - s[0], g1 = x[1] - s[1], g2 = x[2] - s[2];
    d[0] = g0 * f[0] + g1 * f[1] + g2 * f[2];
    d[1] = g0 * f[3] + g1 * f[4] + g2 * f[5];
    d[2] = g0 * f[6] + g1 * f[7] + g2 * f[8];
}

#endif
