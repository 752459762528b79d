"""The loop runs BLAS on one thread unless ``HMT_BLAS_THREADS`` says otherwise, gives the
process its threads back afterwards, and refuses a setting it cannot use."""

import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from cli_helpers import hmt
from humoto_cli.errors import SettingError
from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim.loop import Callback, run


def blas_threads() -> set[int]:
    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def threads_in_loop(monkeypatch, setting: str | None) -> set[int]:
    if setting is None:
        monkeypatch.delenv("HMT_BLAS_THREADS", raising=False)
    else:
        monkeypatch.setenv("HMT_BLAS_THREADS", setting)
    seen: set[int] = set()
    run(load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml"), [Callback(lambda r: seen.update(blas_threads()))],
        max_steps=2)
    return seen


@pytest.mark.parametrize("setting, inside", [(None, 1), ("1", 1), ("2", 2), ("default", None)])
def test_the_loop_sets_the_blas_threads(monkeypatch, setting, inside):
    """``inside``: the most threads a BLAS library runs during the steps (None: as before)."""
    if not blas_threads():
        pytest.skip("numpy's BLAS is not one threadpoolctl knows")
    with threadpool_limits(2, user_api="blas"):  # what the process had before the run
        before = blas_threads()
        seen = threads_in_loop(monkeypatch, setting)
        assert max(seen) == (max(before) if inside is None else inside)
        assert blas_threads() == before  # given back


@pytest.mark.parametrize("setting", ["0", "two", "-1"])
def test_a_wrong_setting_is_refused(monkeypatch, setting):
    with pytest.raises(SettingError, match="HMT_BLAS_THREADS"):
        threads_in_loop(monkeypatch, setting)


def test_the_command_line_says_what_is_wrong(monkeypatch):
    monkeypatch.setenv("HMT_BLAS_THREADS", "two")
    r = hmt("simulate", "wpg04/walk_forward")
    assert r.exit_code == 2 and "HMT_BLAS_THREADS" in r.stderr and "Traceback" not in r.stderr
