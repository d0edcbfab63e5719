/* The kernel table: the C reference kernels not kept by their modules, the CPU's kernel sets
 * and the choice among them; see kernels.h. */
#include "common/kernels.h"

#include <math.h>
#include <string.h>

unsigned rpl_cpu_flags(void)
{
    unsigned f = 0;
#if RPL_KERNELS_VEC
    f |= RPL_CPU_VEC;
#endif
#if RPL_KERNELS_AVX2
    /* libgcc / compiler-rt check the CPUID bits and that the OS saves the YMM state */
    if (__builtin_cpu_supports("avx2"))
        f |= RPL_CPU_AVX2;
#endif
    return f;
}

/* C references, one per stride (a constant, so each loop is specialised). */
static inline void cluster_s(double *fine, const double *coarse, const uint32_t *parent,
                             const uint32_t *list, uint32_t n, const size_t stride)
{
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t v = list ? list[i] : i;
        const double *c = coarse + stride * parent[v];
        double *f = fine + stride * v;
        f[0] = c[0];
        f[1] = c[1];
        f[2] = c[2];
        if (stride == 4)
            f[3] = c[3]; /* 0: every later kernel keeps it */
    }
}

static inline void add_details_s(double *x, const uint32_t *odd, uint32_t n, const double *g,
                                 const size_t stride)
{
    for (uint32_t i = 0; i < n; i++)
        rpl_frame_add_global(x + stride * odd[i], g + stride * i);
}

static inline uint32_t to_float_s(const double *x, uint32_t n, float *out, const size_t stride)
{
    uint32_t bad = n;
    for (uint32_t v = 0; v < n; v++) {
        float *o = out + 3 * (size_t)v;
        for (int c = 0; c < 3; c++)
            o[c] = (float)x[stride * v + (size_t)c];
        if (bad == n && !(isfinite(o[0]) && isfinite(o[1]) && isfinite(o[2])))
            bad = v;
    }
    return bad;
}

static void cluster3(double *fine, const double *coarse, const uint32_t *parent,
                     const uint32_t *list, uint32_t n)
{
    cluster_s(fine, coarse, parent, list, n, 3);
}

static void cluster4(double *fine, const double *coarse, const uint32_t *parent,
                     const uint32_t *list, uint32_t n)
{
    cluster_s(fine, coarse, parent, list, n, 4);
}

static void add_details3(double *x, const uint32_t *odd, uint32_t n, const double *g)
{
    add_details_s(x, odd, n, g, 3);
}

static void add_details4(double *x, const uint32_t *odd, uint32_t n, const double *g)
{
    add_details_s(x, odd, n, g, 4);
}

static uint32_t to_float3(const double *x, uint32_t n, float *out)
{
    return to_float_s(x, n, out, 3);
}

static uint32_t to_float4(const double *x, uint32_t n, float *out)
{
    return to_float_s(x, n, out, 4);
}

void rpl_kernels_init(rpl_kernels *k, uint32_t stride, unsigned flags)
{
    /* the C reference first, then the vector sets over it, best last (dav1d's order) */
    k->sweep_run = rpl_sweep_run;
    k->sweep_base = rpl_sweep_base;
    k->start_run = rpl_start_run;
    k->frames_compute = rpl_frames_compute;
    k->frames_chunk = rpl_frames_chunk;
    k->frames_details = rpl_frames_details;
    k->cluster = stride == 4 ? cluster4 : cluster3;
    k->add_details = stride == 4 ? add_details4 : add_details3;
    k->to_float = stride == 4 ? to_float4 : to_float3;
    k->win_residual = rpl_win_residual_small_c;
    k->win_values = rpl_win_values_c;
    flags &= rpl_cpu_flags();
#if RPL_KERNELS_AVX2
    if (flags & RPL_CPU_AVX2) {
        k->win_residual = rpl_win_residual_small_avx2;
        k->win_values = rpl_win_values_avx2;
    }
#endif
    if (stride != 4)
        return;
#if RPL_KERNELS_VEC
    if (flags & RPL_CPU_VEC)
        rpl_kernels_set_vec(k);
#endif
#if RPL_KERNELS_AVX2
    if (flags & RPL_CPU_AVX2)
        rpl_kernels_set_avx2(k);
#endif
}
