"""What a control step's log costs: the MCAP sink of ``hmt simulate -o`` per step (the
``/hmt/state`` and ``/hmt/preview`` messages built and encoded as JSON, the Foxglove ``/tf``
and ``/scene`` serialised, the four MCAP writes), against the log as hmt first wrote it
(``tests/log_reference.py``: message dicts, ``json.dumps``, the scene built with the protobuf
classes, the ``mcap`` library's writer, which the "MCAP writes" phase of "before" times), in
one run.

The records of a run are collected once, then written by both sinks ``--repeat`` times; a
step's time is its minimum over the repeats (the VM's other processes preempt some steps of
every run by 4-8 ms); phases: the median over the steps; the sink: the mean over the steps
(it encodes the messages of ``humoto_cli.sim.run.BATCH`` steps at a time), and "the whole
log per step": opening the log (schemas, metadata, attachments; its minimum), every step
(the sum of the minima: the steps that finish a chunk pay its compression) and closing it
(the last chunk, the summary; its minimum), divided by the steps.  Phases: the same functions
called alone on every record.  (Both sinks take the JSON Schemas generated once per process:
before, the first run of a process paid ~12 ms for them, every later run ~4 ms.)  Last, the closed loop itself (``humoto_cli.sim.loop.run`` with
the summary sink, as ``hmt simulate`` runs it): without a log, with the log now, with the log
before (minima over the repeats, taken in turn), the scenario's first run in the process
(structures compiled, horizons made, lazy imports: once); and the sink's phases inside that loop
(:class:`PhasedSink`: where a step's log goes when the control step between two has evicted
its code and data; ``Solution.objectives`` apart, which the state message is the first to
ask for).
Run: ``OPENBLAS_NUM_THREADS=1 PYTHONPATH=. python benchmarks/bench_log.py [scenario ...]``.
"""

from __future__ import annotations

import argparse
import io
import itertools
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from mcap.writer import CompressionType
from mcap.writer import Writer as LibraryWriter

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the reference log

import log_reference  # noqa: E402

from humoto_cli.families import load_scenario  # noqa: E402
from humoto_cli.log.mcap_log import json_bytes  # noqa: E402
from humoto_cli.paths import specs_dir  # noqa: E402
from humoto_cli.sim.loop import Collect, run  # noqa: E402
from humoto_cli.sim.run import BATCH, McapSink, Summary  # noqa: E402


def per_step(function, items, repeat: int) -> float:
    """The median over ``items`` of the minimum over ``repeat`` rounds of ``function(item)`` (s)."""
    best = np.full(len(items), np.inf)
    clock = time.perf_counter
    for _ in range(repeat):
        for k, item in enumerate(items):
            t0 = clock()
            function(item)
            best[k] = min(best[k], clock() - t0)
    return float(np.median(best))


def whole(make, records, last, outcome, repeat: int, tmp: Path) -> tuple[float, float, float, float]:
    """A sink made by ``make(path)`` fed the run: (per step: mean of the per-step minima;
    opening and closing, minima over the repeats; the whole log: opening + the per-step
    minima + closing, s)."""
    steps, opening, closing = np.full(len(records), np.inf), np.inf, np.inf
    clock = time.perf_counter
    for k in range(repeat):
        t0 = clock()
        sink = make(tmp / f"{k}.mcap")
        t1 = clock()
        for i, r in enumerate(records):
            a = clock()
            sink.step(r)
            steps[i] = min(steps[i], clock() - a)
        t2 = clock()
        sink.finish(last, outcome)
        t3 = clock()
        opening, closing = min(opening, t1 - t0), min(closing, t3 - t2)
    return float(np.mean(steps)), opening, closing, opening + float(steps.sum()) + closing


