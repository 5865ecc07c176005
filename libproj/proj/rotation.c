/* rotation.c — view rotations from yaw, pitch and roll.
 *
 * R = Ry(−yaw) · Rx(−pitch) · Rz(roll): roll turns the view about its own
 * forward axis first, then pitch raises it, then yaw turns it about the
 * world's up axis. With these signs, yaw 90 makes the output's front show
 * the input's −X (to the right of +Z), pitch 90 its +Y.
 */
#include "wp_proj.h"

#include <math.h>
#include <string.h>

static void mul(double out[3][3], double a[3][3], double b[3][3])
{
    double t[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
    memcpy(out, t, sizeof t);
}

void wp_rotation_identity(double R[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[i][j] = i == j;
}

bool wp_rotation_is_identity(const double R[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            if (R[i][j] != (double)(i == j))
                return false;
    return true;
}

void wp_rotation_from_ypr(double R[3][3], double yaw, double pitch, double roll)
{
    const double d = M_PI / 180.0;
    double a = -yaw * d, b = -pitch * d, c = roll * d;
    double ry[3][3] = {{cos(a), 0, sin(a)}, {0, 1, 0}, {-sin(a), 0, cos(a)}};
    double rx[3][3] = {{1, 0, 0}, {0, cos(b), -sin(b)}, {0, sin(b), cos(b)}};
    double rz[3][3] = {{cos(c), -sin(c), 0}, {sin(c), cos(c), 0}, {0, 0, 1}};
    mul(R, ry, rx);
    mul(R, R, rz);
    /* Exact zeros and ones for the quarter turns users type. */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            if (fabs(R[i][j]) < 1e-15)
                R[i][j] = 0;
            else if (fabs(R[i][j] - 1) < 1e-15)
                R[i][j] = 1;
            else if (fabs(R[i][j] + 1) < 1e-15)
                R[i][j] = -1;
        }
}

void wp_rotation_to_ypr(const double R[3][3], double ypr[3])
{
    /* R's third column is the view's front, (−sin yaw cos pitch, sin pitch,
     * cos yaw cos pitch); its second the view's up, which gives the roll
     * once yaw and pitch are undone. */
    const double d = 180.0 / M_PI;
    double sp = R[1][2] > 1 ? 1 : R[1][2] < -1 ? -1 : R[1][2];
    double pitch = asin(sp), yaw, roll;
    if (fabs(R[0][2]) + fabs(R[2][2]) > 1e-12) {
        yaw = atan2(-R[0][2], R[2][2]);
        /* Rz(roll) = (Ry·Rx)ᵀ·R: its first column (cos roll, sin roll, 0). */
        double a = -yaw, b = -pitch;
        double x0 = cos(a) * R[0][0] - sin(a) * R[2][0];
        double z0 = sin(a) * R[0][0] + cos(a) * R[2][0];
        double y1 = cos(b) * R[1][0] + sin(b) * z0;
        roll = atan2(y1, x0);
    } else { /* straight up or down: only yaw + roll is defined */
        roll = 0;
        yaw = -atan2(-R[0][1] * sp, -R[2][1] * sp);
    }
    ypr[0] = yaw * d;
    ypr[1] = pitch * d;
    ypr[2] = roll * d;
    for (int i = 0; i < 3; i++)
        if (ypr[i] <= -180)
            ypr[i] += 360;
}
