/* ripple eval: rate and error of a decoded animation against its original. Streams: the
 * original is read twice (pass 1 measures it alone), the decoded animation once. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "json.h"
#include "options.h"
#include "progress.h"

static const char eval_help[] =
    "usage: ripple eval [OPTIONS] ORIGINAL DECODED\n"
    "\n"
    "Compares DECODED with ORIGINAL (same vertex count, frame count, vertex order and\n"
    "triangles) and prints: RMS and maximum error relative to the bounding-box diagonal of\n"
    "the whole original sequence, the KG error (percent), the mean / RMS / 95th-percentile\n"
    "angle between area-weighted vertex normals (degrees), STED and its spatial and temporal\n"
    "parts, and the rate in bits per vertex per frame when the compressed size is known.\n"
    "Definitions: docs/metrics.md.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP
    "  --bytes N           the compressed size in bytes, for bpvf = 8 N / (vertices frames)\n"
    "  --stream FILE       the compressed stream (.rpl); its file size gives bpvf\n";

enum { OPT_BYTES = OPT_FIRST_LOCAL, OPT_STREAM };

typedef struct eval_state {
    rpl_reader *orig, *dec;
    float *a, *b;
    rpl_metrics *m;
} eval_state;

static void eval_free(eval_state *s)
{
    rpl_reader_close(&s->orig);
    rpl_reader_close(&s->dec);
    rpl_metrics_destroy(&s->m);
    free(s->a);
    free(s->b);
}

/* The decoded animation must describe the same mesh: same counts, same triangles. */
static int check_same_mesh(const char *orig_path, const char *dec_path, const rpl_mesh *mo,
                           const rpl_mesh *md, const rpl_anim_info *io, const rpl_anim_info *id,
                           rpl_diag *d)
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
    for (uint32_t t = 0; t < mo->ntris; t++)
        if (memcmp(mo->tris + 3 * (size_t)t, md->tris + 3 * (size_t)t, 3 * sizeof(uint32_t))) {
            snprintf(d->message, sizeof d->message,
                     "%s: triangle %u is (%u %u %u), in %s it is (%u %u %u): the connectivity "
                     "differs",
                     dec_path, t, md->tris[3 * t], md->tris[3 * t + 1], md->tris[3 * t + 2],
                     orig_path, mo->tris[3 * t], mo->tris[3 * t + 1], mo->tris[3 * t + 2]);
            return RPL_ERR_MISMATCH;
        }
    d->code = 0;
    return RPL_OK;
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
        CLI_COMMON_LONGOPTS,
        {"bytes", required_argument, NULL, OPT_BYTES},
        {"stream", required_argument, NULL, OPT_STREAM},
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    int opt, have_bytes = 0;
    uint64_t bytes = 0;
    const char *stream = NULL;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(eval_help, stdout);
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
        int k = cli_common_option(&c, "eval", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("eval", "unexpected option");
    }
    if (argc - optind != 2)
        return cli_usage_error("eval", "needs ORIGINAL and DECODED (got %d file%s)",
                               argc - optind, argc - optind == 1 ? "" : "s");
    if (c.output)
        return cli_usage_error("eval", "-o is not used by eval");
    if (have_bytes && stream)
        return cli_usage_error("eval", "give --bytes or --stream, not both");
    const char *opath = argv[optind], *dpath = argv[optind + 1];
    rpl_diag d;
    rpl_diag_clear(&d);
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

    eval_state s;
    memset(&s, 0, sizeof s);
    rpl_read_opts ro = cli_read_opts(&c);
    int st = rpl_reader_open(&s.orig, opath, &ro, &d);
    if (st >= 0)
        st = rpl_reader_open(&s.dec, dpath, &ro, &d);
    if (st < 0) {
        eval_free(&s);
        return cli_report("eval", st, &d);
    }
    const rpl_mesh *mo = rpl_reader_mesh(s.orig), *md = rpl_reader_mesh(s.dec);
    rpl_anim_info io, id;
    rpl_reader_info(s.orig, &io);
    rpl_reader_info(s.dec, &id);
    st = check_same_mesh(opath, dpath, mo, md, &io, &id, &d);
    if (st >= 0) {
        size_t n = 3 * (size_t)(mo->nverts ? mo->nverts : 1);
        s.a = malloc(n * sizeof(float));
        s.b = malloc(n * sizeof(float));
        st = s.a && s.b ? rpl_metrics_create(&s.m, mo, 0) : RPL_ERR_NOMEM;
    }
    cli_progress pr;
    progress_begin(&pr, "eval", 2 * (uint64_t)io.nframes, c.quiet);
    uint64_t done = 0;
    double t0 = cli_now(), t1 = t0;
    /* Pass 1: the original alone. */
    while (st >= 0 && (st = rpl_reader_read_frame(s.orig, s.a, &d)) == RPL_OK) {
        st = rpl_metrics_add_reference(s.m, s.a);
        progress_update(&pr, ++done);
    }
    if (st == RPL_END) {
        t1 = cli_now();
        st = rpl_reader_rewind(s.orig, &d);
    }
    /* Pass 2: both, frame by frame. */
    for (uint32_t f = 0; st >= 0 && f < io.nframes; f++) {
        st = rpl_reader_read_frame(s.orig, s.a, &d);
        if (st == RPL_OK)
            st = rpl_reader_read_frame(s.dec, s.b, &d);
        if (st == RPL_END) {
            st = RPL_ERR_TRUNCATED;
            snprintf(d.message, sizeof d.message, "%s: ends at frame %u of %u", dpath, f,
                     io.nframes);
        }
        if (st == RPL_OK)
            st = rpl_metrics_add_frame(s.m, s.a, s.b);
        progress_update(&pr, ++done);
    }
    progress_end(&pr);
    rpl_metrics_result r;
    if (st >= 0)
        st = rpl_metrics_finish(s.m, &r);
    eval_free(&s);
    if (st < 0)
        return cli_report("eval", st, &d);
    if (c.verbose)
        fprintf(stderr, "ripple eval: pass 1 (original) %.3f s, pass 2 (both) %.3f s\n",
                t1 - t0, cli_now() - t1);
    if (c.json)
        print_json(opath, dpath, &r, have_bytes, bytes);
    else if (!c.quiet)
        print_text(opath, dpath, &r, have_bytes, bytes);
    return EXIT_OK;
}
