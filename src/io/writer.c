/* Writers. Every output goes to temporary files beside its target that only commit moves
 * into place; an OBJ sequence keeps one closed temporary file per frame until then. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/version.h>

#include "common/diag.h"
#include "io/atomic.h"
#include "io/cache.h"
#include "io/file.h"
#include "io/format.h"
#include "io/number.h"
#include "io/seq.h"

struct rpl_writer {
    rpl_format format;
    const rpl_mesh *mesh;
    rpl_write_opts o;
    char *path;
    uint32_t written;
    int err;           /* sticky: after a failure only abort / commit (which fails) remain */
    rpl_diag err_diag;

    rpl_tmpfile cache; /* PC2 / MDD */
    uint8_t *buf;      /* one encoded frame */
    char *mesh_path;   /* PC2 / MDD: the connectivity OBJ beside the cache, or NULL */
    rpl_tmpfile mesh_tmp; /* its temporary file, written with the first frame */

    rpl_pattern pat;   /* OBJ: frame names, unless single */
    int single;        /* OBJ: one frame to a plain file name */
    rpl_tmpfile *tmps; /* OBJ: a closed temporary file per written frame */
};

/* The mesh must be writable and readable back: indices in range, uvs consistent. */
static int check_mesh(const rpl_mesh *m, const char *path, int need_tris, rpl_diag *diag)
{
    if (m->nverts == 0)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "%s: the mesh has no vertices",
                        path);
    if (need_tris && (m->ntris == 0 || !m->tris))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "%s: the mesh has no triangles; an OBJ needs faces", path);
    for (size_t i = 0; need_tris && i < 3 * (size_t)m->ntris; i++)
        if (m->tris[i] >= m->nverts)
            return rpl_fail(diag, RPL_ERR_RANGE, RPL_NOWHERE,
                            "%s: triangle %zu uses vertex %lu of %lu", path, i / 3,
                            (unsigned long)m->tris[i], (unsigned long)m->nverts);
    if (need_tris && m->tri_uvs) {
        if (!m->uvs || m->nuvs == 0)
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "%s: the mesh has tri_uvs but no uvs", path);
        for (size_t i = 0; i < 3 * (size_t)m->ntris; i++)
            if (m->tri_uvs[i] >= m->nuvs)
                return rpl_fail(diag, RPL_ERR_RANGE, RPL_NOWHERE,
                                "%s: triangle %zu uses texture coordinate %lu of %lu", path,
                                i / 3, (unsigned long)m->tri_uvs[i], (unsigned long)m->nuvs);
        for (size_t i = 0; i < 2 * (size_t)m->nuvs; i++)
            if (!isfinite(m->uvs[i]))
                return rpl_fail(diag, RPL_ERR_NONFINITE, RPL_NOWHERE,
                                "%s: texture coordinate %zu is not finite", path, i / 2);
    }
    return RPL_OK;
}

static int check_finite(const float *xyz, uint32_t nverts, const char *path, int64_t frame,
                        rpl_diag *diag)
{
    for (size_t i = 0; i < 3 * (size_t)nverts; i++)
        if (!isfinite(xyz[i])) {
            rpl_place at = RPL_NOWHERE;
            at.frame = frame;
            at.vertex = (int64_t)(i / 3);
            return rpl_fail(diag, RPL_ERR_NONFINITE, at,
                            "%s: frame %lld, vertex %lld: coordinate %c is %s; cannot write it",
                            path, (long long)frame, (long long)at.vertex, "xyz"[i % 3],
                            isnan(xyz[i]) ? "NaN" : "infinite");
        }
    return RPL_OK;
}

/* Appends the decimal digits of v to *p. */
static char *put_u32(char *p, uint32_t v)
{
    char tmp[12];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v);
    while (n)
        *p++ = tmp[--n];
    return p;
}

/* Triangle t continues the fan of triangle t - 1: same first corner, its second corner the
 * previous one's third (and the same for the texture coordinates when uv). */
static int fan_continues(const rpl_mesh *m, uint32_t t, int uv)
{
    const uint32_t *a = m->tris + 3 * (size_t)(t - 1), *b = a + 3;
    if (b[0] != a[0] || b[1] != a[2])
        return 0;
    if (!uv)
        return 1;
    const uint32_t *x = m->tri_uvs + 3 * (size_t)(t - 1), *y = x + 3;
    return y[0] == x[0] && y[1] == x[2];
}

/* The whole OBJ text: v lines, vt lines when the mesh has per-corner uvs, f lines (1-based;
 * polygons where the mesh's poly_start says a face spans several triangles). */
