/* Internal (editing, optional: built with libpng): grayscale height and brush images. */
#ifndef RPL_EDIT_PNG_IMAGE_H
#define RPL_EDIT_PNG_IMAGE_H

#include <ripple/common.h>

#include "edit/region.h"

/** Reads a PNG into im (zeroed first) as gray values in [0, 1]: 8-bit files as value / 255,
 * 16-bit files as value / 65535, both taken as they are stored (no gamma conversion); colour
 * files are converted to gray by libpng, alpha is ignored. At most 16384 x 16384 pixels.
 * RPL_OK, RPL_ERR_IO (cannot open; diag names the file), RPL_ERR_FORMAT (not a PNG, or
 * corrupt; diag names the file and libpng's message), RPL_ERR_LIMIT, RPL_ERR_NOMEM. */
int rpl_edit_png_load(rpl_edit_image *im, const char *path, rpl_diag *diag);

#endif
