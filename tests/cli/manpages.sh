#!/usr/bin/env bash
# Each tool's man page lists exactly the options its --help lists, and the
# EXAMPLES in the man page run as written. --help and --version exit 0.
. "$(dirname "$0")/lib.sh"

tools="latlong2cube cube2latlong envgen diffusemap mipcube fisheye2halfcube envshade cube2omnimax cube2persp envinfo envconvert"
for tool in $tools; do
    page="$S/man/$tool.1"
    check "$tool has a man page" test -f "$page"
    check "$tool --help exits 0" sh -c "$tool --help > help_$tool.txt"
    check "$tool --help starts with Usage" grep -q "^Usage: $tool " help_$tool.txt
    check "$tool --version" sh -c "$tool --version | grep -q '^$tool (worldproj) [0-9]'"
    grep -oE '^  (-[A-Za-z], )?--[a-z][a-z-]*|^      --[a-z][a-z-]*' help_$tool.txt |
        grep -oE -- '--[a-z-]+' | sort -u > help_opts_$tool
    sed -n '/^\.SH OPTIONS/,/^\.SH /p' "$page" | grep '^\.B ' | sed 's/\\-/-/g' |
        grep -oE -- '--[a-z][a-z-]*' | sort -u > man_opts_$tool
    checks=$((checks + 1))
    if ! diff help_opts_$tool man_opts_$tool > opts_diff_$tool; then
        fail "$tool: --help and the man page list different options (< help, > man):"
        sed 's/^/    /' opts_diff_$tool
    fi
    checks=$((checks + 1))
    [ "$(wc -l < help_opts_$tool)" -gt 5 ] || fail "$tool: too few options parsed from --help"
    # EXAMPLES, run in a directory of their own.
    mkdir -p "ex_$tool"
    sed -n '/^\.SH EXAMPLES/,/^\.SH /p' "$page" | sed -n '/^\.EX/,/^\.EE/p' |
        grep -v '^\.E[XE]' | sed 's/\\-/-/g; s/\\\\/\\/g' > "ex_$tool/examples.sh"
    checks=$((checks + 1))
    [ -s "ex_$tool/examples.sh" ] || fail "$tool: no EXAMPLES"
    while IFS= read -r line; do
        [ -n "$line" ] || continue
        check "$tool example: $line" sh -c "cd ex_$tool && $line"
    done < "ex_$tool/examples.sh"
    if command -v groff >/dev/null 2>&1; then
        check "$tool man page renders without warnings" \
            sh -c "groff -man -Tutf8 -ww -z '$page' 2>&1 | (! grep .)"
    fi
done
finish
