/* Internal: 3-vector helpers in double, shared by every geometric module. Each is written in
 * one fixed operation order (no fused multiply-add: the project builds with
 * -ffp-contract=off), so encoder and decoder compute the same bits. */
#ifndef RPL_COMMON_VEC3_H
#define RPL_COMMON_VEC3_H

/* d = a - b */
static inline void sub3(const double *a, const double *b, double d[3])
{
    d[0] = a[0] - b[0];
    d[1] = a[1] - b[1];
    d[2] = a[2] - b[2];
}

static inline double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* c = a x b */
static inline void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

#endif
