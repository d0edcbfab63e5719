/* ripple decode: a .rpl stream to an animation, streamed through the decoder
 * (include/ripple/decoder.h) and written frame by frame. */
#include <stdlib.h>
#include <string.h>

#include "inputs.h"
#include "json.h"
#include "level_mesh.h"
#include "options.h"
#include "stream_read.h"
#include "stream_walk.h"

static const char decode_help[] =
    "usage: ripple decode [OPTIONS] IN.rpl -o OUT\n"
    "\n"
    "Decodes a .rpl stream frame by frame. OUT as for ripple convert: a .pc2 or .mdd file (its\n"
    "connectivity is written beside it as the .obj of the same base name), a .obj file for a\n"
    "one-frame animation, or a printf pattern / existing folder for an OBJ sequence. Outputs\n"
    "are written to temporary files and renamed when complete; existing outputs are kept\n"
    "unless --force.\n"
    "\n"
    "A damaged stream is never accepted: the exit code is 1 and no output is left when a\n"
    "byte of the stream is missing, extra or changed. A whole decode reads every byte through\n"
    "the decoder (every frame, the END chunk, nothing after it). With --first / --count only\n"
    "the blocks holding those frames are decoded, and the rest of the stream is checked chunk\n"
    "by chunk (every checksum, the framing, END last and nothing after it) but not decoded.\n"
    "\n"
    "options:\n" CLI_HELP_OUTPUT CLI_HELP_FORCE CLI_HELP_BASE CLI_DECODE_HELP
    "  --first F           start at frame F (0-based): the decoder seeks to the block holding\n"
    "                      it through the stream's index and decodes from there\n"
    "  --count N           decode N frames (default: to the end)\n"
    "  --stream-order      a renumbered stream (encode --renumber): write its vertices in\n"
    "                      the stream's order instead of the input's\n"
    "  --level K           level of detail: write pyramid level K's mesh (0, the default: the\n"
    "                      input mesh; ripple info lists the levels; a K beyond the stream's\n"
    "                      coarsest level gives the coarsest, as the library does): its\n"
    "                      vertices, a subset of the input's with exactly the positions the\n"
    "                      full decode gives them, in the input's order (or the stream's with\n"
    "                      --stream-order), and its triangles, renumbered to them; no texture\n"
    "                      coordinates or polygons (they are the input mesh's). Where the\n"
    "                      level-K mesh changes with the blocks (an adaptive hierarchy), an\n"
    "                      OBJ sequence gives each frame its own; a PC2 / MDD (one mesh) and\n"
    "                      --level-ids keep the first frame's level-K mesh over every frame,\n"
    "                      its vertices' exact positions taken from full decodes (slower)\n"
    "  --level-ids FILE    also write FILE: the input vertex id (0-based) of each output\n"
    "                      vertex, one a line in the output's order, after one '#' comment\n"
    "                      line (a stream that does not carry the input ids: its own ids)\n"
    "Texture coordinates and polygons travel when the input had them: an OBJ output gets its\n"
    "vt lines and faces back; MDD output gets the frame rate.\n";

enum { OPT_FIRST = OPT_FIRST_LOCAL, OPT_COUNT, OPT_STREAM_ORDER, OPT_LEVEL, OPT_LEVEL_IDS };

/* A frame number option: 0 or a usage error. */
static int frame_option(const char *name, const char *arg, uint32_t *out)
{
    char *end;
    unsigned long long v = strtoull(arg, &end, 10);
    if (end == arg || *end || arg[0] == '-' || v > UINT32_MAX)
        return cli_usage_error("decode", "--%s needs a frame count, not '%s'", name, arg);
    *out = (uint32_t)v;
    return 0;
}

