/* proj_mirrorball.c — a mirrored ball photographed from afar (an orthographic
 * view of a reflecting sphere): the whole sphere in a disc, a point at radius
 * r reflecting the direction at θ = 2·asin r from the centre direction (the
 * surface normal there makes θ/2 with the view), r = 1 straight behind.
 *
 * The disc is centred in the image with the radius of half its shorter
 * side. Its centre is the front (+Z), the image's right is the world's
 * right (−X) and its top is up (+Y), so a probe and a cross made from the
 * same capture agree. The centre of a photographed ball shows the camera
 * itself; the photographer's forward direction is at the rim. Outside the
 * disc there is no direction.
 */
#include "proj/azimuthal.h"
#include "wp_proj.h"

#include <math.h>

static double theta(double r, double *dth)
{
    if (r >= 1) {
        *dth = 1e9; /* the rim: every direction behind is squeezed into it */
        return M_PI;
    }
    *dth = 2.0 / sqrt(1.0 - r * r);
    return 2.0 * asin(r);
}

static double radius(double th, double *dr)
{
    *dr = 0.5 * cos(0.5 * th);
    return sin(0.5 * th);
}

static const wp__radial law = {theta, radius, 1.0};

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

const wp_proj_class wp_proj_mirrorball = {
    .name = "mirrorball",
    .description = "mirror ball: a reflecting sphere seen from afar, whole sphere in a disc",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = wp__disc_class_to_dir,
    .from_dir = wp__disc_class_from_dir,
    .law = &law,
};
