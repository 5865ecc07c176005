#!/usr/bin/env bash
# diffusemap's SH coefficients in the forms engines read: Filament's sh.txt
# (cmgen's pre-scaled irradiance), a three.js LightProbe, C and GLSL
# arrays. Each is checked twice: against our JSON's radiance coefficients
# with the factors its format states (A_l/pi, the basis constants K_lm, the
# GL frame's sign on terms odd in x), and by evaluating it as the engine
# does (Filament's shader polynomial, three.js's own getIrradianceAt, the
# C array compiled) at the map's pixel directions, against the map.
. "$(dirname "$0")/lib.sh"

check "sky" envgen --size 64 sky sky.exr
check "reference map and JSON" diffusemap --type float --coeffs ref.json sky.exr d.exr
check "sh.txt by extension" diffusemap --coeffs sh.txt sky.exr d2.exr
check "C header by extension" diffusemap --coeffs sh.h sky.exr d2.exr
check "GLSL by extension" diffusemap --coeffs sh.glsl sky.exr d2.exr
check "three.js LightProbe by --coeffs-format" diffusemap --coeffs-format three --coeffs probe.json sky.exr d2.exr
check "an OUTPUT .json with --coeffs-format filament" sh -c 'diffusemap --coeffs-format filament sky.exr only.json && grep -c "pre-scaled base" only.json | grep -qx 9'
TOOL=diffusemap expect_status 64 "engine forms need order 2" diffusemap --order 1 --coeffs sh1.txt sky.exr d3.exr
TOOL=diffusemap expect_status 64 "an unknown form" diffusemap --coeffs-format unity --coeffs x.txt sky.exr d3.exr

# Directions of some pixels of the 64x32 map and their values.
for xy in "3 4" "17 9" "32 16" "50 22" "60 30" "8 28"; do
    set -- $xy
    echo "$1 $2 $(wpcheck pixel d.exr $1 $2)" >> pixels.txt
done
check "the factors against the JSON, and each form evaluated against the map" python3 - <<'PY'
import json, math, re
ref = json.load(open("ref.json"))
L = ref["coefficients"]
K = [0.28209479177387814, 0.4886025119029199, 0.4886025119029199, 0.4886025119029199,
     1.0925484305920792, 1.0925484305920792, 0.31539156525252005, 1.0925484305920792,
     0.5462742152960396]
A = [1, 2 / 3, 2 / 3, 2 / 3, 1 / 4, 1 / 4, 1 / 4, 1 / 4, 1 / 4]  # A_l / pi
odd_x = {3, 4, 7}
nums = lambda s: [float(v) for v in re.findall(r"-?\d+\.\d+(?:e[-+]?\d+)?", s)]
txt = [nums(line) for line in open("sh.txt")]
assert len(txt) == 9 and all(len(r) == 3 for r in txt), txt
for i in range(9):
    for c in range(3):
        want = (-1 if i in odd_x else 1) * A[i] * K[i] * L[i][c]
        assert abs(txt[i][c] - want) < 1e-7, ("sh.txt", i, c, txt[i][c], want)
probe = json.load(open("probe.json"))["object"]
assert probe["type"] == "LightProbe" and len(probe["sh"]) == 27
for i in range(9):
    for c in range(3):
        assert abs(probe["sh"][3 * i + c] - L[i][c]) < 1e-6 * max(1, abs(L[i][c])), ("three", i, c)
glsl = [nums(l) for l in open("sh.glsl") if "vec3(" in l and "//" in l]
assert len(glsl) == 9, glsl
for i in range(9):
    for c in range(3):
        assert abs(glsl[i][c] - A[i] * K[i] * L[i][c]) < 1e-7, ("glsl", i, c)
def poly(n):
    x, y, z = n
    return [1, y, z, x, x * y, y * z, 3 * z * z - 1, x * z, x * x - y * y]
def direction(px, py):
    lon = math.pi - 2 * math.pi * (px + 0.5) / 64
    lat = math.pi / 2 - math.pi * (py + 0.5) / 32
    return (math.sin(lon) * math.cos(lat), math.sin(lat), math.cos(lon) * math.cos(lat))
for line in open("pixels.txt"):
    px, py, *v = [float(t) for t in line.split()]
    X, Y, Z = direction(px, py)
    for c in range(3):
        f = sum(t * p for t, p in zip((r[c] for r in txt), poly((-X, Y, Z))))  # GL frame
        g = sum(t * p for t, p in zip((r[c] for r in glsl), poly((X, Y, Z))))
        assert abs(f - v[c]) < 2e-4 * max(1, abs(v[c])), ("filament", px, py, c, f, v[c])
        assert abs(g - v[c]) < 2e-4 * max(1, abs(v[c])), ("glsl", px, py, c, g, v[c])
PY
check "the C header compiles and evaluates to the map" sh -c 'cat > eval.c <<EOC
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#include "sh.h"
int main(int argc, char **argv) {
    double X = atof(argv[1]), Y = atof(argv[2]), Z = atof(argv[3]);
    double p[9] = {1, Y, Z, X, X * Y, Y * Z, 3 * Z * Z - 1, X * Z, X * X - Y * Y};
    for (int c = 0; c < 3; c++) {
        double s = 0;
        for (int i = 0; i < 9; i++) s += worldproj_sh[i][c] * p[i];
        printf("%.9g ", s);
    }
    return 0;
}
EOC
cc -std=c11 -Wall -Werror -o eval eval.c -lm && python3 -c "
import math, subprocess
for line in open(\"pixels.txt\"):
    px, py, *v = [float(t) for t in line.split()]
    lon = math.pi - 2 * math.pi * (px + 0.5) / 64; lat = math.pi / 2 - math.pi * (py + 0.5) / 32
    d = (math.sin(lon) * math.cos(lat), math.sin(lat), math.cos(lon) * math.cos(lat))
    got = [float(t) for t in subprocess.check_output([\"./eval\"] + [repr(t) for t in d]).split()]
    assert all(abs(g - w) < 2e-4 * max(1, abs(w)) for g, w in zip(got, v)), (px, py, got, v)
"'

# three.js itself: ObjectLoader reads the probe, getIrradianceAt lights.
. "$(dirname "$0")/npm.sh"
if npm_readers "three.js LightProbe"; then
    check "three.js lights the pixel directions as the map does" python3 - "$NPM/probe.mjs" <<'PY'
import math, subprocess, sys
rows = [[float(t) for t in l.split()] for l in open("pixels.txt")]
dirs = []
for px, py, *v in rows:
    lon = math.pi - 2 * math.pi * (px + 0.5) / 64
    lat = math.pi / 2 - math.pi * (py + 0.5) / 32
    dirs.append("%r,%r,%r" % (math.sin(lon) * math.cos(lat), math.sin(lat), math.cos(lon) * math.cos(lat)))
out = subprocess.check_output(["node", sys.argv[1], "probe.json"] + dirs, text=True).split("\n")
for (px, py, *v), line in zip(rows, out):
    got = [float(t) for t in line.split()]
    assert all(abs(g - w) < 2e-4 * max(1, abs(w)) for g, w in zip(got, v)), (px, py, got, v)
print("three.js matches at", len(rows), "directions")
PY
fi
finish
