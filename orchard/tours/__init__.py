"""Tours for HOPP stages 1 and 2 (zone order, apple order) and the Method 2 baseline.

- :func:`solve_tour` / :func:`tour_of_points`: exact (Held-Karp) for n <= 13 (a
  shoulder and 12 apples), our deterministic iterated 3-opt local search above, both
  compiled with numba (:mod:`orchard.tours._kernels`, see ``docs/tours.md``).
- :func:`lazy_tour`: tours on real (e.g. collision-aware) costs, evaluating only the
  edges a tour wants to use.
- :func:`method2` / :func:`method2_runs`: the paper's nearest-apple baseline.
"""

from orchard.tours.exact import EXACT_MAX_NODES
from orchard.tours.heuristic import default_effort
from orchard.tours.lazy import LazyTour, lazy_tour
from orchard.tours.method2 import Method2Run, method2, method2_runs
from orchard.tours.tour import Tour, solve_tour, tour_length, tour_of_points

__all__ = [
    "EXACT_MAX_NODES",
    "LazyTour",
    "Method2Run",
    "Tour",
    "default_effort",
    "lazy_tour",
    "method2",
    "method2_runs",
    "solve_tour",
    "tour_length",
    "tour_of_points",
]
