#!/usr/bin/env python3
"""tree.py SOURCE_ROOT LIBWORLDPROJ.a — the library's tree against its rules.

libproj/ is a folder per subsystem. Each folder's meson.build opens with
a comment whose lines "# Public headers: ..." and "# May use: ..." name
the public headers (in libproj/include/) it implements and the
folders it may use. This checks that the tree obeys them:

- libproj/ itself holds only meson.build and the folders, the public
  headers are in libproj/include/, and every public header is installed and claimed by a folder;
- every .c and .cpp file of a folder is listed in that folder's
  meson.build, and nothing listed is missing;
- every #include "…" of a folder names a header of its own folder, of a
  folder it may use, or a public header one of whose folders it may use;
  public headers include only such public headers; the tools include no
  private header;
- every call (symbol reference) between the library's object files goes
  from a folder to itself or to one it may use (read with nm from the
  static library, whose members meson names FOLDER_FILE.o), and the calls
  between files have no circle.

Exit 0 when all hold, 1 with one line per broken rule.
"""
import os
import re
import subprocess
import sys

root, lib = sys.argv[1], sys.argv[2]
libdir = os.path.join(root, "libproj")
problems = []

incdir = os.path.join(libdir, "include")
folders = sorted(d for d in os.listdir(libdir)
                 if os.path.isdir(os.path.join(libdir, d)) and d != "include")
public = sorted(f for f in os.listdir(incdir) if f.endswith(".h"))
may_use, owners, listed = {}, {}, {}
for d in folders:
    build = os.path.join(libdir, d, "meson.build")
    if not os.path.exists(build):
        problems.append(f"libproj/{d}/ has no meson.build")
        continue
    text = open(build).read()
    m = re.search(r"^# May use: (.*)$", text, re.M)
    h = re.search(r"^# Public headers: (.*)$", text, re.M)
    if not m or not h:
        problems.append(f"libproj/{d}/meson.build lacks its '# May use:' or '# Public headers:' line")
        continue
    may_use[d] = set(re.findall(r"[a-z]+", m.group(1))) - {"nothing"}
    for name in re.findall(r"w[a-z_]+\.h", h.group(1)):
        owners.setdefault(name, set()).add(d)
    listed[d] = set(re.findall(r"'([^']+\.(?:c|cpp))'", text))

for d, uses in may_use.items():
    for u in uses - set(folders):
        problems.append(f"libproj/{d}/meson.build may use '{u}', which is no folder")

for f in os.listdir(libdir):
    p = os.path.join(libdir, f)
    if not os.path.isdir(p) and f != "meson.build":
        problems.append(f"libproj/{f}: only meson.build and the folders belong at the top")
top_build = open(os.path.join(libdir, "meson.build")).read()
for h in public:
    if f"'include/{h}'" not in top_build:
        problems.append(f"libproj/{h} is not installed (libproj/meson.build's libproj_headers)")
    if h != "worldproj.h" and h not in owners:
        problems.append(f"libproj/{h} is claimed by no folder's '# Public headers:' line")


def allowed(d):
    return {d} | may_use.get(d, set())


def includes(path):
    for line in open(path, encoding="utf-8"):
        m = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
        if m:
            yield m.group(1)


for d in folders:
    here = os.path.join(libdir, d)
    files = sorted(os.listdir(here))
    for f in files:
        if (f.endswith(".c") or f.endswith(".cpp")) and f not in listed.get(d, set()):
            problems.append(f"libproj/{d}/{f} is not listed in libproj/{d}/meson.build")
    for f in listed.get(d, set()):
        if f not in files:
            problems.append(f"libproj/{d}/meson.build lists {f}, which is not there")
    for f in files:
        if not re.search(r"\.(c|cpp|h)$", f):
            continue
        for inc in includes(os.path.join(here, f)):
            if "/" in inc:
                folder = inc.split("/")[0]
                if not os.path.exists(os.path.join(libdir, inc)):
                    problems.append(f"libproj/{d}/{f} includes \"{inc}\", which is not there")
                elif folder not in allowed(d):
                    problems.append(f"libproj/{d}/{f} includes \"{inc}\": {d}/ may not use {folder}/")
            elif inc in public:
                if inc != "worldproj.h" and not owners.get(inc, set()) & allowed(d):
                    problems.append(f"libproj/{d}/{f} includes \"{inc}\" ({', '.join(sorted(owners.get(inc, [])))}): "
                                    f"{d}/ may use only {', '.join(sorted(allowed(d)))}")
            else:
                problems.append(f"libproj/{d}/{f} includes \"{inc}\" without its folder")

for h in public:
    if h == "worldproj.h":
        continue
    reach = set().union(*(allowed(o) for o in owners.get(h, set()))) if owners.get(h) else set()
    for inc in includes(os.path.join(incdir, h)):
        if inc not in public:
            problems.append(f"libproj/{h} (public) includes the private \"{inc}\"")
        elif not owners.get(inc, set()) & reach:
            problems.append(f"libproj/{h} includes \"{inc}\", of folders its own may not use")

for f in sorted(os.listdir(os.path.join(root, "tools"))):
    if re.search(r"\.(c|h)$", f):
        for inc in includes(os.path.join(root, "tools", f)):
            if "/" in inc:
                problems.append(f"tools/{f} includes the library's private \"{inc}\"")

# Calls between object files, from the static library.
out = subprocess.run(["nm", "-o", lib], capture_output=True, text=True, check=True).stdout
defined, used = {}, {}
for line in out.splitlines():
    parts = line.split(":")
    if len(parts) < 3:
        continue
    member, rest = parts[1], parts[-1].split()
    m = re.match(r"([a-z]+)_(.+)\.o$", member)
    if not m or m.group(1) not in folders:
        problems.append(f"{member}: a library object outside the folders")
        continue
    name = f"{m.group(1)}/{m.group(2)}"
    if len(rest) == 3 and rest[1] in "TDBRVWGS":
        defined[rest[2]] = name
    elif len(rest) == 2 and rest[0] == "U":
        used.setdefault(name, set()).add(rest[1])
if not defined:
    problems.append(f"{lib}: no symbols read")

calls = {}
for user, syms in sorted(used.items()):
    for s in sorted(syms):
        owner = defined.get(s)
        if not owner or owner == user:
            continue
        calls.setdefault(user, set()).add(owner)
        fu, fo = user.split("/")[0], owner.split("/")[0]
        if fo not in allowed(fu):
            problems.append(f"libproj/{user} calls {s} of libproj/{owner}: {fu}/ may not use {fo}/")

# Circles among files: depth-first search, reporting each back edge once.
state, stack = {}, []


def visit(n):
    state[n] = 1
    stack.append(n)
    for m in sorted(calls.get(n, ())):
        if state.get(m) == 1:
            cycle = stack[stack.index(m):] + [m]
            problems.append("calls in a circle: " + " → ".join(f"libproj/{c}" for c in cycle))
        elif m not in state:
            visit(m)
    stack.pop()
    state[n] = 2


for n in sorted(calls):
    if n not in state:
        visit(n)

for p in problems:
    print(p)
print(f"tree: {len(folders)} folders, {len(public)} public headers, "
      f"{sum(len(v) for v in calls.values())} calls between files, {len(problems)} problems")
sys.exit(1 if problems else 0)
