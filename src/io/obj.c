/* The OBJ text parser; see obj.h. One pass over the buffer, line by line; arrays grow
 * geometrically, so memory follows what the file really holds and no count is trusted. */
#include "io/obj.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "io/file.h"
#include "io/number.h"

typedef struct corner {
    uint32_t v, vt;
    int has_vt;
} corner;

typedef struct parser {
    const char *name;
    int64_t frame; /* -1: not part of a sequence */
    rpl_diag *diag;
    uint32_t max_v, max_t;
    uint64_t max_vt;
    int64_t line;
    const char *ls; /* start of the current line, for columns */

    /* frame mode: ref is the first file of the sequence, positions go to out */
    const rpl_obj *ref;
    const char *ref_name;
    float *out;

    float *v;
    size_t cap_v;
    uint32_t nv;
    float *vt;
    size_t cap_vt;
    uint32_t nvt;
    uint32_t *tris, *tuv;
    uint8_t *pstart;
    size_t cap_t;
    uint32_t nt;
    int all_uv; /* every corner so far had a vt: tuv is being filled */
    uint32_t npolys, nfanned;
    uint32_t statements;

    /* The largest positive index beyond what was defined when it was read, and where: OBJ
     * lets a face name vertices that come later, so those are checked at the end. */
    int64_t fwd[2];
    int64_t fwd_line[2], fwd_col[2];
} parser;

enum { K_V = 0, K_VT = 1 };
static const char *const kind_name[2] = {"vertex", "texture coordinate"};
static const char *const kind_plural[2] = {"vertices", "texture coordinates"};

/* "name:line:col: what (frame F)": every message starts with the place. */
static int perr(parser *P, int code, int64_t line, const char *at, int64_t vertex,
                const char *fmt, ...) RPL_PRINTF(6, 7);
static int perr(parser *P, int code, int64_t line, const char *at, int64_t vertex,
                const char *fmt, ...)
{
    char what[400];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    char fr[40] = "";
    if (P->frame >= 0)
        snprintf(fr, sizeof fr, " (frame %lld)", (long long)P->frame);
    rpl_place pl = RPL_NOWHERE;
    pl.line = line;
    pl.frame = P->frame;
    pl.vertex = vertex;
    if (at) {
        pl.column = (int64_t)(at - P->ls) + 1;
        return rpl_fail(P->diag, code, pl, "%s:%lld:%lld: %s%s", P->name, (long long)line,
                        (long long)pl.column, what, fr);
    }
    return rpl_fail(P->diag, code, pl, "%s:%lld: %s%s", P->name, (long long)line, what, fr);
}

static int nomem(parser *P)
{
    return perr(P, RPL_ERR_NOMEM, P->line, NULL, -1, "out of memory");
}

/* Returns p grown to hold at least need elements of elem bytes (doubling), or NULL when
 * out of memory (p is then still valid and *cap unchanged). */
static void *grow(void *p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap)
        return p;
    size_t nc = *cap ? *cap : 1024, bytes;
    while (nc < need) {
        if (nc > SIZE_MAX / 2)
            return NULL;
        nc *= 2;
    }
    if (rpl_mul_overflow(nc, elem, &bytes))
        return NULL;
    void *q = realloc(p, bytes);
    if (q)
        *cap = nc;
    return q;
}

/* p reallocated to count elements of elem bytes, or NULL (p still valid). */
static void *resize(void *p, size_t count, size_t elem)
{
    size_t bytes;
    if (rpl_mul_overflow(count, elem, &bytes))
        return NULL;
    return realloc(p, bytes);
}

static inline int is_blank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static inline const char *skip_blank(const char *p, const char *e)
{
    while (p < e && is_blank(*p))
        p++;
    return p;
}

static inline const char *tok_end(const char *p, const char *e)
{
    while (p < e && !is_blank(*p))
        p++;
    return p;
}

/* Reads n floats of a "v"/"vt" statement; fewer than need is an error, n - need optional
 * ones default to 0, and anything after n numbers (w, vertex colours) is ignored. */
