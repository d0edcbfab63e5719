/* The read side of the multilevel hierarchy; common/hierarchy.h states the invariants.
 *
 * Every level above 0 is derived by one routine (derive_level) from the level below, its
 * parent labels and representative flags: the encoder's decimation and the decoder's HIER
 * payload (both through rpl_hierarchy_push_level), the adaptation's rebuilt hierarchies
 * (rpl_hierarchy_from_parents) and the compact form's reader (rpl_hierarchy_deserialize,
 * for tests and benchmarks) all go through it, so the level triangles, vid and rep cannot
 * differ between them.
 */
#include "common/hierarchy.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/bytes.h"
#include "common/diag.h"
#include "common/topology.h"

#define NONE UINT32_MAX
#define REP_BIT 0x80000000u

static uint32_t *alloc_u32(rpl_mem *m, size_t n)
{
    return rpl_alloc(m, (n ? n : 1) * sizeof(uint32_t));
}

static void level_free(rpl_mem *m, rpl_level *l)
{
    rpl_free(m, l->vid);
    rpl_free(m, l->tris);
    rpl_free(m, l->parent);
    rpl_free(m, l->rep);
    memset(l, 0, sizeof *l);
}

void rpl_hierarchy_free(rpl_hierarchy *h)
{
    if (!h)
        return;
    for (uint32_t k = 0; h->levels && k < h->nlevels; k++)
        level_free(h->mem, &h->levels[k]);
    rpl_free(h->mem, h->levels);
    memset(h, 0, sizeof *h);
}

