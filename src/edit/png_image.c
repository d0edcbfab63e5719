/* PNG images through libpng's simplified API; see rpl_edit_image_load_png() in ripple/edit.h. */
#include <ripple/edit.h>

#include <errno.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int rpl_edit_image_load_png(rpl_edit_image *im, const char *path, rpl_diag *diag)
{
    memset(im, 0, sizeof *im);
    FILE *f = fopen(path, "rb");
    if (!f) {
        if (diag)
            snprintf(diag->message, sizeof diag->message, "%s: cannot open image: %s", path,
                     strerror(errno));
        return RPL_ERR_IO;
    }
    png_image pi;
    memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_stdio(&pi, f)) {
        if (diag)
            snprintf(diag->message, sizeof diag->message, "%s: not a readable PNG: %s", path,
                     pi.message);
        png_image_free(&pi);
        fclose(f);
        return RPL_ERR_FORMAT;
    }
    if (pi.width == 0 || pi.height == 0 || pi.width > 16384 || pi.height > 16384) {
        if (diag)
            snprintf(diag->message, sizeof diag->message,
                     "%s: %ux%u pixels: images up to 16384x16384 are supported", path,
                     (unsigned)pi.width, (unsigned)pi.height);
        png_image_free(&pi);
        fclose(f);
        return RPL_ERR_LIMIT;
    }
    /* 16-bit files are read as 16-bit linear, 8-bit ones as 8-bit: libpng then keeps the
     * stored values (it converts only between linear and sRGB encodings). */
    const int wide = (pi.format & PNG_FORMAT_FLAG_LINEAR) != 0;
    pi.format = wide ? PNG_FORMAT_LINEAR_Y : PNG_FORMAT_GRAY;
    const size_t npix = (size_t)pi.width * pi.height;
    void *buf = malloc(PNG_IMAGE_SIZE(pi));
    im->pix = malloc(sizeof(float) * npix);
    if (!buf || !im->pix) {
        free(buf);
        png_image_free(&pi);
        fclose(f);
        rpl_edit_image_free(im);
        return RPL_ERR_NOMEM;
    }
    if (!png_image_finish_read(&pi, NULL, buf, 0, NULL)) {
        if (diag)
            snprintf(diag->message, sizeof diag->message, "%s: corrupt PNG: %s", path,
                     pi.message);
        free(buf);
        png_image_free(&pi);
        fclose(f);
        rpl_edit_image_free(im);
        return RPL_ERR_FORMAT;
    }
    fclose(f);
    for (size_t i = 0; i < npix; i++)
        im->pix[i] = wide ? (float)(((const uint16_t *)buf)[i] / 65535.0)
                          : (float)(((const uint8_t *)buf)[i] / 255.0);
    free(buf);
    im->width = pi.width;
    im->height = pi.height;
    return RPL_OK;
}
