/* Mesh topology in linear time; topology.h states the invariants and definitions.
 *
 * Passes (V vertices, T triangles, E edges; every pass is O(V + T)):
 *  1. range check, degenerate-by-index triangles, vertex -> triangle CSR (counting sort).
 *  2. edges counted per smaller endpoint: vertices w in increasing order visit their
 *     triangles; a neighbour v < w not yet marked with w gives the edge (v, w).
 *  3. the same walk again places edge (v, w) at the next free slot of v's bucket; since w
 *     grows, each bucket fills in increasing w, so the edge list comes out sorted by
 *     (v, w) without a comparison sort (a two-key LSD radix sort in effect). The same walk
 *     fills tri_edge (each triangle side is seen once, from its larger endpoint), the
 *     triangle count per edge and how many triangles traverse it lo -> hi.
 *  4. per-edge classification, vertex flags, ring sizes (vertex degrees).
 *  5. duplicate triangles: two triangles with the same vertex set share their smallest
 *     vertex x and the edge opposite x, so an edge-indexed marker stamped with x finds them.
 *  6. per vertex, the fan: successor / predecessor maps over the neighbours (a -> b for each
 *     triangle (v, a, b)), stamped with v so they are never cleared; a valid single fan is
 *     walked into the ring, and at a boundary vertex its arriving boundary half-edge is
 *     paired with its departing one.
 *  7. rings of non-manifold vertices sorted by index, from the sorted edge list; then the
 *     boundary pairings at non-manifold vertices (fan rotations, then by neighbour index).
 *  8. boundary loops by following those pairings.
 *  9. components by BFS over vertex -> triangle lists.
 * 10. geometry: zero-area triangles, coincident positions (open-addressing hash table).
 * Scratch: 5 words per vertex, 4 + 1 bytes per edge, reused across passes.
 */
#include "common/topology.h"

#include <stdlib.h>
#include <string.h>

#define NONE UINT32_MAX
/* Markers stored in the per-neighbour corner maps of pass 6. Corner ids are < 3T <= 2^31,
 * so they never collide with these. */
#define BROKEN (UINT32_MAX - 1)  /* the neighbour takes that role in two or more triangles */
#define CLAIMED (UINT32_MAX - 2) /* the boundary departure towards it is already paired */

static const uint8_t NEXT[3] = {1, 2, 0};
static const uint8_t PREV[3] = {2, 0, 1};

/* n uint32 from m (at least one, so that an empty array is not mistaken for failure). */
static uint32_t *alloc_u32(rpl_mem *m, size_t n)
{
    return rpl_alloc(m, (n ? n : 1) * sizeof(uint32_t));
}

static uint32_t *calloc_u32(rpl_mem *m, size_t n)
{
    return rpl_calloc(m, n ? n : 1, sizeof(uint32_t));
}

/* While the build runs, a vertex's triangle list entry vt[j] also says which corner of the
 * triangle the vertex is: (triangle << 2) | corner (triangles are below 2^30,
 * RPL_TOPOLOGY_MAX_TRIANGLES), so no pass has to search the triangle for it; the last step
 * leaves the triangle ids alone, as the header states. */
static inline uint32_t vt_tri(uint32_t packed)
{
    return packed >> 2;
}

static inline unsigned vt_corner(uint32_t packed)
{
    return packed & 3;
}

void rpl_topology_free(rpl_topology *t)
{
    if (!t)
        return;
    rpl_mem *m = t->mem;
    rpl_free(m, t->edge_v);
    rpl_free(m, t->edge_ntris);
    rpl_free(m, t->edge_start);
    rpl_free(m, t->tri_edge);
    rpl_free(m, t->vt_start);
    rpl_free(m, t->vt);
    rpl_free(m, t->ring_start);
    rpl_free(m, t->ring);
    rpl_free(m, t->vflags);
    rpl_free(m, t->loop_start);
    rpl_free(m, t->loop_verts);
    rpl_free(m, t->tri_component);
    memset(t, 0, sizeof *t);
}

