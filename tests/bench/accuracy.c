/* accuracy.c — the measuring instrument of tests/bench/accuracy.sh.
 *
 *   accuracy compare cube|latlong TRUTH TEST SCALE [cube|latlong INPUT INSCALE]
 *       TEST × SCALE against TRUTH (both RGB, same size; a cube is a 6x1
 *       strip of faces N wide). Prints, space-separated: RMSE and PSNR in
 *       linear light, RMSE and PSNR of the tone-mapped copies x / (1 + x),
 *       both with peak 1 (the sky's white), the squared errors weighted by
 *       each pixel's solid angle (exact: a latlong's band, a cube face's
 *       gnomonic rectangle), so that a pixel counts by the part of the
 *       sphere it covers (a latlong's pole rows, many pixels on little of
 *       the sphere, count little; unweighted they weighed as much as the
 *       equator's), then the mean |error| of the
 *       tone-mapped copies in four bands and in the pole rows:
 *         edge    pixels within 2 pixels of a cube edge: a cube output's
 *                 face edges, or where a latlong output crosses the edges
 *                 of the cube it was made from;
 *         inside  the pixels 2 to 8 pixels from a cube edge, the band just
 *                 inside the edge band: nearly the same size of pixel, the
 *                 same part of the scene and the same scale of input texel,
 *                 so that like is compared with like (a face's pixels
 *                 shrink towards its edges, to 0.35 of the centre's solid
 *                 angle at an edge's middle, and comparing them with the
 *                 centre's mixed scales). It is 6 pixels wide because a
 *                 filter's error, taken as a function of the distance to
 *                 the edge, swings by ±20 % (bilinear) with a period of
 *                 about 5 pixels where the output and input grids beat:
 *                 a narrower band would measure where it falls in that
 *                 swing, not the seam;
 *         wrap    pixels within 2 pixels of the ±180° meridian, a latlong's
 *                 left and right edges (the latlong input's, for a cube
 *                 output);
 *         like    pixels within 2 pixels of the 0° and ±90° meridians,
 *                 which the cube's quarter-turn symmetry about +Y puts in
 *                 the same place relative to the cube as the ±180° one,
 *                 and which carry the same longitude line of the scene.
 *       Distances are in output pixels, to first order (a function of
 *       direction that is zero on the edges or the meridian, over its
 *       gradient in pixel units). The bands leave out directions within
 *       3° of the scene's suns (wp_scene_detail_suns) or of their images
 *       under quarter turns about +Y (so that the four meridian bands lose
 *       the same pixels), whose errors would
 *       swamp the rest of whichever band holds them (they sit about 1° from
 *       an edge and from the ±180° meridian, so as to fall in one band and
 *       not its comparison), and the meridian bands leave out directions
 *       within 10° of the poles, where meridians converge; a latlong's two
 *       top and two bottom rows are kept apart as the pole rows (−1 for a
 *       cube) because the pole holds the scene's finest detail. Last, two
 *       jumps of the signed tone-mapped error e between neighbouring
 *       pixels, mean |e(p) − e(q)| over the channels:
 *         across  p and q on different cube faces (a cube output's
 *                 faces, or the faces of the input cube holding a latlong
 *                 output's pixel centres);
 *         beside  p and q on one face, both 1 to 8 pixels from an edge,
 *                 the step moving at least half a pixel towards it.
 *       A seam is an error that changes at the edge. Both kinds of pair
 *       are one pixel apart at nearly one pixel size, so their ratio
 *       does not read the size of pixels, which the bands' ratio does
 *       (a face's pixels shrink towards its edges), and it sees an error
 *       that steps at an edge and that the bands miss: a cube face made
 *       10 % brighter moves edge / inside by 2 % and across / beside
 *       thirtyfold (tests/cli/instrument.sh).
 *       Then the worst pixel (the largest |test − truth| of a channel, in
 *       linear light), the number of negative values in TEST, and for each
 *       of the scene's suns the relative error of the flux (Σ value · solid
 *       angle over the pixels whose centres lie within R = 1° of the sun, or
 *       4 pixels where that is more, and with weights falling linearly to 0
 *       from R to 2R, sum
 *       of the channels) of TEST against INPUT × INSCALE when it is given
 *       (its own pixels' centres in the same cap), else against TRUTH. The
 *       input is what a filter can conserve: TRUTH and INPUT are each a
 *       supersampled estimate of the scene (8 × 8 samples for the large
 *       images), whose sun discs, 2.8 pixels in radius at 1:1, carry
 *       sampling noise of about 0.2 % of their flux, above the 0.1 % a
 *       filter is asked to keep. A filter that spreads a
 *       sun or rings around it keeps its flux in that cap, one that gains
 *       or loses energy (an anisotropy clamp that lengthens footprints, a
 *       clamp that cuts negative lobes) does not.
 *   accuracy quantize IN OUT VMAX
 *       OUT = IN / VMAX in [0, 1], written as 16-bit integers (rounded).
 *   accuracy strip OUT N F0 T0 F1 T1 … F5 T5
 *       A 6x1 strip of faces N wide from six face images in the strip's
 *       order, face k turned by transform Tk (0–3 quarter turns clockwise,
 *       plus 4 to mirror left-right first): for nona's rectilinear views.
 *   accuracy orient TRUTH_STRIP K FACE
 *       The tone-mapped RMSE of FACE against face K of a strip under each
 *       of the eight transforms (to find how a peer orients its faces).
 */
