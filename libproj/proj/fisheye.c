/* fisheye.c — the geometry every lens shares (see fisheye.h).
 *
 * Pixel (x, y) is (a, b) = (x − cx, cy − y) pixels from the circle's centre
 * at radius ρ. The lens law gives θ(ρ), and the point (a, b)·θ/ρ of the
 * "angular disc" (radius = angle from the axis) goes to azimuthal.c with
 * the identity law and the sky frame: axis +Y, image up at azimuth
 * `north` (from +Z through −X), right = up × axis rotated into place so
 * that right × up = −axis (seen from inside). The 2 × 2 Jacobian of
 * (a, b) → (a, b)·s(ρ), s = θ/ρ, is s·I + (s'/ρ)·(a, b)ᵀ(a, b); near the
 * centre s → θ'(0) and s' → 0. The inverse does the same with t = ρ/θ.
 * A lens with an affine part (wp__lens.affine: unequal focal lengths,
 * OCamCalib's c, d, e) maps the pixel offset through M⁻¹ first, and its
 * Jacobians are chained through M.
 */
#include "proj/fisheye.h"

#include "proj/azimuthal.h"

#include <math.h>
#include <string.h>

static double ident(double r, double *d)
{
    *d = 1;
    return r;
}

static const wp__radial angular_disc = {ident, ident, M_PI};

typedef struct geom {
    double cx, cy, R, k, thmax;
    double M[2][2], Mi[2][2]; /* pixel offset = M · radial plane */
    wp__frame fr;
} geom;

static void resolve(const wp__lens *lens, const wp_proj *p, geom *G)
{
    const double *q = p->param;
    if (q[WP_FISHEYE_RADIUS] > 0) {
        G->cx = q[WP_FISHEYE_CX];
        G->cy = q[WP_FISHEYE_CY];
        G->R = q[WP_FISHEYE_RADIUS];
    } else {
        G->cx = 0.5 * p->width;
        G->cy = 0.5 * p->height;
        G->R = 0.5 * (p->width < p->height ? p->width : p->height);
    }
    double fov = q[WP_FISHEYE_FOV] > 0 ? q[WP_FISHEYE_FOV] : 180;
    if (fov > lens->max_fov)
        fov = lens->max_fov;
    G->thmax = fov * M_PI / 360;
    double dg, gmax = lens->g(p, G->thmax, &dg);
    if (lens->absolute && q[WP_FISHEYE_NCOEF] > 0)
        G->R = gmax;
    G->k = G->R / gmax;
    double n = q[WP_FISHEYE_NORTH] * M_PI / 180, c = cos(n), s = sin(n);
    wp__frame fr = {{0, 1, 0}, {c, 0, s}, {-s, 0, c}};
    G->fr = fr;
    double M[2][2] = {{1, 0}, {0, 1}};
    if (lens->affine)
        lens->affine(p, M);
    double det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
    memcpy(G->M, M, sizeof M);
    G->Mi[0][0] = M[1][1] / det, G->Mi[0][1] = -M[0][1] / det;
    G->Mi[1][0] = -M[1][0] / det, G->Mi[1][1] = M[0][0] / det;
}

bool wp__fisheye_to_dir(const wp__lens *lens, const wp_proj *p, double x,
                        double y, double d[3], double J[3][2])
{
    geom G;
    resolve(lens, p, &G);
    double pa = x - G.cx, pb = G.cy - y;
    double a = G.Mi[0][0] * pa + G.Mi[0][1] * pb, b = G.Mi[1][0] * pa + G.Mi[1][1] * pb;
    double rho = hypot(a, b);
    if (rho > G.R * (1 + 1e-12))
        return false;
    double dthu, th = lens->ginv(p, rho / G.k, &dthu);
    if (!(th >= 0) || th > G.thmax * (1 + 1e-9))
        return false;
    double dth = dthu / G.k, s, q;
    if (rho > 1e-9 * G.R) {
        s = th / rho;
        q = (dth * rho - th) / (rho * rho * rho);
    } else {
        s = dth;
        q = 0;
    }
    double Jab[3][2];
    if (!wp__azimuthal_to_dir(&angular_disc, &G.fr, s * a, s * b, d,
                              J ? Jab : NULL))
        return false;
    if (J) {
        /* d(disc)/d(a, b), then (a, b) = Mi·(x − cx, cy − y). */
        double M00 = s + q * a * a, M01 = q * a * b, M11 = s + q * b * b;
        for (int i = 0; i < 3; i++) {
            double da = Jab[i][0] * M00 + Jab[i][1] * M01;
            double db = Jab[i][0] * M01 + Jab[i][1] * M11;
            J[i][0] = da * G.Mi[0][0] + db * G.Mi[1][0];
            J[i][1] = -(da * G.Mi[0][1] + db * G.Mi[1][1]);
        }
    }
    return true;
}