static int tri_degenerate(const uint32_t *t)
{
    return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

int rpl_hierarchy_init(rpl_hierarchy *h, rpl_mem *mem, const uint32_t *tris0, uint32_t ntris0,
                       uint32_t nverts0)
{
    if (!h)
        return RPL_ERR_INVALID_ARG;
    memset(h, 0, sizeof *h);
    h->mem = mem;
    if (ntris0 && !tris0)
        return RPL_ERR_INVALID_ARG;
    uint32_t nt = 0;
    for (size_t s = 0; s < ntris0; s++) {
        const uint32_t *t = tris0 + 3 * s;
        if (t[0] >= nverts0 || t[1] >= nverts0 || t[2] >= nverts0)
            return RPL_ERR_RANGE;
        nt += !tri_degenerate(t);
    }
    h->levels = rpl_calloc(mem, 1, sizeof *h->levels);
    if (!h->levels)
        return RPL_ERR_NOMEM;
    h->nlevels = 1;
    rpl_level *l = &h->levels[0];
    l->nverts = nverts0;
    l->ntris = nt;
    l->vid = alloc_u32(mem, nverts0);
    l->tris = alloc_u32(mem, 3 * (size_t)nt);
    if (!l->vid || !l->tris) {
        rpl_hierarchy_free(h);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t v = 0; v < nverts0; v++)
        l->vid[v] = v;
    uint32_t *o = l->tris;
    for (size_t s = 0; s < ntris0; s++) {
        const uint32_t *t = tris0 + 3 * s;
        if (!tri_degenerate(t)) {
            memcpy(o, t, 3 * sizeof *o);
            o += 3;
        }
    }
    return RPL_OK;
}

/* How derive_level reports errors: from the compact form (byte offsets of the parents known,
 * labels must be canonical and < nexpect) or from arrays (labels < the fine level's size). */
typedef struct derive_ctx {
    int64_t byte0;    /* byte offset of the fine level's first parent, or -1 */
    uint32_t nexpect; /* compact form: the declared size of the coarse level */
} derive_ctx;

static int64_t byte_of(const derive_ctx *c, uint32_t x)
{
    return c->byte0 < 0 ? -1 : c->byte0 + 4 * (int64_t)x;
}

/* "byte N: " when the place has a byte, else "": the messages' optional prefix. */
static const char *byte_prefix(char buf[32], int64_t byte)
{
    buf[0] = '\0';
    if (byte >= 0)
        snprintf(buf, 32, "byte %lld: ", (long long)byte);
    return buf;
}

/* Derives the coarse level c (index k) from the fine level f (index k-1) and the labels
 * lab[x] / flags isrep[x] of f's vertices, its arrays from m. On success fills *parent_out
 * (the renumbered parent array of f) and c; on failure leaves both untouched. Labels must be
 * < f->nverts (or < ctx->nexpect and canonical when ctx->nexpect != NONE). */
static int derive_level(rpl_mem *m, const rpl_level *f, uint32_t k, const uint32_t *lab,
                        const uint8_t *isrep, const derive_ctx *ctx, uint32_t **parent_out,
                        rpl_level *c, rpl_diag *diag)
{
    uint32_t nf = f->nverts, range = ctx->nexpect != NONE ? ctx->nexpect : nf;
    uint32_t *repof = alloc_u32(m, range), *parent = alloc_u32(m, nf);
    int st = RPL_OK;
    if (!repof || !parent) {
        st = RPL_ERR_NOMEM;
        goto fail;
    }
    memset(repof, 0xFF, (size_t)range * sizeof *repof);
    /* Pass 1: labels in range, at most one representative per label. */
    uint32_t nc = 0;
    char pre[32];
    for (uint32_t x = 0; x < nf; x++) {
        uint32_t L = lab[x];
        rpl_place at = {-1, -1, byte_of(ctx, x), -1, x};
        if (L >= range) {
            st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                          "hierarchy: %slevel %u vertex %u: parent %u out of range "
                          "(%s %u)",
                          byte_prefix(pre, at.byte), k - 1, x, L,
                          ctx->nexpect != NONE ? "the declared size of the next level is"
                                               : "labels must be below the level size", range);
            goto fail;
        }
        if (!isrep[x])
            continue;
        if (repof[L] != NONE) {
            st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                          "hierarchy: %slevel %u vertex %u: second representative of "
                          "cluster %u (the first is vertex %u)",
                          byte_prefix(pre, at.byte), k - 1, x, L, repof[L]);
            goto fail;
        }
        /* Representatives come in increasing x = increasing vid: canonical numbering gives
         * the i-th one the label i. */
        if (ctx->nexpect != NONE && L != nc) {
            st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                          "hierarchy: %slevel %u vertex %u: representative of cluster "
                          "%u where the canonical numbering expects cluster %u",
                          byte_prefix(pre, at.byte), k - 1, x, L, nc);
            goto fail;
        }
        repof[L] = x;
        nc++;
    }
    /* Pass 2: every member's cluster has a representative (so every label in use does). */
    for (uint32_t x = 0; x < nf; x++) {
        if (repof[lab[x]] == NONE) {
            rpl_place at = {-1, -1, byte_of(ctx, x), -1, x};
            st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                          "hierarchy: %slevel %u vertex %u: cluster %u has no "
                          "representative",
                          byte_prefix(pre, at.byte), k - 1, x, lab[x]);
            goto fail;
        }
    }
    if (ctx->nexpect != NONE && nc != ctx->nexpect) {
        /* labels < nexpect, canonical and each with a representative: nc < nexpect means the
         * labels nc .. nexpect-1 have no member */
        rpl_place at = {-1, -1, byte_of(ctx, nf), -1, -1};
        st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                      "hierarchy: level %u declares %u vertices but has %u clusters", k,
                      ctx->nexpect, nc);
        goto fail;
    }
    /* Renumber by representative: repof[L] becomes the new index of label L. */
    uint32_t *newid = repof; /* reuse: labels map to new ids in representative order */
    {
        uint32_t i = 0;
        uint32_t *order = alloc_u32(m, nc);
        if (!order) {
            st = RPL_ERR_NOMEM;
            goto fail;
        }
        for (uint32_t x = 0; x < nf; x++)
            if (isrep[x])
                order[i++] = x;
        for (uint32_t j = 0; j < nc; j++)
            newid[lab[order[j]]] = j;
        c->nverts = nc;
        c->vid = alloc_u32(m, nc);
        c->rep = order;
        if (!c->vid) {
            st = RPL_ERR_NOMEM;
            goto fail_c;
        }
        for (uint32_t j = 0; j < nc; j++)
            c->vid[j] = f->vid[order[j]];
    }
    for (uint32_t x = 0; x < nf; x++)
        parent[x] = newid[lab[x]];
    /* Triangles: those whose three corners fall in three clusters, in order. */
    uint32_t nt = 0;
    for (size_t s = 0; s < f->ntris; s++) {
        const uint32_t *t = f->tris + 3 * s;
        uint32_t a = parent[t[0]], b = parent[t[1]], d = parent[t[2]];
        nt += a != b && b != d && a != d;
    }
    c->ntris = nt;
    c->tris = alloc_u32(m, 3 * (size_t)nt);
    c->parent = NULL;
    if (!c->tris) {
        st = RPL_ERR_NOMEM;
        goto fail_c;
    }
    uint32_t *o = c->tris;
    for (size_t s = 0; s < f->ntris; s++) {
        const uint32_t *t = f->tris + 3 * s;
        uint32_t a = parent[t[0]], b = parent[t[1]], d = parent[t[2]];
        if (a != b && b != d && a != d) {
            o[0] = a;
            o[1] = b;
            o[2] = d;
            o += 3;
        }
    }
    rpl_free(m, repof);
    *parent_out = parent;
    return RPL_OK;

