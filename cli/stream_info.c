/* ripple info on a .rpl stream; see stream_info.h. */
#include "stream_info.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/codec.h"
#include "common/container.h"
#include "common/payload_hier.h"
#include "common/payload_mesh.h"
#include "stream_read.h"
#include "stream_walk.h"

static const uint8_t magic[8] = {0x89, 'R', 'P', 'L', '\r', '\n', 0x1A, '\n'};

int stream_info_is_stream(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    uint8_t b[8];
    int yes = fread(b, 1, 8, f) == 8 && !memcmp(b, magic, 8);
    fclose(f);
    return yes;
}

static int on_chunk(void *ctx, const rpl_container_chunk *c)
{
    stream_info *s = ctx;
    if (c->id == RPL_TAG_BLCK) {
        /* the container checked the CRC, not the codec's rules: read only what is there */
        unsigned kind = RPL_BLCK_STREAM, weights = 0;
        size_t head = RPL_BLCK_HEAD_SIZE_V1;
        if (s->coder_version >= 2 && c->size >= RPL_BLCK_HEAD_SIZE) {
            kind = c->payload[12];
            weights = c->payload[13];
            head = RPL_BLCK_HEAD_SIZE;
        }
        s->random_access += kind != RPL_BLCK_SEAMLESS;
        /* the tail follows the steps: one per level but the finest, and the coarse step */
        uint32_t idx = s->blocks < STREAM_INFO_MAX_BLOCKS ? s->blocks : STREAM_INFO_MAX_BLOCKS;
        if (idx < STREAM_INFO_MAX_BLOCKS && c->size >= 12) {
            stream_block *b = &s->block[idx];
            b->first_frame = rpl_load_le32(c->payload + 4);
            b->frames = rpl_load_le32(c->payload + 8);
            b->kind = (uint8_t)kind;
            b->weights = (uint8_t)weights;
            size_t fixed = head + 8 * (size_t)s->levels;
            b->tail_bytes = s->levels && c->size > fixed ? (uint32_t)(c->size - fixed) : 0;
            s->tail_bytes += b->tail_bytes;
        }
        s->blocks++;
        s->after_blck = kind != RPL_BLCK_SEAMLESS;
    }
    if (c->id == RPL_TAG_HIER && c->size >= 4) {
        uint32_t w = rpl_load_le32(c->payload);
        s->hier_coded = w >> 8 == RPL_HIER_CODED;
        s->levels = s->hier_coded ? w & 0xff : w;
    }
    if (c->id == RPL_TAG_MESH && !s->mesh_known) {
        rpl_mesh_head hd;
        if (rpl_mesh_head_parse(&hd, c->payload, c->size, NULL) == RPL_OK) {
            s->mesh_known = 1;
            s->mesh_flags = hd.flags;
            s->nuvs = hd.nuvs;
            s->faces = hd.flags & RPL_MESH_FLAG_POLYGONS ? hd.npolys : 0;
            s->fanned = hd.nfanned;
        }
    }
    if (c->id == RPL_TAG_META && !s->meta_bytes && c->size) {
        size_t k = c->size < sizeof s->meta - 1 ? c->size : sizeof s->meta - 1;
        memcpy(s->meta, c->payload, k);
        s->meta[k] = 0;
        s->meta_bytes = c->size;
    }
    if (c->id == RPL_TAG_FRAM) {
        s->frame_chunks++;
        if (s->blocks && s->blocks <= STREAM_INFO_MAX_BLOCKS)
            s->block[s->blocks - 1].frame_bytes += (uint64_t)c->size + 12;
        if (s->after_blck)
            s->iframe_bytes += (uint64_t)c->size + 12;
        s->after_blck = 0;
    }
    uint64_t b = (uint64_t)c->size + 12;
    for (uint32_t i = 0; i < s->ntags; i++)
        if (!strcmp(s->tags[i].tag, c->tag)) {
            s->tags[i].count++;
            s->tags[i].bytes += b;
            return 0;
        }
    if (s->ntags == STREAM_INFO_MAX_TAGS) {
        s->other_tags += b;
        return 0;
    }
    memcpy(s->tags[s->ntags].tag, c->tag, 5);
    s->tags[s->ntags].count = 1;
    s->tags[s->ntags].bytes = b;
    s->ntags++;
    return 0;
}

