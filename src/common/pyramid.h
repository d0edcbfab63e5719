/* Internal: the multiresolution mesh pyramid (paper §3.1): subdivision σ(M_k), detail vectors
 * in local frames, and synthesis (decoder side; analysis is src/encode/analysis.h).
 *
 * σ(M_k) takes the positions of level k to positions on the connectivity of level k-1:
 * 1. every level-(k-1) vertex v starts at the position of its cluster r(v) in M_k (so even
 *    vertices, r*(r(v)) == v, start exactly at their own position); then, unless
 *    params.start is RPL_START_CLUSTER, odd vertices move to their start row's value
 *    (common/sweep.h: a renormalised partial interp row over evens, or breadth-first from
 *    the evens);
 * 2. interpolation: gs_sweeps Gauss-Seidel sweeps over the odd vertices in increasing index,
 *    x_v <- (1 - gs_step) x_v + gs_step R_interp(v)(x), evens held fixed;
 * 3. smoothing (editing mode only): jacobi_sweeps Jacobi sweeps over every vertex,
 *    x <- (1 - jacobi_step) x + jacobi_step R_smooth(x).
 * R are the level-(k-1) relaxation rows (common/relax.h), computed once from the reference
 * frame. The detail of a vertex is its true position minus its σ position, expressed in the
 * local frame (common/frames.h) computed on σ(M_k).
 *
 * Two modes on one code path:
 * - wavelet (codec): no smoothing; details only for odd vertices: with the coarsest level's
 *   positions that is exactly one 3-vector per input vertex per frame (critically sampled);
 * - editing: smoothing on; a detail for every vertex of every level below the coarsest.
 *
 * Coefficient layout (3 doubles per entry): the coarsest level's positions (level-local
 * order, global coordinates), then for k = n, n-1, ..., 1 the details of level k-1: its odd
 * vertices in increasing index (wavelet) or all its vertices (editing), each (d_n, d_t, d_b).
 * rpl_pyramid_coef_offset() gives where each level's block starts.
 *
 * Determinism: every floating-point operation runs in double in a fixed order (each row sum
 * adds its products in row order; the sweeps give exactly the values of sequential sweeps in
 * increasing index, run as a wave schedule, common/sweep.h), so the encoder's and the
 * decoder's σ agree bit for bit on every build (-ffp-contract=off).
 *
 * Ownership and threads: a pyramid borrows its hierarchy (which must outlive it) and owns its
 * per-level topologies, relaxation rows and frame stencils; after rpl_pyramid_build() it is
 * immutable and may be shared read-only by threads, each with its own rpl_pyramid_work.
 *
 * Memory: params.wavelet_only builds what wavelet mode reads and nothing else (the codec's
 * pyramids, which it rebuilds per block): per level the sweep and start plans, the odd list
 * and the odd vertices' frame stencils. The topologies and relaxation rows then live only
 * while their level is built (the plans hold copies of the rows' odd part), only the odd
 * vertices' interp rows are made (rpl_relax_build_some), and the work has neither sigma nor
 * a frame array (wavelet mode needs neither; rpl_pyramid_work_add_frames() trades 72 bytes
 * per odd vertex for the encoder's speed). Same bits.
 *
 * Layout: the work's level arrays (w->x, and σ's coarse / fine arguments) hold p->stride
 * doubles per vertex: 3 (x, y, z) in full pyramids, 4 (x, y, z, 0) in wavelet_only ones, the
 * padded layout the vector kernels read in one load (common/kernels.h; the fourth double is
 * 0 and stays 0). Coefficients and every out / recon argument keep 3 per vertex. Same bits
 * in both layouts and with every kernel set (p->kern).
 */
#ifndef RPL_COMMON_PYRAMID_H
#define RPL_COMMON_PYRAMID_H

#include <stddef.h>
#include <stdint.h>

