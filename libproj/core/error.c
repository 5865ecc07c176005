/* error.c — recording messages, sysexits codes, checked size arithmetic.
 *
 * Messages are formatted into the caller's wp_error; nothing is global.
 */
#include "wp_error.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

wp_status wp_error_set(wp_error *err, wp_status status, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->status = status;
        err->sys_errno = 0;
    }
    return status;
}

wp_status wp_error_prefix(wp_error *err, const char *prefix)
{
    if (!err)
        return WP_ERR_INTERNAL;
    size_t n = strlen(prefix);
    if (strncmp(err->msg, prefix, n) == 0 && err->msg[n] == ':')
        return err->status;
    char tmp[WP_ERROR_MSG_SIZE];
    int room = (int)(sizeof tmp) - (int)(n < sizeof tmp ? n : sizeof tmp - 1) - 3;
    snprintf(tmp, sizeof tmp, "%s: %.*s", prefix, room > 0 ? room : 0, err->msg);
    memcpy(err->msg, tmp, sizeof tmp);
    return err->status;
}

void wp_error_clear(wp_error *err)
{
    if (err) {
        err->status = WP_OK;
        err->msg[0] = '\0';
        err->sys_errno = 0;
    }
}

int wp_status_exit_code(wp_status status)
{
    switch (status) {
    case WP_OK: return 0;
    case WP_ERR_USAGE: return 64;
    case WP_ERR_DATA: return 65;
    case WP_ERR_NOINPUT: return 66;
    case WP_ERR_INTERNAL: return 70;
    case WP_ERR_CANTCREATE: return 73;
    case WP_ERR_IO: return 74;
    case WP_ERR_CONFIG: return 78;
    }
    return 70;
}

int wp_size_mul(size_t *out, size_t a, size_t b)
{
    if (a != 0 && b > SIZE_MAX / a)
        return -1;
    *out = a * b;
    return 0;
}

int wp_size_mul3(size_t *out, size_t a, size_t b, size_t c)
{
    size_t ab;
    if (wp_size_mul(&ab, a, b) != 0)
        return -1;
    return wp_size_mul(out, ab, c);
}
