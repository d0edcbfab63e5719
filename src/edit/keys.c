/* Temporal scaling functions; see keys.h. */
#include "edit/keys.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

#include "common/diag.h"

double rpl_edit_keys_eval(const rpl_edit_keys *k, uint32_t f)
{
    if (!k || k->nkeys == 0)
        return 1.0;
    const double x = (double)f;
    if (x <= k->frame[0])
        return k->weight[0];
    const uint32_t last = k->nkeys - 1;
    if (x >= k->frame[last])
        return k->weight[last];
    uint32_t i = 0;
    while (k->frame[i + 1] < x) /* terminates: frame[last] > x */
        i++;
    const double t = (x - k->frame[i]) / (k->frame[i + 1] - k->frame[i]);
    return (1.0 - t) * k->weight[i] + t * k->weight[i + 1];
}

void rpl_edit_keys_free(rpl_edit_keys *k)
{
    if (!k)
        return;
    free(k->frame);
    free(k->weight);
    memset(k, 0, sizeof *k);
}

int rpl_edit_keys_copy(rpl_edit_keys *dst, const rpl_edit_keys *src)
{
    memset(dst, 0, sizeof *dst);
    if (!src || src->nkeys == 0)
        return RPL_OK;
    dst->frame = malloc(sizeof(double) * src->nkeys);
    dst->weight = malloc(sizeof(double) * src->nkeys);
    if (!dst->frame || !dst->weight) {
        rpl_edit_keys_free(dst);
        return RPL_ERR_NOMEM;
    }
    memcpy(dst->frame, src->frame, sizeof(double) * src->nkeys);
    memcpy(dst->weight, src->weight, sizeof(double) * src->nkeys);
    dst->nkeys = src->nkeys;
    return RPL_OK;
}

int rpl_edit_keys_from_pairs(rpl_edit_keys *k, const double *pairs, uint32_t n, rpl_diag *diag)
{
    memset(k, 0, sizeof *k);
    if (n == 0)
        return RPL_OK;
    if (!pairs)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "keys: NULL with %u keys", n);
    for (uint32_t i = 0; i < n; i++) {
        const double f = pairs[2 * (size_t)i], w = pairs[2 * (size_t)i + 1];
        if (!isfinite(f) || !isfinite(w))
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "keys[%u] must be [frame, weight]", i);
        if (f < 0 || (i > 0 && !(f > pairs[2 * (size_t)i - 2])))
            return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                            "keys[%u]: frames must be >= 0 and increasing", i);
    }
    k->frame = malloc(sizeof(double) * n);
    k->weight = malloc(sizeof(double) * n);
    if (!k->frame || !k->weight) {
        rpl_edit_keys_free(k);
        return RPL_ERR_NOMEM;
    }
    for (uint32_t i = 0; i < n; i++) {
        k->frame[i] = pairs[2 * (size_t)i];
        k->weight[i] = pairs[2 * (size_t)i + 1];
    }
    k->nkeys = n;
    return RPL_OK;
}
