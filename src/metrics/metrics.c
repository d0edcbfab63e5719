/* The streaming metrics accumulator of include/ripple/metrics.h; docs/metrics.md gives the
 * definitions. Pass 1 gathers what needs the whole original sequence (bounding box, KG
 * denominator, mean edge length); pass 2 compares frame by frame with those fixed.
 *
 * Failed calls change nothing: every check (arguments, order, finiteness, allocation of the
 * angle array) happens before the first write to the accumulators, so a caller may skip a
 * bad frame and finish() then reports the frame-count mismatch.
 */
#include <ripple/metrics.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/topology.h"
#include "metrics/ksum.h"
#include "common/normals.h"
#include "metrics/percentile.h"
#include "metrics/sted.h"

/* Weight of the temporal part: STED = sqrt(s^2 + (c t)^2) (eval.py STED_C). */
#define STED_C 0.5
/* Edge lengths at or below this fraction of dt have no weight in the spatial part. */
#define EDGE_FLOOR_REL 1e-6
/* The normal-error percentile (np.percentile(angles, 95)). */
#define NORMAL_QUANTILE 0.95

struct rpl_metrics {
    uint32_t nverts, ntris;
    uint32_t *tris;        /* owned copy; topo borrows it */
    rpl_topology topo;
    rpl_vertex_edges ve;

    /* pass 1 */
    uint32_t ref_frames;
    float lo[3], hi[3];    /* bounding box of every reference frame */
    rpl_ksum kg_den;       /* sum over frames of sum_v |p - centroid(frame)|^2 */
    rpl_ksum edge_len;     /* sum of original edge lengths over edges and frames */
    uint64_t ref_hash;     /* FNV-1a of every reference frame, in order */

    /* fixed from pass 1 when pass 2 starts (freeze()) */
    int frozen;
    double diag, normal_thr, dt, edge_floor;

    /* pass 2 */
    uint32_t cmp_frames;
    uint64_t cmp_hash;     /* FNV-1a of the originals of pass 2: must equal ref_hash */
    rpl_ksum se;           /* sum |p - p'|^2 */
    double max_d2;         /* max |p - p'|^2 */
    rpl_ksum ang, ang2;    /* sums of the normal angles and their squares (degrees) */
    uint64_t ndegenerate;
    rpl_ksum sted_s, sted_t;
    uint64_t sted_t_inf;   /* temporal terms with an infinite relative change (dt = 0) */

    rpl_metrics_frame last; /* the errors of the last frame of pass 2 */

    float *angles;         /* the normal angles, for the exact percentile */
    uint64_t nangles, angles_cap;

    /* scratch, O(V + E) */
    double *n0, *n1;       /* 3V: vertex normals of the original and decoded frame */
    double *edge_scratch;  /* 2E: per-edge weight and relative change */
    float *prev0, *prev1;  /* 3V: previous original and decoded frame (temporal part) */
};

double rpl_bpvf(uint64_t bytes, uint32_t nverts, uint32_t nframes)
{
    if (nverts == 0 || nframes == 0)
        return 0.0;
    return 8.0 * (double)bytes / ((double)nverts * (double)nframes);
}

/* malloc that never returns NULL for a zero-sized success */
static void *alloc_n(size_t n, size_t size)
{
    if (n > SIZE_MAX / size)
        return NULL;
    return malloc(n ? n * size : 1);
}

void rpl_metrics_destroy(rpl_metrics **mp)
{
    if (!mp || !*mp)
        return;
    rpl_metrics *m = *mp;
    rpl_vertex_edges_free(&m->ve);
    rpl_topology_free(&m->topo);
    free(m->tris);
    free(m->angles);
    free(m->n0);
    free(m->n1);
    free(m->edge_scratch);
    free(m->prev0);
    free(m->prev1);
    free(m);
    *mp = NULL;
}

