"""A parsed train file checked against the key tables (exudyn_model.config.keys) before any value is used.

Rejected, each with a message that names the key (its path in the file) and what is allowed:
unknown sections and keys (with the closest allowed spelling), missing required ones, a
field given twice (``width_mm`` and ``width_m``), a unit suffix of the wrong quantity or a
missing one, a value of the wrong kind (a string for a boolean, a scalar for an array or a
table), non-finite numbers, values outside their range and names outside the safe pattern
(``NAME_PATTERN``: names become signal keys ``bearing:B1:Fx`` and file names).
Values outside a plausible range pass when the file sets ``allow_implausible = true``; they
are listed in ``Checked.notes``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import difflib
import math
import re
from typing import Any, Mapping

from exudyn_model.config.keys import REMOVED, SECTIONS, Key
from exudyn_model.config.units import DIMENSIONS, UNIT_FACTORS, split_unit, units_of

# letters and digits, words joined by single '_' or '-': no ':' (the signal-key separator), no '__'
# (its file encoding), no '/', '.', spaces; at most NAME_MAX characters
NAME_PATTERN = re.compile(r"[A-Za-z0-9]+(?:[-_][A-Za-z0-9]+)*")
NAME_MAX = 32
OVERRIDE = "allow_implausible"


class ConfigError(ValueError):
    """A train description that cannot be used; the message names the key."""


@dataclass
class Checked:
    """allow_implausible: the file's override; notes: the values it let through."""

    allow_implausible: bool = False
    notes: list[str] = field(default_factory=list)
    root: Mapping[str, Any] = field(default_factory=dict)


def show(value: Any) -> str:
    """A value for a message: its repr (at most 60 characters) and its TOML kind."""
    kinds = {bool: "a boolean", str: "a string", int: "an integer", float: "a number", list: "an array",
             dict: "a table"}
    text = repr(value)
    text = text if len(text) <= 60 else text[:57] + "..."
    kind = next((k for t, k in kinds.items() if isinstance(value, t)), type(value).__name__)
    return f"{text} ({kind})"


def check_name(value: Any, path: str) -> str:
    """`value` if it is a safe name (NAME_PATTERN, at most NAME_MAX characters), else ConfigError."""
    if not isinstance(value, str) or len(value) > NAME_MAX or not NAME_PATTERN.fullmatch(value):
        raise ConfigError(f"{path} must be a name of 1-{NAME_MAX} letters or digits, words joined by single '_' "
                          f"or '-' (e.g. 'G33', 'bearing_steel'; ':' and '__' are reserved for signal keys), "
                          f"got {show(value)}")
    return value


def spelled(name: str, key: Key) -> str:
    """The key as written in a file, in its display unit: 'face_width_mm'."""
    return f"{name}_{key.unit}" if key.unit else name


def check_document(raw: Mapping[str, Any], section: str = "train") -> Checked:
    """Check a parsed train file (the mapping tomllib gives) against keys.TRAIN (section "train"), or a shaft
    file against keys.SHAFT_FILE (section "shaft_file")."""
    if not isinstance(raw, Mapping):
        raise ConfigError(f"train: a train description must be a TOML table, got {show(raw)}")
    allow = raw.get(OVERRIDE, False)
    if not isinstance(allow, bool):
        raise ConfigError(f"{OVERRIDE} must be true or false (a TOML boolean, without quotes), got {show(allow)}")
    ctx = Checked(allow, [], raw)
    _check_table(raw, section, "", ctx)
    return ctx


