/* ripple rd: the rate-distortion curve of an animation. Each point is a real encode (at a
 * target rate, through rate control, or at a given step), decoded by the streaming decoder
 * and measured with the metrics module, exactly as a user of the files would see it. */
#include <ripple/decoder.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "encode_opts.h"
#include "inputs.h"
#include "io/atomic.h"
#include "json.h"
#include "options.h"
#include "progress.h"
#ifdef RPL_HAVE_PLOT
#include "plot.h"
#endif

static const char rd_help[] =
    "usage: ripple rd [OPTIONS] IN (--rates R,R,... | --steps S,S,...) -o RD.csv\n"
    "\n"
    "Encodes IN at every target rate (bits per vertex per frame, through the rate control\n"
    "of encode --bpvf) or at every relative step, decodes each stream with the streaming\n"
    "decoder and measures it against IN (the metrics of ripple eval). Writes one CSV row per\n"
    "point, in the order given:\n"
    "  mode,target,rel_step,passes,bytes,bpvf,kg,rms,max_error,normal_mean_deg,\n"
    "  normal_rms_deg,normal_p95_deg,sted,encode_s,decode_s\n"
    "(mode is bpvf or step; errors relative to the bounding-box diagonal, KG in percent,\n"
    "angles in degrees, times in seconds). A rate this input cannot reach is reported and\n"
    "skipped; the exit code is 1 only when no point could be made. Outputs are written whole\n"
    "or not at all.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP CLI_DECODE_HELP;

/* The rest of the help, after the memory cap's default; in pieces, as one literal would
 * pass C's 4095-character minimum. */
static const char rd_help_tail[] =
    "  --rates R,R,...     target rates in bpvf, e.g. 0.25,0.5,1,2,4\n"
    "  --steps S,S,...     relative quantisation steps in (0, 1] instead of rates\n"
    "  --plot FILE         also draw rate against KG error and against mean normal error,\n"
    "                      PNG or SVG by the extension (.png, .svg; needs cairo)\n"
    "encoder settings for every point (as ripple encode):\n";
static const char rd_help_tuning[] = CLI_ENCODE_TUNING_HELP;

enum { OPT_RATES = OPT_FIRST_LOCAL, OPT_STEPS, OPT_PLOT };

enum { RD_MAX_POINTS = 64 };

typedef struct rd_point {
    double target, step;
    unsigned passes;
    uint64_t bytes;
    double bpvf, enc_s, dec_s;
    rpl_metrics_result m;
} rd_point;

/* "1,2,0.5" -> values (at most RD_MAX_POINTS); steps must be in (0, 1], rates positive.
 * Returns the count, or -1 after printing a usage error. */
static int parse_list(const char *opt, const char *arg, int steps, double *v)
{
    int n = 0;
    const char *p = arg;
    for (;;) {
        char *end;
        double x = strtod(p, &end);
        if (end == p || (*end && *end != ',') || !(x > 0) || !isfinite(x) || (steps && x > 1)) {
            cli_usage_error("rd", "%s needs a comma-separated list of %s, not '%s'", opt,
                            steps ? "steps in (0, 1]" : "positive rates", arg);
            return -1;
        }
        if (n == RD_MAX_POINTS) {
            cli_usage_error("rd", "%s: at most %d values", opt, RD_MAX_POINTS);
            return -1;
        }
        v[n++] = x;
        if (!*end)
            return n;
        p = end + 1;
    }
}

/* Decodes stream (size bytes) frame by frame and measures it against a; *dec_s is the time
 * spent in the decoder alone. */