static int read_coords(parser *P, const char *p, const char *e, const char *kw, int kind,
                       float *c, int need, int n)
{
    static const char axis[] = "xyz";
    static const char uvw[] = "uvw";
    const char *names = kind == K_V ? axis : uvw;
    uint32_t index = kind == K_V ? P->nv : P->nvt;
    int64_t vx = kind == K_V ? (int64_t)index : -1; /* only positions are vertices */
    for (int i = 0; i < n; i++) {
        p = skip_blank(p, e);
        if (p == e) {
            if (i < need)
                return perr(P, RPL_ERR_FORMAT, P->line, kw, vx,
                            "'%s' needs %d coordinate%s, found %d", kind == K_V ? "v" : "vt",
                            need, need > 1 ? "s (x y z)" : " (u [v])", i);
            c[i] = 0.0f;
            continue;
        }
        const char *te = tok_end(p, e);
        int r = rpl_parse_float(p, (size_t)(te - p), &c[i]);
        if (r != RPL_NUM_OK) {
            char q[48];
            rpl_quote_token(q, p, (size_t)(te - p));
            if (r == RPL_NUM_NONFINITE)
                return perr(P, RPL_ERR_NONFINITE, P->line, p, vx,
                            "coordinate %c of %s %u is not finite ('%s')", names[i],
                            kind_name[kind], index, q);
            return perr(P, RPL_ERR_FORMAT, P->line, p, vx,
                        "expected a number for coordinate %c of %s %u, found '%s'", names[i],
                        kind_name[kind], index, q);
        }
        p = te;
    }
    return RPL_OK;
}

static int parse_v(parser *P, const char *p, const char *e, const char *kw)
{
    float c[3];
    RPL_TRY(read_coords(P, p, e, kw, K_V, c, 3, 3));
    if (P->ref) {
        if (P->nv >= P->ref->mesh.nverts)
            return perr(P, RPL_ERR_MISMATCH, P->line, kw, P->nv,
                        "more vertices than the first file of the sequence (%s has %u)",
                        P->ref_name, P->ref->mesh.nverts);
        memcpy(P->out + 3 * (size_t)P->nv, c, sizeof c);
    } else {
        if (P->nv >= P->max_v)
            return perr(P, RPL_ERR_LIMIT, P->line, kw, P->nv,
                        "more than %u vertices (limit max_vertices)", P->max_v);
        float *nv = grow(P->v, &P->cap_v, 3 * ((size_t)P->nv + 1), sizeof(float));
        if (!nv)
            return nomem(P);
        P->v = nv;
        memcpy(P->v + 3 * (size_t)P->nv, c, sizeof c);
    }
    P->nv++;
    return RPL_OK;
}

static int parse_vt(parser *P, const char *p, const char *e, const char *kw)
{
    float c[2];
    RPL_TRY(read_coords(P, p, e, kw, K_VT, c, 1, 2));
    if (P->nvt >= P->max_vt)
        return perr(P, RPL_ERR_LIMIT, P->line, kw, -1,
                    "more than %llu texture coordinates (limit: 3 * max_triangles)",
                    (unsigned long long)P->max_vt);
    if (!P->ref) {
        float *nvt = grow(P->vt, &P->cap_vt, 2 * ((size_t)P->nvt + 1), sizeof(float));
        if (!nvt)
            return nomem(P);
        P->vt = nvt;
        memcpy(P->vt + 2 * (size_t)P->nvt, c, sizeof c);
    }
    P->nvt++;
    return RPL_OK;
}

/* A signed decimal integer, saturated far beyond any valid index. */
static const char *read_int(const char *p, const char *e, int64_t *out)
{
    int neg = 0;
    if (p < e && (*p == '-' || *p == '+'))
        neg = *p++ == '-';
    const char *start = p;
    int64_t v = 0;
    for (; p < e && *p >= '0' && *p <= '9'; p++)
        if (v < INT64_C(1) << 40)
            v = 10 * v + (*p - '0');
    if (p == start)
        return NULL;
    *out = neg ? -v : v;
    return p;
}

