/* scratch.h — the unit tests' scratch directory, whole-file helpers and
 * test images (private to tests/; test_io.c and test_jpeg.c share them).
 *
 * A test makes the directory with mkdtemp(scratch) (scratch holding a
 * template such as "test_io.XXXXXX"), names files in it with tpath(),
 * which keeps its last eight results, and removes it and its files with
 * remove_scratch(). slurp() reads a whole file, /proc ones included.
 */
#ifndef WP_TESTS_SCRATCH_H
#define WP_TESTS_SCRATCH_H

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "wp_image.h"

static char scratch[64];

static inline const char *tpath(const char *name)
{
    static char buf[8][sizeof scratch + 256];
    static int next;
    char *p = buf[next++ % 8];
    snprintf(p, sizeof buf[0], "%s/%.255s", scratch, name);
    return p;
}

/* The bytes of a file (free() them) and their count in *n; NULL when it
 * cannot be read. */
static inline unsigned char *slurp(const char *path, size_t *n)
{
    *n = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, len = 0;
    unsigned char *b = malloc(cap);
    size_t r;
    while (b && (r = fread(b + len, 1, cap - len, f)) > 0) {
        len += r;
        if (len == cap) {
            unsigned char *nb = realloc(b, cap *= 2);
            if (!nb) {
                free(b);
                b = NULL;
            }
            b = nb;
        }
    }
    fclose(f);
    *n = len;
    return b;
}

static inline int spit(const char *path, const void *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    int ok = fwrite(b, 1, n, f) == n;
    return fclose(f) == 0 && ok ? 0 : -1;
}

static inline void remove_scratch(void)
{
    DIR *d = opendir(scratch);
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            unlink(tpath(e->d_name));
    if (d)
        closedir(d);
    rmdir(scratch);
}

/* A test image: `levels` > 0 quantises samples to k/levels; `smooth` makes
 * it a gentle ramp, for lossy formats, instead of ripples. */
static inline wp_image *make_pattern(int w, int h, int ch, int levels, int smooth)
{
    wp_image *img = NULL;
    wp_error err;
    if (wp_image_create(&img, w, h, ch, &err) != WP_OK)
        return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < ch; c++) {
                double v = smooth ? 0.2 + 0.6 * (x + y + 7 * c) / (w + h + 7.0 * ch)
                                  : 0.5 + 0.45 * sin(0.37 * x + 0.21 * y + 1.3 * c);
                if (levels > 0)
                    v = floor(v * levels + 0.5) / levels;
                wp_image_pixel(img, x, y)[c] = (float)v;
            }
    return img;
}

static inline wp_image *make_image(int w, int h, int ch, int levels)
{
    return make_pattern(w, h, ch, levels, 0);
}

/* A smooth image, for lossy formats. */
static inline wp_image *make_smooth(int w, int h, int ch)
{
    return make_pattern(w, h, ch, 0, 1);
}

#endif
