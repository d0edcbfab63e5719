/* The decoder's memory model (memory.h). Each function below mirrors one structure's
 * allocations, in the order its code makes them; a change to what a structure allocates
 * changes its function here (tests/test_decoder_alloc.c fails when the model falls below a
 * measured peak). Sizes are uint64_t: no product overflows for counts below 2^32. */
#include "decode/memory.h"

#define ZSTD_STATIC_LINKING_ONLY /* ZSTD_estimateDStreamSize_fromFrame */
#include <zstd.h>

#include <string.h>

#include "common/bytes.h"

#include "common/codec.h"
#include "common/coefmodel.h"
#include "common/container.h"
#include "common/frames.h"
#include "common/hiercode.h"
#include "common/hierarchy.h"
#include "common/meshcode.h"
#include "common/payload_mesh.h"
#include "common/rcmodel.h"
#include "common/sweep.h"
#include "common/transition.h"
#include "common/winmodel.h"

#define A RPL_MEM_ALLOC

/* zstd's contexts: a decompression context, what the linked libzstd says
 * (ZSTD_estimateDCtxSize(): 95992 bytes in 1.5.4), and a stream context, at most
 * ZSTD_estimateDStreamSize(2^23) (8877880 bytes) with the HIER window, with room to spare,
 * or sized from its frame; each what libzstd says plus its few blocks' headers and
 * alignment (ZSTD_SLACK). */
#define ZSTD_DCTX ((uint64_t)ZSTD_estimateDCtxSize() + ZSTD_SLACK)
#define ZSTD_DSTREAM ((1u << RPL_HIER_WINDOW_LOG_MAX) + (1u << 20))
#define ZSTD_SLACK 4096u
/* Structures whose type is private to their file (each file checks its own bound). */
#define DECODER_STRUCT RPL_MEM_DECODER_STRUCT
#define HIER_READER RPL_HIER_READER_BYTES
#define TRANSITION_CTX RPL_TRANSITION_CTX_BYTES

static uint64_t max64(uint64_t a, uint64_t b)
{
    return a > b ? a : b;
}

static uint64_t min64(uint64_t a, uint64_t b)
{
    return a < b ? a : b;
}

/* Level k's counts: the announced ones (h->sized: the decoder checks every pyramid it
 * builds against them), or the worst cases of what the decoder learns only by building it:
 * E edges (each triangle has 3), R ring entries of its odd vertices (the levels' bound),
 * Rw relaxation row entries of its odd vertices (at most 2 per ring entry: a flap row's
 * neighbours are the ring and the link's opposite corners; a boundary row has 2, a uniform
 * one the ring), S start row entries (at most a row's or a ring's), maxring the longest
 * ring of any vertex (a neighbour per other vertex, 2 per triangle), nm the triangles around
 * non-manifold odd vertices (3 corners a triangle), and the sweep schedule's entry rows Q
 * (one per swept entry: a group of one lane), groups G (one per odd vertex) and fixed
 * entries F (at most the rows'). */
typedef struct counts {
    uint64_t nv, nt, nodd, E, R, Rw, S, maxring, nm, Q, G, F;
} counts;

static counts level_counts(const rpl_mem_levels *h, uint32_t k)
{
    counts c;
    c.nv = h->nverts[k];
    c.nt = h->ntris[k];
    c.nodd = k + 1 < h->nlevels ? c.nv - h->nverts[k + 1] : 0;
    if (h->sized) {
        const rpl_level_sizes *z = &h->sz[k];
        c.E = z->edges;
        c.R = z->odd_ring;
        c.Rw = z->rows;
        c.S = z->start;
        c.maxring = z->ring_max;
        c.nm = z->nm_tris;
        c.Q = z->sweep_rows;
        c.G = z->sweep_groups;
        c.F = z->sweep_fixed;
        return c;
    }
    c.E = 3 * c.nt;
    c.R = h->rodd[k];
    c.Rw = 2 * c.R;
    c.S = 2 * c.R;
    c.maxring = min64(c.nv, 2 * c.nt);
    c.nm = 3 * c.nt;
    c.Q = c.Rw;
    c.G = c.nodd;
    c.F = c.Rw;
    return c;
}

