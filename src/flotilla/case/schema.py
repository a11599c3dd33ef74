"""The case file: a YAML description of a simulation, validated with pydantic.

Every model rejects unknown keys. Angles are in degrees in the case file (converted to radians
when the model is compiled); everything else is SI. Points and centres of gravity are global
coordinates of the bodies at rest (before any initial displacement). The reference of every key is
``docs/case_file.md``.
"""

from __future__ import annotations

import math
import re
from typing import Annotated, ClassVar, Literal, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_validator


def _not_boolean(value):
    """YAML ``true``/``false`` where a number belongs is a mistake, not 1 or 0."""
    if isinstance(value, bool):
        raise ValueError(f"a number is expected here, not the boolean {str(value).lower()}")
    return value


NotBoolean = BeforeValidator(_not_boolean)
"""Refuses booleans in a numeric field (pydantic would otherwise read ``true`` as 1)."""
PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False), NotBoolean]
NonNegativeFloat = Annotated[float, Field(ge=0, allow_inf_nan=False), NotBoolean]
FiniteFloat = Annotated[float, Field(allow_inf_nan=False), NotBoolean]
Vector3 = Annotated[list[FiniteFloat], Field(min_length=3, max_length=3)]
Vector6 = Annotated[list[FiniteFloat], Field(min_length=6, max_length=6)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# -- environment ------------------------------------------------------------------------------
class Environment(Strict):
    """Water depth [m] (or "infinite"), water density [kg/m^3], gravity [m/s^2]."""

    water_depth: Union[PositiveFloat, Literal["infinite"]] = "infinite"
    water_density: PositiveFloat = 1025.0
    gravity: PositiveFloat = 9.81

    current: "Current | None" = None
    wind: "Wind | None" = None

    @property
    def depth(self) -> float:
        return math.inf if self.water_depth == "infinite" else float(self.water_depth)


class Current(Strict):
    """A steady current: ``speed`` [m/s] at the surface, ``direction`` [deg] where it goes
    (counter-clockwise from +x, the waves' convention) and an optional ``profile``, rows
    ``[z, factor]`` (z [m] <= 0, ordered in z; the speed at z is ``speed * factor``,
    interpolated linearly, held constant beyond the first and last rows)."""

    speed: NonNegativeFloat
    direction: FiniteFloat = 0.0
    profile: Annotated[list[Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]],
                       Field(min_length=1)] | None = None

    @field_validator("profile")
    @classmethod
    def _ordered(cls, value):
        if value is None:
            return value
        z = [row[0] for row in value]
        above = [v for v in z if v > 0.0]
        if above:
            raise ValueError(f"profile depths z must be at or below the still-water surface (z <= 0 m); "
                             f"got z = {above[0]}")
        if any(row[1] < 0.0 for row in value):
            raise ValueError("profile factors must be >= 0")
        steps = [b - a for a, b in zip(z, z[1:])]
        if steps and not (all(d < 0 for d in steps) or all(d > 0 for d in steps)):
            raise ValueError(f"profile rows must be ordered in z (strictly decreasing or increasing); got z = {z}")
        return value


class WindProfileSpec(Strict):
    """The mean wind profile: ``power`` law ``U(z) = U_r (z / z_r)^exponent``, ``log`` law
    ``U(z) = U_r ln(z / z0) / ln(z_r / z0)`` (``roughness`` z0 [m]), or ``npd`` (ISO 19901-1)."""

    type: Literal["power", "log", "npd"] = "power"
    exponent: Annotated[float, Field(gt=0, lt=1), NotBoolean] = 0.12
    roughness: PositiveFloat = 0.0001