static int on_header(void *ctx, const rpl_stream_header *h)
{
    stream_info *s = ctx;
    s->vertices = h->vertices;
    s->triangles = h->triangles;
    s->frames = h->frames;
    s->rate_num = h->rate_num;
    s->rate_den = h->rate_den;
    s->major = h->format_major;
    s->minor = h->format_minor;
    s->header_bytes = h->header_size;
    /* the block layout depends on the coder version, which the chunk walk needs first */
    if (h->coder_params_size >= 1)
        s->coder_version = h->coder_params[0];
    if (h->coder_params_size >= 1 && h->coder_params[0] >= RPL_CODER_VERSION_MIN &&
        h->coder_params_size == rpl_coder_block_size(h->coder_params[0]) &&
        h->coder_params[0] <= RPL_CODER_VERSION) {
        rpl_coder_block cb;
        rpl_coder_block_read(&cb, h->coder_params);
        s->coder_known = 1;
        s->keyframe_interval = cb.keyframe_interval;
        s->window = cb.window;
        s->shape_alpha4 = cb.shape_alpha4;
        s->shape_clamp = cb.shape_clamp;
        s->rel_step = cb.rel_step;
    }
    return 0;
}

/* Before the first frame: the decoder's estimate of the stream's memory, from the chunks it
 * has read (the same number edit checks its cap with). */
static int on_decode_info(void *user, const rpl_decoder *dec, const rpl_decoder_info *info,
                          uint32_t first, uint32_t count, rpl_diag *d)
{
    (void)info;
    (void)first;
    (void)count;
    (void)d;
    stream_info *s = user;
    rpl_decoder_memory m;
    rpl_decoder_get_memory(dec, &m);
    s->decoder_memory = m.estimate;
    s->nlevel = info->levels;
    return RPL_OK;
}

/* Each frame: the level meshes of its block (the same until a block changes the hierarchy). */
static int on_decode_frame(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                           rpl_diag *d)
{
    (void)xyz;
    (void)d;
    stream_info *s = user;
    for (uint32_t k = 0; k < s->nlevel && k < STREAM_INFO_MAX_LEVELS; k++) {
        rpl_level_info li;
        if (rpl_decoder_get_level(dec, k, &li) != RPL_OK)
            break; /* not for want of a level: k < levels */
        if (k == 0 && index > 0 && li.generation == s->generation)
            break; /* the meshes of the frame before */
        if (k == 0) {
            s->generation = li.generation;
            s->level_meshes++;
        }
        stream_level *l = &s->level[k];
        l->vertices = li.vertices;
        if (index == 0 || li.triangles < l->tris_min)
            l->tris_min = li.triangles;
        if (li.triangles > l->tris_max)
            l->tris_max = li.triangles;
    }
    return RPL_OK;
}

int stream_info_gather(const char *path, const cli_common *c, stream_info *s, rpl_diag *d)
{
    memset(s, 0, sizeof *s);
    rpl_decoder_params dp;
    cli_decoder_params(c, &dp);
    /* the chunks, for the counts and the rate split ... */
    rpl_container_limits lim;
    cli_stream_limits(&dp, &lim);
    const cli_walk_cb wcb = {on_header, on_chunk, s};
    int st = cli_stream_walk(path, &lim, &wcb, &s->bytes, d);
    if (st < 0)
        return st;
    /* ... then every frame through the decoder: a stream it does not finish cleanly is bad
     * input here too */
    s->max_memory = dp.max_memory;
    const cli_decode_cb cb = {on_decode_info, on_decode_frame, s, 0};
    return cli_stream_decode(path, &dp, 0, UINT32_MAX, NULL, &cb, d);
}

static uint64_t tag_bytes(const stream_info *s, const char *tag)
{
    for (uint32_t i = 0; i < s->ntags; i++)
        if (!strcmp(s->tags[i].tag, tag))
            return s->tags[i].bytes;
    return 0;
}

/* Bytes of every chunk but END (the rest of the stream is the header and END). */
static uint64_t chunk_bytes(const stream_info *s)
{
    uint64_t b = s->other_tags;
    for (uint32_t i = 0; i < s->ntags; i++)
        b += s->tags[i].bytes;
    return b;
}

