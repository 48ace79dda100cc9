#!/usr/bin/env python3
"""Writes copies of ROS 2-layout IDL files in the DDS naming ROS 2's rmw layers use.

rosidl_generator_dds_idl (and rmw_cyclonedds / rmw_fastrtps on the wire) put
every message type in an extra `dds_` module with a trailing underscore:
pkg/msg/Type -> pkg::msg::dds_::Type_. Cyclone's idlc names the DDS type after
its IDL scope, so a Cyclone reader must be generated from such a copy to match
the names the omni graph (fastddsgen -typeros2) and ROS 2 put on the wire.

usage: ros2_dds_idl.py IN_ROOT OUT_ROOT pkg/msg/Type.idl ...
The files are build outputs (never committed).
"""
import pathlib
import re
import sys


def wrap(text: str) -> str:
    # Type references: pkg::msg::Type -> pkg::msg::dds_::Type_
    text = re.sub(r"\b(\w+)::msg::(\w+)\b", r"\1::msg::dds_::\2_", text)
    # The one struct of the file: struct Type { -> struct Type_ {
    text, n = re.subn(r"\bstruct\s+(\w+)\s*\{", r"struct \1_ {", text)
    if n != 1:
        raise SystemExit(f"expected one struct per file, found {n}")
    # module msg { -> module msg { module dds_ {, closed by one more "};".
    text, n = re.subn(r"\bmodule\s+msg\s*\{", "module msg { module dds_ {", text)
    if n != 1:
        raise SystemExit("expected one `module msg {`")
    return text.rstrip() + "\n};\n"


def main() -> None:
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    src, dst = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    for rel in sys.argv[3:]:
        out = dst / rel
        out.parent.mkdir(parents=True, exist_ok=True)
        # Include guard: ROS 2 IDL files have none (rosidl tolerates a file
        # included twice), idlc rejects the repeated declarations.
        guard = "OMNI_DDS_IDL_" + "".join(c if c.isalnum() else "_" for c in rel).upper()
        out.write_text(f"#ifndef {guard}\n#define {guard}\n" + wrap((src / rel).read_text()) + "#endif\n")


if __name__ == "__main__":
    main()
