"""Writer of a MoorDyn v2 input file from a plain description of a mooring system.

The file follows the MoorDyn v2 input format (MoorDyn-C 2.7, ``docs/inputs.rst`` of
FloatingArrayDesign/MoorDyn): sections ``LINE TYPES``, ``BODIES``, ``POINTS``, ``LINES`` and
``OPTIONS`` in this order, each introduced by a dashed header line; table sections have a
column-name and a unit line after the header; the file ends with a dashed line (MoorDyn 2.7.2
reads past the end of the file, and crashes, when the last section is not closed by one).

Every Flotilla body that lines attach to becomes a MoorDyn body of type ``Coupled`` (MoorDyn
body ``k`` is Flotilla's coupled body ``k - 1`` in the order given), with its reference point
at the body's centre of gravity: body-attached points are given in body axes relative to the
CoG. MoorDyn ignores the position, mass and hydrodynamic columns of coupled bodies; the
position written is informational only (the kinematics come from
:class:`~flotilla.lines.moordyn_coupling.MoorDynSystem`).

Descriptions may be mappings (for example read from a case file) or the dataclasses below::

    write_moordyn_input(
        "mooring.dat", water_depth=100.0,
        line_types=[{"name": "chain", "diameter": 0.1, "mass_per_length": 100.0, "ea": 1e9,
                     "damping": -1.0, "can": 1.0, "cat": 0.0, "cdn": 1.2, "cdt": 0.2}],
        points=[{"id": 1, "type": "fixed", "position": (-400, 0, -100)},
                {"id": 2, "type": "coupled", "position": (-10, 0, -5), "body": 1}],
        lines=[{"id": 1, "type": "chain", "point_a": 1, "point_b": 2, "length": 420.0,
                "segments": 20}],
        options={"dtM": 0.002},
        coupled_bodies=["platform"])

Units are SI. Line-type columns map onto MoorDyn v2's ``Diam Mass/m EA BA/-zeta EI Cd Ca CdAx
CaAx`` as ``Cd = Cdn``, ``Ca = Can``, ``CdAx = Cdt``, ``CaAx = Cat``. A negative ``damping``
is MoorDyn's ``-zeta`` (fraction of critical damping of a segment's axial mode).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "CoupledBody",
    "LineType",
    "MooringLine",
    "MooringPoint",
    "KNOWN_OPTIONS",
    "moordyn_input_text",
    "write_moordyn_input",
]


@dataclass(frozen=True)
class LineType:
    """A line property set. diameter [m] (volume-equivalent), mass_per_length [kg/m] in air,
    ea [N], damping BA [N s] (negative: -zeta, MoorDyn's fraction of critical damping),
    can/cat added-mass and cdn/cdt drag coefficients (normal/tangential), ei [N m^2]."""

    name: str
    diameter: float
    mass_per_length: float
    ea: float
    damping: float
    can: float
    cat: float
    cdn: float
    cdt: float
    ei: float = 0.0


@dataclass(frozen=True)
class MooringPoint:
    """A point. type: ``fixed`` (global position, e.g. an anchor), ``coupled`` (attached to
    coupled body ``body``, 1-based, position in body axes relative to the body's CoG; alias
    ``body``/``vessel``) or ``free`` (position is an initial guess). mass [kg], volume [m^3],
    cda [m^2], ca [-] for clump weights and buoys."""

    id: int
    type: str
    position: tuple[float, float, float]
    body: int | None = None
    mass: float = 0.0
    volume: float = 0.0
    cda: float = 0.0
    ca: float = 0.0


@dataclass(frozen=True)
class MooringLine:
    """A line from point ``point_a`` (anchor end, MoorDyn's end A) to ``point_b`` (fairlead
    end, end B): unstretched ``length`` [m] in ``segments`` lumped-mass segments."""

    id: int
    type: str
    point_a: int
    point_b: int
    length: float
    segments: int
    outputs: str = "-"


@dataclass(frozen=True)
class CoupledBody:
    """A Flotilla body as a MoorDyn coupled body (reference point = CoG). ``position`` [m] is
    written for information only."""

    name: str = ""
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)


# MoorDyn-C 2.7 option keys (case-insensitive) -> the spelling written to the file. Aliases
# that MoorDyn itself does not recognise (``rhoW`` is MoorDyn-F's name) are translated.
KNOWN_OPTIONS: dict[str, str] = {
    "writelog": "writeLog", "dtm": "dtM", "cfl": "CFL", "tscheme": "tScheme",
    "g": "g", "gravity": "g", "rho": "rho", "rhow": "rho", "wtrdnsty": "rho",
    "wtrdpth": "WtrDpth", "kbot": "kBot", "kb": "kBot", "cbot": "cBot", "cb": "cBot",
    "dtic": "dtIC", "icdt": "dtIC", "tmaxic": "TmaxIC", "ictmax": "TmaxIC",
    "cdscaleic": "CdScaleIC", "icdfac": "CdScaleIC", "threshic": "threshIC",
    "icthresh": "threshIC", "icgendynamic": "ICgenDynamic", "icfile": "ICfile",
    "wavekin": "WaveKin", "dtwave": "dtWave", "currents": "Currents",
    "unifycurrentgrid": "UnifyCurrentGrid", "writeunits": "WriteUnits",
    "frictioncoefficient": "FrictionCoefficient", "fricdamp": "FricDamp",
    "statdynfricscale": "StatDynFricScale", "dtout": "dtOut", "seafloorfile": "SeafloorFile",
    "disableoutput": "disableOutput", "disableouttime": "disableOutTime",
}

_POSITIVE_OPTIONS = {"dtM", "CFL", "g", "rho", "dtIC", "TmaxIC", "CdScaleIC", "threshIC"}
_STRING_OPTIONS = {"tScheme", "ICfile", "SeafloorFile"}
_DEFAULT_OPTIONS = {"disableOutput": 1, "disableOutTime": 1}

_POINT_TYPES = {"fixed": "Fixed", "anchor": "Fixed", "coupled": "Body", "body": "Body",
                "vessel": "Body", "free": "Free"}

_RULE = "-" * 24


def _fields(item, cls, what: str) -> dict:
    """Keyword arguments of ``cls`` from a mapping or an instance, with a clear error."""
    if isinstance(item, cls):
        return dataclasses.asdict(item)
    if not isinstance(item, Mapping):
        raise ValueError(f"{what}: expected a mapping or {cls.__name__}, got {type(item).__name__}")
    names = {f.name for f in dataclasses.fields(cls)}
    required = [f.name for f in dataclasses.fields(cls)
                if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    unknown = sorted(set(item) - names)
    if unknown:
        raise ValueError(f"{what}: unknown field(s) {unknown}; expected {sorted(names)}")
    missing = [n for n in required if n not in item]
    if missing:
        raise ValueError(f"{what}: missing field(s) {missing}")
    return dict(item)


def _number(value, what: str, *, minimum: float | None = None, strict: bool = False) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{what}: expected a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{what}: must be finite, got {value!r}")
    if minimum is not None and (x < minimum or (strict and x == minimum)):
        relation = ">" if strict else ">="
        raise ValueError(f"{what}: must be {relation} {minimum:g}, got {x:g}")
    return x


def _integer(value, what: str, *, minimum: int) -> int:
    if isinstance(value, bool):
        raise ValueError(f"{what}: expected an integer, got {value!r}")
    if isinstance(value, numbers.Integral):
        value = int(value)
    elif isinstance(value, numbers.Real) and float(value).is_integer():
        value = int(value)
    else:
        raise ValueError(f"{what}: expected an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{what}: must be >= {minimum}, got {value}")
    return value


def _vector(value, what: str) -> tuple[float, float, float]:
    try:
        items = list(value)
    except TypeError:
        raise ValueError(f"{what}: expected 3 coordinates, got {value!r}") from None
    if len(items) != 3:
        raise ValueError(f"{what}: expected 3 coordinates, got {len(items)}")
    return tuple(_number(v, f"{what}[{i}]") for i, v in enumerate(items))  # type: ignore[return-value]


def _word(value, what: str) -> str:
    if (not isinstance(value, str) or not value or not value.isascii()
            or any(c.isspace() for c in value) or "---" in value or "#" in value):
        raise ValueError(f"{what}: expected a non-empty ASCII word without spaces, '#' or '---', "
                         f"got {value!r}")
    return value


def _fmt(x: float) -> str:
    return f"{x:.12g}"


def _check_ids(ids: list[int], what: str) -> None:
    if ids != list(range(1, len(ids) + 1)):
        raise ValueError(f"{what} ids must be 1, 2, ..., {len(ids)} in order (MoorDyn numbers "
                         f"them sequentially), got {ids}")


def _validate_line_types(line_types) -> list[LineType]:
    if isinstance(line_types, (str, bytes)) or not isinstance(line_types, Sequence) or not line_types:
        raise ValueError("line_types: expected a non-empty sequence of line types")
    out = []
    for k, item in enumerate(line_types):
        what = f"line_types[{k}]"
        f = _fields(item, LineType, what)
        name = _word(f["name"], f"{what}.name")
        what = f"line type {name!r}"
        out.append(LineType(
            name=name,
            diameter=_number(f["diameter"], f"{what}: diameter [m]", minimum=0.0, strict=True),
            mass_per_length=_number(f["mass_per_length"], f"{what}: mass_per_length [kg/m]",
                                    minimum=0.0, strict=True),
            ea=_number(f["ea"], f"{what}: ea [N]", minimum=0.0, strict=True),
            damping=_number(f["damping"], f"{what}: damping [N s] (negative = -zeta)"),
            can=_number(f["can"], f"{what}: can", minimum=0.0),
            cat=_number(f["cat"], f"{what}: cat", minimum=0.0),
            cdn=_number(f["cdn"], f"{what}: cdn", minimum=0.0),
            cdt=_number(f["cdt"], f"{what}: cdt", minimum=0.0),
            ei=_number(f.get("ei", 0.0), f"{what}: ei [N m^2]", minimum=0.0),
        ))
    names = [t.name for t in out]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ValueError(f"line_types: duplicate name(s) {duplicates}")
    return out


def _validate_bodies(coupled_bodies) -> list[CoupledBody]:
    if isinstance(coupled_bodies, bool):
        raise ValueError("coupled_bodies: expected a count or a sequence of bodies")
    if isinstance(coupled_bodies, int):
        if coupled_bodies < 0:
            raise ValueError(f"coupled_bodies: count must be >= 0, got {coupled_bodies}")
        return [CoupledBody(name=f"body{k + 1}") for k in range(coupled_bodies)]
    if isinstance(coupled_bodies, (str, bytes)) or not isinstance(coupled_bodies, Sequence):
        raise ValueError("coupled_bodies: expected a count or a sequence of bodies")
    out = []
    for k, item in enumerate(coupled_bodies):
        what = f"coupled_bodies[{k}]"
        if isinstance(item, str):
            item = {"name": item}
        f = _fields(item, CoupledBody, what)
        name = str(f.get("name", "")) or f"body{k + 1}"
        if "\n" in name or "---" in name:
            raise ValueError(f"{what}.name: must be a single line without '---', got {name!r}")
        out.append(CoupledBody(name=name, position=_vector(f.get("position", (0.0, 0.0, 0.0)),
                                                           f"{what}.position")))
    return out


def _validate_points(points, n_bodies: int, water_depth: float) -> list[MooringPoint]:
    if isinstance(points, (str, bytes)) or not isinstance(points, Sequence) or not points:
        raise ValueError("points: expected a non-empty sequence of points")
    out = []
    for k, item in enumerate(points):
        what = f"points[{k}]"
        f = _fields(item, MooringPoint, what)
        pid = _integer(f["id"], f"{what}.id", minimum=1)
        what = f"point {pid}"
        kind = str(f["type"]).strip().lower()
        if kind not in _POINT_TYPES:
            raise ValueError(f"{what}: unknown type {f['type']!r}; expected one of "
                             f"{sorted(_POINT_TYPES)}")
        position = _vector(f["position"], f"{what}.position [m]")
        body = f.get("body")
        if _POINT_TYPES[kind] == "Body":
            if body is None:
                raise ValueError(f"{what}: a {kind} point needs 'body' (1-based coupled body id)")
            body = _integer(body, f"{what}.body", minimum=1)
            if body > n_bodies:
                raise ValueError(f"{what}: body {body} does not exist; there are {n_bodies} "
                                 f"coupled bodies")
        elif body is not None:
            raise ValueError(f"{what}: 'body' is only allowed for coupled points, not {kind}")
        if _POINT_TYPES[kind] == "Fixed" and position[2] < -water_depth - 1e-9 * max(1.0, water_depth):
            raise ValueError(f"{what}: z = {position[2]:g} m is below the seabed "
                             f"(water depth {water_depth:g} m)")
        out.append(MooringPoint(
            id=pid, type=kind, position=position, body=body,
            mass=_number(f.get("mass", 0.0), f"{what}: mass [kg]", minimum=0.0),
            volume=_number(f.get("volume", 0.0), f"{what}: volume [m^3]", minimum=0.0),
            cda=_number(f.get("cda", 0.0), f"{what}: cda [m^2]", minimum=0.0),
            ca=_number(f.get("ca", 0.0), f"{what}: ca", minimum=0.0),
        ))
    _check_ids([p.id for p in out], "point")
    return out


def _validate_lines(lines, type_names: set[str], n_points: int) -> list[MooringLine]:
    if isinstance(lines, (str, bytes)) or not isinstance(lines, Sequence) or not lines:
        raise ValueError("lines: MoorDyn needs at least one line")
    out = []
    for k, item in enumerate(lines):
        what = f"lines[{k}]"
        f = _fields(item, MooringLine, what)
        lid = _integer(f["id"], f"{what}.id", minimum=1)
        what = f"line {lid}"
        kind = f["type"]
        if kind not in type_names:
            raise ValueError(f"{what}: unknown line type {kind!r}; defined: {sorted(type_names)}")
        a = _integer(f["point_a"], f"{what}.point_a", minimum=1)
        b = _integer(f["point_b"], f"{what}.point_b", minimum=1)
        for end, p in (("point_a", a), ("point_b", b)):
            if p > n_points:
                raise ValueError(f"{what}: {end} = {p} does not exist; there are {n_points} points")
        if a == b:
            raise ValueError(f"{what}: point_a and point_b are the same point ({a})")
        outputs = f.get("outputs", "-") or "-"
        out.append(MooringLine(
            id=lid, type=kind, point_a=a, point_b=b,
            length=_number(f["length"], f"{what}: length [m]", minimum=0.0, strict=True),
            segments=_integer(f["segments"], f"{what}: segments", minimum=1),
            outputs=_word(str(outputs), f"{what}.outputs"),
        ))
    _check_ids([line.id for line in out], "line")
    return out


def _validate_options(options, water_depth: float) -> dict[str, object]:
    if options is None:
        options = {}
    if not isinstance(options, Mapping):
        raise ValueError("options: expected a mapping of MoorDyn option names to values")
    out: dict[str, object] = dict(_DEFAULT_OPTIONS)
    for key, value in options.items():
        name = KNOWN_OPTIONS.get(str(key).strip().lower())
        if name is None:
            raise ValueError(f"options: unknown MoorDyn option {key!r}; known: "
                             f"{sorted(set(KNOWN_OPTIONS.values()))}")
        what = f"options.{key}"
        if name in _STRING_OPTIONS:
            out[name] = _word(str(value), what)
            continue
        x = _number(value, what, minimum=0.0, strict=name in _POSITIVE_OPTIONS)
        if name == "WtrDpth":
            if abs(x - water_depth) > 1e-9 * max(1.0, water_depth):
                raise ValueError(f"options.{key} = {x:g} disagrees with water_depth = "
                                 f"{water_depth:g}")
            continue
        out[name] = int(x) if float(x).is_integer() and name not in _POSITIVE_OPTIONS else x
    out["WtrDpth"] = water_depth
    return out


def write_moordyn_input(path, *, water_depth: float, line_types, points, lines, options=None,
                        coupled_bodies=1, title: str = "Written by Flotilla") -> Path:
    """Validate a mooring description and write it as a MoorDyn v2 input file ``path`` (parent
    folders are created; MoorDyn writes its own output files, ``<stem>.out``,
    ``<stem>_Body<k>.out``, next to it). The other parameters are those of
    :func:`moordyn_input_text`. Returns the path written."""
    text = moordyn_input_text(water_depth=water_depth, line_types=line_types, points=points, lines=lines,
                              options=options, coupled_bodies=coupled_bodies, title=title)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding="ascii")
    return target


def moordyn_input_text(*, water_depth: float, line_types, points, lines, options=None,
                       coupled_bodies=1, title: str = "Written by Flotilla") -> str:
    """Validate a mooring description and return it as the text of a MoorDyn v2 input file.

    Parameters (see the dataclasses for the fields; mappings with the same keys are accepted):

    water_depth : [m] > 0, the seabed is at ``z = -water_depth``.
    line_types : sequence of :class:`LineType`.
    points : sequence of :class:`MooringPoint`, ids 1..n in order.
    lines : sequence of :class:`MooringLine`, ids 1..n in order (at least one).
    options : MoorDyn options by name (case-insensitive; ``dtM``, ``rhoW``/``rho``, ``g``,
        ``kBot``, ``cBot``, ``TmaxIC``, ``threshIC``, ``tScheme``, ...; ``WtrDpth`` is taken
        from ``water_depth``). ``disableOutput`` and ``disableOutTime`` default to 1.
    coupled_bodies : number of coupled bodies or a sequence of :class:`CoupledBody` (or names);
        MoorDyn body ``k`` is the ``k``-th entry.

    Raises ValueError naming the offending entry.
    """
    depth = _number(water_depth, "water_depth [m]", minimum=0.0, strict=True)
    types = _validate_line_types(line_types)
    bodies = _validate_bodies(coupled_bodies)
    pts = _validate_points(points, len(bodies), depth)
    lns = _validate_lines(lines, {t.name for t in types}, len(pts))
    opts = _validate_options(options, depth)
    if "\n" in title or "---" in title:
        raise ValueError("title: must be a single line without '---'")

    out = [f"{_RULE} MoorDyn v2 Input File {_RULE}", title]
    if bodies:
        out.append("Coupled bodies (reference point = CoG): "
                   + ", ".join(f"{k + 1} = {b.name}" for k, b in enumerate(bodies)))
    out += [f"{_RULE} LINE TYPES {_RULE}",
            "TypeName  Diam  Mass/m  EA  BA/-zeta  EI  Cd  Ca  CdAx  CaAx",
            "(name)  (m)  (kg/m)  (N)  (N-s/-)  (N-m^2)  (-)  (-)  (-)  (-)"]
    for t in types:
        out.append("  ".join([t.name] + [_fmt(v) for v in (
            t.diameter, t.mass_per_length, t.ea, t.damping, t.ei, t.cdn, t.can, t.cdt, t.cat)]))
    if bodies:
        out += [f"{_RULE} BODIES {_RULE}",
                "ID  Attachment  X0  Y0  Z0  r0  p0  y0  Mass  CG*  I*  Volume  CdA*  Ca*",
                "(#)  (word)  (m)  (m)  (m)  (deg)  (deg)  (deg)  (kg)  (m)  (kg-m^2)  (m^3)  "
                "(m^2)  (-)"]
        for k, b in enumerate(bodies):
            out.append(f"{k + 1}  Coupled  " + "  ".join(_fmt(v) for v in b.position)
                       + "  0  0  0  0  0  0  0  0  0")
    out += [f"{_RULE} POINTS {_RULE}",
            "ID  Attachment  X  Y  Z  Mass  Volume  CdA  Ca",
            "(#)  (word/ID)  (m)  (m)  (m)  (kg)  (m^3)  (m^2)  (-)"]
    for p in pts:
        kind = _POINT_TYPES[p.type]
        attachment = f"Body{p.body}" if kind == "Body" else kind
        out.append("  ".join([str(p.id), attachment] + [_fmt(v) for v in (
            *p.position, p.mass, p.volume, p.cda, p.ca)]))
    out += [f"{_RULE} LINES {_RULE}",
            "ID  LineType  AttachA  AttachB  UnstrLen  NumSegs  LineOutputs",
            "(#)  (name)  (ID)  (ID)  (m)  (-)  (-)"]
    for line in lns:
        out.append(f"{line.id}  {line.type}  {line.point_a}  {line.point_b}  "
                   f"{_fmt(line.length)}  {line.segments}  {line.outputs}")
    out.append(f"{_RULE} OPTIONS {_RULE}")
    for name, value in opts.items():
        text = value if isinstance(value, str) else (
            str(value) if isinstance(value, int) else _fmt(float(value)))
        out.append(f"{text}  {name}")
    out.append(f"{_RULE} END {_RULE}")
    return "\n".join(out) + "\n"
