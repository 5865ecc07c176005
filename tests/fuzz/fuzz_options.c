/* fuzz_options.c — the shared command line: the input is arguments, one a
 * line, parsed by tools/cli.c's cli_parse for a tool taking every shared
 * option, then the cube layout they name (--layout, --face-order,
 * --face-rotation), --rotate, --size, --max-pixels and the rest.
 *
 * cli.c ends a bad command line with exit(64); this target's copy of cli.c
 * is compiled with exit renamed to fuzz_exit (meson does that), which
 * jumps back here instead, so that every input returns. */
#include "fuzz.h"

#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

_Noreturn void fuzz_exit(int status);

static jmp_buf back;

_Noreturn void fuzz_exit(int status)
{
    longjmp(back, status + 1);
}

static const int shared[] = {OPT_SIZE, OPT_FILTER, OPT_SUPERSAMPLE, OPT_LAYOUT,
                             OPT_FACE_ORDER, OPT_FACE_ROTATION, OPT_PROJECTION,
                             OPT_ROTATE, OPT_TYPE, OPT_COMPRESSION, OPT_FORMAT,
                             OPT_CS_IN, OPT_CS_OUT, OPT_THREADS, OPT_QUIET,
                             OPT_HELP, OPT_VERSION, 0};

static const cli_tool tool = {
    .name = "fuzz",
    .summary = "fuzzing the shared options",
    .usage = "[options] ARGS...",
    .shared = shared,
    .positional = -1,
};

/* Parses a command line; a usage error jumps back to here. */
static void parse(int argc, char **argv)
{
    static cli_opts o;
    if (setjmp(back) == 0) {
        cli_parse(&tool, argc, argv, &o);
        wp_layout storage;
        (void)cli_layout(&o, &storage);
    }
    /* cli_parse allocates nothing: its positional arguments are argv's. */
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    enum { MAXARG = 32 };
    static char buf[4096];
    static char *argv[MAXARG + 1];
    if (size >= sizeof buf)
        size = sizeof buf - 1;
    memcpy(buf, data, size);
    buf[size] = '\0';
    int argc = 0;
    argv[argc++] = "fuzz";
    char *p = buf;
    while (argc < MAXARG && p <= buf + size) {
        argv[argc++] = p;
        char *nl = memchr(p, '\n', (size_t)(buf + size - p));
        if (!nl)
            break;
        *nl = '\0';
        p = nl + 1;
    }
    argv[argc] = NULL;
    fflush(stdout); /* --help and --version print */
    parse(argc, argv);
    return 0;
}
