"""Signal analysis of a run: spectra, peaks, phases and the summary numbers.

Spectra are one-sided amplitude spectra of the mean-free signal over the
steady window with a Hann window (amplitude-corrected: a sine of amplitude A
shows a peak of A), frequency resolution 1 / T_window.
"""
from __future__ import annotations

import numpy as np


def amplitude_spectrum(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(f [Hz], amplitude) of x(t) sampled uniformly; mean removed, Hann window."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if len(t) < 8:
        raise ValueError("a spectrum needs at least 8 samples")
    dt = float(np.median(np.diff(t)))
    w = np.hanning(len(x))
    X = np.fft.rfft((x - x.mean()) * w)
    amp = 2.0 * np.abs(X) / w.sum()
    return np.fft.rfftfreq(len(x), dt), amp


def spectrum_peaks(f: np.ndarray, amp: np.ndarray, n: int = 8, f_min: float = 1.0,
                   min_separation: float | None = None) -> list[tuple[float, float]]:
    """The n largest local maxima [(frequency [Hz], amplitude)] above f_min,
    at least `min_separation` Hz apart (default 3 bins), by amplitude."""
    df = f[1] - f[0]
    sep = 3 * df if min_separation is None else min_separation
    i = np.flatnonzero((amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:])) + 1
    i = i[f[i] >= f_min]
    i = i[np.argsort(amp[i])[::-1]]
    out = []
    for k in i:
        if all(abs(f[k] - fo) >= sep for fo, _ in out):
            out.append((float(f[k]), float(amp[k])))
        if len(out) == n:
            break
    return out


def amplitude_at(f: np.ndarray, amp: np.ndarray, f0: float, half_width_bins: int = 1) -> tuple[float, float]:
    """(frequency, amplitude) of the largest bin within +-half_width_bins of f0."""
    k = int(round(f0 / (f[1] - f[0])))
    lo, hi = max(k - half_width_bins, 0), min(k + half_width_bins + 1, len(f))
    j = lo + int(np.argmax(amp[lo:hi]))
    return float(f[j]), float(amp[j])


def phase_difference(t: np.ndarray, x: np.ndarray, y: np.ndarray, f0: float) -> float:
    """Phase of y relative to x at frequency f0 [deg, in (-180, 180]] from the
    Fourier coefficients at the spectral bin nearest f0 (Hann window)."""
    w = np.hanning(len(t))
    dt = float(np.median(np.diff(t)))
    f = np.fft.rfftfreq(len(t), dt)
    k = int(np.argmin(np.abs(f - f0)))
    X = np.fft.rfft((x - x.mean()) * w)[k]
    Y = np.fft.rfft((y - y.mean()) * w)[k]
    return float(np.degrees(np.angle(Y / X)))


def mesh_frequencies(results) -> dict[str, float]:
    """Nominal mesh frequency [Hz] of each pair at the run's operating point."""
    op = results.meta["operating_point"]
    out = {}
    for name, p in results.meta["pairs"].items():
        z = results.meta["teeth"][p["pinion"]]
        w = abs(op["shaft_speeds_rad_s"][results.meta["gear_shaft"][p["pinion"]]])
        out[name] = z * w / (2 * np.pi)
    return out


def gear_centre_phase(t, up, ug, f_mesh: float) -> dict:
    """Phase of the gear's centre displacement against the pinion's along the line of action
    (paper Fig. 14, 180 deg in the paper) at the mesh frequency and at the dominant
    frequency (largest spectral peak of the pinion's displacement above 20 Hz), their
    time-domain correlation coefficient (-1: exactly opposite) and RMS values [um]."""
    f, a = amplitude_spectrum(t, up)
    f_dom = spectrum_peaks(f, a, n=1, f_min=20.0)[0][0]
    du, dg = up - up.mean(), ug - ug.mean()
    corr = float(np.sum(du * dg) / np.sqrt(np.sum(du**2) * np.sum(dg**2)))
    return {"mesh_frequency_Hz": float(f_mesh), "phase_at_mesh_deg": phase_difference(t, up, ug, f_mesh),
            "dominant_frequency_Hz": float(f_dom), "phase_at_dominant_deg": phase_difference(t, up, ug, f_dom),
            "correlation": corr, "rms_pinion_um": float(up.std() * 1e6), "rms_gear_um": float(ug.std() * 1e6)}


