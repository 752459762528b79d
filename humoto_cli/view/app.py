"""``hmt view``: a viser app that plays back one or more runs in the browser, and its
offline HTML export.

GUI: a timeline slider over the control steps of the first run (the others are shown at the
same time), play/pause, playback speed, previous/next step, a status line, and uPlot plots of
what the family plots over time (CoM or base and CoP x and y, a linear system's signals) and
of the solve time per step, each with a marker at the current time.  The 3D scene of each run
is its family's (:meth:`~humoto_cli.families.base.Family.viewer_scene`).  Playback advances by wall-clock time, not by frames.  Plots carry at most
``PLOT_POINTS`` samples per series (decimated evenly), so that scrubbing a 10,000-step log
sends a few kilobytes per move.
"""

from __future__ import annotations

import contextlib
import io
import ipaddress
import socket
import threading
import time
from pathlib import Path

import numpy as np

from ..draw.geometry import PALETTE
from ..outputs import atomic_output
from .runs import Run

PLOT_POINTS = 600
SPEEDS = ("0.25", "0.5", "1", "2", "4", "10")


def check_host(host: str) -> bool:
    """Whether listening on ``host`` reaches beyond this machine (not only loopback);
    ``ValueError`` when it is no name or address this machine can listen on (viser would
    otherwise try port after port, silently)."""
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as exc:
        raise ValueError(f"--host {host}: not an address, nor a name that resolves ({getattr(exc, 'strerror', exc)})") from None
    for family, kind, proto, _, address in infos:
        with socket.socket(family, kind, proto) as probe:
            try:
                probe.bind((address[0], 0))
            except OSError as exc:
                raise ValueError(f"--host {host}: cannot listen on {address[0]} ({exc.strerror}): "
                                 "not an address of this machine") from None
    return not all(ipaddress.ip_address(address[0]).is_loopback for *_, address in infos)


def _decimated(n: int) -> np.ndarray:
    return np.unique(np.linspace(0, n - 1, min(n, PLOT_POINTS)).round().astype(int))


def _setup_scene(server, runs: list[Run]) -> list:
    server.scene.set_up_direction("+z")
    # no shadows: a headless browser renders in software, where they cost most of a frame
    server.scene.configure_default_lights(enabled=True, cast_shadow=False)
    server.scene.configure_environment_map(None)
    pts = np.vstack([r.owner.plane(r) for r in runs])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, extent = (lo + hi) / 2, max(float(max(hi - lo)), 0.4)
    cx, cy = float(centre[0]), float(centre[1])
    server.scene.add_grid("/ground", width=extent + 1.0, height=extent + 1.0, cell_size=0.1, section_size=0.5, position=(cx, cy, 0.0))
    server.initial_camera.position = (cx - 0.4 * extent - 0.3, cy - 0.8 * extent - 0.6, 0.5 * extent + 0.8)
    server.initial_camera.look_at = (cx, cy, 0.25)
    return [r.owner.viewer_scene(server, r, i) for i, r in enumerate(runs)]


