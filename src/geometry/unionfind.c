/* unionfind: disjoint sets (definitions in unionfind.h). */
#include <stdlib.h>

#include "unionfind.h"

int unionfind_init(unionfind_t *u, size_t n, const char *what, err_t *e)
{
    *u = (unionfind_t){0};
    u->parent = err_malloc(e, n, sizeof *u->parent, what);
    u->size = u->parent ? err_malloc(e, n, sizeof *u->size, what) : NULL;
    if (!u->size) {
        unionfind_free(u);
        return ERR_RUNTIME;
    }
    for (size_t i = 0; i < n; i++) {
        u->parent[i] = i;
        u->size[i] = 1;
    }
    u->n = u->groups = n;
    return ERR_OK;
}

size_t unionfind_find(unionfind_t *u, size_t i)
{
    size_t *parent = u->parent;
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];   /* path halving */
        i = parent[i];
    }
    return i;
}

int unionfind_union(unionfind_t *u, size_t a, size_t b)
{
    a = unionfind_find(u, a);
    b = unionfind_find(u, b);
    if (a == b) return 0;
    if (u->size[a] < u->size[b] || (u->size[a] == u->size[b] && a > b)) {
        size_t t = a;
        a = b;
        b = t;
    }
    u->parent[b] = a;
    u->size[a] += u->size[b];
    u->groups--;
    return 1;
}

void unionfind_free(unionfind_t *u)
{
    free(u->parent);
    free(u->size);
    *u = (unionfind_t){0};
}
