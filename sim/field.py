"""Field files: beds, aisles, plants, obstacles, the robot, its LIDAR and a flag schedule, in YAML.

A field file describes one scenario (``sim/fields/default.yaml`` is the
documented example). Lengths are metres, angles degrees, times seconds.
Coordinates: ``x`` runs along the beds (x = 0 where the beds begin, x =
``beds.length`` where they end, headlands beyond both ends), ``y`` is to the
left of a robot driving +x. Aisle 0 is the top aisle, centred on y = 0;
aisle ``k`` is centred on ``y = -k * (aisle_width + beds.width)``. Bed 0 lies
above aisle 0, bed ``k`` between aisles ``k-1`` and ``k``; each bed has an
``upper`` and a ``lower`` plant line (the canopy edge facing the aisle).

Real fields (issue 20): ``beds.radius`` bends the beds into concentric arcs,
``beds.ragged`` shifts each bed's two ends, ``plants.overhang`` puts canopy
into the aisles. Positions along the beds are then measured in **field
coordinates** ``(s, n)``: ``s`` along aisle 0's centre line from where the
beds begin, ``n`` to the left of it (:class:`Bend`); in a straight field
``(s, n)`` is ``(x, y)``. :meth:`Field.primitives` hands a consumer (the
plot, a physics world) the field as polylines, discs, boxes and bed outlines.

Every error in the file is a :class:`rowpilot.core.yamlfile.FileError` that names
``file:line:col``; the ``rowpilot`` command prints it and exits 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from rowpilot.core.values import FLAG_NAMES
from rowpilot.core.vocabulary import is_number, type_problem
from rowpilot.core.yamlfile import FileError, MarkedDict, MarkedList, Where, did_you_mean
from rowpilot.core.yamlfile import load as load_yaml

FIELDS_DIR = Path(__file__).resolve().parent / "fields"
DEFAULT_FIELD = FIELDS_DIR / "default.yaml"

__all__ = [
    "DEFAULT_FIELD",
    "FIELDS_DIR",
    "Field",
    "Bend",
    "Obstacle",
    "Primitives",
    "Polyline",
    "Disc",
    "Box",
    "BedOutline",
    "RobotSpec",
    "LidarSpec",
    "FlagWindow",
    "Aisle",
    "Terrain",
    "Solid",
    "load_field",
    "field_from_dict",
]


@dataclass(frozen=True)
class RobotSpec:
    """The tank: servo commands -> tread speeds -> motion (README "The simulated robot")."""

    tread_speed: float = 0.5  # m/s of a tread at tread percent 1 (the seed's MAX_FORWARD_SPEED)
    track_width: float = 0.40  # m between the tread centre lines
    length: float = 0.60  # m, footprint along the heading, centred on the reference point
    width: float = 0.50  # m, footprint across
    neutral: float = 95.0  # command of zero tread speed in the original's formula
    span: float = 70.0  # command units per unit tread percent
    deadband: tuple[float, float] | None = (90.0, 95.0)  # commands that leave a tread at rest
    accel: float | None = None  # m/s^2 per tread; None = speeds change at once
    slip: float = 0.0  # fraction of tread speed lost to longitudinal slip
    skid: float = 1.0  # effective track width / track width (skid-steer turning loss, >= 1)
    # The MuJoCo world's (sim/mujoco/); the 2D world has no mass and no contacts.
    mass: float = 30.0  # kg, the whole tank
    friction: float = 0.8  # tread-ground Coulomb friction coefficient


@dataclass(frozen=True)
class LidarSpec:
    baud: int = 115200
    range: float = 3.0  # m; no return (0) beyond it
    min_range: float = 0.10  # m; no return (0) closer than this
    offset: tuple[float, float] = (0.0, 0.0)  # m, sensor position in the robot frame (forward, left)
    yaw: float = 0.0  # deg: the mounting rotation, where the sensor's angle 0 points (CCW from the robot's heading)
    rotation: str = "ccw"  # the order angles are sampled in: ccw (0, 1, 2, ...) or cw
    start_angle: int = 0  # angle of the first sample
    noise: float = 0.0  # m, standard deviation of the range noise
    dropout: float = 0.0  # probability that a sample reports no return (0)
    missed: float = 0.0  # probability that a sample sends no packet at all
    # The MuJoCo world's (sim/mujoco/); the 2D world scans in the plane of the plant lines.
    height: float = 0.25  # m, the scan's centre above the ground under the robot
    tilt_deg: float = 0.0  # the scan plane's pitch: > 0 dips its front towards the ground

    @property
    def packet_rate(self) -> float:
        """Packets per second: 12-byte packets on an 8N1 line (10 bits a byte)."""
        return self.baud / 10.0 / 12.0


@dataclass(frozen=True)
class FlagWindow:
    flag: str
    start: float
    end: float | None  # None: until the end of the run

    def active(self, t: float) -> bool:
        return self.start <= t and (self.end is None or t < self.end)


@dataclass(frozen=True)
class Aisle:
    index: int
    y: float  # centre line (its offset n in field coordinates; y itself in a straight field)
    half_width: float  # centre line to plant line
    x0: float  # where the first of its two beds begins (s along the beds; x in a straight field)
    x1: float  # where the last of them ends
    both0: float | None = None  # where plants stand on both sides: from the later bed start ...
    both1: float | None = None  # ... to the earlier bed end (None: x0 and x1)


#: Plant lines of a curved field are polylines whose chords stray at most this far (m) from the arc.
ARC_SAGITTA = 5e-4
#: Overhanging canopy: each line is cut into stretches this long (m), each overhanging with the
#: probability given, by a disc of this radius (a leaf clump) reaching up to ``depth`` into the aisle.
OVERHANG_STEP = 0.5
OVERHANG_RADIUS = 0.15
#: The tightest bend a field may have (m); the field's inner edge must stay this far from the centre.
MIN_RADIUS = 5.0
MIN_INNER = 1.0
MAX_SPAN_DEG = 270.0


@dataclass(frozen=True)
class Bend:
    """How the beds run: straight along +x (``radius`` None), or concentric arcs about ``(0, radius)``.

    Field coordinates ``(s, n)``: ``s`` is the distance along aisle 0's
    centre line from the line where the beds begin (x = 0), ``n`` the offset
    to the left of that centre line, so aisle ``k``'s centre line is ``n = -k
    * pitch`` and each plant line keeps its ``n``. ``radius`` is signed
    (positive bends left, the centre on the robot's left as it drives +s).
    ``mid`` is the middle of the field in ``s``; angles are taken about it,
    so a field may span more than 180 degrees of arc.
    """

    radius: float | None = None
    mid: float = 0.0

    @property
    def straight(self) -> bool:
        return self.radius is None

    def to_field(self, x: float, y: float) -> tuple[float, float]:
        """(s, n) of the point (x, y)."""
        r = self.radius
        if r is None:
            return x, y
        sg = 1.0 if r > 0 else -1.0
        qx, qy = sg * x, sg * (r - y)  # rho * (sin phi, cos phi), rho = |r - n|
        pm = self.mid / r
        cm, sm = math.cos(pm), math.sin(pm)
        phi = pm + math.atan2(qx * cm - qy * sm, qy * cm + qx * sm)
        return r * phi, r - sg * math.hypot(qx, qy)

    def from_field(self, s: float, n: float) -> tuple[float, float]:
        """(x, y) of the field point (s, n)."""
        r = self.radius
        if r is None:
            return s, n
        phi = s / r
        return (r - n) * math.sin(phi), r - (r - n) * math.cos(phi)

    def direction(self, s: float) -> float:
        """The heading (rad) of the beds' +s direction at ``s``: 0 in a straight field."""
        return 0.0 if self.radius is None else s / self.radius

    def line_scale(self, n: float) -> float:
        """Metres of a line at offset ``n`` per metre of ``s``: 1 when straight, ``|r - n| / |r|`` curved."""
        r = self.radius
        return 1.0 if r is None else abs(r - n) / abs(r)

    def points(self, s0: float, s1: float, n: float) -> list[tuple[float, float]]:
        """(x, y) points of the line at offset ``n`` from ``s0`` to ``s1``: its two ends when straight."""
        if self.radius is None:
            return [(s0, n), (s1, n)]
        rho = abs(self.radius - n)
        step = math.sqrt(8.0 * rho * ARC_SAGITTA)  # a chord of this length strays ARC_SAGITTA from its arc
        k = max(1, math.ceil((s1 - s0) * self.line_scale(n) / step))
        return [self.from_field(s0 + (s1 - s0) * i / k, n) for i in range(k + 1)]


@dataclass(frozen=True)
class Obstacle:
    """One obstacle of the field file, as written (the segments and circles it became are indexed)."""

    index: int
    name: str
    shape: str  # "box" or "circle"
    x: float  # centre
    y: float
    length: float  # box: along its heading; circle: the diameter
    width: float  # box: across; circle: the diameter
    heading: float  # rad (a box's rotation about its centre)
    t_from: float  # s; -inf: from the start
    t_to: float  # s; inf: to the end
    segments: tuple[int, ...]  # rows of Field.segments
    circle: int | None  # row of Field.circles


@dataclass(frozen=True)
class Polyline:
    """A plant line (a continuous canopy edge) as points along it; consecutive points are its segments."""

    points: np.ndarray  # (k, 2) x, y
    kind: str
    bed: int
    edge: str  # "upper" or "lower"


@dataclass(frozen=True)
class Disc:
    x: float
    y: float
    r: float
    kind: str  # "plant ...", "plant overhang ...", or an obstacle's name
    t_from: float = -math.inf
    t_to: float = math.inf


@dataclass(frozen=True)
class Box:
    x: float  # centre
    y: float
    length: float  # along ``heading``
    width: float
    heading: float  # rad
    kind: str
    t_from: float = -math.inf
    t_to: float = math.inf


@dataclass(frozen=True)
class BedOutline:
    """A bed's ground as a closed polygon (its two plant lines between its two ends)."""

    bed: int
    outline: np.ndarray  # (k, 2) x, y, counter-clockwise, not repeating the first point


@dataclass(frozen=True)
class Primitives:
    """The field as shapes (:meth:`Field.primitives`): what the LIDAR and the collision model see, grouped."""

    plant_lines: tuple[Polyline, ...]  # layout edges: the canopy edges, split at gaps
    plants: tuple[Disc, ...]  # layout plants: each plant; both layouts: overhanging canopy
    boxes: tuple[Box, ...]  # box obstacles
    discs: tuple[Disc, ...]  # round obstacles
    beds: tuple[BedOutline, ...]  # the beds' ground (not an obstacle: the canopy edges bound it)
    centre_lines: tuple[np.ndarray, ...]  # each aisle's centre line, (k, 2) points from s = 0 to s = length


@dataclass(frozen=True)
class Terrain:
    """The ground under the field (``terrain:``); absent = flat. Only the MuJoCo world models it.

    A plane rising ``slope_along_deg`` towards +x (along the beds) and
    ``slope_across_deg`` towards +y, carrying bumps in the aisles and
    headlands: an egg-crate ``bump_height`` m crest to trough and
    ``bump_wavelength`` m crest to crest (phases from the field's ``seed``).
    """

    slope_along_deg: float = 0.0
    slope_across_deg: float = 0.0
    bump_height: float = 0.0
    bump_wavelength: float = 1.0

    @property
    def flat(self) -> bool:
        return self.slope_along_deg == 0.0 and self.slope_across_deg == 0.0 and self.bump_height == 0.0


@dataclass(frozen=True)
class Solid:
    """One 3D primitive of the field, standing on the ground (the MuJoCo world builds its scene of these).

    ``shape`` 'box': centred on (x, y), ``half`` = (half its length along
    ``yaw``, half its width across); 'cylinder': ``half`` = (radius, radius).
    ``top`` is its height above the ground (m). ``kind`` is 'bed' (the raised
    bed's soil), 'canopy' (a plant line's canopy), 'plant' or 'obstacle';
    ``what`` names it as collisions do; ``window`` is when it is there
    (from, to, s; -inf/inf for always).
    """

    kind: str
    what: str
    shape: str
    x: float
    y: float
    half: tuple[float, float]
    yaw: float
    top: float
    window: tuple[float, float] = (-math.inf, math.inf)


@dataclass(frozen=True, eq=False)
class Field:
    """A loaded field: its parameters and the geometry the simulator casts rays against."""

    name: str
    path: Path | None
    bed_count: int
    bed_width: float
    bed_length: float
    aisle_width: float
    headland: float
    margin: float
    layout: str
    segments: np.ndarray  # (n, 4) x0, y0, x1, y1: plant-line segments and obstacle box sides
    circles: np.ndarray  # (m, 3) x, y, r: plants and round obstacles
    segment_kinds: tuple[str, ...]  # what each segment is, for collision reports
    circle_kinds: tuple[str, ...]
    start: tuple[float, float, float]  # x, y, heading (rad)
    home: tuple[float, float]
    robot: RobotSpec
    lidar: LidarSpec
    flags: tuple[FlagWindow, ...]
    duration: float | None
    layout_seed: int
    aisles: tuple[Aisle, ...] = field(default=())
    # (n, 2) and (m, 2): from, to (s) of each segment and circle; -inf/inf for plants and
    # obstacles that are always there. Timed obstacles (a person who walks away) have finite ones.
    segment_times: np.ndarray | None = None
    circle_times: np.ndarray | None = None
    bend: Bend = Bend()  # straight, or concentric arcs (beds.radius)
    ragged: float = 0.0  # beds.ragged: m each bed end may be shifted in
    bed_ends: tuple[tuple[float, float], ...] = ()  # per bed, (s0, s1) where it begins and ends; () = (0, length)
    obstacles: tuple[Obstacle, ...] = ()  # the field file's obstacles, with the segments and circles they are
    polylines: tuple[Polyline, ...] = ()  # layout edges: the plant lines as polylines (Field.segments, joined)
    profile: str | None = None  # a label sweeps group runs by (the generator writes one)

    @property
    def radius(self) -> float | None:
        """beds.radius: None for straight beds."""
        return self.bend.radius
    # 3D, for the MuJoCo world (sim/mujoco/); the 2D world ignores them.
    bed_height: float = 0.15  # m, the raised beds above the ground
    plant_height: tuple[float, float] = (0.30, 0.40)  # m above the ground, the range plants are drawn from
    terrain: Terrain = field(default_factory=Terrain)
    solids: tuple[Solid, ...] = ()  # beds, canopies, plants and obstacles as 3D primitives

    @property
    def timed(self) -> bool:
        """True if some obstacle is there only part of the run."""
        return bool(self.change_times())

    def change_times(self) -> tuple[float, ...]:
        """The times (s, sorted) at which an obstacle appears or goes."""
        out: set[float] = set()
        for w in (self.segment_times, self.circle_times):
            if w is not None and len(w):
                out.update(v for v in w.ravel().tolist() if math.isfinite(v))
        return tuple(sorted(out))

    def present(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Masks of the segments and circles there at time ``t`` (from <= t < to)."""
        def mask(w: np.ndarray | None, n: int) -> np.ndarray:
            if w is None or not len(w):
                return np.ones(n, dtype=bool)
            return (w[:, 0] <= t) & (t < w[:, 1])
        return mask(self.segment_times, len(self.segments)), mask(self.circle_times, len(self.circles))

    def at_time(self, t: float) -> "Field":
        """This field with only the objects present at ``t`` (and no timed ones left)."""
        sm, cm = self.present(t)
        seg_new = np.cumsum(sm) - 1  # old row -> new row, for the rows kept
        circ_new = np.cumsum(cm) - 1
        obstacles = tuple(
            replace(o, segments=tuple(int(seg_new[i]) for i in o.segments),
                    circle=None if o.circle is None else int(circ_new[o.circle]))
            for o in self.obstacles
            if (o.circle is not None and cm[o.circle]) or (o.segments and sm[o.segments[0]])
        )
        return replace(
            self,
            segments=self.segments[sm], circles=self.circles[cm],
            segment_kinds=tuple(k for k, m in zip(self.segment_kinds, sm.tolist()) if m),
            circle_kinds=tuple(k for k, m in zip(self.circle_kinds, cm.tolist()) if m),
            segment_times=None, circle_times=None, obstacles=obstacles,
        )

    @property
    def pitch(self) -> float:
        """Aisle centre to aisle centre."""
        return self.aisle_width + self.bed_width

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """smin, nmin, smax, nmax of the field in field coordinates: beds, headlands and margins."""
        top = self.aisle_width / 2 + self.bed_width
        bottom = -(self.bed_count - 1) * self.pitch + self.aisle_width / 2
        return (-self.headland, bottom - self.margin, self.bed_length + self.headland, top + self.margin)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """xmin, ymin, xmax, ymax of the field: beds, headlands, and ``margin`` beyond the outer beds."""
        if self.bend.straight:
            return self.extent
        s0, n0, s1, n1 = self.extent
        pts = [p for n in (n0, n1) for p in self.bend.points(s0, s1, n)]
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        return (min(xs), min(ys), max(xs), max(ys))

    def to_field(self, x: float, y: float) -> tuple[float, float]:
        """(s, n): along aisle 0's centre line from where the beds begin, and to its left (see :class:`Bend`)."""
        return self.bend.to_field(x, y)

    def from_field(self, s: float, n: float) -> tuple[float, float]:
        """(x, y) of the field point (s, n)."""
        return self.bend.from_field(s, n)

    def direction(self, s: float) -> float:
        """The heading (rad) the beds run in (+s) at ``s``."""
        return self.bend.direction(s)

    def bed_extent(self, bed: int) -> tuple[float, float]:
        """(s0, s1): where bed ``bed`` begins and ends (ragged ends shift them in)."""
        return self.bed_ends[bed] if self.bed_ends else (0.0, self.bed_length)

    def plant_lines(self) -> list[tuple[int, str, float]]:
        """(bed, 'upper' or 'lower', n) of every plant line (n is y in a straight field)."""
        return _plant_lines(_Shape(self.bed_count, self.bed_width, self.bed_length, self.aisle_width))

    def region(self, x: float, y: float) -> tuple[str, int | None]:
        """Where (x, y) lies: "aisle K" (and K), "headland start", "headland far", "beds" or "out".

        An aisle is the strip between its plant lines from where the first of
        its beds begins to where the last ends; beyond that, in the strip,
        is a headland, as is the ground beyond a bed's own end; beside the
        outer beds (the margin) it is headland beyond 0 and ``length``.
        """
        s, n = self.bend.to_field(x, y)
        s0, n0, s1, n1 = self.extent
        if not (s0 <= s <= s1 and n0 <= n <= n1):
            return "out", None
        p = self.pitch
        k = round(-n / p)
        lo, hi = 0.0, self.bed_length
        name, aisle = "beds", None
        if 0 <= k < self.bed_count - 1 and abs(n + k * p) <= self.aisle_width / 2:
            a = self.aisles[k]
            lo, hi, name, aisle = a.x0, a.x1, f"aisle {k}", k
        elif self.bed_ends:
            bed = math.floor((self.aisle_width / 2 + self.bed_width - n) / p)  # bed b spans n in (lower_b, upper_b)
            if 0 <= bed < self.bed_count and n >= self.aisle_width / 2 - bed * p:
                lo, hi = self.bed_ends[bed]
        if s < lo:
            return "headland start", None
        if s > hi:
            return "headland far", None
        return name, aisle

    def bed_at(self, x: float, y: float) -> int | None:
        """The bed whose ground (between its plant lines, from its start to its end) holds (x, y), or None."""
        s, n = self.bend.to_field(x, y)
        bed = math.floor((self.aisle_width / 2 + self.bed_width - n) / self.pitch)
        if not 0 <= bed < self.bed_count or n < self.aisle_width / 2 - bed * self.pitch:
            return None
        s0, s1 = self.bed_extent(bed)
        return bed if s0 <= s <= s1 else None

    def aisle_at(self, x: float, y: float) -> int | None:
        """The aisle whose strip between plant lines holds (x, y), or None."""
        if self.bend.straight and not self.bed_ends:
            if not 0.0 <= x <= self.bed_length:
                return None
            k = round(-y / self.pitch)
            if 0 <= k < self.bed_count - 1 and abs(y + k * self.pitch) <= self.aisle_width / 2:
                return k
            return None
        return self.region(x, y)[1]

    def centre_line(self, aisle: int, s0: float | None = None, s1: float | None = None) -> np.ndarray:
        """Aisle ``aisle``'s centre line as (k, 2) points from ``s0`` (default 0) to ``s1`` (default length)."""
        n = -aisle * self.pitch
        pts = self.bend.points(0.0 if s0 is None else s0, self.bed_length if s1 is None else s1, n)
        return np.array(pts, dtype=float).reshape(-1, 2)

    def primitives(self, t: float | None = None) -> Primitives:
        """The field as shapes: plant lines (polylines), plants and canopy (discs), obstacles (boxes, discs).

        The one place a consumer (the plot, the web page, a physics world)
        reads the geometry: the LIDAR and the collision model see exactly
        these (:attr:`segments` and :attr:`circles` are the same shapes,
        polylines cut into segments and boxes into their four sides). With
        ``t``, only the obstacles present at that time. Bed outlines are
        the ground between a bed's two plant lines and its two ends.
        """
        def there(t_from: float, t_to: float) -> bool:
            return t is None or (t_from <= t < t_to)

        owned = {o.circle for o in self.obstacles if o.circle is not None}
        plants = tuple(Disc(c[0], c[1], c[2], kind) for i, (c, kind) in enumerate(zip(self.circles.tolist(), self.circle_kinds))
                       if i not in owned)
        boxes = tuple(Box(o.x, o.y, o.length, o.width, o.heading, o.name, o.t_from, o.t_to)
                      for o in self.obstacles if o.shape == "box" and there(o.t_from, o.t_to))
        discs = tuple(Disc(o.x, o.y, o.length / 2, o.name, o.t_from, o.t_to)
                      for o in self.obstacles if o.shape == "circle" and there(o.t_from, o.t_to))
        beds = []
        for b, (_, side, n_up) in enumerate(self.plant_lines()[0::2]):
            s0, s1 = self.bed_extent(b)
            lower = self.bend.points(s0, s1, n_up - self.bed_width)
            upper = self.bend.points(s0, s1, n_up)[::-1]
            beds.append(BedOutline(b, np.array(lower + upper, dtype=float)))
        return Primitives(
            plant_lines=self.polylines, plants=plants, boxes=boxes, discs=discs, beds=tuple(beds),
            centre_lines=tuple(self.centre_line(k) for k in range(self.bed_count - 1)),
        )


# ---------------------------------------------------------------------------
# Loading


def load_field(path: str | Path | None = None) -> Field:
    """Load a field file (default: the packaged ``default.yaml``). Errors are FileError."""
    path = Path(DEFAULT_FIELD if path is None else path)
    data = load_yaml(path)
    return field_from_dict(data, path)


def field_from_dict(data: MarkedDict, path: Path | None = None) -> Field:
    return _Reader(data, path).field()


_TOP = ("name", "profile", "seed", "beds", "aisle_width", "headland", "margin", "plants", "obstacles", "start", "home",
        "robot", "lidar", "flags", "duration", "terrain")
_BEDS = ("count", "width", "length", "radius", "ragged", "height")
_PLANTS = ("layout", "spacing", "radius", "missing", "gaps", "random_gaps", "overhang", "height")
_ROBOT = ("tread_speed", "track_width", "length", "width", "command", "accel", "slip", "skid", "mass", "friction")
_COMMAND = ("neutral", "span", "deadband")
_LIDAR = ("baud", "range", "min_range", "offset", "yaw", "rotation", "start_angle", "noise", "dropout", "missed",
          "height", "tilt_deg")
_TERRAIN = ("slope_along_deg", "slope_across_deg", "bumps")
_BUMPS = ("height", "wavelength")
CANOPY_PIECE = 0.5  # m: a plant line's canopy is boxes this long (or shorter), each its own height
OBSTACLE_HEIGHT = 1.0  # m, an obstacle without 'height'

_POSE = ("aisle", "x", "y", "heading", "offset")


def _number(v: Any) -> bool:
    return is_number(v)  # the vocabulary tree files use too (core/vocabulary.py)


class _Reader:
    def __init__(self, data: MarkedDict, path: Path | None) -> None:
        self.data = data
        self.path = path
        self._obstacle_solids: list[Solid] = []

    # -- small checked getters -------------------------------------------------
    @staticmethod
    def _fields(m: Any, where: Where, allowed: tuple[str, ...], what: str) -> MarkedDict:
        if not isinstance(m, MarkedDict):
            raise FileError(where, f"{what} must be a mapping")
        for key in m:
            if key not in allowed:
                raise FileError(m.key_at(key), f"unknown key {key!r} in {what}{did_you_mean(str(key), allowed)}")
        return m

    @staticmethod
    def _num(m: MarkedDict, key: str, default: Any = ..., lo: float | None = None, hi: float | None = None,
             lo_open: bool = False, what: str = "") -> Any:
        if key not in m:
            if default is ...:
                raise FileError(m.where, f"missing {key!r}{what}")
            return default
        v = m[key]
        if v is None and default is None:
            return None
        if not _number(v):
            raise FileError(m.at(key), f"{key!r} {type_problem(v, float)}")
        if lo is not None and (v <= lo if lo_open else v < lo):
            raise FileError(m.at(key), f"{key!r} must be {'>' if lo_open else '>='} {lo}, not {v}")
        if hi is not None and v > hi:
            raise FileError(m.at(key), f"{key!r} must be <= {hi}, not {v}")
        return float(v)

    @staticmethod
    def _int(m: MarkedDict, key: str, default: Any = ..., lo: int | None = None) -> int:
        if key not in m:
            if default is ...:
                raise FileError(m.where, f"missing {key!r}")
            return default
        v = m[key]
        if type_problem(v, int):
            raise FileError(m.at(key), f"{key!r} {type_problem(v, int)}")
        if lo is not None and v < lo:
            raise FileError(m.at(key), f"{key!r} must be >= {lo}, not {v}")
        return v

    @staticmethod
    def _pair(m: MarkedDict, key: str, default: Any = ...) -> tuple[float, float]:
        if key not in m:
            if default is ...:
                raise FileError(m.where, f"missing {key!r}")
            return default
        v = m[key]
        if type_problem(v, tuple[float, float]):
            raise FileError(m.at(key), f"{key!r} {type_problem(v, tuple[float, float])}")
        return float(v[0]), float(v[1])

    # -- the file ------------------------------------------------------------
    def field(self) -> Field:
        d = self._fields(self.data, self.data.where, _TOP, "a field file")
        name = d.get("name", self.path.stem if self.path else "field")
        if not isinstance(name, str):
            raise FileError(d.at("name"), "'name' must be a string")
        profile = d.get("profile")
        if profile is not None and not isinstance(profile, str):
            raise FileError(d.at("profile"), "'profile' must be a string (a label sweeps group runs by)")
        seed = self._int(d, "seed", 0, lo=0)
        if "beds" not in d:
            raise FileError(d.where, "missing 'beds': {count, width, length}")
        beds = self._fields(d["beds"], d.at("beds"), _BEDS, "'beds'")
        count = self._int(beds, "count", lo=2)
        bed_width = self._num(beds, "width", lo=0, lo_open=True)
        length = self._num(beds, "length", lo=0, lo_open=True)
        aisle = self._num(d, "aisle_width", lo=0, lo_open=True)
        headland = self._num(d, "headland", lo=0)
        margin = self._num(d, "margin", aisle, lo=0)
        duration = self._num(d, "duration", None, lo=0, lo_open=True)
        shape = _Shape(count, bed_width, length, aisle)
        bend = self._bend(beds, shape, headland, margin)
        ragged = self._num(beds, "ragged", 0.0, lo=0)
        if ragged > 0 and 2 * ragged >= length:
            raise FileError(beds.at("ragged"), f"'ragged' {ragged:g} would leave no bed: it must be under half the length ({length:g})")
        # Ragged ends and overhanging canopy draw from streams of their own: a field without them lays
        # out exactly as before they existed (its plants, gaps and missing plants unchanged).
        bed_ends: tuple[tuple[float, float], ...] = ()
        if ragged > 0:
            shift = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1,))).uniform(0.0, ragged, (count, 2))
            bed_ends = tuple((float(a), float(length - b)) for a, b in shift.tolist())
        shape = replace(shape, bend=bend, ends=bed_ends)

        rng = np.random.default_rng(seed)
        layout, segs, seg_kinds, circles, circle_kinds, polylines = self._plants(d, shape, rng)
        circles_over, kinds_over = self._overhang(d, shape, seed)
        circles += circles_over
        circle_kinds += kinds_over
        always = [-math.inf, math.inf]
        seg_times = [always] * len(segs)
        circle_times = [always] * len(circles)
        obstacles, osegs, okinds, ocircles, ockinds, oseg_times, ocircle_times = self._obstacles(d, len(segs), len(circles))
        seg_times += oseg_times
        circle_times += ocircle_times
        segs += osegs
        seg_kinds += okinds
        circles += ocircles
        circle_kinds += ockinds

        start = self._pose(d, "start", shape, need_heading=True)
        home = self._pose(d, "home", shape, need_heading=False)
        robot = self._robot(d)
        lidar = self._lidar(d)
        flags = self._flags(d)
        bed_height, plant_height, terrain = self._third_dimension(d, beds)
        plant_segs, plant_circles = len(segs) - len(osegs), len(circles) - len(ocircles)
        solids = _solids(shape, bed_height, plant_height, segs[:plant_segs], seg_kinds[:plant_segs],
                         circles[:plant_circles], circle_kinds[:plant_circles], self._obstacle_solids, seed)
        aisles = tuple(self._aisle(k, shape) for k in range(count - 1))
        f = Field(
            name=name,
            path=self.path,
            bed_count=count,
            bed_width=bed_width,
            bed_length=length,
            aisle_width=aisle,
            headland=headland,
            margin=margin,
            layout=layout,
            segments=np.array(segs, dtype=float).reshape(-1, 4),
            circles=np.array(circles, dtype=float).reshape(-1, 3),
            segment_kinds=tuple(seg_kinds),
            circle_kinds=tuple(circle_kinds),
            start=start,
            home=(home[0], home[1]),
            robot=robot,
            lidar=lidar,
            flags=flags,
            duration=duration,
            layout_seed=seed,
            aisles=aisles,
            segment_times=np.array(seg_times, dtype=float).reshape(-1, 2),
            circle_times=np.array(circle_times, dtype=float).reshape(-1, 2),
            bend=bend,
            ragged=ragged,
            bed_ends=bed_ends,
            obstacles=obstacles,
            polylines=polylines,
            profile=profile,
            bed_height=bed_height,
            plant_height=plant_height,
            terrain=terrain,
            solids=solids,
        )
        self._check_start(f, d)
        return f

    def _bend(self, beds: MarkedDict, s: "_Shape", headland: float, margin: float) -> Bend:
        radius = self._num(beds, "radius", None)
        if radius is None:
            return Bend()
        where = beds.at("radius")
        if abs(radius) < MIN_RADIUS:
            raise FileError(where, f"'radius' must be at least {MIN_RADIUS:g} m either way (or absent: straight beds), not {radius:g}")
        top = s.aisle / 2 + s.bed_width + margin  # the field's edge on the left of aisle 0
        bottom = (s.count - 1) * s.pitch - s.aisle / 2 + margin  # and on the right
        inner = radius - top if radius > 0 else -radius - bottom
        if inner < MIN_INNER:
            side = "left" if radius > 0 else "right"
            raise FileError(where, f"'radius' {radius:g} puts the bend's centre inside the field: its {side} edge is "
                            f"{top if radius > 0 else bottom:.2f} m from aisle 0's centre line; the radius must exceed "
                            f"that by {MIN_INNER:g} m")
        span = math.degrees((s.length + 2 * headland) / abs(radius))
        if span > MAX_SPAN_DEG:
            raise FileError(where, f"'radius' {radius:g}: the beds and headlands would bend through {span:.0f} degrees; "
                            f"at most {MAX_SPAN_DEG:g}")
        return Bend(radius, s.length / 2)

    @staticmethod
    def _aisle(k: int, s: "_Shape") -> Aisle:
        if not s.ends:
            return Aisle(k, -k * s.pitch, s.aisle / 2, 0.0, s.length)
        (a0, a1), (b0, b1) = s.ends[k], s.ends[k + 1]  # bed k lies above aisle k, bed k + 1 below it
        return Aisle(k, -k * s.pitch, s.aisle / 2, min(a0, b0), max(a1, b1), max(a0, b0), min(a1, b1))

    def _plants(self, d: MarkedDict, s: "_Shape", rng: np.random.Generator):
        p = self._fields(d.get("plants", _empty_at(d)), d.at("plants"), _PLANTS, "'plants'")
        layout = p.get("layout", "edges")
        if layout not in ("edges", "plants"):
            raise FileError(p.at("layout"), f"'layout' is 'edges' (continuous bed edges) or 'plants', not {layout!r}")
        if layout == "edges":
            for key in ("spacing", "radius", "missing"):
                if key in p:
                    raise FileError(p.key_at(key), f"{key!r} is for layout 'plants'; layout 'edges' is a continuous line")
        lines = _plant_lines(s)
        # gaps: per line, a list of (x0, x1) intervals with no plants
        gaps: dict[tuple[int, str], list[tuple[float, float]]] = {(k, side): [] for k, side, _ in lines}
        if "gaps" in p:
            g = p["gaps"]
            if not isinstance(g, MarkedList):
                raise FileError(p.at("gaps"), "'gaps' must be a list of {bed, edge, from, to}")
            for i, item in enumerate(g):
                item = self._fields(item, g.at(i), ("bed", "edge", "from", "to"), "a gap")
                bed = self._int(item, "bed", lo=0)
                if bed >= s.count:
                    raise FileError(item.at("bed"), f"no bed {bed}: beds are 0..{s.count - 1}")
                edge = item.get("edge")
                if edge not in ("upper", "lower"):
                    raise FileError(item.at("edge") if "edge" in item else item.where, "'edge' is 'upper' or 'lower'")
                a = self._num(item, "from", lo=0, hi=s.length)
                b = self._num(item, "to", lo=0, hi=s.length)
                if b <= a:
                    raise FileError(item.at("to"), f"a gap ends after it starts ({b} <= {a})")
                gaps[(bed, edge)].append((a, b))
        if "random_gaps" in p:
            rg = self._fields(p["random_gaps"], p.at("random_gaps"), ("per_line", "length"), "'random_gaps'")
            per_line = self._num(rg, "per_line", lo=0)
            lo, hi = self._pair(rg, "length")
            if not 0 < lo <= hi:
                raise FileError(rg.at("length"), "'length' is [min, max] with 0 < min <= max")
            for k, side, _ in lines:
                for _ in range(int(rng.poisson(per_line))):
                    glen = float(rng.uniform(lo, hi))
                    a = float(rng.uniform(0, max(s.length - glen, 0)))
                    gaps[(k, side)].append((a, a + glen))
        self._gap_table = gaps
        segs: list[list[float]] = []
        kinds: list[str] = []
        circles: list[list[float]] = []
        ckinds: list[str] = []
        polylines: list[Polyline] = []
        bend = s.bend
        if layout == "edges":
            for k, side, y in lines:
                s0, s1 = s.extent(k)
                for a, b in _subtract([(s0, s1)], gaps[(k, side)]):
                    label = f"plant line (bed {k} {side})"
                    pts = bend.points(a, b, y)
                    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
                        segs.append([x0, y0, x1, y1])
                        kinds.append(label)
                    polylines.append(Polyline(np.array(pts, dtype=float), label, k, side))
        else:
            spacing = self._num(p, "spacing", lo=0, lo_open=True)
            radius = self._num(p, "radius", lo=0, lo_open=True)
            missing = self._num(p, "missing", 0.0, lo=0, hi=1)
            n = int(math.floor(s.length / spacing + 1e-9))
            xs = (np.arange(n) + 0.5) * spacing
            for k, side, y in lines:
                # The canopy edge facing the aisle lies on the plant line; centres are inside the bed.
                cy = y + radius if side == "lower" else y - radius
                s0, s1 = s.extent(k)
                line_xs = xs
                if s.ends or not bend.straight:  # plants stand `spacing` apart along the line itself
                    scale = bend.line_scale(cy)
                    m = int(math.floor((s1 - s0) * scale / spacing + 1e-9))
                    line_xs = s0 + (np.arange(m) + 0.5) * spacing / scale
                keep = rng.random(len(line_xs)) >= missing
                for x, ok in zip(line_xs.tolist(), keep.tolist()):
                    if ok and not any(a <= x <= b for a, b in gaps[(k, side)]):
                        px, py = bend.from_field(x, cy)
                        circles.append([px, py, radius])
                        ckinds.append(f"plant (bed {k} {side}, x {x:.2f})")
        return layout, segs, kinds, circles, ckinds, tuple(polylines)

    def _overhang(self, d: MarkedDict, s: "_Shape", seed: int) -> tuple[list[list[float]], list[str]]:
        """Canopy reaching into the aisles: a disc per overhanging stretch of each plant line."""
        p = d.get("plants")
        if not isinstance(p, MarkedDict) or "overhang" not in p:
            return [], []
        o = self._fields(p["overhang"], p.at("overhang"), ("probability", "depth"), "'overhang'")
        prob = self._num(o, "probability", lo=0, hi=1)
        depth = self._num(o, "depth", lo=0, hi=0.12)
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(2,)))
        gaps = self._gap_table
        circles: list[list[float]] = []
        kinds: list[str] = []
        r = OVERHANG_RADIUS
        for k, side, y in _plant_lines(s):
            s0, s1 = s.extent(k)
            scale = s.bend.line_scale(y)
            m = max(1, int((s1 - s0) * scale / OVERHANG_STEP))
            hit, where, reach = rng.random(m), rng.random(m), rng.random(m)  # three draws a stretch, always
            inward = 1.0 if side == "lower" else -1.0  # from the line into its bed
            for j in range(m):
                if hit[j] >= prob or depth <= 0.0:
                    continue
                x = s0 + (j + where[j]) * (s1 - s0) / m
                if any(a <= x <= b for a, b in gaps[(k, side)]):
                    continue  # no canopy where no plant grows
                dist = reach[j] * depth  # how far it reaches past the line into the aisle
                cx, cy = s.bend.from_field(x, y + inward * (r - dist))
                circles.append([cx, cy, r])
                kinds.append(f"plant overhang (bed {k} {side}, x {x:.2f})")
        return circles, kinds

    def _obstacles(self, d: MarkedDict, seg0: int, circ0: int):
        """The obstacles: their records, and the segments and circles they add (rows from seg0, circ0 on)."""
        records: list[Obstacle] = []
        segs: list[list[float]] = []
        kinds: list[str] = []
        circles: list[list[float]] = []
        ckinds: list[str] = []
        seg_times: list[list[float]] = []
        circle_times: list[list[float]] = []
        obs = d.get("obstacles", [])
        if obs is None:
            obs = []
        if not isinstance(obs, list):
            raise FileError(d.at("obstacles"), "'obstacles' must be a list of {circle: [x, y], radius} or "
                                               "{box: [x0, y0, x1, y1]}, each with optional 'from' and 'to' (s)")
        for i, o in enumerate(obs):
            where = obs.at(i) if isinstance(obs, MarkedList) else d.at("obstacles")
            o = self._fields(o, where, ("circle", "radius", "box", "heading", "name", "from", "to", "height"),
                             "an obstacle")
            top = self._num(o, "height", OBSTACLE_HEIGHT, lo=0, lo_open=True, hi=10.0)  # the MuJoCo world's
            # A timed obstacle is there from 'from' (default: the start) until 'to' (default: the end).
            t_from = self._num(o, "from", None, lo=0)
            t_to = self._num(o, "to", None, lo=0)
            if t_from is not None and t_to is not None and t_to <= t_from:
                raise FileError(o.at("to"), f"'to' ({t_to}) must be after 'from' ({t_from})")
            window = [-math.inf if t_from is None else t_from, math.inf if t_to is None else t_to]
            label = o.get("name", f"obstacle {i}")
            if not isinstance(label, str):
                raise FileError(o.at("name"), "'name' must be a string")
            if "circle" in o and "box" in o:
                raise FileError(o.key_at("box"), "an obstacle is a circle or a box, not both")
            if "circle" in o:
                if "heading" in o:
                    raise FileError(o.key_at("heading"), "'heading' turns a box; a circle has none")
                x, y = self._pair(o, "circle")
                r = self._num(o, "radius", lo=0, lo_open=True, what=" for a circle obstacle")
                records.append(Obstacle(i, label, "circle", x, y, 2 * r, 2 * r, 0.0, window[0], window[1], (),
                                        circ0 + len(circles)))
                circles.append([x, y, r])
                ckinds.append(label)
                circle_times.append(window)
                self._obstacle_solids.append(Solid("obstacle", label, "cylinder", x, y, (r, r), 0.0, top, tuple(window)))
            elif "box" in o:
                if "radius" in o:
                    raise FileError(o.key_at("radius"), "'radius' is for circle obstacles")
                b = o["box"]
                if not isinstance(b, list) or len(b) != 4 or not all(_number(v) for v in b):
                    raise FileError(o.at("box"), "'box' is [x0, y0, x1, y1]")
                x0, y0, x1, y1 = (float(v) for v in b)
                if x1 <= x0 or y1 <= y0:
                    raise FileError(o.at("box"), "'box' is [x0, y0, x1, y1] with x0 < x1 and y0 < y1")
                corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
                heading = math.radians(self._num(o, "heading", 0.0))
                cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
                if heading:  # turned about its centre
                    c, sn = math.cos(heading), math.sin(heading)
                    corners = [(cx + (px - cx) * c - (py - cy) * sn, cy + (px - cx) * sn + (py - cy) * c) for px, py in corners]
                rows = []
                for j in range(4):
                    (ax, ay), (bx, by) = corners[j], corners[(j + 1) % 4]
                    rows.append(seg0 + len(segs))
                    segs.append([ax, ay, bx, by])
                    kinds.append(label)
                    seg_times.append(window)
                records.append(Obstacle(i, label, "box", cx, cy, x1 - x0, y1 - y0, heading, window[0], window[1],
                                        tuple(rows), None))
                self._obstacle_solids.append(Solid("obstacle", label, "box", cx, cy, ((x1 - x0) / 2, (y1 - y0) / 2),
                                                   heading, top, tuple(window)))
            else:
                raise FileError(where, "an obstacle needs 'circle: [x, y]' with 'radius', or 'box: [x0, y0, x1, y1]'")
        return tuple(records), segs, kinds, circles, ckinds, seg_times, circle_times

    def _pose(self, d: MarkedDict, key: str, s: "_Shape", need_heading: bool) -> tuple[float, float, float]:
        if key not in d:
            raise FileError(d.where, f"missing {key!r}: {{aisle, x}} or {{x, y}}" + (", with heading" if need_heading else ""))
        allowed = _POSE if need_heading else ("aisle", "x", "y", "offset")
        m = self._fields(d[key], d.at(key), allowed, repr(key))
        x = self._num(m, "x")
        if "aisle" in m:
            if "y" in m:
                raise FileError(m.key_at("y"), "give 'aisle' (and 'offset') or 'y', not both")
            k = self._int(m, "aisle", lo=0)
            if k >= s.count - 1:
                raise FileError(m.at("aisle"), f"no aisle {k}: {s.count} beds make aisles 0..{s.count - 2}")
            y = -k * s.pitch + self._num(m, "offset", 0.0)
            heading = math.radians(self._num(m, "heading", 0.0)) if need_heading else 0.0
            # With 'aisle', x is along the beds and the heading is against their direction there
            # (field coordinates: the same numbers in a straight field).
            bx, by = s.bend.from_field(x, y)
            return bx, by, heading + s.bend.direction(x) if need_heading else 0.0
        if "offset" in m:
            raise FileError(m.key_at("offset"), "'offset' goes with 'aisle'")
        y = self._num(m, "y")
        heading = math.radians(self._num(m, "heading", 0.0)) if need_heading else 0.0
        return x, y, heading

    def _robot(self, d: MarkedDict) -> RobotSpec:
        r = self._fields(d.get("robot", _empty_at(d)), d.at("robot"), _ROBOT, "'robot'")
        base = RobotSpec()
        c = self._fields(r.get("command", _empty_at(r)), r.at("command"), _COMMAND, "'command'")
        deadband = base.deadband
        if "deadband" in c:
            if c["deadband"] is None:
                deadband = None
            else:
                lo, hi = self._pair(c, "deadband")
                if hi < lo:
                    raise FileError(c.at("deadband"), "'deadband' is [low, high] with low <= high")
                deadband = (lo, hi)
        spec = RobotSpec(
            tread_speed=self._num(r, "tread_speed", base.tread_speed, lo=0, lo_open=True),
            track_width=self._num(r, "track_width", base.track_width, lo=0, lo_open=True),
            length=self._num(r, "length", base.length, lo=0, lo_open=True),
            width=self._num(r, "width", base.width, lo=0, lo_open=True),
            neutral=self._num(c, "neutral", base.neutral),
            span=self._num(c, "span", base.span, lo=0, lo_open=True),
            deadband=deadband,
            accel=self._num(r, "accel", None, lo=0, lo_open=True),
            slip=self._num(r, "slip", base.slip, lo=0, hi=0.95),
            skid=self._num(r, "skid", base.skid, lo=1.0),
            mass=self._num(r, "mass", base.mass, lo=0, lo_open=True, hi=10_000.0),
            friction=self._num(r, "friction", base.friction, lo=0, lo_open=True, hi=5.0),
        )
        if spec.track_width > spec.width:
            raise FileError(r.at("track_width"), f"'track_width' {spec.track_width} is wider than the footprint {spec.width}")
        return spec

    def _lidar(self, d: MarkedDict) -> LidarSpec:
        m = self._fields(d.get("lidar", _empty_at(d)), d.at("lidar"), _LIDAR, "'lidar'")
        base = LidarSpec()
        rotation = m.get("rotation", base.rotation)
        if rotation not in ("ccw", "cw"):
            raise FileError(m.at("rotation"), f"'rotation' is 'ccw' or 'cw', not {rotation!r}")
        start = self._int(m, "start_angle", base.start_angle, lo=0)
        if start > 359:
            raise FileError(m.at("start_angle"), "'start_angle' is 0..359")
        spec = LidarSpec(
            baud=self._int(m, "baud", base.baud, lo=1200),
            range=self._num(m, "range", base.range, lo=0, lo_open=True, hi=9.999),
            min_range=self._num(m, "min_range", base.min_range, lo=0),
            offset=self._pair(m, "offset", base.offset),
            yaw=self._num(m, "yaw", base.yaw, lo=-180, hi=180),
            rotation=rotation,
            start_angle=start,
            noise=self._num(m, "noise", base.noise, lo=0),
            dropout=self._num(m, "dropout", base.dropout, lo=0, hi=1),
            missed=self._num(m, "missed", base.missed, lo=0, hi=1),
            height=self._num(m, "height", base.height, lo=0, lo_open=True, hi=3.0),
            tilt_deg=self._num(m, "tilt_deg", base.tilt_deg, lo=-30.0, hi=30.0),
        )
        if spec.min_range >= spec.range:
            raise FileError(m.at("min_range"), "'min_range' must be below 'range'")
        return spec

    def _flags(self, d: MarkedDict) -> tuple[FlagWindow, ...]:
        fl = d.get("flags")
        if fl is None:
            return ()
        if not isinstance(fl, MarkedList):
            raise FileError(d.at("flags"), "'flags' must be a list of {flag, from, to}")
        out = []
        for i, item in enumerate(fl):
            item = self._fields(item, fl.at(i), ("flag", "from", "to", "at"), "a flag entry")
            name = item.get("flag")
            if name not in FLAG_NAMES:
                where = item.at("flag") if "flag" in item else item.where
                raise FileError(where, f"unknown flag {name!r}{did_you_mean(str(name), FLAG_NAMES)}; flags are {', '.join(FLAG_NAMES)}")
            if "at" in item and "from" in item:
                raise FileError(item.key_at("at"), "'at' is another name for 'from'; give one")
            start = self._num(item, "at" if "at" in item else "from", lo=0)
            end = self._num(item, "to", None, lo=0)
            if end is not None and end <= start:
                raise FileError(item.at("to"), f"'to' ({end}) must be after 'from' ({start})")
            out.append(FlagWindow(name, start, end))
        return tuple(out)

    def _third_dimension(self, d: MarkedDict, beds: MarkedDict) -> tuple[float, tuple[float, float], Terrain]:
        """beds.height, plants.height and terrain: what only the MuJoCo world models."""
        base = Field.__dataclass_fields__
        bed_height = self._num(beds, "height", base["bed_height"].default, lo=0, hi=2.0)
        plants = d.get("plants", _empty_at(d))  # (checked a mapping by _plants)
        plant_height: tuple[float, float] = base["plant_height"].default
        if "height" in plants:
            v = plants["height"]
            lo, hi = (v, v) if _number(v) else self._pair(plants, "height")
            if not 0 < lo <= hi <= 5.0:
                raise FileError(plants.at("height"), "'height' is [min, max] m above the ground with 0 < min <= max <= 5, "
                                                     f"or one number, not {v!r}")
            plant_height = (float(lo), float(hi))
        if plant_height[0] <= bed_height:
            where = plants.at("height") if "height" in plants else beds.at("height") if "height" in beds else beds.where
            raise FileError(where, f"plants must stand above the beds: plants.height {list(plant_height)} is m above the "
                                   f"ground, beds.height is {bed_height}")
        terrain = Terrain()
        if d.get("terrain") is not None:
            t = self._fields(d["terrain"], d.at("terrain"), _TERRAIN, "'terrain'")
            bumps_height, wavelength = 0.0, Terrain.bump_wavelength
            if t.get("bumps") is not None:
                b = self._fields(t["bumps"], t.at("bumps"), _BUMPS, "'bumps'")
                bumps_height = self._num(b, "height", lo=0, hi=0.5)
                wavelength = self._num(b, "wavelength", lo=0.2, hi=100.0)
            terrain = Terrain(
                slope_along_deg=self._num(t, "slope_along_deg", 0.0, lo=-25.0, hi=25.0),
                slope_across_deg=self._num(t, "slope_across_deg", 0.0, lo=-25.0, hi=25.0),
                bump_height=bumps_height,
                bump_wavelength=wavelength,
            )
        return bed_height, plant_height, terrain

    def _check_start(self, f: Field, d: MarkedDict) -> None:
        from rowpilot.sim.geometry import Footprint

        fp = Footprint(f.at_time(0.0))
        x, y, h = f.start
        clearance, _ = fp.clearance(x, y, h)
        if clearance <= 0.0:
            raise FileError(d.at("start"), f"the robot's footprint at the start pose ({x:.2f}, {y:.2f}) touches a plant or an obstacle")


