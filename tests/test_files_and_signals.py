"""Nothing is lost: outputs that are inputs or not regular files are refused before any work,
and SIGINT / SIGTERM / SIGHUP stop a command cleanly (no partial file, exit 128 + signal),
also while it starts.  Signals are sent to real processes."""

import os
import re
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from cli_helpers import hmt
from humoto_cli.paths import specs_dir

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"}
LONG_RUN = ["simulate", "wpg04/walk_forward", "--set", "controller.gait.steps=2000"]  # 16,000 steps: ~10 s
SCENARIO = (specs_dir() / "wpg04" / "walk_forward.yaml").read_text().replace(
    "controller: controller.yaml", "controller: wpg04/controller") + "robot: robot.yaml\n"


def _snapshot(directory: Path) -> dict:
    """Every entry below ``directory``: its kind and, for regular files, its bytes."""
    out = {}
    for p in sorted(directory.iterdir()):
        mode = os.lstat(p).st_mode
        out[p.name] = p.read_bytes() if stat.S_ISREG(mode) else stat.S_IFMT(mode)
    return out


@pytest.fixture()
def scenario_dir(tmp_path):
    (tmp_path / "s.yaml").write_text(SCENARIO)
    (tmp_path / "robot.yaml").write_bytes((specs_dir() / "robots" / "hrp2.yaml").read_bytes())
    os.link(tmp_path / "s.yaml", tmp_path / "hard.yaml")
    return tmp_path


@pytest.fixture(scope="module")
def log(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("log") / "run.mcap"
    assert hmt("simulate", "wpg04/walk_forward", "-o", str(out)).exit_code == 0
    return out


@pytest.mark.parametrize("target, source", [
    ("s.yaml", "s.yaml"),  # the scenario itself
    ("robot.yaml", "robot.yaml"),  # a YAML file the scenario reads
    ("hard.yaml", "s.yaml"),  # the scenario under another name (a hard link)
    ("./sub/../s.yaml", "s.yaml"),  # and through another path
])
def test_simulate_onto_one_of_its_inputs_is_refused(scenario_dir, target, source):
    (scenario_dir / "sub").mkdir()
    before = _snapshot(scenario_dir)
    r = hmt("simulate", str(scenario_dir / "s.yaml"), "-o", str(scenario_dir / target))
    assert r.exit_code == 1 and "is an input of this command" in r.stderr and source in r.stderr, r.stderr
    assert "Traceback" not in r.stderr and r.stdout == ""  # refused before the run: no summary
    assert _snapshot(scenario_dir) == before


def test_the_scenario_copy_runs_when_the_output_is_elsewhere(scenario_dir):
    r = hmt("simulate", str(scenario_dir / "s.yaml"), "-o", str(scenario_dir / "run.mcap"))
    assert r.exit_code == 0, r.stderr
    assert (scenario_dir / "s.yaml").read_text() == SCENARIO


def test_view_and_plot_onto_their_input_log_are_refused(log, tmp_path):
    figure_log = tmp_path / "run.png"  # a log that has the figure's name
    figure_log.write_bytes(log.read_bytes())
    before = _snapshot(tmp_path), log.read_bytes()
    for args in (["view", str(log), "--html", str(log)], ["view", str(log), "--screenshot", str(log)],
                 ["plot", str(figure_log), "-o", str(figure_log)], ["plot", str(log), str(figure_log), "-o", str(figure_log)]):
        r = hmt(*args)
        assert r.exit_code == 1 and "is an input of this command" in r.stderr and "Traceback" not in r.stderr, (args, r.stderr)
    assert (_snapshot(tmp_path), log.read_bytes()) == before


def _special_files(tmp_path: Path, suffix: str) -> dict[str, str]:
    """A symlink, a FIFO and a directory in ``tmp_path`` (named ``*suffix``): path -> kind."""
    keep = tmp_path / "keep.txt"
    keep.write_text("not to be replaced")
    (tmp_path / f"link{suffix}").symlink_to(keep)
    os.mkfifo(tmp_path / f"fifo{suffix}")
    (tmp_path / f"directory{suffix}").mkdir()
    return {str(tmp_path / f"link{suffix}"): "a symbolic link", str(tmp_path / f"fifo{suffix}"): "a FIFO",
            str(tmp_path / f"directory{suffix}"): "a directory"}


@pytest.mark.parametrize("command", [["simulate", "wpg04/walk_forward", "-o"], ["view", "LOG", "--html"],
                                     ["view", "LOG", "--screenshot"], ["plot", "LOG", "-o"]], ids=" ".join)
def test_outputs_that_are_not_regular_files_are_refused(log, tmp_path, command):
    targets = _special_files(tmp_path, ".png" if command[0] == "plot" else "")
    if command[0] != "plot":  # (a figure needs a figure's suffix)
        targets["/dev/null"] = "a character device"
    before = _snapshot(tmp_path)
    for target, kind in targets.items():
        r = hmt(*[str(log) if a == "LOG" else a for a in command], target)
        assert r.exit_code == 1 and f"exists and is {kind}; refusing to replace it" in r.stderr, (command, r.stderr)
        assert "Traceback" not in r.stderr and r.stdout == ""
    assert _snapshot(tmp_path) == before and (tmp_path / "keep.txt").read_text() == "not to be replaced"
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_an_output_in_a_missing_directory_is_refused_before_the_run(tmp_path):
    r = hmt("simulate", "wpg04/walk_forward", "-o", str(tmp_path / "missing" / "run.mcap"))
    assert r.exit_code == 1 and "cannot write" in r.stderr and "no such directory" in r.stderr
    assert r.stdout == "" and list(tmp_path.iterdir()) == []


# -- signals -----------------------------------------------------------------------------------
def _hmt_process(args: list[str], cwd: Path, code: str = "from humoto_cli.__main__ import main; main()") -> subprocess.Popen:
    """``hmt ARGS`` through the console script's entry point."""
    return subprocess.Popen([sys.executable, "-c", code, *args], cwd=cwd, env=ENV, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def _wait_for(predicate, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.02)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)])