void stream_info_print_text(const char *path, const stream_info *s)
{
    double vf = (double)s->vertices * s->frames;
    printf("%s\n", path);
    printf("  format        ripple stream %u.%u\n", s->major, s->minor);
    printf("  vertices      %u\n", s->vertices);
    printf("  triangles     %u", s->triangles);
    if (s->faces)
        printf(" (%u faces; %u polygons of more than 3 sides fan-triangulated)", s->faces,
               s->fanned);
    printf("\n");
    if (s->nuvs)
        printf("  uvs           %u texture coordinates\n", s->nuvs);
    if (s->mesh_known) {
        const uint8_t f = s->mesh_flags;
        printf("  mesh order    %s; %s\n",
               !(f & RPL_MESH_FLAG_RENUMBERED) ? "vertices as in the input"
               : (f & RPL_MESH_FLAG_LABELS)    ? "vertices renumbered (input ids carried)"
                                               : "vertices renumbered (input ids not carried)",
               !f || (f & RPL_MESH_FLAG_ORDER) ? "triangles and corners as in the input"
                                               : "triangles and corners reordered");
    }
    printf("  frames        %u", s->frames);
    if (s->rate_den)
        printf(" at %g fps", (double)s->rate_num / s->rate_den);
    printf("\n");
    printf("  codec         coder version %u", s->coder_version);
    if (s->coder_known)
        printf(", step %g of the diagonal", s->rel_step);
    if (s->window)
        printf(", P-frames in windows of up to %u frames (latency)", s->window);
    if (s->shape_alpha4)
        printf(", detail steps per vertex ~ edge length^%g (clamp %u)", s->shape_alpha4 / 4.0,
               s->shape_clamp);
    printf("\n");
    printf("  blocks        %u, %u random-access (start with an I-frame", s->blocks,
           s->random_access);
    if (s->coder_known && s->keyframe_interval)
        printf(", every %u frames", s->keyframe_interval);
    printf("; I-frames %llu bytes)", (unsigned long long)s->iframe_bytes);
    if (s->blocks > s->random_access || s->tail_bytes)
        printf(", %u seamless; hierarchies and transitions %llu bytes",
               s->blocks - s->random_access, (unsigned long long)s->tail_bytes);
    printf("\n");
    if (s->blocks > 1) {
        static const char *const kinds[] = {"random access", "random access, own hierarchy",
                                            "seamless"};
        uint32_t shown = s->blocks < STREAM_INFO_MAX_BLOCKS ? s->blocks : STREAM_INFO_MAX_BLOCKS;
        for (uint32_t i = 0; i < shown; i++) {
            const stream_block *b = &s->block[i];
            printf("    block %-4u frames %u-%u  %s%s", i, b->first_frame,
                   b->first_frame + b->frames - 1, b->kind < 3 ? kinds[b->kind] : "unknown",
                   b->kind == RPL_BLCK_SEAMLESS
                       ? (b->weights ? " (weights of the last I-frame)" : " (weights of the last frame)")
                       : "");
            if (b->tail_bytes)
                printf(", %s %u B", b->kind == RPL_BLCK_SEAMLESS ? "transition" : "hierarchy",
                       b->tail_bytes);
            printf(", frames %llu B\n", (unsigned long long)b->frame_bytes);
        }
        if (shown < s->blocks)
            printf("    ... (%u more)\n", s->blocks - shown);
    }
    if (s->nlevel) {
        printf("  levels        %u (level of detail: ripple decode --level K)%s\n", s->nlevel,
               s->level_meshes > 1 ? "; the hierarchy changes with the blocks: triangles over "
                                     "its meshes" : "");
        for (uint32_t k = 0; k < s->nlevel && k < STREAM_INFO_MAX_LEVELS; k++) {
            const stream_level *l = &s->level[k];
            printf("    level %-4u %u vertices, %u", k, l->vertices, l->tris_min);
            if (l->tris_max != l->tris_min)
                printf("-%u", l->tris_max);
            printf(" triangles%s\n", k == 0 ? " (the input mesh)" : "");
        }
        if (s->nlevel > STREAM_INFO_MAX_LEVELS)
            printf("    ... (%u more)\n", s->nlevel - STREAM_INFO_MAX_LEVELS);
    }
    printf("  bytes         %llu, %.4g bpvf\n", (unsigned long long)s->bytes,
           rpl_bpvf(s->bytes, s->vertices, s->frames));
    char mem[32], cap[32];
    cli_format_bytes(mem, sizeof mem, s->decoder_memory);
    cli_format_bytes(cap, sizeof cap, s->max_memory);
    printf("  decoder       every frame decoded and checked; needs at most %s (cap %s)\n", mem,
           s->max_memory ? cap : "none");
    printf("  rate split    mesh %.4g, hierarchy %.4g, coefficients %.4g bpvf (header and "
           "end %.4g)\n",
           vf > 0 ? 8.0 * tag_bytes(s, "MESH") / vf : 0, vf > 0 ? 8.0 * tag_bytes(s, "HIER") / vf : 0,
           vf > 0 ? 8.0 * (tag_bytes(s, "BLCK") + tag_bytes(s, "FRAM")) / vf : 0,
           vf > 0 ? 8.0 * (double)(s->bytes - chunk_bytes(s)) / vf : 0);
    if (s->meta_bytes) {
        printf("  metadata      ");
        for (const char *p = s->meta; *p; p++) { /* lines indented; control characters as spaces */
            if (*p == '\n')
                fputs("\n                ", stdout);
            else
                putchar((unsigned char)*p < 0x20 ? ' ' : *p);
        }
        printf("%s\n", s->meta_bytes >= sizeof s->meta ? " ..." : "");
    }
    printf("  chunks       ");
    for (uint32_t i = 0; i < s->ntags; i++)
        printf(" %s x%u (%llu B)", s->tags[i].tag, s->tags[i].count,
               (unsigned long long)s->tags[i].bytes);
    printf("\n");
}

