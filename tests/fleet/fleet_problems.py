"""Small orchard fleet problems shared by the fleet tests."""

from __future__ import annotations

import numpy as np

from orchard.fleet import AisleLayout, WorkUnit


def orchard_units(
    n_rows: int,
    n_trees: int,
    *,
    per_side: int = 1,
    seed: int = 0,
    service: tuple[float, float] | None = (20.0, 120.0),
    jitter_m: float = 0.4,
) -> tuple[AisleLayout, list[WorkUnit]]:
    """Trees 1 m apart in rows 3.5 m apart; ``per_side`` units per tree side.

    ``service=None`` gives every unit 60 s and no jitter (a symmetric problem)."""
    rng = np.random.default_rng(seed)
    layout = AisleLayout(
        n_rows=n_rows,
        row0_y_m=0.0,
        row_spacing_m=3.5,
        x_west_m=0.0,
        x_east_m=float(n_trees - 1),
        headland_m=6.0,
    )
    units = []
    for r in range(n_rows):
        for t in range(n_trees):
            for side in ("south", "north"):
                for z in range(per_side):
                    if service is None:
                        x, s = float(t), 60.0
                    else:
                        x = float(t + rng.uniform(-jitter_m, jitter_m))
                        x = min(max(x, 0.0), float(n_trees - 1))
                        s = float(rng.uniform(*service))
                    units.append(
                        WorkUnit(
                            f"r{r}t{t}:{side}:{z}", f"r{r}t{t}", layout.side_aisle(r, side), x, s
                        )
                    )
    return layout, units
