/* test_layout_ffmpeg.c — the v360 rows of the layout table against ffmpeg.
 *
 * FFmpeg's v360 filter defines the 6x1, 1x6 and 3x2 layouts, so it is the
 * oracle. Images whose pixels hold their own direction, encoded as
 * (d + 1)/2 in 16-bit RGB, go through ffmpeg as raw rgb48le (nothing else
 * is needed to read them back) with nearest-neighbour interpolation:
 *
 *   - panorama → cube: ffmpeg makes the cube from a panorama in our latlong
 *     convention; wp_layout_split must give faces whose every pixel holds
 *     the direction the in-memory orientation (wp_proj.h) gives it;
 *   - cube → panorama: a cube joined by wp_layout_join must give ffmpeg a
 *     panorama whose every pixel holds its own direction;
 *   - both again for custom layouts against out_forder/out_frot and
 *     in_forder/in_frot.
 *
 * Errors are measured in pixels of the image being checked (a direction
 * projected onto the face, or converted to latitude-longitude), so that a
 * half-pixel shift or a flip cannot hide inside an angular tolerance.
 * Prints SKIP and exits 77 when ffmpeg (or its v360 filter) is missing.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "raw48.h"
#include "wp_layout.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* wp_proj.h's in-memory orientation: face F, U (right), V (down). */
static const double memF[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                  {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
static const double memU[6][3] = {{0, 0, 1}, {0, 0, -1}, {1, 0, 0},
                                  {1, 0, 0}, {-1, 0, 0}, {1, 0, 0}};
static const double memV[6][3] = {{0, -1, 0}, {0, -1, 0}, {0, 0, -1},
                                  {0, 0, 1},  {0, -1, 0}, {0, -1, 0}};

/* Tolerances, in face pixels. Reading a cube, v360 picks exactly the
 * nearest face pixel (measured: at most 0.500). Reading a panorama, FFmpeg
 * 5.1 scales directions to pixel positions by width − 1 and height − 1
 * (first and last pixel centres on the extremes) while it writes panoramas
 * with the area convention, as we do: the pixel it picks drifts linearly
 * from the centre to half a panorama pixel at the edges (measured: up to
 * 0.74 panorama pixels with rounding, symmetric, no shift at the centre),
 * which a 4× finer panorama keeps to 0.35 face pixels. A face shifted by
 * half a pixel, flipped or turned fails either check. */
#define TOL_FACE_PX 0.5 /* faces made from a 4× finer panorama */
#define TOL_CUBE_PX 0.6 /* the face pixel ffmpeg picked for a panorama pixel */

static char dir[512];

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void latlong_dir(int x, int y, int w, int h, double d[3])
{
    double lon = M_PI * (1 - 2 * (x + 0.5) / w);
    double lat = M_PI * (0.5 - (y + 0.5) / h);
    d[0] = sin(lon) * cos(lat);
    d[1] = sin(lat);
    d[2] = cos(lon) * cos(lat);
}

static int run(const char *cmd)
{
    int rc = system(cmd);
    CHECK(rc == 0, "command failed (%d): %s", rc, cmd);
    return rc;
}

static wp_image *panorama(int w, int h)
{
    wp_image *img;
    wp_error err;
    if (wp_image_create(&img, w, h, 3, &err) != WP_OK)
        return NULL;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            double d[3];
            latlong_dir(x, y, w, h, d);
            for (int c = 0; c < 3; c++)
                wp_image_pixel(img, x, y)[c] = (float)d[c];
        }
    return img;
}

/* Panorama → ffmpeg cube (format ff, extra output options) → split with L:
 * every face pixel must hold its own direction. */
static void check_to_cube(const char *ff, const char *opts, const wp_layout *L,
                          int n)
{
    char in[600], out[600], cmd[2048];
    int pw = 16 * n, ph = 8 * n; /* panorama pixels 4× finer than faces */
    snprintf(in, sizeof in, "%s/pano.raw", dir);
    snprintf(out, sizeof out, "%s/cube.raw", dir);
    wp_image *p = panorama(pw, ph);
    CHECK(p && write_raw(in, p) == 0, "writing %s", in);
    wp_image_destroy(p);
    int W = L->cols * n, H = L->rows * n;
    snprintf(cmd, sizeof cmd,
             "ffmpeg -v error -y -f rawvideo -pix_fmt rgb48le -s %dx%d -i '%s' "
             "-vf v360=e:%s:interp=near:w=%d:h=%d%s -frames:v 1 "
             "-f rawvideo -pix_fmt rgb48le '%s'",
             pw, ph, in, ff, W, H, opts, out);
    if (run(cmd))
        return;
    wp_image *cube = read_raw(out, W, H), *faces[6];
    wp_error err;
    CHECK(cube != NULL, "reading %s", out);
    if (!cube)
        return;
    CHECK(wp_layout_split(cube, L, faces, &err) == WP_OK, "%s", err.msg);
    wp_image_destroy(cube);
    if (!faces[0])
        return;
    double worst_px = 0, worst_deg = 0;
    int wrong_face = 0;
    for (int f = 0; f < 6; f++) {
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                const float *q = wp_image_pixel(faces[f], x, y);
                double d[3] = {q[0], q[1], q[2]}, e[3];
                double u = (2 * x + 1.0) / n - 1, v = (2 * y + 1.0) / n - 1;
                for (int i = 0; i < 3; i++)
                    e[i] = memF[f][i] + u * memU[f][i] + v * memV[f][i];
                double df = dot3(d, memF[f]);
                if (df <= 0) {
                    wrong_face++;
                    continue;
                }
                double px = (dot3(d, memU[f]) / df + 1) * n / 2 - 0.5;
                double py = (dot3(d, memV[f]) / df + 1) * n / 2 - 0.5;
                worst_px = fmax(worst_px, fmax(fabs(px - x), fabs(py - y)));
                double c = dot3(d, e) / sqrt(dot3(d, d) * dot3(e, e));
                worst_deg = fmax(worst_deg, acos(fmin(1, c)) * 180 / M_PI);
            }
        wp_image_destroy(faces[f]);
    }
    printf("%s%s -> %s (N = %d): max error %.3f face pixels, %.3f° "
           "(a face pixel is %.3f° at the centre)\n",
           ff, opts, L->name, n, worst_px, worst_deg, 2.0 / n * 180 / M_PI);
    CHECK(wrong_face == 0 && worst_px <= TOL_FACE_PX,
          "%s%s as %s: %d pixels on another face, max error %.3f pixels "
          "(tolerance %.2f)",
          ff, opts, L->name, wrong_face, worst_px, TOL_FACE_PX);
}

