/* source.c — inputs prepared for sampling: padded planes.
 *
 * Each plane is copied into a buffer with a border of WP__BORDER pixels on
 * every side, unless its image already has that much room around it (as
 * images read from files do): then the source takes the image's pixels
 * over and fills its border in the image's room, which saves a copy of the input
 * (for a large panorama, a tenth of a conversion's time and a third of its
 * memory). A geometric border is filled from the sphere itself: the
 * direction of each border pixel's centre (the projection extended past the
 * edge) is projected back into the input, which finds the neighbouring
 * cube face or the pixel across a latitude-longitude map's pole or seam,
 * and is read there with bilinear interpolation (a run of pixels at a time,
 * through the projections' row forms). Two projections skip most of
 * that geometry: a latitude-longitude map's directions land on texel
 * centres (copy_run), so its border is copies of its rows; a cube face's
 * border rows beyond one edge are lines that the neighbouring face sees
 * as lines, their positions a ratio of affine functions fitted to five
 * directions a run (cube_run, fit_run). Both give the geometric fill's
 * values (test_ewa compares every level's border with it). Other
 * projections repeat their edge pixels. Filters then never test bounds
 * or know of seams.
 *
 * A one-plane layout of several maps side by side (EAC's faces, the
 * barrels' strips and caps, tsp's faces: wp_proj_class.pieces) would
 * have filters and mip levels read across the seams between its pieces,
 * so the source also splits it (split): one plane per piece, the piece's
 * own pixels copied, the rest of the plane and its border filled from
 * the sphere through the pieces' projection (each plane its piece's map
 * continued), reading only the pieces' own pixels (`known`). The engine
 * samples those planes (src->view); the layout's plane stays for the
 * callers that read the file as it is. The same fill serves every level of a mip pyramid
 * (pyramid.c): projections are resolution-independent, so a level is the
 * projection at its size. This file calls no filter: the filters read its
 * planes, and the single samples that choose among them are resample.c's.
 */
#include "core/fastmath.h"
#include "sampling/sampling.h"
#include "core/pages.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { RUN = 256 }; /* border texels a pass */

static inline const float *px(const wp_plane *p, int x, int y)
{
    return p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride +
           (ptrdiff_t)x * p->channels;
}

/* The texels of each plane that a fill may read: [x0, x1) × [y0, y1),
 * the plane's interior, or for the pieces of a layout (wp_source_create)
 * the piece's own pixels, before the rest of its plane is filled. */
typedef struct known {
    int x0[6], x1[6], y0[6], y1[6];
} known;

static void known_all(const wp_plane planes[], int n, known *k)
{
    for (int i = 0; i < n; i++) {
        k->x0[i] = k->y0[i] = 0;
        k->x1[i] = planes[i].width;
        k->y1[i] = planes[i].height;
    }
}

/* The bilinear reads of a run, in two passes. taps_row finds each read's
 * texels and weights, in a loop over the run that vectorises: a position
 * (x, y) of plane sp reads texels xa, xb of rows ya, yb with weights tx,
 * ty (of xb and yb), clamped to that plane's known texels; a position
 * within 1e-6 texel of a texel's centre is that texel (tx = ty = 0: a
 * copy). */
typedef struct taps {
    int xa[RUN], xb[RUN], ya[RUN], yb[RUN];
    float tx[RUN], ty[RUN];
} taps;

