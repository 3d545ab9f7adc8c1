"""A package face whose public names load on first use (PEP 562), shared by every package.

A package ``__init__`` lists its names and the module each comes from, and sets
``__getattr__ = lazy_names(__name__, {...})``: ``import package`` then stays
light, and ``package.Name`` imports its module the first time it is read.
Standard library only, so any package may import it (as it may
:mod:`analysis.schema`).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_names(package: str, names: Mapping[str, str]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package`` that imports each of ``names`` on first use.

    Args:
        package: The package's ``__name__`` (it must be importing, or imported).
        names: Public name -> the module that defines it.

    Returns:
        A ``__getattr__`` that imports the name's module, keeps the value in the
        package (so the next read is a plain attribute) and returns it; an
        unknown name raises :class:`AttributeError` as a module does.
    """
    table = dict(names)

    def __getattr__(name: str) -> Any:
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(table[name]), name)
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__
