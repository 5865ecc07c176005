/* wpcheck — the CLI tests' measuring instrument (private to tests/).
 *
 *   wpcheck info FILE                    size, channels, type, metadata
 *   wpcheck diff A B [MAX_RMSE [MAX_ABS]] RMSE, max |A−B|, PSNR (peak 1)
 *   wpcheck logdiff A B [MAX_RMSE]       the same on log2(1 + v) of the
 *                                        first three channels (HDR images)
 *   wpcheck directions FILE MAX_DEG [LAYOUT]
 *                                        worst angle between each pixel's
 *                                        value and its own direction
 *                                        (WPCHECK_SKIP_BACK=DEG: not within
 *                                        DEG of straight behind, −Z;
 *                                        WPCHECK_SKIP_BELOW=DEG: not below
 *                                        that elevation; pixels with alpha
 *                                        under ½, nothing seen, are skipped
 *                                        and counted)
 *   wpcheck dirdiff A B                  two direction-encoded images of the
 *                                        same projection and size (ours and
 *                                        a peer's): where both hold a
 *                                        direction, the angle between them
 *                                        in pixels of B (the larger of B's
 *                                        angles to its right-hand and lower
 *                                        neighbours): median, 99th
 *                                        percentile, worst
 *   wpcheck stats FILE                   per-channel mean, min, max
 *   wpcheck pixel FILE X Y               one pixel's values
 *   wpcheck seam FILE [RATIO]            cube: worst difference across a
 *                                        face edge vs inside faces
 *   wpcheck spheremean FILE              per-channel mean over the sphere,
 *                                        each pixel weighted by its solid
 *                                        angle (energy of a world projection)
 *   wpcheck halve A B [MAX_ABS]          B is the 2×2 box reduction of A
 *
 * It reads files through the library (the real I/O path) and interprets
 * them as the tools do (metadata, proportions), so a test asks "does this
 * file mean what it should", not "are these bytes".
 */
#include "worldproj.h"

#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static wp_image *load(const char *path)
{
    wp_image *img;
    wp_error err = {0};
    wp_read_options ro;
    wp_read_options_init(&ro);
    if (wp_image_read(&img, path, &ro, &err) != WP_OK) {
        fprintf(stderr, "wpcheck: %s\n", err.msg);
        exit(2);
    }
    return img;
}

static int info(const char *path)
{
    wp_image *img = load(path);
    printf("size %dx%d\nchannels %d\ntype %s\ncolorspace %s\nalpha %d\n", img->width,
           img->height, img->channels, wp_pixeltype_name(img->type), img->colorspace,
           img->alpha);
    for (int c = 0; c < img->channels; c++)
        printf("channel %d %s\n", c, img->chname[c]);
    for (int i = 0; i < img->meta.count; i++)
        printf("meta %s=%s\n", img->meta.attr[i].name, img->meta.attr[i].value);
    wp_image_destroy(img);
    return 0;
}

static int diff_images(int argc, char **argv, const wp_image *a, const wp_image *b)
{
    bool logd = !strcmp(argv[1], "logdiff");
    if (logd && a->width == b->width && a->height == b->height) {
        int ch = a->channels < b->channels ? a->channels : b->channels;
        ch = ch > 3 ? 3 : ch;
        double se = 0, mx = 0;
        size_t n = 0;
        for (int y = 0; y < a->height; y++)
            for (int x = 0; x < a->width; x++)
                for (int c = 0; c < ch; c++) {
                    double p = log2(1 + fmax(0.0, wp_image_pixel(a, x, y)[c]));
                    double q = log2(1 + fmax(0.0, wp_image_pixel(b, x, y)[c]));
                    se += (p - q) * (p - q);
                    mx = fmax(mx, fabs(p - q));
                    n++;
                }
        double rmse = sqrt(se / (double)n);
        printf("log rmse %.6g max %.6g\n", rmse, mx);
        return argc > 4 && rmse > atof(argv[4]);
    }
    if (a->width != b->width || a->height != b->height || a->channels != b->channels) {
        printf("shape differs: %dx%dx%d vs %dx%dx%d\n", a->width, a->height, a->channels,
               b->width, b->height, b->channels);
        return 1;
    }
    double se = 0, mx = 0;
    size_t n = 0;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++) {
            const float *p = wp_image_pixel(a, x, y), *q = wp_image_pixel(b, x, y);
            for (int c = 0; c < a->channels; c++) {
                double d = (double)p[c] - q[c];
                se += d * d;
                mx = fmax(mx, fabs(d));
                n++;
            }
        }
    double rmse = sqrt(se / (double)n);
    printf("rmse %.6g max %.6g psnr %.2f\n", rmse, mx, rmse > 0 ? -20 * log10(rmse) : 999.0);
    int bad = (argc > 4 && rmse > atof(argv[4])) || (argc > 5 && mx > atof(argv[5]));
    return bad;
}

