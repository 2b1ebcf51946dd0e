"""Robot TOML files: the schema, loading with validation, and the catalog listing.

A robot file (``robots/<name>.toml``)::

    name = "ur5-lift"                 # optional; defaults to the file stem
    description = "one line"          # shown by list_robots()
    side = "both"                     # left | right | both
    safety_distance_m = 2.0           # min. base-to-base distance while working
    setup_s = 3.0                     # optional: settle the platform and look at the
                                      # canopy again, once per zone (missing: 0, noted)

    [arm]
    reach_m = 0.85                    # beta_m = 2 * reach_m
    speed_m_s = 0.5                   # arm tip speed
    pick_s = 3.5                      # per apple: grasp, detach, hand over
    radius_m = 0.045                  # link radius (for collision checks)
    clearance_m = 0.02                # optional: kept from wood on top of radius_m

    [shoulder]
    radius_m = 0.09                   # swept sphere radius
    speed_m_s = 0.3                   # shoulder (lift + slide) speed
    clearance_m = 0.03                # kept from wood on top of radius_m
    lift_min_m = 0.3                  # shoulder height range above ground
    lift_max_m = 3.5

    [base]
    length_m = 1.8
    width_m = 1.2
    drive_speed_m_s = 1.0             # along aisles and headlands

Every key is required except ``name``, ``arm.clearance_m`` (default
``DEFAULT_ARM_CLEARANCE_M`` = 0.01 m) and ``setup_s`` (missing: ``Robot.setup_s``
is None, counted as 0 s and noted in the plan summary, so older robot files stay
valid); unknown keys are errors.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from orchard.catalog import catalog_dir, catalog_names, resolve
from orchard.errors import InputError
from orchard.fleet.robot import DEFAULT_ARM_CLEARANCE_M, Robot

# TOML key (section, key) -> Robot field name.
SCHEMA: dict[tuple[str, str], str] = {
    ("", "side"): "side",
    ("", "safety_distance_m"): "safety_distance_m",
    ("", "setup_s"): "setup_s",
    ("arm", "reach_m"): "reach_m",
    ("arm", "speed_m_s"): "arm_speed_m_s",
    ("arm", "pick_s"): "pick_s",
    ("arm", "radius_m"): "arm_radius_m",
    ("shoulder", "radius_m"): "shoulder_radius_m",
    ("shoulder", "speed_m_s"): "shoulder_speed_m_s",
    ("shoulder", "clearance_m"): "clearance_m",
    ("shoulder", "lift_min_m"): "lift_min_m",
    ("shoulder", "lift_max_m"): "lift_max_m",
    ("base", "length_m"): "base_length_m",
    ("base", "width_m"): "base_width_m",
    ("base", "drive_speed_m_s"): "drive_speed_m_s",
}
# keys that may be left out, with the value a missing key means
OPTIONAL: dict[tuple[str, str], float | None] = {
    ("arm", "clearance_m"): DEFAULT_ARM_CLEARANCE_M,
    ("", "setup_s"): None,
}
SCHEMA[("arm", "clearance_m")] = "arm_clearance_m"
_SECTIONS = ("arm", "shoulder", "base")
_TOP_TEXT = ("name", "description")


def _key(section: str, key: str) -> str:
    return f"{section}.{key}" if section else key


def _read(path: Path) -> dict[str, Any]:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("file not found", path) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid TOML: {exc}", path) from None


def _check_keys(data: dict[str, Any], path: Path) -> None:
    top_known = {k for s, k in SCHEMA if not s} | set(_SECTIONS) | set(_TOP_TEXT)
    for key in data:
        if key not in top_known:
            raise InputError(f"unknown key {key!r} (known: {', '.join(sorted(top_known))})", path)
    for section in _SECTIONS:
        if section not in data:
            raise InputError(f"missing section [{section}]", path)
        table = data[section]
        if not isinstance(table, dict):
            raise InputError(f"{section} must be a table [{section}], got {table!r}", path)
        known = sorted(k for s, k in SCHEMA if s == section)
        for key in table:
            if key not in known:
                raise InputError(
                    f"unknown key {_key(section, key)!r} (known: {', '.join(known)})", path
                )
    for section, key in SCHEMA:
        table = data[section] if section else data
        if key not in table and (section, key) not in OPTIONAL:
            raise InputError(f"missing key {_key(section, key)!r}", path)
    for key in _TOP_TEXT:
        if key in data and not isinstance(data[key], str):
            raise InputError(f"{key} must be a string, got {data[key]!r}", path)
    if "description" not in data:
        raise InputError("missing key 'description'", path)


def load_robot(name_or_path: str | Path) -> Robot:
    """Load a robot by catalog name (``ur5-lift``) or from a TOML path; validated.

    Raises :class:`InputError` naming the file and the offending key and value.
    """
    path = resolve("robots", name_or_path)
    data = _read(path)
    _check_keys(data, path)
    values: dict[str, Any] = {
        field: (data[section] if section else data).get(key, OPTIONAL.get((section, key)))
        for (section, key), field in SCHEMA.items()
    }
    robot = Robot(name=data.get("name", path.stem), **values)
    labels = {field: _key(section, key) for (section, key), field in SCHEMA.items()}
    return robot.validate(source=path, keys=labels)


def list_robots() -> list[tuple[str, str]]:
    """``(name, one-line description)`` of every robot in the built-in catalog, by name."""
    out = []
    for stem in catalog_names("robots"):
        data = _read(catalog_dir("robots") / f"{stem}.toml")
        text = str(data.get("description", "")).strip().splitlines()
        out.append((stem, text[0] if text else ""))
    return out