static inline int clampi(int v, int lo, int hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

WP__ROW_CLONES static void taps_row(int n, const double *sx, const double *sy,
                                    const int *sp, const known *k, taps *t)
{
    for (int i = 0; i < n; i++) {
        double fx = sx[i] - 0.5, fy = sy[i] - 0.5, x0d = floor(fx), y0d = floor(fy);
        float tx = (float)(fx - x0d), ty = (float)(fy - y0d);
        int x0 = (int)x0d, y0 = (int)y0d;
        bool snx = tx < 1e-6f || tx > 1 - 1e-6f, sny = ty < 1e-6f || ty > 1 - 1e-6f;
        x0 += snx && tx > 0.5f;
        y0 += sny && ty > 0.5f;
        t->tx[i] = snx ? 0 : tx;
        t->ty[i] = sny ? 0 : ty;
        int x1 = x0 + 1, y1 = y0 + 1, q = sp[i];
        int lx = k->x0[q], hx = k->x1[q] - 1, ly = k->y0[q], hy = k->y1[q] - 1;
        t->xa[i] = clampi(x0, lx, hx);
        t->xb[i] = clampi(x1, lx, hx);
        t->ya[i] = clampi(y0, ly, hy);
        t->yb[i] = clampi(y1, ly, hy);
    }
}

/* n border texels from dst on: texel i is plane sp[i] read with taps i
 * where ok[i], else the nearest known texel (kn) of row y, columns from
 * x0 on, of plane p. Inlined with constant channel counts by fill_run. */
static inline void read_run(const wp_plane planes[], const wp_plane *p, const int kn[4],
                            int y, int x0, int n, const int *sp, const taps *t,
                            const unsigned char *ok, float *dst, int ch)
{
    int cy = clampi(y, kn[2], kn[3] - 1);
    for (int i = 0; i < n; i++, dst += ch) {
        if (!ok[i]) {
            int cx = clampi(x0 + i, kn[0], kn[1] - 1);
            const float *s = px(p, cx, cy);
            for (int c = 0; c < ch; c++)
                dst[c] = s[c];
            continue;
        }
        const wp_plane *q = &planes[sp[i]];
        float tx = t->tx[i], ty = t->ty[i];
        ptrdiff_t xa = (ptrdiff_t)t->xa[i] * ch, xb = (ptrdiff_t)t->xb[i] * ch;
        const float *ra = q->origin + (ptrdiff_t)t->ya[i] * (ptrdiff_t)q->stride;
        const float *p00 = ra + xa;
        if (tx == 0 && ty == 0) {
            for (int c = 0; c < ch; c++)
                dst[c] = p00[c];
            continue;
        }
        const float *rb = q->origin + (ptrdiff_t)t->yb[i] * (ptrdiff_t)q->stride;
        const float *p10 = ra + xb, *p01 = rb + xa, *p11 = rb + xb;
        float w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty,
              w11 = tx * ty;
        for (int c = 0; c < ch; c++)
            dst[c] = w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c];
    }
}

/* n border texels of row y of plane pl, columns from a on: texel i read
 * at (sx[i], sy[i]) of plane sp[i] where ok[i], else the clamped texel of
 * its own plane (sx, sy finite everywhere). */
static void read_at(wp_plane planes[], const known *k, int pl, int y, int a, int n,
                    const int *sp, const double *sx, const double *sy,
                    const unsigned char *ok)
{
    wp_plane *p = &planes[pl];
    int ch = p->channels, kn[4] = {k->x0[pl], k->x1[pl], k->y0[pl], k->y1[pl]};
    taps t;
    taps_row(n, sx, sy, sp, k, &t);
    float *dst = p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride + (ptrdiff_t)a * ch;
    switch (ch) { /* constant counts, so that the texel loops unroll */
    case 1: read_run(planes, p, kn, y, a, n, sp, &t, ok, dst, 1); break;
    case 3: read_run(planes, p, kn, y, a, n, sp, &t, ok, dst, 3); break;
    case 4: read_run(planes, p, kn, y, a, n, sp, &t, ok, dst, 4); break;
    default: read_run(planes, p, kn, y, a, n, sp, &t, ok, dst, ch); break;
    }
}

/* The border pixels of row y in [x0, x1), filled a run at a time through
 * the projections' row forms. */