def bench(name: str, repeat: int) -> None:
    scenario = load_scenario(specs_dir() / f"{name}.yaml")
    with tempfile.TemporaryDirectory() as tmp:  # the scenario's first run in the process, with its log
        t0 = time.perf_counter()
        run(scenario, [Summary(scenario), McapSink(scenario, Path(tmp) / "first.mcap")])
        first = time.perf_counter() - t0
    keep = Collect()
    outcome = run(scenario, [keep])
    records, last, fam = keep.records, keep.last, scenario.family
    states = [fam.state_message(r) for r in records]
    previews = [fam.preview_message(r) if scenario.preview else None for r in records]
    state_ref, preview_ref = log_reference.BUILDERS[fam.name]
    encoder = fam.foxglove_encoder(scenario.metadata)
    with tempfile.TemporaryDirectory() as tmp:
        sink = McapSink(scenario, Path(tmp) / "phases.mcap")
        items = [(s, p, r.t) for s, p, r in zip(states, previews, records)]
        data = [(json_bytes(s), *encoder.encode(s, p), json_bytes(p)) for s, p, _ in items]

        def writes(d):
            (state, tf, scene, preview), t = d
            for topic, message in (("/hmt/state", state), ("/tf", tf), ("/scene", scene), ("/hmt/preview", preview)):
                sink.log.write_data(topic, t, message)

        now = {"state message": per_step(fam.state_message, records, repeat),
               "preview message": per_step(fam.preview_message, records, repeat),
               "JSON (state + preview)": per_step(lambda i: (json_bytes(i[0]), json_bytes(i[1])), items, repeat),
               "Foxglove /tf + /scene": per_step(lambda i: encoder.encode(i[0], i[1]), items, repeat),
               "MCAP writes (4)": per_step(writes, list(zip(data, [r.t for r in records])), repeat)}
        sink.abort()
        library = LibraryWriter(io.BytesIO(), compression=CompressionType.ZSTD)
        library.start()
        ids = {topic: library.register_channel(topic, "json", library.register_schema(topic, "jsonschema", b"{}"))
               for topic in ("/hmt/state", "/tf", "/scene", "/hmt/preview")}

        sequence = itertools.count()

        def library_writes(d):
            (state, tf, scene, preview), t = d
            ns = int(round(t * 1e9))
            for topic, message in (("/hmt/state", state), ("/tf", tf), ("/scene", scene), ("/hmt/preview", preview)):
                library.add_message(ids[topic], log_time=ns, publish_time=ns, sequence=next(sequence), data=message)

        before = {"state message": per_step(state_ref, records, repeat),
                  "preview message": per_step(preview_ref, records, repeat),
                  "JSON (state + preview)": per_step(lambda i: (json.dumps(i[0], separators=(",", ":")).encode(),
                                                                json.dumps(i[1], separators=(",", ":")).encode()), items, repeat),
                  "Foxglove /tf + /scene": per_step(lambda i: [m.SerializeToString() for m in fam.foxglove_scene(i[0], i[1], scenario.metadata)],
                                                    items, repeat),
                  "MCAP writes (4)": per_step(library_writes, list(zip(data, [r.t for r in records])), repeat)}
        tmp = Path(tmp)
        new = whole(lambda path: McapSink(scenario, path), records, last, outcome, repeat, tmp)
        old = whole(lambda path: log_reference.ReferenceLog(scenario, path), records, last, outcome, repeat, tmp)
        loops = loop_times(scenario, repeat, tmp)
        phases = loop_phases(scenario, repeat, tmp)
    n = len(records)
    print(f"\n{name}: {n} steps, {repeat} repeats (µs per step; each step's minimum over the repeats, phases: their median, "
          f"the sink: their mean)\n")
    print("| | before | now | ratio |\n|---|---|---|---|")
    for label in now:
        b = before.get(label)
        print(f"| {label} | {'' if b is None else f'{b * 1e6:.1f}'} | {now[label] * 1e6:.1f} | "
              f"{'' if b is None else f'{b / now[label]:.1f}x'} |")
    rows = [("**the MCAP sink, per step** (records replayed)", old[0], new[0]), ("opening the log (once)", old[1], new[1]),
            ("closing the log (once: last chunk, summary)", old[2], new[2]),
            ("**the whole log per step**: (opening + steps + closing) / steps", old[3] / n, new[3] / n)]
    for label, b, a in rows:
        print(f"| {label} | {b * 1e6:.1f} | {a * 1e6:.1f} | {b / a:.1f}x |")
    bare, now_, before_, in_now, in_before = loops
    print(f"| **the MCAP sink, per step, inside the loop** | {in_before * 1e6:.1f} | {in_now * 1e6:.1f} | {in_before / in_now:.1f}x |")
    print(f"\nthe {n}-step loop (ms): without a log {bare * 1e3:.1f}, with the log {now_ * 1e3:.1f} "
          f"(+{(now_ - bare) / n * 1e6:.0f} µs per step), with the log before {before_ * 1e3:.1f} (+{(before_ - bare) / n * 1e6:.0f} µs per step); "
          f"the scenario's first run in the process, with the log and its opening: {first * 1e3:.1f}")
    print("\nthe MCAP sink's phases inside the loop (µs per step, the mean of the per-step minima; "
          "the batch's phases over the steps of the full batches):\n")
    print("| phase | µs |\n|---|---|")
    for label, value in phases.items():
        print(f"| {label} | {value * 1e6:.1f} |")
    print(f"| **sum** | {sum(phases.values()) * 1e6:.1f} |")


class Timed:
    """A sink's ``step`` timed inside the loop (after the step's solve, its caches cold)."""

    def __init__(self, sink) -> None:
        self.sink, self.times = sink, []

    def step(self, record) -> None:
        t0 = time.perf_counter()
        self.sink.step(record)
        self.times.append(time.perf_counter() - t0)

    def finish(self, last, outcome) -> None:
        self.sink.finish(last, outcome)