#include "common/frames.h"
#include "common/hierarchy.h"
#include "common/kernels.h"
#include "common/relax.h"
#include "common/shape.h"
#include "common/sizes.h"
#include "common/sweep.h"
#include "common/topology.h"

typedef enum rpl_pyramid_mode {
    RPL_MODE_WAVELET = 0,
    RPL_MODE_EDITING = 1,
} rpl_pyramid_mode;

typedef struct rpl_pyramid_params {
    uint32_t gs_sweeps;     /**< interpolation sweeps (default 15) */
    double gs_step;         /**< (default 1.0) */
    uint32_t jacobi_sweeps; /**< smoothing sweeps, editing mode (default 2) */
    double jacobi_step;     /**< (default 0.5) */
    rpl_sweep_start start;  /**< odd vertices' starting point (default RPL_START_CLUSTER,
                                 the format-v0 behaviour) */
    uint8_t even_first;     /**< 0 (default, format v0): each interp row sum adds its entries
                                 in row order; 1: the even entries' sum (constant during the
                                 sweeps) is computed once per σ and each sweep adds the odd
                                 entries to it, in row order (other bits; ~25 % less work per
                                 sweep) */
    uint8_t wavelet_only;   /**< 0 (default): everything both modes and reports use; 1: only
                                 what wavelet mode reads (see Memory above; topo, relax and
                                 stencil_all are NULL, and editing mode must not be used) and
                                 the padded layout (see Layout). Not a stream parameter: the
                                 same bits either way. */
    uint8_t keep_topology;  /**< wavelet_only: 1 keeps each level's topology (topo; its
                                 loops and components dropped once checked:
                                 rpl_topology_drop_loops()) after the build, for
                                 rpl_pyramid_take_topology() and a later
                                 build on the same hierarchy (rpl_pyramid_build_from()):
                                 the codec's I-frame pyramid, whose topologies the block's
                                 pyramid takes. Not a stream parameter: the same bits. */
    rpl_shape shape;        /**< per-vertex step scales of the detail levels (common/shape.h;
                                 alpha4 0, the default: none): computed from the reference
                                 frame as the levels are built, into scale, which the
                                 quantiser's steps then use (codec v8) */
    uint32_t kernels_off;   /**< kernel sets (RPL_CPU_*, common/kernels.h) not to use: 0
                                 (default) the best this CPU has, RPL_CPU_ALL the C reference
                                 only. The same bits either way (tests compare them). */
    rpl_relax_params relax;
} rpl_pyramid_params;

void rpl_pyramid_default_params(rpl_pyramid_params *p);

typedef struct rpl_pyramid {
    rpl_mem *mem;           /**< the allocation context of everything it owns (common/mem.h) */
    const rpl_hierarchy *h; /**< borrowed */
    uint32_t nlevels;
    rpl_pyramid_params params;
    rpl_topology *topo;         /**< nlevels: each level's topology (over its tris); NULL with
                                     wavelet_only (unless keep_topology), after
                                     rpl_pyramid_drop_topology() or
                                     rpl_pyramid_take_topology() */
    rpl_relax *relax;           /**< nlevels - 1: rows of levels 0 .. n-1 (the fine mesh of
                                     each subdivision step); NULL with wavelet_only */
    rpl_frame_stencil *stencil; /**< nlevels - 1: frame stencils of the odd vertices of levels
                                     0 .. n-1 (wavelet mode): entry i is odd[k][i] */
    rpl_frame_stencil *stencil_all; /**< nlevels - 1: of every vertex (editing mode); NULL
                                         with wavelet_only */
    uint32_t **odd;             /**< nlevels: odd[k-1] lists level (k-1)'s odd vertices,
                                     increasing, for k = 1..n; odd[n] is NULL */
    uint32_t *nodd;             /**< nlevels */
    rpl_sweep_plan *sweep;      /**< nlevels - 1: the interp sweeps' schedule of levels
                                     0 .. n-1 */
    rpl_start_plan *startp;     /**< nlevels - 1: their start rows */
    double **scale;             /**< nlevels - 1: the odd vertices' step scales of level k
                                     (nodd[k], entry i is odd[k][i]; common/shape.h), NULL
                                     for an unshaped level; the array NULL when params.shape
                                     is off */
    rpl_level_sizes *sizes;     /**< nlevels: each level's counts (common/sizes.h), as built */
    uint32_t max_level_verts;   /**< levels[0].nverts */
    uint32_t max_odd;           /**< the largest nodd[k] */
    uint32_t stride;            /**< doubles per vertex of the work's level arrays (Layout) */
    rpl_kernels kern;           /**< σ's and the frames' kernels, for stride */
} rpl_pyramid;

