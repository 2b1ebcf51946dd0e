"""The obstacle file's pieces belong to the plan's trees: an obstacle file with per-tree
pieces (every file orchard writes, :mod:`orchard.obstacle_file`) names a piece for each
tree of ``world.tree_list`` and none else, and each piece that holds wood reaches within
``NEAR_BASE_M`` of its tree's base (seen from above). A file swapped for another
world's, pieces renamed or dropped, or the wood shifted away from the trees, is then a
``wood`` finding; before, the validator checked the plan against whatever wood it was
given. Where ``tree_list`` records each tree's ``wood_faces`` (the triangles of its
piece), a piece must hold exactly that many, and a file without pieces (another tool's
mesh) as many as all the trees: an emptied or partly dropped file is a finding too.
Where the plan records the obstacle file's sha256 (``obstacles_sha256``, every plan
orchard writes), the file must have it: any change to the wood after planning, one
vertex moved, is a finding (:func:`check_digest`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from orchard.digest import file_sha256
from orchard.validate.findings import Finding
from orchard.validate.wood import WoodIndex

NEAR_BASE_M = 1.0  # a tree's wood reaches its base: its trunk stands on it


def _whole_count(trees: dict[str, Any], wood: WoodIndex) -> list[Finding]:
    """A file without pieces holds as many triangles as the plan's trees together."""
    counts = [t.get("wood_faces") for t in trees.values()]
    if not counts or not all(isinstance(c, int) for c in counts):
        return []
    if wood.layout is not None:
        have = int(wood.layout.face_start[-1])
    elif wood.mesh is not None:
        have = len(wood.mesh[1])
    else:
        return []
    want = sum(int(c) for c in counts if isinstance(c, int))
    if have == want:
        return []
    message = f"the obstacle file holds {have:,} triangles, the plan's trees {want:,}"
    return [Finding("wood", "obstacles", message)]


def _listed(ids: list[str]) -> str:
    return ", ".join(ids[:5]) + (" ..." if len(ids) > 5 else "")


def check_pieces(plan: dict[str, Any], wood: WoodIndex) -> list[Finding]:
    layout = wood.layout
    trees = {str(t["id"]): t for t in plan["world"].get("tree_list", [])}
    if layout is None or not layout.has_pieces:
        return _whole_count(trees, wood)
    names = list(layout.names)
    findings = []
    missing = sorted(set(trees) - set(names))
    extra = sorted(set(names) - set(trees))
    if missing:
        findings.append(Finding("wood", "obstacles", f"no piece for tree(s) {_listed(missing)}"))
    if extra:
        message = f"piece(s) {_listed(extra)} name no tree of the plan"
        findings.append(Finding("wood", "obstacles", message))
    for k, name in enumerate(names):
        tree = trees.get(name)
        if tree is None:
            continue
        want = tree.get("wood_faces")
        have = int(layout.face_start[k + 1] - layout.face_start[k])
        if isinstance(want, int) and have != want:
            message = f"its piece of the obstacle file holds {have:,} triangles, the plan's "
            findings.append(Finding("wood", name, message + f"tree {want:,}"))
        if not np.all(np.isfinite(wood.lo[k])):
            continue  # a piece without faces
        base = np.asarray(tree["base"], dtype=np.float64)[:2]
        gap = np.maximum(np.maximum(wood.lo[k][:2] - base, base - wood.hi[k][:2]), 0.0)
        far = float(np.hypot(*gap))
        if far > NEAR_BASE_M:
            message = f"its piece of the obstacle file lies {far:.2f} m from the tree's base"
            findings.append(Finding("wood", name, message + " (seen from above)"))
    return findings


def check_digest(plan: dict[str, Any], path: Path) -> list[Finding]:
    """The obstacle file at ``path`` has the sha256 the plan records (none recorded: not
    checked)."""
    want = plan.get("obstacles_sha256")
    if want is None:
        return []
    have = file_sha256(path)
    if have == want:
        return []
    message = (
        f"the obstacle file is not the one the plan was made with: its sha256 is "
        f"{have[:12]}..., the plan records {str(want)[:12]}..."
    )
    return [Finding("wood", "obstacles", message)]
