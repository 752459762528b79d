"""A closed loop says when its solves were not clean: weight ratios beyond double precision
are counted and shown, an uncertified step stops the run with exit 3."""

import json

from cli_helpers import hmt


def test_a_clean_walk_has_no_warnings():
    r = hmt("simulate", "wpg04/walk_forward", "--json")
    summary = json.loads(r.stdout)
    assert r.exit_code == 0 and summary["warnings"] == {"steps": 0, "first": []} and "warning" not in r.stderr


def test_weights_beyond_double_precision_are_said_and_an_uncertified_step_stops_the_run():
    """At N = 64 the condensed rows of the CoM velocity span ~1e19 in weight (cosh of ωT·N)
    in the CoP parametrisation (kept here; ``auto`` solves this horizon in the DCM's, where it
    is certified: test_dcm_parametrisation): the solves warn, and the first step without a
    KKT certificate ends the run."""
    r = hmt("simulate", "wpg04/walk_forward", "--set", "controller.horizon.N=64", "--set",
            "controller.model.parametrisation=cop", "--json")
    summary = json.loads(r.stdout)
    assert summary["warnings"]["steps"] >= 1 and "beyond the 1e+12 that double precision resolves" in summary["warnings"]["first"][0]
    assert "warning:" in r.stderr
    if summary["status"] != "optimal":  # today: uncertified (issue 13 is to make N = 64 solve certified)
        assert r.exit_code == 3 and summary["outcome"] == "solver_failed" and "no KKT certificate" in r.stderr


def test_an_uncertified_answer_is_solved_again_afresh(monkeypatch):
    """The reused solver's uncertified answer at one step is replaced by a fresh solver's
    certified one (said in the warnings); the walk is the undisturbed one."""
    from humoto_cli.core.hierarchy import Status
    from humoto_cli.families import load_scenario
    from humoto_cli.paths import specs_dir
    from humoto_cli.sim.loop import collect
    from humoto_cli.solvers import Solver

    s = load_scenario(specs_dir() / "wpg04" / "walk_forward.yaml")
    reference, _ = collect(s, 20)
    original, solvers = Solver.solve, []

    def flaky(self, hierarchy, **kw):
        sol = original(self, hierarchy, **kw)
        if self not in solvers:
            solvers.append(self)
        if len(solvers) == 1 and kw.get("guess") is not None and not hasattr(self, "_failed"):
            self._failed = True  # the first reused step of the first solver: pretend no certificate
            sol.status, sol.uncertified_reason = Status.UNCERTIFIED, "level 2: injected"
        return sol

    monkeypatch.setattr(Solver, "solve", flaky)
    records, status = collect(s, 20)
    assert status is Status.OPTIMAL and len(solvers) == 2  # a fresh solver took over
    retried = [r for r in records if any("solved afresh" in w for w in r.solution.warnings)]
    assert len(retried) == 1 and "level 2: injected" in retried[0].solution.warnings[-1]
    assert all(abs(a.state.cstate - b.state.cstate).max() < 1e-12 for a, b in zip(records, reference))
