/* Area-weighted vertex normals; see normals.h. */
#include "common/normals.h"

#include "common/kernels.h"

#include <math.h>
#include <string.h>

void rpl_vertex_normals(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                        const float *pos, double *vn)
{
    memset(vn, 0, sizeof(double) * 3 * (size_t)nverts);
    for (uint32_t t = 0; t < ntris; t++) {
        const uint32_t *tr = tris + 3 * (size_t)t;
        const uint32_t i0 = tr[0], i1 = tr[1], i2 = tr[2];
        const float *p0 = pos + 3 * (size_t)i0, *p1 = pos + 3 * (size_t)i1,
                    *p2 = pos + 3 * (size_t)i2;
        /* float differences are exact or nearly so in double */
        double u[3], v[3];
        for (int c = 0; c < 3; c++) {
            u[c] = (double)p1[c] - (double)p0[c];
            v[c] = (double)p2[c] - (double)p0[c];
        }
        const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                             u[0] * v[1] - u[1] * v[0]};
        for (int c = 0; c < 3; c++) {
            vn[3 * (size_t)i0 + c] += n[c];
            vn[3 * (size_t)i1 + c] += n[c];
            vn[3 * (size_t)i2 + c] += n[c];
        }
    }
}

void rpl_vertex_normals_unit_c(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                               const float *pos, double *scratch, float *out, size_t stride)
{
    rpl_vertex_normals(tris, ntris, nverts, pos, scratch);
    for (uint32_t v = 0; v < nverts; v++) {
        const double *n = scratch + 3 * (size_t)v;
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        float *o = out + stride * v;
        for (int c = 0; c < 3; c++)
            o[c] = l > 0 ? (float)(n[c] / l) : 0.0f;
    }
}

void rpl_vertex_normals_unit(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                             const float *pos, double *scratch, float *out, size_t stride)
{
#if RPL_KERNELS_AVX2
    if (rpl_cpu_flags() & RPL_CPU_AVX2) {
        rpl_vertex_normals_unit_avx2(tris, ntris, nverts, pos, scratch, out, stride);
        return;
    }
#endif
    rpl_vertex_normals_unit_c(tris, ntris, nverts, pos, scratch, out, stride);
}

double rpl_normal_threshold(double diag)
{
    const double d = diag > 1e-30 ? diag : 1e-30;
    return 1e-12 * d * d;
}

double rpl_normal_angle_deg(const double a[3], double la, const double b[3], double lb)
{
    static const double DEG = 57.295779513082320876798154814105; /* 180 / pi */
    const double x[3] = {a[0] / la, a[1] / la, a[2] / la};
    const double y[3] = {b[0] / lb, b[1] / lb, b[2] / lb};
    const double cr[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                          x[0] * y[1] - x[1] * y[0]};
    const double s = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
    const double c = x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    return atan2(s, c) * DEG;
}
