"""studies.executors.SOLVER_WORKER_CONFIG as environment variables: Dask's own parser reads them back."""
import pytest

from exudyn_model.studies.executors import SOLVER_WORKER_CONFIG, solver_worker_environ

dask_config = pytest.importorskip("dask.config")


def test_solver_worker_environ_reads_back_as_the_config():
    parsed = dask_config.collect_env(solver_worker_environ())
    flat = {}

    def walk(d, prefix=""):
        for k, v in d.items():
            if isinstance(v, dict):
                walk(v, f"{prefix}{k}.")
            else:
                flat[(prefix + k).replace("_", "-")] = v

    walk(parsed)
    expected = {k.replace("_", "-"): v for k, v in SOLVER_WORKER_CONFIG.items()}
    assert flat == expected
