"""The engine against stock py_trees on random trees of every composite and decorator, tick by tick.

Two copies of one hypothesis-generated tree are ticked side by side, one by
py_trees (``tick_once`` / ``BehaviourTree.tick``), one by rowpilot.engine.
Each has its own blackboard contents (swapped in before its tick), so
blackboard leaves and ``StatusToBlackboard`` see the same values. After every
tick every node's status, ``feedback_message`` and ``current_child`` must be
the same, and so must the log of ``initialise`` / ``update`` / ``terminate``
calls (in order), the blackboard, and the nodes the tree's visitors saw.
"""

from __future__ import annotations

import itertools
import operator
import re
from typing import Any

import py_trees
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from py_trees.common import ComparisonExpression, OneShotPolicy, ParallelPolicy, Status

from rowpilot.engine import Engine

STATUSES = [Status.SUCCESS, Status.FAILURE, Status.RUNNING]
STORAGE = py_trees.blackboard.Blackboard.storage


class Scripted(py_trees.behaviour.Behaviour):
    """Returns its script's statuses in turn, logging every lifecycle call."""

    def __init__(self, name: str, script: list[Status], log: list[tuple[str, str, Any]]) -> None:
        super().__init__(name)
        self.script, self.log, self.k = script, log, 0

    def initialise(self) -> None:
        self.log.append((self.name, "initialise", None))

    def update(self) -> Status:
        status = self.script[self.k % len(self.script)]
        self.k += 1
        self.log.append((self.name, "update", status))
        self.feedback_message = f"update {self.k}"
        return status

    def terminate(self, new_status: Status) -> None:
        self.log.append((self.name, "terminate", new_status))


class Quiet(py_trees.behaviour.Behaviour):
    """A leaf with Behaviour's empty initialise/terminate: the engine's cheapest path."""

    def __init__(self, name: str, script: list[Status]) -> None:
        super().__init__(name)
        self.script, self.k = script, 0

    def update(self) -> Status:
        status = self.script[self.k % len(self.script)]
        self.k += 1
        return status


class OwnStop(Scripted):
    """Overrides stop(): the engine must call it instead of its own."""

    def stop(self, new_status: Status) -> None:
        self.log.append((self.name, "stop", new_status))
        super().stop(new_status)


class CustomSequence(py_trees.composites.Sequence):
    """A user's composite overriding tick(): ticked by the documented fallback."""

    def tick(self):  # type: ignore[override]
        self.feedback_message = f"custom {self.status}"
        yield from super().tick()


class LoggedSequence(py_trees.composites.Sequence):
    """Keeps Sequence.tick but has its own initialise/terminate."""

    def __init__(self, name: str, memory: bool, children: list, log: list) -> None:
        super().__init__(name, memory=memory, children=children)
        self.log = log

    def initialise(self) -> None:
        self.log.append((self.name, "initialise", None))

    def terminate(self, new_status: Status) -> None:
        self.log.append((self.name, "terminate", new_status))


class Guard:
    """An EternalGuard condition: a scripted sequence of bools / statuses."""

    def __init__(self, script: list[Any]) -> None:
        self.script, self.k = script, 0

    def __call__(self) -> Any:
        value = self.script[self.k % len(self.script)]
        self.k += 1
        return value


script = st.lists(st.sampled_from(STATUSES), min_size=1, max_size=5)
leaf = st.one_of(
    st.tuples(st.just("scripted"), script),
    st.tuples(st.just("quiet"), script),
    st.tuples(st.just("own_stop"), script),
    st.tuples(st.just("set"), st.integers(0, 2)),
    st.tuples(st.just("check"), st.integers(0, 2)),
    # A state key's values (a switch's guards and gotos): the engine writes these leaves out as statements.
    st.tuples(st.just("set_state"), st.sampled_from(["A", "B"])),
    st.tuples(st.just("check_state"), st.sampled_from(["A", "B", 3])),
    st.tuples(st.just("compare"), st.sampled_from(["==", "<", ">"])),
    st.just(("success",)), st.just(("failure",)), st.just(("running",)),
)
DECORATORS = ["inverter", "timeout_never", "timeout_now", "retry", "repeat", "oneshot_success", "oneshot_completion",
              "guard", "status_to_bb", "count", "pass_through", "condition", "success_is_failure",
              "success_is_running", "failure_is_success", "failure_is_running", "running_is_failure",
              "running_is_success"]
COMPOSITES = ["sequence", "sequence_memory", "selector", "selector_memory", "parallel_all", "parallel_all_async",
              "parallel_one", "parallel_selected", "parallel_selected_sync", "custom", "logged_sequence"]


guard_script = st.lists(st.sampled_from([True, False, Status.FAILURE, Status.SUCCESS]), min_size=1, max_size=4)


