/* bench_peers: ripple against the peers a user would pick instead, in one process, on every
 * sequence of a data folder (or a small synthetic animation), at several settings each.
 *
 * usage: bench_peers DATA_DIR [-o OUT_DIR] [--seq NAME]... [--quick] [--reps N]
 *                    [--zstd-level N] [--draco-speed N] [--shared-bench DIR]
 *        bench_peers --synthetic [-o OUT_DIR] [--quick] ...
 *
 * DATA_DIR holds one folder per sequence with anim.pc2 + mesh.obj (../shared/data), or is
 * such a folder. Per sequence it prints a table of every setting (bpvf, KG, normal error,
 * encode / decode speed, self-check), bpvf at equal KG error and at equal mean normal error
 * on each codec's Pareto front, the ratio ripple / best peer, the ripple decoder's peak
 * heap, and the reference numbers of ../shared/bench/results/<seq>_summary.md when present.
 * OUT_DIR (default bench-out) receives <seq>.csv (one row per codec and setting) and
 * <seq>_summary.md (the printed report).
 *
 * Speed: in-process, one thread, median of --reps runs (default 3) of the whole encode and
 * the whole decode, as vertex-frames per second. The table's speeds use the thread's CPU
 * time (the machine is shared: wall time moves with the other jobs); the CSV has both.
 *
 * Exit codes: 0 ok (every row verified), 1 bad input data or a failed verification, 2 usage,
 * 3 I/O or internal error. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include <ripple/decoder.h>
#include <ripple/io.h>
#include <ripple/metrics.h>

#include "bench_time.h"
#include "peers/front.h"
#include "peers/heap.h"
#include "peers/peers.h"

#ifdef RPL_HAVE_PLOT
#include "plot.h" /* cli/plot.h: rpl_plot_rd(), rpl_plot_series (another branch; see emit_plot) */
#endif

enum { MAX_PEERS = 8, MAX_SEQS = 64, MAX_REPS = 15 };

typedef struct row {
    const bp_peer *peer;
    double v;
    size_t bytes, conn_bytes, heap;
    double bpvf;
    rpl_metrics_result m;
    double enc_cpu, dec_cpu, enc_wall, dec_wall; /* medians, seconds */
    int ok;
    char verified[256];
} row;

typedef struct opts {
    const char *data, *out, *shared_bench;
    const char *seqs[MAX_SEQS];
    int nseqs, quick, reps, zstd_level, draco_speed, synthetic;
} opts;

static const double kg_targets[] = {0.25, 0.5}, nrm_targets[] = {1.0, 3.0};

