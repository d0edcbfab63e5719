/* Format names and detection from a path. */
#include "io/format.h"

#include <errno.h>
#include <string.h>

#include "common/diag.h"
#include "io/file.h"
#include "io/seq.h"

const char *rpl_format_name(rpl_format f)
{
    switch (f) {
    case RPL_FORMAT_AUTO: return "auto";
    case RPL_FORMAT_OBJ: return "obj";
    case RPL_FORMAT_PC2: return "pc2";
    case RPL_FORMAT_MDD: return "mdd";
    default: return "unknown";
    }
}

rpl_format rpl_format_from_ext(const char *path)
{
    if (rpl_path_has_ext(path, ".obj"))
        return RPL_FORMAT_OBJ;
    if (rpl_path_has_ext(path, ".pc2"))
        return RPL_FORMAT_PC2;
    if (rpl_path_has_ext(path, ".mdd"))
        return RPL_FORMAT_MDD;
    return RPL_FORMAT_AUTO;
}

int rpl_format_resolve(const char *path, int for_write, rpl_format *out, rpl_diag *diag)
{
    if (!path || !out)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "rpl_format_resolve: NULL argument");
    int kind = rpl_path_kind(path);
    int err = errno;
    if (kind == RPL_PATH_DIR) {
        *out = RPL_FORMAT_OBJ;
        return RPL_OK;
    }
    if (kind == RPL_PATH_NONE) {
        rpl_pattern p;
        int isp = rpl_pattern_parse(&p, path, diag);
        if (isp < 0)
            return isp;
        if (isp) {
            rpl_pattern_free(&p);
            *out = RPL_FORMAT_OBJ;
            return RPL_OK;
        }
        if (!for_write)
            return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot open: %s", path,
                            strerror(err));
    }
    rpl_format f = rpl_format_from_ext(path);
    if (f == RPL_FORMAT_AUTO)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE,
                        "%s: cannot tell the format from the name (expected .obj, .pc2, .mdd, "
                        "a directory of .obj files or a pattern such as frame_%%04d.obj)",
                        path);
    *out = f;
    return RPL_OK;
}
