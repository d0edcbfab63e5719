/* Synthetic animations; see synth.h. Positions are computed in double and rounded once, so
 * every platform produces the same floats. */
#include "synth.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

static int alloc_anim(rpl_anim *a, uint32_t nverts, uint32_t ntris, uint32_t nframes,
                      uint32_t nuvs)
{
    memset(a, 0, sizeof *a);
    a->mesh.nverts = nverts;
    a->mesh.ntris = ntris;
    a->mesh.npolys = ntris;
    a->nframes = nframes;
    a->frame_rate = 25.0;
    a->mesh.tris = malloc(sizeof(uint32_t) * 3 * (size_t)ntris);
    a->frames = malloc(sizeof(float) * 3 * (size_t)nverts * nframes);
    if (nuvs) {
        a->mesh.nuvs = nuvs;
        a->mesh.uvs = malloc(sizeof(float) * 2 * (size_t)nuvs);
        a->mesh.tri_uvs = malloc(sizeof(uint32_t) * 3 * (size_t)ntris);
    }
    if (!a->mesh.tris || !a->frames || (nuvs && (!a->mesh.uvs || !a->mesh.tri_uvs))) {
        rpl_anim_free(a);
        return RPL_ERR_NOMEM;
    }
    return RPL_OK;
}

int synth_grid(rpl_anim *a, unsigned nx, unsigned ny, unsigned nframes)
{
    if (!a || nx < 1 || ny < 1 || nframes < 1)
        return RPL_ERR_INVALID_ARG;
    uint32_t nv = (nx + 1) * (ny + 1), nt = 2 * nx * ny;
    int st = alloc_anim(a, nv, nt, nframes, nv);
    if (st)
        return st;
    uint32_t *t = a->mesh.tris;
    for (unsigned j = 0; j < ny; j++)
        for (unsigned i = 0; i < nx; i++) {
            uint32_t v00 = j * (nx + 1) + i, v10 = v00 + 1, v01 = v00 + nx + 1, v11 = v01 + 1;
            *t++ = v00; *t++ = v10; *t++ = v11;
            *t++ = v00; *t++ = v11; *t++ = v01;
        }
    memcpy(a->mesh.tri_uvs, a->mesh.tris, sizeof(uint32_t) * 3 * nt);
    for (unsigned j = 0; j <= ny; j++)
        for (unsigned i = 0; i <= nx; i++) {
            uint32_t v = j * (nx + 1) + i;
            a->mesh.uvs[2 * v] = (float)((double)i / nx);
            a->mesh.uvs[2 * v + 1] = (float)((double)j / ny);
        }
    for (unsigned f = 0; f < nframes; f++) {
        double ph = 2 * PI * f / (nframes > 1 ? nframes : 1);
        float *p = a->frames + (size_t)3 * nv * f;
        for (unsigned j = 0; j <= ny; j++)
            for (unsigned i = 0; i <= nx; i++) {
                double x = (double)i / nx, y = (double)j / ny;
                uint32_t v = j * (nx + 1) + i;
                p[3 * v] = (float)x;
                p[3 * v + 1] = (float)y;
                p[3 * v + 2] = (float)(0.1 * y * sin(2 * PI * x * 1.5 - ph));
            }
    }
    return RPL_OK;
}

int synth_sphere(rpl_anim *a, unsigned nlat, unsigned nlon, unsigned nframes)
{
    if (!a || nlat < 2 || nlon < 3 || nframes < 1)
        return RPL_ERR_INVALID_ARG;
    uint32_t nv = 2 + (nlat - 1) * nlon, nt = 2 * nlon * (nlat - 1);
    int st = alloc_anim(a, nv, nt, nframes, 0);
    if (st)
        return st;
    /* vertex 0 = north pole, 1 + (b-1)*nlon + s = ring b (1..nlat-1), segment s, nv-1 = south */
    uint32_t *t = a->mesh.tris, south = nv - 1;
    for (unsigned s = 0; s < nlon; s++) {
        unsigned s1 = (s + 1) % nlon;
        *t++ = 0; *t++ = 1 + s; *t++ = 1 + s1;
        for (unsigned b = 1; b + 1 < nlat; b++) {
            uint32_t a0 = 1 + (b - 1) * nlon + s, a1 = 1 + (b - 1) * nlon + s1;
            uint32_t b0 = a0 + nlon, b1 = a1 + nlon;
            *t++ = a0; *t++ = b0; *t++ = b1;
            *t++ = a0; *t++ = b1; *t++ = a1;
        }
        uint32_t l0 = 1 + (nlat - 2) * nlon + s, l1 = 1 + (nlat - 2) * nlon + s1;
        *t++ = l0; *t++ = south; *t++ = l1;
    }
    for (unsigned f = 0; f < nframes; f++) {
        double ph = 2 * PI * f / (nframes > 1 ? nframes : 1);
        float *p = a->frames + (size_t)3 * nv * f;
        for (uint32_t v = 0; v < nv; v++) {
            double th, phi;
            if (v == 0) { th = 0; phi = 0; }
            else if (v == south) { th = PI; phi = 0; }
            else {
                unsigned b = 1 + (v - 1) / nlon, s = (v - 1) % nlon;
                th = PI * b / nlat;
                phi = 2 * PI * s / nlon;
            }
            double r = 1.0 + 0.15 * sin(ph) * cos(2 * th) + 0.05 * sin(3 * phi + ph) * sin(th);
            p[3 * v] = (float)(r * sin(th) * cos(phi));
            p[3 * v + 1] = (float)(r * sin(th) * sin(phi));
            p[3 * v + 2] = (float)(r * cos(th) * (1.0 + 0.2 * sin(ph)));
        }
    }
    return RPL_OK;
}

