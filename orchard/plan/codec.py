"""Exact, data-only JSON encoding of result dataclasses (the tree store's format).

The encoder walks dataclass fields generically, so a field added to a result
class round-trips without changes here. Supported values: frozen dataclasses
of the allowed classes, tuples, lists, dicts with string keys, numpy arrays and
scalars of numeric or boolean dtype (stored as their exact bytes), ``str``,
``int``, ``float`` (exact: JSON numbers use ``repr``), ``bool`` and ``None``.
Decoding builds only the allowed classes and plain data; it never imports or
calls anything named in the input.
"""

from __future__ import annotations

import base64
import typing
from dataclasses import fields, is_dataclass
from typing import Any

import numpy as np

_TAG = "$"  # key of the type tag in an encoded object
_DTYPE_KINDS = "biuf"  # bool, signed, unsigned, float


class CodecError(ValueError):
    """A value the codec cannot encode, or data that is not a valid encoding."""


def dataclass_family(root: type) -> dict[str, type]:
    """``root`` and every dataclass its field annotations mention, by qualified name."""
    found: dict[str, type] = {}

    def visit(tp: Any) -> None:
        if isinstance(tp, type) and is_dataclass(tp):
            if tp.__qualname__ in found:
                return
            found[tp.__qualname__] = tp
            for hint in typing.get_type_hints(tp).values():
                visit(hint)
        for arg in typing.get_args(tp):
            visit(arg)

    visit(root)
    return found


def _array(a: np.ndarray) -> dict[str, Any]:
    if a.dtype.kind not in _DTYPE_KINDS:
        raise CodecError(f"cannot store an array of dtype {a.dtype}")
    data = np.ascontiguousarray(a).tobytes()
    return {
        _TAG: "ndarray",
        "dtype": a.dtype.str,
        "shape": list(a.shape),
        "data": base64.b64encode(data).decode("ascii"),
    }


def encode(value: Any, family: dict[str, type]) -> Any:
    """JSON-ready data for ``value``; :class:`CodecError` for anything unsupported."""
    if value is None or isinstance(value, bool | str):
        return value
    if isinstance(value, np.ndarray):
        return _array(value)
    if isinstance(value, np.generic):
        return {_TAG: "scalar", "array": _array(np.asarray(value))}
    if type(value) in (int, float):
        return value
    if isinstance(value, tuple):
        return {_TAG: "tuple", "items": [encode(v, family) for v in value]}
    if isinstance(value, list):
        return [encode(v, family) for v in value]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise CodecError("cannot store a dict with non-string keys")
        return {_TAG: "dict", "items": {k: encode(v, family) for k, v in value.items()}}
    if is_dataclass(value) and not isinstance(value, type):
        name = type(value).__qualname__
        if family.get(name) is not type(value):
            raise CodecError(f"cannot store a {name} (not a result class)")
        return {
            _TAG: "dataclass",
            "class": name,
            "fields": {f.name: encode(getattr(value, f.name), family) for f in fields(value)},
        }
    raise CodecError(f"cannot store a value of type {type(value).__name__}")


def _decode_array(data: Any) -> np.ndarray:
    if not isinstance(data, dict) or data.get(_TAG) != "ndarray":
        raise CodecError("bad array")
    dtype = np.dtype(str(data["dtype"]))
    shape = tuple(int(n) for n in data["shape"])
    if dtype.kind not in _DTYPE_KINDS or any(n < 0 for n in shape):
        raise CodecError("bad array")
    raw = base64.b64decode(str(data["data"]).encode("ascii"), validate=True)
    if len(raw) != dtype.itemsize * int(np.prod(shape, dtype=np.int64)):
        raise CodecError("bad array size")
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


def decode(data: Any, family: dict[str, type]) -> Any:
    """The value :func:`encode` gave ``data`` for; :class:`CodecError` if it is no encoding."""
    if data is None or isinstance(data, bool | str | int | float):
        return data
    if isinstance(data, list):
        return [decode(v, family) for v in data]
    if not isinstance(data, dict):
        raise CodecError(f"unexpected {type(data).__name__}")
    tag = data.get(_TAG)
    if tag == "ndarray":
        return _decode_array(data)
    if tag == "scalar":
        a = _decode_array(data["array"])
        if a.shape != ():
            raise CodecError("bad scalar")
        return a[()]
    if tag == "tuple":
        return tuple(decode(v, family) for v in data["items"])
    if tag == "dict":
        return {str(k): decode(v, family) for k, v in data["items"].items()}
    if tag == "dataclass":
        cls = family.get(str(data["class"]))
        stored = data["fields"]
        if cls is None or not isinstance(stored, dict):
            raise CodecError(f"unknown class {data['class']!r}")
        names = [f.name for f in fields(cls)]
        if sorted(stored) != sorted(names):
            raise CodecError(f"{cls.__qualname__}: fields differ")
        return cls(**{name: decode(stored[name], family) for name in names})
    raise CodecError(f"unknown tag {tag!r}")
