/* ripple info: counts, topology report and extent of animations. Reads every frame, so it
 * also validates the whole file (NaN / Inf, truncation, mismatched sequence frames). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "json.h"
#include "options.h"
#include "progress.h"
#include "stream_info.h"

static const char info_help[] =
    "usage: ripple info [OPTIONS] FILE...\n"
    "\n"
    "Prints, for each animation: format, vertices, triangles (and how many polygons were\n"
    "fan-triangulated), frames, the topology report (edges, boundary loops, components, Euler\n"
    "characteristic, non-manifold edges and vertices, inconsistently oriented edges, degenerate\n"
    "and duplicate triangles, unreferenced and coincident vertices) and the bounding box of\n"
    "all frames. Every frame is read and checked.\n"
    "\n"
    "For a .rpl stream (recognised by its first bytes): format version, counts (with the\n"
    "input's faces and how many were fan-triangulated, texture coordinates, and whether the\n"
    "vertex and triangle order are the input's), frame rate, blocks and keyframes, size, bpvf\n"
    "and its split into mesh / hierarchy / coefficients, the memory its decoder needs, and\n"
    "the chunks. Every chunk's checksum is verified and every frame is decoded: a stream the\n"
    "decoder does not finish cleanly (damaged, cut, with bytes after its end, or over a\n"
    "limit) is bad input (exit 1).\n"
    "\n"
    "options:\n" CLI_HELP_MESH CLI_HELP_BASE CLI_DECODE_HELP;

typedef struct info_result {
    int is_stream; /* a .rpl stream: only `stream` is filled */
    stream_info stream;
    rpl_anim_info info;
    rpl_mesh_report rep;
    uint32_t npolys, nfanned, nuvs;
    int has_uvs;
    double lo[3], hi[3], diag;
} info_result;

static int gather(const char *path, const cli_common *c, info_result *out, rpl_diag *d)
{
    rpl_read_opts ro = cli_read_opts(c);
    rpl_reader *r = NULL;
    int st = rpl_reader_open(&r, path, &ro, d);
    if (st < 0)
        return st;
    const rpl_mesh *m = rpl_reader_mesh(r);
    rpl_reader_info(r, &out->info);
    out->npolys = m->npolys;
    out->nfanned = m->nfanned;
    out->nuvs = m->nuvs;
    out->has_uvs = m->tri_uvs != NULL;
    float *xyz = malloc(sizeof(float) * 3 * (size_t)(m->nverts ? m->nverts : 1));
    float *first = malloc(sizeof(float) * 3 * (size_t)(m->nverts ? m->nverts : 1));
    if (!xyz || !first) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    for (int k = 0; k < 3; k++) {
        out->lo[k] = DBL_MAX;
        out->hi[k] = -DBL_MAX;
    }
    cli_progress pr;
    double t0 = cli_now();
    progress_begin(&pr, "info", out->info.nframes, c->quiet);
    uint32_t f = 0;
    while ((st = rpl_reader_read_frame(r, xyz, d)) == RPL_OK) {
        if (f == 0)
            memcpy(first, xyz, sizeof(float) * 3 * m->nverts);
        for (uint32_t v = 0; v < m->nverts; v++)
            for (int k = 0; k < 3; k++) {
                double x = xyz[3 * v + k];
                if (x < out->lo[k])
                    out->lo[k] = x;
                if (x > out->hi[k])
                    out->hi[k] = x;
            }
        progress_update(&pr, ++f);
    }
    progress_end(&pr);
    if (st < 0)
        goto done;
    st = rpl_mesh_analyze(m->tris, m->ntris, m->nverts, f ? first : NULL, &out->rep);
    if (st < 0) {
        d->code = st;
        snprintf(d->message, sizeof d->message, "%s: topology analysis failed: %s", path,
                 rpl_strerror(st));
        goto done;
    }
    double s = 0;
    for (int k = 0; k < 3; k++) {
        if (!f)
            out->lo[k] = out->hi[k] = 0;
        s += (out->hi[k] - out->lo[k]) * (out->hi[k] - out->lo[k]);
    }
    out->diag = sqrt(s);
    if (c->verbose)
        fprintf(stderr, "ripple info: %s: %u frames read and analysed in %.3f s\n", path, f,
                cli_now() - t0);
    st = RPL_OK;
done:
    free(xyz);
    free(first);
    rpl_reader_close(&r);
    return st;
}

