/* child_cost.c — what decoding in a child process (libproj/io/io_child.c)
 * costs per file: the OpenImageIO module's read of the same bytes in
 * this process and through wp__oiio_read_child, best and median of RUNS
 * runs each, wall time, and the CPU time of this process and its children
 * (on a loaded machine the wall time mostly measures waiting for a core). The module is loaded once before timing, as a
 * batch loads it once.
 *
 *   child_cost FILE [RUNS [FORMAT]]   (FORMAT: OpenImageIO's name, default tiff)
 */
#define _GNU_SOURCE
#include "io/io_private.h"

#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "bench.h"

static unsigned char *read_whole(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    wp__bytes b = {NULL, 0, 0};
    size_t got;
    while (f && wp__bytes_reserve(&b, b.size + 65536) == 0 &&
           (got = fread(b.data + b.size, 1, b.cap - b.size, f)) > 0)
        b.size += got;
    if (f)
        fclose(f);
    *n = b.size;
    return b.data;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* User and system time of this process and its reaped children. */
static double cpu_all(void)
{
    double t = 0;
    struct rusage ru;
    for (int who = 0; who < 2; who++)
        if (getrusage(who ? RUSAGE_CHILDREN : RUSAGE_SELF, &ru) == 0)
            t += (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    return t;
}

/* Times runs reads of data (child or not): best and median wall time and
 * the mean CPU time into t. */
static void time_reads(const wp__oiio_api *oiio, const unsigned char *data, size_t n,
                       const char *format, bool child, int runs, double t[3])
{
    double c0 = cpu_all();
    wp_read_options opt;
    wp_read_options_init(&opt);
    double *w = calloc((size_t)runs, sizeof *w);
    for (int r = 0; r < runs; r++) {
        wp_image *img = NULL;
        wp_error err;
        double w0 = bench_now();
        wp_status s = child ? wp__oiio_read_child(&img, oiio, data, n, format, &opt, "child", &err)
                            : oiio->read(&img, data, n, format, &opt, NULL, NULL, "module", &err);
        w[r] = bench_now() - w0;
        if (s != WP_OK)
            bench_die("child_cost", &err);
        wp_image_destroy(img);
    }
    qsort(w, (size_t)runs, sizeof *w, by_value);
    t[0] = w[0];
    t[1] = w[runs / 2];
    t[2] = (cpu_all() - c0) / runs;
    free(w);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: child_cost FILE [RUNS]\n");
        return 64;
    }
    int runs = argc > 2 ? atoi(argv[2]) : 9;
    if (runs < 1)
        runs = 1;
    size_t n = 0;
    unsigned char *data = read_whole(argv[1], &n);
    wp_error err;
    const wp__oiio_api *oiio = wp__oiio(argv[1], &err);
    if (!data || !oiio) {
        fprintf(stderr, "child_cost: %s: %s\n", argv[1], data ? err.msg : "cannot read");
        return 66;
    }
    const char *format = argc > 3 ? argv[3] : "tiff";
    double in[3], out[3];
    /* The child first: a tool's process never decodes with OpenImageIO
     * itself, so its thread pool does not exist yet when it forks. */
    time_reads(oiio, data, n, format, true, runs, out);
    time_reads(oiio, data, n, format, false, runs, in);
    printf("%s (%zu bytes), %d runs: in process best %.2f ms median %.2f ms cpu %.2f ms; "
           "in a child best %.2f ms median %.2f ms cpu %.2f ms\n",
           argv[1], n, runs, 1e3 * in[0], 1e3 * in[1], 1e3 * in[2], 1e3 * out[0],
           1e3 * out[1], 1e3 * out[2]);
    free(data);
    return 0;
}
