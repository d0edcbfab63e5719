/* ripple eval: rate and error of a decoded animation against its original. Streams: the
 * original is read twice (pass 1 measures it alone), the decoded animation once: an
 * animation file, or a .rpl stream decoded frame by frame through the library. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "common/trisets.h"
#include "io/atomic.h"
#include "json.h"
#include "options.h"
#include "progress.h"
#include "stream_info.h"
#include "stream_read.h"

static const char eval_help[] =
    "usage: ripple eval [OPTIONS] ORIGINAL DECODED\n"
    "\n"
    "Compares DECODED with ORIGINAL (same vertex count, frame count, vertex order and\n"
    "triangles) and prints: RMS and maximum error relative to the bounding-box diagonal of\n"
    "the whole original sequence, the KG error (percent), the mean / RMS / 95th-percentile\n"
    "angle between area-weighted vertex normals (degrees), STED and its spatial and temporal\n"
    "parts, and the rate in bits per vertex per frame when the compressed size is known.\n"
    "DECODED may be a ripple stream (.rpl): it is then decoded frame by frame through the\n"
    "library (every frame, its END, nothing after it) and its file size gives the rate.\n"
    "Definitions: docs/metrics.md.\n"
    "\n"
    "options:\n" CLI_HELP_MESH CLI_HELP_FORCE CLI_HELP_BASE CLI_DECODE_HELP
    "  --bytes N           the compressed size in bytes, for bpvf = 8 N / (vertices frames)\n"
    "  --stream FILE       the compressed stream (.rpl); its file size gives bpvf\n"
    "  --per-frame F.csv   also write the errors of every frame, one row each:\n"
    "                      frame,rms,max_error,max_error_abs,kg,normal_mean_deg,\n"
    "                      normal_rms_deg,normal_count,sted_s,sted_t (relative to the\n"
    "                      sequence's diagonal; kg against the frame's own spread)\n";

enum { OPT_BYTES = OPT_FIRST_LOCAL, OPT_STREAM, OPT_PER_FRAME };

typedef struct eval_state {
    const char *opath, *dpath;
    const char *per_frame_path; /* --per-frame, or NULL */
    rpl_reader *orig, *dec; /* dec: an animation file as the decoded side (else a .rpl
                               stream, decoded through cli_stream_decode()) */
    const rpl_mesh *mo;
    rpl_anim_info io;
    int quiet;
    float *a, *b;
    rpl_metrics *m;
    rpl_tmpfile per_frame;
    cli_progress pr;
    uint64_t done;
    double t0, t1; /* the start, the end of pass 1 */
} eval_state;

static void eval_free(eval_state *s)
{
    rpl_reader_close(&s->orig);
    rpl_reader_close(&s->dec);
    rpl_metrics_destroy(&s->m);
    rpl_tmp_discard(&s->per_frame);
    free(s->a);
    free(s->b);
}

static const char per_frame_head[] = "frame,rms,max_error,max_error_abs,kg,normal_mean_deg,"
                                     "normal_rms_deg,normal_count,sted_s,sted_t\n";

static void per_frame_row(FILE *f, const rpl_metrics_frame *r)
{
    fprintf(f, "%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%llu,%.9g,%.9g\n", r->frame, r->rms,
            r->max_error, r->max_error_abs, r->kg, r->normal_mean_deg, r->normal_rms_deg,
            (unsigned long long)r->normal_count, r->sted_s, r->sted_t);
}

/* The decoded animation must describe the same mesh: same counts, the same triangles. The
 * triangle order and each triangle's first corner may differ (a stream that let them go,
 * encode --mesh-order vertices or auto, the default); the winding may not. The metrics use
 * the original's triangles, so the numbers do not depend on the order. same_ids: the two
 * sides number their vertices alike (not a renumbered stream, whose triangles are not
 * compared). */