class Viewer:
    """The running app: ``url``, ``show(k)``; ``stop()`` ends it."""

    def __init__(self, runs: list[Run], host: str = "127.0.0.1", port: int = 8080) -> None:
        import viser

        self.runs = runs
        self.server = viser.ViserServer(host=host, port=port, label="hmt view", verbose=False)
        self.url = f"http://{host}:{self.server.get_port()}"
        self.scenes = _setup_scene(self.server, runs)
        gui, lead = self.server.gui, runs[0]
        self.k = 0
        with gui.add_folder("Playback"):
            self.status = gui.add_html("")  # (markdown is compiled in the browser on every change: slow)
            self.slider = gui.add_slider("step", min=0, max=max(lead.steps - 1, 1), step=1, initial_value=0)
            self.playing = gui.add_checkbox("playing", initial_value=False)
            self.speed = gui.add_dropdown("speed", options=SPEEDS, initial_value="1")
            back, forward = gui.add_button("previous step"), gui.add_button("next step")
        self._plots = self._add_plots(gui)
        self.slider.on_update(lambda _: self.show(int(self.slider.value)))
        back.on_click(lambda _: self._step(-1))
        forward.on_click(lambda _: self._step(+1))
        self.show(0)
        self._stop = threading.Event()
        threading.Thread(target=self._play, daemon=True).start()

    def _add_plots(self, gui) -> list:
        """The family's time series of every run, sampled at the lead run's (decimated) times,
        one plot per title, and the solve time per step."""
        lead = self.runs[0]
        t = lead.t[_decimated(lead.steps)]
        plots: dict[str, tuple[list, list]] = {}
        solve = ([t], [{"label": "t (s)"}])
        for i, run in enumerate(self.runs):
            j = np.array([run.index_at(tt) for tt in t])
            color = "rgb({},{},{})".format(*PALETTE[i % len(PALETTE)])
            for title, signals in run.owner.timeseries(run).items():
                data, series = plots.setdefault(title, ([t], [{"label": "t (s)"}]))
                for s, (label, values) in enumerate(signals.items()):
                    data.append(np.asarray(values)[j])
                    series.append({"label": f"{label} {run.name}", "stroke": color, "width": 2 if s == 0 else 1,
                                   **({"dash": [4, 4]} if s else {})})
            solve[0].append(1e3 * run.solve_time()[j])
            solve[1].append({"label": f"solve ms {run.name}", "stroke": color, "width": 1})
        return [self._plot(gui, title, data, series) for title, (data, series) in plots.items()] + \
            [self._plot(gui, "solve time per step (ms)", *solve)]

    @staticmethod
    def _marker(data: list, t: float) -> np.ndarray:
        """The time marker: a series along the bottom of the plot that rises to its top at
        the sample nearest ``t`` (uPlot's auto-scaling does not accept NaN gaps)."""
        ys = np.concatenate([d for d in data[1:]])
        lo, hi = float(np.min(ys)), float(np.max(ys))
        marker = np.full(len(data[0]), lo)
        marker[int(np.argmin(np.abs(data[0] - t)))] = hi
        return marker

    def _plot(self, gui, title: str, data: list, series: list):
        data = [np.asarray(d, dtype=float) for d in data]
        handle = gui.add_uplot(data=tuple(data) + (self._marker(data, data[0][0]),),
                               series=tuple(series) + ({"label": "now", "stroke": "rgba(0,0,0,0.6)", "width": 1},),
                               scales={"x": {"time": False, "auto": True}, "y": {"auto": True}}, title=title, aspect=2.0)
        return handle, data

    def show(self, k: int) -> None:
        """Show step ``k`` of the first run (the others at the same time)."""
        lead = self.runs[0]
        k = int(np.clip(k, 0, lead.steps - 1))
        self.k = k
        t = lead.t[k]
        with self.server.atomic():
            for scene, run in zip(self.scenes, self.runs):
                scene.show(run.index_at(t))
            s = lead.states[k]
            solve = (f"solve {1e3 * s['solver']['time_s']:.2f} ms ({s['solver']['status']})" if "solver" in s
                     else "the state after the last step")
            if k == lead.steps - 1:  # (the last state: after the last step, or the one the run stopped at)
                solve += f" · the run {lead.ending}"
            self.status.content = (f"<div style='font-size:0.85em'><b>step {s['step']}</b> of {lead.steps - 1} · t = {t:.2f} s · "
                                   f"{lead.owner.status_text(s)} · {solve}</div>")
            for handle, data in self._plots:
                handle.data = tuple(data) + (self._marker(data, t),)
        if int(self.slider.value) != k:
            self.slider.value = k

    def _step(self, delta: int) -> None:
        self.playing.value = False
        self.show(self.k + delta)

    def _play(self) -> None:
        """Advance by wall-clock time times the speed while playing."""
        lead, last = self.runs[0], time.perf_counter()
        while not self._stop.is_set():
            time.sleep(1 / 30)
            now = time.perf_counter()
            if self.playing.value:
                t = lead.t[self.k] + (now - last) * float(self.speed.value)
                k = lead.index_at(t)
                if k >= lead.steps - 1:
                    self.playing.value = False
                if k != self.k:
                    self.show(k)
                    last = now
                continue
            last = now

    def stop(self) -> None:
        self._stop.set()
        self.server.stop()


def export_html(runs: list[Run], output: Path, frames: int = 400) -> Path:
    """One self-contained HTML file that plays the runs back offline (viser's scene
    serializer: its own play / pause / scrub / speed bar), at most ``frames`` frames at the
    runs' own pace.  Written atomically."""
    import viser

    with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: this server is only a recorder
        server = viser.ViserServer(host="127.0.0.1", port=0, label="hmt view", verbose=False)
    try:
        scenes = _setup_scene(server, runs)
        lead = runs[0]
        rec = server.get_scene_serializer()
        ks = np.unique(np.linspace(0, lead.steps - 1, min(lead.steps, frames)).round().astype(int))
        for a, k in enumerate(ks):
            t = lead.t[k]
            for scene, run in zip(scenes, runs):
                scene.show(run.index_at(t))
            if a + 1 < len(ks):
                rec.insert_sleep(float(lead.t[ks[a + 1]] - t))
        html = rec.as_html()
    finally:
        with contextlib.redirect_stdout(io.StringIO()):
            server.stop()
    with atomic_output(output) as tmp:
        tmp.write_text(html, encoding="utf-8")
    return output
