/* unionfind: connected components of a graph on n nodes (disjoint sets with
 * path halving and union by size), the one connectivity helper of the
 * outcome analysis (grains touching the chondrule through contacts,
 * src/analysis/outcome.c) and of the aggregate builders (one connected
 * aggregate, src/pack/aggregate.c).  Components do not depend on the order
 * of the unions; which node is a component's root does. */
#ifndef DUSTRIM_UNIONFIND_H
#define DUSTRIM_UNIONFIND_H

#include <stddef.h>

#include "err.h"

typedef struct {
    size_t n;        /* 1, nodes */
    size_t groups;   /* 1, components (n after unionfind_init) */
    size_t *parent;  /* 1, n entries: a node's parent; a root is its own */
    size_t *size;    /* 1, n entries: a root's component size */
} unionfind_t;

/* n singletons.  ERR_RUNTIME (WHAT named) when memory runs out; *u is then
 * empty and unionfind_free is still safe. */
int unionfind_init(unionfind_t *u, size_t n, const char *what, err_t *e);

/* The root of i's component (halves the path on the way). */
size_t unionfind_find(unionfind_t *u, size_t i);

/* Join the components of a and b; 1 if they were apart, 0 if already one.
 * The larger component's root stays root (equal sizes: the smaller index). */
int unionfind_union(unionfind_t *u, size_t a, size_t b);

void unionfind_free(unionfind_t *u);

#endif
