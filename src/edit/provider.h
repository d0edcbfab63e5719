/* Internal (editing): where the pyramid of each frame comes from.
 *
 * Editing processes a frame with "that frame's pyramid" (paper §3), and basis smoothing
 * (§3.3) with the pyramids of the frames around it. A pyramid is a hierarchy plus relaxation
 * weights and frame stencils computed from a reference frame's geometry, so a sequence has
 * as many pyramids as it has (hierarchy, reference frame) pairs. The edit engine asks a provider
 * for the pyramid of frame f and a basis id; equal ids mean the same pyramid, which basis
 * smoothing uses only once per window.
 *
 * rpl_edit_pyramids is the provider of this module: a sequence cut into blocks, each with its
 * hierarchy (one for a static hierarchy; the time-varying hierarchy's blocks, or a stream's,
 * in `ripple edit`), further cut every frames_per_basis frames; the basis of frame f is its block's
 * hierarchy with the geometry of the first frame of f's segment as reference. Pyramids are
 * built on demand and kept in a small least-recently-used cache.
 *
 * Ownership and threads: the blocks provider borrows the hierarchies and the frames (they
 * must outlive it) and owns its cached pyramids. A pyramid it returns stays valid until the
 * next call of get on the same provider (it may then be evicted). Use from one thread.
 */
#ifndef RPL_EDIT_PROVIDER_H
#define RPL_EDIT_PROVIDER_H

#include <stdint.h>

#include <ripple/common.h>

#include "common/pyramid.h"

/** The interface the edit engine uses. get returns RPL_OK with *p and *id set, or an error (diag
 * filled); id (may be NULL: then no basis smoothing) gives a frame's basis id without
 * building anything, for frames < the sequence's length. */
typedef struct rpl_edit_provider {
    int (*get)(void *ctx, uint32_t frame, const rpl_pyramid **p, uint64_t *id, rpl_diag *diag);
    uint64_t (*id)(void *ctx, uint32_t frame);
    void *ctx;
} rpl_edit_provider;

/** One block: from frame first on (until the next block's first), hierarchy h (borrowed). */
typedef struct rpl_edit_block {
    uint32_t first;
    const rpl_hierarchy *h;
} rpl_edit_block;

typedef struct rpl_edit_cached {
    uint64_t id;      /**< segment start frame */
    uint64_t used;    /**< LRU clock */
    int valid;
    rpl_pyramid p;
} rpl_edit_cached;

typedef struct rpl_edit_pyramids {
    uint32_t nblocks;
    rpl_edit_block *blocks;      /**< owned copy, first strictly increasing, blocks[0].first 0 */
    uint32_t frames_per_basis;   /**< >= 1; UINT32_MAX: one basis per block */
    uint32_t nverts, nframes;
    const float *frames;         /**< borrowed: nframes * 3 * nverts */
    rpl_pyramid_params params;
    uint32_t ncache;
    rpl_edit_cached *cache;
    uint64_t clock;
    uint64_t builds;             /**< pyramids built so far (reports, tests) */
} rpl_edit_pyramids;

/** Sets up b (zeroed first). blocks: nblocks entries, copied; blocks[0].first must be 0 and
 * firsts strictly increasing and < nframes; every hierarchy's level 0 has nverts vertices.
 * frames_per_basis 0 means one basis per block. cache_size >= 1 pyramids are kept (basis
 * smoothing over a window of w frames on each side wants 2w + 2). params NULL: defaults
 * (never wavelet_only: editing needs the full pyramid). RPL_OK, RPL_ERR_INVALID_ARG,
 * RPL_ERR_NOMEM. */
int rpl_edit_pyramids_init(rpl_edit_pyramids *b, const rpl_edit_block *blocks, uint32_t nblocks,
                         uint32_t frames_per_basis, const float *frames, uint32_t nverts,
                         uint32_t nframes, uint32_t cache_size, const rpl_pyramid_params *params);

/** Frees the cached pyramids and b's arrays; zeroes b. NULL is ignored. */
void rpl_edit_pyramids_free(rpl_edit_pyramids *b);

/** The provider interface of b (b must outlive its use). */
rpl_edit_provider rpl_edit_pyramids_provider(rpl_edit_pyramids *b);

/** The basis id of frame f without building anything (the start frame of its segment). */
uint64_t rpl_edit_pyramids_id(const rpl_edit_pyramids *b, uint32_t f);

#endif