#include "wp_error.h"
#include "wp_image.h"
#include "wp_io.h"
#include "wp_layout.h"
#include "wp_proj.h"
#include "wp_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static wp_image *load(const char *path)
{
    wp_error err = {0};
    wp_image *img;
    if (wp_image_read(&img, path, NULL, &err) != WP_OK) {
        fprintf(stderr, "accuracy: %s\n", err.msg);
        exit(1);
    }
    return img;
}

static void save(const wp_image *img, const char *path, wp_pixeltype t)
{
    wp_error err = {0};
    wp_write_options o;
    wp_write_options_init(&o);
    o.type = t;
    if (wp_image_write(img, path, &o, &err) != WP_OK) {
        fprintf(stderr, "accuracy: %s\n", err.msg);
        exit(1);
    }
}

static const float *pix(const wp_image *im, int x, int y)
{
    return im->data + (size_t)y * im->stride + (size_t)x * (size_t)im->channels;
}

/* Pixel (x, y)'s direction (unit) at a position inside it: a 6x1 strip
 * of N-wide cells or a latlong W × H (DESIGN.md's conventions). */
static void direction(bool cube, const wp_layout *L, int N, int W, int H,
                      int cell, double x, double y, double d[3])
{
    if (cube) {
        const wp_layout_cell *c = NULL;
        for (int f = 0; f < 6; f++)
            if (L->cell[f].col == cell)
                c = &L->cell[f];
        double u = 2 * (x - cell * N) / N - 1, v = 2 * y / N - 1;
        double F[3] = {0, 0, 0};
        F[c->face / 2] = c->face % 2 ? -1 : 1;
        for (int i = 0; i < 3; i++)
            d[i] = F[i] + u * c->U[i] + v * c->V[i];
    } else {
        double lon = M_PI * (1 - 2 * x / W), lat = M_PI * (0.5 - y / H);
        d[0] = sin(lon) * cos(lat), d[1] = sin(lat), d[2] = cos(lon) * cos(lat);
    }
    double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int i = 0; i < 3; i++)
        d[i] /= n;
}

/* Zero on every cube edge, growing away from them: the largest component's
 * magnitude less the next largest. */
static double edge_fn(const double d[3])
{
    double a = fabs(d[0]), b = fabs(d[1]), c = fabs(d[2]);
    double m = fmax(a, fmax(b, c)), s = a + b + c - m - fmin(a, fmin(b, c));
    return m - s;
}