static void print_text(const char *path, const info_result *x)
{
    const rpl_mesh_report *r = &x->rep;
    printf("%s\n", path);
    printf("  format        %s", rpl_format_name(x->info.format));
    if (x->info.format == RPL_FORMAT_OBJ && x->info.nfiles > 1)
        printf(" sequence (%u files)", x->info.nfiles);
    if (x->info.format != RPL_FORMAT_OBJ || x->info.nfiles > 1)
        printf(", connectivity from %s", x->info.mesh_path);
    printf("\n");
    printf("  vertices      %u\n", r->vertices);
    printf("  triangles     %u", r->triangles);
    if (x->nfanned)
        printf(" (%u faces; %u polygons of more than 3 sides fan-triangulated)", x->npolys,
               x->nfanned);
    printf("\n");
    printf("  frames        %u", x->info.nframes);
    if (x->info.frame_rate > 0)
        printf(" at %g fps", x->info.frame_rate);
    if (x->info.mdd_rest_frame)
        printf(" (MDD rest frame skipped)");
    printf("\n");
    if (x->has_uvs)
        printf("  uvs           %u texture coordinates\n", x->nuvs);
    printf("  edges         %u (%u boundary)\n", r->edges, r->boundary_edges);
    printf("  boundary      %u loop%s\n", r->boundary_loops, r->boundary_loops == 1 ? "" : "s");
    printf("  components    %u\n", r->components);
    printf("  euler         %lld\n", (long long)r->euler);
    printf("  non-manifold  %u edges, %u vertices\n", r->nonmanifold_edges,
           r->nonmanifold_vertices);
    printf("  orientation   %u inconsistent edges\n", r->inconsistent_edges);
    printf("  triangles     %u degenerate, %u duplicate\n", r->degenerate_triangles,
           r->duplicate_triangles);
    printf("  vertices      %u unreferenced, %u coincident (frame 0)\n",
           r->unreferenced_vertices, r->coincident_vertices);
    printf("  bbox          [%.6g %.6g %.6g] .. [%.6g %.6g %.6g], diagonal %.6g\n", x->lo[0],
           x->lo[1], x->lo[2], x->hi[0], x->hi[1], x->hi[2], x->diag);
}

static void print_json(json_out *j, const char *path, const info_result *x)
{
    if (x->is_stream) {
        stream_info_print_json(j, path, &x->stream);
        return;
    }
    const rpl_mesh_report *r = &x->rep;
    json_string(j, "file", path);
    json_string(j, "format", rpl_format_name(x->info.format));
    json_string(j, "mesh", x->info.mesh_path);
    json_uint(j, "files", x->info.nfiles);
    json_uint(j, "vertices", r->vertices);
    json_uint(j, "triangles", r->triangles);
    json_uint(j, "faces", x->npolys);
    json_uint(j, "fan_triangulated", x->nfanned);
    json_uint(j, "frames", x->info.nframes);
    json_double(j, "frame_rate", x->info.frame_rate);
    json_bool(j, "mdd_rest_frame", x->info.mdd_rest_frame);
    json_uint(j, "uvs", x->has_uvs ? x->nuvs : 0);
    json_uint(j, "edges", r->edges);
    json_uint(j, "boundary_edges", r->boundary_edges);
    json_uint(j, "boundary_loops", r->boundary_loops);
    json_uint(j, "components", r->components);
    json_int(j, "euler", r->euler);
    json_uint(j, "nonmanifold_edges", r->nonmanifold_edges);
    json_uint(j, "nonmanifold_vertices", r->nonmanifold_vertices);
    json_uint(j, "inconsistent_edges", r->inconsistent_edges);
    json_uint(j, "degenerate_triangles", r->degenerate_triangles);
    json_uint(j, "duplicate_triangles", r->duplicate_triangles);
    json_uint(j, "unreferenced_vertices", r->unreferenced_vertices);
    json_uint(j, "coincident_vertices", r->coincident_vertices);
    json_double_array(j, "bbox_min", x->lo, 3);
    json_double_array(j, "bbox_max", x->hi, 3);
    json_double(j, "bbox_diagonal", x->diag);
}

int cmd_info(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_OPT_MESH, CLI_OPTS_BASE, CLI_DECODE_LONGOPTS,
                                             {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    int opt;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_SHORTOPTS_READ_ONLY, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(info_help, stdout);
            cli_print_memory_default(stdout);
            return EXIT_OK;
        }
        int k = cli_common_option(&c, "info", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("info", "unexpected option");
    }
    if (optind >= argc)
        return cli_usage_error("info", "no input file");
    int nfiles = argc - optind, worst = EXIT_OK;
    info_result *res = calloc((size_t)nfiles, sizeof *res);
    int *ok = calloc((size_t)nfiles, sizeof *ok);
    if (!res || !ok) {
        free(res);
        free(ok);
        return cli_report("info", RPL_ERR_NOMEM, NULL);
    }
    for (int i = 0; i < nfiles; i++) {
        rpl_diag d;
        rpl_diag_clear(&d);
        const char *path = argv[optind + i];
        res[i].is_stream = stream_info_is_stream(path);
        int st = res[i].is_stream ? stream_info_gather(path, &c, &res[i].stream, &d)
                                  : gather(path, &c, &res[i], &d);
        if (st < 0) {
            int e = cli_report("info", st, &d);
            if (worst == EXIT_OK || e > worst)
                worst = e;
            continue;
        }
        ok[i] = 1;
        if (!c.json && !c.quiet) {
            if (res[i].is_stream)
                stream_info_print_text(path, &res[i].stream);
            else
                print_text(path, &res[i]);
        }
    }
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        if (nfiles == 1 && ok[0]) {
            print_json(&j, argv[optind], &res[0]);
        } else {
            json_key_array(&j, "files");
            for (int i = 0; i < nfiles; i++)
                if (ok[i]) {
                    json_object_in_array(&j);
                    print_json(&j, argv[optind + i], &res[i]);
                    json_close_object(&j);
                }
            json_close_array(&j);
        }
        json_end(&j);
    }
    free(res);
    free(ok);
    return worst;
}
