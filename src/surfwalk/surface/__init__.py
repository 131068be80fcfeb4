"""Surfaces to walk on: meshes and heightmaps, built-in terrains, ground queries.

``Surface`` holds the triangles and answers ground queries (docs/ARCHITECTURE.md); loaders read
files (trimesh and Pillow are imported only when a file is read); ``terrain(name)`` gives the
built-in terrains. Z up, metres.
"""

from surfwalk.surface.loaders import HEIGHTMAP_SUFFIXES, MESH_SUFFIXES, load_surface
from surfwalk.surface.reference import ground_reference
from surfwalk.surface.surface import (
    GROUND_METHODS,
    GroundHit,
    HeightfieldGrid,
    Surface,
    SurfaceWarning,
)
from surfwalk.surface.terrains import DEFAULT_TERRAIN, TERRAINS, resolve_terrain, terrain

__all__ = [
    "DEFAULT_TERRAIN",
    "GROUND_METHODS",
    "HEIGHTMAP_SUFFIXES",
    "MESH_SUFFIXES",
    "TERRAINS",
    "GroundHit",
    "HeightfieldGrid",
    "Surface",
    "SurfaceWarning",
    "ground_reference",
    "load_surface",
    "resolve_terrain",
    "terrain",
]