static int diff(int argc, char **argv)
{
    wp_image *a = load(argv[2]), *b = load(argv[3]);
    int bad = diff_images(argc, argv, a, b);
    wp_image_destroy(a);
    wp_image_destroy(b);
    return bad;
}

static int load_planes(const char *path, const char *layout, wp_proj *proj,
                       wp_image *planes[6])
{
    wp_image *img = load(path);
    wp_error err = {0};
    wp_envmap_kind k;
    const wp_layout *L = layout ? wp_layout_find(layout) : NULL;
    if (wp_envmap_identify(img, NULL, L, &wp_proj_latlong, &k, &err) != WP_OK) {
        fprintf(stderr, "wpcheck: %s: %s\n", path, err.msg);
        exit(2);
    }
    if (k.cls->planes == 6) {
        if (wp_layout_split(img, &k.layout, planes, &err) != WP_OK) {
            fprintf(stderr, "wpcheck: %s: %s\n", path, err.msg);
            exit(2);
        }
        wp_image_destroy(img);
    } else {
        planes[0] = img;
    }
    wp_proj_init(proj, k.cls, planes[0]->width, planes[0]->height, &err);
    return k.cls->planes;
}

static int directions(int argc, char **argv)
{
    wp_proj p;
    wp_image *pl[6] = {0};
    int n = load_planes(argv[2], argc > 4 ? argv[4] : NULL, &p, pl);
    double tol = atof(argv[3]), worst = 0;
    const char *sb = getenv("WPCHECK_SKIP_BACK");
    double skip_cos = sb ? cos(atof(sb) * M_PI / 180) : 2;
    const char *sl = getenv("WPCHECK_SKIP_BELOW");
    double skip_below = sl ? sin(atof(sl) * M_PI / 180) : -2;
    long unseen = 0;
    int wx = 0, wy = 0, wpl = 0;
    long count = 0;
    for (int i = 0; i < n; i++)
        for (int y = 0; y < p.height; y++)
            for (int x = 0; x < p.width; x++) {
                double d[3];
                if (!wp_proj_to_dir(&p, i, x + 0.5, y + 0.5, d, NULL))
                    continue;
                if (-d[2] > skip_cos || d[1] < skip_below)
                    continue;
                const float *v = wp_image_pixel(pl[i], x, y);
                if (pl[i]->alpha >= 0 && v[pl[i]->alpha] < 0.5f) {
                    unseen++;
                    continue;
                }
                double len = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
                double c = len > 0 ? (v[0] * d[0] + v[1] * d[1] + v[2] * d[2]) / len : -1;
                double e[3] = {v[0] / len - d[0], v[1] / len - d[1], v[2] / len - d[2]};
                double a = len > 0 ? 2 * asin(fmin(1.0, 0.5 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])))
                                   : M_PI;
                (void)c;
                a *= 180 / M_PI;
                if (a > worst) {
                    worst = a;
                    wx = x, wy = y, wpl = i;
                }
                count++;
            }
    printf("%s %dx%d planes %d: worst %.4f deg at plane %d (%d,%d) over %ld px",
           p.cls->name, p.width, p.height, n, worst, wpl, wx, wy, count);
    printf(unseen ? " (%ld with alpha < 0.5 skipped)\n" : "\n", unseen);
    for (int i = 0; i < n; i++)
        wp_image_destroy(pl[i]);
    return worst > tol;
}

static int stats(const char *path)
{
    wp_image *img = load(path);
    for (int c = 0; c < img->channels; c++) {
        double s = 0, lo = INFINITY, hi = -INFINITY;
        for (int y = 0; y < img->height; y++)
            for (int x = 0; x < img->width; x++) {
                double v = wp_image_pixel(img, x, y)[c];
                s += v;
                lo = fmin(lo, v);
                hi = fmax(hi, v);
            }
        printf("channel %d mean %.6g min %.6g max %.6g\n", c,
               s / ((double)img->width * img->height), lo, hi);
    }
    wp_image_destroy(img);
    return 0;
}

/* For each face edge pixel, the difference to the pixel across the edge
 * (found by direction, on the neighbouring face) against the difference to
 * its neighbour inside the face; reports the worst ratio of the means. */
