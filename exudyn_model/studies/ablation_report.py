"""The ablation's table (ablation.md, ablation.json) and bar chart (ablation.png) from its study store.

Read from the store alone (studies.store: the features of studies.ablation.ablation_features), so
``powertrain-report DIR`` redraws them without running. The bar chart shows, per source, what
switching it off changes against all_on: the dynamic RMS of each mesh force and the largest Y
support-force amplitude at a mesh frequency, in % of the all_on value (negative: the source adds
that much).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from exudyn_model.config.files import write_atomic, write_text_atomic


def _pairs(ds) -> list[str]:
    return sorted({k.split(".")[0] for k in ds.data_vars if k.endswith(".rms_dynamic_N") and k.count(".") == 1})


def _bearings(ds) -> list[str]:
    return sorted({k.split(".")[0] for k in ds.data_vars if ".Fy_at_" in k})


def ablation_table(ds) -> list[dict]:
    """One row per run: variant, status, per pair RMS / dynamic RMS / peak [N] and separation share,
    output-speed error [%], and the largest Y support-force amplitude over the bearings at each
    mesh frequency and engine order [N] with its bearing."""
    pairs, bearings = _pairs(ds), _bearings(ds)
    targets = sorted({k.split(".Fy_at_")[1].removesuffix("_N") for k in ds.data_vars if ".Fy_at_" in k})
    rows = []
    for i in range(ds.sizes["run"]):
        row = {"variant": str(ds["variant"].values[i]), "status": str(ds["status"].values[i])}
        for p in pairs:
            for q in ("rms_N", "rms_dynamic_N", "peak_N", "fraction_separated"):
                row[f"{p}.{q}"] = float(ds[f"{p}.{q}"].values[i])
        row["output_speed_error_percent"] = float(ds["output_speed_error_percent"].values[i])
        for tgt in targets:
            vals = {b: float(ds[f"{b}.Fy_at_{tgt}_N"].values[i]) for b in bearings}
            finite = {b: v for b, v in vals.items() if np.isfinite(v)}
            best = max(finite, key=finite.get) if finite else ""
            row[f"support_Fy_at_{tgt}_N"] = finite.get(best, float("nan"))
            row[f"support_Fy_at_{tgt}_bearing"] = best
        rows.append(row)
    return rows


def ablation_markdown(rows: list[dict], attrs: dict) -> str:
    """ablation.md: the table of ablation_table."""
    if not rows:
        return "# Excitation ablation\n\nNo runs.\n"
    pairs = sorted({k.split(".")[0] for r in rows for k in r if k.endswith(".rms_N")})
    targets = sorted({k[len("support_Fy_at_"):-2] for r in rows for k in r
                      if k.startswith("support_Fy_at_") and k.endswith("_N")})
    head = ["variant", "status"] + [f"{p} RMS / dyn. RMS / peak kN" for p in pairs] + \
        [f"{p} separated %" for p in pairs] + ["output-speed error %"] + [f"max Fy at {t} N" for t in targets]
    lines = ["# Excitation ablation", "",
             "Each source switched off in turn against all_on (studies/ablation.py); steady window the last 60 % "
             "of each run; support-force amplitudes from the Hann-windowed Y spectrum (report/analysis.py), "
             "the largest over the bearings (its name in brackets).", "",
             f"Study: {attrs.get('command_line', '')}; {attrs.get('created_utc', '')}, load "
             f"{attrs.get('load_average', '')}.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["variant"], r["status"]]
        cells += [f"{r[f'{p}.rms_N'] / 1e3:.3f} / {r[f'{p}.rms_dynamic_N'] / 1e3:.3f} / {r[f'{p}.peak_N'] / 1e3:.3f}"
                  for p in pairs]
        cells += [f"{100 * r[f'{p}.fraction_separated']:.1f}" for p in pairs]
        cells.append(f"{r['output_speed_error_percent']:.3f}")
        cells += [f"{r[f'support_Fy_at_{t}_N']:.1f} ({r[f'support_Fy_at_{t}_bearing']})" for t in targets]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def ablation_chart(rows: list[dict], out: Path) -> Path:
    """ablation.png: per variant, the change of each pair's dynamic RMS mesh force and of the largest
    support-force amplitude at a mesh frequency, in % of all_on."""
    import matplotlib  # optional heavy import (matplotlib, ~0.5 s): only when the chart is drawn

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = next((r for r in rows if r["variant"] == "all_on"), None)
    if base is None:
        raise ValueError("the ablation chart needs the all_on run (the reference of each bar)")
    pairs = sorted({k.split(".")[0] for k in base if k.endswith(".rms_dynamic_N")})
    metrics = [(f"{p}.rms_dynamic_N", f"{p} dynamic RMS") for p in pairs] + \
        [(f"support_Fy_at_{p}_N", f"support Fy at {p} mesh") for p in pairs]
    others = [r for r in rows if r["variant"] != "all_on"]
    x = np.arange(len(others))
    width = 0.8 / max(len(metrics), 1)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.1 * len(others) + 2), 4.2))
    for j, (key, label) in enumerate(metrics):
        ref = base.get(key, np.nan)
        vals = [100 * (r.get(key, np.nan) - ref) / ref if ref else np.nan for r in others]
        ax.bar(x + (j - (len(metrics) - 1) / 2) * width, vals, width, label=label)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x, [r["variant"] for r in others], rotation=30, ha="right")
    ax.set_ylabel("change against all_on [%]")
    ax.set_title("What each excitation contributes (switched off in turn)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "ablation.png"
    write_atomic(path, lambda f: fig.savefig(f, format="png", dpi=110, bbox_inches="tight"))
    plt.close(fig)
    return path


def write_ablation_report(study, out, figures: bool = True) -> list[Path]:
    """ablation.json, ablation.md and (if `figures`) ablation.png of an ablation Study into `out`."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ds = study.dataset
    done = ds.isel(run=np.flatnonzero(ds["status"].values == "complete"))
    rows = ablation_table(done) if done.sizes["run"] else []
    files = [ablation_chart(rows, out)] if figures and rows else []
    files.append(write_text_atomic(out / "ablation.json", json.dumps(rows, indent=2)))
    files.append(write_text_atomic(out / "ablation.md", ablation_markdown(rows, dict(ds.attrs))))
    return files
