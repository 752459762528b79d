"""``hmt sweep`` on a real Dask cluster: a LocalCluster of two worker processes, reached over
TCP by its scheduler's address (as a SLURM or Kubernetes cluster would be).  Each row of the
table must be what ``hmt simulate SCENARIO --set KEY=VALUE ... --json`` gives for its values;
a failing run is recorded and the others go on; an interrupted sweep leaves a valid table
that ``--resume`` completes; ``hmt plot`` draws the table."""

import json

import pyarrow.parquet as pq
import pytest

import humoto_cli
from cli_helpers import hmt, write
from humoto_cli.sim.outcome import flat
from humoto_cli.sweep.plan import plan
from humoto_cli.sweep.run import METRICS
from humoto_cli.sweep import runner
from humoto_cli.sweep.runner import run_plan
from humoto_cli.sweep.spec import load_sweep

distributed = pytest.importorskip("distributed")

DURATION = 0.8  # s: 8 control steps of walk_forward
GAIN = "controller.tasks.cop_position.gain"
SWEEP = f"""\
kind: sweep
name: gains
scenario: wpg04/walk_forward
parameters:
  duration: [{DURATION}]
  controller: [wpg04/controller, wpg04/controller_fixed_footsteps]
samples:
  count: 2
  seed: 5
  distributions:
    {GAIN}: {{uniform: {{low: 8, high: 16}}}}
"""
#: what depends on the machine's speed, not on the run
TIMING = {"step_median_s", "wall_s"}


@pytest.fixture(scope="module")
def scheduler():
    with runner.local_cluster(2) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def table(scheduler, tmp_path_factory):
    """The gains sweep run once by ``hmt sweep --scheduler``: (spec, table path, --json)."""
    tmp = tmp_path_factory.mktemp("sweep")
    spec = write(tmp, SWEEP, "gains.yaml")
    out = tmp / "gains.parquet"
    r = hmt("sweep", str(spec), "-o", str(out), "--scheduler", scheduler, "--json")
    assert r.exit_code == 0, r.output
    return spec, out, json.loads(r.stdout)


def simulate_json(sets: dict) -> dict:
    args = [a for key, value in sets.items() for a in ("--set", f"{key}={value!r}" if isinstance(value, float) else f"{key}={value}")]
    r = hmt("simulate", "wpg04/walk_forward", *args, "--json")
    assert r.exit_code in (0, 3), r.output
    return json.loads(r.stdout)


def expected_row(summary: dict, metrics: list[str]) -> dict:
    """A row's outcome, metrics and message as `hmt simulate --json` reports them."""
    out = flat(summary)
    return {k: out[k] for k in ("outcome", *metrics, "message")}


def test_the_workers_import_this_checkout(scheduler):
    with distributed.Client(scheduler) as c:
        files = c.run(lambda: __import__("humoto_cli").__file__)
    assert len(files) == 2 and set(files.values()) == {humoto_cli.__file__}


def test_the_table_has_one_column_per_key_then_outcome_metrics_seed_and_wall_time(table):
    _, out, summary = table
    t = pq.read_table(out)
    assert t.schema.names == ["duration", "controller", GAIN, "outcome", *METRICS, "message", "seed", "wall_s"]
    assert str(t.schema.field("controller").type) == "string" and str(t.schema.field("steps").type) == "int64"
    assert t.num_rows == 4 and summary["runs"] == 4 and summary["ran"] == 4 and summary["skipped"] == 0
    rows = t.to_pylist()
    assert [r["controller"] for r in rows] == ["wpg04/controller"] * 2 + ["wpg04/controller_fixed_footsteps"] * 2
    assert rows[0]["seed"] == rows[2]["seed"] != rows[1]["seed"]  # sample i: the same seed everywhere
    assert all(8 <= r[GAIN] <= 16 and r["wall_s"] > 0 for r in rows)
    assert not [p for p in out.parent.iterdir() if "partial" in p.name]


def test_every_row_equals_its_single_run(table):
    _, out, _ = table
    rows = pq.read_table(out).to_pylist()
    for row in rows:
        metrics = [m for m in METRICS if m not in TIMING]
        single = simulate_json({"duration": row["duration"], "controller": row["controller"], GAIN: row[GAIN]})
        assert {k: row[k] for k in ("outcome", *metrics, "message")} == expected_row(single, metrics)


