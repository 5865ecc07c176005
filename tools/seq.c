/* seq.c — frame sequences (see seq.h).
 *
 * Frames run on worker threads that take the next frame number from a
 * shared counter; the main thread waits on a condition variable and
 * redraws the bar (frames done, frames per second over the run so far,
 * the time left at that rate) whenever a frame finishes. The first
 * failure stops the hand-out; frames already started finish, so that
 * every output that exists is complete and a rerun with --skip-existing
 * picks up where this one stopped.
 */
#include "seq.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* ---- names ---- */

/* Length of a frame-number token at p (0 if none); *width its padding. */
static int number_token(const char *p, int *width)
{
    if (*p == '#') {
        int n = 0;
        while (p[n] == '#')
            n++;
        *width = n;
        return n;
    }
    if (p[0] == '%') {
        int n = 1, w = 0;
        if (p[n] == '0')
            n++;
        while (p[n] >= '0' && p[n] <= '9' && w < 100)
            w = 10 * w + (p[n++] - '0');
        if (p[n] == 'd') {
            *width = w;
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
        char piece[64];
        const char *text = piece;
        size_t tl;
        if (p[0] == '%' && p[1] == '%') {
            text = "%";
            tl = 1;
            p += 2;
        } else if (n) {
            tl = (size_t)snprintf(piece, sizeof piece, "%0*d", w, frame);
            p += n;
        } else {
            text = p;
            tl = 1;
            p++;
        }
        if (len + tl >= size)
            return false;
        memcpy(buf + len, text, tl);
        len += tl;
    }
    buf[len] = 0;
    return true;
}

/* ---- camera paths ---- */

wp_status seq_path_read(seq_path *p, const char *path, wp_error *err)
{
    memset(p, 0, sizeof *p);
    FILE *f = fopen(path, "r");
    if (!f)
        return wp_error_set(err, WP_ERR_NOINPUT, "%s: %s", path, strerror(errno));
    char line[1024];
    int cap = 0, lineno = 0;
    wp_status s = WP_OK;
    while (s == WP_OK && fgets(line, sizeof line, f)) {
        lineno++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        double fr, y, pi, r;
        char tail[2];
        int n = sscanf(line, "%lf %lf %lf %lf %1s", &fr, &y, &pi, &r, tail);
        if (n <= 0)
            continue;
        if (n != 4 || !isfinite(fr) || !(fabs(y) <= 3600 && fabs(pi) <= 3600 && fabs(r) <= 3600)) {
            s = wp_error_set(err, WP_ERR_DATA,
                             "%s: line %d: expected FRAME YAW PITCH ROLL", path, lineno);
            break;
        }
        if (p->count && !(fr > p->key[p->count - 1].frame)) {
            s = wp_error_set(err, WP_ERR_DATA,
                             "%s: line %d: frame %g does not follow frame %g", path,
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
        wp_rotation_from_ypr(p->key[p->count].R, y, pi, r);
        p->count++;
    }
    if (s == WP_OK && ferror(f))
        s = wp_error_set(err, WP_ERR_IO, "%s: %s", path, strerror(errno));
    if (s == WP_OK && p->count == 0)
        s = wp_error_set(err, WP_ERR_DATA, "%s: no keyframes", path);
    fclose(f);
    if (s != WP_OK)
        seq_path_free(p);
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

/* ---- inputs ---- */

void seq_input_load(const cli_opts *o, const char *pattern, int frame,
                    const wp_proj_class *fallback, seq_input *in)
{
    char name[4096];
    memset(in, 0, sizeof *in);
    if (!seq_name(name, sizeof name, pattern, frame))
        cli_usage_error("%s: name too long", pattern);
    wp_layout custom;
    in->src = cli_load(o, name, o->from, cli_in_layout(o, &custom), fallback,
                       &in->color, in->img);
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
                          OPT_HELP, OPT_VERSION, 0};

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
    if (end == v || *end || a < 0 || b < a || b > 9999999)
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
    default: return false;
    }
}

/* ---- running ---- */

typedef struct run {
    const seq_opts *s;
    const char *out_pattern;
    seq_frame_fn fn;
    void *ctx;
    int *frames, count, next, done, threads_each;
    bool failed, progress_each;
    wp_error err;
    pthread_mutex_t lock;
    pthread_cond_t changed;
} run;

static void *worker(void *arg)
{
    run *r = arg;
    pthread_mutex_lock(&r->lock);
    while (!r->failed && r->next < r->count) {
        int f = r->frames[r->next++];
        pthread_mutex_unlock(&r->lock);
        char name[4096];
        wp_error err = {0};
        wp_status st = seq_name(name, sizeof name, r->out_pattern, f)
                           ? r->fn(r->ctx, f, name, r->threads_each, r->progress_each, &err)
                           : wp_error_set(&err, WP_ERR_USAGE, "%s: name too long",
                                          r->out_pattern);
        pthread_mutex_lock(&r->lock);
        r->done++;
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

int seq_run(const cli_opts *o, const seq_opts *s, const seq_path *path,
            const char *in_pattern, const char *out_pattern, seq_frame_fn fn,
            void *ctx)
{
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
    run r = {.s = s, .out_pattern = out_pattern, .fn = fn, .ctx = ctx};
    r.frames = malloc(sizeof *r.frames * (size_t)count);
    if (!r.frames) {
        fprintf(stderr, "%s: out of memory\n", cli_progname);
        return 70;
    }
    char name[4096];
    for (int f = first; f <= last; f++) {
        if (s->skip_existing && seq_has_number(out_pattern) &&
            seq_name(name, sizeof name, out_pattern, f) && access(name, F_OK) == 0)
            continue;
        if (in_pattern && seq_has_number(in_pattern)) {
            if (!seq_name(name, sizeof name, in_pattern, f))
                cli_usage_error("%s: name too long", in_pattern);
            if (!input_exists(name)) {
                fprintf(stderr, "%s: %s: input frame %d is missing\n", cli_progname,
                        name, f);
                free(r.frames);
                return 66;
            }
        }
        r.frames[r.count++] = f;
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
    while (r.done < r.count && !(r.failed && r.done >= r.next)) {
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
    free(r.frames);
    if (r.failed)
        return cli_report(&r.err);
    return 0;
}

int seq_main(const cli_opts *o, const seq_opts *s, seq_path *path, seq_input *still,
             seq_frame_fn fn)
{
    wp_error err = {0};
    if (s->path && seq_path_read(path, s->path, &err) != WP_OK)
        cli_fail(&err);
    if (!seq_has_number(o->pos[0]))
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
