# npm.sh — sourced by the tests that run independent JavaScript readers
# (ktx.sh, shformats.sh): installs tests/cli/ktx/package.json's packages
# (ktx-parse, three) with npm into the build tree, once, and sets NPM to
# that folder. npm_readers fails, saying why, when node, npm or the
# registry is not there, so that the caller can skip those checks.
npm_readers() {
    if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
        echo "SKIP ($1): node or npm not installed"
        return 1
    fi
    NPM="$B/tests/ktx-npm"
    mkdir -p "$NPM" && cp "$S"/tests/cli/ktx/package.json "$S"/tests/cli/ktx/*.mjs "$NPM/" || return 1
    if [ -d "$NPM/node_modules/ktx-parse" ] && [ -d "$NPM/node_modules/three" ]; then
        return 0
    fi
    if ! (cd "$NPM" && timeout 600 npm install --no-audit --no-fund --silent >/dev/null 2>&1); then
        echo "SKIP ($1): npm could not install ktx-parse and three (no registry?)"
        return 1
    fi
}
