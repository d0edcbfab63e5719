/* Progress bar; see progress.h. */
#include "progress.h"

#include <stdio.h>
#include <time.h>
#include <unistd.h>

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void progress_begin(cli_progress *p, const char *label, uint64_t total, int quiet)
{
    p->label = label;
    p->total = total;
    p->start = cli_now();
    p->last_draw = 0;
    p->enabled = !quiet && isatty(fileno(stderr));
    p->drawn = 0;
}

void progress_update(cli_progress *p, uint64_t done)
{
    if (!p->enabled)
        return;
    double t = cli_now();
    /* Work that ends within a second never shows a bar; redraw at most 10 times a second. */
    if (t - p->start < 1.0 || (p->last_draw > 0 && t - p->last_draw < 0.1))
        return;
    p->last_draw = t;
    double frac = p->total ? (double)done / (double)p->total : 0.0;
    if (frac > 1)
        frac = 1;
    enum { WIDTH = 30 };
    char bar[WIDTH + 1];
    int fill = (int)(frac * WIDTH);
    for (int i = 0; i < WIDTH; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[WIDTH] = '\0';
    double el = t - p->start, eta = frac > 0 ? el / frac - el : 0;
    fprintf(stderr, "\r%s [%s] %3d%% %llu/%llu  %.0fs left ", p->label, bar, (int)(frac * 100),
            (unsigned long long)done, (unsigned long long)p->total, eta);
    fflush(stderr);
    p->drawn = 1;
}

void progress_end(cli_progress *p)
{
    if (p->enabled && p->drawn) {
        fprintf(stderr, "\r\033[K");
        fflush(stderr);
    }
    p->drawn = 0;
}
