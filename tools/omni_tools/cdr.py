"""Plain CDR (XCDR1, as Fast DDS 2.9 and rmw_fastrtps write it) decoded by a type's IDL.

    decode(cdr_bytes, "omni_msgs/msg/Reference", structs) -> dict (fields in IDL order)

The first 4 bytes are the encapsulation header (0x00 0x01: little endian, 0x00 0x00: big);
alignment counts from the byte after it; 8-byte types align to 8. A sample that ends early,
or whose lengths run past its end, raises CdrError.
"""
import struct as _struct

_PRIM = {
    "boolean": ("?", 1), "octet": ("B", 1), "char": ("c", 1), "int8": ("b", 1), "uint8": ("B", 1),
    "int16": ("h", 2), "uint16": ("H", 2), "int32": ("i", 4), "uint32": ("I", 4), "int64": ("q", 8),
    "uint64": ("Q", 8), "float": ("f", 4), "double": ("d", 8),
}


class CdrError(ValueError):
    pass


class _Reader:
    def __init__(self, data):
        if len(data) < 4:
            raise CdrError(f"sample of {len(data)} bytes has no encapsulation header")
        if data[0] != 0 or data[1] not in (0, 1):
            raise CdrError(f"encapsulation {data[0]:#04x} {data[1]:#04x} is not plain CDR")
        self.end = "<" if data[1] == 1 else ">"
        self.buf = memoryview(data)[4:]
        self.pos = 0

    def align(self, n):
        self.pos += (-self.pos) % n

    def prim(self, name):
        fmt, size = _PRIM[name]
        self.align(size)
        if self.pos + size > len(self.buf):
            raise CdrError(f"sample ends inside a {name} at byte {self.pos + 4}")
        (v,) = _struct.unpack_from(self.end + fmt, self.buf, self.pos)
        self.pos += size
        if name == "char":
            v = v.decode("latin-1")
        return v

    def prims(self, name, count):
        fmt, size = _PRIM[name]
        if count == 0:
            return []
        self.align(size)
        if self.pos + size * count > len(self.buf):
            raise CdrError(f"sample ends inside {count} x {name} at byte {self.pos + 4}")
        vals = list(_struct.unpack_from(f"{self.end}{count}{fmt}", self.buf, self.pos))
        self.pos += size * count
        if name == "char":
            vals = [v.decode("latin-1") for v in vals]
        return vals

    def string(self):
        n = self.prim("uint32")
        if n == 0:
            return ""
        if self.pos + n > len(self.buf):
            raise CdrError(f"string of {n} bytes runs past the sample's end at byte {self.pos + 4}")
        raw = bytes(self.buf[self.pos:self.pos + n])
        self.pos += n
        return raw.rstrip(b"\0").decode("utf-8", errors="replace")

    def count(self):
        n = self.prim("uint32")
        if n > len(self.buf) - self.pos:
            raise CdrError(f"sequence of {n} elements cannot fit the {len(self.buf) - self.pos} bytes left")
        return n


def _value(r, t, structs, elem_only=False):
    if not elem_only and t.array:
        return [_value(r, t, structs, True) for _ in range(t.array)] if t.name not in _PRIM else r.prims(t.name, t.array)
    if not elem_only and t.sequence:
        n = r.count()
        if t.name in _PRIM:
            return r.prims(t.name, n)
        return [_value(r, t, structs, True) for _ in range(n)]
    if t.name in ("string", "wstring"):
        return r.string()
    if t.name in _PRIM:
        return r.prim(t.name)
    return _struct_value(r, structs[t.name], structs)


def _struct_value(r, s, structs):
    return {f.name: _value(r, f.type, structs) for f in s.fields}


def decode(data, type_name, structs):
    """Decodes one serialized sample (with its encapsulation header) of `type_name`."""
    if type_name not in structs:
        raise CdrError(f"no IDL for type {type_name}")
    r = _Reader(bytes(data))
    return _struct_value(r, structs[type_name], structs)
