/* ripple rd: rate-distortion curves of animations. Each of ripple's points is a real encode
 * (at a target rate, through rate control, or at a given step), decoded by the streaming
 * decoder and measured with the metrics module, exactly as a user of the files would see it;
 * other codecs run through command templates (rd_codec.h) and are measured the same way.
 * Every input, codec and setting gives one row of one tidy CSV. */
#include <ripple/decoder.h>

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/container.h"
#include "encode_opts.h"
#include "inputs.h"
#include "io/atomic.h"
#include "json.h"
#include "options.h"
#include "progress.h"
#include "rd_codec.h"
#include "stream_read.h"
#ifdef RPL_HAVE_PLOT
#include "plot.h"
#endif

static const char rd_help[] =
    "usage: ripple rd [OPTIONS] IN... (--rates R,R,... | --steps S,S,...) -o RD.csv\n"
    "\n"
    "Encodes every input IN at every target rate (bits per vertex per frame, through the\n"
    "rate control of encode --bpvf) or at every relative step, decodes each stream with the\n"
    "streaming decoder and measures it against IN (the metrics of ripple eval); other\n"
    "codecs (--codec) are run and measured the same way. Writes one tidy CSV, one row per\n"
    "input, codec and setting, in the order given:\n"
    "  sequence,input,codec,setting,bytes,bpvf,bpvf_mesh,bpvf_hier,bpvf_frames,bpvf_other,\n"
    "  passes,rel_step,frames,vertices,diagonal,rms,max_error,max_error_abs,kg,\n"
    "  normal_mean_deg,normal_rms_deg,normal_p95_deg,normal_count,normal_degenerate,sted,\n"
    "  sted_s,sted_t,encode_s,decode_s\n"
    "(sequence: the input's folder for anim.* / frames.* files, else its file name without\n"
    "the extension; setting: bpvf=R or step=S for ripple, the text given for the others;\n"
    "bpvf split by the stream's chunks: MESH, HIER, FRAM and the rest (header, INDX, BLCK,\n"
    "END), empty for other codecs, as are passes and rel_step; errors relative to the\n"
    "bounding-box diagonal, KG in percent, angles in degrees, times in seconds: ripple's\n"
    "decode time is the decoder's alone, other codecs' the processes' wall time). A rate an\n"
    "input cannot reach is reported and skipped, and so is a point whose codec command\n"
    "fails; the exit code is 1 when a command failed or no point could be made. Outputs are\n"
    "written whole or not at all.\n"
    "\n"
    "options:\n" CLI_COMMON_HELP CLI_DECODE_HELP;

/* The rest of the help, after the memory cap's default; in pieces, as one literal would
 * pass C's 4095-character minimum. */
static const char rd_help_tail[] =
    "  --rates R,R,...     ripple's target rates in bpvf, e.g. 0.25,0.5,1,2,4\n"
    "  --steps S,S,...     relative quantisation steps in (0, 1] instead of rates\n"
    "  --no-ripple         only the codecs of --codec\n"
    "  --codec NAME=CMD    another codec: CMD is its encode command template (with {...}\n"
    "                      placeholders; its decode command then comes from --codec-decode),\n"
    "                      or a program run as 'CMD encode {in} {out} --bpvf {setting}' and\n"
    "                      'CMD decode {in} {out}'. May be repeated.\n"
    "  --codec-decode NAME=CMD  the decode command template of codec NAME\n"
    "  --codec-settings S,S,...  what {setting} takes for every codec (default: the --rates)\n"
    "                      placeholders: {in} the input as PC2 (encode) or the bitstream\n"
    "                      (decode), {mesh} the input's OBJ, {out} the bitstream (encode) or\n"
    "                      the PC2 to decode into (decode), {setting}, {nverts}, {nframes},\n"
    "                      {orig} the input's path; also {in_pc2}, {in_mesh}, {out_pc2},\n"
    "                      {rate} as in ../shared/bench's hook\n"
    "  --codec-timeout SECONDS  kill a codec command (its whole process group) that runs\n"
    "                      longer, and report its point as failed (default 0: no limit)\n"
    "  --plot FILE         also draw rate against every metric, log-log, one curve per codec\n"
    "                      with its settings labelled, PNG or SVG by the extension (.png,\n"
    "                      .svg; needs cairo); with several inputs one picture each,\n"
    "                      FILE's name with -SEQUENCE before the extension\n"
    "encoder settings for every point (as ripple encode):\n";
static const char rd_help_tuning[] = CLI_ENCODE_TUNING_HELP;
static const char rd_help_window[] = CLI_ENCODE_WINDOW_HELP;

