/* lonlat.h — PRIVATE to libproj: the geometry shared by every projection
 * defined by longitude and latitude (the half-equirectangular map,
 * Mercator, sinusoidal, Hammer, cylindrical, Pannini).
 *
 * Longitude and latitude are the latitude-longitude map's (wp_proj.h):
 * dir = (sin lon · cos lat, sin lat, cos lon · cos lat), longitude 0 the
 * front (+Z), +π/2 toward +X (the image's left). Each projection supplies
 * its plane ↔ (lon, lat) mappings with their 2 × 2 Jacobians; this file
 * does the directions and chains the Jacobians.
 */
#ifndef WP_LONLAT_H
#define WP_LONLAT_H

#include <stdbool.h>

struct wp_proj;

typedef struct wp__lonlat {
    /* (x, y) → (lon, lat); false: no direction. */
    bool (*to_ll)(const struct wp_proj *p, double x, double y, double *lon,
                  double *lat);
    /* (lon, lat), lon ∈ [−π, π] → (x, y); false: no position. */
    bool (*from_ll)(const struct wp_proj *p, double lon, double lat, double *x,
                    double *y);
    /* N = ∂(x, y)/∂(lon, lat) at (lon, lat): both Jacobians come from it
     * (to_dir's through its inverse), so a projection whose inverse is
     * awkward to differentiate (Hammer's) need not. */
    void (*jac)(const struct wp_proj *p, double lon, double lat, double N[2][2]);
} wp__lonlat;

/* to_dir and from_dir of a projection whose class's `law` is a
 * wp__lonlat. */
bool wp__lonlat_to_dir(const struct wp_proj *p, int plane, double x, double y,
                       double dir[3], double J[3][2]);
bool wp__lonlat_from_dir(const struct wp_proj *p, const double d[3], int *plane,
                         double *x, double *y, double J[2][3]);

#endif
