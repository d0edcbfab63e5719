/* Whole animations in memory: load every frame through a reader, save through a writer. */
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "io/file.h"
#include "io/reader.h"

void rpl_anim_free(rpl_anim *a)
{
    if (!a)
        return;
    rpl_mesh_free(&a->mesh);
    free(a->frames);
    memset(a, 0, sizeof *a);
}

int rpl_anim_load(rpl_anim *a, const char *path, const rpl_read_opts *opts, rpl_diag *diag)
{
    if (!a)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_anim_load: a is NULL");
    memset(a, 0, sizeof *a);
    rpl_reader *r;
    RPL_TRY(rpl_reader_open(&r, path, opts, diag));
    int st = rpl_anim_read(a, r, diag);
    rpl_reader_close(&r);
    return st;
}

int rpl_anim_read(rpl_anim *a, rpl_reader *r, rpl_diag *diag)
{
    if (!a || !r)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_anim_read: NULL argument");
    memset(a, 0, sizeof *a);
    rpl_anim_info info;
    rpl_reader_info(r, &info);
    const char *path = rpl_reader_path(r);
    size_t per = 3 * (size_t)rpl_reader_mesh(r)->nverts, cap = 0, bytes;
    float *frames = NULL;
    uint32_t n = 0;
    int st;
    /* Grown as frames arrive: an OBJ sequence's frame count is a count of files whose
     * contents have not been checked yet, so it does not size one big allocation. */
    for (;;) {
        if (n == cap) {
            size_t nc = cap ? 2 * cap : 4;
            if (nc > info.nframes)
                nc = info.nframes ? info.nframes : 1;
            float *nf = NULL;
            if (!rpl_mul_overflow(nc, per, &bytes) && !rpl_mul_overflow(bytes, sizeof(float), &bytes))
                nf = realloc(frames, bytes);
            if (!nf) {
                st = rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE,
                              "%s: out of memory for %lu frames", path, (unsigned long)nc);
                break;
            }
            frames = nf;
            cap = nc;
        }
        st = rpl_reader_read_frame(r, frames + per * n, diag);
        if (st != RPL_OK)
            break;
        n++;
    }
    if (st == RPL_END) {
        st = RPL_OK;
        rpl_reader_take_mesh(r, &a->mesh);
        a->frames = frames;
        a->nframes = n;
        a->frame_rate = info.frame_rate;
    } else {
        free(frames);
    }
    return st;
}

int rpl_anim_save(const rpl_anim *a, const char *path, const rpl_write_opts *opts,
                  rpl_diag *diag)
{
    if (!a || !a->frames || a->nframes == 0)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_anim_save: no animation (NULL or no frames)");
    rpl_write_opts o;
    if (opts)
        o = *opts;
    else
        memset(&o, 0, sizeof o);
    o.nframes = a->nframes;
    if (o.frame_rate == 0)
        o.frame_rate = a->frame_rate;
    rpl_writer *w;
    RPL_TRY(rpl_writer_open(&w, path, &a->mesh, &o, diag));
    size_t per = 3 * (size_t)a->mesh.nverts;
    for (uint32_t f = 0; f < a->nframes; f++) {
        int st = rpl_writer_write_frame(w, a->frames + per * f, diag);
        if (st) {
            rpl_writer_abort(&w);
            return st;
        }
    }
    return rpl_writer_commit(&w, diag);
}
