"""orchard: hierarchical, collision-aware harvest planning for apple-picking robots."""

__version__ = "0.1.0"
