#!/usr/bin/env python3
"""Fails when a build or a test used a file from a Debian package that scripts/install-deps.sh neither
names nor pulls in through Depends/Pre-Depends (it installs with --no-install-recommends).

What counts as used, read from the build trees given (and every Ninja build nested in them, such as the
firmware cross build in build/firmware-cross):
  - the compilers' recorded header dependencies (`ninja -t deps`),
  - absolute paths on the link lines (build.ninja's LINK_LIBRARIES, LINK_PATH),
  - the tools CMake found (every FILEPATH entry of CMakeCache.txt that is an existing file; for CMake's
    toolchain utilities, which it picks among several names, the one a fresh machine would find),
  - the programs ctest runs (argv[0] of every test, `ctest --show-only=json-v1`), and the interpreters
    named by the shebang of any script a test runs,
  - the run-time libraries of the executables built (`ldd`),
  - the tools scripts/test.sh itself calls (TOOLS below).
Each file is mapped to its package through dpkg's file lists. The allowed set is what a minimal Debian 12
root has (packages that are Essential or of Priority required, and apt) plus the listed packages, closed
over Depends and Pre-Depends. A tool that no package owns (a pyenv shim, /usr/local) is accepted when a
fresh machine would find a packaged one of the same name in /usr/bin that the allowed set has.

  scripts/check-packages.py BUILD_DIR...            check; exit 1 naming each missing package
  scripts/check-packages.py --drop PKG BUILD_DIR... the same with PKG taken out of the list (for the test
                                                    that shows the check catches a package left out)
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# CMake's toolchain utilities: CMake takes the first of several names that exists (for clang, llvm-ar before
# ar), so a machine with more tools installed finds others than a fresh one. Such a file counts through the
# tool a fresh machine would find instead (binutils'), or not at all where CMake can do without one (it is
# used only for IPO or Windows targets).
CMAKE_TOOL_FALLBACKS = {
    "CMAKE_AR": "ar", "CMAKE_RANLIB": "ranlib", "CMAKE_LINKER": "ld", "CMAKE_NM": "nm",
    "CMAKE_OBJCOPY": "objcopy", "CMAKE_OBJDUMP": "objdump", "CMAKE_READELF": "readelf", "CMAKE_STRIP": "strip",
    "CMAKE_ADDR2LINE": "addr2line", "CMAKE_DLLTOOL": None, "CMAKE_MT": None,
    "CMAKE_C_COMPILER_AR": None, "CMAKE_CXX_COMPILER_AR": None,
    "CMAKE_C_COMPILER_RANLIB": None, "CMAKE_CXX_COMPILER_RANLIB": None,
}
# What scripts/test.sh and scripts/fuzz.sh run themselves, besides the builds and ctest.
TOOLS = ["bash", "cmake", "ctest", "ninja", "git", "clang-format", "clang++", "python3", "dpkg-query", "ldd"]


def run(cmd, cwd=None):
    return subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, text=True).stdout


def listed_packages(drop):
    out = run(["bash", os.path.join(ROOT, "scripts", "install-deps.sh"), "--list"])
    names = [line.strip() for line in out.splitlines() if line.strip()]
    return [n for n in names if n not in drop]


def strip_relation(item):
    """'libc6 (>= 2.34)' -> 'libc6'; 'python3:any' -> 'python3'."""
    name = item.strip().split(" ", 1)[0].split("(", 1)[0].strip()
    return name.split(":", 1)[0]


def installed_database():
    fmt = "${Package}\\t${Status}\\t${Essential}\\t${Priority}\\t${Provides}\\t${Depends}\\t${Pre-Depends}\\n"
    out = run(["dpkg-query", "-W", "-f=" + fmt])
    packages, provides = {}, {}
    for line in out.splitlines():
        fields = line.split("\t")
        if len(fields) != 7 or "install ok installed" not in fields[1]:
            continue
        name, _, essential, priority, prov, deps, predeps = fields
        relations = []
        for group in (deps + "," + predeps).split(","):
            alternatives = [strip_relation(a) for a in group.split("|") if a.strip()]
            if alternatives:
                relations.append(alternatives)
        packages[name] = {"base": essential == "yes" or priority == "required", "relations": relations}
        for p in prov.split(","):
            if p.strip():
                provides.setdefault(strip_relation(p), []).append(name)
    return packages, provides


def closure(start, packages, provides):
    """Everything apt would install for `start` with --no-install-recommends, approximated by what is
    installed here: for an alternative or a virtual package, the installed candidates."""
    allowed, todo = set(), list(start)
    while todo:
        name = todo.pop()
        if name in allowed:
            continue
        candidates = [name] if name in packages else provides.get(name, [])
        if name not in packages:
            allowed.add(name)
        for c in candidates:
            if c in allowed:
                continue
            allowed.add(c)
            for alternatives in packages[c]["relations"]:
                present = [a for a in alternatives if a in packages or a in provides]
                todo.extend(present[:1])
    return allowed


def usrmerge_aliases(path):
    out = {path}
    for short in ("/bin/", "/sbin/", "/lib/", "/lib64/", "/lib32/"):
        if path.startswith(short):
            out.add("/usr" + path)
        if path.startswith("/usr" + short):
            out.add(path[len("/usr"):])
    return out


def file_owners():
    owners = {}
    info = "/var/lib/dpkg/info"
    for entry in os.listdir(info):
        if not entry.endswith(".list"):
            continue
        package = entry[: -len(".list")].split(":", 1)[0]
        with open(os.path.join(info, entry), encoding="utf-8", errors="replace") as f:
            for line in f:
                path = line.rstrip("\n")
                if path:
                    owners.setdefault(path, set()).add(package)
    return owners


def owners_of(path, owners):
    """The packages owning the path, any link on the way to its target, or the target itself."""
    found, seen, p = set(), set(), path
    for _ in range(20):
        if p in seen:
            break
        seen.add(p)
        for alias in usrmerge_aliases(p):
            found |= owners.get(alias, set())
        if not os.path.islink(p):
            break
        p = os.path.normpath(os.path.join(os.path.dirname(p), os.readlink(p)))
    real = os.path.realpath(path)
    for alias in usrmerge_aliases(real):
        found |= owners.get(alias, set())
    return found


def ninja_dirs(build_dirs):
    for top in build_dirs:
        for dirpath, dirnames, filenames in os.walk(top):
            if "build.ninja" in filenames:
                yield dirpath
            dirnames[:] = [d for d in dirnames if not d.startswith(".") and d != "Testing"]


def used_files(build_dirs, alternatives):
    """path -> why it counts (the first reason seen). alternatives gets path -> the generic tool name a
    fresh machine's CMake would find instead (None: none needed), for CMake's toolchain utilities."""
    used = {}

    def add(path, why):
        if path and os.path.isabs(path):
            used.setdefault(os.path.normpath(path), why)

    for d in ninja_dirs(build_dirs):
        rel = os.path.relpath(d, ROOT)
        if os.path.exists(os.path.join(d, ".ninja_deps")):
            for line in run(["ninja", "-C", d, "-t", "deps"]).splitlines():
                if line.startswith("    "):
                    add(line.strip(), "a header the compiler read (" + rel + ")")
        with open(os.path.join(d, "build.ninja"), encoding="utf-8", errors="replace") as f:
            for line in f:
                s = line.strip()
                if s.startswith(("LINK_LIBRARIES =", "LINK_PATH =")):
                    for token in s.split("=", 1)[1].split():
                        token = token.split(",")[-1]
                        if token.startswith("-L"):
                            token = token[2:]
                        if token.startswith("/") and os.path.exists(token) and not os.path.isdir(token):
                            add(token, "linked (" + rel + ")")
        cache = os.path.join(d, "CMakeCache.txt")
        if os.path.exists(cache):
            with open(cache, encoding="utf-8", errors="replace") as f:
                for line in f:
                    m = re.match(r"^([A-Za-z0-9_.+-]+):FILEPATH=(/.*)$", line.strip())
                    if m and os.path.isfile(m.group(2)):
                        add(m.group(2), "found by CMake as " + m.group(1) + " (" + rel + ")")
                        if m.group(1) in CMAKE_TOOL_FALLBACKS:
                            alternatives.setdefault(os.path.normpath(m.group(2)), CMAKE_TOOL_FALLBACKS[m.group(1)])
    for top in build_dirs:
        if not os.path.exists(os.path.join(top, "CTestTestfile.cmake")):
            continue
        spec = json.loads(run(["ctest", "--show-only=json-v1"], cwd=top))
        for test in spec.get("tests", []):
            command = test.get("command") or []
            for arg in command[:3]:
                if not os.path.isabs(arg) or not os.path.isfile(arg):
                    continue
                add(arg, "run by the test " + test["name"])
                try:
                    with open(arg, "rb") as f:
                        first = f.readline(200)
                except OSError:
                    continue
                if first.startswith(b"#!"):
                    words = first[2:].decode(errors="replace").split()
                    if words:
                        interp = words[1] if os.path.basename(words[0]) == "env" and len(words) > 1 else words[0]
                        add(shutil.which(interp) if not os.path.isabs(interp) else interp,
                            "interpreter of " + os.path.basename(arg) + " (test " + test["name"] + ")")
    for tool in TOOLS:
        path = shutil.which(tool)
        if path:
            add(path, "called by scripts/test.sh")
    executables = []
    for top in build_dirs:
        for dirpath, dirnames, filenames in os.walk(top):
            dirnames[:] = [d for d in dirnames if d not in ("CMakeFiles", "Testing") and not d.startswith(".")]
            for name in filenames:
                p = os.path.join(dirpath, name)
                if os.access(p, os.X_OK) and not name.endswith((".sh", ".py", ".elf", ".so")) and os.path.isfile(p):
                    with open(p, "rb") as f:
                        if f.read(4) == b"\x7fELF":
                            executables.append(p)
    for exe in executables:
        try:
            out = subprocess.run(["ldd", exe], capture_output=True, text=True, timeout=20).stdout
        except (OSError, subprocess.TimeoutExpired):
            continue
        for line in out.splitlines():
            m = re.search(r"=> (/\S+)", line) or re.match(r"\s*(/\S+)", line)
            if m:
                add(m.group(1), "loaded by " + os.path.relpath(exe, ROOT))
    return used


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build_dirs", nargs="+")
    ap.add_argument("--drop", action="append", default=[], help="take this package out of the list")
    args = ap.parse_args()
    build_dirs = [os.path.abspath(d) for d in args.build_dirs]
    for d in build_dirs:
        if not os.path.exists(os.path.join(d, "build.ninja")):
            print("check-packages: " + d + " is not a configured Ninja build tree", file=sys.stderr)
            return 2

    listed = listed_packages(set(args.drop))
    packages, provides = installed_database()
    not_installed = [p for p in listed if p not in packages and p not in provides]
    base = [p for p, v in packages.items() if v["base"]] + ["apt"]
    allowed = closure(base + listed, packages, provides)
    owners = file_owners()
    trees = [ROOT] + build_dirs

    missing = {}   # package -> [(path, why)]
    unpackaged = []
    alternatives = {}
    used = used_files(build_dirs, alternatives)
    for path, why in sorted(used.items()):
        if any(path == t or path.startswith(t + os.sep) for t in trees) or path.startswith("/tmp/"):
            continue
        found = owners_of(path, owners)
        if path in alternatives and not (found & allowed):
            generic = alternatives[path]
            if generic is None:
                continue
            fallback = "/usr/bin/" + generic
            alt = owners_of(fallback, owners) if os.path.exists(fallback) else set()
            if not (alt & allowed):
                missing.setdefault(sorted(alt)[0] if alt else "binutils", []).append(
                    (fallback, why + "; here " + path + ", which a fresh machine does not have"))
            continue
        if not found:
            # A tool outside the package system: what would a fresh machine find instead?
            name = os.path.basename(path)
            packaged = "/usr/bin/" + name
            alt = owners_of(packaged, owners) if os.path.exists(packaged) else set()
            if alt & allowed:
                continue
            if alt:
                missing.setdefault(sorted(alt)[0], []).append((packaged, why + "; here " + path))
            else:
                unpackaged.append((path, why))
            continue
        if not (found & allowed):
            missing.setdefault(sorted(found)[0], []).append((path, why))

    for p in not_installed:
        print("check-packages: install-deps.sh lists " + p + ", which is not installed here", file=sys.stderr)
    for package, uses in sorted(missing.items()):
        print("check-packages: package " + package + " is used but install-deps.sh neither names it nor pulls "
              "it in (" + str(len(uses)) + " file(s)), e.g. " + uses[0][0] + ": " + uses[0][1], file=sys.stderr)
    for path, why in unpackaged:
        print("check-packages: " + path + " (" + why + ") belongs to no Debian package", file=sys.stderr)
    if missing or unpackaged or not_installed:
        return 1
    print("check-packages: " + str(len(used)) + " files used by the builds and tests in " +
          ", ".join(os.path.relpath(d, ROOT) for d in build_dirs) + " come from the " + str(len(listed)) +
          " listed packages, their dependencies, or a minimal Debian 12")
    return 0


if __name__ == "__main__":
    sys.exit(main())