static void write_obj_body(FILE *f, const rpl_mesh *m, const float *xyz)
{
    char line[256];
    fprintf(f, "# ripple %d.%d.%d: %lu vertices, %lu triangles\n", RPL_VERSION_MAJOR,
            RPL_VERSION_MINOR, RPL_VERSION_PATCH, (unsigned long)m->nverts,
            (unsigned long)m->ntris);
    for (uint32_t v = 0; v < m->nverts; v++) {
        char *p = line;
        *p++ = 'v';
        for (int c = 0; c < 3; c++) {
            *p++ = ' ';
            p += rpl_format_float(p, 40, xyz[3 * (size_t)v + c]);
        }
        *p++ = '\n';
        fwrite(line, 1, (size_t)(p - line), f);
    }
    int uv = m->tri_uvs && m->uvs && m->nuvs;
    for (uint32_t t = 0; uv && t < m->nuvs; t++) {
        char *p = line;
        *p++ = 'v';
        *p++ = 't';
        for (int c = 0; c < 2; c++) {
            *p++ = ' ';
            p += m->uv_decimals ? rpl_format_fixed(p, 40, m->uvs[2 * (size_t)t + c],
                                                   m->uv_decimals)
                                : rpl_format_float(p, 40, m->uvs[2 * (size_t)t + c]);
        }
        *p++ = '\n';
        fwrite(line, 1, (size_t)(p - line), f);
    }
    /* faces: a triangle and the triangles after it that continue its fan, when the mesh
     * says where its faces start (poly_start), as one polygon */
    for (uint32_t t = 0; t < m->ntris;) {
        uint32_t end = t + 1;
        while (m->poly_start && end < m->ntris && !m->poly_start[end] &&
               fan_continues(m, end, uv))
            end++;
        fputc('f', f);
        for (uint32_t k = 0; k < 2 + (end - t); k++) { /* corners c0, c1, c2 of t, then c2s */
            size_t c = k < 3 ? 3 * (size_t)t + k : 3 * (size_t)(t + k - 2) + 2;
            char *p = line;
            *p++ = ' ';
            p = put_u32(p, m->tris[c] + 1);
            if (uv) {
                *p++ = '/';
                p = put_u32(p, m->tri_uvs[c] + 1);
            }
            fwrite(line, 1, (size_t)(p - line), f);
        }
        fputc('\n', f);
        t = end;
    }
}

/* One complete OBJ into an open temporary file, closed (flushed, fsync'd) afterwards. */
static int write_obj_tmp(rpl_tmpfile *t, const char *final, const rpl_mesh *m,
                         const float *xyz, rpl_diag *diag)
{
    RPL_TRY(rpl_tmp_open(t, final, diag));
    write_obj_body(t->f, m, xyz);
    int st = rpl_tmp_close(t, diag);
    if (st)
        rpl_tmp_discard(t);
    return st;
}

static char *frame_name(const rpl_writer *w, uint32_t f)
{
    return w->single ? rpl_strdup(w->path) : rpl_pattern_format(&w->pat, f);
}

static void writer_free(rpl_writer *w)
{
    rpl_tmp_discard(&w->cache);
    rpl_tmp_discard(&w->mesh_tmp);
    free(w->mesh_path);
    if (w->tmps)
        for (uint32_t f = 0; f < w->o.nframes; f++)
            rpl_tmp_discard(&w->tmps[f]);
    free(w->tmps);
    free(w->buf);
    rpl_pattern_free(&w->pat);
    free(w->path);
    free(w);
}

/* How an OBJ output at path names its nframes frames: *pat (a printf pattern, or an existing
 * directory's frame_%04d.obj) or, for one frame, the plain file path (*single = 1). */
static int obj_names(const char *path, uint32_t nframes, rpl_pattern *pat, int *single,
                     rpl_diag *diag)
{
    *single = 0;
    if (rpl_path_kind(path) == RPL_PATH_DIR) {
        pat->dir = rpl_strdup(path);
        pat->prefix = rpl_strdup("frame_");
        pat->suffix = rpl_strdup(".obj");
        pat->zero_pad = 1;
        pat->width = 4;
        if (!pat->dir || !pat->prefix || !pat->suffix)
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
        return RPL_OK;
    }
    int isp = rpl_pattern_parse(pat, path, diag);
    if (isp < 0)
        return isp;
    if (!isp) {
        if (nframes != 1)
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "%s: %lu frames as OBJ need a pattern with a frame number "
                            "(such as frame_%%04d.obj) or an existing directory",
                            path, (unsigned long)nframes);
        *single = 1;
    }
    return RPL_OK;
}

