"""Check a YAML tree against a dataclass schema before Drake's ``yaml_load_typed`` loads it.

``yaml_load_typed`` rejects unknown keys and wrong types too, but its messages do not always name
the key; this check does, in one line (``forearm.lift_hieght: unknown key; known keys here: ...``).
"""

import dataclasses
import re
import typing

import yaml

from drake_prosthesis.errors import UserError


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader that refuses duplicate keys (PyYAML keeps the last one silently) and
    reads YAML 1.2 floats such as ``1e-9`` (YAML 1.1 would make them strings)."""


def _mapping_without_duplicates(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark)
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping_without_duplicates)
_StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def load_yaml_text(text: str, where: str = ""):
    """Parse YAML text strictly (no duplicate keys); a syntax error becomes a one-line UserError
    prefixed with ``where`` (e.g. the file's path and ': ')."""
    try:
        return yaml.load(text, Loader=_StrictLoader)
    except yaml.YAMLError as err:
        raise UserError(f"{where}not valid YAML: {' '.join(str(err).split())}") from None


def read_text_file(path, what: str = "file") -> str:
    """A text file's contents; a missing file, a folder, an unreadable or non-UTF-8 file is a
    one-line UserError naming the path."""
    from pathlib import Path

    path = Path(path)
    if not path.exists():
        raise UserError(f"{what} not found: {path}")
    if path.is_dir():
        raise UserError(f"{path}: is a folder, expected a {what}")
    try:
        return path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as err:
        raise UserError(f"{path}: not a text (UTF-8) {what}: byte {err.start} cannot be decoded") from None
    except OSError as err:
        raise UserError(f"{path}: cannot be read: {err.strerror}") from None


def check_against_schema(node, schema, where: str = "", root: str = "file") -> None:
    """Raise UserError naming the dotted key of the first unknown key or wrongly typed value of
    the YAML tree ``node`` against the dataclass ``schema`` (YAML's own types are loose)."""
    if not isinstance(node, dict):
        raise UserError(f"{where or root}: expected a mapping of keys, got {node!r}")
    fields = {f.name: f for f in dataclasses.fields(schema)}
    hints = typing.get_type_hints(schema)
    for key, value in node.items():
        name = f"{where}.{key}" if where else str(key)
        if key not in fields:
            raise UserError(f"{name}: unknown key; known keys here: {', '.join(fields)}")
        _check_value(value, hints[key], name)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_value(value, hint, name: str) -> None:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin is typing.Union:
        if value is None:
            if type(None) not in args:
                raise UserError(f"{name}: a value is required")
            return
        hint = next(a for a in args if a is not type(None))
        origin, args = typing.get_origin(hint), typing.get_args(hint)
    if value is None:
        raise UserError(f"{name}: a value is required")
    if dataclasses.is_dataclass(hint):
        check_against_schema(value, hint, name)
    elif origin is list:
        if not isinstance(value, list):
            raise UserError(f"{name}: expected a list, got {value!r}")
        for i, item in enumerate(value):
            _check_value(item, args[0], f"{name}[{i}]")
    elif origin is dict:
        if not isinstance(value, dict):
            raise UserError(f"{name}: expected a mapping, got {value!r}")
        for k, item in value.items():
            _check_value(item, args[1], f"{name}.{k}")
    elif hint is float and not _is_number(value):
        raise UserError(f"{name}: expected a number, got {value!r}")
    elif hint is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise UserError(f"{name}: expected an integer, got {value!r}")
    elif hint is bool and not isinstance(value, bool):
        raise UserError(f"{name}: expected true or false, got {value!r}")
    elif hint is str and not isinstance(value, str):
        raise UserError(f"{name}: expected a string, got {value!r}")