fail_c:
    level_free(m, c);
fail:
    rpl_free(m, repof);
    rpl_free(m, parent);
    return st;
}

/* push_level with a derive context. */
static int push_level_ctx(rpl_hierarchy *h, const uint32_t *lab, const uint8_t *isrep,
                          const derive_ctx *ctx, rpl_diag *diag)
{
    rpl_level *grown = rpl_realloc(h->mem, h->levels, ((size_t)h->nlevels + 1) * sizeof *grown);
    if (!grown)
        return RPL_ERR_NOMEM;
    h->levels = grown;
    rpl_level c;
    memset(&c, 0, sizeof c);
    uint32_t *parent = NULL;
    int st = derive_level(h->mem, &h->levels[h->nlevels - 1], h->nlevels, lab, isrep, ctx,
                          &parent, &c, diag);
    if (st)
        return st;
    h->levels[h->nlevels - 1].parent = parent;
    h->levels[h->nlevels] = c;
    h->nlevels++;
    return RPL_OK;
}

int rpl_hierarchy_push_level(rpl_hierarchy *h, const uint32_t *parent, const uint8_t *is_rep,
                             rpl_diag *diag)
{
    if (!h || !h->nlevels || !h->levels || h->levels[h->nlevels - 1].parent ||
        (h->levels[h->nlevels - 1].nverts && (!parent || !is_rep)))
        return RPL_ERR_INVALID_ARG;
    derive_ctx ctx = {-1, NONE};
    return push_level_ctx(h, parent, is_rep, &ctx, diag);
}

int rpl_hierarchy_from_parents(rpl_hierarchy *h, rpl_mem *mem, const uint32_t *tris0, uint32_t ntris0,
                               uint32_t nverts0, uint32_t nlevels, const uint32_t *const *parents,
                               const uint8_t *const *is_rep, rpl_diag *diag)
{
    if (!h)
        return RPL_ERR_INVALID_ARG;
    memset(h, 0, sizeof *h);
    if (nlevels < 1 || (nlevels > 1 && (!parents || !is_rep)))
        return RPL_ERR_INVALID_ARG;
    int st = rpl_hierarchy_init(h, mem, tris0, ntris0, nverts0);
    if (st)
        return st;
    for (uint32_t k = 1; k < nlevels; k++) {
        st = rpl_hierarchy_push_level(h, parents[k - 1], is_rep[k - 1], diag);
        if (st) {
            rpl_hierarchy_free(h);
            return st;
        }
    }
    return RPL_OK;
}

/* ---- validation ---------------------------------------------------------------------- */

#define VFAIL(...) rpl_fail(diag, RPL_ERR_FORMAT, RPL_NOWHERE, __VA_ARGS__)

/* A failure that names a vertex of level k (diag->vertex). */
static int vfail_at(rpl_diag *diag, uint32_t vertex, const char *fmt, ...) RPL_PRINTF(3, 4);

static int vfail_at(rpl_diag *diag, uint32_t vertex, const char *fmt, ...)
{
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    rpl_place at = RPL_NOWHERE;
    at.vertex = vertex;
    return rpl_fail(diag, RPL_ERR_FORMAT, at, "%s", msg);
}