void rpl_topology_drop_loops(rpl_topology *t)
{
    if (!t)
        return;
    rpl_free(t->mem, t->loop_start);
    rpl_free(t->mem, t->loop_verts);
    rpl_free(t->mem, t->tri_component);
    t->loop_start = t->loop_verts = t->tri_component = NULL;
}

uint32_t rpl_topology_find_edge(const rpl_topology *t, uint32_t a, uint32_t b)
{
    if (!t || a >= t->nverts || b >= t->nverts || a == b)
        return NONE;
    uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
    uint32_t l = t->edge_start[lo], r = t->edge_start[lo + 1];
    while (l < r) {
        uint32_t m = l + (r - l) / 2;
        uint32_t w = t->edge_v[2 * (size_t)m + 1];
        if (w == hi)
            return m;
        if (w < hi)
            l = m + 1;
        else
            r = m;
    }
    return NONE;
}

/* In-place exclusive prefix sum over n+1 counts stored at c[1..n]: c[v] becomes the start of
 * v and c[n] the total. */
static void prefix_sum(uint32_t *c, uint32_t n)
{
    c[0] = 0;
    for (uint32_t v = 0; v < n; v++)
        c[v + 1] += c[v];
}

/* Passes 6 and 7b work on one vertex v at a time with five words per neighbour vertex,
 * interleaved so that one neighbour's state is one cache line (the walks chase them):
 *   SO == v: the neighbour a has a successor around v (a triangle (v, a, b));
 *   OH: the corner of v in that triangle, or BROKEN when there are two or more such
 *       triangles, or CLAIMED once the boundary departure v -> a is paired;
 *   SN: that successor b;
 *   SI == v: the neighbour b has a predecessor (a triangle (v, a, b));
 *   IH: the corner of v in that triangle, or BROKEN.
 * Stamping with v makes clearing between vertices unnecessary (within one pass). */
enum { SO, OH, SN, SI, IH, FAN_WORDS };
#define FAN(x, f) fan[(size_t)(x) * FAN_WORDS + (f)]

/* Fills v's fan maps from its triangles. Returns nonzero when a neighbour takes the same role
 * in two triangles (so there is no single oriented fan). *matched: neighbours that are both
 * an a and a b; *lowest: the lowest a. */
static int fan_fill(const rpl_topology *t, uint32_t v, uint32_t *fan, uint32_t *matched,
                    uint32_t *lowest)
{
    const uint32_t *tris = t->tris;
    int broken = 0;
    uint32_t m = 0, low = NONE;
    for (uint32_t j = t->vt_start[v]; j < t->vt_start[v + 1]; j++) {
        const uint32_t *tr = tris + 3 * (size_t)vt_tri(t->vt[j]);
        unsigned kk = vt_corner(t->vt[j]);
        uint32_t c = 3 * vt_tri(t->vt[j]) + kk, a = tr[NEXT[kk]], b = tr[PREV[kk]];
        if (a < low)
            low = a;
        if (FAN(a, SO) == v) {
            FAN(a, OH) = BROKEN;
            broken = 1;
        } else {
            FAN(a, SO) = v;
            FAN(a, OH) = c;
            FAN(a, SN) = b;
            m += FAN(a, SI) == v;
        }
        if (FAN(b, SI) == v) {
            FAN(b, IH) = BROKEN;
            broken = 1;
        } else {
            FAN(b, SI) = v;
            FAN(b, IH) = c;
            m += FAN(b, SO) == v;
        }
    }
    *matched = m;
    *lowest = low;
    return broken;
}

/* The side of the triangle of corner c (a corner of v) that arrives at v. */
static inline uint32_t side_into(uint32_t c)
{
    return c - c % 3 + PREV[c % 3];
}

/* Pass 6: rings of manifold vertices, non-manifold flags, boundary pairings at manifold
 * vertices. Each triangle (v, a, b) at v gives the link a -> b. One consistently oriented fan
 * means: no neighbour in the same role twice (no BROKEN), and either every neighbour has a
 * predecessor (a closed cycle through all k triangles: interior) or exactly one has none (a
 * path of k links from it: boundary). Anything else is non-manifold. The walk writes the
 * ring as it goes, never more than the ring's length; a vertex found non-manifold gets its
 * ring rewritten, sorted, in pass 7. At a manifold boundary vertex the loop arriving from
 * the path's end leaves towards its start: bnext[edge (end, v)] = edge (v, start).
 * fan: FAN_WORDS * V words of scratch. */
