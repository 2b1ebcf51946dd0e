"""Checks that a PNG file is a real, non-blank picture."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.image import imread

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def assert_picture(path: Path, min_kb: float = 8.0) -> np.ndarray:
    """PNG signature, at least ``min_kb``, and visible content; returns the RGB pixels."""
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > min_kb * 1024, f"{path.name}: only {len(data)} bytes"
    rgb = np.asarray(imread(path))[..., :3].astype(np.float64)
    assert rgb.std() > 0.05, f"{path.name}: blank picture"
    ink = (rgb < 0.9).any(axis=2).mean()
    assert 0.01 < ink < 0.9, f"{path.name}: {ink:.3f} of the pixels are not white"
    return rgb