/* A topology kept for later builds (rpl_topology_build() less rpl_topology_drop_loops():
 * its starts, triangle edges, flags, vertex-triangle lists, edges, their triangle counts,
 * rings). */
static uint64_t topology_kept(const counts *c)
{
    const uint64_t nv = c->nv, nt = c->nt, E = c->E;
    return 3 * A(4 * (nv + 1)) + A(12 * nt) + A(nv) + A(12 * nt) + A(8 * E) + A(4 * E) +
           A(8 * E);
}

/* rpl_topology_build() while it runs: that, the components, the boundary loops (at most an
 * edge each) and the scratch (5 words per vertex; a word and a byte per edge). */
static uint64_t topology(const counts *c)
{
    const uint64_t E = c->E;
    return topology_kept(c) + A(4 * c->nt) + A(4 * (E + 1)) + A(4 * E) + A(20 * c->nv) +
           A(4 * E) + A(E);
}

/* The relaxation rows of the odd vertices (rpl_relax_build_some, interp rows only) with n
 * entries: at their build's capacity (2 per ring entry), and trimmed (Rw). The uniform
 * rule's rows (the I-frame pyramid's) are allocated at their exact size, at most the ring
 * entries and never trimmed: both counts bound them. */
static uint64_t relax_rows(const counts *c, uint64_t n)
{
    return A(c->nv) + A(4 * (c->nv + 1)) + A(4 * n) + A(8 * n);
}

/* The build's peak: the rows at capacity with the flaps' scratch (opposite corners, usable
 * flags, a rule's coefficients), the slots, a row and a ring's triangles; or, while the rows
 * are trimmed (the scratch freed), the capacity's rows and the new weights. */
static uint64_t relax_peak(const counts *c)
{
    const uint64_t flaps = A(8 * c->E) + A(c->E) + A(40 * c->E) + A(4 * c->nv) +
                           A(16 * (2 * c->maxring + 1)) + A(4 * max64(c->maxring, 1));
    return relax_rows(c, 2 * c->R) + max64(flaps, A(8 * c->Rw));
}

/* rpl_start_plan_build(): the plan (an entry per start row entry, and its cluster list: at
 * most a vertex each), and its scratch (the placed flags, which the cluster list's count
 * reuses; the propagate mode's breadth-first search). */
static uint64_t start_plan(const counts *c)
{
    return A(4 * c->nodd) + A(4 * (c->nodd + 1)) + A(4 * c->S) + A(8 * c->S) + A(4 * c->nv);
}

static uint64_t start_scratch(const counts *c)
{
    return A(c->nv) + 2 * A(4 * c->nv) + A(4 * c->nodd) + A(4 * (c->nodd + 2));
}

/* rpl_frame_stencil_build() of the odd vertices with its batches and the padded layout's
 * offsets (rpl_frame_stencil_set_stride: at most a ring entry and one more per entry, and
 * the tail batches' repeated lanes, RPL_FRAME_TAIL_OFFSETS):
 * starts, rings, coefficient offsets, triangle starts, kinds, vertices, the batch order,
 * the non-manifold triangles' corner pairs, the coefficient rows (one per (kind, ring
 * length) that occurs: at most the ring entries, and at most 4 kinds of every length up
 * to the longest ring). */
static uint64_t stencil(const counts *c)
{
    const uint64_t n = c->nodd;
    const uint64_t m = c->maxring, ntw = m < (1u << 20) ? min64(c->R, 2 * m * (m + 1)) : c->R;
    return A(4 * (n + 1)) + A(4 * c->R) + A(4 * n) + A(4 * (n + 1)) + A(n) + A(4 * n) +
           A(4 * n) + A(8 * c->nm) + 2 * A(8 * ntw) + A(4 * (c->R + n + RPL_FRAME_TAIL_OFFSETS));
}

static uint64_t stencil_scratch(const counts *c)
{
    return A(16 * (c->maxring + 1));
}

/* rpl_sweep_plan_build_at() at stride 4: the plan (the fixed parts: vertices, starts and F
 * entries of 12 bytes; the groups' starts, lane vertices and lane offsets, the last made
 * once the scratch is freed, as rpl_sweep_plan_set_stride() made them; Q entry rows of 4
 * lanes of 12 bytes), and its scratch. */
