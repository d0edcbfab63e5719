/* Readers: format dispatch, the mesh-finding rule of point caches, and frame-by-frame
 * delivery. A PC2 / MDD reader keeps its file open and reads each frame straight into the
 * caller's buffer; an OBJ sequence reader parses one file per frame into a reused buffer. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "io/cache.h"
#include "io/file.h"
#include "io/format.h"
#include "io/obj.h"
#include "io/reader.h"
#include "io/seq.h"

struct rpl_reader {
    rpl_format format;
    char *path;
    rpl_limits lim;
    rpl_anim_info info;
    rpl_obj obj;      /* the connectivity; for OBJ input also frame 0's positions */
    uint32_t next;    /* the next frame to deliver */
    int err;          /* sticky: a failed read fails again until rewind */
    rpl_diag err_diag;

    char **files;     /* OBJ: the frame files, in order */
    uint32_t nfiles;
    char *buf;        /* OBJ sequence: file contents, reused */
    size_t cap;

    FILE *f;          /* PC2 / MDD */
    rpl_cache cache;
};

void rpl_limits_resolve(const rpl_limits *in, rpl_limits *out)
{
    rpl_limits d;
    rpl_limits_default(&d);
    *out = d;
    if (!in)
        return;
    if (in->max_vertices)
        out->max_vertices = in->max_vertices;
    if (in->max_triangles)
        out->max_triangles = in->max_triangles;
    if (in->max_frames)
        out->max_frames = in->max_frames;
}

static void set_mesh_path(rpl_reader *r, const char *p)
{
    size_t n = strlen(p);
    if (n >= sizeof r->info.mesh_path)
        n = sizeof r->info.mesh_path - 1;
    memcpy(r->info.mesh_path, p, n);
    r->info.mesh_path[n] = '\0';
}

/* Reads and parses one connectivity OBJ (frame is -1 for a lone file). */
static int load_obj(rpl_reader *r, const char *path, int64_t frame, rpl_diag *diag)
{
    size_t len;
    RPL_TRY(rpl_file_read_all(path, &r->buf, &r->cap, &len, diag));
    if (len == 0)
        return rpl_fail(diag, RPL_ERR_EMPTY, RPL_NOWHERE, "%s: empty file", path);
    return rpl_obj_parse(&r->obj, r->buf, len, path, frame, &r->lim, diag);
}

static int open_obj(rpl_reader *r, rpl_diag *diag)
{
    const char *path = r->path;
    int kind = rpl_path_kind(path);
    int err = errno;
    int seq = 1;
    if (kind == RPL_PATH_DIR) {
        RPL_TRY(rpl_seq_scan_dir(path, &r->lim, &r->files, &r->nfiles, diag));
    } else if (kind == RPL_PATH_NONE) {
        rpl_pattern p;
        int isp = rpl_pattern_parse(&p, path, diag);
        if (isp < 0)
            return isp;
        if (!isp)
            return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot open: %s", path,
                            strerror(err));
        int st = rpl_seq_scan_pattern(&p, path, &r->lim, &r->files, &r->nfiles, diag);
        rpl_pattern_free(&p);
        RPL_TRY(st);
    } else {
        seq = 0;
        r->files = calloc(1, sizeof *r->files);
        if (!r->files || !(r->files[0] = rpl_strdup(path)))
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
        r->nfiles = 1;
    }
    RPL_TRY(load_obj(r, r->files[0], seq ? 0 : -1, diag));
    if (!seq) {
        free(r->buf); /* a lone file is parsed once: its text is not needed any more */
        r->buf = NULL;
        r->cap = 0;
    }
    r->info.nframes = r->nfiles;
    r->info.nfiles = r->nfiles;
    set_mesh_path(r, r->files[0]);
    return RPL_OK;
}

/* The connectivity of a cache: the explicit mesh, else <base>.obj beside the cache, else
 * the only .obj file in its directory. */