class Wind(Strict):
    """Wind: 1-hour mean ``speed`` [m/s] at ``reference_height`` [m above still water],
    ``direction`` [deg] where it goes (counter-clockwise from +x), a gust ``spectrum`` (``none``:
    steady) with its random phases from ``seed``, the mean ``profile`` to other heights, air
    density [kg/m^3]; the gust parameters ``turbulence_intensity`` (Kaimal; API's own rule if
    omitted), ``surface_drag`` (kappa of Davenport and Harris) and ``frequency_max`` [Hz] (top of
    the generated band)."""

    speed: NonNegativeFloat
    direction: FiniteFloat = 0.0
    reference_height: PositiveFloat = 10.0
    spectrum: Literal["none", "api", "npd", "davenport", "harris", "kaimal"] = "none"
    seed: Annotated[int, Field(ge=0), NotBoolean] = 1
    profile: WindProfileSpec = WindProfileSpec()
    air_density: PositiveFloat = 1.225
    turbulence_intensity: Annotated[float, Field(gt=0, lt=1), NotBoolean] | None = None
    surface_drag: PositiveFloat = 0.002
    frequency_max: PositiveFloat = 0.5


# -- hydrodynamics ----------------------------------------------------------------------------
class FrequencyRange(Strict):
    """Evenly spaced circular frequencies [rad/s]."""

    start: PositiveFloat
    stop: PositiveFloat
    count: Annotated[int, Field(ge=2, le=2000), NotBoolean]

    @model_validator(mode="after")
    def _ordered(self):
        if self.stop <= self.start:
            raise ValueError(f"stop ({self.stop}) must be greater than start ({self.start})")
        return self


class BEMSettings(Strict):
    """Capytaine run: frequencies, wave directions [deg], panel size [m]."""

    frequencies: FrequencyRange
    directions: Annotated[list[FiniteFloat], Field(min_length=1)] = [180.0]
    panel_size: PositiveFloat = 2.0
    remove_irregular_frequencies: bool = True
    cache_directory: str | None = None


class SecondOrder(Strict):
    """Second-order wave loads (``docs/case_file.md``): the mean and slowly varying drift
    (``none``, ``mean``, ``newman`` or ``full_qtf``), the sum-frequency force, wave drift damping
    and, where a source has several, which mean drift to use."""

    drift: Literal["none", "mean", "newman", "full_qtf"] = "none"
    sum_frequency: bool = False
    wave_drift_damping: bool = False
    mean_drift_source: Literal["pressure", "momentum", "control_surface", "far_field"] | None = None


class Hydrodynamics(Strict):
    """Where the frequency-domain coefficients come from: exactly one of database, wamit, bem."""

    database: str | None = None
    wamit: str | None = None
    bem: BEMSettings | None = None
    interaction: bool = True
    radiation_cutoff_time: PositiveFloat | None = None
    kernel_time_step: PositiveFloat = 0.05
    kernel_tolerance: Annotated[float, Field(gt=0, lt=1), NotBoolean] = 0.01
    infinite_frequency_added_mass: Literal["fitted", "database"] = "fitted"
    second_order: SecondOrder = SecondOrder()

    @model_validator(mode="after")
    def _one_source(self):
        given = [k for k in ("database", "wamit", "bem") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of 'database' (Capytaine netCDF), 'wamit' (path prefix) or "
                f"'bem' (Capytaine run); got {given or 'none'}")
        return self


# -- bodies -----------------------------------------------------------------------------------
class BoxGeometry(Strict):
    length: PositiveFloat
    beam: PositiveFloat
    draft: PositiveFloat
    center: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = None


class CylinderGeometry(Strict):
    radius: PositiveFloat
    draft: PositiveFloat
    center: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = None


class MeshGeometry(Strict):
    path: str
    center: Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)] | None = None


class Geometry(Strict):
    """Exactly one of box, cylinder, mesh. ``center`` is the horizontal position [m] of the
    geometry's origin (default: the body's centre of gravity)."""

    box: BoxGeometry | None = None
    cylinder: CylinderGeometry | None = None
    mesh: MeshGeometry | None = None

    @model_validator(mode="after")
    def _one_kind(self):
        given = [k for k in ("box", "cylinder", "mesh") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of 'box', 'cylinder', 'mesh'; got {given or 'none'}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in ("box", "cylinder", "mesh") if getattr(self, k) is not None)

    @property
    def parameters(self) -> BoxGeometry | CylinderGeometry | MeshGeometry:
        return getattr(self, self.kind)


Matrix6 = Annotated[list[Vector6], Field(min_length=6, max_length=6)]