int rpl_metrics_create(rpl_metrics **out, const rpl_mesh *mesh, unsigned flags)
{
    if (!out)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    if (!mesh || flags != 0 || (mesh->ntris > 0 && !mesh->tris))
        return RPL_ERR_INVALID_ARG;
    const uint32_t nv = mesh->nverts, nt = mesh->ntris;
    for (size_t i = 0; i < 3 * (size_t)nt; i++)
        if (mesh->tris[i] >= nv)
            return RPL_ERR_INVALID_ARG;

    rpl_metrics *m = calloc(1, sizeof *m);
    if (!m)
        return RPL_ERR_NOMEM;
    m->nverts = nv;
    m->ntris = nt;
    for (int c = 0; c < 3; c++) {
        m->lo[c] = INFINITY;
        m->hi[c] = -INFINITY;
    }
    m->ref_hash = m->cmp_hash = UINT64_C(0xcbf29ce484222325);
    m->tris = alloc_n(3 * (size_t)nt, sizeof(uint32_t));
    if (!m->tris) {
        rpl_metrics_destroy(&m);
        return RPL_ERR_NOMEM;
    }
    if (nt)
        memcpy(m->tris, mesh->tris, sizeof(uint32_t) * 3 * (size_t)nt);
    int st = rpl_topology_build(&m->topo, NULL, m->tris, nt, nv, NULL);
    if (st == RPL_OK)
        st = rpl_vertex_edges_build(&m->ve, &m->topo);
    if (st != RPL_OK) {
        rpl_metrics_destroy(&m);
        return st == RPL_ERR_NOMEM ? RPL_ERR_NOMEM : RPL_ERR_INVALID_ARG;
    }
    m->n0 = alloc_n(3 * (size_t)nv, sizeof(double));
    m->n1 = alloc_n(3 * (size_t)nv, sizeof(double));
    m->prev0 = alloc_n(3 * (size_t)nv, sizeof(float));
    m->prev1 = alloc_n(3 * (size_t)nv, sizeof(float));
    m->edge_scratch = alloc_n(2 * (size_t)m->topo.nedges, sizeof(double));
    if (!m->n0 || !m->n1 || !m->prev0 || !m->prev1 || !m->edge_scratch) {
        rpl_metrics_destroy(&m);
        return RPL_ERR_NOMEM;
    }
    *out = m;
    return RPL_OK;
}

/* FNV-1a over the bit patterns of a frame; 0 when every value is finite, else -1 (and h
 * is then meaningless). One pass does both, since both must look at every value. */
static int hash_finite(const float *p, size_t n, uint64_t *h)
{
    uint64_t x = *h;
    uint32_t bad = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        memcpy(&u, &p[i], sizeof u);
        bad |= (uint32_t)((u & 0x7f800000u) == 0x7f800000u); /* exponent all ones */
        x = (x ^ u) * UINT64_C(0x100000001b3);
    }
    *h = x;
    return bad ? -1 : 0;
}

static int all_finite(const float *p, size_t n)
{
    uint32_t bad = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t u;
        memcpy(&u, &p[i], sizeof u);
        bad |= (uint32_t)((u & 0x7f800000u) == 0x7f800000u);
    }
    return !bad;
}

int rpl_metrics_add_reference(rpl_metrics *m, const float *original)
{
    if (!m || !original || m->frozen)
        return RPL_ERR_INVALID_ARG;
    if (m->ref_frames == UINT32_MAX)
        return RPL_ERR_LIMIT;
    const uint32_t nv = m->nverts;
    uint64_t h = m->ref_hash;
    if (hash_finite(original, 3 * (size_t)nv, &h) != 0)
        return RPL_ERR_NONFINITE;
    m->ref_hash = h;

    double cen[3] = {0.0, 0.0, 0.0};
    for (uint32_t v = 0; v < nv; v++)
        for (int c = 0; c < 3; c++) {
            const float x = original[3 * (size_t)v + c];
            if (x < m->lo[c])
                m->lo[c] = x;
            if (x > m->hi[c])
                m->hi[c] = x;
            cen[c] += x;
        }
    /* the KG denominator about the frame's own centroid, in two passes (no cancellation);
     * the centroid's rounding changes the sum only to second order (it minimises it) */
    if (nv) {
        for (int c = 0; c < 3; c++)
            cen[c] /= (double)nv;
        for (uint32_t v = 0; v < nv; v++) {
            double k2 = 0.0;
            for (int c = 0; c < 3; c++) {
                const double k = (double)original[3 * (size_t)v + c] - cen[c];
                k2 += k * k;
            }
            rpl_ksum_add(&m->kg_den, k2);
        }
    }
    rpl_edge_lengths_add(m->topo.edge_v, m->topo.nedges, original, &m->edge_len);
    m->ref_frames++;
    return RPL_OK;
}

/* Fixes the constants that pass 1 determines. Idempotent. */
static void freeze(rpl_metrics *m)
{
    if (m->frozen)
        return;
    m->frozen = 1;
    double d2 = 0.0;
    if (m->ref_frames > 0 && m->nverts > 0)
        for (int c = 0; c < 3; c++) {
            const double e = (double)m->hi[c] - (double)m->lo[c];
            d2 += e * e;
        }
    m->diag = sqrt(d2);
    m->normal_thr = rpl_normal_threshold(m->diag);
    const double nel = (double)m->topo.nedges * (double)m->ref_frames;
    m->dt = nel > 0.0 ? rpl_ksum_value(&m->edge_len) / nel : 0.0;
    m->edge_floor = EDGE_FLOOR_REL * m->dt;
}

