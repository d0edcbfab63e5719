/* ripple: editing animations in their multiresolution pyramid (encoder-side library only;
 * docs/editing.md is the reference, after Kircher & Garland 2006, §3.3 and §4).
 *
 * Every edit is a filter on the detail vectors of each frame's editing-mode pyramid: band
 * gains scale whole levels (smoothing, enhancement), replicator edits (drag, brush, emboss)
 * add displacements that move with the surface, constraints pin vertices to targets, each
 * weighted per frame by its keys. Three objects:
 *
 * - rpl_edit_blocks: the hierarchies the frames are edited on, one per block of frames:
 *   built on an animation (one static hierarchy, or the time-varying hierarchy of
 *   `ripple encode --hierarchy adaptive`), or collected from a .rpl stream while it is
 *   decoded, block by block (rpl_edit_blocks_add_decoded());
 * - rpl_editor: an animation (connectivity and frames, borrowed) with its blocks, which
 *   builds each frame's pyramid on demand (its block's hierarchy, that frame's geometry or
 *   its segment's first frame), authors edits and applies edit sets, with or without basis
 *   smoothing;
 * - rpl_edit_set: the edits, added in code (rpl_editor_add_band() ...) or parsed from a JSON
 *   script (rpl_edit_set_parse(), docs/editing.md "Script format").
 *
 * @code
 *   // a: an rpl_anim (io.h) loaded with rpl_anim_load()
 *   rpl_edit_hierarchy_params hp;
 *   rpl_edit_hierarchy_default_params(&hp);
 *   rpl_edit_blocks *b = NULL;
 *   rpl_editor *ed = NULL;
 *   rpl_edit_set *s = NULL;
 *   rpl_diag d;
 *   const char *script = "{\"edits\": [{\"type\": \"band\", \"gains\": [0, 0.5]}]}";
 *   int st = rpl_edit_blocks_build(&b, &a.mesh, a.frames, a.nframes, &hp, &d);
 *   if (st >= 0) st = rpl_editor_create(&ed, &a.mesh, a.frames, a.nframes, b, NULL, &d);
 *   if (st >= 0) st = rpl_edit_set_create(&s);
 *   if (st >= 0) st = rpl_edit_set_parse(s, ed, script, strlen(script), "inline", &d);
 *   float *out = malloc(sizeof(float) * 3 * (size_t)a.mesh.nverts * a.nframes);
 *   if (st >= 0) st = out ? rpl_editor_edit_all(ed, s, out, NULL, NULL, &d) : RPL_ERR_NOMEM;
 *   if (st < 0) fprintf(stderr, "%s\n", d.message);   // names the edit, member, frame
 *   free(out);
 *   rpl_edit_set_destroy(&s);
 *   rpl_editor_destroy(&ed);                          // before the blocks it borrows
 *   rpl_edit_blocks_destroy(&b);
 * @endcode
 *
 * Levels: 0 is the finest mesh (the input), levels - 1 the coarsest. Vertices are the input's
 * indices, frames 0-based. Keys (temporal scaling): nkeys pairs (frame, weight) in one array,
 * frames >= 0 and strictly increasing, weights finite (negative reverses an edit); the
 * weight is linear between keys and constant outside them; no keys is the weight 1.
 *
 * Errors: functions return RPL_OK or a negative code and fill diag (may be NULL) with a
 * message naming the edit, the field, the frame or the vertex: RPL_ERR_INVALID_ARG (NULL
 * arguments, a bad field), RPL_ERR_RANGE (a vertex, level or frame out of range),
 * RPL_ERR_NOMEM, RPL_ERR_UNSUPPORTED (a texture-coordinate area on a mesh without them; JSON
 * or PNG in a library built without jansson or libpng), and those documented per function.
 *
 * Ownership and threads: objects are created and destroyed by the functions below and own
 * what they hold, except what they borrow (said per function). An edit set is only read
 * while applied: one set may be applied by several editors on several threads at once. An
 * editor (and the blocks it borrows, read-only) is used by one thread at a time.
 */
#ifndef RIPPLE_EDIT_H
#define RIPPLE_EDIT_H

#include <stddef.h>
#include <stdint.h>