class AdditionalDamping(Strict):
    """Linear [N s/m, N m s/rad] and quadratic [N s^2/m^2, N m s^2/rad^2] damping about the CoG:
    6 diagonal values or a 6 x 6 matrix each."""

    linear: Union[Vector6, Matrix6, None] = None
    quadratic: Union[Vector6, Matrix6, None] = None


class DimensionlessCoefficients(Strict):
    """Scaling of dimensionless (OCIMF-style) hull-load coefficients C_k into the dimensional
    ``c_k = 1/2 rho C_k A_k`` of the forces and ``c_k = 1/2 rho C_k A_m L`` of the moments:
    ``density`` [kg/m^3] (default: the water's for a current load, the air's for a wind load),
    ``areas`` [A_x, A_y, A_z] [m^2] of the three forces, ``moment_area`` A_m [m^2] (default A_y,
    OCIMF's lateral area) and ``length`` L [m] (OCIMF: length between perpendiculars)."""

    density: PositiveFloat | None = None
    areas: Annotated[list[PositiveFloat], Field(min_length=3, max_length=3)]
    moment_area: PositiveFloat | None = None
    length: PositiveFloat


class HullLoad(Strict):
    """Current or wind load coefficients of a body against the direction of the relative flow.

    ``table``: rows ``[angle, c_x, c_y, c_z, c_mx, c_my, c_mz]`` (or the path of a CSV file of
    such rows, an optional header line) with the angle [deg] in which the relative flow goes,
    counter-clockwise from the body's x axis, spanning 360 deg (0 to 360, -180 to 180, ...), or
    0 to 180 deg with ``symmetric: true`` (mirrored about the body's x-z plane); the load is
    ``F_k = c_k |u_rel|^2`` [N/(m/s)^2, N m/(m/s)^2] in the body's heading axes about
    ``load_point`` (body axes relative to the CoG [m]; default the CoG). ``dimensionless``:
    the table holds OCIMF-style coefficients (scaled as described there). ``reference_z`` [m]:
    the height at which the flow speed is taken (wind: default ``reference_height``; current:
    default 0, the surface). ``yaw_rate_coefficient`` [N m s^2]: a yaw moment
    ``-c_r |r| r`` of the yaw rate r. ``relative_velocity``: the flow relative to the body's
    velocity (default) or to the earth."""

    table: Union[Annotated[list[Annotated[list[FiniteFloat], Field(min_length=7, max_length=7)]],
                           Field(min_length=2)], str]
    symmetric: bool = False
    dimensionless: DimensionlessCoefficients | None = None
    load_point: Vector3 | None = None
    reference_z: FiniteFloat | None = None
    yaw_rate_coefficient: NonNegativeFloat = 0.0
    relative_velocity: bool = True


class Shielding(Strict):
    """Shielding of this body's hull loads by another body upstream (off unless given).

    ``by``: the shielding body; ``flows``: which loads it reduces; ``factors``: rows
    ``[angle, factor]``, the angle [deg] of the line from the shielding body's CoG to this body's
    CoG, counter-clockwise from the direction the flow goes (0: this body directly downstream),
    spanning 360 deg with equal end rows, the factor (>= 0) multiplying this body's load;
    ``max_distance`` [m]: beyond this horizontal distance between the CoGs the factor is 1."""

    by: str
    flows: Annotated[list[Literal["current", "wind"]], Field(min_length=1)] = ["current", "wind"]
    factors: Annotated[list[Annotated[list[FiniteFloat], Field(min_length=2, max_length=2)]], Field(min_length=2)]
    max_distance: PositiveFloat | None = None

    @field_validator("factors")
    @classmethod
    def _non_negative(cls, value):
        if any(row[1] < 0.0 for row in value):
            raise ValueError("shielding factors must be >= 0")
        return value


class InitialConditions(Strict):
    """Offsets from the rest position at t = 0: displacement (x, y, z [m], roll, pitch, yaw
    Euler angles [deg]) and velocity (u, v, w [m/s] of the CoG and the angular velocity about
    global x, y, z [deg/s])."""

    displacement: Vector6 = [0.0] * 6
    velocity: Vector6 = [0.0] * 6


