#!/usr/bin/python3
"""Dependency audit: every file the configured build uses must come from a Debian package that
scripts/install-deps.sh names, or that one of those pulls in through Depends/Pre-Depends (Recommends
do not count: install-deps.sh installs with --no-install-recommends, so a fresh machine lacks them).

What "uses" means, from four sources (each can be switched off for a partial tree):
  cmake   every CMake file the configure step read (build.ninja's regeneration inputs) and every
          absolute path in CMakeCache.txt (libraries, include directories, config files);
  headers every header the compiler read (ninja's dependency log, `ninja -t deps`);
  ldd     every shared library the built binaries and plugins load;
  python  every module file the report's interpreter loads for the report's imports;
  tools   the programs the scripts and tests run (cmake, ninja, ccache, OMPL's log reader, ...) and the
          data files the binaries read (three.js for `auvlab view`).
Files inside the source or build tree are the project's own and skipped. Essential and
priority-required packages count as present (every Debian system has them).

Usage: scripts/audit-deps.py [--build-dir DIR] [--skip cmake,headers,ldd,python,tools] [--verbose]
Exit 0 when every file is accounted for, 1 with one line per offending file (and its owner), 2 on
bad usage or a build tree that is not there.
"""
import argparse
import collections
import glob
import os
import re
import shutil
import subprocess
import sys

SOURCES = {"cmake", "headers", "ldd", "python", "tools"}
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REPORT_IMPORTS = ["matplotlib", "matplotlib.pyplot", "mpl_toolkits.mplot3d", "numpy",
                  "pytest",  # the Python module's tests (tests/integration/python/)
                  "optuna"]  # `auvlab tune` (tools/tune/auvlab_tune.py)
# Programs the scripts and tests run (the build itself, the report's interpreter, OMPL's log reader).
TOOLS = ["cmake", "ninja", "ccache", "ctest", "g++", "git", "/usr/bin/python3", "ompl_benchmark_statistics",
         # the single-node Slurm of the `slurm` tests (scripts/slurm-local.sh)
         "sbatch", "squeue", "scontrol", "sinfo", "/usr/sbin/slurmctld", "/usr/sbin/slurmd", "/usr/sbin/munged",
         "/usr/sbin/mungekey",
         # the replay page's test (tests/integration/scripts/test_view.sh)
         "chromium",
         # the fuzzing build (scripts/fuzz.sh)
         "clang++"]
# Data files the binaries read at run time: three.js, which `auvlab view` inlines into its pages.
DATA_FILES = ["/usr/share/javascript/three/three.min.js",
              "/usr/share/javascript/three/examples/js/controls/OrbitControls.js",
              # libFuzzer's runtime, linked into the harnesses of scripts/fuzz.sh
              "/usr/lib/llvm-14/lib/clang/14.0.6/lib/linux/libclang_rt.fuzzer-x86_64.a"]


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


def named_packages():
    out = run(["bash", os.path.join(ROOT, "scripts", "install-deps.sh"), "--list"])
    return set(out.split())


def installed_packages():
    """name -> (depends groups, essential) for every installed package; virtual name -> providers."""
    fmt = "${Package}\t${db:Status-Abbrev}\t${Essential}\t${Priority}\t${Pre-Depends}\t${Depends}\t${Provides}\n"
    db, provides = {}, collections.defaultdict(set)
    for line in run(["dpkg-query", "-W", "-f=" + fmt]).splitlines():
        name, status, essential, priority, pre, dep, prov = line.split("\t")
        if not status.startswith("ii"):
            continue
        groups = [g.strip() for g in (pre + "," + dep).split(",") if g.strip()]
        db[name] = (groups, essential == "yes" or priority == "required")
        for p in prov.split(","):
            if p.strip():
                provides[bare_name(p)].add(name)
    return db, provides


def bare_name(dep):
    """'libfoo1:any (>= 1.2)' -> 'libfoo1'."""
    return re.split(r"[\s(:]", dep.strip(), maxsplit=1)[0]


