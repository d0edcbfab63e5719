/* Internal (encoder only): quadric error functions Q(p) = p^T A p + 2 b^T p + c over 3-space
 * (Garland & Heckbert 1997; ALGORITHMS.md §3), the cost terms of decimation:
 * - a plane n.p + d = 0 (n unit) with weight w: A = w n n^T, b = w d n, c = w d^2, so Q(p) is
 *   w times the squared distance to the plane (face quadrics, boundary constraint quadrics);
 * - a point x with weight w (Garland & Zhou 2005, the k = 0 simplex): A = w I, b = -w x,
 *   c = w |x|^2, so Q(p) = w |p - x|^2 (vertex quadrics).
 * Quadrics are additive: the quadric of a set is the sum of its members'. All arithmetic is
 * double in a fixed order (no FMA: the project compiles with -ffp-contract=off), so the same
 * inputs give the same bits on every build.
 */
#ifndef RPL_ENCODE_QUADRIC_H
#define RPL_ENCODE_QUADRIC_H

/** The 10 unique coefficients: A (a00 a01 a02 a11 a12 a22), b (b0 b1 b2), c. */
typedef struct rpl_quadric {
    double a00, a01, a02, a11, a12, a22;
    double b0, b1, b2;
    double c;
} rpl_quadric;

/** q += r, coefficient by coefficient. */
static inline void rpl_quadric_add(rpl_quadric *q, const rpl_quadric *r)
{
    q->a00 += r->a00;
    q->a01 += r->a01;
    q->a02 += r->a02;
    q->a11 += r->a11;
    q->a12 += r->a12;
    q->a22 += r->a22;
    q->b0 += r->b0;
    q->b1 += r->b1;
    q->b2 += r->b2;
    q->c += r->c;
}

/** Q(p), in a fixed order. Never negative in exact arithmetic (a sum of weighted squared
 * distances); rounding can make it slightly negative, which is clamped to 0 so costs stay
 * ordered sensibly. */
static inline double rpl_quadric_eval(const rpl_quadric *q, const double p[3])
{
    double x = p[0], y = p[1], z = p[2];
    double ax = q->a00 * x + q->a01 * y + q->a02 * z;
    double ay = q->a01 * x + q->a11 * y + q->a12 * z;
    double az = q->a02 * x + q->a12 * y + q->a22 * z;
    double e = (x * ax + y * ay + z * az) + 2.0 * (q->b0 * x + q->b1 * y + q->b2 * z) + q->c;
    return e > 0.0 ? e : 0.0;
}

/** (q + r)(p): the quadric of a union evaluated without storing the sum. */
/* Q(p) - Q(r): rpl_quadric_eval() at both points, the two evaluations side by side in a
 * two-lane vector where the compiler has vector extensions (each lane the scalar's operations
 * in its order, so the same bits), then their difference. */
#if defined(__GNUC__) && !defined(RPL_NO_VECTOR_KERNELS)
typedef double rpl_quadric_v2d __attribute__((vector_size(16)));

static inline double rpl_quadric_eval_diff(const rpl_quadric *q, const double p[3],
                                           const double r[3])
{
    const rpl_quadric_v2d x = {p[0], r[0]}, y = {p[1], r[1]}, z = {p[2], r[2]};
    const rpl_quadric_v2d ax = q->a00 * x + q->a01 * y + q->a02 * z;
    const rpl_quadric_v2d ay = q->a01 * x + q->a11 * y + q->a12 * z;
    const rpl_quadric_v2d az = q->a02 * x + q->a12 * y + q->a22 * z;
    const rpl_quadric_v2d e =
        (x * ax + y * ay + z * az) + 2.0 * (q->b0 * x + q->b1 * y + q->b2 * z) + q->c;
    const double e0 = e[0] > 0.0 ? e[0] : 0.0, e1 = e[1] > 0.0 ? e[1] : 0.0;
    return e0 - e1;
}
#else
static inline double rpl_quadric_eval_diff(const rpl_quadric *q, const double p[3],
                                           const double r[3])
{
    return rpl_quadric_eval(q, p) - rpl_quadric_eval(q, r);
}
#endif

static inline double rpl_quadric_eval_sum(const rpl_quadric *q, const rpl_quadric *r,
                                          const double p[3])
{
    rpl_quadric s = *q;
    rpl_quadric_add(&s, r);
    return rpl_quadric_eval(&s, p);
}

/** q += w * (squared distance to the plane n.p + d = 0); n must be unit length. */
void rpl_quadric_add_plane(rpl_quadric *q, const double n[3], double d, double w);

/** q += w * |p - x|^2. */
void rpl_quadric_add_point(rpl_quadric *q, const double x[3], double w);

/** The area-weighted face quadric of triangle (p0, p1, p2) added to q (QSlim's area policy:
 * the plane quadric times the triangle's area). Returns the area; a zero-area triangle adds
 * nothing (it has no plane). */
double rpl_quadric_add_face(rpl_quadric *q, const double p0[3], const double p1[3],
                            const double p2[3]);

/** The boundary constraint quadric of the boundary edge p0 -> p1 of a triangle with
 * (unnormalised) normal fn, added to q with weight w * |p1 - p0|^2: the plane through the
 * edge perpendicular to the triangle. Returns 0, or -1 (nothing added) when the edge has
 * zero length or is parallel to fn. */
int rpl_quadric_add_boundary(rpl_quadric *q, const double p0[3], const double p1[3],
                             const double fn[3], double w);

#endif
