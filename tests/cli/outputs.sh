#!/usr/bin/env bash
# Outputs as the man pages promise them (EXIT STATUS, FILES):
# - a full disk (a small tmpfs mounted here; ulimit -f) is status 74 in
#   every format, the existing file untouched and nothing left behind;
# - only regular files are replaced: a FIFO or a device is written to, a
#   symlink's target is replaced, a file keeps its mode, a file the user
#   cannot write is refused (73) as a shell redirection refuses it; the
#   temporary name fits wherever the output name fits;
# - several files (six faces, mip levels, coefficients) are replaced all
#   together or not at all;
# - every output check (terminal, directory, writability, format) is made
#   before any work: a bad output wins over a missing input; batch outputs
#   that collide are refused, a batch's output directory is created;
# - signals to real processes mid-work leave no file behind, in batches
#   and through mipcube's standard output too;
# - a closed output pipe is status 74 and silence, in every tool;
# - formats without alpha (Radiance HDR, JPEG) get RGB and a warning.
. "$(dirname "$0")/lib.sh"

leftovers() { # DIR: temporary files (".NAME.XXXXXX.ext") left in DIR
    ls -A "$1" | grep '^\.' | grep -v '^\.\(stdout\|stderr\|out\|errors\)$'
}
no_leftovers() { # WHAT DIR
    checks=$((checks + 1))
    local left
    left=$(leftovers "$2")
    [ -z "$left" ] || fail "$1: left behind: $(echo $left | head -c 200)"
}

envgen --size 32 sky sky.exr
envgen --size 16 --projection cube sky sky_cube.exr
envgen --size 64 --projection equidistant sky fish.exr
envgen --size 256 sky big.exr