/* The structural invariants of one level (k >= 1 also against level k-1). */
static int validate_arrays(const rpl_hierarchy *h, uint32_t k, rpl_diag *diag)
{
    const rpl_level *l = &h->levels[k];
    uint32_t n0 = h->levels[0].nverts, last = h->nlevels - 1;
    if (l->nverts && !l->vid)
        return VFAIL("hierarchy: level %u has no vid array", k);
    if (l->ntris && !l->tris)
        return VFAIL("hierarchy: level %u has no triangle array", k);
    if ((k < last) != (l->parent != NULL))
        return VFAIL("hierarchy: level %u %s a parent array", k, k < last ? "lacks" : "has");
    if ((k > 0) != (l->rep != NULL))
        return VFAIL("hierarchy: level %u %s a rep array", k, k > 0 ? "lacks" : "has");
    for (uint32_t u = 0; u < l->nverts; u++) {
        if (k == 0 ? l->vid[u] != u : l->vid[u] >= n0)
            return vfail_at(diag, u, "hierarchy: level %u vertex %u: vid %u is not %s", k, u,
                            l->vid[u], k == 0 ? "the identity" : "an input vertex");
        if (u && l->vid[u] <= l->vid[u - 1])
            return vfail_at(diag, u, "hierarchy: level %u vertex %u: vid %u does not increase",
                            k, u, l->vid[u]);
    }
    for (uint32_t s = 0; s < l->ntris; s++) {
        const uint32_t *t = l->tris + 3 * (size_t)s;
        if (t[0] >= l->nverts || t[1] >= l->nverts || t[2] >= l->nverts)
            return VFAIL("hierarchy: level %u triangle %u: index out of range", k, s);
        if (tri_degenerate(t))
            return VFAIL("hierarchy: level %u triangle %u is degenerate", k, s);
    }
    if (k == 0)
        return RPL_OK;
    const rpl_level *f = &h->levels[k - 1];
    if (l->nverts >= f->nverts)
        return VFAIL("hierarchy: level %u has %u vertices, not fewer than level %u's %u", k,
                     l->nverts, k - 1, f->nverts);
    for (uint32_t x = 0; x < f->nverts; x++)
        if (f->parent[x] >= l->nverts)
            return vfail_at(diag, x, "hierarchy: level %u vertex %u: parent %u out of range",
                            k - 1, x, f->parent[x]);
    for (uint32_t u = 0; u < l->nverts; u++) {
        uint32_t r = l->rep[u];
        if (r >= f->nverts || f->parent[r] != u || f->vid[r] != l->vid[u])
            return vfail_at(diag, u, "hierarchy: level %u vertex %u: rep %u is not a member "
                            "with its original index", k, u, r);
    }
    /* Triangles: exactly the derived ones, in order. */
    uint32_t j = 0;
    for (size_t s = 0; s < f->ntris; s++) {
        const uint32_t *t = f->tris + 3 * s;
        uint32_t a = f->parent[t[0]], b = f->parent[t[1]], d = f->parent[t[2]];
        if (a == b || b == d || a == d)
            continue;
        const uint32_t *c = l->tris + 3 * (size_t)j;
        if (j >= l->ntris || c[0] != a || c[1] != b || c[2] != d)
            return VFAIL("hierarchy: level %u triangle %u is not the one derived from level "
                         "%u triangle %zu", k, j, k - 1, s);
        j++;
    }
    if (j != l->ntris)
        return VFAIL("hierarchy: level %u has %u triangles, %u derived from level %u", k,
                     l->ntris, j, k - 1);
    return RPL_OK;
}

int rpl_hierarchy_check_structure(const rpl_hierarchy *h, rpl_diag *diag)
{
    if (!h || !h->nlevels || !h->levels)
        return VFAIL("hierarchy: no levels");
    for (uint32_t k = 0; k < h->nlevels; k++)
        RPL_TRY(validate_arrays(h, k, diag));
    return RPL_OK;
}

#define SPECIAL (RPL_VF_NONMANIFOLD | RPL_VF_UNREFERENCED)

int rpl_hierarchy_ref_init(rpl_hierarchy_ref *r, rpl_mem *mem, const rpl_hierarchy *h,
                           const rpl_topology *t0)
{
    memset(r, 0, sizeof *r);
    r->mem = mem;
    const uint32_t n = h->levels[0].nverts;
    r->special = rpl_alloc(mem, n ? n : 1);
    if (!r->special)
        return RPL_ERR_NOMEM;
    for (uint32_t v = 0; v < n; v++)
        r->special[v] = t0->vflags[v] & SPECIAL;
    r->report = t0->report;
    return RPL_OK;
}

