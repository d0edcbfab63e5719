/* Internal: per-vertex step scales that shape the quantisation noise for the normal metric
 * (codec v8; docs/bitstream.md "Codec v8", docs/results.md "Noise shaped for the normal
 * metric").
 *
 * The tilt of a vertex normal is about the normal-direction error over the local edge
 * length, so at equal position error a vertex whose incident edges are short gets a larger
 * normal error. A detail of odd vertex v of level k is quantised with the level's steps times
 * s_v = clamp((l_v / mean l)^(alpha4 / 4), 1 / clamp, clamp), l_v the mean length of v's
 * incident edges on level k's mesh in the block's reference frame (what the relaxation
 * weights come from: both sides have it), mean l the arithmetic mean of l_v over the level's
 * odd vertices. Only +, -, *, / and sqrt in double, in a stated order, so both sides compute
 * the same bits on every build (no libm beyond sqrt, which IEEE 754 rounds correctly).
 *
 * Threads: pure functions of their arguments. */
#ifndef RPL_COMMON_SHAPE_H
#define RPL_COMMON_SHAPE_H

#include <stdint.h>

#include "common/topology.h"

/** The largest alpha4 (alpha = alpha4 / 4 <= 2) and clamp a stream may state. */
#define RPL_SHAPE_MAX_ALPHA4 8u
#define RPL_SHAPE_MAX_CLAMP 16u

/** How the steps are shaped (a stream's: the v8 coder block states it). alpha4 == 0: not at
 * all (every scale 1, no array kept). */
typedef struct rpl_shape {
    uint8_t alpha4;  /**< the exponent in quarters, 0 .. RPL_SHAPE_MAX_ALPHA4 */
    uint8_t clamp;   /**< scales in [1 / clamp, clamp], 1 .. RPL_SHAPE_MAX_CLAMP */
    uint8_t tangent; /**< 1: the tangential steps are scaled too; 0: the normal one only */
    uint8_t levels;  /**< levels shaped, from the finest (level 0) up: level k is when
                          k < levels (255: all) */
} rpl_shape;

/** Nonzero when level k's details are shaped under sh. */
static inline int rpl_shape_level(const rpl_shape *sh, uint32_t k)
{
    return sh->alpha4 != 0 && k < sh->levels;
}

/** Entry i's steps from the level's sn (normal) and st (tangential) and its scale s: sn s,
 * and st s when the tangential steps are shaped (else st). The one place the product is
 * formed, so that the analysis, its closed loop and the synthesis use the same doubles. */
static inline void rpl_shape_steps(double sn, double st, double s, int tangent, double *osn,
                                   double *ost)
{
    *osn = sn * s;
    *ost = tangent ? st * s : st;
}

/** Entry i's steps of a level whose per-entry scales are `scale` (NULL: not shaped, the
 * level's sn and st themselves), by rpl_shape_steps(): what every analysis, closed loop and
 * synthesis path asks for an entry. */
static inline void rpl_shape_steps_at(double sn, double st, const double *scale, uint32_t i,
                                      int tangent, double *osn, double *ost)
{
    if (scale) {
        rpl_shape_steps(sn, st, scale[i], tangent, osn, ost);
    } else {
        *osn = sn;
        *ost = st;
    }
}

/** The mean incident edge lengths l_v of the n vertices odd[0 .. n-1] of a level with
 * topology T and reference positions pos into len (n doubles), as rpl_shape_scales() forms
 * them (the first step below; 0 without a ring). No allocation. */
void rpl_shape_lengths(const rpl_topology *T, const double *pos, const uint32_t *odd,
                       uint32_t n, double *len);

/** The scales of the n vertices odd[0 .. n-1] of a level with topology T (its rings) and
 * reference positions pos (3 per level vertex, double) into scale (n doubles), in this
 * order: l_v = (sum over v's ring in ring order of |p_u - p_v|) / ring size (|.| = sqrt of
 * dx dx + dy dy + dz dz), 0 without a ring; mean = (sum of l_v in odd order) / n; r =
 * l_v / mean; s = r^(alpha4 / 4) as r^(alpha4 / 4 integer part) times sqrt(r), sqrt(sqrt(r))
 * or sqrt(r) sqrt(sqrt(r)) for the remaining quarters (each product left to right), then
 * clamped to [1 / clamp, clamp]; s = 1 where mean or l_v is not positive and finite (a
 * degenerate level or vertex is not shaped). No allocation. */
void rpl_shape_scales(const rpl_shape *sh, const rpl_topology *T, const double *pos,
                      const uint32_t *odd, uint32_t n, double *scale);

#endif