enum {
    OPT_RATES = OPT_FIRST_LOCAL,
    OPT_STEPS,
    OPT_PLOT,
    OPT_NO_RIPPLE,
    OPT_CODEC,
    OPT_CODEC_DECODE,
    OPT_CODEC_SETTINGS,
    OPT_CODEC_TIMEOUT
};

enum { RD_MAX_POINTS = 64, RD_MAX_CODECS = 16, RD_SETTING = 32 };

/* The parts of a stream's size, by its chunks (framing included). */
enum { SPLIT_MESH, SPLIT_HIER, SPLIT_FRAMES, SPLIT_OTHER, SPLIT_N };

typedef struct rd_row {
    int seq;                    /* index of the input */
    const char *codec;
    char setting[RD_SETTING + 8];
    int is_ripple;              /* split, passes and rel_step are known */
    uint64_t bytes;
    uint64_t split[SPLIT_N];
    unsigned passes;
    double rel_step;
    double bpvf, enc_s, dec_s;
    rpl_metrics_result m;
} rd_row;

typedef struct rd_list {
    int n;
    double v[RD_MAX_POINTS];
    char text[RD_MAX_POINTS][RD_SETTING];
} rd_list;

/* "1,2,0.5" -> values and their texts (at most RD_MAX_POINTS). numeric: steps must be in
 * (0, 1], rates positive; otherwise any non-empty texts without commas. Returns 0, or -1
 * after printing a usage error. */
static int parse_list(const char *opt, const char *arg, int kind, rd_list *l)
{
    enum { RATES, STEPS, TEXTS };
    l->n = 0;
    const char *p = arg;
    for (;;) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        char *num_end = NULL;
        double x = kind == TEXTS ? 1 : strtod(p, &num_end);
        int bad = len == 0 || len >= RD_SETTING ||
                  (kind != TEXTS && (num_end != p + len || !(x > 0) || !isfinite(x) ||
                                     (kind == STEPS && x > 1)));
        if (bad) {
            cli_usage_error("rd", "%s needs a comma-separated list of %s, not '%s'", opt,
                            kind == STEPS   ? "steps in (0, 1]"
                            : kind == RATES ? "positive rates"
                                            : "settings (each 1 to 31 characters)",
                            arg);
            return -1;
        }
        if (l->n == RD_MAX_POINTS) {
            cli_usage_error("rd", "%s: at most %d values", opt, RD_MAX_POINTS);
            return -1;
        }
        l->v[l->n] = x;
        memcpy(l->text[l->n], p, len);
        l->text[l->n][len] = 0;
        l->n++;
        if (!end)
            return 0;
        p = end + 1;
    }
}

typedef struct split_ctx {
    uint64_t *split;
} split_ctx;

static int on_chunk(void *ctx, const rpl_container_chunk *c)
{
    uint64_t *split = ((split_ctx *)ctx)->split;
    uint64_t b = (uint64_t)c->size + 12;
    if (c->id == RPL_TAG_MESH)
        split[SPLIT_MESH] += b;
    else if (c->id == RPL_TAG_HIER)
        split[SPLIT_HIER] += b;
    else if (c->id == RPL_TAG_FRAM)
        split[SPLIT_FRAMES] += b;
    else
        split[SPLIT_OTHER] += b;
    return 0;
}

/* The stream's size by its chunks: everything that is not MESH, HIER or FRAM (the header,
 * INDX, BLCK, meta, END) is "other", so that the parts add up to the size. */
static int rate_split(const uint8_t *stream, size_t size, const rpl_limits *limits,
                      uint64_t *split, rpl_diag *d)
{
    memset(split, 0, sizeof(uint64_t) * SPLIT_N);
    rpl_container_limits lim;
    rpl_container_limits_default(&lim);
    lim.counts = *limits;
    rpl_stream_header h;
    split_ctx ctx = {split};
    int st = rpl_container_parse(stream, size, &lim, &h, on_chunk, &ctx, d);
    if (st < 0)
        return st;
    uint64_t sum = 0;
    for (int i = 0; i < SPLIT_N; i++)
        sum += split[i];
    split[SPLIT_OTHER] += size - sum; /* the header and END */
    return RPL_OK;
}

/* What the frames of a stream measured against its input share (cli_decode_cb). */
typedef struct rd_measure {
    const rpl_anim *a;
    rpl_metrics *m;
    double cb_s; /* time spent in the callbacks, not the decoder */
} rd_measure;