void rpl_hierarchy_ref_free(rpl_hierarchy_ref *r)
{
    if (!r)
        return;
    rpl_free(r->mem, r->special);
    memset(r, 0, sizeof *r);
}

/* What flag f (a level vertex's) says that the input's g does not. */
static const char *special_mismatch(uint8_t f, uint8_t g)
{
    if ((f ^ g) & RPL_VF_NONMANIFOLD)
        return f & RPL_VF_NONMANIFOLD ? "non-manifold, its input is not"
                                      : "manifold, its input is not";
    return f & RPL_VF_UNREFERENCED ? "unreferenced, its input is not"
                                   : "referenced, its input is not";
}

int rpl_hierarchy_check_level(const rpl_hierarchy *h, uint32_t k, const rpl_topology *t,
                              const rpl_hierarchy_ref *r, rpl_diag *diag)
{
    const rpl_level *l = &h->levels[k];
    /* Checks that name a vertex come first. Level k's vertices are special exactly where
     * their inputs are; and no special vertex is odd at step k + 1. By induction over the
     * levels every special input vertex then survives to every level, so the special sets,
     * and with them the report's non-manifold and unreferenced counts, are level 0's. */
    if (k > 0)
        for (uint32_t u = 0; u < l->nverts; u++) {
            uint8_t f = t->vflags[u] & SPECIAL, g = r->special[l->vid[u]];
            if (f != g)
                return vfail_at(diag, u, "hierarchy: level %u vertex %u (input vertex %u) is %s",
                                k, u, l->vid[u], special_mismatch(f, g));
        }
    if (k + 1 < h->nlevels)
        for (uint32_t x = 0; x < l->nverts; x++) {
            uint8_t g = r->special[l->vid[x]];
            if (g && !rpl_hierarchy_is_even(h, k + 1, x))
                return vfail_at(diag, x, "hierarchy: level %u vertex %u (input vertex %u) is "
                                "odd, but it is %s in the input, so it must survive to the "
                                "coarsest level", k, x, l->vid[x],
                                g & RPL_VF_NONMANIFOLD ? "non-manifold" : "unreferenced");
        }
    if (k == 0)
        return RPL_OK;
    const rpl_mesh_report *p = &t->report, *p0 = &r->report;
    if (p->euler != p0->euler)
        return VFAIL("hierarchy: level %u has Euler characteristic %lld, level 0 %lld", k,
                     (long long)p->euler, (long long)p0->euler);
    if (p->boundary_loops != p0->boundary_loops)
        return VFAIL("hierarchy: level %u has %u boundary loops, level 0 %u", k,
                     p->boundary_loops, p0->boundary_loops);
    if (p->components != p0->components)
        return VFAIL("hierarchy: level %u has %u components, level 0 %u", k, p->components,
                     p0->components);
    return RPL_OK;
}

/* A topology build's failure on level k: out of memory passes; anything else is the
 * hierarchy's (its arrays passed the structural checks, so it cannot be). */
static int topology_failed(int st, uint32_t k, rpl_diag *diag)
{
    return st == RPL_ERR_NOMEM ? st : VFAIL("hierarchy: level %u topology failed (%d)", k, st);
}

int rpl_hierarchy_validate(const rpl_hierarchy *h, rpl_diag *diag)
{
    RPL_TRY(rpl_hierarchy_check_structure(h, diag));
    rpl_hierarchy_ref ref;
    memset(&ref, 0, sizeof ref);
    int st = RPL_OK;
    for (uint32_t k = 0; k < h->nlevels && !st; k++) {
        const rpl_level *l = &h->levels[k];
        rpl_topology t;
        st = rpl_topology_build(&t, h->mem, l->tris, l->ntris, l->nverts, NULL);
        if (st) {
            st = topology_failed(st, k, diag);
            break;
        }
        if (k == 0)
            st = rpl_hierarchy_ref_init(&ref, h->mem, h, &t);
        if (!st)
            st = rpl_hierarchy_check_level(h, k, &t, &ref, diag);
        rpl_topology_free(&t);
    }
    rpl_hierarchy_ref_free(&ref);
    return st;
}

