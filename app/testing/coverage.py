"""Tree coverage: how often each node was ticked and returned SUCCESS, FAILURE and RUNNING, over runs.

BehaviorTree.CPP's ``TreeObserver`` counts each node's transitions for
exactly this. Here a py_trees visitor does it (:class:`CoverageVisitor`):
py_trees hands every node a tick reaches to the tree's visitors once, after
its tick, with the status it returned, and rowpilot.engine does the same on
its visiting path. With no visitor the engine ticks its plain path, so a run
without ``--coverage`` pays nothing for it.

Counts are kept per node by its place in the tree (child indices from the
root), so runs of the same tree file in other processes add up. A node a
stand-in replaced counts for nothing in that run (nor do its children).
"States never entered" are the cases of a ``switch`` whose body never ran
and the declared values of a state key the tree uses (``/go_home/phase``:
IDLE, OUT, AT_HOME, BACK) that the key never held after a tick.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees
from py_trees.common import Status

from rowpilot.core import keys as keymod
from rowpilot.trees import LoadedTree, load_tree

_INDEX = {Status.SUCCESS: 1, Status.FAILURE: 2, Status.RUNNING: 3, Status.INVALID: 4}  # 4: counted nowhere
_STORAGE = py_trees.blackboard.Blackboard.storage

Path_ = tuple[int, ...]


def state_keys(loaded: LoadedTree) -> dict[str, tuple[Any, ...]]:
    """The state keys (keys with declared values) the tree's nodes touch, with their values."""
    used: set[str] = set()
    for node in loaded.root.iterate():
        for client in node.blackboards:
            used.update(client.remappings.values())
    for d in loaded.details.values():
        used.update(v for v in d.params.values() if isinstance(v, str) and v.startswith("/"))
    declared = {k: v.values for k, v in keymod.KEYS.items() if v.values}
    return {k: declared[k] for k in sorted(used) if k in declared}


class CoverageVisitor(py_trees.visitors.VisitorBase):
    """Counts, per node ticked, its ticks and the statuses it returned; after each tick, the state keys' values."""

    def __init__(self, keys: list[str] | None = None) -> None:
        super().__init__(full=False)
        # node -> [ticks, success, failure, running, invalid]; nodes hash by identity, and are kept alive here
        self.counts: dict[py_trees.behaviour.Behaviour, list[int]] = {}
        self.keys = list(keys or ())
        self.seen: dict[str, set[Any]] = {k: set() for k in self.keys}
        self.ticks = 0

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        # Called for every node every tick reaches: a dictionary lookup and two additions.
        try:
            c = self.counts[behaviour]
        except KeyError:
            c = self.counts[behaviour] = [0, 0, 0, 0, 0]
        c[0] += 1
        c[_INDEX[behaviour.status]] += 1

    def finalise(self) -> None:
        self.ticks += 1
        for key in self.keys:
            v = _STORAGE.get(key)
            if v is not None:
                self.seen[key].add(v)

    def by_place(self, root: py_trees.behaviour.Behaviour) -> dict[Path_, list[int]]:
        """The counts by place in the tree (stand-ins and what they replaced left out)."""
        out: dict[Path_, list[int]] = {}

        def walk(node: py_trees.behaviour.Behaviour, place: Path_) -> None:
            if getattr(node, "rowpilot_stand_in", None) is not None:
                return
            c = self.counts.get(node)
            if c is not None:
                out[place] = c[:4]
            for i, child in enumerate(node.children):
                walk(child, (*place, i))

        walk(root, ())
        return out


@dataclass
class TreeCoverage:
    """Counts of one tree file summed over runs."""

    nodes: dict[Path_, list[int]] = field(default_factory=dict)
    states: dict[str, set[Any]] = field(default_factory=dict)
    runs: int = 0
    ticks: int = 0

    def add(self, nodes: dict[Path_, list[int]], states: dict[str, set[Any]], ticks: int) -> None:
        for place, c in nodes.items():
            mine = self.nodes.setdefault(place, [0, 0, 0, 0])
            for i in range(4):
                mine[i] += c[i]
        for k, vs in states.items():
            self.states.setdefault(k, set()).update(vs)
        self.runs += 1
        self.ticks += ticks


