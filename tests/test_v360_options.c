/* test_v360_options.c — cube padding, flips and transposes against ffmpeg.
 *
 * FFmpeg's v360 defines in_pad / out_pad (a padded cube's cells), h_flip /
 * v_flip / d_flip (the output's world mirrored) and ih_flip / iv_flip (the
 * input's picture mirrored), so it is the oracle, on
 * images whose pixels hold their own direction (raw rgb48le, raw48.h):
 *
 *   - writing: ffmpeg converts a direction-encoded panorama (4× finer than
 *     the result, nearest) with the option; the library renders the same
 *     output (wp_envmap_render, with the padded layout or the mirror in
 *     the rotation) from a function of direction; every pixel of the two
 *     must hold the same direction, to half a pixel of the result;
 *   - reading: a direction-encoded image goes through ffmpeg with the
 *     option, and through the library (wp_envmap_source with the padded
 *     layout, from the mirrored picture) into a panorama, both nearest;
 *     the two panoramas must agree to a texel of the input. (FFmpeg 5.1
 *     mirrors the whole input picture, a cube's too, not each face.)
 *
 * Errors are in pixels (of the result when writing, of the input when
 * reading), measured against each pixel's own neighbours, so a rim of the
 * wrong width, a flip on the wrong axis or a mirror before the rotation
 * fails. Each case is also run without the option, and must then
 * disagree, so that none can pass by doing nothing. Prints SKIP and
 * exits 77 without ffmpeg.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "raw48.h"
#include "wp_envmap.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static char dir[512];

static void own_direction(const void *user, const double d[3], float *out)
{
    (void)user;
    double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int c = 0; c < 3; c++)
        out[c] = (float)(d[c] / n);
}

static double angle(const float *a, const float *b)
{
    double dot = 0, na = 0, nb = 0;
    for (int c = 0; c < 3; c++) {
        dot += (double)a[c] * b[c];
        na += (double)a[c] * a[c];
        nb += (double)b[c] * b[c];
    }
    double c = dot / sqrt(na * nb);
    return acos(fmax(-1, fmin(1, c)));
}

/* The angle one pixel of img spans at (x, y): to its right or left
 * neighbour and to the one below or above, whichever is smaller (the
 * larger of the two crosses a seam or a cell's edge). */
static double pixel_angle(const wp_image *img, int x, int y)
{
    int xn = x + 1 < img->width ? x + 1 : x - 1, yn = y + 1 < img->height ? y + 1 : y - 1;
    const float *p = wp_image_pixel(img, x, y);
    double a = angle(p, wp_image_pixel(img, xn, y)), b = angle(p, wp_image_pixel(img, x, yn));
    return fmin(a, b);
}

/* The worst disagreement of a and b (same size) in pixels of `scale`
 * (a's own pixels when NULL), skipping pixels where scale's pixel is
 * degenerate (a latlong's poles). */
static double worst(const wp_image *a, const wp_image *b, const wp_image *scale,
                    double fixed)
{
    double w = 0;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++) {
            double px = fixed > 0 ? fixed : pixel_angle(scale ? scale : a, x, y);
            if (!(px > 1e-6))
                continue;
            double e = angle(wp_image_pixel(a, x, y), wp_image_pixel(b, x, y)) / px;
            if (!(e == e))
                e = INFINITY;
            w = fmax(w, e);
        }
    return w;
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    CHECK(rc == 0, "command failed (%d): %s", rc, cmd);
    return rc;
}

/* img through `ffmpeg -vf v360=FILTER` at w × h. */
static wp_image *ffmpeg(const wp_image *img, const char *filter, int w, int h)
{
    char in[600], out[600], cmd[2048];
    snprintf(in, sizeof in, "%s/in.raw", dir);
    snprintf(out, sizeof out, "%s/out.raw", dir);
    CHECK(write_raw(in, img) == 0, "writing %s", in);
    snprintf(cmd, sizeof cmd,
             "ffmpeg -v error -y -f rawvideo -pix_fmt rgb48le -s %dx%d -i '%s' "
             "-vf v360=%s:interp=near:w=%d:h=%d -frames:v 1 -f rawvideo "
             "-pix_fmt rgb48le '%s'",
             img->width, img->height, in, filter, w, h, out);
    if (run(cmd))
        return NULL;
    wp_image *r = read_raw(out, w, h);
    CHECK(r != NULL, "reading %s", out);
    remove(in);
    remove(out);
    return r;
}

