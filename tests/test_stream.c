/* test_stream.c — wp_stream (libproj/io/stream.c): images one after
 * another in a pipe, each read exactly (the bytes after it stay in the
 * pipe), equal to the same file read by name, in every format a stream
 * carries (PNG, EXR with one and several lines a chunk, PPM of 8 and 16
 * bits, PGM, PFM); a clean end, a truncated frame named by its index. */
#include "check.h"
#include "scratch.h"

#include <string.h>
#include <unistd.h>

#include "worldproj.h"

static wp_image *pattern(int w, int h, int ch, int seed)
{
    wp_image *img;
    wp_error err = {0};
    if (wp_image_create(&img, w, h, ch, &err) != WP_OK)
        return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int c = 0; c < ch; c++)
                wp_image_pixel(img, x, y)[c] = (float)((x * 7 + y * 13 + c * 5 + seed) % 64) / 63;
    return img;
}

static bool same(const wp_image *a, const wp_image *b)
{
    if (!a || !b || a->width != b->width || a->height != b->height || a->channels != b->channels)
        return false;
    for (int y = 0; y < a->height; y++)
        if (memcmp(wp_image_pixel(a, 0, y), wp_image_pixel(b, 0, y),
                   sizeof(float) * (size_t)a->width * (size_t)a->channels))
            return false;
    return true;
}

/* A pipe holding bytes (they must fit in its buffer); the read end. */
static int piped(const unsigned char *b, size_t n)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    bool ok = write(fd[1], b, n) == (ssize_t)n;
    close(fd[1]);
    if (!ok) {
        close(fd[0]);
        return -1;
    }
    return fd[0];
}

static void one_format(const char *ext, const char *compression, wp_pixeltype type, int ch)
{
    char what[64], name[2][32];
    snprintf(what, sizeof what, "%s%s%s", ext, compression ? " " : "",
             compression ? compression : "");
    wp_error err = {0};
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.type = type;
    wo.compression = compression;
    unsigned char *bytes[2] = {0};
    size_t n[2] = {0};
    wp_image *file[2] = {0};
    for (int k = 0; k < 2; k++) {
        snprintf(name[k], sizeof name[k], "f%d.%s", k, ext);
        wp_image *img = pattern(37, 45, ch, k * 11);
        CHECK(img && wp_image_write(img, tpath(name[k]), &wo, &err) == WP_OK, "%s: write: %s",
              what, err.msg);
        wp_image_destroy(img);
        bytes[k] = slurp(tpath(name[k]), &n[k]);
        CHECK(wp_image_read(&file[k], tpath(name[k]), NULL, &err) == WP_OK, "%s: read: %s", what,
              err.msg);
    }
    if (!bytes[0] || !bytes[1] || n[0] + n[1] + 4 > 60000) {
        CHECK(false, "%s: files of %zu and %zu bytes", what, n[0], n[1]);
        goto done;
    }
    unsigned char all[65536];
    memcpy(all, bytes[0], n[0]);
    memcpy(all + n[0], bytes[1], n[1]);
    memcpy(all + n[0] + n[1], "TAIL", 4);
    /* Two frames, then the bytes after them are still in the pipe. */
    int fd = piped(all, n[0] + n[1] + 4);
    wp_stream *s = NULL;
    CHECK(fd >= 0 && wp_stream_open(&s, fd, "<pipe>", &err) == WP_OK, "%s: open", what);
    for (int k = 0; s && k < 2; k++) {
        wp_image *img = NULL;
        wp_status st = wp_stream_read(s, &img, NULL, &err);
        CHECK(st == WP_OK && same(img, file[k]), "%s: frame %d (%s)", what, k,
              st ? err.msg : "differs");
        wp_image_destroy(img);
    }
    char tail[8] = "";
    CHECK(s && read(fd, tail, sizeof tail) == 4 && memcmp(tail, "TAIL", 4) == 0,
          "%s: the bytes after the frames were taken", what);
    wp_stream_close(s);
    close(fd);
    /* The end of a stream after a frame is clean. */
    fd = piped(all, n[0]);
    s = NULL;
    wp_image *img = NULL;
    if (fd >= 0 && wp_stream_open(&s, fd, "<pipe>", &err) == WP_OK) {
        CHECK(wp_stream_read(s, &img, NULL, &err) == WP_OK && img, "%s: one frame", what);
        wp_image_destroy(img);
        img = NULL;
        CHECK(wp_stream_end(s) && wp_stream_read(s, &img, NULL, &err) == WP_OK && !img,
              "%s: a clean end", what);
        wp_stream_close(s);
    }
    if (fd >= 0)
        close(fd);
    /* A second frame cut short is bad data, named by its index. */
    fd = piped(all, n[0] + n[1] - 9);
    s = NULL;
    if (fd >= 0 && wp_stream_open(&s, fd, "<pipe>", &err) == WP_OK) {
        CHECK(wp_stream_read(s, &img, NULL, &err) == WP_OK, "%s: first of a cut stream", what);
        wp_image_destroy(img);
        img = NULL;
        wp_status st = wp_stream_read(s, &img, NULL, &err);
        CHECK(st == WP_ERR_DATA && strstr(err.msg, "frame 1") && !img,
              "%s: a cut frame: %d %s", what, st, err.msg);
        wp_image_destroy(img);
        wp_stream_close(s);
    }
    if (fd >= 0)
        close(fd);
done:
    for (int k = 0; k < 2; k++) {
        free(bytes[k]);
        wp_image_destroy(file[k]);
        unlink(tpath(name[k]));
    }
}

int main(void)
{
    snprintf(scratch, sizeof scratch, "test_stream.XXXXXX");
    if (!mkdtemp(scratch)) {
        perror("mkdtemp");
        return 1;
    }
    one_format("png", NULL, WP_TYPE_UINT8, 3);
    one_format("png", NULL, WP_TYPE_UINT16, 4);
    one_format("exr", "none", WP_TYPE_FLOAT, 3);
    one_format("exr", "zip", WP_TYPE_HALF, 4); /* 16 lines a chunk */
    one_format("exr", "piz", WP_TYPE_FLOAT, 3); /* 32 lines a chunk */
    one_format("exr", "rle", WP_TYPE_HALF, 1);
    one_format("pfm", NULL, WP_TYPE_FLOAT, 3);
    one_format("pfm", NULL, WP_TYPE_FLOAT, 1);
    one_format("ppm", NULL, WP_TYPE_UINT8, 3);
    one_format("ppm", NULL, WP_TYPE_UINT16, 3);
    one_format("pgm", NULL, WP_TYPE_UINT8, 1);
    remove_scratch();
    return check_finish("stream");
}
