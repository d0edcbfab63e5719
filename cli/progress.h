/* A progress bar on stderr for work that takes longer than a second, shown only when stderr
 * is a terminal (never in logs or pipes) and not with -q.
 *
 * Work done in passes (rate control encodes the animation several times, each pass counting
 * its frames from the start again) is followed as such: a count that goes back starts a new
 * pass, and the bar says which ("pass 2"). The time left is the current pass's, estimated
 * from the pace since its first unit (the first unit of an encode, its I-frame with the
 * hierarchy build, costs many times a later one, and counting it made the first estimates
 * wild), and shown only once half a second of that pace has been seen. */
#ifndef RPL_CLI_PROGRESS_H
#define RPL_CLI_PROGRESS_H

#include <stddef.h>
#include <stdint.h>

typedef struct cli_progress {
    const char *label;
    uint64_t total;
    double start;     /* seconds, monotonic */
    double last_draw; /* seconds, monotonic; 0 before the first draw */
    int enabled;      /* stderr is a terminal and not quiet */
    int drawn;        /* something is on the line and must be cleared */
    unsigned pass;    /* 1, 2, ...: a new one whenever the count goes back */
    uint64_t last_done;
    double pace_t;    /* when the pace measurement of this pass began (0: not yet) */
    uint64_t pace_done; /* units done then */
} cli_progress;

/** Monotonic time in seconds (for -v timings). */
double cli_now(void);

void progress_begin(cli_progress *p, const char *label, uint64_t total, int quiet);
/** Reports done units of total; draws at most 10 times a second, from 1 s on. */
void progress_update(cli_progress *p, uint64_t done);
/** Clears the bar. */
void progress_end(cli_progress *p);

/** Records done at time now (what progress_update() does before drawing: the pass and the
 * pace) and formats the line it would draw into buf, without the leading carriage return.
 * Pure apart from p's bookkeeping: no output, no clock (for the tests). */
void progress_format(cli_progress *p, uint64_t done, double now, char *buf, size_t size);

#endif