int synth_morph(rpl_anim *a, unsigned nlat, unsigned nlon, unsigned nframes)
{
    int st = synth_sphere(a, nlat, nlon, nframes);
    if (st)
        return st;
    const uint32_t nv = a->mesh.nverts, south = nv - 1;
    for (unsigned f = 0; f < nframes; f++) {
        double tt = nframes > 1 ? (double)f / (nframes - 1) : 0.0;
        float *p = a->frames + (size_t)3 * nv * f;
        for (uint32_t v = 0; v < nv; v++) {
            double th = 0, phi = 0;
            if (v == south)
                th = PI;
            else if (v) {
                th = PI * (1 + (v - 1) / nlon) / nlat;
                phi = 2 * PI * ((v - 1) % nlon) / nlon;
            }
            /* crowd the parameter towards the pole, twist, elongate, add bumps */
            double th2 = PI * pow(th / PI, 1.0 + 1.5 * tt);
            double ph2 = phi + 0.6 * tt * sin(th2) * sin(2.0 * phi);
            double r = 1.0 + 0.25 * tt * sin(5.0 * th2) * cos(3.0 * ph2);
            p[3 * v] = (float)(r * sin(th2) * cos(ph2));
            p[3 * v + 1] = (float)(r * sin(th2) * sin(ph2));
            p[3 * v + 2] = (float)((1.0 + 1.5 * tt) * r * cos(th2));
        }
    }
    return RPL_OK;
}

int synth_two_components(rpl_anim *a, unsigned n, unsigned nframes)
{
    if (!a || n < 3 || nframes < 1)
        return RPL_ERR_INVALID_ARG;
    rpl_anim g, s;
    int st = synth_grid(&g, n, n, nframes);
    if (st)
        return st;
    st = synth_sphere(&s, n, n, nframes);
    if (st) {
        rpl_anim_free(&g);
        return st;
    }
    uint32_t gv = g.mesh.nverts, nv = gv + s.mesh.nverts, nt = g.mesh.ntris + s.mesh.ntris;
    st = alloc_anim(a, nv, nt, nframes, 0);
    if (!st) {
        memcpy(a->mesh.tris, g.mesh.tris, sizeof(uint32_t) * 3 * g.mesh.ntris);
        for (uint32_t i = 0; i < 3 * s.mesh.ntris; i++)
            a->mesh.tris[3 * g.mesh.ntris + i] = s.mesh.tris[i] + gv;
        for (unsigned f = 0; f < nframes; f++) {
            float *p = a->frames + (size_t)3 * nv * f;
            memcpy(p, g.frames + (size_t)3 * gv * f, sizeof(float) * 3 * gv);
            const float *q = s.frames + (size_t)3 * s.mesh.nverts * f;
            for (uint32_t v = 0; v < s.mesh.nverts; v++) {
                p[3 * (gv + v)] = q[3 * v] + 3.0f;
                p[3 * (gv + v) + 1] = q[3 * v + 1];
                p[3 * (gv + v) + 2] = q[3 * v + 2];
            }
        }
    }
    rpl_anim_free(&g);
    rpl_anim_free(&s);
    return st;
}

