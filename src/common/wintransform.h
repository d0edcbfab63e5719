/* Internal: the temporal transforms of window coding (docs/bitstream.md "Codec v4"): each
 * coefficient entry's trajectory over a window of L <= RPL_WIN_MAX frames, minus its
 * prediction, is coded as L transform coefficients, so that the few temporal dimensions the
 * motion lives in are coded once per window instead of as a change every frame.
 *
 * Two orthonormal bases of length L (phi_k(t), k the frequency, t the frame in the window):
 *   RPL_WIN_DCT  DCT-II:  phi_k(t) = a_k cos(pi (2t + 1) k / (2L)), a_0 = sqrt(1/L), else
 *                sqrt(2/L): for residuals with no known end (intra);
 *   RPL_WIN_DST  DST-VII: phi_k(t) = 2 / sqrt(2L + 1) sin(pi (2k + 1)(t + 1) / (2L + 1)):
 *                the Karhunen-Loeve basis of a trajectory that starts from a known value
 *                (it vanishes at t = -1, the frame the prediction comes from), as AV1's
 *                and VVC's ADST / DST-VII are for intra residuals that grow away from their
 *                predicted edge.
 * Codec v4 ties the basis to the band's mode (DCT-II for intra and long, DST-VII for delta
 * and linear); codec v5 codes it per band and window ("Codec v5"): a predicted residual
 * whose trajectory does not start from 0 is often cheaper in DCT-II.
 *
 * Exactness: the decoder's inverse is integer arithmetic on a table of the basis scaled by
 * 2^RPL_WIN_BASIS_BITS and rounded; the table is computed from the definitions above with
 * IEEE operations only (+, -, *, /, sqrt, floor; a sine and cosine of our own by exact
 * argument reduction and a fixed polynomial, not libm's), so it is the same on every build
 * and platform. The reconstruction is fixed-point with RPL_WIN_FRAC fractional bits (units
 * of step / 2^RPL_WIN_FRAC): the synthesis takes it as quantised values of steps scaled by
 * 2^-RPL_WIN_FRAC, which is exact. The encoder's forward transform is the transpose of the
 * same table (doubles), so quantising in the transform domain with step 1 costs, per frame,
 * the error of quantising with the frame's step.
 *
 * Threads: a basis is immutable after rpl_win_basis_init(); no allocation anywhere. */
#ifndef RPL_COMMON_WINTRANSFORM_H
#define RPL_COMMON_WINTRANSFORM_H

#include <stddef.h>
#include <stdint.h>

#include "common/kernels.h"

/** Largest window (frames). */
#define RPL_WIN_MAX 32
/** Fractional bits of a window frame's reconstructed values. */
#define RPL_WIN_FRAC 4
/** The basis table's scale: phi * 2^RPL_WIN_BASIS_BITS, rounded. */
#define RPL_WIN_BASIS_BITS 14

enum { RPL_WIN_DCT = 0, RPL_WIN_DST = 1, RPL_WIN_KINDS = 2 };
/** The third table of band 0 (codec v5, docs/bitstream.md "Codec v5"): a window's learned
 * basis (rpl_win_basis_learned()), in wm->basis[RPL_WIN_LEARNED]. */
#define RPL_WIN_LEARNED 2
#define RPL_WIN_TABLES 3
/** A learned vector's entries are q / 2^RPL_WIN_LEARN_BITS, |q| <= 2^RPL_WIN_LEARN_BITS. */
#define RPL_WIN_LEARN_BITS 7
/** The most learned vectors of a window (r). */
#define RPL_WIN_LEARN_MAX 8

typedef struct rpl_win_basis {
    uint32_t len;                              /**< L, 1 .. RPL_WIN_MAX */
    unsigned kind;                             /**< RPL_WIN_DCT or RPL_WIN_DST */
    int32_t b[RPL_WIN_MAX][RPL_WIN_MAX];       /**< b[k][t] = round(phi_k(t) 2^14) */
    double f[RPL_WIN_MAX][RPL_WIN_MAX];        /**< f[k][t] = b[k][t] / 2^14 (forward) */
    double absmax;                             /**< max over t of sum_k |f[k][t]| */
} rpl_win_basis;

/** The basis of kind over L frames (1 <= L <= RPL_WIN_MAX; else L is clamped). */
void rpl_win_basis_init(rpl_win_basis *w, uint32_t len, unsigned kind);

