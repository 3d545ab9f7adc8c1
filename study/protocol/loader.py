"""Reading a protocol: YAML with duplicate keys refused, validation errors as one line each.

Numbers are read as people write them: besides YAML 1.1's floats (``0.05``,
``1.0e+9``), the YAML 1.2 core schema's (``5e-2``, ``1e9``, ``1.0e9``), which
PyYAML would otherwise read as text. :func:`yaml_value` reads one value the
same way (``sari sweep --vary sigma=5e-2``).

Every failure is a :class:`~study.protocol.ProtocolError` naming the file, the
key path and the reason: a missing or unreadable file, invalid YAML (with its
line and column), a key given twice in one mapping, or a value the models of
:mod:`study.protocol.schema` refuse (pydantic's error, reworded in protocol terms).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from study.protocol.bounds import bound_of
from study.protocol.errors import Problem, ProtocolError, format_path
from study.protocol.plausible import template
from study.protocol.schema import SOURCE, Protocol


class _UniqueKeyLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses a key given twice in one mapping."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node)
        try:
            duplicate = key in seen
        except TypeError:  # unhashable: let the safe constructor report it
            break
        if duplicate:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping",
                node.start_mark,
                f"found duplicate key {key!r}",
                key_node.start_mark,
            )
        seen.add(key)
    return loader.construct_mapping(node)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)

_YAML12_FLOAT = re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?$")
"""The YAML 1.2 core schema's float (tried after YAML 1.1's int rule: ``12`` stays an int)."""
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float", _YAML12_FLOAT, list("-+0123456789.")
)


def yaml_value(text: str) -> Any:
    """One YAML value (a scalar or a flow collection), numbers read as a protocol reads them.

    Raises:
        yaml.YAMLError: If ``text`` is not YAML.
    """
    return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass


_RANGE_ERRORS = frozenset(
    ("greater_than", "greater_than_equal", "less_than", "less_than_equal", "finite_number")
)
"""Pydantic's errors of a number out of its field's range (told with the bounds table's row)."""


def _error_line(err: Mapping[str, Any]) -> tuple[str, str]:
    """(path, reason) of one pydantic error, in protocol terms."""
    loc = tuple(err["loc"])
    problem = (err.get("ctx") or {}).get("error")
    kind = err["type"]
    if isinstance(problem, Problem):
        return format_path(loc + problem.path), problem.reason
    if kind == "missing":
        return format_path(loc), "missing required key"
    if kind == "extra_forbidden":
        return format_path(loc[:-1]), f"unknown key {loc[-1]!r}"
    value = err.get("input")
    row = bound_of(template(loc)) if kind in _RANGE_ERRORS else None
    if row is not None and isinstance(value, int | float) and not isinstance(value, bool):
        reason = row.refusal(value) or f"{err['msg']} [{row.unit}] (got {value!r})"
        return format_path(loc), reason  # the bound and its unit from the bounds table
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        reason = "expected a mapping"
    elif kind == "list_type":
        reason = "expected a list"
    elif kind == "string_type":
        reason = "expected a string (quote it in YAML)"
    elif kind == "too_short":
        return format_path(loc), f"expected at least {err['ctx']['min_length']} item(s), got none"
    elif kind == "string_pattern_mismatch":
        reason = "expected letters, digits, '_', '.' or '-', starting with a letter or digit"
    else:
        reason = str(err["msg"]).removeprefix("Value error, ")
    if value is None or isinstance(value, str | int | float | bool):
        reason += f" (got {value!r})"
    else:
        reason += f" (got a {type(value).__name__})"
    return format_path(loc), reason


def _from_validation_error(exc: ValidationError, source: str) -> ProtocolError:
    errors = exc.errors()
    path, reason = _error_line(errors[0])
    if len(errors) > 1:
        reason += f" (and {len(errors) - 1} more)"
    return ProtocolError(reason, source=source, path=path or "top level")


def parse_protocol(data: Any, source: str = "<dict>") -> Protocol:
    """Validate plain data (e.g. a parsed YAML document) as a protocol.

    Args:
        data: The protocol as a mapping.
        source: Name used in error messages (the file it came from).

    Raises:
        ProtocolError: Naming ``source``, the key path and the reason.
    """
    if data is None:
        raise ProtocolError("the protocol is empty", source=source, path="top level")
    if not isinstance(data, Mapping):
        raise ProtocolError(
            f"expected a mapping of protocol keys (study, version, participants, phases, ...), "
            f"got a {type(data).__name__}",
            source=source,
            path="top level",
        )
    try:
        return Protocol.model_validate(dict(data), context={SOURCE: source})
    except ValidationError as exc:
        raise _from_validation_error(exc, source) from None


def load_protocol(path: str | Path) -> Protocol:
    """Read and validate a YAML protocol file.

    Raises:
        ProtocolError: For a missing or unreadable file, invalid YAML (with its
            line and column), a key given twice, or an invalid protocol.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ProtocolError("no such file", source=source) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ProtocolError(f"cannot read the file ({exc})", source=source) from None
    try:
        data = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        what = exc.problem or exc.context or "malformed"
        raise ProtocolError(f"invalid YAML: {what}", source=source, path=where) from None
    except yaml.YAMLError as exc:
        raise ProtocolError(f"invalid YAML: {exc}", source=source) from None
    return parse_protocol(data, source)