/* Turns a 1-based or negative (relative) index into a 0-based one. */
static int resolve(parser *P, int kind, int64_t raw, const char *at, uint32_t *out)
{
    uint32_t count = kind == K_V ? P->nv : P->nvt;
    if (raw == 0)
        return perr(P, RPL_ERR_RANGE, P->line, at, -1,
                    "%s index 0 is invalid: OBJ indices start at 1 (or count back from -1)",
                    kind_name[kind]);
    if (raw < 0) {
        if (-raw > (int64_t)count)
            return perr(P, RPL_ERR_RANGE, P->line, at, -1,
                        "%s index %lld out of range: %u %s defined before this line (valid "
                        "1..%u or -%u..-1)",
                        kind_name[kind], (long long)raw, count, kind_plural[kind], count,
                        count);
        *out = (uint32_t)((int64_t)count + raw);
        return RPL_OK;
    }
    if (raw > (int64_t)UINT32_MAX)
        return perr(P, RPL_ERR_RANGE, P->line, at, -1,
                    "%s index %lld out of range (more than 2^32)", kind_name[kind],
                    (long long)raw);
    if (raw > (int64_t)count && raw > P->fwd[kind]) {
        P->fwd[kind] = raw;
        P->fwd_line[kind] = P->line;
        P->fwd_col[kind] = (int64_t)(at - P->ls) + 1;
    }
    *out = (uint32_t)(raw - 1);
    return RPL_OK;
}

/* One corner: v, v/vt, v//vn or v/vt/vn. */
static int parse_corner(parser *P, const char *p, const char *e, corner *c)
{
    const char *start = p;
    int64_t iv, it = 0, in = 0;
    char q[48];
    c->has_vt = 0;
    const char *n = read_int(p, e, &iv);
    if (!n)
        goto bad;
    p = n;
    if (p < e) {
        if (*p != '/')
            goto bad;
        p++;
        if (p < e && *p != '/') {
            if (!(n = read_int(p, e, &it)))
                goto bad;
            p = n;
            c->has_vt = 1;
        } else if (p == e) {
            goto bad; /* "1/" */
        }
        if (p < e) {
            if (*p != '/')
                goto bad;
            p++;
            if (!(n = read_int(p, e, &in)) || n != e)
                goto bad; /* the normal index is not used, only checked for syntax */
            p = n;
            (void)in;
        }
    }
    RPL_TRY(resolve(P, K_V, iv, start, &c->v));
    c->vt = 0;
    if (c->has_vt)
        RPL_TRY(resolve(P, K_VT, it, start, &c->vt));
    return RPL_OK;
bad:
    rpl_quote_token(q, start, (size_t)(e - start));
    return perr(P, RPL_ERR_FORMAT, P->line, start, -1,
                "bad face corner '%s' (expected v, v/vt, v//vn or v/vt/vn with integer "
                "indices)",
                q);
}

static int emit(parser *P, const corner *a, const corner *b, const corner *c, int starts,
                const char *kw)
{
    if (!(a->has_vt && b->has_vt && c->has_vt) && P->all_uv) {
        P->all_uv = 0; /* texture coordinates are kept only when every corner has one */
        free(P->tuv);
        P->tuv = NULL;
    }
    uint32_t t = P->nt;
    if (P->ref) {
        const rpl_mesh *m = &P->ref->mesh;
        if (t >= m->ntris)
            return perr(P, RPL_ERR_MISMATCH, P->line, kw, -1,
                        "face %u: more faces than the first file of the sequence (%s has %u "
                        "faces, %u triangles)",
                        P->npolys + 1, P->ref_name, m->npolys, m->ntris);
        const uint32_t *r = m->tris + 3 * (size_t)t;
        if (r[0] != a->v || r[1] != b->v || r[2] != c->v || P->ref->mesh.poly_start[t] != starts)
            return perr(P, RPL_ERR_MISMATCH, P->line, kw, -1,
                        "face %u differs from face %u of the first file of the sequence (%s)",
                        P->npolys + 1, P->npolys + 1, P->ref_name);
        P->nt++;
        return RPL_OK;
    }
    if (t >= P->max_t)
        return perr(P, RPL_ERR_LIMIT, P->line, kw, -1,
                    "more than %u triangles after fanning polygons (limit max_triangles)",
                    P->max_t);
    if (t == P->cap_t) {
        size_t cap = P->cap_t ? 2 * P->cap_t : 1024;
        uint8_t *ps = resize(P->pstart, cap, 1);
        if (!ps)
            return nomem(P);
        P->pstart = ps;
        uint32_t *tr = resize(P->tris, cap, 3 * sizeof(uint32_t));
        if (!tr)
            return nomem(P);
        P->tris = tr;
        if (P->all_uv) {
            uint32_t *tu = resize(P->tuv, cap, 3 * sizeof(uint32_t));
            if (!tu)
                return nomem(P);
            P->tuv = tu;
        }
        P->cap_t = cap;
    }
    uint32_t *d = P->tris + 3 * (size_t)t;
    d[0] = a->v;
    d[1] = b->v;
    d[2] = c->v;
    if (P->all_uv) {
        d = P->tuv + 3 * (size_t)t;
        d[0] = a->vt;
        d[1] = b->vt;
        d[2] = c->vt;
    }
    P->pstart[t] = (uint8_t)starts;
    P->nt++;
    return RPL_OK;
}

