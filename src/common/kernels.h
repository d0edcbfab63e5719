/* Internal: the hot loops of σ (common/sweep.h), of the local frames (common/frames.h) and
 * of window coding's integer reconstruction (common/wintransform.h, winmodel.h) behind one
 * table of function pointers, as dav1d's DSP tables: the C reference of every kernel, and
 * versions on vectors of 4 doubles (GCC / clang vector extensions, kernels_vec.c) built
 * twice, for the baseline instruction set (the frames and the small kernels; σ's sweeps lose
 * there, measured, and keep the C reference) and, on x86, for AVX2 (every kernel; the window
 * kernels are AVX2 intrinsics in their own files), picked at run time from the CPU.
 *
 * Same bits: every version computes, for every result, the same IEEE 754 operations (+, -,
 * *, /, sqrt, double -> float) on the same operands in the same order as the C reference;
 * a vector lane is one scalar computation, never a reassociated sum. The project builds with
 * -ffp-contract=off, so no multiply-add is fused in any of them. The window kernels are
 * integer code and give the reference's integers. tests/test_kernels.c runs every version
 * available on the machine against the C reference on random data and compares the bits
 * (checkasm style); tests/pyramid_hash compares whole pyramids.
 *
 * Layout: the vector versions of the position kernels need the padded position layout, 4
 * doubles per vertex (x, y, z, 0: one 32-byte load per vertex), which wavelet_only pyramids
 * use (pyramid.h); with stride 3 every position kernel is the C reference. The fourth double
 * of every vertex is 0 and stays 0 (the C reference only copies it; the vector versions add
 * products w * 0, which are +-0, to sums that start at +0).
 *
 * Threads: a table is filled once (per pyramid; per window model) and read only; every
 * kernel is reentrant and allocates nothing. */
#ifndef RPL_COMMON_KERNELS_H
#define RPL_COMMON_KERNELS_H

#include <stddef.h>
#include <stdint.h>

#include "common/frames.h"
#include "common/sweep.h"

struct rpl_win_basis; /* common/wintransform.h */

/* Which vector sets this build has: GCC or clang (vector extensions, target attributes),
 * unless RPL_NO_VECTOR_KERNELS (meson -Dvector_kernels=false) keeps the C reference only. */
#if (defined(__GNUC__) || defined(__clang__)) && !defined(RPL_NO_VECTOR_KERNELS)
#define RPL_KERNELS_VEC 1
#else
#define RPL_KERNELS_VEC 0
#endif
#if RPL_KERNELS_VEC && defined(__x86_64__)
#define RPL_KERNELS_AVX2 1
#else
#define RPL_KERNELS_AVX2 0
#endif

/** Kernel sets (rpl_cpu_flags()). */
enum {
    RPL_CPU_VEC = 1 << 0,  /**< vector extensions at the build's baseline instruction set:
                                the frames, detail add and float conversion */
    RPL_CPU_AVX2 = 1 << 1, /**< x86 AVX2 (and the OS saves its registers): every kernel */
    RPL_CPU_ALL = RPL_CPU_VEC | RPL_CPU_AVX2,
};

/** The kernel sets this build and this CPU support. Thread-safe (no state of its own). */
unsigned rpl_cpu_flags(void);

typedef struct rpl_kernels {
    /** rpl_sweep_run() */
    void (*sweep_run)(const rpl_sweep_plan *s, double step, double *x, const double *base);
    /** rpl_sweep_base() */
    void (*sweep_base)(const rpl_sweep_plan *s, const double *x, double *base);
    /** rpl_start_run() */
    void (*start_run)(const rpl_start_plan *s, double *x);
    /** σ's first step: fine vertex v = coarse vertex parent[v] for the n vertices v of list
     * (rpl_start_plan's cluster list), or for v < n (list NULL); stride doubles each, the
     * table's */
    void (*cluster)(double *fine, const double *coarse, const uint32_t *parent,
                    const uint32_t *list, uint32_t n);
    /** rpl_frames_compute() */
    void (*frames_compute)(const rpl_frame_stencil *s, const double *xyz, double *frames);
    /** rpl_frames_chunk() */
    void (*frames_chunk)(const rpl_frame_stencil *s, const double *xyz, uint32_t from,
                         uint32_t count, const uint32_t **off, double *frames);
    /** rpl_frames_details() */
    void (*frames_details)(const rpl_frame_stencil *s, const double *xyz, const int32_t *q,
                           double sn, double st, const double *scale, int tangent, double *g);
    /** x[odd[i]] += g[i] for i < n, 3-vectors (stride doubles each, the table's) */
    void (*add_details)(double *x, const uint32_t *odd, uint32_t n, const double *g);
    /** out[3 v + c] = (float)x[stride v + c] for v < n; returns the first v whose three
     * floats are not all finite, or n */
    uint32_t (*to_float)(const double *x, uint32_t n, float *out);
    /* Window coding's integer kernels (any stride: they do not touch positions). */
    /** rpl_win_residual()'s common case (common/wintransform.h: 0 < nk <= L, sum_k |c[k]| <
     * 2^16, exact in 32 bits): r[t * stride] for t < L and returns 1, or returns 0 having
     * written nothing (the caller sums in 64 bits) */
    int (*win_residual)(const struct rpl_win_basis *w, const int32_t *c, uint32_t nk,
                        int32_t *r, size_t stride);
    /** row[i] = rpl_win_value(p ? p[i] : 0, r[i]) for i < n (common/winmodel.c: a band's
     * frame values whose prediction is a value per entry, or 0) */
    void (*win_values)(size_t n, const int32_t *r, const int32_t *p, int32_t *row);
} rpl_kernels;

/** Fills k for position arrays of stride (3 or 4) doubles per vertex: each kernel the best
 * version among the sets flags allows (flags & rpl_cpu_flags(); 0: the C reference
 * everywhere). The CPU is asked here, once: callers keep the table (a pyramid's, the window
 * model's) instead of choosing per call. */
void rpl_kernels_init(rpl_kernels *k, uint32_t stride, unsigned flags);

/* Not for callers: kernels_vec.c's sets, installed over the C reference by
 * rpl_kernels_init() (stride 4 only), and the AVX2 rpl_vertex_normals_unit() (normals.h
 * picks it; it leaves rpl_vertex_normals()'s sums in scratch, 4 doubles per vertex). */
void rpl_kernels_set_vec(rpl_kernels *k);
void rpl_kernels_set_avx2(rpl_kernels *k);
/* Not for callers: the window kernels' C references and AVX2 versions (wintransform.c,
 * winmodel.c), installed by rpl_kernels_init(). */
int rpl_win_residual_small_c(const struct rpl_win_basis *w, const int32_t *c, uint32_t nk,
                             int32_t *r, size_t stride);
void rpl_win_values_c(size_t n, const int32_t *r, const int32_t *p, int32_t *row);
#if RPL_KERNELS_AVX2
int rpl_win_residual_small_avx2(const struct rpl_win_basis *w, const int32_t *c, uint32_t nk,
                                int32_t *r, size_t stride);
void rpl_win_values_avx2(size_t n, const int32_t *r, const int32_t *p, int32_t *row);
#endif
void rpl_vertex_normals_unit_avx2(const uint32_t *tris, uint32_t ntris, uint32_t nverts,
                                  const float *pos, double *scratch, float *out, size_t stride);

#endif
