/* Internal: the normal error of a trial's reconstructed frame (encode/blockcode.c, measure()):
 * the sum over the vertices whose input normal is not degenerate of the chord |u - v|
 * between the input's and the reconstruction's unit vertex normals (area-weighted,
 * common/normals.h), sqrt(2) where only the reconstruction's normal is degenerate.
 *
 * Split in two so that the input's side is done once per frame however many codings of it
 * are measured (the block trial's two branches, the window search's candidates):
 * rpl_measure_unit() keeps the input's unit normals, rpl_measure_chords() sums against them.
 *
 * The squared position error is here too (rpl_measure_sq_err()).
 *
 * Same bits: every version returns the sum the scalar reference returns, bit for bit: each
 * vertex normal is rpl_vertex_normals()'s (the triangles' cross products in double, added to
 * their corners in triangle order), each length sqrt((x x + y y) + z z), each unit component
 * one IEEE quotient, each chord sqrt((d0 d0 + d1 d1) + d2 d2), and the chords summed in vertex
 * order (the project builds with -ffp-contract=off; the AVX2 version is built without FMA).
 * tests/test_kernels.c compares every version the machine has with the reference.
 *
 * Versions: the C reference and, on x86-64, AVX2 (a function target attribute), picked at
 * run time from the CPU (common/kernels.h's rpl_cpu_flags()).
 *
 * Threads: reentrant; no allocation (the caller's arrays). */
#ifndef RPL_ENCODE_MEASURE_H
#define RPL_ENCODE_MEASURE_H

#include <stddef.h>
#include <stdint.h>

/** Doubles per vertex of rpl_measure_unit()'s output and of the chords' scratch. */
#define RPL_MEASURE_STRIDE 4

/** The input frame's side: un[4 v .. 4 v + 2] = n / |n| and un[4 v + 3] = 1 for each vertex
 * v whose area-weighted normal n (positions pos, 3 floats per vertex) has |n| > thr; all 0
 * for the others. un: 4 * nverts doubles. */
typedef void (*rpl_measure_unit_fn)(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                                    const float *pos, double thr, double *un);

/** The sum of the chords between un (rpl_measure_unit() of the input) and the unit normals
 * of rec (3 floats per vertex), over the vertices where un's flag is 1; sqrt(2) for those
 * where rec's |n| <= thr. scratch: 4 * nverts doubles, overwritten. */
typedef double (*rpl_measure_chords_fn)(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                                        const float *rec, double thr, const double *un,
                                        double *scratch);

/** The sum of (rec[i] - x[i])^2 over i < n, each difference in double, summed in i order. */
typedef double (*rpl_measure_sq_err_fn)(const float *rec, const float *x, size_t n);

/** The versions among flags & rpl_cpu_flags() (0: the C reference). */
rpl_measure_sq_err_fn rpl_measure_sq_err_get(unsigned flags);
rpl_measure_unit_fn rpl_measure_unit_get(unsigned flags);
rpl_measure_chords_fn rpl_measure_chords_get(unsigned flags);

#endif