static int check_same_mesh(const char *orig_path, const char *dec_path, const rpl_mesh *mo,
                           const rpl_mesh *md, const rpl_anim_info *io, const rpl_anim_info *id,
                           int same_ids, rpl_diag *d)
{
    d->code = RPL_ERR_MISMATCH;
    if (mo->nverts != md->nverts) {
        snprintf(d->message, sizeof d->message, "%s has %u vertices, %s has %u", dec_path,
                 md->nverts, orig_path, mo->nverts);
        return RPL_ERR_MISMATCH;
    }
    if (io->nframes != id->nframes) {
        snprintf(d->message, sizeof d->message, "%s has %u frames, %s has %u", dec_path,
                 id->nframes, orig_path, io->nframes);
        return RPL_ERR_MISMATCH;
    }
    if (mo->ntris != md->ntris) {
        snprintf(d->message, sizeof d->message, "%s has %u triangles, %s has %u", dec_path,
                 md->ntris, orig_path, mo->ntris);
        return RPL_ERR_MISMATCH;
    }
    uint32_t t = 0;
    const int same = same_ids ? rpl_tris_same_set(mo->tris, md->tris, mo->ntris, &t) : 1;
    if (same < 0) {
        d->code = same;
        snprintf(d->message, sizeof d->message, "out of memory comparing the triangles");
        return same;
    }
    if (!same) {
        if (t < md->ntris)
            snprintf(d->message, sizeof d->message,
                     "%s: triangle %u (%u %u %u) is not a triangle of %s (in any order or "
                     "rotation, the same winding): the connectivity differs",
                     dec_path, t, md->tris[3 * (size_t)t], md->tris[3 * (size_t)t + 1],
                     md->tris[3 * (size_t)t + 2], orig_path);
        else
            snprintf(d->message, sizeof d->message,
                     "%s lists some triangle of %s more often than %s does: the "
                     "connectivity differs",
                     dec_path, orig_path, orig_path);
        return RPL_ERR_MISMATCH;
    }
    d->code = 0;
    return RPL_OK;
}

/* Once both sides' meshes agree: the frame buffers, the metrics, the --per-frame file, and
 * pass 1 (the original alone, then rewound for pass 2). */
static int start(eval_state *s, rpl_diag *d)
{
    size_t n = 3 * (size_t)(s->mo->nverts ? s->mo->nverts : 1);
    s->a = malloc(n * sizeof(float));
    s->b = malloc(n * sizeof(float));
    int st = s->a && s->b ? rpl_metrics_create(&s->m, s->mo, 0) : RPL_ERR_NOMEM;
    if (st >= 0 && s->per_frame_path) {
        st = rpl_tmp_open(&s->per_frame, s->per_frame_path, d);
        if (st >= 0)
            fputs(per_frame_head, s->per_frame.f);
    }
    progress_begin(&s->pr, "eval", 2 * (uint64_t)s->io.nframes, s->quiet);
    s->t0 = s->t1 = cli_now();
    while (st >= 0 && (st = rpl_reader_read_frame(s->orig, s->a, d)) == RPL_OK) {
        st = rpl_metrics_add_reference(s->m, s->a);
        progress_update(&s->pr, ++s->done);
    }
    if (st == RPL_END) {
        s->t1 = cli_now();
        st = rpl_reader_rewind(s->orig, d);
    }
    return st;
}

/* Pass 2, one frame: the original's next frame against the decoded one (b). */
static int compare_frame(eval_state *s, const float *b, rpl_diag *d)
{
    int st = rpl_reader_read_frame(s->orig, s->a, d);
    if (st == RPL_END) {
        st = d->code = RPL_ERR_MISMATCH;
        snprintf(d->message, sizeof d->message, "%s has more frames than %s", s->dpath,
                 s->opath);
    }
    if (st == RPL_OK)
        st = rpl_metrics_add_frame(s->m, s->a, b);
    if (st == RPL_OK && s->per_frame.f) {
        rpl_metrics_frame fr;
        rpl_metrics_frame_result(s->m, &fr);
        per_frame_row(s->per_frame.f, &fr);
    }
    progress_update(&s->pr, ++s->done);
    return st;
}

/* A .rpl as the decoded side (cli_decode_cb): its mesh against the original's, then pass 1
 * before the stream's first frame. Frames come in the input's order (input_order). */