class Coverage:
    """Coverage of every tree file run, summed over runs (in this process or sent back by others)."""

    def __init__(self) -> None:
        self.trees: dict[str, TreeCoverage] = {}

    def add_run(self, tree_file: str | Path, visitor: CoverageVisitor, root: py_trees.behaviour.Behaviour) -> None:
        self.tree(tree_file).add(visitor.by_place(root), visitor.seen, visitor.ticks)

    def tree(self, tree_file: str | Path) -> TreeCoverage:
        return self.trees.setdefault(str(Path(tree_file).resolve()), TreeCoverage())

    # -- between processes: plain data ------------------------------------------------------
    def to_data(self) -> dict[str, Any]:
        return {t: {"nodes": {".".join(map(str, p)): c for p, c in tc.nodes.items()},
                    "states": {k: sorted(map(str, vs)) for k, vs in tc.states.items()},
                    "runs": tc.runs, "ticks": tc.ticks} for t, tc in self.trees.items()}

    def merge_data(self, data: dict[str, Any]) -> None:
        for t, d in data.items():
            tc = self.trees.setdefault(t, TreeCoverage())
            nodes = {tuple(int(i) for i in p.split(".") if i != ""): c for p, c in d["nodes"].items()}
            tc.add(nodes, {k: set(v) for k, v in d["states"].items()}, d["ticks"])
            tc.runs += d["runs"] - 1

    # -- the report ---------------------------------------------------------------------------
    def report(self) -> "Report":
        return Report([_tree_report(Path(t), tc) for t, tc in sorted(self.trees.items())])


@dataclass
class NodeLine:
    place: Path_
    depth: int
    name: str
    type: str
    counts: list[int]
    path: str


@dataclass
class TreeReport:
    tree: Path
    nodes: list[NodeLine]
    never: list[NodeLine]
    states_never: list[str]
    runs: int
    ticks: int

    @property
    def reached(self) -> int:
        return sum(1 for n in self.nodes if n.counts[0])

    @property
    def percent(self) -> float:
        return 100.0 * self.reached / max(len(self.nodes), 1)


def _kind(node: py_trees.behaviour.Behaviour, loaded: LoadedTree) -> str:
    origin = getattr(node, "rowpilot_leaf", None)
    if origin is not None:
        return origin.type
    details = loaded.details.get(node.id)
    if details is not None and details.type == "switch":
        return "switch"
    if isinstance(node, py_trees.composites.Composite):
        kind = type(node).__name__.lower()
        memory = getattr(node, "memory", None)
        return kind + (" (memory)" if memory else "")
    return type(node).__name__


def _tree_report(tree: Path, tc: TreeCoverage) -> TreeReport:
    loaded = load_tree(tree)
    lines: list[NodeLine] = []
    switch_cases: list[str] = []

    def walk(node: py_trees.behaviour.Behaviour, place: Path_, depth: int, path: str) -> None:
        here = f"{path}/{node.name}" if path else node.name
        lines.append(NodeLine(place, depth, node.name, _kind(node, loaded), tc.nodes.get(place, [0, 0, 0, 0]), here))
        details = loaded.details.get(node.id)
        if details is not None and details.type == "switch":
            for i, case in enumerate(node.children):
                body = (*place, i, 1)
                if not tc.nodes.get(body, [0])[0]:
                    switch_cases.append(f"switch {here!r} on {details.params.get('key')}: case {case.name} never ran")
        for i, child in enumerate(node.children):
            walk(child, (*place, i), depth + 1, here)

    walk(loaded.root, (), 0, "")
    states = [f"{key}: {value} never held" for key, values in state_keys(loaded).items()
              for value in values if str(value) not in {str(v) for v in tc.states.get(key, ())}]
    never = [n for n in lines if not n.counts[0]]
    return TreeReport(tree, lines, never, switch_cases + states, tc.runs, tc.ticks)