static int decode_and_measure(const rpl_anim *a, const uint8_t *stream, size_t size,
                              const rpl_decoder_params *dp, float *frame,
                              rpl_metrics_result *res, double *dec_s, rpl_diag *d)
{
    const uint32_t nv = a->mesh.nverts;
    const size_t fs = 3 * (size_t)nv;
    rpl_metrics *m = NULL;
    rpl_decoder *dec = NULL;
    int st = rpl_metrics_create(&m, &a->mesh, 0);
    for (uint32_t f = 0; st >= 0 && f < a->nframes; f++)
        st = rpl_metrics_add_reference(m, a->frames + f * fs);
    if (st >= 0)
        st = rpl_decoder_create(&dec, dp);
    rpl_in_buffer in = {stream, size, 0};
    uint32_t f = 0;
    int finished = 0;
    double t = 0;
    while (st >= 0) {
        double t0 = cli_now();
        st = rpl_decoder_decode_frame(dec, frame, 3 * sizeof(float), sizeof(float) * fs);
        if (st == RPL_NEED_INPUT && !finished) {
            if (in.pos < in.size) {
                st = rpl_decoder_push(dec, &in);
            } else {
                st = rpl_decoder_finish(dec);
                finished = 1;
            }
            t += cli_now() - t0;
            if (st >= 0)
                st = RPL_OK;
            continue;
        }
        t += cli_now() - t0;
        if (st != RPL_OK)
            break; /* RPL_END, an error, or NEED_INPUT after the end */
        if (f == a->nframes) {
            st = RPL_ERR_MISMATCH;
            break;
        }
        st = rpl_metrics_add_frame(m, a->frames + f * fs, frame);
        f++;
    }
    if (st == RPL_END && f != a->nframes)
        st = RPL_ERR_MISMATCH;
    if (st == RPL_NEED_INPUT)
        st = RPL_ERR_TRUNCATED;
    if (st < 0 && dec && rpl_decoder_error_message(dec)[0])
        snprintf(d->message, sizeof d->message, "decoding the stream: %s",
                 rpl_decoder_error_message(dec));
    else if (st < 0)
        snprintf(d->message, sizeof d->message, "decoding the stream: %s (frame %u of %u)",
                 rpl_strerror(st), f, a->nframes);
    *dec_s = t;
    if (st == RPL_END)
        st = rpl_metrics_finish(m, res);
    rpl_decoder_destroy(&dec);
    rpl_metrics_destroy(&m);
    return st < 0 ? st : RPL_OK;
}

static int write_csv(const char *path, int force, int steps, const rd_point *p, int n,
                     rpl_diag *d)
{
    rpl_tmpfile t;
    int st = rpl_tmp_open(&t, path, d);
    if (st >= 0) {
        fputs("mode,target,rel_step,passes,bytes,bpvf,kg,rms,max_error,normal_mean_deg,"
              "normal_rms_deg,normal_p95_deg,sted,encode_s,decode_s\n",
              t.f);
        for (int i = 0; i < n; i++)
            fprintf(t.f, "%s,%.9g,%.9g,%u,%llu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.4f,%.4f\n",
                    steps ? "step" : "bpvf", p[i].target, p[i].step, p[i].passes,
                    (unsigned long long)p[i].bytes, p[i].bpvf, p[i].m.kg, p[i].m.rms,
                    p[i].m.max_error, p[i].m.normal_mean_deg, p[i].m.normal_rms_deg,
                    p[i].m.normal_p95_deg, p[i].m.sted, p[i].enc_s, p[i].dec_s);
        st = rpl_tmp_close(&t, d);
    }
    if (st >= 0)
        st = rpl_tmp_commit(&t, force, d);
    rpl_tmp_discard(&t);
    return st;
}

#ifdef RPL_HAVE_PLOT
/* "…/dance/anim.pc2" -> "dance/anim.pc2": the file name alone is often uninformative. */
static const char *short_name(const char *path)
{
    const char *end = path + strlen(path), *p = end;
    int slashes = 0;
    while (p > path && slashes < 2) {
        if (p[-1] == '/' && p != end && ++slashes == 2)
            break;
        p--;
    }
    return p;
}

static int draw_plot(const char *path, const char *in, int force, const rd_point *p, int n,
                     uint32_t nv, uint32_t nf)
{
    double *v = malloc(sizeof(double) * 3 * (size_t)n);
    if (!v) {
        fprintf(stderr, "ripple rd: out of memory\n");
        return EXIT_IO;
    }
    for (int i = 0; i < n; i++) {
        v[i] = p[i].bpvf;
        v[n + i] = p[i].m.kg;
        v[2 * n + i] = p[i].m.normal_mean_deg;
    }
    rpl_plot_series s = {"ripple", (size_t)n, v, v + n, v + 2 * n};
    char title[512], err[1024];
    snprintf(title, sizeof title, "%s  (%u vertices, %u frames)", short_name(in), nv, nf);
    int r = rpl_plot_rd(path, title, &s, 1, force, err, sizeof err);
    free(v);
    if (r < 0) {
        fprintf(stderr, "ripple rd: %s\n", err);
        return EXIT_IO;
    }
    return EXIT_OK;
}
#endif