static void build_rings(rpl_topology *t, uint32_t *fan, uint32_t *bnext, uint32_t *nmv)
{
    const uint32_t *tris = t->tris;
    uint32_t V = t->nverts;
    memset(fan, 0xFF, FAN_WORDS * (size_t)V * sizeof *fan);
    for (uint32_t v = 0; v < V; v++) {
        uint32_t k = t->vt_start[v + 1] - t->vt_start[v];
        if (!k)
            continue;
        uint32_t matched, lowest;
        int bad = fan_fill(t, v, fan, &matched, &lowest);
        bad |= (t->vflags[v] & RPL_VF_NONMANIFOLD) != 0;
        uint32_t rs = t->ring_start[v], rn = t->ring_start[v + 1] - rs;
        /* Without BROKEN, k - matched neighbours lack a predecessor. An interior fan has k
         * neighbours, a boundary fan k + 1; the ring length (the degree from the edge list)
         * must agree, which also bounds the writes below. */
        uint32_t nstart = k - matched;
        if (!bad && (nstart > 1 || rn != k + nstart))
            bad = 1;
        if (!bad) {
            uint32_t start = lowest, steps = 0;
            if (nstart == 1) {
                /* back from the lowest neighbour to the one without predecessor; coming
                 * round to the lowest again means it sits on a separate closed fan */
                while (FAN(start, SI) == v && steps++ < k) {
                    uint32_t c = FAN(start, IH);
                    start = tris[c - c % 3 + NEXT[c % 3]];
                }
                if (FAN(start, SI) == v)
                    bad = 1;
            }
            /* Walk the links, writing the ring. Interior: the cycle must come back to start
             * after all rn = k neighbours; boundary: the path must reach the neighbour
             * without successor after all rn = k + 1. Shorter means several fans (e.g. two
             * cones). Since start has no predecessor on a boundary, that walk cannot cycle;
             * an interior walk stays on neighbours that all have successors. */
            uint32_t x = start, i = 0;
            while (!bad) {
                if (i == rn) {
                    bad = 1;
                    break;
                }
                t->ring[rs + i++] = x;
                if (FAN(x, SO) != v)
                    break;
                x = FAN(x, SN);
                if (x == start)
                    break;
            }
            if (i != rn || (nstart == 0 ? x != start : FAN(x, SO) == v))
                bad = 1;
            if (!bad && nstart == 1)
                bnext[t->tri_edge[side_into(FAN(x, IH))]] = t->tri_edge[FAN(start, OH)];
        }
        if (bad) {
            t->vflags[v] |= RPL_VF_NONMANIFOLD;
            (*nmv)++;
        }
    }
}

/* Pass 7b, at a non-manifold boundary vertex v (its ring sorted already): pair every
 * boundary half-edge arriving at v (b -> v in its triangle (v, a, b)) with one leaving v,
 * writing bnext[arrival] = departure. First choice: rotate backwards through the arrival's
 * fan (across edges with exactly two triangles traversing them oppositely) to the fan's
 * first edge; when that is a boundary edge, it is the continuation. These rotations follow
 * disjoint chains of triangles (a step needs the neighbour in each role exactly once), so
 * they never compete for a departure and do not depend on the triangle order. What is left
 * (where the fan cannot be followed) is paired in increasing neighbour index: the k-th
 * remaining arrival with the k-th remaining departure. A boundary edge has one triangle, so
 * each boundary neighbour appears once around v and identifies its half-edge. */