static double now(clockid_t c)
{
    struct timespec t;
    clock_gettime(c, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void fmt_setting(char *buf, size_t len, const bp_peer *p, double v)
{
    if (v == floor(v))
        snprintf(buf, len, "%s=%.0f", p->param, v);
    else
        snprintf(buf, len, "%s=%g", p->param, v);
}

/* One codec at one setting: encode and decode reps times (the streams must be identical:
 * every peer is deterministic), verify, measure. Returns 0, or -1 on an internal error. */
static int run_one(bp_peer *p, const bp_seq *s, double v, int reps, row *r, float *dec)
{
    double ec[MAX_REPS], ew[MAX_REPS], dc[MAX_REPS], dw[MAX_REPS];
    uint8_t *stream = NULL;
    size_t size = 0;
    char msg[200] = "";
    memset(r, 0, sizeof *r);
    r->peer = p;
    r->v = v;
    for (int i = 0; i < reps; i++) {
        uint8_t *out = NULL;
        size_t n = 0, conn = 0;
        double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_THREAD_CPUTIME_ID);
        int st = p->encode(p, s, v, &out, &n, &conn, msg, sizeof msg);
        ec[i] = now(CLOCK_THREAD_CPUTIME_ID) - c0;
        ew[i] = now(CLOCK_MONOTONIC) - w0;
        if (st) {
            snprintf(r->verified, sizeof r->verified, "ENCODE_FAIL: %s", msg);
            free(stream);
            return 0;
        }
        if (stream && (n != size || memcmp(out, stream, n))) {
            snprintf(r->verified, sizeof r->verified, "NONDETERMINISTIC encode");
            free(out);
            free(stream);
            return 0;
        }
        free(stream);
        stream = out;
        size = n;
        r->conn_bytes = conn;
    }
    for (int i = 0; i < reps; i++) {
        double w0 = now(CLOCK_MONOTONIC), c0 = now(CLOCK_THREAD_CPUTIME_ID);
        int st = p->decode(p, s, v, stream, size, dec, msg, sizeof msg);
        dc[i] = now(CLOCK_THREAD_CPUTIME_ID) - c0;
        dw[i] = now(CLOCK_MONOTONIC) - w0;
        if (st) {
            snprintf(r->verified, sizeof r->verified, "DECODE_FAIL: %s", msg);
            free(stream);
            return 0;
        }
    }
    free(stream);
    r->heap = p->heap_peak;
    r->bytes = size;
    r->bpvf = rpl_bpvf(size, s->nv, s->nf);
    r->enc_cpu = median(ec, reps);
    r->enc_wall = median(ew, reps);
    r->dec_cpu = median(dc, reps);
    r->dec_wall = median(dw, reps);
    if (p->verify(p, s, v, dec, msg, sizeof msg)) {
        snprintf(r->verified, sizeof r->verified, "VERIFY_FAIL: %s", msg);
        return 0;
    }
    snprintf(r->verified, sizeof r->verified, "%s", msg);
    /* the same metrics code for every codec, on exactly the frames decoded */
    rpl_metrics *m = NULL;
    int st = rpl_metrics_create(&m, &s->anim->mesh, 0);
    for (uint32_t f = 0; st == RPL_OK && f < s->nf; f++)
        st = rpl_metrics_add_reference(m, s->pos + 3 * (size_t)f * s->nv);
    for (uint32_t f = 0; st == RPL_OK && f < s->nf; f++)
        st = rpl_metrics_add_frame(m, s->pos + 3 * (size_t)f * s->nv, dec + 3 * (size_t)f * s->nv);
    if (st == RPL_OK)
        st = rpl_metrics_finish(m, &r->m);
    rpl_metrics_destroy(&m);
    if (st != RPL_OK) {
        snprintf(r->verified, sizeof r->verified, "METRICS_FAIL: %s", rpl_strerror(st));
        return -1;
    }
    r->ok = 1;
    return 0;
}

/* Prints "x.xxx", "<=x.xxx" or "-" for a codec's rate at a target into buf. */
static bp_at_kind rate_at(const row *rows, size_t nrows, const bp_peer *p, int normal,
                          double target, double *val)
{
    double b[64], e[64];
    size_t n = 0;
    for (size_t i = 0; i < nrows && n < 64; i++)
        if (rows[i].peer == p && rows[i].ok) {
            b[n] = rows[i].bpvf;
            e[n++] = normal ? rows[i].m.normal_mean_deg : rows[i].m.kg;
        }
    return bp_rate_at(b, e, n, target, val);
}

static void fmt_at(char *buf, size_t len, bp_at_kind k, double v)
{
    if (k == BP_AT_NONE)
        snprintf(buf, len, "- (not reached)");
    else
        snprintf(buf, len, "%s%.3f", k == BP_AT_CHEAPEST ? "<=" : "", v);
}

/* The reference rows of ../shared/bench/results/<seq>_summary.md (its KG table). */
static void print_shared(FILE *o, const opts *op, const char *seq)
{
    static const char *const keep[] = {"| peer | KG", "| pca_shape |", "| pca_traj |",
                                       "| quant_delta_zstd |", "| meshopt_delta_zstd |",
                                       "| meshopt_abs_zstd |", "| draco_edgebreaker |"};
    char path[4096], line[2048];
    snprintf(path, sizeof path, "%s/results/%s_summary.md", op->shared_bench, seq);
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    fprintf(o, "\nReference: %s (process wall times there; its Draco runs at speed 0, its "
               "KG targets differ)\n\n", path);
    int in_kg = 0, header = 0;
    while (fgets(line, sizeof line, f)) {
        if (strstr(line, "Best bpvf at a KG-error target"))
            in_kg = 1;
        else if (line[0] == '#')
            in_kg = 0;
        if (!in_kg)
            continue;
        for (size_t k = 0; k < sizeof keep / sizeof *keep; k++)
            if (!strncmp(line, keep[k], strlen(keep[k]))) {
                fputs(line, o);
                if (k == 0 && !header++)
                    fputs("|---|---|---|---|\n", o);
            }
    }
    fclose(f);
}

static void report(FILE *o, const opts *op, const bp_seq *s, bp_peer *peers, int npeers,
                   const row *rows, size_t nrows)
{
    const double vf = (double)s->nv * s->nf;
    fprintf(o, "## %s\n\n%u vertices, %u triangles, %u frames (%.2f M vertex-frames); zstd "
               "level %d; %d runs per timing.\n\n", s->name, s->nv, s->ntris, s->nf, vf / 1e6,
            s->zstd_level, op->reps);
    fprintf(o, "| codec | setting | bpvf | conn bpvf | KG %% | normal mean ° | RMS/diag | enc Mvf/s "
               "| dec Mvf/s | check |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (size_t i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        char set[64];
        fmt_setting(set, sizeof set, r->peer, r->v);
        if (!r->ok) {
            fprintf(o, "| %s | %s | | | | | | | | %s |\n", r->peer->name, set, r->verified);
            continue;
        }
        fprintf(o, "| %s | %s | %.3f | %.3f | %.4f | %.3f | %.3g | %.2f | %.2f | %s |\n",
                r->peer->name, set, r->bpvf, rpl_bpvf(r->conn_bytes, s->nv, s->nf), r->m.kg,
                r->m.normal_mean_deg, r->m.rms, vf / r->enc_cpu / 1e6, vf / r->dec_cpu / 1e6,
                r->verified);
    }
    fprintf(o, "\n### bpvf at equal error (Pareto front, log-log interpolation; <=x: the "
               "cheapest setting already meets it)\n\n| codec | KG 0.25 | KG 0.5 | normal 1° | "
               "normal 3° |\n|---|---|---|---|---|\n");
    double best[4], rip[4];
    bp_at_kind bestk[4], ripk[4];
    const char *bestn[4];
    for (int t = 0; t < 4; t++) {
        best[t] = INFINITY;
        bestk[t] = ripk[t] = BP_AT_NONE;
        bestn[t] = "";
        rip[t] = NAN;
    }
    for (int p = 0; p < npeers; p++) {
        fprintf(o, "| %s |", peers[p].name);
        for (int t = 0; t < 4; t++) {
            double v = 0;
            bp_at_kind k = rate_at(rows, nrows, &peers[p], t >= 2,
                                   t < 2 ? kg_targets[t] : nrm_targets[t - 2], &v);
            char buf[64];
            fmt_at(buf, sizeof buf, k, v);
            fprintf(o, " %s |", buf);
            if (k == BP_AT_NONE)
                continue;
            if (peers[p].family == BP_FAMILY_RIPPLE) {
                rip[t] = v;
                ripk[t] = k;
            } else if (peers[p].family == BP_FAMILY_PEER && v < best[t]) {
                best[t] = v;
                bestk[t] = k;
                bestn[t] = peers[p].name;
            }
        }
        fprintf(o, "\n");
    }
    fprintf(o, "\n**ripple / best of (Draco, meshopt+zstd, quant+delta+zstd)**:");
    static const char *const tn[] = {"KG 0.25", "KG 0.5", "normal 1°", "normal 3°"};
    for (int t = 0; t < 4; t++) {
        if (ripk[t] == BP_AT_NONE)
            fprintf(o, " %s: ripple does not reach it;", tn[t]);
        else if (bestk[t] == BP_AT_NONE)
            fprintf(o, " %s: no peer reaches it (ripple %.3f);", tn[t], rip[t]);
        else
            fprintf(o, " %s: %s%.3f (%.3f vs %s %.3f%s);", tn[t],
                    ripk[t] == BP_AT_CHEAPEST || bestk[t] == BP_AT_CHEAPEST ? "~" : "",
                    rip[t] / best[t], rip[t], bestn[t], best[t],
                    bestk[t] == BP_AT_CHEAPEST ? " upper bound" : "");
    }
    fprintf(o, "\n\n### Speed (median over settings of each setting's median; M vertex-frames/s, "
               "thread CPU time, one thread)\n\n| codec | encode | decode | encode (wall) | "
               "decode (wall) |\n|---|---:|---:|---:|---:|\n");
    for (int p = 0; p < npeers; p++) {
        double e[64], d[64], ew[64], dw[64];
        int n = 0;
        for (size_t i = 0; i < nrows && n < 64; i++)
            if (rows[i].peer == &peers[p] && rows[i].ok) {
                e[n] = vf / rows[i].enc_cpu / 1e6;
                d[n] = vf / rows[i].dec_cpu / 1e6;
                ew[n] = vf / rows[i].enc_wall / 1e6;
                dw[n++] = vf / rows[i].dec_wall / 1e6;
            }
        if (n)
            fprintf(o, "| %s | %.2f | %.2f | %.2f | %.2f |\n", peers[p].name, median(e, n),
                    median(d, n), median(ew, n), median(dw, n));
    }
    size_t heap = 0;
    for (size_t i = 0; i < nrows; i++)
        if (rows[i].peer->family == BP_FAMILY_RIPPLE && rows[i].heap > heap)
            heap = rows[i].heap;
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    if (bp_heap_available())
        fprintf(o, "\nripple decoder peak heap (default rpl_decoder_params, largest over the "
                   "settings; the caller's output frame is not included): %zu bytes, of which "
                   "%u are the container's input buffer (max_chunk_size); the rest, %zu bytes "
                   "= %.0f bytes per vertex, is the stream's state\n", heap, dp.max_chunk_size,
                heap > dp.max_chunk_size ? heap - dp.max_chunk_size : 0,
                heap > dp.max_chunk_size ? (double)(heap - dp.max_chunk_size) / s->nv : 0.0);
    else
        fprintf(o, "\nripple decoder peak heap: not measured (linker without --wrap)\n");
    print_shared(o, op, s->name);
    fprintf(o, "\n");
}

static int write_csv(const char *dir, const bp_seq *s, const row *rows, size_t nrows)
{
    char path[4096], tmp[4200];
    snprintf(path, sizeof path, "%s/%s.csv", dir, s->name);
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return -1;
    const double vf = (double)s->nv * s->nf;
    fprintf(f, "sequence,codec,param,setting,bytes,conn_bytes,bpvf,kg,rms,max_err,"
               "normal_mean_deg,normal_rms_deg,normal_p95_deg,sted,enc_s_cpu,dec_s_cpu,"
               "enc_s_wall,dec_s_wall,enc_Mvf_s,dec_Mvf_s,decoder_heap_bytes,verified\n");
    for (size_t i = 0; i < nrows; i++) {
        const row *r = &rows[i];
        fprintf(f, "%s,%s,%s,%g,%zu,%zu,%.6f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,"
                   "%.6g,%.4g,%.4g,%zu,\"%s\"\n",
                s->name, r->peer->name, r->peer->param, r->v, r->bytes, r->conn_bytes, r->bpvf,
                r->m.kg, r->m.rms, r->m.max_error, r->m.normal_mean_deg, r->m.normal_rms_deg,
                r->m.normal_p95_deg, r->m.sted, r->enc_cpu, r->dec_cpu, r->enc_wall, r->dec_wall,
                r->ok ? vf / r->enc_cpu / 1e6 : 0, r->ok ? vf / r->dec_cpu / 1e6 : 0, r->heap,
                r->verified);
    }
    if (fclose(f) || rename(tmp, path)) {
        remove(tmp);
        return -1;
    }
    return 0;
}

/* emit_plot(): the rate-distortion plot of a sequence, OUT_DIR/<seq>.png, one series per
 * codec (bpvf against KG and against mean normal error). cli/plot.{h,c} (rpl_plot_rd, cairo)
 * lives on another branch (main, since this was written); its cli/meson.build declares
 * plot_dep (cairo, -DRPL_HAVE_PLOT) when cairo is found, and bench/meson.build links it when
 * that variable exists, so the body below is compiled then. Without RPL_HAVE_PLOT this is a
 * no-op. */
static int emit_plot(const char *dir, const bp_seq *s, const bp_peer *peers, int npeers,
                     const row *rows, size_t nrows)
{
#ifdef RPL_HAVE_PLOT
    rpl_plot_series ser[MAX_PEERS];
    double b[MAX_PEERS][64], k[MAX_PEERS][64], nd[MAX_PEERS][64];
    size_t ns = 0;
    for (int p = 0; p < npeers; p++) {
        size_t n = 0;
        for (size_t i = 0; i < nrows && n < 64; i++)
            if (rows[i].peer == &peers[p] && rows[i].ok) {
                b[ns][n] = rows[i].bpvf;
                k[ns][n] = rows[i].m.kg;
                nd[ns][n++] = rows[i].m.normal_mean_deg;
            }
        if (n)
            ser[ns] = (rpl_plot_series){.name = peers[p].name, .n = n, .bpvf = b[ns], .kg = k[ns],
                                        .normal_deg = nd[ns]},
            ns++;
    }
    char path[4096], err[256];
    snprintf(path, sizeof path, "%s/%s.png", dir, s->name);
    if (rpl_plot_rd(path, s->name, ser, ns, 1 /* force: replace */, err, sizeof err)) {
        fprintf(stderr, "bench_peers: %s: %s\n", path, err);
        return -1;
    }
#else
    (void)dir, (void)s, (void)peers, (void)npeers, (void)rows, (void)nrows;
#endif
    return 0;
}

/* A waving 24 x 24 grid, 20 frames: the smoke test's input (no files needed). */
static int make_synthetic(rpl_anim *a)
{
    enum { N = 24, F = 20 };
    memset(a, 0, sizeof *a);
    a->mesh.nverts = N * N;
    a->mesh.ntris = 2 * (N - 1) * (N - 1);
    a->mesh.npolys = a->mesh.ntris;
    a->nframes = F;
    a->mesh.tris = malloc(sizeof(uint32_t) * 3 * a->mesh.ntris);
    a->frames = malloc(sizeof(float) * 3 * N * N * F);
    if (!a->mesh.tris || !a->frames)
        return -1;
    uint32_t *t = a->mesh.tris;
    for (uint32_t y = 0; y + 1 < N; y++)
        for (uint32_t x = 0; x + 1 < N; x++) {
            uint32_t v = y * N + x;
            *t++ = v, *t++ = v + 1, *t++ = v + N;
            *t++ = v + 1, *t++ = v + N + 1, *t++ = v + N;
        }
    for (uint32_t f = 0; f < F; f++)
        for (uint32_t v = 0; v < N * N; v++) {
            float *p = a->frames + 3 * ((size_t)f * N * N + v);
            double x = (double)(v % N) / (N - 1), y = (double)(v / N) / (N - 1);
            p[0] = (float)x;
            p[1] = (float)y;
            p[2] = (float)(0.1 * sin(6.0 * x + 0.3 * f) * cos(4.0 * y - 0.2 * f));
        }
    return 0;
}

static int run_sequence(const opts *op, const char *name, rpl_anim *a, bp_peer *peers, int npeers)
{
    bp_seq s = {.name = name, .anim = a, .nv = a->mesh.nverts, .nf = a->nframes,
                .ntris = a->mesh.ntris, .tris = a->mesh.tris, .pos = a->frames,
                .zstd_level = op->zstd_level};
    for (int c = 0; c < 3; c++) {
        s.lo[c] = INFINITY;
        s.hi[c] = -INFINITY;
    }
    for (size_t i = 0; i < 3 * (size_t)s.nv * s.nf; i++) {
        s.lo[i % 3] = fmin(s.lo[i % 3], a->frames[i]);
        s.hi[i % 3] = fmax(s.hi[i % 3], a->frames[i]);
    }
    size_t cap = 0;
    for (int p = 0; p < npeers; p++)
        cap += peers[p].nset;
    row *rows = calloc(cap, sizeof *rows);
    float *dec = malloc(sizeof(float) * 3 * (size_t)s.nv * s.nf);
    if (!rows || !dec) {
        free(rows);
        free(dec);
        fprintf(stderr, "bench_peers: %s: out of memory\n", name);
        return 3;
    }
    size_t nrows = 0;
    int bad = 0;
    double t0 = now(CLOCK_MONOTONIC);
    for (int p = 0; p < npeers; p++) {
        char msg[256] = "";
        if (peers[p].prepare && peers[p].prepare(&peers[p], &s, msg, sizeof msg)) {
            fprintf(stderr, "bench_peers: %s: %s: %s\n", name, peers[p].name, msg);
            bad = 1;
            continue;
        }
        for (size_t k = 0; k < peers[p].nset; k++) {
            row *r = &rows[nrows++];
            if (run_one(&peers[p], &s, peers[p].set[k], op->reps, r, dec)) {
                free(rows);
                free(dec);
                return 3;
            }
            if (!r->ok) {
                fprintf(stderr, "bench_peers: %s: %s %g: %s\n", name, peers[p].name,
                        peers[p].set[k], r->verified);
                bad = 1;
            }
        }
    }
    report(stdout, op, &s, peers, npeers, rows, nrows);
    printf("(%s: %.0f s)\n\n", name, now(CLOCK_MONOTONIC) - t0);
    fflush(stdout);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s_summary.md", op->out, name);
    FILE *f = fopen(path, "w");
    int io = !f;
    if (f) {
        report(f, op, &s, peers, npeers, rows, nrows);
        io |= fclose(f) != 0;
    }
    io |= write_csv(op->out, &s, rows, nrows) != 0;
    io |= emit_plot(op->out, &s, peers, npeers, rows, nrows) != 0;
    if (io)
        fprintf(stderr, "bench_peers: cannot write into %s\n", op->out);
    free(rows);
    free(dec);
    return io ? 3 : bad ? 1 : 0;
}

static int usage(const char *msg)
{
    if (msg)
        fprintf(stderr, "bench_peers: %s\n", msg);
    fprintf(stderr,
            "usage: bench_peers DATA_DIR [-o OUT_DIR] [--seq NAME]... [--quick] [--reps N]\n"
            "                   [--zstd-level N] [--draco-speed N] [--shared-bench DIR]\n"
            "       bench_peers --synthetic [-o OUT_DIR] [--quick] ...\n");
    return 2;
}

static int parse_int(const char *s, int lo, int hi, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || *end || end == s || v < lo || v > hi)
        return -1;
    *out = (int)v;
    return 0;
}

