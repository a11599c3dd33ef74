"""Geometry of the bodies for the BEM computation: descriptions, Capytaine meshes, hydrostatics.

A :class:`BodyGeometry` describes one body in the *global* frame (z up, still water at z = 0).
:func:`build_body_meshes` turns it into the Capytaine meshes of its immersed hull (no panel above
z = 0) and, optionally, of the interior lid used to remove irregular frequencies (horizontal, just
below the free surface: z = :func:`lid_z`).
:func:`mesh_hydrostatics` computes the displaced volume, centre of buoyancy and waterplane
integrals of a hull mesh exactly for flat panels, and :func:`pressure_stiffness` the
pressure-only restoring matrix of :mod:`flotilla.hydro.hydrostatics` from them.

Kinds of geometry
-----------------
``box``
    ``parameters = {"length": L, "beam": B, "draft": T}`` [m]: length along global x, beam along
    y, bottom at z = -T, centred horizontally at ``center``. Panels of side at most
    ``panel_size`` (an even number of panels along x and y so that the mesh can use Capytaine's
    reflection symmetries; the panels are the same with or without symmetry).
``cylinder``
    ``parameters = {"radius": R, "draft": T}`` [m]: vertical axis through ``center``.
``mesh``
    ``parameters = {"path": "hull.gdf", "scale": 1.0}``: any file that ``capytaine.load_mesh``
    reads (built in: .gdf, .dat/.mar (Nemoh), .hst, .pnl, .nc; more with meshio or trimesh). The
    file's coordinates are multiplied by ``scale`` (optional, default 1) and translated
    horizontally by ``center``: the file's origin is placed at ``(center[0], center[1], 0)``, its
    z coordinates are kept (the file's z = 0 is the still-water level). The mesh is then clipped
    at z = 0. Its panels are used as they are (``panel_size`` only sets the lid's panels). Normals
    must point out of the body (into the water).

Capytaine 3.0 calls used: ``mesh_parallelepiped`` (with ``reflection_symmetry``),
``mesh_vertical_cylinder``, ``load_mesh``, ``Mesh.extract_lid``, ``Mesh.generate_lid``,
``Mesh.immersed_part``, ``Mesh.merged``, ``translated``.
"""

from __future__ import annotations

import hashlib
import logging
import math
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import BEMError

LOG = logging.getLogger(__name__)

KINDS = ("box", "cylinder", "mesh")
_PARAMETERS = {
    "box": {"required": ("length", "beam", "draft"), "optional": ()},
    "cylinder": {"required": ("radius", "draft"), "optional": ()},
    "mesh": {"required": ("path",), "optional": ("scale",)},
}


