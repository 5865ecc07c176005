/* test_io.c — unit tests of the I/O module against real files.
 *
 * Every case writes real files with OpenImageIO through wp_image_write and
 * reads them back with wp_image_read, in a scratch directory made in the
 * working directory. EXR headers are checked byte by byte with a small
 * parser here (so that "the envmap attribute is there" means what OpenEXR
 * itself would see), standard input and output are exercised in forked
 * children with dup2, and failures are provoked for real: missing files,
 * a truncated JPEG, a lying PNG header, /dev/full, a closed pipe, a file
 * size limit part way through a write. Files from ../shared/data are read
 * when WORLDPROJ_DATA names their directory.
 */
#define _XOPEN_SOURCE 700

#include "wp_io.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "scratch.h"

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Files in the scratch directory whose names start with prefix. */
static int count_prefixed(const char *prefix)
{
    DIR *d = opendir(scratch);
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d)) != NULL)
        if (strncmp(e->d_name, prefix, strlen(prefix)) == 0)
            n++;
    if (d)
        closedir(d);
    return n;
}

/* Makes channel 3 an alpha of 1, 0.2 (51/255, 13107/65535) or 0, and
 * associates the colour with it, so that PNG's unassociated alpha can
 * hold the image exactly. */
static void premultiply(wp_image *img)
{
    static const float alphas[3] = {1.0f, 0.2f, 0.0f};
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            float *p = wp_image_pixel(img, x, y);
            p[3] = alphas[(x + y) % 3];
            for (int c = 0; c < 3; c++)
                p[c] *= p[3];
        }
}

static double max_diff(const wp_image *a, const wp_image *b, int relative)
{
    if (a->width != b->width || a->height != b->height ||
        a->channels != b->channels)
        return INFINITY;
    double m = 0;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++)
            for (int c = 0; c < a->channels; c++) {
                double va = wp_image_pixel(a, x, y)[c];
                double vb = wp_image_pixel(b, x, y)[c];
                double d = fabs(va - vb);
                if (relative)
                    d /= fmax(fabs(va), 1e-3);
                if (!(d <= m))
                    m = isnan(d) ? INFINITY : d;
            }
    return m;
}

/* ---- a minimal EXR header reader ---------------------------------------- */

/* Finds attribute `name` in an EXR file's (single-part) header; copies its
 * type name and up to cap bytes of its value. Returns its size, or -1. */
static int exr_attr(const char *path, const char *name, char *type,
                    unsigned char *value, int cap)
{
    size_t n;
    unsigned char *b = slurp(path, &n);
    int found = -1;
    if (!b || n < 8 || memcmp(b, "\x76\x2f\x31\x01", 4) != 0) {
        free(b);
        return -1;
    }
    size_t p = 8;
    while (p < n && b[p] != 0) {
        const char *an = (const char *)b + p;
        size_t anl = strnlen(an, n - p);
        p += anl + 1;
        if (p >= n)
            break;
        const char *at = (const char *)b + p;
        size_t atl = strnlen(at, n - p);
        p += atl + 1;
        if (p + 4 > n)
            break;
        int32_t size = (int32_t)((uint32_t)b[p] | (uint32_t)b[p + 1] << 8 |
                                 (uint32_t)b[p + 2] << 16 |
                                 (uint32_t)b[p + 3] << 24);
        p += 4;
        if (size < 0 || p + (size_t)size > n)
            break;
        if (strcmp(an, name) == 0) {
            snprintf(type, 32, "%s", at);
            memcpy(value, b + p, (size_t)(size < cap ? size : cap));
            found = size;
            break;
        }
        p += (size_t)size;
    }
    free(b);
    return found;
}

/* ---- round trips ------------------------------------------------------- */

static void round_trip(const char *file, int w, int h, int ch, int levels,
                       wp_pixeltype type, const char *cs, double tol,
                       int relative, wp_pixeltype expect_type)
{
    wp_image *img = levels >= 0 ? make_image(w, h, ch, levels)
                                : make_smooth(w, h, ch);
    wp_error err;
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.type = type;
    CHECK(img != NULL, "make image");
    if (!img)
        return;
    snprintf(img->colorspace, sizeof img->colorspace, "%s", cs);
    if (ch == 4 && strstr(file, ".png"))
        premultiply(img);
    if (ch == 7)
        for (int c = 0; c < 7; c++)
            snprintf(img->chname[c], WP_CHANNEL_NAME_SIZE, "band%d", c);
    const char *path = tpath(file);
    wp_status s = wp_image_write(img, path, &wo, &err);
    CHECK(s == WP_OK, "write %s: %s", file, err.msg);
    wp_image *back = NULL;
    s = wp_image_read(&back, path, NULL, &err);
    CHECK(s == WP_OK, "read %s: %s", file, err.msg);
    if (s == WP_OK) {
        CHECK(back->width == w && back->height == h && back->channels == ch,
              "%s: %d×%d×%d", file, back->width, back->height, back->channels);
        /* PNG's alpha is unassociated on the way: one code value. */
        if (ch == 4 && strstr(file, ".png"))
            tol = type == WP_TYPE_UINT8 ? 1.0 / 255 : 1.0 / 65535;
        double d = max_diff(img, back, relative);
        CHECK(d <= tol, "%s: max difference %g > %g", file, d, tol);
        CHECK(back->type == expect_type, "%s: type %s, expected %s", file,
              wp_pixeltype_name(back->type), wp_pixeltype_name(expect_type));
        if (ch == 4)
            CHECK(back->alpha == 3, "%s: alpha %d", file, back->alpha);
        else
            CHECK(back->alpha == -1, "%s: alpha %d", file, back->alpha);
        if (ch == 7 && strstr(file, ".exr"))
            CHECK(strcmp(back->chname[5], "band5") == 0,
                  "%s: channel 5 named %s", file, back->chname[5]);
        if (ch == 3)
            CHECK(strcmp(back->chname[0], "R") == 0 &&
                      strcmp(back->chname[2], "B") == 0,
                  "%s: channels %s %s", file, back->chname[0],
                  back->chname[2]);
        CHECK(strcmp(back->colorspace, cs) == 0, "%s: colour space %s, not %s",
              file, back->colorspace, cs);
    }
    wp_image_destroy(back);
    wp_image_destroy(img);
}

