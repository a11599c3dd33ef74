"""A compiled record passed to numba kernels by address instead of by value.

numba passes a namedtuple argument by value, flattened into its scalars: the compiled model and
the run state (``dynamics.compiled``) are about 1,800 of them (an array is seven), so every call
of a kernel with both records spelled out 1,800 arguments, and every kernel's signature and
prologue as many parameters. That plumbing was most of the engine's cold compile (numba's
lowering, then LLVM's optimisation and code generation of every caller again; measured in
``benchmarks/results.md``).

:class:`RecordReference` holds a record (a namedtuple of arrays, scalars and namedtuples) and a
copy of its native struct in a buffer of its own. Compiled code receives one pointer
(:class:`RecordReferenceType`, an opaque pointer) and reads a field with a load from it:
``m.bodies`` in a kernel means the same as on the namedtuple, so kernels are written against the
namedtuple and work with either. Arrays are shared, not copied: a kernel that writes into
``s.y`` writes into ``reference.value.y``. A record's fields cannot be replaced (namedtuples are
immutable); build a new reference for a new record.

The struct holds one reference to each array's memory (numba's meminfo), taken when it is
written and released when the :class:`RecordReference` is collected, so the arrays stay valid
for compiled code that counts references (the entry kernels) and for code that does not (the
kernels compiled with ``_nrt=False``, where a load is all a field read costs). The struct is
written from Python: an array through numba's own runtime function for unboxing arrays
(``NRT_adapt_ndarray_from_python``, called with ctypes), a scalar as its bytes; no compiled
function per field type is loaded or compiled for it.
"""

from __future__ import annotations

import ctypes
import sys
import weakref
from typing import Any

import numpy as np
from numba import types
from numba.core import cgutils, imputils
from numba.core.extending import NativeValue, lower_getattr_generic, models, register_model, typeof_impl, unbox
from numba.core.runtime import _nrt_python
from numba.core.typing.templates import AttributeTemplate, infer_getattr

_ALIGNMENT = 64
"""Alignment of the buffer that holds a record's native struct [bytes]."""


class RecordReferenceType(types.Type):
    """numba type of a :class:`RecordReference` to a record of numba type ``record``."""

    def __init__(self, record: types.BaseNamedTuple):
        self.record = record
        super().__init__(name=f"RecordReference({record.name})")

    @property
    def key(self):
        return self.record


register_model(RecordReferenceType)(models.OpaqueModel)


class RecordReference:
    """A record (namedtuple) and the address of its native struct (module docstring).

    ``value`` is the record itself, for Python; compiled code receives ``address``."""

    __slots__ = ("value", "address", "numba_type", "_buffer", "__weakref__")

    def __init__(self, value: Any):
        from numba import typeof
        from numba.core.registry import cpu_target
        self.value = value
        self.numba_type = RecordReferenceType(typeof(value))
        context = cpu_target.target_context
        size = context.get_abi_sizeof(context.get_data_type(self.numba_type.record))
        self._buffer = np.zeros(size + _ALIGNMENT, dtype=np.uint8)
        start = self._buffer.ctypes.data
        self.address = start + (-start) % _ALIGNMENT
        leaves = list(_leaves(context, value, self.numba_type.record, self.address))
        arrays = []            # where the struct holds a reference to an array's memory
        try:
            for leaf, leaf_type, where in leaves:
                _store(context, leaf, leaf_type, where)
                if isinstance(leaf_type, types.Array):
                    arrays.append(where)
        except BaseException:
            _release_arrays(arrays, self._buffer)
            raise
        weakref.finalize(self, _release_arrays, arrays, self._buffer)

    def __getattr__(self, name: str):
        """Python reads a field of the record through its reference (a nested record). Only
        called for names that are not the reference's own: an unset slot (a reference being
        built or copied) is an AttributeError, not a lookup through ``value``."""
        if name in RecordReference.__slots__:
            raise AttributeError(name)
        return getattr(self.value, name)

    def __reduce__(self):
        """A copy is a new reference to the record (an address is only good in this process)."""
        return RecordReference, (self.value,)

    def __repr__(self) -> str:
        return f"RecordReference({type(self.value).__name__})"


def _leaves(context, value, numba_type, address: int):
    """(leaf, numba type, address) of every array and scalar of the record ``value`` of numba
    type ``numba_type`` whose native struct starts at ``address``, at the offsets of LLVM's layout
    of numba's data representation (a struct of the fields' data types, or an array of them for a
    namedtuple of one type)."""
    if not isinstance(numba_type, types.BaseTuple):
        yield value, numba_type, address
        return
    offset = 0
    for item, item_type in zip(value, numba_type.types):
        data_type = context.get_data_type(item_type)
        alignment = context.get_abi_alignment(data_type)
        offset += (-offset) % alignment
        yield from _leaves(context, item, item_type, address + offset)
        offset += context.get_abi_sizeof(data_type)


