/* Internal (editing): the insides of the public rpl_editor (ripple/edit.h): an animation
 * (borrowed), its blocks' hierarchies (borrowed) as a pyramid provider, and the edit engine
 * (edit/engine.h) that applies edit sets; the script parser (edit/script.h) and the
 * authoring functions (edit/author.h) work on eng and mesh. */
#ifndef RPL_EDIT_EDITOR_H
#define RPL_EDIT_EDITOR_H

#include <stdint.h>

#include <ripple/edit.h>

#include "edit/engine.h"
#include "edit/provider.h"

struct rpl_editor {
    const rpl_mesh *mesh;   /**< borrowed */
    uint32_t nframes;
    uint32_t window;        /**< basis smoothing */
    rpl_edit_block *blk;    /**< the blocks (their hierarchies borrowed from rpl_edit_blocks) */
    rpl_edit_pyramids pyr;
    rpl_edit_engine eng;
    double *out;            /**< 3 * nverts: one edited frame */
    rpl_editor_stats stats;
};

#endif
