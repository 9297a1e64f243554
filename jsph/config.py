"""Configuration schemas: every value a run reads, with its type, unit, default and range.

A user's configuration is a flat dict (or a scene file's table, or ``--set KEY=VALUE``).
:func:`validate` checks it once, where it is read: an unknown key, a wrong type or a value
out of range raises :class:`ConfigError` naming the key and what it allows. :func:`freeze`
makes the checked values a :class:`Config`: typed (each value of its entry's kind), frozen,
read by attribute (``cfg.dx``). Strings map to classes in the scene builders and nowhere
else.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Optional


class ConfigError(ValueError):
    """A configuration value is unknown, of the wrong type or out of range."""


@dataclass(frozen=True)
class Param:
    """One configuration entry.

    Attributes:
      name: key.
      kind: "float", "int", "bool", "str" or "floats" (a list of floats, each in range;
        given as a list or as comma-separated text).
      default: default value (None: required or derived).
      unit: unit shown to users ("m", "s", "-").
      doc: one line of help.
      lo, hi: allowed range (inclusive unless ``lo_open``/``hi_open``).
      choices: allowed strings.
    """

    name: str
    kind: str
    default: Any
    unit: str
    doc: str
    lo: Optional[float] = None
    hi: Optional[float] = None
    lo_open: bool = False
    hi_open: bool = False
    choices: Optional[tuple[str, ...]] = None

    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind == "bool":
            return "true or false"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        left = "(" if (self.lo_open or self.lo is None) else "["
        right = ")" if (self.hi_open or self.hi is None) else "]"
        kind = "list of floats, each" if self.kind == "floats" else self.kind
        return f"{kind} in {left}{lo}, {hi}{right}" + (f" {self.unit}" if self.unit not in ("", "-") else "")

    def check(self, value: Any) -> Any:
        """Returns ``value`` converted to this entry's kind, or raises :class:`ConfigError`."""
        bad = ConfigError(f"config key '{self.name}' = {value!r}: allowed {self.range_text()} ({self.doc})")
        if self.kind == "bool":
            if isinstance(value, bool):
                return value
            raise bad
        if self.kind == "floats":
            items = [v for v in value.split(",") if v.strip()] if isinstance(value, str) else value
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                items = [value]
            if not isinstance(items, (list, tuple)):
                raise bad
            try:
                nums = [float(v) for v in items]
            except (TypeError, ValueError):
                raise bad from None
            one = Param(self.name, "float", None, self.unit, self.doc, self.lo, self.hi, self.lo_open, self.hi_open)
            return [one.check(v) for v in nums]
        if self.kind == "str":
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise bad
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise bad
        if self.kind == "int":
            if float(value) != int(value):
                raise bad
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise bad
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            raise bad
        if self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)):
            raise bad
        return value


def validate(schema: dict[str, Param], values: dict[str, Any]) -> dict[str, Any]:
    """Fills defaults and checks every value of ``values`` against ``schema``."""
    unknown = sorted(set(values) - set(schema))
    if unknown:
        raise ConfigError(
            f"unknown config key(s) {', '.join(map(repr, unknown))}; known keys: {', '.join(sorted(schema))}"
        )
    out = {}
    for name, p in schema.items():
        v = values.get(name, p.default)
        out[name] = None if v is None else p.check(v)
    return out


_TYPES = {"float": float, "int": int, "bool": bool, "str": str, "floats": tuple}


class Config(Mapping):
    """A validated configuration: every key of its schema with a value of that key's kind
    (``float``, ``int``, ``bool``, ``str``, a tuple of floats; None where a key is unset),
    frozen, read by attribute (``cfg.dx``, ``cfg.t_end``). It is also a read-only mapping of
    the same values (``cfg["dx"]``, ``dict(cfg)``) for formulas that name keys and for
    records. Made by :func:`freeze`; :meth:`replace` is a changed copy, checked again."""

    __slots__ = ("_values", "_schema")

    def __init__(self, values: dict[str, Any], schema: dict[str, Param]):
        frozen = {k: tuple(v) if isinstance(v, list) else v for k, v in values.items()}
        object.__setattr__(self, "_values", frozen)
        object.__setattr__(self, "_schema", dict(schema))

    def __getattr__(self, name: str) -> Any:
        try:
            return self._values[name]
        except KeyError:
            raise AttributeError(f"no config key {name!r}; known keys: {', '.join(sorted(self._values))}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"a Config is frozen: cfg.replace({name}=...) makes a changed copy")

    def __delattr__(self, name: str) -> None:
        raise AttributeError("a Config is frozen")

    def __getitem__(self, key: str) -> Any:
        return self._values[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Config({self._values!r})"

    def __reduce__(self):
        return (Config, (self._values, self._schema))

    def replace(self, **changes: Any) -> Config:
        """A copy with ``changes``, each checked against its key's entry."""
        return freeze(self._schema, {**self._values, **changes})

    def types(self) -> dict[str, type]:
        """Each key's Python type (float, int, bool, str or tuple)."""
        return {k: _TYPES[p.kind] for k, p in self._schema.items()}

    def entry(self, key: str) -> Param:
        """The schema's entry of ``key`` (its kind, unit, doc and range)."""
        return self._schema[key]


def freeze(schema: dict[str, Param], values: dict[str, Any]) -> Config:
    """The :class:`Config` of ``values`` checked by :func:`validate` against ``schema`` (a key
    not given takes its default)."""
    return Config(validate(schema, values), schema)


def parse_assignment(text: str) -> tuple[str, Any]:
    """Parses ``KEY=VALUE`` from the command line; VALUE is JSON if it parses, else a string."""
    if "=" not in text:
        raise ConfigError(f"--set expects KEY=VALUE, got {text!r}")
    key, raw = text.split("=", 1)
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    return key.strip(), value


def read_csv_columns(path: str, columns: tuple[str, ...], what: str) -> list:
    """The named ``columns`` of a CSV file with a header, as 1D float arrays; ``what`` names
    the setting the file came from in the error a missing file or column gets."""
    import numpy as np

    try:
        data = np.genfromtxt(path, delimiter=",", names=True)
    except OSError as e:
        raise ConfigError(f"{what}: cannot read it ({e})") from None
    names = data.dtype.names or ()
    if any(c not in names for c in columns):
        raise ConfigError(f"{what}: needs a CSV header with columns {', '.join(columns)}; it has {names}")
    cols = [np.atleast_1d(data[c]).astype(float) for c in columns]
    for c, values in zip(columns, cols):
        bad = np.where(~np.isfinite(values))[0]
        if len(bad):
            raise ConfigError(
                f"{what}: row {bad[0] + 1} (line {bad[0] + 2}) has a non-numeric or missing {c!r}; "
                "allowed finite numbers"
            )
    return cols