static int find_mesh(const char *cache, const char *given, char **out, rpl_diag *diag)
{
    if (given) {
        *out = rpl_strdup(given);
        return *out ? RPL_OK : rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "out of memory");
    }
    const char *base = rpl_path_basename(cache);
    const char *dot = strrchr(base, '.');
    size_t nstem = dot && dot != base ? (size_t)(dot - base) : strlen(base);
    char *dir = rpl_path_dirname(cache);
    if (!dir)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "out of memory");
    char **names;
    size_t n;
    int st = rpl_list_dir(dir, &names, &n, diag);
    if (st) {
        free(dir);
        return st;
    }
    size_t nobj = 0, same = n, only = n;
    char list[160] = "";
    for (size_t i = 0; i < n; i++) {
        const char *nm = names[i];
        if (nm[0] == '.' || !rpl_path_has_ext(nm, ".obj"))
            continue;
        char *full = rpl_path_join(dir, nm);
        int isfile = full && rpl_path_kind(full) == RPL_PATH_FILE;
        free(full);
        if (!isfile)
            continue;
        if (strlen(nm) == nstem + 4 && !memcmp(nm, base, nstem))
            same = i;
        only = i;
        if (nobj < 4) {
            size_t k = strlen(list);
            snprintf(list + k, sizeof list - k, "%s%.30s", nobj ? ", " : "", nm);
        } else if (nobj == 4) {
            size_t k = strlen(list);
            snprintf(list + k, sizeof list - k, ", ...");
        }
        nobj++;
    }
    size_t pick = same < n ? same : nobj == 1 ? only : n;
    if (pick < n) {
        *out = rpl_path_join(dir, names[pick]);
        st = *out ? RPL_OK : rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "out of memory");
    } else if (nobj == 0) {
        st = rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE,
                      "%s: no connectivity: there is no %.*s.obj and no other .obj file in "
                      "%s; give the mesh OBJ explicitly (--mesh)",
                      cache, (int)nstem, base, dir);
    } else {
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                      "%s: which connectivity? there is no %.*s.obj and %s holds %zu .obj "
                      "files (%s); give the mesh OBJ explicitly (--mesh)",
                      cache, (int)nstem, base, dir, nobj, list);
    }
    rpl_free_names(names, n);
    free(dir);
    return st;
}

static int open_cache(rpl_reader *r, const char *mesh_path, rpl_diag *diag)
{
    uint64_t size;
    RPL_TRY(rpl_file_open_read(r->path, &r->f, &size, diag));
    uint8_t head[RPL_CACHE_HEAD_BYTES];
    size_t want = size < sizeof head ? (size_t)size : sizeof head;
    size_t got = fread(head, 1, want, r->f);
    if (got != want)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot read the header: %s",
                        r->path, ferror(r->f) ? strerror(errno) : "the file shrank");
    rpl_cache *c = &r->cache;
    RPL_TRY(rpl_cache_parse_head(c, r->format, head, got, size, r->path, &r->lim, diag));
    if (c->format == RPL_FORMAT_MDD) {
        /* 4 * nframes bytes: nframes passed the limit and the size check above */
        size_t nb = 4 * (size_t)c->nframes;
        uint8_t *times = malloc(nb);
        if (!times)
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", r->path);
        int ok = fseeko(r->f, (off_t)c->times_offset, SEEK_SET) == 0 &&
                 fread(times, 1, nb, r->f) == nb;
        if (ok)
            rpl_mdd_parse_times(c, times);
        free(times);
        if (!ok)
            return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot read the frame times: %s",
                            r->path, ferror(r->f) ? strerror(errno) : "the file shrank");
    }

    char *mp = NULL;
    RPL_TRY(find_mesh(r->path, mesh_path, &mp, diag));
    set_mesh_path(r, mp);
    int st = load_obj(r, mp, -1, diag);
    if (!st && r->obj.mesh.nverts != c->npoints) {
        rpl_place at = RPL_NOWHERE;
        at.byte = c->format == RPL_FORMAT_PC2 ? 16 : 4;
        st = rpl_fail(diag, RPL_ERR_MISMATCH, at,
                      "%s: byte %lld: %lu points per frame, but the mesh %s has %lu vertices",
                      r->path, (long long)at.byte, (unsigned long)c->npoints, mp,
                      (unsigned long)r->obj.mesh.nverts);
    }
    free(mp);
    free(r->buf); /* the cache reader needs neither the mesh text nor its positions */
    r->buf = NULL;
    r->cap = 0;
    free(r->obj.xyz);
    r->obj.xyz = NULL;
    RPL_TRY(st);
    if (fseeko(r->f, (off_t)c->data_offset, SEEK_SET) != 0)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot seek: %s", r->path,
                        strerror(errno));
    r->info.nframes = c->nframes;
    r->info.frame_rate = c->frame_rate;
    r->info.start_time = c->start_time;
    r->info.nfiles = 1;
    r->info.mdd_rest_frame = c->rest_frame;
    return RPL_OK;
}

int rpl_reader_open(rpl_reader **out, const char *path, const rpl_read_opts *opts,
                    rpl_diag *diag)
{
    if (!out)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_reader_open: out is NULL");
    *out = NULL;
    if (!path)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_reader_open: path is NULL");
    rpl_reader *r = calloc(1, sizeof *r);
    if (!r || !(r->path = rpl_strdup(path))) {
        free(r);
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", path);
    }
    rpl_limits_resolve(opts ? &opts->limits : NULL, &r->lim);
    rpl_format fmt = opts ? opts->format : RPL_FORMAT_AUTO;
    int st = RPL_OK;
    if (fmt == RPL_FORMAT_AUTO)
        st = rpl_format_resolve(path, 0, &fmt, diag);
    else if (fmt != RPL_FORMAT_OBJ && fmt != RPL_FORMAT_PC2 && fmt != RPL_FORMAT_MDD)
        st = rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "%s: unknown format %d", path,
                      (int)fmt);
    if (!st) {
        r->format = fmt;
        r->info.format = fmt;
        st = fmt == RPL_FORMAT_OBJ ? open_obj(r, diag)
                                   : open_cache(r, opts ? opts->mesh_path : NULL, diag);
    }
    if (st) {
        rpl_reader_close(&r);
        return st;
    }
    *out = r;
    return RPL_OK;
}

