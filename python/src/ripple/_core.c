/* ripple._core: the C extension of the Python package, over ripple's public API alone
 * (include/ripple/ripple.h). The typed, documented interface is ripple/__init__.py; this
 * module takes its arguments already checked and converted there (C-contiguous float32
 * positions [F, V, 3], uint32 triangles [T, 3]) and checks them again, since it is
 * importable on its own.
 *
 * Memory: arrays the library allocates (a loaded animation's frames, triangles, texture
 * coordinates) are handed to numpy as they are, freed by a capsule when the last array
 * using them goes; arrays the library fills (decoded and edited frames) are numpy's,
 * written in place. Nothing is copied except a stream into its bytes object and the
 * decoder's triangle list. Long calls release the GIL.
 *
 * Errors: a negative library status raises the ripple.Error subclass of its code
 * (ripple/_errors.py: from_status) with the rpl_diag's message and place. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/ripple.h>

static PyObject *from_status; /* ripple._errors.from_status */

/* Raises the exception of status st with diag d's message and place (d may be NULL: the
 * status name); returns NULL. */
static PyObject *raise_status(int st, const rpl_diag *d)
{
    const char *msg = d && d->message[0] ? d->message : rpl_strerror(st);
    PyObject *exc = PyObject_CallFunction(
        from_status, "isLLLLL", st, msg, (long long)(d ? d->line : -1),
        (long long)(d ? d->column : -1), (long long)(d ? d->byte : -1),
        (long long)(d ? d->frame : -1), (long long)(d ? d->vertex : -1));
    if (exc) {
        PyErr_SetObject((PyObject *)Py_TYPE(exc), exc);
        Py_DECREF(exc);
    }
    return NULL;
}

static PyObject *raise_message(int st, const char *fmt, ...)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d.message, sizeof d.message, fmt, ap);
    va_end(ap);
    return raise_status(st, &d);
}

/* ---- numpy arrays in and out ---- */

static void free_capsule(PyObject *cap)
{
    free(PyCapsule_GetPointer(cap, "ripple.buffer"));
}

/* A numpy array over malloc'd p (ndim dims), which it frees; p is freed on failure too. */
static PyObject *own_array(void *p, int ndim, npy_intp *dims, int type)
{
    if (!p) {
        /* an empty array: numpy owns the memory */
        return PyArray_ZEROS(ndim, dims, type, 0);
    }
    PyObject *a = PyArray_SimpleNewFromData(ndim, dims, type, p);
    PyObject *cap = a ? PyCapsule_New(p, "ripple.buffer", free_capsule) : NULL;
    if (!cap) {
        Py_XDECREF(a);
        free(p);
        return NULL;
    }
    if (PyArray_SetBaseObject((PyArrayObject *)a, cap) < 0) { /* steals cap */
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* obj as an array of type with ndim dims (the last `last` when > 0), C-contiguous and
 * aligned, without a copy (the wrapper converted it); NULL with TypeError/ValueError
 * raised otherwise. A new reference. */
static PyArrayObject *need_array(PyObject *obj, const char *what, int type, int ndim, npy_intp last)
{
    if (!PyArray_Check(obj)) {
        PyErr_Format(PyExc_TypeError, "%s must be a numpy array", what);
        return NULL;
    }
    PyArrayObject *a = (PyArrayObject *)obj;
    if (PyArray_TYPE(a) != type || PyArray_NDIM(a) != ndim ||
        (last > 0 && PyArray_DIM(a, ndim - 1) != last) ||
        !PyArray_ISCARRAY_RO(a)) {
        PyErr_Format(PyExc_ValueError, "%s: expected a C-contiguous %s array of %d dimensions",
                     what, type == NPY_FLOAT32 ? "float32" : "uint32", ndim);
        return NULL;
    }
    Py_INCREF(a);
    return a;
}

/* An animation borrowed from numpy arrays: positions [F, V, 3] float32, triangles [T, 3]
 * uint32, optional uvs [N, 2] float32 and uv triangles [T, 3] uint32. */
typedef struct anim_view {
    rpl_anim a;
    PyArrayObject *pos, *tris, *uvs, *tri_uvs;
} anim_view;

static void view_release(anim_view *v)
{
    Py_XDECREF(v->pos);
    Py_XDECREF(v->tris);
    Py_XDECREF(v->uvs);
    Py_XDECREF(v->tri_uvs);
    memset(v, 0, sizeof *v);
}

static int view_init(anim_view *v, PyObject *pos, PyObject *tris, PyObject *uvs,
                     PyObject *tri_uvs, double frame_rate)
{
    memset(v, 0, sizeof *v);
    v->pos = need_array(pos, "positions", NPY_FLOAT32, 3, 3);
    v->tris = v->pos ? need_array(tris, "triangles", NPY_UINT32, 2, 3) : NULL;
    if (!v->tris)
        goto fail;
    if (uvs && uvs != Py_None) {
        v->uvs = need_array(uvs, "uvs", NPY_FLOAT32, 2, 2);
        v->tri_uvs = v->uvs ? need_array(tri_uvs, "uv_triangles", NPY_UINT32, 2, 3) : NULL;
        if (!v->tri_uvs)
            goto fail;
        if (PyArray_DIM(v->tri_uvs, 0) != PyArray_DIM(v->tris, 0)) {
            PyErr_SetString(PyExc_ValueError, "uv_triangles must have a row per triangle");
            goto fail;
        }
    }
    const npy_intp nf = PyArray_DIM(v->pos, 0), nv = PyArray_DIM(v->pos, 1);
    const npy_intp nt = PyArray_DIM(v->tris, 0);
    if (nf > UINT32_MAX || nv > UINT32_MAX || nt > UINT32_MAX) {
        PyErr_SetString(PyExc_ValueError, "more than 2^32 - 1 frames, vertices or triangles");
        goto fail;
    }
    v->a.nframes = (uint32_t)nf;
    v->a.frames = PyArray_DATA(v->pos); /* only read by the functions given a view */
    v->a.frame_rate = frame_rate;
    v->a.mesh.nverts = (uint32_t)nv;
    v->a.mesh.ntris = v->a.mesh.npolys = (uint32_t)nt;
    v->a.mesh.tris = PyArray_DATA(v->tris);
    if (v->uvs) {
        v->a.mesh.nuvs = (uint32_t)PyArray_DIM(v->uvs, 0);
        v->a.mesh.uvs = PyArray_DATA(v->uvs);
        v->a.mesh.tri_uvs = PyArray_DATA(v->tri_uvs);
    }
    return 0;
fail:
    view_release(v);
    return -1;
}

/* A new float32 array [F, V, 3] for frames the library writes. */
static PyArrayObject *new_frames(uint32_t nframes, uint32_t nverts)
{
    npy_intp dims[3] = {nframes, nverts, 3};
    return (PyArrayObject *)PyArray_EMPTY(3, dims, NPY_FLOAT32, 0);
}

/* ---- files ---- */

static rpl_limits limits_of(unsigned long mv, unsigned long mt, unsigned long mf)
{
    rpl_limits l;
    rpl_limits_default(&l);
    if (mv)
        l.max_vertices = (uint32_t)mv;
    if (mt)
        l.max_triangles = (uint32_t)mt;
    if (mf)
        l.max_frames = (uint32_t)mf;
    return l;
}

/* The arrays of a loaded animation as numpy arrays that own them: (positions, triangles,
 * frame_rate, uvs or None, uv_triangles or None). a is emptied. */
static PyObject *anim_to_tuple(rpl_anim *a)
{
    npy_intp pd[3] = {a->nframes, a->mesh.nverts, 3}, td[2] = {a->mesh.ntris, 3};
    PyObject *pos = own_array(a->frames, 3, pd, NPY_FLOAT32);
    a->frames = NULL;
    PyObject *tris = own_array(a->mesh.tris, 2, td, NPY_UINT32);
    a->mesh.tris = NULL;
    PyObject *uvs = Py_None, *tuv = Py_None;
    Py_INCREF(Py_None);
    Py_INCREF(Py_None);
    if (a->mesh.uvs && a->mesh.tri_uvs) {
        npy_intp ud[2] = {a->mesh.nuvs, 2};
        Py_DECREF(uvs);
        Py_DECREF(tuv);
        uvs = own_array(a->mesh.uvs, 2, ud, NPY_FLOAT32);
        tuv = own_array(a->mesh.tri_uvs, 2, td, NPY_UINT32);
        a->mesh.uvs = NULL;
        a->mesh.tri_uvs = NULL;
    }
    const double rate = a->frame_rate;
    rpl_anim_free(a);
    if (!pos || !tris || !uvs || !tuv) {
        Py_XDECREF(pos);
        Py_XDECREF(tris);
        Py_XDECREF(uvs);
        Py_XDECREF(tuv);
        return NULL;
    }
    return Py_BuildValue("NNdNN", pos, tris, rate, uvs, tuv);
}

static PyObject *py_load(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "mesh", "max_vertices", "max_triangles", "max_frames", NULL};
    const char *path, *mesh = NULL;
    unsigned long mv = 0, mt = 0, mf = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "s|zkkk", names, &path, &mesh, &mv, &mt, &mf))
        return NULL;
    rpl_read_opts ro;
    memset(&ro, 0, sizeof ro);
    ro.mesh_path = mesh;
    ro.limits = limits_of(mv, mt, mf);
    rpl_anim a;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = rpl_anim_load(&a, path, &ro, &d);
    Py_END_ALLOW_THREADS
    if (st < 0)
        return raise_status(st, &d);
    return anim_to_tuple(&a);
}