def closure(roots, db, provides):
    """Installed packages reachable from roots through Depends/Pre-Depends. Of alternatives
    ('a | b') the first installed one is followed: that is the one apt would keep."""
    seen, todo = set(), [r for r in roots if r in db]
    while todo:
        pkg = todo.pop()
        if pkg in seen:
            continue
        seen.add(pkg)
        for group in db[pkg][0]:
            for alt in group.split("|"):
                name = bare_name(alt)
                hits = [name] if name in db else sorted(provides.get(name, ()))
                if hits:
                    todo.extend(hits)
                    break
    return seen


def file_owners():
    """path -> owning packages, from dpkg's file lists."""
    owners = collections.defaultdict(set)
    for lst in glob.glob("/var/lib/dpkg/info/*.list"):
        pkg = os.path.basename(lst)[: -len(".list")].split(":")[0]
        with open(lst, encoding="utf-8", errors="replace") as f:
            for path in f:
                owners[path.rstrip("\n")].add(pkg)
    return owners


def aliases(path):
    """The names dpkg may list a file under: as given and either side of the /usr merge."""
    out = [path]
    for a, b in (("/usr/lib/", "/lib/"), ("/usr/bin/", "/bin/"), ("/usr/sbin/", "/sbin/")):
        if path.startswith(a):
            out.append(b + path[len(a):])
        elif path.startswith(b):
            out.append(a + path[len(b):])
    return out


def owners_of(path, owners):
    """Packages that must be installed for `path` to resolve, as a list of owner sets: the path as named
    (a symlink such as libfoo.so belongs to the -dev package) and, when it is a link, the file it
    resolves to. A path found only through a linked directory is looked up resolved."""
    path = os.path.normpath(path)
    named = set().union(*(owners.get(a, set()) for a in aliases(path)))
    real = os.path.realpath(path)
    resolved = set().union(*(owners.get(a, set()) for a in aliases(real)))
    if not named:
        return [resolved]
    return [named, resolved] if real != path and os.path.islink(path) else [named]


def cmake_files(build):
    """Files the configure step read, and absolute file paths in the cache."""
    files = set()
    ninja = os.path.join(build, "build.ninja")
    text = open(ninja, encoding="utf-8").read().replace("$\n", " ")
    for line in text.splitlines():
        if line.startswith("build build.ninja") and "RERUN_CMAKE" in line:
            deps = line.split("|", 1)[1] if "|" in line else ""
            files.update(d.replace("$ ", " ") for d in re.split(r"(?<!\$) +", deps) if d.startswith("/"))
    cache_line = re.compile(r"^([^#/][^:=]*):(FILEPATH|PATH|STRING|INTERNAL|UNINITIALIZED)=(.*)$")
    for line in open(os.path.join(build, "CMakeCache.txt"), encoding="utf-8"):
        m = cache_line.match(line.strip())
        if not m:
            continue
        # Paths are either the value (lists split at ';') or bracketed in find_package's details.
        values = m.group(3).split(";") + re.findall(r"\[(/[^\]]+)\]", m.group(3))
        files.update(v for v in values if v.startswith("/") and os.path.isfile(v))
    return files


def header_files(build):
    out = run(["ninja", "-C", build, "-t", "deps"])
    return {line.strip() for line in out.splitlines() if line.startswith("    /")}


def built_binaries(build):
    for path in glob.glob(os.path.join(build, "**", "*"), recursive=True):
        if os.path.isfile(path) and not os.path.islink(path) and (os.access(path, os.X_OK) or ".so" in path):
            with open(path, "rb") as f:
                if f.read(4) == b"\x7fELF":
                    yield path


def loaded_libraries(build):
    files, missing = set(), set()
    for binary in built_binaries(build):
        for line in run(["ldd", binary]).splitlines():
            m = re.match(r"\s*(\S+) => (\S+)", line)
            if m and m.group(2) == "not":
                missing.add(f"{m.group(1)} (needed by {os.path.relpath(binary, build)}): not found")
            elif m:
                files.add(m.group(2))
            elif line.strip().startswith("/"):
                files.add(line.split()[0])
    return files, missing


