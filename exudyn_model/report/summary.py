"""The steady case's summary.md: speeds, mesh and contact, support-force peaks, gear-centre phase."""
from __future__ import annotations


def case_markdown(summaries: dict) -> str:
    """summary.md of the steady case from {variant: report.analysis.summary(...)}."""
    b = summaries["baseline"]
    lines = ["# 2000 r/min steady case", "",
             f"Steady window {b['window_s'][0]:.3f}-{b['window_s'][1]:.3f} s.", "",
             "Engine: " + ", ".join(f"{k} {v}" for k, v in b.get("engine", {}).items()
                                    if k in ("engine_model", "coupling", "crankshaft") and v), "",
             "| run | input r/min | output r/min | ratio / gear ratio - 1 | max output-speed error % | "
             "mesh 1 RMS kN | mesh 2 RMS kN | wall s | steps/s |", "|---|---|---|---|---|---|---|---|---|"]
    if b.get("implausible_values"):  # the train file's allow_implausible let these through
        lines[4:4] = ["**Warning: values outside the plausible ranges (allow_implausible):** "
                      + "; ".join(b["implausible_values"]), ""]
    for name, s in summaries.items():
        m = list(s["mesh"].values())
        lines.append(f"| {name} | {s['mean_input_speed_rpm']:.1f} | {s['mean_output_speed_rpm']:.1f} | "
                     f"{s['speed_ratio_error']:.2e} | {s['max_output_speed_error_percent']:.2f} | "
                     f"{m[0]['rms_N'] / 1e3:.2f} | {m[1]['rms_N'] / 1e3:.2f} | {s['wall_time_s']:.1f} | "
                     f"{s['steps_per_s']:.0f} |")
    neg = {p: v["fraction_negative"] for p, v in b["mesh"].items() if v["fraction_negative"] > 0}
    if neg:
        lines += ["", "Note: the linear mesh law gives negative mesh forces (tooth separation) "
                  + ", ".join(f"{p}: {100 * f:.1f} % of the time" for p, f in neg.items())
                  + "; the default --mesh-law contact lets the teeth separate."]
    sep = {p: v for p, v in b["mesh"].items() if "fraction_separated" in v}
    if sep:
        lines += ["", "Tooth contact (baseline, share of the steady window): "
                  + "; ".join(f"{p}: drive flank {100 * v['fraction_drive']:.1f} %, separated "
                              f"{100 * v['fraction_separated']:.1f} %, coast flank {100 * v['fraction_coast']:.1f} %, "
                              f"{v['impacts_per_s']:.0f} impacts/s" for p, v in sep.items())]
    lines += ["", "Paper: maximum output-speed error 4.61 %; support-force peaks at 1100 Hz and 1565.5 Hz, "
              "engine orders below 500 Hz with dynamic engine torque (all facts side by side: "
              "python cases/validate_paper.py, docs/validation.md).", "",
              "## Support-force (Y) spectrum peaks, baseline", "", "| bearing | peaks (Hz: N) |", "|---|---|"]
    for name, peaks in b["support_force_peaks"].items():
        lines.append(f"| {name} | " + ", ".join(f"{p['frequency_Hz']:.1f}: {p['amplitude_N']:.0f}" for p in peaks)
                     + " |")
    g = b["gear_centre_phase_deg"]
    lines += ["", f"Phase between the gear-centre displacements of {g['pair']} along the line of action "
              f"(paper: 180 deg): {g['phase_at_dominant_deg']:.1f} deg at the dominant "
              f"{g['dominant_frequency_Hz']:.1f} Hz, {g['phase_at_mesh_deg']:.1f} deg at the mesh frequency "
              f"{g['mesh_frequency_Hz']:.1f} Hz; time-domain correlation {g['correlation']:.2f}; "
              f"RMS {g['rms_pinion_um']:.2f} / {g['rms_gear_um']:.2f} µm.",
              "", "Figures: fig13_mesh_force.png, fig14_gear_centres.png, fig15a_output_speed_bearings.png, "
              "fig15b_output_speed_engine.png, fig16_support_forces.png, fig17_support_force_y.png"]
    return "\n".join(lines) + "\n"