static void pair_nonmanifold(const rpl_topology *t, uint32_t v, uint32_t *bnext, uint32_t *fan)
{
    const uint32_t *tris = t->tris;
    uint32_t j0 = t->vt_start[v], j1 = t->vt_start[v + 1], k = j1 - j0, matched, lowest;
    (void)fan_fill(t, v, fan, &matched, &lowest);
    for (uint32_t j = j0; j < j1; j++) {
        uint32_t c = 3 * vt_tri(t->vt[j]) + vt_corner(t->vt[j]);
        uint32_t e_in = t->tri_edge[side_into(c)];
        if (t->edge_ntris[e_in] != 1)
            continue;
        /* cur: corner of v in the current triangle; y its neighbour after v. */
        for (uint32_t cur = c, steps = 0;;) {
            uint32_t y = tris[cur - cur % 3 + NEXT[cur % 3]], e_cur = t->tri_edge[cur];
            if (t->edge_ntris[e_cur] == 1) {
                bnext[e_in] = e_cur;
                FAN(y, OH) = CLAIMED;
                break;
            }
            if (t->edge_ntris[e_cur] != 2 || FAN(y, SI) != v || FAN(y, IH) == BROKEN ||
                ++steps > k)
                break;
            cur = FAN(y, IH);
        }
    }
    uint32_t n;
    const uint32_t *ring = rpl_topology_ring(t, v, &n);
    for (uint32_t i = 0, io = 0; i < n; i++) {
        uint32_t y = ring[i];
        if (FAN(y, SI) != v || FAN(y, IH) == BROKEN)
            continue;
        uint32_t e_in = t->tri_edge[side_into(FAN(y, IH))];
        if (t->edge_ntris[e_in] != 1 || bnext[e_in] != NONE)
            continue;
        for (; io < n; io++) {
            uint32_t z = ring[io], oh = FAN(z, OH);
            if (FAN(z, SO) == v && oh != BROKEN && oh != CLAIMED &&
                t->edge_ntris[t->tri_edge[oh]] == 1)
                break;
        }
        if (io == n)
            break; /* more arrivals than departures: the chains end here */
        bnext[e_in] = t->tri_edge[FAN(ring[io], OH)];
        FAN(ring[io], OH) = CLAIMED;
        io++;
    }
}

/* Per-edge byte flags. */
enum {
    EF_FWD = 3,     /* how many triangles traverse the edge lo -> hi, saturating at 3 */
    EF_HASPRED = 4, /* boundary: some half-edge continues into it */
    EF_VISITED = 8, /* boundary: already in a loop */
};

/* Pass 8: chains of boundary half-edges along bnext. */
static void build_loops(rpl_topology *t, const uint32_t *bnext, uint8_t *eflags)
{
    uint32_t E = t->nedges, nl = 0, pos = 0;
    for (uint32_t e = 0; e < E; e++)
        if (t->edge_ntris[e] == 1 && bnext[e] != NONE)
            eflags[bnext[e]] |= EF_HASPRED;
    for (int sweep = 0; sweep < 2; sweep++) {
        for (uint32_t e0 = 0; e0 < E; e0++) {
            if (t->edge_ntris[e0] != 1 || (eflags[e0] & EF_VISITED) ||
                (sweep == 0 && (eflags[e0] & EF_HASPRED)))
                continue;
            t->loop_start[nl] = pos;
            for (uint32_t e = e0; e != NONE && !(eflags[e] & EF_VISITED); e = bnext[e]) {
                eflags[e] |= EF_VISITED;
                /* the tail: lo when the one triangle traverses the edge lo -> hi */
                t->loop_verts[pos++] = t->edge_v[2 * (size_t)e + ((eflags[e] & EF_FWD) ? 0 : 1)];
            }
            nl++;
        }
    }
    t->loop_start[nl] = pos;
    t->nloops = nl;
}

/* Pass 9: components over triangles sharing a vertex. Two such triangles are joined through
 * their edges, so these are the components of the vertex graph of the rings (which holds
 * the edges of the non-degenerate triangles only): BFS over rings, seeded by the triangles
 * in increasing id, so a component's id is given when its lowest triangle comes up.
 * vcomp (component per vertex) and queue are V-sized scratch. */