static int measure_info(void *user, const rpl_decoder *dec, const rpl_decoder_info *info, uint32_t first,
                        uint32_t count, rpl_diag *d)
{
    (void)dec;
    (void)first;
    (void)count;
    const rd_measure *rm = user;
    if (info->vertices == rm->a->mesh.nverts && info->frames == rm->a->nframes &&
        (!info->renumbered || info->vertex_ids))
        return RPL_OK;
    rpl_diag_clear(d);
    d->code = RPL_ERR_MISMATCH;
    snprintf(d->message, sizeof d->message, "the stream has %u frames of %u vertices%s",
             info->frames, info->vertices,
             info->renumbered && !info->vertex_ids
                 ? ", renumbered without their input ids: not comparable with the input"
                 : "");
    return RPL_ERR_MISMATCH;
}

static int measure_frame(void *user, const rpl_decoder *dec, uint32_t index, const float *xyz,
                         rpl_diag *d)
{
    (void)dec;
    (void)d;
    rd_measure *rm = user;
    double t0 = cli_now();
    int st = rpl_metrics_add_frame(rm->m, rm->a->frames + 3 * (size_t)rm->a->mesh.nverts * index,
                                   xyz);
    rm->cb_s += cli_now() - t0;
    return st;
}

/* Decodes stream (size bytes) frame by frame through the CLI's stream reader (every frame,
 * END, nothing after it; the input's vertex order) with the decoder parameters dp and
 * measures it against a; *dec_s is the time spent decoding, the measuring left out. */
static int decode_and_measure(const rpl_anim *a, const uint8_t *stream, size_t size,
                              const rpl_decoder_params *dp, rpl_metrics_result *res,
                              double *dec_s, rpl_diag *d)
{
    const size_t fs = 3 * (size_t)a->mesh.nverts;
    rd_measure rm = {a, NULL, 0};
    int st = rpl_metrics_create(&rm.m, &a->mesh, 0);
    for (uint32_t f = 0; st >= 0 && f < a->nframes; f++)
        st = rpl_metrics_add_reference(rm.m, a->frames + f * fs);
    const cli_decode_cb cb = {measure_info, measure_frame, &rm, 1};
    double t0 = cli_now();
    if (st >= 0)
        st = cli_stream_decode_memory("the stream", stream, size, dp, &cb, d);
    *dec_s = cli_now() - t0 - rm.cb_s;
    if (st >= 0)
        st = rpl_metrics_finish(rm.m, res);
    if (st < 0 && !d->message[0])
        snprintf(d->message, sizeof d->message, "measuring the stream: %s", rpl_strerror(st));
    rpl_metrics_destroy(&rm.m);
    return st < 0 ? st : RPL_OK;
}

/* The sequence's name: the folder of ".../dance/anim.pc2" (files named anim.* or
 * frames.*, or an OBJ sequence's folder), else the file name without its extension. */
static void sequence_name(const char *path, char *out, size_t cap)
{
    size_t n = strlen(path);
    while (n > 1 && path[n - 1] == '/')
        n--;
    size_t b = n;
    while (b > 0 && path[b - 1] != '/')
        b--;
    const char *base = path + b;
    size_t blen = n - b;
    const char *dot = memchr(base, '.', blen);
    size_t stem = dot ? (size_t)(dot - base) : blen;
    int generic = (stem == 4 && !strncmp(base, "anim", 4)) ||
                  (stem == 6 && !strncmp(base, "frames", 6)) || !dot;
    if (generic && b > 1) {
        size_t e = b - 1, s0 = e;
        while (s0 > 0 && path[s0 - 1] != '/')
            s0--;
        if (e > s0 && !(e - s0 == 1 && path[s0] == '.')) {
            snprintf(out, cap, "%.*s", (int)(e - s0), path + s0);
            return;
        }
    }
    if (!dot || generic)
        stem = blen;
    snprintf(out, cap, "%.*s", (int)stem, base);
}

/* A field that only ripple's rows have. */
static void opt_u64(FILE *f, int known, uint64_t v)
{
    if (known)
        fprintf(f, "%llu", (unsigned long long)v);
}

static void opt_double(FILE *f, int known, double v)
{
    if (known)
        fprintf(f, "%.9g", v);
}

static const char csv_head[] =
    "sequence,input,codec,setting,bytes,bpvf,bpvf_mesh,bpvf_hier,bpvf_frames,bpvf_other,"
    "passes,rel_step,frames,vertices,diagonal,rms,max_error,max_error_abs,kg,normal_mean_deg,"
    "normal_rms_deg,normal_p95_deg,normal_count,normal_degenerate,sted,sted_s,sted_t,encode_s,"
    "decode_s\n";

