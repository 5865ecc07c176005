/* seq.c — frame sequences (see seq.h).
 *
 * Frames run on worker threads that take the next frame number from a
 * shared counter; the main thread waits on a condition variable and
 * redraws the bar (frames done, frames per second over the run so far,
 * the time left at that rate) whenever a frame finishes. The first
 * failure stops the hand-out; frames already started finish, so that
 * every output that exists is complete and a rerun with --skip-existing
 * picks up where this one stopped. A stream on standard input runs two
 * frames at a time instead, each with every thread (a pipe has one
 * reading position: the next frame is read while the one before is
 * converted), through wp_stream, whose turns keep reads and writes in
 * the stream's order, so that the next image stays in the pipe.
 *
 * A conversion's maps are found by the engine itself: the input is
 * replaced by an image holding its own ST coordinates and converted as
 * the frame is, once with nearest (the texel each pixel reads) and once
 * with bilinear (the position between texels), the two joined where they
 * disagree by more than a texel (a seam).
 */
#include "seq.h"

#include <errno.h>
#include <limits.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* ---- names ---- */

/* Length of a frame-number token at p (0 if none); *width its padding,
 * saturated at WIDTH_MAX (no name of a file system holds that many). */
#define WIDTH_MAX 4096
static int number_token(const char *p, int *width)
{
    if (*p == '#') {
        int n = 0;
        while (p[n] == '#')
            n++;
        *width = n < WIDTH_MAX ? n : WIDTH_MAX;
        return n;
    }
    if (p[0] == '%') {
        int n = 1, w = 0;
        if (p[n] == '0')
            n++;
        while (p[n] >= '0' && p[n] <= '9') {
            w = w < WIDTH_MAX ? 10 * w + (p[n] - '0') : WIDTH_MAX;
            n++;
        }
        if (p[n] == 'd') {
            *width = w < WIDTH_MAX ? w : WIDTH_MAX;
            return n + 1;
        }
    }
    return 0;
}

bool seq_has_number(const char *name)
{
    int w;
    for (const char *p = name; *p; p++) {
        if (p[0] == '%' && p[1] == '%') {
            p++;
            continue;
        }
        if (number_token(p, &w))
            return true;
    }
    return false;
}

bool seq_name(char *buf, size_t size, const char *pattern, int frame)
{
    size_t len = 0;
    for (const char *p = pattern; *p;) {
        int w, n = number_token(p, &w);
        if (p[0] == '%' && p[1] == '%') {
            if (len + 1 >= size)
                return false;
            buf[len++] = '%';
            p += 2;
            continue;
        }
        if (!n) {
            if (len + 1 >= size)
                return false;
            buf[len++] = *p++;
            continue;
        }
        /* The digits, then as many zeros before them as the width asks:
         * a token of any width pads, and one too wide does not fit. */
        char digits[16];
        long long v = frame;
        int nd = snprintf(digits, sizeof digits, "%lld", v < 0 ? -v : v);
        size_t neg = frame < 0, zeros = (size_t)w > nd + neg ? (size_t)w - nd - neg : 0;
        if (len + neg + zeros + (size_t)nd >= size)
            return false;
        if (neg)
            buf[len++] = '-';
        memset(buf + len, '0', zeros);
        len += zeros;
        memcpy(buf + len, digits, (size_t)nd);
        len += (size_t)nd;
        p += n;
    }
    buf[len] = 0;
    return true;
}

char *seq_batch_name(const char *tmpl, const char *in, int index)
{
    const char *base = strrchr(in, '/') ? strrchr(in, '/') + 1 : in;
    const char *dot = strrchr(base, '.');
    size_t nlen = dot && dot != base ? (size_t)(dot - base) : strlen(base);
    char num[16];
    size_t klen = (size_t)snprintf(num, sizeof num, "%d", index);
    /* Each character of the template becomes at most the longer piece. */
    size_t piece = nlen > klen ? nlen : klen, tl = strlen(tmpl);
    if (piece && tl > (SIZE_MAX - 1) / piece)
        return NULL;
    char *out = malloc(tl * (piece > 1 ? piece : 1) + 1), *o = out;
    if (!out)
        return NULL;
    for (const char *p = tmpl; *p;) {
        if (!strncmp(p, "{name}", 6)) {
            memcpy(o, base, nlen);
            o += nlen;
            p += 6;
        } else if (!strncmp(p, "{n}", 3)) {
            memcpy(o, num, klen);
            o += klen;
            p += 3;
        } else {
            *o++ = *p++;
        }
    }
    *o = 0;
    return out;
}

