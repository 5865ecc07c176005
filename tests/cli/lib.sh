# lib.sh — sourced by every CLI and pipeline test (private to tests/).
#
# Runs the built tools as real processes in a fresh temporary directory.
# check/expect_status record failures and go on; finish prints the count
# and exits 0, 1, or 77 (skipped).
set -u
B=${WORLDPROJ_BUILD:?run through meson test}
S=${WORLDPROJ_SOURCE:?run through meson test}
DATA=${WORLDPROJ_DATA:-$S/../shared/data}
export PATH="$B/tools:$B/tests:$PATH"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/wptest.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK" || exit 1
checks=0
failures=0

fail() {
    failures=$((failures + 1))
    echo "FAIL: $*"
}

# check DESCRIPTION COMMAND...: the command must succeed.
check() {
    local what=$1
    shift
    checks=$((checks + 1))
    if ! "$@" >"$WORK/.out" 2>&1; then
        fail "$what"
        sed 's/^/    /' "$WORK/.out" | head -20
    fi
}

# expect_status STATUS DESCRIPTION COMMAND...: the command must exit with
# STATUS and print exactly one line on standard error, "TOOL: ..." (a
# usage error, 64, may add the line "Try 'TOOL --help' ..."). TOOL is the
# command's name, or $TOOL when the command is a shell.
expect_status() {
    local want=$1 what=$2
    shift 2
    checks=$((checks + 1))
    "$@" >"$WORK/.stdout" 2>"$WORK/.stderr"
    local got=$?
    local lines tool=${TOOL:-$(basename "$1")}
    lines=$(grep -v "^Try '$tool --help'" "$WORK/.stderr" | wc -l)
    if [ "$got" != "$want" ]; then
        fail "$what: exit status $got, expected $want"
        sed 's/^/    /' "$WORK/.stderr" | head -5
    elif [ "$lines" != 1 ] || ! grep -q "^$tool: " "$WORK/.stderr"; then
        fail "$what: expected one line 'TOOL: ...' on stderr, got $lines:"
        sed 's/^/    /' "$WORK/.stderr" | head -5
    elif [ -s "$WORK/.stdout" ]; then
        fail "$what: wrote to standard output"
    fi
}

need_data() {
    if [ ! -d "$DATA" ]; then
        echo "SKIP: test images not found (expected ../shared/data beside the repository, or \$WORLDPROJ_DATA)"
        exit 77
    fi
}

finish() {
    echo "$checks checks, $failures failed"
    [ "$failures" = 0 ] || exit 1
    [ "$checks" -gt 0 ] || exit 77
    exit 0
}
