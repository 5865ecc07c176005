/* exr_speed.c — the direct EXR codec (libproj/io/io_exr.cpp) timed alone,
 * in bytes of float pixels a second: decoding a file held in memory into
 * the image the engine samples, and encoding an image with each
 * compression into a memory file (so that disks do not count). Best of
 * RUNS runs each, wall and process CPU time, the encoded size.
 *
 *   exr_speed [IMAGE [RUNS [COMPRESSION...]]]   (IMAGE "": the test image)
 *
 * IMAGE: any file the library reads (default: a 4096 × 2048 RGB float
 * image of smooth noise); it is encoded as float EXR (half when the file
 * was half) with each COMPRESSION (default: none zip zips piz), and each
 * result decoded. A GB is 10^9 bytes of float samples (width × height ×
 * channels × 4), whatever the file's pixel type.
 */
#define _GNU_SOURCE
#include "io/io_private.h"

#include <math.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "bench.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

typedef struct timing {
    double wall, cpu;
    size_t bytes;
} timing;

/* Encodes img with compression comp into a fresh memory file, the last
 * run's left in *fd_out. */
static timing encode(const wp_image *img, const char *comp, int runs, int *fd_out)
{
    timing best = {1e30, 1e30, 0};
    wp_write_options opt;
    wp_write_options_init(&opt);
    opt.compression = comp;
    for (int r = 0; r < runs; r++) {
        int fd = memfd_create("exr_speed", 0);
        wp_error err;
        double w0 = bench_now(), c0 = cpu_now();
        wp_status s = wp__exr_write(img, &opt, false, fd, "encode", &err);
        double w = bench_now() - w0, c = cpu_now() - c0;
        if (s != WP_OK)
            bench_die("exr_speed", &err);
        if (w < best.wall)
            best.wall = w, best.cpu = c;
        best.bytes = (size_t)lseek(fd, 0, SEEK_END);
        if (r == runs - 1)
            *fd_out = fd;
        else
            close(fd);
    }
    return best;
}

static timing decode(int fd, int runs)
{
    timing best = {1e30, 1e30, 0};
    size_t n = (size_t)lseek(fd, 0, SEEK_END);
    unsigned char *b = mmap(NULL, n, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    wp_read_options opt;
    wp_read_options_init(&opt);
    for (int r = 0; r < runs && b != MAP_FAILED; r++) {
        wp_image *img = NULL;
        wp_error err;
        double w0 = bench_now(), c0 = cpu_now();
        wp_status s = wp__exr_read(&img, b, n, &opt, "decode", &err);
        double w = bench_now() - w0, c = cpu_now() - c0;
        if (s != WP_OK)
            bench_die("exr_speed", &err);
        wp_image_destroy(img);
        if (w < best.wall)
            best.wall = w, best.cpu = c;
    }
    best.bytes = n;
    if (b != MAP_FAILED)
        munmap(b, n);
    return best;
}

int main(int argc, char **argv)
{
    wp_error err;
    wp_image *img = NULL;
    int runs = argc > 2 ? atoi(argv[2]) : 3;
    if (argc > 1 && argv[1][0]) {
        if (wp_image_read(&img, argv[1], NULL, &err) != WP_OK)
            bench_die("exr_speed", &err);
    } else {
        if (wp_image_create(&img, 4096, 2048, 3, &err) != WP_OK)
            bench_die("exr_speed", &err);
        unsigned state = 1;
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < img->width; x++)
                for (int c = 0; c < 3; c++) {
                    state = state * 1103515245u + 12345u;
                    wp_image_pixel(img, x, y)[c] =
                        (1.5f + sinf(0.003f * (float)x * (float)(c + 1)) *
                                    cosf(0.002f * (float)y)) *
                        (1.0f + 0.05f * (float)(state >> 16 & 1023) / 1023.0f);
                }
    }
    static const char *const def[] = {"none", "zip", "zips", "piz"};
    const char *const *comps = argc > 3 ? (const char *const *)argv + 3 : def;
    int ncomp = argc > 3 ? argc - 3 : 4;
    double gb = (double)img->width * img->height * img->channels * 4 / 1e9;
    printf("%d × %d × %d %s, %.3f GB of float samples, %ld cores, best of %d\n", img->width,
           img->height, img->channels, wp_pixeltype_name(wp__exr_type(img->type)), gb,
           sysconf(_SC_NPROCESSORS_ONLN), runs);
    printf("%-8s %12s | %8s %8s %8s | %8s %8s %8s\n", "", "bytes", "enc s", "CPU s", "GB/s",
           "dec s", "CPU s", "GB/s");
    for (int i = 0; i < ncomp; i++) {
        int fd = -1;
        timing e = encode(img, comps[i], runs, &fd);
        timing d = decode(fd, runs);
        close(fd);
        printf("%-8s %12zu | %8.3f %8.3f %8.2f | %8.3f %8.3f %8.2f\n", comps[i], e.bytes,
               e.wall, e.cpu, gb / e.wall, d.wall, d.cpu, gb / d.wall);
    }
    wp_image_destroy(img);
    return 0;
}