static uint64_t sweep_plan(const counts *c)
{
    const uint64_t n = c->nodd;
    return A(4 * n) + A(4 * (n + 1)) + A(4 * c->F) + A(8 * c->F) + A(4 * (c->G + 1)) +
           2 * A(16 * c->G) + A(16 * c->Q) + A(32 * c->Q);
}

static uint64_t sweep_scratch(const counts *c)
{
    return A(4 * c->nv) + 2 * A(4 * c->nodd) + A(16 * c->nodd);
}

/* rpl_pyramid_build() (wavelet_only, as the decoder builds them): the per-level arrays;
 * shape: the levels whose steps are shaped (codec v8, common/shape.h: 0 none), each with a
 * double per odd vertex and the array of their pointers. Every pyramid of a shaped stream
 * is counted as shaped (the I-frame's is not: 8 bytes per odd vertex of room). */
static uint64_t pyramid_top(uint32_t L, uint32_t shape)
{
    return A(L * sizeof(rpl_frame_stencil)) + A(8 * (uint64_t)L) + A(4 * (uint64_t)L) +
           A(L * sizeof(rpl_sweep_plan)) + A(L * sizeof(rpl_start_plan)) +
           A(L * sizeof(rpl_level_sizes)) + (shape ? A(8 * (uint64_t)L) : 0);
}

/* Level k's step scales (shape: as pyramid_top()'s). */
static uint64_t pyramid_scales(const counts *c, uint32_t k, uint32_t shape)
{
    return k < shape ? A(8 * c->nodd) : 0;
}

static uint64_t pyramid_level(const counts *c, uint32_t k, uint32_t shape)
{
    return A(4 * c->nodd) + start_plan(c) + stencil(c) + sweep_plan(c) +
           pyramid_scales(c, k, shape);
}

static uint64_t pyramid_steady(const rpl_mem_levels *h, uint32_t shape)
{
    uint64_t b = pyramid_top(h->nlevels, shape);
    for (uint32_t k = 0; k + 1 < h->nlevels; k++) {
        counts c = level_counts(h, k);
        b += pyramid_level(&c, k, shape);
    }
    return b;
}

/* The levels a stream shapes (pyramid_top()'s shape). */
static uint32_t stream_shape(const rpl_mem_stream *s)
{
    return s->shape_levels;
}

/* The level topologies a pyramid keeps (keep_topology: the codec's I-frame pyramid, for
 * the block's pyramid to take), with their array. */
static uint64_t topologies_kept(const rpl_mem_levels *h)
{
    uint64_t b = A(h->nlevels * sizeof(rpl_topology));
    for (uint32_t k = 0; k < h->nlevels; k++) {
        counts c = level_counts(h, k);
        b += topology_kept(&c);
    }
    return b;
}

/* How a pyramid's build gets its level topologies (codec_state.c): */
enum {
    TOPO_BUILT, /* built and freed level by level (rpl_pyramid_build()) */
    TOPO_KEPT,  /* built and kept (keep_topology: the I-frame pyramid) */
    TOPO_GIVEN, /* a kept pyramid's, taken: each freed once its level is built, the array
                   at the end (rpl_pyramid_build_from(): the block's pyramid) */
};

/* The build's peak: the levels built so far, and level k's topology with its operators'
 * phases (rows from the reference positions; start rows; stencils; the topology freed
 * unless kept, the sweep plan), as pyramid.c runs them; given topologies: the levels' not
 * yet built held from the start, none built. With checked, the hierarchy check's reference
 * (the first pyramid on a hierarchy checks it; the later ones on it do not: codec_state.c). */