static void print_points(const char *in, uint32_t nv, uint32_t nf, const rd_point *p, int n)
{
    printf("%s: %u frames of %u vertices\n", in, nf, nv);
    printf("  %-9s %-11s %6s %10s %8s %9s %10s %10s %8s %8s\n", "target", "step", "passes",
           "bytes", "bpvf", "KG %", "normal deg", "max err", "enc s", "dec s");
    for (int i = 0; i < n; i++)
        printf("  %-9.4g %-11.4g %6u %10llu %8.4f %9.4g %10.3f %10.3g %8.2f %8.3f\n",
               p[i].target, p[i].step, p[i].passes, (unsigned long long)p[i].bytes, p[i].bpvf,
               p[i].m.kg, p[i].m.normal_mean_deg, p[i].m.max_error, p[i].enc_s, p[i].dec_s);
}

static void print_json(const char *in, const char *csv, const char *plot, int steps,
                       uint32_t nv, uint32_t nf, const rd_point *p, int n, const double *skipped,
                       int nskipped)
{
    json_out j;
    json_begin(&j, stdout);
    json_string(&j, "input", in);
    json_string(&j, "output", csv);
    if (plot)
        json_string(&j, "plot", plot);
    json_string(&j, "mode", steps ? "step" : "bpvf");
    json_uint(&j, "vertices", nv);
    json_uint(&j, "frames", nf);
    json_key_array(&j, "points");
    for (int i = 0; i < n; i++) {
        json_object_in_array(&j);
        json_double(&j, "target", p[i].target);
        json_double(&j, "rel_step", p[i].step);
        json_uint(&j, "passes", p[i].passes);
        json_uint(&j, "bytes", p[i].bytes);
        json_double(&j, "bpvf", p[i].bpvf);
        json_double(&j, "kg", p[i].m.kg);
        json_double(&j, "rms", p[i].m.rms);
        json_double(&j, "max_error", p[i].m.max_error);
        json_double(&j, "normal_mean_deg", p[i].m.normal_mean_deg);
        json_double(&j, "normal_rms_deg", p[i].m.normal_rms_deg);
        json_double(&j, "normal_p95_deg", p[i].m.normal_p95_deg);
        json_double(&j, "sted", p[i].m.sted);
        json_double(&j, "encode_s", p[i].enc_s);
        json_double(&j, "decode_s", p[i].dec_s);
        json_close_object(&j);
    }
    json_close_array(&j);
    json_double_array(&j, "skipped", skipped, nskipped);
    json_end(&j);
}

