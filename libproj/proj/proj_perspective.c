/* proj_perspective.c — FFmpeg v360's `perspective` output, which is not
 * its `flat` (the pinhole camera, proj_persp.c): the world as a globe
 * seen from outside, the vertical (tilted) perspective of cartography
 * (Snyder, "Map Projections — A Working Manual", 1987, §23) in the form
 * v360 evaluates it (its source and documentation are the definition
 * followed: v360 accepts it only as an output; here it converts both
 * ways). With u = 2x/W − 1, v = 2y/H − 1, t = √(u² + v²) ≤ 1 and the
 * viewer's distance h = 1 + P (P v360's v_fov, default 180):
 *
 *     sin z = (h − √(1 − t²)) / (h/t + t/h) = h·t·(h − √(1 − t²)) / (h² + t²)
 *
 * is the sine of the angle z from the front (+Z, at the centre), and the
 * image direction is the direction from the centre (+X to the left, up
 * at the top):
 *
 *     dir = (−σ·u, −σ·v, √(1 − σ²t²)),  σ = sin z / t = h(h − √(1 − t²))/(h² + t²)
 *
 * Outside the disc t ≤ 1 there is no direction; the disc's rim shows
 * z = asin(h²/(h² + 1)) (89.98° at the default). The inverse solves sin z
 * for t (monotonic on [0, 1]) by bisection and Newton's steps; both
 * Jacobians are analytic, through dt/d(sin z) = 1/(d(sin z)/dt).
 * param[0] is P (≤ 0: 180).
 */
#include "wp_proj.h"

#include <math.h>

static void default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

static double dist(const wp_proj *p)
{
    return 1 + (p->param[0] > 0 ? p->param[0] : 180);
}

/* σ(τ) for τ = t², with dσ/dτ. */
static double sigma(double h, double tau, double *ds)
{
    double c = sqrt(fmax(0, 1 - tau)), D = h * h + tau;
    double s = h * (h - c) / D;
    if (ds)
        *ds = h * (0.5 / fmax(c, 1e-300) * D - (h - c)) / (D * D);
    return s;
}

static bool to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                   double J[3][2])
{
    (void)plane;
    double u = 2 * x / p->width - 1, v = 2 * y / p->height - 1, tau = u * u + v * v;
    if (!(tau <= 1))
        return false;
    double h = dist(p), sp, s = sigma(h, tau, J ? &sp : NULL);
    double z2 = 1 - s * s * tau;
    if (!(z2 >= 0))
        return false;
    double cz = sqrt(z2);
    d[0] = -s * u;
    d[1] = -s * v;
    d[2] = cz;
    if (J) {
        double kx = 2.0 / p->width, ky = 2.0 / p->height;
        double dz = -(2 * s * sp * tau + s * s) / (2 * fmax(cz, 1e-300));
        J[0][0] = -(s + 2 * u * u * sp) * kx;
        J[0][1] = -2 * u * v * sp * ky;
        J[1][0] = -2 * u * v * sp * kx;
        J[1][1] = -(s + 2 * v * v * sp) * ky;
        J[2][0] = dz * 2 * u * kx;
        J[2][1] = dz * 2 * v * ky;
    }
    return true;
}

/* sin z at t and its derivative. */
static double sinz(double h, double t, double *dsdt)
{
    double sp, s = sigma(h, t * t, &sp);
    *dsdt = s + 2 * t * t * sp;
    return t * s;
}

static bool from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                     double *y, double J[2][3])
{
    double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], n = sqrt(n2);
    double rho = hypot(d[0], d[1]), h = dist(p), s = rho / n;
    if (!(n > 0) || d[2] < 0 || s > h * h / (h * h + 1))
        return false;
    /* t with sin z(t) = s: bisection to a few bits, then Newton. */
    double lo = 0, hi = 1, t = 0, ds = 0;
    for (int i = 0; i < 24; i++) {
        t = 0.5 * (lo + hi);
        if (sinz(h, t, &ds) < s)
            lo = t;
        else
            hi = t;
    }
    t = 0.5 * (lo + hi);
    for (int i = 0; i < 4 && t < 1; i++) {
        double f = sinz(h, t, &ds) - s;
        if (!(ds > 0))
            break;
        t = fmin(1, fmax(0, t - f / ds));
    }
    sinz(h, t, &ds);
    double u, v, s0 = sigma(h, 0, NULL);
    bool axis = rho < 1e-9 * n;
    if (axis) {
        u = -d[0] / (s0 * n);
        v = -d[1] / (s0 * n);
    } else {
        u = -t * d[0] / rho;
        v = -t * d[1] / rho;
    }
    *plane = 0;
    *x = 0.5 * p->width * (1 + u);
    *y = 0.5 * p->height * (1 + v);
    if (J) {
        double kx = 0.5 * p->width, ky = 0.5 * p->height;
        if (axis) {
            for (int i = 0; i < 3; i++) {
                J[0][i] = i == 0 ? -kx / (s0 * n) : 0;
                J[1][i] = i == 1 ? -ky / (s0 * n) : 0;
            }
        } else {
            /* u = −t(s)·d_x/ρ with s = ρ/|d|. */
            double tp = ds > 0 ? 1 / ds : 0, gr[3] = {d[0] / rho, d[1] / rho, 0}, gs[3];
            for (int i = 0; i < 3; i++)
                gs[i] = gr[i] / n - rho * d[i] / (n2 * n);
            for (int i = 0; i < 3; i++) {
                double ex = i == 0, ey = i == 1;
                J[0][i] = -kx * (tp * gs[i] * d[0] / rho + t * (ex / rho - d[0] * gr[i] / (rho * rho)));
                J[1][i] = -ky * (tp * gs[i] * d[1] / rho + t * (ey / rho - d[1] * gr[i] / (rho * rho)));
            }
        }
    }
    return true;
}

const wp_proj_class wp_proj_perspective = {
    .name = "perspective",
    .description = "v360's perspective: the world as a globe seen from outside, front at the centre",
    .planes = 1,
    .border = WP_BORDER_CLAMP,
    .solid_angle = 6.234093801876965, /* 2π(1 − cos z) at the rim, P = 180 */
    .default_size = default_size,
    .to_dir = to_dir,
    .from_dir = from_dir,
};