static void test_round_trips(void)
{
    static const int chans[] = {1, 3, 4, 7};
    char name[64];
    for (int i = 0; i < 4; i++) {
        int ch = chans[i];
        snprintf(name, sizeof name, "half%d.exr", ch);
        round_trip(name, 37, 21, ch, 1024, WP_TYPE_HALF, "linear", 0, 0,
                   WP_TYPE_HALF);
        snprintf(name, sizeof name, "float%d.exr", ch);
        round_trip(name, 37, 21, ch, 0, WP_TYPE_FLOAT, "linear", 0, 0,
                   WP_TYPE_FLOAT);
        snprintf(name, sizeof name, "u8_%d.tif", ch);
        round_trip(name, 37, 21, ch, 255, WP_TYPE_UINT8, "sRGB", 1e-6, 0,
                   WP_TYPE_UINT8);
        snprintf(name, sizeof name, "u16_%d.tif", ch);
        round_trip(name, 37, 21, ch, 65535, WP_TYPE_UINT16, "sRGB", 1e-7, 0,
                   WP_TYPE_UINT16);
        snprintf(name, sizeof name, "half%d.tif", ch);
        round_trip(name, 37, 21, ch, 1024, WP_TYPE_HALF, "linear", 0, 0,
                   WP_TYPE_FLOAT);
        snprintf(name, sizeof name, "float%d.tif", ch);
        round_trip(name, 37, 21, ch, 0, WP_TYPE_FLOAT, "linear", 0, 0,
                   WP_TYPE_FLOAT);
        if (ch <= 4) {
            snprintf(name, sizeof name, "u8_%d.png", ch);
            round_trip(name, 37, 21, ch, 255, WP_TYPE_UINT8, "sRGB", 1e-6, 0,
                       WP_TYPE_UINT8);
            snprintf(name, sizeof name, "u16_%d.png", ch);
            round_trip(name, 37, 21, ch, 65535, WP_TYPE_UINT16, "sRGB", 1e-7,
                       0, WP_TYPE_UINT16);
        }
    }
    /* Lossy or limited formats: JPEG (1 and 3 channels), HDR (RGB). */
    round_trip("smooth1.jpg", 64, 48, 1, -1, WP_TYPE_UNKNOWN, "sRGB", 0.02, 0,
               WP_TYPE_UINT8);
    round_trip("smooth3.jpg", 64, 48, 3, -1, WP_TYPE_UNKNOWN, "sRGB", 0.03, 0,
               WP_TYPE_UINT8);
    /* RGBE: 8 bits of mantissa below the largest channel's exponent. */
    round_trip("rgb.hdr", 37, 21, 3, 0, WP_TYPE_UNKNOWN, "linear", 0.005, 0,
               WP_TYPE_FLOAT);
    /* A half request into PNG gives 16 bits, into JPEG 8 bits. */
    round_trip("halfreq.png", 37, 21, 3, 65535, WP_TYPE_HALF, "sRGB", 1e-7, 0,
               WP_TYPE_UINT16);
    round_trip("halfreq.jpg", 64, 48, 3, -1, WP_TYPE_HALF, "sRGB", 0.03, 0,
               WP_TYPE_UINT8);
}

/* Out-of-range and NaN samples come back finite. */
static void test_clamp(void)
{
    wp_image *img = make_image(4, 2, 3, 0);
    wp_error err;
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.type = WP_TYPE_HALF;
    float *p = wp_image_pixel(img, 0, 0);
    p[0] = 1e30f;
    p[1] = -INFINITY;
    p[2] = NAN;
    const char *path = tpath("clamp.exr");
    CHECK(wp_image_write(img, path, &wo, &err) == WP_OK, "%s", err.msg);
    wp_image *back = NULL;
    if (wp_image_read(&back, path, NULL, &err) == WP_OK) {
        float *q = wp_image_pixel(back, 0, 0);
        CHECK(q[0] == 65504.0f, "1e30 as half: %g", q[0]);
        CHECK(q[1] == -65504.0f, "-inf as half: %g", q[1]);
        CHECK(q[2] == 0.0f, "NaN as half: %g", q[2]);
    } else {
        CHECK(0, "read %s", err.msg);
    }
    wp_image_destroy(back);
    wo.type = WP_TYPE_FLOAT;
    path = tpath("clamp_float.exr");
    CHECK(wp_image_write(img, path, &wo, &err) == WP_OK, "%s", err.msg);
    back = NULL;
    if (wp_image_read(&back, path, NULL, &err) == WP_OK) {
        float *q = wp_image_pixel(back, 0, 0);
        CHECK(q[0] == 1e30f, "1e30 as float: %g", q[0]);
        CHECK(isfinite(q[1]) && q[1] < -1e38f, "-inf as float: %g", q[1]);
        CHECK(q[2] == 0.0f, "NaN as float: %g", q[2]);
    } else {
        CHECK(0, "read %s", err.msg);
    }
    wp_image_destroy(back);
    wp_image_destroy(img);
}

static void test_metadata(void)
{
    wp_error err;
    static const char *const kinds[2] = {"latlong", "cube"};
    for (int k = 0; k < 2; k++) {
        wp_image *img = make_image(k ? 8 : 16, k ? 48 : 8, 3, 1024);
        img->type = WP_TYPE_HALF;
        wp_meta_set(&img->meta, "envmap", kinds[k], &err);
        wp_meta_set(&img->meta, "worldproj:projection", "fisheye", &err);
        wp_meta_set(&img->meta, "worldproj:fov", "180", &err);
        char name[32];
        snprintf(name, sizeof name, "env_%s.exr", kinds[k]);
        const char *path = tpath(name);
        CHECK(wp_image_write(img, path, NULL, &err) == WP_OK, "%s", err.msg);
        char type[32] = "";
        unsigned char v[4] = {0xff};
        int size = exr_attr(path, "envmap", type, v, 4);
        CHECK(size == 1 && strcmp(type, "envmap") == 0 && v[0] == k,
              "%s: envmap attribute size %d type '%s' value %d", name, size,
              type, v[0]);
        size = exr_attr(path, "worldproj:projection", type, v, 4);
        CHECK(size == 7 && strcmp(type, "string") == 0 &&
                  memcmp(v, "fish", 4) == 0,
              "%s: worldproj:projection size %d type %s", name, size, type);
        CHECK(exr_attr(path, "capDate", type, v, 4) <= 0,
              "%s: has a capDate (a timestamp)", name);
        unsigned char comp = 0xff;
        CHECK(exr_attr(path, "compression", type, &comp, 1) == 1 && comp == 3,
              "%s: compression %d (3 is zip, the default)", name, comp);
        wp_image *back = NULL;
        if (wp_image_read(&back, path, NULL, &err) == WP_OK) {
            const char *e = wp_meta_get(&back->meta, "envmap");
            CHECK(e && strcmp(e, kinds[k]) == 0, "%s: envmap %s", name,
                  e ? e : "(none)");
            e = wp_meta_get(&back->meta, "worldproj:projection");
            CHECK(e && strcmp(e, "fisheye") == 0, "%s: projection %s", name,
                  e ? e : "(none)");
            e = wp_meta_get(&back->meta, "worldproj:fov");
            CHECK(e && strcmp(e, "180") == 0, "%s: fov %s", name,
                  e ? e : "(none)");
            CHECK(max_diff(img, back, 0) == 0, "%s: pixels differ", name);
        } else {
            CHECK(0, "read %s: %s", name, err.msg);
        }
        wp_image_destroy(back);

        /* The same image gives the same bytes. */
        snprintf(name, sizeof name, "env_%s_again.exr", kinds[k]);
        CHECK(wp_image_write(img, tpath(name), NULL, &err) == WP_OK, "%s",
              err.msg);
        size_t n1, n2;
        unsigned char *b1 = slurp(path, &n1), *b2 = slurp(tpath(name), &n2);
        CHECK(b1 && b2 && n1 == n2 && memcmp(b1, b2, n1) == 0,
              "%s: two writes differ", name);
        free(b1);
        free(b2);
        wp_image_destroy(img);
    }

    /* Explicit compression. */
    wp_image *img = make_image(8, 8, 3, 0);
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.compression = "piz";
    const char *path = tpath("piz.exr");
    CHECK(wp_image_write(img, path, &wo, &err) == WP_OK, "%s", err.msg);
    char type[32];
    unsigned char comp = 0xff;
    CHECK(exr_attr(path, "compression", type, &comp, 1) == 1 && comp == 4,
          "piz.exr: compression %d (4 is piz)", comp);
    /* Every compression OpenEXR has, by its number in the file, read
     * back exactly (the lossy ones within half's precision). */
    static const char *const comps[] = {"none", "rle", "zips", "zip", "piz",
                                        "pxr24", "b44", "b44a", "dwaa", "dwab"};
    wp_image *smooth = make_smooth(64, 48, 3);
    for (int i = 0; i < 10; i++) {
        char name[32];
        snprintf(name, sizeof name, "comp_%s.exr", comps[i]);
        path = tpath(name);
        wo.compression = comps[i];
        wo.type = WP_TYPE_HALF;
        CHECK(wp_image_write(smooth, path, &wo, &err) == WP_OK, "%s: %s", name, err.msg);
        comp = 0xff;
        CHECK(exr_attr(path, "compression", type, &comp, 1) == 1 && comp == i,
              "%s: compression %d, expected %d", name, comp, i);
        wp_image *back = NULL;
        CHECK(wp_image_read(&back, path, NULL, &err) == WP_OK, "%s: %s", name, err.msg);
        double d = back ? max_diff(smooth, back, 1) : 1;
        CHECK(d <= (i >= 5 ? 0.05 : 1e-3), "%s: relative difference %g", name, d);
        wp_image_destroy(back);
    }
    wp_image_destroy(smooth);
    /* An unknown name is the caller's mistake, and leaves no file. */
    wo.compression = "lzw";
    path = tpath("comp_lzw.exr");
    CHECK(wp_image_write(img, path, &wo, &err) == WP_ERR_USAGE, "compression lzw accepted");
    CHECK(!exists(path) && count_prefixed(".comp_lzw") == 0, "comp_lzw.exr left behind");
    wo.type = WP_TYPE_UNKNOWN;
    /* Format from options, not the name. */
    wo.compression = NULL;
    wo.format = "png";
    path = tpath("really_png.exr");
    CHECK(wp_image_write(img, path, &wo, &err) == WP_OK, "%s", err.msg);
    size_t n;
    unsigned char *b = slurp(path, &n);
    CHECK(b && n > 8 && memcmp(b, "\x89PNG", 4) == 0, "format option ignored");
    free(b);
    wp_image_destroy(img);
}