def contact_shares(t, F_drive, F_coast) -> dict:
    """Shares of the samples with the drive flank in contact (F_drive > 0), both
    flanks free (separated) and the coast flank in contact (F_coast > 0), the
    coast-flank peak force [N] and the number of impacts (a flank closing after
    free flight) per second."""
    drive, coast = np.asarray(F_drive) > 0, np.asarray(F_coast) > 0
    any_ = drive | coast
    impacts = int(np.count_nonzero(any_[1:] & ~any_[:-1]))
    span = float(t[-1] - t[0]) if len(t) > 1 else float("nan")
    return {"fraction_drive": float(np.mean(drive)), "fraction_separated": float(np.mean(~any_)),
            "fraction_coast": float(np.mean(coast)), "coast_peak_N": float(np.max(F_coast, initial=0.0)),
            "min_drive_N": float(np.min(F_drive)), "min_coast_N": float(np.min(F_coast)),
            "impacts_per_s": impacts / span if span > 0 else float("nan")}


def summary(results, t_start: float | None = None) -> dict:
    """The numbers of paper section 5.2 for one run (docs/system_model.md)."""
    m = results.window(t_start)
    t = results.t[m]
    meta = results.meta
    gin, gout = meta["input_gear"], meta["output_gear"]
    w_in, w_out = results[f"omega:{gin}"][m], results[f"omega:{gout}"][m]
    ratio = float(meta["gear_ratio"])
    w_nom = float(meta["operating_point"]["engine_speed_rad_s"])
    w_theory = w_nom * ratio * np.sign(w_out.mean())
    out = {
        "window_s": [float(t[0]), float(t[-1])],
        "mean_input_speed_rpm": float(w_in.mean() * 30 / np.pi),
        "mean_output_speed_rpm": float(w_out.mean() * 30 / np.pi),
        "speed_ratio": float(abs(w_out.mean() / w_in.mean())),
        "gear_ratio": ratio,
        "speed_ratio_error": float(abs(w_out.mean() / w_in.mean()) / ratio - 1),
        "theoretical_output_speed_rpm": float(abs(w_theory) * 30 / np.pi),
        "max_output_speed_error_percent": float(100 * np.max(np.abs(w_out - w_theory)) / abs(w_theory)),
        "mesh": {}, "bearings": {}, "support_force_peaks": {},
        "implausible_values": list(meta.get("implausible_values", [])),
    }
    fm = mesh_frequencies(results)
    for name in meta["pairs"]:
        F = results[f"mesh:{name}:force"][m]
        out["mesh"][name] = {"mean_N": float(F.mean()), "rms_N": float(np.sqrt(np.mean(F**2))),
                             "rms_dynamic_N": float(F.std()), "peak_N": float(np.max(np.abs(F))),
                             "mesh_frequency_Hz": fm[name],
                             # > 0 with the linear law: the teeth would separate (the contact law lets them)
                             "fraction_negative": float(np.mean(F < 0))}
        coast = results.signals.get(f"mesh:{name}:force_coast")
        if coast is not None:  # contact law: shares of drive-flank contact, free flight and coast-flank contact
            out["mesh"][name].update(contact_shares(t, F, coast[m]))
    for name in meta["bearings"]:
        Fx, Fy = results[f"bearing:{name}:Fx"][m], results[f"bearing:{name}:Fy"][m]
        Fr = np.hypot(Fx, Fy)
        out["bearings"][name] = {"mean_Fx_N": float(Fx.mean()), "mean_Fy_N": float(Fy.mean()),
                                 "rms_radial_N": float(np.sqrt(np.mean(Fr**2))), "peak_radial_N": float(Fr.max())}
        f, a = amplitude_spectrum(t, Fy)
        out["support_force_peaks"][name] = [{"frequency_Hz": fi, "amplitude_N": ai}
                                            for fi, ai in spectrum_peaks(f, a, n=6, f_min=20.0)]
    p1 = next(iter(meta["pairs"]))
    pin, gear = meta["pairs"][p1]["pinion"], meta["pairs"][p1]["gear"]
    n = np.asarray(meta["line_of_action"][p1][:2])
    up = results[f"gear:{pin}:ux"][m] * n[0] + results[f"gear:{pin}:uy"][m] * n[1]
    ug = results[f"gear:{gear}:ux"][m] * n[0] + results[f"gear:{gear}:uy"][m] * n[1]
    out["gear_centre_phase_deg"] = gear_centre_phase(t, up, ug, fm[p1]) | {"pair": p1}
    out["wall_time_s"] = float(meta["wall_time_s"])
    out["steps_per_s"] = float(meta["steps_per_s"])
    out["completed"] = bool(results.completed)
    return out