#include "common.h"
#include "decoder.h"
#include "encoder.h"
#include "mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rpl_edit_blocks rpl_edit_blocks; /* hierarchies, block by block */
typedef struct rpl_editor rpl_editor;           /* an animation being edited */
typedef struct rpl_edit_set rpl_edit_set;       /* edits */

/* ---- hierarchies, block by block ---- */

/** How rpl_edit_blocks_build() builds the hierarchy of an animation. */
typedef struct rpl_edit_hierarchy_params {
    /** The frame the hierarchy is decimated on (default 0; must be 0 for the adaptive
     * hierarchy, whose adaptation locks vertices from frame 0). */
    uint32_t reference_frame;
    /** Fraction of each level's vertices removed per level, in (0, 1) (default 0.75). */
    double remove_fraction;
    /** Coarsest level size bound: no level with fewer vertices (>= 1, default 32). */
    uint32_t min_vertices;
    /** adapt.hierarchy: RPL_HIERARCHY_STATIC (default: one hierarchy) or
     * RPL_HIERARCHY_ADAPTIVE (adapted to every frame, a new block where the adapted
     * hierarchy wins, as the encoder plans it, without random-access blocks); the adaptive
     * fields teleport, block_threshold, min_block, adapt_first_level and limits are read as
     * rpl_encode_anim() reads them, the others are ignored (no trial encodes: every block
     * the quadric rule finds is one). Default rpl_encoder_default_params() with hierarchy
     * RPL_HIERARCHY_STATIC and block_threshold RPL_ENCODER_QUADRIC_BLOCK_THRESHOLD (the
     * encoder's auto and its threshold for trials are for streams). */
    rpl_encoder_params adapt;
} rpl_edit_hierarchy_params;

/** Fills p with the defaults above. NULL is ignored. Thread-safe. */
RPL_API void rpl_edit_hierarchy_default_params(rpl_edit_hierarchy_params *p);

/* rpl_edit_blocks: the hierarchies of a sequence, one per block: block i holds frames
 * first_i .. first_{i+1} - 1 (block 0 starts at frame 0). Consecutive blocks on equal
 * hierarchies are one block. */

/** Builds the blocks of an animation (connectivity mesh, nframes frames of 3 * mesh->nverts
 * floats; both only read during the call) in *out (NULL on failure), with p (NULL:
 * defaults). RPL_OK, RPL_ERR_INVALID_ARG (NULL arguments, a bad parameter, an adaptive
 * hierarchy with reference_frame != 0), RPL_ERR_RANGE (reference_frame >= nframes, a
 * triangle index), RPL_ERR_NONFINITE, RPL_ERR_LIMIT, RPL_ERR_NOMEM. Deterministic; the
 * adaptive hierarchy takes about as long as the encoder's adaptation (docs/editing.md). */
RPL_API int rpl_edit_blocks_build(rpl_edit_blocks **out, const rpl_mesh *mesh,
                                  const float *frames, uint32_t nframes,
                                  const rpl_edit_hierarchy_params *p, rpl_diag *diag);

/** An empty list in *out (NULL on failure), for rpl_edit_blocks_add_decoded(). RPL_OK,
 * RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM. */
RPL_API int rpl_edit_blocks_create(rpl_edit_blocks **out);

/** Records the hierarchy of the frame decoder d has just handed out (after each
 * rpl_decoder_decode_frame() or rpl_decoder_read_frame() that returned RPL_OK, in stream
 * order from frame 0, without seeking): the stream's own hierarchies, block by block (the
 * HIER chunk's, a random-access block's, a seamless block's transition). A copy is kept, so
 * the decoder may go on. RPL_OK, RPL_ERR_INVALID_ARG (NULL, no frame decoded yet, frames
 * out of order), RPL_ERR_NOMEM, the decoder's sticky error. */
RPL_API int rpl_edit_blocks_add_decoded(rpl_edit_blocks *b, const rpl_decoder *d,
                                        rpl_diag *diag);

/** Frees b and sets *b to NULL; NULL and *b == NULL are ignored. */
RPL_API void rpl_edit_blocks_destroy(rpl_edit_blocks **b);

/** The number of blocks (0 for an empty list or b NULL). Thread-safe. */
RPL_API uint32_t rpl_edit_blocks_count(const rpl_edit_blocks *b);

/** Block i's first frame and its hierarchy's level count (finest mesh included), either
 * may be NULL. RPL_OK or RPL_ERR_RANGE (i >= count). Thread-safe. */