void stream_info_print_json(json_out *j, const char *path, const stream_info *s)
{
    json_string(j, "file", path);
    json_string(j, "format", "rpl");
    json_uint(j, "format_major", s->major);
    json_uint(j, "format_minor", s->minor);
    json_uint(j, "vertices", s->vertices);
    json_uint(j, "triangles", s->triangles);
    json_uint(j, "faces", s->faces ? s->faces : s->triangles);
    json_uint(j, "fan_triangulated", s->fanned);
    json_uint(j, "uvs", s->nuvs);
    json_bool(j, "renumbered", (s->mesh_flags & RPL_MESH_FLAG_RENUMBERED) != 0);
    json_bool(j, "vertex_ids", (s->mesh_flags & RPL_MESH_FLAG_RENUMBERED) &&
                                   (s->mesh_flags & RPL_MESH_FLAG_LABELS));
    json_bool(j, "triangles_reordered", s->mesh_flags && !(s->mesh_flags & RPL_MESH_FLAG_ORDER));
    json_uint(j, "frames", s->frames);
    json_double(j, "frame_rate", s->rate_den ? (double)s->rate_num / s->rate_den : 0.0);
    json_uint(j, "bytes", s->bytes);
    json_double(j, "bpvf", rpl_bpvf(s->bytes, s->vertices, s->frames));
    json_uint(j, "blocks", s->blocks);
    json_uint(j, "keyframes", s->random_access);
    json_uint(j, "random_access_blocks", s->random_access);
    json_uint(j, "transition_bytes", s->tail_bytes);
    json_uint(j, "keyframe_interval", s->keyframe_interval);
    json_uint(j, "iframe_bytes", s->iframe_bytes);
    json_uint(j, "coder_version", s->coder_version);
    json_uint(j, "window", s->window);
    json_uint(j, "shape_alpha4", s->shape_alpha4);
    json_key_array(j, "block_list");
    for (uint32_t i = 0; i < s->blocks && i < STREAM_INFO_MAX_BLOCKS; i++) {
        static const char *const kinds[] = {"random-access", "random-access-own", "seamless"};
        const stream_block *b = &s->block[i];
        json_object_in_array(j);
        json_uint(j, "first_frame", b->first_frame);
        json_uint(j, "frames", b->frames);
        json_string(j, "kind", b->kind < 3 ? kinds[b->kind] : "unknown");
        json_uint(j, "hierarchy_bytes", b->tail_bytes);
        json_uint(j, "frame_bytes", b->frame_bytes);
        json_close_object(j);
    }
    json_close_array(j);
    json_uint(j, "levels", s->nlevel);
    json_uint(j, "level_meshes", s->level_meshes);
    json_key_array(j, "level_list");
    for (uint32_t k = 0; k < s->nlevel && k < STREAM_INFO_MAX_LEVELS; k++) {
        json_object_in_array(j);
        json_uint(j, "level", k);
        json_uint(j, "vertices", s->level[k].vertices);
        json_uint(j, "triangles", s->level[k].tris_min);
        json_uint(j, "triangles_max", s->level[k].tris_max);
        json_close_object(j);
    }
    json_close_array(j);
    if (s->meta_bytes)
        json_string(j, "metadata", s->meta);
    json_uint(j, "header_bytes", s->header_bytes);
    json_uint(j, "decoder_memory", s->decoder_memory);
    json_uint(j, "max_memory", s->max_memory);
    double vf = (double)s->vertices * s->frames;
    json_double(j, "bpvf_mesh", vf > 0 ? 8.0 * tag_bytes(s, "MESH") / vf : 0);
    json_double(j, "bpvf_hierarchy", vf > 0 ? 8.0 * tag_bytes(s, "HIER") / vf : 0);
    json_double(j, "bpvf_coefficients",
                vf > 0 ? 8.0 * (tag_bytes(s, "BLCK") + tag_bytes(s, "FRAM")) / vf : 0);
    json_key_object(j, "chunks");
    for (uint32_t i = 0; i < s->ntags; i++) {
        json_key_object(j, s->tags[i].tag);
        json_uint(j, "count", s->tags[i].count);
        json_uint(j, "bytes", s->tags[i].bytes);
        json_close_object(j);
    }
    json_close_object(j);
}