static void fill_run(const wp_proj *proj, wp_plane planes[], const known *k, int pl,
                     int y, int x0, int x1)
{
    double dx[RUN], dy[RUN], dz[RUN], sx[RUN], sy[RUN];
    int sp[RUN];
    unsigned char ok[RUN], ok2[RUN];
    bool geometric = proj->cls->border != WP_BORDER_CLAMP;
    for (int a = x0; a < x1; a += RUN) {
        int n = x1 - a < RUN ? x1 - a : RUN;
        if (geometric) {
            wp_proj_to_dir_row(proj, pl, a + 0.5, 1.0, y + 0.5, n, dx, dy, dz, ok, NULL);
            wp_proj_from_dir_row(proj, n, dx, dy, dz, sp, sx, sy, ok2, NULL);
            for (int i = 0; i < n; i++) {
                ok[i] = ok[i] && ok2[i];
                sx[i] = ok[i] ? sx[i] : 0.5; /* finite for taps_row */
                sy[i] = ok[i] ? sy[i] : 0.5;
            }
        } else {
            memset(ok, 0, (size_t)n);
            for (int i = 0; i < n; i++) {
                sp[i] = pl;
                sx[i] = sy[i] = 0.5;
            }
        }
        read_at(planes, k, pl, y, a, n, sp, sx, sy, ok);
    }
}

/* A cube face's border row, [a, a + m) of row y, whose texels all lie
 * beyond the same edge of the face (see cube_run), through a fit: the
 * texels' centres are points of a line in the face's plane, which the
 * neighbouring face, another gnomonic view, sees as a line, its positions
 * (X, Y) = (A + B·t) / (1 + E·t) along it (a ratio of affine functions of
 * t, with one denominator: the line's component along that face's axis).
 * Directions at t = 0, 1, 2 (the run's first, middle and last centre) fit
 * A, B and E; those at t = ½ and 3⁄2 check the fit, to 1e-9 texel, and all
 * five that one plane holds the run. False, with nothing written, where
 * they do not. */
static bool fit_run(const wp_proj *proj, wp_plane planes[], const known *kn, int pl,
                    int y, int a, int m)
{
    double dx[5], dy[5], dz[5], X[5], Y[5];
    int sp[RUN];
    unsigned char ok[RUN], ok2[5];
    wp_proj_to_dir_row(proj, pl, a + 0.5, (m - 1) / 4.0, y + 0.5, 5, dx, dy, dz, ok, NULL);
    wp_proj_from_dir_row(proj, 5, dx, dy, dz, sp, X, Y, ok2, NULL);
    for (int k = 0; k < 5; k++)
        if (!ok[k] || !ok2[k] || sp[k] != sp[0])
            return false;
    /* E from the coordinate that varies more along the run. */
    const double *U = fabs(X[4] - X[0]) >= fabs(Y[4] - Y[0]) ? X : Y;
    if (U[2] == U[4])
        return false;
    double e = (U[0] + U[4] - 2 * U[2]) / (2 * (U[2] - U[4]));
    double ax = X[0], bx = 0.5 * (X[4] * (1 + 2 * e) - X[0]);
    double ay = Y[0], by = 0.5 * (Y[4] * (1 + 2 * e) - Y[0]);
    for (int k = 1; k < 5; k += 2) {
        double t = 0.5 * k, r = 1 / (1 + e * t);
        if (!(fabs((ax + bx * t) * r - X[k]) < 1e-9 && fabs((ay + by * t) * r - Y[k]) < 1e-9))
            return false;
    }
    double sx[RUN], sy[RUN], dt = 2.0 / (m - 1);
    for (int i = 0; i < RUN; i++)
        sp[i] = sp[0];
    memset(ok, 1, RUN);
    for (int c = 0; c < m; c += RUN) {
        int n = m - c < RUN ? m - c : RUN;
        for (int i = 0; i < n; i++) {
            double t = (c + i) * dt, r = 1 / (1 + e * t);
            sx[i] = (ax + bx * t) * r;
            sy[i] = (ay + by * t) * r;
        }
        read_at(planes, kn, pl, y, a + c, n, sp, sx, sy, ok);
    }
    return true;
}

/* How far texel x lies beyond the edges of [0, n), in half texels. */
static inline int excess(int x, int n)
{
    return x < 0 ? -2 * x - 1 : (x >= n ? 2 * (x - n) + 1 : 0);
}

