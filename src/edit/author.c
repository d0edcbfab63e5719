/* Edits from their descriptors; see author.h. */
#include "edit/author.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/diag.h"
#include "edit/region.h"

static int finite_n(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* The top level of frame f's pyramid, and a level checked against it. */
static int check_level(rpl_edit_engine *e, uint32_t f, uint32_t level, rpl_diag *diag)
{
    uint32_t top;
    int st = rpl_edit_engine_top_level(e, f, &top, diag);
    if (st >= 0)
        st = rpl_edit_check_index(diag, "level", level, top + 1);
    if (st < 0 && diag)
        diag->code = st;
    return st;
}

int rpl_edit_author_band(rpl_edit_engine *e, rpl_edit_set *s, const rpl_band_edit *b,
                         rpl_diag *diag)
{
    uint32_t top;
    int st = rpl_edit_engine_top_level(e, 0, &top, diag);
    if (st < 0)
        return st;
    if (b->nlevels == 0 || b->nlevels > top)
        return rpl_fail(diag, b->nlevels ? RPL_ERR_RANGE : RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "band: %u gain levels (detail levels 0..%u)", b->nlevels,
                        top ? top - 1 : 0);
    if ((b->normal_gains && !finite_n(b->normal_gains, b->nlevels)) ||
        (b->tangent_gains && !finite_n(b->tangent_gains, b->nlevels)))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "band: a gain is not finite");
    rpl_edit_band c;
    memset(&c, 0, sizeof c);
    double *ones = malloc(sizeof(double) * b->nlevels);
    if (!ones)
        return RPL_ERR_NOMEM;
    for (uint32_t k = 0; k < b->nlevels; k++)
        ones[k] = 1.0;
    c.nlevels = b->nlevels;
    c.gain_n = b->normal_gains ? (double *)b->normal_gains : ones; /* only copied */
    c.gain_t = b->tangent_gains ? (double *)b->tangent_gains : ones;
    st = rpl_edit_keys_from_pairs(&c.keys, b->keys, b->nkeys, diag);
    if (st >= 0)
        st = rpl_edit_set_add_band(s, &c);
    rpl_edit_keys_free(&c.keys);
    free(ones);
    return st;
}

/* Appends g with the keys pairs (g freed either way). */
static int add_group(rpl_edit_set *s, rpl_edit_group *g, const double *keys, uint32_t nkeys,
                     rpl_diag *diag)
{
    int st = rpl_edit_keys_from_pairs(&g->keys, keys, nkeys, diag);
    if (st >= 0)
        st = rpl_edit_set_add_group(s, g);
    rpl_edit_group_free(g);
    return st;
}

int rpl_edit_author_drag(rpl_edit_engine *e, rpl_edit_set *s, const rpl_drag_edit *x,
                         rpl_diag *diag)
{
    if (!finite_n(x->offset, 3))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "drag: offset not finite");
    rpl_edit_group g;
    int st = rpl_edit_engine_drag(e, x->frame, x->vertex, x->level, x->offset, &g, diag);
    if (st < 0) {
        if (diag)
            diag->code = st;
        return st;
    }
    return add_group(s, &g, x->keys, x->nkeys, diag);
}

/* The area's vertices on frame f (r zeroed first). */
static int area_region(rpl_edit_region *r, rpl_edit_engine *e, const rpl_mesh *mesh, uint32_t f,
                       const rpl_edit_area *a, rpl_diag *diag)
{
    memset(r, 0, sizeof *r);
    if (!a->use_uv) {
        if (!(a->radius > 0 && isfinite(a->radius)))
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "'radius' must be positive");
        int st = rpl_edit_region_planar(r, e, f, a->vertex, a->radius, diag);
        if (st < 0 && diag)
            diag->code = st;
        return st;
    }
    const double *rect = a->uv;
    int st = rpl_edit_region_uv(r, e, mesh, f, rect, NULL);
    if (st == RPL_ERR_UNSUPPORTED)
        return rpl_fail(diag, st, RPL_NOWHERE, "'uv': the mesh has no texture coordinates");
    if (st == RPL_ERR_INVALID_ARG || !finite_n(rect, 4)) {
        rpl_edit_region_free(r);
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "'uv' must be [u0, v0, u1, v1] with u0 < u1, v0 < v1");
    }
    if (st == RPL_ERR_RANGE)
        return rpl_edit_check_index(diag, "frame", f, e->nframes);
    if (st >= 0 && r->n == 0) {
        rpl_edit_region_free(r);
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "'uv': no vertex has texture coordinates in [%g, %g] x [%g, %g]", rect[0],
                        rect[2], rect[1], rect[3]);
    }
    return st;
}

