/* Internal (encoder only): adapting a multilevel hierarchy to the changing geometry of an
 * animation (Kircher & Garland 2005, 2006 §3.2, §3.5; ALGORITHMS.md §4). An adapter holds a
 * working copy of a hierarchy and improves it frame by frame; the lead (blockification)
 * compares its error with the current block's hierarchy and takes it when it wins.
 *
 * Operations, each keeping every level's vertex count:
 * - swap: a non-representative level-k vertex u moves from its level-(k+1) cluster A to an
 *   adjacent cluster B (u on the A|B border);
 * - representative change: a level-(k+1) cluster's representative becomes another of its
 *   members (the level-(k+1) vertex set changes, and with it, by subset placement, the
 *   coarser levels' vertex sets wherever that cluster is itself a representative);
 * - teleportation: two adjacent clusters merge and one cluster elsewhere splits in two.
 *
 * Error measured (the "total quadric error" of a hierarchy on a frame): the sum over levels
 * k >= 1 and their clusters C of E(C) at C's representative position, with E as in
 * decimate.h (planar + w_vertex * abar * vertex + w_boundary * boundary quadrics of the M_0
 * vertices below C, all from the frame's positions, abar the frame's mean triangle area).
 * A swap's gain counts every level whose quadrics it changes (the cluster sums of all
 * coarser levels where A and B have different ancestors); a representative change's gain
 * counts every level whose position it moves.
 *
 * Validity: every hierarchy rpl_adapter_get() returns satisfies all invariants of
 * common/hierarchy.h. Locked vertices (decimate's locks from the reference frame:
 * non-manifold, unreferenced, boundary corners) stay representatives, the closed stars of
 * non-manifold vertices never change, and local rules (adapt.c) keep each coarse level a
 * 2-manifold with the input's topology; a level whose rebuilt topology still differs from
 * the input's is reverted to its state before the frame (counted in stats.reverted).
 *
 * Determinism: ties break by indices, loops run in index or list order, arithmetic is
 * double without FMA: the same inputs give the same hierarchies on every build.
 * Thread safety: an adapter is used by one thread at a time; distinct adapters are
 * independent.
 */
#ifndef RPL_ENCODE_ADAPT_H
#define RPL_ENCODE_ADAPT_H

#include <stdint.h>

#include "common/hierarchy.h"
#include "encode/decimate.h"

typedef struct rpl_adapt_params {
    int teleport;          /**< vertex teleportation on (default 1) */
    double min_gain;       /**< an operation is applied only when it lowers the total error by
                                more than min_gain times the error of the level it edits
                                (default 1e-7: the paper's "nearly zero", yet above rounding) */
    uint32_t max_passes;   /**< per level and frame, at most max_passes * (level size)
                                operations are applied (default 2): bounds the time on a
                                frame that changes everything */
    uint32_t max_sweeps;   /**< per level and frame, at most this many rescans of every
                                candidate (default 4); a level stops earlier when a scan
                                applies nothing */
    uint32_t max_teleports;/**< per level and frame, at most this many teleports (default 8) */
    int split_pinched;     /**< teleport splits only clusters with a pinch vertex (the paper's
                                rule) instead of any cluster, largest error first (default 0,
                                docs/adapt.md compares them) */
    int neighbour_pinch;   /**< refuse swaps that create a pinch vertex next to the moving
                                vertex (default 1, ALGORITHMS.md §4). Off, the swaps keep
                                the topology all the same (cluster connectivity is guarded
                                at the moving vertex) and lower the error further, at 3-8
                                times as many swaps (docs/adapt.md) */
    uint32_t first_level;  /**< adapt only the steps k >= first_level (level k -> k+1
                                clusters; default 0: all). Level 0 -> 1 holds most of the
                                changes and so most of a transition's bytes; larger values
                                leave the finer clusterings as built (docs/adapt.md,
                                "Adaptive hierarchy in the codec") */
} rpl_adapt_params;

