"""The orchard version, in its own module so that nothing inside the package imports
the package root (``orchard/__init__.py``) to learn it."""

__version__ = "0.1.0"
