/* convolve.c — texel lists, the exact cosine convolution and glossy lobes
 * (see wp_convolve.h).
 *
 * The exact sums are plain loops over every texel: cost is texels ×
 * outputs, which is why diffusemap reduces its input to a small cube first
 * (the result is low-frequency) and why the lobe sum here is only a
 * reference (mipcube integrates lobes hierarchically: prefilter.c).
 */
#include "wp_convolve.h"
#include "wp_envmap.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void wp_texel_row(const wp_proj *proj, int plane, int y, double *dir, double *omega)
{
    for (int x = 0; x < proj->width; x++) {
        double J[3][2], *d = dir + 3 * x;
        omega[x] = 0;
        if (!wp_proj_to_dir(proj, plane, x + 0.5, y + 0.5, d, J))
            continue;
        double cx = J[1][0] * J[2][1] - J[2][0] * J[1][1];
        double cy = J[2][0] * J[0][1] - J[0][0] * J[2][1];
        double cz = J[0][0] * J[1][1] - J[1][0] * J[0][1];
        double om = sqrt(cx * cx + cy * cy + cz * cz);
        omega[x] = isfinite(om) && om > 0 ? om : 0;
    }
}

/* Planes given as (data, stride in floats) over proj. */
static wp_status from_planes(wp_texels **out, const wp_proj *proj, int planes,
                             int channels, const float *const data[],
                             const size_t stride[], wp_error *err)
{
    *out = NULL;
    size_t n, nd, nv;
    if (wp_size_mul3(&n, (size_t)proj->width, (size_t)proj->height, (size_t)planes) ||
        wp_size_mul3(&nd, n, 3, sizeof(float)) ||
        wp_size_mul3(&nv, n, (size_t)channels, sizeof(float)))
        return wp_error_set(err, WP_ERR_DATA, "environment too large");
    wp_texels *t = calloc(1, sizeof *t);
    if (t) {
        t->dir = malloc(nd);
        t->weight = malloc(n * sizeof(float));
        t->value = malloc(nv);
    }
    if (!t || !t->dir || !t->weight || !t->value) {
        wp_texels_destroy(t);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory for %zu texels", n);
    }
    t->channels = channels;
    double *row = malloc(sizeof(double) * 4 * (size_t)proj->width);
    if (!row) {
        wp_texels_destroy(t);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory for %zu texels", n);
    }
    double *om = row + 3 * (size_t)proj->width;
    size_t k = 0;
    for (int p = 0; p < planes; p++)
        for (int y = 0; y < proj->height; y++) {
            wp_texel_row(proj, p, y, row, om);
            for (int x = 0; x < proj->width; x++) {
                if (!(om[x] > 0))
                    continue;
                const float *v = data[p] + (size_t)y * stride[p] + (size_t)x * (size_t)channels;
                for (int i = 0; i < 3; i++)
                    t->dir[3 * k + i] = (float)row[3 * x + i];
                t->weight[k] = (float)om[x];
                memcpy(t->value + k * (size_t)channels, v, sizeof(float) * (size_t)channels);
                k++;
            }
        }
    free(row);
    t->count = k;
    *out = t;
    return WP_OK;
}

wp_status wp_texels_create(wp_texels **out, const wp_source *src, wp_error *err)
{
    if (src->planes == 0)
        return wp_error_set(err, WP_ERR_USAGE, "a texel list needs an image source");
    const float *data[6];
    size_t stride[6];
    for (int p = 0; p < src->planes; p++) {
        data[p] = src->plane[p].origin;
        stride[p] = src->plane[p].stride;
    }
    return from_planes(out, &src->proj, src->planes, src->channels, data, stride, err);
}

wp_status wp_cube_area_mean(const wp_source *src, int face, int threads,
                            wp_image *out[6], wp_error *err)
{
    wp_proj cube;
    for (int f = 0; f < 6; f++)
        out[f] = NULL;
    wp_status s = wp_proj_init(&cube, &wp_proj_cube, face, face, err);
    for (int f = 0; f < 6 && s == WP_OK; f++)
        s = wp_image_create(&out[f], face, face, src->channels, err);
    if (s == WP_OK) {
        /* A grid of bilinear samples at least as dense as the input's
         * texels; bilinear alone (the input's own texels when the grids
         * match) when the input is no finer. */
        int natural = face, h;
        if (!src->fn)
            wp_envmap_default_size(src, &wp_proj_cube, 0, &natural, &h);
        int n = (natural + face - 1) / face;
        wp_resample_options ro;
        wp_resample_options_init(&ro);
        ro.filter = src->fn || n > 1 ? WP_FILTER_SUPERSAMPLE : WP_FILTER_BILINEAR;
        ro.supersample = src->fn ? 4 : n > 16 ? 16 : n;
        ro.threads = threads;
        s = wp_resample(src, &cube, out, &ro, err);
    }
    if (s != WP_OK)
        for (int f = 0; f < 6; f++) {
            wp_image_destroy(out[f]);
            out[f] = NULL;
        }
    return s;
}

