/* See feed.h. */
#include "feed.h"

int cli_feed(rpl_decoder *dec, FILE *f, uint8_t *buf, size_t cap, rpl_in_buffer *ib,
             int *stream_error)
{
    if (ib->pos == ib->size) {
        ib->size = fread(buf, 1, cap, f);
        ib->pos = 0;
        if (ib->size == 0) {
            int st = ferror(f) ? RPL_ERR_IO : rpl_decoder_finish(dec);
            if (st == RPL_OK)
                return RPL_END;
            if (st != RPL_ERR_IO)
                *stream_error = 1;
            return st;
        }
    }
    int st = rpl_decoder_push(dec, ib);
    if (st < 0) {
        *stream_error = 1;
        return st;
    }
    return RPL_OK; /* RPL_OK or RPL_NEED_INPUT: decode again */
}