/* Direction-encoded cube joined with L → ffmpeg panorama: every panorama
 * pixel must hold its own direction. */
static void check_from_cube(const char *ff, const char *opts,
                            const wp_layout *L, int n)
{
    char in[600], out[600], cmd[2048];
    snprintf(in, sizeof in, "%s/cube.raw", dir);
    snprintf(out, sizeof out, "%s/pano.raw", dir);
    wp_image *faces[6] = {NULL}, *cube = NULL;
    wp_error err;
    for (int f = 0; f < 6; f++) {
        wp_image_create(&faces[f], n, n, 3, &err);
        for (int y = 0; y < n; y++)
            for (int x = 0; x < n; x++) {
                double u = (2 * x + 1.0) / n - 1, v = (2 * y + 1.0) / n - 1;
                double e[3];
                for (int i = 0; i < 3; i++)
                    e[i] = memF[f][i] + u * memU[f][i] + v * memV[f][i];
                double len = sqrt(dot3(e, e));
                for (int i = 0; i < 3; i++)
                    wp_image_pixel(faces[f], x, y)[i] = (float)(e[i] / len);
            }
    }
    CHECK(wp_layout_join(faces, L, &cube, &err) == WP_OK, "%s", err.msg);
    for (int f = 0; f < 6; f++)
        wp_image_destroy(faces[f]);
    if (!cube)
        return;
    CHECK(write_raw(in, cube) == 0, "writing %s", in);
    int W = cube->width, H = cube->height, pw = 4 * n, ph = 2 * n;
    wp_image_destroy(cube);
    snprintf(cmd, sizeof cmd,
             "ffmpeg -v error -y -f rawvideo -pix_fmt rgb48le -s %dx%d -i '%s' "
             "-vf v360=%s:e:interp=near:w=%d:h=%d%s -frames:v 1 "
             "-f rawvideo -pix_fmt rgb48le '%s'",
             W, H, in, ff, pw, ph, opts, out);
    if (run(cmd))
        return;
    wp_image *p = read_raw(out, pw, ph);
    CHECK(p != NULL, "reading %s", out);
    if (!p)
        return;
    double worst_px = 0, worst_deg = 0;
    for (int y = 0; y < ph; y++)
        for (int x = 0; x < pw; x++) {
            const float *q = wp_image_pixel(p, x, y);
            double d[3] = {q[0], q[1], q[2]}, e[3];
            latlong_dir(x, y, pw, ph, e);
            double c = dot3(d, e) / sqrt(dot3(d, d));
            worst_deg = fmax(worst_deg, acos(fmin(1, c)) * 180 / M_PI);
            /* ffmpeg picked a cube pixel, whose centre d holds; measure how
             * far it is from where e falls, in face pixels, on e's face. */
            int f = 0;
            for (int g = 1; g < 6; g++)
                if (dot3(e, memF[g]) > dot3(e, memF[f]))
                    f = g;
            double de = dot3(e, memF[f]), dd = dot3(d, memF[f]);
            if (dd <= 0) {
                worst_px = INFINITY;
                continue;
            }
            double ex = dot3(e, memU[f]) / de, ey = dot3(e, memV[f]) / de;
            double dx = dot3(d, memU[f]) / dd, dy = dot3(d, memV[f]) / dd;
            worst_px = fmax(worst_px, fmax(fabs(ex - dx), fabs(ey - dy)) * n / 2);
        }
    wp_image_destroy(p);
    printf("%s -> %s%s (N = %d, panorama %dx%d): max error %.3f face "
           "pixels, %.3f° (a face pixel is %.3f° at the centre)\n",
           L->name, ff, opts, n, pw, ph, worst_px, worst_deg,
           2.0 / n * 180 / M_PI);
    CHECK(worst_px <= TOL_CUBE_PX,
          "%s joined, read by ffmpeg as %s%s: max error %.3f face pixels "
          "(tolerance %.2f)",
          L->name, ff, opts, worst_px, TOL_CUBE_PX);
}