/* What the decode callbacks share: the writer opens once the stream's sizes are known. */
typedef struct decode_out {
    const cli_common *c;
    cli_inputs *inputs; /* the stream: no output may be it */
    const char *in;     /* its path, for messages */
    int stream_order;   /* --stream-order: a renumbered stream's vertices as the stream has them */
    rpl_writer *w;
    rpl_mesh mesh;      /* the stream's connectivity, texture coordinates and faces, in the
                           output's vertex order (a copy: the writer needs it until its
                           commit, after the decoder is gone) */
    const uint32_t *ids; /* the input id of each stream vertex when the output is in the
                            input's order (the decoder's; only during the decode), or NULL:
                            the triangles are mapped through them, the frames come mapped
                            (cli_decode_cb.input_order) */
    int input_order;    /* the output's vertices are in the input's order */
    char *mesh_out;     /* the .obj written beside a .pc2 / .mdd output, or NULL */
    rpl_decoder_info info; /* its counts (the arrays are the decoder's: not used after it) */
    uint32_t frames;    /* written */
    /* --level K: the frames are level `level`'s (K, or the coarsest when K is beyond it) */
    uint32_t want_level, level;
    level_mesh lm;      /* level > 0: the mesh written (o->mesh borrows its triangles) */
    uint32_t mesh_changes; /* an OBJ sequence: frames whose level mesh differs from the last */
    uint32_t changed_at; /* a one-mesh output: the first frame whose level mesh differs from
                            the first frame's (0: none) ... */
    int hold;           /* ... which makes a second pass decode every frame in full and write
                           the first frame's level vertices from it (lm kept) */
    rpl_write_opts wo;  /* level > 0: the writer opens with the first frame's level mesh */
    const char *ids_path; /* --level-ids */
    uint32_t *ids0;     /* level 0 with --level-ids: the id of each output vertex */
    int ids_input;      /* the ids are the input's (else the stream's) */
} decode_out;

/* A copy of bytes from src (NULL when src is; *fail set when the allocation fails). */
static void *copy_of(const void *src, size_t bytes, int *fail)
{
    if (!src)
        return NULL;
    void *p = malloc(bytes ? bytes : 1);
    if (p)
        memcpy(p, src, bytes);
    *fail |= !p;
    return p;
}

/* o->mesh becomes the stream's mesh (info's arrays copied); with o->ids, its triangles name
 * the input's vertex ids. */
static int copy_mesh(decode_out *o, const rpl_decoder_info *info)
{
    rpl_mesh *m = &o->mesh;
    const size_t nc = 3 * (size_t)info->triangles;
    m->nverts = info->vertices;
    m->ntris = info->triangles;
    m->npolys = info->faces;
    m->nfanned = info->fanned;
    m->nuvs = info->nuvs;
    m->uv_decimals = info->uv_decimals;
    int fail = 0;
    m->tris = copy_of(info->tris, sizeof(uint32_t) * nc, &fail);
    m->uvs = copy_of(info->uvs, sizeof(float) * 2 * (size_t)info->nuvs, &fail);
    m->tri_uvs = copy_of(info->tri_uvs, sizeof(uint32_t) * nc, &fail);
    m->poly_start = copy_of(info->poly_start, info->triangles, &fail);
    if (fail || !m->tris)
        return RPL_ERR_NOMEM;
    if (o->ids)
        for (size_t k = 0; k < nc; k++)
            m->tris[k] = o->ids[m->tris[k]];
    return RPL_OK;
}

static int out_of_memory(decode_out *o, rpl_diag *d)
{
    rpl_diag_clear(d);
    snprintf(d->message, sizeof d->message, "%s: out of memory", o->c->output);
    return d->code = RPL_ERR_NOMEM;
}

