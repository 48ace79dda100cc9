#!/usr/bin/python3
"""Runs every command of README.md's "Quick start" and "Using it" blocks, as written, in a
fresh temporary folder, and fails if any of them fails.

  readme_commands.py SOURCE_DIR BUILD_DIR [--keep]

The blocks are taken from README.md itself (the ```sh fences under those two headings), so
the test follows the README. They run as one bash script with `set -e` (lines continued
with a backslash are one command), with OMNI_SRC pointing at a folder that looks like a
clone whose build/ is BUILD_DIR (the README's `src=${OMNI_SRC:-...}`), HOME in the temporary
folder, and ROS_DOMAIN_ID 56 (this test's fixed domain) so that its graphs meet nothing else.
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

SECTIONS = ("Quick start", "Using it")


def blocks(readme):
    """The ```sh blocks of each wanted section, in order."""
    out = []
    section = None
    in_block = False
    lines = []
    for line in readme.splitlines():
        if not in_block and line.startswith("## "):
            section = line[3:].strip()
        if line.startswith("```"):
            if in_block:
                if section in SECTIONS:
                    out.append((section, lines))
                in_block, lines = False, []
            elif line.strip() == "```sh":
                in_block = True
            continue
        if in_block:
            lines.append(line)
    return out


def main():
    if len(sys.argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    src, build = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    keep = "--keep" in sys.argv
    with open(os.path.join(src, "README.md")) as f:
        found = blocks(f.read())
    names = [s for s, _ in found]
    for wanted in SECTIONS:
        if wanted not in names:
            print("FAIL: README.md has no ```sh block under '## %s'" % wanted)
            return 1
    work = tempfile.mkdtemp(prefix="omni_readme_")
    # A clone whose build/ is the build under test.
    clone = os.path.join(work, "clone")
    os.mkdir(clone)
    for entry in os.listdir(src):
        if entry not in ("build", ".git") and not entry.startswith("build-"):
            os.symlink(os.path.join(src, entry), os.path.join(clone, entry))
    os.symlink(build, os.path.join(clone, "build"))
    here = os.path.join(work, "here")
    os.mkdir(here)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMNI_", "ROS_"))}
    env.update(OMNI_SRC=clone, HOME=work, ROS_DOMAIN_ID="56")
    script = ["set -euo pipefail",
              "trap 'echo \"FAIL: README command exited with status $?: $BASH_COMMAND\" >&2' ERR"]
    commands = 0
    for section, lines in found:
        script.append("echo '== README: %s' >&2" % section)
        joined = "\n".join(lines)
        for command in re.split(r"(?<!\\)\n", joined):
            if command.strip() and not command.strip().startswith("#"):
                commands += 1
                script.append("echo '$ %s' >&2" % command.replace("'", "'\\''").replace("\\\n", " "))
            script.append(command)
    start = time.time()
    r = subprocess.run(["bash", "-c", "\n".join(script)], cwd=here, env=env, stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, text=True, timeout=300)
    print(r.stdout)
    took = time.time() - start
    if r.returncode != 0:
        print("FAIL: a README command failed (status %d); folder kept: %s" % (r.returncode, work))
        return 1
    # What the quick start promises to leave behind.
    for path in ("conv.log", "intel.log", "report/report.md", "out/omni.log"):
        if not os.path.isfile(os.path.join(here, path)):
            print("FAIL: the README's commands did not write %s" % path)
            return 1
    with open(os.path.join(here, "intel.log"), "rb") as a, open(os.path.join(here, "out", "omni.log"), "rb") as b:
        if a.read() != b.read():
            print("FAIL: out/omni.log (four processes) differs from intel.log (omni simulate), which the README says "
                  "are byte for byte the same")
            return 1
    print("ok: %d README commands (%s) ran in %s in %.1f s" % (commands, ", ".join(SECTIONS), here, took))
    if not keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
