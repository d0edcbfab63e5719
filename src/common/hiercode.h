/* Internal: the range-coded HIER payload (docs/bitstream.md, "HIER payload", coded form):
 * the clustering of every level coded from what the decoder already knows, the connectivity
 * of the level below. One walker for both sides (common/rcio.h).
 *
 * For each step k = 1 .. nlevels - 1, on level k - 1 (nf vertices, its triangles known):
 *   1. nc, the size of level k (uint, 1 <= nc < nf);
 *   2. for every level-(k-1) vertex x in order, a bin: x is its cluster's representative.
 *      Context: the level (0, 1, 2, more), whether x is in no level triangle (such vertices
 *      are never contracted), and how many of x's earlier neighbours are representatives and
 *      how many are not (0, 1, 2 or more each). The bins must count nc representatives. In
 *      the canonical numbering the i-th representative in vertex order is cluster i;
 *   3. for every other vertex x in order, its cluster: a cluster always holds a neighbour of
 *      each of its members, so the candidates are the clusters of x's neighbours known so far
 *      (representatives, and the vertices before x), those with the most such neighbours
 *      first (then the smaller cluster). A bin per candidate (context: its position, the
 *      level) until a 1 picks it; when every bin is 0, the cluster in bypass bits
 *      (bit length of nc - 1), which must not be a candidate.
 * The levels are built with rpl_hierarchy_push_level() as they are decoded (its checks
 * apply). Work and memory O(vertices + triangles) per level whatever the input. */
#ifndef RPL_COMMON_HIERCODE_H
#define RPL_COMMON_HIERCODE_H

#include <ripple/common.h>

#include "common/hierarchy.h"
#include "common/payload_hier.h"
#include "common/rcio.h"

/** The walker's contexts, at most (hiercode.c checks it): for the decoder's memory model. */
#define RPL_HIERCODE_CTX_BYTES 2048u

/** Codes (io->encoding: src, a valid hierarchy in canonical numbering with nlevels levels)
 * or decodes (src NULL) the steps 1 .. nlevels - 1 onto h, which holds level 0 only
 * (rpl_hierarchy_init()); h then has the nlevels levels (when encoding, src's); the walker's
 * scratch comes from h's context (h->mem). check (may
 * be NULL) is called for each level once its size is decoded, before anything is allocated
 * for it (payload_hier.h); a negative return stops the walk with that code.
 * @return RPL_OK; RPL_ERR_FORMAT (decoding: a size, a representative count or a cluster
 *         out of range; diag names the level and vertex); RPL_ERR_TRUNCATED (the stream
 *         ran out; the caller reports the coder's error); RPL_ERR_INVALID_ARG (encoding: src
 *         is not canonical or has another level 0); RPL_ERR_NOMEM. On failure h keeps the
 *         levels built so far (the caller frees it). */
int rpl_hiercode(const rpl_rc_io *io, const rpl_hierarchy *src, uint32_t nlevels,
                 rpl_hierarchy *h, rpl_hier_level_check check, void *user, rpl_diag *diag);

#endif