def test_a_signal_during_a_run_leaves_no_file(tmp_path, sig, code):
    proc = _hmt_process([*LONG_RUN, "-o", "run.mcap"], tmp_path)
    _wait_for(lambda: any(p.name.endswith(".partial") for p in tmp_path.iterdir()) or proc.poll() is not None)
    time.sleep(0.5)  # well inside the run
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == code, err
    assert "interrupted: no log written" in err and "Traceback" not in err and out == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
@pytest.mark.parametrize("delay", [0.02, 0.06, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0])
def test_a_signal_while_the_command_starts_exits_quietly(tmp_path, sig, delay):
    # the console script's module is loaded first (a signal before the interpreter has loaded
    # it cannot be handled by any code of the program); then its entry point imports the
    # command line, loads and compiles the scenario and starts the run: the signal lands
    # somewhere in there
    proc = _hmt_process([*LONG_RUN, "-o", "run.mcap"], tmp_path,
                        code="from humoto_cli.__main__ import main; print('imported', flush=True); main()")
    assert proc.stdout.readline() == "imported\n"
    time.sleep(delay)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err and out == "", err
    assert list(tmp_path.iterdir()) == []


def test_the_console_script_keeps_the_exit_code_of_an_error(tmp_path):
    proc = _hmt_process(["view", str(tmp_path / "missing.mcap")], tmp_path)
    assert proc.wait(timeout=60) == 1  # an ordinary error keeps its exit code
    assert "no such file" in proc.stderr.read()


def _start_viewer(log: Path, cwd: Path, *extra: str) -> tuple[subprocess.Popen, str]:
    proc = _hmt_process(["view", str(log), "--port", "0", *extra], cwd)
    for line in proc.stdout:
        m = re.search(r"hmt view: (http://\S+) ", line)
        if m:
            return proc, m.group(1)
    raise AssertionError(f"the viewer did not start: {proc.wait()} {proc.stderr.read()}")


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_the_viewer_stops_on_a_signal_with_its_exit_code(log, tmp_path, sig, code):
    proc, _ = _start_viewer(log, tmp_path)
    proc.send_signal(sig)
    assert proc.wait(timeout=30) == code
    err = proc.stderr.read()
    assert "stopped" in err and "Traceback" not in err


def test_a_bad_host_fails_at_once(log):
    for host, message in (("999.1.1.1", "not an address, nor a name that resolves"),
                          ("192.0.2.1", "not an address of this machine")):  # TEST-NET-1: nobody's
        started = time.monotonic()
        r = hmt("view", str(log), "--host", host, "--port", "0")
        assert r.exit_code == 1 and message in r.stderr and "Traceback" not in r.stderr, r.stderr
        assert time.monotonic() - started < 10


def test_listening_beyond_loopback_warns(log, tmp_path):
    proc, _ = _start_viewer(log, tmp_path, "--host", "0.0.0.0")
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 130
    err = proc.stderr.read()
    assert "warning: --host 0.0.0.0 listens beyond this machine" in err and "no authentication" in err
    proc, _ = _start_viewer(log, tmp_path)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 130 and "warning" not in proc.stderr.read()


def test_a_signal_inside_a_callback_that_cannot_raise_still_interrupts(tmp_path):
    # the handler's exception raised inside __del__ (as inside an import lock's weakref
    # callback, where a signal at start-up once landed) cannot leave it: it is delivered again
    code = textwrap.dedent("""
        import os, signal, time
        from humoto_cli import signals
        signals.install()
        class Finalised:
            def __del__(self):
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(1.0)  # the handler runs in here
        try:
            Finalised()
            for _ in range(200):
                time.sleep(0.01)
            print("not interrupted")
        except signals.Interrupted as exc:
            print("interrupted", exc.signum)
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path,
                          env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    assert proc.stdout == f"interrupted {int(signal.SIGTERM)}\n", proc.stderr
    assert "Exception ignored" not in proc.stderr and "Traceback" not in proc.stderr, proc.stderr


def test_a_signal_that_a_library_wraps_into_its_own_error_still_exits_quietly(tmp_path):
    # pydantic-core building a validator while a command imports turned the Interrupted of a
    # SIGINT into a SchemaError (a traceback, exit 1): here a loader wraps it the same way
    code = textwrap.dedent("""
        import os, signal, sys, time
        import humoto_cli.families
        from humoto_cli import cli

        def loader_of_a_library(*args, **kwargs):
            try:
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(1.0)  # the handler raises in here
            except KeyboardInterrupt as exc:
                raise RuntimeError("an error of the library's own") from exc

        humoto_cli.families.load_scenario = loader_of_a_library
        sys.argv = ["hmt", "simulate", "wpg04/walk_forward", "-o", "run.mcap"]
        cli.run()
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path,
                          env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1])})
    assert proc.returncode == 128 + signal.SIGINT, proc.stderr
    assert "Traceback" not in proc.stderr and "RuntimeError" not in proc.stderr and proc.stdout == "", proc.stderr
    assert list(tmp_path.iterdir()) == []
