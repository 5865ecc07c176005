/* sun.c — where the sun is: NREL's Solar Position Algorithm (Reda &
 * Andreas, "Solar Position Algorithm for Solar Radiation Applications",
 * NREL/TP-560-34302, 2003, revised 2008; Solar Energy 76, 2004), quoted
 * at ±0.0003° from the year −2000 to 6000. See wp_sun_position in
 * wp_fisheye.h.
 *
 * The steps are the paper's: the Julian day of the UT instant and the
 * ephemeris day (ΔT); the Earth's heliocentric longitude, latitude and
 * radius from the truncated VSOP87 series of its Table A4.2; the
 * nutation in longitude and obliquity from the 63 terms of Table A4.3
 * and the mean obliquity (Laskar's polynomial); the aberration; the
 * apparent sidereal time at Greenwich; the sun's geocentric right
 * ascension and declination; the observer's local hour angle; the
 * parallax for the site's latitude and elevation (topocentric position);
 * the refraction (Bennett's formula scaled by pressure and temperature,
 * applied only above the horizon's depression by the sun's radius and
 * the refraction at the horizon); then the zenith angle and the azimuth
 * from north through east. The tables below are the paper's, in its
 * units (10⁻⁸ rad for the series, 0.0001″ for the nutation).
 */
#include "wp_fisheye.h"

#include <math.h>

