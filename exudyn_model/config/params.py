"""The train description: one TOML file read into frozen, validated dataclasses.

``load_train()`` returns the embedded paper train
(``exudyn_model/data/paper_train.toml``); ``load_train(path)`` reads a user's
file: a regular UTF-8 file of at most ``MAX_FILE_BYTES``. The whole file is checked
against the key tables first (``exudyn_model.config.validation``, ``config.keys``:
unknown or missing keys, kinds, units, ranges, names), then units are converted to SI
once, here (see ``exudyn_model.config.units``) and the parts are cross-checked. Every
error names the offending key (``shafts[1].seats[2].width_mm``) and the
allowed range.

Sections: ``materials``, ``fe`` (mesh and reduction settings), ``shafts``
(segments, seats, placement), ``gear_defaults`` / ``gears`` / ``gear_pairs``,
``bearing_defaults`` / ``bearings``, ``engine``, ``crankshaft``, ``load``,
``coupling`` (engine-transmission coupling, optional: defaults below).
The physics parameters of gears, bearings and the engine are kept as SI
mappings here and turned into the dataclasses of
``exudyn_model.physics`` by ``exudyn_model.config.parts``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
import math
from pathlib import Path
import stat
import tomllib
from types import MappingProxyType
from typing import Any, Mapping

from exudyn_model.config.units import to_si
from exudyn_model.config.validation import ConfigError, check_document
from fem.geometry import Material, Seat, Segment, ShaftGeometry
from fem.mesh_size import check_reduction_size
from fem.settings import ReductionSettings as FESettings  # the [fe] section

DEFAULT_TRAIN = "paper_train.toml"
MAX_FILE_BYTES = 1_000_000  # the paper train is 11 kB
__all__ = ["ConfigError", "TrainParams", "load_train", "parse_train"]


def _err(where: str, msg: str) -> ConfigError:
    return ConfigError(f"{where}: {msg}")


def _frozen_map(d: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(d))


@dataclass(frozen=True)
class ShaftPlacement:
    """A shaft and where it sits: axis parallel to global z through
    ``center_xy`` [m], local z = 0 at global ``z_offset`` [m]."""

    geometry: ShaftGeometry
    center_xy: tuple[float, float] = (0.0, 0.0)
    z_offset: float = 0.0

    @property
    def name(self) -> str:
        return self.geometry.name

    def seat_position(self, seat: str) -> tuple[float, float, float]:
        """Global position of the centre of `seat` on the undeformed axis [m]."""
        s = self.geometry.seat(seat)
        return (self.center_xy[0], self.center_xy[1], self.z_offset + s.z_center)


@dataclass(frozen=True)
class Mounted:
    """A part (gear or bearing) mounted on seat `seat` of shaft `shaft`;
    `values` are its physics parameters in SI (field name -> value)."""

    name: str
    shaft: str
    seat: str
    values: Mapping[str, Any]


@dataclass(frozen=True)
class GearPairSpec:
    name: str
    pinion: str
    gear: str
    values: Mapping[str, Any]


@dataclass(frozen=True)
class RoadLoad:
    """Rolling-resistance road load (paper section 5.2), split equally on
    `load_seats` of the output shaft.

    rolling_resistance_coefficient [-] in [0, 1); gravity [m/s^2] > 0;
    sprocket_radius [m] > 0; final_drive_ratio [-] > 0 (sprocket speed =
    output-shaft speed / final_drive_ratio). The vehicle mass is the one whose
    rolling resistance balances the engine's mean torque (config.operating_point;
    docs/train_parameters.md): there is no mass key.
    """

    rolling_resistance_coefficient: float = 0.05
    gravity: float = 9.81
    sprocket_radius: float = 0.32
    final_drive_ratio: float = 9.0
    load_seats: tuple[str, ...] = ("LL", "LR")

    def __post_init__(self) -> None:
        if not (0.0 <= self.rolling_resistance_coefficient < 1.0):
            raise ConfigError("load.rolling_resistance_coefficient must be in [0, 1), "
                              f"got {self.rolling_resistance_coefficient!r}")
        for key in ("gravity", "sprocket_radius", "final_drive_ratio"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise ConfigError(f"load.{key} must be > 0, got {v!r}")
        object.__setattr__(self, "load_seats", tuple(self.load_seats))
        if not self.load_seats:
            raise ConfigError("load.load_seats must name at least one seat")


@dataclass(frozen=True)
class CouplingParams:
    """Flexible coupling between the crankshaft flange and the input shaft's
    coupling seat (used by the coupled multibody engine,
    exudyn_model.engine.coupled; defaults and their source in
    docs/train_parameters.md).

    torsional_stiffness [N m/rad] > 0; torsional_damping [N m s/rad] >= 0;
    radial_stiffness [N/m] > 0 (each lateral direction); axial_stiffness
    [N/m] > 0; angular_stiffness [N m/rad] > 0 (tilt, each axis). Damping of
    the radial, axial and angular terms: the torsional time constant
    torsional_damping / torsional_stiffness times their stiffness.
    """

    torsional_stiffness: float = 7.0e4
    torsional_damping: float = 12.0
    radial_stiffness: float = 5.0e6
    axial_stiffness: float = 2.0e6
    angular_stiffness: float = 2.0e4

    _UNITS = {"torsional_stiffness": "Nm_per_rad", "torsional_damping": "Nms_per_rad",
              "radial_stiffness": "N_per_m", "axial_stiffness": "N_per_m", "angular_stiffness": "Nm_per_rad"}

    def __post_init__(self) -> None:
        for key, unit in self._UNITS.items():
            v = getattr(self, key)
            low_ok = (v >= 0) if key == "torsional_damping" else (v > 0)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not low_ok:
                rng = ">= 0" if key == "torsional_damping" else "> 0"
                raise ConfigError(f"coupling.{key}_{unit} must be a finite number {rng}, got {v!r}")

    @property
    def time_constant(self) -> float:
        """torsional_damping / torsional_stiffness [s]."""
        return self.torsional_damping / self.torsional_stiffness


@dataclass(frozen=True)
class TrainParams:
    """The whole power train, SI units, validated."""

    title: str
    materials: Mapping[str, Material]
    fe: FESettings
    shafts: tuple[ShaftPlacement, ...]
    gears: tuple[Mounted, ...]
    gear_pairs: tuple[GearPairSpec, ...]
    bearings: tuple[Mounted, ...]
    engine: Mapping[str, Any] = field(default_factory=dict)
    crankshaft: Mapping[str, Any] = field(default_factory=dict)
    load: RoadLoad = field(default_factory=RoadLoad)
    source: str = "<embedded>"
    coupling: CouplingParams = field(default_factory=CouplingParams)
    allow_implausible: bool = False
    implausible: tuple[str, ...] = ()  # the values allow_implausible let through (validation.Checked.notes)

    def shaft(self, name: str) -> ShaftPlacement:
        for s in self.shafts:
            if s.name == name:
                return s
        raise KeyError(f"no shaft '{name}' (shafts: {[s.name for s in self.shafts]})")

    def gear(self, name: str) -> Mounted:
        return _by_name(self.gears, name, "gear")

    def bearing(self, name: str) -> Mounted:
        return _by_name(self.bearings, name, "bearing")

    def gear_pair(self, name: str) -> GearPairSpec:
        return _by_name(self.gear_pairs, name, "gear pair")


def _by_name(items, name, what):
    for it in items:
        if it.name == name:
            return it
    raise KeyError(f"no {what} '{name}' (available: {[i.name for i in items]})")


# ------------------------------------------------------------------ loading
def load_train(path: str | Path | None = None, overrides: Mapping[str, Any] | None = None) -> TrainParams:
    """Read a train description (TOML). ``None`` -> the embedded paper train. overrides: dotted
    keys with the unit suffix and their values, set in the file before it is checked, e.g.
    ``{"engine.speed_rpm": 1400}`` (apply_overrides)."""
    raw, source = read_toml(path, DEFAULT_TRAIN)
    if overrides:
        apply_overrides(raw, overrides)
        source += " with " + ", ".join(f"{k} = {v!r}" for k, v in overrides.items())
    return parse_train(raw, source=source)


def read_toml(path: str | Path | None, embedded: str) -> tuple[dict, str]:
    """(parsed TOML, source name) of the file `path`, or of the packaged file `embedded`
    (exudyn_model/data) when path is None; ConfigError naming the file if it is not valid TOML."""
    if path is None:
        text = resources.files("exudyn_model.data").joinpath(embedded).read_text(encoding="utf-8")
        source = f"<embedded {embedded}>"
    else:
        text, source = read_text_file(path), str(path)
    try:
        return tomllib.loads(text), source
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"'{source}' is not valid TOML: {e}") from None


def apply_overrides(raw: dict, overrides: Mapping[str, Any]) -> dict:
    """Set dotted keys ("section.key_unit" or "key") in the parsed TOML mapping `raw` (in place);
    the sections must exist and be tables (arrays of tables are addressed by their files)."""
    for dotted, value in overrides.items():
        parts = str(dotted).split(".")
        node = raw
        for i, part in enumerate(parts[:-1]):
            node = node.get(part) if isinstance(node, dict) else None
            if not isinstance(node, dict):
                raise _err(dotted, f"'{'.'.join(parts[:i + 1])}' is not a table of the train file")
        node[parts[-1]] = value
    return raw


def read_text_file(path: str | Path, limit: int = MAX_FILE_BYTES) -> str:
    """The text of a regular UTF-8 file of at most `limit` bytes (a FIFO, a device or a
    directory is refused before it is opened: reading them hangs or never ends)."""
    p = Path(path)
    try:
        st = p.stat()
    except (OSError, ValueError) as e:
        raise ConfigError(f"cannot read train file '{p}': {getattr(e, 'strerror', None) or e}") from None
    if not stat.S_ISREG(st.st_mode):
        kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode)
                else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode) else "not a file")
        raise ConfigError(f"train file '{p}' is {kind}, not a regular file")
    try:
        with open(p, "rb") as f:
            data = f.read(limit + 1)
    except OSError as e:
        raise ConfigError(f"cannot read train file '{p}': {e.strerror or e}") from None
    if len(data) > limit:
        raise ConfigError(f"train file '{p}' is larger than {limit:,} bytes (a train description is ~10 kB)")
    if b"\0" in data:
        raise ConfigError(f"train file '{p}' is a binary file (it holds NUL bytes), not TOML text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ConfigError(f"train file '{p}' is not UTF-8 text (byte {e.start}): a binary file?") from None


def _build(cls, values: Mapping[str, Any], where: str):
    try:
        return cls(**values)
    except ConfigError:
        raise
    except (TypeError, ValueError) as e:
        raise _err(where, str(e)) from None


def _named(items, where: str) -> None:
    """Names of `items` (with .name) must be unique within their section."""
    first = {}
    for i, it in enumerate(items):
        if it.name in first:
            raise _err(f"{where}[{i}] ('{it.name}')", f"name '{it.name}' is already used by {where}[{first[it.name]}]")
        first[it.name] = i


def _materials(raw) -> dict[str, Material]:
    return {name: _build(Material, {**to_si(tab, f"materials.{name}"), "name": name}, f"materials.{name}")
            for name, tab in raw["materials"].items()}


def _material_ref(mats, name, where) -> Material:
    if name not in mats:
        raise _err(where, f"material '{name}' is not defined in [materials] (defined: {sorted(mats)})")
    return mats[name]


def _shafts(raw, mats, fe) -> tuple[ShaftPlacement, ...]:
    out = []
    for i, tab in enumerate(raw["shafts"]):
        v = to_si(tab, f"shafts[{i}]")
        name = v["name"]
        where = f"shafts[{i}] ('{name}')"
        segs = [_build(Segment, to_si(s, f"{where}.segments[{j}]"), f"{where}.segments[{j}]")
                for j, s in enumerate(v["segments"])]
        seats = [_build(Seat, to_si(s, f"{where}.seats[{j}]"), f"{where}.seats[{j}]") for j, s in enumerate(v["seats"])]
        mat = _material_ref(mats, v.get("material", "steel"), where)
        geom = _build(ShaftGeometry, dict(name=name, segments=tuple(segs), seats=tuple(seats), material=mat), where)
        try:
            check_reduction_size(geom, fe)
        except ValueError as e:
            raise _err("fe", f"element_length_mm, n_circumferential, n_eigenmodes: {e}") from None
        cxy = v.get("center_xy", (0.0, 0.0))
        out.append(ShaftPlacement(geom, (float(cxy[0]), float(cxy[1])), float(v.get("z_offset", 0.0))))
    _named(out, "shafts")
    return tuple(out)


def _mounted(raw, key, defaults_key, shafts, kind, mats) -> tuple[Mounted, ...]:
    defaults = to_si(raw.get(defaults_key, {}), defaults_key)
    by_shaft = {s.name: s for s in shafts}
    out = []
    for i, tab in enumerate(raw[key]):
        v = {**defaults, **to_si(tab, f"{key}[{i}]")}
        name, shaft, seat = v.pop("name"), v.pop("shaft"), v.pop("seat")
        where = f"{key}[{i}] ('{name}')"
        if shaft not in by_shaft:
            raise _err(where, f"shaft '{shaft}' is not defined (shafts: {sorted(by_shaft)})")
        try:
            s = by_shaft[shaft].geometry.seat(seat)
        except KeyError as e:
            raise _err(where, str(e.args[0])) from None
        if s.kind != kind:
            raise _err(where, f"seat '{seat}' of shaft '{shaft}' is a {s.kind} seat, expected kind '{kind}'")
        if "material" in v:
            v["material"] = _material_ref(mats, v["material"], where)
        out.append(Mounted(name, shaft, seat, _frozen_map(v)))
    _named(out, key)
    taken = {}
    for i, m in enumerate(out):
        if (m.shaft, m.seat) in taken:
            raise _err(f"{key}[{i}] ('{m.name}')", f"seat '{m.seat}' of shaft '{m.shaft}' already carries "
                                                  f"'{taken[(m.shaft, m.seat)]}'")
        taken[(m.shaft, m.seat)] = m.name
    return tuple(out)


def _pairs(raw, gears) -> tuple[GearPairSpec, ...]:
    names = {g.name for g in gears}
    out = []
    for i, tab in enumerate(raw["gear_pairs"]):
        v = to_si(tab, f"gear_pairs[{i}]")
        name, p, g = v.pop("name", f"pair{i + 1}"), v.pop("pinion"), v.pop("gear")
        where = f"gear_pairs[{i}] ('{name}')"
        for role, gname in (("pinion", p), ("gear", g)):
            if gname not in names:
                raise _err(where, f"{role} '{gname}' is not defined in [[gears]] (gears: {sorted(names)})")
        if p == g:
            raise _err(where, "pinion and gear must be different gears")
        out.append(GearPairSpec(name, p, g, _frozen_map(v)))
    _named(out, "gear_pairs")
    return tuple(out)


def parse_train(raw: Mapping[str, Any], source: str = "<dict>") -> TrainParams:
    """Validate a parsed TOML mapping into a :class:`TrainParams`."""
    checked = check_document(raw)
    mats = _materials(raw)
    fe = _build(FESettings, to_si(raw.get("fe", {}), "fe"), "fe")
    shafts = _shafts(raw, mats, fe)
    gears = _mounted(raw, "gears", "gear_defaults", shafts, "gear", mats)
    bearings = _mounted(raw, "bearings", "bearing_defaults", shafts, "bearing", mats)
    pairs = _pairs(raw, gears)
    engine = to_si(raw["engine"], "engine")
    crank = to_si(raw.get("crankshaft", {}), "crankshaft")
    if "material" in crank:
        crank["material"] = _material_ref(mats, crank["material"], "crankshaft")
    load = _build(RoadLoad, to_si(raw.get("load", {}), "load"), "load")
    coupling = _build(CouplingParams, to_si(raw.get("coupling", {}), "coupling"), "coupling")
    train = TrainParams(
        title=str(raw.get("title", "")), materials=_frozen_map(mats), fe=fe, shafts=shafts, gears=gears,
        gear_pairs=pairs, bearings=bearings, engine=_frozen_map(engine), crankshaft=_frozen_map(crank),
        load=load, source=source, coupling=coupling, allow_implausible=checked.allow_implausible,
        implausible=tuple(checked.notes),
    )
    _check_load_seats(train)
    return train


def _check_load_seats(train: TrainParams) -> None:
    for seat in train.load.load_seats:
        owners = [s.name for s in train.shafts if any(x.name == seat and x.kind == "load" for x in s.geometry.seats)]
        if len(owners) != 1:
            raise ConfigError(f"load.load_seats: '{seat}' must name exactly one seat of kind 'load', found on {owners}")
