"""rowpilot.engine.Engine: the public surface (fallbacks, logging, handlers, recompiling, errors) and the Runner option."""

from __future__ import annotations

import py_trees
import pytest
from py_trees.common import Status

from rowpilot.core.io import BufferSource, RecordingSink, StaticFlags
from rowpilot.engine import Engine
from rowpilot.app.runner import Runner
from rowpilot.trees import MISSION


class Odd(py_trees.behaviour.Behaviour):
    """Returns something that is not a Status."""

    def update(self):  # type: ignore[override]
        return "done"


class Custom(py_trees.composites.Sequence):
    def tick(self):  # type: ignore[override]
        yield from super().tick()


def test_unknown_classes_are_ticked_by_their_own_tick() -> None:
    inner = py_trees.behaviours.Success("s")
    custom = Custom("custom", memory=False, children=[inner])
    root = py_trees.composites.Selector("root", memory=False, children=[py_trees.behaviours.Failure("f"), custom])
    engine = Engine(root)
    assert engine.fallbacks == [custom]
    assert engine.tick() == Status.SUCCESS and inner.status == Status.SUCCESS and root.current_child is custom


def test_an_invalid_status_is_logged_and_becomes_invalid_as_in_py_trees(capsys) -> None:
    stock, fast = Odd("odd"), Odd("odd")
    stock.tick_once()
    Engine(fast).tick()
    assert fast.status == stock.status == Status.INVALID
    out = capsys.readouterr()
    assert (out.out + out.err).count("A behaviour returned an invalid status, setting to INVALID [done][odd]") == 2


def test_an_eternal_guard_with_a_bad_condition_raises_as_in_py_trees() -> None:
    guard = py_trees.decorators.EternalGuard("g", py_trees.behaviours.Success("s"), condition=lambda: 3)
    with pytest.raises(RuntimeError, match="conditional check must return 'bool' or 'common.Status'"):
        Engine(guard).tick()


def test_with_debug_logging_the_tick_is_py_trees_own(capsys) -> None:
    def tree():
        return py_trees.composites.Sequence("root", memory=False, children=[py_trees.behaviours.Success("s")])

    level = py_trees.logging.level
    py_trees.logging.level = py_trees.logging.Level.DEBUG
    try:
        tree().tick_once()
        stock = capsys.readouterr()
        Engine(tree()).tick()
        fast = capsys.readouterr()
    finally:
        py_trees.logging.level = level
    assert "Sequence.tick()" in stock.out + stock.err
    assert fast == stock


def test_tick_tree_runs_handlers_and_visitors_like_behaviour_tree_tick() -> None:
    calls: list[str] = []
    trees = []
    for _ in range(2):
        tree = py_trees.trees.BehaviourTree(py_trees.composites.Sequence(
            "root", memory=False, children=[py_trees.behaviours.Success("a"), py_trees.behaviours.Running("b")]))
        tree.add_pre_tick_handler(lambda t: calls.append(f"pre {t.count}"))
        tree.add_post_tick_handler(lambda t: calls.append(f"post {t.count}"))
        debug = py_trees.visitors.DebugVisitor()
        tree.visitors.append(py_trees.visitors.SnapshotVisitor())
        tree.visitors.append(debug)
        trees.append(tree)
    trees[0].tick()
    stock_calls, calls[:] = list(calls), []
    Engine(trees[1].root).tick_tree(trees[1])
    assert calls == stock_calls == ["pre 0", "post 0"]
    assert trees[1].count == 1
    visited = [sorted((n.name, s) for n in t.root.iterate() for k, s in t.visitors[0].visited.items() if k == n.id)
               for t in trees]
    assert visited[0] == visited[1] == [("a", Status.SUCCESS), ("b", Status.RUNNING), ("root", Status.RUNNING)]
    with pytest.raises(RuntimeError, match="compiled for another root"):
        Engine(trees[0].root).tick_tree(trees[1])


