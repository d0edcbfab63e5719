/* Writing hierarchy transitions: the shared walker (common/transition.h) driving the range
 * encoder. */
#include <stdlib.h>
#include <string.h>

#include "common/transition.h"
#include "encode/payload_write.h"
#include "encode/rangeenc.h"

int rpl_transition_write(const rpl_hierarchy *from, const rpl_hierarchy *to, uint8_t **out,
                         size_t *size)
{
    if (!from || !to || !out || !size)
        return RPL_ERR_INVALID_ARG;
    *out = NULL;
    *size = 0;
    rpl_rc_enc e;
    rpl_rc_enc_init(&e);
    rpl_tr_coder io = rpl_rc_io_encoder(&e);
    rpl_hierarchy built;
    int st = rpl_transition_code(from, to, &io, &built, NULL, NULL);
    if (st < 0) {
        rpl_rc_enc_free(&e);
        return st;
    }
    rpl_hierarchy_free(&built);
    const uint8_t *buf;
    size_t n;
    if ((st = rpl_rc_enc_finish(&e, &buf, &n)) < 0) {
        rpl_rc_enc_free(&e);
        return st;
    }
    *out = malloc(n ? n : 1);
    if (!*out) {
        rpl_rc_enc_free(&e);
        return RPL_ERR_NOMEM;
    }
    memcpy(*out, buf, n);
    *size = n;
    rpl_rc_enc_free(&e);
    /* the decoder's view: the same hierarchy, or the walker has a bug */
    rpl_hierarchy back;
    st = rpl_transition_decode(from, *out, n, &back, NULL, NULL);
    if (st >= 0) {
        st = rpl_hierarchy_equal(&back, to) ? RPL_OK : RPL_ERR_INVALID_ARG;
        rpl_hierarchy_free(&back);
    }
    if (st < 0) {
        free(*out);
        *out = NULL;
        *size = 0;
    }
    return st;
}