static PyObject *py_save(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"path", "positions", "triangles", "frame_rate", "uvs",
                            "uv_triangles", "force", "mesh_path", NULL};
    const char *path, *mesh_path = NULL;
    PyObject *pos, *tris, *uvs = Py_None, *tuv = Py_None;
    double rate = 0;
    int force = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "sOO|dOOpz", names, &path, &pos, &tris, &rate,
                                     &uvs, &tuv, &force, &mesh_path))
        return NULL;
    anim_view v;
    if (view_init(&v, pos, tris, uvs, tuv, rate) < 0)
        return NULL;
    if (v.a.nframes == 0) {
        view_release(&v);
        return raise_message(RPL_ERR_EMPTY, "%s: no frame to write", path);
    }
    rpl_write_opts wo;
    memset(&wo, 0, sizeof wo);
    wo.force = force;
    wo.frame_rate = rate;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st = RPL_OK;
    Py_BEGIN_ALLOW_THREADS
    /* a cache's connectivity first, removed again if the cache fails (as ripple convert) */
    if (mesh_path)
        st = rpl_obj_write_mesh(mesh_path, &v.a.mesh, v.a.frames, force, &d);
    if (st >= 0) {
        st = rpl_anim_save(&v.a, path, &wo, &d);
        if (st < 0 && mesh_path)
            remove(mesh_path);
    }
    Py_END_ALLOW_THREADS
    view_release(&v);
    if (st < 0)
        return raise_status(st, &d);
    Py_RETURN_NONE;
}

/* ---- the codec ---- */

/* Reads the fields the wrapper set in dict p into ep (unknown keys are the wrapper's bug:
 * KeyError). */
static int encoder_params(PyObject *p, rpl_encoder_params *ep)
{
    rpl_encoder_default_params(ep);
    PyObject *key, *val;
    Py_ssize_t pos = 0;
    while (PyDict_Next(p, &pos, &key, &val)) {
        const char *k = PyUnicode_AsUTF8(key);
        if (!k)
            return -1;
        double x = 0;
        if (strcmp(k, "metadata") != 0) {
            x = PyFloat_AsDouble(val);
            if (x == -1.0 && PyErr_Occurred())
                return -1;
        }
#define D(name) else if (!strcmp(k, #name)) ep->name = x
#define U(name, type) else if (!strcmp(k, #name)) ep->name = (type)x
        if (0)
            ;
        D(rel_step);
        D(target_bpvf);
        D(max_error);
        D(quality);
        U(keyframe_interval, uint32_t);
        D(rdo_lambda);
        D(max_deviation);
        D(tangent_ratio);
        D(iframe_ratio);
        D(level_ratio);
        U(relax_rule, uint8_t);
        D(feature_sigma);
        U(gs_sweeps, uint32_t);
        D(gs_step);
        U(sweep_start, uint8_t);
        U(long_term_lag, int32_t);
        U(hierarchy, uint8_t);
        U(teleport, uint8_t);
        U(block_start, uint8_t);
        D(block_threshold);
        U(min_block, uint32_t);
        U(adapt_first_level, uint32_t);
        U(block_trial, uint8_t);
        U(trial_frames, uint32_t);
        U(threads, uint32_t);
        U(latency, uint32_t);
        U(window_search, uint32_t);
        else if (!strcmp(k, "metadata")) {
            ep->metadata = PyUnicode_AsUTF8(val); /* valid while p holds val */
            if (!ep->metadata)
                return -1;
        } else {
            PyErr_Format(PyExc_KeyError, "unknown encoder parameter '%s'", k);
            return -1;
        }
#undef D
#undef U
    }
    return 0;
}