static uint32_t build_components(rpl_topology *t, uint32_t *vcomp, uint32_t *queue)
{
    uint32_t nc = 0;
    memset(vcomp, 0xFF, t->nverts * sizeof *vcomp);
    for (uint32_t s = 0; s < t->ntris; s++) {
        if (t->tri_edge[3 * (size_t)s] == NONE) {
            t->tri_component[s] = NONE;
            continue;
        }
        uint32_t u0 = t->tris[3 * (size_t)s];
        if (vcomp[u0] == NONE) {
            uint32_t head = 0, tail = 0;
            vcomp[u0] = nc;
            queue[tail++] = u0;
            while (head < tail) {
                uint32_t u = queue[head++];
                for (uint32_t j = t->ring_start[u]; j < t->ring_start[u + 1]; j++) {
                    uint32_t w = t->ring[j];
                    if (vcomp[w] == NONE) {
                        vcomp[w] = nc;
                        queue[tail++] = w;
                    }
                }
            }
            nc++;
        }
        t->tri_component[s] = vcomp[u0];
    }
    return nc;
}

/* The bit pattern of a coordinate with -0.0 taken as +0.0, so that the two compare equal. */
static inline uint32_t coord_bits(float f)
{
    uint32_t b;
    memcpy(&b, &f, sizeof b);
    return b == 0x80000000u ? 0u : b;
}

/* Pass 10b: flags every vertex whose position's bits equal another vertex's, with a linear
 * probing table of vertex ids (table: nslots entries, a power of two >= 2V, so the load is
 * at most 1/2). Returns the number flagged. */
static uint32_t flag_coincident(rpl_topology *t, const float *pos, uint32_t *table, size_t nslots)
{
    uint32_t count = 0;
    memset(table, 0xFF, nslots * sizeof *table);
    for (uint32_t v = 0; v < t->nverts; v++) {
        uint32_t x = coord_bits(pos[3 * (size_t)v]), y = coord_bits(pos[3 * (size_t)v + 1]),
                 z = coord_bits(pos[3 * (size_t)v + 2]);
        uint32_t h = x * 0x9E3779B1u ^ y * 0x85EBCA77u ^ z * 0xC2B2AE3Du;
        h ^= h >> 15;
        h *= 0x2C1B3C6Du;
        h ^= h >> 12;
        size_t i = h & (nslots - 1);
        for (;; i = (i + 1) & (nslots - 1)) {
            uint32_t u = table[i];
            if (u == NONE) {
                table[i] = v;
                break;
            }
            if (coord_bits(pos[3 * (size_t)u]) == x && coord_bits(pos[3 * (size_t)u + 1]) == y &&
                coord_bits(pos[3 * (size_t)u + 2]) == z) {
                if (!(t->vflags[u] & RPL_VF_COINCIDENT)) {
                    t->vflags[u] |= RPL_VF_COINCIDENT;
                    count++;
                }
                t->vflags[v] |= RPL_VF_COINCIDENT;
                count++;
                break;
            }
        }
    }
    return count;
}

/* Pass 10a: triangles of exactly zero area (double cross product of the edge vectors). */
static uint32_t count_zero_area(const rpl_topology *t, const float *pos)
{
    uint32_t n = 0;
    for (uint32_t s = 0; s < t->ntris; s++) {
        if (t->tri_edge[3 * (size_t)s] == NONE)
            continue; /* degenerate by index, counted already */
        const float *p0 = pos + 3 * (size_t)t->tris[3 * (size_t)s],
                    *p1 = pos + 3 * (size_t)t->tris[3 * (size_t)s + 1],
                    *p2 = pos + 3 * (size_t)t->tris[3 * (size_t)s + 2];
        double ux = (double)p1[0] - p0[0], uy = (double)p1[1] - p0[1], uz = (double)p1[2] - p0[2];
        double vx = (double)p2[0] - p0[0], vy = (double)p2[1] - p0[1], vz = (double)p2[2] - p0[2];
        double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
        if (cx == 0.0 && cy == 0.0 && cz == 0.0)
            n++;
    }
    return n;
}

