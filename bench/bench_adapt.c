/* Hierarchy adaptation speed and effect (src/encode/adapt.h):
 *     bench_adapt ANIM [FRAMES=all] [TELEPORT=1] [REPEATS=3]
 * builds the hierarchy on frame 0 (decimate defaults), then runs rpl_adapter_improve on
 * every frame in order, REPEATS times from scratch. Reports the median per-frame improve
 * time (median over frames of the per-frame median over repeats), microseconds per vertex
 * and frame, swaps / representative changes / teleports per frame, and the total error of
 * the static and the adapted hierarchy on the last frame. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "bench_time.h"
#include "encode/adapt.h"
#include "encode/decimate.h"

int main(int argc, char **argv)
{
    if (argc < 2 || argc > 5) {
        fprintf(stderr, "usage: %s ANIM [FRAMES=all] [TELEPORT=1] [REPEATS=3]\n", argv[0]);
        return 2;
    }
    rpl_anim a;
    rpl_diag d;
    rpl_diag_clear(&d);
    if (rpl_anim_load(&a, argv[1], NULL, &d)) {
        fprintf(stderr, "%s: %s\n", argv[0], d.message);
        return 1;
    }
    uint32_t nf = a.nframes, n = a.mesh.nverts;
    if (argc > 2 && atoi(argv[2]) > 0 && (uint32_t)atoi(argv[2]) < nf)
        nf = (uint32_t)atoi(argv[2]);
    int tp = argc > 3 ? atoi(argv[3]) : 1, reps = argc > 4 ? atoi(argv[4]) : 3;
    if (reps < 1)
        reps = 1;
    rpl_decimate_params dp;
    rpl_decimate_default_params(&dp);
    rpl_adapt_params ap;
    rpl_adapt_default_params(&ap);
    ap.teleport = tp;
    rpl_hierarchy h;
    if (rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, n, a.frames, &dp, NULL, &d)) {
        fprintf(stderr, "%s: %s\n", argv[0], d.message);
        return 1;
    }
    double *t = malloc(sizeof(double) * (size_t)nf * (size_t)reps), *tf = malloc(sizeof(double) * nf);
    rpl_adapt_stats st;
    double es = 0, ea = 0;
    for (int r = 0; r < reps; r++) {
        rpl_adapter *ad;
        if (rpl_adapter_create(&ad, &h, a.mesh.tris, a.mesh.ntris, n, a.frames, &dp, &ap, &d)) {
            fprintf(stderr, "%s: %s\n", argv[0], d.message);
            return 1;
        }
        memset(&st, 0, sizeof st);
        for (uint32_t f = 0; f < nf; f++) {
            const float *x = a.frames + 3 * (size_t)n * f;
            double t0 = now_s();
            if (rpl_adapter_improve(ad, x, &st)) {
                fprintf(stderr, "%s: improve failed at frame %u\n", argv[0], f);
                return 1;
            }
            t[(size_t)f * reps + r] = now_s() - t0;
        }
        rpl_hierarchy g;
        if (rpl_adapter_get(ad, &g, &d)) {
            fprintf(stderr, "%s: %s\n", argv[0], d.message);
            return 1;
        }
        const float *last = a.frames + 3 * (size_t)n * (nf - 1);
        rpl_adapter_error(ad, &h, last, &es);
        rpl_adapter_error(ad, &g, last, &ea);
        rpl_hierarchy_free(&g);
        rpl_adapter_free(ad);
    }
    for (uint32_t f = 0; f < nf; f++)
        tf[f] = median(t + (size_t)f * reps, reps);
    double med = median(tf, (int)nf);
    printf("%s: %u vertices, %u levels, %u frames, teleport %d\n", argv[1], n, h.nlevels, nf, tp);
    printf("improve per frame: median %.3f ms (%.3f us per vertex-frame)\n", med * 1e3,
           med * 1e6 / n);
    printf("per frame: swaps %.1f, rep changes %.1f, teleports %.2f, rejected %.1f, reverted %llu\n",
           (double)st.swaps / nf, (double)st.rep_changes / nf, (double)st.teleports / nf,
           (double)st.rejected / nf, (unsigned long long)st.reverted);
    printf("improve error drop (sum over frames): %.6g -> %.6g (%.2f%%)\n", st.error_before,
           st.error_after, st.error_before > 0 ? 100.0 * (1.0 - st.error_after / st.error_before) : 0.0);
    printf("last frame: static %.6g, adapted %.6g, ratio %.4f\n", es, ea, es > 0 ? ea / es : 0.0);
    free(t);
    free(tf);
    rpl_hierarchy_free(&h);
    rpl_anim_free(&a);
    return 0;
}
