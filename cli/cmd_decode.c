/* ripple decode: a .rpl stream to an animation, streamed through the decoder
 * (include/ripple/decoder.h) and written frame by frame. */
#include <stdlib.h>
#include <string.h>

#include "inputs.h"
#include "json.h"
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
    "Texture coordinates and polygons travel when the input had them: an OBJ output gets its\n"
    "vt lines and faces back; MDD output gets the frame rate.\n";

enum { OPT_FIRST = OPT_FIRST_LOCAL, OPT_COUNT, OPT_STREAM_ORDER };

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

static int on_info(void *user, const rpl_decoder_info *info, uint32_t first, uint32_t count,
                   rpl_diag *d)
{
    (void)first;
    decode_out *o = user;
    o->info = *info;
    if (info->vertex_ids && !o->stream_order) { /* back to the input's vertex order */
        o->ids = info->vertex_ids;
    } else if (info->renumbered && !info->vertex_ids && !o->c->quiet && !o->c->json) {
        fprintf(stderr, "ripple decode: %s: the stream's vertex order is the encoder's and the "
                "stream does not say the input's (encode --mesh-order renumber-nomap): "
                "written in the stream's order\n", o->in);
    }
    o->input_order = !info->renumbered || o->ids;
    if (copy_mesh(o, info) < 0) {
        snprintf(d->message, sizeof d->message, "%s: out of memory", o->c->output);
        return d->code = RPL_ERR_NOMEM;
    }
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.format = RPL_FORMAT_AUTO;
    wo.force = o->c->force;
    wo.nframes = count;
    wo.frame_rate = info->frame_rate;
    wo.mesh_path = o->mesh_out;
    int st = cli_inputs_check_anim(o->inputs, o->c->output, &wo, d);
    return st < 0 ? st : rpl_writer_open(&o->w, o->c->output, &o->mesh, &wo, d);
}

static int on_frame(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                    rpl_diag *d)
{
    (void)dec;
    (void)index;
    decode_out *o = user;
    int st = rpl_writer_write_frame(o->w, xyz, d);
    o->frames += st >= 0;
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
                                             {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    uint32_t first = 0, count = UINT32_MAX;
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
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = cli_inputs_add(&ins, in);
    if (st >= 0 && cli_cache_output(c.output) && !(o.mesh_out = cli_sibling_obj(c.output)))
        st = RPL_ERR_NOMEM;
    rpl_decoder_params dp;
    cli_decoder_params(&c, &dp);
    const cli_decode_cb cb = {on_info, on_frame, &o, !stream_order};
    if (st >= 0)
        st = cli_stream_decode(in, &dp, first, count, cli_stream_check_rest, &cb, &d);
    if (st >= 0)
        st = rpl_writer_commit(&o.w, &d); /* the writer checks the frame count again */
    rpl_writer_abort(&o.w);
    rpl_mesh_free(&o.mesh);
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
        json_uint(&j, "vertices", o.info.vertices);
        json_uint(&j, "triangles", o.info.triangles);
        json_uint(&j, "frames", o.frames);
        json_uint(&j, "faces", o.info.faces);
        json_uint(&j, "uvs", o.info.nuvs);
        json_bool(&j, "renumbered", o.info.renumbered);
        json_bool(&j, "input_order", o.input_order);
        json_end(&j);
    } else if (!c.quiet) {
        fprintf(stderr, "ripple decode: %s -> %s: %u frames of %u vertices", in, c.output,
                o.frames, o.info.vertices);
        if (o.mesh_out)
            fprintf(stderr, " (connectivity in %s)", o.mesh_out);
        fprintf(stderr, "\n");
    }
    free(o.mesh_out);
    return EXIT_OK;
}