static int write_csv(const char *path, int force, char **inputs, char (*names)[256],
                     const rd_row *r, int n, rpl_diag *d)
{
    rpl_tmpfile t;
    int st = rpl_tmp_open(&t, path, d);
    if (st >= 0) {
        fputs(csv_head, t.f);
        for (int i = 0; i < n; i++) {
            const rd_row *p = &r[i];
            const rpl_metrics_result *m = &p->m;
            /* the names as CSV fields: quoted when they hold a comma or a quote */
            const char *fields[] = {names[p->seq], inputs[p->seq], p->codec, p->setting};
            for (int k = 0; k < 4; k++) {
                const char *v = fields[k];
                if (strpbrk(v, ",\"\n")) {
                    fputc('"', t.f);
                    for (const char *c = v; *c; c++) {
                        if (*c == '"')
                            fputc('"', t.f);
                        fputc(*c, t.f);
                    }
                    fputc('"', t.f);
                } else {
                    fputs(v, t.f);
                }
                fputc(',', t.f);
            }
            fprintf(t.f, "%llu,%.9g", (unsigned long long)p->bytes, p->bpvf);
            for (int k = 0; k < SPLIT_N; k++) {
                fputc(',', t.f);
                opt_double(t.f, p->is_ripple, rpl_bpvf(p->split[k], m->vertices, m->frames));
            }
            fputc(',', t.f);
            opt_u64(t.f, p->is_ripple, p->passes);
            fputc(',', t.f);
            opt_double(t.f, p->is_ripple, p->rel_step);
            fprintf(t.f,
                    ",%u,%u,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%llu,%llu,%.9g,%.9g,%.9g,"
                    "%.4f,%.4f\n",
                    m->frames, m->vertices, m->diagonal, m->rms, m->max_error, m->max_error_abs,
                    m->kg, m->normal_mean_deg, m->normal_rms_deg, m->normal_p95_deg,
                    (unsigned long long)m->normal_count,
                    (unsigned long long)m->normal_degenerate, m->sted, m->sted_s, m->sted_t,
                    p->enc_s, p->dec_s);
        }
        st = rpl_tmp_close(&t, d);
    }
    if (st >= 0)
        st = rpl_tmp_commit(&t, force, d);
    rpl_tmp_discard(&t);
    return st;
}

#ifdef RPL_HAVE_PLOT
/* The plot of input `seq`: FILE itself with one input, else FILE's name with -SEQUENCE
 * before its extension. */
static void plot_path(const char *plot, int ninputs, const char *seq, char *out, size_t cap)
{
    if (ninputs == 1) {
        snprintf(out, cap, "%s", plot);
        return;
    }
    const char *dot = strrchr(plot, '.');
    snprintf(out, cap, "%.*s-%s%s", (int)(dot - plot), plot, seq, dot);
}

/* One picture for input seq: a curve per codec, its rows in order. */
static int draw_plot(const char *path, const char *title, int force, const rd_row *rows,
                     int nrows, int seq, const char *const *codecs, int ncodecs)
{
    /* per curve: bpvf and six metrics, and the labels */
    double *v = malloc(sizeof(double) * 7 * (size_t)(nrows ? nrows : 1));
    const char **labels = malloc(sizeof(char *) * (size_t)(nrows ? nrows : 1));
    rpl_plot_series s[RD_MAX_CODECS + 1];
    size_t ns = 0, used = 0;
    if (!v || !labels) {
        free(v);
        free(labels);
        fprintf(stderr, "ripple rd: out of memory\n");
        return EXIT_IO;
    }
    for (int c = 0; c < ncodecs; c++) {
        size_t n = 0;
        for (int i = 0; i < nrows; i++)
            if (rows[i].seq == seq && !strcmp(rows[i].codec, codecs[c]))
                n++;
        if (!n)
            continue;
        double *b = v + 7 * used;
        const char **lab = labels + used;
        size_t k = 0;
        for (int i = 0; i < nrows; i++) {
            const rd_row *r = &rows[i];
            if (r->seq != seq || strcmp(r->codec, codecs[c]))
                continue;
            b[k] = r->bpvf;
            b[n + k] = r->m.kg;
            b[2 * n + k] = r->m.normal_mean_deg;
            b[3 * n + k] = r->m.rms;
            b[4 * n + k] = r->m.max_error;
            b[5 * n + k] = r->m.normal_p95_deg;
            b[6 * n + k] = r->m.sted;
            lab[k] = r->setting;
            k++;
        }
        s[ns++] = (rpl_plot_series){.name = codecs[c], .n = n, .bpvf = b, .kg = b + n,
                                    .normal_deg = b + 2 * n, .rms = b + 3 * n,
                                    .max_error = b + 4 * n, .normal_p95_deg = b + 5 * n,
                                    .sted = b + 6 * n, .labels = lab};
        used += n;
    }
    char err[1024];
    int r = rpl_plot_rd(path, title, s, ns, force, err, sizeof err);
    free(v);
    free(labels);
    if (r < 0) {
        fprintf(stderr, "ripple rd: %s\n", err);
        return EXIT_IO;
    }
    return EXIT_OK;
}
#endif

