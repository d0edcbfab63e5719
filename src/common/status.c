/* Status codes, diagnostics, limits, version: the conventions of common.h. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include <ripple/common.h>
#include <ripple/version.h>

#include "common/diag.h"

#define RPL_STR2(x) #x
#define RPL_STR(x) RPL_STR2(x)

const char *rpl_version_string(void)
{
    return RPL_STR(RPL_VERSION_MAJOR) "." RPL_STR(RPL_VERSION_MINOR) "." RPL_STR(RPL_VERSION_PATCH);
}

const char *rpl_strerror(int code)
{
    switch (code) {
    case RPL_OK: return "success";
    case RPL_END: return "end of animation";
    case RPL_NEED_INPUT: return "more input needed";
    case RPL_ERR_INVALID_ARG: return "invalid argument";
    case RPL_ERR_NOMEM: return "out of memory";
    case RPL_ERR_IO: return "input/output error";
    case RPL_ERR_FORMAT: return "malformed input";
    case RPL_ERR_TRUNCATED: return "truncated input";
    case RPL_ERR_LIMIT: return "count over a configured limit";
    case RPL_ERR_MISMATCH: return "inputs disagree";
    case RPL_ERR_NONFINITE: return "coordinate is NaN or infinite";
    case RPL_ERR_RANGE: return "index out of range";
    case RPL_ERR_EXISTS: return "output exists";
    case RPL_ERR_UNSUPPORTED: return "unsupported feature";
    case RPL_ERR_EMPTY: return "empty input";
    default: return "unknown error";
    }
}

void rpl_diag_clear(rpl_diag *d)
{
    if (!d)
        return;
    d->code = 0;
    d->line = d->column = d->byte = d->frame = d->vertex = -1;
    d->message[0] = '\0';
}

int rpl_fail(rpl_diag *d, int code, rpl_place at, const char *fmt, ...)
{
    if (!d)
        return code;
    d->code = code;
    d->line = at.line;
    d->column = at.column;
    d->byte = at.byte;
    d->frame = at.frame;
    d->vertex = at.vertex;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(d->message, sizeof d->message, fmt, ap);
    va_end(ap);
    return code;
}

void rpl_limits_default(rpl_limits *l)
{
    if (!l)
        return;
    l->max_vertices = RPL_DEFAULT_MAX_VERTICES;
    l->max_triangles = RPL_DEFAULT_MAX_TRIANGLES;
    l->max_frames = RPL_DEFAULT_MAX_FRAMES;
}