@dataclass(frozen=True)
class BodyGeometry:
    """Geometry of one body for the BEM, in the global frame at rest.

    Attributes
    ----------
    name : str
        Name of the body (unique within a BEM run).
    kind : str
        ``"box"``, ``"cylinder"`` or ``"mesh"``.
    parameters : dict
        box: ``length``, ``beam``, ``draft`` [m]; cylinder: ``radius``, ``draft`` [m]; mesh:
        ``path`` (str) and optional ``scale`` (see the module docstring).
    center : (float, float)
        Horizontal position [m] of the geometry's centre (box centre, cylinder axis, origin of the
        mesh file), global frame.
    rotation_center : (float, float, float)
        Reference point of the moments [m], global frame: the body's centre of gravity.
    fixed : bool
        A fixed structure; it takes part in the BEM like any other body.
    """

    name: str
    kind: str
    parameters: dict
    center: tuple[float, float]
    rotation_center: tuple[float, float, float]
    fixed: bool = False

    def validate(self) -> None:
        """Raise :class:`BEMError` naming the offending field when the geometry is unusable."""
        who = f"body {self.name!r}"
        if not isinstance(self.name, str) or not self.name.strip():
            raise BEMError(f"body name must be a non-empty string (got {self.name!r})")
        if "__" in self.name:
            raise BEMError(f"{who}: name must not contain '__' (reserved by Capytaine's DOF names)")
        if self.kind not in KINDS:
            raise BEMError(f"{who}: kind must be one of {list(KINDS)} (got {self.kind!r})")
        if not isinstance(self.parameters, dict):
            raise BEMError(f"{who}: parameters must be a mapping (got {type(self.parameters).__name__})")
        spec = _PARAMETERS[self.kind]
        unknown = set(self.parameters) - set(spec["required"]) - set(spec["optional"])
        if unknown:
            raise BEMError(
                f"{who}: unknown parameters.{sorted(unknown)[0]} for kind {self.kind!r}; expected "
                f"{list(spec['required']) + list(spec['optional'])}")
        for key in spec["required"]:
            if key not in self.parameters:
                raise BEMError(f"{who}: parameters.{key} is required for kind {self.kind!r}")
        if self.kind in ("box", "cylinder"):
            for key in spec["required"]:
                _positive(self.parameters[key], f"{who}: parameters.{key}", "a positive length [m]")
        else:
            path = self.parameters["path"]
            if not isinstance(path, (str, Path)) or not str(path):
                raise BEMError(f"{who}: parameters.path must be a file name (got {path!r})")
            if not Path(path).is_file():
                raise BEMError(f"{who}: parameters.path: mesh file not found: {str(path)!r}")
            if "scale" in self.parameters:
                _positive(self.parameters["scale"], f"{who}: parameters.scale", "a positive factor")
        _finite_vector(self.center, 2, f"{who}: center")
        _finite_vector(self.rotation_center, 3, f"{who}: rotation_center")

    def content_description(self) -> dict:
        """Everything that determines the meshes, for cache keys (mesh files by content hash)."""
        params = {}
        for key, value in sorted(self.parameters.items()):
            if self.kind == "mesh" and key == "path":
                params["path_sha256"] = file_sha256(value)
                params["path_suffix"] = Path(value).suffix.lower()
            else:
                params[key] = float(value)
        return {
            "name": self.name,
            "kind": self.kind,
            "parameters": params,
            "center": [float(c) for c in self.center],
            "rotation_center": [float(c) for c in self.rotation_center],
            "fixed": bool(self.fixed),
        }


def footprint(geometry: BodyGeometry) -> tuple[float, float, float, float] | None:
    """Horizontal bounding box ``(x_min, x_max, y_min, y_max)`` [m] of a box or a cylinder at
    rest, global frame (None for a mesh: its extent is only known once it is read)."""
    p, (x, y) = geometry.parameters, geometry.center
    if geometry.kind == "box":
        return x - p["length"] / 2, x + p["length"] / 2, y - p["beam"] / 2, y + p["beam"] / 2
    if geometry.kind == "cylinder":
        return x - p["radius"], x + p["radius"], y - p["radius"], y + p["radius"]
    return None


def overlapping_bodies(geometries: list[BodyGeometry]) -> tuple[int, int, float] | None:
    """The first pair (i, j) of boxes/cylinders whose hulls overlap at rest and the overlap's
    smaller horizontal width [m], or None. Both hulls reach the water line, so overlapping
    footprints mean intersecting hulls (a cylinder is judged by its bounding square, so two
    cylinders side by side may be flagged up to (1 - 1/sqrt 2) of a radius early)."""
    boxes = [footprint(g) for g in geometries]
    for i in range(len(boxes)):
        for j in range(i):
            a, b = boxes[i], boxes[j]
            if a is None or b is None:
                continue
            dx = min(a[1], b[1]) - max(a[0], b[0])
            dy = min(a[3], b[3]) - max(a[2], b[2])
            if dx > 1e-9 and dy > 1e-9:
                return i, j, min(dx, dy)
    return None


