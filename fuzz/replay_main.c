/* Replays fuzz inputs without libFuzzer, so gcc builds can run the corpus as a test: every
 * file named on the command line, and every regular file in the directories named there.
 * With --prefixes first, every prefix of each file instead (its sizes 0 .. n, each in an
 * exact-size copy): e.g. every truncation of every decode seed under a sanitizer build,
 *     build-asan/fuzz/replay_fuzz_decode --prefixes fuzz/corpus/decode */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

static int prefixes;
static unsigned long long runs;

static int run_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "%s: cannot open\n", path);
        return -1;
    }
    size_t cap = 1 << 16, n = 0;
    uint8_t *buf = malloc(cap);
    for (;;) {
        FUZZ_CHECK(buf != NULL);
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        cap *= 2;
        buf = realloc(buf, cap);
    }
    fclose(f);
    for (size_t k = prefixes ? 0 : n; k <= n; k++) {
        uint8_t *copy = malloc(k ? k : 1);
        FUZZ_CHECK(copy != NULL);
        memcpy(copy, buf, k);
        LLVMFuzzerTestOneInput(copy, k);
        free(copy);
        runs++;
    }
    free(buf);
    return 0;
}

int main(int argc, char **argv)
{
    int files = 0, bad = 0, first = 1;
    if (argc > 1 && !strcmp(argv[1], "--prefixes")) {
        prefixes = 1;
        first = 2;
    }
    for (int i = first; i < argc; i++) {
        struct stat st;
        if (stat(argv[i], &st) != 0) {
            fprintf(stderr, "%s: no such file or directory\n", argv[i]);
            bad++;
            continue;
        }
        if (!S_ISDIR(st.st_mode)) {
            bad += run_file(argv[i]) != 0;
            files++;
            continue;
        }
        DIR *d = opendir(argv[i]);
        struct dirent *e;
        while (d && (e = readdir(d))) {
            size_t n = strlen(argv[i]) + strlen(e->d_name) + 2;
            char *p = malloc(n);
            FUZZ_CHECK(p != NULL);
            snprintf(p, n, "%s/%s", argv[i], e->d_name);
            if (stat(p, &st) == 0 && S_ISREG(st.st_mode)) {
                bad += run_file(p) != 0;
                files++;
            }
            free(p);
        }
        if (d)
            closedir(d);
    }
    printf("replayed %d inputs (%llu runs)\n", files, runs);
    return bad ? 1 : 0;
}
