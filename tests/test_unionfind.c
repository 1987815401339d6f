/* unionfind: components of known graphs, the count, which root stays, the
 * order of unions not mattering for the components.  (Running out of
 * memory, err_malloc's ERR_RUNTIME, is not provoked here.) */

#include "check.h"
#include "unionfind.h"

int main(void)
{
    err_t e = {0};
    unionfind_t u;
    CHECK(unionfind_init(&u, 10, "test", &e) == ERR_OK && u.groups == 10, "10 singletons");
    int all_alone = 1;
    for (size_t i = 0; i < 10; i++) all_alone &= unionfind_find(&u, i) == i;
    CHECK(all_alone, "each singleton is its own root");
    /* components {0,1,2,3}, {4,5}, {6}, {7,8,9} */
    const size_t ed[][2] = {{0, 1}, {2, 3}, {1, 3}, {5, 4}, {9, 8}, {7, 9}};
    int merged = 0;
    for (size_t k = 0; k < sizeof ed / sizeof ed[0]; k++)
        merged += unionfind_union(&u, ed[k][0], ed[k][1]);
    CHECK(merged == 6 && u.groups == 4, "6 joining edges: 4 components (got %d, %zu)", merged, u.groups);
    CHECK(unionfind_union(&u, 0, 2) == 0 && u.groups == 4, "an edge inside a component joins nothing");
    CHECK(unionfind_find(&u, 3) == unionfind_find(&u, 0) &&
              unionfind_find(&u, 4) == unionfind_find(&u, 5) &&
              unionfind_find(&u, 7) == unionfind_find(&u, 8),
          "members share their root");
    CHECK(unionfind_find(&u, 0) != unionfind_find(&u, 4) && unionfind_find(&u, 6) == 6 &&
              unionfind_find(&u, 4) != unionfind_find(&u, 7),
          "components stay apart");
    CHECK(unionfind_find(&u, 0) == 0 && u.size[0] == 4,
          "equal sizes: the smaller index is root (0, size 4)");
    CHECK(unionfind_find(&u, 4) == 4 && u.size[4] == 2, "{5, 4}: 4 is root whichever side it came from");
    unionfind_union(&u, 6, 0);
    CHECK(unionfind_find(&u, 6) == 0 && u.size[0] == 5, "the larger component's root stays root");
    /* the same edges in reverse order give the same partition */
    unionfind_t v;
    CHECK(unionfind_init(&v, 10, "test", &e) == ERR_OK, "a second set");
    unionfind_union(&v, 0, 6);
    for (size_t k = sizeof ed / sizeof ed[0]; k-- > 0;) unionfind_union(&v, ed[k][1], ed[k][0]);
    int same = v.groups == u.groups;
    for (size_t i = 0; i < 10; i++)
        for (size_t j = 0; j < 10; j++)
            same &= (unionfind_find(&u, i) == unionfind_find(&u, j)) ==
                    (unionfind_find(&v, i) == unionfind_find(&v, j));
    CHECK(same, "edges in another order and direction: the same components");
    /* a long chain: path halving keeps the answer */
    unionfind_t w;
    enum { N = 100000 };
    CHECK(unionfind_init(&w, N, "test", &e) == ERR_OK, "a chain of %d", N);
    for (size_t i = 1; i < N; i++) unionfind_union(&w, i, i - 1);
    CHECK(w.groups == 1 && unionfind_find(&w, N - 1) == unionfind_find(&w, 0), "one component");
    unionfind_free(&u);
    unionfind_free(&v);
    unionfind_free(&w);
    CHECK(u.parent == NULL && u.n == 0, "freed sets are empty");
    unionfind_free(&u);
    CHECK(unionfind_init(&u, 0, "test", &e) == ERR_OK && u.groups == 0, "no nodes: no components");
    unionfind_free(&u);
    CHECK_DONE();
}