static void print_rows(char (*names)[256], const rd_row *p, int n)
{
    printf("  %-16s %-10s %-14s %10s %8s %9s %10s %10s %8s %8s\n", "sequence", "codec",
           "setting", "bytes", "bpvf", "KG %", "normal deg", "max err", "enc s", "dec s");
    for (int i = 0; i < n; i++)
        printf("  %-16s %-10s %-14s %10llu %8.4f %9.4g %10.3f %10.3g %8.2f %8.3f\n",
               names[p[i].seq], p[i].codec, p[i].setting, (unsigned long long)p[i].bytes,
               p[i].bpvf, p[i].m.kg, p[i].m.normal_mean_deg, p[i].m.max_error, p[i].enc_s,
               p[i].dec_s);
}

static void print_json(char **inputs, char (*names)[256], int ninputs, const char *csv,
                       const char *plot, const rd_row *p, int n, int skipped, int failed)
{
    json_out j;
    json_begin(&j, stdout);
    json_key_array(&j, "inputs");
    for (int i = 0; i < ninputs; i++) {
        json_object_in_array(&j);
        json_string(&j, "sequence", names[i]);
        json_string(&j, "input", inputs[i]);
        json_close_object(&j);
    }
    json_close_array(&j);
    json_string(&j, "output", csv);
    if (plot)
        json_string(&j, "plot", plot);
    json_key_array(&j, "points");
    for (int i = 0; i < n; i++) {
        json_object_in_array(&j);
        json_string(&j, "sequence", names[p[i].seq]);
        json_string(&j, "codec", p[i].codec);
        json_string(&j, "setting", p[i].setting);
        json_uint(&j, "bytes", p[i].bytes);
        json_double(&j, "bpvf", p[i].bpvf);
        if (p[i].is_ripple) {
            json_uint(&j, "passes", p[i].passes);
            json_double(&j, "rel_step", p[i].rel_step);
        }
        json_double(&j, "kg", p[i].m.kg);
        json_double(&j, "rms", p[i].m.rms);
        json_double(&j, "max_error", p[i].m.max_error);
        json_double(&j, "normal_mean_deg", p[i].m.normal_mean_deg);
        json_double(&j, "normal_p95_deg", p[i].m.normal_p95_deg);
        json_double(&j, "sted", p[i].m.sted);
        json_double(&j, "encode_s", p[i].enc_s);
        json_double(&j, "decode_s", p[i].dec_s);
        json_close_object(&j);
    }
    json_close_array(&j);
    json_uint(&j, "skipped", (uint64_t)skipped);
    json_uint(&j, "failed", (uint64_t)failed);
    json_end(&j);
}

typedef struct rd_run {
    const rpl_encoder_params *tuned;
    const rpl_read_opts *ro;
    const rpl_decoder_params *dp; /* ripple's points are decoded as a user of the stream would */
    const rd_list *points, *settings;
    int steps, ripple;
    const rd_codec *codecs;
    int ncodecs;
    rd_row *rows;
    int nrows, skipped, failed;
} rd_run;

/* Ripple's points on input seq (a loaded). Returns RPL_OK or a fatal error with d filled
 * (an unreachable rate is skipped, not fatal). */
static int ripple_points(rd_run *run, int seq, const rpl_anim *a, const char *in,
                         cli_progress *pr, uint64_t *done, rpl_diag *d)
{
    const rd_list *l = run->points;
    for (int i = 0; i < l->n; i++) {
        rpl_encoder_params ep = *run->tuned;
        ep.limits = run->ro->limits;
        if (run->steps)
            ep.rel_step = l->v[i];
        else
            ep.target_bpvf = l->v[i];
        uint8_t *buf = NULL;
        size_t size = 0;
        rpl_encode_stats es;
        rpl_diag_clear(d);
        double t0 = cli_now();
        int st = rpl_encode_anim(a, &ep, &buf, &size, &es, d);
        double enc_s = cli_now() - t0;
        progress_update(pr, ++*done);
        if (st == RPL_ERR_RANGE && !run->steps) {
            progress_end(pr);
            const char *why = d->message; /* the encoder's message names itself */
            if (!strncmp(why, "encode: ", 8))
                why += 8;
            fprintf(stderr, "ripple rd: %s: skipping %s bpvf: %s\n", in, l->text[i], why);
            run->skipped++;
            continue;
        }
        if (st < 0)
            return st;
        rd_row *p = &run->rows[run->nrows];
        memset(p, 0, sizeof *p);
        p->seq = seq;
        p->codec = "ripple";
        snprintf(p->setting, sizeof p->setting, "%s=%s", run->steps ? "step" : "bpvf",
                 l->text[i]);
        p->is_ripple = 1;
        p->rel_step = es.passes ? es.chosen_rel_step : ep.rel_step;
        p->passes = es.passes ? es.passes : 1;
        p->bytes = size;
        p->bpvf = rpl_bpvf(size, a->mesh.nverts, a->nframes);
        p->enc_s = enc_s;
        st = rate_split(buf, size, &run->ro->limits, p->split, d);
        if (st >= 0)
            st = decode_and_measure(a, buf, size, run->dp, &p->m, &p->dec_s, d);
        free(buf);
        if (st < 0)
            return st;
        run->nrows++;
    }
    return RPL_OK;
}

