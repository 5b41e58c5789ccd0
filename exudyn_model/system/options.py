"""Switches of the system model: which shaft kind, which excitations, which engine drive."""
from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Mapping

from exudyn_model.engine.coupling import check_options
from exudyn_model.gears.law import DEFAULT_CONTACT_SMOOTHING
from exudyn_model.shafts.ffrf import FFRF_FRAMES

SHAFT_KINDS = ("ffrf", "rigid", "rotor")
MESH_LAWS = ("contact", "linear")
FLEXIBLE_KINDS = ("ffrf", "rotor")
ENGINE_MODES = ("dynamic", "average")
RIGID_SUPPORT_FACTOR = 100.0  # rigid shafts on "rigid" supports: k = 100 x the bearing stiffness


@dataclass(frozen=True)
class ModelOptions:
    """Switches of the system model (each excitation on/off, paper section 5.2).

    shafts: "rotor" (default: the Craig-Bampton shafts as linear rotors in the
    non-rotating frame, exudyn_model.shafts.rotor, docs/rotor_body.md) | "ffrf"
    (the same shafts as ObjectFFRFreducedOrder bodies, the reference the rotor is
    checked against; about 10x slower) | "rigid"; tvms: time-varying mesh stiffness (False: its
    mean); mesh_error: Eq. 5 on/off; bearing_flexibility: bushings (True) or
    ideal supports; bearing_ripple: ball-pass variation of the bearing
    stiffness; engine: "dynamic" (T(t), Eq. 1) or "average" (T0);
    mesh_law: "contact" (default: each flank pushes only, the teeth separate,
    impacts on the drive and, across the backlash, the coast flank on its own
    line of action; exudyn_model.gears.law, docs/gear_mesh.md section 9) |
    "linear" (paper Eq. 9, pulls when the flanks would separate; for comparison
    with the paper); contact_loss: deprecated alias (True = "contact", False =
    "linear"; None = use mesh_law); backlash: normal backlash [m] of every pair
    (a number), per pair (a mapping pair name -> m), or None: the train file's
    value of each pair (config.parts.pair_backlash: the 7GJ tooth-thickness
    allowances, docs/gear_accuracy.md); contact_smoothing [m]: half-width w of
    the rounded contact ramp; mesh_error_scale: factor on the mesh-error
    amplitude e_r of the accuracy grade (studies; 1 = the grade's value);
    stiffness_scale: factor on the
    FFRF shaft stiffness (1e4 ~ rigid); n_mesh_harmonics: Fourier terms of
    the TVMS (mesh harmonics above the time step's resolution are useless);
    n_engine_orders: half orders of the engine torque series; governor_time
    [s]: time constant of the speed governor (proportional gain J/tau);
    governor_integral_time [s]; shaft_damping [s]: stiffness-proportional
    modal damping of FFRF shafts; gravity: on/off (global -y); ffrf_frame:
    floating frame of FFRF shafts, "mean_axis" (default, docs/performance.md)
    or "interface" (the first seat). engine_model: "analytic" (Eq. 1 series of
    physics.engine) or "multibody" (exudyn_model.engine.system); coupling (multibody
    only): "two-stage" (the engine run's flange torque as series) or "coupled" (the
    engine in this system behind a flexible coupling); crankshaft: "rigid" | "ffrf"
    of the multibody engine (exudyn_model.engine.coupling, docs/engine_mbs.md).
    bearing_tilt: the full Eq. 8 bearing matrices (tilting and cross terms,
    exudyn_model.bearings.bushing) instead of radial/axial stiffness only; off by
    default because the single-row angular-contact Eq. 8 has no tilt stiffness
    of its own but moves the support to the pressure centre, whose side
    depends on the mounting the train file does not give (docs/connectors.md).
    fold_gears (rotor shafts): each gear's mass, inertia and gyroscopic term folded into its
    shaft's constant matrices (gears.hub.fold_gear_into_rotor; the gyroscopic term at the steady
    spin, like the shaft's own) — constant mass matrix, the fast default for steady runs; False
    keeps the gears as rigid bodies, whose gyroscopic term follows the instantaneous spin (run-ups,
    system.run_up).
    """

    shafts: str = "rotor"
    tvms: bool = True
    mesh_error: bool = True
    bearing_flexibility: bool = True
    bearing_ripple: bool = True
    engine: str = "dynamic"
    mesh_law: str = "contact"
    contact_loss: bool | None = None
    backlash: object = None
    contact_smoothing: float = DEFAULT_CONTACT_SMOOTHING
    mesh_error_scale: float = 1.0
    stiffness_scale: float = 1.0
    n_mesh_harmonics: int = 32
    n_engine_orders: int = 48
    governor_time: float = 0.05
    governor_integral_time: float = 0.2
    shaft_damping: float = 3e-6
    gravity: bool = False
    ffrf_frame: str = "mean_axis"
    engine_model: str = "analytic"
    coupling: str = "two-stage"
    crankshaft: str = "rigid"
    bearing_tilt: bool = False
    fold_gears: bool = True

    def __post_init__(self) -> None:

        check_options(self.engine_model, self.coupling, self.crankshaft, self.engine)
        if self.contact_loss is not None:  # deprecated alias: fold into mesh_law (replace() stays consistent)
            if not isinstance(self.contact_loss, bool):
                raise ValueError(f"contact_loss must be True, False or None, got {self.contact_loss!r}")
            object.__setattr__(self, "mesh_law", "contact" if self.contact_loss else "linear")
            object.__setattr__(self, "contact_loss", None)
        if self.mesh_law not in MESH_LAWS:
            raise ValueError(f"mesh_law must be one of {MESH_LAWS}, got {self.mesh_law!r}")
        if isinstance(self.backlash, Mapping):
            object.__setattr__(self, "backlash", dict(self.backlash))  # a copy (asdict/JSON need a dict)
            values = list(self.backlash.values())
        else:
            values = [] if self.backlash is None else [self.backlash]
        for v in values:
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"backlash must be >= 0 m (a number, a mapping pair -> m, or None), got {v!r}")
        for k in ("contact_smoothing", "mesh_error_scale"):
            v = getattr(self, k)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{k} must be a finite number >= 0, got {v!r}")
        if self.shafts not in SHAFT_KINDS:
            raise ValueError(f"shafts must be one of {SHAFT_KINDS}, got {self.shafts!r}")
        if self.engine not in ENGINE_MODES:
            raise ValueError(f"engine must be one of {ENGINE_MODES}, got {self.engine!r}")
        for k in ("stiffness_scale", "governor_time", "governor_integral_time"):
            if not getattr(self, k) > 0:
                raise ValueError(f"{k} must be > 0, got {getattr(self, k)!r}")
        for k in ("n_mesh_harmonics", "n_engine_orders"):
            v = getattr(self, k)
            if not (isinstance(v, int) and v >= 1):
                raise ValueError(f"{k} must be an integer >= 1, got {v!r}")

        if self.ffrf_frame not in FFRF_FRAMES:
            raise ValueError(f"ffrf_frame must be one of {FFRF_FRAMES}, got {self.ffrf_frame!r}")
        if not isinstance(self.bearing_tilt, bool):
            raise ValueError(f"bearing_tilt must be True or False, got {self.bearing_tilt!r}")
        if not self.shaft_damping >= 0:
            raise ValueError(f"shaft_damping must be >= 0 s, got {self.shaft_damping!r}")
