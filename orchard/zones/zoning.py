"""Public interface of HOPP stage 1: group apples into harvesting zones.

A zone is a set of apples whose minimum enclosing ball has radius at most
``beta_m / 2`` (the arm reaches all of them without moving its shoulder).

Methods:

* ``"hopp"``: the paper's method as written: Hegselmann-Krause opinion dynamics
  (confidence radius beta/2) pick k and the first centres, then
  distance-constrained k-means.
* ``"cover"`` (default): set cover over many candidate balls (including the
  HOPP zones' balls) with an LP certificate and a node-limited ILP, then a
  local search that empties and merges zones. Never more zones than "hopp".

Every result carries a certified lower bound (apples pairwise farther than
beta apart) and is re-verified exactly before it is returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from orchard.errors import InputError, PlanningError
from orchard.zones.ball import min_enclosing_ball
from orchard.zones.bounds import zone_lower_bound
from orchard.zones.cover import cover_zones
from orchard.zones.hk import hegselmann_krause
from orchard.zones.kmeans import RADIUS_ATOL_M, compact_labels, constrained_kmeans

METHODS = ("cover", "hopp")


@dataclass(frozen=True, eq=False)
class Zoning:
    """Apples grouped into zones; ``labels[i]`` is apple i's zone (0..k-1)."""

    method: str  # "hopp" or "cover"
    beta_m: float
    centers: np.ndarray  # (k, 3) centre of each zone's minimum enclosing ball
    radii_m: np.ndarray  # (k,) enclosing-ball radius, every one <= beta_m/2 (+1e-9)
    labels: np.ndarray  # (n,) int64 zone index of each apple, zones numbered 0..k-1
    lower_bound: int  # certified lower bound on the minimum number of zones
    lower_bound_proved: bool  # True when no larger pairwise-far apple set exists
    cover_optimal: bool  # True when k is proved minimal over the cover's candidate balls

    @property
    def k(self) -> int:
        return len(self.centers)

    def members(self, zone: int) -> np.ndarray:
        """Apple indices of ``zone``, ascending."""
        if not 0 <= zone < self.k:
            raise InputError(f"zone must be in 0..{self.k - 1}, got {zone}")
        return np.flatnonzero(self.labels == zone)


def _validate(xyz: np.ndarray, beta_m: float, method: str) -> np.ndarray:
    try:
        beta = float(beta_m)
    except (TypeError, ValueError):
        raise InputError(f"beta_m must be a positive number, got {beta_m!r}") from None
    if not np.isfinite(beta) or beta <= 0.0:
        raise InputError(f"beta_m must be a finite number > 0, got {beta_m!r}")
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    try:
        pts = np.asarray(xyz, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"xyz must be an (n, 3) array of numbers, got {xyz!r}") from None
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise InputError(f"xyz must have shape (n, 3), got {pts.shape}")
    if len(pts) == 0:
        raise InputError("xyz must hold at least one apple, got 0")
    bad = np.flatnonzero(~np.all(np.isfinite(pts), axis=1))
    if bad.size:
        raise InputError(f"xyz must be finite, apple {bad[0]} is {pts[bad[0]].tolist()}")
    return np.ascontiguousarray(pts)


def _hopp_labels(xyz: np.ndarray, beta_m: float) -> np.ndarray:
    hk = hegselmann_krause(xyz, beta_m / 2.0)
    return constrained_kmeans(xyz, beta_m, hk.centers).labels