RPL_API int rpl_edit_blocks_get(const rpl_edit_blocks *b, uint32_t i, uint32_t *first_frame,
                                uint32_t *levels);

/* ---- the editor ---- */

/** Settings of rpl_editor_create(). */
typedef struct rpl_editor_params {
    /** Basis smoothing (paper §3.3): each frame is processed with the pyramids of the frames
     * within this many frames on each side and the results averaged (frames sharing a
     * pyramid are run once, weighted). 0 (default): off. At most 1000. */
    uint32_t basis_smoothing;
    /** Consecutive frames of a block sharing one pyramid, built on the first one's geometry
     * (default 1: every frame its own; 0: one per block). */
    uint32_t basis_frames;
} rpl_editor_params;

/** Fills p with the defaults above. NULL is ignored. Thread-safe. */
RPL_API void rpl_editor_default_params(rpl_editor_params *p);

/** Creates an editor of the animation with connectivity mesh and nframes frames (3 *
 * mesh->nverts floats each) on the hierarchies of blocks, in *out (NULL on failure).
 * mesh (its triangles and texture coordinates), frames and blocks are borrowed: they must
 * stay valid and unchanged until rpl_editor_destroy(). p NULL: defaults. Every block must
 * start before nframes and have mesh->nverts finest vertices.
 * RPL_OK, RPL_ERR_INVALID_ARG, RPL_ERR_MISMATCH (blocks of another vertex count or past
 * the last frame), RPL_ERR_NOMEM. Allocates O(vertices) now and a pyramid cache of
 * 2 * basis_smoothing + 2 pyramids as frames are edited. */
RPL_API int rpl_editor_create(rpl_editor **out, const rpl_mesh *mesh, const float *frames,
                              uint32_t nframes, const rpl_edit_blocks *blocks,
                              const rpl_editor_params *p, rpl_diag *diag);

/** Frees ed and sets *ed to NULL; NULL and *ed == NULL are ignored. */
RPL_API void rpl_editor_destroy(rpl_editor **ed);

/** The number of levels (finest mesh included) of frame's pyramid in *levels: valid edit
 * levels are 0 .. *levels - 1. May build the pyramid. RPL_OK, RPL_ERR_RANGE (frame). */
RPL_API int rpl_editor_levels(rpl_editor *ed, uint32_t frame, uint32_t *levels,
                              rpl_diag *diag);

/** Applies s to frame `frame`: out receives 3 * nverts floats (the edited positions).
 * RPL_OK, RPL_ERR_RANGE (frame; an edit of a set authored on another editor whose vertex
 * is out of range), RPL_ERR_NONFINITE (the edits take a coordinate out of the float range:
 * diag names the frame and vertex), RPL_ERR_NOMEM. Allocates only when a pyramid is built. */
RPL_API int rpl_editor_edit_frame(rpl_editor *ed, const rpl_edit_set *s, uint32_t frame,
                                  float *out, rpl_diag *diag);

/** Applies s to every frame in order: out receives nframes * 3 * nverts floats. progress
 * (may be NULL) is called after each frame with the frames done and the total. Errors as
 * rpl_editor_edit_frame(); on failure out is partly written. */
RPL_API int rpl_editor_edit_all(rpl_editor *ed, const rpl_edit_set *s, float *out,
                                void (*progress)(void *user, uint32_t done, uint32_t total),
                                void *user, rpl_diag *diag);

/** What an editor has done so far. */
typedef struct rpl_editor_stats {
    uint64_t frames_edited;    /**< successful rpl_editor_edit_frame() calls (edit_all counts
                                    each frame) */
    uint64_t bases_used;       /**< over those, the distinct pyramids each frame was run on
                                    (basis smoothing: up to 2W + 1 per frame; else 1) */
    uint64_t pyramids_built;   /**< pyramids built (each on its reference frame) */
} rpl_editor_stats;

/** Fills st. Thread-safe with respect to other readers of ed. */
RPL_API void rpl_editor_get_stats(const rpl_editor *ed, rpl_editor_stats *st);

/* ---- edit sets ---- */

/** How replicator edits authored on the same frame at the same level combine. */
typedef enum rpl_edit_semantics {
    RPL_EDIT_AVERAGING = 0,  /**< where several move one vertex, their mean (the default) */
    RPL_EDIT_CUMULATIVE = 1, /**< every edit adds its effect */
} rpl_edit_semantics;