def _positive(value, where: str, what: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise BEMError(f"{where} must be {what} (got {value!r})") from None
    if not math.isfinite(number) or number <= 0.0:
        raise BEMError(f"{where} must be {what} (got {value!r})")
    return number


def _finite_vector(value, n: int, where: str) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise BEMError(f"{where} must be {n} numbers [m] (got {value!r})") from None
    if array.shape != (n,) or not np.all(np.isfinite(array)):
        raise BEMError(f"{where} must be {n} finite numbers [m] (got {value!r})")
    return array


def file_sha256(path) -> str:
    """SHA-256 of a file's content (hex)."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


@contextmanager
def quiet_capytaine(level: int = logging.ERROR):
    """Temporarily raise the level of Capytaine's logger (mesh building is chatty)."""
    logger = logging.getLogger("capytaine")
    previous = logger.level
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.setLevel(previous)


# ---------------------------------------------------------------------------------------------
# Meshes
# ---------------------------------------------------------------------------------------------

def _count(length: float, panel_size: float, *, even: bool = False, minimum: int = 1) -> int:
    if even:
        return max(minimum, 2 * math.ceil(length / (2.0 * panel_size) - 1e-9))
    return max(minimum, math.ceil(length / panel_size - 1e-9))


LID_DEPTH_FRACTION = 0.25
"""The interior lid is at z = -LID_DEPTH_FRACTION * panel_size (see :func:`lid_z`)."""


def lid_z(hull, panel_size: float, omega_max: float | None = None, g: float = 9.81) -> float:
    """Vertical position [m] of the interior lid (irregular-frequency removal) of a hull.

    ``-0.25 panel_size``, limited to half the draft and, when ``omega_max`` is given, to
    Capytaine's ``lowest_lid_position(omega_max)`` (a lid at depth d leaves irregular
    frequencies of the thin layer above it, ``omega^2 = g k coth(k d)``, which must stay above
    ``omega_max``).

    Why not exactly z = 0 nor just below: on the 45 m cuboid (2 m panels) Capytaine 3.0 gave,
    with the lid at z = 0, a smooth but overestimated high-frequency heave damping (1.5 % of the
    peak where it should vanish) and negative damping in finite depth; with the lid at
    0.025-0.05 panel below the surface, isolated spurious spikes (a heave added mass 10 % off at
    1.825 rad/s, heave damping -12 % of its peak at 2.45 rad/s), from the nearly coincident lid
    panels and their free-surface images. At 0.2-0.25 panel the coefficients were smooth for
    panels of 1.5, 2 and 2.5 m.
    """
    mesh = merged_mesh(hull)
    draft = -float(np.min(mesh.vertices[:, 2]))
    depth = min(LID_DEPTH_FRACTION * float(panel_size), 0.5 * draft)
    if omega_max is not None and np.isfinite(omega_max) and omega_max > 0:
        try:
            with np.errstate(all="ignore"):
                lowest = float(mesh.lowest_lid_position(float(omega_max), g=float(g)))
            if np.isfinite(lowest) and lowest < 0:
                depth = min(depth, -lowest)
        except Exception:  # noqa: BLE001 - the limit is a refinement only
            LOG.debug("lowest_lid_position failed", exc_info=True)
    return -depth


def box_meshes(length: float, beam: float, draft: float, center=(0.0, 0.0), *, panel_size: float,
               symmetric: bool = False):
    """Immersed hull (bottom and four sides) and top face (z = 0) of a box.

    With ``symmetric`` the meshes are Capytaine ``ReflectionSymmetricMesh`` objects (the plane
    y = 0 when ``center[1] == 0``, and also x = 0 when ``center == (0, 0)``); otherwise plain
    meshes. The panels are identical either way.
    """
    import capytaine as cpt

    nx = _count(length, panel_size, even=True, minimum=2)
    ny = _count(beam, panel_size, even=True, minimum=2)
    nz = _count(draft, panel_size)
    cx, cy = float(center[0]), float(center[1])
    with quiet_capytaine():
        closed = cpt.mesh_parallelepiped(
            size=(length, beam, draft), center=(0.0, 0.0, -draft / 2.0), resolution=(nx, ny, nz),
            reflection_symmetry=bool(symmetric))
        if not symmetric or abs(cy) > 0.0:
            closed = closed.merged() if symmetric else closed
        closed = closed.translated((cx, cy, 0.0))
        hull, lid = closed.extract_lid(z=0.0)
    return hull, lid


def cylinder_meshes(radius: float, draft: float, center=(0.0, 0.0), *, panel_size: float):
    """Immersed hull (bottom disk and side) and top disk (z = 0) of a vertical cylinder."""
    import capytaine as cpt

    ntheta = max(8, _count(2.0 * math.pi * radius, panel_size, even=True))
    nr = _count(radius, panel_size)
    nz = _count(draft, panel_size)
    with quiet_capytaine():
        closed = cpt.mesh_vertical_cylinder(
            length=draft, radius=radius, center=(float(center[0]), float(center[1]), -draft / 2.0),
            resolution=(nr, ntheta, nz))
        hull, lid = closed.extract_lid(z=0.0)
    return hull, lid


def load_hull_mesh(path, center=(0.0, 0.0), scale: float = 1.0):
    """Mesh file loaded with Capytaine, scaled, translated by ``center`` and clipped at z = 0."""
    import capytaine as cpt
    from capytaine.meshes.meshes import Mesh

    path = Path(path)
    try:
        with quiet_capytaine():
            mesh = cpt.load_mesh(path, file_format=path.suffix.lstrip(".") or None)
    except Exception as exc:  # noqa: BLE001 - any reader failure is the user's file
        raise BEMError(f"cannot read mesh file {str(path)!r} with capytaine.load_mesh: {exc}") from exc
    with quiet_capytaine():
        if hasattr(mesh, "merged"):
            mesh = mesh.merged()
        if scale != 1.0:
            mesh = Mesh(mesh.vertices * float(scale), mesh.faces, name=mesh.name)
        mesh = mesh.translated((float(center[0]), float(center[1]), 0.0))
        mesh = mesh.immersed_part()
        if mesh.nb_faces > 0:
            # A closed file (deck at z = 0) keeps its deck panels after clipping: drop them, the
            # BEM hull is the wetted surface only.
            mesh, deck = mesh.extract_lid(z=0.0)
            if deck.nb_faces > 0:
                LOG.info("mesh file %s: removed %d panels lying on the free surface z = 0",
                         path, deck.nb_faces)
    if mesh.nb_faces == 0:
        raise BEMError(f"mesh file {str(path)!r} has no panel below the free surface z = 0 "
                       f"(check the file's z coordinates and parameters.scale)")
    return mesh


def build_body_meshes(geometry: BodyGeometry, *, panel_size: float, lid: bool = True,
                      symmetric: bool = False, omega_max: float | None = None, g: float = 9.81):
    """(hull, lid or None) Capytaine meshes of a body, in global coordinates.

    The lid (when ``lid``) is horizontal at :func:`lid_z`: the top face of a box or cylinder
    moved down, or ``Mesh.generate_lid`` for a mesh file. ``symmetric`` asks for
    reflection-symmetric box meshes (ignored for other kinds).
    """
    geometry.validate()
    p = geometry.parameters
    if geometry.kind == "box":
        hull, top = box_meshes(float(p["length"]), float(p["beam"]), float(p["draft"]),
                               geometry.center, panel_size=panel_size, symmetric=symmetric)
    elif geometry.kind == "cylinder":
        hull, top = cylinder_meshes(float(p["radius"]), float(p["draft"]), geometry.center,
                                    panel_size=panel_size)
    else:
        hull = load_hull_mesh(p["path"], geometry.center, float(p.get("scale", 1.0)))
        top = None
    if not lid:
        return hull, None
    z = lid_z(hull, panel_size, omega_max, g)
    with quiet_capytaine():
        if top is not None:
            lid_mesh = top.translated((0.0, 0.0, z))
        else:
            lid_mesh = hull.generate_lid(z=z, faces_max_radius=panel_size / math.sqrt(2.0))
    if lid_mesh.nb_faces == 0:
        LOG.info("body %r: no interior free surface, no lid", geometry.name)
        return hull, None
    return hull, lid_mesh


def merged_mesh(mesh):
    """A plain Capytaine ``Mesh`` with all the panels of a (possibly symmetric) mesh."""
    return mesh.merged() if type(mesh).__name__ != "Mesh" else mesh


# ---------------------------------------------------------------------------------------------
# Hydrostatics, exact for flat panels
# ---------------------------------------------------------------------------------------------

def mesh_hydrostatics(mesh, point=(0.0, 0.0, 0.0)) -> dict:
    """Volume, centre of buoyancy and waterplane integrals of an immersed hull mesh.

    The hull is the wetted surface only (clipped at z = 0, outward normals, open at the
    waterplane). Each panel is split into triangles; the volume is the sum of the signed
    tetrahedra with apex at the origin (which lies in the waterplane, so the waterplane closes the
    surface without contributing), and the waterplane integrals follow from the divergence
    theorem, ``int_WP f dS = - sum int_panel f n_z dS``, with a quadrature exact for the degree-2
    polynomials needed. Everything is exact for flat panels (Capytaine's own
    ``waterplane_integral`` uses one point per panel, which underestimates the second moments by
    about ``panel_size^2 / 12`` times the waterplane area).

    Returns a dict with ``volume`` [m^3], ``center_of_buoyancy`` (3,) [m], and the waterplane
    ``area``, ``sx``, ``sy``, ``ixx``, ``iyy``, ``ixy`` relative to ``point`` (see
    :mod:`flotilla.hydro.hydrostatics`).
    """
    m = merged_mesh(mesh)
    vertices = np.asarray(m.vertices, dtype=float)
    faces = np.asarray(m.faces, dtype=int)
    if faces.size == 0:
        raise BEMError("cannot compute hydrostatics of an empty mesh")
    if np.max(vertices[:, 2]) > 1e-6 * max(1.0, np.ptp(vertices[:, 2])):
        raise BEMError("hydrostatics need a hull mesh clipped at the free surface z = 0")
    tri = np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]])
    a, b, c = vertices[tri[:, 0]], vertices[tri[:, 1]], vertices[tri[:, 2]]
    # Volume and centre of buoyancy: tetrahedra (0, a, b, c).
    six_v = np.einsum("ij,ij->i", a, np.cross(b, c))
    volume = six_v.sum() / 6.0
    if not volume > 0.0:
        raise BEMError(f"the hull mesh encloses a non-positive volume ({volume:.6g} m^3): "
                       f"are its normals pointing into the body, or is it not closed?")
    center_of_buoyancy = (six_v[:, None] * (a + b + c)).sum(axis=0) / 4.0 / 6.0 / volume
    # Waterplane integrals: projected signed areas n_z dS of the triangles.
    nz_area = 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    p = np.asarray(point, dtype=float)
    # Edge-midpoint rule: exact for polynomials of degree 2 on a triangle.
    mids = [(a + b) / 2.0 - p, (b + c) / 2.0 - p, (c + a) / 2.0 - p]

    def integral(f):
        return -float(np.sum(nz_area * sum(f(q) for q in mids) / 3.0))

    return {
        "volume": float(volume),
        "center_of_buoyancy": center_of_buoyancy,
        "area": integral(lambda q: 1.0),
        "sx": integral(lambda q: q[:, 0]),
        "sy": integral(lambda q: q[:, 1]),
        "ixx": integral(lambda q: q[:, 1] ** 2),
        "iyy": integral(lambda q: q[:, 0] ** 2),
        "ixy": integral(lambda q: q[:, 0] * q[:, 1]),
        "point": p,
    }


def pressure_stiffness(hydrostatics: dict, rho: float, g: float) -> np.ndarray:
    """Pressure-only 6x6 hydrostatic stiffness about ``hydrostatics["point"]`` (no gravity term).

    Formulas of :mod:`flotilla.hydro.hydrostatics` (Newman 1977, sec. 6.16).
    """
    h = hydrostatics
    rg = rho * g
    v = h["volume"]
    xb, yb, zb = np.asarray(h["center_of_buoyancy"]) - h["point"]
    C = np.zeros((6, 6))
    C[2, 2] = rg * h["area"]
    C[2, 3] = C[3, 2] = rg * h["sy"]
    C[2, 4] = C[4, 2] = -rg * h["sx"]
    C[3, 3] = rg * (h["ixx"] + v * zb)
    C[4, 4] = rg * (h["iyy"] + v * zb)
    C[3, 4] = C[4, 3] = -rg * h["ixy"]
    C[3, 5] = -rg * v * xb
    C[4, 5] = -rg * v * yb
    return C
