/* ripple encode: an animation to a .rpl stream (include/ripple/encoder.h). */
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ripple/metrics.h>

#include "encode_opts.h"
#include "inputs.h"
#include "io/atomic.h"
#include "json.h"
#include "options.h"
#include "progress.h"

/* The encoder's progress callback: the bar of cli/progress.h. */
static void on_progress(void *user, uint32_t done, uint32_t total)
{
    cli_progress *p = user;
    if (p->total != total)
        p->total = total;
    progress_update(p, done);
}

/* The blocks of the last pass (rate control reports every pass; index 0 starts one). */
typedef struct block_list {
    rpl_block_report *b;
    uint32_t n, cap;
    int failed; /* out of memory: the list is left out */
} block_list;

static void on_block(void *user, const rpl_block_report *r)
{
    block_list *l = user;
    if (r->index == 0)
        l->n = 0;
    if (l->failed)
        return;
    if (l->n == l->cap) {
        uint32_t nc = l->cap ? 2 * l->cap : 64;
        rpl_block_report *g = realloc(l->b, sizeof *g * nc);
        if (!g) {
            l->failed = 1;
            return;
        }
        l->b = g;
        l->cap = nc;
    }
    l->b[l->n++] = *r;
}

static const char encode_help[] =
    "usage: ripple encode [OPTIONS] IN -o OUT.rpl\n"
    "\n"
    "Compresses an animation (OBJ sequence, PC2 or MDD, as ripple convert reads them) into a\n"
    ".rpl stream (codec v2). The whole animation is held in memory while encoding. The output is\n"
    "written to a temporary file and renamed when complete; an existing output is kept unless\n"
    "--force. Prints the size and the rate in bits per vertex per frame (bpvf), split into\n"
    "connectivity, hierarchy and coefficients.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP
    "  --step S            quantisation step relative to the bounding-box diagonal\n"
    "                      (default 0.001; smaller is finer and larger)\n";
/* printed between the two halves (one literal would pass C's 4095-character minimum) */
static const char encode_help_tuning[] = CLI_ENCODE_TUNING_HELP;
static const char encode_help_window[] = CLI_ENCODE_WINDOW_HELP;
static const char encode_help_rest[] =
    "  --renumber          --mesh-order renumber\n"
    "  --fps R             the frame rate to record (default: the input's, from MDD frame\n"
    "                      times; PC2 and OBJ sequences have none)\n"
    "  --meta TEXT         store TEXT (UTF-8, e.g. \"author=me\") in the stream's meta chunk;\n"
    "                      ripple info shows it\n"
    "  --blocks            list the blocks: frames, kind, the adaptation's swaps,\n"
    "                      representative changes and teleports, transition and block bytes\n"
    "                      (--json always has them)\n"
    "rate control (at most one, not with --step; each searches the step with whole encodes):\n"
    "  --bpvf R            the whole file within +-5% of R bits per vertex per frame\n"
    "  --max-error E       every vertex on every frame within E (relative to the\n"
    "                      bounding-box diagonal) of the original: measured, guaranteed\n"
    "                      (every frame coded on its own: --latency 0)\n"
    "  --quality Q         1 (coarsest) .. 100 (finest); step = 0.001 * 10^((50 - Q) / 25)\n"
    "A target the input cannot reach (a rate below what the coarsest step gives, an error\n"
    "below what the finest step 1e-6 gives) exits with 1 and says what is reachable.\n";

enum {
    OPT_STEP = OPT_FIRST_LOCAL,
    OPT_BPVF,
    OPT_MAX_ERROR,
    OPT_QUALITY,
    OPT_META,
    OPT_BLOCKS,
    OPT_RENUMBER,
    OPT_FPS
};

/* The value of a rate-control option: a positive finite number (quality: in [1, 100]).
 * Returns 0, or -1 after printing the usage error. */
static int parse_target(const char *name, const char *arg, double *v, const char **seen)
{
    char *end;
    double x = strtod(arg, &end);
    int bad = *end || end == arg || !(x > 0) || !(x < 1e300);
    if (!strcmp(name, "--quality"))
        bad = bad || x < 1 || x > 100;
    if (bad) {
        cli_usage_error("encode", "%s needs a %s, not '%s'", name,
                        strcmp(name, "--quality") ? "positive number" : "number in [1, 100]",
                        arg);
        return -1;
    }
    if (*seen && strcmp(*seen, name)) {
        cli_usage_error("encode", "%s and %s cannot be combined", *seen, name);
        return -1;
    }
    *seen = name;
    *v = x;
    return 0;
}

