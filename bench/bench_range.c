/* The range coder on synthetic coefficient-like integers: bits per symbol of
 * rpl_rc_enc_sint() with one adaptive context set, against zstd -19 on the same symbols
 * serialised as int8 (int16 little-endian when a value needs it) and against the empirical
 * (order-0) entropy; encode and decode speed in millions of symbols per second (median of
 * REPS runs). Prints a markdown table (docs/results.md, "Range coder vs zstd").
 *
 * usage: bench_range [N=1000000] [REPS=5]
 *
 * Sources: discrete Laplacians (P(|v| = m) ~ theta^m, random sign) with thetas giving about
 * 0.5, 1, 2 and 4 bits/symbol, and a temporal-delta-like source: 90% zeros, the rest +-m with
 * m - 1 geometric (theta 0.5). Exit status: 0, 1 on an error, 2 on bad usage. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <zstd.h>

#include <ripple/common.h>

#include "bench_time.h"
#include "common/rangedec.h"
#include "encode/rangeenc.h"

/* splitmix64 */
static uint64_t next(uint64_t *s)
{
    uint64_t z = (*s += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

static double unit(uint64_t *s)
{
    return (double)(next(s) >> 11) * (1.0 / 9007199254740992.0);
}

static int32_t geometric(uint64_t *s, double theta)
{
    double u = unit(s);
    if (u <= 0.0)
        return 0;
    double g = floor(log(1.0 - u) / log(theta));
    return g > 1e6 ? 1000000 : (int32_t)g;
}

static int32_t signed_of(uint64_t *s, int32_t m)
{
    return (m && (next(s) & 1)) ? -m : m;
}

typedef struct source {
    const char *name;
    double theta;   /* Laplacian parameter */
    double p_zero;  /* > 0: temporal-delta source, P(0) */
} source;

static double entropy(const int32_t *v, size_t n)
{
    int32_t lo = v[0], hi = v[0];
    for (size_t i = 1; i < n; i++) {
        lo = v[i] < lo ? v[i] : lo;
        hi = v[i] > hi ? v[i] : hi;
    }
    size_t span = (size_t)((int64_t)hi - lo) + 1;
    size_t *h = calloc(span, sizeof *h);
    if (!h)
        return -1.0;
    for (size_t i = 0; i < n; i++)
        h[(size_t)((int64_t)v[i] - lo)]++;
    double e = 0.0;
    for (size_t i = 0; i < span; i++)
        if (h[i])
            e -= (double)h[i] * log2((double)h[i] / (double)n);
    free(h);
    return e / (double)n;
}

int main(int argc, char **argv)
{
    if (argc > 3) {
        fprintf(stderr, "usage: %s [N=1000000] [REPS=5]\n", argv[0]);
        return 2;
    }
    long n = argc > 1 ? strtol(argv[1], NULL, 10) : 1000000;
    long reps = argc > 2 ? strtol(argv[2], NULL, 10) : 5;
    if (n < 1 || n > 100000000 || reps < 1 || reps > 100) {
        fprintf(stderr, "%s: N in 1..1e8, REPS in 1..100\n", argv[0]);
        return 2;
    }
    static const source src[] = {
        {"Laplacian ~0.5 bit", 0.0768, 0.0},
        {"Laplacian ~1 bit", 0.178, 0.0},
        {"Laplacian ~2 bits", 0.396, 0.0},
        {"Laplacian ~4 bits", 0.751, 0.0},
        {"temporal delta (90% zero)", 0.5, 0.9},
    };
    int32_t *v = malloc(sizeof(int32_t) * (size_t)n);
    int32_t *back = malloc(sizeof(int32_t) * (size_t)n);
    uint8_t *ser = malloc(2 * (size_t)n);
    size_t zcap = ZSTD_compressBound(2 * (size_t)n);
    uint8_t *z = malloc(zcap);
    double *t_enc = malloc(sizeof(double) * (size_t)reps);
    double *t_dec = malloc(sizeof(double) * (size_t)reps);
    if (!v || !back || !ser || !z || !t_enc || !t_dec) {
        fprintf(stderr, "%s: out of memory\n", argv[0]);
        return 1;
    }
    printf("| source | entropy (bit/sym) | range coder (bit/sym) | vs entropy | zstd -19 (bit/sym) "
           "| zstd input | encode (Msym/s) | decode (Msym/s) |\n");
    printf("|---|---:|---:|---:|---:|---|---:|---:|\n");
    int status = 0;
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    for (size_t k = 0; k < sizeof src / sizeof src[0]; k++) {
        uint64_t seed = 1000 + k;
        for (long i = 0; i < n; i++) {
            if (src[k].p_zero > 0.0)
                v[i] = unit(&seed) < src[k].p_zero
                           ? 0
                           : signed_of(&seed, 1 + geometric(&seed, src[k].theta));
            else
                v[i] = signed_of(&seed, geometric(&seed, src[k].theta));
        }
        double h = entropy(v, (size_t)n);

        const uint8_t *buf = NULL;
        size_t size = 0;
        for (long r = 0; r < reps; r++) {
            rpl_rc_sint_ctx set;
            rpl_rc_sint_ctx_init(&set);
            double t0 = now_s();
            rpl_rc_enc_reset(&e);
            for (long i = 0; i < n; i++)
                rpl_rc_enc_sint(&e, &set, v[i]);
            if (rpl_rc_enc_finish(&e, &buf, &size) != RPL_OK) {
                fprintf(stderr, "%s: encoder error\n", argv[0]);
                return 1;
            }
            t_enc[r] = now_s() - t0;

            rpl_rc_sint_ctx_init(&set);
            t0 = now_s();
            rpl_rc_dec d;
            rpl_rc_dec_init(&d, buf, size);
            for (long i = 0; i < n; i++)
                back[i] = rpl_rc_dec_sint(&d, &set);
            int end = rpl_rc_dec_end(&d);
            t_dec[r] = now_s() - t0;
            if (end != RPL_OK || memcmp(v, back, sizeof(int32_t) * (size_t)n) != 0) {
                fprintf(stderr, "%s: %s: round trip failed\n", argv[0], src[k].name);
                status = 1;
            }
        }
        qsort(t_enc, (size_t)reps, sizeof(double), cmp_double);
        qsort(t_dec, (size_t)reps, sizeof(double), cmp_double);

        int wide = 0;
        for (long i = 0; i < n; i++)
            wide |= v[i] < -128 || v[i] > 127;
        size_t sn = 0;
        for (long i = 0; i < n; i++) {
            if (wide) {
                int32_t c = v[i] < -32768 ? -32768 : v[i] > 32767 ? 32767 : v[i];
                uint16_t u = (uint16_t)(int16_t)c;
                ser[sn++] = (uint8_t)(u & 0xFF);
                ser[sn++] = (uint8_t)(u >> 8);
            } else {
                ser[sn++] = (uint8_t)(int8_t)v[i];
            }
        }
        size_t zs = ZSTD_compress(z, zcap, ser, sn, 19);
        if (ZSTD_isError(zs)) {
            fprintf(stderr, "%s: zstd: %s\n", argv[0], ZSTD_getErrorName(zs));
            return 1;
        }
        double bps = 8.0 * (double)size / (double)n;
        printf("| %s | %.3f | %.3f | %+.1f%% | %.3f | %s | %.0f | %.0f |\n", src[k].name, h, bps,
               100.0 * (bps / h - 1.0), 8.0 * (double)zs / (double)n, wide ? "int16" : "int8",
               (double)n / t_enc[reps / 2] * 1e-6, (double)n / t_dec[reps / 2] * 1e-6);
    }
    rpl_rc_enc_free(&e);
    free(v);
    free(back);
    free(ser);
    free(z);
    free(t_enc);
    free(t_dec);
    return status;
}