static PyObject *stats_dict(const rpl_encode_stats *s)
{
    return Py_BuildValue(
        "{s:K,s:K,s:K,s:K,s:K,s:K,s:I,s:d,s:d,s:I,s:I,s:K,s:K,s:K,s:K,s:I,s:d,s:d,s:I,s:d}",
        "total_bytes", (unsigned long long)s->total_bytes, "header_bytes",
        (unsigned long long)s->header_bytes, "mesh_bytes", (unsigned long long)s->mesh_bytes,
        "hierarchy_bytes", (unsigned long long)s->hierarchy_bytes, "coef_bytes",
        (unsigned long long)s->coef_bytes, "transition_bytes",
        (unsigned long long)s->transition_bytes, "levels", s->levels, "diagonal", s->diagonal,
        "max_error_bound", s->max_error_bound, "blocks", s->blocks, "random_access_blocks",
        s->random_access_blocks, "swaps", (unsigned long long)s->swaps, "rep_changes",
        (unsigned long long)s->rep_changes, "teleports", (unsigned long long)s->teleports,
        "meta_bytes", (unsigned long long)s->meta_bytes, "passes", s->passes,
        "chosen_rel_step", s->chosen_rel_step, "measured_max_error", s->measured_max_error,
        "block_trials", s->block_trials, "coarse_bytes", s->coarse_bytes);
}

static PyObject *py_encode(PyObject *self, PyObject *args)
{
    PyObject *pos, *tris, *params;
    double rate;
    if (!PyArg_ParseTuple(args, "OOdO!", &pos, &tris, &rate, &PyDict_Type, &params))
        return NULL;
    rpl_encoder_params ep;
    if (encoder_params(params, &ep) < 0)
        return NULL;
    anim_view v;
    if (view_init(&v, pos, tris, NULL, NULL, rate) < 0)
        return NULL;
    uint8_t *out = NULL;
    size_t size = 0;
    rpl_encode_stats stats;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = rpl_encode_anim(&v.a, &ep, &out, &size, &stats, &d);
    Py_END_ALLOW_THREADS
    view_release(&v);
    if (st < 0)
        return raise_status(st, &d);
    PyObject *b = PyBytes_FromStringAndSize((const char *)out, (Py_ssize_t)size);
    free(out);
    PyObject *s = b ? stats_dict(&stats) : NULL;
    if (!s) {
        Py_XDECREF(b);
        return NULL;
    }
    return Py_BuildValue("NN", b, s);
}

/* ---- decoding ---- */

static PyObject *info_dict(const rpl_decoder_info *i)
{
    return Py_BuildValue("{s:I,s:I,s:I,s:d,s:I,s:I,s:I,s:d,s:I,s:I}", "vertices", i->vertices,
                         "triangles", i->triangles, "frames", i->frames, "frame_rate",
                         i->frame_rate, "rate_num", i->rate_num, "rate_den", i->rate_den,
                         "levels", i->levels, "rel_step", i->rel_step, "blocks", i->blocks,
                         "keyframe_interval", i->keyframe_interval);
}

static PyObject *triangles_of(const rpl_decoder_info *i)
{
    npy_intp td[2] = {i->triangles, 3};
    PyObject *t = PyArray_EMPTY(2, td, NPY_UINT32, 0);
    if (t)
        memcpy(PyArray_DATA((PyArrayObject *)t), i->tris, sizeof(uint32_t) * 3 * (size_t)i->triangles);
    return t;
}

/* A level's mesh as (level, generation, first_frame, vertex ids uint32 [n] or None at level
 * 0, triangles uint32 [T, 3]): copies of the decoder's arrays, which are valid only until
 * its next push. A new reference, NULL with an exception raised. */
static PyObject *level_mesh_tuple(const rpl_level_info *li, uint32_t first_frame)
{
    PyObject *vids = Py_None;
    Py_INCREF(vids);
    if (li->vids) {
        Py_DECREF(vids);
        npy_intp vd[1] = {li->vertices};
        if (!(vids = PyArray_EMPTY(1, vd, NPY_UINT32, 0)))
            return NULL;
        memcpy(PyArray_DATA((PyArrayObject *)vids), li->vids, sizeof(uint32_t) * li->vertices);
    }
    npy_intp td[2] = {li->triangles, 3};
    PyObject *t = PyArray_EMPTY(2, td, NPY_UINT32, 0);
    if (!t) {
        Py_DECREF(vids);
        return NULL;
    }
    memcpy(PyArray_DATA((PyArrayObject *)t), li->tris, sizeof(uint32_t) * 3 * (size_t)li->triangles);
    return Py_BuildValue("IIINN", li->level, li->generation, first_frame, vids, t);
}

/* The level frames are decoded at: the one asked for, or the stream's coarsest. */
static uint32_t level_of(const rpl_decoder_params *dp, const rpl_decoder_info *info)
{
    return dp->level < info->levels ? dp->level : info->levels - 1;
}

/* Decodes the whole stream data into *frames and *tris (new references, allocated once the
 * header is known), *info (its tris pointer is the decoder's: not valid after return); with
 * blocks, the hierarchy of every block into it. At a level of detail (dp->level > 0) the
 * frames hold the level's vertices and meshes (a list) receives a level_mesh_tuple() for the
 * first frame and for each frame whose block changes the level's mesh. Called without the
 * GIL (taken to allocate). Returns the status (d filled; a stream error names its byte). */