def tree(depth: int) -> st.SearchStrategy:
    """Trees up to ``depth`` levels, mostly composites (empty ones included), so most draws have structure."""
    if depth == 0:
        return leaf
    sub = st.one_of(tree(depth - 1), leaf)
    composite = st.tuples(st.sampled_from(COMPOSITES), st.lists(sub, min_size=1, max_size=4), st.integers(0, 3))
    empty = st.tuples(st.sampled_from(COMPOSITES), st.just([]), st.integers(0, 3))
    decorator = st.tuples(st.sampled_from(DECORATORS), sub, guard_script)
    return st.one_of(composite, decorator, empty) if depth > 1 else st.one_of(composite, decorator)


trees = st.sampled_from([3, 2, 4]).flatmap(tree)
OPS = {"==": operator.eq, "<": operator.lt, ">": operator.gt}


class Built:
    def __init__(self, spec: Any) -> None:
        self.log: list[tuple[str, str, Any]] = []
        self.counter = itertools.count()
        self.client = py_trees.blackboard.Client(name="test")
        for k in ("/a", "/b", "/status"):
            self.client.register_key(k, access=py_trees.common.Access.WRITE)
        self.root = py_trees.composites.Sequence("root", memory=False, children=[self.build(spec)])
        self.tree = py_trees.trees.BehaviourTree(self.root)
        self.nodes = list(self.root.iterate())

    def name(self, kind: str) -> str:
        return f"{kind}{next(self.counter)}"

    def build(self, spec: Any) -> py_trees.behaviour.Behaviour:
        kind = spec[0]
        name = self.name(kind)
        if kind == "scripted":
            return Scripted(name, spec[1], self.log)
        if kind == "quiet":
            return Quiet(name, spec[1])
        if kind == "own_stop":
            return OwnStop(name, spec[1], self.log)
        if kind == "set":
            return py_trees.behaviours.SetBlackboardVariable(name, "/a", spec[1], overwrite=spec[1] != 2)
        if kind == "check":
            return py_trees.behaviours.CheckBlackboardVariableValue(name, ComparisonExpression("/a", spec[1], operator.eq))
        if kind == "set_state":
            return py_trees.behaviours.SetBlackboardVariable(name, "/state", spec[1], overwrite=True)
        if kind == "check_state":
            return py_trees.behaviours.CheckBlackboardVariableValue(name, ComparisonExpression("/state", spec[1], operator.eq))
        if kind == "compare":
            return py_trees.behaviours.CompareBlackboardVariables(name, "/a", "/b", OPS[spec[1]])
        if kind == "success":
            return py_trees.behaviours.Success(name)
        if kind == "failure":
            return py_trees.behaviours.Failure(name)
        if kind == "running":
            return py_trees.behaviours.Running(name)
        if kind in COMPOSITES:
            children = [self.build(c) for c in spec[1]]
            return self.composite(kind, name, children, spec[2])
        child = self.build(spec[1])
        return self.decorator(kind, name, child, spec[2])

    def composite(self, kind: str, name: str, children: list, n: int) -> py_trees.behaviour.Behaviour:
        c = py_trees.composites
        if kind.startswith("sequence"):
            return c.Sequence(name, memory=kind.endswith("memory"), children=children)
        if kind.startswith("selector"):
            return c.Selector(name, memory=kind.endswith("memory"), children=children)
        if kind == "custom":
            return CustomSequence(name, memory=n % 2 == 0, children=children)
        if kind == "logged_sequence":
            return LoggedSequence(name, memory=n % 2 == 1, children=children, log=self.log)
        if kind == "parallel_all":
            return c.Parallel(name, ParallelPolicy.SuccessOnAll(synchronise=True), children=children)
        if kind == "parallel_all_async":
            return c.Parallel(name, ParallelPolicy.SuccessOnAll(synchronise=False), children=children)
        if kind == "parallel_one":
            return c.Parallel(name, ParallelPolicy.SuccessOnOne(), children=children)
        if not children:  # SuccessOnSelected needs a selection
            return c.Parallel(name, ParallelPolicy.SuccessOnOne(), children=children)
        selected = children[: 1 + n % len(children)]
        return c.Parallel(name, ParallelPolicy.SuccessOnSelected(selected, synchronise=kind.endswith("sync")),
                          children=children)

    def decorator(self, kind: str, name: str, child: Any, script: list) -> py_trees.behaviour.Behaviour:
        d = py_trees.decorators
        simple = {"inverter": d.Inverter, "count": d.Count, "pass_through": d.PassThrough,
                  "success_is_failure": d.SuccessIsFailure, "success_is_running": d.SuccessIsRunning,
                  "failure_is_success": d.FailureIsSuccess, "failure_is_running": d.FailureIsRunning,
                  "running_is_failure": d.RunningIsFailure, "running_is_success": d.RunningIsSuccess}
        if kind in simple:
            return simple[kind](name=name, child=child)
        if kind == "timeout_never":
            return d.Timeout(name=name, child=child, duration=1e9)
        if kind == "timeout_now":
            return d.Timeout(name=name, child=child, duration=-1.0)
        if kind == "retry":
            return d.Retry(name=name, child=child, num_failures=1 + len(script))
        if kind == "repeat":
            return d.Repeat(name=name, child=child, num_success=1 + len(script))
        if kind == "oneshot_success":
            return d.OneShot(name=name, child=child, policy=OneShotPolicy.ON_SUCCESSFUL_COMPLETION)
        if kind == "oneshot_completion":
            return d.OneShot(name=name, child=child, policy=OneShotPolicy.ON_COMPLETION)
        if kind == "guard":
            return d.EternalGuard(name=name, child=child, condition=Guard(script))
        if kind == "status_to_bb":
            return d.StatusToBlackboard(name=name, child=child, variable_name="/status")
        if kind == "condition":
            return d.Condition(name=name, child=child, status=Status.SUCCESS if len(script) % 2 else Status.FAILURE)
        raise AssertionError(kind)