/* The other codecs' points on input seq: a failing point is reported and skipped. */
static int codec_points(rd_run *run, int seq, const rpl_anim *a, const char *in,
                        cli_progress *pr, uint64_t *done, rpl_diag *d)
{
    if (!run->ncodecs)
        return RPL_OK;
    rd_workdir w;
    int st = rd_workdir_open(&w, a, d);
    for (int c = 0; st >= 0 && c < run->ncodecs; c++)
        for (int i = 0; i < run->settings->n; i++) {
            const char *setting = run->settings->text[i];
            rd_ext_point e;
            int r = rd_codec_run(&run->codecs[c], setting, a, in, &w, &run->ro->limits, &e, d);
            progress_update(pr, ++*done);
            if (r == RPL_ERR_NOMEM) {
                st = r;
                break;
            }
            if (r < 0) {
                progress_end(pr);
                fprintf(stderr, "ripple rd: %s: %s\n", in, d->message);
                run->failed++;
                continue;
            }
            rd_row *p = &run->rows[run->nrows++];
            memset(p, 0, sizeof *p);
            p->seq = seq;
            p->codec = run->codecs[c].name;
            snprintf(p->setting, sizeof p->setting, "%s", setting);
            p->bytes = e.bytes;
            p->bpvf = rpl_bpvf(e.bytes, a->mesh.nverts, a->nframes);
            p->enc_s = e.enc_s;
            p->dec_s = e.dec_s;
            p->m = e.m;
        }
    rd_workdir_close(&w);
    return st;
}