static int decode_all(const uint8_t *data, size_t size, const rpl_decoder_params *dp,
                      rpl_edit_blocks *blocks, PyArrayObject **frames, PyObject **tris,
                      PyObject *meshes, rpl_decoder_info *info, rpl_diag *d)
{
    *frames = NULL;
    *tris = NULL;
    rpl_decoder *dec = NULL;
    int st = rpl_decoder_create(&dec, dp);
    if (st < 0)
        return st;
    rpl_in_buffer in = {data, size, 0};
    float *dst = NULL;
    uint32_t n = 0, nv = 0, generation = 0;
    int stream_error = 0;
    for (;;) {
        if (!dst && rpl_decoder_get_info(dec, info) == RPL_OK) {
            rpl_level_info li;
            st = rpl_decoder_get_level(dec, level_of(dp, info), &li);
            if (st < 0) { /* not reached: the index is read, the level is in range */
                stream_error = 1;
                break;
            }
            nv = li.vertices;
            PyGILState_STATE g = PyGILState_Ensure();
            *frames = new_frames(info->frames, nv);
            *tris = *frames ? triangles_of(info) : NULL;
            if (!*tris)
                PyErr_Clear(); /* reported as RPL_ERR_NOMEM */
            PyGILState_Release(g);
            if (!*tris) {
                st = RPL_ERR_NOMEM;
                break;
            }
            dst = PyArray_DATA(*frames);
        }
        if (dst) {
            const size_t fs = 3 * (size_t)nv;
            /* after the last frame only RPL_END (or more input) can come; the last slot is a
             * valid destination should a malformed stream hand out one more */
            const uint32_t slot = n < info->frames ? n : info->frames - 1;
            rpl_frame_out o = {.xyz = dst + fs * slot, .xyz_stride = 12,
                               .xyz_capacity = fs * 4};
            st = info->frames ? rpl_decoder_read_frame(dec, &o) : RPL_ERR_FORMAT;
            if (st == RPL_OK && n < info->frames) {
                n++;
                if (blocks && (st = rpl_edit_blocks_add_decoded(blocks, dec, d)) < 0)
                    break;
                rpl_level_info li;
                if (meshes && o.level > 0 && rpl_decoder_get_level(dec, o.level, &li) == RPL_OK &&
                    (n == 1 || li.generation != generation)) {
                    generation = li.generation;
                    PyGILState_STATE g = PyGILState_Ensure();
                    PyObject *m = level_mesh_tuple(&li, o.frame);
                    int bad = !m || PyList_Append(meshes, m) < 0;
                    Py_XDECREF(m);
                    if (bad)
                        PyErr_Clear(); /* reported as RPL_ERR_NOMEM */
                    PyGILState_Release(g);
                    if (bad) {
                        st = RPL_ERR_NOMEM;
                        break;
                    }
                }
                continue;
            }
            if (st == RPL_OK) {
                st = RPL_ERR_FORMAT;
                snprintf(d->message, sizeof d->message,
                         "the stream holds more frames than the %u it announces", info->frames);
                break;
            }
            if (st == RPL_END)
                break;
            if (st < 0) {
                stream_error = 1;
                break;
            }
        }
        if (in.pos == in.size) { /* all pushed and no END: truncated */
            st = rpl_decoder_finish(dec);
            st = st < 0 ? st : RPL_ERR_TRUNCATED;
            stream_error = 1;
            break;
        }
        st = rpl_decoder_push(dec, &in);
        if (st < 0) {
            stream_error = 1;
            break;
        }
    }
    if (stream_error) {
        snprintf(d->message, sizeof d->message, "%s", rpl_decoder_error_message(dec));
        d->byte = rpl_decoder_error_offset(dec);
        if (!d->message[0])
            snprintf(d->message, sizeof d->message, "%s", rpl_strerror(st));
    }
    rpl_decoder_destroy(&dec);
    return st == RPL_END ? RPL_OK : st;
}

static int decoder_params(rpl_decoder_params *dp, unsigned long mv, unsigned long mt,
                          unsigned long mf, unsigned long long mem, unsigned int level)
{
    rpl_decoder_default_params(dp);
    dp->level = level;
    rpl_limits l = limits_of(mv, mt, mf);
    dp->max_vertices = l.max_vertices;
    dp->max_triangles = l.max_triangles;
    dp->max_frames = l.max_frames;
    if (mem) /* 0: the default cap, as for the counts */
        dp->max_memory = mem;
    return 0;
}

static PyObject *py_decode(PyObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"data", "max_vertices", "max_triangles", "max_frames",
                            "max_memory", "level", NULL};
    Py_buffer buf;
    unsigned long mv = 0, mt = 0, mf = 0;
    unsigned long long mem = 0;
    unsigned int level = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "y*|kkkKI", names, &buf, &mv, &mt, &mf, &mem,
                                     &level))
        return NULL;
    rpl_decoder_params dp;
    decoder_params(&dp, mv, mt, mf, mem, level);
    PyArrayObject *frames = NULL;
    PyObject *tris = NULL, *meshes = PyList_New(0);
    if (!meshes) {
        PyBuffer_Release(&buf);
        return NULL;
    }
    rpl_decoder_info info;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = decode_all(buf.buf, (size_t)buf.len, &dp, NULL, &frames, &tris, meshes, &info, &d);
    Py_END_ALLOW_THREADS
    PyBuffer_Release(&buf);
    if (st < 0) {
        Py_XDECREF(frames);
        Py_XDECREF(tris);
        Py_DECREF(meshes);
        return raise_status(st, &d);
    }
    PyObject *inf = info_dict(&info);
    PyObject *lev = inf ? PyLong_FromUnsignedLong(level_of(&dp, &info)) : NULL;
    if (!lev || PyDict_SetItemString(inf, "level", lev) < 0) {
        Py_XDECREF(lev);
        Py_XDECREF(inf);
        Py_DECREF(tris);
        Py_DECREF(frames);
        Py_DECREF(meshes);
        return NULL;
    }
    Py_DECREF(lev);
    return Py_BuildValue("NNdNN", (PyObject *)frames, tris, info.frame_rate, inf, meshes);
}

/* The streaming decoder: ripple.Decoder keeps one and feeds it. */
typedef struct {
    PyObject_HEAD
    rpl_decoder *dec;
    uint8_t *pending;         /* input not consumed yet: pending[pos..size) */
    size_t size, pos, cap;
    uint64_t offset;          /* stream offset of pending[0] */
    rpl_decoder_info info;
    int have_info;
    long long last_frame;     /* index of the frame read last, -1 before */
    uint32_t level;           /* the level of detail set last */
    /* the mesh of the frame read last (a level_mesh_tuple(), or NULL before any frame): made
     * again only when the frame's level or (above level 0) the level's generation changes */
    PyObject *mesh;
    uint32_t mesh_level, mesh_generation;
} DecoderObject;

static void decoder_dealloc(DecoderObject *o)
{
    rpl_decoder_destroy(&o->dec);
    Py_CLEAR(o->mesh);
    free(o->pending);
    Py_TYPE(o)->tp_free((PyObject *)o);
}

static int decoder_init(DecoderObject *o, PyObject *args, PyObject *kw)
{
    static char *names[] = {"max_vertices", "max_triangles", "max_frames", "max_memory",
                            "level", NULL};
    unsigned long mv = 0, mt = 0, mf = 0;
    unsigned long long mem = 0;
    unsigned int level = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|kkkKI", names, &mv, &mt, &mf, &mem, &level))
        return -1;
    rpl_decoder_params dp;
    decoder_params(&dp, mv, mt, mf, mem, level);
    rpl_decoder_destroy(&o->dec);
    int st = rpl_decoder_create(&o->dec, &dp);
    if (st < 0) {
        raise_status(st, NULL);
        return -1;
    }
    o->size = o->pos = 0;
    o->offset = 0;
    o->have_info = 0;
    o->last_frame = -1;
    o->level = level;
    Py_CLEAR(o->mesh);
    return 0;
}

/* The decoder's sticky error as an exception naming its byte. */
static PyObject *decoder_error(DecoderObject *o, int st)
{
    rpl_diag d;
    rpl_diag_clear(&d);
    snprintf(d.message, sizeof d.message, "%s", rpl_decoder_error_message(o->dec));
    d.byte = rpl_decoder_error_offset(o->dec);
    return raise_status(st, &d);
}