/** The learned basis of L = len frames (1 <= len <= RPL_WIN_MAX) from r <= min(len,
 * RPL_WIN_LEARN_MAX) quantised vectors q[k * len + t] (|q| <= 2^RPL_WIN_LEARN_BITS, checked
 * by the caller): the vectors orthonormalised in order (Gram-Schmidt, each projection
 * removed twice), completed to len vectors by the vectors of the fixed basis `kind`
 * (RPL_WIN_DCT or RPL_WIN_DST) of length len orthonormalised against them, the one with the largest remaining norm first (ties: the
 * lowest frequency), then scaled to the table as the fixed bases are. Doubles with IEEE
 * operations in a fixed order only (+, -, *, /, sqrt): the same table on every build, so
 * the decoder stays integer-exact. Every entry is within +-2^14 (a unit vector's), the
 * bound rpl_win_residual()'s sums rely on. Returns 0, or k + 1 when vector k keeps less than
 * half its norm after the vectors before it are removed (a degenerate basis: the caller's
 * RPL_ERR_FORMAT; w is then unusable). kind becomes RPL_WIN_LEARNED. */
int rpl_win_basis_learned(rpl_win_basis *w, uint32_t len, const int32_t *q, uint32_t r,
                          unsigned kind);

/** rpl_win_basis_learned() with the kernel sets cpu (RPL_CPU_*, common/kernels.h, and'd
 * with rpl_cpu_flags(), which rpl_win_basis_learned() passes): the completion's candidates
 * four a vector with RPL_CPU_VEC (AVX2 with RPL_CPU_AVX2), each lane's sums in the scalar
 * loop's order, so every set gives the same rows and table (test_kernels compares them).
 * rows (RPL_WIN_MAX * RPL_WIN_MAX doubles, may be NULL) receives the orthonormal rows
 * before they are scaled to the table, on success. */
int rpl_win_basis_learned_with(rpl_win_basis *w, uint32_t len, const int32_t *q, uint32_t r,
                               unsigned kind, unsigned cpu, double *rows);

/** cos(pi num / den) for den > 0, by exact integer argument reduction and a fixed
 * polynomial: bit-identical on every build (within 2e-16 of the true value). */
double rpl_cos_pi(int64_t num, int64_t den);

/** The forward transform (the encoder's): out[k] = sum_t f[k][t] in[t], k < L. */
void rpl_win_forward(const rpl_win_basis *w, const double *in, double *out);

/** rpl_win_residual() of entries whose coefficients are too large for the 32-bit kernel
 * (k->win_residual): the same values summed in 64 bits, 0 < nk <= L. The C code only. */
void rpl_win_residual_wide(const rpl_win_basis *w, const int32_t *c, uint32_t nk, int32_t *r,
                           size_t stride);

/** One entry's residual trajectory over the window: r[t * stride] = round(sum_k c[k] b[k][t]
 * / 2^(RPL_WIN_BASIS_BITS - RPL_WIN_FRAC)) for t < L, only the k < nk (c[k] = 0 beyond),
 * saturated to +-(2^31 - 1) (RPL_WIN_RES_MAX; only a stream no encoder writes gets there: a
 * window's residuals are bounded by its values' range, +-2^30). Integer arithmetic only:
 * the same on both sides and every build, whichever kernel set k holds (common/kernels.h:
 * the caller's table, filled once; tests/test_kernels compares the sets with the C
 * reference). |c[k]| <= 2^30 keeps every sum within int64. It needs no prediction, so the
 * decoder computes it before the frames the prediction comes from have been played.
 * Reentrant, no allocation. Inline: the decoder calls it per coefficient entry, and most
 * entries of the fine bands have no coefficient (nk = 0). */
static inline void rpl_win_residual(const rpl_kernels *k, const rpl_win_basis *w,
                                    const int32_t *c, uint32_t nk, int32_t *r, size_t stride)
{
    const uint32_t L = w->len;
    if (nk > L)
        nk = L;
    if (nk == 0) {
        /* four frames per step (the stores are strided: a row per frame) */
        uint32_t t = 0;
        for (; t + 4 <= L; t += 4, r += 4 * stride) {
            r[0] = 0;
            r[stride] = 0;
            r[2 * stride] = 0;
            r[3 * stride] = 0;
        }
        for (; t < L; t++, r += stride)
            r[0] = 0;
        return;
    }
    if (!k->win_residual(w, c, nk, r, stride))
        rpl_win_residual_wide(w, c, nk, r, stride);
}

/** Largest residual magnitude (rpl_win_residual()). */
#define RPL_WIN_RES_MAX INT32_MAX

/** A frame's value of an entry from its prediction and its residual: clamp(pred + r) to
 * +-2^30 (RPL_QUANT_MAX). */
static inline int32_t rpl_win_value(int32_t pred, int32_t r)
{
    const int64_t x = (int64_t)pred + r;
    return (int32_t)(x > (1 << 30) ? (1 << 30) : x < -(1 << 30) ? -(1 << 30) : x);
}

/** One entry's reconstruction over the window: v[t * stride] = rpl_win_value(pred[t],
 * rpl_win_residual()'s r[t]) for t < L (the encoder's, band by band; k: the kernels, as
 * there). */
void rpl_win_inverse(const rpl_kernels *k, const rpl_win_basis *w, const int32_t *c, uint32_t nk,
                     const int32_t *pred, int32_t *v, size_t stride);

#endif
