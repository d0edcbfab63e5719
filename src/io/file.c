/* Paths, whole-file reads and directory listings; see file.h. */
#include "io/file.h"

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "common/diag.h"

int rpl_path_kind(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return RPL_PATH_NONE;
    if (S_ISDIR(st.st_mode))
        return RPL_PATH_DIR;
    return S_ISREG(st.st_mode) ? RPL_PATH_FILE : RPL_PATH_OTHER;
}

char *rpl_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (p)
        memcpy(p, s, n);
    return p;
}

char *rpl_path_join(const char *dir, const char *name)
{
    if (!dir[0] || !strcmp(dir, "."))
        return rpl_strdup(name);
    size_t nd = strlen(dir), nn = strlen(name);
    int slash = dir[nd - 1] != '/';
    char *p = malloc(nd + slash + nn + 1);
    if (!p)
        return NULL;
    memcpy(p, dir, nd);
    if (slash)
        p[nd] = '/';
    memcpy(p + nd + slash, name, nn + 1);
    return p;
}

char *rpl_path_dirname(const char *path)
{
    const char *s = strrchr(path, '/');
    if (!s)
        return rpl_strdup(".");
    size_t n = s == path ? 1 : (size_t)(s - path); /* "/x" lives in "/" */
    char *p = malloc(n + 1);
    if (!p)
        return NULL;
    memcpy(p, path, n);
    p[n] = '\0';
    return p;
}

const char *rpl_path_basename(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

int rpl_path_has_ext(const char *path, const char *ext)
{
    const char *b = rpl_path_basename(path);
    size_t nb = strlen(b), ne = strlen(ext);
    if (nb <= ne)
        return 0; /* ".obj" alone is a hidden file, not an OBJ named "" */
    for (size_t i = 0; i < ne; i++) {
        char c = b[nb - ne + i];
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (c != ext[i])
            return 0;
    }
    return 1;
}

int rpl_file_open_read(const char *path, FILE **out, uint64_t *size, rpl_diag *diag)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot open: %s", path,
                        strerror(errno));
    struct stat st;
    if (fstat(fileno(f), &st) != 0) {
        int e = errno;
        fclose(f);
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot stat: %s", path, strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        fclose(f);
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: not a regular file%s", path,
                        S_ISDIR(st.st_mode) ? " (a directory)" : "");
    }
    *out = f;
    *size = (uint64_t)st.st_size;
    return RPL_OK;
}

int rpl_file_read_all(const char *path, char **buf, size_t *cap, size_t *len, rpl_diag *diag)
{
    FILE *f;
    uint64_t size;
    RPL_TRY(rpl_file_open_read(path, &f, &size, diag));
    if (size >= SIZE_MAX) {
        fclose(f);
        return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE, "%s: too large to read (%llu bytes)",
                        path, (unsigned long long)size);
    }
    /* Sized from the file system, not from anything inside the file. */
    size_t need = (size_t)size + 1;
    if (*cap < need) {
        char *nb = realloc(*buf, need);
        if (!nb) {
            fclose(f);
            return rpl_fail(diag, RPL_ERR_NOMEM, RPL_NOWHERE,
                            "%s: out of memory reading %llu bytes", path,
                            (unsigned long long)size);
        }
        *buf = nb;
        *cap = need;
    }
    size_t got = fread(*buf, 1, (size_t)size, f);
    int err = ferror(f) ? errno : 0;
    fclose(f);
    if (err || got != (size_t)size)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: read %zu of %llu bytes: %s", path,
                        got, (unsigned long long)size,
                        err ? strerror(err) : "the file shrank while being read");
    (*buf)[got] = '\0';
    *len = got;
    return RPL_OK;
}

void rpl_free_names(char **names, size_t n)
{
    if (!names)
        return;
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
}

int rpl_list_dir(const char *dir, char ***names, size_t *n, rpl_diag *diag)
{
    *names = NULL;
    *n = 0;
    DIR *d = opendir(dir);
    if (!d)
        return rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot list directory: %s", dir,
                        strerror(errno));
    char **v = NULL;
    size_t nv = 0, cap = 0;
    struct dirent *e;
    int st = RPL_OK;
    errno = 0;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        if (nv == cap) {
            size_t nc = cap ? 2 * cap : 64;
            char **nvp = realloc(v, nc * sizeof *v);
            if (!nvp) {
                st = RPL_ERR_NOMEM;
                break;
            }
            v = nvp;
            cap = nc;
        }
        if (!(v[nv] = rpl_strdup(e->d_name))) {
            st = RPL_ERR_NOMEM;
            break;
        }
        nv++;
        errno = 0;
    }
    if (!st && errno)
        st = rpl_fail(diag, RPL_ERR_IO, RPL_NOWHERE, "%s: cannot list directory: %s", dir,
                      strerror(errno));
    closedir(d);
    if (st == RPL_ERR_NOMEM)
        rpl_fail(diag, st, RPL_NOWHERE, "%s: out of memory listing the directory", dir);
    if (st) {
        rpl_free_names(v, nv);
        return st;
    }
    *names = v;
    *n = nv;
    return RPL_OK;
}

void rpl_quote_token(char *out, const char *s, size_t n)
{
    size_t k = n > 40 ? 40 : n;
    for (size_t i = 0; i < k; i++) {
        unsigned char c = (unsigned char)s[i];
        out[i] = c >= 0x20 && c < 0x7f ? (char)c : '?';
    }
    if (n > k) {
        memcpy(out + k, "...", 3);
        k += 3;
    }
    out[k] = '\0';
}