Matrix3 = Annotated[list[Vector3], Field(min_length=3, max_length=3)]


class Body(Strict):
    name: Annotated[str, Field(min_length=1)]
    hydrodynamics_name: Union[str, Annotated[int, NotBoolean], None] = None
    geometry: Geometry | None = None
    mass: PositiveFloat
    center_of_gravity: Vector3
    radii_of_gyration: Vector3 | None = None
    inertia: Matrix3 | None = None
    additional_damping: AdditionalDamping | None = None
    initial_conditions: InitialConditions | None = None
    dry: bool = False
    fixed: bool = False
    current_load: HullLoad | None = None
    wind_load: HullLoad | None = None
    shielding: list[Shielding] = []

    @field_validator("radii_of_gyration")
    @classmethod
    def _positive_radii(cls, value):
        if value is not None and any(r <= 0 for r in value):
            raise ValueError(f"radii of gyration must be positive [m], got {value}")
        return value

    @model_validator(mode="after")
    def _inertia_given_once(self):
        if (self.radii_of_gyration is None) == (self.inertia is None):
            raise ValueError("give exactly one of 'radii_of_gyration' [m] or 'inertia' (3x3 [kg m^2])")
        return self


# -- connections ------------------------------------------------------------------------------
def _check_ends(connection, length_key: str):
    """A spring's or hawser's second end: ``anchor`` or ``to_body`` with ``to_point``; at most
    one of ``pretension`` and ``length_key`` (the unstretched length)."""
    if (connection.anchor is None) == (connection.to_body is None):
        raise ValueError("give either 'anchor' (a fixed point) or 'to_body' with 'to_point'")
    if connection.to_body is not None and connection.to_point is None:
        raise ValueError("'to_body' needs 'to_point' (global coordinates at t = 0)")
    if connection.pretension is not None and getattr(connection, length_key) is not None:
        raise ValueError(f"give 'pretension' or {length_key!r}, not both")
    return connection


class SpringConnection(Strict):
    """Linear spring (seed 001 eq. 16-19) from ``point`` on ``body`` to a fixed ``anchor`` or to
    ``to_point`` on ``to_body``; ``pretension`` [N] or ``relaxation_length`` [m]."""

    type: Literal["spring"]
    name: Annotated[str, Field(min_length=1)]
    body: str
    point: Vector3
    anchor: Vector3 | None = None
    to_body: str | None = None
    to_point: Vector3 | None = None
    stiffness: PositiveFloat
    pretension: NonNegativeFloat | None = None
    relaxation_length: NonNegativeFloat | None = None
    tension_only: bool = False

    @model_validator(mode="after")
    def _ends(self):
        return _check_ends(self, "relaxation_length")


class LineSegmentSpec(Strict):
    """One segment of a catenary line, from the anchor up: unstretched length [m], weight in
    water per length [N/m] (positive sinks, negative buoyant), axial stiffness EA [N], point
    load at its upper joint [N] (clump weight > 0, buoy < 0)."""

    length: PositiveFloat
    weight: FiniteFloat
    stiffness: PositiveFloat
    load_at_top: FiniteFloat = 0.0


class CatenaryConnection(Strict):
    """Quasi-static elastic catenary mooring line from a fixed ``anchor`` (global [m]; the seabed
    is at its height unless ``seabed_z`` [m] is given) to ``fairlead`` on ``body`` (global at
    rest [m]): one segment (``length`` [m], ``weight`` [N/m in water], ``stiffness`` EA [N]) or
    ``segments`` from the anchor up; seabed contact and friction coefficient."""

    type: Literal["catenary"]
    name: Annotated[str, Field(min_length=1)]
    body: str
    fairlead: Vector3
    anchor: Vector3
    length: PositiveFloat | None = None
    weight: FiniteFloat | None = None
    stiffness: PositiveFloat | None = None
    segments: Annotated[list[LineSegmentSpec], Field(min_length=1)] | None = None
    seabed_z: FiniteFloat | None = None
    seabed_contact: bool = True
    friction: NonNegativeFloat = 0.0

    @model_validator(mode="after")
    def _one_description(self):
        single = [self.length, self.weight, self.stiffness]
        if self.segments is None and any(v is None for v in single):
            raise ValueError("give 'length' [m], 'weight' [N/m] and 'stiffness' [N], or 'segments'")
        if self.segments is not None and any(v is not None for v in single):
            raise ValueError("give either 'segments' or 'length', 'weight', 'stiffness', not both")
        return self

    def segment_list(self) -> list[LineSegmentSpec]:
        if self.segments is not None:
            return list(self.segments)
        return [LineSegmentSpec(length=self.length, weight=self.weight, stiffness=self.stiffness)]