def test_a_failing_run_is_recorded_and_the_sweep_goes_on(scheduler, tmp_path):
    spec = write(tmp_path, SWEEP.split("samples:")[0] + f"  {GAIN}: [12.0, -1.0]\nmetrics: [steps]\n")
    out = tmp_path / "t.parquet"
    r = hmt("sweep", str(spec), "-o", str(out), "--scheduler", scheduler, "--json")
    assert r.exit_code == 0, r.output
    t = pq.read_table(out)
    assert "steps" in t.schema.names and "tracking_rms" not in t.schema.names
    rows = t.to_pylist()
    assert len(rows) == 4 and json.loads(r.stdout)["outcomes"] == {"completed": 2, "error": 2}
    bad = [row for row in rows if row[GAIN] == -1.0]
    assert all(row["outcome"] == "error" and "greater than 0" in row["message"] and row["steps"] is None for row in bad)
    good = [row for row in rows if row[GAIN] == 12.0]
    assert all(row["outcome"] == "completed" and row["steps"] == 8 for row in good)


def test_an_interrupted_sweep_keeps_its_finished_runs_and_resume_runs_the_rest(table, scheduler, tmp_path):
    spec, full, _ = table
    the_plan = plan(*load_sweep(spec))
    out = tmp_path / "t.parquet"

    def interrupt(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with distributed.Client(scheduler) as c, pytest.raises(KeyboardInterrupt):
        run_plan(the_plan, out, c, on_row=interrupt)
    first = pq.read_table(out).to_pylist()
    assert len(first) == 2 and all(row["outcome"] == "completed" for row in first)
    r = hmt("sweep", str(spec), "-o", str(out), "--scheduler", scheduler, "--resume", "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert (summary["skipped"], summary["ran"], summary["runs"]) == (2, 2, 4)
    rows = pq.read_table(out).to_pylist()
    assert [row for row in rows if row in first] == first  # the finished runs were not run again
    drop = lambda row: {k: v for k, v in row.items() if k not in TIMING}  # noqa: E731
    assert [drop(row) for row in rows] == [drop(row) for row in pq.read_table(full).to_pylist()]
    again = hmt("sweep", str(spec), "-o", str(out), "--scheduler", scheduler, "--resume", "--json")
    assert json.loads(again.stdout)["ran"] == 0 and pq.read_table(out).to_pylist() == rows


def test_resume_refuses_the_table_of_another_sweep(table, scheduler, tmp_path):
    _, full, _ = table
    spec = write(tmp_path, SWEEP.split("samples:")[0])
    r = hmt("sweep", str(spec), "-o", str(full), "--scheduler", scheduler, "--resume")
    assert r.exit_code == 1 and "other columns" in r.stderr and "Traceback" not in r.output


def test_an_unreachable_scheduler_is_an_error_not_a_traceback(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "CONNECT_S", 1.0)
    spec = write(tmp_path, SWEEP)
    r = hmt("sweep", str(spec), "-o", str(tmp_path / "t.parquet"), "--scheduler", "tcp://127.0.0.1:9")
    assert r.exit_code == 1 and "cannot reach the Dask scheduler" in r.stderr
    assert not (tmp_path / "t.parquet").exists()


@pytest.mark.parametrize("options", [[], ["--metric", "steps", "--x", GAIN, "--lines", "controller"],
                                     ["--x", GAIN, "--y", "controller"], ["--facet", "controller"]])
def test_plot_draws_the_table(table, tmp_path, options):
    _, out, _ = table
    fig = tmp_path / "fig.png"
    r = hmt("plot", str(out), "-o", str(fig), *options)
    assert r.exit_code == 0, r.output
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_refuses_an_unknown_column(table, tmp_path):
    _, out, _ = table
    r = hmt("plot", str(out), "-o", str(tmp_path / "fig.png"), "--metric", "speed")
    assert r.exit_code == 1 and "--metric speed" in r.stderr and not (tmp_path / "fig.png").exists()


def test_by_default_a_local_cluster_runs_the_sweep(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    spec = write(tmp_path, SWEEP.split("parameters:")[0] + "parameters:\n  duration: [0.5]\n")
    r = hmt("sweep", str(spec), "--workers", "1")
    assert r.exit_code == 0, r.output
    assert "ran 1 of 1 runs" in r.stdout and "(0 already in the table); the table: 1 completed" in r.stdout
    rows = pq.read_table(tmp_path / "gains.parquet").to_pylist()  # the spec's name
    assert [(row["duration"], row["outcome"], row["steps"]) for row in rows] == [(0.5, "completed", 5)]