int rpl_topology_build(rpl_topology *t, rpl_mem *mem, const uint32_t *tris, uint32_t ntris,
                       uint32_t nverts, const float *positions)
{
    if (!t)
        return RPL_ERR_INVALID_ARG;
    memset(t, 0, sizeof *t);
    t->mem = mem;
    if (ntris && !tris)
        return RPL_ERR_INVALID_ARG;
    if (ntris > RPL_TOPOLOGY_MAX_TRIANGLES || nverts > RPL_TOPOLOGY_MAX_VERTICES)
        return RPL_ERR_LIMIT;
    const size_t V = nverts, T = ntris;
    for (size_t i = 0; i < 3 * T; i++)
        if (tris[i] >= nverts)
            return RPL_ERR_RANGE;

    t->nverts = nverts;
    t->ntris = ntris;
    t->tris = tris;
    rpl_mesh_report *rep = &t->report;
    rep->vertices = nverts;
    rep->triangles = ntris;

    /* Scratch: FAN_WORDS (5) words per vertex (pass 6 needs them all), reused by every
     * pass; also large enough for the coincidence hash table (a power of two >= 2V is
     * < 4V). */
    uint32_t *scratch = alloc_u32(t->mem, FAN_WORDS * V);
    uint32_t *etmp = NULL;
    uint8_t *eflags = NULL;
    t->vt_start = calloc_u32(t->mem, V + 1);
    t->edge_start = calloc_u32(t->mem, V + 1);
    t->ring_start = calloc_u32(t->mem, V + 1);
    t->tri_edge = alloc_u32(t->mem, 3 * T);
    t->tri_component = alloc_u32(t->mem, T);
    t->vflags = rpl_calloc(t->mem, V ? V : 1, 1);
    if (!scratch || !t->vt_start || !t->edge_start || !t->ring_start || !t->tri_edge ||
        !t->tri_component || !t->vflags)
        goto nomem;

    /* Pass 1: degenerate-by-index triangles; vertex -> triangle lists by counting sort
     * (counts at vt_start[v+1], starts by prefix sum, filled with vt_start[v] as the cursor,
     * then shifted back by one). */
    uint32_t ndeg = 0;
    for (size_t s = 0; s < T; s++) {
        const uint32_t *tr = tris + 3 * s;
        if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2]) {
            ndeg++;
            continue;
        }
        t->vt_start[tr[0] + 1]++;
        t->vt_start[tr[1] + 1]++;
        t->vt_start[tr[2] + 1]++;
    }
    prefix_sum(t->vt_start, nverts);
    t->vt = alloc_u32(t->mem, t->vt_start[V]);
    if (!t->vt)
        goto nomem;
    for (size_t s = 0; s < T; s++) {
        const uint32_t *tr = tris + 3 * s;
        if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2]) {
            /* pass 3 assigns every side of the other triangles */
            t->tri_edge[3 * s] = t->tri_edge[3 * s + 1] = t->tri_edge[3 * s + 2] = NONE;
            continue;
        }
        for (int c = 0; c < 3; c++)
            t->vt[t->vt_start[tr[c]]++] = (uint32_t)s << 2 | (uint32_t)c;
    }
    memmove(t->vt_start + 1, t->vt_start, V * sizeof *t->vt_start);
    t->vt_start[0] = 0;
    rep->degenerate_triangles = ndeg;

    /* Pass 2: count edges per smaller endpoint. Per vertex v three interleaved words:
     * MARK(v) == w: edge (v, w) already seen; EID(v): its id; CUR(v): the next free slot of
     * v's bucket (pass 3). */