/* Makes room for one frame's angles (at most nverts more); the array grows geometrically
 * up to the bound nverts * ref_frames. */
static int reserve_angles(rpl_metrics *m)
{
    const uint64_t need = m->nangles + m->nverts;
    if (need <= m->angles_cap)
        return RPL_OK;
    const uint64_t bound = (uint64_t)m->nverts * m->ref_frames;
    uint64_t cap = m->angles_cap ? 2 * m->angles_cap : 4096;
    if (cap < need)
        cap = need;
    if (cap > bound)
        cap = bound; /* >= need: this frame is at most the ref_frames-th */
    if (cap > SIZE_MAX / sizeof(float))
        return RPL_ERR_NOMEM;
    float *p = realloc(m->angles, (size_t)cap * sizeof(float));
    if (!p)
        return RPL_ERR_NOMEM;
    m->angles = p;
    m->angles_cap = cap;
    return RPL_OK;
}

/* num / den for a ratio that must be exactly 0 when num is: 0/0 = 0, x/0 = +inf */
static double ratio(double num, double den)
{
    if (den > 0.0)
        return num / den;
    return num > 0.0 ? INFINITY : 0.0;
}

/* The sequence's sums before a frame: their growth over the frame is the frame's share. */
typedef struct frame_mark {
    uint64_t angles, sted_t_inf;
    double ang, ang2, sted_s, sted_t;
} frame_mark;

static frame_mark mark(const rpl_metrics *m)
{
    frame_mark k = {m->nangles, m->sted_t_inf, rpl_ksum_value(&m->ang),
                    rpl_ksum_value(&m->ang2), rpl_ksum_value(&m->sted_s),
                    rpl_ksum_value(&m->sted_t)};
    return k;
}

/* m->last for the frame just measured: its own sums (fse, fden, fmax_d2) and the mark k
 * taken before it. */
static void frame_result(rpl_metrics *m, const rpl_ksum *fse, const rpl_ksum *fden,
                         double fmax_d2, const frame_mark *k)
{
    rpl_metrics_frame *f = &m->last;
    const double nv = (double)m->nverts, se = rpl_ksum_value(fse);
    memset(f, 0, sizeof *f);
    f->frame = m->cmp_frames;
    f->rms = nv > 0.0 ? ratio(sqrt(se / nv), m->diag) : 0.0;
    f->max_error_abs = sqrt(fmax_d2);
    f->max_error = ratio(f->max_error_abs, m->diag);
    f->kg = 100.0 * ratio(sqrt(se), sqrt(rpl_ksum_value(fden)));
    f->normal_count = m->nangles - k->angles;
    if (f->normal_count) {
        const double n = (double)f->normal_count;
        f->normal_mean_deg = (rpl_ksum_value(&m->ang) - k->ang) / n;
        const double ms = (rpl_ksum_value(&m->ang2) - k->ang2) / n;
        f->normal_rms_deg = ms > 0.0 ? sqrt(ms) : 0.0;
    }
    f->sted_s = nv > 0.0 ? (rpl_ksum_value(&m->sted_s) - k->sted_s) / nv : 0.0;
    if (m->cmp_frames > 0 && nv > 0.0)
        f->sted_t = m->sted_t_inf > k->sted_t_inf ? INFINITY
                                                 : (rpl_ksum_value(&m->sted_t) - k->sted_t) / nv;
}

