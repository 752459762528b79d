"""A sweep spec expanded into its runs: the Cartesian product of the parameters' values
(the first parameter varies slowest), times the Monte-Carlo samples.  Each run carries its
table values (one per parameter or sampled key, as written in the spec), its seed and the
``--set`` overrides that reproduce it with ``hmt simulate``."""

from __future__ import annotations

import itertools
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..spec.yaml_loader import Document
from .spec import Linspace, Logspace, SweepSpec, scenario_source


@dataclass(frozen=True)
class Combination:
    index: int
    values: dict  # key (as written in the spec) -> value, the parameters then the sampled keys
    seed: int | None  # the sample's seed (None without samples)
    overrides: tuple[str, ...]  # `--set` overrides of the run


@dataclass(frozen=True)
class Plan:
    name: str
    source: str  # the scenario as the workers load it (shipped name or absolute path)
    fixed: tuple[str, ...]  # the overrides of every run (the spec's `set`)
    parameters: tuple[str, ...]  # the swept keys, in the spec's order
    sampled: tuple[str, ...]  # the keys drawn per sample
    metrics: tuple[str, ...]
    runs: tuple[Combination, ...]

    def identity(self, row: dict) -> tuple:
        """What makes two runs the same (``--resume`` skips a run already in the table): the
        values of a row of the table, or of a combination's ``values`` with its ``seed``."""
        return tuple(row[k] for k in self.parameters + self.sampled) + (row["seed"],)

    def key(self, combination: Combination) -> tuple:
        """The identity of one of the plan's combinations."""
        return self.identity({**combination.values, "seed": combination.seed})


def values(spec_values) -> list:
    """The values of one parameter: its list, or its linspace / logspace (floats)."""
    if isinstance(spec_values, Linspace):
        a, b, n = spec_values.linspace
        return np.linspace(a, b, int(n)).tolist()
    if isinstance(spec_values, Logspace):
        a, b, n = spec_values.logspace
        return np.geomspace(a, b, int(n)).tolist()
    return list(spec_values)


def yaml_value(value) -> str:
    """``value`` as ``--set`` text that reads back as the same value."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return ".nan" if math.isnan(value) else (".inf" if value > 0 else "-.inf")
    if isinstance(value, (int, float)):
        return repr(value)
    return json.dumps(value)  # a quoted string, a list or a mapping in JSON, which is YAML too


def _controller(value: str, base: Path) -> str:
    """A controller value names a file relative to the sweep spec (made absolute) or a shipped one."""
    here = base / value
    return str(here.resolve()) if here.is_file() else value


def samples(spec: SweepSpec) -> list[tuple[int, dict]]:
    """``(seed, {key: value})`` of every sample: sample i's values come from its own seed."""
    if spec.samples is None:
        return [(None, {})]
    out = []
    for child in np.random.SeedSequence(spec.samples.seed).spawn(spec.samples.count):
        seed = int(child.generate_state(1)[0])
        rng = np.random.default_rng(seed)
        drawn = {}
        for key, dist in spec.samples.distributions.items():
            if dist.normal is not None:
                drawn[key] = float(rng.normal(dist.normal.mean, dist.normal.std))
            else:
                drawn[key] = float(rng.uniform(dist.uniform.low, dist.uniform.high))
        out.append((seed, drawn))
    return out


def plan(spec: SweepSpec, doc: Document) -> Plan:
    base = Path(doc.source).resolve().parent
    keys = list(spec.parameters)
    grids = [values(spec.parameters[k]) for k in keys]
    seed_key = spec.samples.seed_key if spec.samples else None
    fixed = [f"{k}={yaml_value(v)}" for k, v in spec.set_.items()]
    runs = []
    for combo in itertools.product(*grids):
        for seed, drawn in samples(spec):
            row = {**dict(zip(keys, combo)), **drawn}
            sets = [f"{k}={yaml_value(_controller(v, base) if k == 'controller' and isinstance(v, str) else v)}" for k, v in row.items()]
            if seed_key is not None:
                sets.append(f"{seed_key}={seed}")
            runs.append(Combination(len(runs), row, seed, tuple(fixed + sets)))
    sampled = tuple(spec.samples.distributions) if spec.samples else ()
    return Plan(spec.name or Path(doc.source).stem, scenario_source(spec, doc), tuple(fixed), tuple(keys), sampled,
                tuple(spec.metrics), tuple(runs))


def check_first(plan: Plan, doc: Document) -> None:
    """Load the scenario with the first run's overrides, so that a key the scenario does not
    have or a value it refuses stops the sweep before it starts, located in the sweep spec
    (the errors of later runs are recorded in their rows)."""
    from ..errors import SpecError
    from ..families import load_scenario
    from ..paths import resolve_spec

    if not plan.runs:
        return
    first = plan.runs[0]
    try:
        load_scenario(resolve_spec(plan.source) or plan.source, list(first.overrides))
    except SpecError as exc:
        raise SpecError([_relocated(d, plan, doc) for d in exc.diagnostics]) from None


def _relocated(diagnostic, plan: Plan, doc: Document):
    """An error that the first run's override of a key caused (at the override, or at a part
    of the document the override created) moved to that key in the sweep spec."""
    from ..errors import Diagnostic
    from ..spec.yaml_loader import format_path

    first = plan.runs[0]
    for text in first.overrides:
        key = text.partition("=")[0]
        head, _, rest = key.partition(".")
        inside = rest if head in ("controller", "robot") and rest else key
        parts = [int(p) if p.lstrip("-").isdigit() else p for p in inside.split(".")]
        created = diagnostic.path and any(format_path(parts[:n]) == diagnostic.path for n in range(1, len(parts) + 1))
        if getattr(diagnostic.mark, "source", None) == f"--set {text}" or created:
            path = (("parameters", key) if key in plan.parameters else ("samples", "distributions", key) if key in plan.sampled
                    else ("set", key) if text in plan.fixed else ("samples", "seed_key"))
            value = first.values.get(key, first.seed if path[-1] == "seed_key" else text.partition("=")[2])
            return Diagnostic(doc.mark(path), diagnostic.path, f"with {key} = {value!r}: {diagnostic.message}")
    return diagnostic
