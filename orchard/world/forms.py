"""The canopy forms: each grows a tree's wood into a :class:`Skeleton`.

Local frame: the trunk base is the origin, z up, rows run along x (so a
fruiting wall is a plane spanning x and z, about 0.9 m deep in y).

- ``tall-spindle``: central leader about 3 m tall with short, nearly
  horizontal fruiting branches, longest at the bottom: a cone about 1 m wide.
- ``fruiting-wall``: a trunk with horizontal cordons along the row every
  ~0.45 m (the trellis wires they are tied to are not modelled) carrying
  short fruiting shoots across the row: 2.5-3 m tall, 1-1.2 m along the row,
  about 0.9 m deep.
- ``wide``: free-standing open-centre tree: a short trunk, 3-4 scaffold limbs
  leaning out 40-55 degrees, secondary limbs and short fruiting branches;
  canopy ``spread_m`` across (4-5 m).
"""

from __future__ import annotations

import numpy as np

from orchard.world.skeleton import Skeleton, direction, grow_chain, point_on_chain

_UP = np.array([0.0, 0.0, 1.0])
_GOLDEN_ANGLE = np.pi * (3.0 - np.sqrt(5.0))


def tall_spindle(rng: np.random.Generator, sk: Skeleton) -> None:
    """Central leader with a spiral of short fruiting branches."""
    height = rng.uniform(2.8, 3.2)
    leader = sk.add(
        grow_chain(rng, np.zeros(3), _UP, height, (rng.uniform(0.05, 0.07), 0.015), 8, wobble=0.01)
    )
    if leader is None:
        return
    n_branches = int(rng.integers(22, 33))
    z = np.linspace(0.6, height - 0.15, n_branches) + rng.uniform(-0.03, 0.03, n_branches)
    azimuth = rng.uniform(0, 2 * np.pi) + _GOLDEN_ANGLE * np.arange(n_branches)
    azimuth += rng.uniform(-0.3, 0.3, n_branches)
    for zi, az in zip(z, azimuth, strict=True):
        p, _, r_parent = point_on_chain(leader, zi / height)
        frac = (zi - 0.6) / (height - 0.6)
        length = (0.5 - 0.33 * frac) * rng.uniform(0.85, 1.1)
        heading = direction(az, rng.uniform(-0.1, 0.25))
        radius = (min(0.02, 0.8 * r_parent), 0.009)
        chain = grow_chain(rng, p, heading, length, radius, 3, droop=0.12, wobble=0.05)
        sk.add(chain, fruiting=True)


def fruiting_wall(rng: np.random.Generator, sk: Skeleton) -> None:
    """Trunk, horizontal cordons along x, short shoots across the row (y)."""
    height = rng.uniform(2.5, 3.0)
    trunk = sk.add(
        grow_chain(rng, np.zeros(3), _UP, height, (rng.uniform(0.05, 0.065), 0.018), 6, wobble=0.01)
    )
    if trunk is None:
        return
    levels = int(round((height - 0.75) / 0.45)) + 1
    z = np.linspace(0.6, height - 0.15, levels) + rng.uniform(-0.03, 0.03, levels)
    arm_m = rng.uniform(0.45, 0.55)
    for zi in z:
        p, _, r_parent = point_on_chain(trunk, zi / height)
        for side in (-1.0, 1.0):
            heading = np.array([side, rng.uniform(-0.05, 0.05), rng.uniform(-0.03, 0.05)])
            radius = (min(0.025, 0.8 * r_parent), 0.012)
            cordon = sk.add(
                grow_chain(rng, p, heading, arm_m, radius, 3, wobble=0.02), fruiting=True
            )
            if cordon is None:
                continue
            n_shoots = int(rng.integers(3, 5))
            across = rng.choice([-1.0, 1.0])
            for s in np.linspace(0.2, 0.95, n_shoots) + rng.uniform(-0.05, 0.05, n_shoots):
                q, _, r_cordon = point_on_chain(cordon, s)
                heading = np.array([rng.uniform(-0.3, 0.3), across, rng.uniform(-0.3, 0.2)])
                length = rng.uniform(0.3, 0.4)
                radius = (min(0.012, 0.8 * r_cordon), 0.007)
                shoot = grow_chain(rng, q, heading, length, radius, 2, droop=0.1, wobble=0.05)
                sk.add(shoot, fruiting=True)
                across = -across


def wide(rng: np.random.Generator, sk: Skeleton, spread_m: float | None = None) -> None:
    """Open-centre tree: trunk, leaning scaffolds, secondaries and fruiting branches."""
    spread = rng.uniform(4.0, 5.0) if spread_m is None else spread_m
    scale = spread / 4.5
    trunk_h = rng.uniform(0.7, 0.9)
    trunk = sk.add(
        grow_chain(rng, np.zeros(3), _UP, trunk_h, (rng.uniform(0.09, 0.11), 0.085), 2, wobble=0.02)
    )
    if trunk is None:
        return
    top, _, _ = point_on_chain(trunk, 1.0)
    n_scaffolds = int(rng.integers(3, 5))
    az0 = rng.uniform(0, 2 * np.pi)
    for k in range(n_scaffolds):
        az = az0 + 2 * np.pi * k / n_scaffolds + rng.uniform(-0.25, 0.25)
        elevation = np.pi / 2 - rng.uniform(np.radians(40), np.radians(55))
        length = 2.6 * scale * rng.uniform(0.9, 1.1)
        scaffold = sk.add(
            grow_chain(
                rng,
                top,
                direction(az, elevation),
                length,
                (0.07, 0.03),
                4,
                droop=-0.04,
                wobble=0.04,
            )
        )
        if scaffold is None:
            continue
        n_sec = int(rng.integers(3, 5))
        side = rng.choice([-1.0, 1.0])
        for s in np.linspace(0.3, 0.95, n_sec) + rng.uniform(-0.04, 0.04, n_sec):
            q, _, r_parent = point_on_chain(scaffold, s)
            heading = direction(az + side * rng.uniform(0.5, 1.2), rng.uniform(0.0, 0.6))
            sec_len = rng.uniform(0.9, 1.3) * scale * (1.0 - 0.3 * s)
            radius = (min(0.03, 0.8 * r_parent), 0.015)
            sec = sk.add(
                grow_chain(rng, q, heading, sec_len, radius, 3, droop=0.08, wobble=0.05),
                fruiting=True,
            )
            side = -side
            if sec is None:
                continue
            _fruiting_branches(rng, sk, sec, int(rng.integers(2, 4)))
        _fruiting_branches(rng, sk, scaffold, 2, lo=0.55)


def _fruiting_branches(
    rng: np.random.Generator, sk: Skeleton, parent: tuple, count: int, lo: float = 0.3
) -> None:
    for s in np.sort(rng.uniform(lo, 0.95, count)):
        q, _, r_parent = point_on_chain(parent, s)
        heading = direction(rng.uniform(0, 2 * np.pi), rng.uniform(-0.5, 0.3))
        radius = (min(0.015, 0.8 * r_parent), 0.008)
        chain = grow_chain(
            rng, q, heading, rng.uniform(0.25, 0.45), radius, 2, droop=0.1, wobble=0.05
        )
        sk.add(chain, fruiting=True)