def _path(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def _resolve(raw_key: str, spec: Mapping[str, Key], section: str, where: str) -> tuple[str, str | None]:
    """(field, unit suffix or None) of a key as written; ConfigError if the table has no such key."""
    if raw_key in spec and spec[raw_key].unit is None:
        return raw_key, None
    name, _, unit = split_unit(raw_key)
    path = _path(where, raw_key)
    if name not in spec:
        if (section, name) in REMOVED:
            raise ConfigError(f"{path}: {REMOVED[(section, name)]}")
        spellings = [spelled(f, k) for f, k in spec.items()]
        close = difflib.get_close_matches(raw_key, spellings, n=1, cutoff=0.6)
        what = "section or key" if section in ("train", "shaft_file") else "key"
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise ConfigError(f"{where or 'train'}: unknown {what} {raw_key!r}{hint}; allowed keys: {', '.join(spellings)}")
    key = spec[name]
    if key.unit is None and unit is not None and not (unit == "percent" and key.kind == "number"):
        raise ConfigError(f"{path}: {name} is dimensionless, write it without a unit suffix ('{name}')")
    if key.unit is not None:
        dim = DIMENSIONS[key.unit]
        if unit is None:
            raise ConfigError(f"{path} needs a unit suffix, e.g. '{name}_{key.unit}' ({dim}: "
                              f"{', '.join(units_of(dim))})")
        if DIMENSIONS[unit] != dim:
            raise ConfigError(f"{path}: '{unit}' is a unit of {DIMENSIONS[unit]}, {name} is a {dim} "
                              f"(suffixes {', '.join(units_of(dim))})")
    return name, unit


def _check_table(table: Any, section: str, where: str, ctx: Checked, partial: bool = False,
                 given: frozenset = frozenset()) -> None:
    spec = SECTIONS[section]
    seen: dict[str, tuple[str, str | None]] = {}
    for raw_key in table:
        if not isinstance(raw_key, str):
            raise ConfigError(f"{where or 'train'}: keys must be strings, got {show(raw_key)}")
        name, unit = _resolve(raw_key, spec, section, where)
        if name in seen:
            raise ConfigError(f"{where or 'train'}: '{seen[name][0]}' and '{raw_key}' both give {name}; keep one")
        seen[name] = (raw_key, unit)
    for name, key in spec.items():
        if name in seen:
            raw_key, unit = seen[name]
            _check_value(table[raw_key], key, _path(where, raw_key), unit, ctx)
        elif key.required and not partial and name not in given:
            if key.kind in ("table", "tables", "named_tables"):
                brackets = f"[[{name}]]" if key.kind == "tables" else f"[{name}]"
                raise ConfigError(f"{where or 'train'}: missing section {brackets} ('{name}')")
            raise ConfigError(f"{where or 'train'}: missing key '{spelled(name, key)}'")


def _number(value: Any, path: str, integer: bool = False) -> None:
    if integer:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{path} must be an integer, got {show(value)}")
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{path} must be a number, got {show(value)}")
    if not math.isfinite(value):
        raise ConfigError(f"{path} must be a finite number, got {show(value)}")


def _in_range(value: float, key: Key, path: str, unit: str | None, ctx: Checked) -> None:
    if key.lo is None and key.hi is None:
        return
    f_key = UNIT_FACTORS[key.unit] if key.unit else 1.0
    f_user = UNIT_FACTORS[unit] if unit else 1.0
    v = value * f_user
    lo, hi = key.lo * f_key, key.hi * f_key
    if lo - 1e-9 * abs(lo) <= v <= hi + 1e-9 * abs(hi):
        return
    rng = f"[{lo / f_user:g}, {hi / f_user:g}]" + (f" {unit}" if unit else "")
    if key.hard or not ctx.allow_implausible:
        kind = "allowed" if key.hard else "plausible"
        tail = "" if key.hard else f"; set {OVERRIDE} = true at the top of the train file to use it anyway"
        raise ConfigError(f"{path} = {value!r} is outside the {kind} range {rng}{tail}")
    ctx.notes.append(f"{path} = {value!r} is outside the plausible range {rng} (accepted: {OVERRIDE} = true)")


def _count(n: int, key: Key, path: str, what: str) -> None:
    if key.count is None:
        return
    a, b = key.count
    if not a <= n <= b:
        need = f"{a}" if a == b else f"{a} to {b}"
        raise ConfigError(f"{path} must have {need} {what}, got {n}")


def _entry_label(path: str, j: int, entry: Any) -> str:
    n = entry.get("name") if isinstance(entry, Mapping) else None
    ok = isinstance(n, str) and len(n) <= NAME_MAX and NAME_PATTERN.fullmatch(n)
    return f"{path}[{j}] ('{n}')" if ok else f"{path}[{j}]"


def _check_value(value: Any, key: Key, path: str, unit: str | None, ctx: Checked) -> None:
    kind = key.kind
    if kind in ("number", "int"):
        _number(value, path, kind == "int")
        _in_range(value, key, path, unit, ctx)
    elif kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(f"{path} must be true or false (a TOML boolean, without quotes), got {show(value)}")
    elif kind in ("str", "choice"):
        if not isinstance(value, str) or (kind == "choice" and value not in key.choices):
            allowed = f"one of {list(key.choices)}" if kind == "choice" else "a string"
            raise ConfigError(f"{path} must be {allowed}, got {show(value)}")
        _count(len(value), key, path, "characters")
    elif kind == "name":
        check_name(value, path)
    elif kind in ("numbers", "ints", "names"):
        if not isinstance(value, list):
            what = {"numbers": "numbers", "ints": "integers", "names": "names"}[kind]
            raise ConfigError(f"{path} must be an array of {what} ([a, b, ...]), got {show(value)}")
        _count(len(value), key, path, "values")
        for j, v in enumerate(value):
            if kind == "names":
                check_name(v, f"{path}[{j}]")
            else:
                _number(v, f"{path}[{j}]", kind == "ints")
                _in_range(v, key, f"{path}[{j}]", unit, ctx)
    elif kind == "table":
        if not isinstance(value, Mapping):
            raise ConfigError(f"{path} must be a table ([{path}] or {{ key = value, ... }}), got {show(value)}")
        _check_table(value, key.table, path, ctx, partial=key.partial)
    elif kind == "tables":
        if not isinstance(value, list):
            form = f"[[{path}]] sections" if "." not in path else "[{ key = value, ... }, ...]"
            raise ConfigError(f"{path} must be an array of tables ({form}), got {show(value)}")
        _count(len(value), key, path, "entries")
        defaults = ctx.root.get(key.defaults) if key.defaults else None
        given = frozenset(split_unit(k)[0] for k in defaults) if isinstance(defaults, Mapping) else frozenset()
        for j, entry in enumerate(value):
            label = _entry_label(path, j, entry)
            if not isinstance(entry, Mapping):
                raise ConfigError(f"{label} must be a table ({{ key = value, ... }}), got {show(entry)}")
            _check_table(entry, key.table, label, ctx, given=given)
    elif kind == "named_tables":
        if not isinstance(value, Mapping):
            raise ConfigError(f"{path} must be a table of tables ([{path}.<name>]), got {show(value)}")
        _count(len(value), key, path, "entries")
        for n, entry in value.items():
            check_name(n, f"{path} name {n!r}")
            if not isinstance(entry, Mapping):
                raise ConfigError(f"{path}.{n} must be a table ([{path}.{n}] with its keys), got {show(entry)}")
            _check_table(entry, key.table, f"{path}.{n}", ctx)
    else:  # pragma: no cover - keys.KINDS
        raise AssertionError(kind)


def key_table_markdown(section: str) -> str:
    """The Markdown table of a section's keys (docs/configuration.md): key, kind, range, source."""
    rows = ["| key | kind | range | why |", "|---|---|---|---|"]
    for name, key in SECTIONS[section].items():
        if key.kind in ("table", "tables", "named_tables"):
            continue
        if key.lo is not None:
            rng = f"{key.lo:g} .. {key.hi:g}" + (f" {key.unit}" if key.unit else "") + (" (hard)" if key.hard else "")
        elif key.choices:
            rng = ", ".join(f"`{c}`" for c in key.choices)
        else:
            rng = ""
        kind = key.kind + (f" x {key.count[0]}" if key.kind in ("numbers", "ints", "names") and key.count
                           and key.count[0] == key.count[1] else "")
        req = " (required)" if key.required else ""
        rows.append(f"| `{spelled(name, key)}`{req} | {kind} | {rng} | {key.why} |")
    return "\n".join(rows)