static int seam(int argc, char **argv)
{
    wp_proj p;
    wp_image *pl[6] = {0};
    int n = load_planes(argv[2], NULL, &p, pl);
    if (n != 6) {
        fprintf(stderr, "wpcheck: %s is not a cube\n", argv[2]);
        return 2;
    }
    int N = p.width, ch = pl[0]->channels < 3 ? pl[0]->channels : 3;
    double across = 0, inside = 0;
    long count = 0;
    for (int f = 0; f < 6; f++)
        for (int k = 0; k < N; k++)
            for (int side = 0; side < 4; side++) {
                int x = side == 0 ? 0 : side == 1 ? N - 1 : k;
                int y = side == 2 ? 0 : side == 3 ? N - 1 : k;
                int dx = side == 0 ? -1 : side == 1 ? 1 : 0;
                int dy = side == 2 ? -1 : side == 3 ? 1 : 0;
                double d[3], ox, oy;
                int of;
                wp_proj_to_dir(&p, f, x + 0.5 + dx, y + 0.5 + dy, d, NULL);
                wp_proj_from_dir(&p, d, &of, &ox, &oy, NULL);
                int ix = (int)floor(ox), iy = (int)floor(oy);
                ix = ix < 0 ? 0 : ix >= N ? N - 1 : ix;
                iy = iy < 0 ? 0 : iy >= N ? N - 1 : iy;
                const float *a = wp_image_pixel(pl[f], x, y);
                const float *b = wp_image_pixel(pl[of], ix, iy);
                const float *c = wp_image_pixel(pl[f], x - dx, y - dy);
                for (int q = 0; q < ch; q++) {
                    across += fabs((double)a[q] - b[q]);
                    inside += fabs((double)a[q] - c[q]);
                }
                count++;
            }
    double ratio = inside > 0 ? across / inside : (across > 0 ? INFINITY : 1);
    printf("seam: mean across %.6g, inside %.6g, ratio %.3f\n", across / (double)count,
           inside / (double)count, ratio);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(pl[i]);
    return argc > 3 && ratio > atof(argv[3]);
}

static int spheremean(const char *path)
{
    wp_proj p;
    wp_image *pl[6] = {0};
    int n = load_planes(path, NULL, &p, pl);
    double sum[WP_MAX_CHANNELS] = {0}, area = 0;
    for (int f = 0; f < n; f++)
        for (int y = 0; y < p.height; y++)
            for (int x = 0; x < p.width; x++) {
                double d[3], J[3][2];
                if (!wp_proj_to_dir(&p, f, x + 0.5, y + 0.5, d, J))
                    continue;
                double c0 = J[1][0] * J[2][1] - J[2][0] * J[1][1];
                double c1 = J[2][0] * J[0][1] - J[0][0] * J[2][1];
                double c2 = J[0][0] * J[1][1] - J[1][0] * J[0][1];
                double w = sqrt(c0 * c0 + c1 * c1 + c2 * c2);
                area += w;
                const float *v = wp_image_pixel(pl[f], x, y);
                for (int c = 0; c < pl[f]->channels; c++)
                    sum[c] += w * v[c];
            }
    for (int c = 0; c < pl[0]->channels; c++)
        printf("channel %d spheremean %.9g\n", c, sum[c] / area);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(pl[i]);
    return 0;
}

static int halve(int argc, char **argv)
{
    wp_image *a = load(argv[2]), *b = load(argv[3]);
    double tol = argc > 4 ? atof(argv[4]) : 1e-3, worst = 0;
    if (b->width * 2 != a->width || b->height * 2 != a->height || a->channels != b->channels) {
        fprintf(stderr, "wpcheck: %s is not half of %s\n", argv[3], argv[2]);
        return 1;
    }
    for (int y = 0; y < b->height; y++)
        for (int x = 0; x < b->width; x++)
            for (int c = 0; c < b->channels; c++) {
                double m = 0.25 * (wp_image_pixel(a, 2 * x, 2 * y)[c] +
                                   wp_image_pixel(a, 2 * x + 1, 2 * y)[c] +
                                   wp_image_pixel(a, 2 * x, 2 * y + 1)[c] +
                                   wp_image_pixel(a, 2 * x + 1, 2 * y + 1)[c]);
                worst = fmax(worst, fabs(m - wp_image_pixel(b, x, y)[c]));
            }
    printf("halve: max |box - B| %.6g\n", worst);
    wp_image_destroy(a);
    wp_image_destroy(b);
    return worst > tol;
}

static int pixel(char **argv)
{
    wp_image *img = load(argv[2]);
    int x = atoi(argv[3]), y = atoi(argv[4]);
    if (x < 0 || y < 0 || x >= img->width || y >= img->height)
        return 2;
    const float *v = wp_image_pixel(img, x, y);
    for (int c = 0; c < img->channels; c++)
        printf("%s%.6g", c ? " " : "", v[c]);
    printf("\n");
    wp_image_destroy(img);
    return 0;
}

