"""The subset of OMG IDL that ROS 2 interfaces use (rosidl's .idl files), parsed into struct
definitions that omni_tools.cdr decodes with.

    types = parse_idl_texts({"omni_msgs/msg/Reference": text, ...})
    types["omni_msgs/msg/Reference"].fields  # [Field("stamp", TypeRef(...)), ...]

Covers modules, structs, constants (kept, not needed for decoding), typedefs, the primitive
types, string<N>, sequence<T[, N]>, fixed arrays and annotations (skipped). Anything else
raises IdlError naming the type and the token.
"""
import re
from dataclasses import dataclass, field

PRIMITIVES = {
    "boolean", "octet", "char", "wchar", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64",
    "float", "double", "long double", "short", "unsigned short", "long", "unsigned long", "long long",
    "unsigned long long", "string", "wstring",
}
ALIASES = {"short": "int16", "unsigned short": "uint16", "long": "int32", "unsigned long": "uint32",
           "long long": "int64", "unsigned long long": "uint64"}


class IdlError(ValueError):
    pass


@dataclass
class TypeRef:
    name: str                  # a primitive ("double", "string") or "pkg/msg/Type"
    array: int = 0             # fixed array length (0: none)
    sequence: bool = False     # sequence<name>
    bound: int = 0             # sequence or string bound (0: unbounded)


@dataclass
class Field:
    name: str
    type: TypeRef


@dataclass
class Struct:
    name: str                  # "pkg/msg/Type"
    fields: list = field(default_factory=list)


_TOKEN = re.compile(r'\s*(?:(//[^\n]*)|(/\*.*?\*/)|("(?:[^"\\]|\\.)*")|(::)|([A-Za-z_][A-Za-z0-9_]*)|'
                    r'(-?[0-9][0-9.eExX+\-a-fA-F]*)|(\S))', re.S)


def _tokens(text):
    out = []
    # Preprocessor lines (#include, #pragma) carry nothing for decoding.
    text = "\n".join("" if line.lstrip().startswith("#") else line for line in text.splitlines())
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            break
        pos = m.end()
        if m.group(1) or m.group(2):
            continue
        tok = m.group(0).strip()
        if tok:
            out.append(tok)
    return out


class _Parser:
    def __init__(self, tokens, where):
        self.t = tokens
        self.i = 0
        self.where = where
        self.scope = []
        self.structs = {}
        self.typedefs = {}

    def peek(self, k=0):
        return self.t[self.i + k] if self.i + k < len(self.t) else None

    def next(self):
        tok = self.peek()
        if tok is None:
            raise IdlError(f"{self.where}: unexpected end of IDL")
        self.i += 1
        return tok

    def expect(self, tok):
        got = self.next()
        if got != tok:
            raise IdlError(f"{self.where}: expected '{tok}', got '{got}'")

    def skip_annotation(self):
        self.next()  # '@'
        self.scoped_name()
        if self.peek() == "(":
            depth = 0
            while True:
                tok = self.next()
                depth += tok == "("
                depth -= tok == ")"
                if depth == 0:
                    break

    def scoped_name(self):
        parts = [self.next()]
        while self.peek() == "::":
            self.next()
            parts.append(self.next())
        return parts

    def parse(self):
        while self.peek() is not None:
            self.definition()
        return self.structs

    def definition(self):
        tok = self.peek()
        if tok == "@":
            self.skip_annotation()
        elif tok == "module":
            self.next()
            self.scope.append(self.next())
            self.expect("{")
            while self.peek() != "}":
                self.definition()
            self.expect("}")
            self.expect(";")
            self.scope.pop()
        elif tok == "struct":
            self.next()
            name = self.next()
            full = self.full_name(name)
            s = Struct(full)
            self.expect("{")
            while self.peek() != "}":
                if self.peek() == "@":
                    self.skip_annotation()
                    continue
                tref = self.type_spec()
                while True:
                    fname = self.next()
                    ftype = TypeRef(tref.name, tref.array, tref.sequence, tref.bound)
                    if self.peek() == "[":
                        self.next()
                        ftype.array = int(self.next(), 0)
                        self.expect("]")
                    s.fields.append(Field(fname, ftype))
                    if self.peek() == ",":
                        self.next()
                        continue
                    break
                self.expect(";")
            self.expect("}")
            self.expect(";")
            self.structs[full] = s
        elif tok == "const":
            while self.next() != ";":
                pass
        elif tok == "typedef":
            self.next()
            tref = self.type_spec()
            name = self.next()
            if self.peek() == "[":
                self.next()
                tref.array = int(self.next(), 0)
                self.expect("]")
            self.expect(";")
            self.typedefs[self.full_name(name)] = tref
        elif tok == ";":
            self.next()
        else:
            raise IdlError(f"{self.where}: unsupported IDL construct at '{tok}'")

    def full_name(self, name):
        parts = self.scope + [name]
        return "/".join(parts) if len(parts) == 3 else "::".join(parts)

    def type_spec(self):
        tok = self.peek()
        if tok == "sequence":
            self.next()
            self.expect("<")
            inner = self.type_spec()
            bound = 0
            if self.peek() == ",":
                self.next()
                bound = int(self.next(), 0)
            self.expect(">")
            return TypeRef(inner.name, 0, True, bound)
        if tok in ("string", "wstring"):
            self.next()
            bound = 0
            if self.peek() == "<":
                self.next()
                bound = int(self.next(), 0)
                self.expect(">")
            return TypeRef(tok, bound=bound)
        if tok in ("unsigned", "long", "short"):
            words = [self.next()]
            while self.peek() in ("long", "short", "double"):
                words.append(self.next())
            name = " ".join(words)
            if name not in PRIMITIVES:
                raise IdlError(f"{self.where}: unknown type '{name}'")
            return TypeRef(ALIASES.get(name, name))
        parts = self.scoped_name()
        name = "::".join(parts)
        if name in PRIMITIVES:
            return TypeRef(ALIASES.get(name, name))
        if len(parts) == 3:
            full = "/".join(parts)
        elif len(parts) == 1:
            full = self.full_name(parts[0])
        else:
            full = name
        if full in self.typedefs:
            t = self.typedefs[full]
            return TypeRef(t.name, t.array, t.sequence, t.bound)
        return TypeRef(full)


def parse_idl_texts(texts):
    """{"pkg/msg/Type": IDL text} -> {"pkg/msg/Type": Struct} (every struct of every text)."""
    structs = {}
    for name, text in texts.items():
        structs.update(_Parser(_tokens(text), name).parse())
    for s in structs.values():
        for f in s.fields:
            if f.type.name not in PRIMITIVES and f.type.name not in structs:
                raise IdlError(f"{s.name}: field '{f.name}' has unknown type '{f.type.name}'")
    return structs