def _table_message(message: str, x_name: str, y_name: str) -> str:
    """A message of ``forces.tables`` with its columns ``x``, ``y`` called by their case-file keys."""
    message = message.split(": ", 1)[-1]
    message = re.sub(r"\bx_max\b", "valid_to", message)
    return re.sub(r"\by\b", y_name, re.sub(r"\bx\b", x_name, message))


class _CurveSpec(Strict):
    """A characteristic: a table of the argument (in m or in %) against the load, or a polynomial
    ``sum c_k x^k`` of either argument, valid up to ``valid_to`` (linear beyond)."""

    _ARGUMENTS: ClassVar[tuple[str, str]] = ("", "")
    _LOAD: ClassVar[str] = ""

    polynomial: Annotated[list[FiniteFloat], Field(min_length=1)] | None = None
    of: str | None = None
    valid_to: PositiveFloat | None = None

    def _given(self) -> list[str]:
        return [k for k in (*self._ARGUMENTS, "polynomial") if getattr(self, k) is not None]

    @model_validator(mode="after")
    def _one_curve(self):
        from ..forces.tables import check_polynomial, check_table
        given = self._given()
        load = getattr(self, self._LOAD)
        if len(given) != 1:
            raise ValueError(f"give exactly one of {list(self._ARGUMENTS)} (a table, with {self._LOAD!r}) or "
                             f"'polynomial' (coefficients c_1..c_K of sum c_k x^k); got {given or 'none'}")
        if given[0] == "polynomial":
            if load is not None or self.of not in self._ARGUMENTS:
                raise ValueError(f"a polynomial needs 'of' = one of {list(self._ARGUMENTS)} (its argument) "
                                 f"and no {self._LOAD!r} table")
            if self.polynomial[0] < 0:
                raise ValueError(f"the stiffness at zero {self.of}, c_1 = {self.polynomial[0]:g}, is negative; "
                                 f"the curve must be non-decreasing (got polynomial {self.polynomial})")
            try:
                check_polynomial(self.polynomial, "", math.inf if self.valid_to is None else self.valid_to)
            except ValueError as exc:
                raise ValueError(_table_message(str(exc), self.of, self._LOAD)) from None
        else:
            if load is None or self.of is not None or self.valid_to is not None:
                raise ValueError(f"a table {given[0]!r} needs {self._LOAD!r} (same length), and no 'of' or 'valid_to'")
            try:
                check_table(getattr(self, given[0]), load, "")
            except ValueError as exc:
                raise ValueError(_table_message(str(exc), given[0], self._LOAD)) from None
        return self

    @property
    def argument(self) -> str:
        """The argument's key: the first of ``_ARGUMENTS`` (in m) or the second (in %)."""
        given = self._given()[0]
        return self.of if given == "polynomial" else given

    def curve(self):
        """The :class:`~flotilla.forces.tables.Curve`."""
        from ..forces.tables import Curve
        if self.polynomial is not None:
            return Curve.polynomial(self.polynomial, x_max=self.valid_to)
        return Curve.table(getattr(self, self.argument), getattr(self, self._LOAD))


class TensionCurve(_CurveSpec):
    """Tension [N] against the elongation [m] or the strain [% of the unstretched length]."""

    _ARGUMENTS: ClassVar[tuple[str, str]] = ("elongation", "strain_percent")
    _LOAD: ClassVar[str] = "tension"

    elongation: list[FiniteFloat] | None = None
    strain_percent: list[FiniteFloat] | None = None
    tension: list[FiniteFloat] | None = None


