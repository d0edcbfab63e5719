/* Hierarchy adaptation speed and effect (src/encode/adapt.h):
 *     bench_adapt [--min-aspect Q] [--normal-cos C] [--max-valence V] [--min-gain G]
 *                 [--neighbour-pinch 0|1] [--split-pinched 0|1]
 *                 ANIM [FRAMES=all] [TELEPORT=1] [REPEATS=3]
 * builds the hierarchy on frame 0 (decimate defaults), then runs rpl_adapter_improve on
 * every frame in order, REPEATS times from scratch. Reports the median per-frame improve
 * time (median over frames of the per-frame median over repeats), microseconds per vertex
 * and frame, swaps / representative changes / teleports per frame, and the total error of
 * the static and the adapted hierarchy (mean over frames, and on the last frame), the
 * worst and the share of poor
 * (quality < 0.2) coarse triangles on the last frame, and a hash of the final hierarchy's
 * compact form (to compare builds: it must not depend on compiler or optimisation). The
 * options change the adapter's triangle rules only (the build keeps the defaults). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/io.h>

#include "bench_time.h"
#include "encode/adapt.h"
#include "common/topology.h"
#include "encode/decimate.h"

/* FNV-1a over the compact form. */
static uint64_t hier_hash(const rpl_hierarchy *h)
{
    uint8_t *buf;
    size_t n;
    if (rpl_hierarchy_serialize(h, &buf, &n))
        return 0;
    uint64_t x = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++)
        x = (x ^ buf[i]) * 1099511628211ull;
    free(buf);
    return x;
}

/* Worst quality, share below 0.2 and share facing against the input surface (the normal
 * against the sum of its corners' area-weighted vertex normals) of the triangles of levels
 * >= 1 at positions xyz. */
static void coarse_quality(const rpl_hierarchy *h, const float *xyz, double *worst, double *poor,
                           double *flipped)
{
    uint32_t n = h->levels[0].nverts;
    size_t n3 = 3 * (size_t)(n ? n : 1);
    double *P = malloc(sizeof(double) * n3), *VN = malloc(sizeof(double) * n3);
    rpl_decimate_center(xyz, n, P);
    rpl_decimate_normals(h->levels[0].tris, h->levels[0].ntris, n, P, VN);
    double w = 2.0;
    uint64_t np = 0, nt = 0, nf = 0;
    for (uint32_t k = 1; k < h->nlevels; k++) {
        const rpl_level *L = &h->levels[k];
        for (uint32_t t = 0; t < L->ntris; t++) {
            const double *p[3], *vn[3];
            for (int c = 0; c < 3; c++) {
                uint32_t v = L->vid[L->tris[3 * (size_t)t + c]];
                p[c] = P + 3 * (size_t)v;
                vn[c] = VN + 3 * (size_t)v;
            }
            double q = rpl_decimate_quality(p[0], p[1], p[2]);
            if (q < w)
                w = q;
            np += q < 0.2;
            double e1[3], e2[3], nn[3], d = 0.0;
            for (int i = 0; i < 3; i++) {
                e1[i] = p[1][i] - p[0][i];
                e2[i] = p[2][i] - p[0][i];
            }
            nn[0] = e1[1] * e2[2] - e1[2] * e2[1];
            nn[1] = e1[2] * e2[0] - e1[0] * e2[2];
            nn[2] = e1[0] * e2[1] - e1[1] * e2[0];
            for (int i = 0; i < 3; i++)
                d += nn[i] * (vn[0][i] + vn[1][i] + vn[2][i]);
            nf += !(d > 0.0);
            nt++;
        }
    }
    free(P);
    free(VN);
    *worst = w;
    *poor = nt ? (double)np / (double)nt : 0.0;
    *flipped = nt ? (double)nf / (double)nt : 0.0;
}

/* Clusters (over all steps) with a pinch vertex: a level-k vertex around which the cluster's
 * members form two or more runs (ALGORITHMS.md §4), i.e. the paper's split candidates. */
static uint64_t pinched_clusters(const rpl_hierarchy *h)
{
    uint64_t n = 0;
    for (uint32_t k = 0; k + 1 < h->nlevels; k++) {
        const rpl_level *L = &h->levels[k];
        rpl_topology t;
        if (rpl_topology_build(&t, NULL, L->tris, L->ntris, L->nverts, NULL))
            return 0;
        uint8_t *pin = calloc(h->levels[k + 1].nverts ? h->levels[k + 1].nverts : 1, 1);
        for (uint32_t w = 0; w < L->nverts; w++) {
            uint32_t d;
            const uint32_t *r = rpl_topology_ring(&t, w, &d);
            if (d < 2 || (t.vflags[w] & RPL_VF_NONMANIFOLD))
                continue;
            int cyc = !(t.vflags[w] & RPL_VF_BOUNDARY);
            /* a label starting two runs: count run starts per label with a small scan */
            for (uint32_t i = 0; i < d; i++) {
                uint32_t l = L->parent[r[i]];
                int start = i == 0 ? (cyc ? L->parent[r[d - 1]] != l : 1)
                                   : L->parent[r[i - 1]] != l;
                if (!start)
                    continue;
                for (uint32_t j = i + 1; j < d; j++)
                    if (L->parent[r[j]] == l && L->parent[r[j - 1]] != l)
                        pin[l] = 1;
            }
        }
        for (uint32_t c = 0; c < h->levels[k + 1].nverts; c++)
            n += pin[c];
        free(pin);
        rpl_topology_free(&t);
    }
    return n;
}

