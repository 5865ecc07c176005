/* check.h — the unit tests' few macros (private to tests/).
 *
 * CHECK(cond, fmt, ...) records a failure with its line and goes on, so
 * one run reports every broken case; main returns check_finish(), which
 * prints a summary and gives the exit status meson expects (0 pass, 1
 * fail, 77 skip when check_skip() was called and nothing failed).
 */
#ifndef WP_TESTS_CHECK_H
#define WP_TESTS_CHECK_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

static int check_failures, check_count, check_skipped;

#define CHECK(cond, ...)                                                    \
    do {                                                                    \
        check_count++;                                                      \
        if (!(cond)) {                                                      \
            check_failures++;                                               \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, \
                    #cond);                                                 \
            fprintf(stderr, __VA_ARGS__);                                   \
            fputc('\n', stderr);                                            \
        }                                                                   \
    } while (0)

#define CHECK_NEAR(a, b, tol, what)                                         \
    CHECK(fabs((double)(a) - (double)(b)) <= (tol),                         \
          "%s: %.9g vs %.9g (tolerance %.3g)", (what), (double)(a),         \
          (double)(b), (double)(tol))

static inline void check_skip(const char *why)
{
    printf("SKIP: %s\n", why);
    check_skipped = 1;
}

/* $WORLDPROJ_DATA, the shared sample images, when it names a directory;
 * else NULL after skipping, saying that `what` is not checked. */
static inline const char *check_data_dir(const char *what)
{
    const char *dir = getenv("WORLDPROJ_DATA");
    struct stat st;
    if (dir && *dir && stat(dir, &st) == 0 && S_ISDIR(st.st_mode))
        return dir;
    printf("SKIP: WORLDPROJ_DATA not set or missing: no %s\n", what);
    check_skipped = 1;
    return NULL;
}

static inline int check_finish(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    if (check_failures)
        return 1;
    if (check_skipped && check_count == 0)
        return 77;
    return 0;
}

#endif
