/* lonlat.c — directions from longitude and latitude (see lonlat.h).
 *
 * ∂dir/∂lon = (cl·cp, 0, −sl·cp), ∂dir/∂lat = (−sl·sp, cp, −cl·sp); the
 * inverse's ∂lon/∂d = (d_z, 0, −d_x)/r² and ∂lat/∂d = (−d_x·d_y/r, r,
 * −d_z·d_y/r)/|d|² with r = √(d_x² + d_z²), each chained with the
 * projection's 2 × 2 Jacobian N = ∂(x, y)/∂(lon, lat), to_dir's with N⁻¹.
 * Near the poles ∂lon/∂d grows without bound; r is bounded below at a
 * tenth of a pixel's latitude (as in the latitude-longitude map) so
 * footprints stay finite.
 */
#include "proj/lonlat.h"
#include "wp_proj.h"

#include <math.h>

bool wp__lonlat_to_dir(const wp_proj *p, int plane, double x, double y, double d[3],
                       double J[3][2])
{
    (void)plane;
    const wp__lonlat *law = p->cls->law;
    double lon, lat;
    if (!law->to_ll(p, x, y, &lon, &lat))
        return false;
    double sl = sin(lon), cl = cos(lon), sp = sin(lat), cp = cos(lat);
    d[0] = sl * cp;
    d[1] = sp;
    d[2] = cl * cp;
    if (J) {
        double N[2][2];
        law->jac(p, lon, lat, N);
        double det = N[0][0] * N[1][1] - N[0][1] * N[1][0];
        if (!(fabs(det) > 0))
            return false;
        const double M[2][2] = {{N[1][1] / det, -N[0][1] / det},
                                {-N[1][0] / det, N[0][0] / det}};
        const double dl[3] = {cl * cp, 0, -sl * cp}, dp[3] = {-sl * sp, cp, -cl * sp};
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 2; k++)
                J[i][k] = dl[i] * M[0][k] + dp[i] * M[1][k];
    }
    return true;
}

bool wp__lonlat_from_dir(const wp_proj *p, const double d[3], int *plane, double *x,
                         double *y, double J[2][3])
{
    const wp__lonlat *law = p->cls->law;
    double r2 = d[0] * d[0] + d[2] * d[2], r = sqrt(r2), n2 = r2 + d[1] * d[1];
    if (n2 == 0)
        return false;
    double lon = r > 0 ? atan2(d[0], d[2]) : 0, lat = atan2(d[1], r);
    *plane = 0;
    if (!law->from_ll(p, lon, lat, x, y))
        return false;
    if (J) {
        double N[2][2];
        law->jac(p, lon, lat, N);
        double lo = sqrt(n2) * M_PI / (10.0 * p->height), rr = fmax(r, lo);
        const double gl[3] = {d[2] / (rr * rr), 0, -d[0] / (rr * rr)};
        const double gp[3] = {-d[0] * d[1] / (rr * n2), r / n2, -d[2] * d[1] / (rr * n2)};
        for (int a = 0; a < 2; a++)
            for (int i = 0; i < 3; i++)
                J[a][i] = N[a][0] * gl[i] + N[a][1] * gp[i];
    }
    return true;
}
