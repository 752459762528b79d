"""Seeing the runs: the Foxglove channels against /hmt/state, the layouts, `hmt plot`, and
`hmt view` (live and offline HTML) driven in Debian's headless Chromium through playwright."""

import io
import json
import os
import re
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from cli_helpers import hmt
from humoto_cli.paths import specs_dir
from humoto_cli.view.browser import chromium_path, dismiss_notifications, local_page
from humoto_cli.view.runs import LogError, load_run


@lru_cache(maxsize=None)
def logged(scenario: str, tmp: str) -> Path:
    out = Path(tmp) / (scenario.replace("/", "_") + ".mcap")
    r = hmt("simulate", scenario, "-o", str(out))
    assert r.exit_code == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    tmp = str(tmp_path_factory.mktemp("logs"))
    return {name: logged(name, tmp) for name in ("wpg04/walk_forward", "wpg04/turn", "pepper/circle", "wpg03/follower")}


def _read(path: Path):
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()], validate_crcs=True)
        summary = reader.get_summary()
        channels = {c.topic: (summary.schemas[c.schema_id].name, c.message_encoding) for c in summary.channels.values()}
        states = {json.loads(m.data)["t"]: json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/hmt/state"])}
        tf = [(m.log_time, d) for _, _, m, d in reader.iter_decoded_messages(topics=["/tf"])]
        scene = [(m.log_time, d) for _, _, m, d in reader.iter_decoded_messages(topics=["/scene"])]
    return channels, states, tf, scene


def _yaw(q) -> float:
    assert abs(q.x) < 1e-15 and abs(q.y) < 1e-15
    return 2 * np.arctan2(q.z, q.w)


def _entity(update, name):
    return next(e for e in update.entities if e.id == name)


@pytest.mark.parametrize("name", ["wpg04/walk_forward", "wpg04/turn", "wpg03/follower"])
def test_foxglove_channels_of_walking_carry_the_state(logs, name):
    channels, states, tf, scene = _read(logs[name])
    assert channels["/tf"] == ("foxglove.FrameTransform", "protobuf")
    assert channels["/scene"] == ("foxglove.SceneUpdate", "protobuf")
    assert len(tf) == len(scene) == len(states)
    for (ns, transform), (_, update), s in zip(tf, scene, states.values()):  # one of each per step, in order
        c = s["com"]["position"]
        assert ns == round(s["t"] * 1e9)
        assert (transform.parent_frame_id, transform.child_frame_id) == ("world", "com")
        assert [transform.translation.x, transform.translation.y, transform.translation.z] == c
        assert transform.timestamp.seconds * 10**9 + transform.timestamp.nanos == ns
        com = _entity(update, "com").spheres[0].pose.position
        cop = _entity(update, "cop").spheres[0].pose.position
        assert [com.x, com.y, com.z] == c and [cop.x, cop.y] == s["cop"]
        if "wrench" in s:  # WPG v.03: the force drawn from the CoM, 0.02 m per N
            a, b = _entity(update, "force").lines[0].points
            assert [a.x, a.y, a.z] == c and [b.x, b.y, b.z] == pytest.approx(np.add(c, 0.02 * np.array(s["wrench"]["force"])))
        for side, foot in s["feet"].items():
            cube = _entity(update, f"foot_{side}").cubes[0]
            p = cube.pose.position
            assert [p.x, p.y] == foot["position"][:2] and p.z == pytest.approx(foot["position"][2] + 0.005)
            assert _yaw(cube.pose.orientation) == pytest.approx(foot["yaw"], abs=1e-12)


def test_foxglove_channels_of_pepper_carry_the_state(logs):
    channels, states, tf, scene = _read(logs["pepper/circle"])
    assert channels["/tf"][0] == "foxglove.FrameTransform" and channels["/scene"][0] == "foxglove.SceneUpdate"
    assert len(tf) == len(states) == 99 + 1  # + the state after the last step
    for (ns, transform), (_, update), s in zip(tf, scene, states.values()):
        b = s["base"]
        assert [transform.translation.x, transform.translation.y] == b["position"] and transform.child_frame_id == "base"
        assert _yaw(transform.rotation) == pytest.approx(b["yaw"], abs=1e-12)
        body = _entity(update, "body").spheres[0].pose.position
        assert [body.x, body.y, body.z] == s["body"]["position"]


def test_the_foxglove_layouts_name_logged_topics_and_fields(logs):
    for family, log in (("walking", logs["wpg04/walk_forward"]), ("pepper", logs["pepper/circle"])):
        layout = json.loads((specs_dir() / "foxglove" / f"{family}-layout.json").read_text())
        channels, states, _, _ = _read(log)
        state = next(iter(states.values()))
        panels = layout["content"]["items"]
        three_d = panels[0]["content"]
        assert three_d["panelType"] == "ThreeDee" and set(three_d["config"]["topics"]) <= set(channels)
        for series in panels[1]["content"]["config"]["paths"]:
            topic, _, path = series["value"].partition(".")
            assert topic in channels
            value = state
            for part in re.findall(r"\w+|\[\d+\]", path):
                value = value[int(part[1:-1])] if part.startswith("[") else value[part]
            assert isinstance(value, float)


def _not_blank(png: bytes) -> bool:
    import matplotlib.image as mpimg

    img = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
    return float(img.std()) > 0.02 and float((img < 0.9).mean()) > 0.01


@pytest.mark.parametrize("names", [("wpg04/walk_forward",), ("wpg04/walk_forward", "wpg04/turn"), ("pepper/circle",)])
def test_plot_draws_the_runs(logs, tmp_path, names):
    out = tmp_path / "figure.png"
    r = hmt("plot", *[str(logs[n]) for n in names], "-o", str(out))
    assert r.exit_code == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and _not_blank(out.read_bytes())
    assert [p.name for p in tmp_path.iterdir()] == ["figure.png"]


def test_bad_logs_are_clear_errors(logs, tmp_path):
    foreign = tmp_path / "notes.mcap"
    foreign.write_text("not an mcap file")
    for args, message in ((["plot", str(foreign), "-o", str(tmp_path / "f.png")], "cannot read the log"),
                          (["plot", str(tmp_path / "missing.mcap"), "-o", str(tmp_path / "f.png")], "no such file"),
                          (["plot", str(logs["pepper/circle"]), "-o", str(tmp_path / "f.jpg")], ".png, .pdf or .svg"),
                          (["plot", str(logs["pepper/circle"]), str(logs["wpg04/turn"]), "-o", str(tmp_path / "f.png")], "cannot be overlaid"),
                          (["view", str(foreign), "--html", str(tmp_path / "v.html")], "cannot read the log")):
        r = hmt(*args)
        assert r.exit_code == 1 and message in r.stderr and "Traceback" not in r.stderr, (args, r.stderr)
    with pytest.raises(LogError):
        load_run(foreign)
    assert not (tmp_path / "f.png").exists() and not (tmp_path / "v.html").exists()


def test_a_run_loads_as_arrays(logs):
    run = load_run(logs["wpg04/walk_forward"])
    from humoto_cli.families.walking.viewer import com, cop

    assert run.family == "walking" and run.steps == 74 + 1 and run.status == "optimal"  # + the state after the last step
    assert run.index_at(3.05) == 30 and run.index_at(-1) == 0 and run.index_at(99) == 74
    assert np.allclose(com(run)[:, 2], 0.814) and cop(run).shape == (75, 2)


def test_a_run_that_fell_says_so_where_it_is_shown(tmp_path):
    """The log's last message (/hmt/run) carries the outcome: the loaded run and `hmt plot`'s
    title say the robot fell, and when (the solves were all optimal: the solver's status
    alone would say nothing went wrong); the viewer's status line shows the same
    ``Run.ending`` (checked in Chromium below for a run that completed)."""
    out = tmp_path / "push.mcap"
    r = hmt("simulate", "wpg04/push_recovery", "--set", "disturbances.0.push.velocity=[0, 0.5]", "-o", str(out))
    assert r.exit_code == 3, r.stderr  # (the contract's exit code of a run that fell)
    run = load_run(out)
    last = run.states[-1]
    assert run.status == "optimal" and run.outcome == "fell"
    assert run.outcome_t == pytest.approx(last["t"]) and run.ending == f"fell at t = {last['t']:.2f} s"
    from humoto_cli.view.plot import figure

    fig = figure([run])
    assert f"(fell at t = {last['t']:.2f} s, {run.steps} steps)" in fig._suptitle.get_text()


# -- in the browser ----------------------------------------------------------------------------
def _need_chromium():
    if chromium_path() is None:
        if os.environ.get("CI"):
            pytest.fail("CI must install Debian's chromium (.ci/run)")
        pytest.skip("no chromium on this machine")


def _start_viewer(log: Path) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen([sys.executable, "-c", "from humoto_cli.cli import run; run()", "view", str(log), "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in proc.stdout:
        m = re.search(r"hmt view: (http://127\.0\.0\.1:\d+)", line)
        if m:
            return proc, m.group(1)
    raise AssertionError(f"the viewer did not start (exit {proc.wait()})")


def test_the_viewer_plays_a_run_in_headless_chromium(logs, tmp_path):
    _need_chromium()
    log = logs["wpg04/walk_forward"]
    proc, url = _start_viewer(log)
    try:
        with local_page() as (page, external):
            page.goto(url)
            page.wait_for_selector("canvas", timeout=30000)
            page.get_by_text("step 0").first.wait_for(timeout=30000)  # the GUI arrived over the websocket
            page.get_by_text("com and CoP x (m)").wait_for(timeout=30000)
            dismiss_notifications(page)
            plot = page.locator(".uplot canvas").first
            before = plot.screenshot()
            slider = page.get_by_role("slider").first
            slider.focus()
            slider.press("End")  # the slider to its last step
            page.get_by_text("step 74").first.wait_for(timeout=10000)  # the slider's end: the state after the last step
            page.get_by_text("the run completed").first.wait_for(timeout=10000)  # (its outcome, from /hmt/run)
            page.wait_for_timeout(500)
            assert plot.screenshot() != before  # the plotted marker moved
            for _ in range(3):
                slider.press("ArrowLeft")
            page.get_by_text("step 71").first.wait_for(timeout=10000)
            page.get_by_role("button", name="next step").click()
            page.get_by_text("step 72").first.wait_for(timeout=10000)
            shot = page.screenshot(path=str(tmp_path / "viewer.png"))
            assert _not_blank(shot)
            assert external == []  # nothing outside loopback
    finally:
        proc.terminate()
        proc.wait(10)


def test_the_offline_html_plays_from_disk(logs, tmp_path):
    _need_chromium()
    out = tmp_path / "run.html"
    r = hmt("view", str(logs["pepper/circle"]), "--html", str(out))
    assert r.exit_code == 0, r.stderr
    with local_page() as (page, external):
        page.goto(out.as_uri())
        page.wait_for_selector("canvas", timeout=30000)
        page.locator(".mantine-Slider-track").first.wait_for(timeout=30000)  # viser's playback bar
        dismiss_notifications(page)
        page.locator("button").first.click()  # pause
        track = page.locator(".mantine-Slider-track").first.bounding_box()
        shots, times = [], []
        for fraction in (0.15, 0.85):  # scrub the playback bar
            page.mouse.click(track["x"] + fraction * track["width"], track["y"] + track["height"] / 2)
            page.wait_for_timeout(700)
            times.append(page.locator("input").first.input_value())
            shots.append(page.screenshot())
        assert float(times[1]) > float(times[0])  # the displayed time followed the bar
        assert shots[0] != shots[1] and all(_not_blank(s) for s in shots)
        assert external == []


def test_overlaid_runs_are_shown_at_the_same_time(logs):
    """Two runs in one viewer: moving to a step of the first shows the second at the same
    time (its last step before), each in its own colour; the plots mark that time."""
    from humoto_cli.view.app import Viewer
    from humoto_cli.draw.geometry import PALETTE

    a, b = load_run(logs["wpg04/walk_forward"]), load_run(logs["wpg04/turn"])
    viewer = Viewer([a, b], port=0)
    try:
        for k in (0, 37, 73):
            viewer.show(k)
            t = a.t[k]
            for scene, run in zip(viewer.scenes, (a, b)):
                j = run.index_at(t)
                assert np.allclose(scene.com.position, run.states[j]["com"]["position"])
                assert np.allclose(scene.cop.position[:2], run.states[j]["cop"])
            for handle, data in viewer._plots:
                marker = np.asarray(handle.data[-1])
                assert data[0][int(np.argmax(marker))] == pytest.approx(t, abs=0.1)  # the spike at the current time
        assert viewer.scenes[0].feet["left"].color != viewer.scenes[1].feet["left"].color
        assert tuple(viewer.scenes[1].feet["left"].color) == PALETTE[1]
    finally:
        viewer.stop()
