"""The world stage: trees (procedural and loaded), orchard blocks, meshes, world files."""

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