static uint64_t pyramid_peak(const rpl_mem_levels *h, int checked, int topo, uint32_t shape)
{
    uint64_t done = pyramid_top(h->nlevels, shape) + (checked ? A(h->nverts[0]) : 0), peak = 0;
    if (topo != TOPO_BUILT) /* the kept array, or the given one with every level's */
        done += topo == TOPO_KEPT ? A(h->nlevels * sizeof(rpl_topology)) : topologies_kept(h);
    for (uint32_t k = 0; k < h->nlevels; k++) {
        counts c = level_counts(h, k);
        /* level k's topology while its operators are built: built (with the scratch), built
         * and kept (its build's peak; then without the scratch, loops and components) or
         * given (counted in done until freed) */
        const uint64_t kept = topology_kept(&c);
        uint64_t t = topology(&c);
        if (topo != TOPO_BUILT) {
            if (topo == TOPO_KEPT)
                peak = max64(peak, done + t);
            t = topo == TOPO_KEPT ? kept : 0;
        }
        if (k + 1 == h->nlevels) {
            peak = max64(peak, done + t);
            done += topo == TOPO_KEPT ? kept : 0;
            break;
        }
        const uint64_t rows = relax_rows(&c, c.Rw), sp = start_plan(&c), st = stencil(&c);
        /* (the scales are computed after the rows, with the reference positions alive) */
        uint64_t r = A(24 * c.nv) + A(c.nv) + relax_peak(&c) + pyramid_scales(&c, k, shape);
        uint64_t s = rows + sp + start_scratch(&c);
        uint64_t f = rows + sp + st + stencil_scratch(&c);
        const uint64_t w = rows + sp + st + A(c.nv) + sweep_scratch(&c) + sweep_plan(&c);
        peak = max64(peak, done + A(4 * c.nodd) + t + max64(r, max64(s, f)));
        /* the sweep plan's phase: the topology freed first, unless kept */
        if (topo == TOPO_GIVEN)
            done -= kept;
        const uint64_t after = topo == TOPO_KEPT ? kept : 0;
        peak = max64(peak, done + after + A(4 * c.nodd) + w);
        done += after + pyramid_level(&c, k, shape);
    }
    return max64(peak, done);
}

/* A hierarchy's arrays (rpl_hierarchy; the level table grows by realloc: old and new). */
static uint64_t hierarchy(const rpl_mem_levels *h)
{
    uint64_t b = 2 * A((uint64_t)h->nlevels * sizeof(rpl_level));
    for (uint32_t k = 0; k < h->nlevels; k++) {
        const uint64_t nv = h->nverts[k];
        b += A(4 * nv) + A(12 * (uint64_t)h->ntris[k]);
        b += k + 1 < h->nlevels ? A(4 * nv) : 0;
        b += k > 0 ? A(4 * nv) : 0;
    }
    return b;
}

uint64_t rpl_mem_hier_form(const uint8_t *payload, size_t size)
{
    if (size < 4)
        return RPL_MEM_HIER_ANY;
    if (rpl_load_le32(payload) >> 8 == RPL_HIER_CODED)
        return RPL_MEM_HIER_CODED;
    const size_t n = ZSTD_estimateDStreamSize_fromFrame(payload + 4, size - 4);
    if (ZSTD_isError(n) || n > ZSTD_DSTREAM)
        return RPL_MEM_HIER_ANY;
    return (uint64_t)n + ZSTD_SLACK;
}

/* rpl_payload_hier_read()'s scratch in the payload's form (s->hier_form): the zstd form's
 * reader, the labels and flags of a level, the level derivation's label map, the zstd
 * stream with its window; or the coded form's (hiercode.c) adjacency, labels, flags, counts,
 * contexts and the label map. */
static uint64_t hier_read_scratch(const rpl_mem_stream *s)
{
    const uint64_t V = s->vertices, T = s->triangles, f = s->hier_form;
    const uint64_t reader = A(HIER_READER) + A(4 * V) + A(V) + A(4 * V);
    const uint64_t coded = A(4 * (V + 1)) + A(24 * T + 4) + A(4 * V) + 2 * A(V) + A(4 * V) +
                           A(RPL_HIERCODE_CTX_BYTES) + A(4 * (V + 1));
    switch (f) {
    case RPL_MEM_HIER_ANY:
        return max64(reader + ZSTD_DSTREAM, coded);
    case RPL_MEM_HIER_CODED:
        return coded;
    case RPL_MEM_HIER_LEAST:
        return min64(reader, coded);
    default:
        return reader + f;
    }
}

/* rpl_transition_decode()'s scratch (rpl_transition_code: V-sized maps, the adjacency of
 * 6 entries per triangle, the candidates) and the level derivation's label map. */
