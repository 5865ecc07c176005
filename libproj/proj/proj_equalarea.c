/* proj_equalarea.c — Hall's equal-area cylindrical map: longitude against
 * the sine of latitude, so that every pixel covers the same solid angle.
 *
 * x as in the latitude-longitude map; y ∈ [0, H) runs from sin lat = 1 to
 * −1: sin lat = 1 − 2y/H. Past the top or bottom edge the map continues
 * over the pole (mirrored in y, half a turn in longitude).
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = 2 * size;
    *h = size;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    (void)plane;
    double H = p->height, flip = 1;
    if (y < 0 || y > H) { /* over a pole */
        y = y < 0 ? -y : 2 * H - y;
        x += 0.5 * p->width;
        flip = -1;
    }
    double lon = M_PI * (1.0 - 2.0 * x / p->width);
    double s = 1.0 - 2.0 * y / H;
    double c = sqrt(fmax(0.0, 1.0 - s * s));
    double sl = sin(lon), cl = cos(lon);
    d[0] = sl * c;
    d[1] = s;
    d[2] = cl * c;
    if (J) {
        double dlon = -2.0 * M_PI / p->width, ds = -2.0 / H * flip;
        double cc = fmax(c, 1e-9);
        J[0][0] = cl * c * dlon;
        J[1][0] = 0;
        J[2][0] = -sl * c * dlon;
        J[0][1] = -sl * s / cc * ds;
        J[1][1] = ds;
        J[2][1] = -cl * s / cc * ds;
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    double r2 = d[0] * d[0] + d[2] * d[2];
    double n2 = r2 + d[1] * d[1], n = sqrt(n2);
    double lon = (r2 == 0) ? 0 : atan2(d[0], d[2]);
    double s = d[1] / n;
    *plane = 0;
    *x = 0.5 * p->width * (1.0 - lon / M_PI);
    *y = 0.5 * p->height * (1.0 - s);
    if (*x >= p->width)
        *x -= p->width;
    if (J) {
        double rr = fmax(r2, n2 * 1e-12);
        double gx = -0.5 * p->width / M_PI, gy = -0.5 * p->height;
        double n3 = n2 * n;
        J[0][0] = gx * d[2] / rr;
        J[0][1] = 0;
        J[0][2] = gx * -d[0] / rr;
        J[1][0] = gy * (-d[0] * d[1] / n3);
        J[1][1] = gy * (r2 / n3);
        J[1][2] = gy * (-d[2] * d[1] / n3);
    }
    return true;
}

const wp_proj_class wp_proj_equalarea = {
    .name = "equalarea",
    .description = "Hall's equal-area cylindrical map (longitude, sine of latitude), 2:1",
    .planes = 1,
    .border = WP_BORDER_GEOMETRIC,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
