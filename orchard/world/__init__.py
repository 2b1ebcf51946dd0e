"""The world stage: trees (procedural and loaded), orchard blocks, meshes, world files.

The names are imported on first use (PEP 562): a pool or Dask worker that only
unpickles trees (``orchard.world.tree``) does not import trimesh and the mesh
loaders (0.5 s of its start on a quiet machine); ``from orchard.world import
tile_orchard`` imports what it names.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from orchard._lazy import lazy_attributes

if TYPE_CHECKING:
    from orchard.world.catalog import list_worlds, load_world, world_from_toml
    from orchard.world.export import (
        apples_mesh,
        capsule_mesh_arrays,
        obstacles_mesh,
        wood_mesh,
        write_obstacles,
    )
    from orchard.world.geometry import greedy_non_overlapping, segment_distance, wood_gap
    from orchard.world.loaders import load_apples_csv, load_wood_mesh, tree_from_files
    from orchard.world.obj_split import split_apple_obj
    from orchard.world.orchard import position_seed, single_tree_world, tile_orchard
    from orchard.world.procedural import FORMS, grow_tree, paper_tree
    from orchard.world.tree import Row, Tree, World
    from orchard.world.units import UNITS_M

_WHERE = {
    "list_worlds": "catalog",
    "load_world": "catalog",
    "world_from_toml": "catalog",
    "apples_mesh": "export",
    "capsule_mesh_arrays": "export",
    "obstacles_mesh": "export",
    "wood_mesh": "export",
    "write_obstacles": "export",
    "greedy_non_overlapping": "geometry",
    "segment_distance": "geometry",
    "wood_gap": "geometry",
    "load_apples_csv": "loaders",
    "load_wood_mesh": "loaders",
    "tree_from_files": "loaders",
    "split_apple_obj": "obj_split",
    "position_seed": "orchard",
    "single_tree_world": "orchard",
    "tile_orchard": "orchard",
    "FORMS": "procedural",
    "grow_tree": "procedural",
    "paper_tree": "procedural",
    "Row": "tree",
    "Tree": "tree",
    "World": "tree",
    "UNITS_M": "units",
}


__getattr__ = lazy_attributes(
    __name__, {k: f"orchard.world.{m}" for k, m in _WHERE.items()}, globals()
)


__all__ = [
    "FORMS",
    "UNITS_M",
    "Row",
    "Tree",
    "World",
    "apples_mesh",
    "capsule_mesh_arrays",
    "greedy_non_overlapping",
    "grow_tree",
    "list_worlds",
    "load_apples_csv",
    "load_wood_mesh",
    "load_world",
    "obstacles_mesh",
    "paper_tree",
    "position_seed",
    "segment_distance",
    "single_tree_world",
    "split_apple_obj",
    "tile_orchard",
    "tree_from_files",
    "wood_gap",
    "wood_mesh",
    "world_from_toml",
    "write_obstacles",
]