static uint64_t transition_scratch(uint64_t V, uint64_t T0)
{
    return A(TRANSITION_CTX) + 6 * A(4 * V) + A(V) + A(4 * (V + 1)) + A(4 * (6 * T0 + 1)) +
           A(4 * (max64(V, 2 * T0) + 1)) + A(4 * V);
}

/* rpl_coef_model_init(), and the parent map's scratch (init and rebind). */
static uint64_t coef_model(uint64_t V, uint32_t L, uint32_t lag)
{
    return A(8 * ((uint64_t)L + 1)) + A(4 * V) + 2 * A(12 * V) + A(3 * V) + A(V) +
           A((uint64_t)L * RPL_COEF_SETS_PER_BAND * sizeof(rpl_rc_sint_ctx)) +
           A(3 * (uint64_t)L * sizeof(rpl_rc_prob)) +
           A((uint64_t)L * RPL_COEF_ZSETS_PER_BAND * sizeof(rpl_rc_prob)) +
           (lag ? A(12 * V * lag) : 0) + A(L);
}

static uint64_t coef_scratch(uint64_t V)
{
    return 2 * A(4 * V);
}

/* rpl_win_model_bind()'s lists for hierarchy h (its coarsest level's Vc vertices, at most
 * T0 triangles per level: any level's triangles are at most level 0's): the neighbour lists
 * and band 0's transform coefficients of a window; from codec v6 on the virtual
 * neighbours' counts and lists (rpl_win_model_place() fills them in place); from codec v9
 * on the detail bands' lists (bind_detail(): a start per coefficient, at most 3 entries per
 * triangle of the levels 0 .. n - 1). */
static uint64_t win_lists(const rpl_mem_stream *s, const rpl_mem_levels *h, uint64_t T0)
{
    const uint64_t Vc = h->nverts[h->nlevels - 1];
    const uint64_t virt = rpl_win_pieces(s->version)
                              ? A(Vc + 1) + A(4 * ((uint64_t)RPL_WIN_PIECE_K * Vc + 1))
                              : 0;
    uint64_t detail = 0;
    if (rpl_win_nbr_ctx(s->version)) {
        uint64_t t = 0;
        for (uint32_t k = 1; k < h->nlevels; k++)
            t += 3 * (h->ntris[k - 1] < T0 ? h->ntris[k - 1] : T0);
        detail = A(4 * (s->vertices + 1)) + A(4 * (t + 1));
    }
    return A(4 * (Vc + 1)) + A(4 * (6 * T0 + 1)) + A(4 * (3 * (uint64_t)RPL_WIN_MAX * Vc + 1)) +
           virt + detail;
}

/* The window state of a stream with windows (codec_state.c, winmodel.c): the window's
 * frames (two window stores of 12 bytes per vertex and frame of the window, two frames'
 * rows, the next block's I-frame's positions; when the decoder reads ahead, the copies of
 * the window chunk read ahead and of the I-frame held across a block start), the contexts
 * (the basis bins' and the learned-basis bins' too: older streams allocate them unused;
 * from codec v9 on the signs', the lean pairs', twice the tops' and each detail
 * coefficient's 3 RPL_WIN_MAX stored values),
 * the tops, each band's mode and
 * basis, the basis tables (the two fixed ones and band 0's learned one), and the coarsest
 * level's lists; at a rebind, the new lists and their
 * scratch beside the old ones (win_bind). */
static uint64_t win_state(const rpl_mem_stream *s, const rpl_mem_levels *h)
{
    if (!s->window)
        return 0;
    const uint64_t V = s->vertices, L = h->nlevels;
    const uint64_t ahead = A(12 * V * s->window) + 3 * A(12 * V) +
                           (s->lookahead ? 2 * A(s->chunk_buffer) : 0);
    const int v9c = rpl_win_nbr_ctx(s->version);
    const uint64_t v9 =
        v9c ? A(L * 3 * RPL_WIN_GROUPS * RPL_WIN_SGN_CTX * sizeof(rpl_rc_mix)) +
                  A(V * 3 * RPL_WIN_MAX) +
                  A(L * RPL_WIN_SETS_PER_BAND * RPL_WIN_LEAN_CELLS * 2 * sizeof(rpl_rc_mix))
            : 0;
    return ahead + A(12 * V * s->window) + A(3 * L * sizeof(rpl_rc_prob)) +
           A(RPL_WIN_KINDS * L * sizeof(rpl_rc_prob)) + A(L * sizeof(rpl_rc_prob)) +
           A(L * RPL_WIN_TOP_CTX * (v9c ? 2 : 1) * sizeof(rpl_rc_mix)) +
           A(L * RPL_WIN_SETS_PER_BAND * sizeof(rpl_rc_msint_ctx)) + A(V) + 2 * A(L) +
           A(RPL_WIN_TABLES * sizeof(rpl_win_basis)) +
           A(RPL_WIN_WSETS * sizeof(rpl_rc_mwide_ctx)) + v9 + win_lists(s, h, h->ntris[0]);
}

