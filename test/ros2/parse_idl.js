// Parses every IDL file under idl/ with @foxglove/ros2idl-parser (the parser
// Foxglove/MCAP tooling uses for ROS 2 "ros2idl" schemas), each file as the
// root of a schema that carries its #include'd dependencies the way rosbag2
// writes them, and cross-checks the parsed members against a plain reading
// of the struct body (names, array lengths, order).
//
// usage: node parse_idl.js <idl root> <node_modules dir>
"use strict";
const fs = require("fs");
const path = require("path");
const [idlRoot, modules] = process.argv.slice(2);
if (!idlRoot || !modules) {
  console.error("usage: node parse_idl.js <idl root> <node_modules dir>");
  process.exit(2);
}
const { parseRos2idl } = require(path.join(modules, "@foxglove/ros2idl-parser"));

function listIdl(dir) {
  return fs.readdirSync(dir, { withFileTypes: true }).flatMap((e) => {
    const p = path.join(dir, e.name);
    return e.isDirectory() ? listIdl(p) : e.name.endsWith(".idl") ? [p] : [];
  });
}

// The parser takes IDL only; #include lines are resolved here (as rosbag2
// does when it stores a schema) by appending the included files as
// "IDL: pkg/msg/Type" sections.
function schemaFor(rel) {
  const seen = new Set();
  const sections = [];
  const visit = (r) => {
    if (seen.has(r)) return;
    seen.add(r);
    const text = fs.readFileSync(path.join(idlRoot, r), "utf8");
    sections.push({ name: r.replace(/\.idl$/, ""), text: text.replace(/^#include.*$/gm, "") });
    for (const m of text.matchAll(/^#include\s+"([^"]+)"/gm)) visit(m[1]);
  };
  visit(rel);
  return sections
    .map((s, i) => (i === 0 ? s.text : `\n${"=".repeat(80)}\nIDL: ${s.name}\n${s.text}`))
    .join("\n");
}

// Members as written: "<type> <name>[N];" inside the struct's braces.
function membersAsWritten(text, structName) {
  const body = text.match(new RegExp(`struct\\s+${structName}\\s*\\{([\\s\\S]*?)\\n\\s*\\};`))[1];
  return body
    .split("\n")
    .map((l) => l.replace(/\/\/.*$/, "").trim())
    .filter((l) => l.length && !l.startsWith("@"))
    .map((l) => {
      const m = l.match(/([A-Za-z_][A-Za-z0-9_]*)\s*(\[(\d+)\])?\s*;$/);
      if (!m) throw new Error(`cannot read member line: ${l}`);
      return { name: m[1], arrayLength: m[3] ? Number(m[3]) : undefined, isArray: l.includes("sequence<") || !!m[3] };
    });
}

let failures = 0;
const files = listIdl(idlRoot).sort();
for (const file of files) {
  const rel = path.relative(idlRoot, file).split(path.sep).join("/");
  const typeName = rel.replace(/\.idl$/, "");
  const structName = path.basename(rel, ".idl");
  try {
    const defs = parseRos2idl(schemaFor(rel));
    // A service file (<pkg>/srv/<Srv>.idl) holds two structs, <Srv>_Request and <Srv>_Response.
    const roots = rel.includes("/srv/") ? ["_Request", "_Response"] : [""];
    const seen = [];
    for (const suffix of roots) {
    const root = defs.find((d) => d.name === typeName + suffix);
    if (!root) throw new Error(`no definition named ${typeName + suffix} (got ${defs.map((d) => d.name).join(", ")})`);
    const parsed = root.definitions.filter((f) => !f.isConstant);
    const written = membersAsWritten(fs.readFileSync(file, "utf8"), structName + suffix);
    if (parsed.length !== written.length)
      throw new Error(`${parsed.length} members parsed, ${written.length} written`);
    written.forEach((w, i) => {
      const p = parsed[i];
      // The parser deliberately renames builtin_interfaces Time/Duration's
      // "nanosec" to "nsec" (Foxglove's time representation; see its
      // dist/index.js); the wire layout is unchanged.
      const foxgloveName =
        /^builtin_interfaces\/msg\/(Time|Duration)$/.test(typeName) && w.name === "nanosec" ? "nsec" : w.name;
      if (p.name !== foxgloveName) throw new Error(`member ${i}: parsed ${p.name}, written ${w.name}`);
      if (w.arrayLength !== undefined && (p.isArray !== true || p.arrayLength !== w.arrayLength))
        throw new Error(`${w.name}: parsed arrayLength ${p.arrayLength}, written ${w.arrayLength}`);
      if (w.isArray !== !!p.isArray) throw new Error(`${w.name}: array-ness differs`);
    });
    seen.push(...parsed);
    }
    const parsed = seen;
    console.log(`ok   ${typeName}: ${parsed.map((p) => p.name + (p.isArray ? `[${p.arrayLength ?? ""}]` : "")).join(" ")}`);
  } catch (err) {
    failures++;
    console.log(`FAIL ${typeName}: ${err.message}`);
  }
}
console.log(`${files.length} IDL files, ${failures} failed`);
if (files.length === 0) failures++;
process.exit(failures ? 1 : 0);