static PyObject *decoder_feed(DecoderObject *o, PyObject *arg)
{
    Py_buffer b;
    if (PyObject_GetBuffer(arg, &b, PyBUF_SIMPLE) < 0)
        return NULL;
    /* keep only the unconsumed tail, then append */
    if (o->pos > 0) {
        memmove(o->pending, o->pending + o->pos, o->size - o->pos);
        o->offset += o->pos;
        o->size -= o->pos;
        o->pos = 0;
    }
    if (o->size + (size_t)b.len > o->cap) {
        size_t cap = o->cap ? o->cap : 65536;
        while (cap < o->size + (size_t)b.len)
            cap *= 2;
        uint8_t *p = realloc(o->pending, cap);
        if (!p) {
            PyBuffer_Release(&b);
            return PyErr_NoMemory();
        }
        o->pending = p;
        o->cap = cap;
    }
    memcpy(o->pending + o->size, b.buf, (size_t)b.len);
    o->size += (size_t)b.len;
    PyBuffer_Release(&b);
    Py_RETURN_NONE;
}

/* Pushes pending input until the header is known or a frame waits. RPL_OK: a frame waits or
 * the stream is complete; RPL_NEED_INPUT; or the error. */
static int decoder_pump(DecoderObject *o)
{
    rpl_in_buffer in = {o->pending, o->size, o->pos};
    int st = rpl_decoder_push(o->dec, &in);
    o->pos = in.pos;
    if (!o->have_info && rpl_decoder_get_info(o->dec, &o->info) == RPL_OK)
        o->have_info = 1;
    return st;
}

static PyObject *decoder_info(DecoderObject *o, PyObject *unused)
{
    if (!o->have_info) {
        int st = decoder_pump(o);
        if (st < 0)
            return decoder_error(o, st);
    }
    if (!o->have_info)
        Py_RETURN_NONE;
    return info_dict(&o->info);
}

static PyObject *decoder_triangles(DecoderObject *o, PyObject *unused)
{
    if (!o->have_info)
        Py_RETURN_NONE;
    return triangles_of(&o->info);
}

/* The frame just read was decoded at fo->level: keeps its mesh (the decoder's arrays are
 * valid until its next push, so this runs before any). -1 with an exception raised. */
static int decoder_keep_mesh(DecoderObject *o, const rpl_frame_out *fo)
{
    rpl_level_info li;
    int st = rpl_decoder_get_level(o->dec, fo->level, &li);
    if (st < 0) { /* not reached: a frame was just read at that level */
        decoder_error(o, st);
        return -1;
    }
    if (o->mesh && li.level == o->mesh_level &&
        (li.level == 0 || li.generation == o->mesh_generation))
        return 0; /* level 0's mesh is the input's whatever the blocks do */
    PyObject *m = level_mesh_tuple(&li, fo->frame);
    if (!m)
        return -1;
    Py_XDECREF(o->mesh);
    o->mesh = m;
    o->mesh_level = li.level;
    o->mesh_generation = li.generation;
    return 0;
}

/* out / normals as the frame's array: itself when it has the frame's rows, else a view of
 * its first rows. */
static PyObject *first_rows(PyArrayObject *a, uint32_t rows)
{
    if (PyArray_DIM(a, 0) == (npy_intp)rows) {
        Py_INCREF(a);
        return (PyObject *)a;
    }
    return PySequence_GetSlice((PyObject *)a, 0, rows);
}

/* read_frame(out=None, normals=None): the next frame (its level's vertices) into out (a new
 * array without), or None when more input is needed; StopIteration-like end: returns
 * Ellipsis at the end (the wrapper turns it into its own end marker). */
static PyObject *decoder_read(DecoderObject *o, PyObject *args, PyObject *kw)
{
    static char *names[] = {"out", "normals", NULL};
    PyObject *out = Py_None, *nout = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|OO", names, &out, &nout))
        return NULL;
    for (;;) {
        if (!o->have_info) {
            int st = decoder_pump(o);
            if (st < 0)
                return decoder_error(o, st);
            if (!o->have_info)
                Py_RETURN_NONE; /* the header needs more input */
        }
        /* the frame's vertex count is known once it is read: without out, a buffer for the
         * full mesh, cut down to the level's after */
        PyArrayObject *dst = NULL, *ndst = NULL;
        float *own = NULL;
        size_t cap = 12 * (size_t)o->info.vertices;
        if (out != Py_None) {
            if (!(dst = need_array(out, "out", NPY_FLOAT32, 2, 3)))
                return NULL;
            cap = 12 * (size_t)PyArray_DIM(dst, 0);
        } else if (!(own = malloc(cap ? cap : 12))) {
            return PyErr_NoMemory();
        }
        if (nout != Py_None && !(ndst = need_array(nout, "normals", NPY_FLOAT32, 2, 3))) {
            Py_XDECREF(dst);
            free(own);
            return NULL;
        }
        if ((dst && !PyArray_ISWRITEABLE(dst)) || (ndst && !PyArray_ISWRITEABLE(ndst))) {
            Py_XDECREF(dst);
            Py_XDECREF(ndst);
            free(own);
            return raise_message(RPL_ERR_INVALID_ARG, "out / normals: writable arrays needed");
        }
        rpl_frame_out fo;
        memset(&fo, 0, sizeof fo);
        fo.xyz = dst ? PyArray_DATA(dst) : own;
        fo.xyz_stride = 12;
        fo.xyz_capacity = cap;
        if (ndst) {
            fo.normals = PyArray_DATA(ndst);
            fo.normal_stride = 12;
            fo.normal_capacity = 12 * (size_t)PyArray_DIM(ndst, 0);
        }
        int st = rpl_decoder_read_frame(o->dec, &fo);
        if (st == RPL_OK) {
            o->last_frame = fo.frame;
            PyObject *r = NULL;
            if (decoder_keep_mesh(o, &fo) == 0) {
                if (dst) {
                    r = first_rows(dst, fo.vertices);
                } else {
                    npy_intp dims[2] = {fo.vertices, 3};
                    float *fit = fo.vertices > 0 && fo.vertices < o->info.vertices
                                     ? realloc(own, 12 * (size_t)fo.vertices) : NULL;
                    r = own_array(fit ? fit : own, 2, dims, NPY_FLOAT32); /* frees on failure */
                    own = NULL;
                }
            }
            free(own);
            Py_XDECREF(dst);
            Py_XDECREF(ndst);
            return r;
        }
        Py_XDECREF(dst);
        Py_XDECREF(ndst);
        free(own);
        if (st == RPL_END) {
            Py_INCREF(Py_Ellipsis);
            return Py_Ellipsis;
        }
        if (st == RPL_ERR_INVALID_ARG) /* not sticky: the frame stays waiting */
            return raise_message(st, "out / normals: float32 arrays of shape (n, 3) with n at "
                                 "least the frame's vertices (the full mesh's %u always fit)",
                                 o->info.vertices);
        if (st < 0)
            return decoder_error(o, st);
        /* RPL_NEED_INPUT: push what is pending, else ask for more */
        if (o->pos == o->size)
            Py_RETURN_NONE;
        st = decoder_pump(o);
        if (st < 0)
            return decoder_error(o, st);
    }
}

