/* Internal: the multilevel mesh hierarchy (Kircher & Garland 2005; paper §3.1), the read
 * side shared by encoder and decoder. The encoder builds it (src/encode/decimate.h); the
 * decoder rebuilds it from the compact form below, never by decimation.
 *
 * Levels M_0 (the input) ... M_n (coarsest); level k has levels[k].nverts vertices, numbered
 * 0 .. nverts-1 ("level-local" indices). Subset placement: every vertex of every level IS an
 * original vertex, vid[u] its M_0 index, so a level's geometry at any frame is a subset of that
 * frame's positions.
 *
 * Invariants of a valid hierarchy (rpl_hierarchy_validate() checks them all):
 * - levels[0].nverts is the input's vertex count and levels[0].vid is the identity.
 * - Within a level, vid is strictly increasing: level-local order is original-index order, so
 *   "sweep by vertex index" means the same thing on every level and on both sides.
 * - For k < n, parent[v] (the paper's r) is the level-(k+1) cluster of level-k vertex v; every
 *   cluster has at least one member. For k >= 1, rep[u] (the paper's r*) is the level-(k-1)
 *   vertex that is "really" u: parent_{k-1}[rep_k[u]] == u and vid_{k-1}[rep_k[u]] == vid_k[u].
 *   A level-(k-1) vertex x is *even* when rep_k[parent_{k-1}[x]] == x (it survives into M_k),
 *   else *odd* (it was contracted away at this step and gets a detail in wavelet mode).
 * - The level's triangles are the level-(k-1) triangles whose three vertices fall in three
 *   distinct clusters, mapped through parent, keeping their winding and their order.
 *   levels[0].tris are the input triangles (degenerate ones by index dropped).
 * - Level sizes strictly decrease: levels[k].nverts < levels[k-1].nverts (a step that would
 *   remove nothing is not a level).
 * - Every level is a 2-manifold (where the input is) with the input's Euler characteristic,
 *   number of boundary loops and number of components; vertices the input has as
 *   non-manifold, unreferenced vertices and locked boundary corners are never odd: they
 *   survive to the coarsest level. Precisely (what rpl_hierarchy_validate() checks): each
 *   level's non-manifold vertices are exactly the input's (by original index), so are its
 *   unreferenced vertices, and its rpl_topology report has level 0's Euler characteristic,
 *   boundary-loop count and component count.
 *
 * Ownership: a hierarchy owns all its arrays; rpl_hierarchy_free() releases them. A built
 * hierarchy is immutable and may be shared read-only between threads.
 */
#ifndef RPL_COMMON_HIERARCHY_H
#define RPL_COMMON_HIERARCHY_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/mem.h"
#include "common/topology.h"

typedef struct rpl_level {
    uint32_t nverts;
    uint32_t ntris;
    uint32_t *vid;    /**< nverts: M_0 index of each vertex, strictly increasing */
    uint32_t *tris;   /**< 3*ntris level-local indices */
    uint32_t *parent; /**< nverts: cluster in level k+1; NULL on the coarsest level */
    uint32_t *rep;    /**< nverts: the level-(k-1) vertex that is this one; NULL on level 0 */
} rpl_level;

typedef struct rpl_hierarchy {
    uint32_t nlevels; /**< n + 1: levels[0] = M_0 ... levels[nlevels-1] = M_n */
    rpl_level *levels;
    rpl_mem *mem;     /**< the arrays' allocation context (common/mem.h; NULL: the C heap),
                           set by whatever starts the hierarchy and kept when it moves */
} rpl_hierarchy;

/** Nonzero when level-(k-1) vertex x is even (survives into level k). 1 <= k < nlevels. */
static inline int rpl_hierarchy_is_even(const rpl_hierarchy *h, uint32_t k, uint32_t x)
{
    return h->levels[k].rep[h->levels[k - 1].parent[x]] == x;
}

/** Frees every array of h and zeroes it; NULL is ignored. */
void rpl_hierarchy_free(rpl_hierarchy *h);

