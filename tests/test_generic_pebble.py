"""Pebble games of the generic count: hand-drawn games checked against a brute-force rank (tests that bite)."""

from __future__ import annotations

import numpy as np
import pytest

import mobilitylab.analysis.generic as G
from mobilitylab.analysis.generic import LamanGame, PebbleGame, generic_mobility
from mobilitylab.core.errors import MechanismError
from mobilitylab.core.model import Joint, Mechanism


def body_bar_rank(n: int, edges: list[tuple[int, int]], k: int, rng: np.random.Generator) -> int:
    """Rank of the body-bar matrix: a row ``(e_a - e_b) (x) w`` per edge, ``w`` random in ``R^k``."""
    if not edges:
        return 0
    rows = np.zeros((len(edges), n * k))
    for i, (a, b) in enumerate(edges):
        w = rng.normal(size=k)
        rows[i, a * k:(a + 1) * k] += w
        rows[i, b * k:(b + 1) * k] -= w
    return int(np.linalg.matrix_rank(rows))


def body_bar_components(n: int, edges: list[tuple[int, int]], k: int, seed: int) -> tuple[int, list[tuple[int, ...]]]:
    """Rank and rigid components (two vertices or more) at one random realisation: ``a`` and ``b`` are in one
    component when one more bar ``a b`` leaves the rank unchanged."""
    rank = body_bar_rank(n, edges, k, np.random.default_rng(seed))
    comp = {v: {v} for v in range(n)}
    for a in range(n):
        for b in range(a + 1, n):
            if body_bar_rank(n, [*edges, (a, b)], k, np.random.default_rng(seed)) == rank:
                comp[a].add(b)
                comp[b].add(a)
    return rank, sorted({tuple(sorted(c)) for c in comp.values() if len(c) > 1})


# Three rigid pairs {0, 1}, {2, 3}, {4, 5} (3 bars each, k = 3); vertex 6 hangs on {4, 5} by three bars
# directed into it before {4, 5} became rigid; vertex 7 ties {2, 3} to {0, 1}: 2 + 1 bars from 2 and 3 more
# to 0 make {0, 1, 2, 3, 7} rigid (3 x 5 - 3 = 12 bars), and {4, 5, 6} has its 6 = 3 x 3 - 3.
# The last bar's detection contracts {0, 1, 7} only ({2, 3} points into it), and {4, 5} lacks 6.
THREE_CLUSTERS = [(0, 1, 3), (2, 3, 3), (4, 6, 2), (5, 6, 1), (4, 5, 3), (0, 2, 2), (7, 2, 1), (7, 0, 3)]


def test_pebble_game_completes_every_component_after_one_absorbs_another():
    # completing {0, 1, 7} absorbs the contracted {2, 3}; the completion must still go on to {4, 5} (+ 6)
    game = PebbleGame(8, 3)
    assert [game.add_edges(u, v, c) for u, v, c in THREE_CLUSTERS] == [3, 3, 2, 1, 3, 2, 1, 3]
    assert game.accepted == 18
    assert game.components() == [[0, 1, 2, 3, 7], [4, 5, 6]]
    edges = [(u, v) for u, v, c in THREE_CLUSTERS for _ in range(c)]
    assert body_bar_components(8, edges, 3, seed=4) == (18, [(0, 1, 2, 3, 7), (4, 5, 6)])


def test_contracted_component_keeps_exactly_k_free_pebbles():
    # the docstring's triangle of double bars (k = 3): one component whose 3 free pebbles sit on its
    # representative; the two absorbed vertices hold none (3 x 3 pebbles - 6 bars = 3 in all)
    game = PebbleGame(3, k=3)
    assert [game.add_edges(u, v, 2) for u, v in ((0, 1), (1, 2), (2, 0))] == [2, 2, 2]
    assert game.components() == [[0, 1, 2]]
    r = game.find(0)
    assert game.find(1) == game.find(2) == r
    assert game.pebbles[r] == 3 and sum(game.pebbles) == 3
    assert sorted(game.pebbles) == [0, 0, 3]
    # the three clusters, completed: two components, 3 free pebbles on each representative, none elsewhere
    game = PebbleGame(8, 3)
    for u, v, c in THREE_CLUSTERS:
        game.add_edges(u, v, c)
    game.components()
    reps = {game.find(v) for v in range(8)}
    assert len(reps) == 2 and sorted(game.pebbles) == [0] * 6 + [3, 3]


def test_merging_keeps_the_representative_of_the_larger_group():
    # union by size: {0, 1} is contracted first; vertex 2 joins it by 3 bars and the merged component keeps
    # the pair's representative (the 1-vertex group, with the largest number, is the one absorbed)
    game = PebbleGame(3, k=3)
    assert game.add_edges(0, 1, 3) == 3
    r = game.find(0)
    assert game.find(1) == r and r in (0, 1)
    assert game.add_edges(2, 0, 3) == 3
    assert game.find(0) == game.find(1) == game.find(2) == r
    assert list(game.members) == [r] and sorted(game.members[r]) == [0, 1, 2]


def test_parallel_copies_take_one_more_pebble_each_and_are_covered_from_v():
    # add_edges' documented procedure (k = 3): after 1-2 twice, 2 holds one pebble. 0-2 twice: 0 holds its 3;
    # the first copy takes 2's last pebble, the second needs one more on the ends: it is fetched from 1 (the
    # edge 2 -> 1 turns to 1 -> 2), exactly one, and covers the copy from 2 again; 0 keeps all its pebbles
    game = PebbleGame(3, k=3)
    assert game.add_edges(1, 2, 2) == 2 and game.pebbles == [3, 3, 1]
    assert game.add_edges(0, 2, 2) == 2
    assert game.pebbles == [3, 2, 0]
    assert [sorted(o) for o in game.out] == [[], [2], [0, 0, 1]]
    assert game.components() == []


