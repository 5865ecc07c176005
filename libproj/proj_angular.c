/* proj_angular.c — Debevec's angular map (the light-probe format): the
 * whole sphere in a disc, the radius proportional to the angle from the
 * centre direction: θ = π·r, r = 1 straight behind.
 *
 * The disc is centred in the image with the radius of half its shorter
 * side. Its centre is the front (+Z), the image's right is the world's
 * right (−X) and its top is up (+Y), so a probe and a cross made from the
 * same capture agree (Debevec's gallery states the same frame: image right
 * +x, up +y, centre the probe's forward direction). Outside the disc there
 * is no direction.
 */
#include "azimuthal.h"
#include "wp_proj.h"

#include <math.h>

static double theta(double r, double *dth)
{
    *dth = M_PI;
    return M_PI * r;
}

static double radius(double th, double *dr)
{
    *dr = 1.0 / M_PI;
    return th / M_PI;
}

static const wp__radial law = {theta, radius, 1.0};

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y,
                   double d[3], double J[3][2])
{
    (void)plane;
    double a, b, s, Jab[3][2];
    wp__disc_to_ab(p->width, p->height, x, y, &a, &b, &s);
    if (!wp__azimuthal_to_dir(&law, &wp__frame_front, a, b, d, J ? Jab : NULL))
        return false;
    if (J)
        for (int i = 0; i < 3; i++) {
            J[i][0] = Jab[i][0] * s;
            J[i][1] = -Jab[i][1] * s;
        }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane,
                     double *x, double *y, double J[2][3])
{
    double a, b, s, Jab[2][3];
    if (!wp__azimuthal_from_dir(&law, &wp__frame_front, d, &a, &b,
                                J ? Jab : NULL))
        return false;
    *plane = 0;
    wp__ab_to_disc(p->width, p->height, a, b, x, y, &s);
    if (J)
        for (int i = 0; i < 3; i++) {
            J[0][i] = Jab[0][i] * s;
            J[1][i] = -Jab[1][i] * s;
        }
    return true;
}

const wp_proj_class wp_proj_angular = {
    .name = "angular",
    .description = "Debevec's angular map (light probe): whole sphere in a disc, radius ∝ angle",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
