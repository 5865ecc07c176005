#!/usr/bin/env bash
# Hostile inputs through every tool, and the reliability promises each
# tool keeps (man pages, EXIT STATUS):
# - damaged files: truncations of real files at many offsets, bytes
#   changed at random, headers claiming huge sizes (valid PNG CRCs),
#   too many channels; each run under a memory limit (ulimit -v) and a
#   time limit must exit 0 or 65 with one line "tool: FILE: problem" on
#   standard error, nothing on standard output, no output file after a
#   failure, no temporary file ever; a truncated file read without error
#   must give exactly the intact file's result;
# - NaN/Inf/negative/denormal samples, 1–7 channels of every pixel type;
# - layout-shape errors with both sizes in the message, the smallest legal
#   inputs; limits (--max-pixels) on inputs and outputs;
# - signals, devices, pipes, colour configuration, reproducible bytes.
#
# The tool table says how to run each tool: a tool that reads an image
# joins by adding its line (name, output name, a good input, options).
. "$(dirname "$0")/lib.sh"
command -v python3 >/dev/null || { echo "SKIP: python3 makes the hostile files"; exit 77; }
GEN="python3 $S/tests/cli/hostile.py"
MEM_KB=${WORLDPROJ_HOSTILE_MEM_KB:-2000000}
SECS=${WORLDPROJ_HOSTILE_SECS:-60}
# AddressSanitizer reserves terabytes of address space: no ulimit -v there.
# It also makes every run several times slower: there, a sparser sample of
# the truncated and changed files (the forged files and special pixels
# all the same).
first_every=2 other_every=10
if ldd "$B/tools/latlong2cube" 2>/dev/null | grep -q libasan; then
    MEM_KB=unlimited first_every=4 other_every=20
fi

# TOOL OUTPUT GOOD-INPUT [OPTIONS...]
TOOLS="latlong2cube out.exr sky.exr
cube2latlong out.exr sky_cube.exr
fisheye2halfcube out.exr fish.exr
diffusemap out.exr sky.exr --size 8
mipcube out.exr sky.exr --size 8
envshade out.exr sky.exr --size 8 --face 8
cube2omnimax out.exr sky_cube.exr --size 16
cube2persp out.exr sky_cube.exr --size 16x16"

limited() { # COMMAND...: under the memory and time limits
    (ulimit -v "$MEM_KB"; exec timeout -k 5 "$SECS" "$@")
}

no_temp() { # WHAT: no temporary output (.out.exr.XXXXXX.exr) left
    checks=$((checks + 1))
    if ls -A | grep -q '^\.out\.'; then
        fail "$1: temporary file left: $(ls -A | grep '^\.out\.' | head -3)"
        rm -f .out.*
    fi
}

# hostile TOOL OUT FILE ALLOWED [REFERENCE] [OPTIONS...]: one run; with a
# REFERENCE output, success must reproduce it exactly.
hostile() {
    local tool=$1 out=$2 file=$3 allowed=$4 ref=${5:-}
    shift 5
    checks=$((checks + 1))
    rm -f "$out"
    limited "$tool" -q "$@" "$file" "$out" >.stdout 2>.stderr
    local got=$?
    case " $allowed " in
    *" $got "*) ;;
    *) fail "$tool $file: exit status $got, expected one of $allowed"
       sed 's/^/    /' .stderr | head -5
       return ;;
    esac
    if [ -s .stdout ]; then
        fail "$tool $file: wrote to standard output"
    elif [ "$got" != 0 ]; then
        grep -v "^$tool: [^ ]*: warning: " .stderr > .errors
        if [ "$(wc -l <.errors)" != 1 ] || ! grep -q "^$tool: " .errors; then
            fail "$tool $file: expected one line '$tool: ...' on stderr, got:"
            sed 's/^/    /' .stderr | head -5
        elif ! grep -qF "$file" .stderr; then
            fail "$tool $file: the message does not name the file: $(cat .stderr)"
        elif [ -e "$out" ]; then
            fail "$tool $file: output left after a failure"
        fi
    elif grep -v "^$tool: " .stderr | grep -q .; then
        fail "$tool $file: noise on stderr: $(head -2 .stderr)"
    elif [ -n "$ref" ] && ! cmp -s "$out" "$ref"; then
        fail "$tool $file: damaged input read without error, output differs from the intact file's"
    fi
    no_temp "$tool $file"
}