/** Starts h (zeroed first; its arrays from mem, NULL: the C heap, as every level pushed
 * later) with level 0 only: vid the identity, the input triangles with the
 * degenerate-by-index ones dropped, no parent yet. RPL_OK, RPL_ERR_INVALID_ARG (h NULL, tris0
 * NULL with ntris0 > 0), RPL_ERR_RANGE (an index >= nverts0), RPL_ERR_NOMEM (h then holds
 * nothing). The building block of rpl_hierarchy_from_parents() and of the encoder, so both
 * derive levels with the same code. */
int rpl_hierarchy_init(rpl_hierarchy *h, rpl_mem *mem, const uint32_t *tris0, uint32_t ntris0,
                       uint32_t nverts0);

/** Appends one level to h from the parent labels and representative flags of its current
 * coarsest level c = h->nlevels-1 (both levels[c].nverts entries, copied): the rules of
 * rpl_hierarchy_from_parents() for one step. Sets levels[c].parent (renumbered) and the new
 * level's vid, rep and tris. On failure h is unchanged. RPL_OK, RPL_ERR_INVALID_ARG,
 * RPL_ERR_FORMAT (diag names the level and vertex), RPL_ERR_NOMEM. */
int rpl_hierarchy_push_level(rpl_hierarchy *h, const uint32_t *parent, const uint8_t *is_rep,
                             rpl_diag *diag);

/** Builds the whole hierarchy from level 0 and, for each step k = 1..nlevels-1, the parent
 * array of level k-1 and the "is representative" flags of level k-1 (the compact form):
 * derives vid (clusters ordered by their representative's original index), rep and the
 * level triangles (its arrays from mem). Takes ownership of nothing: the inputs are copied.
 * @param tris0, ntris0, nverts0  the input connectivity (degenerate-by-index triangles are
 *                                dropped from levels[0].tris)
 * @param parents  parents[k-1] has levels[k-1].nverts entries, k = 1..nlevels-1; the values
 *                 are cluster labels < levels[k-1].nverts in any order (they are renumbered
 *                 by representative); the number of distinct labels is levels[k].nverts
 * @param is_rep   is_rep[k-1][x] nonzero for the one representative of each cluster
 * @return RPL_OK; RPL_ERR_FORMAT with diag naming the level and vertex when the arrays do not
 *         describe a valid clustering (a value out of range, a cluster with no or two
 *         representatives); RPL_ERR_NOMEM. Topological validity is not checked here (see
 *         rpl_hierarchy_validate()). */
int rpl_hierarchy_from_parents(rpl_hierarchy *h, rpl_mem *mem, const uint32_t *tris0, uint32_t ntris0,
                               uint32_t nverts0, uint32_t nlevels, const uint32_t *const *parents,
                               const uint8_t *const *is_rep, rpl_diag *diag);

/** Checks every invariant above, including that each level is a 2-manifold with the Euler
 * characteristic and boundary-loop count of level 0 (via rpl_topology): the structure
 * (rpl_hierarchy_check_structure()), then each level's topology (rpl_hierarchy_check_level()).
 * RPL_OK, RPL_ERR_NOMEM, or RPL_ERR_FORMAT with diag naming the level and what failed, and
 * the vertex (also in diag->vertex) where one is at fault. Time and memory O(V + T) per
 * level: one topology build each (rpl_pyramid_build_checked() does the same checks on the
 * topologies it builds anyway, at no extra cost). */
int rpl_hierarchy_validate(const rpl_hierarchy *h, rpl_diag *diag);

/** The structural invariants only (level sizes, vid, parent, rep, each level's triangles
 * being the derived ones): every hierarchy built by rpl_hierarchy_push_level() has them.
 * O(V + T) per level, no allocation. RPL_OK or RPL_ERR_FORMAT (diag as above). */
int rpl_hierarchy_check_structure(const rpl_hierarchy *h, rpl_diag *diag);

/** What the levels of a valid hierarchy are checked against: level 0's topology report and
 * which input vertices are special (non-manifold or unreferenced). */