# ---- a full disk -------------------------------------------------------
full=$WORK/full
mkdir -p "$full"
if mount -t tmpfs -o size=1m tmpfs "$full" 2>/dev/null; then
    trap 'umount "$full" 2>/dev/null; rm -rf "$WORK"' EXIT
    for ext in bmp tga sgi fits tif png jpg hdr exr ppm; do
        rm -rf "${full:?}"/*
        if ! latlong2cube -q --size 16 sky.exr "$full/good.$ext" 2>/dev/null; then
            echo "note: .$ext cannot be written here; not tried on a full disk"
            continue
        fi
        cp "$full/good.$ext" "good.$ext"
        dd if=/dev/zero of="$full/filler" bs=4k 2>/dev/null
        TOOL=latlong2cube expect_status 74 ".$ext on a full disk" \
            latlong2cube -q --size 64 sky.exr "$full/good.$ext"
        check ".$ext on a full disk: the message says why" grep -q "No space left" .stderr
        check ".$ext on a full disk: existing file untouched" cmp "$full/good.$ext" "good.$ext"
        no_leftovers ".$ext on a full disk" "$full"
        rm -f "$full/filler"
        TOOL=latlong2cube expect_status 74 ".$ext on a full disk, new file" \
            sh -c "dd if=/dev/zero of='$full/filler' bs=4k 2>/dev/null; latlong2cube -q --size 64 sky.exr '$full/new.$ext'"
        check ".$ext on a full disk: no new file" test ! -e "$full/new.$ext"
        no_leftovers ".$ext on a full disk, new file" "$full"
    done
    # Six faces: the third cannot be written, the first two are not
    # replaced either.
    rm -rf "${full:?}"/*
    latlong2cube -q --size 8 --compression none sky.exr "$full/f_%s.exr"
    for t in px nx py ny pz nz; do cp "$full/f_$t.exr" "old_$t.exr"; done
    # Room for two 128-pixel faces (197 KB each), not three.
    avail=$(df -k --output=avail "$full" | tail -1)
    dd if=/dev/zero of="$full/filler" bs=1k count=$((avail - 450)) 2>/dev/null
    TOOL=latlong2cube expect_status 74 "six faces, disk full at the third" \
        latlong2cube -q --size 128 --compression none sky.exr "$full/f_%s.exr"
    for t in px nx py ny pz nz; do
        check "six faces: f_$t.exr not replaced" cmp "$full/f_$t.exr" "old_$t.exr"
    done
    no_leftovers "six faces" "$full"
    # diffusemap: coefficients beside an image, both or neither.
    rm -rf "${full:?}"/*
    echo old > "$full/c.json"
    avail=$(df -k --output=avail "$full" | tail -1)
    dd if=/dev/zero of="$full/filler" bs=1k count=$((avail - 8)) 2>/dev/null
    TOOL=diffusemap expect_status 74 "diffusemap: image fails on a full disk" \
        diffusemap -q --size 64 --compression none --coeffs "$full/c.json" sky.exr "$full/d.exr"
    check "diffusemap: coefficients not replaced" grep -qx old "$full/c.json"
    no_leftovers "diffusemap --coeffs" "$full"
    umount "$full"
    trap 'rm -rf "$WORK"' EXIT
else
    echo "note: cannot mount a tmpfs (not root?): full-disk checks skipped"
fi
# A file size limit: SIGXFSZ is no death, EFBIG is status 74.
for ext in exr bmp tif; do
    TOOL=latlong2cube expect_status 74 "ulimit -f, .$ext" \
        sh -c "ulimit -f 16; exec latlong2cube -q --size 128 --compression none big.exr lim.$ext"
    check "ulimit -f, .$ext: no output" test ! -e lim.$ext
    no_leftovers "ulimit -f, .$ext" .
done

# ---- what the output name is ---------------------------------------------
mkfifo fifo.exr
timeout 60 cat fifo.exr > from_fifo.exr &
check "a FIFO is written to" timeout 60 latlong2cube -q sky.exr fifo.exr
wait
check "a FIFO stays a FIFO" test -p fifo.exr
check "what came through the FIFO is the image" wpcheck info from_fifo.exr
mknod nul c 1 3
check "a character device is written to" latlong2cube -q sky.exr nul
check "the device stays a device" test -c nul
latlong2cube -q sky.exr real.exr
ln -s real.exr link.exr
check "through a symlink" latlong2cube -q --size 8 sky.exr link.exr
check "the symlink stays a symlink" test -L link.exr
check "its target replaced" sh -c 'wpcheck info real.exr | grep -q "size 8x48"'
ln -s made.exr dangling.exr
check "through a dangling symlink" latlong2cube -q --size 8 sky.exr dangling.exr
check "the dangling symlink's target made" test -f made.exr
check "the symlink stays a symlink (dangling)" test -L dangling.exr
latlong2cube -q sky.exr moded.exr
chmod 640 moded.exr
check "over a file of mode 640" latlong2cube -q --size 8 sky.exr moded.exr
check "it keeps mode 640" test "$(stat -c %a moded.exr)" = 640
long=$(printf 'n%.0s' $(seq 1 250)).exr
check "a 254-byte output name" latlong2cube -q sky.exr "$long"
check "the 254-byte name written" test -f "$long"
no_leftovers "output names" .
# diffusemap --coeffs obeys the same rules.
timeout 60 cat fifo.exr > from_fifo.json &
check "diffusemap --coeffs to a FIFO" timeout 60 diffusemap -q --coeffs fifo.exr sky.exr d.exr
wait
check "diffusemap: the FIFO stays a FIFO" test -p fifo.exr
check "diffusemap: coefficients came through the FIFO" grep -q '"order"' from_fifo.json
check "diffusemap --coeffs to a device" diffusemap -q --coeffs nul sky.exr d.exr
check "diffusemap: the device stays a device" test -c nul
echo '{}' > real.json
ln -s real.json link.json
check "diffusemap --coeffs through a symlink" diffusemap -q --coeffs link.json sky.exr d.exr
check "diffusemap: the symlink stays" test -L link.json
check "diffusemap: its target replaced" grep -q '"order"' real.json
check "diffusemap --coeffs, a 255-byte name" diffusemap -q --coeffs "${long%.exr}.json" sky.exr d.exr
# A file the user cannot write is refused as "> FILE" would refuse it,
# even in a directory where the user could create a temporary file.
if command -v setpriv >/dev/null && [ "$(id -u)" = 0 ]; then
    mkdir -m 1777 shared
    chmod o+x "$WORK"
    latlong2cube -q sky.exr shared/root.exr
    cp shared/root.exr root_copy.exr
    echo old > shared/root.json
    asnobody() { setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; }
    TOOL=latlong2cube expect_status 73 "a file the user cannot write" \
        asnobody "$B/tools/latlong2cube" -q --size 8 sky.exr shared/root.exr
    check "the message says why" grep -q "Permission denied" .stderr
    check "the file unchanged" cmp shared/root.exr root_copy.exr
    TOOL=diffusemap expect_status 73 "diffusemap --coeffs: a file the user cannot write" \
        asnobody "$B/tools/diffusemap" -q --coeffs shared/root.json sky.exr shared/d.exr
    check "diffusemap: the coefficients unchanged" grep -qx old shared/root.json
    no_leftovers "unwritable" shared
else
    echo "note: not root (or no setpriv): the unwritable-file check is skipped"
fi

# ---- checked before any work -------------------------------------------
# A missing input would be status 66: the output's fault is found first.
TOOLS="latlong2cube|cube2latlong|fisheye2halfcube|diffusemap|mipcube|envshade|cube2omnimax|cube2persp --size 16x16"
IFS='|' read -ra tools <<<"$TOOLS"
for t in "${tools[@]}"; do
    tool=${t%% *}
    TOOL=$tool expect_status 73 "$tool: output directory missing, before reading" \
        $t missing.exr nodir/out.exr
    TOOL=$tool expect_status 73 "$tool: unknown output format, before reading" \
        $t missing.exr out.nosuchformat
    if command -v script >/dev/null 2>&1; then
        script -qec "$B/tools/$t missing.exr -" /dev/null >term.out 2>&1
        status=$?
        checks=$((checks + 1))
        [ "$status" = 73 ] || fail "$tool: binary to a terminal: exit $status before reading, expected 73"
    fi
done
TOOL=envgen expect_status 73 "envgen: output directory missing" envgen sky nodir/out.exr
TOOL=envgen expect_status 73 "envgen: unknown output format" envgen sky out.nosuchformat
TOOL=diffusemap expect_status 73 "diffusemap: --coeffs directory missing, before reading" \
    diffusemap --coeffs nodir/c.json missing.exr out.exr
# Batches: the output directory is made before the work; outputs that
# collide are refused before any.
mkdir -p sky1 sky2
cp fish.exr sky1/a.exr
cp fish.exr sky2/a.exr
cp fish.exr sky1/b.exr
check "batch: missing output directory is made" fisheye2halfcube -q -o 'half/{name}.exr' sky1/a.exr sky1/b.exr
check "batch: outputs written" test -f half/a.exr -a -f half/b.exr
TOOL=fisheye2halfcube expect_status 64 "batch: two inputs, one output" \
    fisheye2halfcube -q -o 'coll/{name}.exr' sky1/a.exr sky2/a.exr
check "batch: the collision message names the output" grep -q "coll/a.exr" .stderr
check "batch: nothing written after a collision" test ! -e coll/a.exr
# The same file spelled differently: through two symlinks to one
# directory, through ".." (compared as (device, inode) of the directory
# and the name in it, so "./" and "//" are the same too).
mkdir -p real p q d
ln -s real l1
ln -s real l2
cp fish.exr p.exr
cp fish.exr q.exr
TOOL=fisheye2halfcube expect_status 64 "batch: outputs collide through symlinked directories" \
    fisheye2halfcube -q -o 'l{n}/x.exr' sky1/a.exr sky1/b.exr
check "batch: nothing written through the symlinks" test ! -e real/x.exr
TOOL=fisheye2halfcube expect_status 64 "batch: outputs collide through .." \
    fisheye2halfcube -q -o '{name}/../d/x.exr' p.exr q.exr
check "batch: nothing written through .." test ! -e d/x.exr
touch afile
TOOL=fisheye2halfcube expect_status 73 "batch: output directory is a file, before reading" \
    fisheye2halfcube -q -o 'afile/{name}.exr' missing1.exr missing2.exr

# Channel counts an OpenImageIO writer cannot hold (its DPX writer asserts
# on 2 or 5 and more, its ICO writer on 1): refused (73) before the
# writer sees them, naming the format; no file, no temporary file.
mkdir -p chans
for n in 1 2 5; do
    oiiotool --pattern constant:color=0.5 16x8 $n -o chans/c$n.exr >/dev/null 2>&1
done
for case in "2 dpx" "5 dpx" "1 ico"; do
    set -- $case
    TOOL=latlong2cube expect_status 73 "$1 channels as .$2: refused" \
        latlong2cube -q --from latlong --size 4 chans/c$1.exr chans/o.$2
    check "$1 channels as .$2: the message says how many" grep -q "channels" .stderr
    check "$1 channels as .$2: no output" test ! -e chans/o.$2
    no_leftovers "$1 channels as .$2" chans
done

# ---- signals -------------------------------------------------------------
# kill_mid TEMP-DIR SIG COMMAND...: start the command, send SIG once a
# temporary file exists in TEMP-DIR (or after a while), wait.
kill_mid() {
    local dir=$1 sig=$2
    shift 2
    "$@" >/dev/null 2>&1 &
    local pid=$!
    for i in $(seq 1 500); do
        [ -n "$(leftovers "$dir")" ] && break
        kill -0 $pid 2>/dev/null || break
        sleep 0.01
    done
    kill -"$sig" $pid 2>/dev/null
    wait $pid 2>/dev/null
}
mkdir -p batchin
for i in 1 2 3 4; do envgen --size 512 --projection equidistant sky batchin/s$i.exr; done
for sig in INT TERM HUP XFSZ; do
    rm -rf bout
    mkdir bout
    kill_mid bout $sig fisheye2halfcube -q -j 4 --size 512 --compression piz -o 'bout/{name}.exr' batchin
    no_leftovers "batch, SIG$sig" bout
    rm -rf faces
    mkdir faces
    kill_mid faces $sig latlong2cube -q --size 512 --compression piz big.exr 'faces/f_%s.exr'
    no_leftovers "six faces, SIG$sig" faces
    rm -rf tmpd
    mkdir tmpd
    TMPDIR=$WORK/tmpd kill_mid tmpd $sig sh -c 'mipcube -q --size 512 big.exr - | cat >/dev/null'
    checks=$((checks + 1))
    [ -z "$(ls -A tmpd)" ] || fail "mipcube -, SIG$sig: \$TMPDIR holds $(ls -A tmpd)"
done
rm -rf tmpd
mkdir tmpd
check "mipcube -: runs" sh -c "TMPDIR=$WORK/tmpd mipcube -q --size 16 sky.exr - > mip.exr"
checks=$((checks + 1))
[ -z "$(ls -A tmpd)" ] || fail "mipcube -: \$TMPDIR holds $(ls -A tmpd)"

# ---- closed pipes --------------------------------------------------------
# (Outputs well beyond a pipe's 64 KiB, so that the reader is gone first.)
envgen --size 128 --projection cube sky big_cube.exr
for t in "latlong2cube big.exr" "cube2latlong big_cube.exr" "fisheye2halfcube --size 256 fish.exr" \
    "diffusemap --size 256 sky.exr" "mipcube --size 128 big.exr" "envshade sky.exr" \
    "cube2omnimax --size 256 sky_cube.exr" "cube2persp --size 256x256 sky_cube.exr" \
    "envgen --size 256 sky"; do
    tool=${t%% *}
    $t - 2>epipe.err | head -c 10 >/dev/null
    status=${PIPESTATUS[0]}
    checks=$((checks + 1))
    [ "$status" = 74 ] || fail "$tool: closed pipe: exit status $status, expected 74"
    checks=$((checks + 1))
    [ ! -s epipe.err ] || fail "$tool: closed pipe: noise on stderr: $(head -2 epipe.err)"
done

# ---- formats without alpha -----------------------------------------------
for ext in hdr jpg; do
    TOOL=fisheye2halfcube expect_status 0 "half cube (RGBA) as .$ext" \
        fisheye2halfcube fish.exr half.$ext
    check ".$ext: one warning about alpha" grep -q "^fisheye2halfcube: half.$ext: warning: .*alpha" .stderr
    check ".$ext: RGB written" sh -c "wpcheck info half.$ext | grep -qx 'channels 3'"
done
check "cube2omnimax --background as .hdr" sh -c 'cube2omnimax --size 32 --background 0,0,0 sky_cube.exr dome.hdr 2>bg.err'
check "--background: no warning" test ! -s bg.err
finish