int rpl_edit_author_brush(rpl_edit_engine *e, const rpl_mesh *mesh, rpl_edit_set *s,
                          const rpl_brush_edit *x, rpl_diag *diag)
{
    if ((x->along_normal && !isfinite(x->amount)) || (!x->along_normal && !finite_n(x->offset, 3)))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "brush: amount or offset not "
                        "finite");
    if (x->falloff != RPL_FALLOFF_SMOOTH && x->falloff != RPL_FALLOFF_LINEAR &&
        x->falloff != RPL_FALLOFF_CONSTANT)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "brush: unknown falloff %d",
                        (int)x->falloff);
    const rpl_edit_image *im = x->image;
    if (im && (!im->pix || im->width == 0 || im->height == 0))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "brush: an empty image");
    int st = check_level(e, x->frame, x->level, diag);
    if (st < 0)
        return st;
    rpl_edit_region r;
    if ((st = area_region(&r, e, mesh, x->frame, &x->area, diag)) < 0)
        return st;
    double *disp = malloc(sizeof(double) * 3 * (r.n ? r.n : 1));
    if (!disp) {
        rpl_edit_region_free(&r);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t i = 0; i < r.n; i++) {
        const double u = r.st[2 * i], t = r.st[2 * i + 1];
        /* an image gives the magnitudes over its square; a falloff over the disc */
        const double m = im ? rpl_edit_image_sample(im, u, t) : rpl_edit_falloff_eval(x->falloff, u, t);
        for (int k = 0; k < 3; k++)
            disp[3 * i + k] = x->along_normal ? m * x->amount * r.normal[3 * i + k] : m * x->offset[k];
    }
    rpl_edit_group g;
    st = rpl_edit_engine_group_from_global(e, x->frame, x->level, r.vert, r.n, disp, &g);
    if (st >= 0)
        st = add_group(s, &g, x->keys, x->nkeys, diag);
    free(disp);
    rpl_edit_region_free(&r);
    return st;
}

int rpl_edit_author_emboss(rpl_edit_engine *e, const rpl_mesh *mesh, rpl_edit_set *s,
                           const rpl_emboss_edit *x, rpl_diag *diag)
{
    const rpl_edit_image *im = x->image;
    if (!im || !im->pix || im->width == 0 || im->height == 0)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "emboss: needs an image (a grayscale height image)");
    if (!isfinite(x->depth))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "emboss: depth not finite");
    rpl_edit_keys keys; /* checked before any work */
    int st = rpl_edit_keys_from_pairs(&keys, x->keys, x->nkeys, diag);
    if (st < 0)
        return st;
    rpl_edit_keys_free(&keys);
    if ((st = check_level(e, x->frame, x->level, diag)) < 0)
        return st;
    rpl_edit_region r;
    if ((st = area_region(&r, e, mesh, x->frame, &x->area, diag)) < 0)
        return st;
    double *target = malloc(sizeof(double) * 3 * (r.n ? r.n : 1));
    const uint32_t before = s->ngroups;
    if (!target) {
        st = RPL_ERR_NOMEM;
        goto done;
    }
    rpl_edit_engine_frames0(e, x->frame, e->F0); /* xg: the frame's positions */
    for (uint32_t i = 0; i < r.n; i++) {
        const double h = x->depth * rpl_edit_image_sample(im, r.st[2 * i], r.st[2 * i + 1]);
        for (int k = 0; k < 3; k++)
            target[3 * i + k] = e->xg[3 * (size_t)r.vert[i] + k] + h * r.normal[3 * i + k];
    }
    st = rpl_edit_engine_emboss(e, x->frame, x->level, r.vert, r.n, target, s, diag);
    /* the emboss's groups share its temporal keys */
    for (uint32_t i = before; i < s->ngroups && st >= 0; i++)
        st = rpl_edit_keys_from_pairs(&s->groups[i].keys, x->keys, x->nkeys, diag);
    if (st < 0) { /* the set as it was */
        if (diag)
            diag->code = st;
        while (s->ngroups > before)
            rpl_edit_group_free(&s->groups[--s->ngroups]);
    }
done:
    free(target);
    rpl_edit_region_free(&r);
    return st;
}

int rpl_edit_author_constraint(rpl_edit_engine *e, rpl_edit_set *s,
                               const rpl_constraint_edit *x, rpl_diag *diag)
{
    int st = rpl_edit_check_index(diag, "vertex", x->vertex, e->nverts);
    if (st >= 0)
        st = check_level(e, 0, x->level, diag);
    if (st < 0) {
        if (diag)
            diag->code = st;
        return st;
    }
    if (!(x->weight >= 0 && x->weight <= 1))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "'weight' must be in [0, 1]");
    if (x->ntrajectory ? !x->trajectory || !finite_n(x->trajectory, 3 * (size_t)x->ntrajectory)
                       : !finite_n(x->target, 3))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "constraint: target or trajectory not finite");
    rpl_edit_constraint k;
    memset(&k, 0, sizeof k);
    k.vertex = x->vertex;
    k.level = x->level;
    k.weight = x->weight;
    memcpy(k.target, x->target, sizeof k.target);
    k.ntraj = x->ntrajectory;
    k.traj = (double *)x->trajectory; /* only copied */
    st = rpl_edit_keys_from_pairs(&k.keys, x->keys, x->nkeys, diag);
    if (st >= 0)
        st = rpl_edit_set_add_constraint(s, &k);
    rpl_edit_keys_free(&k.keys);
    return st;
}