int main(int argc, char **argv)
{
    rpl_decimate_params dp, adp;
    rpl_decimate_default_params(&dp);
    adp = dp;
    rpl_adapt_params ap;
    rpl_adapt_default_params(&ap);
    int ai = 1;
    for (; ai + 1 < argc && !strncmp(argv[ai], "--", 2); ai += 2) {
        const char *o = argv[ai], *v = argv[ai + 1];
        if (!strcmp(o, "--min-aspect"))
            adp.min_aspect = atof(v);
        else if (!strcmp(o, "--normal-cos"))
            adp.min_normal_cos = atof(v);
        else if (!strcmp(o, "--max-valence"))
            adp.max_valence = (uint32_t)atoi(v);
        else if (!strcmp(o, "--min-gain"))
            ap.min_gain = atof(v);
        else if (!strcmp(o, "--neighbour-pinch"))
            ap.neighbour_pinch = atoi(v);
        else if (!strcmp(o, "--split-pinched"))
            ap.split_pinched = atoi(v);
        else {
            fprintf(stderr, "%s: unknown option %s\n", argv[0], o);
            return 2;
        }
    }
    argv += ai - 1;
    argc -= ai - 1;
    if (argc < 2 || argc > 5) {
        fprintf(stderr, "usage: %s [options] ANIM [FRAMES=all] [TELEPORT=1] [REPEATS=3]\n",
                argv[0]);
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
    ap.teleport = tp;
    rpl_hierarchy h;
    if (rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, n, a.frames, &dp, NULL, &d)) {
        fprintf(stderr, "%s: %s\n", argv[0], d.message);
        return 1;
    }
    double *t = malloc(sizeof(double) * (size_t)nf * (size_t)reps);
    double *tf = malloc(sizeof(double) * nf);
    rpl_adapt_stats st;
    double es = 0, ea = 0, qws = 0, qps = 0, qwa = 0, qpa = 0, fs = 0, fa = 0;
    uint64_t hash = 0, pin_static = pinched_clusters(&h), pin_adapted = 0;
    double sum_static = 0.0;
    for (int r = 0; r < reps; r++) {
        rpl_adapter *ad;
        if (rpl_adapter_create(&ad, &h, a.mesh.tris, a.mesh.ntris, n, a.frames, &adp, &ap, &d)) {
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
            if (r == 0) {
                double e;
                rpl_adapter_error(ad, &h, x, &e);
                sum_static += e;
            }
        }
        rpl_hierarchy g;
        if (rpl_adapter_get(ad, &g, &d)) {
            fprintf(stderr, "%s: %s\n", argv[0], d.message);
            return 1;
        }
        const float *last = a.frames + 3 * (size_t)n * (nf - 1);
        rpl_adapter_error(ad, &h, last, &es);
        rpl_adapter_error(ad, &g, last, &ea);
        coarse_quality(&h, last, &qws, &qps, &fs);
        coarse_quality(&g, last, &qwa, &qpa, &fa);
        hash = hier_hash(&g);
        pin_adapted = pinched_clusters(&g);
        rpl_hierarchy_free(&g);
        rpl_adapter_free(ad);
    }
    for (uint32_t f = 0; f < nf; f++)
        tf[f] = median(t + (size_t)f * reps, reps);
    double med = median(tf, (int)nf);
    printf("%s: %u vertices, %u levels, %u frames, teleport %d\n", argv[1], n, h.nlevels, nf, tp);
    printf("improve per frame: median %.3f ms (%.3f us per vertex-frame)\n", med * 1e3,
           med * 1e6 / n);
    printf("per frame: swaps %.1f, rep changes %.1f, teleports %.2f, rejected %.1f, "
           "reverted %llu\n",
           (double)st.swaps / nf, (double)st.rep_changes / nf, (double)st.teleports / nf,
           (double)st.rejected / nf, (unsigned long long)st.reverted);
    printf("refusals per frame: boundary %.1f, coarser level %.1f, pinch %.1f, link %.1f, "
           "valence %.1f, geometry %.1f\n", (double)st.rejected_boundary / nf,
           (double)st.rejected_coarser / nf, (double)st.rejected_pinch / nf,
           (double)st.rejected_link / nf, (double)st.rejected_valence / nf,
           (double)st.rejected_geometry / nf);
    printf("improve error drop (sum over frames): %.6g -> %.6g (%.2f%%)\n", st.error_before,
           st.error_after,
           st.error_before > 0 ? 100.0 * (1.0 - st.error_after / st.error_before) : 0.0);
    printf("mean over frames: static %.6g, adapted %.6g, ratio %.4f\n", sum_static / nf,
           st.error_after / nf, sum_static > 0 ? st.error_after / sum_static : 0.0);
    printf("last frame: static %.6g, adapted %.6g, ratio %.4f\n", es, ea, es > 0 ? ea / es : 0.0);
    printf("last frame coarse triangles: worst quality static %.4f adapted %.4f; below 0.2: "
           "static %.3f%% adapted %.3f%%; facing backwards: static %.3f%% adapted %.3f%%\n",
           qws, qwa, 100.0 * qps, 100.0 * qpa, 100.0 * fs, 100.0 * fa);
    printf("clusters with a pinch vertex: static %llu, adapted %llu\n",
           (unsigned long long)pin_static, (unsigned long long)pin_adapted);
    printf("final hierarchy hash %016llx\n", (unsigned long long)hash);
    free(t);
    free(tf);
    rpl_hierarchy_free(&h);
    rpl_anim_free(&a);
    return 0;
}