@dataclass(frozen=True)
class _Shape:
    count: int
    bed_width: float
    length: float
    aisle: float
    bend: Bend = Bend()
    ends: tuple[tuple[float, float], ...] = ()  # per bed (s0, s1); () = (0, length)

    @property
    def pitch(self) -> float:
        return self.aisle + self.bed_width

    def extent(self, bed: int) -> tuple[float, float]:
        return self.ends[bed] if self.ends else (0.0, self.length)


def _plant_lines(s: _Shape) -> list[tuple[int, str, float]]:
    out = []
    for k in range(s.count):
        lower = -k * s.pitch + s.aisle / 2
        out.append((k, "upper", lower + s.bed_width))
        out.append((k, "lower", lower))
    return out


def _solids(s: _Shape, bed_height: float, plant_height: tuple[float, float], plant_segments: list[list[float]],
            segment_kinds: list[str], plants: list[list[float]], plant_kinds: list[str], obstacles: list[Solid],
            seed: int) -> tuple[Solid, ...]:
    """The field as 3D primitives: each bed's soil, each plant line's canopy or each plant, each obstacle.

    A plant line's canopy is a box whose face is the plant line, reaching a
    quarter of the bed width into the bed (two lines' canopies meet), cut
    into pieces of at most :data:`CANOPY_PIECE` m, each of a height drawn from
    ``plant_height``; a plant is a cylinder of its own drawn height. The
    heights come from their own stream of the field's seed, so the 2D
    layout (gaps, missing plants) is the same with or without them.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, 3]))
    lo, hi = plant_height
    out: list[Solid] = []
    if bed_height > 0.0:
        for k in range(s.count):
            lower = -k * s.pitch + s.aisle / 2
            mid = lower + s.bed_width / 2
            s0, s1 = s.extent(k)
            # A straight bed is one box; a curved one is boxes of at most CANOPY_PIECE m along its arc,
            # each as long as the arc's outer edge there (so the soil has no gaps on the outside).
            pieces = 1 if s.bend.straight else max(1, math.ceil((s1 - s0) * s.bend.line_scale(mid) / CANOPY_PIECE))
            step = (s1 - s0) / pieces
            outer = max(s.bend.line_scale(lower), s.bend.line_scale(lower + s.bed_width))
            for i in range(pieces):
                c = s0 + (i + 0.5) * step
                x, y = s.bend.from_field(c, mid)
                out.append(Solid("bed", f"bed {k}", "box", x, y, (step * outer / 2, s.bed_width / 2),
                                 s.bend.direction(c), bed_height))
    beds = [(-k * s.pitch + s.aisle / 2, -k * s.pitch + s.aisle / 2 + s.bed_width) for k in range(s.count)]
    depth = s.bed_width / 4
    for (x0, y0, x1, y1), what in zip(plant_segments, segment_kinds):
        length = math.hypot(x1 - x0, y1 - y0)
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        # The canopy lies on the bed's side of its line: the side whose nearby point is inside a bed.
        px, py = (x0 + x1) / 2 - uy * 1e-3, (y0 + y1) / 2 + ux * 1e-3  # just left of its middle
        _, pn = s.bend.to_field(px, py)  # its offset across the beds (py itself when they are straight)
        side = 1.0 if any(a < pn < b for a, b in beds) else -1.0
        nx, ny = -uy * side, ux * side
        pieces = max(1, math.ceil(length / CANOPY_PIECE - 1e-9))
        for i in range(pieces):
            c = (i + 0.5) / pieces * length
            out.append(Solid("canopy", what, "box", x0 + ux * c + nx * depth, y0 + uy * c + ny * depth,
                             (length / pieces / 2, depth), math.atan2(uy, ux), float(rng.uniform(lo, hi))))
    for (x, y, r), what in zip(plants, plant_kinds):
        out.append(Solid("plant", what, "cylinder", x, y, (r, r), 0.0, float(rng.uniform(lo, hi))))
    out.extend(obstacles)
    return tuple(out)


def _subtract(spans: list[tuple[float, float]], holes: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The parts of ``spans`` outside every hole."""
    for a, b in sorted(holes):
        nxt = []
        for x0, x1 in spans:
            if b <= x0 or a >= x1:
                nxt.append((x0, x1))
                continue
            if a > x0:
                nxt.append((x0, a))
            if b < x1:
                nxt.append((b, x1))
        spans = nxt
    return [(a, b) for a, b in spans if b - a > 1e-9]


def _empty_at(parent: MarkedDict) -> MarkedDict:
    """An empty mapping located at ``parent`` (for optional sections)."""
    m = MarkedDict()
    m.where = parent.where
    m.key_where, m.value_where = {}, {}
    return m