class FenderCurve(_CurveSpec):
    """Reaction [N] against the deflection [m] or [% of the fender's height]."""

    _ARGUMENTS: ClassVar[tuple[str, str]] = ("deflection", "deflection_percent")
    _LOAD: ClassVar[str] = "force"

    deflection: list[FiniteFloat] | None = None
    deflection_percent: list[FiniteFloat] | None = None
    force: list[FiniteFloat] | None = None


class HawserConnection(Strict):
    """Hawser or mooring line, tension only, with a nonlinear ``tension_curve``: from ``point`` on
    ``body`` to a fixed ``anchor`` (bollard) or to ``to_point`` on ``to_body`` (global at rest
    [m]); linear ``damping`` [N s/m] along the line while taut; ``pretension`` [N] or
    ``unstretched_length`` [m]; ``breaking_load`` [N]: the line fails at that tension."""

    type: Literal["hawser"]
    name: Annotated[str, Field(min_length=1)]
    body: str
    point: Vector3
    anchor: Vector3 | None = None
    to_body: str | None = None
    to_point: Vector3 | None = None
    tension_curve: TensionCurve
    damping: NonNegativeFloat = 0.0
    pretension: NonNegativeFloat | None = None
    unstretched_length: PositiveFloat | None = None
    breaking_load: PositiveFloat | None = None

    @model_validator(mode="after")
    def _ends(self):
        return _check_ends(self, "unstretched_length")


class FenderConnection(Strict):
    """Fender, compression only: ``point`` on ``body`` meets a fender mounted on the plane through
    ``plane_point`` with unit ``plane_normal`` (pointing from the fender towards ``body``), fixed
    to the earth or moving with ``plane_body``; ``height`` [m] uncompressed; ``force_curve``;
    viscous ``damping`` [N s/m]; Coulomb ``friction`` regularised by ``friction_velocity`` [m/s]."""

    type: Literal["fender"]
    name: Annotated[str, Field(min_length=1)]
    body: str
    point: Vector3
    plane_point: Vector3
    plane_normal: Vector3
    plane_body: str | None = None
    height: PositiveFloat
    force_curve: FenderCurve
    damping: NonNegativeFloat = 0.0
    friction: NonNegativeFloat = 0.0
    friction_velocity: PositiveFloat = 0.01

    @field_validator("plane_normal")
    @classmethod
    def _non_zero(cls, value):
        if not any(v != 0 for v in value):
            raise ValueError("the normal must be a non-zero vector")
        return value


Connection = Annotated[Union[SpringConnection, CatenaryConnection, HawserConnection, FenderConnection],
                       Field(discriminator="type")]


# -- joints -----------------------------------------------------------------------------------
class JointBase(Strict):
    """A joint between ``bodies: [a, b]`` or, with one name, between the earth and that body;
    ``point`` global at rest [m]."""

    name: Annotated[str, Field(min_length=1)]
    bodies: Annotated[list[str], Field(min_length=1, max_length=2)]
    point: Vector3


class HingeJoint(JointBase):
    """One relative rotation about ``axis`` (global at rest) through ``point``; a rotational
    spring [N m/rad] and damper [N m s/rad] act on the hinge angle."""

    type: Literal["hinge"]
    axis: Vector3
    stiffness: NonNegativeFloat = 0.0
    damping: NonNegativeFloat = 0.0


class PrismaticJoint(JointBase):
    """One relative translation along ``axis`` (global at rest); a linear spring [N/m] and
    damper [N s/m] (for example a PTO) act on the displacement."""

    type: Literal["prismatic"]
    axis: Vector3
    stiffness: NonNegativeFloat = 0.0
    damping: NonNegativeFloat = 0.0


class FixedJoint(JointBase):
    """No relative motion (a weld)."""

    type: Literal["fixed"]


class BallJoint(JointBase):
    """Coincident points, free relative rotation."""

    type: Literal["ball"]


Joint = Annotated[Union[HingeJoint, PrismaticJoint, FixedJoint, BallJoint], Field(discriminator="type")]


