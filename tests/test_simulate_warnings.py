"""A closed loop says when its solves were not clean: weight ratios beyond double precision
are counted and shown, an uncertified step stops the run with exit 3."""

import json

from cli_helpers import hmt


def test_a_clean_walk_has_no_warnings():
    r = hmt("simulate", "wpg04/walk_forward", "--json")
    summary = json.loads(r.stdout)
    assert r.exit_code == 0 and summary["warnings"] == {"steps": 0, "first": []} and "warning" not in r.stderr


def test_weights_beyond_double_precision_are_said_and_an_uncertified_step_stops_the_run():
    """At N = 64 the condensed rows of the CoM velocity span ~1e19 in weight (cosh of ωT·N):
    the solves warn, and the first step without a KKT certificate ends the run."""
    r = hmt("simulate", "wpg04/walk_forward", "--set", "controller.horizon.N=64", "--json")
    summary = json.loads(r.stdout)
    assert summary["warnings"]["steps"] >= 1 and "beyond the 1e+12 that double precision resolves" in summary["warnings"]["first"][0]
    assert "warning:" in r.stderr
    if summary["status"] != "optimal":  # today: uncertified (issue 13 is to make N = 64 solve certified)
        assert r.exit_code == 3 and summary["outcome"] == "solver_failed" and "no KKT certificate" in r.stderr