/* The distance in pixels from (x, y) to where fn(direction) = 0, to first
 * order: |fn| over its gradient in pixel units, taken from differences a
 * quarter pixel either way (the larger one-sided slope on each axis, so
 * that a kink at the zero, as edge_fn has, is not taken for a flat). */
static double pixels_to_zero(bool cube, const wp_layout *L, int N, int W, int H,
                             int cell, double x, double y, double (*fn)(const double *),
                             double *value)
{
    const double e = 0.25;
    double d[3], f0, g2 = 0;
    direction(cube, L, N, W, H, cell, x, y, d);
    f0 = fn(d);
    for (int axis = 0; axis < 2; axis++) {
        double m = 0;
        for (int s = -1; s <= 1; s += 2) {
            direction(cube, L, N, W, H, cell, x + (axis ? 0 : s * e),
                      y + (axis ? s * e : 0), d);
            m = fmax(m, fabs(fn(d) - f0) / e);
        }
        g2 += m * m;
    }
    if (value)
        *value = f0;
    return g2 > 0 ? fabs(f0) / sqrt(g2) : 1e30;
}

static double meridian_x(const double *d) { return d[0]; } /* lon 0 and ±180° */
static double meridian_z(const double *d) { return d[2]; } /* lon ±90° */

/* Which cube face holds direction d: 2 · axis, plus 1 if negative. */
static int face_of(const double d[3])
{
    int a = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(d[i]) > fabs(d[a]))
            a = i;
    return 2 * a + (d[a] < 0);
}

/* The pixel of a 6x1 strip of N-wide cells holding direction d. */
static void cube_pixel(const wp_layout *L, int N, const double d[3], int *x, int *y)
{
    const wp_layout_cell *c = &L->cell[face_of(d)];
    double m = fabs(d[c->face / 2]), u = 0, v = 0;
    for (int i = 0; i < 3; i++)
        u += d[i] * c->U[i] / m, v += d[i] * c->V[i] / m;
    int px = (int)floor((u + 1) * N / 2), py = (int)floor((v + 1) * N / 2);
    *x = c->col * N + (px < 0 ? 0 : px >= N ? N - 1 : px);
    *y = py < 0 ? 0 : py >= N ? N - 1 : py;
}

/* The solid angle of pixel (x, y), exactly: a latlong's band, or a
 * cube face's gnomonic rectangle [u0, u1] × [v0, v1] of the face's
 * coordinates, F(u1, v1) − F(u0, v1) − F(u1, v0) + F(u0, v0) with
 * F(u, v) = atan(u·v / √(1 + u² + v²)). */
static double gnomonic_f(double u, double v)
{
    return atan2(u * v, sqrt(1 + u * u + v * v));
}

static double solid_angle(bool cube, int N, int W, int H, int x, int y)
{
    if (cube) {
        double u0 = 2.0 * (x % N) / N - 1, u1 = 2.0 * (x % N + 1) / N - 1;
        double v0 = 2.0 * y / N - 1, v1 = 2.0 * (y + 1) / N - 1;
        return gnomonic_f(u1, v1) - gnomonic_f(u0, v1) - gnomonic_f(u1, v0) +
               gnomonic_f(u0, v0);
    }
    double a = M_PI * (0.5 - (double)y / H), b = M_PI * (0.5 - (y + 1.0) / H);
    return 2 * M_PI / W * (sin(a) - sin(b));
}

/* Each sun's flux in image im (× scale; a 6x1 cube strip or a latlong):
 * Σ value · solid angle · window, over the channels, the window 1 for
 * pixel centres within the cap cos θ > in_cap (angle R) around the sun
 * and falling linearly to 0 at 2R. A hard cap would count a line of the
 * scene that crosses its rim by which pixel centres fall inside, which
 * differs between two grids by a tenth of a percent of a sun's flux; the
 * window's ramp makes that difference second order. */
