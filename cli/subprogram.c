/* Subcommands built as programs of their own (ripple-edit: the public API and the shared
 * library only), run by `ripple COMMAND` from the folder ripple itself is in. */
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

int cli_run_program(const char *cmd, const char *program, char **argv)
{
    /* beside this executable (the build folder, or the install's bin), else on PATH */
    char path[4096];
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 1);
    if (n > 0) {
        path[n] = '\0';
        char *slash = strrchr(path, '/');
        if (slash && (size_t)(slash + 1 - path) + strlen(program) < sizeof path) {
            strcpy(slash + 1, program);
            execv(path, argv);
        }
    }
    execvp(program, argv);
    fprintf(stderr, "ripple %s: cannot run %s: %s (it is installed beside ripple)\n", cmd,
            program, strerror(errno));
    return EXIT_IO;
}
