#!/usr/bin/env python3
"""Layers only point down (docs/design.md): no source file includes a header of a layer
above its own, and nothing above the middleware includes a Fast DDS header.

    check_layers.py SOURCE_DIR          check the tree; exit 1 listing every violation
    check_layers.py --self-test         a made-up tree with violations must be refused

Layers, bottom up, by path:
  1 algorithms   sim/, the algorithm headers and sources of components/{trajectory,observer,
                 controller} (everything there but *_component.cpp)
  2 scenario     components/scenario/ (parameters, scenario files, logs, checkpoints, limits,
                 timing parameters), components/bridges/ hardware interfaces (not the component),
                 components/foxglove/ the Foxglove WebSocket server (not the component)
  3 middleware   components/core/ and the wire types generated from idl/
  4 runtime      components/runtime/
  5 components   components/*/src/*_component.cpp, components/plant/, components/ros/
  6 bringup      bringup/
  7 tools        tools/
Tests, benchmarks and examples may include anything and are not checked.
"""
import os
import re
import sys
import tempfile

NAMES = {1: "algorithms", 2: "scenario", 3: "middleware", 4: "runtime", 5: "components", 6: "bringup", 7: "tools"}
ALGO = ("components/trajectory/", "components/observer/", "components/controller/")
GENERATED = ("omni_msgs/", "builtin_interfaces/", "rosgraph_msgs/", "std_msgs/", "geometry_msgs/", "nav_msgs/",
             "tf2_msgs/", "diagnostic_msgs/", "lifecycle_msgs/", "rmw_dds_common/", "rcl_interfaces/")
FAST_DDS = ("fastdds/", "fastrtps/", "fastcdr/")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]', re.M)


def layer_of(rel):
    """The layer of a file by its path relative to the source root, or None (not checked)."""
    if rel.startswith(("test/", "examples/", "build")) or "/test/" in rel:
        return None
    if rel.startswith("sim/"):
        return 1
    if rel.startswith(ALGO):
        return 5 if rel.endswith("_component.cpp") else 1
    if rel.startswith("components/scenario/"):
        return 2
    if rel.startswith(("components/bridges/", "components/foxglove/")):
        return 5 if rel.endswith("_component.cpp") else 2
    if rel.startswith("components/core/"):
        return 3
    if rel.startswith("components/runtime/"):
        return 4
    if rel.startswith(("components/plant/", "components/ros/")) or rel.endswith("_component.cpp"):
        return 5
    if rel.startswith("bringup/"):
        return 6
    if rel.startswith("tools/"):
        return 7
    return None


def include_dirs(root):
    dirs = []
    for base in ("sim", "bringup", "tools"):
        if os.path.isdir(os.path.join(root, base, "include")):
            dirs.append(os.path.join(base, "include"))
    comp = os.path.join(root, "components")
    if os.path.isdir(comp):
        for c in sorted(os.listdir(comp)):
            if os.path.isdir(os.path.join(comp, c, "include")):
                dirs.append(os.path.join("components", c, "include"))
    return dirs


def resolve(root, rel_file, name, dirs):
    """The included file's path relative to root, or None when it is not in the tree."""
    here = os.path.dirname(rel_file)
    for d in [here] + dirs:
        cand = os.path.normpath(os.path.join(d, name))
        if os.path.isfile(os.path.join(root, cand)):
            return cand
    return None


def check(root):
    dirs = include_dirs(root)
    violations, checked = [], 0
    for top in ("sim", "components", "bringup", "tools"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for f in sorted(files):
                if not f.endswith((".hpp", ".h", ".cpp", ".cc")):
                    continue
                rel = os.path.relpath(os.path.join(dirpath, f), root)
                mine = layer_of(rel)
                if mine is None:
                    continue
                checked += 1
                text = open(os.path.join(root, rel), encoding="utf-8", errors="replace").read()
                for m in INCLUDE.finditer(text):
                    kind, name = m.groups()
                    line = text.count("\n", 0, m.start()) + 1
                    if name.startswith(FAST_DDS):
                        if mine > 3 and not rel.startswith("tools/native/"):
                            violations.append(f"{rel}:{line}: layer {mine} ({NAMES[mine]}) includes Fast DDS "
                                              f"header <{name}>: only the middleware may")
                        continue
                    if kind == "<":
                        continue
                    target = resolve(root, rel, name, dirs)
                    if target is not None:
                        theirs = layer_of(target)
                    elif name.startswith(GENERATED):
                        theirs = 3  # wire types generated from idl/ by the middleware's build
                    else:
                        continue  # a generated or outside header
                    if theirs is not None and theirs > mine:
                        violations.append(f"{rel}:{line}: layer {mine} ({NAMES[mine]}) includes \"{name}\" of "
                                          f"layer {theirs} ({NAMES[theirs]})")
    return violations, checked


def self_test():
    with tempfile.TemporaryDirectory() as root:
        def put(rel, text):
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        put("bringup/include/omni/bringup/cli.hpp", "#pragma once\n")
        put("components/runtime/include/omni/runtime/guard.hpp", '#include "omni/scenario/params.hpp"\n')
        put("components/scenario/include/omni/scenario/params.hpp", '#include "omni/core/transport.hpp"\n')
        put("components/core/include/omni/core/transport.hpp", "#include <fastdds/dds/core/Entity.hpp>\n")
        put("sim/src/plant.cpp", '#include "omni/bringup/cli.hpp"\n#include "omni_msgs/msg/Reference.h"\n')
        put("components/controller/src/controller_component.cpp",
            '#include "omni/runtime/guard.hpp"\n#include <fastdds/dds/core/Entity.hpp>\n')
        v, _ = check(root)
        want = ['sim/src/plant.cpp:1: layer 1 (algorithms) includes "omni/bringup/cli.hpp" of layer 6',
                'sim/src/plant.cpp:2: layer 1 (algorithms) includes "omni_msgs/msg/Reference.h" of layer 3',
                'components/scenario/include/omni/scenario/params.hpp:1: layer 2 (scenario) includes "omni/core/',
                'components/controller/src/controller_component.cpp:2: layer 5 (components) includes Fast DDS']
        for w in want:
            if not any(x.startswith(w) for x in v):
                print(f"FAIL: self-test did not report: {w}\n got: {v}")
                return 1
        if len(v) != len(want):
            print(f"FAIL: self-test reported {len(v)} violations, expected {len(want)}: {v}")
            return 1
        print(f"self-test: the {len(v)} planted violations are reported, and nothing else")
        return 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
    root = sys.argv[1]
    v, checked = check(root)
    for x in v:
        print("FAIL:", x)
    print(f"layers: {checked} files checked, {len(v)} includes point up a layer")
    return 1 if v else 0


if __name__ == "__main__":
    sys.exit(main())
