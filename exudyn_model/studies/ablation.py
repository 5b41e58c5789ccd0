"""The excitation ablation (issue 14 item 2): every excitation on, each one off in turn, all off.

The paper's question, "which excitation matters, and where", at one speed. The sources and the model
option that switches each off (system.options.ModelOptions):

| source | off |
|---|---|
| ``tvms``: time-varying mesh stiffness | ``tvms=False`` (its mean) |
| ``mesh_error``: transmission error, Eq. 5 | ``mesh_error=False`` |
| ``engine_torque``: dynamic engine torque, Eq. 1 | ``engine="average"`` (T0) |
| ``bearing_ripple``: ball-pass time variation of the bearing stiffness | ``bearing_ripple=False`` |
| ``bearing_flexibility``: the bearings' stiffness | ``bearing_flexibility=False`` (ideal supports) |
| ``shaft_flexibility``: the Craig-Bampton shafts | ``shafts="rigid"`` |
| ``tooth_separation``: the contact law with backlash | ``mesh_law="linear"`` (Eq. 9) |

Variants: ``all_on``, ``no_<source>`` for each source, ``all_off``. Each run's features
(``ablation_features``, computed in the worker over the steady window): RMS and peak of each mesh
force, the dynamic RMS, the share of time the teeth are separated, the output-speed error, and each
bearing's Y support-force amplitude at the mesh frequencies and at engine orders 4 and 8 (the V8's
firing order and its double), read off report.analysis.amplitude_spectrum; the table and the bar
chart: studies.ablation_report.
"""
from __future__ import annotations

import numpy as np

from exudyn_model.report.analysis import amplitude_at, amplitude_spectrum, mesh_frequencies
from exudyn_model.studies.spec import RunSpec

SOURCES = {
    "tvms": {"tvms": False},
    "mesh_error": {"mesh_error": False},
    "engine_torque": {"engine": "average"},
    "bearing_ripple": {"bearing_ripple": False},
    "bearing_flexibility": {"bearing_flexibility": False},
    "shaft_flexibility": {"shafts": "rigid"},
    "tooth_separation": {"mesh_law": "linear"},
}
ENGINE_ORDERS = (4, 8)  # of the crank speed: the V8's firing order and its double


def variants() -> dict[str, dict]:
    """{variant: the ModelOptions switches it sets}: all_on, no_<source> for each source, all_off."""
    out = {"all_on": {}}
    out.update({f"no_{name}": dict(off) for name, off in SOURCES.items()})
    out["all_off"] = {k: v for off in SOURCES.values() for k, v in off.items()}
    return out


def check_variants(names) -> list[str]:
    """Variant names validated against variants() (ValueError naming the allowed ones)."""
    known = variants()
    names = [n.strip() for n in names if n.strip()]
    bad = [n for n in names if n not in known]
    if bad or not names:
        raise ValueError(f"ablation variants must be among {list(known)}, got {names}")
    return names


def ablation_specs(speed_rpm: float | None = None, config: str | None = None, options: dict | None = None,
                   solver: dict | None = None, names=None) -> list[RunSpec]:
    """One RunSpec per variant (default: all) at engine speed `speed_rpm` (None: the train file's), on
    top of the base `options` (the all-on model) and `solver` settings; labels variant and speed_rpm."""
    overrides = {} if speed_rpm is None else {"engine.speed_rpm": float(speed_rpm)}
    table = variants()
    out = []
    for name in check_variants(names) if names is not None else list(table):
        opts = dict(options or {}) | table[name]
        if opts.get("engine") == "average" and opts.get("engine_model") == "multibody" \
                and opts.get("coupling") == "coupled":
            opts["coupling"] = "two-stage"  # a coupled engine has no mean-only form (engine.coupling.variant_options)
        labels = {"variant": name} | ({} if speed_rpm is None else {"speed_rpm": float(speed_rpm)})
        out.append(RunSpec(config=config, overrides=overrides, options=opts, solver=dict(solver or {}),
                           labels=labels))
    return out


def ablation_features(results) -> dict:
    """The features of one ablation run (module docstring), all scalars: ``<pair>.<name>`` and
    ``<bearing>.Fy_at_<pair>_N`` / ``<bearing>.Fy_at_EO<k>_N`` [N]; separation share [1]."""
    m = results.window()
    t = results.t[m]
    meta = results.meta
    out = {}
    fm = mesh_frequencies(results)
    for pair in meta["pairs"]:
        F = results[f"mesh:{pair}:force"][m]
        out[f"{pair}.rms_N"] = float(np.sqrt(np.mean(F**2)))
        out[f"{pair}.rms_dynamic_N"] = float(F.std())
        out[f"{pair}.peak_N"] = float(np.max(np.abs(F)))
        coast = results.signals.get(f"mesh:{pair}:force_coast")
        drive_off = F <= 0.0
        out[f"{pair}.fraction_separated"] = float(np.mean(drive_off & (coast[m] <= 0.0) if coast is not None
                                                          else drive_off))
    w_out = results[f"omega:{meta['output_gear']}"][m]
    w_engine = float(meta["operating_point"]["engine_speed_rad_s"])
    w_theory = w_engine * float(meta["gear_ratio"]) * np.sign(w_out.mean())
    out["output_speed_error_percent"] = float(100 * np.max(np.abs(w_out - w_theory)) / abs(w_theory))
    f_crank = w_engine / (2 * np.pi)
    targets = {pair: f for pair, f in fm.items()} | {f"EO{k}": k * f_crank for k in ENGINE_ORDERS}
    for b in meta["bearings"]:
        f, amp = amplitude_spectrum(t, results[f"bearing:{b}:Fy"][m])
        for name, f0 in targets.items():
            out[f"{b}.Fy_at_{name}_N"] = amplitude_at(f, amp, f0)[1] if f0 < f[-1] else float("nan")
    return out
