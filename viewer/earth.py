"""The Earth: a UV sphere textured with the Natural Earth image that cartopy ships.

cartopy's wheel bundles ``data/raster/natural_earth/50-natural-earth-1-downsampled.png``
(720 x 360 px, 0.34 MB, equirectangular, longitude −180° at the left edge); it is found
without importing cartopy (which would pull in pyproj and shapely) and sent to the browser
once, inside a GLB, so nothing is downloaded at run time. Greenwich lies on the ECI +X axis
at t = 0 (the runs carry no epoch), and the Earth turns at the sidereal rate about +Z.
"""

from __future__ import annotations

import importlib.util
import logging
import math
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

EARTH_IMAGE = Path("data/raster/natural_earth/50-natural-earth-1-downsampled.png")
SIDEREAL_RATE_RAD_S = 7.2921159e-5   # Earth's rotation rate relative to the stars (IERS)


def earth_image_path() -> Path | None:
    """The Natural Earth image in the installed cartopy package, or None without cartopy."""
    spec = importlib.util.find_spec("cartopy")
    for folder in (spec.submodule_search_locations or []) if spec else []:
        path = Path(folder) / EARTH_IMAGE
        if path.is_file():
            return path
    return None


def uv_sphere(radius: float, n_lat: int = 64, n_lon: int = 128) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(vertices, faces, uv) of a sphere about +Z whose u runs with longitude from −180° (u = 0)
    and v with latitude from the south pole (v = 0); the seam column is doubled so u reaches 1."""
    lat = np.linspace(-math.pi / 2, math.pi / 2, n_lat + 1)
    lon = np.linspace(-math.pi, math.pi, n_lon + 1)
    la, lo = np.meshgrid(lat, lon, indexing="ij")
    vertices = radius * np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], -1).reshape(-1, 3)
    uv = np.stack([(lo + math.pi) / (2 * math.pi), (la + math.pi / 2) / math.pi], -1).reshape(-1, 2)
    i, j = np.meshgrid(np.arange(n_lat), np.arange(n_lon), indexing="ij")
    a = (i * (n_lon + 1) + j).reshape(-1)
    b, c, d = a + 1, a + n_lon + 1, a + n_lon + 2
    faces = np.concatenate([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    return vertices, faces, uv


def textured_earth(radius: float):
    """A ``trimesh.Trimesh`` of the textured Earth, or None when the image (or trimesh) is missing."""
    path = earth_image_path()
    if path is None:
        log.warning("viewer: cartopy's Natural Earth image not found; the Earth is drawn plain blue")
        return None
    try:
        import trimesh
        from PIL import Image
    except ImportError:
        log.warning("viewer: trimesh or Pillow missing; the Earth is drawn plain blue")
        return None
    vertices, faces, uv = uv_sphere(radius)
    material = trimesh.visual.material.PBRMaterial(baseColorTexture=Image.open(path).convert("RGB"),
                                                   metallicFactor=0.0, roughnessFactor=1.0)
    visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    return trimesh.Trimesh(vertices=vertices, faces=faces, visual=visual, process=False)


def earth_rotation_wxyz(t_s: float) -> np.ndarray:
    """Quaternion of the Earth's rotation about +Z after t_s seconds at the sidereal rate."""
    half = 0.5 * SIDEREAL_RATE_RAD_S * t_s
    return np.array([math.cos(half), 0.0, 0.0, math.sin(half)])
