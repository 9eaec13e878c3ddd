"""The conflicts of the improved CBS between two agents' paths, as named tuples.

A path is a tuple of vertex indices, ``path[t]``; the agent stays at its last cell afterwards.
The kinds are spelt as in :class:`ozonav.solvers.cbs.Conflict` and :mod:`ozonav.validate`:

:class:`VertexConflict` ``(a, b, cell, t)``, kind ``"vertex"``
    both at ``cell`` at ``t``;
:class:`SwapConflict` ``(a, b, u, v, t)``, kind ``"swap"``
    ``a`` moves ``u -> v`` while ``b`` moves ``v -> u`` (from ``t`` to ``t + 1``);
:class:`RobustConflict` ``(a, b, cell, ta, tb)``, kind ``"robust"``
    k-robust rules: ``a`` at ``cell`` at ``ta``, ``b`` at ``tb``, ``0 < |ta - tb| <= k``.

Each has a ``time``: the step at which CBS orders conflicts (the earliest first).

>>> pair_conflicts(0, (0, 1, 2), 1, (2, 1, 0))
[VertexConflict(a=0, b=1, cell=1, t=1)]
>>> pair_conflicts(0, (0, 1), 1, (1, 0))[0].kind
'swap'
"""

from __future__ import annotations

from typing import NamedTuple


class VertexConflict(NamedTuple):
    a: int
    b: int
    cell: int
    t: int
    kind = "vertex"

    @property
    def time(self) -> int:
        return self.t


class SwapConflict(NamedTuple):
    a: int
    b: int
    u: int
    v: int
    t: int
    kind = "swap"

    @property
    def time(self) -> int:
        return self.t


class RobustConflict(NamedTuple):
    a: int
    b: int
    cell: int
    ta: int
    tb: int
    kind = "robust"

    @property
    def time(self) -> int:
        return self.tb


Conflict = VertexConflict | SwapConflict | RobustConflict


def pair_conflicts(a: int, p: tuple, b: int, q: tuple, robust: int = 0) -> list[Conflict]:
    """Every conflict between the paths ``p`` of agent ``a`` and ``q`` of agent ``b``.

    >>> pair_conflicts(0, (0, 0, 1, 2), 1, (1,))  # b parks on 1, a passes it later
    [VertexConflict(a=0, b=1, cell=1, t=2)]
    >>> pair_conflicts(0, (0, 1, 2), 1, (5, 5, 1), robust=1)[0]
    RobustConflict(a=0, b=1, cell=1, ta=1, tb=2)
    """
    if robust == 0 and p[-1] != q[-1] and set(p).isdisjoint(q):
        return []
    lp, lq = len(p) - 1, len(q) - 1
    end = max(lp, lq) + 1
    out: list[Conflict] = []
    # From `end` on both agents stand still on different cells, so no conflict starts later,
    # and a gap d >= end - t sees the same final cells as d = end - t: the loops stop there.
    for t in range(end):
        u = p[t] if t < lp else p[lp]
        w = q[t] if t < lq else q[lq]
        if u == w:
            out.append(VertexConflict(a, b, u, t))
            continue
        if robust == 0:
            if t + 1 < end:
                u2 = p[t + 1] if t + 1 < lp else p[lp]
                if u2 == w and u != u2 and (q[t + 1] if t + 1 < lq else q[lq]) == u:
                    out.append(SwapConflict(a, b, u, u2, t))
            continue
        for d in range(1, min(robust, end - t) + 1):
            if (q[t + d] if t + d < lq else q[lq]) == u:
                out.append(RobustConflict(a, b, u, t, t + d))
            if (p[t + d] if t + d < lp else p[lp]) == w:
                out.append(RobustConflict(b, a, w, t, t + d))
    return out


__all__ = ["VertexConflict", "SwapConflict", "RobustConflict", "Conflict", "pair_conflicts"]