/* Row y of a cube face's border, [x0, x1). A border texel's direction
 * lies on the neighbouring face beyond the edge it is farther beyond, and
 * a run of them beyond the same edge is filled through fit_run, with no
 * geometry per texel. The diagonals (equally far beyond two edges: which
 * face holds them is the projection's tie rule), runs too short to fit
 * and any that fit_run refuses take the geometry. */
static void cube_run(const wp_proj *proj, wp_plane planes[], const known *k, int pl,
                     int y, int x0, int x1)
{
    enum { FIT_MIN = 8 };
    int n = planes[pl].width, ey = excess(y, n);
    for (int a = x0; a < x1;) {
        int side = (excess(a, n) > ey) - (excess(a, n) < ey), b = a + 1;
        while (b < x1 && (excess(b, n) > ey) - (excess(b, n) < ey) == side)
            b++;
        if (side == 0 || b - a < FIT_MIN || !fit_run(proj, planes, k, pl, y, a, b - a))
            fill_run(proj, planes, k, pl, y, a, b);
        a = b;
    }
}

static inline int wrap(int a, int m)
{
    int r = a % m;
    return r < 0 ? r + m : r;
}

/* Row y of a latitude-longitude map's border, columns [x0, x1), from
 * its interior texels, with no geometry. The map continues past its left
 * and right edges around the seam (period w in x) and past its top or
 * bottom edge over the pole: row −1 − y (or 2h − 1 − y), half a turn in
 * longitude on (period 2h in y). That is where the geometric fill's
 * directions land, within the arctangent's error (far under the 1e-6
 * texel that read_clamped snaps), so these are its values: copies of
 * texels, or over the pole of an odd width, whose half turn falls between
 * two texels, their mean, as read_clamped computes it (weights ½, ½, 0,
 * 0). There the mean also wraps around the seam, where the geometric
 * read would clamp to one of its two texels. */
static void copy_run(wp_plane *p, int y, int x0, int x1)
{
    int w = p->width, h = p->height, ch = p->channels;
    int sy = wrap(y, 2 * h), shift = 0;
    if (sy >= h) {
        sy = 2 * h - 1 - sy;
        shift = (w + 1) / 2;
    }
    const float *row = px(p, 0, sy);
    float *dst = p->origin + (ptrdiff_t)y * (ptrdiff_t)p->stride;
    if (shift && w % 2) {
        for (int x = x0; x < x1; x++) {
            const float *a = row + (ptrdiff_t)wrap(x + shift - 1, w) * ch;
            const float *b = row + (ptrdiff_t)wrap(x + shift, w) * ch;
            float *o = dst + (ptrdiff_t)x * ch;
            for (int c = 0; c < ch; c++)
                o[c] = 0.5f * a[c] + 0.5f * b[c];
        }
        return;
    }
    for (int x = x0; x < x1;) {
        int s = wrap(x + shift, w), n = w - s < x1 - x ? w - s : x1 - x;
        memcpy(dst + (ptrdiff_t)x * ch, row + (ptrdiff_t)s * ch,
               sizeof(float) * (size_t)n * (size_t)ch);
        x += n;
    }
}

static void border_run(const wp_proj *proj, wp_plane planes[], const known *k, int pl,
                       int y, int x0, int x1)
{
    switch (proj->cls->border) {
    case WP_BORDER_WRAP_POLES: copy_run(&planes[pl], y, x0, x1); break;
    case WP_BORDER_CUBE_FACES: cube_run(proj, planes, k, pl, y, x0, x1); break;
    default: fill_run(proj, planes, k, pl, y, x0, x1); break;
    }
}

/* Everything of plane pl, border included, outside its known texels. */
static void fill_unknown(const wp_proj *proj, wp_plane planes[], const known *k, int pl)
{
    wp_plane *p = &planes[pl];
    int b = p->border, w = p->width, h = p->height;
    int x0 = k->x0[pl], x1 = k->x1[pl], y0 = k->y0[pl], y1 = k->y1[pl];
    for (int y = -b; y < h + b; y++) {
        if (y < y0 || y >= y1) {
            border_run(proj, planes, k, pl, y, -b, w + b);
        } else {
            border_run(proj, planes, k, pl, y, -b, x0);
            border_run(proj, planes, k, pl, y, x1, w + b);
        }
    }
}

