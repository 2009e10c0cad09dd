"""Fields drawn from ranges: ``rowpilot field generate SPEC.yaml --seed N -o FIELD.yaml``.

A generator spec (``sim/fields/generators/realistic.yaml`` is the shipped
one, of realistic ranges; in a folder of its own, so that globs of field
files such as ``sim/fields/*.yaml`` never take it for a field) has the field file's layout with a *draw* wherever a
value goes. A draw is

- a plain value (a number, a string, ``null``): always that;
- ``[low, high]``: uniform between the two (whole numbers, both ends
  included, where the key takes a whole number);
- ``{choose: [draw, ...], weights: [w, ...]}``: one of the draws (weights
  optional, equal by default), drawn in turn.

Keys (each optional unless said; the field-file reference says what each
value means)::

    name: generated               # the fields are named "<name> <seed>"
    beds: {count, width, length, radius, ragged}   # count, width, length required
    aisle_width, headland, margin                  # aisle_width, headland required
    plants: {layout, spacing, radius, missing, random_gaps: {per_line, length: [min, max]},
             overhang: {probability, depth}}
    obstacles:                    # a list; each entry places `count` obstacles
      - {where: aisle | headland, count, shape: box | circle, size: [along, across],
         appears, stays, name}    # a circle's diameter is `across`; stays null: the whole run
                                  # (else s until it goes: a person who walks away)
    start: {aisle: any | outer | first | last | N, x}   # x along the beds from their start
    home: {aisle: start | any | outer | first | last | N, depth}   # depth: fraction of the headland
    robot: {tread_speed, track_width, length, width, accel, slip, skid}
    lidar: {range, min_range, offset: [ahead, left], yaw, noise, dropout, missed, baud}
    duration: {per_metre, per_aisle, plus}   # s: per metre of bed per aisle, per aisle, and once

Generator-only meanings: ``beds.radius`` is the radius of the *tightest*
aisle's centre line (signed: positive bends left), converted to the field
file's radius at aisle 0; ``null`` draws straight beds. Obstacles in an
aisle stand between its plant lines at least 1.5 m from its ends, aligned
with it; in a headland, in the lane beyond the bed ends on either side,
anywhere across the aisles. Neither is put within 1.5 m of the start or 1 m
of home. Each field gets a ``profile`` (``straight edges``, ``curved
plants``, ...) that sweeps group runs by.

The draws are made in the spec's order from ``numpy.random.default_rng(seed)``:
the same spec and seed give the same field, byte for byte. Every mistake in
a spec is ``file:line:col: message``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rowpilot.core.vocabulary import is_number
from rowpilot.core.yamlfile import FileError, MarkedDict, MarkedList, Where, did_you_mean
from rowpilot.core.yamlfile import load as load_yaml
from rowpilot.core.yamlfile import loads as loads_yaml
from rowpilot.sim.field import FIELDS_DIR, Field, field_from_dict

__all__ = ["GeneratorSpec", "load_generator", "generate", "field_text", "generated_field", "SHIPPED_SPEC", "GENERATORS_DIR"]

GENERATORS_DIR = FIELDS_DIR / "generators"
SHIPPED_SPEC = GENERATORS_DIR / "realistic.yaml"

_TOP = ("name", "beds", "aisle_width", "headland", "margin", "plants", "obstacles", "start", "home", "robot", "lidar",
        "duration")
_BEDS = ("count", "width", "length", "radius", "ragged")
_PLANTS = ("layout", "spacing", "radius", "missing", "random_gaps", "overhang")
_OBSTACLE = ("where", "count", "shape", "size", "appears", "stays", "name")
_ROBOT = ("tread_speed", "track_width", "length", "width", "accel", "slip", "skid")
_LIDAR = ("range", "min_range", "offset", "yaw", "noise", "dropout", "missed", "baud")
_AISLE_RULES = ("any", "outer", "first", "last", "start")
#: Obstacles keep this far (m) from the start pose and from home, and an aisle's obstacle this far from its ends.
KEEP_START = 1.5
KEEP_HOME = 1.0
KEEP_ENDS = 1.5
_TRIES = 50


# ---------------------------------------------------------------------------
# Draws


@dataclass(frozen=True)
class Draw:
    """One value to draw: ``fixed``, or uniform in ``[lo, hi]``, or one of ``options``."""

    where: Where
    fixed: Any = None
    lo: float | None = None
    hi: float | None = None
    whole: bool = False  # a whole number in [lo, hi], both included
    options: tuple["Draw", ...] = ()
    weights: tuple[float, ...] = ()

    def __call__(self, rng: np.random.Generator) -> Any:
        if self.options:
            p = np.array(self.weights, dtype=float)
            return self.options[int(rng.choice(len(self.options), p=p / p.sum()))](rng)
        if self.lo is not None and self.hi is not None:
            if self.whole:
                return int(rng.integers(int(self.lo), int(self.hi) + 1))
            return float(rng.uniform(self.lo, self.hi))
        return self.fixed


def _draw(value: Any, where: Where, what: str, kind: str = "number", lo: float | None = None,
          hi: float | None = None, null: bool = False) -> Draw:
    """Check a draw of ``kind`` (number, whole, text) within [lo, hi]; ``null`` allows null."""
    if isinstance(value, MarkedDict):
        for k in value:
            if k not in ("choose", "weights"):
                raise FileError(value.key_at(k), f"unknown key {k!r} in the draw of {what}{did_you_mean(str(k), ['choose', 'weights'])}")
        items = value.get("choose")
        if not isinstance(items, MarkedList) or not items:
            raise FileError(value.at("choose") if "choose" in value else value.where,
                            f"{what}: 'choose' is a non-empty list of draws")
        options = tuple(_draw(v, items.at(i), what, kind, lo, hi, null) for i, v in enumerate(items))
        weights = value.get("weights")
        if weights is None:
            weights = [1.0] * len(options)
        if (not isinstance(weights, list) or len(weights) != len(options)
                or not all(is_number(w) and w >= 0 for w in weights) or not sum(weights) > 0):
            raise FileError(value.at("weights"), f"{what}: 'weights' is a list of {len(options)} numbers >= 0, not all 0")
        return Draw(where, options=options, weights=tuple(float(w) for w in weights))
    if value is None:
        if not null:
            raise FileError(where, f"{what} cannot be null")
        return Draw(where, fixed=None)
    if kind == "text":
        if not isinstance(value, str):
            raise FileError(where, f"{what} is a word, not {value!r}")
        return Draw(where, fixed=value)
    if isinstance(value, list):
        if len(value) != 2 or not all(is_number(v) for v in value) or value[1] < value[0]:
            raise FileError(where, f"{what}: a range is [low, high] of numbers with low <= high, not {value!r}")
        a, b = value
        if kind == "whole" and not all(isinstance(v, int) for v in value):
            raise FileError(where, f"{what} is a whole number: its range is [low, high] of whole numbers")
        for v in (a, b):
            _bounds(v, where, what, lo, hi)
        return Draw(where, lo=float(a), hi=float(b), whole=kind == "whole")
    if not is_number(value) or (kind == "whole" and not isinstance(value, int)):
        need = "a whole number" if kind == "whole" else "a number"
        raise FileError(where, f"{what} is {need}, a range [low, high] or {{choose: [...]}}, not {value!r}")
    _bounds(value, where, what, lo, hi)
    return Draw(where, fixed=int(value) if kind == "whole" else float(value))


def _bounds(v: float, where: Where, what: str, lo: float | None, hi: float | None) -> None:
    if lo is not None and v < lo:
        raise FileError(where, f"{what} must be >= {lo:g}, not {v:g}")
    if hi is not None and v > hi:
        raise FileError(where, f"{what} must be <= {hi:g}, not {v:g}")


# ---------------------------------------------------------------------------
# The spec


@dataclass(frozen=True)
class ObstacleDraws:
    where: str  # "aisle" or "headland"
    count: Draw
    shape: Draw
    size: tuple[Draw, ...]  # along, across (a circle's diameter is across)
    appears: Draw
    stays: Draw
    name: str


@dataclass(frozen=True)
class GeneratorSpec:
    path: Path
    name: str
    draws: dict[str, Draw]  # "beds.count" -> its draw, ... (the scalars, in the spec's order)
    random_gaps: tuple[Draw, Draw, Draw] | None  # per_line, length min, length max
    overhang: tuple[Draw, Draw] | None  # probability, depth
    obstacles: tuple[ObstacleDraws, ...]
    start_aisle: Any  # a rule word or a whole number
    home_aisle: Any
    robot: dict[str, Draw]
    lidar: dict[str, Draw]
    offset: tuple[Draw, Draw] | None
    duration: tuple[float, float, float] | float | None  # (per_metre, per_aisle, plus) or fixed seconds

    @property
    def digest_text(self) -> str:
        return self.path.read_text(encoding="utf-8")


def _section(d: MarkedDict, key: str, allowed: tuple[str, ...], what: str, required: bool = False) -> MarkedDict:
    if key not in d or d[key] is None:
        if required:
            raise FileError(d.where, f"missing {key!r}")
        m = MarkedDict()
        m.where, m.key_where, m.value_where = d.at(key), {}, {}
        return m
    m = d[key]
    if not isinstance(m, MarkedDict):
        raise FileError(d.at(key), f"{what} is a mapping")
    for k in m:
        if k not in allowed:
            raise FileError(m.key_at(k), f"unknown key {k!r} in {what}{did_you_mean(str(k), allowed)}")
    return m


def _aisle_rule(m: MarkedDict, default: Any, allowed: tuple[str, ...], what: str) -> Any:
    v = m.get("aisle", default)
    if isinstance(v, bool) or not (v in allowed or (isinstance(v, int) and v >= 0)):
        raise FileError(m.at("aisle"), f"{what}: 'aisle' is {', '.join(allowed)} or an aisle number, not {v!r}")
    return v


def load_generator(path: str | Path) -> GeneratorSpec:
    """Read and check a generator spec; every problem is a FileError (``file:line:col``)."""
    path = Path(path)
    d = load_yaml(path)
    for k in d:
        if k not in _TOP:
            raise FileError(d.key_at(k), f"unknown key {k!r} in a generator spec{did_you_mean(str(k), _TOP)}")
    name = d.get("name", "generated")
    if not isinstance(name, str) or not name:
        raise FileError(d.at("name"), "'name' is a word")
    draws: dict[str, Draw] = {}
    beds = _section(d, "beds", _BEDS, "'beds'", required=True)
    for key, kind, lo, hi in (("count", "whole", 2, 60), ("width", "number", 0.05, None), ("length", "number", 1.0, None)):
        if key not in beds:
            raise FileError(beds.where, f"missing {key!r} in 'beds'")
        draws[f"beds.{key}"] = _draw(beds[key], beds.at(key), f"beds.{key}", kind, lo, hi)
    draws["beds.radius"] = _draw(beds.get("radius"), beds.at("radius"), "beds.radius", null=True)
    draws["beds.ragged"] = _draw(beds.get("ragged", 0.0), beds.at("ragged"), "beds.ragged", lo=0.0)
    for key in ("aisle_width", "headland"):
        if key not in d:
            raise FileError(d.where, f"missing {key!r}")
        draws[key] = _draw(d[key], d.at(key), key, lo=0.0)
    draws["margin"] = _draw(d.get("margin"), d.at("margin"), "margin", lo=0.0, null=True)
    plants = _section(d, "plants", _PLANTS, "'plants'")
    draws["plants.layout"] = _draw(plants.get("layout", "edges"), plants.at("layout"), "plants.layout", "text")
    for opt in _options(draws["plants.layout"]):
        if opt not in ("edges", "plants"):
            raise FileError(draws["plants.layout"].where, f"plants.layout draws 'edges' or 'plants', not {opt!r}")
    draws["plants.spacing"] = _draw(plants.get("spacing", 0.25), plants.at("spacing"), "plants.spacing", lo=0.02)
    draws["plants.radius"] = _draw(plants.get("radius", 0.12), plants.at("radius"), "plants.radius", lo=0.01)
    draws["plants.missing"] = _draw(plants.get("missing", 0.0), plants.at("missing"), "plants.missing", lo=0.0, hi=1.0)
    random_gaps = None
    if plants.get("random_gaps") is not None:
        rg = _section(plants, "random_gaps", ("per_line", "length"), "'random_gaps'")
        length = rg.get("length")
        if not isinstance(length, MarkedList) or len(length) != 2:
            raise FileError(rg.at("length"), "random_gaps.length is [min, max] (each a draw)")
        random_gaps = (_draw(rg.get("per_line", 0.0), rg.at("per_line"), "random_gaps.per_line", lo=0.0),
                       _draw(length[0], length.at(0), "random_gaps.length min", lo=0.01),
                       _draw(length[1], length.at(1), "random_gaps.length max", lo=0.01))
    overhang = None
    if plants.get("overhang") is not None:
        oh = _section(plants, "overhang", ("probability", "depth"), "'overhang'")
        overhang = (_draw(oh.get("probability", 0.0), oh.at("probability"), "overhang.probability", lo=0.0, hi=1.0),
                    _draw(oh.get("depth", 0.0), oh.at("depth"), "overhang.depth", lo=0.0, hi=0.12))
    obstacles = _obstacles(d)
    start = _section(d, "start", ("aisle", "x"), "'start'")
    start_aisle = _aisle_rule(start, "first", ("any", "outer", "first", "last"), "start")
    draws["start.x"] = _draw(start.get("x", 0.5), start.at("x"), "start.x", lo=0.0)
    home = _section(d, "home", ("aisle", "depth"), "'home'")
    home_aisle = _aisle_rule(home, "start", _AISLE_RULES, "home")
    draws["home.depth"] = _draw(home.get("depth", 0.5), home.at("depth"), "home.depth", lo=0.05, hi=0.95)
    robot_m = _section(d, "robot", _ROBOT, "'robot'")
    robot = {k: _draw(robot_m[k], robot_m.at(k), f"robot.{k}", lo=0.0, null=k == "accel") for k in robot_m}
    lidar_m = _section(d, "lidar", _LIDAR, "'lidar'")
    offset = None
    lidar: dict[str, Draw] = {}
    for k in lidar_m:
        if k == "offset":
            o = lidar_m[k]
            if not isinstance(o, MarkedList) or len(o) != 2:
                raise FileError(lidar_m.at(k), "lidar.offset is [ahead, left] (each a draw)")
            offset = (_draw(o[0], o.at(0), "lidar.offset ahead"), _draw(o[1], o.at(1), "lidar.offset left"))
        else:
            lidar[k] = _draw(lidar_m[k], lidar_m.at(k), f"lidar.{k}", "whole" if k == "baud" else "number",
                             lo=-180.0 if k == "yaw" else 0.0)
    duration: Any = None
    if d.get("duration") is not None:
        v = d["duration"]
        if is_number(v) and v > 0:
            duration = float(v)
        else:
            m = _section(d, "duration", ("per_metre", "per_aisle", "plus"), "'duration'")
            parts = []
            for k in ("per_metre", "per_aisle", "plus"):
                x = m.get(k, 0.0)
                if not is_number(x) or x < 0:
                    raise FileError(m.at(k), f"duration.{k} is a number >= 0 (seconds)")
                parts.append(float(x))
            duration = tuple(parts)
    return GeneratorSpec(path, name, draws, random_gaps, overhang, obstacles, start_aisle, home_aisle, robot, lidar,
                         offset, duration)


def _options(d: Draw) -> list[Any]:
    return [v for o in d.options for v in _options(o)] if d.options else [d.fixed]


def _obstacles(d: MarkedDict) -> tuple[ObstacleDraws, ...]:
    items = d.get("obstacles")
    if items is None:
        return ()
    if not isinstance(items, MarkedList):
        raise FileError(d.at("obstacles"), "'obstacles' is a list of {where, count, shape, size, ...}")
    out = []
    for i, item in enumerate(items):
        if not isinstance(item, MarkedDict):
            raise FileError(items.at(i), "an obstacles entry is a mapping {where, count, shape, size, ...}")
        for k in item:
            if k not in _OBSTACLE:
                raise FileError(item.key_at(k), f"unknown key {k!r} in an obstacles entry{did_you_mean(str(k), _OBSTACLE)}")
        where = item.get("where")
        if where not in ("aisle", "headland"):
            raise FileError(item.at("where") if "where" in item else item.where, "'where' is 'aisle' or 'headland'")
        shape = _draw(item.get("shape", "box"), item.at("shape"), "shape", "text")
        for opt in _options(shape):
            if opt not in ("box", "circle"):
                raise FileError(shape.where, f"'shape' draws 'box' or 'circle', not {opt!r}")
        size = item.get("size", [0.6, 0.4])
        if not isinstance(size, list) or len(size) != 2:
            raise FileError(item.at("size"), "'size' is [along, across] in m, each a draw (a circle's diameter is 'across')")
        at = size.at if isinstance(size, MarkedList) else (lambda i: item.at("size"))
        sizes = (_draw(size[0], at(0), "size along", lo=0.01), _draw(size[1], at(1), "size across", lo=0.01))
        name = item.get("name", f"{where} obstacle")
        if not isinstance(name, str):
            raise FileError(item.at("name"), "'name' is a word")
        out.append(ObstacleDraws(
            where, _draw(item.get("count", 1), item.at("count"), "count", "whole", 0, 100), shape, sizes,
            _draw(item.get("appears", 0.0), item.at("appears"), "appears", lo=0.0),
            _draw(item.get("stays"), item.at("stays"), "stays", lo=0.1, null=True), name))
    return tuple(out)


# ---------------------------------------------------------------------------
# Drawing a field


def _r(v: float) -> float:
    return round(float(v), 3)


def _pick_aisle(rule: Any, n: int, rng: np.random.Generator, start: int | None = None) -> int:
    if isinstance(rule, int):
        return min(rule, n - 1)
    if rule == "any":
        return int(rng.integers(n))
    if rule == "outer":
        return 0 if rng.random() < 0.5 else n - 1
    if rule == "last":
        return n - 1
    if rule == "start" and start is not None:
        return start
    return 0


def generate(spec: GeneratorSpec, seed: int) -> dict[str, Any]:
    """The field file (as plain data) that ``spec`` draws with ``seed``."""
    rng = np.random.default_rng(seed)
    dr = spec.draws
    count = int(dr["beds.count"](rng))
    width = _r(dr["beds.width"](rng))
    length = _r(dr["beds.length"](rng))
    tight = dr["beds.radius"](rng)
    ragged = _r(dr["beds.ragged"](rng))
    aisle = _r(dr["aisle_width"](rng))
    headland = _r(dr["headland"](rng))
    margin = dr["margin"](rng)
    pitch = aisle + width
    beds: dict[str, Any] = {"count": count, "width": width, "length": length}
    if tight is not None:
        # The spec draws the tightest aisle's radius; the field file gives aisle 0's. Bending left (the
        # centre on aisle 0's side) aisle 0 is the tightest; bending right the last aisle is.
        inner = 0.0 if tight > 0 else (count - 2) * pitch
        beds["radius"] = _r(math.copysign(abs(tight) + inner, tight))
    if ragged > 0:
        beds["ragged"] = ragged
    layout = dr["plants.layout"](rng)
    plants: dict[str, Any] = {"layout": layout}
    spacing, pr, missing = dr["plants.spacing"](rng), dr["plants.radius"](rng), dr["plants.missing"](rng)
    if layout == "plants":
        plants.update(spacing=_r(spacing), radius=_r(pr), missing=_r(missing))
    if spec.random_gaps is not None:
        per_line, lo, hi = (d(rng) for d in spec.random_gaps)
        if per_line > 0:
            plants["random_gaps"] = {"per_line": _r(per_line), "length": [_r(min(lo, hi)), _r(max(lo, hi))]}
    if spec.overhang is not None:
        prob, depth = (d(rng) for d in spec.overhang)
        if prob > 0 and depth > 0:
            plants["overhang"] = {"probability": _r(prob), "depth": _r(depth)}
    aisles = count - 1
    start_aisle = _pick_aisle(spec.start_aisle, aisles, rng)
    start_x = _r(dr["start.x"](rng))
    home_aisle = _pick_aisle(spec.home_aisle, aisles, rng, start_aisle)
    home_x = _r(-dr["home.depth"](rng) * headland)
    data: dict[str, Any] = {
        "name": f"{spec.name} {seed}",
        "profile": f"{'curved' if tight is not None else 'straight'} {layout}",
        "seed": int(seed),
        "beds": beds,
        "aisle_width": aisle,
        "headland": headland,
    }
    if margin is not None:
        data["margin"] = _r(margin)
    data["plants"] = plants
    data["obstacles"] = []
    data["start"] = {"aisle": start_aisle, "x": start_x, "heading": 0}
    data["home"] = {"aisle": home_aisle, "x": home_x}
    robot = {k: (None if v is None else _r(v)) for k, v in ((k, d(rng)) for k, d in spec.robot.items())}
    if robot:
        data["robot"] = robot
    lidar: dict[str, Any] = {k: (int(v) if k == "baud" else _r(v)) for k, v in ((k, d(rng)) for k, d in spec.lidar.items())}
    if spec.offset is not None:
        lidar["offset"] = [_r(spec.offset[0](rng)), _r(spec.offset[1](rng))]
    if lidar:
        data["lidar"] = lidar
    if isinstance(spec.duration, tuple):
        per_metre, per_aisle, plus = spec.duration
        data["duration"] = float(round(per_metre * aisles * length + per_aisle * aisles + plus))
    elif spec.duration is not None:
        data["duration"] = spec.duration
    # The obstacles go where this field's geometry (bends, ragged ends) leaves room for them.
    field = _field(data, spec, seed)
    data["obstacles"] = _place_obstacles(spec, field, rng)
    return data


def _field(data: dict[str, Any], spec: GeneratorSpec, seed: int) -> Field:
    text = yaml.safe_dump(data, sort_keys=False)
    return field_from_dict(loads_yaml(text, f"{spec.path}#{seed}"))


def _place_obstacles(spec: GeneratorSpec, field: Field, rng: np.random.Generator) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    sx, sy, _ = field.start
    hx, hy = field.home
    aisles = field.bed_count - 1
    for entry in spec.obstacles:
        for j in range(int(entry.count(rng))):
            shape = entry.shape(rng)
            along, across = (float(d(rng)) for d in entry.size)
            radius = across / 2
            appears, stays = entry.appears(rng), entry.stays(rng)
            half = radius if shape == "circle" else math.hypot(along, across) / 2
            for _ in range(_TRIES):
                if entry.where == "aisle":
                    k = int(rng.integers(aisles))
                    a = field.aisles[k]
                    lo = (a.x0 if a.both0 is None else a.both0) + KEEP_ENDS
                    hi = (a.x1 if a.both1 is None else a.both1) - KEEP_ENDS
                    s = float(rng.uniform(lo, hi)) if lo < hi else (a.x0 + a.x1) / 2
                    room = max(a.half_width - (radius if shape == "circle" else across / 2) - 0.02, 0.0)
                    n = a.y + float(rng.uniform(-room, room))
                else:
                    far = rng.random() < 0.5
                    keep = min(0.1 + (radius if shape == "circle" else along / 2), field.headland / 2)
                    depth = float(rng.uniform(keep, max(field.headland - keep, keep)))
                    s = field.bed_length + depth if far else -depth
                    n = float(rng.uniform(-(aisles - 1) * field.pitch - field.aisle_width / 2, field.aisle_width / 2))
                x, y = field.from_field(s, n)
                if math.hypot(x - sx, y - sy) - half >= KEEP_START and math.hypot(x - hx, y - hy) - half >= KEEP_HOME:
                    break
            else:
                continue  # no room away from the start and home: this obstacle is left out
            label = f"{entry.name} {j}" if entry.count.fixed != 1 else entry.name
            o: dict[str, Any] = {"name": label}
            if shape == "circle":
                o.update(circle=[_r(x), _r(y)], radius=_r(radius))
            else:
                o["box"] = [_r(x - along / 2), _r(y - across / 2), _r(x + along / 2), _r(y + across / 2)]
                heading = math.degrees(field.direction(s))
                if abs(heading) > 0.05:
                    o["heading"] = round(heading, 1)
            if appears:
                o["from"] = _r(appears)
            if stays is not None:
                o["to"] = _r((appears or 0.0) + stays)
            out.append(o)
    return out


def field_text(spec: GeneratorSpec, seed: int) -> str:
    """The field file ``spec`` draws with ``seed``, as YAML text (checked: it loads)."""
    data = generate(spec, seed)
    head = (f"# Drawn by: rowpilot field generate {spec.path} --seed {seed}\n"
            f"# (profile {data['profile']}; the field-file reference describes every key)\n")
    text = head + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120)
    field_from_dict(loads_yaml(text, f"{spec.path}#{seed}"))  # a spec that draws a bad field says so here
    return text


def generated_field(spec: GeneratorSpec, seed: int) -> Field:
    """The field itself (loaded from :func:`field_text`)."""
    return field_from_dict(loads_yaml(field_text(spec, seed), f"{spec.path}#{seed}"))