static int on_info(void *user, const rpl_decoder *dec, const rpl_decoder_info *info,
                   uint32_t first, uint32_t count, rpl_diag *d)
{
    (void)dec;
    (void)first;
    decode_out *o = user;
    o->info = *info;
    o->level = o->want_level < info->levels ? o->want_level : info->levels - 1;
    o->ids_input = !info->renumbered || info->vertex_ids;
    if (info->vertex_ids && !o->stream_order) { /* back to the input's vertex order */
        o->ids = info->vertex_ids;
    } else if (info->renumbered && !info->vertex_ids && !o->c->quiet && !o->c->json) {
        fprintf(stderr, "ripple decode: %s: the stream's vertex order is the encoder's and the "
                "stream does not say the input's (encode --mesh-order renumber-nomap): "
                "written in the stream's order\n", o->in);
    }
    o->input_order = !info->renumbered || o->ids;
    rpl_write_opts *wo = &o->wo;
    memset(wo, 0, sizeof *wo);
    wo->format = RPL_FORMAT_AUTO;
    wo->force = o->c->force;
    wo->nframes = count;
    wo->frame_rate = info->frame_rate;
    wo->mesh_path = o->mesh_out;
    int st = cli_inputs_check_anim(o->inputs, o->c->output, wo, d);
    if (st < 0 || o->level > 0)
        return st; /* a level's writer opens with its first frame (--first: its block's mesh) */
    if (copy_mesh(o, info) < 0)
        return out_of_memory(o, d);
    if (o->ids_path) { /* output vertex j is input vertex j, or stream vertex j */
        if (!(o->ids0 = malloc(sizeof(uint32_t) * info->vertices)))
            return out_of_memory(o, d);
        for (uint32_t j = 0; j < info->vertices; j++)
            o->ids0[j] = !o->input_order && info->vertex_ids ? info->vertex_ids[j] : j;
    }
    return rpl_writer_open(&o->w, o->c->output, &o->mesh, wo, d);
}

/* o->mesh as the writer sees level mesh o->lm (its triangles borrowed). */
static void lend_level_mesh(decode_out *o)
{
    memset(&o->mesh, 0, sizeof o->mesh);
    o->mesh.nverts = o->lm.nverts;
    o->mesh.ntris = o->mesh.npolys = o->lm.ntris;
    o->mesh.tris = o->lm.tris;
}

/* A frame at level o->level > 0: the writer opens with the first; a block that changes the
 * level's mesh (an adaptive hierarchy) changes an OBJ sequence's mesh from that frame on (the
 * writer writes each OBJ frame with the mesh as it is then). An output that holds one mesh
 * (PC2 / MDD, the ids file) stops the pass there instead: the second pass (o->hold) delivers
 * full frames, from which the first frame's level mesh is taken. */
static int on_level_frame(decode_out *o, const rpl_decoder *dec, uint32_t index,
                          const float *xyz, rpl_diag *d)
{
    rpl_level_info li;
    int st = rpl_decoder_get_level(dec, o->level, &li);
    if (st < 0) {
        rpl_diag_clear(d);
        snprintf(d->message, sizeof d->message, "%s: frame %u: level %u: %s", o->in, index,
                 o->level, rpl_strerror(st));
        return d->code = st;
    }
    const uint32_t *map = o->info.vertex_ids;
    if (o->hold) { /* a full frame: the held mesh's vertices from it */
        if (!o->w && (st = rpl_writer_open(&o->w, o->c->output, &o->mesh, &o->wo, d)) < 0)
            return st;
        return rpl_writer_write_frame(o->w, level_mesh_pick(&o->lm, xyz, o->ids != NULL), d);
    }
    if (!o->w) {
        if (level_mesh_set(&o->lm, &li, map, o->input_order) < 0)
            return out_of_memory(o, d);
        lend_level_mesh(o);
        if ((st = rpl_writer_open(&o->w, o->c->output, &o->mesh, &o->wo, d)) < 0)
            return st;
    } else if (li.generation != o->lm.generation) {
        level_mesh nm;
        if (level_mesh_set(&nm, &li, map, o->input_order) < 0)
            return out_of_memory(o, d);
        if (level_mesh_same(&nm, &o->lm)) {
            o->lm.generation = nm.generation;
            level_mesh_free(&nm);
        } else if (o->mesh_out || o->ids_path || nm.nverts != o->lm.nverts) {
            /* one mesh for every frame: the first's, from full frames (a second pass) */
            level_mesh_free(&nm);
            o->changed_at = index;
            rpl_diag_clear(d);
            snprintf(d->message, sizeof d->message, "%s: frame %u: level %u's mesh changes",
                     o->in, index, o->level);
            return d->code = RPL_ERR_UNSUPPORTED; /* stops the pass; cmd_decode() goes on */
        } else {
            level_mesh_free(&o->lm);
            o->lm = nm;
            lend_level_mesh(o);
            o->mesh_changes++;
        }
    }
    return rpl_writer_write_frame(o->w, level_mesh_frame(&o->lm, xyz), d);
}

