/* wp_error.h — status codes and error messages.
 *
 * Every fallible library call returns a wp_status and, on failure, records
 * a one-line message in a wp_error that the caller owns. The library never
 * prints, exits or aborts; "if you detect an error, record a message; if a
 * function you call detects one, just propagate it". The status values
 * correspond one-to-one with the tools' exit statuses (sysexits), so a tool
 * maps a status to its exit code with wp_status_exit_code().
 */
#ifndef WP_ERROR_H
#define WP_ERROR_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum wp_status {
    WP_OK = 0,
    WP_ERR_USAGE,      /* a bad argument or option value (exit 64) */
    WP_ERR_DATA,       /* input data is malformed or unusable (exit 65) */
    WP_ERR_NOINPUT,    /* input missing or unreadable (exit 66) */
    WP_ERR_INTERNAL,   /* a bug, or memory exhausted (exit 70) */
    WP_ERR_CANTCREATE, /* output cannot be created (exit 73) */
    WP_ERR_IO,         /* reading or writing failed part way (exit 74) */
    WP_ERR_CONFIG      /* colour configuration error (exit 78) */
} wp_status;

#define WP_ERROR_MSG_SIZE 512

typedef struct wp_error {
    wp_status status;
    char msg[WP_ERROR_MSG_SIZE]; /* "FILE: problem" or "problem" */
    int sys_errno; /* the errno behind the failure when one is known, else 0
                      (a tool ends quietly on EPIPE: the reader has gone) */
} wp_error;

/* Records status and a printf-style message in err (which may be NULL)
 * and returns status, so that callers can write `return wp_error_set(...)`. */
wp_status wp_error_set(wp_error *err, wp_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prefixes the message already in err with "prefix: " (usually a file
 * name), unless it already starts with it. Returns err->status. */
wp_status wp_error_prefix(wp_error *err, const char *prefix);

/* Clears err to WP_OK with an empty message. */
void wp_error_clear(wp_error *err);

/* The sysexits exit status a tool uses for a status. */
int wp_status_exit_code(wp_status status);

/* Overflow-checked size arithmetic: *out = a * b (* c). Return 0 on
 * success, -1 on overflow (then *out is unspecified). All sizes of
 * allocations in the library go through these. */
int wp_size_mul(size_t *out, size_t a, size_t b);
int wp_size_mul3(size_t *out, size_t a, size_t b, size_t c);

#ifdef __cplusplus
}
#endif
#endif