int rpl_metrics_add_frame(rpl_metrics *m, const float *original, const float *decoded)
{
    if (!m || !original || !decoded)
        return RPL_ERR_INVALID_ARG;
    if (m->cmp_frames >= m->ref_frames)
        return RPL_ERR_MISMATCH;
    const uint32_t nv = m->nverts;
    const size_t n3 = 3 * (size_t)nv;
    uint64_t h = m->cmp_hash;
    if (hash_finite(original, n3, &h) != 0 || !all_finite(decoded, n3))
        return RPL_ERR_NONFINITE;
    int st = reserve_angles(m);
    if (st != RPL_OK)
        return st;
    freeze(m);
    m->cmp_hash = h;

    /* positions; the frame's own sums beside the sequence's (the sequence's are summed
     * exactly as without them) */
    rpl_ksum fse = {0.0, 0.0}, fden = {0.0, 0.0};
    double fmax_d2 = 0.0, cen[3] = {0.0, 0.0, 0.0};
    for (size_t v = 0; v < nv; v++) {
        double d2 = 0.0;
        for (int c = 0; c < 3; c++) {
            const double d = (double)original[3 * v + c] - (double)decoded[3 * v + c];
            d2 += d * d;
            cen[c] += original[3 * v + c];
        }
        rpl_ksum_add(&m->se, d2);
        rpl_ksum_add(&fse, d2);
        if (d2 > fmax_d2)
            fmax_d2 = d2;
    }
    if (fmax_d2 > m->max_d2)
        m->max_d2 = fmax_d2;
    /* the frame's KG denominator, as pass 1 sums it */
    if (nv) {
        for (int c = 0; c < 3; c++)
            cen[c] /= (double)nv;
        for (size_t v = 0; v < nv; v++) {
            double k2 = 0.0;
            for (int c = 0; c < 3; c++) {
                const double k = (double)original[3 * v + c] - cen[c];
                k2 += k * k;
            }
            rpl_ksum_add(&fden, k2);
        }
    }
    const frame_mark k = mark(m);

    /* normals: skipped where the original's is degenerate, 90 degrees where only the
     * decoded one is */
    rpl_vertex_normals(m->tris, m->ntris, nv, original, m->n0);
    rpl_vertex_normals(m->tris, m->ntris, nv, decoded, m->n1);
    for (size_t v = 0; v < nv; v++) {
        const double *a = m->n0 + 3 * v, *b = m->n1 + 3 * v;
        const double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        if (!(la > m->normal_thr))
            continue;
        const double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        double ang;
        if (lb > m->normal_thr) {
            ang = rpl_normal_angle_deg(a, la, b, lb);
        } else {
            ang = 90.0;
            m->ndegenerate++;
        }
        m->angles[m->nangles++] = (float)ang;
        rpl_ksum_add(&m->ang, ang);
        rpl_ksum_add(&m->ang2, ang * ang);
    }

    /* STED */
    rpl_sted_spatial_add(&m->ve, m->topo.edge_v, m->topo.nedges, original, decoded,
                         m->edge_floor, m->edge_scratch, &m->sted_s);
    if (m->cmp_frames > 0)
        rpl_sted_temporal_add(nv, m->prev0, original, m->prev1, decoded, m->dt, &m->sted_t,
                              &m->sted_t_inf);
    if (n3) {
        memcpy(m->prev0, original, n3 * sizeof(float));
        memcpy(m->prev1, decoded, n3 * sizeof(float));
    }
    frame_result(m, &fse, &fden, fmax_d2, &k);
    m->cmp_frames++;
    return RPL_OK;
}

int rpl_metrics_frame_result(const rpl_metrics *m, rpl_metrics_frame *frame)
{
    if (!m || !frame || m->cmp_frames == 0)
        return RPL_ERR_INVALID_ARG;
    *frame = m->last;
    return RPL_OK;
}

int rpl_metrics_finish(rpl_metrics *m, rpl_metrics_result *r)
{
    if (!m || !r)
        return RPL_ERR_INVALID_ARG;
    if (m->cmp_frames != m->ref_frames || m->cmp_hash != m->ref_hash)
        return RPL_ERR_MISMATCH;
    freeze(m);
    memset(r, 0, sizeof *r);
    const double nvf = (double)m->nverts * (double)m->ref_frames;
    const double se = rpl_ksum_value(&m->se);
    const double maxe = sqrt(m->max_d2);
    r->frames = m->ref_frames;
    r->vertices = m->nverts;
    r->diagonal = m->diag;
    r->rms = nvf > 0.0 ? ratio(sqrt(se / nvf), m->diag) : 0.0;
    r->max_error_abs = maxe;
    r->max_error = ratio(maxe, m->diag);
    r->kg = 100.0 * ratio(sqrt(se), sqrt(rpl_ksum_value(&m->kg_den)));
    r->normal_count = m->nangles;
    r->normal_degenerate = m->ndegenerate;
    if (m->nangles > 0) {
        const double n = (double)m->nangles;
        r->normal_mean_deg = rpl_ksum_value(&m->ang) / n;
        r->normal_rms_deg = sqrt(rpl_ksum_value(&m->ang2) / n);
        r->normal_p95_deg = rpl_percentile_linear(m->angles, m->nangles, NORMAL_QUANTILE);
    }
    r->sted_s = nvf > 0.0 ? rpl_ksum_value(&m->sted_s) / nvf : 0.0;
    if (m->sted_t_inf)
        r->sted_t = INFINITY;
    else if (m->ref_frames > 1 && m->nverts > 0)
        r->sted_t = rpl_ksum_value(&m->sted_t) / ((double)m->nverts * (m->ref_frames - 1));
    const double ct = STED_C * r->sted_t;
    r->sted = sqrt(r->sted_s * r->sted_s + ct * ct);
    return RPL_OK;
}