@dataclass
class Report:
    trees: list[TreeReport]

    @property
    def percent(self) -> float:
        total = sum(len(t.nodes) for t in self.trees)
        return 100.0 * sum(t.reached for t in self.trees) / max(total, 1)

    def text(self, base: Path | None = None, full_tree: bool = True) -> str:
        out = []
        for t in self.trees:
            name = _shown(t.tree, base)
            out.append(f"coverage of {name}: {t.reached} of {len(t.nodes)} nodes reached ({t.percent:.1f} %), "
                       f"{t.runs} run{'s' if t.runs != 1 else ''}, {t.ticks} ticks")
            out.append(f"  never ticked ({len(t.never)}):" if t.never else "  every node was ticked")
            for n in _outermost(t.never):
                below = sum(1 for m in t.never if m.place[:len(n.place)] == n.place) - 1
                out.append(f"    {n.path} [{n.type}]" + (f" (and the {below} nodes under it)" if below else ""))
            out.append(f"  states never entered ({len(t.states_never)}):" if t.states_never else "  every state was entered")
            out.extend(f"    {s}" for s in t.states_never)
            if full_tree:
                out.append("  the tree (ticks: success / failure / running):")
                for n in t.nodes:
                    ticks, s, f, r = n.counts
                    mark = "  " if ticks else "✗ "
                    out.append(f"    {mark}{'    ' * n.depth}{n.name} [{n.type}]  {ticks}: {s} / {f} / {r}")
        if len(self.trees) > 1:
            out.append(f"all trees: {self.percent:.1f} % of nodes reached")
        return "\n".join(out)

    def json(self, base: Path | None = None) -> str:
        return json.dumps({
            "percent": round(self.percent, 2),
            "trees": [{
                "tree": _shown(t.tree, base), "runs": t.runs, "ticks": t.ticks, "nodes_total": len(t.nodes),
                "nodes_reached": t.reached, "percent": round(t.percent, 2),
                "never_ticked": [n.path for n in t.never], "states_never_entered": t.states_never,
                "nodes": [{"path": n.path, "place": list(n.place), "type": n.type, "ticks": n.counts[0],
                           "success": n.counts[1], "failure": n.counts[2], "running": n.counts[3]} for n in t.nodes],
            } for t in self.trees],
        }, indent=2) + "\n"


def _outermost(nodes: list[NodeLine]) -> list[NodeLine]:
    """The never-ticked nodes whose parent was ticked (their children are counted with them)."""
    places = {n.place for n in nodes}
    return [n for n in nodes if not n.place or n.place[:-1] not in places]


def _shown(p: Path, base: Path | None) -> str:
    base = base or Path.cwd()
    try:
        return str(p.relative_to(base.resolve()))
    except ValueError:
        return str(p)


def attach(runner: Any, loaded: LoadedTree) -> CoverageVisitor:
    """A coverage visitor on a Runner's tree (its ticks then take the engine's visiting path)."""
    visitor = CoverageVisitor(list(state_keys(loaded)))
    runner.tree.visitors.append(visitor)
    return visitor


__all__ = ["Coverage", "CoverageVisitor", "Report", "TreeReport", "attach", "state_keys"]


# -- the command-line options (rowpilot test, sim, replay) ------------------------------------


def add_arguments(p: Any) -> None:
    """``--coverage``, ``--coverage-json FILE``, ``--fail-under PERCENT`` on an argparse parser."""
    g = p.add_argument_group("tree coverage")
    g.add_argument("--coverage", action="store_true",
                   help="count, per node, its ticks and the statuses it returned; print the tree with the counts, "
                        "the nodes never ticked and the states never entered first")
    g.add_argument("--coverage-json", type=Path, metavar="FILE", help="write the coverage report as JSON (implies --coverage)")
    g.add_argument("--fail-under", type=float, metavar="PERCENT",
                   help="exit 1 if fewer than PERCENT %% of the nodes were reached (implies --coverage)")


def wanted(args: Any) -> bool:
    return bool(getattr(args, "coverage", False) or getattr(args, "coverage_json", None) is not None
                or getattr(args, "fail_under", None) is not None)


def finish(args: Any, coverage: Coverage, out: Any) -> int:
    """Print (and write) the report; 1 if ``--fail-under`` is not met, else 0."""
    import sys

    from rowpilot.app.errors import UsageError

    report = coverage.report()
    print(report.text(), file=out)
    if args.coverage_json is not None:
        try:
            if str(args.coverage_json) == "-":
                sys.stdout.write(report.json())
            else:
                args.coverage_json.write_text(report.json(), encoding="utf-8")
        except OSError as exc:
            raise UsageError(f"{args.coverage_json}: cannot write: {exc.strerror}") from None
    if args.fail_under is not None and report.percent < args.fail_under - 1e-9:
        print(f"coverage {report.percent:.1f} % is under --fail-under {args.fail_under:g} %", file=out)
        return 1
    return 0
