"""Module-level reduce functions for the study tests (picklable: the process-pool workers import them)."""
import os
from pathlib import Path

import numpy as np


def mesh_spectrum(results):
    """A scalar and an array feature with its own dim: the RMS of pair1's mesh force and its spectrum."""
    m = results.window()
    F = results["mesh:pair1:force"][m]
    amp = np.abs(np.fft.rfft(F - F.mean())) * 2 / len(F)
    f = np.fft.rfftfreq(len(F), results.t[1] - results.t[0])
    return {"pair1_rms_N": float(np.sqrt(np.mean(F**2))), "pair1_spectrum_N": (("frequency_Hz",), amp[:20]),
            "frequency_Hz": (("frequency_Hz",), f[:20])}


def fail_at_1400(results):
    """Raises for the 1400 r/min run while the flag file $STUDY_FAIL_FLAG exists; else mesh_spectrum."""
    flag = os.environ.get("STUDY_FAIL_FLAG")
    if flag and Path(flag).exists() and abs(results.meta["operating_point"]["engine_speed_rad_s"] * 30 / np.pi
                                            - 1400.0) < 1e-6:
        raise RuntimeError("planned failure at 1400 r/min")
    return mesh_spectrum(results)


def kill_worker_at_1400(results):
    """Kills its worker process (no exception, no cleanup) for the 1400 r/min run while the flag exists."""
    flag = os.environ.get("STUDY_FAIL_FLAG")
    if flag and Path(flag).exists() and abs(results.meta["operating_point"]["engine_speed_rad_s"] * 30 / np.pi
                                            - 1400.0) < 1e-6:
        os._exit(3)
    return mesh_spectrum(results)


SIGNAL_STUDY_SPEEDS = (1400.0, 1500.0, 1600.0, 1700.0, 1800.0, 1900.0)


def signal_study_specs():
    """Six short rigid runs (the study that tests/studies/test_study_signals.py interrupts)."""
    from exudyn_model.studies.spec import RunSpec

    return [RunSpec(overrides={"engine.speed_rpm": s}, options={"shafts": "rigid"}, solver={"t_end": 0.03},
                    labels={"speed_rpm": s}) for s in SIGNAL_STUDY_SPEEDS]


def run_signal_study(out):
    """The main of that study's subprocess: two pool workers; exit code 130 when interrupted."""
    from exudyn_model.studies.runner import run_study

    try:
        run_study(signal_study_specs(), out, workers=2, say=lambda m: print(m, flush=True))
    except KeyboardInterrupt:
        raise SystemExit(130)
