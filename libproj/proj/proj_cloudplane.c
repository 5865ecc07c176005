/* proj_cloudplane.c — the sky projected onto a horizontal plane at a
 * cloud height: what the camera sees of a cloud layer, in metres.
 *
 * The plane is seen from below, as the sky photograph and the half cube
 * show the sky: north (+Z) at the top of the image and east (−X) on its
 * left, the camera under the image's centre. With h the height (metres)
 * and m the metres per pixel, the pixel position (x, y) is the point
 *
 *     X = (x − W/2) · m,   Z = (H/2 − y) · m   metres west and north
 *
 * of the camera, and its direction (X, h, Z) normalised, so only s = m / h
 * shapes the geometry (it is a gnomonic projection about the zenith, its
 * scale in metres). param[0] the height in metres (≤ 0: 1000), param[1]
 * the metres per pixel (≤ 0: 10 h / W, a square 10 h wide for a square
 * image: zenith angles to 78.7° at the edges' middles). The plane has
 * directions only above the horizon, and only the rectangle's are valid
 * (outside it a source would be clamped).
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

/* Plane units (of the height) per pixel. */
static double scale(const wp_proj *p)
{
    double h = p->param[0] > 0 ? p->param[0] : 1000;
    return p->param[1] > 0 ? p->param[1] / h : 10.0 / p->width;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    double s = scale(p);
    double X = (x - 0.5 * p->width) * s, Z = (0.5 * p->height - y) * s;
    double n = sqrt(X * X + 1 + Z * Z);
    d[0] = X / n;
    d[1] = 1 / n;
    d[2] = Z / n;
    if (J)
        /* ∂d/∂p = (I − d dᵀ) / n for p = (X, 1, Z); ∂p/∂x = s ex, ∂p/∂y = −s ez. */
        for (int c = 0; c < 3; c++) {
            J[c][0] = s * ((c == 0) - d[c] * d[0]) / n;
            J[c][1] = -s * ((c == 2) - d[c] * d[2]) / n;
        }
    return x >= 0 && x <= p->width && y >= 0 && y <= p->height;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    *plane = 0;
    if (!(d[1] > 0))
        return false;
    double s = scale(p), k = 1 / (d[1] * s);
    *x = 0.5 * p->width + d[0] * k;
    *y = 0.5 * p->height - d[2] * k;
    if (J) {
        J[0][0] = k;
        J[0][1] = -d[0] * k / d[1];
        J[0][2] = 0;
        J[1][0] = 0;
        J[1][1] = d[2] * k / d[1];
        J[1][2] = -k;
    }
    return *x >= 0 && *x <= p->width && *y >= 0 && *y <= p->height;
}

const wp_proj_class wp_proj_cloudplane = {
    .name = "cloudplane",
    .description = "the sky on a horizontal plane at a cloud height (metres per pixel)",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    /* The default square, half side a = 5 heights: 4 atan(a² / √(1 + 2a²)). */
    .solid_angle = 4 * 1.2925495040600994,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
