/* Internal (editing): the edit engine, which applies an edit set (edit/edit.h) to the frames of
 * an animation, with or without basis smoothing (paper §3.3), and authors the replicator
 * edits (drag, brush, emboss) on a chosen frame.
 *
 * The engine borrows the animation's frames and a pyramid provider (edit/provider.h) and owns
 * the finest mesh's frame stencil and every scratch buffer: after rpl_edit_engine_init() nothing
 * is allocated per frame except when the pyramid changes size (the work is re-sized then).
 *
 * Basis smoothing with a window of w frames on each side: frame i is processed with the
 * pyramid of every frame j in [i - w, i + w] (clamped to the sequence); frames sharing a
 * basis id share one pass, weighted by how many window frames use it, so the result equals
 * the average over every frame's pyramid while only distinct pyramids are run. With identity
 * filters every pass reproduces frame i, hence so does the average.
 *
 * Errors: RPL_ERR_RANGE for a vertex, level or frame out of range (diag names it),
 * RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM, or the provider's error.
 * Threads: one engine per thread (they may share the edit set and the frames).
 */
#ifndef RPL_EDIT_ENGINE_H
#define RPL_EDIT_ENGINE_H

#include <stdint.h>

#include <ripple/mesh.h>

#include "common/frames.h"
#include "common/pyramid.h"
#include "common/topology.h"
#include "edit/edit.h"
#include "edit/provider.h"

typedef struct rpl_edit_engine {
    uint32_t nverts, nframes;
    const float *frames;        /**< borrowed: nframes * 3 * nverts */
    rpl_edit_provider prov;
    rpl_topology topo0;         /**< the finest mesh (for F0 and region distances) */
    rpl_frame_stencil st0;
    /* scratch, sized for the current pyramid (wp) */
    const rpl_pyramid *wp;
    uint64_t wid;
    int have_work;
    rpl_pyramid_work w;
    size_t ncoef;
    double *coef, *cframes;     /**< editing coefficients and their canonical frames */
    uint32_t **anc;             /**< anc[k][v]: level-k vertex above finest vertex v */
    uint32_t **ndesc;           /**< ndesc[k][u]: finest vertices below level-k vertex u */
    uint32_t nanc;              /**< levels anc / ndesc hold */
    /* scratch sized by nverts */
    double *F0, *xg, *acc, *uacc, *sum;
    double *cw, *ct;            /**< constraint pooling: weight, weighted target */
    uint32_t *cnt, *touched, *utouched, *ccnt, *ctouched;
} rpl_edit_engine;

/** Sets up ed (zeroed first) for an animation with connectivity mesh and frames (both
 * borrowed, must outlive ed) and a provider. RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM. */
int rpl_edit_engine_init(rpl_edit_engine *ed, const rpl_mesh *mesh, const float *frames, uint32_t nframes,
                    rpl_edit_provider prov);

/** Frees what ed owns; zeroes it. NULL is ignored. */
void rpl_edit_engine_free(rpl_edit_engine *ed);

/** RPL_OK when index < count; else RPL_ERR_RANGE, with diag (may be NULL) saying
 * "<what> <index> out of range 0..<count - 1>". Does not allocate; thread-safe. */
int rpl_edit_check_index(rpl_diag *diag, const char *what, uint32_t index, uint32_t count);

/** Processes the geometry of frame f with pyramid p (id: its basis id, to reuse derived
 * tables): out receives 3 * nverts doubles. */
int rpl_edit_engine_apply(rpl_edit_engine *ed, const rpl_edit_set *s, uint32_t f, const rpl_pyramid *p,
                     uint64_t id, double *out, rpl_diag *diag);

/** Frame f with the provider's pyramid(s): window 0 is no basis smoothing; otherwise basis
 * smoothing over [f - window, f + window]. *nbases (may be NULL) receives the number of
 * distinct pyramids used. */
int rpl_edit_engine_frame(rpl_edit_engine *ed, const rpl_edit_set *s, uint32_t f, uint32_t window,
                     double *out, uint32_t *nbases, rpl_diag *diag);

/** The finest mesh's canonical frames F0 of frame f (9 * nverts doubles, rpl_frames_compute
 * order n, t, b) into frames. */
void rpl_edit_engine_frames0(rpl_edit_engine *ed, uint32_t f, double *frames);

/** The top level of the pyramid of frame f into *top (its nlevels - 1). */
int rpl_edit_engine_top_level(rpl_edit_engine *ed, uint32_t f, uint32_t *top, rpl_diag *diag);

/** Drag (§4.1): vertex u = r^level(vertex) of frame f's hierarchy moved by the global offset;
 * g (zeroed first) receives the replicators of every finest vertex u represents (keys not
 * set). RPL_ERR_RANGE (diag names vertex, level or frame). */
int rpl_edit_engine_drag(rpl_edit_engine *ed, uint32_t f, uint32_t vertex, uint32_t level,
                    const double offset[3], rpl_edit_group *g, rpl_diag *diag);

/** Replicators from displacements: for the n vertices vert (strictly increasing), the global
 * displacement disp (3 * n) on frame f becomes e_v = F0_v(f)^T disp_v; g is zeroed first and
 * takes copies. RPL_OK or RPL_ERR_NOMEM. */
int rpl_edit_engine_group_from_global(rpl_edit_engine *ed, uint32_t f, uint32_t level, const uint32_t *vert,
                                 uint32_t n, const double *disp, rpl_edit_group *g);

/** Multiresolution embossing (§4.2): fits replicators, coarsest level first, so that frame f
 * takes the target positions target (3 * n, global) at the vertices vert (strictly
 * increasing): for each level k from `level` down to 0, frame f is synthesised with the
 * groups found so far and the residual (target - result) becomes the group of level k.
 * The groups (level + 1 of them, keys not set) are appended to s (their frame is f).
 * RPL_OK, RPL_ERR_RANGE, RPL_ERR_NOMEM. */
int rpl_edit_engine_emboss(rpl_edit_engine *ed, uint32_t f, uint32_t level, const uint32_t *vert,
                      uint32_t n, const double *target, rpl_edit_set *s, rpl_diag *diag);

#endif