/* ---- camera paths ---- */

/* One keyframe line (its comment cut off); false for anything else than
 * blank or FRAME YAW PITCH ROLL. */
static bool key_line(char *line, int *n, double *fr, double a[3])
{
    char *hash = strchr(line, '#'), tail[2];
    if (hash)
        *hash = 0;
    *n = sscanf(line, "%lf %lf %lf %lf %1s", fr, &a[0], &a[1], &a[2], tail);
    return *n <= 0 || (*n == 4 && isfinite(*fr) &&
                       fabs(a[0]) <= 3600 && fabs(a[1]) <= 3600 && fabs(a[2]) <= 3600);
}

wp_status seq_path_parse(seq_path *p, const char *text, size_t size, const char *name,
                         wp_error *err)
{
    memset(p, 0, sizeof *p);
    int cap = 0, lineno = 0;
    wp_status s = WP_OK;
    for (size_t at = 0; s == WP_OK && at < size;) {
        const char *nl = memchr(text + at, '\n', size - at);
        size_t len = nl ? (size_t)(nl - (text + at)) : size - at;
        char line[1024];
        lineno++;
        if (len >= sizeof line || memchr(text + at, 0, len)) {
            s = wp_error_set(err, WP_ERR_DATA, "%s: line %d: not a keyframe line", name,
                             lineno);
            break;
        }
        memcpy(line, text + at, len);
        line[len] = 0;
        at += len + 1;
        int n;
        double fr, a[3];
        if (!key_line(line, &n, &fr, a)) {
            s = wp_error_set(err, WP_ERR_DATA,
                             "%s: line %d: expected FRAME YAW PITCH ROLL", name, lineno);
            break;
        }
        if (n <= 0)
            continue;
        if (!(fr >= 0 && fr <= SEQ_MAX_FRAME)) {
            s = wp_error_set(err, WP_ERR_DATA, "%s: line %d: frame %.10g is not from 0 to %d",
                             name, lineno, fr, SEQ_MAX_FRAME);
            break;
        }
        if (p->count && !(fr > p->key[p->count - 1].frame)) {
            s = wp_error_set(err, WP_ERR_DATA,
                             "%s: line %d: frame %g does not follow frame %g", name,
                             lineno, fr, p->key[p->count - 1].frame);
            break;
        }
        if (p->count == cap) {
            cap = cap ? 2 * cap : 16;
            seq_key *k = realloc(p->key, sizeof *k * (size_t)cap);
            if (!k) {
                s = wp_error_set(err, WP_ERR_INTERNAL, "out of memory");
                break;
            }
            p->key = k;
        }
        p->key[p->count].frame = fr;
        wp_rotation_from_ypr(p->key[p->count].R, a[0], a[1], a[2]);
        p->count++;
    }
    if (s == WP_OK && p->count == 0)
        s = wp_error_set(err, WP_ERR_DATA, "%s: no keyframes", name);
    /* A path must name the frames it is for: keyframes 0.2 and 0.8 hold
     * none, and rendering nothing without a word would look like success. */
    if (s == WP_OK && ceil(p->key[0].frame) > floor(p->key[p->count - 1].frame))
        s = wp_error_set(err, WP_ERR_DATA,
                         "%s: keyframes %g to %g hold no whole frame (give --frames)", name,
                         p->key[0].frame, p->key[p->count - 1].frame);
    if (s != WP_OK)
        seq_path_free(p);
    return s;
}

wp_status seq_path_read(seq_path *p, const char *path, wp_error *err)
{
    memset(p, 0, sizeof *p);
    FILE *f = fopen(path, "r");
    if (!f)
        return wp_error_set(err, WP_ERR_NOINPUT, "%s: %s", path, strerror(errno));
    /* A path of a key per frame over the whole range is some 300 MB; more
     * is not a camera path. */
    size_t cap = 0, size = 0, max = (size_t)512 << 20;
    char *text = NULL;
    wp_status s = WP_OK;
    for (;;) {
        if (size == cap) {
            char *t = cap < max ? realloc(text, cap = cap ? 2 * cap : 65536) : NULL;
            if (!t) {
                s = wp_error_set(err, cap < max ? WP_ERR_INTERNAL : WP_ERR_DATA,
                                 cap < max ? "%s: out of memory" : "%s: too large for a camera path",
                                 path);
                break;
            }
            text = t;
        }
        size_t n = fread(text + size, 1, cap - size, f);
        size += n;
        if (n == 0)
            break;
    }
    if (s == WP_OK && ferror(f))
        s = wp_error_set(err, WP_ERR_IO, "%s: %s", path, strerror(errno));
    fclose(f);
    if (s == WP_OK)
        s = seq_path_parse(p, text, size, path, err);
    free(text);
    return s;
}