int synth_riders(rpl_anim *a, unsigned nlat, unsigned nlon, unsigned nriders, unsigned nframes)
{
    if (!a || nlat < 2 || nlon < 3 || nriders < 1 || nframes < 1)
        return RPL_ERR_INVALID_ARG;
    rpl_anim s;
    int st = synth_sphere(&s, nlat, nlon, nframes);
    if (st)
        return st;
    const uint32_t sv = s.mesh.nverts, nv = sv + 4 * nriders, nt = s.mesh.ntris + 4 * nriders;
    if (nriders > sv - 2) {
        rpl_anim_free(&s);
        return RPL_ERR_INVALID_ARG;
    }
    st = alloc_anim(a, nv, nt, nframes, 0);
    if (st) {
        rpl_anim_free(&s);
        return st;
    }
    memcpy(a->mesh.tris, s.mesh.tris, sizeof(uint32_t) * 3 * s.mesh.ntris);
    /* each rider a closed tetrahedron (4 faces, outward or not: the codec does not care) */
    static const uint32_t tet[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
    for (unsigned k = 0; k < nriders; k++)
        for (unsigned f = 0; f < 4; f++)
            for (unsigned e = 0; e < 3; e++)
                a->mesh.tris[3 * (s.mesh.ntris + 4 * k + f) + e] = sv + 4 * k + tet[f][e];
    for (unsigned f = 0; f < nframes; f++) {
        const double tt = nframes > 1 ? (double)f / (nframes - 1) : 0.0;
        /* the whole body travels a curve and turns about z: the riders follow it */
        const double ang = 1.2 * tt, ca = cos(ang), sa = sin(ang);
        const double ox = 3.0 * tt, oy = 1.5 * sin(PI * tt), oz = 0.5 * tt * tt;
        const float *q = s.frames + (size_t)3 * sv * f;
        float *p = a->frames + (size_t)3 * nv * f;
        double body[3];
        for (uint32_t v = 0; v < nv; v++) {
            double x, y, z;
            if (v < sv) {
                x = q[3 * v], y = q[3 * v + 1], z = q[3 * v + 2];
            } else {
                /* rider k sits on sphere vertex 1 + k * (sv - 2) / nriders, its corners a
                 * small tetrahedron just outside, wobbling a little on its own */
                const uint32_t k = (v - sv) / 4, c = (v - sv) % 4;
                const uint32_t on = 1 + (uint32_t)((uint64_t)k * (sv - 2) / nriders);
                for (int i = 0; i < 3; i++)
                    body[i] = q[3 * on + i];
                const double r = sqrt(body[0] * body[0] + body[1] * body[1] + body[2] * body[2]);
                const double out = 1.0 + 0.08 / (r > 0 ? r : 1);
                static const double corner[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1},
                                                    {-1, -1, 1}};
                const double w = 0.01 * sin(2 * PI * tt * 2 + k);
                x = body[0] * out + 0.04 * corner[c][0] + w;
                y = body[1] * out + 0.04 * corner[c][1];
                z = body[2] * out + 0.04 * corner[c][2] - w;
            }
            p[3 * v] = (float)(ca * x - sa * y + ox);
            p[3 * v + 1] = (float)(sa * x + ca * y + oy);
            p[3 * v + 2] = (float)(z + oz);
        }
    }
    rpl_anim_free(&s);
    return RPL_OK;
}

int synth_debris(rpl_anim *a, unsigned ntris, unsigned nframes)
{
    if (!a || ntris < 1 || nframes < 1)
        return RPL_ERR_INVALID_ARG;
    const uint32_t nv = 3 * ntris;
    int st = alloc_anim(a, nv, ntris, nframes, 0);
    if (st)
        return st;
    for (uint32_t i = 0; i < nv; i++)
        a->mesh.tris[i] = i;
    unsigned side = 1;
    while ((uint64_t)side * side * side < ntris)
        side++;
    for (unsigned f = 0; f < nframes; f++) {
        const double tt = nframes > 1 ? (double)f / (nframes - 1) : 0.0;
        const double ang = 0.8 * tt, ca = cos(ang), sa = sin(ang);
        float *p = a->frames + (size_t)3 * nv * f;
        for (uint32_t k = 0; k < ntris; k++) {
            /* the grid cell of triangle k, jittered by a fixed hash of k */
            const uint32_t h = k * 2654435761u;
            const double cx = (k % side + 0.3 * ((h & 255) / 255.0)) / side,
                         cy = (k / side % side + 0.3 * ((h >> 8 & 255) / 255.0)) / side,
                         cz = (k / side / side + 0.3 * ((h >> 16 & 255) / 255.0)) / side;
            const double spin = 2 * PI * tt + k, s = 0.2 / side;
            for (unsigned c = 0; c < 3; c++) {
                const double a0 = spin + 2 * PI * c / 3;
                const double x = cx + s * cos(a0), y = cy + s * sin(a0),
                             z = cz + 0.1 * sin(2 * PI * (tt + cx));
                float *q = p + 3 * (3 * (size_t)k + c);
                q[0] = (float)(ca * x - sa * y);
                q[1] = (float)(sa * x + ca * y);
                q[2] = (float)z;
            }
        }
    }
    return RPL_OK;
}
