/* The static hierarchy's depth against the rate: decimation settings compared at equal error,
 * and what the coarsest level's positions cost.
 *
 * usage: bench_hier ANIM [--steps S1,S2,...] [--coarse] [CONFIG...]
 *
 * CONFIG is a comma-separated list of decimation settings over the defaults
 * (rpl_decimate_default_params): ratio=F, facing=0|1, per_component=0|1, aspect=A,
 * normal_cos=C, corner=DEG, min_vertices=N, valence=N; "default" is the defaults and "old"
 * the rules before issue 12 (facing=1,per_component=0,corner=60). Default configs: old default.
 *
 * For each config: the levels (vertex counts), the coarsest level's size, its vertices per
 * connected component (largest, median), then one encode (rpl_encode_planned: the encoder's
 * defaults, one block on that hierarchy) per step (relative steps; default 3.1e-5 .. 4e-3,
 * factor 2), each measured with ripple's metrics on the closed-loop reconstruction
 * (bit-identical to the decoder's), with its bpvf, the bytes per frame of band 0 (the
 * coarsest positions, stats.coarse_bytes) and MESH + HIER. A summary line per config gives the
 * rate at mean normal error 1 and 3 degrees and KG 0.25 and 0.5 (log-log between the two
 * bracketing steps; nan outside) and its ratio to the first config's.
 *
 * --coarse: for every step, an entropy estimate of band 0 under other predictions. The
 * quantised coarsest positions are recovered from the reconstruction (they are q times the
 * coarse step exactly), and the static order-0 entropy over the sequence of each axis' residual
 * is computed for (t) the temporal prediction the coder has (per frame the better of delta and
 * linear extrapolation for the whole band), (s) the same with each vertex's residual predicted
 * by the rounded mean residual of its coarsest-mesh neighbours coded before it (lower index),
 * and (c) as (s), a piece's first vertex predicted by the nearest earlier vertex at the
 * previous frame's positions. Printed as bits per coarse vertex and frame and as the bytes per
 * frame they would give, scaled from the coded band-0 bytes by their ratio to (t). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/encoder.h>
#include <ripple/io.h>
#include <ripple/metrics.h>

#include "bench_rd.h"
#include "bench_time.h"
#include "common/hierarchy.h"
#include "common/topology.h"
#include "encode/blockplan.h"
#include "encode/decimate.h"
#include "encode/encoder_internal.h"

#define MAX_STEPS 16

typedef struct point {
    double bpvf, kg, nrm, coarse_bpf, side_bpf;
} point;

/* Applies one CONFIG to p; 0 on success. */
static int parse_config(const char *cfg, rpl_decimate_params *p)
{
    rpl_decimate_default_params(p);
    char buf[256];
    snprintf(buf, sizeof buf, "%s", cfg);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        char *eq = strchr(tok, '=');
        if (!eq) {
            if (!strcmp(tok, "default"))
                continue;
            if (!strcmp(tok, "old")) {
                p->facing = 1;
                p->per_component = 0;
                p->corner_angle_deg = 60;
                continue;
            }
            return -1;
        }
        *eq = 0;
        const double v = atof(eq + 1);
        if (!strcmp(tok, "ratio"))
            p->remove_fraction = v;
        else if (!strcmp(tok, "facing"))
            p->facing = (uint32_t)v;
        else if (!strcmp(tok, "per_component"))
            p->per_component = (uint32_t)v;
        else if (!strcmp(tok, "aspect"))
            p->min_aspect = v;
        else if (!strcmp(tok, "normal_cos"))
            p->min_normal_cos = v;
        else if (!strcmp(tok, "corner"))
            p->corner_angle_deg = v;
        else if (!strcmp(tok, "min_vertices"))
            p->min_vertices = (uint32_t)v;
        else if (!strcmp(tok, "valence"))
            p->max_valence = (uint32_t)v;
        else
            return -1;
    }
    return 0;
}

static int cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

