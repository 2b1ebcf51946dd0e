"""Where the shoulder stands and what it reaches: tree sides, candidate positions, the
reach oracle, the reach-aware cover and its bounds (see ``docs/zoning.md``).

Everything takes plain arrays or a :class:`~orchard.world.tree.Tree`; FCL objects are
built per process from arrays and never cross a process boundary.
"""

from orchard.reach.bounds import ReachBound, reach_bound
from orchard.reach.candidates import workspace
from orchard.reach.oracle import ReachOracle
from orchard.reach.sides import Layout, Side, tree_sides
from orchard.reach.zoning import TreeZones, reach_aware_zones

__all__ = [
    "Layout",
    "ReachBound",
    "ReachOracle",
    "Side",
    "TreeZones",
    "reach_aware_zones",
    "reach_bound",
    "tree_sides",
    "workspace",
]