static void cap_flux(const wp_image *im, bool cube, double scale, int suns,
                     double (*sun)[3], double in_cap, double *flux)
{
    const wp_layout *L = wp_layout_find("6x1");
    int W = im->width, H = im->height, N = H;
    double R = acos(in_cap), out_cap = cos(2 * R);
    for (int k = 0; k < suns; k++)
        flux[k] = 0;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            double d[3];
            direction(cube, L, N, W, H, cube ? x / N : 0, x + 0.5, y + 0.5, d);
            for (int k = 0; k < suns; k++) {
                double c = d[0] * sun[k][0] + d[1] * sun[k][1] + d[2] * sun[k][2];
                if (!(c > out_cap))
                    continue;
                double th = acos(c > 1 ? 1 : c), w = th <= R ? 1 : 2 - th / R;
                const float *a = pix(im, x, y);
                double om = solid_angle(cube, N, W, H, x, y) * w;
                for (int ch = 0; ch < 3; ch++)
                    flux[k] += om * a[ch] * scale;
            }
        }
}

typedef struct cell_info {
    float e[3];    /* tone-mapped test − truth */
    float de;      /* pixels to the nearest cube edge */
    signed char face; /* the cube face of its centre; −1 when left out */
} cell_info;

static int compare(const char *kind, const char *tp, const char *sp, double scale,
                   const char *in_kind, const char *ip, double in_scale)
{
    wp_image *t = load(tp), *s = load(sp);
    int W = t->width, H = t->height;
    if (s->width != W || s->height != H || t->channels < 3 || s->channels < 3) {
        fprintf(stderr, "accuracy: %s and %s differ in size or channels\n", tp, sp);
        return 1;
    }
    bool cube = strcmp(kind, "cube") == 0;
    int N = H;
    const wp_layout *L = wp_layout_find("6x1");
    /* Sums and counts: 0 edge band, 1 just inside it, 2 the ±180° meridian,
     * 3 the meridians at 0° and ±90°, 4 the pole rows, 5 the jumps across
     * an edge, 6 the jumps beside one. */
    double sum[7] = {0};
    long cnt[7] = {0};
    double se = 0, stm = 0, omega = 0, sun[8][3], sun_r, worst = 0;
    double flux_t[8] = {0}, flux_s[8] = {0};
    long negatives = 0;
    int suns = wp_scene_detail_suns(sun, 8, &sun_r);
    double pitch = cube ? M_PI / 2 / N : M_PI / H;
    const double in_cap = cos(fmax(M_PI / 180, 4 * pitch));
    const double near_sun = cos(3 * M_PI / 180);
    cell_info *info = calloc((size_t)W * (size_t)H, sizeof *info);
    if (!info)
        return 1;
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const float *a = pix(t, x, y), *b = pix(s, x, y);
            cell_info *ci = &info[(size_t)y * W + x];
            ci->face = -1;
            double ae = 0;
            double om = solid_angle(cube, N, W, H, x, y);
            omega += om;
            for (int c = 0; c < 3; c++) {
                double u = a[c], v = b[c] * scale;
                worst = fmax(worst, fabs(u - v));
                negatives += b[c] < 0;
                se += om * (u - v) * (u - v);
                double tu = u / (1 + fabs(u)), tv = v / (1 + fabs(v));
                stm += om * (tu - tv) * (tu - tv);
                ae += fabs(tu - tv);
                ci->e[c] = (float)(tv - tu);
            }
            ae /= 3;
            if (!cube && (y < 2 || y >= H - 2)) {
                sum[4] += ae, cnt[4]++;
                continue;
            }
            int cell = cube ? x / N : 0;
            double px = x + 0.5, py = y + 0.5, d[3], v;
            direction(cube, L, N, W, H, cell, px, py, d);
            /* The mask is the same in all four quarter turns about +Y, so
             * that every meridian band loses the same pixels. */
            bool by_sun = false;
            for (int q = 0; q < 4; q++) {
                double r[3] = {d[0], d[1], d[2]};
                for (int t = 0; t < q; t++) {
                    double x0 = r[0];
                    r[0] = r[2], r[2] = -x0;
                }
                for (int k = 0; k < suns; k++)
                    by_sun |= r[0] * sun[k][0] + r[1] * sun[k][1] + r[2] * sun[k][2] > near_sun;
            }
            if (by_sun)
                continue;
            double de = pixels_to_zero(cube, L, N, W, H, cell, px, py, edge_fn, NULL);
            ci->face = (signed char)(cube ? cell : face_of(d));
            ci->de = (float)de;
            if (de < 2)
                sum[0] += ae, cnt[0]++;
            else if (de < 8)
                sum[1] += ae, cnt[1]++;
            if (fabs(d[1]) > sin(80 * M_PI / 180))
                continue; /* the meridians converge */
            if (pixels_to_zero(cube, L, N, W, H, cell, px, py, meridian_x, &v) < 2)
                sum[d[2] < 0 ? 2 : 3] += ae, cnt[d[2] < 0 ? 2 : 3]++;
            else if (pixels_to_zero(cube, L, N, W, H, cell, px, py, meridian_z, &v) < 2)
                sum[3] += ae, cnt[3]++;
        }
    /* Jumps: the mean |e(p) − e(q)| over pairs of neighbouring pixels, p
     * and q on different faces (across an edge) or both 1 to 8 pixels
     * from an edge on one face, a step that moves at least half a pixel
     * towards or away from it (beside it). Each pair is one pixel apart,
     * so both kinds compare pixels of one size: a seam is an error that
     * changes across the edge. A cube output's pixel at a face's side has
     * its neighbour across on the next face, found by direction. */
    static const int step[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            const cell_info *p = &info[(size_t)y * W + x];
            if (p->face < 0 || p->de >= 8)
                continue;
            for (int k = 0; k < 4; k++) {
                int qx = x + step[k][0], qy = y + step[k][1];
                if (cube) {
                    int cell = x / N;
                    if (qx < cell * N || qx >= (cell + 1) * N || qy < 0 || qy >= N) {
                        double d[3];
                        direction(cube, L, N, W, H, cell, qx + 0.5, qy + 0.5, d);
                        cube_pixel(L, N, d, &qx, &qy);
                    }
                } else {
                    qx = (qx + W) % W;
                    if (qy < 0 || qy >= H)
                        continue;
                }
                const cell_info *q = &info[(size_t)qy * W + qx];
                if (q->face < 0)
                    continue;
                int band;
                if (q->face != p->face)
                    band = 5;
                else if (p->de >= 1 && q->de >= 1 && q->de < 8 && fabs(p->de - q->de) >= 0.5)
                    band = 6;
                else
                    continue;
                double j = 0;
                for (int c = 0; c < 3; c++)
                    j += fabs(p->e[c] - q->e[c]);
                sum[band] += j / 3, cnt[band]++;
            }
        }
    free(info);
    double mean[7];
    for (int k = 0; k < 7; k++)
        mean[k] = cnt[k] ? sum[k] / (double)cnt[k] : -1.0;
    double n = 3.0 * omega, r = sqrt(se / n), rt = sqrt(stm / n);
    cap_flux(s, cube, scale, suns, sun, in_cap, flux_s);
    if (ip) {
        wp_image *in = load(ip);
        cap_flux(in, strcmp(in_kind, "cube") == 0, in_scale, suns, sun, in_cap, flux_t);
        wp_image_destroy(in);
    } else {
        cap_flux(t, cube, 1, suns, sun, in_cap, flux_t);
    }
    printf("%.5f %.2f %.5f %.2f %.5f %.5f %.5f %.5f %.5f %.5f %.5f %.3f %ld", r, -20 * log10(r),
           rt, -20 * log10(rt), mean[0], mean[1], mean[2], mean[3], mean[4], mean[5], mean[6],
           worst, negatives);
    for (int k = 0; k < suns; k++)
        printf(" %.4f", flux_t[k] > 0 ? 100 * (flux_s[k] - flux_t[k]) / flux_t[k] : 0.0);
    printf("\n");
    wp_image_destroy(t);
    wp_image_destroy(s);
    return 0;
}