/* A rebind's scratch: band 0's fill array; from v9 on the detail lists' rank (level 0's
 * vertices) and fill (a coefficient each) arrays, which bind_detail() frees before the
 * lists' swap. */
static uint64_t win_bind(const rpl_mem_stream *s, const rpl_mem_levels *p)
{
    const uint64_t Vc = p->nverts[p->nlevels - 1];
    const uint64_t v9 = rpl_win_nbr_ctx(s->version)
                            ? A(4 * ((uint64_t)p->nverts[0] + 1)) + A(4 * (s->vertices + 1))
                            : 0;
    return s->window ? win_lists(s, p, p->ntris[0]) + A(4 * (Vc + 1)) + v9 : 0;
}

/* rpl_pyramid_work_init() (wavelet_only: no sigma, no frames). */
static uint64_t work(const rpl_mem_levels *h)
{
    uint64_t b = A(8 * (uint64_t)h->nlevels) + A(24 * (uint64_t)h->nverts[0]);
    for (uint32_t k = 0; k < h->nlevels; k++)
        b += A(24 * (uint64_t)h->nverts[k]);
    return b;
}

uint64_t rpl_mem_decoder(const rpl_mem_stream *s)
{
    return A(DECODER_STRUCT) +
           (s ? A(s->header_size) + (s->chunk_buffer ? A(s->chunk_buffer) : 0) : 0);
}

/* What the MESH chunk leaves for the whole decode beside its triangles: the texture
 * coordinates and their corners' indices, the faces' marks, the input ids. */
static uint64_t mesh_kept(const rpl_mem_stream *s)
{
    const uint64_t V = s->vertices, T = s->triangles, U = s->uvs;
    return (U ? A(8 * U) + A(12 * T) : 0) + A(T) + A(4 * V);
}

/* Alive from the INDX chunk to the end: the decoder, the index, MESH's triangles (kept when
 * the hierarchy's level 0 dropped some) and the rest of what it holds. */
static uint64_t base(const rpl_mem_stream *s)
{
    return rpl_mem_decoder(s) + A((uint64_t)s->blocks * sizeof(rpl_block_entry)) +
           A(12 * (uint64_t)s->triangles) + mesh_kept(s);
}

/* rpl_payload_mesh_read() in the payload's form (s->mesh_form): the zstd form's content (at
 * most 1 + 3 varints of 5 bytes a triangle), triangles and zstd context; or the coded
 * form's structures. */
static uint64_t mesh_read(const rpl_mem_stream *s)
{
    const uint64_t V = s->vertices, T = s->triangles, U = s->uvs;
    const uint64_t first = A(16 * T) + A(12 * T) + ZSTD_DCTX;
    /* The coded form (meshcode.c, meshtrav.c), every phase's structures at once (a bound of
     * their largest phase): the coded surface (triangles, fans, open flags, vertex heads,
     * six link lists and the gate stack, the hash table of up to 8 entries a triangle), the
     * labels with their adjacency, the stream's triangles, the triangle order's lists and
     * corners, the texture coordinates with their per-vertex lists, the faces' marks, the
     * contexts; then what it hands out (mesh_kept() counts it from then on). */
    const uint64_t surface = A(12 * T) + A(V) + A(3 * T) + 2 * A(4 * V) + 7 * A(12 * T) +
                             A(32 * T + 4);
    const uint64_t labels = A(4 * V) + A(V) + A(4 * V) + 2 * A(4 * (V + 1)) + A(24 * T + 4);
    const uint64_t order = 3 * A(12 * T) + 3 * A(4 * V) + A(V) + 2 * A(12 * T) + A(4 * T) + A(T);
    const uint64_t uvs = A(8 * U) + A(12 * T) + A(16 * V) + A(U);
    const uint64_t coded = A(RPL_MESHCODE_CTX_BYTES) + surface + labels + order + uvs + A(T) +
                           mesh_kept(s);
    switch (s->mesh_form) {
    case RPL_MEM_MESH_ZSTD:
        return first;
    case RPL_MEM_MESH_CODED:
        return coded;
    case RPL_MEM_MESH_LEAST:
        return min64(first, coded);
    default:
        return max64(first, coded);
    }
}

