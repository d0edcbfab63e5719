/* Temporary files renamed into place; see atomic.h. */
#include "io/atomic.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <ripple/io.h>

#include "common/diag.h"
#include "io/file.h"

/* The list of files to remove on a fatal signal: a singly linked list pushed at its head,
 * read by the handler without a lock. An entry is never freed, only marked free and reused
 * (a handler on another thread may be walking it), so the list holds as many entries as
 * files were ever listed at once. state: FREE, BUSY (being claimed or filled: the handler
 * skips it), LIVE (path is the file to remove). */
enum { ENTRY_FREE = 0, ENTRY_BUSY = 1, ENTRY_LIVE = 2 };

typedef struct tmp_entry {
    struct tmp_entry *_Atomic next;
    atomic_int state;
    size_t cap; /* bytes of path */
    char path[];
} tmp_entry;

static tmp_entry *_Atomic tmp_list;

/* Lists path; returns its entry for forget(), or NULL when out of memory (the file is then
 * just not listed). Thread-safe and lock-free; entries are reused, never freed. */
static void *remember(const char *path)
{
    const size_t n = strlen(path) + 1;
    for (tmp_entry *e = atomic_load(&tmp_list); e; e = atomic_load(&e->next)) {
        int expect = ENTRY_FREE;
        if (e->cap >= n && atomic_compare_exchange_strong(&e->state, &expect, ENTRY_BUSY)) {
            memcpy(e->path, path, n);
            atomic_store(&e->state, ENTRY_LIVE);
            return e;
        }
    }
    const size_t cap = n < 128 ? 128 : n;
    tmp_entry *e = malloc(sizeof *e + cap);
    if (!e)
        return NULL;
    e->cap = cap;
    memcpy(e->path, path, n);
    atomic_init(&e->state, ENTRY_LIVE);
    tmp_entry *head = atomic_load(&tmp_list);
    do
        atomic_store(&e->next, head); /* e is not reachable yet */
    while (!atomic_compare_exchange_weak(&tmp_list, &head, e));
    return e;
}

/* Takes an entry off the list (NULL is ignored). */
static void forget(void *entry)
{
    if (entry)
        atomic_store(&((tmp_entry *)entry)->state, ENTRY_FREE);
}

static void remove_listed(int sig)
{
    const int saved = errno;
    for (tmp_entry *e = atomic_load(&tmp_list); e; e = atomic_load(&e->next))
        if (atomic_load(&e->state) == ENTRY_LIVE)
            unlink(e->path);
    /* SA_RESETHAND restored the default action: raised again, the signal does what it
     * would have done without us (the exit status says so) */
    raise(sig);
    errno = saved;
}

/* The signals the handler takes, and the steps below hold. */
static const int fatal_sigs[] = {SIGHUP, SIGINT, SIGQUIT, SIGTERM};
enum { NFATAL = sizeof fatal_sigs / sizeof *fatal_sigs };

void rpl_tmp_signals_hold(sigset_t *saved)
{
    sigset_t s;
    sigemptyset(&s);
    for (int i = 0; i < NFATAL; i++)
        sigaddset(&s, fatal_sigs[i]);
    pthread_sigmask(SIG_BLOCK, &s, saved);
}

void rpl_tmp_signals_release(const sigset_t *saved)
{
    pthread_sigmask(SIG_SETMASK, saved, NULL);
}

int rpl_output_cleanup_on_signals(void)
{
#if ATOMIC_POINTER_LOCK_FREE == 2 && ATOMIC_INT_LOCK_FREE == 2
    for (int i = 0; i < NFATAL; i++) {
        struct sigaction old, sa;
        if (sigaction(fatal_sigs[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN)
            continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = remove_listed;
        sa.sa_flags = SA_RESETHAND;
        sigemptyset(&sa.sa_mask);
        for (int k = 0; k < NFATAL; k++)
            sigaddset(&sa.sa_mask, fatal_sigs[k]); /* one handler at a time */
        sigaction(fatal_sigs[i], &sa, NULL);
    }
    return RPL_OK;
#else
    return RPL_ERR_UNSUPPORTED;
#endif
}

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
    /* created and listed with the fatal signals held: no signal finds it unlisted */
    sigset_t saved;
    rpl_tmp_signals_hold(&saved);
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
    if (fd >= 0)
        t->reg = remember(t->tmp); /* once it exists and is ours: never someone else's */
    rpl_tmp_signals_release(&saved);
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

/* The move itself; the caller holds the signals. */
static int commit(rpl_tmpfile *t, int force, rpl_diag *diag)
{
    if (!force) {
        if (link(t->tmp, t->final) == 0) {
            unlink(t->tmp);
            forget(t->reg);
            t->reg = NULL;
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
    forget(t->reg);
    t->reg = NULL;
    free(t->tmp);
    t->tmp = NULL;
    return RPL_OK;
}

int rpl_tmp_commit(rpl_tmpfile *t, int force, rpl_diag *diag)
{
    /* moved and unlisted with the fatal signals held: no signal removes a file in place */
    sigset_t saved;
    rpl_tmp_signals_hold(&saved);
    int st = commit(t, force, diag);
    rpl_tmp_signals_release(&saved);
    return st;
}

void rpl_tmp_discard(rpl_tmpfile *t)
{
    if (!t)
        return;
    if (t->f)
        fclose(t->f);
    if (t->tmp)
        unlink(t->tmp);
    forget(t->reg);
    free(t->tmp);
    free(t->final);
    memset(t, 0, sizeof *t);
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