/** Builds the pyramid of hierarchy h (which must stay alive and unchanged) with relaxation
 * weights computed from ref (3 * levels[0].nverts floats, the reference frame), everything
 * from mem (NULL: the C heap), scratch included. p is zeroed first. RPL_OK,
 * RPL_ERR_INVALID_ARG (also an unknown params->start or relax rule), RPL_ERR_NOMEM (then p
 * holds nothing to free). */
int rpl_pyramid_build(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h, const float *ref,
                      const rpl_pyramid_params *params);

/** rpl_pyramid_build() on a hierarchy from a stream (HIER, a block's own, a transition's),
 * which must be checked before anything is built on it: h's structure first
 * (rpl_hierarchy_check_structure()), then each level's topology, as the build makes it
 * anyway, before that level is used (rpl_hierarchy_check_level()); so every invariant of
 * common/hierarchy.h is checked at the cost of a few passes over the vertices. The same
 * pyramid as rpl_pyramid_build() when h is valid. RPL_ERR_FORMAT (diag names the level and,
 * where one is at fault, the vertex), or rpl_pyramid_build()'s codes; on failure p holds
 * nothing. */
int rpl_pyramid_build_checked(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h,
                              const float *ref, const rpl_pyramid_params *params,
                              rpl_diag *diag);

/** rpl_pyramid_build() of a wavelet_only pyramid on the level topologies topo (NULL: built
 * here, as rpl_pyramid_build()): what rpl_pyramid_take_topology() returned from a pyramid on
 * the same hierarchy h, unchanged since, so exactly the topologies the build would make (a
 * topology depends on its level's triangles alone): the same pyramid, without nlevels
 * topology builds. topo is taken whatever the outcome: each level's is freed once that level
 * is built (as the build frees its own: the peak is the coarser levels' topologies above
 * rpl_pyramid_build()'s, less a topology build's scratch; src/decode/memory.c), or kept in p
 * with params->keep_topology, and the array at the end. RPL_ERR_INVALID_ARG also when
 * params is not wavelet_only. */
int rpl_pyramid_build_from(rpl_pyramid *p, rpl_mem *mem, const rpl_hierarchy *h,
                           const float *ref, const rpl_pyramid_params *params,
                           rpl_topology *topo);

/** The level topologies of p (nlevels of them, allocated from p->mem, which the caller now
 * owns: rpl_pyramid_build_from() takes them, or rpl_pyramid_free_topology() frees them);
 * p->topo becomes NULL (p stays usable: analysis and synthesis do not read them). NULL when
 * p keeps none. */
rpl_topology *rpl_pyramid_take_topology(rpl_pyramid *p);

/** Frees n level topologies from mem as rpl_pyramid_take_topology() returned them, and the
 * array; NULL is ignored. */
void rpl_pyramid_free_topology(rpl_mem *mem, rpl_topology *topo, uint32_t n);

/** Frees what p owns and zeroes it; NULL is ignored. */
void rpl_pyramid_free(rpl_pyramid *p);

/** s becomes built pyramid p's size announcement (common/sizes.h): its levels' counts,
 * which the build recorded. */
void rpl_pyramid_sizes(const rpl_pyramid *p, rpl_sizes *s);