#define MARK(v) scratch[3 * (size_t)(v)]
#define EID(v) scratch[3 * (size_t)(v) + 1]
#define CUR(v) scratch[3 * (size_t)(v) + 2]
    for (size_t v = 0; v < V; v++)
        MARK(v) = NONE;
    size_t E = 0;
    for (uint32_t w = 0; w < nverts; w++)
        for (uint32_t j = t->vt_start[w]; j < t->vt_start[w + 1]; j++) {
            const uint32_t *tr = tris + 3 * (size_t)vt_tri(t->vt[j]);
            unsigned k = vt_corner(t->vt[j]);
            uint32_t n1 = tr[NEXT[k]], n2 = tr[PREV[k]];
            if (n1 < w && MARK(n1) != w) {
                MARK(n1) = w;
                t->edge_start[n1 + 1]++;
                E++;
            }
            if (n2 < w && MARK(n2) != w) {
                MARK(n2) = w;
                t->edge_start[n2 + 1]++;
                E++;
            }
        }
    prefix_sum(t->edge_start, nverts);
    t->nedges = (uint32_t)E; /* E <= 3T < 2^32 */
    t->edge_v = alloc_u32(t->mem, 2 * E);
    t->edge_ntris = alloc_u32(t->mem, E);
    t->ring = alloc_u32(t->mem, 2 * E);
    etmp = alloc_u32(t->mem, E);
    eflags = rpl_calloc(t->mem, E ? E : 1, 1);
    if (!t->edge_v || !t->edge_ntris || !t->ring || !etmp || !eflags)
        goto nomem;

    /* Pass 3: place the edges (sorted, see the top of the file) and fill tri_edge.
     * eflags[e] & EF_FWD counts the triangles traversing e from lo to hi. */
    for (size_t v = 0; v < V; v++) {
        MARK(v) = NONE;
        CUR(v) = t->edge_start[v];
    }
    for (uint32_t w = 0; w < nverts; w++)
        for (uint32_t j = t->vt_start[w]; j < t->vt_start[w + 1]; j++) {
            size_t base = 3 * (size_t)vt_tri(t->vt[j]);
            unsigned k = vt_corner(t->vt[j]);
            /* side k runs w -> next (hi -> lo when next < w); side PREV[k] runs prev -> w */
            for (int side = 0; side < 2; side++) {
                unsigned c = side ? PREV[k] : k;
                uint32_t n = side ? tris[base + PREV[k]] : tris[base + NEXT[k]];
                if (n >= w)
                    continue;
                if (MARK(n) != w) {
                    uint32_t e = CUR(n)++;
                    MARK(n) = w;
                    EID(n) = e;
                    t->edge_v[2 * (size_t)e] = n;
                    t->edge_v[2 * (size_t)e + 1] = w;
                    t->edge_ntris[e] = 0;
                }
                uint32_t e = EID(n);
                t->tri_edge[base + c] = e;
                t->edge_ntris[e]++;
                if (side && (eflags[e] & EF_FWD) != EF_FWD)
                    eflags[e]++;
            }
        }