static int quantize(const char *in, const char *out, double vmax)
{
    wp_image *img = load(in);
    size_t n = (size_t)img->width * (size_t)img->channels;
    for (int y = 0; y < img->height; y++) {
        float *row = img->data + (size_t)y * img->stride;
        for (size_t i = 0; i < n; i++) {
            double v = row[i] / vmax;
            v = v < 0 ? 0 : (v > 1 ? 1 : v);
            row[i] = (float)(floor(v * 65535 + 0.5) / 65535);
        }
    }
    snprintf(img->colorspace, sizeof img->colorspace, "%s", "linear");
    save(img, out, WP_TYPE_UINT16);
    wp_image_destroy(img);
    return 0;
}

/* Where output pixel (x, y) of an N-wide face reads under transform t. */
static void xform(int t, int N, int x, int y, int *sx, int *sy)
{
    if (t & 4)
        x = N - 1 - x;
    switch (t & 3) {
    case 0: *sx = x, *sy = y; break;
    case 1: *sx = y, *sy = N - 1 - x; break;
    case 2: *sx = N - 1 - x, *sy = N - 1 - y; break;
    default: *sx = N - 1 - y, *sy = x; break;
    }
}

static int strip(char **argv)
{
    int N = atoi(argv[1]);
    wp_error err = {0};
    wp_image *out;
    if (wp_image_create(&out, 6 * N, N, 3, &err) != WP_OK)
        return 1;
    for (int k = 0; k < 6; k++) {
        wp_image *f = load(argv[2 + 2 * k]);
        int t = atoi(argv[3 + 2 * k]);
        if (f->width != N || f->height != N) {
            fprintf(stderr, "accuracy: %s is not %d²\n", argv[2 + 2 * k], N);
            return 1;
        }
        for (int y = 0; y < N; y++)
            for (int x = 0; x < N; x++) {
                int sx, sy;
                xform(t, N, x, y, &sx, &sy);
                memcpy(out->data + (size_t)y * out->stride + (size_t)(k * N + x) * 3,
                       pix(f, sx, sy), 3 * sizeof(float));
            }
        wp_image_destroy(f);
    }
    save(out, argv[0], WP_TYPE_FLOAT);
    wp_image_destroy(out);
    return 0;
}

