/* Internal: the KLT of a window band for its learned basis (encode/winenc.c
 * band_learned(): band 0's, docs/bitstream.md "Codec v5", and the detail bands', "Codec
 * v7"), and the cue that tells, before any trial estimate, whether a learned basis can pay.
 *
 * The cue: a learned basis of r vectors can only pay where the window's KLT leaves less of
 * the covariance's energy beyond its first r vectors than the fixed basis the learned one
 * is completed by (w) leaves beyond its first r: at most a share `tail` of it for some
 * r = 1 .. min(rmax, L - 1) (RPL_WIN_KLT_TAIL for band 0, RPL_WIN_KLT_TAIL_DETAIL for the
 * detail bands). The energy beyond r is what the estimate's squared
 * error and bits come from; where the KLT cannot take most of it, the basis's bits are not
 * paid back (measured on the shared sequences: docs/results.md "Band 0's learned basis by
 * default"). The eigenvalues decide it exactly; the Jacobi sweeps stop as soon as a bound
 * on them (Wielandt-Hoffman: the diagonal, sorted, is within the off-diagonal entries'
 * root sum of squares of the eigenvalues) already says no, which is the exact answer but
 * within a relative margin of 1e-9 of the matrix's norm (the eigenvalues' own rounding).
 *
 * Doubles in a fixed order: the same vectors and the same answer on every build (only the
 * vectors' quantised values reach the stream, so exactness does not depend on it). No
 * allocation; reentrant. */
#ifndef RPL_ENCODE_WINKLT_H
#define RPL_ENCODE_WINKLT_H

#include <stddef.h>
#include <stdint.h>

#include "common/wintransform.h"

/** The largest share of the fixed basis's energy beyond r the KLT may leave beyond r for
 * band 0's learned basis to be tried. */
#define RPL_WIN_KLT_TAIL 0.3
/** The same for a detail band's: its basis's bits are spread over far more coefficients
 * (at least RPL_WIN_LEARN_PER_LEN L, common/winmodel.h), so a smaller compaction pays:
 * the winners measured on elastic-cow and chicken-crossing leave 0.6 .. 0.9 of the fixed
 * basis's tail (docs/results.md "A learned basis for the detail bands"). */
#define RPL_WIN_KLT_TAIL_DETAIL 0.8

/** A detail band's trajectories enter its covariance damped by their energy
 * (rpl_win_cov_damped()): one above this share of the band's mean energy counts for less
 * than its energy (docs/results.md "The detail bands' learned basis by default"). */
#define RPL_WIN_KLT_DAMP 0.25

/** Adds the damped covariance of the n trajectories x (trajectory i the L doubles from
 * x + i RPL_WIN_MAX; 1 <= L <= RPL_WIN_MAX) into the upper triangle t <= t2 of cov: each
 * x_i x_i^T weighted 1 / (e_i + damp mean), e_i = sum_t x_i[t]^2 and mean the n
 * trajectories' mean energy; a zero trajectory adds nothing. With damp > 0, a trajectory far
 * below damp mean counts by its energy (weight ~ 1 / (damp mean), the undamped covariance
 * scaled), one far above it by its direction alone (its outer product of norm ~ 1): a few
 * large motions cannot decide the KLT for the many small ones. The energy-weighted KLT
 * they decided coded the smaller motions (small triangles, where the normal metric is the
 * most sensitive to an error) worse than the fixed basis although the squared error and
 * bits said it paid. Sums in i, then t order: the same on every build. damp 0 and one
 * nonzero trajectory: its outer product over its energy. */
void rpl_win_cov_damped(const double *x, size_t n, uint32_t L, double damp,
                        double cov[RPL_WIN_MAX][RPL_WIN_MAX]);

/** rpl_win_cov_damped() by the version among flags & rpl_cpu_flags() (common/kernels.h; 0: the
 * C reference; RPL_CPU_AVX2: the rows' updates four entries at a time, each entry's one
 * product and sum as the reference's, so the same doubles: tests/test_kernels.c). */
void rpl_win_cov_damped_with(unsigned flags, const double *x, size_t n, uint32_t L, double damp,
                             double cov[RPL_WIN_MAX][RPL_WIN_MAX]);

/** The eigenvectors of the symmetric L x L covariance c (2 <= L <= RPL_WIN_MAX; destroyed)
 * by cyclic Jacobi rotations in a fixed order (p < q, row by row), sweeps until the
 * off-diagonal entries' squares sum below 1e-24 of the matrix's or 40 sweeps: v[k][t], k by
 * decreasing eigenvalue (ties: the lower index), each signed so that its largest entry (the
 * first on a tie) is positive. With a fixed basis w (w->len == L), first the cue above for
 * r <= rmax and the share tail: returns 0 (v unset) where it says a learned basis cannot
 * pay, else 1; with w NULL, always 1 (the vectors; tail unused). */
int rpl_win_klt(double c[RPL_WIN_MAX][RPL_WIN_MAX], uint32_t L, const rpl_win_basis *w,
                uint32_t rmax, double tail, double v[RPL_WIN_MAX][RPL_WIN_MAX]);

#endif
