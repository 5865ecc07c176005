/* fuzz_seq.c — tools/seq.c's readers of untrusted text: the first byte
 * picks one, the rest is its input.
 *   0: a frame-name pattern, named for frames 0, 7 and the largest, into
 *      buffers of several sizes (a name that does not fit must say so);
 *   1: a camera path, then its orientation at times around its keys;
 *   2: a batch template ({name}, {n}) for a few input names;
 *   3: --frames values, through seq_handle (a bad value is a usage error:
 *      seq.c's copy of exit is fuzz_exit, as in fuzz_options.c).
 */
#include "fuzz.h"

#include <math.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>

#include "seq.h"

_Noreturn void fuzz_exit(int status);

static jmp_buf back;

_Noreturn void fuzz_exit(int status)
{
    longjmp(back, status + 1);
}

static void names(const char *pattern)
{
    static const size_t sizes[] = {1, 8, 64, 300, 4096};
    static const int frames[] = {0, 7, SEQ_MAX_FRAME};
    char buf[4096];
    (void)seq_has_number(pattern);
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 3; k++)
            if (seq_name(buf, sizes[i], pattern, frames[k]) && strlen(buf) >= sizes[i])
                abort();
}

static void path(const char *text, size_t n)
{
    seq_path p;
    wp_error err = {0};
    if (seq_path_parse(&p, text, n, "fuzz", &err) != WP_OK)
        return;
    double R[3][3];
    for (int i = 0; i < p.count && i < 64; i++)
        for (double dt = -1; dt <= 1; dt += 0.5) {
            seq_path_at(&p, p.key[i].frame + dt, R);
            for (int j = 0; j < 9; j++)
                if (!isfinite(R[j / 3][j % 3]))
                    abort();
        }
    seq_path_free(&p);
}

static void batch(const char *tmpl)
{
    static const char *const ins[] = {"", "a", "dir/sky.jpg", ".hidden", "x.y.z", "d/"};
    for (int i = 0; i < 6; i++)
        free(seq_batch_name(tmpl, ins[i], i * 1000003));
}

static void frames(const char *v)
{
    seq_opts s = {0};
    if (setjmp(back) == 0)
        (void)seq_handle(&s, OPT_SEQ_FRAMES, v);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1 || size > 1 << 16)
        return 0;
    char *text = malloc(size);
    if (!text)
        return 0;
    memcpy(text, data + 1, size - 1);
    text[size - 1] = 0; /* the C-string readers see up to the first NUL */
    switch (data[0] % 4) {
    case 0: names(text); break;
    case 1: path(text, size - 1); break;
    case 2: batch(text); break;
    case 3: frames(text); break;
    }
    free(text);
    return 0;
}