static int on_stream_info(void *user, const rpl_decoder *dec, const rpl_decoder_info *di, uint32_t first,
                          uint32_t count, rpl_diag *d)
{
    (void)dec;
    (void)first;
    (void)count;
    eval_state *s = user;
    if (di->renumbered && !di->vertex_ids) {
        rpl_diag_clear(d);
        d->code = RPL_ERR_UNSUPPORTED;
        snprintf(d->message, sizeof d->message,
                 "%s: the stream renumbers the vertices and does not carry their input ids: its "
                 "frames cannot be compared with the input's",
                 s->dpath);
        return RPL_ERR_UNSUPPORTED;
    }
    rpl_mesh md;
    memset(&md, 0, sizeof md);
    md.nverts = di->vertices;
    md.ntris = di->triangles;
    md.tris = (uint32_t *)di->tris;
    rpl_anim_info id;
    memset(&id, 0, sizeof id);
    id.nframes = di->frames;
    int st = check_same_mesh(s->opath, s->dpath, s->mo, &md, &s->io, &id, !di->renumbered, d);
    return st < 0 ? st : start(s, d);
}

static int on_stream_frame(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                           rpl_diag *d)
{
    (void)dec;
    (void)index;
    return compare_frame(user, xyz, d);
}

static void print_text(const char *o, const char *dpath, const rpl_metrics_result *r,
                       int have_bytes, uint64_t bytes)
{
    printf("%s vs %s: %u frames of %u vertices\n", dpath, o, r->frames, r->vertices);
    printf("  rms error     %.6e of the diagonal (%.6g)\n", r->rms, r->diagonal);
    printf("  max error     %.6e of the diagonal (%.6g absolute)\n", r->max_error,
           r->max_error_abs);
    printf("  KG error      %.6g %%\n", r->kg);
    printf("  normal error  mean %.6g deg, rms %.6g deg, p95 %.6g deg (%llu vertex-frames, "
           "%llu degenerate)\n",
           r->normal_mean_deg, r->normal_rms_deg, r->normal_p95_deg,
           (unsigned long long)r->normal_count, (unsigned long long)r->normal_degenerate);
    printf("  STED          %.6g (spatial %.6g, temporal %.6g)\n", r->sted, r->sted_s,
           r->sted_t);
    if (have_bytes)
        printf("  rate          %.6g bpvf (%llu bytes)\n", rpl_bpvf(bytes, r->vertices, r->frames),
               (unsigned long long)bytes);
}

static void print_json(const char *o, const char *dpath, const rpl_metrics_result *r,
                       int have_bytes, uint64_t bytes)
{
    json_out j;
    json_begin(&j, stdout);
    json_string(&j, "original", o);
    json_string(&j, "decoded", dpath);
    json_uint(&j, "frames", r->frames);
    json_uint(&j, "vertices", r->vertices);
    json_double(&j, "diagonal", r->diagonal);
    json_double(&j, "rms", r->rms);
    json_double(&j, "max_error", r->max_error);
    json_double(&j, "max_error_abs", r->max_error_abs);
    json_double(&j, "kg", r->kg);
    json_double(&j, "normal_mean_deg", r->normal_mean_deg);
    json_double(&j, "normal_rms_deg", r->normal_rms_deg);
    json_double(&j, "normal_p95_deg", r->normal_p95_deg);
    json_uint(&j, "normal_count", r->normal_count);
    json_uint(&j, "normal_degenerate", r->normal_degenerate);
    json_double(&j, "sted", r->sted);
    json_double(&j, "sted_s", r->sted_s);
    json_double(&j, "sted_t", r->sted_t);
    if (have_bytes) {
        json_uint(&j, "bytes", bytes);
        json_double(&j, "bpvf", rpl_bpvf(bytes, r->vertices, r->frames));
    }
    json_end(&j);
}

