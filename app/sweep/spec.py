"""Sweep spec files: which fields, trees, seeds, flag schedules and tree parameters to run.

::

    name: headland study        # optional; the default --out is sweep-<file stem>
    world: 2d                   # optional: 2d (default), mujoco (the extra), or [2d, mujoco] for both
    fields: [../sim/fields/*.yaml]          # files or globs, relative to this file, or generated fields:
    #   fields: [{generate: ../sim/fields/generators/realistic.yaml, count: 200, first: 0}]  (seeds first .. first+count-1)
    #   or {generate: ..., seeds: [3, 17, 42]}
    trees: [../trees/mission.yaml, ../trees/mission_headland.yaml]
    seeds: {from: 0, to: 4}     # or a list: [0, 1, 7]; 'to' is included; or 'field': each generated
                                #   field's own seed (0 for a field file), one run per field
    operator: 60                # optional: sim --operator (answers each call for help after 60 s)
    until_done: true            # optional: sim --until-done (a run ends once the field is done)
    duration: 120               # simulated seconds per run; 'field': each field's own
    rate: 100                   # optional, control ticks per second (sim --rate)
    flags:                      # optional; absent: each field's own schedule
      - []                      #   a list of schedules, one run each: none,
      - [basketFull@60]         #   sim --flag's NAME@FROM[-TO],
      - field                   #   or the field's own
    overrides:                  # optional; every combination of these values
      GoalHandler.side_goal: [430, 450, 470]
      initial: {next_turn: [1, -1]}
    # or explicit combinations:  overrides: {rows: [{GoalHandler.side_goal: 430}, ...]}

A single schedule for every run is a plain list: ``flags: [basketFull@60]``.
Runs are the product worlds x fields x trees x flag schedules x override
combinations x seeds, in that order. A generated field is drawn when the spec
is loaded (``rowpilot field generate SPEC --seed N`` gives the same file) and
sent to the workers as its text; its runs are grouped in the summary by the
generator's name and the field's profile. Every mistake is a :class:`FileError`
(``file:line:col: message``), checked before anything runs: each field and
tree is loaded and every override combination is built on every tree.
"""

from __future__ import annotations

import glob
import hashlib
import itertools
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rowpilot import __version__
from rowpilot.app.sweep.overrides import INITIAL, Override, build_tree, initial_override, leaf_override
from rowpilot.core.yamlfile import FileError, MarkedDict, MarkedList, Where, did_you_mean
from rowpilot.core.yamlfile import load as load_yaml

TOP_LEVEL = ("name", "fields", "trees", "seeds", "duration", "rate", "flags", "overrides", "batch", "world",
             "operator", "until_done")
SEEDS_OF_FIELDS = "field"  # seeds: each generated field's own seed
FIELD_SCHEDULE = "field"  # a flags entry: the field's own schedule
MAX_RUNS = 100_000
DEFAULT_DURATION = 300.0  # rowpilot sim's, for a field without 'duration'


@dataclass(frozen=True)
class Bundle:
    """The files of a field or a tree (its subtrees too), so workers need not share a disk with us."""

    entry: str  # the main file, relative to the bundle's root
    files: tuple[tuple[str, bytes], ...]  # (relative path, content)

    @property
    def content_digest(self) -> str:
        """What a run's result depends on: the entry file's content, and the other files' (they are named by it)."""
        h = hashlib.sha256()
        for rel, data in sorted(self.files, key=lambda f: (f[0] != self.entry, f[0])):
            h.update((b"" if rel == self.entry else rel.encode()) + b"\0" + hashlib.sha256(data).digest())
        return h.hexdigest()[:16]

    @property
    def digest(self) -> str:
        """The bundle's identity (names too): workers extract each bundle once under it."""
        h = hashlib.sha256()
        for rel, data in self.files:
            h.update(rel.encode() + b"\0" + hashlib.sha256(data).digest())
        h.update(b"entry\0" + self.entry.encode())
        return h.hexdigest()[:16]

    @classmethod
    def of(cls, entry: Path, files: list[Path]) -> "Bundle":
        paths = sorted({p.resolve() for p in (entry, *files)})
        root = Path(os.path.commonpath([p.parent for p in paths]))
        return cls(entry.resolve().relative_to(root).as_posix(),
                   tuple((p.relative_to(root).as_posix(), p.read_bytes()) for p in paths))