int cmd_encode(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        {"step", required_argument, NULL, OPT_STEP},
        CLI_ENCODE_TUNING_LONGOPTS,
        {"meta", required_argument, NULL, OPT_META},
        {"blocks", no_argument, NULL, OPT_BLOCKS},
        {"renumber", no_argument, NULL, OPT_RENUMBER},
        {"fps", required_argument, NULL, OPT_FPS},
        {"bpvf", required_argument, NULL, OPT_BPVF},
        {"max-error", required_argument, NULL, OPT_MAX_ERROR},
        {"quality", required_argument, NULL, OPT_QUALITY},
        {NULL, 0, NULL, 0}};
    const char *seen = NULL; /* the rate-control option given, or "--step" */
    cli_common c;
    cli_common_init(&c);
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    int opt, list_blocks = 0;
    double fps = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(encode_help, stdout);
            fputs(encode_help_tuning, stdout);
            fputs(encode_help_window, stdout);
            fputs(encode_help_rest, stdout);
            return EXIT_OK;
        }
        if (opt == OPT_STEP) {
            if (cli_encoder_number("encode", "step", "rel_step", optarg, NULL, &ep.rel_step))
                return EXIT_USAGE;
            if (seen && strcmp(seen, "--step"))
                return cli_usage_error("encode", "%s and --step cannot be combined", seen);
            seen = "--step";
            continue;
        }
        if (opt == OPT_BPVF || opt == OPT_MAX_ERROR || opt == OPT_QUALITY) {
            const char *name = opt == OPT_BPVF        ? "--bpvf"
                               : opt == OPT_MAX_ERROR ? "--max-error"
                                                      : "--quality";
            double *v = opt == OPT_BPVF        ? &ep.target_bpvf
                        : opt == OPT_MAX_ERROR ? &ep.max_error
                                               : &ep.quality;
            if (parse_target(name, optarg, v, &seen) < 0)
                return EXIT_USAGE;
            continue;
        }
        if (opt == OPT_BLOCKS) {
            list_blocks = 1;
            continue;
        }
        if (opt == OPT_RENUMBER) {
            ep.mesh_order = RPL_MESH_ORDER_RENUMBER;
            continue;
        }
        if (opt == OPT_FPS) {
            char *end;
            fps = strtod(optarg, &end);
            if (*end || end == optarg || !(fps > 0) || !(fps <= 1e6))
                return cli_usage_error("encode", "--fps needs a number in (0, 1000000], not '%s'",
                                       optarg);
            continue;
        }
        if (opt == OPT_META) {
            if (strlen(optarg) > RPL_ENCODER_MAX_METADATA)
                return cli_usage_error("encode", "--meta: at most %d bytes",
                                       RPL_ENCODER_MAX_METADATA);
            ep.metadata = optarg;
            continue;
        }
        int t = cli_encode_tuning_option("encode", opt, optarg, &ep);
        if (t == 1)
            continue;
        if (t)
            return t;
        int k = cli_common_option(&c, "encode", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("encode", "unexpected option");
    }
    if (optind >= argc)
        return cli_usage_error("encode", "no input file");
    if (argc - optind > 1)
        return cli_usage_error("encode", "one input only (got %d)", argc - optind);
    if (!c.output)
        return cli_usage_error("encode", "no output: give -o OUT.rpl");
    const char *in = argv[optind];

    rpl_diag d;
    rpl_diag_clear(&d);
    int st = rpl_tmp_check_target(c.output, c.force, &d);
    if (st < 0)
        return cli_report("encode", st, &d);
    rpl_read_opts ro = cli_read_opts(&c);
    rpl_anim a;
    const char *outs[] = {c.output};
    st = cli_load_checked(&a, in, &ro, outs, 1, &d);
    if (st < 0)
        return cli_report("encode", st, &d);
    ep.limits = ro.limits;
    if (fps > 0)
        a.frame_rate = fps;
    uint8_t *buf = NULL;
    size_t size = 0;
    rpl_encode_stats s;
    /* the decoder's output (the closed loop), to report the errors the stream will have;
     * without memory for it the stats line just leaves them out. Only when they are
     * reported: with -q (and no --json) the copy and the metrics (a sixth of a quiet
     * encode's instructions on walking-cat) would be thrown away. */
    const int report_errors = !c.quiet || c.json;
    float *rec = report_errors ? malloc(sizeof(float) * 3 * (size_t)a.mesh.nverts * a.nframes)
                               : NULL;
    ep.reconstruction = rec;
    cli_progress pr;
    progress_begin(&pr, "encode", a.nframes, c.quiet || c.json);
    ep.progress = on_progress;
    ep.progress_user = &pr;
    block_list bl = {NULL, 0, 0, 0};
    ep.block_report = on_block;
    ep.block_report_user = &bl;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    st = rpl_encode_anim(&a, &ep, &buf, &size, &s, &d);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    progress_end(&pr);
    const double secs = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (st < 0) {
        free(rec);
        free(bl.b);
        rpl_anim_free(&a);
        return cli_report("encode", st, &d);
    }
    rpl_metrics_result mr;
    int have_metrics = 0;
    rpl_metrics *mt = NULL;
    if (rec && rpl_metrics_create(&mt, &a.mesh, 0) == RPL_OK) {
        const size_t fs = 3 * (size_t)a.mesh.nverts;
        int ok = 1;
        for (uint32_t f = 0; ok && f < a.nframes; f++)
            ok = rpl_metrics_add_reference(mt, a.frames + fs * f) == RPL_OK;
        for (uint32_t f = 0; ok && f < a.nframes; f++)
            ok = rpl_metrics_add_frame(mt, a.frames + fs * f, rec + fs * f) == RPL_OK;
        have_metrics = ok && rpl_metrics_finish(mt, &mr) == RPL_OK;
        rpl_metrics_destroy(&mt);
    }
    free(rec);
    st = rpl_write_file(c.output, buf, size, c.force, &d);
    free(buf);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    rpl_anim_free(&a);
    if (st < 0) {
        free(bl.b);
        return cli_report("encode", st, &d);
    }
    double bpvf = rpl_bpvf(size, nv, nf);
    const double step = s.passes ? s.chosen_rel_step : ep.rel_step;
    const unsigned passes = s.passes ? s.passes : 1;
    if (c.json) {
        json_out j;
        json_begin(&j, stdout);
        json_string(&j, "input", in);
        json_string(&j, "output", c.output);
        json_uint(&j, "vertices", nv);
        json_uint(&j, "frames", nf);
        json_double(&j, "rel_step", step);
        json_uint(&j, "passes", passes);
        if (s.passes && s.measured_max_error >= 0 && !have_metrics)
            json_double(&j, "max_error", s.measured_max_error);
        json_uint(&j, "levels", s.levels);
        json_uint(&j, "bytes", size);
        json_uint(&j, "header_bytes", s.header_bytes);
        json_uint(&j, "mesh_bytes", s.mesh_bytes);
        json_uint(&j, "hierarchy_bytes", s.hierarchy_bytes);
        json_uint(&j, "coef_bytes", s.coef_bytes);
        json_uint(&j, "iframe_bytes", s.iframe_bytes);
        json_double(&j, "bpvf", bpvf);
        json_double(&j, "bpvf_mesh", rpl_bpvf(s.mesh_bytes, nv, nf));
        json_double(&j, "bpvf_hierarchy", rpl_bpvf(s.hierarchy_bytes, nv, nf));
        json_double(&j, "bpvf_coef", rpl_bpvf(s.coef_bytes, nv, nf));
        json_double(&j, "max_error_bound", s.max_error_bound);
        json_uint(&j, "clamped", s.clamped);
        json_uint(&j, "blocks", s.blocks);
        json_uint(&j, "random_access_blocks", s.random_access_blocks);
        json_uint(&j, "transition_bytes", s.transition_bytes);
        json_uint(&j, "swaps", s.swaps);
        json_uint(&j, "rep_changes", s.rep_changes);
        json_uint(&j, "teleports", s.teleports);
        json_uint(&j, "iframes_bytes", s.iframes_bytes);
        json_uint(&j, "intra_bands", s.intra_bands);
        json_uint(&j, "delta_bands", s.delta_bands);
        json_uint(&j, "linear_bands", s.linear_bands);
        json_uint(&j, "long_bands", s.long_bands);
        json_uint(&j, "other_basis_bands", s.other_basis_bands);
        json_uint(&j, "learned_basis_windows", s.learned_basis_windows);
        json_uint(&j, "learned_detail_bands", s.learned_detail_bands);
        json_uint(&j, "long_term_lag", s.long_term_lag);
        json_uint(&j, "window", s.window);
        json_uint(&j, "window_searches", s.window_searches);
        json_uint(&j, "window_splits", s.window_splits);
        json_double(&j, "encode_seconds", secs);
        json_double(&j, "encode_Mvf_per_s", secs > 0 ? (double)nv * nf / secs * 1e-6 : 0.0);
        if (have_metrics) {
            json_double(&j, "kg", mr.kg);
            json_double(&j, "rms", mr.rms);
            json_double(&j, "max_error", mr.max_error);
            json_double(&j, "normal_mean_deg", mr.normal_mean_deg);
            json_double(&j, "normal_p95_deg", mr.normal_p95_deg);
        }
        if (!bl.failed) {
            json_key_array(&j, "block_list");
            for (uint32_t i = 0; i < bl.n; i++) {
                const rpl_block_report *r = &bl.b[i];
                json_object_in_array(&j);
                json_uint(&j, "first_frame", r->first_frame);
                json_uint(&j, "frames", r->frames);
                json_bool(&j, "random_access", r->random_access);
                json_bool(&j, "own_hierarchy", r->own_hierarchy);
                json_uint(&j, "swaps", r->swaps);
                json_uint(&j, "rep_changes", r->rep_changes);
                json_uint(&j, "teleports", r->teleports);
                json_uint(&j, "hierarchy_bytes", r->hierarchy_bytes);
                json_uint(&j, "bytes", r->bytes);
                json_close_object(&j);
            }
            json_close_array(&j);
        }
        json_end(&j);
    } else if (!c.quiet) {
        printf("%s -> %s: %u frames of %u vertices, %u levels, step %g of diagonal %g\n", in,
               c.output, nf, nv, s.levels, step, s.diagonal);
        if (s.passes)
            printf("  rate control: step chosen in %u encode%s%s", passes, passes > 1 ? "s" : "",
                   s.measured_max_error >= 0 ? "" : "\n");
        if (s.passes && s.measured_max_error >= 0)
            printf(", measured max error %.6g of the diagonal\n", s.measured_max_error);
        printf("  %zu bytes, %.4f bpvf (mesh %.4f, hierarchy %.4f, coefficients %.4f; "
               "%u blocks, I-frames %llu bytes%s)\n",
               size, bpvf, rpl_bpvf(s.mesh_bytes, nv, nf), rpl_bpvf(s.hierarchy_bytes, nv, nf),
               rpl_bpvf(s.coef_bytes, nv, nf), s.blocks, (unsigned long long)s.iframes_bytes,
               s.long_term_lag ? ", looping motion" : "");
        if (s.blocks > s.random_access_blocks || s.swaps || s.teleports)
            printf("  adaptive hierarchy: %u blocks (%u random-access), %llu swaps, %llu "
                   "representative changes, %llu teleports; hierarchies and transitions %llu "
                   "bytes\n",
                   s.blocks, s.random_access_blocks, (unsigned long long)s.swaps,
                   (unsigned long long)s.rep_changes, (unsigned long long)s.teleports,
                   (unsigned long long)s.transition_bytes);
        if (s.long_term_lag)
            printf("  long-term prediction: lag %u frames, %llu of %llu bands\n", s.long_term_lag,
                   (unsigned long long)s.long_bands,
                   (unsigned long long)(s.intra_bands + s.delta_bands + s.linear_bands +
                                        s.long_bands));
        if (s.window && s.window_searches)
            printf("  latency: P-frames in windows of up to %u frames (window search: %u "
                   "decided, %u cut in two)\n", s.window, s.window_searches, s.window_splits);
        else if (s.window)
            printf("  latency: P-frames in windows of up to %u frames\n", s.window);
        if (s.window && c.verbose)
            printf("  window bases: %llu of %llu bands in the basis their mode does not "
                   "usually take\n",
                   (unsigned long long)s.other_basis_bands,
                   (unsigned long long)(s.intra_bands + s.delta_bands + s.linear_bands +
                                        s.long_bands));
        if (s.learned_basis_windows)
            printf("  band 0's learned basis: %llu windows\n",
                   (unsigned long long)s.learned_basis_windows);
        if (s.learned_detail_bands)
            printf("  detail bands' learned basis: %llu window bands\n",
                   (unsigned long long)s.learned_detail_bands);
        printf("  error bound per vertex %g\n", s.max_error_bound);
        if (have_metrics)
            printf("  decoded: KG %.4f, RMS %.3g, max %.3g of the diagonal, normals %.3f deg mean "
                   "(p95 %.3f)\n",
                   mr.kg, mr.rms, mr.max_error, mr.normal_mean_deg, mr.normal_p95_deg);
        printf("  encoded in %.3f s, %.3f M vertex-frames/s\n", secs,
               secs > 0 ? (double)nv * nf / secs * 1e-6 : 0.0);
        if (list_blocks && !bl.failed) {
            printf("  block  frames       kind                   swaps  rep.chg  teleports  "
                   "hierarchy B  bytes\n");
            for (uint32_t i = 0; i < bl.n; i++) {
                const rpl_block_report *r = &bl.b[i];
                printf("  %5u  %5u-%-5u  %-21s  %6llu  %7llu  %9llu  %11llu  %llu\n", r->index,
                       r->first_frame, r->first_frame + r->frames - 1,
                       r->random_access ? (r->own_hierarchy ? "random access, own" : "random access")
                                        : "seamless",
                       (unsigned long long)r->swaps, (unsigned long long)r->rep_changes,
                       (unsigned long long)r->teleports, (unsigned long long)r->hierarchy_bytes,
                       (unsigned long long)r->bytes);
            }
        }
    }
    free(bl.b);
    return EXIT_OK;
}
