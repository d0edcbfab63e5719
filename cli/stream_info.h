/* ripple info on a .rpl stream: counts, chunks, blocks and the rate split, from a walk over
 * the stream's chunks, and a decode of every frame that verifies the stream. */
#ifndef RPL_CLI_STREAM_INFO_H
#define RPL_CLI_STREAM_INFO_H

#include <stdint.h>

#include "json.h"
#include "options.h"

enum { STREAM_INFO_MAX_TAGS = 16, STREAM_INFO_MAX_BLOCKS = 256, STREAM_INFO_MAX_LEVELS = 32 };

/* One pyramid level as the decoder gives it (rpl_decoder_get_level()): what `ripple decode
 * --level K` writes. An adaptive hierarchy keeps each level's vertex count; its triangles may
 * differ from block to block. */
typedef struct stream_level {
    uint32_t vertices;
    uint32_t tris_min, tris_max; /* over the stream's blocks */
} stream_level;

/* One block as its BLCK chunk says (coder version 2; version 1 blocks are random access). */
typedef struct stream_block {
    uint32_t first_frame, frames;
    uint8_t kind, weights;   /* RPL_BLCK_*, RPL_WEIGHTS_* */
    uint32_t tail_bytes;     /* its own hierarchy or its transition */
    uint64_t frame_bytes;    /* its FRAM chunks, framing included */
} stream_block;

typedef struct stream_info {
    uint32_t vertices, triangles, frames;
    uint32_t rate_num, rate_den;
    uint8_t major, minor;
    uint64_t bytes, header_bytes;
    uint32_t blocks, frame_chunks;
    uint32_t random_access;  /* blocks that start with an I-frame */
    uint64_t tail_bytes;     /* every block's hierarchy or transition */
    stream_block block[STREAM_INFO_MAX_BLOCKS]; /* the first blocks */
    uint64_t iframe_bytes;   /* the first FRAM chunk of every block */
    int after_blck;          /* the next FRAM is a block's I-frame */
    int coder_known;         /* the coder block below was read (coder version 1 or 2) */
    uint32_t coder_version, keyframe_interval;
    uint32_t window; /* v4: P-frames in windows of up to this many frames (the latency) */
    uint32_t shape_alpha4, shape_clamp; /* v8: detail steps shaped per vertex (0: not) */
    uint32_t levels;         /* the HIER chunk's level count (the BLCK step count) */
    int hier_coded;          /* the HIER payload's coded form */
    int mesh_known;          /* the MESH head below was read */
    uint8_t mesh_flags;      /* its flags (RPL_MESH_FLAG_*) */
    uint32_t faces, fanned, nuvs; /* faces (0: not stated), fanned polygons, texture coords */
    double rel_step;
    char meta[512];          /* the first meta chunk's text (truncated), "" without one */
    uint32_t meta_bytes;     /* its full length */
    uint32_t ntags;
    struct {
        char tag[5];
        uint32_t count;
        uint64_t bytes; /* payloads + 12 bytes of framing each */
    } tags[STREAM_INFO_MAX_TAGS];
    uint64_t other_tags; /* chunks past the table (never expected) */
    uint32_t nlevel;         /* the decoder's levels (rpl_decoder_info.levels) */
    stream_level level[STREAM_INFO_MAX_LEVELS]; /* the first of them */
    uint32_t generation;     /* the level meshes seen last (rpl_level_info.generation) */
    uint32_t level_meshes;   /* different level meshes over the frames (hierarchies) */
    uint64_t decoder_memory; /* rpl_decoder_get_memory()'s estimate, the command's params */
    uint64_t max_memory;     /* their cap (0: none) */
} stream_info;

/** Nonzero when path names a ripple stream (its first bytes are the stream magic). */
int stream_info_is_stream(const char *path);

/** Walks the chunks of the stream at path (its counts, blocks, chunk sizes into s), then
 * decodes every frame with the decoder parameters of c: RPL_OK only when the library
 * finishes the stream cleanly, else the error with d filled (naming path and the byte). */
int stream_info_gather(const char *path, const cli_common *c, stream_info *s, rpl_diag *d);

void stream_info_print_text(const char *path, const stream_info *s);
void stream_info_print_json(json_out *j, const char *path, const stream_info *s);

#endif