/* ---- compact form (hierarchy.h: the canonical description that tests and benchmarks
 * compare and size; the stream codes the same canonical parents in the HIER payload,
 * common/payload_hier.h, not this form) ----------------------------------------------- */

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

int rpl_hierarchy_serialize(const rpl_hierarchy *h, uint8_t **out, size_t *size)
{
    if (!h || !out || !size || !h->nlevels || !h->levels)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    size_t n = 4;
    for (uint32_t k = 1; k < h->nlevels; k++) {
        if (h->levels[k].nverts > 0x7FFFFFFFu)
            return RPL_ERR_LIMIT;
        if (!h->levels[k - 1].parent || !h->levels[k].rep)
            return RPL_ERR_INVALID_ARG;
        n += 4 + 4 * (size_t)h->levels[k - 1].nverts;
    }
    uint8_t *b = malloc(n);
    if (!b)
        return RPL_ERR_NOMEM;
    uint8_t *p = b;
    put_u32(p, h->nlevels);
    p += 4;
    for (uint32_t k = 1; k < h->nlevels; k++) {
        const rpl_level *f = &h->levels[k - 1], *c = &h->levels[k];
        put_u32(p, c->nverts);
        p += 4;
        for (uint32_t x = 0; x < f->nverts; x++, p += 4) {
            uint32_t u = f->parent[x];
            put_u32(p, u | (u < c->nverts && c->rep[u] == x ? REP_BIT : 0));
        }
    }
    *out = b;
    *size = n;
    return RPL_OK;
}

int rpl_hierarchy_deserialize(rpl_hierarchy *h, rpl_mem *mem, const uint8_t *buf, size_t size,
                              const uint32_t *tris0, uint32_t ntris0, uint32_t nverts0,
                              rpl_diag *diag)
{
    if (!h)
        return RPL_ERR_INVALID_ARG;
    memset(h, 0, sizeof *h);
    if (!buf && size)
        return RPL_ERR_INVALID_ARG;
    if (size < 4) {
        rpl_place at = {-1, -1, (int64_t)size, -1, -1};
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "hierarchy: byte %zu: truncated: the level count needs 4 bytes, %zu "
                        "present", size, size);
    }
    uint32_t nlevels = rpl_load_le32(buf);
    if (nlevels < 1) {
        rpl_place at = {-1, -1, 0, -1, -1};
        return rpl_fail(diag, RPL_ERR_FORMAT, at, "hierarchy: byte 0: level count 0");
    }
    /* Every step takes at least 4 bytes, and a step from a level of n vertices 4 + 4n: so
     * nlevels is bounded by the size before anything is allocated. */
    if ((size_t)(nlevels - 1) > (size - 4) / 4) {
        rpl_place at = {-1, -1, (int64_t)size, -1, -1};
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "hierarchy: byte %zu: truncated: %u levels announced, the %zu bytes "
                        "cannot hold them", size, nlevels, size);
    }
    int st = rpl_hierarchy_init(h, mem, tris0, ntris0, nverts0);
    if (st)
        return st;
    uint32_t *lab = NULL;
    uint8_t *isrep = NULL;
    size_t pos = 4;
    for (uint32_t k = 1; k < nlevels; k++) {
        uint32_t nf = h->levels[k - 1].nverts;
        if (size - pos < 4) {
            rpl_place at = {-1, -1, (int64_t)size, -1, -1};
            st = rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                          "hierarchy: byte %zu: truncated: level %u's vertex count missing",
                          size, k);
            break;
        }
        uint32_t nc = rpl_load_le32(buf + pos);
        if (nc >= nf || nc == 0) {
            rpl_place at = {-1, -1, (int64_t)pos, -1, -1};
            st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                          "hierarchy: byte %zu: level %u has %u vertices; a level needs at "
                          "least 1 and fewer than level %u's %u", pos, k, nc, k - 1, nf);
            break;
        }
        pos += 4;
        if ((size - pos) / 4 < nf) {
            rpl_place at = {-1, -1, (int64_t)size, -1, -1};
            st = rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                          "hierarchy: byte %zu: truncated: level %u's %u parents need %zu "
                          "bytes from byte %zu", size, k - 1, nf, 4 * (size_t)nf, pos);
            break;
        }
        /* Level sizes decrease, so the first step's arrays are the largest: allocate once. */
        if (!lab) {
            lab = alloc_u32(mem, nf);
            isrep = rpl_alloc(mem, nf ? nf : 1);
            if (!lab || !isrep) {
                st = RPL_ERR_NOMEM;
                break;
            }
        }
        for (uint32_t x = 0; x < nf; x++) {
            uint32_t w = rpl_load_le32(buf + pos + 4 * (size_t)x);
            lab[x] = w & ~REP_BIT;
            isrep[x] = (w & REP_BIT) != 0;
        }
        derive_ctx ctx = {(int64_t)pos, nc};
        st = push_level_ctx(h, lab, isrep, &ctx, diag);
        if (st)
            break;
        pos += 4 * (size_t)nf;
    }
    if (!st && pos != size) {
        rpl_place at = {-1, -1, (int64_t)pos, -1, -1};
        st = rpl_fail(diag, RPL_ERR_FORMAT, at,
                      "hierarchy: byte %zu: %zu trailing bytes after the last level", pos,
                      size - pos);
    }
    rpl_free(mem, lab);
    rpl_free(mem, isrep);
    if (st)
        rpl_hierarchy_free(h);
    return st;
}

