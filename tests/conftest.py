"""Shared test helpers: seeded random instances and a prioritized planner that builds valid plans.

The planner is deliberately independent of ``ozonav.search`` and ``ozonav.solvers`` so that the
validator and the formats are tested against code they do not share.
"""

from __future__ import annotations

import importlib.util
import os
import random
import subprocess
import sys
from collections import deque
from pathlib import Path

import pytest

from ozonav.grid import Grid, Instance, wall


def grid_from(rows: str) -> Grid:
    """A tiny literal map: '.' free, '#' blocked; rows top to bottom, separated by spaces."""
    lines = rows.split()
    return Grid(len(lines[0]), len(lines),
                blocked={(x, y) for y, line in enumerate(lines) for x, ch in enumerate(line) if ch == "#"})


def random_grid(rng: random.Random, width: int, height: int, *, blocked: float = 0.2,
                walls: float = 0.15) -> Grid:
    """A random grid: each cell blocked with probability ``blocked`` (never all of them), each side
    between two free cells walled with probability ``walls``; rows top to bottom, right before down."""
    cells = [(x, y) for y in range(height) for x in range(width)]
    blocked_cells = {c for c in cells if rng.random() < blocked}
    if len(blocked_cells) == len(cells):
        blocked_cells.discard(cells[0])
    free = [c for c in cells if c not in blocked_cells]
    free_set = set(free)
    wall_set = set()
    for x, y in free:
        for other in ((x + 1, y), (x, y + 1)):
            if other in free_set and rng.random() < walls:
                wall_set.add(wall((x, y), other))
    return Grid(width, height, frozenset(blocked_cells), frozenset(wall_set))


def _draw(rng: random.Random, value: int | tuple[int, int], most: int | None = None) -> int:
    """``value`` itself, or a uniform draw from the inclusive range ``(low, high)`` capped at ``most``."""
    if isinstance(value, int):
        return value
    low, high = value
    return rng.randint(low, high if most is None else min(high, most))


def random_instance(rng: random.Random | int, *, max_side: int = 7, max_agents: int = 5,
                    width: int | tuple[int, int] | None = None, height: int | tuple[int, int] | None = None,
                    agents: int | tuple[int, int] | None = None, blocked: float = 0.2, walls: float = 0.15,
                    one_part: bool = True, name: str | None = None) -> Instance:
    """The one random-instance generator of the suite: a :func:`random_grid` and agents on it.

    ``rng`` is a ``random.Random`` or a seed (then the name is ``random-SEED``). Width and height
    default to ``1..max_side``, the agent count to ``0..max_agents``; each may be a number (nothing
    drawn) or an inclusive range. Starts and goals lie in the largest connected part of the map
    (``one_part``) or anywhere free (so some goals cannot be reached); a grid whose part is too
    small for the least agent count is drawn again.
    """
    if isinstance(rng, int):
        rng, name = random.Random(rng), name or f"random-{rng}"
    width = (1, max_side) if width is None else width
    height = (1, max_side) if height is None else height
    agents = (0, max_agents) if agents is None else agents
    least = agents if isinstance(agents, int) else agents[0]
    while True:
        grid = random_grid(rng, _draw(rng, width), _draw(rng, height), blocked=blocked, walls=walls)
        part = max(_components(grid), key=len) if one_part else sorted(grid.cells)
        if len(part) >= least:
            break
    k = _draw(rng, agents, len(part))
    starts, goals = rng.sample(part, k), rng.sample(part, k)
    return Instance(grid, starts, goals, name=name or f"random{rng.randint(0, 999)}")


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


def lower_bound(instance: Instance) -> int | None:
    """No plan's sum of costs is below the sum of the agents' start-goal distances (breadth-first
    search here, sharing no code with ``ozonav.search``); ``None`` when some goal cannot be reached."""
    total = 0
    for start, goal in zip(instance.starts, instance.goals):
        dist, queue = {start: 0}, deque([start])
        while queue and goal not in dist:
            cell = queue.popleft()
            for n in instance.grid.neighbours(cell):
                if n not in dist:
                    dist[n] = dist[cell] + 1
                    queue.append(n)
        if goal not in dist:
            return None
        total += dist[goal]
    return total


def optimal_by_bound(instance: Instance, result) -> bool:
    """``result`` holds a valid plan whose sum of costs is :func:`lower_bound`: optimal, proven
    without a search (an exhaustive reference is needed only for the plans above the bound)."""
    from ozonav.validate import is_valid
    return (result.plan is not None and result.sum_of_costs == lower_bound(instance)
            and is_valid(instance, result.plan))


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


HASH_SEEDS = ("0", "12345")


def instance_source(instance: Instance) -> str:
    """Python text that rebuilds ``instance`` in another interpreter (names Grid, Instance, wall)."""
    grid = instance.grid
    walls = sorted(tuple(sorted(w)) for w in grid.walls)
    return (f"Instance(Grid({grid.width}, {grid.height}, blocked={sorted(grid.blocked)!r}, "
            f"walls=[wall(*w) for w in {walls!r}]), starts={list(instance.starts)!r}, "
            f"goals={list(instance.goals)!r})")


def under_two_hash_seeds(code: str, *, timeout: float = 120) -> str:
    """What ``python -c code`` prints, run under PYTHONHASHSEED 0 and 12345 at once (asserted equal).

    Two runs in one process share one hash seed, so set and dict-of-tuple orders agree between
    them; only fresh interpreters with different hash seeds catch an order that leaks into a result.
    """
    code = "from ozonav.grid import Grid, Instance, wall\n" + code
    runs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env={**os.environ, "PYTHONHASHSEED": seed}) for seed in HASH_SEEDS]
    outs = []
    for run in runs:
        out, err = run.communicate(timeout=timeout)
        assert run.returncode == 0, err
        outs.append(out)
    assert outs[0].strip(), "the code printed nothing"
    assert outs[0] == outs[1], f"PYTHONHASHSEED={HASH_SEEDS[0]}:\n{outs[0]}\nPYTHONHASHSEED={HASH_SEEDS[1]}:\n{outs[1]}"
    return outs[0]


@pytest.fixture(autouse=True, scope="session")
def _no_site_file(tmp_path_factory):
    """The live display reads the instructor's site file: never the real one in a test."""
    os.environ["OZONAV_SITE"] = str(tmp_path_factory.mktemp("site") / "site.json")


CHROMIUM = Path("/usr/bin/chromium")


@pytest.fixture
def lab():
    """The JupyterLab + headless Chromium harness of ``bench/display.py``, for the browser tests.

    Skips with a one-line reason when the system Chromium is missing, except under
    ``OZONAV_REQUIRE_BROWSER=1`` (CI sets it), where a missing browser is a failure. Playwright is a
    test extra of pyproject.toml: without it the fixture fails, it never skips.
    """
    import playwright.sync_api  # noqa: F401  (a test extra: a missing package fails, never skips)
    if not CHROMIUM.exists():
        if os.environ.get("OZONAV_REQUIRE_BROWSER") == "1":
            pytest.fail(f"OZONAV_REQUIRE_BROWSER=1 but {CHROMIUM} is missing (apt-get install chromium)")
        pytest.skip(f"no browser: {CHROMIUM} is missing (apt-get install chromium)")
    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("ozonav_bench_display", root / "bench" / "display.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