const rpl_mesh *rpl_reader_mesh(const rpl_reader *r)
{
    return r ? &r->obj.mesh : NULL;
}

void rpl_reader_info(const rpl_reader *r, rpl_anim_info *info)
{
    if (r && info)
        *info = r->info;
}

static int read_cache_frame(rpl_reader *r, float *xyz, rpl_diag *diag)
{
    rpl_cache *c = &r->cache;
    /* xyz holds exactly frame_bytes (3 * npoints floats): read into it, decode in place */
    size_t nb = (size_t)c->frame_bytes;
    size_t got = fread(xyz, 1, nb, r->f);
    if (got != nb) {
        rpl_place at = RPL_NOWHERE;
        at.byte = (int64_t)(c->data_offset + r->next * c->frame_bytes + got);
        at.frame = r->next;
        at.vertex = (int64_t)(got / 12);
        if (ferror(r->f))
            return rpl_fail(diag, RPL_ERR_IO, at, "%s: byte %lld (frame %lu): read failed: %s",
                            r->path, (long long)at.byte, (unsigned long)r->next,
                            strerror(errno));
        return rpl_fail(diag, RPL_ERR_TRUNCATED, at,
                        "%s: byte %lld (frame %lu, vertex %lld): the file ends here (it was "
                        "shortened after it was opened)",
                        r->path, (long long)at.byte, (unsigned long)r->next,
                        (long long)at.vertex);
    }
    return rpl_cache_decode_frame(c, (const uint8_t *)xyz, xyz, r->next, r->path, diag);
}

int rpl_reader_read_frame(rpl_reader *r, float *xyz, rpl_diag *diag)
{
    if (!r || !xyz)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_reader_read_frame: NULL argument");
    if (r->err) {
        if (diag)
            *diag = r->err_diag;
        return r->err;
    }
    if (r->next >= r->info.nframes)
        return RPL_END;
    int st;
    if (r->format != RPL_FORMAT_OBJ) {
        st = read_cache_frame(r, xyz, &r->err_diag);
    } else if (r->next == 0) {
        memcpy(xyz, r->obj.xyz, sizeof(float) * 3 * (size_t)r->obj.mesh.nverts);
        st = RPL_OK;
    } else {
        const char *file = r->files[r->next];
        size_t len;
        st = rpl_file_read_all(file, &r->buf, &r->cap, &len, &r->err_diag);
        if (!st)
            st = rpl_obj_parse_frame(&r->obj, r->files[0], r->buf, len, file, r->next, xyz,
                                     &r->err_diag);
    }
    if (st) {
        r->err = st;
        if (diag)
            *diag = r->err_diag;
        return st;
    }
    r->next++;
    return RPL_OK;
}

int rpl_reader_rewind(rpl_reader *r, rpl_diag *diag)
{
    if (!r)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_reader_rewind: NULL");
    r->err = 0;
    r->next = 0;
    if (r->f && fseeko(r->f, (off_t)r->cache.data_offset, SEEK_SET) != 0) {
        r->err = rpl_fail(&r->err_diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot seek: %s",
                          r->path, strerror(errno));
        if (diag)
            *diag = r->err_diag;
        return r->err;
    }
    return RPL_OK;
}

void rpl_reader_close(rpl_reader **rp)
{
    if (!rp || !*rp)
        return;
    rpl_reader *r = *rp;
    if (r->f)
        fclose(r->f);
    rpl_obj_free(&r->obj);
    rpl_free_names(r->files, r->nfiles);
    free(r->buf);
    free(r->path);
    free(r);
    *rp = NULL;
}

const char *rpl_reader_path(const rpl_reader *r)
{
    return r->path;
}

int rpl_reader_files(const rpl_reader *r, int (*fn)(void *user, const char *file), void *user)
{
    if (!r || !fn)
        return RPL_ERR_INVALID_ARG;
    int st = RPL_OK;
    if (r->format != RPL_FORMAT_OBJ)
        st = fn(user, r->path);
    if (st >= 0 && r->format != RPL_FORMAT_OBJ)
        st = fn(user, r->info.mesh_path); /* the cache's connectivity */
    for (uint32_t i = 0; st >= 0 && i < r->nfiles; i++)
        st = fn(user, r->files[i]);
    return st < 0 ? st : RPL_OK;
}

void rpl_reader_take_mesh(rpl_reader *r, rpl_mesh *m)
{
    *m = r->obj.mesh;
    memset(&r->obj.mesh, 0, sizeof r->obj.mesh);
}
