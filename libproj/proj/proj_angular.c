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
#include "proj/azimuthal.h"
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

const wp_proj_class wp_proj_angular = {
    .name = "angular",
    .description = "Debevec's angular map (light probe): whole sphere in a disc, radius ∝ angle",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = wp__disc_class_to_dir,
    .from_dir = wp__disc_class_from_dir,
    .law = &law,
};
