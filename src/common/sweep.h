/* Internal: the two per-level plans σ(M_k) runs on the odd vertices of a level (pyramid.h):
 *
 * - the start: where the odd vertices begin before the Gauss-Seidel sweeps (rpl_sweep_start);
 * - the sweep schedule: one Gauss-Seidel sweep of the interp rows over the odd vertices, in
 *   increasing index, reorganised so that independent rows are summed side by side.
 *
 * Why the schedule. A row sum s = (((0 + w_1 x_1) + w_2 x_2) + ...) is one chain of dependent
 * additions per coordinate, so a vertex at a time the sweep runs at the adder's latency (about
 * 4 cycles per row entry) however wide the machine is. Two odd vertices u < v are in conflict
 * when one's row contains the other (then the sweep's order between them matters: v reads u's
 * new value, or u reads v's old one). Each vertex gets the smallest wave above the waves of
 * every earlier vertex it conflicts with; a wave is then a set of mutually independent
 * vertices, every conflicting pair keeps its order, and so sweeping wave after wave, summing
 * the rows of a wave RPL_SWEEP_LANES at a time (one group), gives exactly the sequential
 * sweep's values: the same products added in the same order for each vertex. A group's rows
 * are padded to its longest row with weight 0 entries (their neighbour is a real vertex of the
 * lane's row, so 0 * x is +-0 for finite x, and adding +-0 to a partial sum leaves it
 * unchanged: a sum that starts at +0 is never -0). Within a wave the vertices are sorted by
 * row length (then index), which keeps the padding small, and a wave's last group fills its
 * free lanes with vertices of the next wave that conflict with none of its members and have
 * no longer rows (each still runs after every earlier vertex it conflicts with and before
 * every later one, so the values stay the sequential sweep's): on dance's finest level 98 %
 * of the lanes are used instead of 89 %, 7 % fewer entry rows to sum.
 *
 * Determinism: building uses integers only; the weights are the interp rows' bits, copied.
 * The start rows are computed once per level from the interp rows in a fixed order. */
#ifndef RPL_COMMON_SWEEP_H
#define RPL_COMMON_SWEEP_H

#include <stdint.h>

#include "common/hierarchy.h"
#include "common/relax.h"
#include "common/topology.h"

/** Rows summed together in one group of a sweep. */
#define RPL_SWEEP_LANES 4

/** Lane vertex of an unused lane (its sums are computed and dropped). */
#define RPL_SWEEP_NONE UINT32_MAX

/** Where the odd vertices of a level start before the sweeps (a stream parameter: the decoded
 * bits depend on it). Every mode first puts every vertex at its cluster's position (evens are
 * then exactly in place), then moves odd vertices by their start row, if they have one. */
typedef enum rpl_sweep_start {
    RPL_START_CLUSTER = 0,  /**< the cluster's position (the format-v0 behaviour) */
    RPL_START_EVEN_ROW = 1, /**< the interp row restricted to the even vertices, renormalised
                                 by the sum of those weights when it exceeds
                                 RPL_START_MIN_WEIGHT; else the mean of the even 1-ring
                                 neighbours; else the cluster's position */
    RPL_START_EVEN_MEAN = 2, /**< the mean of the even 1-ring neighbours, else the cluster */
    RPL_START_PROPAGATE = 3, /**< breadth-first from the evens: odd vertices in order of their
                                  1-ring distance to the evens (then index), each the interp
                                  row restricted to the vertices already placed (evens and
                                  nearer odds), renormalised as EVEN_ROW, else the mean of its
                                  placed 1-ring neighbours; unreachable ones keep the cluster */
    RPL_START_COUNT = 4,
} rpl_sweep_start;

/** A start row is used only when the weights it keeps sum to more than this (GSS99 rows have
 * negative 2-ring weights: a row left with mostly those would extrapolate). Fixed, because it
 * picks a branch (ALGORITHMS.md §8). */
#define RPL_START_MIN_WEIGHT 0.25

/** One level's Gauss-Seidel schedule. Group g covers entry rows gstart[g] .. gstart[g+1];
 * entry row r holds RPL_SWEEP_LANES entries nbr / w [r * LANES + lane] (nbr is the
 * neighbour's offset in the position array, stride * its index); vert[g * LANES + lane] is
 * the lane's vertex or RPL_SWEEP_NONE. */
typedef struct rpl_sweep_plan {
    rpl_mem *mem;     /**< the arrays' allocation context (common/mem.h) */
    uint32_t ngroups;
    uint32_t nwaves;
    uint32_t stride;  /**< doubles per vertex of the position arrays it runs on: 3 as built,
                           4 after rpl_sweep_plan_set_stride(s, 4) (the padded layout) */
    uint32_t *gstart; /**< ngroups + 1 */
    uint32_t *vert;   /**< ngroups * LANES */
    uint32_t *nbr;    /**< gstart[ngroups] * LANES */
    double *w;
    /* With fixed vertices (rpl_sweep_plan_build's fixed): the fixed part of each scheduled
     * row, bvert[i]'s entries bnbr / bw [bstart[i] .. bstart[i+1]) (offsets, as nbr). */
    uint32_t nbase;
    uint32_t *bvert, *bstart, *bnbr;
    double *bw;
    /* With stride 4 (rpl_sweep_plan_set_stride): each group's lane vertices as offsets
     * (4 * index), an unused lane's being lane 0's: what the vector kernels read (no branch
     * per lane). NULL with stride 3. */
    uint32_t *voff; /**< ngroups * LANES */
} rpl_sweep_plan;

