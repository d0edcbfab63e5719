/* The coarse mesh `ripple decode --level K` writes: a pyramid level's vertices (a subset of
 * the input's, rpl_decoder_get_level()) in the output's vertex order, its triangles renumbered
 * to them, the id of each output vertex (the --level-ids file), and each decoded frame
 * reordered to match.
 *
 * The output's order: in the input's order (the default) the level's vertices sorted by input
 * id, so that they keep the order they had in the input (a stream that is not renumbered has
 * them so already); in the stream's order (--stream-order, or a stream that does not carry
 * the input ids) the level's own order, by stream id. Either way output vertex j's position is,
 * bit for bit, the full decode's position of vertex ids[j] (subset placement).
 *
 * Public decoder API only (ripple-edit's CLI modules share the same rule). Single-threaded. */
#ifndef RPL_CLI_LEVEL_MESH_H
#define RPL_CLI_LEVEL_MESH_H

#include <stddef.h>
#include <stdint.h>

#include <ripple/decoder.h>

typedef struct level_mesh {
    uint32_t level;      /* the level (rpl_level_info.level) */
    uint32_t generation; /* rpl_level_info.generation of the level mesh held */
    uint32_t nverts, ntris;
    uint32_t *order;     /* output vertex j is the level's vertex order[j] */
    uint32_t *ids;       /* output vertex j's id: the input's (when the stream carries them) */
    uint32_t *sids;      /* output vertex j's stream id */
    uint32_t *tris;      /* 3 * ntris indices into the output's vertices */
    float *xyz;          /* one frame in the output's order (level_mesh_frame()) */
} level_mesh;

/** Fills m (zeroed or freed before) from level li of a stream: vertex_ids (NULL: the stream
 * carries none) maps stream ids to input ids (m->ids are then input ids, else stream ids);
 * with input_order (and vertex_ids) the output's vertices are sorted by input id, else they
 * keep the level's order. RPL_OK or RPL_ERR_NOMEM (m freed). */
int level_mesh_set(level_mesh *m, const rpl_level_info *li, const uint32_t *vertex_ids,
                   int input_order);

/** Nonzero when a and b hold the same mesh (vertex ids and triangles). */
int level_mesh_same(const level_mesh *a, const level_mesh *b);

/** A frame of the level in the decoder's order (li's vertices, 3 floats each) in the
 * output's order: m->xyz, valid until the next call. */
const float *level_mesh_frame(level_mesh *m, const float *xyz);

/** The same from a full frame (every vertex of the stream, 3 floats each), indexed by input
 * id (by_input: a frame mapped to the input's order) or by stream id: m's vertices are even
 * below their level, so the full frame holds exactly their level positions. */
const float *level_mesh_pick(level_mesh *m, const float *xyz, int by_input);

/** The text of the --level-ids file: a comment line (header, which should say what the ids
 * are), then the id of each output vertex, one decimal a line. malloc'd (NULL: out of
 * memory); *len its length. */
char *level_mesh_ids_text(const uint32_t *ids, uint32_t n, const char *header, size_t *len);

void level_mesh_free(level_mesh *m);

#endif