/** Fills p with the defaults. */
void rpl_adapt_default_params(rpl_adapt_params *p);

/** Counters, added to by rpl_adapter_improve(). */
typedef struct rpl_adapt_stats {
    uint64_t swaps;        /**< applied swaps */
    uint64_t rep_changes;  /**< applied representative changes */
    uint64_t teleports;    /**< applied teleports (merge + split pairs) */
    uint64_t rejected;     /**< candidate evaluations refused by the validity rules */
    uint64_t rejected_boundary, rejected_coarser, rejected_pinch, rejected_link,
        rejected_valence, rejected_geometry; /**< refusals by rule (adapt_valid.c): a
                                boundary vertex off the A|B transition; level k+2's
                                triangles would change; a pinch (or too few runs); the link
                                condition; valence; triangle geometry (swaps and
                                representative changes). Swap checks made while teleports
                                grow a new cluster count here too. */
    uint64_t reverted;     /**< level passes undone by the safety net (a bug if nonzero) */
    double error_before;   /**< sum of the total error before each improve call */
    double error_after;    /**< sum of the total error after each improve call */
} rpl_adapt_stats;

typedef struct rpl_adapter rpl_adapter;

/** Creates an adapter with a copy of h (which must pass rpl_hierarchy_validate()) on the
 * connectivity tris (3*ntris indices < nverts, the one h was built from).
 * @param ref_xyz  the reference frame h was built on (3*nverts floats): the boundary
 *                 corners are locked from it, as rpl_decimate() does
 * @param dp       the decimation parameters h was built with (quadric weights, locks,
 *                 triangle quality rules)
 * @param ap       NULL for the defaults
 * @return RPL_OK with *out owned by the caller (rpl_adapter_free()); RPL_ERR_INVALID_ARG
 *         (NULL arguments, parameters out of range, h not for this mesh), RPL_ERR_FORMAT
 *         (h invalid; diag says why), RPL_ERR_NONFINITE (ref_xyz), RPL_ERR_NOMEM. On
 *         failure *out is NULL. */
int rpl_adapter_create(rpl_adapter **out, const rpl_hierarchy *h, const uint32_t *tris,
                       uint32_t ntris, uint32_t nverts, const float *ref_xyz,
                       const rpl_decimate_params *dp, const rpl_adapt_params *ap,
                       rpl_diag *diag);

/** Improves the working hierarchy on the frame xyz (3*nverts floats): per level, fine to
 * coarse, swaps and representative changes, largest gain first, then teleports if on.
 * Adds to *st (may be NULL). RPL_OK; RPL_ERR_INVALID_ARG; RPL_ERR_NONFINITE (a coordinate;
 * the working hierarchy is then unchanged); RPL_ERR_NOMEM (the working hierarchy is then
 * still valid, possibly partly improved). */
int rpl_adapter_improve(rpl_adapter *a, const float *xyz, rpl_adapt_stats *st);

/** The working hierarchy, as a new canonical rpl_hierarchy in *out (zeroed first; the
 * caller frees it with rpl_hierarchy_free()), checked with rpl_hierarchy_validate().
 * RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_FORMAT (the check failed: a bug; diag says where),
 * RPL_ERR_NOMEM; on failure *out holds nothing. */
int rpl_adapter_get(const rpl_adapter *a, rpl_hierarchy *out, rpl_diag *diag);

/** *err = the total error (see above) of any hierarchy h of this mesh (h->levels[0].nverts
 * == nverts) on the frame xyz. The frame's quadrics are kept from the previous call (improve
 * or error) when xyz holds the same values. RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_NONFINITE,
 * RPL_ERR_NOMEM. Does not change
 * the adapter's hierarchy; uses its scratch memory, so not concurrently with other calls on
 * the same adapter. */
int rpl_adapter_error(rpl_adapter *a, const rpl_hierarchy *h, const float *xyz, double *err);

/** Frees a; NULL is ignored. */
void rpl_adapter_free(rpl_adapter *a);

#endif