/* "f c1 c2 c3 ...": a fan (c1 c2 c3), (c1 c3 c4), ... around the first corner. */
static int parse_f(parser *P, const char *p, const char *e, const char *kw)
{
    corner c0 = {0, 0, 0}, prev = {0, 0, 0}, c;
    uint32_t k = 0;
    for (;;) {
        p = skip_blank(p, e);
        if (p == e)
            break;
        const char *te = tok_end(p, e);
        RPL_TRY(parse_corner(P, p, te, &c));
        if (k == 0)
            c0 = c;
        else if (k >= 2)
            RPL_TRY(emit(P, &c0, &prev, &c, k == 2, kw));
        prev = c;
        if (k < UINT32_MAX)
            k++;
        p = te;
    }
    if (k < 3)
        return perr(P, RPL_ERR_FORMAT, P->line, kw, -1,
                    "a face needs at least 3 vertices, this one has %u", k);
    P->npolys++;
    if (k > 3)
        P->nfanned++;
    return RPL_OK;
}

static int kw_is(const char *p, const char *e, const char *w)
{
    size_t n = strlen(w);
    return (size_t)(e - p) == n && !memcmp(p, w, n);
}

static int run(parser *P, const char *text, size_t len)
{
    const char *end = text + len;
    const char *nul = memchr(text, '\0', len);
    if (nul) {
        /* Binary data: say so instead of failing later on some unlikely-looking line. */
        P->ls = text;
        P->line = 1;
        for (const char *s = text; s < nul; s++)
            if (*s == '\n') {
                P->line++;
                P->ls = s + 1;
            }
        return perr(P, RPL_ERR_FORMAT, P->line, nul, -1,
                    "binary data (a NUL byte): not an OBJ text file");
    }
    const char *p = text;
    while (p < end) {
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        P->line++;
        P->ls = p;
        const char *ce = memchr(p, '#', (size_t)(eol - p)); /* a comment ends the line */
        if (!ce)
            ce = eol;
        const char *k = skip_blank(p, ce);
        if (k < ce) {
            const char *ke = tok_end(k, ce);
            P->statements++;
            if (kw_is(k, ke, "v"))
                RPL_TRY(parse_v(P, ke, ce, k));
            else if (kw_is(k, ke, "vt"))
                RPL_TRY(parse_vt(P, ke, ce, k));
            else if (kw_is(k, ke, "f"))
                RPL_TRY(parse_f(P, ke, ce, k));
            /* everything else (vn, vp, o, g, s, usemtl, mtllib, l, p, ...) is ignored */
        }
        p = eol < end ? eol + 1 : end;
    }
    return RPL_OK;
}

/* Indices beyond what was defined when they were read must be defined by the end. */
static int check_forward(parser *P)
{
    for (int kind = 0; kind < 2; kind++) {
        uint32_t count = kind == K_V ? P->nv : P->nvt;
        if (P->fwd[kind] > (int64_t)count) {
            P->ls = NULL;
            rpl_place pl = RPL_NOWHERE;
            pl.line = P->fwd_line[kind];
            pl.column = P->fwd_col[kind];
            pl.frame = P->frame;
            char fr[40] = "";
            if (P->frame >= 0)
                snprintf(fr, sizeof fr, " (frame %lld)", (long long)P->frame);
            return rpl_fail(P->diag, RPL_ERR_RANGE, pl,
                            "%s:%lld:%lld: %s index %lld out of range: the file has %u %s "
                            "(valid 1..%u or -%u..-1)%s",
                            P->name, (long long)pl.line, (long long)pl.column,
                            kind_name[kind], (long long)P->fwd[kind], count,
                            kind_plural[kind], count, count, fr);
        }
    }
    return RPL_OK;
}