/** One level's start rows, applied in order: vert[i] <- sum_j w[j] x[nbr[j]] over
 * j in start[i] .. start[i+1] (rows may read vertices moved earlier in the list). */
typedef struct rpl_start_plan {
    rpl_mem *mem;    /**< the arrays' allocation context */
    uint32_t n;
    uint32_t stride; /**< doubles per vertex of the position arrays it runs on (3 as built; the
                          caller may set 4: nbr and vert are vertex indices) */
    uint32_t *vert;  /**< n */
    uint32_t *start; /**< n + 1 */
    uint32_t *nbr;
    double *w;
    /* The vertices whose cluster position is read (σ's first step need copy no other: a
     * vertex moved by its start row before any row reads it never shows its cluster
     * position), increasing; NULL: every vertex of the level (ncluster of them). */
    uint32_t ncluster;
    uint32_t *cluster;
} rpl_start_plan;

/** Builds the sweep schedule of the odd vertices odd[0 .. nodd) (increasing) for rows (one
 * row per level vertex, nverts of them). fixed NULL: each row sum adds all its entries in
 * row order (format v0). fixed non-NULL (nverts flags, set on vertices the sweeps never move:
 * the evens): a row sum starts from its fixed part, sum_{fixed j} w_j x_j in row order,
 * computed once per σ by rpl_sweep_base, and adds its other entries in row order (other bits
 * than fixed NULL; a sweep then reads only the moving entries, about 3/4 of them at 75 %
 * decimation). s is zeroed first. Any rows are accepted: a vertex whose row is empty is left
 * out (it never moves), wherever it is in odd. RPL_OK or RPL_ERR_NOMEM (also when 3 * nverts
 * or the plan's entry count does not fit 32 bits; then s holds nothing). Linear time plus a
 * sort of the scheduled vertices. Thread-safe. */
int rpl_sweep_plan_build(rpl_sweep_plan *s, rpl_mem *mem, const rpl_relax_rows *rows,
                         uint32_t nverts, const uint32_t *odd, uint32_t nodd,
                         const uint8_t *fixed);

/** rpl_sweep_plan_build() addressed for position arrays of stride (3 or 4) doubles per
 * vertex as it is built: the same plan, arrays and allocations as rpl_sweep_plan_build()
 * followed by rpl_sweep_plan_set_stride(s, stride), without the second pass over the
 * entries. RPL_ERR_INVALID_ARG for another stride (s then holds nothing), else as
 * rpl_sweep_plan_build(). Thread-safe. */
int rpl_sweep_plan_build_at(rpl_sweep_plan *s, rpl_mem *mem, const rpl_relax_rows *rows,
                            uint32_t nverts, const uint32_t *odd, uint32_t nodd,
                            const uint8_t *fixed, uint32_t stride);

void rpl_sweep_plan_free(rpl_sweep_plan *s);

/** Re-addresses a built plan for position arrays of stride (3 or 4) doubles per vertex: the
 * same schedule, the same bits; stride 4 also makes voff. RPL_OK, RPL_ERR_INVALID_ARG
 * (another stride) or RPL_ERR_NOMEM (no memory for voff, or an offset would not fit 32 bits;
 * s is then unchanged). */
int rpl_sweep_plan_set_stride(rpl_sweep_plan *s, uint32_t stride);

/** The fixed parts of the rows of a plan built with fixed vertices, for positions x, into
 * base[stride v ..] of each scheduled vertex v (base: stride doubles per level vertex; other
 * entries untouched). Call once per σ, after the start, before the sweeps. The C reference
 * (common/kernels.h has the vector versions, the same bits). */
void rpl_sweep_base(const rpl_sweep_plan *s, const double *x, double *base);

/** One sweep: x_v <- (1 - step) x_v + step R(v)(x) for every scheduled vertex, exactly as the
 * sequential sweep in increasing index would (for finite x), each row sum starting from
 * base[stride v ..] (a plan with fixed vertices; base from rpl_sweep_base) or from 0 (base
 * NULL). x and base have s->stride doubles per vertex; with stride 4 the fourth double of
 * each vertex is summed like the others (0 stays 0). No allocation. The C reference. */
void rpl_sweep_run(const rpl_sweep_plan *s, double step, double *x, const double *base);

/** Builds the start rows of level k-1 of h (1 <= k < h->nlevels) in mode, from rows (the level's
 * interp rows) and t (its topology); odd[0 .. nodd) are its odd vertices. RPL_START_CLUSTER
 * gives an empty plan. Also the list of the vertices whose cluster position is read
 * (s->cluster: those without a start row, and those a start row reads before their own;
 * NULL when that is every vertex), which is all σ's first step copies. RPL_OK, RPL_ERR_INVALID_ARG (unknown mode) or RPL_ERR_NOMEM (then s
 * holds nothing). Thread-safe. */
int rpl_start_plan_build(rpl_start_plan *s, rpl_mem *mem, rpl_sweep_start mode,
                         const rpl_hierarchy *h, uint32_t k, const rpl_topology *t,
                         const rpl_relax_rows *rows, const uint32_t *odd, uint32_t nodd);

void rpl_start_plan_free(rpl_start_plan *s);

/** Applies the start rows to x (s->stride doubles per vertex; after the cluster
 * initialisation of s->cluster's vertices, or of every vertex). No allocation. The C
 * reference. */
void rpl_start_run(const rpl_start_plan *s, double *x);

#endif
