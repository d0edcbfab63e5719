/* Regions and images for brushes and embossing; see region.h. */
#include "edit/region.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void rpl_edit_image_free(rpl_edit_image *im)
{
    if (!im)
        return;
    free(im->pix);
    memset(im, 0, sizeof *im);
}

double rpl_edit_image_sample(const rpl_edit_image *im, double s, double t)
{
    if (!im->pix || im->width == 0 || im->height == 0)
        return 0.0;
    s = s < -1 ? -1 : s > 1 ? 1 : s;
    t = t < -1 ? -1 : t > 1 ? 1 : t;
    const double x = 0.5 * (s + 1.0) * (im->width - 1), y = 0.5 * (1.0 - t) * (im->height - 1);
    uint32_t x0 = (uint32_t)x, y0 = (uint32_t)y;
    uint32_t x1 = x0 + 1 < im->width ? x0 + 1 : x0, y1 = y0 + 1 < im->height ? y0 + 1 : y0;
    const double fx = x - x0, fy = y - y0;
    const float *p = im->pix;
    const double top = (1 - fx) * p[(size_t)y0 * im->width + x0] + fx * p[(size_t)y0 * im->width + x1];
    const double bot = (1 - fx) * p[(size_t)y1 * im->width + x0] + fx * p[(size_t)y1 * im->width + x1];
    return (1 - fy) * top + fy * bot;
}

void rpl_edit_region_free(rpl_edit_region *r)
{
    if (!r)
        return;
    free(r->vert);
    free(r->st);
    free(r->normal);
    memset(r, 0, sizeof *r);
}

static int region_alloc(rpl_edit_region *r, uint32_t cap)
{
    r->vert = malloc(sizeof(uint32_t) * (cap ? cap : 1));
    r->st = malloc(sizeof(double) * 2 * (cap ? cap : 1));
    r->normal = malloc(sizeof(double) * 3 * (cap ? cap : 1));
    if (!r->vert || !r->st || !r->normal) {
        rpl_edit_region_free(r);
        return RPL_ERR_NOMEM;
    }
    return RPL_OK;
}

int rpl_edit_region_planar(rpl_edit_region *r, rpl_edit_engine *ed, uint32_t f, uint32_t centre,
                           double radius, rpl_diag *diag)
{
    memset(r, 0, sizeof *r);
    if (!(radius > 0 && radius < INFINITY))
        return RPL_ERR_INVALID_ARG;
    int st = rpl_edit_check_index(diag, "vertex", centre, ed->nverts);
    if (st >= 0)
        st = rpl_edit_check_index(diag, "frame", f, ed->nframes);
    if (st < 0)
        return st;
    if (region_alloc(r, ed->nverts))
        return RPL_ERR_NOMEM;
    rpl_edit_engine_frames0(ed, f, ed->F0); /* also fills ed->xg with frame f */
    const double *xc = ed->xg + 3 * (size_t)centre, *Fc = ed->F0 + 9 * (size_t)centre;
    for (uint32_t v = 0; v < ed->nverts; v++) {
        const double *x = ed->xg + 3 * (size_t)v;
        double d[3] = {x[0] - xc[0], x[1] - xc[1], x[2] - xc[2]};
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > radius * radius)
            continue;
        r->vert[r->n] = v;
        r->st[2 * r->n] = (d[0] * Fc[3] + d[1] * Fc[4] + d[2] * Fc[5]) / radius;
        r->st[2 * r->n + 1] = (d[0] * Fc[6] + d[1] * Fc[7] + d[2] * Fc[8]) / radius;
        memcpy(r->normal + 3 * (size_t)r->n, ed->F0 + 9 * (size_t)v, 3 * sizeof(double));
        r->n++;
    }
    return RPL_OK;
}

int rpl_edit_region_uv(rpl_edit_region *r, rpl_edit_engine *ed, const rpl_mesh *mesh, uint32_t f,
                       const double rect[4], rpl_diag *diag)
{
    memset(r, 0, sizeof *r);
    if (!mesh->uvs || !mesh->tri_uvs) {
        if (diag)
            snprintf(diag->message, sizeof diag->message, "the mesh has no texture coordinates");
        return RPL_ERR_UNSUPPORTED;
    }
    if (!(rect[2] > rect[0]) || !(rect[3] > rect[1]))
        return RPL_ERR_INVALID_ARG;
    if (f >= ed->nframes)
        return RPL_ERR_RANGE;
    if (region_alloc(r, ed->nverts))
        return RPL_ERR_NOMEM;
    /* the first corner of each vertex gives its texture coordinate */
    uint32_t *uvof = malloc(sizeof(uint32_t) * ed->nverts);
    if (!uvof) {
        rpl_edit_region_free(r);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t v = 0; v < ed->nverts; v++)
        uvof[v] = UINT32_MAX;
    for (size_t c = 0; c < 3 * (size_t)mesh->ntris; c++)
        if (uvof[mesh->tris[c]] == UINT32_MAX && mesh->tri_uvs[c] < mesh->nuvs)
            uvof[mesh->tris[c]] = mesh->tri_uvs[c];
    rpl_edit_engine_frames0(ed, f, ed->F0);
    for (uint32_t v = 0; v < ed->nverts; v++) {
        if (uvof[v] == UINT32_MAX)
            continue;
        const double u = mesh->uvs[2 * (size_t)uvof[v]], w = mesh->uvs[2 * (size_t)uvof[v] + 1];
        if (u < rect[0] || u > rect[2] || w < rect[1] || w > rect[3])
            continue;
        r->vert[r->n] = v;
        r->st[2 * r->n] = 2.0 * (u - rect[0]) / (rect[2] - rect[0]) - 1.0;
        r->st[2 * r->n + 1] = 2.0 * (w - rect[1]) / (rect[3] - rect[1]) - 1.0;
        memcpy(r->normal + 3 * (size_t)r->n, ed->F0 + 9 * (size_t)v, 3 * sizeof(double));
        r->n++;
    }
    free(uvof);
    return RPL_OK;
}

double rpl_edit_falloff_eval(rpl_edit_falloff f, double s, double t)
{
    const double rho2 = s * s + t * t;
    if (rho2 > 1.0)
        return 0.0;
    switch (f) {
    case RPL_FALLOFF_LINEAR: return 1.0 - sqrt(rho2);
    case RPL_FALLOFF_CONSTANT: return 1.0;
    default: return (1.0 - rho2) * (1.0 - rho2);
    }
}