typedef struct rpl_hierarchy_ref {
    rpl_mem *mem;
    rpl_mesh_report report;
    uint8_t *special; /**< levels[0].nverts: the RPL_VF_NONMANIFOLD | RPL_VF_UNREFERENCED
                           flags of each input vertex */
} rpl_hierarchy_ref;

/** Fills r (zeroed first; its array from mem) from t0, the topology of h's level 0. RPL_OK or
 * RPL_ERR_NOMEM (r then holds nothing). */
int rpl_hierarchy_ref_init(rpl_hierarchy_ref *r, rpl_mem *mem, const rpl_hierarchy *h,
                           const rpl_topology *t0);
void rpl_hierarchy_ref_free(rpl_hierarchy_ref *r);

/** The topological invariants of level k of a structurally valid hierarchy h, whose
 * topology (rpl_topology_build() of the level's triangles) is t: for k >= 1 each vertex is
 * non-manifold / unreferenced exactly where its input vertex is, and the level has level
 * 0's Euler characteristic, boundary loops and components; for k < nlevels - 1 no
 * non-manifold or unreferenced vertex of level k is odd (at step k + 1). Checking every
 * level in turn checks all of them (the special vertices' counts follow). O(nverts of the
 * level), no allocation. RPL_OK or RPL_ERR_FORMAT (diag as above). */
int rpl_hierarchy_check_level(const rpl_hierarchy *h, uint32_t k, const rpl_topology *t,
                              const rpl_hierarchy_ref *r, rpl_diag *diag);

/** Compact serialised form: the hierarchy's canonical description, which tests and
 * benchmarks compare and size (the stream does not carry it: the HIER payload,
 * common/payload_hier.h, codes the same canonical parents in its own forms). u32 nlevels, then for each step k = 1..nlevels-1: u32 nverts of level k, then for each
 * level-(k-1) vertex its parent as u32 with bit 31 set when it is the representative. Little
 * endian. Size 4 + sum over steps of (4 + 4 * levels[k-1].nverts) bytes. The parents are the
 * hierarchy's own (canonical) level-local indices, so a hierarchy has exactly one compact
 * form. *out is malloc'd (caller frees). RPL_OK, RPL_ERR_INVALID_ARG (NULL arguments, no
 * level), RPL_ERR_LIMIT (a level k >= 1 with 2^31 or more vertices), RPL_ERR_NOMEM. */
int rpl_hierarchy_serialize(const rpl_hierarchy *h, uint8_t **out, size_t *size);

/** Rebuilds a hierarchy (zeroed first; its arrays from mem) from rpl_hierarchy_serialize() output and the input
 * connectivity. Safe on hostile input: every count is checked against size before
 * allocation. Accepts exactly the canonical form: nlevels >= 1; level sizes strictly
 * decreasing (and >= 1); every parent < the declared size of the next level; one
 * representative per cluster; clusters numbered in the order of their representatives (the
 * i-th representative in vertex order has parent i); no trailing bytes. The result's
 * topology is not checked (rpl_hierarchy_validate() does that). RPL_OK, RPL_ERR_TRUNCATED
 * (the buffer ends early; diag names the byte), RPL_ERR_FORMAT (diag names the byte, level
 * and vertex), RPL_ERR_INVALID_ARG, RPL_ERR_RANGE (a triangle index >= nverts0),
 * RPL_ERR_NOMEM. On failure h holds nothing. */
int rpl_hierarchy_deserialize(rpl_hierarchy *h, rpl_mem *mem, const uint8_t *buf, size_t size,
                              const uint32_t *tris0, uint32_t ntris0, uint32_t nverts0,
                              rpl_diag *diag);

/** *dst (zeroed first; its arrays from mem) becomes a copy of src, array for array
 * (rpl_hierarchy_equal() holds). RPL_OK, RPL_ERR_INVALID_ARG (NULL), RPL_ERR_NOMEM (dst then
 * holds nothing). */
int rpl_hierarchy_copy(rpl_hierarchy *dst, rpl_mem *mem, const rpl_hierarchy *src);

/** Two hierarchies are identical (every array of every level). */
int rpl_hierarchy_equal(const rpl_hierarchy *a, const rpl_hierarchy *b);

#endif