/* ---- standard input and output ----------------------------------------- */

/* Child processes are fresh programs (this one, exec'ed with --child):
 * OpenImageIO runs threads, and a fork of a threaded process may hang on
 * a lock some other thread held. The parent sets up the child's fd 0 (from
 * `in`), fd 1 (from `out`, or the descriptor out_fd), SIGPIPE ignored and
 * an optional file size limit, then the child runs child_main. Returns the
 * child's exit status (a wp_status), or -1. */
static const char *self;

static int spawn(const char *in, const char *out, int out_fd, long fsize,
                 const char *mode, const char *a1, const char *a2,
                 const char *a3)
{
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0)
        return -1;
    if (pid == 0) {
        signal(SIGPIPE, SIG_IGN);
        if (in) {
            int fd = open(in, O_RDONLY);
            if (fd < 0 || dup2(fd, 0) < 0)
                _exit(100);
        }
        if (out) {
            int fd = open(out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd < 0 || dup2(fd, 1) < 0)
                _exit(100);
        } else if (out_fd >= 0 && dup2(out_fd, 1) < 0) {
            _exit(100);
        }
        if (fsize > 0) {
            signal(SIGXFSZ, SIG_IGN);
            struct rlimit rl = {(rlim_t)fsize, (rlim_t)fsize};
            if (setrlimit(RLIMIT_FSIZE, &rl) != 0)
                _exit(100);
        }
        execl(self, self, "--child", mode, a1 ? a1 : "", a2 ? a2 : "",
              a3 ? a3 : "", (char *)NULL);
        _exit(101);
    }
    int st;
    if (waitpid(pid, &st, 0) != pid || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st);
}

static int child_copy(const char *in, const char *out, const char *src,
                      const char *dst, const char *format)
{
    return spawn(in, out, -1, 0, "copy", src, dst, format);
}

/* The child's side: copy SRC DST FORMAT | bound SRC | write DST |
 * big DST. */
static int child_main(int argc, char **argv)
{
    if (argc < 6)
        return 100;
    const char *mode = argv[2], *a1 = argv[3], *a2 = argv[4], *a3 = argv[5];
    wp_error err;
    wp_image *img = NULL;
    wp_status s;
    wp_write_options wo;
    wp_write_options_init(&wo);
    if (strcmp(mode, "copy") == 0) {
        s = wp_image_read(&img, a1, NULL, &err);
        if (*a3)
            wo.format = a3;
        if (s == WP_OK)
            s = wp_image_write(img, a2, &wo, &err);
    } else if (strcmp(mode, "bound") == 0) {
        wp_read_options ro;
        wp_read_options_init(&ro);
        ro.max_stdin_bytes = 100;
        s = wp_image_read(&img, a1, &ro, &err);
    } else if (strcmp(mode, "write") == 0) {
        img = make_image(19, 11, 4, 0);
        s = wp_image_write(img, a1, &wo, &err);
        if (s == WP_ERR_CANTCREATE && !strstr(err.msg, "terminal"))
            s = WP_ERR_INTERNAL;
    } else if (strcmp(mode, "big") == 0) {
        img = make_image(256, 256, 3, 0);
        wo.compression = "none";
        wo.format = "openexr";
        s = wp_image_write(img, a1, &wo, &err);
    } else {
        return 100;
    }
    if (s != WP_OK)
        fprintf(stderr, "child %s: %s\n", mode, err.msg);
    wp_image_destroy(img);
    return (int)s;
}

