#!/usr/bin/env python3
"""Checks that the Debian package list covers everything configure found.

    check_package_list.py FOUND_FILES PACKAGE_LIST [--without PKG ...]

FOUND_FILES is <build>/omni-found-files.txt (cmake/OmniDependencies.cmake writes it: one
"variable<TAB>path" line per file, directory, library or program configure found).
PACKAGE_LIST is bringup/debian-packages.txt. Each path must belong (dpkg -S) to a listed
package, to a package that an installed package of the list Provides, or to a package in
the transitive Depends/PreDepends of the listed ones (apt-cache depends --recurse
--no-recommends). --without drops packages from the list first, to show that the check
notices a missing one. Exit 0 when every path is covered, 1 otherwise, naming each path,
the variable that found it and the package it belongs to.
"""
import argparse
import os
import subprocess
import sys

# Directories shared by so many packages that owning them says nothing.
GENERIC_DIRS = {"/usr", "/usr/include", "/usr/lib", "/usr/bin", "/usr/share", "/usr/lib/x86_64-linux-gnu",
                "/usr/lib/cmake", "/usr/share/cmake", "/usr/lib/x86_64-linux-gnu/cmake", "/bin", "/lib",
                "/usr/local", "/usr/local/include", "/usr/local/lib"}


def read_list(path):
    names = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            word = line.split("#", 1)[0].strip()
            if word:
                names.append(word.split()[0])
    return names


def installed_packages():
    """{package: [names it provides]} for every installed package."""
    out = subprocess.run(["dpkg-query", "-W", "-f=${Package}\t${Status}\t${Provides}\n"],
                         capture_output=True, text=True, check=True).stdout
    pkgs = {}
    for line in out.splitlines():
        name, status, provides = (line.split("\t") + ["", ""])[:3]
        if status != "install ok installed":
            continue
        pkgs[name] = [p.strip().split(" ")[0] for p in provides.split(",") if p.strip()]
    return pkgs


def closure(names, installed):
    """The listed packages (or their installed providers) and everything they depend on."""
    concrete = set()
    for n in names:
        if n in installed:
            concrete.add(n)
        for pkg, provides in installed.items():
            if n in provides:
                concrete.add(pkg)
    if not concrete:
        return set()
    out = subprocess.run(["apt-cache", "depends", "--recurse", "--installed", "--no-recommends", "--no-suggests",
                          "--no-conflicts", "--no-breaks", "--no-replaces", "--no-enhances"] + sorted(concrete),
                         capture_output=True, text=True, check=True).stdout
    deps = set(concrete)
    for line in out.splitlines():
        if line and not line[0].isspace():
            deps.add(line.strip().strip("<>").split(":")[0])
        else:
            word = line.strip()
            for prefix in ("Depends:", "PreDepends:", "|Depends:", "|PreDepends:"):
                if word.startswith(prefix):
                    deps.add(word[len(prefix):].strip().strip("<>").split(":")[0])
    # Virtual names stand for the installed packages that provide them.
    for pkg, provides in installed.items():
        if any(p in deps for p in provides):
            deps.add(pkg)
    return deps


def _variants(path):
    """The path, its real path, and their /usr-merged twins (dpkg may know any one of them)."""
    out = [path, os.path.realpath(path)]
    for p in list(out):
        if p.startswith(("/usr/lib/", "/usr/bin/", "/usr/sbin/")):
            out.append(p[4:])
        elif p.startswith(("/lib/", "/bin/", "/sbin/")):
            out.append("/usr" + p)
    return list(dict.fromkeys(out))


def owner_map(paths):
    """{path: packages dpkg says own it}, for all variants of all paths, in one dpkg -S call."""
    queries = sorted({v for p in paths for v in _variants(p)})
    r = subprocess.run(["dpkg", "-S"] + queries, capture_output=True, text=True)
    owned = {}
    for line in r.stdout.splitlines():
        if ": " not in line or line.startswith("diversion "):
            continue
        pkgs, path = line.split(": ", 1)
        owned.setdefault(path.strip(), set()).update(x.strip().split(":")[0] for x in pkgs.split(","))
    return owned


def owners(path, owned):
    for v in _variants(path):
        if owned.get(v):
            return owned[v]
    return set()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("found_files")
    ap.add_argument("package_list")
    ap.add_argument("--without", action="append", default=[], metavar="PKG")
    a = ap.parse_args()
    names = [n for n in read_list(a.package_list) if n not in a.without]
    installed = installed_packages()
    allowed = closure(names, installed)
    entries = []
    with open(a.found_files, encoding="utf-8") as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            var, path = line.rstrip("\n").split("\t", 1)
            entries.append((var, path))
    if not entries:
        print(f"FAIL: {a.found_files} lists nothing")
        return 1
    bad = []
    checked = 0
    owned = owner_map([p for _, p in entries])
    for var, path in entries:
        if os.path.isdir(path) and os.path.normpath(path) in GENERIC_DIRS:
            continue
        own = owners(path, owned)
        checked += 1
        if not own:
            bad.append(f"{path} (found by {var}) belongs to no Debian package: installed by hand?")
        elif not own & allowed:
            bad.append(f"{path} (found by {var}) belongs to {', '.join(sorted(own))}, "
                       f"which is neither in {a.package_list} nor a dependency of a package there")
    for b in bad:
        print("FAIL:", b)
    dropped = f" (without {', '.join(a.without)})" if a.without else ""
    print(f"package list{dropped}: {len(names)} packages, {len(allowed)} with their dependencies; "
          f"{checked} paths found by configure, {checked - len(bad)} covered, {len(bad)} not")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
