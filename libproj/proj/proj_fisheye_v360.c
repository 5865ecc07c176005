/* proj_fisheye_v360.c — FFmpeg v360's fisheye framings (`fisheye`,
 * `equisolid`, `og`), as its documentation and behaviour define them:
 * the lens looks at the front (+Z), the image's right is −X and its up
 * +Y (a photograph taken facing the front), and the field is an ellipse
 * filling the frame, its horizontal and vertical fields of view given
 * apart (v360's h_fov, v_fov; default 180° each). Our sky lenses
 * (proj_fisheye_*.c, wp_fisheye.h) instead look at the zenith with a
 * circle of their own; these keep v360's meaning for its names.
 *
 * With u = 2x/W − 1, v = 2y/H − 1 (down), the point (a, b) = (u·Sx, v·Sy)
 * of the lens plane lies at r = √(a² + b²) from the axis and shows the
 * direction at angle θ = L⁻¹(r) from it:
 *
 *     fisheye (equidistant)  r = θ/(π/2),   S = fov/180
 *     equisolid              r = sin(θ/2),  S = sin(fov/4)
 *     og (orthographic)      r = sin θ,     S = sin(min(fov, 180°)/2)
 *
 *     dir = (−sin θ · a/r, −sin θ · b/r, cos θ)
 *
 * Only the ellipse u² + v² ≤ 1 (the field) has directions; v360 also
 * fills the fisheye's corners beyond it. param[0] the horizontal field in
 * degrees, param[1] the vertical one (≤ 0: 180). Both Jacobians are
 * analytic; near the axis they take their limits.
 */
#include "wp_proj.h"

#include <math.h>

typedef struct law {
    double (*theta)(double r, double *dth); /* θ(r), dθ/dr */
    double (*radius)(double th, double *dr); /* r(θ), dr/dθ */
    double (*scale)(double fov_rad);         /* S for a field */
    double max_theta;
} law;

static double th_equidistant(double r, double *d) { *d = M_PI_2; return r * M_PI_2; }
static double r_equidistant(double t, double *d) { *d = 1 / M_PI_2; return t / M_PI_2; }
static double s_equidistant(double f) { return f / M_PI; }
static double th_equisolid(double r, double *d)
{
    *d = 2 / sqrt(fmax(1e-300, 1 - r * r));
    return 2 * asin(fmin(1, r));
}
static double r_equisolid(double t, double *d) { *d = 0.5 * cos(0.5 * t); return sin(0.5 * t); }
static double s_equisolid(double f) { return sin(0.25 * f); }
static double th_ortho(double r, double *d)
{
    *d = 1 / sqrt(fmax(1e-300, 1 - r * r));
    return asin(fmin(1, r));
}
static double r_ortho(double t, double *d) { *d = cos(t); return sin(t); }
static double s_ortho(double f) { return sin(0.5 * fmin(f, M_PI)); }

static const law laws[] = {
    {th_equidistant, r_equidistant, s_equidistant, M_PI},
    {th_equisolid, r_equisolid, s_equisolid, M_PI},
    {th_ortho, r_ortho, s_ortho, M_PI_2},
};

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static void scales(const wp_proj *p, double *sx, double *sy)
{
    const law *L = p->cls->law;
    double h = p->param[0] > 0 ? fmin(p->param[0], 360) : 180;
    double v = p->param[1] > 0 ? fmin(p->param[1], 360) : 180;
    *sx = L->scale(h * M_PI / 180);
    *sy = L->scale(v * M_PI / 180);
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    const law *L = p->cls->law;
    double u = 2 * x / p->width - 1, v = 2 * y / p->height - 1;
    if (!(u * u + v * v <= 1))
        return false;
    double sx, sy;
    scales(p, &sx, &sy);
    double a = u * sx, b = v * sy, r = hypot(a, b), dth;
    double th = L->theta(r, &dth), st = sin(th), ct = cos(th);
    double f = r > 1e-12 ? st / r : dth;
    d[0] = -f * a;
    d[1] = -f * b;
    d[2] = ct;
    if (J) {
        double ka = 2 * sx / p->width, kb = 2 * sy / p->height;
        double fr = 0, za = 0, zb = 0; /* f'(r)/r, ∂cos θ/∂a, ∂cos θ/∂b */
        if (r > 1e-12) {
            fr = (ct * dth * r - st) / (r * r * r);
            za = -st * dth * a / r;
            zb = -st * dth * b / r;
        }
        J[0][0] = -(f + a * a * fr) * ka;
        J[0][1] = -a * b * fr * kb;
        J[1][0] = -a * b * fr * ka;
        J[1][1] = -(f + b * b * fr) * kb;
        J[2][0] = za * ka;
        J[2][1] = zb * kb;
    }
    return true;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    const law *L = p->cls->law;
    double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], n = sqrt(n2);
    double rho = hypot(d[0], d[1]), th = atan2(rho, d[2]);
    if (!(n > 0) || th > L->max_theta + 1e-12 || (rho == 0 && d[2] < 0))
        return false;
    double sx, sy, dr;
    scales(p, &sx, &sy);
    double r = L->radius(th, &dr);
    bool axis = rho < 1e-9 * n;
    double F = axis ? dr / n : r / rho; /* a = −F·d_x, b = −F·d_y */
    double a = -F * d[0], b = -F * d[1], u = a / sx, v = b / sy;
    if (!(u * u + v * v <= 1 + 1e-12))
        return false;
    *plane = 0;
    *x = 0.5 * p->width * (1 + u);
    *y = 0.5 * p->height * (1 + v);
    if (J) {
        double kx = 0.5 * p->width / sx, ky = 0.5 * p->height / sy, gF[3] = {0, 0, 0};
        if (!axis) {
            const double gth[3] = {d[0] * d[2] / (rho * n2), d[1] * d[2] / (rho * n2),
                                   -rho / n2};
            const double grho[3] = {d[0] / rho, d[1] / rho, 0};
            for (int i = 0; i < 3; i++)
                gF[i] = dr * gth[i] / rho - r * grho[i] / (rho * rho);
        }
        for (int i = 0; i < 3; i++) {
            J[0][i] = -kx * (d[0] * gF[i] + (i == 0 ? F : 0));
            J[1][i] = -ky * (d[1] * gF[i] + (i == 1 ? F : 0));
        }
    }
    return true;
}

#define V360_LENS(var, name_, law_, desc)                                      \
    const wp_proj_class var = {                                               \
        .name = name_,                                                         \
        .description = desc,                                                   \
        .planes = 1,                                                           \
        .border = WP_BORDER_CLAMP,                                             \
        .solid_angle = 2 * M_PI, /* at the default 180° */                     \
        .default_size = default_size,                                          \
        .to_dir = to_dir,                                                      \
        .from_dir = from_dir,                                                  \
        .law = &laws[law_],                                                    \
    }

V360_LENS(wp_proj_fisheye_v360, "fisheye-v360", 0,
          "v360's fisheye: equidistant, looking at the front, the field filling the frame");
V360_LENS(wp_proj_equisolid_v360, "equisolid-v360", 1,
          "v360's equisolid: looking at the front, the field filling the frame");
V360_LENS(wp_proj_orthographic_v360, "orthographic-v360", 2,
          "v360's og: orthographic, looking at the front, the field filling the frame");