int cmd_rd(int argc, char **argv)
{
    static const struct option longopts[] = {
        CLI_COMMON_LONGOPTS,
        CLI_DECODE_LONGOPTS,
        {"rates", required_argument, NULL, OPT_RATES},
        {"steps", required_argument, NULL, OPT_STEPS},
        {"plot", required_argument, NULL, OPT_PLOT},
        {"no-ripple", no_argument, NULL, OPT_NO_RIPPLE},
        {"codec", required_argument, NULL, OPT_CODEC},
        {"codec-decode", required_argument, NULL, OPT_CODEC_DECODE},
        {"codec-settings", required_argument, NULL, OPT_CODEC_SETTINGS},
        {"codec-timeout", required_argument, NULL, OPT_CODEC_TIMEOUT},
        CLI_ENCODE_TUNING_LONGOPTS,
        {NULL, 0, NULL, 0}};
    cli_common c;
    cli_common_init(&c);
    rd_list points, settings;
    rd_codec codecs[RD_MAX_CODECS];
    int steps = -1, opt, no_ripple = 0, ncodecs = 0, have_settings = 0, ret = EXIT_USAGE;
    const char *plot = NULL;
    double timeout = 0;
    rpl_encoder_params tuned; /* the defaults with the tuning options applied */
    rpl_encoder_default_params(&tuned);
    points.n = settings.n = 0;
    optind = 1;
    while ((opt = getopt_long(argc, argv, CLI_COMMON_SHORTOPTS, longopts, NULL)) != -1) {
        if (opt == 'h') {
            fputs(rd_help, stdout);
            cli_print_memory_default(stdout);
            fputs(rd_help_tail, stdout);
            fputs(rd_help_tuning, stdout);
            fputs(rd_help_window, stdout);
            ret = EXIT_OK;
            goto done;
        }
        if (opt == OPT_RATES || opt == OPT_STEPS) {
            int is_steps = opt == OPT_STEPS;
            if (steps >= 0) {
                cli_usage_error("rd", "give one of --rates and --steps, once");
                goto done;
            }
            steps = is_steps;
            if (parse_list(is_steps ? "--steps" : "--rates", optarg, is_steps, &points))
                goto done;
            continue;
        }
        if (opt == OPT_NO_RIPPLE) {
            no_ripple = 1;
            continue;
        }
        if (opt == OPT_CODEC) {
            if (ncodecs == RD_MAX_CODECS) {
                cli_usage_error("rd", "--codec: at most %d codecs", RD_MAX_CODECS);
                goto done;
            }
            if (rd_codec_parse(&codecs[ncodecs], optarg))
                goto done;
            ncodecs++;
            continue;
        }
        if (opt == OPT_CODEC_DECODE) {
            if (rd_codec_parse_decode(codecs, ncodecs, optarg))
                goto done;
            continue;
        }
        if (opt == OPT_CODEC_SETTINGS) {
            if (have_settings++) {
                cli_usage_error("rd", "give --codec-settings once");
                goto done;
            }
            if (parse_list("--codec-settings", optarg, 2, &settings))
                goto done;
            continue;
        }
        if (opt == OPT_CODEC_TIMEOUT) {
            char *end = NULL;
            errno = 0;
            timeout = strtod(optarg, &end);
            if (errno || end == optarg || *end || !(timeout >= 0) || timeout > 1e6) {
                cli_usage_error("rd", "--codec-timeout takes seconds in [0, 1e6], not '%s'",
                                optarg);
                goto done;
            }
            continue;
        }
        if (opt == OPT_PLOT) {
#ifndef RPL_HAVE_PLOT
            cli_usage_error("rd", "ripple was built without cairo: --plot is not available");
            goto done;
#else
            if (!cli_has_ext(optarg, ".png") && !cli_has_ext(optarg, ".svg")) {
                cli_usage_error("rd", "--plot must name a .png or .svg file, not '%s'", optarg);
                goto done;
            }
            plot = optarg;
            continue;
#endif
        }
        int t = cli_encode_tuning_option("rd", opt, optarg, &tuned);
        if (t == 1)
            continue;
        if (t) {
            ret = t;
            goto done;
        }
        int k = cli_common_option(&c, "rd", opt, optarg);
        if (k < 0)
            goto done;
        if (k == 0) {
            cli_usage_error("rd", "unexpected option");
            goto done;
        }
    }
    if (optind >= argc) {
        cli_usage_error("rd", "no input file");
        goto done;
    }
    if (!no_ripple && steps < 0) {
        cli_usage_error("rd", "give the points: --rates R,R,... or --steps S,S,...");
        goto done;
    }
    if (no_ripple && !ncodecs) {
        cli_usage_error("rd", "--no-ripple needs a --codec");
        goto done;
    }
    if (no_ripple && steps >= 0) {
        cli_usage_error("rd", "--no-ripple: --rates / --steps would not be used");
        goto done;
    }
    if (ncodecs && !have_settings) {
        if (steps != 0) {
            cli_usage_error("rd", "--codec needs --codec-settings (or --rates, which it then "
                                  "takes)");
            goto done;
        }
        settings = points;
    }
    if (have_settings && !ncodecs) {
        cli_usage_error("rd", "--codec-settings without a --codec");
        goto done;
    }
    if (rd_codec_check(codecs, ncodecs))
        goto done;
    for (int i = 0; i < ncodecs; i++)
        codecs[i].timeout = timeout;
    if (ncodecs)
        rd_signals_install();
    if (!c.output) {
        cli_usage_error("rd", "no output: give -o RD.csv");
        goto done;
    }
    if (plot && (!strcmp(plot, c.output) || cli_same_file(plot, c.output))) {
        cli_usage_error("rd", "--plot and -o must name different files");
        goto done;
    }
    const int ninputs = argc - optind;
    char **inputs = argv + optind;
    for (int i = 0; i < ninputs; i++)
        if (cli_same_file(c.output, inputs[i]) || (plot && cli_same_file(plot, inputs[i]))) {
            cli_usage_error("rd", "an output would replace the input %s", inputs[i]);
            goto done;
        }
    char(*names)[256] = calloc((size_t)ninputs, sizeof *names);
    const size_t per_input = (size_t)(no_ripple ? 0 : points.n) + (size_t)ncodecs * settings.n;
    rd_row *rows = malloc(sizeof(rd_row) * (per_input * (size_t)ninputs + 1));
    if (!names || !rows) {
        free(names);
        free(rows);
        ret = cli_report("rd", RPL_ERR_NOMEM, NULL);
        goto done;
    }
    for (int i = 0; i < ninputs; i++)
        sequence_name(inputs[i], names[i], sizeof names[i]);
    for (int i = 0; plot && i < ninputs; i++)
        for (int k = 0; k < i; k++)
            if (!strcmp(names[i], names[k])) {
                cli_usage_error("rd", "%s and %s are both sequence '%s': their plots would have "
                                      "one name",
                                inputs[k], inputs[i], names[i]);
                free(names);
                free(rows);
                goto done;
            }

    rpl_diag d;
    rpl_decoder_params dp; /* every point is decoded as a user of the stream would */
    cli_decoder_params(&c, &dp);
    rpl_diag_clear(&d);
    int st = rpl_tmp_check_target(c.output, c.force, &d);
    /* the outputs: no input (nor a file one reads: an OBJ sequence's frames, a mesh) may be
     * one of them */
    const char **outs = calloc((size_t)ninputs + 1, sizeof *outs);
    char(*ppaths)[4096] = plot ? calloc((size_t)ninputs, sizeof *ppaths) : NULL;
    size_t nouts = 1;
    if (!outs || (plot && !ppaths))
        st = RPL_ERR_NOMEM;
    else
        outs[0] = c.output;
#ifdef RPL_HAVE_PLOT
    for (int i = 0; st >= 0 && plot && i < ninputs; i++) {
        plot_path(plot, ninputs, names[i], ppaths[i], sizeof ppaths[i]);
        outs[nouts++] = ppaths[i];
        st = rpl_tmp_check_target(ppaths[i], c.force, &d);
    }
#endif
    rpl_read_opts ro = cli_read_opts(&c);
    rd_run run = {&tuned, &ro, &dp, &points, &settings, steps > 0, !no_ripple, codecs, ncodecs,
                  rows, 0, 0, 0};
    cli_progress pr;
    uint64_t done = 0;
    progress_begin(&pr, "rd", per_input * (uint64_t)ninputs, c.quiet);
    for (int i = 0; st >= 0 && i < ninputs; i++) {
        rpl_anim a;
        rpl_diag_clear(&d);
        st = cli_load_checked(&a, inputs[i], &ro, outs, nouts, &d);
        if (st < 0)
            break;
        if (run.ripple)
            st = ripple_points(&run, i, &a, inputs[i], &pr, &done, &d);
        if (st >= 0)
            st = codec_points(&run, i, &a, inputs[i], &pr, &done, &d);
        if (st < 0 && d.message[0] && !strstr(d.message, inputs[i])) {
            char m[sizeof d.message];
            snprintf(m, sizeof m, "%s", d.message);
            snprintf(d.message, sizeof d.message, "%.200s: %.300s", inputs[i], m);
        }
        rpl_anim_free(&a);
    }
    progress_end(&pr);
    free(outs);
    if (st < 0) {
        ret = cli_report("rd", st, &d);
    } else if (!run.nrows) {
        fprintf(stderr, "ripple rd: none of the %llu points could be made; nothing written\n",
                (unsigned long long)(per_input * (uint64_t)ninputs));
        ret = cli_exit_code(run.failed ? RPL_ERR_FORMAT : RPL_ERR_RANGE);
    } else if ((st = write_csv(c.output, c.force, inputs, names, rows, run.nrows, &d)) < 0) {
        ret = cli_report("rd", st, &d);
    } else {
        ret = EXIT_OK;
#ifdef RPL_HAVE_PLOT
        const char *cnames[RD_MAX_CODECS + 1];
        int nc = 0;
        if (run.ripple)
            cnames[nc++] = "ripple";
        for (int k = 0; k < ncodecs; k++)
            cnames[nc++] = codecs[k].name;
        for (int i = 0; plot && ret == EXIT_OK && i < ninputs; i++) {
            char title[512];
            snprintf(title, sizeof title, "%s", names[i]);
            for (int k = 0; k < run.nrows; k++)
                if (rows[k].seq == i) {
                    snprintf(title, sizeof title, "%s  (%u vertices, %u frames)", names[i],
                             rows[k].m.vertices, rows[k].m.frames);
                    break;
                }
            ret = draw_plot(ppaths[i], title, c.force, rows, run.nrows, i, cnames, nc);
        }
#endif
        if (ret == EXIT_OK && c.json)
            print_json(inputs, names, ninputs, c.output, plot, rows, run.nrows, run.skipped,
                       run.failed);
        else if (ret == EXIT_OK && !c.quiet)
            print_rows(names, rows, run.nrows);
        if (ret == EXIT_OK && run.failed)
            ret = EXIT_BAD_INPUT;
    }
    free(names);
    free(rows);
    free(ppaths);
done:
    rd_codec_free(codecs, ncodecs);
    return ret;
}