/* prepare() -> bool: pushes the input pending, then rpl_decoder_prepare(): True once the
 * next frame and the one after it are normal frames, False when more input is needed. */
static PyObject *decoder_prepare(DecoderObject *o, PyObject *unused)
{
    int st = decoder_pump(o);
    if (st >= 0)
        st = rpl_decoder_prepare(o->dec);
    if (st < 0)
        return decoder_error(o, st);
    return PyBool_FromLong(st == RPL_OK);
}

/* set_level(level): the level of detail of the frames read from now on. */
static PyObject *decoder_set_level(DecoderObject *o, PyObject *arg)
{
    unsigned long level = PyLong_AsUnsignedLong(arg);
    if (level == (unsigned long)-1 && PyErr_Occurred())
        return NULL;
    if (level > UINT32_MAX)
        return raise_message(RPL_ERR_INVALID_ARG, "level %lu out of range", level);
    int st = rpl_decoder_set_level(o->dec, (uint32_t)level);
    if (st < 0)
        return decoder_error(o, st);
    o->level = (uint32_t)level;
    Py_RETURN_NONE;
}

static PyObject *decoder_mesh(DecoderObject *o, PyObject *unused)
{
    if (!o->mesh)
        Py_RETURN_NONE;
    Py_INCREF(o->mesh);
    return o->mesh;
}

static PyObject *decoder_seek(DecoderObject *o, PyObject *arg)
{
    unsigned long frame = PyLong_AsUnsignedLong(arg);
    if (frame == (unsigned long)-1 && PyErr_Occurred())
        return NULL;
    if (frame > UINT32_MAX)
        return raise_message(RPL_ERR_RANGE, "frame %lu out of range", frame);
    uint64_t offset = 0;
    int st = rpl_decoder_seek(o->dec, (uint32_t)frame, &offset);
    if (st == RPL_NEED_INPUT)
        return raise_message(RPL_ERR_INVALID_ARG, "seek needs the stream's index: feed its "
                             "first bytes (up to its INDX chunk) first");
    if (st == RPL_ERR_RANGE)
        return raise_message(st, "frame %lu out of range 0..%u", frame, o->info.frames - 1);
    if (st < 0)
        return decoder_error(o, st);
    /* the decoder expects the stream from offset on: keep what we hold of it */
    const uint64_t end = o->offset + o->size;
    if (offset >= o->offset && offset <= end) {
        o->pos = (size_t)(offset - o->offset);
    } else {
        o->size = o->pos = 0;
        o->offset = offset;
    }
    o->last_frame = -1;
    Py_CLEAR(o->mesh);
    return PyLong_FromUnsignedLongLong(offset);
}

static PyObject *decoder_finish(DecoderObject *o, PyObject *unused)
{
    int st = rpl_decoder_finish(o->dec);
    if (st < 0)
        return decoder_error(o, st);
    Py_RETURN_NONE;
}

static PyObject *decoder_needed_offset(DecoderObject *o, void *unused)
{
    return PyLong_FromUnsignedLongLong(o->offset + o->size);
}

static PyObject *decoder_last_frame(DecoderObject *o, void *unused)
{
    return PyLong_FromLongLong(o->last_frame);
}

static PyObject *decoder_level(DecoderObject *o, void *unused)
{
    return PyLong_FromUnsignedLong(o->level);
}

static PyMethodDef decoder_methods[] = {
    {"feed", (PyCFunction)decoder_feed, METH_O, "feed(data): append input bytes"},
    {"info", (PyCFunction)decoder_info, METH_NOARGS, "info() -> dict | None"},
    {"triangles", (PyCFunction)decoder_triangles, METH_NOARGS, "triangles() -> array | None"},
    {"read_frame", (PyCFunction)(void (*)(void))decoder_read, METH_VARARGS | METH_KEYWORDS,
     "read_frame(out=None, normals=None) -> array | None | Ellipsis"},
    {"seek", (PyCFunction)decoder_seek, METH_O, "seek(frame) -> byte offset to feed from"},
    {"finish", (PyCFunction)decoder_finish, METH_NOARGS, "finish(): the input has ended"},
    {"prepare", (PyCFunction)decoder_prepare, METH_NOARGS,
     "prepare() -> bool: the start's work done now (rpl_decoder_prepare())"},
    {"set_level", (PyCFunction)decoder_set_level, METH_O,
     "set_level(level): the level of detail of the frames read from now on"},
    {"mesh", (PyCFunction)decoder_mesh, METH_NOARGS,
     "mesh() -> (level, generation, first_frame, vertex_ids | None, triangles) | None"},
    {NULL, NULL, 0, NULL},
};

static PyGetSetDef decoder_getset[] = {
    {"fed_until", (getter)decoder_needed_offset, NULL, "stream offset after the input held",
     NULL},
    {"last_frame", (getter)decoder_last_frame, NULL, "index of the frame read last (-1: none)",
     NULL},
    {"level", (getter)decoder_level, NULL, "the level of detail set last", NULL},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyTypeObject DecoderType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ripple._core.Decoder",
    .tp_basicsize = sizeof(DecoderObject),
    .tp_dealloc = (destructor)decoder_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "The streaming decoder (see ripple.Decoder).",
    .tp_methods = decoder_methods,
    .tp_getset = decoder_getset,
    .tp_init = (initproc)decoder_init,
    .tp_new = PyType_GenericNew,
};

/* ---- metrics ---- */

/* The columns of the per-frame table (rpl_metrics_frame), in order. */
enum { PER_FRAME_COLS = 9 };

static void per_frame_row(double *row, const rpl_metrics_frame *f)
{
    row[0] = f->rms;
    row[1] = f->max_error;
    row[2] = f->max_error_abs;
    row[3] = f->kg;
    row[4] = f->normal_mean_deg;
    row[5] = f->normal_rms_deg;
    row[6] = (double)f->normal_count;
    row[7] = f->sted_s;
    row[8] = f->sted_t;
}

/* metrics(reference, decoded, triangles[, per_frame]): the dict of ripple eval --json; with
 * per_frame, a tuple (dict, float64 array [frames, PER_FRAME_COLS]). */