static void test_stdio(void)
{
    wp_error err;
    wp_image *img = make_image(19, 11, 4, 255);
    premultiply(img);
    img->type = WP_TYPE_UINT8;
    snprintf(img->colorspace, sizeof img->colorspace, "sRGB");
    CHECK(wp_image_write(img, tpath("src.png"), NULL, &err) == WP_OK, "%s",
          err.msg);
    img->type = WP_TYPE_FLOAT;
    snprintf(img->colorspace, sizeof img->colorspace, "linear");
    wp_meta_set(&img->meta, "envmap", "latlong", &err);
    CHECK(wp_image_write(img, tpath("src.exr"), NULL, &err) == WP_OK, "%s",
          err.msg);

    /* stdin → file, for EXR and PNG bytes. */
    static const char *const srcs[2] = {"src.exr", "src.png"};
    for (int i = 0; i < 2; i++) {
        const char *dst = tpath(i ? "from_stdin_png.exr" : "from_stdin.exr");
        int rc = child_copy(tpath(srcs[i]), NULL, "-", dst, NULL);
        CHECK(rc == 0, "%s on stdin: status %d", srcs[i], rc);
        wp_image *back = NULL;
        if (wp_image_read(&back, dst, NULL, &err) == WP_OK) {
            CHECK(max_diff(img, back, 0) <= (i ? 1.0 / 255 : 0),
                  "%s via stdin differs", srcs[i]);
            if (i == 0) {
                const char *e = wp_meta_get(&back->meta, "envmap");
                CHECK(e && strcmp(e, "latlong") == 0, "stdin lost envmap");
            }
        } else {
            CHECK(0, "read %s: %s", dst, err.msg);
        }
        wp_image_destroy(back);
    }

    /* file → stdout: EXR by default (uncompressed), PNG on request. */
    const char *out = tpath("stdout.bin");
    int rc = child_copy(NULL, out, tpath("src.exr"), "-", NULL);
    CHECK(rc == 0, "EXR to stdout: status %d", rc);
    char type[32];
    unsigned char comp = 0xff;
    CHECK(exr_attr(out, "compression", type, &comp, 1) == 1 && comp == 0,
          "stdout EXR compression %d (0 is none)", comp);
    wp_image *back = NULL;
    if (wp_image_read(&back, out, NULL, &err) == WP_OK)
        CHECK(max_diff(img, back, 0) == 0, "EXR via stdout differs");
    else
        CHECK(0, "read stdout EXR: %s", err.msg);
    wp_image_destroy(back);

    rc = child_copy(NULL, out, tpath("src.png"), "-", "png");
    CHECK(rc == 0, "PNG to stdout: status %d", rc);
    size_t n;
    unsigned char *b = slurp(out, &n);
    CHECK(b && n > 8 && memcmp(b, "\x89PNG", 4) == 0, "stdout is not PNG");
    free(b);

    /* stdin → stdout. */
    const char *out2 = tpath("stdout2.bin");
    rc = child_copy(tpath("src.exr"), out2, "-", "-", NULL);
    CHECK(rc == 0, "stdin to stdout: status %d", rc);
    back = NULL;
    if (wp_image_read(&back, out2, NULL, &err) == WP_OK)
        CHECK(max_diff(img, back, 0) == 0, "EXR via stdin/stdout differs");
    else
        CHECK(0, "read %s: %s", out2, err.msg);
    wp_image_destroy(back);

    /* Standard output on a full disk, and on a closed pipe. */
    rc = child_copy(NULL, "/dev/full", tpath("src.exr"), "-", NULL);
    CHECK(rc == WP_ERR_IO, "stdout on /dev/full: status %d", rc);

    int fds[2];
    if (pipe(fds) == 0) {
        close(fds[0]); /* no reader, ever */
        rc = spawn(NULL, NULL, fds[1], 0, "write", "-", NULL, NULL);
        close(fds[1]);
        CHECK(rc == WP_ERR_IO, "stdout on a closed pipe: status %d", rc);
    }

    /* A terminal on standard output is refused. */
    int m = posix_openpt(O_RDWR | O_NOCTTY);
    if (m >= 0 && grantpt(m) == 0 && unlockpt(m) == 0) {
        int fd = open(ptsname(m), O_RDWR | O_NOCTTY);
        CHECK(fd >= 0, "open the pseudo-terminal");
        rc = spawn(NULL, NULL, fd, 0, "write", "-", NULL, NULL);
        CHECK(rc == WP_ERR_CANTCREATE,
              "binary output to a terminal not refused (%d)", rc);
        if (fd >= 0)
            close(fd);
    } else {
        printf("SKIP: no pseudo-terminal for the terminal check\n");
    }
    if (m >= 0)
        close(m);

    /* Garbage on standard input. */
    spit(tpath("garbage"), "hello, world\n", 13);
    rc = child_copy(tpath("garbage"), NULL, "-", tpath("x.exr"), NULL);
    CHECK(rc == WP_ERR_DATA, "garbage on stdin: status %d", rc);
    wp_image_destroy(img);
}

/* ---- failures ---------------------------------------------------------- */

