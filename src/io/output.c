/* Whole files written atomically, for programs (ripple/io.h rpl_output_check(),
 * rpl_write_file()), over the temporary files of io/atomic.h. */
#include <ripple/io.h>

#include "common/diag.h"
#include "io/atomic.h"

int rpl_output_check(const char *path, int force, rpl_diag *diag)
{
    if (!path)
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_output_check: NULL path");
    return rpl_tmp_check_target(path, force, diag);
}

int rpl_write_file(const char *path, const void *data, size_t size, int force, rpl_diag *diag)
{
    if (!path || (!data && size))
        return rpl_fail(diag, RPL_ERR_INVALID_ARG, RPL_NOWHERE, "rpl_write_file: NULL argument");
    rpl_tmpfile t;
    int st = rpl_tmp_open(&t, path, diag);
    if (st >= 0) {
        if (size)
            fwrite(data, 1, size, t.f); /* a short write is sticky: rpl_tmp_close reports it */
        st = rpl_tmp_close(&t, diag);
    }
    if (st >= 0)
        st = rpl_tmp_commit(&t, force, diag);
    rpl_tmp_discard(&t);
    if (st >= 0)
        rpl_sync_dir_of(path);
    return st;
}