static int orient(const char *tp, int k, const char *fp)
{
    wp_image *t = load(tp), *f = load(fp);
    int N = t->height;
    for (int tr = 0; tr < 8; tr++) {
        double e = 0;
        for (int y = 0; y < N; y++)
            for (int x = 0; x < N; x++) {
                int sx, sy;
                xform(tr, N, x, y, &sx, &sy);
                const float *a = pix(t, k * N + x, y), *b = pix(f, sx, sy);
                for (int c = 0; c < 3; c++) {
                    double d = a[c] / (1 + a[c]) - b[c] / (1 + b[c]);
                    e += d * d;
                }
            }
        printf("%d %.4f\n", tr, sqrt(e / (3.0 * N * N)));
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 6 && !strcmp(argv[1], "compare"))
        return compare(argv[2], argv[3], argv[4], atof(argv[5]), NULL, NULL, 1);
    if (argc == 9 && !strcmp(argv[1], "compare"))
        return compare(argv[2], argv[3], argv[4], atof(argv[5]), argv[6], argv[7],
                       atof(argv[8]));
    if (argc == 5 && !strcmp(argv[1], "quantize"))
        return quantize(argv[2], argv[3], atof(argv[4]));
    if (argc == 16 && !strcmp(argv[1], "strip"))
        return strip(argv + 2);
    if (argc == 5 && !strcmp(argv[1], "orient"))
        return orient(argv[2], atoi(argv[3]), argv[4]);
    fprintf(stderr, "usage: accuracy compare cube|latlong TRUTH TEST SCALE "
                    "[cube|latlong INPUT INPUT_SCALE]\n"
                    "       accuracy quantize IN OUT VMAX\n"
                    "       accuracy strip OUT N FACE0 T0 ... FACE5 T5\n"
                    "       accuracy orient TRUTH_STRIP K FACE\n");
    return 64;
}