static uint32_t crc32_png(const unsigned char *b, size_t n)
{
    uint32_t c = 0xffffffffu;
    for (size_t i = 0; i < n; i++) {
        c ^= b[i];
        for (int k = 0; k < 8; k++)
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

/* A PNG of only a signature, an IHDR claiming w × h RGB, an IDAT holding
 * an empty zlib stream, and IEND: enough for a reader to get its size. */
static size_t lying_png(unsigned char *b, uint32_t w, uint32_t h)
{
    memcpy(b, "\x89PNG\r\n\x1a\n", 8);
    unsigned char *c = b + 8;
    put32(c, 13);
    memcpy(c + 4, "IHDR", 4);
    put32(c + 8, w);
    put32(c + 12, h);
    c[16] = 8;  /* bit depth */
    c[17] = 2;  /* RGB */
    c[18] = 0;
    c[19] = 0;
    c[20] = 0;
    put32(c + 21, crc32_png(c + 4, 17));
    c += 25;
    put32(c, 8);
    memcpy(c + 4, "IDAT\x78\x9c\x03\x00\x00\x00\x00\x01", 12);
    put32(c + 16, crc32_png(c + 4, 12));
    c += 20;
    put32(c, 0);
    memcpy(c + 4, "IEND", 4);
    put32(c + 8, crc32_png(c + 4, 4));
    return (size_t)(c + 12 - b);
}

static void test_failures(void)
{
    wp_error err;
    wp_image *img = NULL;
    wp_status s;
    int rc;

    /* Missing input. */
    char missing[256];
    snprintf(missing, sizeof missing, "%s", tpath("no_such_file.exr"));
    s = wp_image_read(&img, missing, NULL, &err);
    CHECK(s == WP_ERR_NOINPUT, "missing file: status %d", s);
    CHECK(strncmp(err.msg, missing, strlen(missing)) == 0 &&
              strstr(err.msg, "No such file or directory"),
          "missing file message: %s", err.msg);
    CHECK(img == NULL, "missing file gave an image");

    /* A directory as input; a text file as input. */
    s = wp_image_read(&img, scratch, NULL, &err);
    CHECK(s == WP_ERR_NOINPUT, "directory input: status %d", s);
    spit(tpath("text.png"), "not really a png\n", 17);
    s = wp_image_read(&img, tpath("text.png"), NULL, &err);
    CHECK(s == WP_ERR_DATA || s == WP_ERR_NOINPUT, "text input: status %d", s);
    CHECK(strncmp(err.msg, tpath("text.png"), strlen(tpath("text.png"))) == 0,
          "text input message: %s", err.msg);

    /* A truncated JPEG. */
    wp_image *src = make_image(128, 96, 3, 0);
    snprintf(src->colorspace, sizeof src->colorspace, "sRGB");
    char jpg[256];
    snprintf(jpg, sizeof jpg, "%s", tpath("whole.jpg"));
    CHECK(wp_image_write(src, jpg, NULL, &err) == WP_OK, "%s", err.msg);
    size_t n;
    unsigned char *b = slurp(jpg, &n);
    CHECK(b && n > 1000, "JPEG of %zu bytes", n);
    if (b) {
        spit(tpath("half.jpg"), b, n / 2);
        s = wp_image_read(&img, tpath("half.jpg"), NULL, &err);
        CHECK(s == WP_ERR_DATA, "truncated JPEG: status %d (%s)", s, err.msg);
        CHECK(img == NULL, "truncated JPEG gave an image");
        wp_image_destroy(img);
        img = NULL;
        /* ... and on standard input. */
        rc = child_copy(tpath("half.jpg"), NULL, "-", tpath("y.exr"), NULL);
        CHECK(rc == WP_ERR_DATA, "truncated JPEG on stdin: status %d", rc);
    }
    free(b);

    /* A header claiming 60000 × 30000 pixels in 57 bytes. */
    unsigned char png[96];
    size_t pn = lying_png(png, 60000, 30000);
    spit(tpath("liar.png"), png, pn);
    s = wp_image_read(&img, tpath("liar.png"), NULL, &err);
    CHECK(s == WP_ERR_DATA && strstr(err.msg, "claims"),
          "lying PNG: status %d (%s)", s, err.msg);
    rc = child_copy(tpath("liar.png"), NULL, "-", tpath("z.exr"), NULL);
    CHECK(rc == WP_ERR_DATA, "lying PNG on stdin: status %d", rc);
    /* A sane header beyond max_pixels is refused before reading. */
    wp_read_options ro;
    wp_read_options_init(&ro);
    ro.max_pixels = 1000;
    s = wp_image_read(&img, jpg, &ro, &err);
    CHECK(s == WP_ERR_DATA && strstr(err.msg, "limit"),
          "max_pixels: status %d (%s)", s, err.msg);
    ro.max_pixels = 128 * 96;
    s = wp_image_read(&img, jpg, &ro, &err);
    CHECK(s == WP_OK, "max_pixels at the size: %s", err.msg);
    wp_image_destroy(img);
    img = NULL;
    /* A bound on standard input. */
    ro.max_pixels = 0;
    ro.max_stdin_bytes = 100;
    rc = spawn(jpg, NULL, -1, 0, "bound", "-", NULL, NULL);
    CHECK(rc == WP_ERR_DATA, "max_stdin_bytes: status %d", rc);
    /* A FIFO is a stream, bounded as standard input is; the same file as
     * a regular file is not (its size is known before it is read). */
    char fifo[256];
    snprintf(fifo, sizeof fifo, "%s", tpath("bound.fifo"));
    unlink(fifo);
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo: %s", strerror(errno));
    for (int bounded = 1; bounded >= 0; bounded--) {
        pid_t w = fork();
        if (w == 0) { /* the writer: the JPEG's bytes into the FIFO */
            signal(SIGPIPE, SIG_DFL);
            int in = open(jpg, O_RDONLY), out = open(fifo, O_WRONLY);
            char b[4096];
            ssize_t k;
            while (in >= 0 && out >= 0 && (k = read(in, b, sizeof b)) > 0)
                if (write(out, b, (size_t)k) != k)
                    _exit(1);
            _exit(0);
        }
        ro.max_stdin_bytes = bounded ? 100 : 0;
        s = wp_image_read(&img, fifo, &ro, &err);
        if (bounded)
            CHECK(s == WP_ERR_DATA && strstr(err.msg, fifo), "a FIFO past max_stdin_bytes: status %d (%s)",
                  s, err.msg);
        else
            CHECK(s == WP_OK, "a FIFO within the bound: %s", err.msg);
        wp_image_destroy(img);
        img = NULL;
        int ws;
        waitpid(w, &ws, 0);
    }
    unlink(fifo);
    ro.max_stdin_bytes = 100;
    s = wp_image_read(&img, jpg, &ro, &err);
    CHECK(s == WP_OK, "a regular file is not bounded as a stream: %s", err.msg);
    wp_image_destroy(img);
    img = NULL;
    ro.max_stdin_bytes = 0;

    /* Output into a directory that does not exist. */
    char nodir[256];
    snprintf(nodir, sizeof nodir, "%s", tpath("no_such_dir/out.exr"));
    s = wp_image_write(src, nodir, NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE, "no directory: status %d", s);
    CHECK(strncmp(err.msg, nodir, strlen(nodir)) == 0, "message: %s", err.msg);
    CHECK(!exists(nodir), "file written without a directory");

    /* A directory, a device, an unknown extension as the target: a
     * character device is written to as a stream (and /dev/full has no
     * room), never replaced. */
    s = wp_image_write(src, scratch, NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE, "directory target: status %d", s);
    s = wp_image_write(src, "/dev/full", NULL, &err);
    CHECK(s == WP_ERR_IO && strstr(err.msg, "No space left"), "device target: status %d (%s)",
          s, err.msg);
    struct stat dev;
    CHECK(stat("/dev/full", &dev) == 0 && S_ISCHR(dev.st_mode), "/dev/full replaced");
    s = wp_image_write(src, tpath("out.nosuchformat"), NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE, "unknown format: status %d", s);
    CHECK(!wp_io_can_write("x.nosuchformat"), "can write .nosuchformat");
    CHECK(wp_io_can_write("x.exr") && wp_io_can_write("x.png") &&
              wp_io_can_write("x.jpg") && wp_io_can_write("x.hdr") &&
              wp_io_can_write("x.tif"),
          "cannot write common formats");

    /* A write that fails (JPEG cannot hold 7 channels, HDR needs 3) leaves
     * the existing target as it was and no temporary file. */
    char target[256];
    snprintf(target, sizeof target, "%s", tpath("keep.jpg"));
    CHECK(wp_image_write(src, target, NULL, &err) == WP_OK, "%s", err.msg);
    size_t n0;
    unsigned char *before = slurp(target, &n0);
    wp_image *seven = make_image(16, 16, 7, 0);
    s = wp_image_write(seven, target, NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE, "7 channels into JPEG: status %d", s);
    wp_image *one = make_image(16, 16, 1, 0);
    s = wp_image_write(one, tpath("keep.hdr"), NULL, &err);
    CHECK(s != WP_OK && !exists(tpath("keep.hdr")),
          "1 channel into HDR: status %d", s);

    /* A write cut short by a file size limit (as by a full disk). */
    rc = spawn(NULL, NULL, -1, 4096, "big", target, NULL, NULL);
    CHECK(rc == WP_ERR_IO, "write beyond RLIMIT_FSIZE: status %d", rc);
    size_t n1;
    unsigned char *after = slurp(target, &n1);
    CHECK(before && after && n0 == n1 && memcmp(before, after, n0) == 0,
          "failed writes changed the target");
    CHECK(count_prefixed(".keep.") == 0, "temporary files left behind");
    free(before);
    free(after);

    /* A replaced file keeps its permissions. */
    chmod(target, 0640);
    CHECK(wp_image_write(src, target, NULL, &err) == WP_OK, "%s", err.msg);
    struct stat sb;
    CHECK(stat(target, &sb) == 0 && (sb.st_mode & 0777) == 0640,
          "mode %o after replacing", (unsigned)(sb.st_mode & 0777));

    wp_image_destroy(seven);
    wp_image_destroy(one);
    wp_image_destroy(src);
}

/* ---- shared data ------------------------------------------------------- */

static void test_data(void)
{
    const char *dir = check_data_dir("shared data checks");
    if (!dir)
        return;
    char path[1024];
    wp_error err;
    wp_image *img = NULL;

    snprintf(path, sizeof path, "%s/openexr/OrientationCube.exr", dir);
    if (wp_image_read(&img, path, NULL, &err) == WP_OK) {
        CHECK(img->width == 512 && img->height == 3072,
              "OrientationCube.exr: %d×%d", img->width, img->height);
        const char *e = wp_meta_get(&img->meta, "envmap");
        CHECK(e && strcmp(e, "cube") == 0, "OrientationCube.exr: envmap %s",
              e ? e : "(none)");
        CHECK(img->type == WP_TYPE_HALF && img->channels == 4 &&
                  img->alpha == 3,
              "OrientationCube.exr: type %s, %d channels, alpha %d",
              wp_pixeltype_name(img->type), img->channels, img->alpha);
        CHECK(strcmp(img->colorspace, "linear") == 0,
              "OrientationCube.exr: colour space %s", img->colorspace);
        /* Its faces are not blank: the last face differs from the first. */
        CHECK(wp_image_pixel(img, 256, 256)[0] !=
                      wp_image_pixel(img, 256, 256 + 5 * 512)[0] ||
                  wp_image_pixel(img, 256, 256)[1] !=
                      wp_image_pixel(img, 256, 256 + 5 * 512)[1] ||
                  wp_image_pixel(img, 256, 256)[2] !=
                      wp_image_pixel(img, 256, 256 + 5 * 512)[2],
              "OrientationCube.exr: faces +X and -Z look the same");
    } else {
        CHECK(0, "%s", err.msg);
    }
    wp_image_destroy(img);
    img = NULL;

    snprintf(path, sizeof path, "%s/openexr/OrientationLatLong.exr", dir);
    if (wp_image_read(&img, path, NULL, &err) == WP_OK) {
        CHECK(img->width == 1024 && img->height == 512,
              "OrientationLatLong.exr: %d×%d", img->width, img->height);
        const char *e = wp_meta_get(&img->meta, "envmap");
        CHECK(e && strcmp(e, "latlong") == 0,
              "OrientationLatLong.exr: envmap %s", e ? e : "(none)");
    } else {
        CHECK(0, "%s", err.msg);
    }
    wp_image_destroy(img);
    img = NULL;

    snprintf(path, sizeof path, "%s/ict_probulator/pisa.hdr", dir);
    if (wp_image_read(&img, path, NULL, &err) == WP_OK) {
        CHECK(img->type == WP_TYPE_FLOAT && img->channels == 3 &&
                  strcmp(img->colorspace, "linear") == 0,
              "pisa.hdr: type %s, %d channels, colour space %s",
              wp_pixeltype_name(img->type), img->channels, img->colorspace);
        CHECK(img->width == 256 && img->height == 128, "pisa.hdr: %d×%d",
              img->width, img->height);
        float mx = 0;
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < img->width; x++)
                mx = fmaxf(mx, wp_image_pixel(img, x, y)[0]);
        CHECK(mx > 1.0f, "pisa.hdr: brightest red %g is not HDR", mx);
    } else {
        CHECK(0, "%s", err.msg);
    }
    wp_image_destroy(img);
    img = NULL;

    snprintf(path, sizeof path, "%s/pannellum/examplepano.jpg", dir);
    if (wp_image_read(&img, path, NULL, &err) == WP_OK) {
        CHECK(img->type == WP_TYPE_UINT8 && img->channels == 3 &&
                  strcmp(img->colorspace, "sRGB") == 0,
              "examplepano.jpg: type %s, %d channels, colour space %s",
              wp_pixeltype_name(img->type), img->channels, img->colorspace);
    } else {
        CHECK(0, "%s", err.msg);
    }
    wp_image_destroy(img);
    img = NULL;

    /* A real JPEG through standard input. */
    int rc = child_copy(path, NULL, "-", tpath("pano.exr"), NULL);
    CHECK(rc == 0, "examplepano.jpg on stdin: status %d", rc);
}

/* The temporary file hook: called with a name that exists, then NULL. */
static int temp_calls, temp_existed;
static char temp_seen[512];

static void temp_hook(void *user, const char *name, bool exists)
{
    (void)user;
    temp_calls++;
    if (exists) {
        snprintf(temp_seen, sizeof temp_seen, "%s", name);
        temp_existed = access(name, F_OK) == 0;
    } else if (strcmp(name, temp_seen) != 0) {
        temp_existed = 0; /* the removal must name the file created */
    }
}

/* Reading from memory, the limits checked before allocation, and the
 * temporary-file hook a tool's signal handler relies on. */
static void test_limits(void)
{
    wp_error err = {0};
    wp_image *src = make_image(64, 32, 3, 0), *img = NULL;
    CHECK(wp_image_write(src, tpath("lim.exr"), NULL, &err) == WP_OK, "%s", err.msg);
    size_t n = 0;
    unsigned char *bytes = slurp(tpath("lim.exr"), &n);
    wp_status s = wp_image_read_memory(&img, bytes, n, "mem", NULL, &err);
    CHECK(s == WP_OK && img && img->width == 64 && img->height == 32,
          "read from memory: %s", err.msg);
    wp_image_destroy(img);
    s = wp_image_read_memory(&img, bytes, n / 2, "half", NULL, &err);
    CHECK(s == WP_ERR_DATA && !img && strncmp(err.msg, "half: ", 6) == 0,
          "truncated in memory: status %d (%s)", s, err.msg);
    s = wp_image_read_memory(&img, bytes, 0, NULL, NULL, &err);
    CHECK(s == WP_ERR_DATA && strncmp(err.msg, "<memory>: ", 10) == 0,
          "empty memory: status %d (%s)", s, err.msg);
    wp_read_options ro;
    wp_read_options_init(&ro);
    ro.max_side = 63;
    s = wp_image_read_memory(&img, bytes, n, "mem", &ro, &err);
    CHECK(s == WP_ERR_DATA && strstr(err.msg, "64×32") && strstr(err.msg, "63"),
          "max_side: status %d (%s)", s, err.msg);
    wp_read_options_init(&ro);
    ro.max_channels = 2;
    s = wp_image_read_memory(&img, bytes, n, "mem", &ro, &err);
    CHECK(s == WP_ERR_DATA && strstr(err.msg, "3 channels"),
          "max_channels: status %d (%s)", s, err.msg);
    free(bytes);

    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.temp_file = temp_hook;
    s = wp_image_write(src, tpath("hooked.exr"), &wo, &err);
    CHECK(s == WP_OK, "%s", err.msg);
    CHECK(temp_calls == 2 && temp_existed, "hook: %d calls, existed %d", temp_calls,
          temp_existed);
    CHECK(access(temp_seen, F_OK) != 0, "temporary %s still there", temp_seen);
    temp_calls = 0;
    s = wp_image_write(src, tpath("no_such_dir/x.exr"), &wo, &err);
    CHECK(s == WP_ERR_CANTCREATE && temp_calls == 0, "hook on failure: %d calls", temp_calls);
    wp_image_destroy(src);
}

/* Untrusted input (DESIGN.md): formats by their bytes from an allow-list,
 * never by a name; the module's decoders in a child process, whose crash,
 * hang or exhaustion ($WORLDPROJ_TEST_DECODER makes them happen) is bad
 * data and never this process's death; a FIFO read once as a stream; a
 * device refused after its first bytes. */
static void test_untrusted(void)
{
    wp_error err = {0};
    wp_image *src = make_image(16, 8, 3, 0), *img = NULL;
    unsigned char zeros[256] = {0};
    wp_status s = wp_image_read_memory(&img, zeros, sizeof zeros, "zeros", NULL, &err);
    CHECK(s == WP_ERR_DATA && !img && strncmp(err.msg, "zeros: ", 7) == 0 &&
              strstr(err.msg, "TIFF"),
          "zeros: status %d (%s)", s, err.msg);
    const char *pseudo = tpath("x.null?RES=40000x20000&CHANNELS=1");
    FILE *f = fopen(pseudo, "w");
    if (f)
        fclose(f);
    s = wp_image_read(&img, pseudo, NULL, &err);
    CHECK(s == WP_ERR_DATA && !img, "empty file named as OIIO's null format: status %d (%s)",
          s, err.msg);
    s = wp_image_read(&img, "/dev/zero", NULL, &err);
    CHECK(s == WP_ERR_DATA && !img && strstr(err.msg, "/dev/zero"),
          "/dev/zero: status %d (%s)", s, err.msg);

    /* Radiance HDR: read by the module alone (TIFF is read directly now). */
    const char *tif = tpath("child.hdr");
    CHECK(wp_image_write(src, tif, NULL, &err) == WP_OK, "%s", err.msg);
    static const char *const hows[] = {"fpe", "abort", "bus", "hang", "alloc"};
    for (size_t i = 0; i < sizeof hows / sizeof *hows; i++) {
        setenv("WORLDPROJ_TEST_DECODER", hows[i], 1);
        s = wp_image_read(&img, tif, NULL, &err);
        unsetenv("WORLDPROJ_TEST_DECODER");
        CHECK(s == WP_ERR_DATA && !img && strstr(err.msg, tif),
              "decoder child made to %s: status %d (%s)", hows[i], s, err.msg);
        wp_image_destroy(img);
        img = NULL;
    }
    s = wp_image_read(&img, tif, NULL, &err);
    CHECK(s == WP_OK && img && img->width == 16 && img->height == 8 && img->channels == 3,
          "HDR through the child: status %d (%s)", s, err.msg);
    long differ = 0;
    for (int y = 0; img && y < 8; y++)
        for (int x = 0; x < 16 * 3; x++) { /* RGBE: 8 bits of mantissa, shared */
            float a = wp_image_pixel(img, 0, y)[x], b = wp_image_pixel(src, 0, y)[x];
            const float *p = wp_image_pixel(src, x / 3, y);
            float big = fmaxf(fmaxf(fabsf(p[0]), fabsf(p[1])), fabsf(p[2]));
            differ += !(fabsf(a - b) <= big / 128.0f);
        }
    CHECK(differ == 0, "HDR through the child: %ld samples differ", differ);
    wp_image_destroy(img);
    img = NULL;

    /* A FIFO: opened once, read to its end (a second open would wait for
     * a writer that is gone). */
    const char *exr = tpath("fifo_src.exr"), *fifo = tpath("fifo");
    CHECK(wp_image_write(src, exr, NULL, &err) == WP_OK, "%s", err.msg);
    size_t n = 0;
    unsigned char *bytes = slurp(exr, &n);
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo: %s", strerror(errno));
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(fifo, O_WRONLY);
        _exit(fd >= 0 && bytes && write(fd, bytes, n) == (ssize_t)n ? 0 : 1);
    }
    s = wp_image_read(&img, fifo, NULL, &err);
    CHECK(s == WP_OK && img && img->width == 16, "FIFO: status %d (%s)", s, err.msg);
    int status = 0;
    waitpid(pid, &status, 0);
    wp_image_destroy(img);
    free(bytes);
    wp_image_destroy(src);
}