/** Frees the per-level topologies (p->topo becomes NULL): analysis and synthesis do not use
 * them (the relaxation rows and the frame stencils hold what they need), only reports do.
 * (wavelet_only pyramids keep them only with keep_topology: else a no-op.) */
void rpl_pyramid_drop_topology(rpl_pyramid *p);

/** Number of 3-vector coefficients of one frame in mode. */
size_t rpl_pyramid_ncoef(const rpl_pyramid *p, rpl_pyramid_mode mode);

/** Index (in 3-vectors) of the first coefficient of level k's block: k = n is the coarsest
 * positions, k < n the details of level k. */
size_t rpl_pyramid_coef_offset(const rpl_pyramid *p, rpl_pyramid_mode mode, uint32_t k);

/** Scratch space for analysis and synthesis: one position array per level and one frame
 * array, allocated once (no allocation per frame). */
typedef struct rpl_pyramid_work {
    rpl_mem *mem;    /**< the arrays' allocation context */
    double **x;      /**< nlevels: level-k positions, stride * levels[k].nverts (64-byte
                          aligned) */
    double *tmp;     /**< stride * max_level_verts: the Jacobi copy, the even parts of the
                          rows (even_first), a level's global details (wavelet mode) */
    double *sigma;   /**< 3 * max_level_verts: σ(M_k) while analysing in editing mode (the
                          true positions stay in x); NULL with wavelet_only (wavelet analysis
                          runs σ in x and restores the odd vertices' true positions) */
    double *frames;  /**< 9 * max_level_verts: editing mode's frames; NULL with wavelet_only
                          (wavelet mode keeps one frame at a time and the levels' global
                          details in tmp) unless rpl_pyramid_work_add_frames() */
    double *block;   /**< the one allocation tmp and x point into (RPL_MEM_VECTOR_ALIGN) */
    uint32_t nlevels;
} rpl_pyramid_work;

/** The work of pyramid p (w zeroed first), from mem. RPL_OK or RPL_ERR_NOMEM (w then holds
 * nothing). */
int rpl_pyramid_work_init(rpl_pyramid_work *w, rpl_mem *mem, const rpl_pyramid *p);

/** Gives a wavelet_only pyramid's work a frame array of 9 * max_odd doubles (no-op when it
 * has one), which rpl_pyramid_analyze_banded() then uses to compute each frame once instead
 * of twice: the encoder's speed for 72 bytes per odd vertex. RPL_OK or RPL_ERR_NOMEM (w
 * unchanged). */
int rpl_pyramid_work_add_frames(rpl_pyramid_work *w, const rpl_pyramid *p);
void rpl_pyramid_work_free(rpl_pyramid_work *w);

/** σ(M_k): from coarse (level-k positions) to fine (level-(k-1) positions), 1 <= k <= n, in
 * the pyramid's layout (p->stride doubles per vertex; with stride 4 the fourth of each coarse
 * vertex must be 0). tmp: p->stride * levels[k-1].nverts doubles (scratch: the even parts of
 * the rows with even_first, the Jacobi copy in editing mode). coarse, fine and tmp must not
 * overlap. */
void rpl_pyramid_subdivide(const rpl_pyramid *p, uint32_t k, rpl_pyramid_mode mode,
                           const double *coarse, double *fine, double *tmp);

/** Synthesis: coefficients (rpl_pyramid_ncoef(p, mode) 3-vectors) to the positions of level 0
 * (3 * levels[0].nverts doubles, input vertex order) in out (may be NULL); w->x[0] holds them
 * too, in the pyramid's layout. No allocation. */
void rpl_pyramid_synthesize(const rpl_pyramid *p, rpl_pyramid_work *w, rpl_pyramid_mode mode,
                            const double *coef, double *out);