static void parser_init(parser *P, const char *name, int64_t frame, rpl_diag *diag)
{
    memset(P, 0, sizeof *P);
    P->name = name;
    P->frame = frame;
    P->diag = diag;
    P->all_uv = 1;
}

static void parser_free(parser *P)
{
    free(P->v);
    free(P->vt);
    free(P->tris);
    free(P->tuv);
    free(P->pstart);
}

int rpl_obj_parse(rpl_obj *o, const char *text, size_t len, const char *name, int64_t frame,
                  const rpl_limits *lim, rpl_diag *diag)
{
    memset(o, 0, sizeof *o);
    parser P;
    parser_init(&P, name, frame, diag);
    P.max_v = lim->max_vertices;
    P.max_t = lim->max_triangles;
    P.max_vt = 3 * (uint64_t)lim->max_triangles;
    if (P.max_vt > UINT32_MAX)
        P.max_vt = UINT32_MAX;
    int st = run(&P, text, len);
    if (!st)
        st = check_forward(&P);
    rpl_place pl = RPL_NOWHERE;
    pl.frame = frame;
    if (!st && P.statements == 0)
        st = rpl_fail(diag, RPL_ERR_EMPTY, pl, "%s: empty file (no OBJ statements)",
                      name);
    if (!st && P.nv == 0)
        st = rpl_fail(diag, RPL_ERR_EMPTY, pl, "%s: no vertices ('v' lines)", name);
    if (!st && P.nt == 0)
        st = rpl_fail(diag, RPL_ERR_EMPTY, pl,
                      "%s: %u vertices but no faces: the connectivity OBJ needs 'f' lines",
                      name, P.nv);
    if (st) {
        parser_free(&P);
        return st;
    }
    rpl_mesh *m = &o->mesh;
    m->nverts = P.nv;
    m->ntris = P.nt;
    m->tris = P.tris;
    m->npolys = P.npolys;
    m->nfanned = P.nfanned;
    if (P.all_uv && P.nvt > 0) {
        m->nuvs = P.nvt;
        m->uvs = P.vt;
        m->tri_uvs = P.tuv;
    } else {
        free(P.vt);
        free(P.tuv);
    }
    o->xyz = P.v;
    m->poly_start = P.pstart;
    return RPL_OK;
}

int rpl_obj_parse_frame(const rpl_obj *ref, const char *ref_name, const char *text, size_t len,
                        const char *name, int64_t frame, float *xyz, rpl_diag *diag)
{
    parser P;
    parser_init(&P, name, frame, diag);
    P.ref = ref;
    P.ref_name = ref_name;
    P.out = xyz;
    P.all_uv = 0; /* later frames' texture coordinates are not kept */
    P.max_vt = UINT32_MAX;
    int st = run(&P, text, len);
    rpl_place pl = RPL_NOWHERE;
    pl.frame = frame;
    if (!st && len == 0)
        st = rpl_fail(diag, RPL_ERR_EMPTY, pl, "%s: empty file (frame %lld)", name,
                      (long long)frame);
    pl.line = P.line;
    if (!st && P.nv != ref->mesh.nverts)
        st = rpl_fail(diag, RPL_ERR_MISMATCH, pl,
                      "%s:%lld: %u vertices, but the first file of the sequence (%s) has %u "
                      "(frame %lld)",
                      name, (long long)P.line, P.nv, ref_name, ref->mesh.nverts,
                      (long long)frame);
    if (!st && P.nt != ref->mesh.ntris)
        st = rpl_fail(diag, RPL_ERR_MISMATCH, pl,
                      "%s:%lld: the faces end after %u faces (%u triangles), but the first "
                      "file of the sequence (%s) has %u faces (%u triangles) (frame %lld)",
                      name, (long long)P.line, P.npolys, P.nt, ref_name, ref->mesh.npolys,
                      ref->mesh.ntris, (long long)frame);
    if (!st)
        st = check_forward(&P); /* after the count check: a missing vertex says more */
    parser_free(&P);
    return st;
}

void rpl_obj_free(rpl_obj *o)
{
    if (!o)
        return;
    rpl_mesh_free(&o->mesh);
    free(o->xyz);
    memset(o, 0, sizeof *o);
}