@dataclass(frozen=True)
class Run:
    """One simulated run: what ``rowpilot sim FIELD --tree TREE --seed SEED --duration D --flag ...`` does."""

    index: int  # its place in the spec's order
    key: str  # hash of everything the result depends on (resume skips keys already done)
    field: str  # as the spec names it
    tree: str
    seed: int
    duration: float
    rate: float
    flags: tuple[str, ...] | None  # None: the field's own schedule
    overrides: tuple[tuple[str, Any], ...]  # (override name, value), in spec order
    field_bundle: str  # Bundle digests
    tree_bundle: str
    world: str = "2d"  # rowpilot.sim.worlds: '2d' or 'mujoco'
    operator: float | None = None  # sim --operator SECONDS
    group: str | None = None  # the summary's group: a generated field's "SPEC [profile]"; None: the field
    generated: tuple[str, int] | None = None  # (generator spec as named, seed) of a generated field
    until_done: bool = False  # sim --until-done

    @property
    def flags_text(self) -> str:
        return FIELD_SCHEDULE if self.flags is None else " ".join(self.flags)

    def sim_command(self, base: Path | None = None) -> str:
        """The ``rowpilot sim`` command line that reproduces this run (overrides aside), from the current directory.

        ``base`` is the spec's folder, which the field and tree names are relative to.
        """
        field, tree = self.field, self.tree
        first = ""
        if self.generated is not None:  # draw the field first, as the sweep did
            gen, n = self.generated
            if base is not None:
                gen = os.path.relpath(os.path.join(base, gen))
            field = f"{Path(gen).stem}-{n}.yaml"
            first = f"rowpilot field generate {gen} --seed {n} -o {field} && "
            if base is not None:
                tree = os.path.relpath(os.path.join(base, tree))
        elif base is not None:
            field, tree = (os.path.relpath(os.path.join(base, p)) for p in (field, tree))
        flags = "" if self.flags is None else "".join(f" --flag {f}" for f in self.flags)
        operator = "" if self.operator is None else f" --operator {self.operator:g}"
        done = " --until-done" if self.until_done else ""
        world = "" if self.world == "2d" else f" --world {self.world}"
        return (f"{first}rowpilot sim {field} --tree {tree} --seed {self.seed} --duration {self.duration:g} "
                f"--rate {self.rate:g}{flags}{operator}{done}{world}")


@dataclass
class Spec:
    path: Path
    name: str
    runs: list[Run]
    overrides: dict[str, Override]  # by name, in column order
    bundles: dict[str, Bundle] = field(default_factory=dict)
    batch: int | None = None


def run_key(field_digest: str, tree_digest: str, seed: int, duration: float, rate: float,
            flags: tuple[str, ...] | None, overrides: tuple[tuple[str, Any], ...], operator: float | None = None,
            until_done: bool = False, world: str = "2d") -> str:
    """The hash that names a run's result: same inputs and project version, same result."""
    doc = {"version": __version__, "field": field_digest, "tree": tree_digest, "seed": seed,
           "duration": duration, "rate": rate, "flags": None if flags is None else list(flags),
           "overrides": [[n, v] for n, v in overrides]}
    if operator is not None:  # (absent from the keys of runs without them, which stay as they were)
        doc["operator"] = operator
    if until_done:
        doc["until_done"] = True
    if world != "2d":  # (a 2D run's key is what it was before there were worlds)
        doc["world"] = world
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


