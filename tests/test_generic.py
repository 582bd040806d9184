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
    contract_rigid_subsystems,
    generic_mobility,
)
from mobilitylab.analysis.instantaneous import instantaneous_mobility
from mobilitylab.core.model import Joint, Mechanism
from mobilitylab.mechanisms.catalogue import build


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


@settings(max_examples=60, deadline=None)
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
    name = lambda i, j: f"n{i}_{j}"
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
