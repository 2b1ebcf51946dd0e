"""HOPP stage 1: harvesting zones, balls of diameter beta the arm reaches from one shoulder pose."""

from orchard.zones.ball import Ball, min_enclosing_ball
from orchard.zones.bounds import ZoneBound, zone_lower_bound
from orchard.zones.cover import CoverResult, cover_zones
from orchard.zones.hk import HKResult, hegselmann_krause
from orchard.zones.kmeans import KMeansResult, constrained_kmeans
from orchard.zones.zoning import METHODS, Zoner, Zoning, check_zoning, fit_zones

__all__ = [
    "METHODS",
    "Ball",
    "CoverResult",
    "HKResult",
    "KMeansResult",
    "ZoneBound",
    "Zoner",
    "Zoning",
    "check_zoning",
    "constrained_kmeans",
    "cover_zones",
    "fit_zones",
    "hegselmann_krause",
    "min_enclosing_ball",
    "zone_lower_bound",
]