def loop_times(scenario, repeat: int, tmp: Path) -> tuple[float, float, float, float, float]:
    """The closed loop with the summary sink: alone, with the MCAP sink, with the reference
    log (s, minima over ``repeat`` rounds after one warm-up, taken in turn); and the two
    sinks' steps inside the loop (the mean over the steps of each step's minimum)."""
    makers = [lambda k: None, lambda k: Timed(McapSink(scenario, tmp / f"loop{k}.mcap")),
              lambda k: Timed(log_reference.ReferenceLog(scenario, tmp / f"loop_before{k}.mcap"))]
    best, steps = [np.inf] * 3, [None, None, None]
    for k in range(repeat + 1):
        for i, make in enumerate(makers):
            log = make(k)
            t0 = time.perf_counter()
            run(scenario, [Summary(scenario)] + ([] if log is None else [log]))
            if k:
                best[i] = min(best[i], time.perf_counter() - t0)
                if log is not None:
                    steps[i] = np.minimum(steps[i], log.times) if steps[i] is not None else np.array(log.times)
    return (*best, float(np.mean(steps[1])), float(np.mean(steps[2])))


class PhasedSink(McapSink):
    """The MCAP sink with its phases timed inside the loop, per step (s): the solution's
    objectives (lazy: the state message is the first to ask for them), the rest of the state
    message (or of its parts, when the family's messages module gives them: the messages are
    then made with the batch), the preview message (or its parts), and, when the step's batch
    is written, the messages made from the parts, the scene, JSON and MCAP writes, the chunks
    finished among them (compression) apart."""

    PHASES = ("objectives (Solution.objectives)", "state message (the rest), or its parts", "preview message, or its parts",
              "the messages made from the parts (batch)", "Foxglove /tf + /scene", "JSON (state + preview)",
              "MCAP writes (chunks apart)", "finishing chunks (zstd, CRC, records)")

    def __init__(self, scenario, output) -> None:
        super().__init__(scenario, output)
        self.times: list[list[float]] = []
        writer, finish = self.log._writer, self.log._writer._finish_chunk

        def timed_finish() -> None:
            t0 = time.perf_counter()
            finish()
            self._chunks += time.perf_counter() - t0

        writer._finish_chunk, self._chunks = timed_finish, 0.0

    def step(self, record) -> None:
        clock = time.perf_counter
        t0 = clock()
        record.solution.objectives
        t1 = clock()
        state = self._state_parts(record)
        t2 = clock()
        preview = self._preview_parts(record) if self.preview else None
        t3 = clock()
        self._pending.append((record.t, state, preview))
        self.times.append([t1 - t0, t2 - t1, t3 - t2] + [np.nan] * 5)
        self.t, self.steps = record.t, self.steps + 1
        if len(self._pending) >= BATCH:
            self._write_pending()

    def _write_pending(self) -> None:
        clock, first = time.perf_counter, len(self.times) - len(self._pending)
        for k, (t, state, preview) in enumerate(self._pending):
            self._chunks = 0.0
            t0 = clock()
            state, preview = self._state_from(state), None if preview is None else self._preview_from(preview)
            t1 = clock()
            tf, update = self.scene.encode(state, preview)
            t2 = clock()
            messages = [("/hmt/state", self._json(state)), ("/tf", tf), ("/scene", update)]
            if preview is not None:
                messages.append(("/hmt/preview", self._json(preview)))
            t3 = clock()
            self.log.write_all(t, messages)
            t4 = clock()
            if first + k < len(self.times):
                self.times[first + k][3:] = [t1 - t0, t2 - t1, t3 - t2, t4 - t3 - self._chunks, self._chunks]
        self._pending.clear()


def loop_phases(scenario, repeat: int, tmp: Path) -> dict[str, float]:
    """:class:`PhasedSink`'s phases inside the closed loop (s per step: the mean over the
    steps of each step's minimum over ``repeat`` runs after a warm-up; the batch phases over
    the steps of the full batches, the last steps being written by the sink's ``finish``)."""
    runs = []
    for k in range(repeat + 1):
        sink = PhasedSink(scenario, tmp / f"phases{k}.mcap")
        run(scenario, [Summary(scenario), sink])
        if k:
            runs.append(sink.times)
    best = np.min(np.array(runs), axis=0)
    return dict(zip(PhasedSink.PHASES, np.nanmean(best, axis=0)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenarios", nargs="*", default=["wpg04/walk_forward", "pepper/s_curve", "linear/double_integrator"])
    ap.add_argument("--repeat", type=int, default=15)
    args = ap.parse_args()
    for name in args.scenarios:
        bench(name, args.repeat)


if __name__ == "__main__":
    main()