class _Reader:
    def __init__(self, path: Path, data: MarkedDict) -> None:
        self.path = path
        self.base = path.parent
        self.d = data

    # -- small typed reads -------------------------------------------------
    def _list(self, key: str) -> MarkedList:
        value = self.d.get(key)
        if value is None:
            raise FileError(self.d.where, f"missing {key!r}")
        if isinstance(value, str):
            value = _one(value, self.d.at(key))
        if not isinstance(value, MarkedList) or not value:
            raise FileError(self.d.at(key), f"{key!r} must be a non-empty list")
        return value

    def _number(self, key: str, default: float | None) -> float:
        value = self.d.get(key, default)
        if value is None:
            raise FileError(self.d.where, f"missing {key!r} (simulated seconds per run, or 'field')")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
            also = " (or 'field': each field's own)" if key == "duration" else ""
            raise FileError(self.d.at(key), f"{key!r} must be a number above 0{also}, not {value!r}")
        return float(value)

    # -- sections ----------------------------------------------------------
    def files(self, key: str, what: str, items: MarkedList | None = None) -> list[tuple[str, Path, Where]]:
        out: list[tuple[str, Path, Where]] = []
        seen: set[Path] = set()
        items = self._list(key) if items is None else items
        for i, item in enumerate(items):
            where = items.at(i)
            if not isinstance(item, str) or not item:
                raise FileError(where, f"a {what} is a path or a glob (relative to the spec), not {item!r}")
            if glob.has_magic(item):
                hits = sorted(glob.glob(os.path.join(self.base, item), recursive=True))
                if not hits:
                    raise FileError(where, f"no {what} matches {item!r} (relative to {self.base or '.'})")
                names = [os.path.relpath(h, self.base) if not os.path.isabs(item) else h for h in hits]
            else:
                if not (self.base / item).is_file():
                    raise FileError(where, f"no such {what} file: {item}")
                names = [item]
            for name in names:
                resolved = (self.base / name).resolve()
                if resolved not in seen:
                    seen.add(resolved)
                    out.append((Path(name).as_posix(), self.base / name, where))
        return out

    def fields(self) -> list[tuple[str, Path | None, Where, tuple[str, int] | None]]:
        """(name, path, where, generated) of each field: files and globs, and {generate, count, first} entries.

        A generated field has no path: ``generated`` is (the generator spec as named, seed).
        """
        items = self._list("fields")
        out: list[tuple[str, Path | None, Where, tuple[str, int] | None]] = []
        seen: set[Path] = set()
        for i, item in enumerate(items):
            if not isinstance(item, MarkedDict):
                one = MarkedList([item])
                one.where, one.item_where = items.where, [items.at(i)]
                for name, path, where in self.files("fields", "field", one):
                    if path.resolve() not in seen:
                        seen.add(path.resolve())
                        out.append((name, path, where, None))
                continue
            for k in item:
                if k not in ("generate", "count", "first", "seeds"):
                    raise FileError(item.key_at(k), f"unknown key {k!r} in a generated fields entry"
                                    f"{did_you_mean(str(k), ['generate', 'count', 'first', 'seeds'])}; give "
                                    "{generate, count, first} or {generate, seeds}")
            gen = item.get("generate")
            if not isinstance(gen, str) or not gen:
                raise FileError(item.at("generate") if "generate" in item else item.where,
                                "'generate' names a generator spec (relative to this file), e.g. ../sim/fields/generators/realistic.yaml")
            if not (self.base / gen).is_file():
                raise FileError(item.at("generate"), f"no such generator spec: {gen}")
            name = Path(gen).as_posix()
            if "seeds" in item:
                if "count" in item or "first" in item:
                    raise FileError(item.key_at("seeds"), "give 'seeds' or 'count' (and 'first'), not both")
                chosen = item["seeds"]
                if not isinstance(chosen, list) or not chosen or not all(_is_seed(v) for v in chosen) \
                        or len(set(chosen)) != len(chosen):
                    raise FileError(item.at("seeds"), "'seeds' (the fields to draw) is a list of distinct integers >= 0")
                out.extend((f"{name}#{n}", None, items.at(i), (name, n)) for n in chosen)
                continue
            count, first = item.get("count"), item.get("first", 0)
            if not _is_seed(count) or count < 1:
                raise FileError(item.at("count") if "count" in item else item.where, "'count' (fields to draw) is an integer >= 1")
            if not _is_seed(first):
                raise FileError(item.at("first"), "'first' (the first field's seed) is an integer >= 0")
            out.extend((f"{name}#{n}", None, items.at(i), (name, n)) for n in range(first, first + count))
        return out

    def worlds(self) -> list[str]:
        """'world': one name or a list of them (default: the 2D world); mujoco must be installed."""
        from rowpilot.sim.worlds import DEFAULT_WORLD, WORLDS, WorldUnavailable, require

        value = self.d.get("world", DEFAULT_WORLD)
        items, wheres = ([value], [self.d.at("world") if "world" in self.d else self.d.where]) \
            if not isinstance(value, list) else (list(value), [value.at(i) for i in range(len(value))])
        if not items:
            raise FileError(self.d.at("world"), f"'world' is one of {', '.join(WORLDS)} or a list of them")
        out: list[str] = []
        for name, where in zip(items, wheres):
            if name not in WORLDS:
                raise FileError(where, f"unknown world {name!r}{did_you_mean(str(name), WORLDS)}; the worlds are "
                                       f"{', '.join(WORLDS)}")
            if name in out:
                raise FileError(where, f"world {name!r} is listed twice")
            try:
                require(name)
            except WorldUnavailable as exc:
                raise FileError(where, str(exc)) from None
            out.append(name)
        return out

    def seeds(self) -> list[int] | None:
        """The seeds, or None for 'field' (each generated field's own)."""
        value = self.d.get("seeds")
        if value == SEEDS_OF_FIELDS:
            return None
        where = self.d.at("seeds")
        if value is None:
            raise FileError(self.d.where, "missing 'seeds': a list, or {from, to}")
        if isinstance(value, MarkedDict):
            for k in value:
                if k not in ("from", "to"):
                    raise FileError(value.key_at(k), f"unknown key {k!r} in 'seeds'{did_you_mean(str(k), ['from', 'to'])}; "
                                    "give {from, to}")
            ends = []
            for k in ("from", "to"):
                v = value.get(k)
                if not _is_seed(v):
                    raise FileError(value.at(k) if k in value else value.where, f"seeds: {k!r} must be an integer >= 0")
                ends.append(v)
            if ends[1] < ends[0]:
                raise FileError(value.at("to"), "seeds: 'to' must not be below 'from'")
            return list(range(ends[0], ends[1] + 1))
        if _is_seed(value):
            return [value]
        if not isinstance(value, MarkedList) or not value:
            raise FileError(where, "'seeds' must be a non-empty list of integers >= 0, or {from, to}")
        out: list[int] = []
        for i, v in enumerate(value):
            if not _is_seed(v):
                raise FileError(value.at(i), f"a seed is an integer >= 0 (rowpilot sim --seed), not {v!r}")
            if v in out:
                raise FileError(value.at(i), f"seed {v} is listed twice")
            out.append(v)
        return out

    def flag_schedules(self) -> list[tuple[str, ...] | None]:
        if "flags" not in self.d or self.d["flags"] is None:
            return [None]
        value = self.d["flags"]
        where = self.d.at("flags")
        if value == FIELD_SCHEDULE:
            return [None]
        if isinstance(value, str):
            return [self._schedule(_one(value, where), where)]
        if not isinstance(value, MarkedList):
            raise FileError(where, "'flags' is a schedule [NAME@FROM[-TO], ...] or a list of schedules")
        if value and all(isinstance(v, str) and v != FIELD_SCHEDULE for v in value):
            return [self._schedule(value, where)]
        if not value:
            return [()]
        out: list[tuple[str, ...] | None] = []
        for i, item in enumerate(value):
            sched = None if item == FIELD_SCHEDULE else self._schedule(item, value.at(i))
            if sched in out:
                raise FileError(value.at(i), "this flag schedule is listed twice")
            out.append(sched)
        return out

    def _schedule(self, items: Any, where: Where) -> tuple[str, ...]:
        from rowpilot.app.commands import UsageError
        from rowpilot.app.flag_schedule import flag_window  # the parser of sim --flag, so both read alike

        if not isinstance(items, list):
            raise FileError(where, f"a flag schedule is a list of NAME@FROM[-TO] (or {FIELD_SCHEDULE!r}), not {items!r}")
        out = []
        for i, item in enumerate(items):
            at = items.at(i) if isinstance(items, MarkedList) else where
            if not isinstance(item, str):
                raise FileError(at, f"a flag is NAME@FROM[-TO], as rowpilot sim --flag, not {item!r}")
            try:
                flag_window(item)
            except UsageError as exc:
                raise FileError(at, str(exc).replace("--flag ", "flag ", 1)) from None
            out.append(item)
        return tuple(out)

    def overrides(self) -> tuple[dict[str, Override], list[tuple[tuple[Override, Any], ...]]]:
        """(every override by name, the combinations to run: each a tuple of (Override, value))."""
        value = self.d.get("overrides")
        if value is None:
            return {}, [()]
        if not isinstance(value, MarkedDict) or not value:
            raise FileError(self.d.at("overrides"), "'overrides' maps NODE.param (or initial: {key: ...}) to values, "
                            "or holds 'rows'")
        known: dict[str, Override] = {}
        if "rows" in value:
            if len(value) > 1:
                other = next(k for k in value if k != "rows")
                raise FileError(value.key_at(other), "'overrides' holds either 'rows' or parameters to combine, not both")
            rows = value["rows"]
            if not isinstance(rows, MarkedList) or not rows:
                raise FileError(value.at("rows"), "'rows' is a non-empty list of mappings NODE.param: value")
            combos = []
            for i, row in enumerate(rows):
                if not isinstance(row, MarkedDict):
                    raise FileError(rows.at(i), "a row maps NODE.param (or initial: {key: value}) to one value")
                combo = tuple(self._settings(row, known, single=True))
                if combo in combos:
                    raise FileError(rows.at(i), "this row is listed twice")
                combos.append(combo)
            return known, combos
        axes = [[(ov, v) for v in values] for ov, values in self._settings(value, known, single=False)]
        return known, [tuple(c) for c in itertools.product(*axes)]

    def _settings(self, d: MarkedDict, known: dict[str, Override], single: bool) -> list[tuple[Override, Any]]:
        out: list[tuple[Override, Any]] = []
        for name, v in d.items():
            if name == INITIAL:
                if not isinstance(v, MarkedDict) or not v:
                    raise FileError(d.at(name), "'initial' maps blackboard keys to values")
                entries = [(initial_override(k, v.key_at(k)), v[k], v.at(k)) for k in v]
            else:
                if not isinstance(name, str):
                    raise FileError(d.key_at(name), f"an override is named NODE.param, not {name!r}")
                entries = [(leaf_override(name, d.key_at(name)), v, d.at(name))]
            for ov, values, at in entries:
                ov = known.setdefault(ov.name, ov)
                if single:
                    out.append((ov, values))
                    continue
                if not isinstance(values, list):
                    values = [values]
                if not values:
                    raise FileError(at, f"{ov.name}: give at least one value")
                for i, x in enumerate(values):
                    if x in values[:i]:
                        raise FileError(values.at(i) if isinstance(values, MarkedList) else at,
                                        f"{ov.name}: value {x!r} is listed twice")
                out.append((ov, values))
        return out