/* A set of outputs: nothing replaced until the commit, then all; a set
 * destroyed uncommitted leaves the old files and no temporary one. What
 * output names may be: long names, symlinks, files of other modes, files
 * that may not be written; the checks made before any work. */
static void test_outputs(void)
{
    wp_error err = {0};
    wp_image *img = NULL;
    CHECK(wp_image_create(&img, 8, 4, 3, &err) == WP_OK, "%s", err.msg);
    if (!img)
        return;
    char a[512], b[512], old_a[64] = "old a\n", old_b[64] = "old b\n";
    snprintf(a, sizeof a, "%s", tpath("set_a.exr"));
    snprintf(b, sizeof b, "%s", tpath("set_b.json"));
    for (int commit = 0; commit < 2; commit++) {
        FILE *f = fopen(a, "w");
        fputs(old_a, f);
        fclose(f);
        f = fopen(b, "w");
        fputs(old_b, f);
        fclose(f);
        wp_output_set *set = NULL;
        CHECK(wp_output_set_create(&set, &err) == WP_OK, "%s", err.msg);
        wp_write_options wo;
        wp_write_options_init(&wo);
        wo.set = set;
        CHECK(wp_image_write(img, a, &wo, &err) == WP_OK, "set: %s", err.msg);
        CHECK(wp_output_write_bytes("{}\n", 3, b, &wo, &err) == WP_OK, "set: %s", err.msg);
        char got[64] = "";
        f = fopen(a, "r");
        CHECK(f && fgets(got, sizeof got, f) && strcmp(got, old_a) == 0,
              "set: %s replaced before the commit", a);
        if (f)
            fclose(f);
        if (commit)
            CHECK(wp_output_set_commit(set, &err) == WP_OK, "commit: %s", err.msg);
        wp_output_set_destroy(set);
        wp_image *back = NULL;
        bool read = wp_image_read(&back, a, NULL, &err) == WP_OK;
        CHECK(read == (commit == 1), "%s: image %s after %s", a, read ? "there" : "not there",
              commit ? "the commit" : "destroy");
        wp_image_destroy(back);
        f = fopen(b, "r");
        got[0] = 0;
        CHECK(f && fgets(got, sizeof got, f) && strcmp(got, commit ? "{}\n" : old_b) == 0,
              "%s after %s: '%s'", b, commit ? "the commit" : "destroy", got);
        if (f)
            fclose(f);
    }
    /* No temporary file stays in the scratch directory. */
    DIR *d = opendir(scratch);
    struct dirent *e;
    while (d && (e = readdir(d)))
        CHECK(e->d_name[0] != '.' || !strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."),
              "temporary file %s left", e->d_name);
    if (d)
        closedir(d);

    /* A 255-byte name: the temporary name must fit too. */
    char longname[600];
    int k = snprintf(longname, sizeof longname, "%s/", scratch);
    for (int i = 0; i < 251; i++)
        longname[k++] = 'n';
    snprintf(longname + k, sizeof longname - (size_t)k, ".exr");
    CHECK(wp_image_write(img, longname, NULL, &err) == WP_OK, "255-byte name: %s", err.msg);

    /* A symlink is followed; the mode of a replaced file kept. */
    char link[512], real[512];
    snprintf(real, sizeof real, "%s", tpath("real.exr"));
    snprintf(link, sizeof link, "%s", tpath("link.exr"));
    CHECK(symlink("real.exr", link) == 0, "symlink: %s", strerror(errno));
    CHECK(wp_image_write(img, link, NULL, &err) == WP_OK, "through a symlink: %s", err.msg);
    struct stat st;
    CHECK(lstat(link, &st) == 0 && S_ISLNK(st.st_mode), "the symlink was replaced");
    CHECK(stat(real, &st) == 0 && S_ISREG(st.st_mode), "its target was not written");
    chmod(real, 0604);
    CHECK(wp_image_write(img, link, NULL, &err) == WP_OK, "over mode 604: %s", err.msg);
    CHECK(stat(real, &st) == 0 && (st.st_mode & 0777) == 0604, "mode %o, not 604",
          (unsigned)(st.st_mode & 0777));

    /* Checks before the work: nothing created. */
    wp_status s = wp_output_check(tpath("no_dir/x.exr"), true, NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE && strstr(err.msg, "No such file"), "missing dir: %d %s", s,
          err.msg);
    s = wp_output_check(scratch, true, NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE, "a directory: %d %s", s, err.msg);
    s = wp_output_check(tpath("x.nosuchformat"), true, NULL, &err);
    CHECK(s == WP_ERR_CANTCREATE, "unknown format: %d %s", s, err.msg);
    s = wp_output_check(tpath("x.nosuchformat"), false, NULL, &err);
    CHECK(s == WP_OK, "a text file: %d %s", s, err.msg);
    CHECK(wp_output_check(tpath("fine.exr"), true, NULL, &err) == WP_OK, "%s", err.msg);
    CHECK(access(tpath("fine.exr"), F_OK) != 0, "the check created the file");
    CHECK(!wp_io_holds_alpha("x.hdr", NULL) && !wp_io_holds_alpha("x.jpg", NULL) &&
              wp_io_holds_alpha("x.exr", NULL) && wp_io_holds_alpha("x.png", NULL),
          "alpha: which formats hold it");
    wp_image_destroy(img);
}

