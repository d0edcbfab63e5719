/* Temporary files renamed into place; see atomic.h. */
#include "io/atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "common/diag.h"
#include "io/file.h"

int rpl_tmp_check_target(const char *final, int force, rpl_diag *diag)
{
    struct stat st;
    if (stat(final, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE,
                            "%s: is a directory; cannot write a file there", final);
        if (!force)
            return rpl_fail(diag, RPL_ERR_EXISTS, RPL_NOWHERE,
                            "%s: exists; not replacing it without force", final);
        return RPL_OK;
    }
    char *dir = rpl_path_dirname(final);
    if (!dir)
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", final);
    int kind = rpl_path_kind(dir);
    int e = errno;
    int st2 = RPL_OK;
    if (kind != RPL_PATH_DIR)
        st2 = rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot write into %s: %s", final,
                       dir, kind == RPL_PATH_NONE ? strerror(e) : "not a directory");
    free(dir);
    return st2;
}

/* splitmix64: spreads a weak seed (time, pid, an address) over the name's letters. */
static uint64_t mix(uint64_t *s)
{
    uint64_t z = (*s += UINT64_C(0x9e3779b97f4a7c15));
    z = (z ^ (z >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94d049bb133111eb);
    return z ^ (z >> 31);
}

int rpl_tmp_open(rpl_tmpfile *t, const char *final, rpl_diag *diag)
{
    memset(t, 0, sizeof *t);
    t->final = rpl_strdup(final);
    char *dir = rpl_path_dirname(final);
    const char *base = rpl_path_basename(final);
    size_t nb = strlen(base);
    if (nb > 200)
        nb = 200; /* keep ".name.tmpXXXXXX" under NAME_MAX */
    char *name = malloc(nb + 16);
    if (!t->final || !dir || !name) {
        free(dir);
        free(name);
        rpl_tmp_discard(t);
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: out of memory", final);
    }
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    uint64_t seed = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 32) ^
                    ((uint64_t)getpid() << 16) ^ (uint64_t)(uintptr_t)t;
    static const char alphabet[] = "abcdefghijklmnopqrstuvwxyz0123456789";
    int fd = -1, err = 0;
    /* O_EXCL with our own random suffix rather than mkstemp(): the file is created with mode
     * 0666 minus the umask, as fopen() would make the final file, not mkstemp's 0600. */
    for (int attempt = 0; attempt < 100 && fd < 0; attempt++) {
        name[0] = '.';
        memcpy(name + 1, base, nb);
        memcpy(name + 1 + nb, ".tmp", 4);
        uint64_t r = mix(&seed);
        for (int i = 0; i < 6; i++, r /= 36)
            name[5 + nb + i] = alphabet[r % 36];
        name[11 + nb] = '\0';
        free(t->tmp);
        t->tmp = rpl_path_join(dir, name);
        if (!t->tmp) {
            err = ENOMEM;
            break;
        }
        fd = open(t->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        err = fd < 0 ? errno : 0;
        if (fd < 0 && err != EEXIST)
            break;
    }
    free(dir);
    free(name);
    if (fd < 0) {
        free(t->tmp);
        t->tmp = NULL; /* not ours: nothing to remove */
        rpl_tmp_discard(t);
        return rpl_fail(diag, err == ENOMEM ? RPL_ERR_NOMEM : RPL_ERR_IO, RPL_NOWHERE,
                        "%s: cannot create a temporary file beside it: %s", final,
                        strerror(err));
    }
    t->f = fdopen(fd, "wb");
    if (!t->f) {
        err = errno;
        close(fd);
        rpl_tmp_discard(t);
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot open a stream: %s", final,
                        strerror(err));
    }
    setvbuf(t->f, NULL, _IOFBF, 1 << 16);
    return RPL_OK;
}

int rpl_tmp_close(rpl_tmpfile *t, rpl_diag *diag)
{
    if (!t->f)
        return RPL_OK;
    int bad = ferror(t->f) || fflush(t->f) != 0;
    int err = bad ? errno : 0;
    if (!bad && fsync(fileno(t->f)) != 0 && errno != EINVAL && errno != EROFS) {
        bad = 1; /* EINVAL: the file system cannot sync (a pipe, some FUSE mounts) */
        err = errno;
    }
    if (fclose(t->f) != 0 && !bad) {
        bad = 1;
        err = errno;
    }
    t->f = NULL;
    if (bad)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: write failed: %s", t->final,
                        strerror(err ? err : EIO));
    return RPL_OK;
}

int rpl_tmp_commit(rpl_tmpfile *t, int force, rpl_diag *diag)
{
    if (!force) {
        if (link(t->tmp, t->final) == 0) {
            unlink(t->tmp);
            free(t->tmp);
            t->tmp = NULL;
            return RPL_OK;
        }
        int e = errno;
        if (e == EEXIST)
            return rpl_fail(diag, RPL_ERR_EXISTS, RPL_NOWHERE,
                            "%s: exists (created while writing); not replacing it without "
                            "force",
                            t->final);
        /* Not every file system has hard links: check, then rename (a small race). */
        struct stat st;
        if (e != EPERM && e != ENOTSUP && e != EOPNOTSUPP && e != EXDEV && e != ENOSYS &&
            e != EMLINK)
            return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot create: %s", t->final,
                            strerror(e));
        if (lstat(t->final, &st) == 0)
            return rpl_fail(diag, RPL_ERR_EXISTS, RPL_NOWHERE,
                            "%s: exists; not replacing it without force", t->final);
    }
    if (rename(t->tmp, t->final) != 0)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot rename %s into place: %s",
                        t->final, t->tmp, strerror(errno));
    free(t->tmp);
    t->tmp = NULL;
    return RPL_OK;
}

void rpl_tmp_discard(rpl_tmpfile *t)
{
    if (!t)
        return;
    if (t->f)
        fclose(t->f);
    if (t->tmp)
        unlink(t->tmp);
    free(t->tmp);
    free(t->final);
    memset(t, 0, sizeof *t);
}

int rpl_tmp_write_file(const char *final, const void *buf, size_t size, int force,
                       rpl_diag *diag)
{
    rpl_tmpfile t;
    int st = rpl_tmp_open(&t, final, diag);
    if (st >= 0) {
        fwrite(buf, 1, size, t.f); /* an error sticks in the FILE: rpl_tmp_close() says it */
        st = rpl_tmp_close(&t, diag);
    }
    if (st >= 0)
        st = rpl_tmp_commit(&t, force, diag);
    rpl_tmp_discard(&t);
    if (st >= 0)
        rpl_sync_dir_of(final);
    return st;
}

void rpl_sync_dir_of(const char *path)
{
    char *dir = rpl_path_dirname(path);
    if (!dir)
        return;
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
    free(dir);
}