#undef MARK
#undef EID
#undef CUR

    /* Pass 4: classify edges, flag vertices, ring sizes. */
    uint32_t nb = 0, nme = 0, ninc = 0;
    for (size_t e = 0; e < E; e++) {
        uint32_t lo = t->edge_v[2 * e], hi = t->edge_v[2 * e + 1], n = t->edge_ntris[e];
        t->ring_start[lo + 1]++;
        t->ring_start[hi + 1]++;
        if (n == 1) {
            nb++;
            t->vflags[lo] |= RPL_VF_BOUNDARY;
            t->vflags[hi] |= RPL_VF_BOUNDARY;
        } else if (n > 2) {
            nme++;
            t->vflags[lo] |= RPL_VF_NONMANIFOLD;
            t->vflags[hi] |= RPL_VF_NONMANIFOLD;
        } else if ((eflags[e] & EF_FWD) != 1) {
            ninc++;
        }
    }
    prefix_sum(t->ring_start, nverts);
    uint32_t nref = 0;
    for (size_t v = 0; v < V; v++) {
        if (t->vt_start[v + 1] == t->vt_start[v])
            t->vflags[v] |= RPL_VF_UNREFERENCED;
        else
            nref++;
    }
    rep->edges = (uint32_t)E;
    rep->boundary_edges = nb;
    rep->nonmanifold_edges = nme;
    rep->inconsistent_edges = ninc;
    rep->unreferenced_vertices = nverts - nref;
    rep->euler = (int64_t)nref - (int64_t)E + (int64_t)(ntris - ndeg);

    /* Pass 5: duplicate triangles. Each triangle is visited from its smallest vertex x, in
     * increasing triangle id; etmp[e] == x: a triangle {x} + e was seen already. */
    memset(etmp, 0xFF, E * sizeof *etmp);
    uint32_t ndup = 0;
    for (uint32_t x = 0; x < nverts; x++)
        for (uint32_t j = t->vt_start[x]; j < t->vt_start[x + 1]; j++) {
            size_t base = 3 * (size_t)vt_tri(t->vt[j]);
            const uint32_t *tr = tris + base;
            if (tr[0] < x || tr[1] < x || tr[2] < x)
                continue;
            uint32_t e = t->tri_edge[base + NEXT[vt_corner(t->vt[j])]];
            if (etmp[e] == x)
                ndup++;
            else
                etmp[e] = x;
        }
    rep->duplicate_triangles = ndup;

    /* Pass 6: rings, non-manifold vertices, pairings at manifold boundary vertices (etmp
     * becomes bnext: the boundary half-edge that follows each one in its loop). */
    memset(etmp, 0xFF, E * sizeof *etmp);
    uint32_t nmv = 0;
    build_rings(t, scratch, etmp, &nmv);
    rep->nonmanifold_vertices = nmv;

    /* Pass 7: non-manifold rings sorted by index. Edges come sorted by (lo, hi), so for a
     * vertex v the edges (u, v), u < v (buckets before v's) arrive first in increasing u,
     * then v's own bucket in increasing hi. */
    uint32_t *fill = scratch;
    memset(fill, 0, V * sizeof *fill);
    for (size_t e = 0; e < E; e++) {
        uint32_t lo = t->edge_v[2 * e], hi = t->edge_v[2 * e + 1];
        if (t->vflags[lo] & RPL_VF_NONMANIFOLD)
            t->ring[t->ring_start[lo] + fill[lo]++] = hi;
        if (t->vflags[hi] & RPL_VF_NONMANIFOLD)
            t->ring[t->ring_start[hi] + fill[hi]++] = lo;
    }

    /* Pass 7b: pairings at non-manifold boundary vertices (fresh fan maps: pass 6 left
     * stamps of the same vertices behind). */
    if (nmv) {
        memset(scratch, 0xFF, FAN_WORDS * V * sizeof *scratch);
        for (uint32_t v = 0; v < nverts; v++)
            if ((t->vflags[v] & (RPL_VF_BOUNDARY | RPL_VF_NONMANIFOLD)) ==
                (RPL_VF_BOUNDARY | RPL_VF_NONMANIFOLD))
                pair_nonmanifold(t, v, etmp, scratch);
    }

    /* Pass 8: boundary loops. */
    t->loop_start = alloc_u32(t->mem, (size_t)nb + 1);
    t->loop_verts = alloc_u32(t->mem, nb);
    if (!t->loop_start || !t->loop_verts)
        goto nomem;
    build_loops(t, etmp, eflags);
    rep->boundary_loops = t->nloops;

    /* Pass 9: components. */
    t->ncomponents = build_components(t, scratch, scratch + V);
    rep->components = t->ncomponents;

    /* Pass 10: geometry. */
    if (positions && V) {
        rep->degenerate_triangles += count_zero_area(t, positions);
        size_t nslots = 2;
        while (nslots < 2 * V)
            nslots *= 2;
        rep->coincident_vertices = flag_coincident(t, positions, scratch, nslots);
    }

    for (uint32_t j = 0; j < t->vt_start[V]; j++) /* the triangle ids the header states */
        t->vt[j] = vt_tri(t->vt[j]);
    rpl_free(t->mem, scratch);
    rpl_free(t->mem, etmp);
    rpl_free(t->mem, eflags);
    return RPL_OK;

nomem:
    rpl_free(t->mem, scratch);
    rpl_free(t->mem, etmp);
    rpl_free(t->mem, eflags);
    rpl_topology_free(t);
    return RPL_ERR_NOMEM;
}

int rpl_mesh_analyze(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                     const float *positions, rpl_mesh_report *report)
{
    if (!report)
        return RPL_ERR_INVALID_ARG;
    rpl_topology t;
    int st = rpl_topology_build(&t, NULL, tris, ntris, nverts, positions);
    if (st)
        return st;
    *report = t.report;
    rpl_topology_free(&t);
    return RPL_OK;
}
