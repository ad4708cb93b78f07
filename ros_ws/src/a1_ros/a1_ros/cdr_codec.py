"""One CDR codec for every message type, laid out from its .msg definition.

The nodes send and read a few message types at 500 Hz. Building a Python message and letting rclpy
serialise it (or parse one to copy a few numbers out) costs tens of microseconds each, a large share
of a core. Here the field layout comes from the type's definition in the typestore (a1_core.typestore:
Jazzy's types and a1_msgs, parsed from their .msg text), so no message has hand-placed offsets:

- `Encoder`: a message whose strings and sequence lengths are fixed (frame ids, joint names, array
  sizes) is serialised once; each named block of numbers is then packed into a copy of those bytes.
- `Decoder`: a program of aligned reads and skips, compiled once per type and byte order, that returns
  only the named fields.

Plain CDR (XCDR1, what rmw_fastrtps sends) and XCDR2 with final types (8-byte values aligned to 4),
either byte order. The bytes equal rosbags' serialiser's (tested), so bags and the wire agree.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from a1_core.typestore import typestore
from rosbags.typesys.store import Nodetype

PRIMITIVES = {
    "bool": "?",
    "byte": "B",
    "octet": "B",
    "char": "B",
    "uint8": "B",
    "int8": "b",
    "uint16": "H",
    "int16": "h",
    "uint32": "I",
    "int32": "i",
    "uint64": "Q",
    "int64": "q",
    "float32": "f",
    "float64": "d",
}
_DTYPES = {"?": "?", "B": "u1", "b": "i1", "H": "u2", "h": "i2", "I": "u4", "i": "i4", "Q": "u8", "q": "i8"}
_DTYPES |= {"f": "f4", "d": "f8"}
_ENCAPSULATIONS = {0: (">", 8), 1: ("<", 8), 6: (">", 4), 7: ("<", 4)}  # CDR_BE/LE, PLAIN_CDR2_BE/LE

Field = tuple[Any, Any]  # (Nodetype, detail) as the typestore's fielddefs hold them


class CdrError(ValueError):
    """Bytes that are not a whole message of the type: truncated, a length past the end, bad text."""


def fields_of(type_name: str) -> list[tuple[str, Field]]:
    try:
        return typestore().fielddefs[type_name][1]
    except KeyError:
        raise KeyError(f"message type '{type_name}' is not in the typestore (a1_core.typestore)") from None


def _uniform_kind(node: Any, detail: Any) -> str | None:
    """The one primitive every leaf of a fixed-size field is made of (Vector3: 'd'), else None."""
    if node == Nodetype.BASE:
        return PRIMITIVES.get(detail[0])
    if node == Nodetype.ARRAY:
        return _uniform_kind(*detail[0])
    if node == Nodetype.NAME:
        kinds = {_uniform_kind(*f) for _, f in fields_of(detail)}
        return kinds.pop() if len(kinds) == 1 else None
    return None


def _fixed_codes(type_name: str) -> list[str] | None:
    """The struct codes of a message made only of primitive fields, in order, else None."""
    codes = []
    for _, (node, detail) in fields_of(type_name):
        code = PRIMITIVES.get(detail[0]) if node == Nodetype.BASE else None
        if code is None:
            return None
        codes.append(code)
    return codes


def _leaf_count(node: Any, detail: Any) -> int:
    if node == Nodetype.BASE:
        return 1
    if node == Nodetype.ARRAY:
        return detail[1] * _leaf_count(*detail[0])
    return sum(_leaf_count(*f) for _, f in fields_of(detail))


# --- encoding ---------------------------------------------------------------------------------------


class _Writer:
    """Little-endian plain CDR body, recording where each primitive leaf and each non-number byte lands."""

    def __init__(self) -> None:
        self.body = bytearray()
        self.leaves: list[tuple[str, int, str]] = []  # (path, offset, struct code)
        self.other: list[tuple[int, int]] = []  # spans of string and length bytes

    def align(self, size: int) -> None:
        self.body += bytes(-len(self.body) % size)

    def primitive(self, path: str, code: str, value: Any) -> None:
        self.align(struct.calcsize(code))
        self.leaves.append((path, len(self.body), code))
        self.body += struct.pack("<" + code, value)

    def raw(self, data: bytes, alignment: int) -> None:
        self.align(alignment)
        self.other.append((len(self.body), len(self.body) + len(data)))
        self.body += data

    def string(self, text: str) -> None:
        data = text.encode() + b"\0"
        self.raw(struct.pack("<I", len(data)) + data, 4)

    def message(self, type_name: str, value: Mapping[str, Any], path: str) -> None:
        unknown = set(value) - {name for name, _ in fields_of(type_name)}
        if unknown:
            raise KeyError(f"{type_name} has no field {sorted(unknown)}")
        for name, field in fields_of(type_name):
            self.field(field, value.get(name), f"{path}.{name}" if path else name)

    def field(self, field: Field, value: Any, path: str) -> None:
        node, detail = field
        if node == Nodetype.BASE:
            if detail[0] in ("string", "wstring"):
                self.string(value or "")
            else:
                self.primitive(path, PRIMITIVES[detail[0]], value or 0)
        elif node == Nodetype.NAME:
            self.message(detail, value or {}, path)
        else:
            element, size = detail
            items = list(value) if value is not None else [None] * (size if node == Nodetype.ARRAY else 0)
            if node == Nodetype.ARRAY and len(items) != size:
                raise ValueError(f"array '{path}' holds {size} elements, not {len(items)}")
            if node == Nodetype.SEQUENCE:
                self.raw(struct.pack("<I", len(items)), 4)
            for i, item in enumerate(items):
                self.field(element, item, f"{path}[{i}]")


def _inside(path: str, block: str) -> bool:
    return not block or path == block or path.startswith(block + ".") or path.startswith(block + "[")


class Encoder:
    """Bytes of one message type with fixed strings and sizes, and named blocks of numbers to fill in.

    `prototype` gives the message as nested dicts and lists (unset fields are zero or empty); every
    sequence takes the length it has there. `blocks` maps a name to a field path ('header.stamp',
    'position', 'pose.pose.orientation'; '' is the whole message); `pack(name=values, ...)` writes
    each block's numbers, in field order, over a copy of the prototype's bytes.
    """

    def __init__(self, type_name: str, prototype: Mapping[str, Any], blocks: Mapping[str, str]) -> None:
        writer = _Writer()
        writer.message(type_name, prototype, "")
        self.type_name = type_name
        self.data = bytes([0, 1, 0, 0]) + bytes(writer.body)  # CDR_LE
        self.blocks = {name: self._block(writer, path) for name, path in blocks.items()}

    def _block(self, writer: _Writer, path: str) -> tuple[struct.Struct, int]:
        leaves = [(offset, code) for leaf, offset, code in writer.leaves if _inside(leaf, path)]
        if not leaves:
            raise KeyError(f"{self.type_name} has no numbers at '{path}'")
        start, end, fmt = leaves[0][0], leaves[0][0], "<"
        for offset, code in leaves:
            if any(a < offset and b > end for a, b in writer.other):
                raise ValueError(f"block '{path}' of {self.type_name} spans a string or a length: name its parts")
            fmt += "x" * (offset - end) + code
            end = offset + struct.calcsize(code)
        return struct.Struct(fmt), 4 + start

    def pack(self, **values: Sequence[float] | Sequence[int]) -> bytes:
        buffer = bytearray(self.data)
        for name, numbers in values.items():
            layout, offset = self.blocks[name]
            layout.pack_into(buffer, offset, *numbers)
        return bytes(buffer)


# --- decoding ---------------------------------------------------------------------------------------

Op = Callable[[bytes, int, list], int]  # (body, position) -> new position, appending read values


class _Compiler:
    """Turns a type and the wanted field paths into a flat list of ops for one byte order and alignment."""

    def __init__(self, order: str, max_align: int) -> None:
        self.order, self.max_align = order, max_align

    def check_xcdr2(self, field: Field) -> None:
        """XCDR2 puts a DHEADER before every array or sequence of non-primitive elements (strings, messages):
        those are refused rather than misread."""
        node, detail = field
        if self.max_align != 4 or node not in (Nodetype.ARRAY, Nodetype.SEQUENCE):
            return
        element_node, element_detail = detail[0]
        if element_node != Nodetype.BASE or element_detail[0] in ("string", "wstring"):
            raise CdrError("XCDR2 arrays of strings or messages are not supported: send plain CDR")

    def size_align(self, code: str) -> tuple[int, int]:
        size = struct.calcsize(code)
        return size, min(size, self.max_align)

    def message(self, type_name: str, wanted: set[str], path: str) -> list[Op]:
        ops: list[Op] = []
        for name, field in fields_of(type_name):
            sub = f"{path}.{name}" if path else name
            if sub in wanted:
                ops.append(self.read(field, sub))
            elif any(w.startswith(sub + ".") for w in wanted):
                if field[0] != Nodetype.NAME:
                    raise ValueError(f"cannot select inside '{sub}' of {type_name}: name the whole field")
                ops += self.message(field[1], wanted, sub)
            else:
                ops.append(self.skip(field))
        return ops

    # skipping

    def skip(self, field: Field) -> Op:
        self.check_xcdr2(field)
        node, detail = field
        kind = _uniform_kind(node, detail)
        if kind is not None:  # fixed size: one aligned jump
            size, align = self.size_align(kind)
            length = size * _leaf_count(node, detail)
            return lambda body, pos, out: -(-pos // align) * align + length
        if node == Nodetype.BASE:
            return self.string_op(None)
        if node == Nodetype.NAME:
            return self.sequence_of(self.message(detail, set(), ""))
        element, size = detail
        element_kind = _uniform_kind(*element)
        if element_kind is not None and node == Nodetype.SEQUENCE:
            return self.array_op(element_kind, _leaf_count(*element), None, keep=False)
        inner = self.sequence_of([self.skip(element)])
        return self.repeat(inner, size if node == Nodetype.ARRAY else None)

    @staticmethod
    def sequence_of(ops: list[Op]) -> Op:
        def run(body: bytes, pos: int, out: list) -> int:
            for op in ops:
                pos = op(body, pos, out)
            return pos

        return run

    def repeat(self, op: Op, count: int | None) -> Op:
        length = self.u32()

        def run(body: bytes, pos: int, out: list) -> int:
            n = count
            if n is None:
                n, pos = length(body, pos)
                if n > len(body) - pos:  # every element takes at least a byte: refuse before looping
                    raise CdrError(f"a sequence declares {n} elements but the message holds fewer")
            for _ in range(n):
                pos = op(body, pos, out)
            return pos

        return run

    def u32(self) -> Callable[[bytes, int], tuple[int, int]]:
        layout = struct.Struct(self.order + "I")

        def read(body: bytes, pos: int) -> tuple[int, int]:
            pos = (pos + 3) & ~3
            return layout.unpack_from(body, pos)[0], pos + 4

        return read

    # reading

    def read(self, field: Field, path: str) -> Op:
        self.check_xcdr2(field)
        node, detail = field
        kind = _uniform_kind(node, detail)
        if node == Nodetype.BASE and kind is not None:
            layout = struct.Struct(self.order + kind)
            _, align = self.size_align(kind)

            def scalar(body: bytes, pos: int, out: list) -> int:
                pos = -(-pos // align) * align
                out.append(layout.unpack_from(body, pos)[0])
                return pos + layout.size

            return scalar
        if node == Nodetype.BASE:
            return self.string_op(path)
        if kind is not None:  # a fixed array or a message of one primitive: one numpy array
            return self.array_op(kind, _leaf_count(node, detail), path, keep=True, fixed=True)
        if node == Nodetype.NAME:  # mixed primitives (builtin_interfaces/Time): a tuple of its leaves
            codes = _fixed_codes(detail)
            if codes is not None and len({struct.calcsize(c) for c in codes}) == 1:  # no padding inside
                layout = struct.Struct(self.order + "".join(codes))
                _, align = self.size_align(codes[0])

                def record(body: bytes, pos: int, out: list) -> int:
                    pos = -(-pos // align) * align
                    out.append(layout.unpack_from(body, pos))
                    return pos + layout.size

                return record
            inner = self.sequence_of(self.message(detail, {f"{path}.{n}" for n, _ in fields_of(detail)}, path))

            def nested(body: bytes, pos: int, out: list) -> int:
                parts: list = []
                pos = inner(body, pos, parts)
                out.append(tuple(parts))
                return pos

            return nested
        element, _ = detail
        element_kind = _uniform_kind(*element)
        if node == Nodetype.SEQUENCE and element_kind is not None:
            return self.array_op(element_kind, _leaf_count(*element), path, keep=True)
        if node == Nodetype.SEQUENCE and element == (Nodetype.BASE, ("string", 0)):
            return self.strings_op(path)
        raise ValueError(f"cannot decode '{path}' as a whole: name its parts")

    def strings_op(self, path: str) -> Op:
        """A string sequence. Senders repeat the same names (joint names) in every message, so the bytes of
        the last one read are kept with where they started and their tuple: a repeat costs one comparison."""
        strings = self.string_op(path)
        length = self.u32()
        last: list = [(-1, b"", ())]  # one (start, bytes, names) tuple, replaced whole: read once per message

        def names(body: bytes, pos: int, out: list) -> int:
            start, raw, known = last[0]
            if pos == start and body.startswith(raw, pos):
                out.append(known)
                return pos + len(raw)
            n, end = length(body, pos)
            if n > len(body) - end:  # each string takes at least its 4-byte length
                raise CdrError(f"'{path}' declares {n} strings but the message holds fewer")
            parts: list = []
            for _ in range(n):
                end = strings(body, end, parts)
            decoded = tuple(parts)
            last[0] = (pos, body[pos:end], decoded)
            out.append(decoded)
            return end

        return names

    def string_op(self, path: str | None) -> Op:
        length = self.u32()

        def string(body: bytes, pos: int, out: list) -> int:
            n, pos = length(body, pos)
            if pos + n > len(body):
                raise CdrError(f"a string of {n} bytes runs past the end of the message")
            if path is not None:
                try:
                    out.append(body[pos : pos + n - 1].decode())
                except UnicodeDecodeError:
                    raise CdrError(f"'{path}' is not UTF-8 text") from None
            return pos + n

        return string

    def array_op(self, kind: str, per_element: int, path: str | None, keep: bool, fixed: bool = False) -> Op:
        """A numeric sequence (count first; elements of `per_element` numbers) or, `fixed`, a fixed array
        of `per_element` numbers."""
        size, align = self.size_align(kind)
        dtype = np.dtype(self.order + _DTYPES[kind])
        native = dtype.newbyteorder("=")
        if fixed:
            length = size * per_element

            def array(body: bytes, pos: int, out: list) -> int:
                pos = -(-pos // align) * align
                if pos + length > len(body):
                    raise CdrError(f"'{path}' runs past the end of the message")
                out.append(np.frombuffer(body, dtype, per_element, pos).astype(native))
                return pos + length

            return array
        count_of = self.u32()

        def sequence(body: bytes, pos: int, out: list) -> int:
            n, pos = count_of(body, pos)
            count = n * per_element
            if count:
                pos = -(-pos // align) * align
            end = pos + size * count
            if end > len(body):
                raise CdrError(f"'{path}' declares {count} values but the message holds fewer")
            if keep:
                values = np.frombuffer(body, dtype, count, pos).astype(native)
                out.append(values.reshape(n, per_element) if per_element > 1 else values)
            return end

        return sequence


class Decoder:
    """Reads the named fields of one message type ('sensor_msgs/msg/Imu'; paths like 'header.stamp',
    'orientation', 'position') from serialised bytes and returns them in the order named.

    A numeric field or an array of one primitive comes back as a numpy array (a sequence of Vector3 as
    shape (n, 3)), a message of mixed primitives (a stamp) as a tuple, a string as str, a string
    sequence as a tuple of str. Bytes that are not a whole message raise CdrError (a ValueError).
    """

    def __init__(self, type_name: str, paths: Sequence[str]) -> None:
        self.type_name, self.paths = type_name, tuple(paths)
        overlapping = [(a, b) for a in self.paths for b in self.paths if a != b and b.startswith(a + ".")]
        if overlapping or len(set(self.paths)) != len(self.paths):
            raise ValueError(f"{type_name}: paths {overlapping or self.paths} overlap; name each field once")
        self._programs: dict[tuple[str, int], Op] = {}
        self._program("<", 8)  # an unknown type or path fails here, not on the first message

    def _program(self, order: str, max_align: int) -> Op:
        program = self._programs.get((order, max_align))
        if program is None:
            compiler = _Compiler(order, max_align)
            ops = compiler.message(self.type_name, set(self.paths), "")
            index = self._reorder(ops)
            run = compiler.sequence_of(ops)

            def reordered(body: bytes, pos: int, out: list) -> int:
                pos = run(body, pos, out)
                out[:] = [out[i] for i in index]
                return pos

            program = run if index == sorted(index) else reordered

            self._programs[(order, max_align)] = program
        return program

    def _reorder(self, ops: list[Op]) -> list[int]:
        """Ops read in field order; callers name paths in their own order."""
        in_field_order = [p for p in self._field_order("", self.type_name) if p in self.paths]
        return [in_field_order.index(p) for p in self.paths]

    def _field_order(self, path: str, type_name: str) -> list[str]:
        found = []
        for name, (node, detail) in fields_of(type_name):
            sub = f"{path}.{name}" if path else name
            found.append(sub)
            if node == Nodetype.NAME:
                found += self._field_order(sub, detail)
        return found

    def decode(self, data: bytes | bytearray | memoryview) -> tuple:
        if len(data) < 4:
            raise CdrError(f"{self.type_name} of {len(data)} bytes is truncated")
        encapsulation = _ENCAPSULATIONS.get(data[1]) if data[0] == 0 else None
        if encapsulation is None:
            raise CdrError(f"{self.type_name} has encapsulation {bytes(data[:2]).hex()}, not CDR or final XCDR2")
        body = bytes(data[4:])
        program = self._program(*encapsulation)
        out: list = []
        try:
            pos = program(body, 0, out)
        except struct.error:
            raise CdrError(f"{self.type_name} of {len(data)} bytes is truncated") from None
        except CdrError as err:
            raise CdrError(f"{self.type_name} of {len(data)} bytes is truncated: {err}") from None
        if pos > len(body):
            raise CdrError(f"{self.type_name} of {len(data)} bytes is truncated")
        return tuple(out)