static int has_anim(const char *dir)
{
    char p[4096];
    struct stat st;
    snprintf(p, sizeof p, "%s/anim.pc2", dir);
    return stat(p, &st) == 0;
}

static int by_name(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv)
{
    opts op = {.out = "bench-out", .reps = 3, .zstd_level = 19, .draco_speed = -1};
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int need = !strcmp(a, "-o") || !strcmp(a, "--seq") || !strcmp(a, "--reps") ||
                   !strcmp(a, "--zstd-level") || !strcmp(a, "--draco-speed") ||
                   !strcmp(a, "--shared-bench");
        if (need && i + 1 >= argc) {
            fprintf(stderr, "bench_peers: option %s needs a value\n", a);
            return usage(NULL);
        }
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(NULL);
            return 0;
        } else if (!strcmp(a, "-o"))
            op.out = argv[++i];
        else if (!strcmp(a, "--seq")) {
            if (op.nseqs == MAX_SEQS)
                return usage("too many --seq");
            op.seqs[op.nseqs++] = argv[++i];
        } else if (!strcmp(a, "--shared-bench"))
            op.shared_bench = argv[++i];
        else if (!strcmp(a, "--reps")) {
            if (parse_int(argv[++i], 1, MAX_REPS, &op.reps))
                return usage("--reps: an integer in 1..15");
        } else if (!strcmp(a, "--zstd-level")) {
            if (parse_int(argv[++i], 1, 22, &op.zstd_level))
                return usage("--zstd-level: an integer in 1..22");
        } else if (!strcmp(a, "--draco-speed")) {
            if (parse_int(argv[++i], 0, 10, &op.draco_speed))
                return usage("--draco-speed: an integer in 0..10");
        } else if (!strcmp(a, "--quick"))
            op.quick = 1;
        else if (!strcmp(a, "--synthetic"))
            op.synthetic = 1;
        else if (a[0] == '-') {
            fprintf(stderr, "bench_peers: unknown option %s\n", a);
            return usage(NULL);
        } else if (op.data)
            return usage("one DATA_DIR only");
        else
            op.data = a;
    }
    if (!op.data == !op.synthetic)
        return usage("give DATA_DIR or --synthetic");
    char sb[4096];
    if (!op.shared_bench) {
        snprintf(sb, sizeof sb, "%s/../bench", op.data ? op.data : ".");
        op.shared_bench = sb;
    }
    if (mkdir(op.out, 0777) && errno != EEXIST) {
        fprintf(stderr, "bench_peers: cannot create %s: %s\n", op.out, strerror(errno));
        return 3;
    }

    bp_peer peers[MAX_PEERS];
    int npeers = 0;
    bp_peer_ripple(&peers[npeers++], op.quick);
    if (bp_peer_draco(&peers[npeers], op.quick, op.draco_speed) == 0)
        npeers++;
    else
        fprintf(stderr, "bench_peers: built without Draco: peer skipped\n");
    for (int delta = 0; delta < 2; delta++)
        for (int z = 1; z >= 0; z--)
            if (bp_peer_meshopt(&peers[npeers], op.quick, delta, z) == 0)
                npeers++;
            else if (delta == 0 && z == 1)
                fprintf(stderr, "bench_peers: built without meshoptimizer: peers skipped\n");
    bp_peer_quant_delta_zstd(&peers[npeers++], op.quick);

    int rc = 0;
    if (op.synthetic) {
        rpl_anim a;
        if (make_synthetic(&a)) {
            rpl_anim_free(&a);
            fprintf(stderr, "bench_peers: out of memory\n");
            return 3;
        }
        rc = run_sequence(&op, "synthetic", &a, peers, npeers);
        rpl_anim_free(&a);
    } else {
        char *names[MAX_SEQS];
        int n = 0;
        if (has_anim(op.data)) {
            const char *slash = strrchr(op.data, '/');
            names[n++] = strdup(slash && slash[1] ? slash + 1 : op.data);
        } else {
            DIR *d = opendir(op.data);
            if (!d) {
                fprintf(stderr, "bench_peers: cannot open %s: %s\n", op.data, strerror(errno));
                return 3;
            }
            struct dirent *e;
            while ((e = readdir(d)) && n < MAX_SEQS) {
                char p[4096];
                snprintf(p, sizeof p, "%s/%s", op.data, e->d_name);
                if (e->d_name[0] != '.' && has_anim(p))
                    names[n++] = strdup(e->d_name);
            }
            closedir(d);
            qsort(names, (size_t)n, sizeof *names, by_name);
        }
        for (int k = 0; k < op.nseqs; k++) {
            int found = 0;
            for (int j = 0; j < n; j++)
                found |= names[j] && !strcmp(names[j], op.seqs[k]);
            if (!found) {
                fprintf(stderr, "bench_peers: --seq %s: no %s/%s/anim.pc2\n", op.seqs[k],
                        op.data, op.seqs[k]);
                rc = 1;
            }
        }
        if (n == 0) {
            fprintf(stderr, "bench_peers: %s holds no sequence (NAME/anim.pc2 + mesh.obj)\n", op.data);
            rc = 1;
        }
        for (int j = 0; j < n && rc != 3; j++) {
            int want = op.nseqs == 0;
            for (int k = 0; k < op.nseqs; k++)
                want |= !strcmp(names[j], op.seqs[k]);
            if (!want || !names[j])
                continue;
            char anim[4096], mesh[4096];
            if (has_anim(op.data) && n == 1) {
                snprintf(anim, sizeof anim, "%s/anim.pc2", op.data);
                snprintf(mesh, sizeof mesh, "%s/mesh.obj", op.data);
            } else {
                snprintf(anim, sizeof anim, "%s/%s/anim.pc2", op.data, names[j]);
                snprintf(mesh, sizeof mesh, "%s/%s/mesh.obj", op.data, names[j]);
            }
            rpl_read_opts ro = {.mesh_path = mesh};
            rpl_anim a;
            rpl_diag d;
            rpl_diag_clear(&d);
            if (rpl_anim_load(&a, anim, &ro, &d)) {
                fprintf(stderr, "bench_peers: %s\n", d.message);
                rc = 1;
                continue;
            }
            int r = run_sequence(&op, names[j], &a, peers, npeers);
            rc = r > rc ? r : rc;
            rpl_anim_free(&a);
        }
        for (int j = 0; j < n; j++)
            free(names[j]);
    }
    for (int p = 0; p < npeers; p++)
        if (peers[p].release)
            peers[p].release(&peers[p]);
    return rc;
}
