"""Property tests: every backend's lexicographic answer equals an independent reference.

300 random hierarchies (1-30 variables, 2-5 levels, equalities, one- and two-sided
inequalities, simple bounds on subsets, infeasible levels, low-rank and repeated rows, weights
1e-2..1e2; see random_hierarchies.py).  Objectives are compared level by level in
lexicographic order (tests/reference.py: lexicographic_mismatch) within 1e-6 + 1e-5 |f|.

The reference is a cascade with the violations of solved levels pinned as variables
(reference B), in the full decision space, by PIQP (Clarabel where PIQP fails).  Its
trustworthiness is itself tested: on nearly all instances it agrees with a second
formulation (reference A: widened row bounds, Clarabel), and it fails on very few.
"""

import pytest

from humoto_cli.solvers import BACKEND_NAMES, Solver
from random_hierarchies import random_hierarchy
from reference import lexicographic_mismatch
from reference_cache import reference_a, reference_b

SEEDS = range(300)
_solvers = {}


def solver(backend: str) -> Solver:
    """One solver per backend for the whole session: workspaces are reused across
    problems of different sizes, as they are across MPC steps."""
    if backend not in _solvers:
        _solvers[backend] = Solver("lexicographic", backend)
    return _solvers[backend]


@pytest.mark.parametrize("seed", SEEDS)
def test_every_backend_matches_the_reference(seed):
    h = random_hierarchy(seed)
    ref = reference_b(seed)
    answers = {}
    for backend in BACKEND_NAMES:
        s = solver(backend).solve(h)
        assert s.status.value == "optimal", (backend, s.message)
        answers[backend] = s.objectives
        if ref is not None:
            assert lexicographic_mismatch(s.objectives, list(ref)) is None, (backend, lexicographic_mismatch(s.objectives, list(ref)))
    # the backends are independent QP codes: they must agree with each other too
    first = answers["daqp"]
    for backend, f in answers.items():
        assert lexicographic_mismatch(f, first) is None, (backend, lexicographic_mismatch(f, first))


def test_the_reference_is_trustworthy():
    """Reference B solves nearly every instance and agrees with reference A on nearly all
    of those (A widens pinned rows by delta, which lets lower levels gain a little: where the
    two disagree, the hmt backends agree with B, see the note of issue 2)."""
    solved = [s for s in SEEDS if reference_b(s) is not None]
    assert len(solved) >= 0.98 * len(SEEDS)
    both = [s for s in solved if reference_a(s) is not None]
    agree = [s for s in both if lexicographic_mismatch(list(reference_a(s)), list(reference_b(s))) is None]
    assert len(agree) >= 0.97 * len(both), sorted(set(both) - set(agree))


def test_each_generator_feature_occurs():
    """The generator really produces the hard cases the property is about."""
    from random_hierarchies import KINDS

    names = " ".join(e.task.name for s in SEEDS for e in random_hierarchy(s).tasks())
    for kind in KINDS:
        assert names.count(kind) >= 30, kind
    sizes = {random_hierarchy(s).n for s in SEEDS}
    assert min(sizes) == 1 and max(sizes) == 30
    assert {len(random_hierarchy(s).levels) for s in SEEDS} == {2, 3, 4, 5}
