/* Internal: hierarchy transitions (docs/bitstream.md, "Transitions"), the coded difference
 * between the hierarchy of one block and the next when the hierarchy follows the geometry
 * (paper §3.2, §3.4; ALGORITHMS.md §4 "Swap encoding"). Shared by the encoder and the
 * decoder: one walker codes and decodes, so the two sides cannot disagree on a symbol.
 *
 * A transition turns hierarchy `from` into hierarchy `to` of the same mesh with the same
 * number of levels and the same vertex count on every level (swaps, representative changes
 * and teleports keep the level sizes). It is coded level by level, fine to coarse; when level
 * k is coded, the new level k (its vertices and triangles) is known from the levels below:
 *   1. `unchanged` (1 bin): level k's clustering is exactly what `from` predicts (below).
 *   2. The representatives of the new level k+1: the old ones still on level k are the
 *      candidates C (in vertex order; old ones no longer on level k are removed without a
 *      symbol); m, the number of further removals (uint), then their positions in C as gaps
 *      (uint each); then the a = |level k+1| - (|C| - m) added representatives, as gaps among
 *      the level-k vertices that are not kept representatives. A teleport is one removal and
 *      one addition; so is a change of representative.
 *   3. Every other level-k vertex x, in vertex order: its predicted cluster pred(x) is its old
 *      cluster's representative if that is still one; when there is a prediction, one bin
 *      "changed" (context: level, and whether x borders another predicted cluster); when it
 *      changed or there is none, the new cluster as an index among the candidates, the
 *      distinct clusters of x's neighbours (decided ones for earlier neighbours, predicted for
 *      later ones, in increasing order, without pred(x)), one bin per candidate; or an escape
 *      and the cluster's rank among all representatives in bypass bits.
 * uint: Elias-gamma of v + 1 with adaptive prefix bins, bypass suffix (at most 32 + 31 bins).
 *
 * The decoder checks every index against the sizes it knows and builds each level with
 * rpl_hierarchy_push_level() (whose checks apply), so a hostile transition gives
 * RPL_ERR_FORMAT or a structurally valid hierarchy with from's level sizes. Its topology
 * (each level a 2-manifold with the input's topology) is the caller's to check before use:
 * the codec's decoder does it in the first pyramid it builds on it
 * (rpl_pyramid_build_checked(), which costs no topology build of its own), anyone else with
 * rpl_hierarchy_validate(). Work and memory O(vertices + triangles) per level, whatever the
 * input.
 */
#ifndef RPL_COMMON_TRANSITION_H
#define RPL_COMMON_TRANSITION_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/common.h>

#include "common/hierarchy.h"
#include "common/rcio.h"

/** The walker's contexts, at most (transition.c checks it): for the decoder's memory model
 * (src/decode/memory.c). */
#define RPL_TRANSITION_CTX_BYTES 1024u

/** The symbol side of the walker: the range encoder or the range decoder (common/rcio.h). */
typedef rpl_rc_io rpl_tr_coder;

/** Codes (to != NULL) or decodes (to == NULL) the transition from `from`, building the new
 * hierarchy into *out (zeroed first, its arrays and the scratch from mem; the caller frees
 * it with rpl_hierarchy_free()). When
 * encoding, *out equals *to (checked: RPL_ERR_INVALID_ARG otherwise) and `to` must have from's
 * level count and sizes (RPL_ERR_INVALID_ARG). RPL_OK; RPL_ERR_FORMAT (decoding: an index
 * out of range, an invalid clustering (the result's topology is not checked, see above);
 * diag names the level and vertex);
 * RPL_ERR_NOMEM. On failure *out holds nothing. The caller checks the coder's own errors
 * (a truncated range-coder stream) afterwards. Thread-safe on distinct arguments. */
int rpl_transition_code(const rpl_hierarchy *from, const rpl_hierarchy *to,
                        const rpl_tr_coder *io, rpl_hierarchy *out, rpl_mem *mem,
                        rpl_diag *diag);

/** Decodes a transition payload (a range-coder stream of exactly size bytes) from `from`
 * into *out. As rpl_transition_code(), plus RPL_ERR_TRUNCATED / RPL_ERR_FORMAT for a stream
 * that is short, long or not a range-coder stream (diag names the byte). */
int rpl_transition_decode(const rpl_hierarchy *from, const uint8_t *buf, size_t size,
                          rpl_hierarchy *out, rpl_mem *mem, rpl_diag *diag);

#endif
