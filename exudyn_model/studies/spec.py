"""One run of a study: a base train TOML, dotted-key overrides, model options, solver settings, labels.

``RunSpec.key()`` is the run's identity: the SHA-256 (hex) of the RESOLVED run, i.e. the parsed train's
content (config.params.TrainParams without its ``source`` text, so the same train read from another
path or with the same value written another way has the same key), the ModelOptions and
SolverSettings with every default filled in, and the package version. The labels are not part of it:
they are the run's coordinates in the study store (e.g. ``{"speed_rpm": 1400.0, "variant": "baseline"}``).
"""
from __future__ import annotations

from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Mapping

from exudyn_model.config.params import TrainParams
from exudyn_model.config.parts import load_checked
from exudyn_model.config.run_limits import output_step
from exudyn_model.mbs.solve import SolverSettings
from exudyn_model.system.options import ModelOptions
from exudyn_model.system.provenance import package_version
from fem.cache import cache_key

KEY_LENGTH = 16  # hex digits of the SHA-256 used as the run's folder name (64 bits: no collision in 1e6 runs)
LABEL_TYPES = (str, int, float, bool)


def _copy(d, what: str) -> dict[str, Any]:
    """A private copy of a spec's mapping (a plain dict: picklable for the workers)."""
    if d is None:
        return {}
    if not isinstance(d, Mapping):
        raise ValueError(f"RunSpec {what} must be a mapping, got {type(d).__name__}")
    return dict(d)


@dataclass(frozen=True, eq=True)
class RunSpec:
    """config: base train TOML (None: the embedded paper train); overrides: dotted keys -> values set in
    the file before it is checked (``{"engine.speed_rpm": 1400}``, config.params.apply_overrides);
    options: ModelOptions fields; solver: SolverSettings fields (output_step defaults to
    config.run_limits.output_step(step)); labels: the run's coordinates in the store (str, int, float
    or bool values)."""

    config: str | None = None
    overrides: Mapping[str, Any] = field(default_factory=dict)
    options: Mapping[str, Any] = field(default_factory=dict)
    solver: Mapping[str, Any] = field(default_factory=dict)
    labels: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.config is not None:  # absolute: a worker may run in another folder
            object.__setattr__(self, "config", str(Path(self.config).expanduser().absolute()))
        for what in ("overrides", "options", "solver", "labels"):
            object.__setattr__(self, what, _copy(getattr(self, what), what))
        known = {f.name for f in fields(ModelOptions)}
        bad = sorted(set(self.options) - known)
        if bad:
            raise ValueError(f"RunSpec options {bad} are not ModelOptions fields (known: {sorted(known)})")
        known = {f.name for f in fields(SolverSettings)}
        bad = sorted(set(self.solver) - known)
        if bad:
            raise ValueError(f"RunSpec solver {bad} are not SolverSettings fields (known: {sorted(known)})")
        for k, v in self.labels.items():
            if not isinstance(k, str) or not k.isidentifier() or k in RESERVED_LABELS:
                raise ValueError(f"RunSpec label {k!r} must be an identifier, not one of {RESERVED_LABELS}")
            if not isinstance(v, LABEL_TYPES):
                raise ValueError(f"RunSpec label {k} = {v!r} must be a str, int, float or bool")

    # ------------------------------------------------------------------ resolution
    def train(self) -> TrainParams:
        """The checked train (config.parts.load_checked; ConfigError naming the key)."""
        return load_checked(self.config, dict(self.overrides) or None)

    def model_options(self) -> ModelOptions:
        return ModelOptions(**self.options)

    def solver_settings(self) -> SolverSettings:
        s = dict(self.solver)
        if "output_step" not in s:
            s["output_step"] = output_step(s.get("step", SolverSettings.step))
        return SolverSettings(**s)

    def key(self) -> str:
        """Hex hash of the resolved run (module docstring)."""
        return resolved_key(self.train(), self.model_options(), self.solver_settings())


RESERVED_LABELS = ("run", "key", "status", "error", "t")


def resolved_key(train: TrainParams, options: ModelOptions, settings: SolverSettings) -> str:
    """The key of a resolved run (RunSpec.key)."""
    content = {f.name: getattr(train, f.name) for f in fields(train) if f.name not in ("source", "implausible")}
    return cache_key("run", content, options, settings, package_version())[:KEY_LENGTH]
