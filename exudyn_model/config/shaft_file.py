"""A shaft file: shafts without a train, for the standalone modal analysis (`powertrain modal --shaft FILE.toml`).

The file holds only the train file's ``materials``, ``fe`` (optional), ``shafts`` and ``title`` /
``allow_implausible`` keys, with the same keys, units and ranges (keys.SHAFT_FILE; docs/configuration.md,
"Shaft files"); any other section is refused with the allowed ones named. No gears, bearings or engine are
needed: the seats of kind "bearing" are where the analysis puts its supports. The shipped example is
``exudyn_model/data/example_shaft.toml``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

from exudyn_model.config.params import ShaftPlacement, _build, _frozen_map, _materials, _shafts, read_toml
from exudyn_model.config.units import to_si
from exudyn_model.config.validation import ConfigError, check_document
from fem.geometry import Material
from fem.settings import ReductionSettings as FESettings

EXAMPLE = "example_shaft.toml"


@dataclass(frozen=True)
class ShaftSet:
    """The shafts of a shaft file, SI units, validated: what ``shafts.reduce.reduce_train_shaft`` needs of a
    train (``shaft(name)`` and ``fe``)."""

    title: str
    materials: Mapping[str, Material]
    fe: FESettings
    shafts: tuple[ShaftPlacement, ...]
    source: str = "<dict>"
    implausible: tuple[str, ...] = ()

    def shaft(self, name: str) -> ShaftPlacement:
        for s in self.shafts:
            if s.name == name:
                return s
        raise KeyError(f"no shaft '{name}' (shafts: {[s.name for s in self.shafts]})")


def parse_shafts(raw: Mapping[str, Any], source: str = "<dict>") -> ShaftSet:
    """Validate a parsed shaft file (module docstring) into a :class:`ShaftSet`; ConfigError naming the key."""
    try:
        checked = check_document(raw, "shaft_file")
    except ConfigError as e:
        if isinstance(raw, Mapping) and any(k in raw for k in ("gears", "gear_pairs", "bearings", "engine")):
            raise ConfigError(f"{e} (a whole train file goes with --config, not --shaft)") from None
        raise
    mats = _materials(raw)
    fe = _build(FESettings, to_si(raw.get("fe", {}), "fe"), "fe")
    return ShaftSet(str(raw.get("title", "")), _frozen_map(mats), fe, _shafts(raw, mats, fe), source,
                    tuple(checked.notes))


def load_shafts(path: str | Path | None = None) -> ShaftSet:
    """Read a shaft file (TOML; None: the shipped example, ``exudyn_model/data/example_shaft.toml``)."""
    return parse_shafts(*read_toml(path, EXAMPLE))
