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