/* wpcheck sun YYYYMMDDhhmmss LAT LON: the sun's zenith angle and azimuth
 * (degrees, SPA) at that UTC time and site. */
static int sun(char **argv)
{
    wp_sun_time t = {0, 0, 0, 0, 0, 0, 0, 0, 69};
    double lat = atof(argv[3]), lon = atof(argv[4]), z, a;
    if (sscanf(argv[2], "%4d%2d%2d%2d%2d%2lf", &t.year, &t.month, &t.day, &t.hour, &t.minute,
               &t.second) != 6)
        return 2;
    wp_site site = {lat, lon, 0, 1010, 10};
    wp_error err;
    if (wp_sun_position(&t, &site, &z, &a, &err) != WP_OK)
        return 2;
    printf("%.6f %.6f\n", z, a);
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double angle_of(const float *u, const float *v)
{
    double lu = sqrt((double)u[0] * u[0] + (double)u[1] * u[1] + (double)u[2] * u[2]);
    double lv = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    if (!(lu > 1e-3) || !(lv > 1e-3))
        return -1;
    double e[3] = {u[0] / lu - v[0] / lv, u[1] / lu - v[1] / lv, u[2] / lu - v[2] / lv};
    return 2 * asin(fmin(1.0, 0.5 * sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])));
}

static int dirdiff(char **argv)
{
    wp_image *a = load(argv[2]), *b = load(argv[3]);
    if (a->width != b->width || a->height != b->height || a->channels < 3 || b->channels < 3) {
        fprintf(stderr, "wpcheck: %s and %s differ in size or hold no directions\n", argv[2],
                argv[3]);
        return 2;
    }
    size_t n = 0, cap = (size_t)a->width * (size_t)a->height;
    double *err = malloc(cap * sizeof *err);
    if (!err)
        return 2;
    for (int y = 0; y < b->height; y++)
        for (int x = 0; x < b->width; x++) {
            const float *u = wp_image_pixel(a, x, y), *v = wp_image_pixel(b, x, y);
            if ((a->alpha >= 0 && u[a->alpha] < 0.5f) || (b->alpha >= 0 && v[b->alpha] < 0.5f))
                continue;
            int nx = x + 1 < b->width ? x + 1 : x - 1, ny = y + 1 < b->height ? y + 1 : y - 1;
            double pitch = fmax(nx >= 0 ? angle_of(v, wp_image_pixel(b, nx, y)) : -1,
                                ny >= 0 ? angle_of(v, wp_image_pixel(b, x, ny)) : -1);
            double e = angle_of(u, v);
            /* A neighbour across a seam or cut is no measure of a pixel. */
            if (e < 0 || !(pitch > 1e-6) || pitch > 0.2)
                continue;
            err[n++] = e / pitch;
        }
    if (!n) {
        fprintf(stderr, "wpcheck: %s and %s share no directions\n", argv[2], argv[3]);
        return 2;
    }
    qsort(err, n, sizeof *err, cmp_double);
    printf("median %.3f p99 %.3f worst %.3f px over %zu px\n", err[n / 2],
           err[(size_t)(0.99 * (double)(n - 1))], err[n - 1], n);
    free(err);
    wp_image_destroy(a);
    wp_image_destroy(b);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc >= 4 && !strcmp(argv[1], "dirdiff"))
        return dirdiff(argv);
    if (argc >= 5 && !strcmp(argv[1], "sun"))
        return sun(argv);
    if (argc >= 5 && !strcmp(argv[1], "pixel"))
        return pixel(argv);
    if (argc >= 3 && !strcmp(argv[1], "info"))
        return info(argv[2]);
    if (argc >= 4 && (!strcmp(argv[1], "diff") || !strcmp(argv[1], "logdiff")))
        return diff(argc, argv);
    if (argc >= 4 && !strcmp(argv[1], "directions"))
        return directions(argc, argv);
    if (argc >= 3 && !strcmp(argv[1], "stats"))
        return stats(argv[2]);
    if (argc >= 3 && !strcmp(argv[1], "seam"))
        return seam(argc, argv);
    if (argc >= 3 && !strcmp(argv[1], "spheremean"))
        return spheremean(argv[2]);
    if (argc >= 4 && !strcmp(argv[1], "halve"))
        return halve(argc, argv);
    fprintf(stderr, "usage: wpcheck info|diff|directions|dirdiff|stats|seam|spheremean|halve FILE ... | sun TIME LAT LON\n");
    return 2;
}