/* ---- comparison --------------------------------------------------------------------- */

static int same_u32(const uint32_t *a, const uint32_t *b, size_t n)
{
    if (!a || !b)
        return a == b || n == 0;
    return n == 0 || memcmp(a, b, n * sizeof *a) == 0;
}

int rpl_hierarchy_equal(const rpl_hierarchy *a, const rpl_hierarchy *b)
{
    if (!a || !b)
        return a == b;
    if (a->nlevels != b->nlevels)
        return 0;
    for (uint32_t k = 0; k < a->nlevels; k++) {
        const rpl_level *x = &a->levels[k], *y = &b->levels[k];
        if (x->nverts != y->nverts || x->ntris != y->ntris)
            return 0;
        if (!x->parent != !y->parent || !x->rep != !y->rep)
            return 0;
        if (!same_u32(x->vid, y->vid, x->nverts) ||
            !same_u32(x->tris, y->tris, 3 * (size_t)x->ntris))
            return 0;
        if (x->parent && !same_u32(x->parent, y->parent, x->nverts))
            return 0;
        if (x->rep && !same_u32(x->rep, y->rep, x->nverts))
            return 0;
    }
    return 1;
}

/* A copy of n entries of src, or NULL for a NULL src (*ok cleared when allocation fails). */
static uint32_t *dup_u32(rpl_mem *m, const uint32_t *src, size_t n, int *ok)
{
    if (!src)
        return NULL;
    uint32_t *d = alloc_u32(m, n);
    if (!d) {
        *ok = 0;
        return NULL;
    }
    memcpy(d, src, n * sizeof *d);
    return d;
}

int rpl_hierarchy_copy(rpl_hierarchy *dst, rpl_mem *mem, const rpl_hierarchy *src)
{
    if (!dst || !src)
        return RPL_ERR_INVALID_ARG;
    memset(dst, 0, sizeof *dst);
    dst->mem = mem;
    dst->levels = rpl_calloc(mem, src->nlevels ? src->nlevels : 1, sizeof *dst->levels);
    if (!dst->levels)
        return RPL_ERR_NOMEM;
    dst->nlevels = src->nlevels;
    int ok = 1;
    for (uint32_t k = 0; k < src->nlevels && ok; k++) {
        const rpl_level *s = &src->levels[k];
        rpl_level *d = &dst->levels[k];
        d->nverts = s->nverts;
        d->ntris = s->ntris;
        d->vid = dup_u32(mem, s->vid, s->nverts, &ok);
        d->tris = dup_u32(mem, s->tris, 3 * (size_t)s->ntris, &ok);
        d->parent = dup_u32(mem, s->parent, s->nverts, &ok);
        d->rep = dup_u32(mem, s->rep, s->nverts, &ok);
    }
    if (!ok) {
        rpl_hierarchy_free(dst);
        return RPL_ERR_NOMEM;
    }
    return RPL_OK;
}
