/* The range-coded MESH payload: one walker for both sides (common/meshcode.h); the sections
 * are in meshcode_conn.c, meshcode_labels.c, meshcode_order.c and meshcode_uv.c. */
#include "common/meshcode_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- the whole payload ---------------------------------------------------------------- */

static void state_free(mc_state *s)
{
    rpl_mtrav_free(&s->t);
    rpl_free(s->mem, s->tid);
    rpl_free(s->mem, s->oid);
    rpl_free(s->mem, s->tsrc);
    rpl_free(s->mem, s->done);
    rpl_free(s->mem, s->shead);
    rpl_free(s->mem, s->snext);
    rpl_free(s->mem, s->label);
    rpl_free(s->mem, s->ocorner);
    rpl_free(s->mem, s->otris);
    rpl_free(s->mem, s->uvs);
    rpl_free(s->mem, s->tuv);
}

static void ctx_init(mc_ctx *cx)
{
    /* every member is an array of rpl_rc_prob or an rpl_rc_sctx (made of them) */
    rpl_rc_prob_init_array((rpl_rc_prob *)cx, sizeof *cx / sizeof(rpl_rc_prob));
}

/* Encoding: src must be what hd describes. */
static int src_matches(const rpl_mesh_head *hd, const rpl_mesh *src)
{
    const uint8_t f = hd->flags;
    if (src->nverts != hd->nverts || src->ntris != hd->ntris || (hd->ntris && !src->tris))
        return 0;
    for (size_t i = 0; i < 3 * (size_t)hd->ntris; i++)
        if (src->tris[i] >= hd->nverts)
            return 0;
    if (f & RPL_MESH_FLAG_UVS) {
        if (!src->tri_uvs || (src->nuvs && !src->uvs) || src->nuvs != hd->nuvs)
            return 0;
        for (size_t i = 0; i < 3 * (size_t)hd->ntris; i++)
            if (src->tri_uvs[i] >= hd->nuvs)
                return 0;
        for (size_t i = 0; i < 2 * (size_t)hd->nuvs; i++)
            if (!isfinite(src->uvs[i]))
                return 0;
    }
    if ((f & RPL_MESH_FLAG_POLYGONS) && (f & RPL_MESH_FLAG_ORDER) && !src->poly_start)
        return 0;
    return 1;
}

int rpl_meshcode(const rpl_rc_io *io, const rpl_mesh_head *hd, const rpl_mesh *src,
                 rpl_mem *mem, rpl_stream_mesh *out, rpl_diag *diag)
{
    if (!io || !hd || !out || (io->encoding && !src) || !rpl_mesh_flags_valid(hd->flags) ||
        !(hd->flags & RPL_MESH_FLAG_CODED))
        return RPL_ERR_INVALID_ARG;
    memset(out, 0, sizeof *out);
    out->mem = mem;
    if (!io->encoding)
        src = NULL;
    else if (!src_matches(hd, src))
        return RPL_ERR_INVALID_ARG;
    const uint8_t f = hd->flags;
    const uint32_t V = hd->nverts, T = hd->ntris;
    const size_t nc = 3 * (size_t)T;
    mc_state S;
    memset(&S, 0, sizeof S);
    mc_state *s = &S;
    s->io = io;
    s->hd = hd;
    s->src = src;
    s->diag = diag;
    s->mem = mem;
    s->cx = rpl_alloc(s->mem, sizeof *s->cx);
    int st = RPL_ERR_NOMEM;
    if (!s->cx || rpl_mtrav_init(&s->t, mem, V, T) < 0)
        goto done;
    ctx_init(s->cx);
    if (src) {
        s->tid = rpl_alloc(s->mem, sizeof(uint32_t) * (V ? V : 1));
        s->oid = rpl_alloc(s->mem, sizeof(uint32_t) * (V ? V : 1));
        s->tsrc = rpl_alloc(s->mem, sizeof(uint32_t) * (T ? T : 1));
        s->done = rpl_calloc(s->mem, T ? T : 1, 1);
        if (!s->tid || !s->oid || !s->tsrc || !s->done || mc_src_build(s) < 0)
            goto done;
        memset(s->tid, 0xff, sizeof(uint32_t) * (V ? V : 1));
    }
    if ((st = mc_code_traversal(s)) < 0)
        goto done;
    if ((f & RPL_MESH_FLAG_LABELS) && (st = mc_code_labels(s)) < 0)
        goto done;
    /* the stream's triangles: the input's order, or the traversal's in stream ids */
    s->otris = rpl_alloc(s->mem, sizeof(uint32_t) * (nc ? nc : 1));
    st = RPL_ERR_NOMEM;
    if (!s->otris)
        goto done;
    const int renum = (f & RPL_MESH_FLAG_RENUMBERED) != 0;
    if (f & RPL_MESH_FLAG_ORDER) {
        uint32_t *lt = rpl_alloc(s->mem, sizeof(uint32_t) * (nc ? nc : 1));
        s->ocorner = rpl_alloc(s->mem, sizeof(uint32_t) * (nc ? nc : 1));
        if (!lt || !s->ocorner) {
            rpl_free(s->mem, lt);
            goto done;
        }
        for (size_t c = 0; c < nc; c++)
            lt[c] = s->label[s->t.tris[c]];
        st = mc_code_order(s, lt);
        rpl_free(s->mem, lt);
        if (st < 0)
            goto done;
    } else {
        for (size_t c = 0; c < nc; c++)
            s->otris[c] = renum ? s->t.tris[c] : s->label[s->t.tris[c]];
    }
    if ((f & RPL_MESH_FLAG_UVS) && (st = mc_code_uvs(s)) < 0)
        goto done;
    uint8_t *pstart = NULL;
    if ((f & RPL_MESH_FLAG_POLYGONS) && (f & RPL_MESH_FLAG_ORDER)) {
        pstart = rpl_alloc(s->mem, T ? T : 1);
        st = RPL_ERR_NOMEM;
        if (!pstart || (st = mc_code_polygons(s, pstart)) < 0) {
            rpl_free(s->mem, pstart);
            goto done;
        }
    }
    /* hand the result over */
    rpl_mesh *m = &out->mesh;
    m->nverts = V;
    m->ntris = T;
    m->tris = s->otris;
    s->otris = NULL;
    m->poly_start = pstart;
    if (f & RPL_MESH_FLAG_POLYGONS) {
        m->npolys = hd->npolys;
        m->nfanned = hd->nfanned;
    } else {
        m->npolys = T;
    }
    if (f & RPL_MESH_FLAG_UVS) {
        m->nuvs = hd->nuvs;
        m->uv_decimals = s->uv_mode <= 9 ? (uint8_t)s->uv_mode : 0;
        m->uvs = s->uvs;
        s->uvs = NULL;
        if (s->ocorner) /* per stream corner */
            for (size_t c = 0; c < nc; c++)
                s->ocorner[c] = s->tuv[s->ocorner[c]];
        m->tri_uvs = s->ocorner ? s->ocorner : s->tuv;
        if (s->ocorner)
            s->ocorner = NULL;
        else
            s->tuv = NULL;
    }
    if (renum && (f & RPL_MESH_FLAG_LABELS)) {
        out->vertex_ids = s->label;
        s->label = NULL;
    } else if (renum && src) {
        out->vertex_ids = s->oid;
        s->oid = NULL;
    }
    out->flags = f;
    st = RPL_OK;
done:
    state_free(s);
    rpl_free(s->mem, s->cx);
    if (st < 0)
        rpl_stream_mesh_free(out);
    return st;
}