/* L: 64, 34, 20, 7, 3, 1 terms per power of JME */
static const int l_count[] = {64, 34, 20, 7, 3, 1};
static const double l_terms[][3] = {
    {175347046, 0, 0}, {3341656, 4.6692568, 6283.07585}, {34894, 4.6261, 12566.1517},
    {3497, 2.7441, 5753.3849}, {3418, 2.8289, 3.5231}, {3136, 3.6277, 77713.7715},
    {2676, 4.4181, 7860.4194}, {2343, 6.1352, 3930.2097}, {1324, 0.7425, 11506.7698},
    {1273, 2.0371, 529.691}, {1199, 1.1096, 1577.3435}, {990, 5.233, 5884.927},
    {902, 2.045, 26.298}, {857, 3.508, 398.149}, {780, 1.179, 5223.694},
    {753, 2.533, 5507.553}, {505, 4.583, 18849.228}, {492, 4.205, 775.523},
    {357, 2.92, 0.067}, {317, 5.849, 11790.629}, {284, 1.899, 796.298},
    {271, 0.315, 10977.079}, {243, 0.345, 5486.778}, {206, 4.806, 2544.314},
    {205, 1.869, 5573.143}, {202, 2.458, 6069.777}, {156, 0.833, 213.299},
    {132, 3.411, 2942.463}, {126, 1.083, 20.775}, {115, 0.645, 0.98}, {103, 0.636, 4694.003},
    {102, 0.976, 15720.839}, {102, 4.267, 7.114}, {99, 6.21, 2146.17}, {98, 0.68, 155.42},
    {86, 5.98, 161000.69}, {85, 1.3, 6275.96}, {85, 3.67, 71430.7}, {80, 1.81, 17260.15},
    {79, 3.04, 12036.46}, {75, 1.76, 5088.63}, {74, 3.5, 3154.69}, {74, 4.68, 801.82},
    {70, 0.83, 9437.76}, {62, 3.98, 8827.39}, {61, 1.82, 7084.9}, {57, 2.78, 6286.6},
    {56, 4.39, 14143.5}, {56, 3.47, 6279.55}, {52, 0.19, 12139.55}, {52, 1.33, 1748.02},
    {51, 0.28, 5856.48}, {49, 0.49, 1194.45}, {41, 5.37, 8429.24}, {41, 2.4, 19651.05},
    {39, 6.17, 10447.39}, {37, 6.04, 10213.29}, {37, 2.57, 1059.38}, {36, 1.71, 2352.87},
    {36, 1.78, 6812.77}, {33, 0.59, 17789.85}, {30, 0.44, 83996.85}, {30, 2.74, 1349.87},
    {25, 3.16, 4690.48}, {628331966747, 0, 0}, {206059, 2.678235, 6283.07585},
    {4303, 2.6351, 12566.1517}, {425, 1.59, 3.523}, {119, 5.796, 26.298},
    {109, 2.966, 1577.344}, {93, 2.59, 18849.23}, {72, 1.14, 529.69}, {68, 1.87, 398.15},
    {67, 4.41, 5507.55}, {59, 2.89, 5223.69}, {56, 2.17, 155.42}, {45, 0.4, 796.3},
    {36, 0.47, 775.52}, {29, 2.65, 7.11}, {21, 5.34, 0.98}, {19, 1.85, 5486.78},
    {19, 4.97, 213.3}, {17, 2.99, 6275.96}, {16, 0.03, 2544.31}, {16, 1.43, 2146.17},
    {15, 1.21, 10977.08}, {12, 2.83, 1748.02}, {12, 3.26, 5088.63}, {12, 5.27, 1194.45},
    {12, 2.08, 4694}, {11, 0.77, 553.57}, {10, 1.3, 6286.6}, {10, 4.24, 1349.87},
    {9, 2.7, 242.73}, {9, 5.64, 951.72}, {8, 5.3, 2352.87}, {6, 2.65, 9437.76},
    {6, 4.67, 4690.48}, {52919, 0, 0}, {8720, 1.0721, 6283.0758}, {309, 0.867, 12566.152},
    {27, 0.05, 3.52}, {16, 5.19, 26.3}, {16, 3.68, 155.42}, {10, 0.76, 18849.23},
    {9, 2.06, 77713.77}, {7, 0.83, 775.52}, {5, 4.66, 1577.34}, {4, 1.03, 7.11},
    {4, 3.44, 5573.14}, {3, 5.14, 796.3}, {3, 6.05, 5507.55}, {3, 1.19, 242.73},
    {3, 6.12, 529.69}, {3, 0.31, 398.15}, {3, 2.28, 553.57}, {2, 4.38, 5223.69},
    {2, 3.75, 0.98}, {289, 5.844, 6283.076}, {35, 0, 0}, {17, 5.49, 12566.15},
    {3, 5.2, 155.42}, {1, 4.72, 3.52}, {1, 5.3, 18849.23}, {1, 5.97, 242.73}, {114, 3.142, 0},
    {8, 4.13, 6283.08}, {1, 3.84, 12566.15}, {1, 3.14, 0},
};
/* B: 5, 2 terms per power of JME */
static const int b_count[] = {5, 2};
static const double b_terms[][3] = {
    {280, 3.199, 84334.662}, {102, 5.422, 5507.553}, {80, 3.88, 5223.69}, {44, 3.7, 2352.87},
    {32, 4, 1577.34}, {9, 3.9, 5507.55}, {6, 1.73, 5223.69},
};
/* R: 40, 10, 6, 2, 1 terms per power of JME */
static const int r_count[] = {40, 10, 6, 2, 1};
static const double r_terms[][3] = {
    {100013989, 0, 0}, {1670700, 3.0984635, 6283.07585}, {13956, 3.05525, 12566.1517},
    {3084, 5.1985, 77713.7715}, {1628, 1.1739, 5753.3849}, {1576, 2.8469, 7860.4194},
    {925, 5.453, 11506.77}, {542, 4.564, 3930.21}, {472, 3.661, 5884.927},
    {346, 0.964, 5507.553}, {329, 5.9, 5223.694}, {307, 0.299, 5573.143},
    {243, 4.273, 11790.629}, {212, 5.847, 1577.344}, {186, 5.022, 10977.079},
    {175, 3.012, 18849.228}, {110, 5.055, 5486.778}, {98, 0.89, 6069.78},
    {86, 5.69, 15720.84}, {86, 1.27, 161000.69}, {65, 0.27, 17260.15}, {63, 0.92, 529.69},
    {57, 2.01, 83996.85}, {56, 5.24, 71430.7}, {49, 3.25, 2544.31}, {47, 2.58, 775.52},
    {45, 5.54, 9437.76}, {43, 6.01, 6275.96}, {39, 5.36, 4694}, {38, 2.39, 8827.39},
    {37, 0.83, 19651.05}, {37, 4.9, 12139.55}, {36, 1.67, 12036.46}, {35, 1.84, 2942.46},
    {33, 0.24, 7084.9}, {32, 0.18, 5088.63}, {32, 1.78, 398.15}, {28, 1.21, 6286.6},
    {28, 1.9, 6279.55}, {26, 4.59, 10447.39}, {103019, 1.10749, 6283.07585},
    {1721, 1.0644, 12566.1517}, {702, 3.142, 0}, {32, 1.02, 18849.23}, {31, 2.84, 5507.55},
    {25, 1.32, 5223.69}, {18, 1.42, 1577.34}, {10, 5.91, 10977.08}, {9, 1.42, 6275.96},
    {9, 0.27, 5486.78}, {4359, 5.7846, 6283.0758}, {124, 5.579, 12566.152}, {12, 3.14, 0},
    {9, 3.63, 77713.77}, {6, 1.87, 5573.14}, {3, 5.47, 18849.23}, {145, 4.273, 6283.076},
    {7, 3.92, 12566.15}, {4, 2.56, 6283.08},
};
/* Nutation: the multiples of X0 … X4 and a, b, c, d (0.0001″) per term. */
static const signed char nut_y[63][5] = {
    {0, 0, 0, 0, 1}, {-2, 0, 0, 2, 2}, {0, 0, 0, 2, 2}, {0, 0, 0, 0, 2}, {0, 1, 0, 0, 0},
    {0, 0, 1, 0, 0}, {-2, 1, 0, 2, 2}, {0, 0, 0, 2, 1}, {0, 0, 1, 2, 2}, {-2, -1, 0, 2, 2},
    {-2, 0, 1, 0, 0}, {-2, 0, 0, 2, 1}, {0, 0, -1, 2, 2}, {2, 0, 0, 0, 0}, {0, 0, 1, 0, 1},
    {2, 0, -1, 2, 2}, {0, 0, -1, 0, 1}, {0, 0, 1, 2, 1}, {-2, 0, 2, 0, 0}, {0, 0, -2, 2, 1},
    {2, 0, 0, 2, 2}, {0, 0, 2, 2, 2}, {0, 0, 2, 0, 0}, {-2, 0, 1, 2, 2}, {0, 0, 0, 2, 0},
    {-2, 0, 0, 2, 0}, {0, 0, -1, 2, 1}, {0, 2, 0, 0, 0}, {2, 0, -1, 0, 1}, {-2, 2, 0, 2, 2},
    {0, 1, 0, 0, 1}, {-2, 0, 1, 0, 1}, {0, -1, 0, 0, 1}, {0, 0, 2, -2, 0}, {2, 0, -1, 2, 1},
    {2, 0, 1, 2, 2}, {0, 1, 0, 2, 2}, {-2, 1, 1, 0, 0}, {0, -1, 0, 2, 2}, {2, 0, 0, 2, 1},
    {2, 0, 1, 0, 0}, {-2, 0, 2, 2, 2}, {-2, 0, 1, 2, 1}, {2, 0, -2, 0, 1}, {2, 0, 0, 0, 1},
    {0, -1, 1, 0, 0}, {-2, -1, 0, 2, 1}, {-2, 0, 0, 0, 1}, {0, 0, 2, 2, 1}, {-2, 0, 2, 0, 1},
    {-2, 1, 0, 2, 1}, {0, 0, 1, -2, 0}, {-1, 0, 1, 0, 0}, {-2, 1, 0, 0, 0}, {1, 0, 0, 0, 0},
    {0, 0, 1, 2, 0}, {0, 0, -2, 2, 2}, {-1, -1, 1, 0, 0}, {0, 1, 1, 0, 0}, {0, -1, 1, 2, 2},
    {2, -1, -1, 2, 2}, {0, 0, 3, 2, 2}, {2, -1, 0, 2, 2},
};
static const double nut_pe[63][4] = {
    {-171996, -174.2, 92025, 8.9}, {-13187, -1.6, 5736, -3.1}, {-2274, -0.2, 977, -0.5},
    {2062, 0.2, -895, 0.5}, {1426, -3.4, 54, -0.1}, {712, 0.1, -7, 0}, {-517, 1.2, 224, -0.6},
    {-386, -0.4, 200, 0}, {-301, 0, 129, -0.1}, {217, -0.5, -95, 0.3}, {-158, 0, 0, 0},
    {129, 0.1, -70, 0}, {123, 0, -53, 0}, {63, 0, 0, 0}, {63, 0.1, -33, 0}, {-59, 0, 26, 0},
    {-58, -0.1, 32, 0}, {-51, 0, 27, 0}, {48, 0, 0, 0}, {46, 0, -24, 0}, {-38, 0, 16, 0},
    {-31, 0, 13, 0}, {29, 0, 0, 0}, {29, 0, -12, 0}, {26, 0, 0, 0}, {-22, 0, 0, 0},
    {21, 0, -10, 0}, {17, -0.1, 0, 0}, {16, 0, -8, 0}, {-16, 0.1, 7, 0}, {-15, 0, 9, 0},
    {-13, 0, 7, 0}, {-12, 0, 6, 0}, {11, 0, 0, 0}, {-10, 0, 5, 0}, {-8, 0, 3, 0},
    {7, 0, -3, 0}, {-7, 0, 0, 0}, {-7, 0, 3, 0}, {-7, 0, 3, 0}, {6, 0, 0, 0}, {6, 0, -3, 0},
    {6, 0, -3, 0}, {-6, 0, 3, 0}, {-6, 0, 3, 0}, {5, 0, 0, 0}, {-5, 0, 3, 0}, {-5, 0, 3, 0},
    {-5, 0, 3, 0}, {4, 0, 0, 0}, {4, 0, 0, 0}, {4, 0, 0, 0}, {-4, 0, 0, 0}, {-4, 0, 0, 0},
    {-4, 0, 0, 0}, {3, 0, 0, 0}, {-3, 0, 0, 0}, {-3, 0, 0, 0}, {-3, 0, 0, 0}, {-3, 0, 0, 0},
    {-3, 0, 0, 0}, {-3, 0, 0, 0}, {-3, 0, 0, 0},
};

