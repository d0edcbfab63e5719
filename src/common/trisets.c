/* Triangle lists compared as sets (common/trisets.h). */
#include "common/trisets.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

/* the triangle from its smallest vertex id, the winding kept */
static void canonical(const uint32_t *t, uint32_t *out)
{
    const unsigned k = rpl_tri_first_corner(t);
    for (unsigned i = 0; i < 3; i++)
        out[i] = t[(k + i) % 3];
}

static int cmp_tri(const void *x, const void *y)
{
    const uint32_t *a = x, *b = y;
    for (int i = 0; i < 3; i++)
        if (a[i] != b[i])
            return a[i] < b[i] ? -1 : 1;
    return 0;
}

/* n triangles of t, canonical and sorted, into a new array (NULL when out of memory) */
static uint32_t *sorted(const uint32_t *t, uint32_t n)
{
    uint32_t *c = malloc(3 * sizeof(uint32_t) * ((size_t)n + 1));
    if (!c)
        return NULL;
    for (uint32_t i = 0; i < n; i++)
        canonical(t + 3 * (size_t)i, c + 3 * (size_t)i);
    qsort(c, n, 3 * sizeof(uint32_t), cmp_tri);
    return c;
}

int rpl_tris_same_set(const uint32_t *a, const uint32_t *b, uint32_t n, uint32_t *missing)
{
    const size_t bytes = 3 * sizeof(uint32_t) * (size_t)n;
    if (!n || !memcmp(a, b, bytes))
        return 1;
    uint32_t *sa = sorted(a, n), *sb = sorted(b, n);
    int st = sa && sb ? !memcmp(sa, sb, bytes) : RPL_ERR_NOMEM;
    if (st == 0 && missing) {
        uint32_t t = 0, c[3];
        for (; t < n; t++) {
            canonical(b + 3 * (size_t)t, c);
            if (!bsearch(c, sa, n, 3 * sizeof(uint32_t), cmp_tri))
                break;
        }
        *missing = t;
    }
    free(sa);
    free(sb);
    return st;
}
