/* pyramid.c — mip pyramids of a source's planes, for the EWA filter.
 *
 * Each level halves the one above by area-weighted box reduction: a plane
 * of w texels becomes ⌈w/2⌉, coarse texel i covers the fine interval
 * [i·s, (i + 1)·s) with s = w / ⌈w/2⌉ ≤ 2, and is the mean of the fine
 * texels over it, each weighted by its overlap. For an even size this is
 * the 2 × 2 box; for an odd one a 3-tap kernel with fractional weights,
 * which keeps the mean of the plane exactly. Rows and columns are reduced
 * separably, down to 1 × 1; an even plane in one pass, in float.
 *
 * A level is the same projection at its own size (projections are
 * resolution-independent), so its borders are filled by source.c's
 * geometric fill with a projection of the level's size, after all planes
 * of the level exist: a cube face's border at every level comes from the
 * neighbouring faces at that level, a latlong's from across its seam and
 * poles (source.c does both with little geometry: row copies for the
 * latlong, a fit a run for the cube; test_ewa's borders() checks every
 * level's border against the per-texel geometry). Levels 1 and up get a border of
 * WP__EWA_BORDER texels, wider than any footprint ewa.c reads there
 * (or, at levels smaller than that, their own size: border_of);
 * level 0 is the source's own plane (its view's: a layout of pieces has
 * one per piece, source.c) with its border of WP__BORDER (ewa.c
 * reads a footprint that would need more from level 1), so the pyramid
 * costs no copy of the input, only a third of it for the levels.
 *
 * wp_source_plan_pyramid only sizes the levels; wp__pyramid_ensure builds
 * them, in order, when the engine is about to read one (resample.c bounds
 * the levels a row of footprints reads from their Jacobians). A 1:1
 * conversion then builds level 1 (read where level 0's border is too
 * narrow) and the few that the stretched rows near a latlong's poles
 * read, not the rest; the levels and their borders are the same as when
 * built in full, so the images are too (test_pyramid).
 */
#include "sampling/sampling.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

/* A level's border: WP__EWA_BORDER, or the level's larger side where
 * that is less. A footprint reaching further than a whole plane beyond
 * the plane (at a cube face, 72° off its axis) is a blur of a large part
 * of the sphere at a level of a few texels; ewa.c cuts it at the border
 * and normalises by the weights it read. The small levels' borders would
 * otherwise dwarf them: a 4-texel face with a 116-texel border is
 * 236² texels of geometric fill for 16 of image. */
static int border_of(int w, int h)
{
    int side = w > h ? w : h;
    return side < WP__EWA_BORDER ? side : WP__EWA_BORDER;
}

static inline float *px(const wp_plane *p, int x, int y)
{
    return p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride +
           (ptrdiff_t)x * p->channels;
}

/* Taps of coarse texel i: fine texels first … first + n − 1 with weights
 * w (summing to 1). At most 3 taps since s ≤ 2. */
static int taps(int fine, int coarse, int i, int *first, double w[3])
{
    double s = (double)fine / coarse;
    double a = i * s, b = (i + 1) * s;
    int k0 = (int)floor(a), k1 = (int)ceil(b) - 1;
    if (k1 >= fine)
        k1 = fine - 1;
    int n = 0;
    for (int k = k0; k <= k1 && n < 3; k++, n++) {
        double lo = fmax(a, k), hi = fmin(b, k + 1.0);
        w[n] = (hi - lo) / s;
    }
    *first = k0;
    return n;
}

typedef struct tap3 {
    int first, n;
    double w[3];
} tap3;

/* An even plane's reduction: each coarse texel the mean of its 2 × 2,
 * in float and one pass (the rows' sums in loops that vectorise). tmp
 * holds a fine row. */
static void reduce_even(const wp_plane *src, wp_plane *dst, float *tmp)
{
    int ch = src->channels;
    size_t n = (size_t)src->width * (size_t)ch;
    for (int j = 0; j < dst->height; j++) {
        const float *r0 = px(src, 0, 2 * j), *r1 = px(src, 0, 2 * j + 1);
        for (size_t e = 0; e < n; e++)
            tmp[e] = r0[e] + r1[e];
        float *o = px(dst, 0, j);
        for (int i = 0; i < dst->width; i++) {
            const float *t = tmp + (size_t)(2 * i) * (size_t)ch;
            for (int c = 0; c < ch; c++)
                o[(size_t)i * (size_t)ch + (size_t)c] = 0.25f * (t[c] + t[ch + c]);
        }
    }
}

/* dst (interior) = box reduction of src's interior. tmp holds
 * dst->width × src->height × channels floats, tx dst->width taps. */
