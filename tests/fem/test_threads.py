"""fem.threads: the BLAS thread count of the reductions (reference: threadpoolctl's own report
of the loaded BLAS libraries)."""
import numpy as np
import pytest
from threadpoolctl import threadpool_info

from fem.threads import ENV, blas_thread_limit, reduction_threads


def _blas_threads():
    return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]


def test_default_is_one_thread_inside_and_restored_after(monkeypatch):
    monkeypatch.delenv(ENV, raising=False)
    np.ones((2, 2)) @ np.ones((2, 2))  # BLAS loaded
    before = _blas_threads()
    assert before, "no BLAS library found by threadpoolctl"
    with reduction_threads():
        assert set(_blas_threads()) == {1}
    assert _blas_threads() == before


@pytest.mark.parametrize("value, expected", [("", 1), ("2", 2), (" 256 ", 256), ("default", None), ("DEFAULT", None)])
def test_environment_value(monkeypatch, value, expected):
    monkeypatch.setenv(ENV, value)
    assert blas_thread_limit() == expected


@pytest.mark.parametrize("value", ["0", "257", "two", "1.5", "-1"])
def test_bad_environment_value_names_the_variable(monkeypatch, value):
    monkeypatch.setenv(ENV, value)
    with pytest.raises(ValueError, match=ENV):
        blas_thread_limit()
    with pytest.raises(ValueError, match=ENV):
        with reduction_threads():
            pass