void wp__fill_border(const wp_proj *proj, wp_plane planes[], int pl)
{
    known k;
    known_all(planes, proj->cls->planes, &k);
    fill_unknown(proj, planes, &k, pl);
}

wp_status wp__plane_alloc(wp_plane *p, int width, int height, int channels,
                          int border, wp_error *err)
{
    memset(p, 0, sizeof *p);
    size_t pw = (size_t)width + 2 * (size_t)border;
    size_t ph = (size_t)height + 2 * (size_t)border;
    size_t n;
    if (wp_size_mul3(&n, pw, ph, (size_t)channels) ||
        wp_size_mul(&n, n, sizeof(float)) || !(p->mem = malloc(n)))
        return wp_error_set(err, WP_ERR_INTERNAL,
                            "out of memory for a %zu×%zu input plane", pw, ph);
    /* Filled on one thread (a pyramid level, its borders twice its
     * interior at the first levels): huge pages spare it a page fault each
     * 4 KiB, which cost more than the fill (see image.c). */
    wp__advise_huge(p->mem, n);
    p->width = width;
    p->height = height;
    p->channels = channels;
    p->border = border;
    p->stride = pw * (size_t)channels;
    p->origin = p->mem + (size_t)border * p->stride + (size_t)border * (size_t)channels;
    return WP_OK;
}

/* The pixels of plane pl's known box that are not its piece's own (the
 * pieces' from_dir gives their centres to another piece), filled from
 * the sphere, a run of them at a time. */
static void refill_shaped(const wp_proj *q, wp_plane planes[], const known *k, int pl)
{
    double dx[RUN], dy[RUN], dz[RUN], sx[RUN], sy[RUN];
    int sp[RUN];
    unsigned char ok[RUN], ok2[RUN];
    for (int y = k->y0[pl]; y < k->y1[pl]; y++)
        for (int a = k->x0[pl]; a < k->x1[pl]; a += RUN) {
            int n = k->x1[pl] - a < RUN ? k->x1[pl] - a : RUN;
            wp_proj_to_dir_row(q, pl, a + 0.5, 1.0, y + 0.5, n, dx, dy, dz, ok, NULL);
            wp_proj_from_dir_row(q, n, dx, dy, dz, sp, sx, sy, ok2, NULL);
            for (int i = 0; i < n;) {
                if (!ok[i] || !ok2[i] || sp[i] == pl) {
                    i++;
                    continue;
                }
                int e = i + 1;
                while (e < n && ok[e] && ok2[e] && sp[e] != pl)
                    e++;
                fill_run(q, planes, k, pl, y, a + i, a + e);
                i = e;
            }
        }
}

/* A layout of pieces (wp_proj_class.pieces) as one plane per piece: the
 * piece's own pixels copied from the layout, the rest of its plane and
 * its border filled from the sphere through the pieces' projection,
 * reading only the pieces' own pixels. The layout's plane stays, for the
 * callers that read the file as it is (spherical harmonics, texel lists). */
static wp_status split(wp_source *src, wp_error *err)
{
    wp_piece pc[6];
    wp_proj q;
    src->proj.cls->pieces(&src->proj, &q, pc);
    int n = q.cls->planes, ch = src->channels;
    const wp_plane *f = &src->plane[0];
    known k;
    for (int i = 0; i < n; i++) {
        wp_status s = wp__plane_alloc(&src->piece[i], q.width, q.height, ch, WP__BORDER, err);
        if (s != WP_OK)
            return s;
        k.x0[i] = k.y0[i] = 0;
        k.x1[i] = pc[i].w;
        k.y1[i] = pc[i].h;
        for (int y = 0; y < pc[i].h; y++)
            memcpy(src->piece[i].origin + (size_t)y * src->piece[i].stride,
                   px(f, pc[i].dx, pc[i].dy + y), sizeof(float) * (size_t)pc[i].w * (size_t)ch);
    }
    /* A shaped piece's box holds pixels of its neighbours, refilled
     * twice: the first pass reads the boxes as copied (the neighbours'
     * pixels where a read straddles an edge between pieces), the second
     * the first's values, far closer to the pieces' own maps there. */
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i < n; i++)
            if (pc[i].shaped)
                refill_shaped(&q, src->piece, &k, i);
    for (int i = 0; i < n; i++)
        fill_unknown(&q, src->piece, &k, i);
    src->view = q;
    src->view_planes = n;
    src->vplane = src->piece;
    return WP_OK;
}

