/* progress: done/total, rate and ETA for long stages.
 * On a terminal the line is redrawn in place at most every half second;
 * otherwise one line is printed per whole percent step, so logs stay short,
 * each starting with the UTC time.  With weights (the predicted CPU of each
 * item, in order: the campaign's cost model), the ETA is cost-weighted: the
 * predicted cost left times the measured seconds per predicted second so
 * far; without, items left over the item rate. */
#ifndef DUSTRIM_PROGRESS_H
#define DUSTRIM_PROGRESS_H

#include <stdio.h>

typedef struct {
    const char *label;  /* e.g. "dustrim-pile: piles" */
    long total;         /* items to do */
    long done;          /* items finished */
    long first;         /* items already finished at the start (a resumed run) */
    double t0;          /* start, monotonic seconds */
    double last;        /* last redraw, monotonic seconds */
    int last_pct;       /* last percent printed */
    int tty;            /* stderr is a terminal */
    FILE *out;          /* where to print (stderr; NULL: nowhere) */
    const double *weight; /* s, predicted cost of each item (NULL: all alike) */
    double wtotal;      /* s, sum of weight */
    double wdone;       /* s, weight of the items done */
    double wfirst;      /* s, weight of the items done before this run */
} progress_t;

double progress_now(void);  /* monotonic seconds */
void progress_start(progress_t *p, const char *label, long total);
/* Print to out instead of stderr (NULL: print nothing; library code that
 * reports progress takes the stream from its caller). */
void progress_to(progress_t *p, FILE *out);
void progress_step(progress_t *p, long done);
/* Cost-weight the ETA (w: total items long, kept by the caller; NULL: off). */
void progress_weights(progress_t *p, const double *w);
/* ETA in seconds from the state (elapsed el seconds since the start). */
double progress_eta(const progress_t *p, double el);
/* Mark items finished before this run (excluded from the rate). */
void progress_resume(progress_t *p, long done);
void progress_end(progress_t *p);

#endif