def _one(text: str, where: Where) -> MarkedList:
    out = MarkedList([text])
    out.where, out.item_where = where, [where]
    return out


def _is_seed(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def load_spec(path: str | Path) -> Spec:
    """Read and check a sweep spec; every problem is a :class:`FileError`."""
    from rowpilot.sim.field import load_field

    path = Path(path)
    data = load_yaml(path)
    for key in data:
        if key not in TOP_LEVEL:
            raise FileError(data.key_at(key), f"unknown key {key!r}{did_you_mean(str(key), TOP_LEVEL)}; "
                            f"a sweep spec has {', '.join(TOP_LEVEL)}")
    r = _Reader(path, data)
    name = data.get("name", path.stem)
    if not isinstance(name, str) or not name:
        raise FileError(data.at("name"), "'name' is a string")
    worlds = r.worlds()
    fields = r.fields()
    trees = r.files("trees", "tree")
    seeds = r.seeds()
    # 'field': each field file's own 'duration', else 300 s, as rowpilot sim without --duration.
    duration = None if data.get("duration") == FIELD_SCHEDULE else r._number("duration", None)
    rate = r._number("rate", 100.0)
    operator = None
    if data.get("operator") is not None:
        operator = data["operator"]
        if isinstance(operator, bool) or not isinstance(operator, (int, float)) or operator < 0:
            raise FileError(data.at("operator"), f"'operator' (sim --operator: seconds before a call for help is "
                            f"answered) is a number >= 0, not {operator!r}")
        operator = float(operator)
        if any(w != "2d" for w in worlds):  # as sim --operator: only the 2D world can answer a call, so far
            raise FileError(data.at("operator"), "'operator' works in the 2D world only (world: 2d)")
    until_done = data.get("until_done", False)
    if not isinstance(until_done, bool):
        raise FileError(data.at("until_done"), f"'until_done' (sim --until-done) is true or false, not {until_done!r}")
    schedules = r.flag_schedules()
    overrides, combos = r.overrides()
    batch = data.get("batch")
    if batch is not None and (isinstance(batch, bool) or not isinstance(batch, int) or batch < 1):
        raise FileError(data.at("batch"), "'batch' (runs per task) is an integer >= 1")
    per_field = 1 if seeds is None else len(seeds)
    total = len(worlds) * len(fields) * len(trees) * len(schedules) * len(combos) * per_field
    if total > MAX_RUNS:
        raise FileError(data.where, f"{total} runs is more than {MAX_RUNS}; split the sweep")

    bundles: dict[str, Bundle] = {}
    contents: dict[str, str] = {}  # bundle digest -> content digest
    field_digests, durations, groups = [], [], []
    generators: dict[str, Any] = {}
    for fname, fpath, fwhere, generated in fields:
        if generated is None:
            assert fpath is not None
            f = load_field(fpath)  # its own errors, at their own file:line:col
            b = Bundle.of(fpath, [])
            groups.append(None)
        else:
            from rowpilot.sim.generate import field_text, load_generator

            gen, n = generated
            if gen not in generators:
                generators[gen] = load_generator(r.base / gen)  # its own errors, at their own file:line:col
            text = field_text(generators[gen], n)
            entry = f"{Path(gen).stem}-{n}.yaml"
            b = Bundle(entry, ((entry, text.encode("utf-8")),))
            from rowpilot.core.yamlfile import loads
            from rowpilot.sim.field import field_from_dict

            f = field_from_dict(loads(text, fname))
            groups.append(f"{gen} [{f.profile}]" if f.profile else gen)
        durations.append(duration or f.duration or DEFAULT_DURATION)
        bundles[b.digest] = b
        contents[b.digest] = b.content_digest
        field_digests.append(b.digest)
    tree_digests = []
    for tname, tpath, _ in trees:
        for combo in combos:
            loaded = build_tree(tpath, dict(combo), display=tname)
        b = Bundle.of(tpath, list(loaded.files))
        bundles[b.digest] = b
        contents[b.digest] = b.content_digest
        tree_digests.append(b.digest)

    runs: list[Run] = []
    for world in worlds:
        for (fname, _, _, generated), fd, dur, group in zip(fields, field_digests, durations, groups):
            field_seeds = seeds if seeds is not None else [generated[1] if generated is not None else 0]
            for (tname, _, _), td in zip(trees, tree_digests):
                for sched in schedules:
                    for combo in combos:
                        values = tuple((ov.name, v) for ov, v in combo)
                        for seed in field_seeds:
                            key = run_key(contents[fd], contents[td], seed, dur, rate, sched, values, operator,
                                          until_done, world)
                            runs.append(Run(len(runs), key, fname, tname, seed, dur, rate, sched, values, fd, td,
                                            world, operator, group, generated, until_done))
    return Spec(path, name, runs, overrides, bundles, batch)


__all__ = ["Spec", "Run", "Bundle", "load_spec", "run_key", "TOP_LEVEL"]
