/* io_child.c — the OpenImageIO plugins decode in a child process.
 *
 * Their readers are the least trusted code we run on a file (a crafted ICO
 * makes one divide by zero, a DDS loops one for ever), so each decode is
 * forked: the child, holding the file's bytes already in memory (fork
 * gives it them), points descriptors 0-2 at /dev/null, keeps only the
 * result pipe and closes every other descriptor, limits its address space
 * and CPU time, dumps no core, sets an alarm, and calls the module's
 * read. Once the
 * header is known (the module's `sized` callback) the limits become those
 * of an image of that size: its float pixels three times over plus a
 * margin, and seconds in proportion to its pixels. The child writes a
 * fixed-size result record (status, message, size, channel names, colour
 * space, metadata), then the pixels row by row, and exits.
 *
 * The parent reads the record and the rows into an image of its own,
 * checking the size against the caller's limits before allocating, and
 * reaps the child: a child that died by a signal (a crash, SIGXCPU or
 * SIGKILL past its CPU time, SIGALRM past its wall time) or sent less
 * than it promised is bad data (WP_ERR_DATA) with a message naming the
 * file. An allocation failure inside the limits is the file's doing too,
 * so the child's internal errors are reported as bad data.
 *
 * $WORLDPROJ_TEST_DECODER (fpe, abort, bus, hang, alloc) makes the child
 * crash, hang or allocate without end before decoding, so that the
 * containment itself is tested whatever the installed plugins do; "limits"
 * makes it fail with a message saying what it runs under: its open
 * descriptors (/proc/self/fd), its address-space and CPU limits and its
 * alarm.
 */
#define _GNU_SOURCE
#include "io/io_private.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

/* Before the header: room for the headers and metadata of any sane file. */
#define HEADER_BYTES ((unsigned long long)1 << 30)
#define HEADER_SECONDS 10
/* After it: a decode may hold the image as float, its native samples and a
 * conversion buffer; the time allows a million pixels a second, on top of
 * a fixed allowance. */
#define IMAGE_COPIES 3
#define IMAGE_MARGIN ((unsigned long long)512 << 20)
#define PIXELS_PER_SECOND 1e6
/* The wall-clock alarm allows the CPU time this many times over (a busy
 * machine) plus a fixed allowance. */
#define WALL_FACTOR 4
#define WALL_EXTRA 20

typedef struct result {
    int status;
    char msg[WP_ERROR_MSG_SIZE];
    int width, height, channels, type, alpha;
    char colorspace[64];
    char chname[WP_MAX_CHANNELS][WP_CHANNEL_NAME_SIZE];
    wp_meta meta;
} result;

/* ---- the child --------------------------------------------------------- */

/* The address space now, in bytes (/proc/self/statm's first field). */
static unsigned long long address_space(void)
{
    unsigned long long pages = 0;
    FILE *f = fopen("/proc/self/statm", "re");
    if (f) {
        if (fscanf(f, "%llu", &pages) != 1)
            pages = 0;
        fclose(f);
    }
    return pages * (unsigned long long)sysconf(_SC_PAGESIZE);
}