/* The coarsest level's vertices per connected component: largest and median. */
static void piece_sizes(const rpl_hierarchy *h, uint32_t *largest, uint32_t *med, uint32_t *np)
{
    const rpl_level *L = &h->levels[h->nlevels - 1];
    rpl_topology t;
    *largest = *med = *np = 0;
    if (rpl_topology_build(&t, NULL, L->tris, L->ntris, L->nverts, NULL) < 0)
        return;
    uint32_t *cnt = calloc(t.ncomponents + 1, sizeof *cnt);
    uint32_t *vc = malloc(sizeof *vc * (L->nverts + 1));
    if (cnt && vc) {
        for (uint32_t v = 0; v < L->nverts; v++)
            vc[v] = UINT32_MAX;
        for (uint32_t s = 0; s < t.ntris; s++)
            if (t.tri_component[s] != UINT32_MAX)
                for (int j = 0; j < 3; j++)
                    vc[t.tris[3 * (size_t)s + j]] = t.tri_component[s];
        for (uint32_t v = 0; v < L->nverts; v++)
            if (vc[v] != UINT32_MAX)
                cnt[vc[v]]++;
        qsort(cnt, t.ncomponents, sizeof *cnt, cmp_u32);
        *np = t.ncomponents;
        if (t.ncomponents) {
            *largest = cnt[t.ncomponents - 1];
            *med = cnt[t.ncomponents / 2];
        }
    }
    free(cnt);
    free(vc);
    rpl_topology_free(&t);
}

static int cmp_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Static order-0 entropy (bits per symbol) of n integers. */
static double entropy(const int64_t *v, size_t n)
{
    if (!n)
        return 0;
    int64_t *s = malloc(sizeof *s * n);
    if (!s)
        return NAN;
    memcpy(s, v, sizeof *s * n);
    qsort(s, n, sizeof *s, cmp_i64);
    double h = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && s[j] == s[i])
            j++;
        const double pr = (double)(j - i) / (double)n;
        h -= (double)(j - i) * log2(pr);
        i = j;
    }
    free(s);
    return h / (double)n;
}

/* Band 0's entropy estimates (see the header) from the reconstruction rec of a stream coded
 * at relative step rel on hierarchy h: bits per coarse vertex-frame in est[0..2]. */
static void coarse_estimates(const rpl_anim *a, const rpl_hierarchy *h, const float *rec,
                             double rel, double dgn, double est[3])
{
    const rpl_level *L = &h->levels[h->nlevels - 1];
    const uint32_t nc = L->nverts, nf = a->nframes, nv = a->mesh.nverts, n = h->nlevels - 1;
    rpl_encoder_params ep;
    rpl_encoder_default_params(&ep);
    /* encoder.c: level k's step rel * dgn * level_ratio^k, the coarsest half of level n-1's */
    const double cstep = 0.5 * (n ? rel * dgn * pow(ep.level_ratio, (double)(n - 1)) : rel * dgn);
    const size_t cnt = (size_t)nc * 3 * (nf > 2 ? nf - 2 : 0);
    int64_t *q = malloc(sizeof *q * (size_t)nc * 3 * nf);
    int64_t *res[3];
    for (int i = 0; i < 3; i++)
        res[i] = malloc(sizeof **res * (cnt ? cnt : 1));
    int64_t *tr = malloc(sizeof *tr * (size_t)nc * 3);
    /* coarse neighbours with a lower index (coded before) */
    uint32_t *nstart = calloc((size_t)nc + 1, sizeof *nstart), *nb = NULL;
    est[0] = est[1] = est[2] = NAN;
    if (!q || !res[0] || !res[1] || !res[2] || !tr || !nstart || nf < 3)
        goto out;
    for (uint32_t f = 0; f < nf; f++)
        for (uint32_t v = 0; v < nc; v++)
            for (int c = 0; c < 3; c++)
                q[((size_t)f * nc + v) * 3 + c] =
                    llround(rec[((size_t)f * nv + L->vid[v]) * 3 + c] / cstep);
    for (uint32_t t = 0; t < L->ntris; t++)
        for (int j = 0; j < 3; j++) {
            uint32_t x = L->tris[3 * t + j], y = L->tris[3 * t + (j + 1) % 3];
            nstart[(x > y ? x : y) + 1]++;
        }
    for (uint32_t v = 0; v < nc; v++)
        nstart[v + 1] += nstart[v];
    nb = malloc(sizeof *nb * (nstart[nc] ? nstart[nc] : 1));
    uint32_t *fill = calloc(nc ? nc : 1, sizeof *fill);
    if (!nb || !fill) {
        free(fill);
        goto out;
    }
    for (uint32_t t = 0; t < L->ntris; t++)
        for (int j = 0; j < 3; j++) {
            uint32_t x = L->tris[3 * t + j], y = L->tris[3 * t + (j + 1) % 3];
            uint32_t hi = x > y ? x : y, lo = x > y ? y : x;
            nb[nstart[hi] + fill[hi]++] = lo; /* each edge twice over its two triangles */
        }
    free(fill);
    size_t k = 0;
    for (uint32_t f = 2; f < nf; f++) {
        const int64_t *q0 = q + (size_t)f * nc * 3, *q1 = q0 - nc * 3, *q2 = q1 - nc * 3;
        /* the band's mode: the better of delta and linear by the sum of |residual| */
        int64_t sd = 0, sl = 0;
        for (size_t i = 0; i < (size_t)nc * 3; i++) {
            sd += llabs(q0[i] - q1[i]);
            sl += llabs(q0[i] - (2 * q1[i] - q2[i]));
        }
        for (size_t i = 0; i < (size_t)nc * 3; i++)
            tr[i] = sd <= sl ? q0[i] - q1[i] : q0[i] - (2 * q1[i] - q2[i]);
        for (uint32_t v = 0; v < nc; v++) {
            const uint32_t m = nstart[v + 1] - nstart[v];
            uint32_t root = UINT32_MAX; /* (c): nearest earlier vertex at frame f-1 */
            if (!m && v) {
                double best = INFINITY;
                const float *pv = rec + ((size_t)(f - 1) * nv + L->vid[v]) * 3;
                for (uint32_t u = 0; u < v; u++) {
                    const float *pu = rec + ((size_t)(f - 1) * nv + L->vid[u]) * 3;
                    double d = 0;
                    for (int c = 0; c < 3; c++)
                        d += ((double)pu[c] - pv[c]) * ((double)pu[c] - pv[c]);
                    if (d < best) {
                        best = d;
                        root = u;
                    }
                }
            }
            for (int c = 0; c < 3; c++) {
                double s = 0;
                for (uint32_t i = nstart[v]; i < nstart[v + 1]; i++)
                    s += (double)tr[(size_t)nb[i] * 3 + c];
                const int64_t ps = m ? llround(s / m) : 0;
                res[0][k] = tr[(size_t)v * 3 + c];
                res[1][k] = tr[(size_t)v * 3 + c] - ps;
                res[2][k] = tr[(size_t)v * 3 + c] -
                            (m ? ps : root != UINT32_MAX ? tr[(size_t)root * 3 + c] : 0);
                k++;
            }
        }
    }
    for (int i = 0; i < 3; i++)
        est[i] = 3 * entropy(res[i], k); /* bits per vertex-frame: three axes */
out:
    free(q);
    for (int i = 0; i < 3; i++)
        free(res[i]);
    free(tr);
    free(nstart);
    free(nb);
}

