/* Internal (editing): edits authored from the public descriptors (ripple/edit.h,
 * rpl_band_edit ...) on an edit engine: validated, computed on their frame (drag, brush,
 * emboss) and appended to a set. The public rpl_editor_add_*() and the script parser
 * (edit/script.c, after its member checks) both come here, so an edit built in code and the
 * same edit written in a script give the same set.
 *
 * Errors (diag says, without the script's "edits[i]" prefix): RPL_ERR_INVALID_ARG (a field),
 * RPL_ERR_RANGE (frame, vertex, level), RPL_ERR_UNSUPPORTED (a uv area without texture
 * coordinates), RPL_ERR_NOMEM. On failure the set is unchanged. Not thread-safe on one
 * engine (its scratch buffers). */
#ifndef RPL_EDIT_AUTHOR_H
#define RPL_EDIT_AUTHOR_H

#include <ripple/edit.h>

#include "edit/edit.h"
#include "edit/engine.h"

int rpl_edit_author_band(rpl_edit_engine *e, rpl_edit_set *s, const rpl_band_edit *b,
                         rpl_diag *diag);
int rpl_edit_author_drag(rpl_edit_engine *e, rpl_edit_set *s, const rpl_drag_edit *x,
                         rpl_diag *diag);
/** mesh: the engine's connectivity (texture coordinates for uv areas). */
int rpl_edit_author_brush(rpl_edit_engine *e, const rpl_mesh *mesh, rpl_edit_set *s,
                          const rpl_brush_edit *x, rpl_diag *diag);
int rpl_edit_author_emboss(rpl_edit_engine *e, const rpl_mesh *mesh, rpl_edit_set *s,
                           const rpl_emboss_edit *x, rpl_diag *diag);
int rpl_edit_author_constraint(rpl_edit_engine *e, rpl_edit_set *s,
                               const rpl_constraint_edit *x, rpl_diag *diag);

#endif