static PyObject *py_metrics(PyObject *self, PyObject *args)
{
    PyObject *ref, *dec, *tris;
    int want_frames = 0;
    if (!PyArg_ParseTuple(args, "OOO|p", &ref, &dec, &tris, &want_frames))
        return NULL;
    anim_view r, q;
    if (view_init(&r, ref, tris, NULL, NULL, 0) < 0)
        return NULL;
    if (view_init(&q, dec, tris, NULL, NULL, 0) < 0) {
        view_release(&r);
        return NULL;
    }
    if (r.a.nframes != q.a.nframes || r.a.mesh.nverts != q.a.mesh.nverts) {
        PyObject *e = raise_message(RPL_ERR_MISMATCH, "decoded has %u frames of %u vertices, "
                                    "the reference %u of %u", q.a.nframes, q.a.mesh.nverts,
                                    r.a.nframes, r.a.mesh.nverts);
        view_release(&r);
        view_release(&q);
        return e;
    }
    rpl_metrics *m = NULL;
    rpl_metrics_result res;
    rpl_diag d;
    rpl_diag_clear(&d);
    int st, bad_frame = -1;
    double *pf = NULL;
    const uint32_t nframes = r.a.nframes; /* the views are released before the table is made */
    if (want_frames && nframes &&
        !(pf = malloc(sizeof(double) * PER_FRAME_COLS * (size_t)nframes))) {
        view_release(&r);
        view_release(&q);
        return PyErr_NoMemory();
    }
    Py_BEGIN_ALLOW_THREADS
    st = rpl_metrics_create(&m, &r.a.mesh, 0);
    const size_t fs = 3 * (size_t)r.a.mesh.nverts;
    for (uint32_t f = 0; st >= 0 && f < r.a.nframes; f++)
        if ((st = rpl_metrics_add_reference(m, r.a.frames + fs * f)) < 0)
            bad_frame = (int)f;
    for (uint32_t f = 0; st >= 0 && f < r.a.nframes; f++) {
        if ((st = rpl_metrics_add_frame(m, r.a.frames + fs * f, q.a.frames + fs * f)) < 0) {
            bad_frame = (int)f;
        } else if (pf) {
            rpl_metrics_frame fr;
            rpl_metrics_frame_result(m, &fr);
            per_frame_row(pf + PER_FRAME_COLS * (size_t)f, &fr);
        }
    }
    if (st >= 0)
        st = rpl_metrics_finish(m, &res);
    rpl_metrics_destroy(&m);
    Py_END_ALLOW_THREADS
    view_release(&r);
    view_release(&q);
    if (st < 0) {
        free(pf);
        d.frame = bad_frame;
        snprintf(d.message, sizeof d.message, "metrics: %s%s", rpl_strerror(st),
                 bad_frame >= 0 ? " (at a frame: see .frame)" : "");
        return raise_status(st, &d);
    }
    PyObject *table = NULL;
    if (want_frames) {
        npy_intp dims[2] = {(npy_intp)nframes, PER_FRAME_COLS};
        if (!(table = own_array(pf, 2, dims, NPY_FLOAT64))) /* frees pf on failure */
            return NULL;
    }
    PyObject *dict = Py_BuildValue(
        "{s:I,s:I,s:d,s:d,s:d,s:d,s:d,s:d,s:d,s:d,s:K,s:K,s:d,s:d,s:d}", "frames", res.frames,
        "vertices", res.vertices, "diagonal", res.diagonal, "rms", res.rms, "max_error",
        res.max_error, "max_error_abs", res.max_error_abs, "kg", res.kg, "normal_mean_deg",
        res.normal_mean_deg, "normal_rms_deg", res.normal_rms_deg, "normal_p95_deg",
        res.normal_p95_deg, "normal_count", (unsigned long long)res.normal_count,
        "normal_degenerate", (unsigned long long)res.normal_degenerate, "sted", res.sted,
        "sted_s", res.sted_s, "sted_t", res.sted_t);
    if (!want_frames || !dict) {
        Py_XDECREF(table);
        return dict;
    }
    PyObject *pair = PyTuple_Pack(2, dict, table);
    Py_DECREF(dict);
    Py_DECREF(table);
    return pair;
}

static PyObject *py_bpvf(PyObject *self, PyObject *args)
{
    unsigned long long bytes;
    unsigned int nv, nf;
    if (!PyArg_ParseTuple(args, "KII", &bytes, &nv, &nf))
        return NULL;
    return PyFloat_FromDouble(rpl_bpvf(bytes, nv, nf));
}

/* ---- editing ---- */

typedef struct edit_job {
    rpl_anim *a;                    /* the animation (a view or decoded) */
    rpl_edit_blocks *blocks;        /* NULL: built with hp */
    rpl_edit_hierarchy_params hp;
    rpl_editor_params ep;
    const char *script;             /* JSON text, or a path when from_file */
    Py_ssize_t script_len;
    const char *name;
    int from_file;
    float *out;                     /* nframes * 3 * nverts */
    rpl_editor_stats stats;
    uint32_t nblocks, levels, nbands, ngroups, ncons;
} edit_job;

/* Blocks (unless given), editor, script, every frame. Without the GIL. */
static int run_edit(edit_job *j, rpl_diag *d)
{
    rpl_edit_blocks *own = NULL;
    rpl_editor *ed = NULL;
    rpl_edit_set *s = NULL;
    int st = RPL_OK;
    if (!j->blocks) {
        st = rpl_edit_blocks_build(&own, &j->a->mesh, j->a->frames, j->a->nframes, &j->hp, d);
        j->blocks = own;
    }
    if (st >= 0)
        st = rpl_editor_create(&ed, &j->a->mesh, j->a->frames, j->a->nframes, j->blocks, &j->ep, d);
    if (st >= 0)
        st = rpl_edit_set_create(&s);
    if (st >= 0)
        st = j->from_file ? rpl_edit_set_load(s, ed, j->script, d)
                          : rpl_edit_set_parse(s, ed, j->script, (size_t)j->script_len, j->name, d);
    if (st >= 0)
        st = rpl_editor_edit_all(ed, s, j->out, NULL, NULL, d);
    if (st >= 0) {
        rpl_editor_get_stats(ed, &j->stats);
        j->nblocks = rpl_edit_blocks_count(j->blocks);
        rpl_edit_blocks_get(j->blocks, 0, NULL, &j->levels);
        rpl_edit_set_counts(s, &j->nbands, &j->ngroups, &j->ncons);
    }
    rpl_edit_set_destroy(&s);
    rpl_editor_destroy(&ed);
    rpl_edit_blocks_destroy(&own); /* blocks the caller gave stay its */
    return st;
}

static PyObject *edit_report(const edit_job *j)
{
    return Py_BuildValue("{s:I,s:I,s:I,s:I,s:I,s:K,s:K,s:K}", "blocks", j->nblocks, "levels",
                         j->levels, "bands", j->nbands, "replicator_groups", j->ngroups,
                         "constraints", j->ncons, "frames_edited",
                         (unsigned long long)j->stats.frames_edited, "bases_used",
                         (unsigned long long)j->stats.bases_used, "pyramids_built",
                         (unsigned long long)j->stats.pyramids_built);
}

