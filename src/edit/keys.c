/* Temporal scaling functions; see keys.h. */
#include "edit/keys.h"

#include <stdlib.h>
#include <string.h>

#include <ripple/common.h>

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
