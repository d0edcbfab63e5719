/* Internal (editing): the insides of the public rpl_edit_blocks (ripple/edit.h): the
 * hierarchies a sequence is edited on, one per block, owned, with the block's first frame.
 * The editor (edit/editor.h) hands them to its pyramid provider (edit/provider.h). */
#ifndef RPL_EDIT_BLOCKS_H
#define RPL_EDIT_BLOCKS_H

#include <stdint.h>

#include <ripple/edit.h>

#include "common/hierarchy.h"

struct rpl_edit_blocks {
    uint32_t n, cap;
    uint32_t *first;     /**< n first frames, strictly increasing, first[0] == 0 */
    rpl_hierarchy *h;    /**< n hierarchies (owned), each different from the one before */
    uint32_t last_block; /**< add_decoded: the decoder block seen last (UINT32_MAX: none) */
};

#endif