static void reduce(const wp_plane *src, wp_plane *dst, float *tmp, tap3 *tx)
{
    int ch = src->channels, fw = src->width, fh = src->height;
    int cw = dst->width, chh = dst->height;
    if (fw == 2 * cw && fh == 2 * chh) {
        reduce_even(src, dst, tmp);
        return;
    }
    for (int i = 0; i < cw; i++)
        tx[i].n = taps(fw, cw, i, &tx[i].first, tx[i].w);
    for (int y = 0; y < fh; y++) {
        const float *row = px(src, 0, y);
        float *t = tmp + (size_t)y * (size_t)cw * (size_t)ch;
        for (int i = 0; i < cw; i++) {
            const tap3 *tp = &tx[i];
            const float *r = row + (size_t)tp->first * (size_t)ch;
            for (int c = 0; c < ch; c++) {
                double acc = 0;
                for (int k = 0; k < tp->n; k++)
                    acc += tp->w[k] * r[(size_t)k * (size_t)ch + (size_t)c];
                t[(size_t)i * (size_t)ch + (size_t)c] = (float)acc;
            }
        }
    }
    size_t rowlen = (size_t)cw * (size_t)ch;
    for (int j = 0; j < chh; j++) {
        tap3 ty;
        ty.n = taps(fh, chh, j, &ty.first, ty.w);
        float *o = px(dst, 0, j);
        const float *t0 = tmp + (size_t)ty.first * rowlen;
        for (size_t e = 0; e < rowlen; e++) {
            double acc = 0;
            for (int k = 0; k < ty.n; k++)
                acc += ty.w[k] * t0[(size_t)k * rowlen + e];
            o[e] = (float)acc;
        }
    }
}

/* Levels are built in order, each from the one above, under one lock
 * for every pyramid (building is rare; reading needs no lock): `built`
 * levels exist (level 0 always), published with release order so that a
 * reader that sees the count sees the planes. A failure is kept and
 * given to every later caller. */
static pthread_mutex_t build_lock = PTHREAD_MUTEX_INITIALIZER;

static wp_status build_level(const wp_source *src, wp__pyramid *pyr, int l, wp_error *err)
{
    int np = src->view_planes, ch = src->channels;
    int fw = pyr->width[l - 1], fh = pyr->height[l - 1];
    int cw = pyr->width[l], chh = pyr->height[l];
    size_t n;
    float *tmp = NULL;
    tap3 *tx = NULL;
    if (wp_size_mul3(&n, (size_t)cw, (size_t)fh, (size_t)ch) ||
        wp_size_mul(&n, n, sizeof(float)) || !(tmp = malloc(n)) ||
        !(tx = malloc(sizeof(tap3) * (size_t)cw))) {
        free(tmp);
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory for a pyramid");
    }
    (void)fw;
    wp_status s = WP_OK;
    for (int i = 0; i < np && s == WP_OK; i++) {
        s = wp__plane_alloc(&pyr->level[l][i], cw, chh, ch, border_of(cw, chh), err);
        if (s == WP_OK)
            reduce(l == 1 ? &src->vplane[i] : &pyr->level[l - 1][i], &pyr->level[l][i],
                   tmp, tx);
    }
    free(tmp);
    free(tx);
    if (s != WP_OK)
        return s;
    wp_proj lp = src->view;
    lp.width = cw;
    lp.height = chh;
    for (int i = 0; i < np; i++)
        wp__fill_border(&lp, pyr->level[l], i);
    return WP_OK;
}

wp_status wp__pyramid_ensure(const wp_source *src, int level, wp_error *err)
{
    wp__pyramid *pyr = src->pyramid;
    if (!pyr)
        return WP_OK;
    if (level > pyr->levels - 1)
        level = pyr->levels - 1;
    if (atomic_load_explicit(&pyr->built, memory_order_acquire) > level)
        return WP_OK;
    pthread_mutex_lock(&build_lock);
    wp_status s = pyr->failed;
    if (s != WP_OK)
        wp_error_set(err, s, "out of memory for a pyramid");
    int l = atomic_load_explicit(&pyr->built, memory_order_relaxed);
    for (; s == WP_OK && l <= level; l++) {
        s = build_level(src, pyr, l, err);
        if (s == WP_OK)
            atomic_store_explicit(&pyr->built, l + 1, memory_order_release);
        else
            pyr->failed = s;
    }
    pthread_mutex_unlock(&build_lock);
    return s;
}

int wp__pyramid_built(const wp_source *src)
{
    return src->pyramid ? atomic_load_explicit(&src->pyramid->built, memory_order_acquire)
                        : 1;
}

wp_status wp_source_plan_pyramid(wp_source *src, wp_error *err)
{
    if (src->pyramid || src->view_planes == 0)
        return WP_OK;
    wp__pyramid *pyr = calloc(1, sizeof *pyr);
    if (!pyr)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    int w = src->view.width, h = src->view.height;
    pyr->levels = 1;
    pyr->width[0] = w;
    pyr->height[0] = h;
    pyr->sx[0] = pyr->sy[0] = 1;
    while ((w > 1 || h > 1) && pyr->levels < WP__EWA_MAX_LEVELS) {
        int l = pyr->levels++;
        w = (w + 1) / 2;
        h = (h + 1) / 2;
        pyr->width[l] = w;
        pyr->height[l] = h;
        pyr->sx[l] = (double)w / src->view.width;
        pyr->sy[l] = (double)h / src->view.height;
    }
    atomic_init(&pyr->built, 1);
    pyr->failed = WP_OK;
    src->pyramid = pyr;
    return WP_OK;
}

wp_status wp_source_build_pyramid(wp_source *src, wp_error *err)
{
    bool planned = src->pyramid != NULL;
    wp_status s = wp_source_plan_pyramid(src, err);
    if (s == WP_OK && src->pyramid)
        s = wp__pyramid_ensure(src, src->pyramid->levels - 1, err);
    if (s != WP_OK && !planned && src->pyramid) {
        wp__pyramid_destroy(src->pyramid);
        src->pyramid = NULL;
    }
    return s;
}