/* bpvf at error e (which = 0 KG, 1 normal). */
static double rate_at(const point *pt, int np, int which, double e)
{
    double rate[MAX_STEPS], err[MAX_STEPS];
    for (int i = 0; i < np; i++) {
        rate[i] = pt[i].bpvf;
        err[i] = which ? pt[i].nrm : pt[i].kg;
    }
    return bench_rate_at(rate, err, np, e);
}

/* One encode of a on h at relative step rel; the point and, with coarse, the estimates. */
static int run(const rpl_anim *a, const rpl_hierarchy *h, double rel, int coarse, point *pt)
{
    const uint32_t nv = a->mesh.nverts, nf = a->nframes;
    rpl_encoder_params p;
    rpl_encoder_default_params(&p);
    p.rel_step = rel;
    p.hierarchy = RPL_HIERARCHY_STATIC; /* the hierarchy given, one block */
    float *rec = malloc(sizeof(float) * 3 * (size_t)nv * nf);
    if (!rec)
        return RPL_ERR_NOMEM;
    p.reconstruction = rec;
    rpl_block_plan plan;
    int r = rpl_block_plan_static(&plan, nf, nf);
    uint8_t *out = NULL;
    size_t size = 0;
    rpl_encode_stats st;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (r >= 0)
        r = rpl_encode_planned(a, &p, h, &plan, &out, &size, &st, &dg);
    rpl_block_plan_free(&plan);
    free(out);
    if (r < 0) {
        fprintf(stderr, "bench_hier: encode: %s\n", dg.message);
        free(rec);
        return r;
    }
    rpl_metrics_result res;
    r = bench_measure(a, rec, &res);
    if (r < 0) {
        free(rec);
        return r;
    }
    pt->bpvf = rpl_bpvf(size, nv, nf);
    pt->kg = res.kg;
    pt->nrm = res.normal_mean_deg;
    pt->coarse_bpf = st.coarse_bytes / nf;
    pt->side_bpf = (double)(st.mesh_bytes + st.hierarchy_bytes);
    printf("  step %.3e  bpvf %7.4f  KG %.4f  normal %6.3f deg  band 0 %8.1f B/frame (%4.1f %%)  "
           "MESH+HIER %llu B\n",
           rel, pt->bpvf, pt->kg, pt->nrm, pt->coarse_bpf,
           100.0 * st.coarse_bytes / (double)size, (unsigned long long)(st.mesh_bytes + st.hierarchy_bytes));
    if (coarse) {
        double est[3];
        coarse_estimates(a, h, rec, rel, st.diagonal, est);
        printf("    band 0 order-0 bits per coarse vertex-frame: temporal %.3f, + neighbours %.3f "
               "(%.1f B/frame), + nearest piece %.3f (%.1f B/frame)\n",
               est[0], est[1], pt->coarse_bpf * est[1] / est[0], est[2],
               pt->coarse_bpf * est[2] / est[0]);
    }
    fflush(stdout);
    free(rec);
    return RPL_OK;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: bench_hier ANIM [--steps S1,S2,...] [--coarse] [CONFIG...]\n");
        return 2;
    }
    double steps[MAX_STEPS];
    int nsteps = 0, coarse = 0;
    for (double s = 3.125e-5; s < 4.1e-3; s *= 2)
        steps[nsteps++] = s;
    const char *configs[64];
    int nconf = 0;
    for (int i = 2; i < argc; i++) {
        if (!strcmp(argv[i], "--steps") && i + 1 < argc) {
            nsteps = 0;
            char buf[512];
            snprintf(buf, sizeof buf, "%s", argv[++i]);
            for (char *t = strtok(buf, ","); t && nsteps < MAX_STEPS; t = strtok(NULL, ","))
                steps[nsteps++] = atof(t);
        } else if (!strcmp(argv[i], "--coarse")) {
            coarse = 1;
        } else if (nconf < 64) {
            configs[nconf++] = argv[i];
        }
    }
    if (!nconf) {
        configs[nconf++] = "old";
        configs[nconf++] = "default";
    }
    rpl_anim a;
    rpl_diag dg;
    rpl_diag_clear(&dg);
    if (rpl_anim_load(&a, argv[1], NULL, &dg) < 0) {
        fprintf(stderr, "bench_hier: %s\n", dg.message);
        return 1;
    }
    printf("%s: %u vertices, %u frames\n", argv[1], a.mesh.nverts, a.nframes);
    static const double targets[4][2] = {{1, 1.0}, {1, 3.0}, {0, 0.25}, {0, 0.5}};
    double ref[4] = {NAN, NAN, NAN, NAN};
    int rc = 0;
    for (int c = 0; c < nconf && !rc; c++) {
        rpl_decimate_params dp;
        if (parse_config(configs[c], &dp) < 0) {
            fprintf(stderr, "bench_hier: bad config %s\n", configs[c]);
            rc = 2;
            break;
        }
        rpl_hierarchy h;
        rpl_decimate_stats ds;
        const double t0 = now_s();
        int r = rpl_decimate(&h, a.mesh.tris, a.mesh.ntris, a.mesh.nverts, a.frames, &dp, &ds, &dg);
        const double ms = 1e3 * (now_s() - t0);
        if (r >= 0)
            r = rpl_hierarchy_validate(&h, &dg);
        if (r < 0) {
            fprintf(stderr, "bench_hier: %s: %s\n", configs[c], dg.message);
            rc = 3;
            break;
        }
        uint32_t big, med, np;
        piece_sizes(&h, &big, &med, &np);
        printf("config %s: %u levels:", configs[c], h.nlevels);
        for (uint32_t k = 0; k < h.nlevels; k++)
            printf(" %u", h.levels[k].nverts);
        printf("  (coarsest per piece: largest %u, median %u of %u pieces; locked %u; %.0f ms)\n",
               big, med, np, ds.locked_vertices, ms);
        point pt[MAX_STEPS];
        for (int i = 0; i < nsteps && !rc; i++)
            if (run(&a, &h, steps[i], coarse, &pt[i]) < 0)
                rc = 3;
        rpl_hierarchy_free(&h);
        if (rc)
            break;
        printf("summary %-40s", configs[c]);
        for (int t = 0; t < 4; t++) {
            double r2 = rate_at(pt, nsteps, (int)targets[t][0], targets[t][1]);
            if (c == 0)
                ref[t] = r2;
            printf("  %s %.2f%s: %.4f (x%.3f)", targets[t][0] ? "N" : "KG", targets[t][1],
                   targets[t][0] ? "deg" : "", r2, r2 / ref[t]);
        }
        printf("\n");
        fflush(stdout);
    }
    rpl_anim_free(&a);
    return rc;
}
