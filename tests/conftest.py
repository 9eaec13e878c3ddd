"""Shared test helpers: seeded random instances and a prioritized planner that builds valid plans.

The planner is deliberately independent of ``ozonav.search`` and ``ozonav.solvers`` so that the
validator and the formats are tested against code they do not share.
"""

from __future__ import annotations

import importlib.util
import os
import random
from collections import deque
from pathlib import Path

import pytest

from ozonav.grid import Grid, Instance, wall


def random_instance(rng: random.Random, *, max_side: int = 7, max_agents: int = 5,
                    blocked: float = 0.2, walls: float = 0.15) -> Instance:
    """A random grid (blocked cells, walls between free cells) and agents in one connected part."""
    width, height = rng.randint(1, max_side), rng.randint(1, max_side)
    cells = [(x, y) for y in range(height) for x in range(width)]
    blocked_cells = {c for c in cells if rng.random() < blocked}
    if len(blocked_cells) == len(cells):
        blocked_cells.discard(cells[0])
    free = [c for c in cells if c not in blocked_cells]
    wall_set = set()
    for x, y in free:
        for other in ((x + 1, y), (x, y + 1)):
            if other in free and rng.random() < walls:
                wall_set.add(wall((x, y), other))
    grid = Grid(width, height, frozenset(blocked_cells), frozenset(wall_set))
    part = max(_components(grid), key=len)
    k = rng.randint(0, min(max_agents, len(part)))
    starts, goals = rng.sample(part, k), rng.sample(part, k)
    return Instance(grid, starts, goals, name=f"random{rng.randint(0, 999)}")


def _components(grid: Grid) -> list[list]:
    seen, parts = set(), []
    for cell in grid.cells:
        if cell in seen:
            continue
        part, queue = [], deque([cell])
        seen.add(cell)
        while queue:
            c = queue.popleft()
            part.append(c)
            for n in grid.neighbours(c):
                if n not in seen:
                    seen.add(n)
                    queue.append(n)
        parts.append(sorted(part))
    return parts


def _space_time_bfs(grid, start, goal, at, moves, parked_from, last_use, horizon):
    """Shortest path avoiding reserved cells/moves; it ends where nobody passes later."""
    parents = {(start, 0): None}
    queue = deque([(start, 0)])
    while queue:
        cell, t = queue.popleft()
        if cell == goal and last_use.get(goal, -1) < t:
            path, node = [], (cell, t)
            while node is not None:
                path.append(node[0])
                node = parents[node]
            return path[::-1]
        if t == horizon:
            continue
        for nxt in [cell, *grid.neighbours(cell)]:
            state = (nxt, t + 1)
            if state in parents or nxt in at.get(t + 1, ()) or parked_from.get(nxt, horizon + 1) <= t + 1:
                continue
            if (nxt, cell, t + 1) in moves:                   # someone moves nxt -> cell: a swap
                continue
            parents[state] = (cell, t)
            queue.append(state)
    return None


def prioritized_plan(instance: Instance, *, seed: int = 0, tries: int = 30) -> list | None:
    """A valid plan by prioritized planning in random orders (seeded), or None if none found."""
    rng = random.Random(seed)
    order = list(range(instance.num_agents))
    horizon = 4 * len(instance.grid.cells) + 4 * instance.num_agents
    for attempt in range(tries):
        if attempt % 4 == 3:                                  # now and then start afresh
            rng.shuffle(order)
        at: dict[int, set] = {}
        moves: set = set()
        parked_from: dict = {}
        last_use: dict = {}
        paths: dict[int, list] = {}
        for agent in order:
            path = _space_time_bfs(instance.grid, instance.starts[agent], instance.goals[agent],
                                   at, moves, parked_from, last_use, horizon)
            if path is None:
                break
            paths[agent] = path
            for t, cell in enumerate(path):
                at.setdefault(t, set()).add(cell)
                last_use[cell] = max(last_use.get(cell, -1), t)
                if t:
                    moves.add((path[t - 1], cell, t))
            parked_from[path[-1]] = len(path) - 1
        else:
            return [paths[a] for a in range(instance.num_agents)]
        # an agent that could not be planned goes first next time
        order.remove(agent)
        order.insert(0, agent)
    return None


@pytest.fixture
def plan_for():
    """``plan_for(instance, seed=0)``: a valid plan built by prioritized planning, or None."""
    return prioritized_plan


@pytest.fixture
def make_instance():
    """``make_instance(rng, **options)``: a random instance (see :func:`random_instance`)."""
    return random_instance


def corridor():
    """Thesis Figure 4.11: agent 1 parks in the pocket (2, 0), waits, comes out the way it went in."""
    grid = Grid(5, 2, blocked={(0, 0), (1, 0), (3, 0), (4, 0)})
    inst = Instance(grid, starts=[(0, 1), (4, 1)], goals=[(4, 1), (0, 1)])
    plan = [[(0, 1), (1, 1), (2, 1), (2, 0), (2, 0), (2, 1), (3, 1), (4, 1)],
            [(4, 1), (3, 1), (3, 1), (3, 1), (2, 1), (1, 1), (0, 1)]]
    return inst, plan


@pytest.fixture(autouse=True, scope="session")
def _no_site_file(tmp_path_factory):
    """The live display reads the instructor's site file: never the real one in a test."""
    os.environ["OZONAV_SITE"] = str(tmp_path_factory.mktemp("site") / "site.json")


CHROMIUM = Path("/usr/bin/chromium")


@pytest.fixture
def lab():
    """The JupyterLab + headless Chromium harness of ``bench/display.py``, for the browser tests.

    Skips with a one-line reason when the system Chromium (or Playwright) is missing, except under
    ``OZONAV_REQUIRE_BROWSER=1`` (CI sets it), where a missing browser is a failure.
    """
    if os.environ.get("OZONAV_REQUIRE_BROWSER") == "1":
        if not CHROMIUM.exists():
            pytest.fail(f"OZONAV_REQUIRE_BROWSER=1 but {CHROMIUM} is missing (apt-get install chromium)")
        import playwright.sync_api  # noqa: F401  (required: a missing package fails, never skips)
    elif not CHROMIUM.exists():
        pytest.skip(f"no browser: {CHROMIUM} is missing (apt-get install chromium)")
    else:
        pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("ozonav_bench_display", root / "bench" / "display.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