wp_status wp_source_create(wp_source **out, const wp_proj *proj,
                           wp_image *const images[], wp_error *err)
{
    *out = NULL;
    int planes = proj->cls->planes, ch = images[0]->channels;
    for (int i = 0; i < planes; i++) {
        if (images[i]->width != proj->width || images[i]->height != proj->height)
            return wp_error_set(err, WP_ERR_INTERNAL,
                                "plane %d is %d×%d, the projection expects %d×%d",
                                i, images[i]->width, images[i]->height,
                                proj->width, proj->height);
        if (images[i]->channels != ch)
            return wp_error_set(err, WP_ERR_DATA,
                                "planes have %d and %d channels", ch,
                                images[i]->channels);
    }
    wp_source *src = calloc(1, sizeof *src);
    if (!src)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    src->proj = *proj;
    src->planes = planes;
    src->channels = ch;
    for (int i = 0; i < planes; i++) {
        wp_plane *p = &src->plane[i];
        const wp_image *im = images[i];
        if (im->border >= WP__BORDER && im->mem) { /* see wp_source_create */
            *p = (wp_plane){.width = im->width, .height = im->height,
                            .channels = ch, .border = WP__BORDER,
                            .stride = im->stride, .origin = im->data,
                            .mem = im->mem};
            continue;
        }
        wp_status s = wp__plane_alloc(p, proj->width, proj->height, ch,
                                      WP__BORDER, err);
        if (s != WP_OK) {
            for (int k = 0; k < i; k++) /* nothing was taken over yet */
                if (src->plane[k].mem == images[k]->mem)
                    src->plane[k].mem = NULL;
            wp_source_destroy(src);
            return s;
        }
        for (int y = 0; y < p->height; y++)
            memcpy(p->origin + (size_t)y * p->stride,
                   wp_image_pixel(images[i], 0, y),
                   sizeof(float) * (size_t)p->width * (size_t)ch);
    }
    for (int i = 0; i < planes; i++) {
        if (src->plane[i].mem && src->plane[i].mem == images[i]->mem)
            images[i]->mem = NULL; /* the source owns these pixels now */
        wp__fill_border(&src->proj, src->plane, i);
    }
    src->view = src->proj;
    src->view_planes = planes;
    src->vplane = src->plane;
    if (proj->cls->pieces) {
        wp_status s = split(src, err);
        if (s != WP_OK) {
            wp_source_destroy(src);
            return s;
        }
    }
    *out = src;
    return WP_OK;
}

wp_status wp_source_create_fn(wp_source **out, int channels, wp_direction_fn fn,
                              const void *user, wp_error *err)
{
    *out = NULL;
    if (channels <= 0 || channels > WP_MAX_CHANNELS)
        return wp_error_set(err, WP_ERR_INTERNAL, "bad channel count %d",
                            channels);
    wp_source *src = calloc(1, sizeof *src);
    if (!src)
        return wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
    src->channels = channels;
    src->fn = fn;
    src->fn_user = user;
    *out = src;
    return WP_OK;
}

void wp__pyramid_destroy(wp__pyramid *pyr)
{
    if (!pyr)
        return;
    for (int l = 1; l < pyr->levels; l++)
        for (int i = 0; i < 6; i++)
            free(pyr->level[l][i].mem);
    free(pyr);
}

void wp_source_destroy(wp_source *src)
{
    if (!src)
        return;
    for (int i = 0; i < 6; i++) {
        free(src->plane[i].mem);
        free(src->piece[i].mem);
    }
    wp__pyramid_destroy(src->pyramid);
    free(src);
}