bool wp__fisheye_from_dir(const wp__lens *lens, const wp_proj *p,
                          const double d[3], int *plane, double *x, double *y,
                          double J[2][3])
{
    geom G;
    resolve(lens, p, &G);
    double ap, bp, Jab[2][3];
    if (!wp__azimuthal_from_dir(&angular_disc, &G.fr, d, &ap, &bp,
                                J ? Jab : NULL))
        return false;
    double th = hypot(ap, bp);
    if (th > G.thmax * (1 + 1e-9))
        return false;
    double dg, rho = G.k * lens->g(p, th, &dg), drho = G.k * dg, t, q;
    if (th > 1e-12) {
        t = rho / th;
        q = (drho * th - rho) / (th * th * th);
    } else {
        lens->g(p, 0, &dg);
        t = G.k * dg;
        q = 0;
    }
    *plane = 0;
    double a = t * ap, b = t * bp;
    *x = G.cx + G.M[0][0] * a + G.M[0][1] * b;
    *y = G.cy - (G.M[1][0] * a + G.M[1][1] * b);
    if (J) {
        double M00 = t + q * ap * ap, M01 = q * ap * bp, M11 = t + q * bp * bp;
        for (int i = 0; i < 3; i++) {
            double da = M00 * Jab[0][i] + M01 * Jab[1][i];
            double db = M01 * Jab[0][i] + M11 * Jab[1][i];
            J[0][i] = G.M[0][0] * da + G.M[0][1] * db;
            J[1][i] = -(G.M[1][0] * da + G.M[1][1] * db);
        }
    }
    return true;
}

void wp__fisheye_default_size(int size, int *w, int *h)
{
    *w = size;
    *h = size;
}

bool wp_fisheye_is(const wp_proj_class *cls)
{
    return wp__fisheye_lens(cls) != NULL;
}

wp_status wp_fisheye_set(wp_proj *p, const wp_fisheye *f, wp_error *err)
{
    const wp__lens *lens = wp__fisheye_lens(p->cls);
    if (!lens)
        return wp_error_set(err, WP_ERR_INTERNAL, "%s is not a fisheye lens",
                            p->cls->name);
    double fov = f->fov > 0 ? f->fov : 180;
    if (!(fov >= 1 && fov <= lens->max_fov))
        return wp_error_set(err, WP_ERR_USAGE,
                            "a %s lens has a field of view from 1° to %g°, not %g°",
                            p->cls->name, lens->max_fov, fov);
    if (!(f->radius <= 0 || isfinite(f->radius)) || !isfinite(f->cx) ||
        !isfinite(f->cy) || !isfinite(f->north))
        return wp_error_set(err, WP_ERR_USAGE, "fisheye parameters must be finite");
    if (f->ncoef < 0 || f->ncoef > WP_FISHEYE_MAX_COEF)
        return wp_error_set(err, WP_ERR_USAGE, "a lens polynomial has 1 to %d coefficients",
                            WP_FISHEYE_MAX_COEF);
    double *q = p->param;
    q[WP_FISHEYE_CX] = f->cx;
    q[WP_FISHEYE_CY] = f->cy;
    q[WP_FISHEYE_RADIUS] = f->radius > 0 ? f->radius : 0;
    q[WP_FISHEYE_FOV] = fov;
    q[WP_FISHEYE_NORTH] = f->north;
    q[WP_FISHEYE_NCOEF] = f->ncoef;
    for (int i = 0; i < WP_FISHEYE_MAX_COEF; i++)
        q[WP_FISHEYE_COEF + i] = i < f->ncoef ? f->coef[i] : 0;
    if (lens->absolute && f->ncoef > 0) {
        /* The law must be invertible: ρ increasing over the field. */
        double thmax = fov * M_PI / 360, prev = 0;
        for (int i = 1; i <= 512; i++) {
            double dg, g = lens->g(p, thmax * i / 512, &dg);
            if (!(dg > 0) || !(g > prev))
                return wp_error_set(err, WP_ERR_USAGE,
                                    "the lens polynomial must grow over the whole "
                                    "field (it does not at %.1f°)",
                                    fov / 2 * i / 512);
            prev = g;
        }
    }
    return WP_OK;
}

void wp_fisheye_get(const wp_proj *p, wp_fisheye *f)
{
    const wp__lens *lens = wp__fisheye_lens(p->cls);
    geom G;
    resolve(lens, p, &G);
    f->cx = G.cx;
    f->cy = G.cy;
    f->radius = G.R;
    f->fov = G.thmax * 360 / M_PI;
    f->north = p->param[WP_FISHEYE_NORTH];
    f->ncoef = (int)p->param[WP_FISHEYE_NCOEF];
    for (int i = 0; i < WP_FISHEYE_MAX_COEF; i++)
        f->coef[i] = p->param[WP_FISHEYE_COEF + i];
}

bool wp__fisheye_class_to_dir(const wp_proj *p, int plane, double x, double y,
                              double d[3], double J[3][2])
{
    (void)plane;
    return wp__fisheye_to_dir(p->cls->law, p, x, y, d, J);
}

bool wp__fisheye_class_from_dir(const wp_proj *p, const double d[3], int *plane,
                                double *x, double *y, double J[2][3])
{
    return wp__fisheye_from_dir(p->cls->law, p, d, plane, x, y, J);
}

const wp__lens *wp__fisheye_lens(const wp_proj_class *cls)
{
    return cls->to_dir == wp__fisheye_class_to_dir ? cls->law : NULL;
}