def _balls(xyz: np.ndarray, labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    k = int(labels.max()) + 1
    balls = [min_enclosing_ball(xyz[labels == z]) for z in range(k)]
    centers = np.stack([b.center for b in balls])
    radii = np.array([b.radius_m for b in balls], dtype=np.float64)
    return centers, radii


def check_zoning(xyz: np.ndarray, zoning: Zoning) -> None:
    """Re-verify a zoning exactly; raise PlanningError if any rule is broken."""
    pts = np.asarray(xyz, dtype=np.float64)
    labels = zoning.labels
    if labels.shape != (len(pts),) or labels.dtype != np.int64:
        raise PlanningError(
            f"zoning labels must be int64 of shape ({len(pts)},), got {labels.shape}"
        )
    k = zoning.k
    if labels.min() < 0 or labels.max() != k - 1:
        raise PlanningError(
            f"zoning labels must cover 0..{k - 1}, got {labels.min()}..{labels.max()}"
        )
    counts = np.bincount(labels, minlength=k)
    if np.any(counts == 0):
        raise PlanningError(f"zone {int(np.flatnonzero(counts == 0)[0])} is empty")
    first = np.array([np.flatnonzero(labels == z)[0] for z in range(k)])
    if np.any(np.diff(first) <= 0):
        raise PlanningError("zones must be numbered by their smallest apple index")
    limit = zoning.beta_m / 2.0 + RADIUS_ATOL_M
    for z in range(k):
        ball = min_enclosing_ball(pts[labels == z])
        if ball.radius_m > limit:
            raise PlanningError(
                f"zone {z} needs an enclosing ball of radius {ball.radius_m:.6f} m, "
                f"more than beta/2 = {zoning.beta_m / 2.0:.6f} m"
            )
        d = np.linalg.norm(pts[labels == z] - zoning.centers[z], axis=1)
        if d.max() > limit:
            raise PlanningError(f"zone {z}: an apple lies {d.max():.6f} m from the zone centre")
    if zoning.lower_bound > k:
        raise PlanningError(f"lower bound {zoning.lower_bound} exceeds the {k} zones found")


def fit_zones(xyz: np.ndarray, beta_m: float, method: str = "cover", seed: int = 0) -> Zoning:
    """Group apples ``xyz`` (n, 3) into zones of diameter ``beta_m`` with ``method``."""
    pts = _validate(xyz, beta_m, method)
    beta = float(beta_m)
    if len(pts) == 1:
        labels = np.zeros(1, dtype=np.int64)
        optimal = True
    else:
        labels = _hopp_labels(pts, beta)
        optimal = False
        if method == "cover":
            hopp_centers, _ = _balls(pts, labels)
            res = cover_zones(pts, beta, extra_centers=hopp_centers, seed=seed)
            if res.labels.max() <= labels.max():
                labels, optimal = res.labels, res.optimal
    labels = compact_labels(labels)
    bound = zone_lower_bound(pts, beta, seed=seed)
    centers, radii = _balls(pts, labels)
    k = len(centers)
    for arr in (centers, radii, labels):
        arr.setflags(write=False)
    zoning = Zoning(
        method=method,
        beta_m=beta,
        centers=centers,
        radii_m=radii,
        labels=labels,
        lower_bound=bound.value,
        lower_bound_proved=bound.proved or bound.value == k,
        cover_optimal=(optimal and method == "cover") or bound.value == k,
    )
    check_zoning(pts, zoning)
    return zoning


class Zoner:
    """Scikit-learn style wrapper of :func:`fit_zones`."""

    def __init__(self, beta_m: float, method: str = "cover", seed: int = 0) -> None:
        self.beta_m = beta_m
        self.method = method
        self.seed = seed

    def fit(self, xyz: np.ndarray) -> Zoner:
        """Fit zones to ``xyz`` (n, 3): sets zoning_, centers_, labels_ and lower_bound_."""
        self.zoning_ = fit_zones(xyz, self.beta_m, method=self.method, seed=self.seed)
        self.centers_ = self.zoning_.centers
        self.labels_ = self.zoning_.labels
        self.lower_bound_ = self.zoning_.lower_bound
        return self

    def fit_predict(self, xyz: np.ndarray) -> np.ndarray:
        """Fit and return the zone label of each apple."""
        return self.fit(xyz).labels_