static double cpu_seconds(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return 0;
    return (double)ru.ru_utime.tv_sec + (double)ru.ru_stime.tv_sec +
           1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* Soft limits: the hard ones stay, so that the limits can rise once the
 * header is known; CPU time past the soft limit is SIGXCPU, and SIGKILL
 * a second later. */
static void limit(unsigned long long bytes, double seconds)
{
    struct rlimit as, cpu;
    if (getrlimit(RLIMIT_AS, &as) == 0) {
        rlim_t want = (rlim_t)(address_space() + bytes);
        as.rlim_cur = as.rlim_max == RLIM_INFINITY || want < as.rlim_max ? want : as.rlim_max;
        (void)setrlimit(RLIMIT_AS, &as);
    }
    rlim_t s = (rlim_t)(cpu_seconds() + seconds) + 1;
    if (getrlimit(RLIMIT_CPU, &cpu) == 0) {
        cpu.rlim_cur = cpu.rlim_max == RLIM_INFINITY || s < cpu.rlim_max ? s : cpu.rlim_max;
        if (cpu.rlim_max != RLIM_INFINITY && cpu.rlim_max < s + 1)
            cpu.rlim_max = s + 1;
        (void)setrlimit(RLIMIT_CPU, &cpu);
    }
    alarm((unsigned)(WALL_FACTOR * seconds + WALL_EXTRA));
}

static void sized(void *user, int width, int height, int channels)
{
    (void)user;
    double floats = (double)width * (double)height * (double)channels;
    limit((unsigned long long)(IMAGE_COPIES * 4.0 * floats) + IMAGE_MARGIN,
          HEADER_SECONDS + (double)width * (double)height / PIXELS_PER_SECOND);
}

/* What the child runs under, as a message: "fds 0 1 2 3; address space
 * N MiB; cpu N s; alarm N s" (a limit that is none says "unlimited"). */
static void describe_limits(char *msg, size_t size)
{
    size_t n = (size_t)snprintf(msg, size, "fds");
    DIR *d = opendir("/proc/self/fd");
    int own = d ? dirfd(d) : -1;
    struct dirent *e;
    int fds[64], count = 0;
    while (d && (e = readdir(d)) && count < 64)
        if (e->d_name[0] != '.' && atoi(e->d_name) != own)
            fds[count++] = atoi(e->d_name);
    if (d)
        closedir(d);
    for (int i = 0; i < count; i++) /* in order, for the reader */
        for (int j = i + 1; j < count; j++)
            if (fds[j] < fds[i]) {
                int t = fds[i];
                fds[i] = fds[j];
                fds[j] = t;
            }
    for (int i = 0; i < count && n < size; i++)
        n += (size_t)snprintf(msg + n, size - n, " %d", fds[i]);
    struct rlimit as = {0, 0}, cpu = {0, 0};
    (void)getrlimit(RLIMIT_AS, &as);
    (void)getrlimit(RLIMIT_CPU, &cpu);
    unsigned left = alarm(0);
    alarm(left);
    char a[32] = "unlimited", c[32] = "unlimited";
    if (as.rlim_cur != RLIM_INFINITY)
        snprintf(a, sizeof a, "%llu MiB", (unsigned long long)as.rlim_cur >> 20);
    if (cpu.rlim_cur != RLIM_INFINITY)
        snprintf(c, sizeof c, "%llu s", (unsigned long long)cpu.rlim_cur);
    if (n < size)
        snprintf(msg + n, size - n, "; address space %s; cpu %s; alarm %u s", a, c, left);
}

/* True when the decode is to fail as a decoder out of memory does. */
static bool test_hook(void)
{
    const char *how = getenv("WORLDPROJ_TEST_DECODER");
    if (!how)
        return false;
    if (strcmp(how, "fpe") == 0)
        raise(SIGFPE);
    else if (strcmp(how, "abort") == 0)
        abort();
    else if (strcmp(how, "bus") == 0)
        raise(SIGBUS);
    else if (strcmp(how, "hang") == 0) {
        struct rlimit cpu = {1, 2};
        (void)setrlimit(RLIMIT_CPU, &cpu);
        for (volatile unsigned long i = 0;; i++)
            ;
    } else if (strcmp(how, "alloc") == 0) {
        for (;;) {
            size_t n = (size_t)64 << 20;
            char *p = malloc(n);
            if (!p)
                return true;
            memset(p, 1, n);
        }
    }
    return false;
}

/* Points 0-2 at /dev/null and keeps fd alone as descriptor 3. */
static int isolate(int fd)
{
    int null = open("/dev/null", O_RDWR);
    if (null < 0)
        return -1;
    for (int i = 0; i < 3; i++)
        if (null != i && dup2(null, i) < 0)
            return -1;
    if (fd != 3 && dup2(fd, 3) < 0)
        return -1;
    closefrom(4);
    return 3;
}

static _Noreturn void child(int fd, const wp__oiio_api *api, const unsigned char *data,
                            size_t size, const char *format, const wp_read_options *opt,
                            const char *name)
{
    fd = isolate(fd);
    if (fd < 0)
        _exit(1);
    /* The tool's handlers (removing its temporary files) are the parent's. */
    const int sigs[] = {SIGPIPE, SIGINT, SIGTERM, SIGHUP, SIGXFSZ, SIGABRT};
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++)
        signal(sigs[i], SIG_DFL);
    /* A crashing plugin leaves no core of this whole process behind. */
    struct rlimit no_core = {0, 0};
    (void)setrlimit(RLIMIT_CORE, &no_core);
    limit(HEADER_BYTES, HEADER_SECONDS);
    static result r;
    wp_error e;
    wp_error_clear(&e);
    wp_image *img = NULL;
    const char *how = getenv("WORLDPROJ_TEST_DECODER");
    if (how && strcmp(how, "limits") == 0) {
        char lim[200];
        describe_limits(lim, sizeof lim);
        r.status = wp_error_set(&e, WP_ERR_DATA, "%s: decoder child: %s", name, lim);
    } else if (test_hook())
        r.status = wp_error_set(&e, WP_ERR_INTERNAL, "%s: out of memory", name);
    else
        r.status = api->read(&img, data, size, format, opt, sized, NULL, name, &e);
    snprintf(r.msg, sizeof r.msg, "%s", e.msg);
    if (r.status == WP_ERR_INTERNAL) { /* within the limits: the file's doing */
        r.status = WP_ERR_DATA;
        if (strstr(e.msg, "out of memory"))
            snprintf(r.msg, sizeof r.msg,
                     "%s: the decoder ran out of memory (limit for an image of its size)", name);
    }
    if (r.status == WP_OK) {
        r.width = img->width;
        r.height = img->height;
        r.channels = img->channels;
        r.type = (int)img->type;
        r.alpha = img->alpha;
        memcpy(r.colorspace, img->colorspace, sizeof r.colorspace);
        memcpy(r.chname, img->chname, sizeof r.chname);
        r.meta = img->meta;
    }
    if (wp__write_all(fd, &r, sizeof r) != 0)
        _exit(1);
    for (int y = 0; r.status == WP_OK && y < img->height; y++)
        if (wp__write_all(fd, wp_image_pixel(img, 0, y),
                          sizeof(float) * (size_t)img->width * (size_t)img->channels) != 0)
            _exit(1);
    _exit(0);
}

