#!/usr/bin/env python3
"""Generates the .msg text of every idl/<pkg>/msg/<Type>.idl and a C++ source that compiles
the IDL and .msg texts in (components/core/CMakeLists.txt runs it at build time), so recordings
and the Foxglove bridge carry ros2msg schemas (rosbag2's default) derived from the one source of
truth, idl/.

    idl_to_msg.py IDL_ROOT OUT.cpp [--msg-dir DIR]

It reads the subset of OMG IDL that ROS 2's rosidl writes and idl/ uses: #include, nested
modules <pkg>::msg, a <Type>_Constants module of `const` declarations, one struct with
fields of primitive types, strings (string, string<N>), other messages (pkg::msg::Type),
fixed arrays (T name[N]) and sequences (sequence<T>, sequence<T, N>), @default(value=...)
annotations and // comments. The .msg text follows ROS 2's interface definition: primitive
names (float64, byte, bool, ...), `pkg/Type` for message fields, `T[N]`, `T[]`, `T[<=N]`,
`string<=N`, defaults after the field name, constants as `TYPE NAME=VALUE`, and comments as
`#`. Anything else stops the build with the file and line.
"""
import argparse
import os
import re
import sys

PRIMITIVES = {
    'boolean': 'bool', 'octet': 'byte', 'char': 'char', 'wchar': 'wchar',
    'float': 'float32', 'double': 'float64', 'long double': 'float64',
    'int8': 'int8', 'uint8': 'uint8', 'int16': 'int16', 'uint16': 'uint16',
    'int32': 'int32', 'uint32': 'uint32', 'int64': 'int64', 'uint64': 'uint64',
    'short': 'int16', 'unsigned short': 'uint16', 'long': 'int32', 'unsigned long': 'uint32',
    'long long': 'int64', 'unsigned long long': 'uint64',
    'string': 'string', 'wstring': 'wstring',
}


class IdlError(Exception):
    pass


def msg_type(idl_type, where):
    t = idl_type.strip()
    m = re.fullmatch(r'(w?string)\s*<\s*(\d+)\s*>', t)
    if m:
        return '%s<=%s' % (m.group(1), m.group(2))
    if t in PRIMITIVES:
        return PRIMITIVES[t]
    m = re.fullmatch(r'([A-Za-z_]\w*)::msg::([A-Za-z_]\w*)', t)
    if m:
        return '%s/%s' % (m.group(1), m.group(2))
    raise IdlError('%s: type "%s" has no .msg equivalent here' % (where, t))


def comment_of(line):
    i = line.find('//')
    return (line[:i], line[i + 2:].strip()) if i >= 0 else (line, None)


def convert(text, name):
    """The .msg text of one IDL file (name: 'pkg/msg/Type', for messages)."""
    out = []
    header = []          # comments before the first module: the type's description
    seen_module = False
    in_constants = False
    pending_default = None
    last_field_comment_col = False
    for number, raw in enumerate(text.splitlines(), 1):
        where = '%s.idl:%d' % (name, number)
        code, comment = comment_of(raw)
        code = code.strip()
        if not seen_module and not code:
            if comment is not None:
                header.append('# ' + comment if comment else '#')
            continue
        if code.startswith('#include'):
            continue
        if code.startswith('module '):
            seen_module = True
            in_constants = code.split()[1].endswith('_Constants')
            continue
        if code.startswith('struct '):
            continue
        if code in ('};', '}'):
            in_constants = False
            continue
        if not code:
            if comment is not None and seen_module and last_field_comment_col:
                out.append('# ' + comment)  # a field's comment continued on the next line
            continue
        m = re.fullmatch(r'@default\s*\(\s*value\s*=\s*(.+?)\s*\)', code)
        if m:
            pending_default = m.group(1).strip('"') if m.group(1).startswith('"') else m.group(1)
            continue
        if code.startswith('@'):
            raise IdlError('%s: annotation "%s" is not supported' % (where, code))
        suffix = '  # ' + comment if comment else ''
        if in_constants:
            m = re.fullmatch(r'const\s+(.+?)\s+([A-Za-z_]\w*)\s*=\s*(.+?)\s*;', code)
            if not m:
                raise IdlError('%s: cannot read the constant "%s"' % (where, code))
            out.append('%s %s=%s%s' % (msg_type(m.group(1), where), m.group(2), m.group(3), suffix))
            last_field_comment_col = comment is not None
            continue
        m = re.fullmatch(r'sequence\s*<\s*(.+?)\s*(?:,\s*(\d+)\s*)?>\s+([A-Za-z_]\w*)\s*;', code)
        if m:
            bound = '<=' + m.group(2) if m.group(2) else ''
            field = '%s[%s] %s' % (msg_type(m.group(1), where), bound, m.group(3))
        else:
            m = re.fullmatch(r'(.+?)\s+([A-Za-z_]\w*)\s*(?:\[\s*(\d+)\s*\])?\s*;', code)
            if not m:
                raise IdlError('%s: cannot read the field "%s"' % (where, code))
            field = msg_type(m.group(1), where) + ('[%s]' % m.group(3) if m.group(3) else '') + ' ' + m.group(2)
        if pending_default is not None:
            field += ' ' + pending_default
            pending_default = None
        out.append(field + suffix)
        last_field_comment_col = comment is not None
    return '\n'.join(header + out) + '\n'


def cpp_string(s):
    # A raw string literal; the delimiter never occurs in the IDL or .msg texts.
    if ')omnitext"' in s:
        raise IdlError('text contains the raw string delimiter')
    return 'R"omnitext(' + s + ')omnitext"'


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('idl_root')
    ap.add_argument('out_cpp')
    ap.add_argument('--msg-dir', help='also write <pkg>/msg/<Type>.msg files here')
    a = ap.parse_args()
    idl, msg = {}, {}
    for pkg in sorted(os.listdir(a.idl_root)):
        d = os.path.join(a.idl_root, pkg, 'msg')
        if not os.path.isdir(d):
            continue
        for f in sorted(os.listdir(d)):
            if not f.endswith('.idl'):
                continue
            name = '%s/msg/%s' % (pkg, f[:-4])
            with open(os.path.join(d, f), encoding='utf-8') as fh:
                idl[name] = fh.read()
            try:
                msg[name] = convert(idl[name], name)
            except IdlError as e:
                sys.exit('idl_to_msg.py: idl/%s' % e)
    lines = ['// Generated by cmake/idl_to_msg.py from idl/ at build time: do not edit.',
             '#include <map>', '#include <string>', 'namespace omni::core::detail {']
    for fn, texts in (('idl_texts', idl), ('msg_texts', msg)):
        lines.append('const std::map<std::string, std::string>& %s() {' % fn)
        lines.append('  static const std::map<std::string, std::string> texts = {')
        for k in sorted(texts):
            lines.append('    {"%s", %s},' % (k, cpp_string(texts[k])))
        lines += ['  };', '  return texts;', '}']
    lines.append('}  // namespace omni::core::detail')
    text = '\n'.join(lines) + '\n'
    old = None
    if os.path.exists(a.out_cpp):
        with open(a.out_cpp, encoding='utf-8') as fh:
            old = fh.read()
    if old != text:
        with open(a.out_cpp, 'w', encoding='utf-8') as fh:
            fh.write(text)
    if a.msg_dir:
        for k, v in msg.items():
            p = os.path.join(a.msg_dir, k + '.msg')
            os.makedirs(os.path.dirname(p), exist_ok=True)
            with open(p, 'w', encoding='utf-8') as fh:
                fh.write(v)


if __name__ == '__main__':
    main()