class MoorDynLineType(Strict):
    """A MoorDyn line type: volume-equivalent diameter [m], mass per length in air [kg/m],
    axial stiffness EA [N], internal damping [N s] (negative: -zeta, the fraction of critical
    damping of a segment's axial mode), normal/tangential added-mass (can, cat) and drag (cdn,
    cdt) coefficients on that diameter, bending stiffness EI [N m^2]."""

    name: Annotated[str, Field(min_length=1)]
    diameter: PositiveFloat
    mass_per_length: PositiveFloat
    ea: PositiveFloat
    damping: FiniteFloat = -0.8
    can: NonNegativeFloat = 1.0
    cat: NonNegativeFloat = 0.0
    cdn: NonNegativeFloat = 1.2
    cdt: NonNegativeFloat = 0.2
    ei: NonNegativeFloat = 0.0


class MoorDynLine(Strict):
    """A dynamic line from a fixed ``anchor`` (global [m]) to ``fairlead`` on ``body`` (global
    at rest [m]): line type name, unstretched ``length`` [m], number of lumped-mass segments."""

    name: Annotated[str, Field(min_length=1)]
    type: str
    body: str
    fairlead: Vector3
    anchor: Vector3
    length: PositiveFloat
    segments: Annotated[int, Field(ge=1), NotBoolean] = 20


class MoorDynSettings(Strict):
    """Dynamic mooring lines computed by MoorDyn v2, given either as

    - ``input_file``: a MoorDyn v2 input file (whose BODIES section lists one ``Coupled`` body
      per coupled Flotilla body, reference point at that body's centre of gravity) and
      ``bodies``, the Flotilla bodies coupled to MoorDyn's bodies 1, 2, ... (default: every
      body that is not dry, in case order); or
    - ``line_types`` and ``lines`` in the case file (Flotilla writes the MoorDyn input; water
      density, gravity and depth come from ``environment``) with MoorDyn ``options`` (``dtM``,
      ``kBot``, ``cBot``, ``TmaxIC``, ...);

    the coupling interval [s] (MoorDyn is advanced once per accepted step of at most this
    length; its force is held in between), and a settling time [s] during which the lines move
    with the bodies held at their initial position before the simulation starts (for lines whose
    static initial condition MoorDyn cannot solve, typically long grounded chains)."""

    input_file: str | None = None
    bodies: list[str] | None = None
    line_types: list[MoorDynLineType] | None = None
    lines: Annotated[list[MoorDynLine], Field(min_length=1)] | None = None
    options: dict[str, Union[FiniteFloat, str]] = {}
    coupling_interval: PositiveFloat = 0.1
    settle_time: NonNegativeFloat = 0.0

    @model_validator(mode="after")
    def _one_description(self):
        if (self.input_file is None) == (self.lines is None):
            raise ValueError("give either 'input_file' (a MoorDyn v2 input file) or 'lines' with 'line_types'")
        if self.lines is not None:
            if not self.line_types:
                raise ValueError("'lines' need 'line_types'")
            if self.bodies is not None:
                raise ValueError("'bodies' is for 'input_file' only: with 'lines', each line names its body")
            types = [t.name for t in self.line_types]
            for k, line in enumerate(self.lines):
                if line.type not in types:
                    raise ValueError(f"lines[{k}].type: unknown line type {line.type!r}; defined: {types}")
            names = [line.name for line in self.lines]
            repeated = sorted({n for n in names if names.count(n) > 1})
            if repeated:
                raise ValueError(f"line names must be unique; repeated: {repeated}")
        elif self.line_types is not None or self.options:
            raise ValueError("'line_types' and 'options' go with 'lines', not with 'input_file'")
        return self


