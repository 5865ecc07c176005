/* proj_octahedron_v360.c — FFmpeg v360's `octahedron`: the octahedral
 * map of proj_octahedral.c (Engelhardt & Dachsbacher) turned so that its
 * centre is the front (+Z) instead of the zenith, its right −X and its
 * top +Y, the back in the four corners — the framing v360 uses (derived
 * from its behaviour, checked pixel for pixel by tests/test_proj_ffmpeg.c).
 *
 * The turn is the rotation R taking (+X, +Y, +Z) to (−X, +Z, +Y): a half
 * turn about (0, 1, 1)/√2, its own inverse. dir = R·octahedral(x, y) with
 * ∂dir = R·∂octahedral, and back through R with ∂(x, y)/∂d = J·R.
 */
#include "wp_proj.h"

static void turn(const double a[3], double b[3])
{
    double t[3] = {-a[0], a[2], a[1]};
    b[0] = t[0], b[1] = t[1], b[2] = t[2];
}

static const wp_proj *as_octahedral(const wp_proj *p, wp_proj *q)
{
    *q = *p;
    q->cls = &wp_proj_octahedral;
    return q;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    wp_proj q;
    double e[3], K[3][2];
    if (!wp_proj_octahedral.to_dir(as_octahedral(p, &q), plane, x, y, e, J ? K : NULL))
        return false;
    turn(e, d);
    for (int k = 0; J && k < 2; k++) {
        double c[3] = {K[0][k], K[1][k], K[2][k]}, r[3];
        turn(c, r);
        J[0][k] = r[0], J[1][k] = r[1], J[2][k] = r[2];
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    wp_proj q;
    double e[3], K[2][3];
    turn(d, e);
    if (!wp_proj_octahedral.from_dir(as_octahedral(p, &q), e, plane, x, y, J ? K : NULL))
        return false;
    for (int a = 0; J && a < 2; a++)
        turn(K[a], J[a]); /* J·R: R is symmetric */
    return true;
}

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

const wp_proj_class wp_proj_octahedron_v360 = {
    .name = "octahedron-v360",
    .description = "v360's octahedron: the octahedral map with the front at its centre",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