static int on_frame(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                    rpl_diag *d)
{
    decode_out *o = user;
    int st = o->level > 0 ? on_level_frame(o, dec, index, xyz, d)
                          : rpl_writer_write_frame(o->w, xyz, d);
    o->frames += st >= 0;
    return st;
}

/* Writes the --level-ids file (before the animation's commit: a failed commit removes it). */
static int write_ids(const decode_out *o, rpl_diag *d)
{
    const uint32_t n = o->level ? o->lm.nverts : o->info.vertices;
    char header[256];
    snprintf(header, sizeof header, "ripple decode --level %u: the %s vertex id (0-based) of "
             "each of the %u vertices of %s, in their order", o->level,
             o->ids_input ? "input" : "stream's", n, o->c->output);
    size_t len = 0;
    char *text = level_mesh_ids_text(o->level ? o->lm.ids : o->ids0, n, header, &len);
    int st = text ? rpl_write_file(o->ids_path, text, len, o->c->force, d) : RPL_ERR_NOMEM;
    free(text);
    if (st == RPL_ERR_NOMEM) {
        rpl_diag_clear(d);
        snprintf(d->message, sizeof d->message, "%s: out of memory", o->ids_path);
        d->code = st;
    }
    return st;
}

int cmd_decode(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_OPT_OUTPUT, CLI_OPT_FORCE, CLI_OPTS_BASE,
                                             CLI_DECODE_LONGOPTS,
                                             {"first", required_argument, NULL, OPT_FIRST},
                                             {"count", required_argument, NULL, OPT_COUNT},
                                             {"stream-order", no_argument, NULL,
                                              OPT_STREAM_ORDER},
                                             {"level", required_argument, NULL, OPT_LEVEL},
                                             {"level-ids", required_argument, NULL,
                                              OPT_LEVEL_IDS},
                                             {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    uint32_t first = 0, count = UINT32_MAX, level = 0;
    const char *ids_path = NULL;
    int opt, stream_order = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(decode_help, stdout);
            cli_print_memory_default(stdout);
            return EXIT_OK;
        }
        if (opt == OPT_STREAM_ORDER) {
            stream_order = 1;
            continue;
        }
        if (opt == OPT_LEVEL) {
            if (cli_parse_u32(optarg, &level) < 0)
                return cli_usage_error("decode", "--level needs a level (0, 1, ...: ripple info "
                                       "lists them), not '%s'", optarg);
            continue;
        }
        if (opt == OPT_LEVEL_IDS) {
            if (!*optarg)
                return cli_usage_error("decode", "--level-ids needs a file name");
            ids_path = optarg;
            continue;
        }
        if (opt == OPT_FIRST || opt == OPT_COUNT) {
            int bad = frame_option(opt == OPT_FIRST ? "first" : "count", optarg,
                                   opt == OPT_FIRST ? &first : &count);
            if (bad)
                return bad;
            if (opt == OPT_COUNT && count == 0)
                return cli_usage_error("decode", "--count must be at least 1");
            continue;
        }
        int k = cli_common_option(&c, "decode", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("decode", "unexpected option");
    }
    if (optind >= argc)
        return cli_usage_error("decode", "no input file");
    if (argc - optind > 1)
        return cli_usage_error("decode", "one input only (got %d)", argc - optind);
    if (!c.output)
        return cli_usage_error("decode", "no output: give -o OUT");
    const char *in = argv[optind];

    cli_inputs ins;
    memset(&ins, 0, sizeof ins);
    decode_out o;
    memset(&o, 0, sizeof o);
    o.c = &c;
    o.inputs = &ins;
    o.in = in;
    o.stream_order = stream_order;
    o.want_level = level;
    o.ids_path = ids_path;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = cli_inputs_add(&ins, in);
    if (st >= 0 && cli_cache_output(c.output) && !(o.mesh_out = cli_sibling_obj(c.output)))
        st = RPL_ERR_NOMEM;
    if (st >= 0 && ids_path) { /* before any work: not an input, an output or in place */
        if (!strcmp(ids_path, c.output) || (o.mesh_out && !strcmp(ids_path, o.mesh_out))) {
            st = d.code = RPL_ERR_INVALID_ARG;
            snprintf(d.message, sizeof d.message, "--level-ids %s: is also the animation's "
                     "output; give another file", ids_path);
        } else if ((st = cli_inputs_check(&ins, ids_path, &d)) >= 0) {
            st = rpl_output_check(ids_path, c.force, &d);
        }
    }
    rpl_decoder_params dp;
    cli_decoder_params(&c, &dp);
    dp.level = level;
    const cli_decode_cb cb = {on_info, on_frame, &o, !stream_order};
    if (st >= 0)
        st = cli_stream_decode(in, &dp, first, count, cli_stream_check_rest, &cb, &d);
    if (st == RPL_ERR_UNSUPPORTED && o.changed_at) {
        /* a level mesh that changes, into an output of one mesh: the first frame's level
         * mesh over every frame, its vertices taken from full decodes (exactly their level
         * positions: they are even below the level) */
        rpl_writer_abort(&o.w);
        o.hold = 1;
        o.frames = 0;
        dp.level = 0;
        rpl_diag_clear(&d);
        st = cli_stream_decode(in, &dp, first, count, cli_stream_check_rest, &cb, &d);
    }
    int ids_written = 0;
    if (st >= 0 && ids_path)
        ids_written = (st = write_ids(&o, &d)) >= 0;
    if (st >= 0)
        st = rpl_writer_commit(&o.w, &d); /* the writer checks the frame count again */
    if (st < 0 && ids_written)
        remove(ids_path); /* no half output: the ids go with the animation */
    rpl_writer_abort(&o.w);
    const uint32_t nv = o.level ? o.lm.nverts : o.info.vertices;
    const uint32_t nt = o.level ? o.lm.ntris : o.info.triangles;
    if (o.level > 0)
        o.mesh.tris = NULL; /* the level mesh's */
    rpl_mesh_free(&o.mesh);
    level_mesh_free(&o.lm);
    free(o.ids0);
    cli_inputs_free(&ins);
    if (st < 0) {
        free(o.mesh_out);
        return cli_report("decode", st, &d);
    }
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        json_string(&j, "input", in);
        json_string(&j, "output", c.output);
        if (o.mesh_out)
            json_string(&j, "mesh", o.mesh_out);
        json_uint(&j, "vertices", nv);
        json_uint(&j, "triangles", nt);
        json_uint(&j, "frames", o.frames);
        json_uint(&j, "faces", o.level ? nt : o.info.faces);
        json_uint(&j, "uvs", o.level ? 0 : o.info.nuvs);
        json_uint(&j, "level", o.level);
        json_uint(&j, "levels", o.info.levels);
        json_uint(&j, "stream_vertices", o.info.vertices);
        json_uint(&j, "mesh_changes", o.mesh_changes);
        json_uint(&j, "held_from", o.changed_at);
        if (ids_path)
            json_string(&j, "level_ids", ids_path);
        json_bool(&j, "renumbered", o.info.renumbered);
        json_bool(&j, "input_order", o.input_order);
        json_end(&j);
    } else if (!c.quiet) {
        fprintf(stderr, "ripple decode: %s -> %s: %u frames of %u vertices", in, c.output,
                o.frames, nv);
        if (o.level || level)
            fprintf(stderr, " (level %u of 0..%u%s, %u triangles%s)", o.level,
                    o.info.levels - 1, level > o.level ? ": the coarsest" : "", nt,
                    o.mesh_changes ? ", the mesh changing with the blocks" : "");
        if (o.changed_at)
            fprintf(stderr, " (frame %u's level mesh held over every frame: the stream's "
                    "changes at frame %u; decoded in full)", first, o.changed_at);
        if (o.mesh_out)
            fprintf(stderr, " (connectivity in %s)", o.mesh_out);
        if (ids_path)
            fprintf(stderr, " (vertex ids in %s)", ids_path);
        fprintf(stderr, "\n");
    }
    free(o.mesh_out);
    return EXIT_OK;
}