class Order(py_trees.visitors.VisitorBase):
    """Records the nodes a tick visits, in order, with their status."""

    def __init__(self) -> None:
        super().__init__(full=False)
        self.seen: list[tuple[str, Status]] = []

    def initialise(self) -> None:
        self.seen = []

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        self.seen.append((behaviour.name, behaviour.status))


def _message(text: str) -> str:
    # Timeout's message carries the wall-clock time remaining, different in any two runs.
    return re.sub(r"remaining: [-0-9.e]+s", "remaining: ?s", text)


def state(b: Built) -> list[tuple]:
    return [(n.name, n.status, _message(n.feedback_message),
             getattr(getattr(n, "current_child", None), "name", None)) for n in b.nodes]


def run_side_by_side(spec: Any, ticks: int, visitors: bool) -> None:
    stock, fast = Built(spec), Built(spec)
    boards: dict[int, dict] = {id(stock): {"/a": 0, "/b": 1, "/state": "A"}, id(fast): {"/a": 0, "/b": 1, "/state": "A"}}
    if visitors:
        for b in (stock, fast):
            b.order = Order()
            b.tree.visitors.append(b.order)
            b.snapshot = py_trees.visitors.SnapshotVisitor()
            b.tree.visitors.append(b.snapshot)
    engine = Engine(fast.root)
    for t in range(ticks):
        for b in (stock, fast):
            STORAGE.clear()
            STORAGE.update(boards[id(b)])
            b.log.clear()
            if b is stock:
                b.tree.tick() if visitors else b.root.tick_once()
            elif visitors:
                engine.tick_tree(b.tree)
            else:
                engine.tick()
            boards[id(b)] = dict(STORAGE)
        where = f"tick {t} of {spec}"
        assert state(fast) == state(stock), where
        assert fast.log == stock.log, where
        assert boards[id(fast)] == boards[id(stock)], where
        if visitors:
            assert fast.order.seen == stock.order.seen, where
            names = {n.id: n.name for n in stock.nodes} | {n.id: n.name for n in fast.nodes}
            assert sorted((names[k], v) for k, v in fast.snapshot.visited.items()) == \
                sorted((names[k], v) for k, v in stock.snapshot.visited.items()), where
            assert fast.tree.count == stock.tree.count


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(trees)
def test_random_tree_ticks_like_py_trees(spec: Any) -> None:
    run_side_by_side(spec, ticks=16, visitors=False)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(trees)
def test_random_tree_with_visitors_ticks_like_py_trees(spec: Any) -> None:
    run_side_by_side(spec, ticks=12, visitors=True)


@pytest.mark.slow  # 1,000 trees drawn (8 s): a guard on the strategy, not on the engine; the fast set's 3 min
def test_the_generators_see_every_composite_and_decorator() -> None:
    """The strategy can reach every kind (a guard against a strategy that silently narrows)."""
    kinds = set(COMPOSITES) | set(DECORATORS) | {"scripted", "quiet", "own_stop", "set", "check", "compare", "set_state",
                                                 "check_state"}
    seen: set[str] = set()

    @settings(max_examples=1000, deadline=None, database=None, suppress_health_check=[HealthCheck.data_too_large])
    @given(trees)
    def collect(spec: Any) -> None:
        stack = [spec]
        while stack:
            s = stack.pop()
            seen.add(s[0])
            if s[0] in COMPOSITES:
                stack.extend(s[1])
            elif s[0] in DECORATORS:
                stack.append(s[1])

    collect()
    assert kinds <= seen, kinds - seen


@pytest.mark.parametrize("depth", [1, 30, 200])
def test_deep_chains_tick_like_py_trees(depth: int) -> None:
    """Deep trees cross the generated code's block boundaries (codegen.MAX_DEPTH)."""
    spec: Any = ("scripted", [Status.SUCCESS, Status.RUNNING, Status.FAILURE])
    for i in range(depth):
        spec = (["sequence", "selector", "inverter"][i % 3], [spec] if i % 3 < 2 else spec,
                0 if i % 3 < 2 else [True])
    run_side_by_side(spec, ticks=6, visitors=False)


def test_wide_composites_tick_like_py_trees() -> None:
    spec = ("sequence", [("selector", [("quiet", [Status.FAILURE, Status.SUCCESS])] * 40 + [("scripted", [Status.RUNNING])], 0)]
            + [("scripted", [Status.SUCCESS, Status.SUCCESS, Status.FAILURE])] * 60, 0)
    run_side_by_side(spec, ticks=6, visitors=False)