/** The uniform quantiser of wavelet-mode coefficients (the codec's). The coarsest level's
 * positions (global coordinates) use coarse_step on each axis; the details of level k
 * (0 <= k < n) use step[k] for the normal component and tangent_ratio * step[k] for the two
 * tangential ones. A quantised value q stands for q * step, computed as (double)q * step on
 * both sides. Every step must be positive and finite. */
typedef struct rpl_quantizer {
    double coarse_step;
    const double *step;   /**< nlevels - 1 entries */
    double tangent_ratio;
} rpl_quantizer;

/** The step scales of level k's details the quantiser applies (entry i's steps are
 * rpl_shape_steps() of the level's and scale[i]), or NULL when its steps are the level's. */
static inline const double *rpl_pyramid_step_scale(const rpl_pyramid *p, uint32_t k)
{
    return p->scale ? p->scale[k] : NULL;
}

/** Largest magnitude of a quantised value (the encoder clamps to it; the decoder's inputs
 * never exceed it). */
#define RPL_QUANT_MAX ((int32_t)1 << 30)

/** Checks q against p: RPL_OK or RPL_ERR_INVALID_ARG. */
int rpl_quantizer_check(const rpl_pyramid *p, const rpl_quantizer *q);

/** Synthesis of quantised wavelet-mode coefficients (layout as rpl_pyramid_synthesize, one
 * int32 triple per entry): the decoder's reconstruction, into out (3 * levels[0].nverts
 * doubles, may be NULL) and w->x[0] (the pyramid's layout). Bit-identical to the
 * reconstruction rpl_pyramid_analyze_quantized() computes while encoding (the closed loop),
 * on every build. No allocation. */
void rpl_pyramid_synthesize_quantized(const rpl_pyramid *p, rpl_pyramid_work *w,
                                      const rpl_quantizer *q, const int32_t *qc, double *out);

/** rpl_pyramid_synthesize_quantized() down to level `level` only (0 <= level < nlevels): the
 * positions of level `level`'s vertices end in w->x[level] (level-local order), the finer
 * levels are not computed. Level of detail: in wavelet mode a vertex of level k keeps its
 * level-k position at every finer level (it is even there: σ starts it at its own cluster's
 * position, the sweeps move only odd vertices and only odd vertices get details), so these
 * are bit for bit the full synthesis' positions of the same vertices, at a cost that falls
 * with the level. No allocation. */
void rpl_pyramid_synthesize_level(const rpl_pyramid *p, rpl_pyramid_work *w,
                                  const rpl_quantizer *q, const int32_t *qc, uint32_t level);

/** The rest of rpl_pyramid_synthesize_level(): w->x[from] holds level from's positions (as
 * that function leaves them down to from, or a copy of them put back: nothing else of w is
 * read), the levels from - 1 down to `level` are computed from them and qc's details of
 * those levels (level <= from < nlevels). The same bits as the whole synthesis, so that it
 * can be split across calls with other work on w between them. No allocation. */
void rpl_pyramid_synthesize_from(const rpl_pyramid *p, rpl_pyramid_work *w,
                                 const rpl_quantizer *q, const int32_t *qc, uint32_t from,
                                 uint32_t level);

/** rpl_pyramid_synthesize_quantized() with the positions rounded to float (3 per vertex,
 * input order) into out, the decoder's output. Returns levels[0].nverts when every float is
 * finite, else the first vertex (input numbering) with a non-finite one. No allocation. */
uint32_t rpl_pyramid_synthesize_quantized_float(const rpl_pyramid *p, rpl_pyramid_work *w,
                                                const rpl_quantizer *q, const int32_t *qc,
                                                float *out);

/** Level `level`'s positions in w->x[level] (after rpl_pyramid_synthesize_level() down to
 * it) rounded to float (3 per vertex, level-local order) into out. Returns the level's
 * vertex count when every float is finite, else the first (level-local) vertex with a
 * non-finite one. No allocation. */
uint32_t rpl_pyramid_level_float(const rpl_pyramid *p, const rpl_pyramid_work *w,
                                 uint32_t level, float *out);

#endif