# Real files to damage: every format and EXR compression the tools meet.
envgen --size 32 sky sky.exr
envgen --size 16 --projection cube sky sky_cube.exr
envgen --size 64 --projection equidistant sky fish.exr
oiiotool sky.exr --ch R,G,B -o sky.png >/dev/null 2>&1
oiiotool sky.exr --ch R,G,B -o sky.jpg >/dev/null 2>&1
oiiotool sky.exr -o sky.hdr >/dev/null 2>&1
oiiotool sky.exr --compression piz -o sky_piz.exr >/dev/null 2>&1
oiiotool sky.exr --tile 16 16 -o sky_tiled.exr >/dev/null 2>&1
oiiotool sky.exr -d uint16 -o sky.tif >/dev/null 2>&1
oiiotool sky_cube.exr --compression dwaa -o cube_dwaa.exr >/dev/null 2>&1
real="sky.exr sky_cube.exr sky.png sky.jpg sky.hdr sky_piz.exr sky_tiled.exr sky.tif cube_dwaa.exr fish.exr"
for f in $real; do
    check "made $f" test -s "$f"
done
$GEN forged forged
$GEN pixels pixels
$GEN truncate cut $real
$GEN flip flip $real

# Every tool over every hostile file: forged headers refused with 65
# (never out of memory, 70); truncations refused or, when what is missing
# is no pixel data, the intact file's result; changed bytes read or
# refused. Every tool sees the forged files and the special pixels; the
# first tool every other truncation and changed file, the others one in
# ten (all of them, for every tool, with WORLDPROJ_HOSTILE_ALL=1).
every=$first_every
[ "${WORLDPROJ_HOSTILE_ALL:-0}" = 1 ] && every=1
while read -r tool out good opts; do
    for f in $real; do
        limited $tool -q $opts "$f" "ref_${tool}_$f.exr" >/dev/null 2>&1 || rm -f "ref_${tool}_$f.exr"
    done
    n=0
    for f in forged/*; do hostile "$tool" "$out" "$f" 65 "" $opts; done
    for f in cut/*; do
        n=$((n + 1))
        [ $((n % every)) = 0 ] || continue
        base=${f#cut/}
        base=${base%_cut*}.${f##*.}
        hostile "$tool" "$out" "$f" "0 65" "ref_${tool}_$base.exr" $opts
        [ -e "ref_${tool}_$base.exr" ] || [ ! -e "$out" ] ||
            { checks=$((checks + 1)); fail "$tool $f: truncated file accepted where the intact one is not"; }
    done
    for f in flip/*; do
        n=$((n + 1))
        [ $((n % every)) = 0 ] || continue
        hostile "$tool" "$out" "$f" "0 65" "" $opts
    done
    for f in pixels/*; do hostile "$tool" "$out" "$f" "0 65" "" $opts; done
    every=$other_every
    [ "${WORLDPROJ_HOSTILE_ALL:-0}" = 1 ] && every=1
done <<<"$TOOLS"

# Non-finite samples: replaced by 0 and counted in one warning, output
# finite; --strict refuses them. Every EXR pixel type and 1–7 channels
# are read, their channel count kept.
for f in special special_half; do
    expect_status 0 "$f: read with a warning" latlong2cube -q "pixels/$f.exr" o_$f.exr
    check "$f: one warning counting the samples" grep -q "^latlong2cube: pixels/$f.exr: warning: [0-9]* NaN or infinite samples replaced by 0" .stderr
    check "$f: output finite" sh -c "wpcheck stats o_$f.exr | (! grep -qi 'nan\|inf')"
    expect_status 65 "$f: --strict refuses" latlong2cube -q --strict "pixels/$f.exr" o_strict.exr
    check "$f: --strict leaves no output" test ! -e o_strict.exr
done
for n in 1 2 3 4 5 6 7; do
    for t in uint half float; do
        check "$n channels of $t read" latlong2cube -q --size 4 "pixels/ch${n}_$t.exr" ch.exr
        check "$n channels of $t kept" sh -c "wpcheck info ch.exr | grep -qx 'channels $n'"
    done
done
# Values beyond half's range become its largest finite value.
oiiotool --pattern constant:color=1e6,-1e6,7 8x4 3 -d float -o bright.exr >/dev/null 2>&1
check "beyond half: written" latlong2cube -q --type half --filter nearest --size 2 bright.exr bright_half.exr
check "beyond half: clamped to 65504, not Inf" sh -c 'wpcheck stats bright_half.exr | grep "channel 0" | grep -q "max 65504"'

# Shapes: the message gives the sizes; the smallest legal inputs work.
check "2x1 latlong" latlong2cube -q pixels/latlong_2x1.exr small_cube.exr
check "1-pixel faces (1x6 strip), named" cube2latlong -q --in-layout exr pixels/cube_1x6.exr small_ll.exr
expect_status 65 "1-pixel faces, unnamed: nothing to identify them by" cube2latlong -q pixels/cube_1x6.exr small_ll.exr
check "…the message names the option" grep -q -- "--in-layout exr" .stderr
for tag in px nx py ny pz nz; do oiiotool --create 1x1 3 -o one_$tag.exr >/dev/null 2>&1; done
check "1-pixel face files" cube2latlong -q 'one_%s.exr' small_faces.exr
for tag in px nx py ny pz nz; do oiiotool --create 4x4 3 -o f_$tag.exr >/dev/null 2>&1; done
oiiotool --create 4x3 3 -o f_pz.exr >/dev/null 2>&1
expect_status 65 "face not square" cube2latlong 'f_%s.exr' o.exr
check "message gives the face's size" grep -q "4.3" .stderr
oiiotool --create 5x5 3 -o f_pz.exr >/dev/null 2>&1
expect_status 65 "face files of different sizes" cube2latlong 'f_%s.exr' o.exr
check "message gives both sizes" sh -c 'grep -q "5.5" .stderr && grep -q "4.4" .stderr'
oiiotool --create 12x15 3 -o badcross.exr >/dev/null 2>&1
expect_status 65 "vcross of the wrong proportions" cube2latlong --layout vcross badcross.exr o.exr
check "message gives the size" grep -q "12.15" .stderr
oiiotool --create 9x8 3 -o square.exr >/dev/null 2>&1
expect_status 65 "latlong far from 2:1" latlong2cube square.exr o.exr
check "message gives the size" grep -q "9.8" .stderr

# Limits: --max-pixels refuses inputs (65) and outputs (64) before
# allocating; --size alone is capped too.
expect_status 65 "input beyond --max-pixels" latlong2cube --max-pixels 100 sky.exr o.exr
check "message gives the size and the limit" sh -c 'grep -q "64.32" .stderr && grep -q 100 .stderr'
expect_status 64 "output beyond --max-pixels" latlong2cube --max-pixels 5000 --size 64 sky.exr o.exr
expect_status 64 "--size beyond the default limit" cube2latlong --size 1000000 sky_cube.exr o.exr
expect_status 64 "--size beyond the limit (envgen)" envgen --size 50000x50000 sky o.exr
expect_status 64 "bad --max-pixels" latlong2cube --max-pixels -3 sky.exr o.exr
check "no output after refused sizes" test ! -e o.exr

# Outputs: a directory is refused, a character device written to (as a
# shell redirection would), never replaced; a failed run leaves an
# existing output byte-identical; signals remove the temporary file.
mkdir -p adir
expect_status 73 "output names a directory" latlong2cube sky.exr adir
check "output names a device: written to" latlong2cube sky.exr /dev/null
check "output names a device: still a device" test -c /dev/null
cp sky_cube.exr keep.exr
expect_status 65 "failed run over an existing file" latlong2cube cut/sky_cut60.exr keep.exr
check "existing output byte-identical" cmp keep.exr sky_cube.exr
envgen --size 512 sky big.exr
for sig in INT TERM HUP; do
    # Kill the run while it writes (the temporary file exists), else just
    # after: neither may leave anything behind.
    rm -f sig.exr .sig.exr.*
    latlong2cube -q --filter nearest --compression piz --size 1024 big.exr sig.exr 2>/dev/null &
    pid=$!
    for i in $(seq 1 400); do
        ls -A | grep -q '^\.sig\.exr\.' && break
        kill -0 $pid 2>/dev/null || break
        sleep 0.02
    done
    kill -$sig $pid 2>/dev/null
    wait $pid
    status=$?
    checks=$((checks + 1))
    if ls -A | grep -q '^\.sig\.exr\.'; then
        fail "SIG$sig: temporary file left"
    fi
    checks=$((checks + 1))
    [ "$status" = 0 ] || [ ! -e sig.exr ] || fail "SIG$sig: killed run (status $status) left an output"
done

# Pipes: a closed pipe ends the run with 74 and no message; /dev/full
# fails clearly; stdin is sniffed.
envgen --size 256 sky - 2>epipe.err | head -c 10 >/dev/null
status=${PIPESTATUS[0]}
checks=$((checks + 1))
[ "$status" = 74 ] || fail "EPIPE: exit status $status, expected 74"
checks=$((checks + 1))
[ ! -s epipe.err ] || fail "EPIPE: noise on stderr: $(head -2 epipe.err)"
if [ -w /dev/full ]; then
    TOOL=latlong2cube expect_status 74 "writing to /dev/full" sh -c 'latlong2cube -q sky.exr - > /dev/full'
    check "the /dev/full message says why" grep -q "No space left" .stderr
fi
for f in sky.png sky.jpg sky.hdr sky.tif sky_piz.exr; do
    check "stdin sniffed: $f" sh -c "latlong2cube -q - o_stdin.exr < $f"
done
TOOL=latlong2cube expect_status 65 "truncated stdin" sh -c 'latlong2cube -q - o.exr < cut/sky_cut60.png'

# Colour configuration: a broken $OCIO or an unknown colour space fails
# with 78 before any output is written.
printf 'ocio_profile_version: 2\nroles: {\n' > bad.ocio
OCIO=$PWD/bad.ocio expect_status 78 "broken \$OCIO" latlong2cube sky.exr o.exr
OCIO=$PWD/missing.ocio expect_status 78 "missing \$OCIO" latlong2cube sky.exr o.exr
expect_status 78 "unknown colour space" latlong2cube --colorspace-in nosuchspace sky.exr o.exr
expect_status 78 "unknown output colour space" latlong2cube --colorspace-out nosuchspace sky.exr o.exr
check "no output after colour errors" test ! -e o.exr

# Reproducible: the same bytes for any thread count and any run.
while read -r tool out good opts; do
    check "$tool: -j 1" $tool -q -j 1 $opts "$good" r1.exr
    check "$tool: -j 2" $tool -q -j 2 $opts "$good" r2.exr
    check "$tool: run again" $tool -q -j 2 $opts "$good" r3.exr
    check "$tool: same bytes for 1 and 2 threads" cmp r1.exr r2.exr
    check "$tool: same bytes run after run" cmp r2.exr r3.exr
done <<<"$TOOLS"
check "envgen: same bytes for 1 and 2 threads" sh -c 'envgen -j 1 --size 16 sky e1.exr && envgen -j 2 --size 16 sky e2.exr && cmp e1.exr e2.exr'

# Every man page documents every exit status and the limit options.
for page in "$S"/man/*.1; do
    for code in 64 65 66 70 73 74 78; do
        check "$(basename "$page"): EXIT STATUS lists $code" \
            sh -c "sed -n '/^\.SH EXIT STATUS/,/^\.SH /p' '$page' | grep -q '^\.B $code\$'"
    done
done
finish
