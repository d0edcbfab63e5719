/* Quadric construction; quadric.h defines the forms. */
#include "encode/quadric.h"

#include <math.h>

void rpl_quadric_add_plane(rpl_quadric *q, const double n[3], double d, double w)
{
    double wn0 = w * n[0], wn1 = w * n[1], wn2 = w * n[2];
    q->a00 += wn0 * n[0];
    q->a01 += wn0 * n[1];
    q->a02 += wn0 * n[2];
    q->a11 += wn1 * n[1];
    q->a12 += wn1 * n[2];
    q->a22 += wn2 * n[2];
    q->b0 += wn0 * d;
    q->b1 += wn1 * d;
    q->b2 += wn2 * d;
    q->c += w * d * d;
}

void rpl_quadric_add_point(rpl_quadric *q, const double x[3], double w)
{
    q->a00 += w;
    q->a11 += w;
    q->a22 += w;
    q->b0 -= w * x[0];
    q->b1 -= w * x[1];
    q->b2 -= w * x[2];
    q->c += w * (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
}

static void cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

double rpl_quadric_add_face(rpl_quadric *q, const double p0[3], const double p1[3],
                            const double p2[3])
{
    double e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    double e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    double n[3];
    cross(e1, e2, n);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0.0))
        return 0.0;
    n[0] /= len;
    n[1] /= len;
    n[2] /= len;
    double d = -(n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2]);
    double area = 0.5 * len;
    rpl_quadric_add_plane(q, n, d, area);
    return area;
}

int rpl_quadric_add_boundary(rpl_quadric *q, const double p0[3], const double p1[3],
                             const double fn[3], double w)
{
    double e[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    double n[3];
    cross(e, fn, n);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    double l2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    if (!(len > 0.0) || !(l2 > 0.0))
        return -1;
    n[0] /= len;
    n[1] /= len;
    n[2] /= len;
    double d = -(n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2]);
    rpl_quadric_add_plane(q, n, d, w * l2);
    return 0;
}
