"""Generic mobility by the pebble game, against brute force and the rank at random geometry."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from random_mechanisms import random_body_bar

from mobilitylab.analysis.generic import (
    PebbleGame,
    _count,
    contract_rigid_subsystems,
    generic_mobility,
)
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build, entries


def brute_force_rank(n: int, edges: list[tuple[int, int]], k: int) -> int:
    """Greedy matroid rank with the independence test |E'| <= k(|V'| - 1) on every vertex subset."""
    chosen: list[tuple[int, int]] = []
    for e in edges:
        trial = chosen + [e]
        ok = True
        for size in range(2, n + 1):
            for sub in itertools.combinations(range(n), size):
                s = set(sub)
                if sum(1 for a, b in trial if a in s and b in s) > k * (size - 1):
                    ok = False
                    break
            if not ok:
                break
        if ok:
            chosen = trial
    return len(chosen)


@settings(max_examples=60)
@given(st.integers(2, 6), st.integers(1, 3), st.data())
def test_pebble_game_matches_brute_force(n, k, data):
    edges = data.draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1))
                               .filter(lambda e: e[0] != e[1]), max_size=3 * k * n))
    game = PebbleGame(n, k)
    for a, b in edges:
        game.add_edge(a, b)
    assert game.accepted == brute_force_rank(n, edges, k)


@pytest.mark.parametrize("motion", ["spatial", "planar"])
@pytest.mark.parametrize("seed", range(12))
def test_generic_equals_rank_at_random_geometry(motion, seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9))
    m = random_body_bar(rng, n, extra=int(rng.integers(0, 2 * n)), motion=motion)
    assert generic_mobility(m).mobility == instantaneous_mobility(m).mobility


@pytest.mark.parametrize("seed", range(8))
def test_generic_does_not_depend_on_the_fixed_body(seed):
    rng = np.random.default_rng(100 + seed)
    m = random_body_bar(rng, 7, extra=6)
    values = {generic_mobility(m.with_ground(b)).mobility for b in m.bodies}
    assert len(values) == 1


def test_rigid_subsystem_of_the_book_example():
    g = generic_mobility(build("two systems sharing the fixed body"))
    assert g.mobility == 1 and g.rigid_subsystems == [["0", "a", "b", "c"]]
    assert g.immobile == ["0", "a", "b", "c"]
    c = contract_rigid_subsystems(build("two systems sharing the fixed body"))
    assert (c.n, c.m, c.mobility) == (4, 4, 1)


@pytest.mark.parametrize("seed", range(6))
def test_contraction_reproduces_generic(seed):
    rng = np.random.default_rng(200 + seed)
    m = random_body_bar(rng, 8, extra=int(rng.integers(0, 10)), motion="planar")
    assert contract_rigid_subsystems(m).mobility == generic_mobility(m).mobility


def test_generic_ignores_geometry():
    no_geometry = Mechanism([Joint("R", (f"b{i}", f"b{(i + 1) % 7}")) for i in range(7)])
    assert generic_mobility(no_geometry).mobility == 1


def test_planar_grid_of_pins_matches_rank_at_random_points():
    # bodies on a grid, neighbours pinned at random points: overconstrained, and the
    # pebble game must find exactly the redundancy that the rank finds
    rng = np.random.default_rng(11)
    N = 8
    def name(i, j):
        return f"n{i}_{j}"

    joints = []
    for i in range(N):
        for j in range(N):
            for di, dj in ((1, 0), (0, 1)):
                if i + di < N and j + dj < N:
                    joints.append(Joint("R", (name(i, j), name(i + di, j + dj)), point=rng.normal(size=2)))
    m = Mechanism(joints, motion="planar")
    g = generic_mobility(m)
    r = instantaneous_mobility(m, self_stress=False)
    assert g.redundant > 0
    assert g.mobility == r.mobility


# --------------------------------------------------------------------------- issue 11: exact for every joint type
from mobilitylab.analysis.generic import (  # noqa: E402
    COUNT_ONLY,
    METHOD_LAMAN,
    METHOD_MOLECULAR,
    METHOD_TAY,
    PRIME,
    counting_theorem,
    modular_generic,
)
from mobilitylab.core.io import mechanism_from_dict  # noqa: E402

WEDGE = {"motion": "planar", "ground": "g", "joints": [
    {"type": "P", "bodies": ["g", "w1"], "axis": [1, 0]},
    {"type": "P", "bodies": ["w1", "w2"], "axis": [0.866, 0.5]},
    {"type": "P", "bodies": ["w2", "g"], "axis": [0, 1]}]}
SHARED_PIN = {"motion": "planar", "ground": "A", "joints": [
    {"type": "R", "bodies": ["B", "A", "C"], "point": [0, 0]},
    {"type": "R", "bodies": ["A", "C"], "point": [1, 0]}]}


def double_banana(seed: int = 1) -> Mechanism:
    """Two triangular bipyramids sharing both apexes; every bar a body, one ball pin per vertex."""
    rng = np.random.default_rng(seed)
    edges = []
    for eq in (["a1", "a2", "a3"], ["b1", "b2", "b3"]):
        edges += [(eq[i], eq[(i + 1) % 3]) for i in range(3)]
        edges += [(x, "N") for x in eq] + [(x, "S") for x in eq]
    vertices = sorted({v for e in edges for v in e})
    joints = [Joint("S", tuple(a + b for a, b in edges if v in (a, b)), point=rng.normal(size=3).tolist(), name=v)
              for v in vertices]
    return Mechanism(joints, ground="a1a2")


def test_wedge_of_three_planar_sliders_moves():
    m = mechanism_from_dict(WEDGE)
    g = generic_mobility(m)
    assert g.mobility == 1 == instantaneous_mobility(m).mobility
    assert g.rigid_subsystems == [] and g.method.startswith("exact rank mod p")
    assert generic_mobility(m, method="count").mobility == 0       # what the count said


def test_body_spinning_on_a_shared_pin():
    m = mechanism_from_dict(SHARED_PIN)
    g = generic_mobility(m)
    assert g.mobility == 1 and g.rigid_subsystems == [["A", "C"]] and g.immobile == ["A", "C"]
    assert counting_theorem(m) == METHOD_LAMAN                      # a theorem now (tests/test_generic_laman.py)
    e = modular_generic(m)
    assert (e.mobility, e.rigid_subsystems, e.immobile) == (1, [["A", "C"]], ["A", "C"])


def test_double_banana_flexes():
    m = double_banana()
    assert m.n == 18                                         # 18 bars as bodies
    g = generic_mobility(m)
    assert g.mobility == 19 == instantaneous_mobility(m).mobility  # 18 idle spins of the bars + 1 flex
    assert generic_mobility(m, method="count").mobility == 18


SPATIAL_TYPES = ["R", "P", "H", "C", "U", "S", "E"]


def _random_joint(kind: str, a: str, b: str, rng: np.random.Generator) -> Joint:
    v = lambda: rng.normal(size=3).tolist()  # noqa: E731
    geometry = {"R": dict(point=v(), axis=v()), "P": dict(axis=v()),
                "H": dict(point=v(), axis=v(), pitch=float(rng.normal())), "C": dict(point=v(), axis=v()),
                "U": dict(point=v(), axes=[v(), v()]), "S": dict(point=v()), "E": dict(normal=v())}[kind]
    return Joint(kind, (a, b), **geometry)


def _single_loops() -> list[tuple[str, ...]]:
    def canon(seq):
        k = len(seq)
        return min(tuple(s[i:] + s[:i]) for s in (seq, seq[::-1]) for i in range(k))
    return sorted({canon(list(s)) for k in (3, 4) for s in itertools.product(SPATIAL_TYPES, repeat=k)})


def test_every_single_loop_of_three_or_four_spatial_joints():
    loops = _single_loops()
    assert len(loops) == 490
    rng = np.random.default_rng(0)
    counted_wrong = []
    for kinds in loops:
        k = len(kinds)
        m = Mechanism([_random_joint(kinds[i], f"b{i}", f"b{(i + 1) % k}", rng) for i in range(k)])
        truth = instantaneous_mobility(m).mobility          # random geometry: the generic value
        assert generic_mobility(m).mobility == truth, kinds
        if generic_mobility(m, method="count").mobility != truth:
            counted_wrong.append("".join(kinds))
    assert len(counted_wrong) == 16 and all("P" in w for w in counted_wrong)   # the issue's 16


@pytest.mark.parametrize("name", sorted(entries()))
def test_generic_never_exceeds_the_rank_mobility(name):
    m = entries()[name].builder()
    g = generic_mobility(m)
    assert g.exact
    if m.has_geometry and m.n < 300:
        assert g.mobility <= instantaneous_mobility(m).mobility
    if counting_theorem(m) is not None and m.n < 300:       # the count is a theorem here: both agree
        assert modular_generic(m).mobility == g.mobility, name


@pytest.mark.parametrize("seed", range(6))
def test_pebble_theorem_cases_agree_with_the_exact_rank(seed):
    rng = np.random.default_rng(300 + seed)
    m = random_body_bar(rng, 7, extra=int(rng.integers(1, 8)))
    assert counting_theorem(m) == METHOD_TAY
    e = modular_generic(m, seed=seed)
    g = generic_mobility(m)
    assert e.mobility == g.mobility and e.rigid_subsystems == g.rigid_subsystems


def test_methods_are_named_and_bounded():
    assert generic_mobility(build("Bennett linkage")).method == METHOD_MOLECULAR
    g = generic_mobility(build("Stewart platform (SPS legs)"))
    assert g.method.startswith("exact rank mod p at random realisations (Schwartz-Zippel, error <= ")
    assert 0 < g.error_bound < 1e-15 and PRIME == 2 ** 50 - 27
    assert "lower bound" in COUNT_ONLY


def test_too_large_for_the_exact_rank_falls_back_with_an_honest_label(monkeypatch):
    import mobilitylab.analysis.generic as G
    monkeypatch.setattr(G, "MAX_FRONT_WORK", 10)
    g = generic_mobility(mechanism_from_dict(WEDGE))
    assert not g.exact and g.method.startswith(COUNT_ONLY) and "too large" in g.method
    with pytest.raises(MechanismError, match="too large"):
        generic_mobility(mechanism_from_dict(WEDGE), method="exact")


def test_helical_keeps_its_pitch_and_universal_its_meeting_axes():
    # H-H-H-H loop and U-U loops: the exact rank equals the rank at random float geometry
    rng = np.random.default_rng(5)
    for kinds in (("H", "H", "H", "H"), ("U", "U", "S"), ("C", "U", "P")):
        m = Mechanism([_random_joint(kinds[i], f"b{i}", f"b{(i + 1) % len(kinds)}", rng)
                       for i in range(len(kinds))])
        assert modular_generic(m).mobility == instantaneous_mobility(m).mobility


@pytest.mark.parametrize("data, generic, idle", [(WEDGE, 1, 0), (SHARED_PIN, 1, 1)])
def test_issue_reproducers_through_the_command_line(tmp_path, data, generic, idle):
    import json
    import subprocess
    import sys

    path = tmp_path / "m.json"
    path.write_text(json.dumps(data))
    proc = subprocess.run([sys.executable, "-m", "mobilitylab", "analyze", str(path), "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert (out["generic"], out["instantaneous"], out["idle"]) == (generic, 1, idle)
    if data is SHARED_PIN:
        assert out["generic_method"] == METHOD_LAMAN
    else:
        assert out["generic_method"].startswith("exact rank mod p at random realisations")
    assert out["rigid_subsystems"] == ([] if data is WEDGE else [["A", "C"]])


@settings(max_examples=60)
@given(st.integers(2, 6), st.integers(1, 4), st.data())
def test_bulk_copies_equal_one_by_one(n, k, data):
    # add_edges(u, v, c) is add_edge c times, stopping at the first rejection: same rank, same components
    batches = data.draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1), st.integers(1, k + 1))
                                 .filter(lambda e: e[0] != e[1]), max_size=2 * n))
    bulk, single = PebbleGame(n, k), PebbleGame(n, k)
    for a, b, c in batches:
        got = bulk.add_edges(a, b, c)
        want = 0
        while want < c and single.add_edge(a, b):
            want += 1
        assert got == want
    assert bulk.accepted == single.accepted == brute_force_rank(n, [(a, b) for a, b, c in batches
                                                                   for _ in range(c)], k)
    assert bulk.components() == single.components()


@settings(max_examples=60)
@given(st.integers(2, 6), st.integers(1, 3), st.data())
def test_pebble_game_components_match_brute_force(n, k, data):
    # two vertices lie in one rigid component exactly when one more edge between them is dependent
    edges = data.draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1))
                               .filter(lambda e: e[0] != e[1]), max_size=3 * k * n))
    game = PebbleGame(n, k)
    for a, b in edges:
        game.add_edge(a, b)
    rank = brute_force_rank(n, edges, k)
    where = {v: i for i, c in enumerate(game.components()) for v in c}
    for x, y in itertools.combinations(range(n), 2):
        together = x in where and where.get(x) == where.get(y)
        assert together == (brute_force_rank(n, edges + [(x, y)], k) == rank), (x, y)


def _random_spr_grid(N: int, seed: int) -> Mechanism:
    rng = np.random.default_rng(seed)
    name = lambda i, j: f"b{i}_{j}"  # noqa: E731
    pairs = ([((i, j), (i + 1, j)) for i in range(N - 1) for j in range(N)]
             + [((i, j), (i, j + 1)) for i in range(N) for j in range(N - 1)])
    kinds = rng.choice(["S", "P", "R"], size=len(pairs), p=[0.4, 0.3, 0.3])
    return Mechanism([Joint(str(k), (name(*a), name(*b))) for (a, b), k in zip(pairs, kinds)], ground=name(0, 0))


@pytest.mark.parametrize("seed", range(3))
def test_carried_rows_reduced_or_not_give_one_answer(monkeypatch, seed):
    # an overconstrained S/P/R grid: dependent rows pile up in the front; reducing them to a basis at
    # once (slack 0), late (0.5) or never (100) must not change the exact rank or the rigid subsystems
    import mobilitylab.analysis.generic as G
    m = _random_spr_grid(6, seed)
    calls = []
    real = G._gauss_jordan
    monkeypatch.setattr(G, "_gauss_jordan", lambda M, ncols, **kw: calls.append(ncols) or real(M, ncols, **kw))
    answers = []
    for slack in (0.0, 0.5, 100.0):
        monkeypatch.setattr(G, "ROW_SLACK", slack)
        calls.clear()
        g = G.modular_generic(m, seed=seed)
        answers.append((g.mobility, g.rank, g.rigid_subsystems))
        reductions = sum(1 for c in calls if c > m.D)
        assert (reductions > 0) == (slack == 0.0)
    assert answers[0] == answers[1] == answers[2]
    assert answers[0][1] < sum(p.constraints for p in m.pairs)          # it is overconstrained


def _two_triangles(link: list[Joint]) -> Mechanism:
    """Two planar triangles of pinned bodies (each rigid: 3 bodies, 3 pins, 3 * 2 - 3 * 2 = 0),
    ``g a b`` (with the fixed body) and ``c d e``, joined by the joints ``link``."""
    pin = lambda a, b: Joint("R", (a, b), point=[0.0, 0.0])  # noqa: E731
    return Mechanism([pin("g", "a"), pin("a", "b"), pin("b", "g"), pin("c", "d"), pin("d", "e"), pin("e", "c"),
                      *link], motion="planar", ground="g")


def test_contraction_keeps_two_rigid_subsystems_apart():
    # the triangle c d e turns about the pin a-c: two merged bodies, one pin between them (by hand:
    # n = 2, m = 1, sum f = 1, F = 3 (2 - 1 - 1) + 1 = 1)
    m = _two_triangles([Joint("R", ("a", "c"), point=[0.0, 0.0])])
    c = contract_rigid_subsystems(m)
    assert (c.n, c.m, c.sum_f, c.mobility) == (2, 1, 1, 1)
    assert c.merged == [["g", "a", "b"], ["c", "d", "e"]]


def test_contraction_counts_a_joint_without_constraints_as_none():
    # a free joint (the three planar twists: no constraint) next to a pin between the two triangles:
    # the pair carries 0 + 2 constraints, one freedom (by hand: n = 2, m = 1, sum f = 1, F = 1)
    free = Joint("twists", ("a", "c"), twists=[[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    m = _two_triangles([free, Joint("R", ("b", "d"), point=[0.0, 0.0])])
    assert [p.constraints for p in m.pairs][6:] == [0, 2]
    c = contract_rigid_subsystems(m)
    assert (c.n, c.m, c.sum_f, c.mobility) == (2, 1, 1, 1)
    counted = _count(m)                       # the body count adds no bar for the free joint
    assert (counted.mobility, counted.rank, counted.constraints) == (1, 14, 14)
    alone = contract_rigid_subsystems(_two_triangles([free]))     # the free joint alone: 3 freedoms
    assert (alone.n, alone.m, alone.sum_f, alone.mobility) == (2, 1, 3, 3)


@pytest.mark.parametrize("n, k, edges, rank, components", [
    # {0, 2, 3} carries 4 = 2 (3 - 1) edges (3-2 twice): tight; no other set is (by hand)
    (6, 2, [(4, 1), (0, 3), (3, 2), (1, 3), (2, 0), (0, 5), (3, 2), (0, 4), (5, 4)], 9, [[0, 2, 3]]),
    # 10 = 2 (6 - 1) independent edges: the whole graph is one component, found from a contracted part
    (6, 2, [(4, 3), (4, 3), (4, 0), (1, 5), (5, 3), (4, 2), (1, 0), (1, 5), (0, 3), (5, 4), (0, 5), (4, 2),
            (4, 2), (2, 3), (3, 4), (2, 4), (3, 4), (2, 1)], 10, [[0, 1, 2, 3, 4, 5]]),
    # two components to complete, {0, 1, 2, 3} (6 = 2 (4 - 1) edges) and {4, 5, 6} (4 = 2 (3 - 1)): the
    # completion of the first absorbs a contracted vertex, and the second must still be completed after it
    (7, 2, [(3, 2), (5, 6), (0, 2), (2, 1), (0, 2), (3, 1), (5, 4), (4, 6), (1, 3), (6, 5)], 10,
     [[0, 1, 2, 3], [4, 5, 6]]),
])
def test_pebble_game_completes_its_contracted_components(n, k, edges, rank, components):
    # the completion of contracted components (PebbleGame._expand) on two games it must grow
    game = PebbleGame(n, k)
    for a, b in edges:
        game.add_edge(a, b)
    assert game.accepted == brute_force_rank(n, edges, k) == rank
    assert game.components() == components


def test_pebble_game_components_asked_for_between_edges():
    # components() completes the contracted components; asked for after edges 5, 9 and 10, the game must
    # still grow them later: the 12 edges are 2 (7 - 1) independent ones, so the end is one component
    edges = [(5, 1), (1, 5), (3, 4), (3, 2), (3, 1), (2, 6), (0, 5), (2, 0), (2, 4), (3, 6), (5, 0), (3, 2)]
    game = PebbleGame(7, 2)
    seen = {}
    for i, (a, b) in enumerate(edges, 1):
        game.add_edge(a, b)
        if i in (5, 9, 10, 12):
            assert game.accepted == brute_force_rank(7, edges[:i], 2) == i
            seen[i] = game.components()
    assert seen == {5: [[1, 5]], 9: [[1, 5]], 10: [[1, 5]], 12: [list(range(7))]}


def test_front_work_of_the_wedge_by_hand_and_both_sides_of_its_limit(monkeypatch):
    # wedge, bodies w1 w2 eliminated in turn (D = 3): the first front spans both bodies (6 columns, 6 rows:
    # 3 * 36 multiply-adds, 36 numbers), the second one body (3 * 9): 135 multiply-adds in all
    import mobilitylab.analysis.generic as G
    m = mechanism_from_dict(WEDGE)
    assert G._front_work(m, ["w1", "w2"]) == (135.0, 36) == G._front_work(m, ["w2", "w1"])
    monkeypatch.setattr(G, "MAX_FRONT_WORK", 135)                   # at the limit: the exact rank
    assert generic_mobility(m).exact
    monkeypatch.setattr(G, "MAX_FRONT_WORK", 134)                   # just below it: the labelled count
    assert not generic_mobility(m).exact


@pytest.mark.parametrize("kinds, mobility", [
    # planar loops with slots (f = 2): Grübler by hand, no redundancy: 3 (k - 1) - sum(3 - f)
    (("slot", "R", "R"), 1), (("slot", "slot", "R"), 2), (("slot", "P", "R", "R"), 2), (("slot", "slot", "slot"), 3)])
def test_planar_slots_in_the_exact_rank(kinds, mobility):
    rng = np.random.default_rng(7)
    v = lambda: rng.normal(size=2).tolist()  # noqa: E731
    geometry = {"R": lambda: dict(point=v()), "P": lambda: dict(axis=v()), "slot": lambda: dict(point=v(), axis=v())}
    k = len(kinds)
    m = Mechanism([Joint(kinds[i], (f"b{i}", f"b{(i + 1) % k}"), **geometry[kinds[i]]()) for i in range(k)],
                  motion="planar")
    g = modular_generic(m)
    assert g.mobility == mobility == instantaneous_mobility(m).mobility       # random geometry: generic
    assert g.rank == 3 * (k - 1) - mobility
    assert g.rigid_subsystems == [] and g.immobile == ["b0"]                   # every joint of the loop moves


def test_error_bound_of_a_lines_joint_by_hand():
    # two bodies, one joint of two constraint lines: F = 6 - 2 = 4; the system has R = 2 rows (one per
    # line, not D = 6), n = 2 bodies, both draws of full rank: (2R/p)^2 + n^2/2 ((2(R + D)/p)^2 + 1/p^2)
    # = (16 + 2 (256 + 1)) / p^2 = 530 / p^2
    m = Mechanism([Joint("lines", ("a", "b"), lines=[[[0, 0, 0], [1, 0, 0]], [[0, 1, 0], [0, 0, 1]]])])
    g = modular_generic(m)
    assert g.mobility == 4 and g.rank == 2
    assert g.error_bound * PRIME ** 2 == pytest.approx(530, rel=1e-12)


def test_unknown_method_is_refused_by_name_and_the_fallback_says_not_exact(monkeypatch):
    m = mechanism_from_dict(WEDGE)
    with pytest.raises(MechanismError) as err:
        generic_mobility(m, method="fast")
    assert str(err.value) == "method must be 'auto', 'exact' or 'count', got 'fast'"
    import mobilitylab.analysis.generic as G
    monkeypatch.setattr(G, "MAX_FRONT_WORK", 10)
    g = generic_mobility(m)
    assert g.exact is False and g.mobility == 0 and g.method.startswith(f"{COUNT_ONLY} (the exact generic rank")
    assert generic_mobility(m, method="count").exact is False     # no theorem covers sliders