int cmd_eval(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_OPT_MESH,
        CLI_OPT_FORCE,
        CLI_OPTS_BASE,
        {"bytes", required_argument, NULL, OPT_BYTES},
        {"stream", required_argument, NULL, OPT_STREAM},
        {"per-frame", required_argument, NULL, OPT_PER_FRAME},
        CLI_DECODE_LONGOPTS,
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    int opt, have_bytes = 0;
    uint64_t bytes = 0;
    const char *stream = NULL, *per_frame = NULL;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_SHORTOPTS_NO_OUTPUT, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(eval_help, stdout);
            cli_print_memory_default(stdout);
            return EXIT_OK;
        }
        if (opt == OPT_BYTES) {
            if (cli_parse_u64(optarg, &bytes))
                return cli_usage_error("eval", "--bytes needs a byte count, not '%s'", optarg);
            have_bytes = 1;
            continue;
        }
        if (opt == OPT_STREAM) {
            stream = optarg;
            continue;
        }
        if (opt == OPT_PER_FRAME) {
            per_frame = optarg;
            continue;
        }
        int k = cli_common_option(&c, "eval", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("eval", "unexpected option");
    }
    if (argc - optind != 2)
        return cli_usage_error("eval", "needs ORIGINAL and DECODED (got %d file%s)",
                               argc - optind, argc - optind == 1 ? "" : "s");
    if (have_bytes && stream)
        return cli_usage_error("eval", "give --bytes or --stream, not both");
    const char *opath = argv[optind], *dpath = argv[optind + 1];
    if (per_frame && (cli_same_file(per_frame, opath) || cli_same_file(per_frame, dpath) ||
                      cli_same_file(per_frame, stream)))
        return cli_usage_error("eval", "--per-frame %s would replace an input", per_frame);
    rpl_diag d;
    rpl_diag_clear(&d);
    eval_state s;
    memset(&s, 0, sizeof s);
    const int is_stream = stream_info_is_stream(dpath);
    if (is_stream && !stream && !have_bytes)
        stream = dpath; /* the rate of the stream being measured */
    if (stream) {
        struct stat st;
        const char *why = stat(stream, &st) != 0 ? strerror(errno)
                          : S_ISDIR(st.st_mode)  ? "it is a directory"
                          : !S_ISREG(st.st_mode) ? "not a regular file"
                                                 : NULL;
        if (why) {
            snprintf(d.message, sizeof d.message, "%s: cannot read the stream's size: %s",
                     stream, why);
            return cli_report("eval", RPL_ERR_IO, &d);
        }
        bytes = (uint64_t)st.st_size;
        have_bytes = 1;
    }
    if (per_frame && rpl_tmp_check_target(per_frame, c.force, &d) < 0)
        return cli_report("eval", d.code, &d);

    rpl_read_opts ro = cli_read_opts(&c);
    s.opath = opath;
    s.dpath = dpath;
    s.per_frame_path = per_frame;
    s.quiet = c.quiet;
    int st = rpl_reader_open(&s.orig, opath, &ro, &d);
    if (st >= 0) {
        s.mo = rpl_reader_mesh(s.orig);
        rpl_reader_info(s.orig, &s.io);
    }
    if (st >= 0 && is_stream) {
        rpl_decoder_params dp;
        cli_decoder_params(&c, &dp);
        const cli_decode_cb cb = {on_stream_info, on_stream_frame, &s, 1};
        st = cli_stream_decode(dpath, &dp, 0, UINT32_MAX, NULL, &cb, &d);
    } else if (st >= 0) {
        st = rpl_reader_open(&s.dec, dpath, &ro, &d);
        rpl_anim_info id;
        if (st >= 0) {
            rpl_reader_info(s.dec, &id);
            st = check_same_mesh(opath, dpath, s.mo, rpl_reader_mesh(s.dec), &s.io, &id, 1, &d);
        }
        if (st >= 0)
            st = start(&s, &d);
        for (uint32_t f = 0; st >= 0 && f < s.io.nframes; f++) {
            st = rpl_reader_read_frame(s.dec, s.b, &d);
            if (st == RPL_END) {
                st = RPL_ERR_TRUNCATED;
                snprintf(d.message, sizeof d.message, "%s: ends at frame %u of %u", dpath, f,
                         s.io.nframes);
            }
            if (st == RPL_OK)
                st = compare_frame(&s, s.b, &d);
        }
    }
    progress_end(&s.pr);
    rpl_metrics_result r;
    if (st >= 0)
        st = rpl_metrics_finish(s.m, &r);
    if (st >= 0 && s.per_frame.f) {
        st = rpl_tmp_close(&s.per_frame, &d);
        if (st >= 0)
            st = rpl_tmp_commit(&s.per_frame, c.force, &d);
    }
    eval_free(&s);
    if (st < 0)
        return cli_report("eval", st, &d);
    if (c.verbose)
        fprintf(stderr, "ripple eval: pass 1 (original) %.3f s, pass 2 (both) %.3f s\n",
                s.t1 - s.t0, cli_now() - s.t1);
    if (c.json)
        print_json(opath, dpath, &r, have_bytes, bytes);
    else if (!c.quiet)
        print_text(opath, dpath, &r, have_bytes, bytes);
    return EXIT_OK;
}