/* A set whose third rename fails (its target became a directory after
 * the files were written): the commit replaces nothing. The first target
 * is new (it must not appear), the second existed (it must keep its old
 * bytes and mode); no temporary or backup file is left. */
static void test_set_atomic(void)
{
    wp_error err = {0};
    wp_image *img = NULL;
    CHECK(wp_image_create(&img, 8, 4, 3, &err) == WP_OK, "%s", err.msg);
    if (!img)
        return;
    char one[512], two[512], three[512];
    snprintf(one, sizeof one, "%s", tpath("atomic_1.exr"));
    snprintf(two, sizeof two, "%s", tpath("atomic_2.exr"));
    snprintf(three, sizeof three, "%s", tpath("atomic_3.exr"));
    FILE *f = fopen(two, "w");
    fputs("old two\n", f);
    fclose(f);
    chmod(two, 0640);
    wp_output_set *set = NULL;
    CHECK(wp_output_set_create(&set, &err) == WP_OK, "%s", err.msg);
    wp_write_options wo;
    wp_write_options_init(&wo);
    wo.set = set;
    CHECK(wp_image_write(img, one, &wo, &err) == WP_OK, "set: %s", err.msg);
    CHECK(wp_image_write(img, two, &wo, &err) == WP_OK, "set: %s", err.msg);
    CHECK(wp_image_write(img, three, &wo, &err) == WP_OK, "set: %s", err.msg);
    CHECK(mkdir(three, 0755) == 0, "mkdir %s: %s", three, strerror(errno));
    wp_status s = wp_output_set_commit(set, &err);
    CHECK(s == WP_ERR_IO && strstr(err.msg, "atomic_3.exr"),
          "commit over a directory: status %d (%s)", s, err.msg);
    wp_output_set_destroy(set);
    CHECK(!exists(one), "%s: written by a failed commit", one);
    char got[64] = "";
    struct stat st;
    f = fopen(two, "r");
    CHECK(f && fgets(got, sizeof got, f) && strcmp(got, "old two\n") == 0,
          "%s replaced by a failed commit: '%s'", two, got);
    if (f)
        fclose(f);
    CHECK(stat(two, &st) == 0 && (st.st_mode & 0777) == 0640, "%s: mode %o after the failure",
          two, (unsigned)(st.st_mode & 0777));
    CHECK(count_prefixed(".atomic") == 0, "%d temporary or backup files left",
          count_prefixed(".atomic"));
    rmdir(three);
    unlink(two);
    wp_image_destroy(img);
}