int cmd_rd(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_DECODE_LONGOPTS,
        {"rates", required_argument, NULL, OPT_RATES},
        {"steps", required_argument, NULL, OPT_STEPS},
        {"plot", required_argument, NULL, OPT_PLOT},
        CLI_ENCODE_TUNING_LONGOPTS,
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    double targets[RD_MAX_POINTS];
    int ntargets = 0, steps = -1, opt;
    const char *plot = NULL;
    rpl_encoder_params tuned; /* the defaults with the tuning options applied */
    rpl_encoder_default_params(&tuned);
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(rd_help, stdout);
            cli_print_memory_default(stdout);
            fputs(rd_help_tail, stdout);
            fputs(rd_help_tuning, stdout);
            return EXIT_OK;
        }
        if (opt == OPT_RATES || opt == OPT_STEPS) {
            int is_steps = opt == OPT_STEPS;
            if (steps >= 0)
                return cli_usage_error("rd", "give one of --rates and --steps, once");
            steps = is_steps;
            ntargets = parse_list(is_steps ? "--steps" : "--rates", optarg, is_steps, targets);
            if (ntargets < 0)
                return EXIT_USAGE;
            continue;
        }
        if (opt == OPT_PLOT) {
#ifndef RPL_HAVE_PLOT
            return cli_usage_error("rd", "ripple was built without cairo: --plot is not "
                                         "available");
#else
            if (!cli_has_ext(optarg, ".png") && !cli_has_ext(optarg, ".svg"))
                return cli_usage_error("rd", "--plot must name a .png or .svg file, not '%s'",
                                       optarg);
            plot = optarg;
            continue;
#endif
        }
        int t = cli_encode_tuning_option("rd", opt, optarg, &tuned);
        if (t == 1)
            continue;
        if (t)
            return t;
        int k = cli_common_option(&c, "rd", opt, optarg);
        if (k < 0)
            return EXIT_USAGE;
        if (k == 0)
            return cli_usage_error("rd", "unexpected option");
    }
    if (optind >= argc)
        return cli_usage_error("rd", "no input file");
    if (argc - optind > 1)
        return cli_usage_error("rd", "one input only (got %d)", argc - optind);
    if (steps < 0)
        return cli_usage_error("rd", "give the points: --rates R,R,... or --steps S,S,...");
    if (!c.output)
        return cli_usage_error("rd", "no output: give -o RD.csv");
    if (plot && (!strcmp(plot, c.output) || cli_same_file(plot, c.output)))
        return cli_usage_error("rd", "--plot and -o must name different files");
    const char *in = argv[optind];

    rpl_diag d;
    rpl_decoder_params dp; /* every point is decoded as a user of the stream would */
    cli_decoder_params(&c, &dp);
    rpl_diag_clear(&d);
    int st = rpl_tmp_check_target(c.output, c.force, &d);
    if (st >= 0 && plot)
        st = rpl_tmp_check_target(plot, c.force, &d);
    if (st < 0)
        return cli_report("rd", st, &d);
    rpl_read_opts ro = cli_read_opts(&c);
    rpl_anim a;
    const char *outs[] = {c.output, plot};
    st = cli_load_checked(&a, in, &ro, outs, 2, &d);
    if (st < 0)
        return cli_report("rd", st, &d);
    const uint32_t nv = a.mesh.nverts, nf = a.nframes;
    rd_point pts[RD_MAX_POINTS];
    double skipped[RD_MAX_POINTS];
    int npts = 0, nskipped = 0;
    float *frame = malloc(sizeof(float) * 3 * (size_t)(nv ? nv : 1));
    if (!frame) {
        rpl_anim_free(&a);
        return cli_report("rd", RPL_ERR_NOMEM, NULL);
    }
    cli_progress pr;
    progress_begin(&pr, "rd", (uint64_t)ntargets, c.quiet);
    for (int i = 0; i < ntargets; i++) {
        rpl_encoder_params ep = tuned;
        ep.limits = ro.limits;
        if (steps)
            ep.rel_step = targets[i];
        else
            ep.target_bpvf = targets[i];
        uint8_t *buf = NULL;
        size_t size = 0;
        rpl_encode_stats es;
        rpl_diag_clear(&d);
        double t0 = cli_now();
        st = rpl_encode_anim(&a, &ep, &buf, &size, &es, &d);
        double enc_s = cli_now() - t0;
        if (st == RPL_ERR_RANGE && !steps) {
            progress_end(&pr);
            fprintf(stderr, "ripple rd: skipping %g bpvf: %s\n", targets[i], d.message);
            skipped[nskipped++] = targets[i];
            progress_update(&pr, (uint64_t)i + 1);
            continue;
        }
        if (st < 0)
            break;
        rd_point *p = &pts[npts];
        memset(p, 0, sizeof *p);
        p->target = targets[i];
        p->step = es.passes ? es.chosen_rel_step : ep.rel_step;
        p->passes = es.passes ? es.passes : 1;
        p->bytes = size;
        p->bpvf = rpl_bpvf(size, nv, nf);
        p->enc_s = enc_s;
        st = decode_and_measure(&a, buf, size, &dp, frame, &p->m, &p->dec_s, &d);
        free(buf);
        if (st < 0)
            break;
        npts++;
        progress_update(&pr, (uint64_t)i + 1);
    }
    progress_end(&pr);
    free(frame);
    rpl_anim_free(&a);
    if (st < 0 && !(st == RPL_ERR_RANGE && !steps))
        return cli_report("rd", st, &d);
    if (!npts) {
        fprintf(stderr, "ripple rd: %s: none of the %d target rates can be reached; nothing "
                        "written\n",
                in, ntargets);
        return cli_exit_code(RPL_ERR_RANGE);
    }
    st = write_csv(c.output, c.force, steps, pts, npts, &d);
    if (st < 0)
        return cli_report("rd", st, &d);
#ifdef RPL_HAVE_PLOT
    if (plot) {
        int r = draw_plot(plot, in, c.force, pts, npts, nv, nf);
        if (r != EXIT_OK)
            return r;
    }
#endif
    if (c.json)
        print_json(in, c.output, plot, steps, nv, nf, pts, npts, skipped, nskipped);
    else if (!c.quiet)
        print_points(in, nv, nf, pts, npts);
    return EXIT_OK;
}