/* Between blocks, pyramids apart: HIER's hierarchy, the frames (the last decoded one and the
 * reference frame), the work, the coefficients and their model, and the level-of-detail
 * frame (level 1's vertices). */
static uint64_t steady(const rpl_mem_stream *s, const rpl_mem_levels *h)
{
    const uint64_t V = s->vertices;
    return base(s) + hierarchy(h) + 2 * A(12 * V) + work(h) + A(12 * V) +
           coef_model(V, h->nlevels, s->lag) + win_state(s, h) +
           (h->nlevels > 1 ? A(12 * (uint64_t)h->nverts[1]) : 0);
}

/* A pyramid's build on hierarchy p (checked: the first on it; topo: how it gets its
 * topologies), and the coefficient model's rebinding to it (with the kept topologies: the
 * I-frame's decode in it, until the block's pyramid takes them). */
static uint64_t pyramid_phase(const rpl_mem_stream *s, const rpl_mem_levels *p, int checked,
                              int topo)
{
    return max64(pyramid_peak(p, checked, topo, stream_shape(s)),
                 pyramid_steady(p, stream_shape(s)) + (topo == TOPO_KEPT ? topologies_kept(p) : 0) +
                     max64(coef_scratch(s->vertices), win_bind(s, p)));
}

/* Every later pyramid on hierarchy p (checked: the first on it): one that builds its
 * topologies (a v3 block's, a seamless one's), an I-frame's, which keeps them, and the
 * block's pyramid that takes them (never checked: the I-frame's was). */
static uint64_t pyramid_phases(const rpl_mem_stream *s, const rpl_mem_levels *p, int checked)
{
    return max64(max64(pyramid_phase(s, p, checked, TOPO_BUILT),
                       pyramid_phase(s, p, checked, TOPO_KEPT)),
                 pyramid_phase(s, p, 0, TOPO_GIVEN));
}

/* The triangle counts the decoder can bound while it reads a hierarchy: level k's by level
 * k - 1's (a derived triangle is a triangle of the level below), the read so far exact; or,
 * before anything of it is known, every level's by level 0's, T0. */
static void tris_by_previous(rpl_mem_levels *b, const rpl_mem_levels *h)
{
    *b = *h;
    for (uint32_t k = 1; k < h->nlevels; k++)
        b->ntris[k] = h->ntris[k - 1];
}

void rpl_mem_levels_tris_bound(rpl_mem_levels *b, const rpl_mem_levels *h, uint32_t T0)
{
    *b = *h;
    for (uint32_t k = 0; k < h->nlevels; k++)
        b->ntris[k] = T0;
}

uint64_t rpl_mem_peak(const rpl_mem_stream *s, const rpl_mem_levels *h, const rpl_mem_levels *blk)
{
    const uint64_t V = s->vertices;
    rpl_mem_levels b;
    /* MESH; HIER read; HIER's pyramid before the work and the model exist, then after */
    uint64_t peak = rpl_mem_decoder(s) + mesh_read(s);
    tris_by_previous(&b, h);
    peak = max64(peak, base(s) + hierarchy(&b) + hier_read_scratch(s));
    peak = max64(peak, base(s) + hierarchy(h) + 2 * A(12 * V) + pyramid_peak(h, 1, TOPO_KEPT, stream_shape(s)));
    peak = max64(peak, steady(s, h) + pyramid_phases(s, h, 0)); /* HIER's, checked already */
    if (blk) {
        /* a block hierarchy being read (own) or decoded (a transition from the current
         * one), as the decoder checks them (rpl_mem_reading, rpl_mem_transition), then its
         * pyramid; the previous block's pyramids are freed first */
        const uint64_t st = steady(s, h);
        rpl_mem_levels_tris_bound(&b, blk, h->ntris[0]);
        /* a block's zstd frame need not have HIER's window: the largest one */
        rpl_mem_stream sb = *s;
        if (sb.hier_form > RPL_MEM_HIER_LEAST)
            sb.hier_form = RPL_MEM_HIER_ANY;
        peak = max64(peak, st + hierarchy(&b) + hier_read_scratch(&sb));
        peak = max64(peak, rpl_mem_transition(s, h, blk, &b));
        peak = max64(peak, st + hierarchy(blk) + pyramid_phases(s, blk, 1));
    }
    return peak;
}