# numba's runtime, called from Python as numba's own unboxing calls it (with the GIL held:
# releasing an array's memory may drop the last reference to the numpy array)
_ADAPT_ARRAY = ctypes.PYFUNCTYPE(ctypes.c_int, ctypes.py_object, ctypes.c_void_p)(
    _nrt_python.c_helpers["adapt_ndarray_from_python"])
"""``NRT_adapt_ndarray_from_python(array, struct)``: write a numpy array's numba data
representation (meminfo, parent, size, item size, data, shape, strides) at ``struct``, with a
new reference to its memory (a meminfo that holds the array); 0 on success."""
_RELEASE_MEMINFO = ctypes.PYFUNCTYPE(None, ctypes.c_void_p)(_nrt_python.c_helpers["MemInfo_release"])
"""``NRT_MemInfo_release(meminfo)``: give back one reference to an array's memory."""


def _store(context, leaf, leaf_type, where: int) -> None:
    """Write ``leaf`` (numba type ``leaf_type``) in numba's data representation at address
    ``where``; an array's memory gains a reference, held by the struct."""
    size = context.get_abi_sizeof(context.get_data_type(leaf_type))
    if isinstance(leaf_type, types.Array):
        if size != 8 * (5 + 2 * leaf_type.ndim) or _ADAPT_ARRAY(leaf, where) != 0:
            raise TypeError(f"cannot store an array of numba type {leaf_type} in a record reference")
        return
    if isinstance(leaf_type, RecordReferenceType):      # a nested reference: its address
        data = ctypes.c_void_p(leaf.address).value.to_bytes(ctypes.sizeof(ctypes.c_void_p), sys.byteorder)
    elif isinstance(leaf_type, types.Boolean):
        data = bytes([1 if leaf else 0])           # numba stores a boolean as one byte
    elif isinstance(leaf_type, (types.Integer, types.Float, types.Complex)):
        data = np.asarray(leaf, dtype=np.dtype(str(leaf_type))).tobytes()
    else:
        raise TypeError(f"cannot store a field of numba type {leaf_type} in a record reference")
    if len(data) != size:
        raise TypeError(f"numba type {leaf_type}: {len(data)} bytes where the struct holds {size}")
    ctypes.memmove(where, data, size)


def _release_arrays(arrays: list[int], buffer: np.ndarray) -> None:
    """Release the references to the arrays' memory that the struct in ``buffer`` holds (at the
    addresses ``arrays``; an array's meminfo pointer is the first member of its struct)."""
    for where in arrays:
        _RELEASE_MEMINFO(ctypes.c_void_p.from_address(where).value)


@typeof_impl.register(RecordReference)
def _typeof_reference(value, context) -> RecordReferenceType:
    return value.numba_type


@unbox(RecordReferenceType)
def _unbox_reference(typ, obj, c):
    address = c.pyapi.object_getattr_string(obj, "address")
    pointer = c.pyapi.long_as_voidptr(address)
    c.pyapi.decref(address)
    return NativeValue(pointer, is_error=cgutils.is_null(c.builder, pointer))


def _field_type(record: types.BaseNamedTuple, attr: str):
    return record.types[record.fields.index(attr)] if attr in record.fields else None


@infer_getattr
class _ReferenceAttributes(AttributeTemplate):
    key = RecordReferenceType

    def generic_resolve(self, typ: RecordReferenceType, attr: str):
        return _field_type(typ.record, attr)


def _load(context, builder, record: types.BaseNamedTuple, pointer):
    """The record's value loaded from the struct at ``pointer`` (an ``i8*``)."""
    model = context.data_model_manager[record]
    data_type = model.get_data_type()
    stored = builder.load(builder.bitcast(pointer, data_type.as_pointer()))
    return model.from_data(builder, stored)


@lower_getattr_generic(RecordReferenceType)
def _reference_getattr(context, builder, typ: RecordReferenceType, value, attr: str):
    record = typ.record
    loaded = _load(context, builder, record, value)
    index = record.fields.index(attr)
    field = builder.extract_value(loaded, index)
    return imputils.impl_ret_borrowed(context, builder, record.types[index], field)


__all__ = ["RecordReference", "RecordReferenceType"]