wp_status wp_texels_create_reduced(wp_texels **out, wp_source *src, int face,
                                   int threads, wp_error *err)
{
    *out = NULL;
    wp_proj cube;
    wp_image *img[6] = {0};
    wp_status s = wp_proj_init(&cube, &wp_proj_cube, face, face, err);
    if (s == WP_OK)
        s = wp_cube_area_mean(src, face, threads, img, err);
    if (s == WP_OK) {
        const float *data[6];
        size_t stride[6];
        for (int f = 0; f < 6; f++) {
            data[f] = img[f]->data;
            stride[f] = img[f]->stride;
        }
        s = from_planes(out, &cube, 6, src->channels, data, stride, err);
    }
    for (int f = 0; f < 6; f++)
        wp_image_destroy(img[f]);
    return s;
}

void wp_texels_destroy(wp_texels *t)
{
    if (!t)
        return;
    free(t->dir);
    free(t->weight);
    free(t->value);
    free(t);
}

#define MAXC WP_MAX_CHANNELS

void wp_convolve_diffuse(const wp_texels *t, const double n[3], float *out)
{
    double acc[MAXC] = {0};
    const int C = t->channels;
    for (size_t k = 0; k < t->count; k++) {
        const float *d = t->dir + 3 * k;
        double c = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
        if (c <= 0)
            continue;
        double w = c * t->weight[k];
        const float *v = t->value + k * (size_t)C;
        for (int i = 0; i < C; i++)
            acc[i] += w * v[i];
    }
    for (int i = 0; i < C; i++)
        out[i] = (float)(acc[i] / M_PI);
}

static void diffuse_fn(const void *user, const double d[3], float *out)
{
    wp_convolve_diffuse(user, d, out);
}

wp_status wp_convolve_diffuse_source(wp_source **out, const wp_texels *t,
                                     wp_error *err)
{
    return wp_source_create_fn(out, t->channels, diffuse_fn, t, err);
}

static double ggx_alpha(const wp_lobe *lobe)
{
    double r = lobe->param < 0 ? 0 : lobe->param > 1 ? 1 : lobe->param;
    return r * r;
}

static double ggx_d(double a2, double ch2)
{
    double q = ch2 * (a2 - 1) + 1;
    return a2 / (M_PI * q * q);
}

/* The sheen lobe's α, kept where a texel grid can still resolve its ring. */
static double charlie_alpha(const wp_lobe *lobe)
{
    double a = ggx_alpha(lobe);
    return a < 0.01 ? 0.01 : a;
}

double wp_lobe_weight(const wp_lobe *lobe, double c)
{
    if (c <= 0)
        return 0;
    if (c > 1)
        c = 1;
    if (lobe->kind == WP_LOBE_PHONG)
        return lobe->param <= 0 ? 1 : pow(c, lobe->param);
    if (lobe->kind == WP_LOBE_CHARLIE) {
        double a = charlie_alpha(lobe);
        return (2 + 1 / a) * pow((1 - c) / 2, 0.5 / a) / (2 * M_PI) * c;
    }
    double a = ggx_alpha(lobe);
    if (a == 0)
        return c >= 1 ? INFINITY : 0;
    return ggx_d(a * a, (1 + c) / 2) * c;
}

double wp_lobe_width(const wp_lobe *lobe)
{
    if (lobe->kind == WP_LOBE_PHONG) {
        if (lobe->param <= 2.0 / 40) /* exp(-2/s) is 0: the hemisphere */
            return M_PI / 2;
        return acos(exp(-2.0 / lobe->param));
    }
    if (lobe->kind == WP_LOBE_CHARLIE) /* a ring out to the horizon */
        return M_PI / 2;
    double a2 = ggx_alpha(lobe) * ggx_alpha(lobe);
    if (a2 * exp(1.0) >= 1)
        return M_PI / 2;
    double ch2 = (1 - a2 * exp(1.0)) / (1 - a2);
    double th = 2 * acos(sqrt(ch2));
    return th > M_PI / 2 ? M_PI / 2 : th;
}

void wp_convolve_lobe(const wp_texels *t, const wp_lobe *lobe,
                      const double axis[3], float *out)
{
    double acc[MAXC] = {0}, wsum = 0, best = -2;
    size_t nearest = 0;
    const int C = t->channels;
    for (size_t k = 0; k < t->count; k++) {
        const float *d = t->dir + 3 * k;
        double c = axis[0] * d[0] + axis[1] * d[1] + axis[2] * d[2];
        if (c > best) {
            best = c;
            nearest = k;
        }
        double w = wp_lobe_weight(lobe, c);
        if (!(w > 0) || !isfinite(w))
            continue;
        w *= t->weight[k];
        wsum += w;
        const float *v = t->value + k * (size_t)C;
        for (int i = 0; i < C; i++)
            acc[i] += w * v[i];
    }
    if (!(wsum > 0)) {
        if (t->count)
            memcpy(out, t->value + nearest * (size_t)C, sizeof(float) * (size_t)C);
        else
            memset(out, 0, sizeof(float) * (size_t)C);
        return;
    }
    for (int i = 0; i < C; i++)
        out[i] = (float)(acc[i] / wsum);
}

void wp_lobe_frame(const double a[3], double t[3], double b[3])
{
    /* t = normalize(Y × a): continuous except at the poles ±Y. */
    double tx = a[2], tz = -a[0];
    double len = sqrt(tx * tx + tz * tz);
    if (len < 1e-12) {
        t[0] = 1, t[1] = 0, t[2] = 0;
    } else {
        t[0] = tx / len, t[1] = 0, t[2] = tz / len;
    }
    b[0] = a[1] * t[2] - a[2] * t[1];
    b[1] = a[2] * t[0] - a[0] * t[2];
    b[2] = a[0] * t[1] - a[1] * t[0];
}