/* Reads the hierarchy and editor options the wrapper put in dict p. */
static int edit_params(PyObject *p, edit_job *j)
{
    rpl_edit_hierarchy_default_params(&j->hp);
    rpl_editor_default_params(&j->ep);
    PyObject *adapt = PyDict_GetItemString(p, "adapt");
    if (adapt && encoder_params(adapt, &j->hp.adapt) < 0)
        return -1;
    static const char *const keys[] = {"reference_frame", "remove_fraction", "min_vertices",
                                       "basis_smoothing", "basis_frames", NULL};
    for (int i = 0; keys[i]; i++) {
        PyObject *v = PyDict_GetItemString(p, keys[i]);
        if (!v)
            continue;
        double x = PyFloat_AsDouble(v);
        if (x == -1.0 && PyErr_Occurred())
            return -1;
        switch (i) {
        case 0: j->hp.reference_frame = (uint32_t)x; break;
        case 1: j->hp.remove_fraction = x; break;
        case 2: j->hp.min_vertices = (uint32_t)x; break;
        case 3: j->ep.basis_smoothing = (uint32_t)x; break;
        default: j->ep.basis_frames = (uint32_t)x; break;
        }
    }
    return 0;
}

static PyObject *py_edit(PyObject *self, PyObject *args)
{
    PyObject *pos, *tris, *uvs, *tuv, *params;
    const char *script, *name;
    Py_ssize_t len;
    int from_file;
    if (!PyArg_ParseTuple(args, "OOOOs#zpO!", &pos, &tris, &uvs, &tuv, &script, &len, &name,
                          &from_file, &PyDict_Type, &params))
        return NULL;
    edit_job j;
    memset(&j, 0, sizeof j);
    if (edit_params(params, &j) < 0)
        return NULL;
    anim_view v;
    if (view_init(&v, pos, tris, uvs, tuv, 0) < 0)
        return NULL;
    PyArrayObject *out = new_frames(v.a.nframes, v.a.mesh.nverts);
    if (!out) {
        view_release(&v);
        return NULL;
    }
    j.a = &v.a;
    j.script = script;
    j.script_len = len;
    j.name = name;
    j.from_file = from_file;
    j.out = PyArray_DATA(out);
    rpl_diag d;
    rpl_diag_clear(&d);
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = v.a.nframes ? run_edit(&j, &d) : RPL_ERR_EMPTY;
    Py_END_ALLOW_THREADS
    view_release(&v);
    if (st < 0) {
        Py_DECREF(out);
        return raise_status(st, &d);
    }
    PyObject *rep = edit_report(&j);
    if (!rep) {
        Py_DECREF(out);
        return NULL;
    }
    return Py_BuildValue("NN", (PyObject *)out, rep);
}

static PyObject *py_edit_stream(PyObject *self, PyObject *args)
{
    Py_buffer buf;
    PyObject *params;
    const char *script, *name;
    Py_ssize_t len;
    int from_file;
    if (!PyArg_ParseTuple(args, "y*s#zpO!", &buf, &script, &len, &name, &from_file,
                          &PyDict_Type, &params))
        return NULL;
    edit_job j;
    memset(&j, 0, sizeof j);
    if (edit_params(params, &j) < 0) {
        PyBuffer_Release(&buf);
        return NULL;
    }
    rpl_decoder_params dp;
    rpl_decoder_default_params(&dp);
    PyArrayObject *frames = NULL, *out = NULL;
    rpl_decoder_info info;
    rpl_diag d;
    rpl_diag_clear(&d);
    rpl_edit_blocks *blocks = NULL;
    rpl_anim a;
    memset(&a, 0, sizeof a);
    int st = rpl_edit_blocks_create(&blocks);
    PyObject *tris = NULL;
    if (st >= 0) {
        Py_BEGIN_ALLOW_THREADS
        st = decode_all(buf.buf, (size_t)buf.len, &dp, blocks, &frames, &tris, NULL, &info, &d);
        Py_END_ALLOW_THREADS
    }
    PyBuffer_Release(&buf);
    if (st >= 0 && !(out = new_frames(info.frames, info.vertices))) {
        rpl_edit_blocks_destroy(&blocks);
        Py_DECREF(frames);
        Py_DECREF(tris);
        return NULL; /* MemoryError raised */
    }
    if (st >= 0) {
        a.nframes = info.frames;
        a.frames = PyArray_DATA(frames);
        a.frame_rate = info.frame_rate;
        a.mesh.nverts = info.vertices;
        a.mesh.ntris = a.mesh.npolys = info.triangles;
        a.mesh.tris = PyArray_DATA((PyArrayObject *)tris);
    }
    if (st >= 0) {
        j.a = &a;
        j.blocks = blocks;
        j.script = script;
        j.script_len = len;
        j.name = name;
        j.from_file = from_file;
        j.out = PyArray_DATA(out);
        Py_BEGIN_ALLOW_THREADS
        st = run_edit(&j, &d);
        Py_END_ALLOW_THREADS
    }
    rpl_edit_blocks_destroy(&blocks);
    Py_XDECREF(frames);
    if (st < 0) {
        Py_XDECREF(out);
        Py_XDECREF(tris);
        return raise_status(st, &d);
    }
    PyObject *rep = edit_report(&j);
    if (!rep) {
        Py_DECREF(out);
        Py_DECREF(tris);
        return NULL;
    }
    return Py_BuildValue("NNdN", (PyObject *)out, tris, info.frame_rate, rep);
}

static PyObject *py_version(PyObject *self, PyObject *unused)
{
    return PyUnicode_FromString(rpl_version_string());
}

static PyMethodDef methods[] = {
    {"load", (PyCFunction)(void (*)(void))py_load, METH_VARARGS | METH_KEYWORDS, NULL},
    {"save", (PyCFunction)(void (*)(void))py_save, METH_VARARGS | METH_KEYWORDS, NULL},
    {"encode", py_encode, METH_VARARGS, NULL},
    {"decode", (PyCFunction)(void (*)(void))py_decode, METH_VARARGS | METH_KEYWORDS, NULL},
    {"metrics", py_metrics, METH_VARARGS, NULL},
    {"bpvf", py_bpvf, METH_VARARGS, NULL},
    {"edit", py_edit, METH_VARARGS, NULL},
    {"edit_stream", py_edit_stream, METH_VARARGS, NULL},
    {"version", py_version, METH_NOARGS, NULL},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "ripple._core",
    "The C extension of ripple (use the ripple package, which documents it).", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__core(void)
{
    import_array();
    PyObject *errors = PyImport_ImportModule("ripple._errors");
    if (!errors)
        return NULL;
    from_status = PyObject_GetAttrString(errors, "from_status");
    Py_DECREF(errors);
    if (!from_status)
        return NULL;
    if (PyType_Ready(&DecoderType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m)
        return NULL;
    Py_INCREF(&DecoderType);
    if (PyModule_AddObject(m, "Decoder", (PyObject *)&DecoderType) < 0) {
        Py_DECREF(&DecoderType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