/** An empty set with averaging semantics in *out (NULL on failure). RPL_OK,
 * RPL_ERR_INVALID_ARG, RPL_ERR_NOMEM. */
RPL_API int rpl_edit_set_create(rpl_edit_set **out);

/** Frees s and sets *s to NULL; NULL and *s == NULL are ignored. */
RPL_API void rpl_edit_set_destroy(rpl_edit_set **s);

/** Sets the semantics (a script's "semantics" member sets it too). RPL_OK or
 * RPL_ERR_INVALID_ARG. */
RPL_API int rpl_edit_set_set_semantics(rpl_edit_set *s, rpl_edit_semantics sem);

/** The number of band edits, replicator groups (a drag or brush is one, an emboss one per
 * level it fits) and constraints in s; any pointer may be NULL. Thread-safe. */
RPL_API void rpl_edit_set_counts(const rpl_edit_set *s, uint32_t *bands, uint32_t *groups,
                                 uint32_t *constraints);

/** Parses a JSON edit script (text, len bytes; docs/editing.md "Script format") and appends
 * its edits to s, authoring them on ed (levels, vertices and frames are checked against it;
 * drags, brushes and embosses are computed on their frames). name is used in messages and
 * its folder resolves the script's relative file names (images, trajectories); NULL:
 * "script" and the current folder.
 * RPL_OK; RPL_ERR_FORMAT: JSON syntax ("name:3:17: ...", also in diag->line / column) or a
 * semantic error naming the edit and the member ("name: edits[2] (drag): 'level' 7 out of
 * range 0..3"); RPL_ERR_IO: a missing image or trajectory file; a file reader's error;
 * RPL_ERR_NOMEM; RPL_ERR_UNSUPPORTED without jansson (and libpng). On failure the edits
 * parsed so far stay in s. */
RPL_API int rpl_edit_set_parse(rpl_edit_set *s, rpl_editor *ed, const char *text, size_t len,
                               const char *name, rpl_diag *diag);

/** rpl_edit_set_parse() of the script file at path (RPL_ERR_IO when it cannot be read). */
RPL_API int rpl_edit_set_load(rpl_edit_set *s, rpl_editor *ed, const char *path,
                              rpl_diag *diag);

/* ---- edits built in code ---- */

/** Band gains (§4.4): the details of level k (k < nlevels; later levels keep 1) scaled by
 * normal_gains[k] along the normal and tangent_gains[k] along the tangents; at weight t a
 * gain g acts as 1 + t (g - 1), and band edits multiply. */
typedef struct rpl_band_edit {
    uint32_t nlevels;             /**< 1 .. levels - 1 (detail levels of frame 0's pyramid) */
    const double *normal_gains;   /**< nlevels finite gains; NULL: all 1 */
    const double *tangent_gains;  /**< nlevels finite gains; NULL: all 1 */
    const double *keys;           /**< nkeys (frame, weight) pairs, or NULL */
    uint32_t nkeys;
} rpl_band_edit;

/** Drag (§4.1): the level-`level` vertex above `vertex` on frame `frame`'s hierarchy moved
 * by offset (global coordinates), carrying the surface it represents. */
typedef struct rpl_drag_edit {
    uint32_t frame, vertex, level;
    double offset[3];
    const double *keys;
    uint32_t nkeys;
} rpl_drag_edit;

/** Where a brush or an emboss acts: every vertex of a disc, or of a texture rectangle. */
typedef struct rpl_edit_area {
    /** 0: the vertices within Euclidean distance radius of vertex on the edit's frame,
     * with coordinates in the vertex's tangent plane; 1: the vertices whose texture
     * coordinates lie in uv = [u0, v0, u1, v1] (u0 < u1, v0 < v1), mapped onto the square */
    int use_uv;
    uint32_t vertex;
    double radius;
    double uv[4];
} rpl_edit_area;

/** Brush magnitude over the disc (rho: the distance from the centre / radius). */
typedef enum rpl_edit_falloff {
    RPL_FALLOFF_SMOOTH = 0,   /**< (1 - rho^2)^2 (default) */
    RPL_FALLOFF_LINEAR = 1,   /**< 1 - rho */
    RPL_FALLOFF_CONSTANT = 2, /**< 1 */
} rpl_edit_falloff;