int rpl_writer_targets(const char *path, const rpl_write_opts *opts,
                       int (*fn)(void *user, const char *file), void *user, rpl_diag *diag)
{
    if (!path || !opts || !fn)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_writer_targets: NULL argument");
    rpl_format fmt = opts->format;
    if (fmt == RPL_FORMAT_AUTO)
        RPL_TRY(rpl_format_resolve(path, 1, &fmt, diag));
    else if (fmt != RPL_FORMAT_OBJ && fmt != RPL_FORMAT_PC2 && fmt != RPL_FORMAT_MDD)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "%s: unknown format %d", path,
                        (int)fmt);
    if (fmt != RPL_FORMAT_OBJ) {
        int st = fn(user, path);
        return st >= 0 && opts->mesh_path ? fn(user, opts->mesh_path) : st;
    }
    rpl_pattern pat;
    memset(&pat, 0, sizeof pat);
    int single, st = obj_names(path, opts->nframes, &pat, &single, diag);
    for (uint32_t f = 0; st >= 0 && f < opts->nframes; f++) {
        char *name = single ? rpl_strdup(path) : rpl_pattern_format(&pat, f);
        st = name ? fn(user, name)
                  : rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
        free(name);
    }
    rpl_pattern_free(&pat);
    return st;
}

static int open_obj(rpl_writer *w, rpl_diag *diag)
{
    const char *path = w->path;
    RPL_TRY(obj_names(path, w->o.nframes, &w->pat, &w->single, diag));
    for (uint32_t f = 0; f < w->o.nframes; f++) {
        char *name = frame_name(w, f);
        if (!name)
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
        int st = rpl_tmp_check_target(name, w->o.force, diag);
        free(name);
        RPL_TRY(st);
    }
    w->tmps = calloc(w->o.nframes, sizeof *w->tmps);
    if (!w->tmps)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
    return RPL_OK;
}

static int open_cache(rpl_writer *w, rpl_diag *diag)
{
    const char *path = w->path;
    uint32_t nv = w->mesh->nverts, nf = w->o.nframes;
    if (nv > INT32_MAX || nf > INT32_MAX)
        return rpl_fail(diag, RPL_ERR_LIMIT, RPL_NOWHERE,
                        "%s: %lu vertices x %lu frames do not fit the int32 counts of %s", path,
                        (unsigned long)nv, (unsigned long)nf, rpl_format_name(w->format));
    RPL_TRY(rpl_tmp_check_target(path, w->o.force, diag));
    if (w->o.mesh_path) {
        RPL_TRY(check_mesh(w->mesh, w->o.mesh_path, 1, diag));
        RPL_TRY(rpl_tmp_check_target(w->o.mesh_path, w->o.force, diag));
        if (!(w->mesh_path = rpl_strdup(w->o.mesh_path)))
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
    }
    w->buf = malloc(12 * (size_t)nv);
    if (!w->buf)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
    RPL_TRY(rpl_tmp_open(&w->cache, path, diag));
    uint8_t head[RPL_CACHE_HEAD_BYTES];
    size_t n = rpl_cache_write_head(w->format, nv, nf, w->o.start_time, head);
    fwrite(head, 1, n, w->cache.f);
    if (w->format == RPL_FORMAT_MDD)
        for (uint32_t f = 0; f < nf; f++) {
            float t = rpl_mdd_time(w->o.start_time, w->o.frame_rate, f);
            uint32_t u;
            memcpy(&u, &t, sizeof u);
            uint8_t b[4];
            rpl_store_be32(b, u);
            fwrite(b, 1, 4, w->cache.f);
        }
    return RPL_OK;
}

int rpl_writer_open(rpl_writer **out, const char *path, const rpl_mesh *mesh,
                    const rpl_write_opts *opts, rpl_diag *diag)
{
    if (!out)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_writer_open: out is NULL");
    *out = NULL;
    if (!path || !mesh)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_writer_open: path or mesh is NULL");
    rpl_writer *w = calloc(1, sizeof *w);
    if (!w || !(w->path = rpl_strdup(path))) {
        free(w);
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
    }
    w->mesh = mesh;
    if (opts)
        w->o = *opts;
    else
        w->o.nframes = 1;
    int st = RPL_OK;
    rpl_format fmt = w->o.format;
    if (w->o.nframes == 0)
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "%s: nframes is 0", path);
    else if (!(w->o.frame_rate >= 0) || !isfinite(w->o.frame_rate) ||
             !isfinite(w->o.start_time))
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "%s: frame_rate must be finite and >= 0, start_time finite", path);
    else if (fmt == RPL_FORMAT_AUTO)
        st = rpl_format_resolve(path, 1, &fmt, diag);
    else if (fmt != RPL_FORMAT_OBJ && fmt != RPL_FORMAT_PC2 && fmt != RPL_FORMAT_MDD)
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "%s: unknown format %d", path,
                      (int)fmt);
    if (!st)
        st = check_mesh(mesh, path, fmt == RPL_FORMAT_OBJ, diag);
    if (!st) {
        w->format = fmt;
        st = fmt == RPL_FORMAT_OBJ ? open_obj(w, diag) : open_cache(w, diag);
    }
    if (st) {
        writer_free(w);
        return st;
    }
    *out = w;
    return RPL_OK;
}