@pytest.mark.parametrize("n, calls, pebbles, out", [
    # 2-0 once more: 2 cannot fill up past the locked 0 (its only edge points there), so 0's own pebble
    # covers the copy, and 2 keeps its edge to 0
    (3, [(0, 1, 2), (0, 2, 1), (2, 0, 1)], [2, 1, 2], [[2], [0, 0], [0]]),
    # 2-0: 2 finds nothing past the locked 0; then 0 fetches a pebble from 1 (0 -> 1 turns to 1 -> 0), not 2's
    (4, [(0, 2, 1), (1, 0, 2), (2, 0, 1)], [1, 2, 2, 3], [[1, 2], [0], [0], []]),
    # 1-0 once more: 0 must fetch a pebble; it passes the locked 1 (first head) and takes one of 2's
    (3, [(1, 0, 1), (2, 0, 2), (1, 0, 1)], [0, 3, 2], [[1, 1, 2], [], [0]]),
])
def test_pebble_moves_by_hand_never_take_the_other_ends_pebbles(n, calls, pebbles, out):
    # k = 3; each search for the edge u v locks the other end (traced by hand through add_edges)
    game = PebbleGame(n, 3)
    assert [game.add_edges(u, v, c) for u, v, c in calls] == [c for _, _, c in calls]
    assert game.pebbles == pebbles
    assert [sorted(o) for o in game.out] == out


def test_laman_bar_at_a_vertex_of_degree_one_is_oriented_away_from_it():
    # the class docstring's shortcut: 0-1 then 0-2 are both covered by 0's pebbles (0 had degree 0, then 1)
    game = LamanGame(3)
    assert game.add_edge(0, 1) and game.add_edge(0, 2)
    assert game.pebbles == [0, 2, 2] and game.out == [[1, 2], [], []]
    assert game.components() == [[0, 1], [0, 2]]


def test_component_completion_runs_once_until_a_new_contraction():
    # _expand is done once when components() is asked for: after 2-0 twice (no new component; 0's
    # representative lends two pebbles), asking again moves no pebble back
    game = PebbleGame(3, 3)
    assert game.add_edges(0, 1, 3) == 3
    assert game.components() == [[0, 1]]
    r = game.find(0)
    assert game.add_edges(2, 0, 2) == 2
    assert game.pebbles[r] == 1 and sorted(game.out[r]) == [2, 2]
    assert game.components() == [[0, 1]]
    assert game.pebbles[r] == 1 and sorted(game.out[r]) == [2, 2] and game.pebbles[2] == 3 and game.out[2] == []


def test_laman_game_keeps_its_vertex_count():
    assert LamanGame(7).n == 7 and PebbleGame(5, 3).n == 5


def test_laman_pebble_search_fails_past_its_locked_vertex_and_succeeds_around_it():
    # one bar 0 -> 1 (covered by a pebble of 0): the only pebbles 0 can reach are 1's
    game = LamanGame(3)
    assert game.add_edge(0, 1)
    assert game.pebbles == [1, 2, 2] and game.out == [[1], [], []]
    assert game._find_pebble(0, 1) is False and game.pebbles == [1, 2, 2]      # 1 locked: nothing to take
    assert game._find_pebble(0, 2) is True                                     # 1 free: its pebble moves
    assert game.pebbles == [2, 1, 2] and game.out == [[], [0], []]


def test_laman_game_with_its_components_wiped_reports_the_dependent_bar():
    # the guard of add_edge: a triangle is rigid; with its component forgotten, a second bar 0-1 reaches the
    # pebble search, which cannot gather four pebbles, and the game says so instead of accepting it
    game = LamanGame(3)
    assert [game.add_edge(*e) for e in ((0, 1), (1, 2), (0, 2))] == [True, True, True]
    assert game.components() == [[0, 1, 2]]
    game.comps.clear()
    for c in game.comp_of:
        c.clear()
    with pytest.raises(AssertionError, match=r"^bar 0-1 outside every component is dependent$"):
        game.add_edge(0, 1)


# --------------------------------------------------------------------------- generic_mobility's own checks
def wedge() -> Mechanism:
    """Three planar sliders in a loop (no counting theorem: the exact rank mod p decides)."""
    return Mechanism([Joint("P", ("g", "w1")), Joint("P", ("w1", "w2")), Joint("P", ("w2", "g"))],
                     motion="planar")


def test_generic_mobility_rejects_an_unknown_method_with_its_name():
    with pytest.raises(MechanismError, match=r"^method must be 'auto', 'exact' or 'count', got 'fast'$"):
        generic_mobility(wedge(), method="fast")


def test_generic_mobility_passes_its_seed_to_the_random_method(monkeypatch):
    seeds = []
    real = G.modular_generic

    def spy(mechanism, *args, **kwargs):
        seeds.append(kwargs.get("seed", "not given"))
        return real(mechanism, *args, **kwargs)

    monkeypatch.setattr(G, "modular_generic", spy)
    assert generic_mobility(wedge()).mobility == 1
    assert generic_mobility(wedge(), seed=7).mobility == 1
    assert generic_mobility(wedge(), method="exact", seed=12).mobility == 1
    assert seeds == [0, 7, 12]


def test_fallback_of_the_count_is_labelled_not_exact(monkeypatch):
    monkeypatch.setattr(G, "MAX_FRONT_WORK", 10)
    g = generic_mobility(wedge())
    assert g.exact is False and g.method.startswith(G.COUNT_ONLY + " (") and "too large" in g.method
    assert (g.mobility, g.rank, g.constraints) == (0, 6, 6)     # the body count: 3 x 2 bars on 3 bodies