def python_files():
    # Only what the imports load: modules that site's .pth hooks load at start-up (setuptools'
    # _distutils_hack, say) are there only when their package happens to be installed.
    code = ("import importlib, sys; before = set(sys.modules)\n"
            "import matplotlib; matplotlib.use('Agg')\n"
            "for m in sys.argv[1:]: importlib.import_module(m)\n"
            "print(sys.executable)\n"
            "for n, m in list(sys.modules.items()):\n"
            "    if n in before: continue\n"
            "    f = getattr(m, '__file__', None)\n"
            "    if f: print(f)\n")
    out = run(["/usr/bin/python3", "-c", code] + REPORT_IMPORTS)
    return {os.path.abspath(p) for p in out.split("\n") if p}


def tool_files():
    files = set()
    for tool in TOOLS:
        path = shutil.which(tool, path="/usr/bin:/bin")
        files.add(path if path else f"/usr/bin/{os.path.basename(tool)}")
    return files | set(DATA_FILES)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default=os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")))
    ap.add_argument("--skip", default="", help="comma-separated sources to skip: cmake,headers,ldd,python,tools")
    ap.add_argument("--verbose", action="store_true", help="also print the count of files per package")
    args = ap.parse_args()
    build = os.path.abspath(args.build_dir)
    skip = set(filter(None, args.skip.split(",")))
    if not skip <= SOURCES:
        print(f"audit-deps: --skip: unknown source(s) {sorted(skip - SOURCES)}", file=sys.stderr)
        return 2
    if not os.path.isfile(os.path.join(build, "CMakeCache.txt")):
        print(f"audit-deps: {build}: not a configured build directory (no CMakeCache.txt)", file=sys.stderr)
        return 2

    used, problems = {}, []
    sources = {"cmake": lambda: cmake_files(build), "headers": lambda: header_files(build),
               "python": python_files, "tools": tool_files}
    for name, collect in sources.items():
        if name not in skip:
            for f in collect():
                used.setdefault(f, name)
    if "ldd" not in skip:
        libs, missing = loaded_libraries(build)
        for f in libs:
            used.setdefault(f, "ldd")
        problems += sorted(f"ldd: {m}" for m in missing)

    named = named_packages()
    db, provides = installed_packages()
    absent = sorted(named - set(db))
    problems += [f"install-deps.sh names {p}, which is not installed" for p in absent]
    allowed = closure(named | {p for p, (_, ess) in db.items() if ess}, db, provides)
    owners = file_owners()

    per_package = collections.Counter()
    project = (ROOT + os.sep, build + os.sep)
    for f in sorted(used):
        if f.startswith(project) or os.path.realpath(f).startswith(project):
            continue
        for pkgs in owners_of(f, owners):
            if pkgs & allowed:
                per_package[sorted(pkgs & allowed)[0]] += 1
            elif pkgs:
                problems.append(f"{used[f]}: {f}: from package {', '.join(sorted(pkgs))}, which "
                                "scripts/install-deps.sh neither names nor pulls in through Depends")
            else:
                problems.append(f"{used[f]}: {f}: belongs to no Debian package")

    if args.verbose:
        for pkg, n in sorted(per_package.items()):
            print(f"  {pkg}: {n} files")
    counts = collections.Counter(used.values())
    summary = ", ".join(f"{counts[s]} {s}" for s in sorted(SOURCES) if s not in skip)
    if problems:
        print(f"audit-deps: FAILED: {len(problems)} file(s) outside the declared dependencies ({summary} checked)")
        for p in problems:
            print("  " + p)
        return 1
    print(f"audit-deps: ok: {len(used)} files ({summary}) from {len(per_package)} packages, all named in "
          f"scripts/install-deps.sh or pulled in by Depends ({len(named)} named, {len(allowed)} in the closure)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
