/* Internal: area-weighted vertex normals and the angle between two of them, as the normal
 * error of docs/metrics.md defines them (the peer harness's eval.py Reference.normals).
 * Shared by the metrics and by the codec's error reporting, so both measure the same thing.
 */
#ifndef RPL_COMMON_NORMALS_H
#define RPL_COMMON_NORMALS_H

#include <stddef.h>
#include <stdint.h>

/** Fills vn (3*nverts doubles) with the area-weighted vertex normals of pos (3*nverts
 * floats): the sum of the unnormalised normals (p1 - p0) x (p2 - p0), |.| = twice the area,
 * of the triangles that use the vertex, in double from the float positions. A triangle
 * with a repeated corner contributes an exact zero; a vertex no triangle uses gets (0,0,0).
 * Indices must be < nverts. Deterministic: the same positions give bit-identical normals. */
void rpl_vertex_normals(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                        const float *pos, double *vn);

/** The decoder's output normals: the normals of rpl_vertex_normals() scaled to unit length,
 * out[stride v + c] = l > 0 ? (float)(n[c] / l) : 0 with l = sqrt(n0 n0 + n1 n1 + n2 n2) (a
 * vertex no triangle uses gets 0, 0, 0). scratch: 4 * nverts doubles. The same bits from the
 * C reference and the AVX2 version (picked from the CPU, common/kernels.h; tests/test_kernels
 * compares them). No allocation. */
void rpl_vertex_normals_unit(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                             const float *pos, double *scratch, float *out, size_t stride);

/** The C reference of rpl_vertex_normals_unit() (the tests' comparison). */
void rpl_vertex_normals_unit_c(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                               const float *pos, double *scratch, float *out, size_t stride);

/** The length at or below which a vertex normal is degenerate: 1e-12 * max(diag, 1e-30)^2,
 * diag being the bounding-box diagonal of the original sequence (eval.py's threshold; the
 * normal is a sum of cross products, so it scales as a squared length). */
double rpl_normal_threshold(double diag);

/** The angle in degrees between the non-degenerate vectors a and b of lengths la and lb
 * (la, lb > 0): atan2(|ua x ub|, ua . ub) on the unit vectors ua = a/la, ub = b/lb. The
 * atan2 form is accurate at every angle (acos of the dot product is not near 0 and 180).
 * Identical inputs give exactly 0: every cross component is then x*y - y*x = 0 (no FMA
 * contraction, -ffp-contract=off) and the dot product is positive. */
double rpl_normal_angle_deg(const double a[3], double la, const double b[3], double lb);

#endif