/* ---- the parent -------------------------------------------------------- */

/* Reads n bytes; false at end of file or on an error. */
static bool read_all(int fd, void *buf, size_t n)
{
    unsigned char *p = buf;
    while (n > 0) {
        ssize_t got = read(fd, p, n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got <= 0)
            return false;
        p += got;
        n -= (size_t)got;
    }
    return true;
}

/* The child's end, once its output is read (or abandoned: then killed). */
static int reap(pid_t pid, bool kill_it)
{
    if (kill_it)
        kill(pid, SIGKILL);
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return 0;
    return status;
}

static wp_status died(int status, const char *name, wp_error *err)
{
    if (WIFSIGNALED(status)) {
        int sig = WTERMSIG(status);
        if (sig == SIGXCPU || sig == SIGALRM || sig == SIGKILL)
            return wp_error_set(err, WP_ERR_DATA,
                                "%s: the decoder took too long (time limit for an image "
                                "of its size)", name);
        return wp_error_set(err, WP_ERR_DATA, "%s: the decoder crashed (SIG%s: %s)", name,
                            sigabbrev_np(sig) ? sigabbrev_np(sig) : "?", strsignal(sig));
    }
    return wp_error_set(err, WP_ERR_DATA, "%s: the decoder failed (exit status %d)", name,
                        WIFEXITED(status) ? WEXITSTATUS(status) : -1);
}

wp_status wp__oiio_read_child(wp_image **out, const wp__oiio_api *api,
                              const unsigned char *data, size_t size, const char *format,
                              const wp_read_options *opt, const char *name, wp_error *err)
{
    *out = NULL;
    int p[2];
    if (pipe2(p, O_CLOEXEC) != 0)
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: pipe: %s", name, strerror(errno));
    /* A pipe of 1 MiB (Linux's default most) rather than 64 KiB: the
     * pixels cross in a sixteenth of the context switches. */
    (void)fcntl(p[0], F_SETPIPE_SZ, 1 << 20);
    /* The child ends with _exit: the parent's stdio buffers are never
     * written twice. */
    pid_t pid = fork();
    if (pid < 0) {
        int e = errno;
        close(p[0]);
        close(p[1]);
        return wp_error_set(err, WP_ERR_INTERNAL, "%s: fork: %s", name, strerror(e));
    }
    if (pid == 0) {
        close(p[0]);
        child(p[1], api, data, size, format, opt, name);
    }
    close(p[1]);
    result r;
    if (!read_all(p[0], &r, sizeof r)) {
        close(p[0]);
        return died(reap(pid, true), name, err);
    }
    r.msg[sizeof r.msg - 1] = '\0';
    if (r.status != WP_OK) {
        close(p[0]);
        reap(pid, true);
        return wp_error_set(err, (wp_status)r.status, "%s", r.msg);
    }
    wp_image *img = NULL;
    wp_status s = wp__io_check_header(r.width, r.height, 1, r.channels, 0, 0, opt, name, err);
    if (s == WP_OK && (s = wp_image_create_padded(&img, r.width, r.height, r.channels,
                                                  WP_IMAGE_PAD, err)) != WP_OK)
        wp_error_prefix(err, name);
    if (s != WP_OK) {
        close(p[0]);
        reap(pid, true);
        return s;
    }
    bool complete = true;
    for (int y = 0; complete && y < img->height; y++)
        complete = read_all(p[0], wp_image_pixel(img, 0, y),
                            sizeof(float) * (size_t)img->width * (size_t)img->channels);
    close(p[0]);
    int status = reap(pid, !complete);
    if (!complete || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        wp_image_destroy(img);
        return died(status, name, err);
    }
    img->type = (wp_pixeltype)r.type;
    img->alpha = r.alpha >= 0 && r.alpha < r.channels ? r.alpha : -1;
    memcpy(img->colorspace, r.colorspace, sizeof img->colorspace);
    img->colorspace[sizeof img->colorspace - 1] = '\0';
    memcpy(img->chname, r.chname, sizeof img->chname);
    for (int c = 0; c < WP_MAX_CHANNELS; c++)
        img->chname[c][WP_CHANNEL_NAME_SIZE - 1] = '\0';
    img->meta = r.meta;
    if (img->meta.count < 0 || img->meta.count > WP_META_MAX)
        img->meta.count = 0;
    for (int i = 0; i < img->meta.count; i++) {
        img->meta.attr[i].name[WP_META_NAME_SIZE - 1] = '\0';
        img->meta.attr[i].value[WP_META_VALUE_SIZE - 1] = '\0';
    }
    *out = img;
    return WP_OK;
}
