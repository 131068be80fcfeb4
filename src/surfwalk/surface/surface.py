"""`Surface`: a triangle mesh to walk on, and its ground queries.

Conventions (docs/CONVENTIONS.md): world right-handed, Z up, metres. A Surface is immutable: its
arrays are read-only, and the ground-query index is built lazily on first use and then reused.

Ground query contract (docs/ARCHITECTURE.md): ``ground(x, y, z_ref)`` is the highest point of the
surface on the vertical line through (x, y) with height ``<= z_ref``; its normal is the unit face
normal turned up (n_z > 0). Triangles with zero xy-projected area (degenerate or vertical) are
never ground, and so are the faces a walkable mask leaves out (``walkable``): those are obstacles
(:attr:`Surface.obstacles`). A point exactly on a shared edge or vertex, or on the outer boundary,
always hits.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from surfwalk.errors import SurfaceError, UsageError
from surfwalk.surface import reference
from surfwalk.surface.grid_index import GridIndex
from surfwalk.surface.heightfield import HeightfieldIndex, heightfield_mesh
from surfwalk.surface.walkable import Walkable, partial, walkable_mask

if TYPE_CHECKING:
    from surfwalk.surface.obstacles import ObstacleIndex

#: Ground-query paths: "auto" picks the O(1) heightfield lookup for a surface made from a
#: heightmap and the XY grid index otherwise; "reference" is the exact brute-force numpy path.
GROUND_METHODS = ("auto", "heightfield", "grid", "reference")

MAX_COORDINATE_M = 1e100
"""Largest vertex coordinate (m): edge functions and heights multiply three coordinates, which
must stay below 1.8e308 (double precision)."""

MIN_CELL_SIZE_M = 1e-100
"""Smallest heightmap cell size (m): the heightfield normal multiplies two cell sizes."""

Start = tuple[float, float, float]
"""(x, y, heading): a start position (m) and heading (rad, counter-clockwise from +x)."""


class SurfaceWarning(UserWarning):
    """Something in a mesh is skipped or repaired (e.g. degenerate triangles)."""


_new_tuple = tuple.__new__
_array = np.array
"""Module-level names for the two calls of the per-frame ground(): one lookup each."""


class GroundHit(NamedTuple):
    """The ground found under a point."""

    z: float
    """Height of the ground (m)."""
    normal: NDArray[np.float64]
    """(3,) unit normal of the triangle hit, pointing up (n_z > 0)."""
    face: int
    """Index of the triangle hit in ``Surface.faces``."""


class HeightfieldGrid(NamedTuple):
    """The regular grid a Surface was made from (docs/ARCHITECTURE.md, heightfield convention).

    Vertex ``row * cols + col`` of the surface is at ``(x0 + col * dx, y0 + (rows - 1 - row) * dy,
    z[row, col])``; row 0 is the north (max y) edge.
    """

    z: NDArray[np.float64]
    """(rows, cols) heights in metres, z_scale applied (a read-only view of the vertex z)."""
    dx: float
    """Cell size along x (m)."""
    dy: float
    """Cell size along y (m)."""
    x0: float
    """x of the south-west corner (m)."""
    y0: float
    """y of the south-west corner (m)."""

    @property
    def rows(self) -> int:
        return int(self.z.shape[0])

    @property
    def cols(self) -> int:
        return int(self.z.shape[1])


class _ReferenceIndex:
    """The exact brute-force path behind the index contract (query / query_batch), over the
    faces ``ids`` of the surface (the walkable ones)."""

    def __init__(
        self, vertices: NDArray[np.float64], faces: NDArray[np.int64], ids: NDArray[np.int64]
    ) -> None:
        self.vertices = vertices
        self.faces = faces[ids]
        self.ids = ids

    def query(self, x: float, y: float, z_ref: float) -> tuple[float, float, float, float, int]:
        x, y, z_ref = float(x), float(y), float(z_ref)
        z, n, f = self.query_batch(np.array([x]), np.array([y]), np.array([z_ref]))
        return float(z[0]), float(n[0, 0]), float(n[0, 1]), float(n[0, 2]), int(f[0])

    def query_batch(
        self, x: NDArray[np.float64], y: NDArray[np.float64], z_ref: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        z, n, f = reference.ground_reference(
            self.vertices, self.faces, np.column_stack([x, y]), z_ref
        )
        return z, n, np.append(self.ids, -1)[f]  # f = -1 (no ground) stays -1


class _WalkableHeightfield:
    """The heightfield lookup on a surface with a walkable mask: where it lands on a face the
    mask leaves out, the walkable-only grid index answers instead (the neighbour on a shared
    edge, or no ground)."""

    def __init__(self, hf: HeightfieldIndex, grid: GridIndex, walkable: NDArray[np.bool_]):
        self.hf, self.grid, self.walkable = hf, grid, walkable

    def query(self, x: float, y: float, z_ref: float) -> tuple[float, float, float, float, int]:
        hit = self.hf.query(x, y, z_ref)
        if hit[4] >= 0 and not self.walkable[hit[4]]:
            return self.grid.query(x, y, z_ref)
        return hit

    def query_batch(
        self, x: NDArray[np.float64], y: NDArray[np.float64], z_ref: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        z, n, f = self.hf.query_batch(x, y, z_ref)
        redo = np.flatnonzero(f >= 0)
        redo = redo[~self.walkable[f[redo]]]
        if len(redo):
            z[redo], n[redo], f[redo] = self.grid.query_batch(x[redo], y[redo], z_ref[redo])
        return z, n, f


def _pair(value: float | Sequence[float], what: str, name: str) -> tuple[float, float]:
    """A scalar or a pair of numbers as a pair of floats."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise SurfaceError(f"{name}: {what} must be a number or a pair of numbers") from None
    if arr.ndim == 0:
        arr = np.array([arr, arr])
    if arr.shape != (2,):
        raise SurfaceError(f"{name}: {what} must be a number or a pair of numbers, got {value!r}")
    return float(arr[0]), float(arr[1])