/* Quarter-turn counts as FFmpeg's option string, "130201". */
static void frot_string(const int rot[6], char s[7])
{
    for (int i = 0; i < 6; i++)
        s[i] = (char)('0' + rot[i]);
    s[6] = '\0';
}

static void check_custom(const char *ff, int cols, int rows, const char *order,
                         const int rot[6], int n)
{
    wp_layout L;
    wp_error err;
    char opts[128], fr[7];
    CHECK(wp_layout_custom(&L, cols, rows, order, rot, &err) == WP_OK, "%s",
          err.msg);
    frot_string(rot, fr);
    snprintf(opts, sizeof opts, ":out_forder=%s:out_frot=%s", order, fr);
    check_to_cube(ff, opts, &L, n);
    snprintf(opts, sizeof opts, ":in_forder=%s:in_frot=%s", order, fr);
    check_from_cube(ff, opts, &L, n);
}

int main(void)
{
    if (system("ffmpeg -hide_banner -filters 2>/dev/null | grep -q v360") !=
        0) {
        printf("SKIP: ffmpeg with the v360 filter is not installed\n");
        return 77;
    }
    const char *tmp = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/wp-layout-ffmpeg-XXXXXX",
             tmp && *tmp ? tmp : ".");
    if (!mkdtemp(dir)) {
        printf("cannot create a temporary directory %s\n", dir);
        return 1;
    }

    static const struct {
        const char *ff, *layout;
    } v360[] = {{"c6x1", "6x1"}, {"c1x6", "1x6"}, {"c3x2", "3x2"}};
    for (int k = 0; k < 3; k++) {
        const wp_layout *L = wp_layout_find(v360[k].layout);
        check_to_cube(v360[k].ff, "", L, 64);
        check_from_cube(v360[k].ff, "", L, 128);
    }
    /* Non-default orders and every rotation, in each grid v360 has. */
    const int rot_a[6] = {1, 3, 0, 2, 1, 2}, rot_b[6] = {2, 0, 3, 1, 3, 1};
    check_custom("c3x2", 3, 2, "dfbulr", rot_a, 64);
    check_custom("c6x1", 6, 1, "fblrdu", rot_b, 64);
    check_custom("c1x6", 1, 6, "udbflr", rot_a, 64);

    char path[600];
    snprintf(path, sizeof path, "%s/pano.raw", dir);
    remove(path);
    snprintf(path, sizeof path, "%s/cube.raw", dir);
    remove(path);
    rmdir(dir);
    return check_finish("test_layout_ffmpeg");
}
