/* blend.c — a dual fisheye rendered with its lenses blended where both
 * see (see wp_envmap.h).
 *
 * Each lens is rendered on its own (proj_dfisheye.c's one-lens mode: the
 * other half has no direction) from a copy of the input with one more
 * channel, a weight, and the pixels premultiplied by it. The weight
 * feathers each lens toward its rim by angle from its axis: 1 up to the
 * band before the edge of its field, falling linearly to 0 at the edge.
 * The output is the sum of the two renders divided by the sum of their
 * weights, so wherever both lenses see a direction it is their weighted
 * mean, never a cut at a line, and each render is filtered as any other
 * (EWA included) because weights and pixels go through the same filter.
 */
#include "wp_envmap.h"
#include "proj/dfisheye.h"

#include <math.h>
#include <string.h>

/* The input as lens k alone: channels premultiplied by the weight, the
 * weight after them; nothing outside lens k's half. */
static wp_status weighted(const wp_image *img, const wp_proj *P, int k, double band,
                          wp_image **out, wp_error *err)
{
    int C = img->channels;
    if (C + 1 > WP_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_DATA, "too many channels to blend (%d)", C);
    wp_status s = wp_image_create_padded(out, img->width, img->height, C + 1, WP_IMAGE_PAD, err);
    if (s != WP_OK)
        return s;
    (*out)->alpha = -1;
    int half = img->width / 2;
    for (int y = 0; y < img->height; y++)
        for (int x = k ? half : 0; x < (k ? img->width : half); x++) {
            double hf, th = wp__dfisheye_reach(P, x + 0.5, y + 0.5, &hf);
            if (th < 0)
                continue;
            double w = band > 0 ? fmin(1, fmax(0, (hf - th) / band)) : 1;
            const float *a = wp_image_pixel(img, x, y);
            float *b = wp_image_pixel(*out, x, y);
            for (int c = 0; c < C; c++)
                b[c] = (float)(a[c] * w);
            b[C] = (float)w;
        }
    return WP_OK;
}

wp_status wp_envmap_render_blended(const wp_image *img, const wp_envmap_kind *kind,
                                   double band, bool pyramid, const wp_proj *dst,
                                   const wp_layout *L, const wp_image *like,
                                   const wp_resample_options *opt, wp_image *out[6],
                                   int *count, wp_error *err)
{
    *count = 0;
    if (kind->cls != &wp_proj_dfisheye)
        return wp_error_set(err, WP_ERR_INTERNAL, "only a dual fisheye is blended");
    wp_proj P;
    wp_status s = wp_proj_init(&P, kind->cls, img->width, img->height, err);
    if (s != WP_OK)
        return s;
    memcpy(P.param, kind->param, sizeof P.param);
    if (band < 0) { /* the whole overlap: where both lenses see */
        double h0, h1;
        wp__dfisheye_reach(&P, 0.5, 0.5, &h0);
        wp__dfisheye_reach(&P, img->width - 0.5, 0.5, &h1);
        band = fmax(0, (h0 + h1 - M_PI) * 180 / M_PI);
    }
    int C = img->channels, n[2] = {0, 0};
    wp_image *part[2][6] = {{0}};
    for (int k = 0; k < 2 && s == WP_OK; k++) {
        wp_image *E = NULL;
        wp_source *src = NULL;
        wp_envmap_kind one = *kind;
        one.param[WP__DFISHEYE_ONLY] = k + 1;
        s = weighted(img, &P, k, band * M_PI / 180, &E, err);
        if (s == WP_OK)
            s = wp_envmap_source(&src, &E, 1, &one, err);
        if (s == WP_OK && pyramid)
            s = wp_source_build_pyramid(src, err);
        if (s == WP_OK)
            s = wp_envmap_render(src, dst, L, NULL, opt, part[k], &n[k], err);
        wp_source_destroy(src);
        wp_image_destroy(E);
    }
    for (int i = 0; i < n[0] && s == WP_OK; i++) {
        const wp_image *a = part[0][i], *b = part[1][i];
        s = like && like->channels == C
                ? wp_image_create_like(&out[i], like, a->width, a->height, err)
                : wp_image_create(&out[i], a->width, a->height, C, err);
        if (s != WP_OK)
            break;
        *count = i + 1;
        if ((s = wp_envmap_tag(out[i], dst->cls, L, err)) != WP_OK)
            break;
        for (int y = 0; y < a->height; y++)
            for (int x = 0; x < a->width; x++) {
                const float *p = wp_image_pixel(a, x, y), *q = wp_image_pixel(b, x, y);
                float *o = wp_image_pixel(out[i], x, y), w = p[C] + q[C];
                for (int c = 0; c < C; c++)
                    o[c] = w > 1e-6f ? (p[c] + q[c]) / w : 0;
            }
    }
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < 6; i++)
            wp_image_destroy(part[k][i]);
    if (s != WP_OK) {
        for (int i = 0; i < *count; i++) {
            wp_image_destroy(out[i]);
            out[i] = NULL;
        }
        *count = 0;
    }
    return s;
}