class Surface:
    """A triangle mesh with normals, bounds and ground queries.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions (m), finite.
    faces : (m, 3) int
        Vertex indices of each triangle, ``0 <= index < n``.
    name : str, optional
        Shown in messages and titles; errors about the arrays start with it.
    default_start : (x, y, heading), optional
        Where a walker starts by default (see :attr:`default_start`).
    label : str, optional
        What error messages start with (default: name; loaders pass the file's path).
    walkable : (m,) bool, range or slice, optional
        The faces that are ground (surface/walkable.py); the others are obstacles. Default:
        every face.

    Raises
    ------
    SurfaceError
        Wrong shapes, an empty mesh, NaN/inf vertices, negative or too large face indices.

    Triangles of zero area are kept in ``faces`` (indices stay those of the input) but are never
    ground; a :class:`SurfaceWarning` says how many there are.
    """

    def __init__(
        self,
        vertices: ArrayLike,
        faces: ArrayLike,
        *,
        name: str | None = None,
        default_start: Start | None = None,
        label: str | None = None,
        walkable: Walkable = None,
    ) -> None:
        name = "surface" if name is None else str(name)
        label = name if label is None else str(label)
        v, f = _validated(vertices, faces, label)
        self._setup(v, f, name, None, default_start, label, walkable)
        degenerate = int(np.count_nonzero(~self._face_flags[0]))
        if degenerate:
            warnings.warn(
                f"{label}: {degenerate} degenerate triangle(s) (zero area) are skipped "
                "by ground queries",
                SurfaceWarning,
                stacklevel=3,
            )

    def _setup(
        self,
        vertices: NDArray[np.float64],
        faces: NDArray[np.int64],
        name: str,
        heightfield: HeightfieldGrid | None,
        default_start: Start | None,
        label: str,
        walkable: Walkable = None,
    ) -> None:
        # the private array stays writable (never written): the compiled queries share it, and
        # numba types read-only arrays apart (a second compile of every kernel)
        self._vertices = vertices
        self._vertices_view = vertices.view()
        self._vertices_view.setflags(write=False)
        faces.setflags(write=False)
        self._faces = faces
        self._name = name
        self._label = label
        self._heightfield = heightfield
        self._walkable = walkable_mask(walkable, len(faces), label)
        self._start = None if default_start is None else _as_start(default_start, label)
        self._indexes: dict[str, Any] = {}
        self._auto_query: Any = None

    # ----------------------------------------------------------------------------- builders

    @classmethod
    def from_arrays(
        cls,
        vertices: ArrayLike,
        faces: ArrayLike,
        name: str | None = None,
        *,
        default_start: Start | None = None,
        walkable: Walkable = None,
    ) -> Surface:
        """A Surface from (n, 3) vertices and (m, 3) triangle indices (validated, copied);
        ``walkable``: an (m,) bool mask (or a range of faces) of the faces that are ground."""
        return cls(vertices, faces, name=name, default_start=default_start, walkable=walkable)

    @classmethod
    def from_heightmap(
        cls,
        z: ArrayLike,
        cell_size: float | Sequence[float] = (1.0, 1.0),
        origin: Sequence[float] = (0.0, 0.0),
        z_scale: float = 1.0,
        name: str | None = None,
        *,
        default_start: Start | None = None,
        label: str | None = None,
        walkable: Walkable = None,
    ) -> Surface:
        """A Surface from a heightmap ``z[row, col]`` (row 0 is the north edge, as in an image).

        The triangulation follows docs/ARCHITECTURE.md (heightfield convention), and
        :attr:`heightfield` keeps the grid, so ground queries are O(1).

        Parameters
        ----------
        z : (R, C) float, R, C >= 2
            Heights; finite.
        cell_size : float or (dx, dy)
            Cell size along x (columns, east) and y (rows, north), metres, positive.
        origin : (x0, y0)
            The south-west corner (min x, min y), metres.
        z_scale : float
            Vertical scale: vertex z = z_scale * z[row, col].
        label : str, optional
            What error messages start with (default: name).
        walkable : (m,) bool, range or slice, optional
            The faces that are ground (default: all).
        """
        name = "heightmap" if name is None else str(name)
        label = name if label is None else str(label)
        try:
            zz = np.array(z, dtype=np.float64)
        except (TypeError, ValueError):
            raise SurfaceError(f"{label}: heightmap is not an array of numbers") from None
        if zz.ndim != 2:
            raise SurfaceError(f"{label}: heightmap must be 2-D, got shape {zz.shape}")
        if zz.shape[0] < 2 or zz.shape[1] < 2:
            raise SurfaceError(f"{label}: heightmap must be at least 2x2, got shape {zz.shape}")
        bad = int(np.count_nonzero(~np.isfinite(zz)))
        if bad:
            raise SurfaceError(f"{label}: heightmap has {bad} NaN or infinite value(s)")
        dx, dy = _pair(cell_size, "cell_size", label)
        if not (math.isfinite(dx) and math.isfinite(dy) and dx > 0 and dy > 0):
            raise SurfaceError(f"{label}: cell_size must be positive and finite, got {(dx, dy)}")
        x0, y0 = _pair(origin, "origin", label)
        if not (math.isfinite(x0) and math.isfinite(y0)):
            raise SurfaceError(f"{label}: origin must be finite, got {(x0, y0)}")
        scale = float(z_scale)
        if not math.isfinite(scale):
            raise SurfaceError(f"{label}: z_scale must be finite, got {z_scale}")
        if min(dx, dy) < MIN_CELL_SIZE_M:
            raise SurfaceError(
                f"{label}: cell_size must be at least {MIN_CELL_SIZE_M:g} m, got {(dx, dy)}"
            )
        with np.errstate(over="ignore", invalid="ignore"):  # refused just below, in one line
            vertices, faces = heightfield_mesh(zz, dx, dy, x0, y0, scale)
        if not np.isfinite(vertices).all():
            raise SurfaceError(f"{label}: heightmap times z_scale overflows")
        _check_magnitude(vertices, label)
        surface = cls.__new__(cls)
        grid_z = vertices[:, 2].reshape(zz.shape)  # a view: the same numbers as the mesh
        grid_z.setflags(write=False)
        grid = HeightfieldGrid(grid_z, dx, dy, x0, y0)
        surface._setup(vertices, faces, name, grid, default_start, label, walkable)
        return surface

    @classmethod
    def load(cls, path: str | Path, **options: Any) -> Surface:
        """A Surface from a mesh file or a heightmap file; see :func:`surfwalk.surface.loaders.load_surface`."""
        from surfwalk.surface.loaders import load_surface

        return load_surface(path, **options)

    # ----------------------------------------------------------------------------- geometry

    @property
    def vertices(self) -> NDArray[np.float64]:
        """(n, 3) float64 vertex positions (read-only)."""
        return self._vertices_view

    @property
    def faces(self) -> NDArray[np.int64]:
        """(m, 3) int64 vertex indices of each triangle (read-only)."""
        return self._faces

    @property
    def name(self) -> str:
        """The surface's name, as shown in titles and messages."""
        return self._name

    @property
    def walkable(self) -> NDArray[np.bool_] | None:
        """(m,) read-only bool: the faces that can be ground; None when every face can."""
        return self._walkable

    @cached_property
    def obstacles(self) -> ObstacleIndex:
        """The faces the walkable mask leaves out, indexed for "what is near this point"
        (surface/obstacles.py); empty without a mask. Built on first use."""
        from surfwalk.surface.obstacles import ObstacleIndex

        mask = self._walkable
        obstacle = np.zeros(len(self._faces), bool) if mask is None else ~mask
        return ObstacleIndex(self._vertices, self._faces, obstacle)

    def ground_problem(self) -> str | None:
        """Why a walker can stand nowhere on this surface (e.g. every triangle is vertical), or
        None when some walkable triangle has an area seen from above. The one usability rule of
        ``surfwalk info``, ``drive`` and ``view``."""
        seen = self._face_flags[1]  # a non-zero area seen from above
        m = len(self._faces)
        mask = self._walkable
        if mask is None:
            if seen.any():
                return None
            return (
                f"no ground: its {m:,} triangle(s) are all vertical or degenerate "
                "(no area seen from above)"
            )
        if not mask.any():
            return f"no ground: none of the {m:,} triangles is walkable"
        if (seen & mask).any():
            return None
        return (
            f"no ground: its {int(mask.sum()):,} walkable triangle(s) are all vertical or "
            "degenerate (no area seen from above)"
        )

    def check_usable(self) -> None:
        """Raise a SurfaceError naming the surface (its file) when :meth:`ground_problem` says
        a walker can stand nowhere on it."""
        problem = self.ground_problem()
        if problem is not None:
            raise SurfaceError(f"{self._label}: {problem}")

    def _walkable_ids(self) -> NDArray[np.int64] | None:
        """Indices of the walkable faces, or None when every face is."""
        mask = self._walkable
        return np.flatnonzero(mask) if mask is not None and partial(mask) else None

    @property
    def heightfield(self) -> HeightfieldGrid | None:
        """The grid when the surface was made from a heightmap, else None."""
        return self._heightfield

    @cached_property
    def bounds(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """((xmin, ymin, zmin), (xmax, ymax, zmax)) of the vertices used by faces."""
        used = self._vertices[np.unique(self._faces)]
        lo, hi = used.min(axis=0), used.max(axis=0)
        return (
            (float(lo[0]), float(lo[1]), float(lo[2])),
            (float(hi[0]), float(hi[1]), float(hi[2])),
        )

    def _face_cross(self, lo: int = 0, hi: int | None = None) -> NDArray[np.float64]:
        """(k, 3) cross products (v1 - v0) x (v2 - v0) of the faces lo:hi: twice the area times
        the unit normal. Computed when asked, not kept (24 bytes per face): only the two flags
        below are."""
        v, f = self._vertices, self._faces[lo:hi]
        a = v[f[:, 0]]
        e1 = v[f[:, 1]] - a
        e2 = v[f[:, 2]] - a
        # written out: np.cross copies its inputs (astype) and costs twice as much on 2M faces
        out = np.empty_like(e1)
        np.multiply(e1[:, 1], e2[:, 2], out=out[:, 0])
        out[:, 0] -= e1[:, 2] * e2[:, 1]
        np.multiply(e1[:, 2], e2[:, 0], out=out[:, 1])
        out[:, 1] -= e1[:, 0] * e2[:, 2]
        np.multiply(e1[:, 0], e2[:, 1], out=out[:, 2])
        out[:, 2] -= e1[:, 1] * e2[:, 0]
        return out

    @cached_property
    def _face_flags(self) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """(area non-zero, area seen from above non-zero) per face, from the cross products:
        one compiled pass (surface/_kernels.face_flags), no temporaries."""
        from surfwalk.surface import _kernels

        m = len(self._faces)
        area = np.empty(m, dtype=bool)
        seen = np.empty(m, dtype=bool)
        _kernels.face_flags(self._vertices, self._faces, area, seen)
        return area, seen

    @cached_property
    def face_normals(self) -> NDArray[np.float64]:
        """(m, 3) unit normals by winding (right-hand rule); (0, 0, 0) for zero-area faces.

        Not turned up: a face wound clockwise seen from above points down here. Ground hits
        report the normal turned up.
        """
        out = reference.unit_rows(self._face_cross(), 0.0)
        out.setflags(write=False)
        return out

    @cached_property
    def vertex_normals(self) -> NDArray[np.float64]:
        """(n, 3) unit vertex normals for rendering: area-weighted sums of the face normals.

        A vertex whose sum is zero (unused, or only in zero-area faces) gets (0, 0, 1).
        """
        acc = np.zeros_like(self._vertices)
        cross = self._face_cross()  # already weighted by twice the face area
        for corner in range(3):
            np.add.at(acc, self._faces[:, corner], cross)
        out = reference.unit_rows(acc, 0.0)
        out[~np.any(acc != 0.0, axis=1), 2] = 1.0
        out.setflags(write=False)
        return out

    @property
    def default_start(self) -> Start:
        """(x, y, heading) where a walker starts by default.

        Set by the terrain (or file) when it has one; else the middle of the xy bounds when
        there is ground there, else the centroid of the groundable triangle nearest the middle;
        heading 0 (facing +x).
        """
        if self._start is None:
            self._start = self._central_start()
        return self._start

    def _central_start(self) -> Start:
        (x_lo, y_lo, _), (x_hi, y_hi, _) = self.bounds
        cx, cy = 0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi)
        if self.ground(cx, cy) is not None:
            return (cx, cy, 0.0)
        groundable = np.flatnonzero(self._face_flags[1])
        if self._walkable is not None:
            groundable = groundable[self._walkable[groundable]]
        if len(groundable) == 0:
            return (cx, cy, 0.0)
        centroids = self._vertices[self._faces[groundable]].mean(axis=1)
        d2 = (centroids[:, 0] - cx) ** 2 + (centroids[:, 1] - cy) ** 2
        best = centroids[int(np.argmin(d2))]
        return (float(best[0]), float(best[1]), 0.0)

    # ----------------------------------------------------------------------------- queries

    def _index(self, method: str) -> Any:
        """The ground-query index for a method, built on first use."""
        if method not in GROUND_METHODS:
            raise UsageError(
                f"ground method must be one of {', '.join(GROUND_METHODS)}, got {method!r}"
            )
        ids = self._walkable_ids()
        if method == "auto":
            if self._heightfield is not None and ids is None:
                method = "heightfield"
            else:
                method = "grid"
        index = self._indexes.get(method)
        if index is not None:
            return index
        if method == "heightfield":
            hf = self._heightfield
            if hf is None:
                raise UsageError(
                    f"{self._name}: method 'heightfield' needs a surface made from a heightmap"
                )
            index = HeightfieldIndex(hf.z, hf.dx, hf.dy, hf.x0, hf.y0)
            if ids is not None and self._walkable is not None:
                index = _WalkableHeightfield(index, self._index("grid"), self._walkable)
        elif method == "grid":
            v = self._vertices
            if ids is None:
                index = GridIndex(v, self._faces, share_vertices=True)
            else:
                index = GridIndex(v, self._faces[ids], face_ids=ids, share_vertices=True)
        else:
            index = _ReferenceIndex(
                self._vertices, self._faces, np.arange(len(self._faces)) if ids is None else ids
            )
        self._indexes[method] = index
        return index

    def ground(
        self, x: float, y: float, z_ref: float = math.inf, *, method: str = "auto"
    ) -> GroundHit | None:
        """The highest ground under (x, y) at or below z_ref, or None where there is none.

        ``method`` selects the query path (see GROUND_METHODS); all give the same answer.
        Arguments that are not numbers raise a UsageError.
        """
        # the per-frame call: the default path skips the method lookup once its index exists
        query = self._auto_query
        if query is None or method != "auto":
            query = self._index(method).query
            if method == "auto":
                self._auto_query = query
        try:  # the grid index's kernel takes ints and floats as they are (one signature)
            z, nx, ny, nz, face = query(x, y, z_ref)
        except (TypeError, ValueError, OverflowError):
            z, nx, ny, nz, face = _query_numbers(query, x, y, z_ref)
        if face < 0:
            return None
        # tuple.__new__ is GroundHit(z, normal, face) without the keyword handling (2x faster)
        return _new_tuple(GroundHit, (z, _array((nx, ny, nz)), face))

    def ground_batch(
        self, xy: ArrayLike, z_ref: ArrayLike | None = None, *, method: str = "auto"
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
        """Ground under many points.

        Parameters
        ----------
        xy : (N, 2) float
            Query points.
        z_ref : None, float or (N,) float
            Highest admissible ground height; None means +inf.
        method : str
            Query path (see GROUND_METHODS).

        Returns
        -------
        z : (N,) float64, NaN where there is no ground
        normal : (N, 3) float64, unit with n_z > 0; NaN where there is no ground
        face : (N,) int64, -1 where there is no ground
        """
        pts = np.asarray(xy, dtype=np.float64)
        if pts.ndim != 2 or pts.shape[1] != 2:
            raise UsageError(f"ground_batch: xy must have shape (N, 2), got {pts.shape}")
        n = pts.shape[0]
        if z_ref is None:
            zr = np.full(n, np.inf)
        else:
            zr_in = np.asarray(z_ref, dtype=np.float64)
            if zr_in.ndim > 1 or (zr_in.ndim == 1 and zr_in.shape[0] != n):
                raise UsageError(
                    f"ground_batch: z_ref must be a number or have shape ({n},), got {zr_in.shape}"
                )
            zr = np.ascontiguousarray(np.broadcast_to(zr_in, (n,)))
        x = np.ascontiguousarray(pts[:, 0])
        y = np.ascontiguousarray(pts[:, 1])
        z, normal, face = self._index(method).query_batch(x, y, zr)
        return z, normal, face

    def __repr__(self) -> str:
        kind = " heightfield" if self._heightfield is not None else ""
        walk = "" if self._walkable is None else f", {int(self._walkable.sum())} walkable"
        return (
            f"Surface({self._name!r},{kind} {len(self._vertices)} vertices, "
            f"{len(self._faces)} triangles{walk})"
        )


def _query_numbers(
    query: Any, x: Any, y: Any, z_ref: Any
) -> tuple[float, float, float, float, int]:
    """query(float(x), float(y), float(z_ref)) for anything float() takes (numpy scalars and
    0-d arrays, Fractions, ...), or a UsageError naming the arguments."""
    try:
        args = float(x), float(y), float(z_ref)
    except (TypeError, ValueError, OverflowError):
        raise UsageError(
            f"ground: x, y and z_ref must be numbers, got x={x!r}, y={y!r}, z_ref={z_ref!r}"
        ) from None
    hit: tuple[float, float, float, float, int] = query(*args)
    return hit


def _as_start(start: Start | Sequence[float], name: str) -> Start:
    try:
        x, y, heading = (float(v) for v in start)
    except (TypeError, ValueError):
        raise SurfaceError(
            f"{name}: default_start must be (x, y, heading), got {start!r}"
        ) from None
    if not all(math.isfinite(v) for v in (x, y, heading)):
        raise SurfaceError(f"{name}: default_start must be finite, got {start!r}")
    return (x, y, heading)


def _within_magnitude(v: NDArray[np.float64]) -> bool:
    """Every coordinate finite and within MAX_COORDINATE_M: two reductions, no temporaries
    (a NaN makes min or max NaN, and the comparison false)."""
    return bool(-MAX_COORDINATE_M <= v.min() and v.max() <= MAX_COORDINATE_M)


def _check_magnitude(v: NDArray[np.float64], name: str) -> None:
    """Refuse coordinates beyond MAX_COORDINATE_M (their products would overflow)."""
    if _within_magnitude(v):
        return
    big = np.abs(v) > MAX_COORDINATE_M
    if big.any():
        i, axis = np.argwhere(big)[0]
        raise SurfaceError(
            f"{name}: vertex {int(i)} has {'xyz'[axis]} = {v[i, axis]:g} m, beyond the "
            f"±{MAX_COORDINATE_M:g} m a surface may span (the ground arithmetic would overflow)"
        )


def _validated(
    vertices: ArrayLike, faces: ArrayLike, name: str
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Copies of the arrays as float64 (n, 3) and int64 (m, 3), or a one-line SurfaceError."""
    try:
        v = np.array(vertices, dtype=np.float64)
    except (TypeError, ValueError):
        raise SurfaceError(f"{name}: vertices are not an array of numbers") from None
    f_in = np.asarray(faces)
    if f_in.size and not np.issubdtype(f_in.dtype, np.integer):
        raise SurfaceError(f"{name}: faces must be integer vertex indices, got dtype {f_in.dtype}")
    if v.size == 0 or f_in.size == 0:
        raise SurfaceError(
            f"{name}: empty mesh ({len(v) if v.ndim else 0} vertices, {len(f_in) if f_in.ndim else 0} triangles)"
        )
    if v.ndim != 2 or v.shape[1] != 3:
        raise SurfaceError(f"{name}: vertices must have shape (n, 3), got {v.shape}")
    if f_in.ndim != 2 or f_in.shape[1] != 3:
        raise SurfaceError(f"{name}: faces must have shape (m, 3), got {f_in.shape}")
    if not _within_magnitude(v):  # the common case passes without temporaries
        bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
        if len(bad):
            raise SurfaceError(
                f"{name}: {len(bad)} vertex(es) are NaN or infinite (first: vertex {int(bad[0])})"
            )
        _check_magnitude(v, name)
    if f_in.dtype.kind == "u" and f_in.max() > np.iinfo(np.int64).max:
        raise SurfaceError(f"{name}: face index {int(f_in.max())} is past the {len(v)} vertices")
    f = np.array(f_in, dtype=np.int64)
    if f.min() < 0:
        count = int(np.count_nonzero((f < 0).any(axis=1)))
        raise SurfaceError(
            f"{name}: {count} face(s) have negative vertex indices (min {int(f.min())})"
        )
    if f.max() >= len(v):
        count = int(np.count_nonzero((f >= len(v)).any(axis=1)))
        raise SurfaceError(
            f"{name}: {count} face(s) point past the {len(v)} vertices (max index {int(f.max())})"
        )
    return v, f