void seq_path_free(seq_path *p)
{
    free(p->key);
    p->key = NULL;
    p->count = 0;
}

void seq_path_at(const seq_path *p, double t, double R[3][3])
{
    if (p->count == 1) {
        memcpy(R, p->key[0].R, sizeof(double[3][3]));
        return;
    }
    int i = 0;
    while (i < p->count - 2 && t > p->key[i + 1].frame)
        i++;
    const seq_key *a = &p->key[i], *b = &p->key[i + 1];
    wp_rotation_slerp(R, (const double(*)[3])a->R, (const double(*)[3])b->R,
                      (t - a->frame) / (b->frame - a->frame));
}

void seq_orientation(const seq_path *p, double t, const double offset[3][3],
                     double R[3][3])
{
    double P[3][3];
    if (p && p->count)
        seq_path_at(p, t, P);
    else
        wp_rotation_identity(P);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[i][j] = P[i][0] * offset[0][j] + P[i][1] * offset[1][j] + P[i][2] * offset[2][j];
}

bool seq_shutter(const seq_opts *s, const seq_path *p, double t, const double offset[3][3],
                 double R0[3][3], double R1[3][3])
{
    if (!(s->shutter > 0) || !p || p->count < 2) {
        seq_orientation(p, t, offset, R0);
        memcpy(R1, R0, sizeof(double[3][3]));
        return false;
    }
    double open = t - s->shutter_at * s->shutter;
    seq_orientation(p, open, offset, R0);
    seq_orientation(p, open + s->shutter, offset, R1);
    return true;
}

/* ---- inputs ---- */

void seq_input_load(const cli_opts *o, const char *pattern, int frame,
                    const wp_proj_class *fallback, seq_input *in)
{
    char name[4096];
    memset(in, 0, sizeof *in);
    if (!seq_name(name, sizeof name, pattern, frame))
        cli_usage_error("%s: name too long", pattern);
    wp_layout custom;
    in->src = cli_load_kind(o, name, o->from, cli_in_layout(o, &custom), fallback,
                            &in->color, in->img, &in->kind, in->size);
}

void seq_input_free(seq_input *in)
{
    for (int i = 0; i < 6; i++)
        wp_image_destroy(in->img[i]);
    wp_source_destroy(in->src);
    wp_color_destroy(in->color);
    memset(in, 0, sizeof *in);
}

/* ---- options ---- */

double seq_number(const char *name, const char *v, double lo, double hi)
{
    char *end;
    double x = strtod(v, &end);
    if (end == v || *end || !(x >= lo && x <= hi))
        cli_usage_error("--%s: '%s' is not a number from %g to %g", name, v, lo, hi);
    return x;
}

const int seq_shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_FROM, OPT_IN_LAYOUT, OPT_IN_FACE_ORDER, OPT_IN_FACE_ROTATION,
                          OPT_VERBOSE,
                          OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                          OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                          OPT_HELP, OPT_VERSION, CLI_IN_GEOMETRY, 0};

static void parse_frames(seq_opts *s, const char *v)
{
    char *end;
    long a = strtol(v, &end, 10), b = a;
    if (end != v && *end == '-' && end[1]) {
        char *e2;
        b = strtol(end + 1, &e2, 10);
        if (e2 == end + 1)
            end = (char *)"bad";
        else
            end = e2;
    }
    if (end == v || *end || a < 0 || b < a || b > SEQ_MAX_FRAME)
        cli_usage_error("--frames: '%s' is not A-B (whole numbers, 0 <= A <= B) or A", v);
    s->range = true;
    s->first = (int)a;
    s->last = (int)b;
}

bool seq_handle(seq_opts *s, int id, const char *v)
{
    switch (id) {
    case OPT_SEQ_PATH: s->path = v; return true;
    case OPT_SEQ_FRAMES: parse_frames(s, v); return true;
    case OPT_SEQ_SKIP: s->skip_existing = true; return true;
    case OPT_SEQ_MAP: s->map = v; return true;
    case OPT_SEQ_SHUTTER: s->shutter = seq_number("shutter", v, 0, 1); return true;
    case OPT_SEQ_SHUTTER_AT:
        if (strcmp(v, "start") && strcmp(v, "centre") && strcmp(v, "center") && strcmp(v, "end"))
            cli_usage_error("--shutter-at: '%s' is not start, centre or end", v);
        s->shutter_at = !strcmp(v, "start") ? 0 : !strcmp(v, "end") ? 1 : 0.5;
        return true;
    case OPT_SEQ_FFMPEG_MAPS: s->ffmpeg_maps = v; return true;
    default: return false;
    }
}