/* The library's rendering of directions into cls (a cube in layout L, or
 * a latlong) of plane size w × h, the input sampled at R·d. */
static wp_image *render(const wp_proj_class *cls, const wp_layout *L, int w, int h,
                        double (*R)[3])
{
    wp_error err;
    wp_source *src;
    wp_proj dst;
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_NEAREST;
    o.threads = 1;
    if (R)
        memcpy(o.rotation, R, sizeof o.rotation);
    wp_image *out[6] = {NULL};
    int count = 0;
    if (wp_source_create_fn(&src, 3, own_direction, NULL, &err) != WP_OK ||
        wp_proj_init(&dst, cls, w, h, &err) != WP_OK ||
        wp_envmap_render(src, &dst, L, NULL, &o, out, &count, &err) != WP_OK) {
        CHECK(0, "rendering %s: %s", cls->name, err.msg);
        return NULL;
    }
    wp_source_destroy(src);
    return out[0];
}

/* img read as kind and rendered into a latlong of w × h (nearest). */
static wp_image *read_back(const wp_image *img, const wp_envmap_kind *kind, int w, int h)
{
    wp_error err;
    wp_image *copy;
    wp_source *src = NULL;
    wp_proj dst;
    wp_resample_options o;
    wp_resample_options_init(&o);
    o.filter = WP_FILTER_NEAREST;
    o.threads = 1;
    wp_image *out[6] = {NULL};
    int count = 0;
    if (wp_image_clone(&copy, img, &err) != WP_OK ||
        wp_envmap_source(&src, &copy, 1, kind, &err) != WP_OK ||
        wp_proj_init(&dst, &wp_proj_latlong, w, h, &err) != WP_OK ||
        wp_envmap_render(src, &dst, NULL, NULL, &o, out, &count, &err) != WP_OK) {
        CHECK(0, "reading back: %s", err.msg);
        wp_source_destroy(src);
        return NULL;
    }
    wp_source_destroy(src);
    wp_image_destroy(copy);
    return out[0];
}

static void mirror(double R[3][3], const char *flips)
{
    wp_rotation_identity(R);
    for (int k = 0; k < 3; k++)
        if (strchr(flips, "hvd"[k]))
            R[k][k] = -1;
}

/* Writing: ffmpeg's e → FMT with OPTS against the library's render of the
 * same (a cube in `layout` padded by pad, or a latlong), with the world
 * mirrored as `flips` says. */
static void check_write(const char *fmt, const char *layout, double pad, const char *flips,
                        int n)
{
    const wp_layout *base = layout ? wp_layout_find(layout) : NULL;
    wp_layout L = base ? *base : (wp_layout){0};
    int w = layout ? L.cols * n : 4 * n, h = layout ? L.rows * n : 2 * n;
    double R[3][3];
    mirror(R, flips);
    char filter[256];
    snprintf(filter, sizeof filter, "e:%s:out_pad=%g:h_flip=%d:v_flip=%d:d_flip=%d", fmt, pad,
             strchr(flips, 'h') != NULL, strchr(flips, 'v') != NULL, strchr(flips, 'd') != NULL);
    wp_image *pano = render(&wp_proj_latlong, NULL, 16 * n, 8 * n, NULL);
    wp_image *theirs = pano ? ffmpeg(pano, filter, w, h) : NULL;
    wp_image_destroy(pano);
    if (!theirs)
        return;
    for (int with = 1; with >= 0; with--) {
        L.pad = with ? pad : 0;
        wp_image *ours = layout ? render(&wp_proj_cube, &L, n, n, with ? R : NULL)
                                : render(&wp_proj_latlong, NULL, w, h, with ? R : NULL);
        if (!ours)
            break;
        /* A latlong's rows shrink toward its poles: its pixels are
         * judged by their height. */
        double e = worst(theirs, ours, ours, layout ? 0 : M_PI / h);
        if (with) {
            printf("v360=%s: worst %.3f pixels\n", filter, e);
            CHECK(e <= 0.5, "v360=%s against ours: worst %.3f pixels (tolerance 0.5)",
                  filter, e);
        } else {
            CHECK(e > 1, "v360=%s differs from the plain %s: worst %.3f pixels", filter,
                  layout ? layout : "latlong", e);
        }
        wp_image_destroy(ours);
    }
    wp_image_destroy(theirs);
}

