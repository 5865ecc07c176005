/* bench.h — what every benchmark program here needs: a monotonic clock
 * and a fatal error that names the program. */
#ifndef WP_BENCH_H
#define WP_BENCH_H

#include "wp_error.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static inline double bench_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

_Noreturn static inline void bench_die(const char *prog, const wp_error *err)
{
    fprintf(stderr, "%s: %s\n", prog, err->msg);
    exit(1);
}

#endif
