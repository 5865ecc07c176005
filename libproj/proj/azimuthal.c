/* azimuthal.c — directions around an axis from a disc (see azimuthal.h).
 *
 * Jacobians are analytic: with S(r) = sin θ / r the direction is
 * cos θ·axis + S·(a·right + b·up), and the inverse goes through the unit
 * direction n, θ = atan2(|p|, n·axis) with p the components along right
 * and up, then r(θ). Near the axis (r → 0) the limits S → θ'(0), S' → 0
 * are used.
 */
#include "proj/azimuthal.h"
#include "wp_proj.h"

#include <math.h>

const wp__frame wp__frame_front = {{0, 0, 1}, {-1, 0, 0}, {0, 1, 0}};

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

bool wp__azimuthal_to_dir(const wp__radial *law, const wp__frame *fr,
                          double a, double b, double dir[3], double J[3][2])
{
    double r = sqrt(a * a + b * b);
    if (r > law->rmax)
        return false;
    double dth;
    double th = law->theta(r, &dth);
    double st = sin(th), ct = cos(th);
    double S, Sp;
    if (r < 1e-7) {
        S = dth;
        Sp = 0;
    } else {
        S = st / r;
        Sp = (ct * dth * r - st) / (r * r);
    }
    for (int i = 0; i < 3; i++)
        dir[i] = ct * fr->axis[i] + S * (a * fr->right[i] + b * fr->up[i]);
    if (J) {
        double ar = r > 0 ? a / r : 0, br = r > 0 ? b / r : 0;
        for (int i = 0; i < 3; i++) {
            double side = a * fr->right[i] + b * fr->up[i];
            J[i][0] = -st * dth * ar * fr->axis[i] + Sp * ar * side + S * fr->right[i];
            J[i][1] = -st * dth * br * fr->axis[i] + Sp * br * side + S * fr->up[i];
        }
    }
    return true;
}

bool wp__azimuthal_from_dir(const wp__radial *law, const wp__frame *fr,
                            const double d[3], double *a, double *b,
                            double J[2][3])
{
    double len = sqrt(dot(d, d));
    if (len == 0)
        return false;
    double n[3] = {d[0] / len, d[1] / len, d[2] / len};
    double c = dot(n, fr->axis), px = dot(n, fr->right), py = dot(n, fr->up);
    double q = sqrt(px * px + py * py);
    double th = atan2(q, c);
    double drdth;
    double r = law->radius(th, &drdth);
    if (!(r >= 0) || r > law->rmax * (1 + 1e-12))
        return false;
    double g, gq;            /* g = r/q and its derivative in q along θ = q */
    double dgn[3];           /* ∂g/∂n */
    if (q < 1e-9) {
        g = drdth;
        gq = 0;
        for (int i = 0; i < 3; i++)
            dgn[i] = 0;
        if (c < 0) { /* straight behind: any point of the edge will do */
            px = 1, py = 0, q = 1, g = r;
        }
    } else {
        g = r / q;
        gq = 0;
        for (int i = 0; i < 3; i++) {
            double dq = (px * fr->right[i] + py * fr->up[i]) / q;
            double dthn = c * dq - q * fr->axis[i];
            dgn[i] = drdth * dthn / q - r / (q * q) * dq;
        }
    }
    (void)gq;
    *a = g * px;
    *b = g * py;
    if (J) {
        double Ja[3], Jb[3];
        for (int i = 0; i < 3; i++) {
            Ja[i] = dgn[i] * px + g * fr->right[i];
            Jb[i] = dgn[i] * py + g * fr->up[i];
        }
        /* Chain through n = d/|d|: ∂n/∂d = (I − n nᵀ)/|d|. */
        double ja = dot(Ja, n), jb = dot(Jb, n);
        for (int i = 0; i < 3; i++) {
            J[0][i] = (Ja[i] - ja * n[i]) / len;
            J[1][i] = (Jb[i] - jb * n[i]) / len;
        }
    }
    return true;
}

void wp__disc_to_ab(int w, int h, double x, double y, double *a, double *b,
                    double *scale)
{
    double R = 0.5 * (w < h ? w : h);
    *a = (x - 0.5 * w) / R;
    *b = (0.5 * h - y) / R;
    *scale = 1.0 / R;
}

void wp__ab_to_disc(int w, int h, double a, double b, double *x, double *y,
                    double *scale)
{
    double R = 0.5 * (w < h ? w : h);
    *x = 0.5 * w + a * R;
    *y = 0.5 * h - b * R;
    *scale = R;
}

bool wp__disc_to_dir(const wp__radial *law, const wp__frame *fr, const wp_proj *p,
                     double x, double y, double d[3], double J[3][2])
{
    double a, b, s, Jab[3][2];
    wp__disc_to_ab(p->width, p->height, x, y, &a, &b, &s);
    if (!wp__azimuthal_to_dir(law, fr, a, b, d, J ? Jab : NULL))
        return false;
    if (J)
        for (int i = 0; i < 3; i++) {
            J[i][0] = Jab[i][0] * s;
            J[i][1] = -Jab[i][1] * s;
        }
    return true;
}

bool wp__disc_from_dir(const wp__radial *law, const wp__frame *fr, const wp_proj *p,
                       const double d[3], double *x, double *y, double J[2][3])
{
    double a, b, s, Jab[2][3];
    if (!wp__azimuthal_from_dir(law, fr, d, &a, &b, J ? Jab : NULL))
        return false;
    wp__ab_to_disc(p->width, p->height, a, b, x, y, &s);
    if (J)
        for (int i = 0; i < 3; i++) {
            J[0][i] = Jab[0][i] * s;
            J[1][i] = -Jab[1][i] * s;
        }
    return true;
}

bool wp__disc_class_to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                           double J[3][2])
{
    (void)plane;
    return wp__disc_to_dir(p->cls->law, &wp__frame_front, p, x, y, d, J);
}

bool wp__disc_class_from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                             double *y, double J[2][3])
{
    *plane = 0;
    return wp__disc_from_dir(p->cls->law, &wp__frame_front, p, d, x, y, J);
}