/** A grayscale image covering the area's square [-1, 1]^2 (left column s = -1, top row
 * t = +1), sampled bilinearly: values in [0, 1], row 0 at the top. Filled by
 * rpl_edit_image_load_png() (pix then owned: rpl_edit_image_free()) or by the caller (its
 * array, only read). */
typedef struct rpl_edit_image {
    uint32_t width, height;
    float *pix; /**< width * height */
} rpl_edit_image;

/** Brush (§4.1): every vertex of the area moves by magnitude * amount along its normal
 * (along_normal) or by magnitude * offset; the magnitude is the image's value at the
 * vertex when image is given, else the falloff's. */
typedef struct rpl_brush_edit {
    uint32_t frame, level;
    rpl_edit_area area;
    int along_normal;
    double amount;
    double offset[3];
    rpl_edit_falloff falloff;
    const rpl_edit_image *image; /**< NULL: the falloff */
    const double *keys;
    uint32_t nkeys;
} rpl_brush_edit;

/** Multiresolution embossing (§4.2): the area's vertices pushed along their normals by
 * depth * the image's height, fitted coarsest level first from `level` down to 0 (one
 * replicator group per level). */
typedef struct rpl_emboss_edit {
    uint32_t frame, level;
    rpl_edit_area area;
    double depth;
    const rpl_edit_image *image; /**< required */
    const double *keys;
    uint32_t nkeys;
} rpl_emboss_edit;

/** Constraint (§4.3): vertex pinned to a target (fixed, or one per frame: trajectory,
 * frames past its end keep its last point) on levels 0 .. level, with weight 1 (hard:
 * exact on level 0) or below (soft). */
typedef struct rpl_constraint_edit {
    uint32_t vertex, level;
    double weight;                /**< in [0, 1] */
    double target[3];             /**< used when ntrajectory == 0 */
    const double *trajectory;     /**< 3 * ntrajectory finite coordinates, or NULL */
    uint32_t ntrajectory;
    const double *keys;
    uint32_t nkeys;
} rpl_constraint_edit;

/** Append one edit to s, authored on ed (drag, brush and emboss are computed on their
 * frame's pyramid now; the descriptor and its arrays are copied, not kept). RPL_OK,
 * RPL_ERR_INVALID_ARG (a field: diag names it), RPL_ERR_RANGE (vertex, level, frame),
 * RPL_ERR_UNSUPPORTED (a uv area without texture coordinates), RPL_ERR_NOMEM; on failure
 * s is unchanged. */
RPL_API int rpl_editor_add_band(rpl_editor *ed, rpl_edit_set *s, const rpl_band_edit *e,
                                rpl_diag *diag);
RPL_API int rpl_editor_add_drag(rpl_editor *ed, rpl_edit_set *s, const rpl_drag_edit *e,
                                rpl_diag *diag);
RPL_API int rpl_editor_add_brush(rpl_editor *ed, rpl_edit_set *s, const rpl_brush_edit *e,
                                 rpl_diag *diag);
RPL_API int rpl_editor_add_emboss(rpl_editor *ed, rpl_edit_set *s, const rpl_emboss_edit *e,
                                  rpl_diag *diag);
RPL_API int rpl_editor_add_constraint(rpl_editor *ed, rpl_edit_set *s,
                                      const rpl_constraint_edit *e, rpl_diag *diag);

/** Reads a PNG into im (zeroed first) as gray values: 8-bit / 255, 16-bit / 65535, as
 * stored (no gamma); colour converted to gray, alpha ignored; at most 16384 x 16384.
 * RPL_OK, RPL_ERR_IO (cannot open), RPL_ERR_FORMAT (not a PNG, corrupt), RPL_ERR_LIMIT,
 * RPL_ERR_NOMEM, RPL_ERR_UNSUPPORTED (built without libpng). */
RPL_API int rpl_edit_image_load_png(rpl_edit_image *im, const char *path, rpl_diag *diag);

/** Frees im->pix and zeroes im (only for images the library filled). NULL is ignored. */
RPL_API void rpl_edit_image_free(rpl_edit_image *im);

#ifdef __cplusplus
}
#endif

#endif /* RIPPLE_EDIT_H */
