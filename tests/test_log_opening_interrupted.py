"""An interruption while the log opens (after its partial file exists, before the run's
cleanup covers it) leaves no file behind: ``simulate`` removes the partial file itself."""

import os

import pytest

from humoto_cli.families import load_scenario
from humoto_cli.paths import specs_dir
from humoto_cli.sim import run as run_module


@pytest.mark.parametrize("error", [KeyboardInterrupt, RuntimeError])
def test_an_interruption_while_the_log_opens_leaves_no_file(tmp_path, monkeypatch, error):
    scenario = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml")
    opened = []

    def interrupted(self, *args):  # the sink's set-up after its McapLog has created the partial file
        opened.extend(tmp_path.iterdir())
        raise error("interrupted")

    monkeypatch.setattr(type(scenario.family), "foxglove_encoder", interrupted)
    with pytest.raises(error):
        run_module.simulate(scenario, output=tmp_path / "run.mcap")
    assert [p.name for p in opened] == [f".run.mcap.{os.getpid()}.partial"]
    assert list(tmp_path.iterdir()) == []