/* ---- running ---- */

typedef struct run {
    const seq_opts *s;
    const char *out_pattern;
    seq_frame_fn fn;
    void *ctx;
    int next, last, count, done, running, threads_each;
    bool failed, progress_each;
    wp_error err;
    pthread_mutex_t lock;
    pthread_cond_t changed;
} run;

/* True when frame f is left alone: --skip-existing and its output is there. */
static bool skipped(const seq_opts *s, const char *out_pattern, int f)
{
    char name[4096];
    return s->skip_existing && seq_has_number(out_pattern) &&
           seq_name(name, sizeof name, out_pattern, f) && access(name, F_OK) == 0;
}

/* Frames are handed out by number, not from a list, so that a long range
 * costs no memory. */
static void *worker(void *arg)
{
    run *r = arg;
    pthread_mutex_lock(&r->lock);
    while (!r->failed && r->next <= r->last) {
        int f = r->next++;
        pthread_mutex_unlock(&r->lock);
        if (skipped(r->s, r->out_pattern, f)) {
            pthread_mutex_lock(&r->lock);
            continue;
        }
        pthread_mutex_lock(&r->lock);
        r->running++;
        pthread_mutex_unlock(&r->lock);
        char name[4096];
        wp_error err = {0};
        wp_status st = seq_name(name, sizeof name, r->out_pattern, f)
                           ? r->fn(r->ctx, f, name, r->threads_each, r->progress_each, &err)
                           : wp_error_set(&err, WP_ERR_USAGE, "%s: name too long",
                                          r->out_pattern);
        pthread_mutex_lock(&r->lock);
        r->done++;
        r->running--;
        if (st != WP_OK && !r->failed) {
            r->failed = true;
            r->err = err;
        }
        pthread_cond_signal(&r->changed);
    }
    pthread_mutex_unlock(&r->lock);
    return NULL;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void bar(const cli_opts *o, int done, int count, double t0, bool *shown)
{
    if (o->quiet || !isatty(2))
        return;
    double el = now() - t0, rate = el > 0 ? done / el : 0;
    int fill = count ? done * 30 / count : 30;
    char left[32] = "";
    if (done && rate > 0) {
        long sec = lround((count - done) / rate);
        snprintf(left, sizeof left, ", %ld:%02ld left", sec / 60, sec % 60);
    }
    fprintf(stderr, "\r%s: [%.*s%*s] %d/%d frames, %.2f frames/s%s   ", cli_progname,
            fill, "##############################", 30 - fill, "", done, count, rate,
            left);
    fflush(stderr);
    *shown = true;
}

/* The first file of an input name (a face template's +X face, under either
 * naming), for checking that it exists. */
static bool input_exists(const char *name)
{
    if (!cli_is_template(name))
        return access(name, F_OK) == 0;
    static const char *const tags[2] = {"px", "posx"};
    for (int i = 0; i < 2; i++) {
        char buf[4096];
        const char *p = strstr(name, "%s");
        snprintf(buf, sizeof buf, "%.*s%s%s", (int)(p - name), name, tags[i], p + 2);
        if (access(buf, F_OK) == 0)
            return true;
    }
    return false;
}

/* True when every component of a path fits in a directory entry. */
static bool name_fits(const char *name)
{
    for (const char *p = name; *p;) {
        size_t n = strcspn(p, "/");
        if (n > NAME_MAX)
            return false;
        p += n + (p[n] == '/');
    }
    return true;
}

bool seq_is_stream(const seq_opts *s, const char *in, const char *out)
{
    return in && !strcmp(in, "-") && (!strcmp(out, "-") || !s->path);
}

/* Frames from a stream, in the order they come: two in flight (a
 * frame is read and decoded while the one before it is resampled and
 * written; wp_stream's turns keep the reads and the writes in order, and
 * a failed frame cancels the ones after it), so memory is that of two
 * frames; with --threads 1, one after another. */
typedef struct stream_job {
    cli_opts *o;
    const seq_opts *s;
    const char *out_pattern;
    seq_frame_fn fn;
    void *ctx;
    wp_stream *st;
    int first;
    pthread_mutex_t lock;
    long next;           /* the next turn to take */
    bool over;           /* the stream or the range has ended, or a frame failed */
    long frames, done;   /* frames begun, written */
    long failed_at;      /* the first failed frame's turn (LONG_MAX: none) */
    wp_error err;
    double t0;
    bool shown;
} stream_job;

static void *stream_worker(void *arg)
{
    stream_job *j = arg;
    const seq_opts *s = j->s;
    for (;;) {
        pthread_mutex_lock(&j->lock);
        long k = j->over ? -1 : j->next++;
        pthread_mutex_unlock(&j->lock);
        if (k < 0)
            break;
        int f = j->first + (int)k;
        wp_stream_turn(j->st, k);
        bool go = wp_stream_wait_read(j->st) && (!s->range || f <= s->last) &&
                  !wp_stream_end(j->st);
        if (!go) {
            pthread_mutex_lock(&j->lock);
            j->over = true;
            pthread_mutex_unlock(&j->lock);
            wp_stream_turn_done(j->st, false);
            break;
        }
        pthread_mutex_lock(&j->lock);
        j->frames++;
        pthread_mutex_unlock(&j->lock);
        char name[4096];
        if (k > 0 && strcmp(j->out_pattern, "-") && !seq_has_number(j->out_pattern))
            cli_usage_error("%s: several frames need a frame number in the output name "
                            "(# or %%04d)", j->out_pattern);
        if (!seq_name(name, sizeof name, j->out_pattern, f) || !name_fits(name))
            cli_usage_error("%s: a frame's name does not fit in a file name", j->out_pattern);
        wp_error err = {0};
        wp_status status;
        bool skip = skipped(s, j->out_pattern, f);
        if (skip) {
            /* The frame must still be taken from the stream. */
            wp_image *img = NULL;
            status = wp_stream_read(j->st, &img, NULL, &err);
            wp_image_destroy(img);
        } else {
            status = j->fn(j->ctx, f, name, j->o->threads, false, &err);
        }
        wp_stream_read_done(j->st);
        pthread_mutex_lock(&j->lock);
        if (status != WP_OK) {
            j->over = true;
            if (k < j->failed_at) {
                j->failed_at = k;
                j->err = err;
            }
        }
        pthread_mutex_unlock(&j->lock);
        wp_stream_turn_done(j->st, status != WP_OK);
        pthread_mutex_lock(&j->lock);
        if (status == WP_OK && !skip && strcmp(j->out_pattern, "-")) {
            j->done++;
            bar(j->o, (int)j->done, (int)j->done, j->t0, &j->shown);
        }
        pthread_mutex_unlock(&j->lock);
        if (status != WP_OK)
            break;
    }
    return NULL;
}

static int stream_run(cli_opts *o, const seq_opts *s, const char *out_pattern,
                      seq_frame_fn fn, void *ctx)
{
    wp_error err = {0};
    wp_stream *st;
    if (wp_stream_open(&st, 0, "<stdin>", &err) != WP_OK)
        cli_fail(&err);
    o->stdin_stream = st;
#ifdef __GLIBC__
    /* Every frame allocates the same large buffers and frees them: kept
     * in the heap rather than returned to the system and mapped again,
     * they are not faulted in and zeroed again for each frame (a third
     * of a frame's time at 3840 × 1920). */
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    /* One heap for every thread: with a heap per thread, frames that
     * alternate between two threads fragment both, and memory grew with
     * the stream's length (cli/seq.sh). */
    mallopt(M_ARENA_MAX, 1);
#endif
    stream_job j = {.o = o, .s = s, .out_pattern = out_pattern, .fn = fn, .ctx = ctx,
                    .st = st, .first = s->range ? s->first : 0, .failed_at = LONG_MAX,
                    .t0 = now()};
    pthread_mutex_init(&j.lock, NULL);
    pthread_t tid;
    bool second = o->threads != 1 && pthread_create(&tid, NULL, stream_worker, &j) == 0;
    stream_worker(&j);
    if (second)
        pthread_join(tid, NULL);
    pthread_mutex_destroy(&j.lock);
    if (j.shown)
        fputc('\n', stderr);
    o->stdin_stream = NULL;
    wp_stream_close(st);
    if (j.failed_at != LONG_MAX)
        cli_fail(&j.err);
    if (j.frames == 0)
        cli_fail((wp_error_set(&err, WP_ERR_DATA, "<stdin>: no input"), &err));
    return 0;
}

int seq_run(cli_opts *o, const seq_opts *s, const seq_path *path,
            const char *in_pattern, const char *out_pattern, seq_frame_fn fn,
            void *ctx)
{
    if (seq_is_stream(s, in_pattern, out_pattern))
        return stream_run(o, s, out_pattern, fn, ctx);
    int first = 0, last = 0;
    if (s->range) {
        first = s->first;
        last = s->last;
    } else if (path && path->count) {
        first = (int)ceil(path->key[0].frame);
        last = (int)floor(path->key[path->count - 1].frame);
    } else if (in_pattern && seq_has_number(in_pattern)) {
        cli_usage_error("%s: a numbered input needs --frames A-B", in_pattern);
    }
    int count = last - first + 1;
    if (count > 1 && !seq_has_number(out_pattern))
        cli_usage_error("%s: %d frames need a frame number in the output name "
                        "(# or %%04d)", out_pattern, count);
    if (count > 1 && strcmp(out_pattern, "-") == 0)
        cli_usage_error("several frames cannot go to standard output");
    char name[4096];
    if (!seq_name(name, sizeof name, out_pattern, last) || !name_fits(name))
        cli_usage_error("%s: a frame's name does not fit in a file name", out_pattern);
    run r = {.s = s, .out_pattern = out_pattern, .fn = fn, .ctx = ctx,
             .next = first, .last = last};
    for (int f = first; f <= last; f++) {
        if (skipped(s, out_pattern, f))
            continue;
        if (in_pattern && seq_has_number(in_pattern)) {
            if (!seq_name(name, sizeof name, in_pattern, f) || !name_fits(name))
                cli_usage_error("%s: a frame's name does not fit in a file name", in_pattern);
            if (!input_exists(name)) {
                fprintf(stderr, "%s: %s: input frame %d is missing\n", cli_progname,
                        name, f);
                return 66;
            }
        }
        r.count++;
    }
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    int total = o->threads ? o->threads : (int)(cores > 0 ? cores : 1);
    int workers = r.count < total ? r.count : total;
    if (workers < 1)
        workers = 1;
    r.threads_each = total / workers > 0 ? total / workers : 1;
    r.progress_each = r.count == 1 && count == 1;
    pthread_mutex_init(&r.lock, NULL);
    pthread_cond_init(&r.changed, NULL);
    pthread_t *tid = calloc((size_t)workers, sizeof *tid);
    int started = 0;
    for (int i = 0; i < workers && tid; i++)
        if (pthread_create(&tid[started], NULL, worker, &r) == 0)
            started++;
    if (!started)
        worker(&r);
    double t0 = now();
    bool shown = false;
    pthread_mutex_lock(&r.lock);
    while (r.done < r.count && !(r.failed && r.running == 0)) {
        if (!r.progress_each)
            bar(o, r.done, r.count, t0, &shown);
        pthread_cond_wait(&r.changed, &r.lock);
    }
    pthread_mutex_unlock(&r.lock);
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    if (!r.progress_each && !r.failed)
        bar(o, r.done, r.count, t0, &shown);
    if (shown)
        fputc('\n', stderr);
    free(tid);
    if (r.failed)
        return cli_report(&r.err);
    return 0;
}

int seq_main(cli_opts *o, const seq_opts *s, seq_path *path, seq_input *still,
             seq_frame_fn fn)
{
    wp_error err = {0};
    if (s->path && seq_path_read(path, s->path, &err) != WP_OK)
        cli_fail(&err);
    if (!seq_has_number(o->pos[0]) && !seq_is_stream(s, o->pos[0], o->pos[1]))
        seq_input_load(o, o->pos[0], 0, &wp_proj_cube, still);
    int code = seq_run(o, s, path, o->pos[0], o->pos[1], fn, NULL);
    seq_input_free(still);
    seq_path_free(path);
    return code;
}

wp_status seq_frame_done(const cli_opts *o, wp_status st, const char *outp,
                         wp_image *out[6], int count, seq_input *cur,
                         const seq_input *still, wp_error *err)
{
    if (st == WP_OK)
        st = cli_write(o, cur->color, outp, out, count, err);
    for (int i = 0; i < 6; i++)
        wp_image_destroy(out[i]);
    if (cur->src != still->src)
        seq_input_free(cur);
    return st;
}

/* ---- conversions and their maps ---- */

/* An image of the input file's size holding its own positions: R, G the
 * ST coordinates of each pixel's centre, B = 1 (covered). */
static wp_status position_image(wp_image **out, const int size[2], wp_error *err)
{
    wp_status s = wp_image_create(out, size[0], size[1], 3, err);
    for (int y = 0; s == WP_OK && y < size[1]; y++) {
        float *p = wp_image_pixel(*out, 0, y);
        for (int x = 0; x < size[0]; x++, p += 3) {
            p[0] = (float)((x + 0.5) / size[0]);
            p[1] = (float)(1 - (y + 0.5) / size[1]);
            p[2] = 1;
        }
    }
    return s;
}

/* The engine's positions for dst: nearest gives the texel each pixel
 * takes, bilinear the position itself, except where the interpolated
 * texels are not neighbours in the file (across a seam or a cube edge,
 * where the bilinear positions are a mix of far-apart places): there the
 * nearest one stands. out[0] gets the ST map, out[1] the nearest. */
static wp_status positions(const wp_envmap_kind *kind, const int size[2], const wp_proj *dst,
                           const wp_layout *L, const wp_resample_options *ro,
                           wp_image *out[2], wp_error *err)
{
    wp_image *pos = NULL, *got[2][6] = {{0}};
    wp_source *src = NULL;
    int count[2] = {0, 0};
    wp_status s = position_image(&pos, size, err);
    if (s == WP_OK)
        s = wp_envmap_source(&src, &pos, 1, kind, err);
    for (int k = 0; k < 2 && s == WP_OK; k++) {
        wp_resample_options r = *ro;
        r.filter = k ? WP_FILTER_NEAREST : WP_FILTER_BILINEAR;
        r.progress = NULL;
        s = wp_envmap_render(src, dst, L, NULL, &r, got[k], &count[k], err);
    }
    if (s == WP_OK && count[0] != 1)
        s = wp_error_set(err, WP_ERR_USAGE, "--write-map: the output must be one image, "
                         "not six faces");
    if (s == WP_OK) {
        wp_image *b = got[0][0], *n = got[1][0];
        for (int y = 0; y < b->height; y++)
            for (int x = 0; x < b->width; x++) {
                float *pb = wp_image_pixel(b, x, y), *pn = wp_image_pixel(n, x, y);
                if (!(fabsf(pb[0] - pn[0]) * size[0] <= 1 && fabsf(pb[1] - pn[1]) * size[1] <= 1))
                    memcpy(pb, pn, 3 * sizeof *pb);
                pb[2] = pn[2];
            }
        snprintf(b->chname[2], sizeof b->chname[2], "A");
        b->alpha = 2;
        /* Positions, not a world projection. */
        wp_meta_remove(&b->meta, "worldproj:projection");
        wp_meta_remove(&b->meta, "worldproj:layout");
        wp_meta_remove(&b->meta, "envmap");
        out[0] = b;
        out[1] = n;
        got[0][0] = got[1][0] = NULL;
    }
    for (int k = 0; k < 2; k++)
        for (int i = 0; i < 6; i++)
            wp_image_destroy(got[k][i]);
    wp_source_destroy(src);
    wp_image_destroy(pos);
    return s;
}

/* One of ffmpeg's remap maps: the source pixel index along axis (0: x,
 * 1: y, counted from the top) of every output pixel, as 16-bit PGM. */
static wp_status ffmpeg_map(const cli_opts *o, const wp_image *n, const int size[2], int axis,
                            const char *prefix, wp_error *err)
{
    char name[4096];
    if (snprintf(name, sizeof name, "%s_%c.pgm", prefix, axis ? 'y' : 'x') >= (int)sizeof name)
        return wp_error_set(err, WP_ERR_USAGE, "%s: name too long", prefix);
    wp_image *m = NULL;
    wp_status s = wp_image_create(&m, n->width, n->height, 1, err);
    for (int y = 0; s == WP_OK && y < n->height; y++)
        for (int x = 0; x < n->width; x++) {
            const float *p = wp_image_pixel(n, x, y);
            double v = axis ? (1 - p[1]) * size[1] : p[0] * size[0];
            long i = p[2] > 0.5f ? lround(floor(v)) : 65535;
            long hi = size[axis] - 1;
            i = i == 65535 ? i : i < 0 ? 0 : i > hi ? hi : i;
            *wp_image_pixel(m, x, y) = (float)(i / 65535.0);
        }
    wp_write_options wo;
    cli_write_options(o, &wo);
    wo.type = WP_TYPE_UINT16;
    wo.format = "pgm";
    if (s == WP_OK)
        s = wp_image_write(m, name, &wo, err);
    wp_image_destroy(m);
    return s;
}

wp_status seq_write_maps(const cli_opts *o, const seq_opts *s, const wp_envmap_kind *kind,
                         const int size[2], const wp_proj *dst, const wp_layout *out_layout,
                         const wp_resample_options *ro, int frame, wp_error *err)
{
    if (!s->map && !s->ffmpeg_maps)
        return WP_OK;
    char map[4096], ff[4096];
    if ((s->map && !seq_name(map, sizeof map, s->map, frame)) ||
        (s->ffmpeg_maps && !seq_name(ff, sizeof ff, s->ffmpeg_maps, frame)))
        return wp_error_set(err, WP_ERR_USAGE, "--write-map: name too long");
    if (kind->layout.separate)
        return wp_error_set(err, WP_ERR_USAGE, "--write-map: the input must be one file, "
                            "not six faces");
    if (s->ffmpeg_maps && (size[0] > 65535 || size[1] > 65535))
        return wp_error_set(err, WP_ERR_USAGE, "--write-ffmpeg-maps: the input is wider "
                            "than 16-bit indices reach");
    wp_image *m[2] = {0};
    wp_status st = positions(kind, size, dst, out_layout, ro, m, err);
    if (st == WP_OK && s->map) {
        wp_write_options wo;
        cli_write_options(o, &wo);
        wo.type = WP_TYPE_FLOAT;
        wo.format = "exr";
        wo.compression = NULL;
        st = wp_image_write(m[0], map, &wo, err);
    }
    for (int axis = 0; axis < 2 && st == WP_OK && s->ffmpeg_maps; axis++)
        st = ffmpeg_map(o, m[1], size, axis, ff, err);
    wp_image_destroy(m[0]);
    wp_image_destroy(m[1]);
    return st;
}

typedef struct convert_ctx {
    cli_opts *o;
    const seq_opts *s;
    const cli_conversion *c;
    int first;
} convert_ctx;

static wp_status convert_frame(void *user, int frame, const char *outp, int threads,
                               bool progress, wp_error *err)
{
    convert_ctx *x = user;
    const cli_opts *o = x->o;
    const cli_conversion *c = x->c;
    char in[4096];
    if (!seq_name(in, sizeof in, o->pos[0], frame))
        return wp_error_set(err, WP_ERR_USAGE, "%s: name too long", o->pos[0]);
    wp_color *color = NULL;
    wp_image *inputs[6] = {0}, *outputs[6] = {0};
    wp_envmap_kind kind;
    int nout = 0, size[2];
    wp_source *src = cli_load_kind(o, in, c->in_projection, c->in_layout, c->in_fallback,
                                   &color, inputs, &kind, size);
    int w, h;
    wp_envmap_default_size(src, c->out_cls, o->size_w, &w, &h);
    if (o->size_h) {
        w = o->size_w;
        h = o->size_h;
    }
    cli_check_output_size(o, w, h, c->out_cls->planes);
    wp_proj dst;
    wp_resample_options ro;
    cli_resample_options(o, &ro);
    wp_envmap_apply_pose(&kind, ro.rotation); /* a GPano pose, levelled */
    ro.threads = threads;
    if (!progress)
        ro.progress = NULL;
    wp_status st = wp_proj_init(&dst, c->out_cls, w, h, err);
    if (st == WP_OK)
        st = wp_envmap_render(src, &dst, c->out_layout, inputs[0], &ro, outputs, &nout, err);
    if (progress)
        cli_progress_done();
    bool numbered = (x->s->map && seq_has_number(x->s->map)) ||
                    (x->s->ffmpeg_maps && seq_has_number(x->s->ffmpeg_maps));
    if (st == WP_OK && (frame == x->first || numbered))
        st = seq_write_maps(o, x->s, &kind, size, &dst, c->out_layout, &ro, frame, err);
    if (st == WP_OK)
        st = cli_write(o, color, outp, outputs, nout, err);
    for (int i = 0; i < 6; i++) {
        wp_image_destroy(inputs[i]);
        wp_image_destroy(outputs[i]);
    }
    wp_source_destroy(src);
    wp_color_destroy(color);
    return st;
}

int seq_convert(cli_opts *o, const seq_opts *s, const cli_conversion *c)
{
    if (c->out_cls->planes == 6 && o->size_h && o->size_h != o->size_w)
        cli_usage_error("--size: cube faces are square (got %dx%d)", o->size_w, o->size_h);
    bool numbered = seq_has_number(o->pos[0]) || seq_has_number(o->pos[1]);
    convert_ctx x = {o, s, c, s->range ? s->first : 0};
    if (!numbered && !s->range && !seq_is_stream(s, o->pos[0], o->pos[1])) {
        wp_error err = {0};
        cli_check_outputs(o, o->pos[1]);
        if (convert_frame(&x, 0, o->pos[1], o->threads, true, &err) != WP_OK)
            cli_fail(&err);
        return 0;
    }
    return seq_run(o, s, NULL, o->pos[0], o->pos[1], convert_frame, &x);
}