static double deg(double r) { return r * 180 / M_PI; }
static double rad(double d) { return d * M_PI / 180; }

/* d into [0, 360). */
static double wrap360(double d)
{
    d = fmod(d, 360);
    return d < 0 ? d + 360 : d;
}

/* Σ over powers of JME of (Σ A cos(B + C·JME))·JMEⁱ, / 10⁸. */
static double series(const double (*t)[3], const int *count, int powers, double jme)
{
    double total = 0, p = 1;
    for (int i = 0, at = 0; i < powers; i++, p *= jme) {
        double s = 0;
        for (int k = 0; k < count[i]; k++, at++)
            s += t[at][0] * cos(t[at][1] + t[at][2] * jme);
        total += s * p;
    }
    return total / 1e8;
}

static double cubic(double a, double b, double c, double d, double x)
{
    return ((a * x + b) * x + c) * x + d;
}

wp_status wp_sun_position(const wp_sun_time *t, const wp_site *site, double *zenith,
                          double *azimuth, wp_error *err)
{
    if (!(t->year >= -2000 && t->year <= 6000) || !(t->month >= 1 && t->month <= 12) ||
        !(t->day >= 1 && t->day <= 31) || !(t->hour >= 0 && t->hour <= 24) ||
        !(t->minute >= 0 && t->minute < 60) || !(t->second >= 0 && t->second < 61) ||
        !(fabs(site->latitude) <= 90) || !(fabs(site->longitude) <= 180) ||
        !(fabs(t->delta_t) <= 8000))
        return wp_error_set(err, WP_ERR_USAGE,
                            "a time from the year -2000 to 6000 and a site on the Earth "
                            "are needed for the sun's position");
    /* The Julian day (Meeus's rule, Gregorian from 1582-10-15). */
    int y = t->year, m = t->month;
    double dayf = t->day + (t->hour - t->timezone +
                            (t->minute + (t->second + t->delta_ut1) / 60.0) / 60.0) / 24.0;
    if (m < 3)
        y--, m += 12;
    double jd = floor(365.25 * (y + 4716.0)) + floor(30.6001 * (m + 1)) + dayf - 1524.5;
    if (jd > 2299160.0) {
        double a = floor(y / 100.0);
        jd += 2 - a + floor(a / 4);
    }
    double jde = jd + t->delta_t / 86400.0;
    double jc = (jd - 2451545.0) / 36525.0, jce = (jde - 2451545.0) / 36525.0;
    double jme = jce / 10.0;

    /* The Earth, heliocentric; the sun, geocentric. */
    double L = wrap360(deg(series(l_terms, l_count, 6, jme)));
    double B = deg(series(b_terms, b_count, 2, jme));
    double R = series(r_terms, r_count, 5, jme);
    double theta = wrap360(L + 180), beta = -B;

    /* Nutation. */
    double X[5] = {
        cubic(1.0 / 189474.0, -0.0019142, 445267.11148, 297.85036, jce),
        cubic(-1.0 / 300000.0, -0.0001603, 35999.05034, 357.52772, jce),
        cubic(1.0 / 56250.0, 0.0086972, 477198.867398, 134.96298, jce),
        cubic(1.0 / 327270.0, -0.0036825, 483202.017538, 93.27191, jce),
        cubic(1.0 / 450000.0, 0.0020708, -1934.136261, 125.04452, jce),
    };
    double dpsi = 0, deps = 0;
    for (int i = 0; i < 63; i++) {
        double arg = 0;
        for (int j = 0; j < 5; j++)
            arg += X[j] * nut_y[i][j];
        arg = rad(arg);
        dpsi += (nut_pe[i][0] + nut_pe[i][1] * jce) * sin(arg);
        deps += (nut_pe[i][2] + nut_pe[i][3] * jce) * cos(arg);
    }
    dpsi /= 36000000.0, deps /= 36000000.0;
    static const double eps_c[] = {84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67,
                                   -39.05,    7.12,     27.87, 5.79,    2.45};
    double U = jme / 10, eps0 = 0;
    for (int i = 10; i >= 0; i--)
        eps0 = eps0 * U + eps_c[i];
    double eps = eps0 / 3600 + deps;

    /* Aberration; apparent longitude; sidereal time. */
    double lambda = theta + dpsi - 20.4898 / (3600 * R);
    double nu0 = wrap360(280.46061837 + 360.98564736629 * (jd - 2451545.0) +
                         jc * jc * (0.000387933 - jc / 38710000.0));
    double nu = nu0 + dpsi * cos(rad(eps));

    /* Geocentric right ascension and declination. */
    double sl = sin(rad(lambda)), ce = cos(rad(eps)), se = sin(rad(eps));
    double alpha = wrap360(deg(atan2(sl * ce - tan(rad(beta)) * se, cos(rad(lambda)))));
    double delta = deg(asin(sin(rad(beta)) * ce + cos(rad(beta)) * se * sl));

    /* Hour angle, parallax: topocentric. */
    double H = wrap360(nu + site->longitude - alpha);
    double xi = 8.794 / (3600 * R), phi = rad(site->latitude);
    double u = atan(0.99664719 * tan(phi));
    double xs = cos(u) + site->elevation / 6378140.0 * cos(phi);
    double ys = 0.99664719 * sin(u) + site->elevation / 6378140.0 * sin(phi);
    double sx = sin(rad(xi)), ch = cos(rad(H)), cd = cos(rad(delta));
    double dalpha = atan2(-xs * sx * sin(rad(H)), cd - xs * sx * ch);
    double delta_t = atan2((sin(rad(delta)) - ys * sx) * cos(dalpha), cd - xs * sx * ch);
    double Ht = rad(H) - dalpha;

    /* Elevation, refraction, zenith; azimuth from north through east. */
    double e0 = deg(asin(sin(phi) * sin(delta_t) + cos(phi) * cos(delta_t) * cos(Ht)));
    double pressure = site->pressure > 0 ? site->pressure : 1010;
    double temperature = isfinite(site->temperature) ? site->temperature : 10;
    double de = 0;
    if (e0 >= -(0.26667 + 0.5667))
        de = pressure / 1010 * 283 / (273 + temperature) * 1.02 /
             (60 * tan(rad(e0 + 10.3 / (e0 + 5.11))));
    *zenith = 90 - (e0 + de);
    double gamma = deg(atan2(sin(Ht), cos(Ht) * sin(phi) - tan(delta_t) * cos(phi)));
    *azimuth = wrap360(gamma + 180);
    return WP_OK;
}
