"""Strict validation of the arrays handed to robot at its boundaries (filter, arm).

An argument is accepted when it is real numbers (float or int) of the expected shape. Rejected,
with a :class:`~robot.errors.ShapeError` that names the argument: a wrong shape, bool, complex,
string, object or other non-real dtypes, numpy masked arrays (the mask would be dropped
silently), and ragged nested sequences.
"""

from __future__ import annotations

import numpy as np

from robot.errors import ShapeError

_REAL_KINDS = frozenset("iuf")  # signed and unsigned integers, floats


def real_array(value: object, name: str, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a float64 array of ``shape``.

    Args:
        value: The argument as given.
        name: Its name in error messages, e.g. ``"FilterState.q"``.
        shape: The expected shape.

    Returns:
        ``value`` itself when it already is a float64 ndarray of that shape, else a converted
        copy.

    Raises:
        ShapeError: On a wrong shape, a non-real dtype, a masked array or ragged input.
    """
    if type(value) is np.ndarray:  # the hot path: a plain array (subclasses go the long way)
        arr = value
    elif isinstance(value, np.ma.MaskedArray):
        raise ShapeError(f"{name}: masked arrays are not accepted (fill the masked values first)")
    else:
        try:
            arr = np.asarray(value)
        except (ValueError, TypeError) as exc:
            raise ShapeError(
                f"{name}: expected real numbers of shape {shape}, got a ragged or malformed "
                f"{type(value).__name__} ({exc})"
            ) from None
        if type(arr) is not np.ndarray:
            raise ShapeError(f"{name}: expected a plain array, got {type(arr).__name__}")
    kind = arr.dtype.kind
    if kind != "f" and kind not in _REAL_KINDS:
        raise ShapeError(f"{name}: expected real numbers (float or int), got dtype {arr.dtype}")
    if arr.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape}, got {arr.shape}")
    if arr.dtype != np.float64:
        arr = arr.astype(np.float64)
    return arr