int rpl_writer_write_frame(rpl_writer *w, const float *xyz, rpl_diag *diag)
{
    if (!w || !xyz)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_writer_write_frame: NULL argument");
    if (w->err) {
        if (diag)
            *diag = w->err_diag;
        return w->err;
    }
    if (w->written >= w->o.nframes)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "%s: all %lu frames were already written", w->path,
                        (unsigned long)w->o.nframes);
    int st = check_finite(xyz, w->mesh->nverts, w->path, w->written, &w->err_diag);
    if (!st && w->format == RPL_FORMAT_OBJ) {
        char *name = frame_name(w, w->written);
        st = name ? write_obj_tmp(&w->tmps[w->written], name, w->mesh, xyz, &w->err_diag)
                  : rpl_fail(&w->err_diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory",
                             w->path);
        free(name);
    } else if (!st && w->written == 0 && w->mesh_path) {
        st = write_obj_tmp(&w->mesh_tmp, w->mesh_path, w->mesh, xyz, &w->err_diag);
    }
    if (!st && w->format != RPL_FORMAT_OBJ) {
        size_t nb = 12 * (size_t)w->mesh->nverts;
        rpl_cache_encode_frame(w->format, xyz, w->mesh->nverts, w->buf);
        if (fwrite(w->buf, 1, nb, w->cache.f) != nb)
            st = rpl_fail(&w->err_diag, RPL_ERR_IO, RPL_NOWHERE, "%s: frame %lu: write failed",
                          w->path, (unsigned long)w->written);
    }
    if (st) {
        w->err = st;
        if (diag)
            *diag = w->err_diag;
        return st;
    }
    w->written++;
    return RPL_OK;
}

int rpl_writer_commit(rpl_writer **wp, rpl_diag *diag)
{
    if (!wp || !*wp)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_writer_commit: NULL");
    rpl_writer *w = *wp;
    *wp = NULL;
    int st = w->err;
    if (st) {
        if (diag)
            *diag = w->err_diag;
    } else if (w->written != w->o.nframes) {
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "%s: only %lu of the %lu announced frames were written; nothing saved",
                      w->path, (unsigned long)w->written, (unsigned long)w->o.nframes);
    } else if (w->format != RPL_FORMAT_OBJ) {
        st = rpl_tmp_close(&w->cache, diag);
        /* the connectivity first, so that a cache in place always has its mesh beside it;
         * with the fatal signals held, a signal finds both in place or neither (atomic.h) */
        sigset_t saved;
        rpl_tmp_signals_hold(&saved);
        int mesh_moved = 0;
        if (!st && w->mesh_path) {
            st = rpl_tmp_commit(&w->mesh_tmp, w->o.force, diag);
            mesh_moved = !st;
        }
        if (!st)
            st = rpl_tmp_commit(&w->cache, w->o.force, diag);
        if (st && mesh_moved)
            remove(w->mesh_path); /* no half output (with force, what it replaced is gone) */
        rpl_tmp_signals_release(&saved);
        if (!st)
            rpl_sync_dir_of(w->path);
    } else {
        /* every frame moved into place with the fatal signals held: a signal finds the whole
         * sequence in place or none of it (atomic.h) */
        sigset_t saved;
        rpl_tmp_signals_hold(&saved);
        uint32_t f = 0;
        for (; f < w->o.nframes && !st; f++)
            st = rpl_tmp_commit(&w->tmps[f], w->o.force, diag);
        if (st) {
            /* Undo the frames already moved into place: no half sequence is left behind.
             * (With force the files they replaced are gone; that is what force allows.) */
            for (uint32_t g = 0; g + 1 < f; g++)
                remove(w->tmps[g].final);
        }
        rpl_tmp_signals_release(&saved);
        if (!st)
            rpl_sync_dir_of(w->tmps[0].final);
    }
    writer_free(w);
    return st;
}

void rpl_writer_abort(rpl_writer **wp)
{
    if (!wp || !*wp)
        return;
    writer_free(*wp);
    *wp = NULL;
}

int rpl_obj_write_mesh(const char *path, const rpl_mesh *mesh, const float *xyz, int force,
                       rpl_diag *diag)
{
    if (!path || !mesh || !xyz)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_obj_write_mesh: NULL argument");
    RPL_TRY(check_mesh(mesh, path, 1, diag));
    RPL_TRY(check_finite(xyz, mesh->nverts, path, 0, diag));
    RPL_TRY(rpl_tmp_check_target(path, force, diag));
    rpl_tmpfile t;
    RPL_TRY(write_obj_tmp(&t, path, mesh, xyz, diag));
    int st = rpl_tmp_commit(&t, force, diag);
    rpl_tmp_discard(&t);
    if (!st)
        rpl_sync_dir_of(path);
    return st;
}
