"""Declarative validation of user configuration (TOML tables and CLI flags).

A schema is a list of :class:`Option` entries; :func:`check_table` returns a dict of
validated values with defaults filled in, or raises :class:`ConfigError` with a message
that names the field, the value and what was expected.
"""
from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from collections.abc import Callable

__all__ = ["ConfigError", "Option", "check_table", "option_choices", "option_expect", "load_toml",
           "REQUIRED"]


class ConfigError(ValueError):
    """A configuration value is missing, unknown, of the wrong type or out of range."""


REQUIRED = object()  #: marks an option without a default


@dataclass(frozen=True)
class Option:
    """One configuration field.

    Parameters
    ----------
    name : str
        Key in the table.
    kind : type or tuple of types
        Accepted type(s): ``float`` accepts integers too; ``str``, ``bool``, ``int``, ``list``.
    default : object
        Default value, or :data:`REQUIRED`.
    check : callable, optional
        ``check(value) -> bool``; False raises with ``expect`` in the message.
    expect : str or callable
        What a valid value is, for messages (e.g. "> 0 kg"), or a function returning it.
    choices : tuple of str or callable, optional
        Valid values of a string option, or a function returning them when the value is
        checked (a registry that plugins may extend).
    help : str
        Description with unit in brackets.
    flag : str
        Command-line flag of the option, where a command mirrors the schema (e.g.
        ``"--mass"``); empty: none.
    """

    name: str
    kind: Any
    default: Any = REQUIRED
    check: Callable[[Any], bool] | None = None
    expect: str = ""
    choices: tuple | None = None
    help: str = ""
    flag: str = ""



def did_you_mean(word: str, known) -> str:
    """`` (did you mean 'x'?)`` for the closest known name, or empty."""
    close = difflib.get_close_matches(word, list(known), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def toml_value(v) -> str:
    """``v`` as a campaign file writes it: ``true``/``false`` for booleans (Python's
    ``True`` would puzzle a TOML user), lists element by element, the rest as ``repr``
    (TOML accepts its single-quoted strings)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return repr(v)

def _type_ok(value, kind):
    kinds = kind if isinstance(kind, tuple) else (kind,)
    for k in kinds:
        if k is float and isinstance(value, (int, float)) and not isinstance(value, bool):
            return True
        if k is int and isinstance(value, int) and not isinstance(value, bool):
            return True
        if k not in (float, int) and isinstance(value, k):
            return True
    return False


def _type_name(kind):
    kinds = kind if isinstance(kind, tuple) else (kind,)
    names = {float: "a number", int: "an integer", str: "a string", bool: "true or false",
             list: "a list", dict: "a table"}
    return " or ".join(names.get(k, k.__name__) for k in kinds)


def option_choices(opt: Option) -> tuple | None:
    """The valid values of an option now (its ``choices``, called if a function)."""
    return tuple(opt.choices()) if callable(opt.choices) else opt.choices


def option_expect(opt: Option) -> str:
    """What a valid value of an option is, in words (its ``expect``, called if a function)."""
    return opt.expect() if callable(opt.expect) else opt.expect


def check_table(data: dict, schema: list[Option], where: str = "") -> dict:
    """Validate ``data`` against ``schema``.

    Parameters
    ----------
    data : dict
        Parsed table (e.g. from TOML).
    schema : list of Option
        Allowed fields.
    where : str
        Prefix for messages, e.g. the file and table name.

    Returns
    -------
    dict
        Every schema field, validated, defaults filled in.

    Raises
    ------
    ConfigError
        Naming the first offending field.
    """
    pre = f"{where}: " if where else ""
    by_name = {o.name: o for o in schema}
    unknown = [k for k in data if k not in by_name]
    if unknown:
        raise ConfigError(f"{pre}unknown key {unknown[0]!r}{did_you_mean(unknown[0], by_name)}"
                          f"; expected one of {sorted(by_name)}")
    out = {}
    for opt in schema:
        if opt.name not in data:
            if opt.default is REQUIRED:
                raise ConfigError(f"{pre}missing required key {opt.name!r} ({opt.help})")
            out[opt.name] = opt.default
            continue
        v = data[opt.name]
        if not _type_ok(v, opt.kind):
            raise ConfigError(f"{pre}{opt.name} = {toml_value(v)}: expected {_type_name(opt.kind)}")
        if isinstance(v, float) and not math.isfinite(v):
            raise ConfigError(f"{pre}{opt.name} = {toml_value(v)}: expected a finite number")
        choices = option_choices(opt)
        if choices is not None and v not in choices:
            raise ConfigError(f"{pre}{opt.name} = {toml_value(v)}: expected one of {list(choices)}")
        if opt.check is not None and not opt.check(v):
            raise ConfigError(f"{pre}{opt.name} = {toml_value(v)}: expected {option_expect(opt)}")
        out[opt.name] = float(v) if opt.kind is float else v
    return out


#: Largest configuration file read [B] (a campaign is a few kB).
MAX_TOML_BYTES = 1 << 20


def load_toml(path) -> dict:
    """Read a TOML file; a missing, oversized or too deeply nested file or a syntax error
    raises ConfigError naming the file."""
    path = Path(path)
    try:
        if path.is_file() and path.stat().st_size > MAX_TOML_BYTES:
            raise ConfigError(f"{path}: {path.stat().st_size:,} bytes; expected a TOML file "
                              f"of at most {MAX_TOML_BYTES:,} bytes")
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except RecursionError:
        raise ConfigError(f"{path}: values nested too deeply for a TOML file (arrays or "
                          "inline tables within each other); expected a campaign's tables "
                          "of numbers, strings and short lists") from None
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start}: "
                          f"{exc.object[exc.start:exc.start + 1]!r}); expected a TOML file") \
            from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a folder, expected a TOML file") from None
    except PermissionError:
        raise ConfigError(f"{path}: permission denied") from None
