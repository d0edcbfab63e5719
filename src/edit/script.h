/* Internal (editing, optional: built with jansson and libpng): JSON edit scripts
 * (docs/editing.md is the reference of the format).
 *
 * A script is an object {"edits": [...], "semantics": "average" | "cumulative"}; each edit
 * has a "type" (band, drag, brush, emboss, constraint), its parameters and optional "keys"
 * [[frame, weight], ...] (temporal scaling). Unknown members are errors (a typo must not be
 * silently ignored). File names in a script (images, trajectories) are relative to the
 * script's folder.
 *
 * Errors (diag->message names the place):
 * - RPL_ERR_FORMAT: JSON syntax ("edits.json:3:17: ..." with jansson's line and column,
 *   also in diag->line / column), or a semantic error naming the edit and the member
 *   ("edits.json: edits[2] (drag): level 7 out of range 0..3"): unknown type or member,
 *   wrong type, vertex / level / frame out of range, bad keys;
 * - RPL_ERR_IO: a missing image or trajectory file (naming it and the edit);
 * - the image or trajectory reader's error otherwise; RPL_ERR_NOMEM.
 * On failure the edits parsed so far stay in s (the caller frees s either way).
 */
#ifndef RPL_EDIT_SCRIPT_H
#define RPL_EDIT_SCRIPT_H

#include <stddef.h>

#include <ripple/mesh.h>

#include "edit/edit.h"
#include "edit/engine.h"

/** Parses the script file at path and appends its edits to s, authoring replicator edits on
 * ed (mesh: ed's connectivity, for texture-coordinate regions). */
int rpl_edit_script_load(const char *path, rpl_edit_engine *ed, const rpl_mesh *mesh,
                         rpl_edit_set *s, rpl_diag *diag);

/** The same on a script in memory (text, len bytes); name is used in messages and its
 * folder resolves relative file names (NULL: "script", the current folder). */
int rpl_edit_script_parse(const char *text, size_t len, const char *name, rpl_edit_engine *ed,
                          const rpl_mesh *mesh, rpl_edit_set *s, rpl_diag *diag);

#endif
