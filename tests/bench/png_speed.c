/* png_speed.c — the direct PNG codec (libproj/io/io_png.c) timed alone:
 * encoding an image with 1, 2, … threads, and with the OpenImageIO module
 * when it loads; decoding the result both ways. Best of RUNS runs each,
 * wall and process CPU time, the encoded size.
 *
 *   png_speed [IMAGE [RUNS [uint8|uint16]]]   (IMAGE "": the test image)
 *
 * IMAGE: any file the library reads (default: a 6144 × 1024 smooth RGB
 * test image); it is written as sRGB-encoded PNG of the given type
 * (default uint8) to /dev/null-like memory files, so disks do not count.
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

/* Encodes img into a fresh memory file: threads > 0 direct, 0 module. */
static timing encode(const wp_image *img, const wp__oiio_api *oiio, int threads,
                     wp_pixeltype type, int runs, int *fd_out)
{
    timing best = {1e30, 1e30, 0};
    wp_write_options opt;
    wp_write_options_init(&opt);
    opt.type = type;
    for (int r = 0; r < runs; r++) {
        int fd = memfd_create("png_speed", 0);
        wp_error err;
        double w0 = bench_now(), c0 = cpu_now();
        wp_status s = threads > 0 ? wp__png_write(img, &opt, fd, threads, "direct", &err)
                                  : oiio->encode(img, "png", &opt, true, fd, NULL, "module", &err);
        double w = bench_now() - w0, c = cpu_now() - c0;
        if (s != WP_OK)
            bench_die("png_speed", &err);
        if (w < best.wall)
            best.wall = w, best.cpu = c;
        best.bytes = (size_t)lseek(fd, 0, SEEK_END);
        if (fd_out && r == runs - 1)
            *fd_out = fd;
        else
            close(fd);
    }
    return best;
}

static timing decode(int fd, const wp__oiio_api *oiio, int runs)
{
    timing best = {1e30, 1e30, 0};
    size_t n = (size_t)lseek(fd, 0, SEEK_END);
    unsigned char *b = mmap(NULL, n, PROT_READ, MAP_PRIVATE, fd, 0);
    wp_read_options opt;
    wp_read_options_init(&opt);
    for (int r = 0; r < runs && b != MAP_FAILED; r++) {
        wp_image *img = NULL;
        wp_error err;
        double w0 = bench_now(), c0 = cpu_now();
        wp_status s = oiio ? oiio->read(&img, b, n, "png", &opt, NULL, NULL, "module", &err)
                           : wp__png_read(&img, b, n, &opt, "direct", &err);
        double w = bench_now() - w0, c = cpu_now() - c0;
        if (s != WP_OK)
            bench_die("png_speed", &err);
        wp_image_destroy(img);
        if (w < best.wall)
            best.wall = w, best.cpu = c;
    }
    best.bytes = n;
    munmap(b, n);
    return best;
}

int main(int argc, char **argv)
{
    wp_error err;
    wp_image *img = NULL;
    int runs = argc > 2 ? atoi(argv[2]) : 3;
    wp_pixeltype type = argc > 3 && strcmp(argv[3], "uint16") == 0 ? WP_TYPE_UINT16 : WP_TYPE_UINT8;
    if (argc > 1 && argv[1][0]) {
        if (wp_image_read(&img, argv[1], NULL, &err) != WP_OK)
            bench_die("png_speed", &err);
    } else {
        if (wp_image_create(&img, 6144, 1024, 3, &err) != WP_OK)
            bench_die("png_speed", &err);
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < img->width; x++)
                for (int c = 0; c < 3; c++)
                    wp_image_pixel(img, x, y)[c] =
                        0.5f + 0.4f * sinf(0.01f * (float)x * (float)(c + 1)) *
                                   cosf(0.013f * (float)y);
    }
    snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
    printf("%d × %d × %d, %s PNG, best of %d\n", img->width, img->height, img->channels,
           wp_pixeltype_name(type), runs);
    printf("%-22s %9s %9s %12s\n", "", "wall s", "CPU s", "bytes");
    int fd = -1;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    for (int t = 1; t <= (cores > 2 ? cores : 2); t++) {
        timing e = encode(img, NULL, t, type, runs, t == 1 ? &fd : NULL);
        printf("encode direct, %d thr%s %9.3f %9.3f %12zu\n", t, t > 1 ? "s" : " ", e.wall, e.cpu,
               e.bytes);
    }
    const wp__oiio_api *oiio = wp__oiio("png_speed", &err);
    if (oiio) {
        timing e = encode(img, oiio, 0, type, runs, NULL);
        printf("%-22s %9.3f %9.3f %12zu\n", "encode module", e.wall, e.cpu, e.bytes);
    } else
        printf("(module not loaded: %s)\n", err.msg);
    timing d = decode(fd, NULL, runs);
    printf("%-22s %9.3f %9.3f\n", "decode direct", d.wall, d.cpu);
    if (oiio) {
        d = decode(fd, oiio, runs);
        printf("%-22s %9.3f %9.3f\n", "decode module", d.wall, d.cpu);
    }
    close(fd);
    wp_image_destroy(img);
    return 0;
}