def test_recompile_picks_up_a_changed_tree() -> None:
    root = py_trees.composites.Sequence("root", memory=False, children=[py_trees.behaviours.Success("a")])
    engine = Engine(root)
    root.add_child(py_trees.behaviours.Failure("b"))
    engine.recompile()
    assert engine.tick() == Status.FAILURE


def test_the_runner_defaults_to_the_engine_and_stock_py_trees_is_one_flag_away() -> None:
    bindings = {"lidar": BufferSource(), "flags": StaticFlags(), "motors": RecordingSink()}
    assert Runner(MISSION, bindings).engine is not None
    stock = Runner(MISSION, bindings, engine="py_trees")
    assert stock.engine is None
    stock.tick()
    assert stock.tree.count == 1
    with pytest.raises(ValueError, match="unknown engine 'fast'"):
        Runner(MISSION, bindings, engine="fast")


def test_a_parallel_root_is_written_out_with_its_children_and_ticks_as_py_trees_does() -> None:
    # The field mission's root: sense, decide, act every tick (py_trees' unsynchronised parallel).
    def tree() -> py_trees.composites.Parallel:
        running = py_trees.composites.Sequence("decide", memory=False, children=[
            py_trees.behaviours.Success("a"), py_trees.behaviours.StatusQueue(
                "turn", queue=[Status.RUNNING, Status.RUNNING, Status.SUCCESS, Status.FAILURE], eventually=Status.SUCCESS)])
        return py_trees.composites.Parallel("root", py_trees.common.ParallelPolicy.SuccessOnAll(synchronise=False),
                                            children=[py_trees.behaviours.Success("sense"), running,
                                                      py_trees.behaviours.Success("act")])

    stock, ours = tree(), tree()
    engine = Engine(ours)
    assert engine.sources and "def _tick" in engine.sources[0]  # generated, not the closure of the parallel
    for _ in range(6):
        stock.tick_once()
        engine.tick()
        assert [(n.name, n.status) for n in ours.iterate()] == [(n.name, n.status) for n in stock.iterate()]


def test_a_traceback_through_generated_code_shows_its_lines_and_the_source_goes_with_the_engine() -> None:
    import gc
    import linecache
    import traceback

    class Boom(py_trees.behaviour.Behaviour):
        def update(self) -> py_trees.common.Status:
            raise RuntimeError("a leaf failed")

    root = py_trees.composites.Sequence("s", memory=False, children=[py_trees.behaviours.Success("a"), Boom("b")])
    engine = Engine(root)
    with pytest.raises(RuntimeError) as info:
        engine.tick()
    frames = [f for f in traceback.extract_tb(info.value.__traceback__) if f.filename.startswith("<rowpilot.engine")]
    assert frames, "the error did not pass through generated code"
    assert all(f.line for f in frames), "a generated frame shows no source line"
    assert frames[-1].line in engine.sources[0] and "(" in frames[-1].line  # the call into the leaf's update
    names = {f.filename for f in frames}
    assert names <= set(linecache.cache)
    del engine, info, frames
    gc.collect()
    assert not names & set(linecache.cache), "the generated source outlived its engine"


def test_compiling_keeps_every_nodes_attributes_in_their_order_and_ticks_them() -> None:
    """The engine copies each node's ``__dict__`` (combine_dicts: a materialised split dict slows every
    attribute access on CPython 3.11); nothing of a node may be lost or reordered, and the tick's writes land."""
    leaf = py_trees.behaviours.Success("s")
    leaf.extra = [1]
    root = py_trees.composites.Sequence("root", memory=False, children=[leaf])
    before = {id(n): list(vars(n).items()) for n in root.iterate()}
    Engine(root)
    for n in root.iterate():
        assert list(vars(n).items()) == before[id(n)]
    assert leaf.extra == [1] and leaf.extra is before[id(leaf)][-1][1]
    Engine(root).tick()
    assert leaf.status == root.status == Status.SUCCESS and vars(leaf)["status"] == Status.SUCCESS