# -- waves ------------------------------------------------------------------------------------
class RegularWave(Strict):
    """Airy wave: amplitude [m], frequency [rad/s] or period [s], direction [deg] (where the
    waves go, counter-clockwise from +x), phase [deg] of the elevation at the origin."""

    type: Literal["regular"]
    amplitude: NonNegativeFloat
    frequency: PositiveFloat | None = None
    period: PositiveFloat | None = None
    direction: FiniteFloat = 180.0
    phase: FiniteFloat = 0.0

    @model_validator(mode="after")
    def _frequency_or_period(self):
        if (self.frequency is None) == (self.period is None):
            given = "neither" if self.frequency is None else f"frequency {self.frequency} and period {self.period}"
            raise ValueError(f"give exactly one of 'frequency' [rad/s] or 'period' [s]; got {given}")
        return self

    @property
    def omega(self) -> float:
        return self.frequency if self.frequency is not None else 2 * math.pi / self.period


class SpectrumWave(Strict):
    """Long-crested irregular sea: significant height hs [m], peak period tp [s]."""

    type: Literal["jonswap", "pierson_moskowitz"]
    hs: PositiveFloat
    tp: PositiveFloat
    gamma: Annotated[float, Field(ge=1.0, le=20.0), NotBoolean] = 3.3
    direction: FiniteFloat = 180.0
    seed: Annotated[int, Field(ge=0), NotBoolean] = 0
    frequency_min: PositiveFloat | None = None
    frequency_max: PositiveFloat | None = None


class WaveComponentSpec(Strict):
    """One linear wave component: amplitude [m], frequency [rad/s], direction [deg] (where it
    goes, counter-clockwise from +x), phase [deg] of the elevation at the origin at t = 0."""

    amplitude: NonNegativeFloat
    frequency: PositiveFloat
    direction: FiniteFloat = 180.0
    phase: FiniteFloat = 0.0


class ComponentsWave(Strict):
    """A given list of linear components (a bichromatic sea, a discretised spectrum made
    elsewhere, ...): ``eta = sum a cos(k . x - w t + phase)``."""

    type: Literal["components"]
    components: Annotated[list[WaveComponentSpec], Field(min_length=1)]


class StillWater(Strict):
    type: Literal["none"]


Waves = Annotated[Union[RegularWave, SpectrumWave, ComponentsWave, StillWater], Field(discriminator="type")]


# -- simulation -------------------------------------------------------------------------------
class Simulation(Strict):
    """Duration and output interval [s], integrator and tolerances."""

    duration: PositiveFloat
    output_interval: PositiveFloat = 0.5
    ramp_duration: NonNegativeFloat = 0.0
    integrator: Literal["rkv65", "rk4"] = "rkv65"
    rtol: Annotated[float, Field(gt=0, lt=1), NotBoolean] = 1e-6
    atol: PositiveFloat = 1e-8
    time_step: PositiveFloat | None = None
    max_step: PositiveFloat | None = None
    radiation: Literal["auto", "convolution", "state_space"] = "auto"
    start_from: Literal["rest", "equilibrium"] = "rest"

    @model_validator(mode="after")
    def _steps(self):
        if self.integrator == "rk4" and self.time_step is None:
            raise ValueError("integrator 'rk4' needs 'time_step' [s]")
        if self.output_interval > self.duration:
            raise ValueError(
                f"output_interval ({self.output_interval} s) is longer than duration ({self.duration} s)")
        return self


Environment.model_rebuild()


class Case(Strict):
    """A whole simulation case."""

    name: str = "case"
    description: str = ""
    environment: Environment = Environment()
    hydrodynamics: Hydrodynamics | None = None
    bodies: Annotated[list[Body], Field(min_length=1)]
    connections: list[Connection] = []
    moordyn: MoorDynSettings | None = None
    joints: list[Joint] = []
    waves: Waves = StillWater(type="none")
    simulation: Simulation

    @model_validator(mode="after")
    def _names(self):
        names = [b.name for b in self.bodies]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ValueError(f"body names must be unique; repeated: {duplicates}")
        connection_names = [c.name for c in self.connections]
        repeated = sorted({n for n in connection_names if connection_names.count(n) > 1})
        if repeated:
            raise ValueError(f"connection names must be unique; repeated: {repeated}")
        joint_names = [j.name for j in self.joints]
        repeated = sorted({n for n in joint_names if joint_names.count(n) > 1})
        if repeated:
            raise ValueError(f"joint names must be unique; repeated: {repeated}")
        return self
