/* A progress bar on stderr for work that takes longer than a second, shown only when stderr
 * is a terminal (never in logs or pipes) and not with -q. */
#ifndef RPL_CLI_PROGRESS_H
#define RPL_CLI_PROGRESS_H

#include <stdint.h>

typedef struct cli_progress {
    const char *label;
    uint64_t total;
    double start;     /* seconds, monotonic */
    double last_draw; /* seconds, monotonic; 0 before the first draw */
    int enabled;      /* stderr is a terminal and not quiet */
    int drawn;        /* something is on the line and must be cleared */
} cli_progress;

/** Monotonic time in seconds (for -v timings). */
double cli_now(void);

void progress_begin(cli_progress *p, const char *label, uint64_t total, int quiet);
/** Reports done units of total; draws at most 10 times a second, from 1 s on. */
void progress_update(cli_progress *p, uint64_t done);
/** Clears the bar. */
void progress_end(cli_progress *p);

#endif
