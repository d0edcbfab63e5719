/* ripple decode: a .rpl stream to an animation, streamed through the decoder
 * (include/ripple/decoder.h) and written frame by frame. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "feed.h"
#include "json.h"
#include "options.h"

static const char decode_help[] =
    "usage: ripple decode [OPTIONS] IN.rpl -o OUT\n"
    "\n"
    "Decodes a .rpl stream frame by frame. OUT as for ripple convert: a .pc2 or .mdd file (its\n"
    "connectivity is written beside it as the .obj of the same base name), a .obj file for a\n"
    "one-frame animation, or a printf pattern / existing folder for an OBJ sequence. Outputs\n"
    "are written to temporary files and renamed when complete; existing outputs are kept\n"
    "unless --force.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP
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

int cmd_decode(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_COMMON_LONGOPTS,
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

    rpl_diag d;
    rpl_diag_clear(&d);
    FILE *f = fopen(in, "rb");
    if (!f) {
        snprintf(d.message, sizeof d.message, "%s: cannot open", in);
        d.code = RPL_ERR_IO;
        return cli_report("decode", RPL_ERR_IO, &d);
    }
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    dp.max_vertices = c.limits.max_vertices ? c.limits.max_vertices : dp.max_vertices;
    dp.max_triangles = c.limits.max_triangles ? c.limits.max_triangles : dp.max_triangles;
    dp.max_frames = c.limits.max_frames ? c.limits.max_frames : dp.max_frames;
    rpl_decoder *dec = NULL;
    int st = rpl_decoder_create(&dec, &dp);
    if (st < 0) {
        fclose(f);
        return cli_report("decode", st, NULL);
    }
    static uint8_t buf[1 << 16];
    rpl_in_buffer ib = {buf, 0, 0};
    float *xyz = NULL, *remapped = NULL; /* remapped: xyz in the input's vertex order */
    uint32_t *tris_in = NULL;            /* the triangles in the input's vertex ids */
    size_t cap = 0;
    rpl_writer *w = NULL;
    rpl_mesh mesh;
    memset(&mesh, 0, sizeof mesh);
    rpl_decoder_info info;
    memset(&info, 0, sizeof info);
    char *mesh_out = NULL;
    int mesh_written = 0, stream_error = 0;
    uint32_t nframes = 0;
    for (;;) {
        if (!xyz && rpl_decoder_get_info(dec, &info) == RPL_OK) {
            cap = sizeof(float) * 3 * (size_t)info.vertices;
            xyz = malloc(cap);
            if (!xyz) {
                st = RPL_ERR_NOMEM;
                break;
            }
            /* borrowed from the decoder, never freed here */
            mesh.nverts = info.vertices;
            mesh.ntris = info.triangles;
            mesh.tris = (uint32_t *)info.tris;
            mesh.npolys = info.faces;
            mesh.nfanned = info.fanned;
            mesh.poly_start = (uint8_t *)info.poly_start;
            mesh.nuvs = info.nuvs;
            mesh.uvs = (float *)info.uvs;
            mesh.tri_uvs = (uint32_t *)info.tri_uvs;
            mesh.uv_decimals = info.uv_decimals;
            if (info.vertex_ids && !stream_order) { /* back to the input's vertex order */
                remapped = malloc(cap);
                tris_in = malloc(sizeof(uint32_t) * 3 * (size_t)info.triangles + 1);
                if (!remapped || !tris_in) {
                    st = RPL_ERR_NOMEM;
                    break;
                }
                for (size_t k = 0; k < 3 * (size_t)info.triangles; k++)
                    tris_in[k] = info.vertex_ids[info.tris[k]];
                mesh.tris = tris_in;
            } else if (info.renumbered && !c.quiet && !c.json) {
                fprintf(stderr, "ripple decode: %s: the stream's vertex order is the encoder's "
                        "and the stream does not say the input's (encode --mesh-order "
                        "renumber-nomap): written in the stream's order\n", in);
            }
            if (first >= info.frames) {
                snprintf(d.message, sizeof d.message, "%s: --first %u, but the stream has %u frames",
                         in, first, info.frames);
                d.code = RPL_ERR_RANGE;
                st = RPL_ERR_RANGE;
                break;
            }
            if (count > info.frames - first)
                count = info.frames - first;
            if (first > 0) {
                uint64_t off = 0;
                st = rpl_decoder_seek(dec, first, &off);
                if (st == RPL_OK && fseeko(f, (off_t)off, SEEK_SET) != 0)
                    st = RPL_ERR_IO;
                if (st < 0) {
                    snprintf(d.message, sizeof d.message, "%s: cannot seek to frame %u", in, first);
                    d.code = st;
                    break;
                }
                ib.pos = ib.size = 0;
            }
            rpl_write_opts wo;
            memset(&wo, 0, sizeof wo);
            wo.format = RPL_FORMAT_AUTO;
            wo.force = c.force;
            wo.nframes = count;
            wo.frame_rate = info.frame_rate;
            st = rpl_writer_open(&w, c.output, &mesh, &wo, &d);
            if (st < 0)
                break;
            if (cli_has_ext(c.output, ".pc2") || cli_has_ext(c.output, ".mdd")) {
                mesh_out = cli_sibling_obj(c.output);
                if (!mesh_out) {
                    st = RPL_ERR_NOMEM;
                    break;
                }
            }
        }
        st = rpl_decoder_decode_frame(dec, xyz, 3 * sizeof(float), cap);
        if (st == RPL_OK) {
            const float *out = xyz;
            if (remapped) {
                for (uint32_t v = 0; v < info.vertices; v++)
                    memcpy(remapped + 3 * (size_t)info.vertex_ids[v], xyz + 3 * (size_t)v,
                           3 * sizeof(float));
                out = remapped;
            }
            if (nframes == 0 && mesh_out) {
                st = rpl_obj_write_mesh(mesh_out, &mesh, out, c.force, &d);
                if (st < 0)
                    break;
                mesh_written = 1;
            }
            st = rpl_writer_write_frame(w, out, &d);
            if (st < 0)
                break;
            if (++nframes == count) {
                st = RPL_END; /* the rest of the stream is not read */
                break;
            }
            continue;
        }
        if (st == RPL_END)
            break;
        if (st < 0) {
            stream_error = 1;
            break;
        }
        st = cli_feed(dec, f, buf, sizeof buf, &ib, &stream_error);
        if (st == RPL_END)
            stream_error = 1; /* as before the helper; TODO: a failed commit then reports
                                 the decoder's (empty) message instead of the writer's */
        if (st != RPL_OK)
            break;
    }
    fclose(f);
    if (st == RPL_END && !w)
        st = RPL_ERR_FORMAT; /* cannot happen: END needs MESH, HIER, BLCK */
    if (st == RPL_END)
        st = rpl_writer_commit(&w, &d);
    if (st < 0 && st != RPL_END) {
        if (stream_error) {
            rpl_diag_clear(&d);
            d.code = st;
            d.byte = rpl_decoder_error_offset(dec);
            snprintf(d.message, sizeof d.message, "%s: %s (%s)", in,
                     rpl_decoder_error_message(dec), rpl_strerror(st));
        }
        rpl_writer_abort(&w);
        if (mesh_written)
            remove(mesh_out);
        free(mesh_out);
        free(xyz);
        free(remapped);
        free(tris_in);
        rpl_decoder_destroy(&dec);
        return cli_report("decode", st, &d);
    }
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        json_string(&j, "input", in);
        json_string(&j, "output", c.output);
        if (mesh_out)
            json_string(&j, "mesh", mesh_out);
        json_uint(&j, "vertices", info.vertices);
        json_uint(&j, "triangles", info.triangles);
        json_uint(&j, "frames", nframes);
        json_uint(&j, "faces", info.faces);
        json_uint(&j, "uvs", info.nuvs);
        json_bool(&j, "renumbered", info.renumbered);
        json_bool(&j, "input_order", !info.renumbered || (info.vertex_ids && !stream_order));
        json_end(&j);
    } else if (!c.quiet) {
        fprintf(stderr, "ripple decode: %s -> %s: %u frames of %u vertices", in, c.output,
                nframes, info.vertices);
        if (mesh_out)
            fprintf(stderr, " (connectivity in %s)", mesh_out);
        fprintf(stderr, "\n");
    }
    free(mesh_out);
    free(xyz);
    free(remapped);
    free(tris_in);
    rpl_decoder_destroy(&dec);
    return EXIT_OK;
}
