#include <time.h>
#include <unistd.h>

#include "progress.h"

#define PROGRESS_REDRAW_S 0.5

double progress_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void progress_start(progress_t *p, const char *label, long total)
{
    p->label = label;
    p->total = total > 0 ? total : 1;
    p->done = 0;
    p->first = 0;
    p->t0 = p->last = progress_now();
    p->last_pct = -1;
    p->out = stderr;
    p->tty = isatty(fileno(stderr));
    p->weight = NULL;
    p->wtotal = p->wdone = p->wfirst = 0.0;
}

void progress_to(progress_t *p, FILE *out)
{
    p->out = out;
    p->tty = out != NULL && isatty(fileno(out));
}

void progress_weights(progress_t *p, const double *w)
{
    p->weight = w;
    p->wtotal = 0.0;
    if (w)
        for (long i = 0; i < p->total; i++) p->wtotal += w[i];
    if (!(p->wtotal > 0)) p->weight = NULL;
}

static double progress_weight_upto(const progress_t *p, long done)
{
    double s = 0.0;
    for (long i = 0; i < done && i < p->total; i++) s += p->weight[i];
    return s;
}

double progress_eta(const progress_t *p, double el)
{
    if (p->weight) {
        double wrun = p->wdone - p->wfirst;
        return wrun > 0 ? el * (p->wtotal - p->wdone) / wrun : 0.0;
    }
    double rate = el > 0 ? (double)(p->done - p->first) / el : 0.0;
    return rate > 0 ? (double)(p->total - p->done) / rate : 0.0;
}

static void progress_print(progress_t *p, double now, const char *end)
{
    if (p->out == NULL) return;
    double el = now - p->t0, rate = el > 0 ? (double)(p->done - p->first) / el : 0.0;
    double eta = progress_eta(p, el);
    char stamp[32] = "";
    if (!p->tty) {
        time_t t = time(NULL);
        struct tm tm;
        if (gmtime_r(&t, &tm)) strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ ", &tm);
    }
    if (p->weight)
        fprintf(p->out, "%s%s%s: %ld/%ld (%3.0f%% of the predicted cost), %.3g/min, ETA %.0f s "
                "(cost-weighted)%s", p->tty ? "\r" : "", stamp, p->label, p->done, p->total,
                100.0 * p->wdone / p->wtotal, 60.0 * rate, eta, end);
    else
        fprintf(p->out, "%s%s%s: %ld/%ld (%3.0f%%), %.3g/min, ETA %.0f s%s", p->tty ? "\r" : "",
                stamp, p->label, p->done, p->total, 100.0 * (double)p->done / (double)p->total,
                60.0 * rate, eta, end);
    fflush(p->out);
}

void progress_step(progress_t *p, long done)
{
    p->done = done;
    if (p->weight) p->wdone = progress_weight_upto(p, done);
    double now = progress_now();
    int pct = (int)(100 * done / p->total);
    if (p->tty) {
        if (now - p->last >= PROGRESS_REDRAW_S) {
            progress_print(p, now, "");
            p->last = now;
        }
    } else if (pct > p->last_pct) {
        p->last_pct = pct;
        progress_print(p, now, "\n");
    }
}

void progress_resume(progress_t *p, long done)
{
    p->first = done;
    if (p->weight) p->wfirst = progress_weight_upto(p, done);
    progress_step(p, done);
}

void progress_end(progress_t *p)
{
    if (p->tty) progress_print(p, progress_now(), "\n");
}
