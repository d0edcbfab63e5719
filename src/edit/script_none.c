/* The edit-script and PNG entry points of ripple/edit.h in a library built without jansson
 * and libpng (meson -Dedit=disabled, or the packages missing): they say so. */
#include <stdio.h>

#include <ripple/edit.h>

static int unsupported(rpl_diag *diag, const char *what)
{
    rpl_diag_clear(diag);
    if (diag) {
        diag->code = RPL_ERR_UNSUPPORTED;
        snprintf(diag->message, sizeof diag->message, "%s: this ripple was built without "
                 "jansson and libpng (libjansson-dev, libpng-dev)", what);
    }
    return RPL_ERR_UNSUPPORTED;
}

int rpl_edit_set_parse(rpl_edit_set *s, rpl_editor *ed, const char *text, size_t len,
                       const char *name, rpl_diag *diag)
{
    (void)s, (void)ed, (void)text, (void)len;
    return unsupported(diag, name ? name : "script");
}

int rpl_edit_set_load(rpl_edit_set *s, rpl_editor *ed, const char *path, rpl_diag *diag)
{
    (void)s, (void)ed;
    return unsupported(diag, path ? path : "script");
}

int rpl_edit_image_load_png(rpl_edit_image *im, const char *path, rpl_diag *diag)
{
    if (im)
        im->width = im->height = 0, im->pix = NULL;
    return unsupported(diag, path ? path : "image");
}
