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
    p->pass = 1;
    p->last_done = 0;
    p->pace_t = 0;
    p->pace_done = 0;
}

/* The pace is measured from the pass's first report on, and trusted after this long. */
#define PACE_MIN_S 0.5

void progress_format(cli_progress *p, uint64_t done, double now, char *buf, size_t size)
{
    if (done < p->last_done) { /* the count went back: a new pass */
        p->pass++;
        p->pace_t = 0;
    }
    p->last_done = done;
    if (p->pace_t == 0 && done >= 1) {
        p->pace_t = now;
        p->pace_done = done;
    }
    double frac = p->total ? (double)done / (double)p->total : 0.0;
    if (frac > 1)
        frac = 1;
    enum { WIDTH = 30 };
    char bar[WIDTH + 1];
    int fill = (int)(frac * WIDTH);
    for (int i = 0; i < WIDTH; i++)
        bar[i] = i < fill ? '#' : '.';
    bar[WIDTH] = '\0';
    char pass[32] = "", left[48] = "";
    if (p->pass > 1)
        snprintf(pass, sizeof pass, " pass %u", p->pass);
    const double paced = now - p->pace_t;
    if (p->pace_t > 0 && done > p->pace_done && paced >= PACE_MIN_S && done <= p->total) {
        double rate = (double)(done - p->pace_done) / paced;
        snprintf(left, sizeof left, "  %.0fs left%s", (double)(p->total - done) / rate,
                 p->pass > 1 ? " in this pass" : "");
    }
    snprintf(buf, size, "%s%s [%s] %3d%% %llu/%llu%s ", p->label, pass, bar, (int)(frac * 100),
             (unsigned long long)done, (unsigned long long)p->total, left);
}

void progress_update(cli_progress *p, uint64_t done)
{
    if (!p->enabled)
        return;
    double t = cli_now();
    char line[256];
    /* the bookkeeping on every report (a pass can be missed between two draws otherwise) */
    int draw = !(t - p->start < 1.0 || (p->last_draw > 0 && t - p->last_draw < 0.1)) ||
               done < p->last_done;
    progress_format(p, done, t, line, sizeof line);
    /* Work that ends within a second never shows a bar; redraw at most 10 times a second. */
    if (!draw || t - p->start < 1.0)
        return;
    p->last_draw = t;
    fprintf(stderr, "\r%s\033[K", line);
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
