#!/usr/bin/python3
"""check_doc_tables.py OMNI SOURCE_DIR OUT_DIR STUDY...

For each STUDY: runs `OMNI study SOURCE_DIR/config/studies/STUDY.yaml --out OUT_DIR/STUDY --fresh
--no-plots --quiet`, then `tools/study_tables.py OUT_DIR/STUDY`, and checks that each table it
prints (caption line, blank line, table) appears verbatim in SOURCE_DIR/docs/study.md. Exit 1
naming the study and printing the tables that are missing or differ.
"""
import os
import subprocess
import sys


def blocks(text):
    """[caption + blank + table] blocks of study_tables.py's output."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        if lines[i] and not lines[i].startswith("|"):
            caption, j = lines[i], i + 1
            while j < len(lines) and not lines[j]:
                j += 1
            k = j
            while k < len(lines) and lines[k].startswith("|"):
                k += 1
            if k == j:
                raise SystemExit(f"check_doc_tables.py: caption without a table: {caption!r}")
            out.append("\n".join([caption, ""] + lines[j:k]))
            i = k
        else:
            i += 1
    return out


def main():
    if len(sys.argv) < 5:
        print(__doc__, file=sys.stderr)
        return 2
    omni, src, out_dir, studies = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    with open(os.path.join(src, "docs", "study.md")) as f:
        doc = f.read()
    failed = False
    for name in studies:
        out = os.path.join(out_dir, name)
        study_file = os.path.join(src, "config", "studies", name + ".yaml")
        subprocess.run([omni, "study", study_file, "--out", out, "--fresh", "--no-plots", "--quiet"], check=True)
        tables = subprocess.run([sys.executable, os.path.join(src, "tools", "study_tables.py"), out],
                                check=True, capture_output=True, text=True).stdout
        found = blocks(tables)
        if not found:
            print(f"{name}: study_tables.py printed no table", file=sys.stderr)
            failed = True
        missing = [b for b in found if b not in doc]
        print(f"{name}: {len(found) - len(missing)} of {len(found)} tables found verbatim in docs/study.md")
        for b in missing:
            failed = True
            print(f"\n{name}: not in docs/study.md (regenerate: omni study config/studies/{name}.yaml && "
                  f"/usr/bin/python3 tools/study_tables.py out/study/{name}):\n{b}\n", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