/* Reading: a direction-encoded input (a cube in `layout`, padded by pad,
 * or a latlong) read by ffmpeg as FMT with in_pad and ih_flip / iv_flip,
 * and by the library from the mirrored picture with the padded layout,
 * into panoramas that must agree to a texel. */
static void check_read(const char *fmt, const char *layout, double pad, const char *flips,
                       int n)
{
    const wp_layout *base = layout ? wp_layout_find(layout) : NULL;
    wp_layout L = base ? *base : (wp_layout){0};
    L.pad = pad;
    wp_image *in = layout ? render(&wp_proj_cube, &L, n, n, NULL)
                          : render(&wp_proj_latlong, NULL, 4 * n, 2 * n, NULL);
    if (!in)
        return;
    bool hf = strchr(flips, 'h') != NULL, vf = strchr(flips, 'v') != NULL;
    char filter[256];
    snprintf(filter, sizeof filter, "%s:e:in_pad=%g:ih_flip=%d:iv_flip=%d", fmt, pad, hf, vf);
    int pw = 4 * n, ph = 2 * n;
    wp_image *theirs = ffmpeg(in, filter, pw, ph);
    /* An input texel at the centre of a face (or a latlong's equator). */
    double texel = layout ? 2.0 / (n * (1 - pad)) : M_PI / (2 * n);
    for (int with = 1; theirs && with >= 0; with--) {
        wp_envmap_kind kind = {0};
        wp_image *pic = NULL;
        wp_error err;
        CHECK(wp_image_clone(&pic, in, &err) == WP_OK, "%s", err.msg);
        kind.cls = layout ? &wp_proj_cube : &wp_proj_latlong;
        kind.layout = L;
        kind.layout.pad = with ? pad : 0;
        if (with)
            wp_image_flip(pic, hf, vf);
        wp_image *ours = read_back(pic, &kind, pw, ph);
        wp_image_destroy(pic);
        if (!ours)
            break;
        double e = worst(theirs, ours, NULL, texel);
        if (with) {
            printf("v360=%s: worst %.3f input texels\n", filter, e);
            CHECK(e <= 1.0, "v360=%s against ours: worst %.3f input texels (tolerance 1)",
                  filter, e);
        } else {
            CHECK(e > 1, "v360=%s differs from reading it plainly: worst %.3f texels",
                  filter, e);
        }
        wp_image_destroy(ours);
    }
    wp_image_destroy(theirs);
    wp_image_destroy(in);
}

int main(void)
{
    if (system("ffmpeg -hide_banner -filters 2>/dev/null | grep -q v360") != 0) {
        printf("SKIP: ffmpeg with the v360 filter is not installed\n");
        return 77;
    }
    const char *tmp = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/wp-v360-options-XXXXXX", tmp && *tmp ? tmp : ".");
    if (!mkdtemp(dir)) {
        printf("cannot create a temporary directory %s\n", dir);
        return 1;
    }
    static const struct {
        const char *ff, *layout;
    } cubes[] = {{"c3x2", "3x2"}, {"c6x1", "6x1"}, {"c1x6", "1x6"}};
    for (int k = 0; k < 3; k++) {
        check_write(cubes[k].ff, cubes[k].layout, 0.1, "", 32);
        check_read(cubes[k].ff, cubes[k].layout, 0.1, "", 32);
    }
    check_write("c3x2", "3x2", 0.05, "h", 32);
    check_write("c3x2", "3x2", 0, "vd", 32);
    check_write("e", NULL, 0, "h", 32);
    check_write("e", NULL, 0, "v", 32);
    check_write("e", NULL, 0, "hd", 32);
    check_read("c3x2", "3x2", 0, "h", 32);
    check_read("c6x1", "6x1", 0.05, "v", 32);
    check_read("c1x6", "1x6", 0, "hv", 32);
    check_read("e", NULL, 0, "h", 32);
    check_read("e", NULL, 0, "v", 32);
    rmdir(dir);
    return check_finish("test_v360_options");
}