uint64_t rpl_mem_transition(const rpl_mem_stream *s, const rpl_mem_levels *h,
                            const rpl_mem_levels *from, const rpl_mem_levels *to)
{
    return steady(s, h) + (from ? hierarchy(from) : 0) + hierarchy(to) +
           transition_scratch(s->vertices, h->ntris[0]);
}

uint64_t rpl_mem_reading(const rpl_mem_stream *s, const rpl_mem_levels *r, int own,
                         const rpl_mem_levels *h, const rpl_mem_levels *whole)
{
    if (own)
        return steady(s, h) + hierarchy(r) + hier_read_scratch(s);
    uint64_t reading = base(s) + hierarchy(r) + hier_read_scratch(s);
    if (whole) /* the announced hierarchy, which the levels are checked against */
        return max64(reading, rpl_mem_peak(s, whole, NULL));
    if (r->nlevels < 2)
        return reading;
    /* the levels before the one being read are exact: the peak of a decode with them alone
     * is a lower bound of the final one */
    rpl_mem_levels done = *r;
    done.nlevels--;
    return max64(reading, rpl_mem_peak(s, &done, NULL));
}

void rpl_mem_levels_halving(rpl_mem_levels *l, uint32_t vertices, uint32_t triangles)
{
    uint32_t nv = vertices, nt = triangles, k = 0;
    for (;;) {
        l->nverts[k] = nv;
        l->ntris[k] = nt;
        k++;
        if (k == RPL_HIER_MAX_LEVELS || nv <= 1)
            break;
        nv = nv / 2 + nv % 2;
        nt = nt / 2 + nt % 2;
    }
    l->nlevels = k;
    l->sized = 0;
    for (uint32_t j = 0; j < k; j++)
        l->rodd[j] = 3 * (uint64_t)l->ntris[j] + (j + 1 < k ? l->nverts[j] - l->nverts[j + 1] : 0);
}

void rpl_mem_levels_announced(rpl_mem_levels *l, const rpl_sizes *s)
{
    memset(l, 0, sizeof *l);
    l->nlevels = s->nlevels;
    for (uint32_t k = 0; k < s->nlevels; k++) {
        l->nverts[k] = s->level[k].nverts;
        l->ntris[k] = s->level[k].ntris;
        l->rodd[k] = s->level[k].odd_ring;
    }
    rpl_mem_levels_promise(l, s);
}

void rpl_mem_levels_promise(rpl_mem_levels *l, const rpl_sizes *s)
{
    if (!s || !s->nlevels || s->nlevels != l->nlevels)
        return;
    l->sized = 1;
    for (uint32_t k = 0; k < s->nlevels; k++)
        l->sz[k] = s->level[k];
}

void rpl_mem_levels_of(rpl_mem_levels *l, const rpl_hierarchy *h)
{
    l->nlevels = h->nlevels;
    l->sized = 0;
    for (uint32_t k = 0; k < h->nlevels; k++) {
        const rpl_level *L = &h->levels[k];
        l->nverts[k] = L->nverts;
        l->ntris[k] = L->ntris;
        uint64_t r = 0;
        if (k + 1 < h->nlevels) {
            r = L->nverts - h->levels[k + 1].nverts;
            for (size_t i = 0; i < 3 * (size_t)L->ntris; i++)
                r += !rpl_hierarchy_is_even(h, k + 1, L->tris[i]);
        }
        l->rodd[k] = r;
    }
}