/* Large images have their pages populated by a thread of image.c's while
 * they are filled: the filler's values must all survive it, written
 * from the first row (the thread starts at the last), from the last
 * (where it starts), plain and padded. */
static void test_populate(void)
{
    for (int order = 0; order < 2; order++) {
        wp_image *img = NULL;
        wp_error err;
        int w = 1500, h = 1000, border = order ? 4 : 0;
        CHECK(wp_image_create_padded(&img, w, h, 3, border, &err) == WP_OK, "%s", err.msg);
        if (!img)
            continue;
        for (int k = 0; k < h; k++) {
            int y = order ? h - 1 - k : k;
            float *p = wp_image_pixel(img, 0, y);
            for (int i = 0; i < w * 3; i++)
                p[i] = (float)(y * 7 + i) + 0.5f;
        }
        long bad = 0;
        for (int y = 0; y < h; y++) {
            const float *p = wp_image_pixel(img, 0, y);
            for (int i = 0; i < w * 3; i++)
                bad += p[i] != (float)(y * 7 + i) + 0.5f;
        }
        CHECK(bad == 0, "order %d: %ld samples changed while populated", order, bad);
        wp_image_destroy(img);
    }
}

int main(int argc, char **argv)
{
    self = argv[0];
    if (argc > 1 && strcmp(argv[1], "--child") == 0)
        return child_main(argc, argv);
    snprintf(scratch, sizeof scratch, "test_io.XXXXXX");
    if (!mkdtemp(scratch)) {
        perror("mkdtemp");
        return 1;
    }
    test_round_trips();
    test_clamp();
    test_metadata();
    test_stdio();
    test_failures();
    test_data();
    test_limits();
    test_untrusted();
    test_outputs();
    test_set_atomic();
    test_populate();
    if (!check_failures)
        remove_scratch();
    else
        fprintf(stderr, "files kept in %s\n", scratch);
    return check_finish("test_io");
}
