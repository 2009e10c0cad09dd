#!/usr/bin/env python
#
# License: BSD
#   https://raw.githubusercontent.com/splintered-reality/py_trees/devel/LICENSE
#

##############################################################################
# Imports
##############################################################################

import threading
import time
import typing

import pytest

import py_trees
import py_trees.console as console
import py_trees.tests

##############################################################################
# Logging Level
##############################################################################

py_trees.logging.level = py_trees.logging.Level.DEBUG
logger = py_trees.logging.Logger("Tests")


##############################################################################
# Classes
##############################################################################


class SleepInSetup(py_trees.behaviour.Behaviour):
    """
    Used in testing of the tree setup timeout.
    """

    def __init__(self, name: str, duration: float):
        super().__init__(name=name)
        self.duration = duration

    def setup(self, **kwargs: typing.Any) -> None:
        self.logger.debug(f"{self.__class__.__name__}.setup() [{self.name}][{time.time()}]")
        time.sleep(self.duration)

    def update(self) -> py_trees.common.Status:
        return py_trees.common.Status.INVALID


class SetupVisitor(py_trees.visitors.VisitorBase):
    """
    Picks up and logs feedback messages and the behaviour's status. Logging is done with
    the behaviour's logger.
    """

    def __init__(self) -> None:
        super().__init__(full=True)

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        behaviour.logger.debug(f"{self.__class__.__name__}.setup() [Visited: {behaviour.name}]")


def create_fffrrs_repeat_status_queue(name: str) -> py_trees.behaviours.StatusQueue:
    return py_trees.behaviours.StatusQueue(
        name=name,
        queue=[
            py_trees.common.Status.FAILURE,
            py_trees.common.Status.FAILURE,
            py_trees.common.Status.FAILURE,
            py_trees.common.Status.RUNNING,
            py_trees.common.Status.RUNNING,
            py_trees.common.Status.SUCCESS,
        ],
        eventually=None,
    )


def create_rrr_continuous_success_status_queue(
    name: str,
) -> py_trees.behaviours.StatusQueue:
    return py_trees.behaviours.StatusQueue(
        name=name,
        queue=[
            py_trees.common.Status.RUNNING,
            py_trees.common.Status.RUNNING,
            py_trees.common.Status.RUNNING,
        ],
        eventually=py_trees.common.Status.SUCCESS,
    )


##############################################################################
# Tests
##############################################################################


def test_selector_composite() -> None:
    console.banner("Selector")
    visitor = py_trees.visitors.DebugVisitor()
    tree = py_trees.composites.Selector(name="Selector", memory=False)
    a = py_trees.decorators.Count(name="Count A", child=create_fffrrs_repeat_status_queue(name="A"))
    b = py_trees.decorators.Count(name="Count B", child=create_fffrrs_repeat_status_queue(name="B"))
    c = py_trees.decorators.Count(name="Count C", child=create_rrr_continuous_success_status_queue(name="C"))
    tree.add_child(a)
    tree.add_child(b)
    tree.add_child(c)
    print(py_trees.display.unicode_tree(tree))
    py_trees.tests.tick_tree(tree, 1, 3, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c])
    print("--------- Assertions ---------\n")
    print("a.total_tick_count == 3")
    assert a.total_tick_count == 3
    print("a.status == py_trees.common.Status.FAILURE")
    assert a.status == py_trees.common.Status.FAILURE
    print("c.status == py_trees.common.Status.RUNNING")
    assert c.status == py_trees.common.Status.RUNNING
    print("c.interrupt_count == 0")
    assert c.interrupt_count == 0
    py_trees.tests.tick_tree(tree, 4, 4, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c])
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.RUNNING")
    assert a.status == py_trees.common.Status.RUNNING
    print("c.interrupt_count == 1")  # type: ignore[unreachable]
    assert c.interrupt_count == 1
    print("c.status == py_trees.common.Status.INVALID")
    assert c.status == py_trees.common.Status.INVALID
    py_trees.tests.tick_tree(tree, 5, 8, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c])
    print("Done")


def test_sequence_composite() -> None:
    console.banner("Sequence")
    visitor = py_trees.visitors.DebugVisitor()
    tree = py_trees.composites.Sequence(name="Sequence", memory=True)
    a = create_rrr_continuous_success_status_queue(name="C")
    b = create_rrr_continuous_success_status_queue(name="C")
    c = create_rrr_continuous_success_status_queue(name="C")
    tree.add_child(a)
    tree.add_child(b)
    tree.add_child(c)
    py_trees.tests.tick_tree(tree, 1, 5, visitors=[visitor], print_snapshot=True)
    py_trees.tests.print_summary(nodes=[a, b, c])
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.SUCCESS")
    assert a.status == py_trees.common.Status.SUCCESS
    print("b.status == py_trees.common.Status.RUNNING")
    assert b.status == py_trees.common.Status.RUNNING
    print("tree.status == py_trees.common.Status.RUNNING")
    assert tree.status == py_trees.common.Status.RUNNING
    py_trees.tests.tick_tree(tree, 6, 10, visitors=[visitor], print_snapshot=True)
    py_trees.tests.print_summary(nodes=[a, b, c])
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.SUCCESS")
    assert a.status == py_trees.common.Status.SUCCESS
    print("b.status == py_trees.common.Status.SUCCESS")
    assert b.status == py_trees.common.Status.SUCCESS
    print("b.status == py_trees.common.Status.SUCCESS")  # type: ignore[unreachable]
    assert c.status == py_trees.common.Status.SUCCESS
    print("tree.status == py_trees.common.Status.SUCCESS")
    assert tree.status == py_trees.common.Status.SUCCESS


#     py_trees.tests.tick_tree(tree, 11, 13, visitors=[visitor], print_snapshot=True)
#     py_trees.tests.print_summary(nodes=[a, b, c])
#     print("--------- Assertions ---------\n")
#     print("a.status == py_trees.common.Status.RUNNING")
#     assert a.status == py_trees.common.Status.RUNNING
#     print("b.status == py_trees.common.Status.INVALID")
#     assert b.status == py_trees.common.Status.INVALID
#     print("c.status == py_trees.common.Status.INVALID")
#     assert c.status == py_trees.common.Status.INVALID
#     print("tree.status == py_trees.common.Status.RUNNING")
#     assert tree.status == py_trees.common.Status.RUNNING


def test_mixed_tree() -> None:
    console.banner("Mixed Tree")
    visitor = py_trees.visitors.DebugVisitor()
    sequence = py_trees.composites.Sequence(name="Sequence", memory=True)
    a = py_trees.decorators.Count(
        name="Count A",
        child=py_trees.behaviours.StatusQueue(
            name="A",
            queue=[
                py_trees.common.Status.FAILURE,
                py_trees.common.Status.FAILURE,
                py_trees.common.Status.FAILURE,
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.SUCCESS,
                py_trees.common.Status.SUCCESS,
            ],
            eventually=py_trees.common.Status.FAILURE,
        ),
    )
    b = py_trees.decorators.Count(
        name="Count B",
        child=py_trees.behaviours.StatusQueue(
            name="A",
            queue=[
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.SUCCESS,
                py_trees.common.Status.SUCCESS,
            ],
            eventually=py_trees.common.Status.FAILURE,
        ),
    )
    c = py_trees.decorators.Count(name="Count C", child=create_rrr_continuous_success_status_queue(name="C"))
    sequence.add_child(b)
    sequence.add_child(c)

    d = py_trees.decorators.Count(name="Count D", child=create_rrr_continuous_success_status_queue(name="D"))
    root = py_trees.composites.Selector(name="Selector", memory=False)
    root.add_child(a)
    root.add_child(sequence)
    root.add_child(d)

    print(py_trees.display.unicode_tree(root))

    py_trees.tests.tick_tree(root, 1, 2, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c, d])
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.FAILURE")
    assert a.status == py_trees.common.Status.FAILURE
    print("sequence.status == py_trees.common.Status.RUNNING")
    assert sequence.status == py_trees.common.Status.RUNNING
    print("b.status == py_trees.common.Status.RUNNING")
    assert b.status == py_trees.common.Status.RUNNING
    print("root.status == py_trees.common.Status.RUNNING")
    assert root.status == py_trees.common.Status.RUNNING

    py_trees.tests.tick_tree(root, 3, 9, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c, d])
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.FAILURE")
    assert a.status == py_trees.common.Status.FAILURE
    print("sequence.status == py_trees.common.Status.RUNNING")
    assert sequence.status == py_trees.common.Status.RUNNING
    print("c.status == py_trees.common.Status.RUNNING")
    assert c.status == py_trees.common.Status.RUNNING
    print("root.status == py_trees.common.Status.RUNNING")
    assert root.status == py_trees.common.Status.RUNNING

    py_trees.tests.tick_tree(root, 10, 11, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c, d])
    print(py_trees.display.unicode_tree(root, show_status=True))
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.FAILURE")
    assert a.status == py_trees.common.Status.FAILURE
    print("sequence.status == py_trees.common.Status.SUCCESS")
    assert sequence.status == py_trees.common.Status.SUCCESS
    print("c.status == py_trees.common.Status.SUCCESS")  # type: ignore[unreachable]
    assert c.status == py_trees.common.Status.SUCCESS
    print("root.status == py_trees.common.Status.SUCCESS")
    assert root.status == py_trees.common.Status.SUCCESS

    py_trees.tests.tick_tree(root, 12, 13, visitors=[visitor])
    py_trees.tests.print_summary(nodes=[a, b, c, d])
    print("--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.FAILURE")
    assert a.status == py_trees.common.Status.FAILURE
    print("sequence.status == py_trees.common.Status.FAILURE")
    assert sequence.status == py_trees.common.Status.FAILURE
    print("b.status == py_trees.common.Status.FAILURE")
    assert b.status == py_trees.common.Status.FAILURE
    print("d.status == py_trees.common.Status.RUNNING")
    assert d.status == py_trees.common.Status.RUNNING
    print("root.status == py_trees.common.Status.RUNNING")
    assert root.status == py_trees.common.Status.RUNNING


def test_display() -> None:
    console.banner("Display Tree")
    a = create_fffrrs_repeat_status_queue(name="A")
    b = create_fffrrs_repeat_status_queue(name="B")
    c = create_fffrrs_repeat_status_queue(name="C")
    sequence = py_trees.composites.Sequence(name="Sequence", memory=True)
    sequence.add_child(b)
    sequence.add_child(c)
    d = create_fffrrs_repeat_status_queue(name="D")
    root = py_trees.composites.Selector(name="Root", memory=False)
    root.add_child(a)
    root.add_child(sequence)
    root.add_child(d)

    print(py_trees.display.unicode_tree(root))

    assert True


def test_full_iteration() -> None:
    console.banner("Visit Whole Tree")

    visitor = py_trees.visitors.DebugVisitor()
    sequence = py_trees.composites.Sequence(name="Sequence", memory=True)
    a = create_fffrrs_repeat_status_queue(name="A")
    b = create_fffrrs_repeat_status_queue(name="B")
    c = create_fffrrs_repeat_status_queue(name="C")
    sequence.add_child(b)
    sequence.add_child(c)
    d = create_fffrrs_repeat_status_queue(name="D")
    root = py_trees.composites.Selector(name="Root", memory=False)
    root.add_child(a)
    root.add_child(sequence)
    root.add_child(d)

    visitations = 0
    for child in root.iterate():
        visitations += 1
        child.visit(visitor)
    assert visitations == 6


def test_prune_behaviour_tree() -> None:
    console.banner("Prune Behaviour Tree")

    sequence = py_trees.composites.Sequence(name="Sequence", memory=True)
    a = create_fffrrs_repeat_status_queue(name="A")
    b = create_fffrrs_repeat_status_queue(name="B")
    c = create_fffrrs_repeat_status_queue(name="C")
    sequence.add_child(b)
    sequence.add_child(c)
    d = create_fffrrs_repeat_status_queue(name="D")
    root = py_trees.composites.Selector(name="Root", memory=False)
    root.add_child(a)
    root.add_child(sequence)
    root.add_child(d)

    tree = py_trees.trees.BehaviourTree(root)
    print(py_trees.display.unicode_tree(tree.root))
    assert len(sequence.children) == 2
    tree.prune_subtree(c.id)
    print(py_trees.display.unicode_tree(tree.root))
    assert len(sequence.children) == 1
    tree.prune_subtree(sequence.id)
    print(py_trees.display.unicode_tree(tree.root))
    assert len(root.children) == 2


def test_replace_behaviour_tree() -> None:
    console.banner("Replace Behaviour Subtree")

    sequence1 = py_trees.composites.Sequence(name="Sequence1", memory=True)
    a = create_fffrrs_repeat_status_queue(name="A")
    b = create_fffrrs_repeat_status_queue(name="B")
    c = create_fffrrs_repeat_status_queue(name="C")
    sequence1.add_child(b)
    sequence1.add_child(c)
    d = create_fffrrs_repeat_status_queue(name="D")
    root = py_trees.composites.Selector(name="Root", memory=False)
    root.add_child(a)
    root.add_child(sequence1)
    root.add_child(d)

    tree = py_trees.trees.BehaviourTree(root)
    print(py_trees.display.unicode_tree(tree.root))
    assert len(sequence1.children) == 2

    sequence2 = py_trees.composites.Sequence(name="Sequence2", memory=True)
    e = create_fffrrs_repeat_status_queue(name="E")
    f = create_fffrrs_repeat_status_queue(name="F")
    g = create_fffrrs_repeat_status_queue(name="G")
    sequence2.add_child(e)
    sequence2.add_child(f)
    sequence2.add_child(g)

    tree.replace_subtree(sequence1.id, sequence2)
    print(py_trees.display.unicode_tree(tree.root))
    assert len(sequence2.children) == 3


def test_tick_tock_behaviour_tree() -> None:
    console.banner("Tick Tock Behaviour Tree")

    sequence = py_trees.composites.Sequence(name="Sequence", memory=True)
    a = create_fffrrs_repeat_status_queue(name="A")
    b = create_fffrrs_repeat_status_queue(name="B")
    c = create_fffrrs_repeat_status_queue(name="C")
    sequence.add_child(b)
    sequence.add_child(c)
    d = create_fffrrs_repeat_status_queue(name="D")
    root = py_trees.composites.Selector(name="Root", memory=False)
    root.add_child(a)
    root.add_child(sequence)
    root.add_child(d)

    tree = py_trees.trees.BehaviourTree(root)
    print(py_trees.display.unicode_tree(tree.root))

    visitor = py_trees.visitors.DebugVisitor()
    tree.visitors.append(visitor)
    tree.tick_tock(100, 5, pre_tick_handler=py_trees.tests.pre_tick_visitor)

    print("\n--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.RUNNING")
    assert a.status == py_trees.common.Status.RUNNING


def test_success_failure_tree() -> None:
    console.banner("Success Failure Tree")
    root = py_trees.composites.Selector(name="Root", memory=False)
    failure = py_trees.behaviours.Failure(name="Failure")
    failure2 = py_trees.decorators.Inverter(name="Failure2", child=py_trees.behaviours.Success(name="Success"))
    success = py_trees.behaviours.Success(name="Success")
    root.add_child(failure)
    root.add_child(failure2)
    root.add_child(success)
    print(py_trees.display.unicode_tree(root))
    visitor = py_trees.visitors.DebugVisitor()
    py_trees.tests.tick_tree(root, 1, 1, visitors=[visitor])

    print("\n--------- Assertions ---------\n")
    print("success.status == py_trees.common.Status.SUCCESS")
    assert success.status == py_trees.common.Status.SUCCESS
    print("root.status == py_trees.common.Status.SUCCESS")
    assert root.status == py_trees.common.Status.SUCCESS
    print("failure.status == py_trees.common.Status.FAILURE")
    assert failure.status == py_trees.common.Status.FAILURE
    print("failure2.status == py_trees.common.Status.FAILURE")
    assert failure2.status == py_trees.common.Status.FAILURE


def test_tip_simple() -> None:
    console.banner("Tip Simple")

    # behaviours will be running the first time they are seen, then success for subsequent ticks
    seq = py_trees.composites.Sequence(name="Sequence", memory=True)
    a = py_trees.behaviours.StatusQueue(
        name="A",
        queue=[py_trees.common.Status.RUNNING],
        eventually=py_trees.common.Status.SUCCESS,
    )
    b = py_trees.behaviours.StatusQueue(
        name="B",
        queue=[py_trees.common.Status.RUNNING],
        eventually=py_trees.common.Status.SUCCESS,
    )
    seq.add_child(a)
    seq.add_child(b)

    tree = py_trees.trees.BehaviourTree(seq)
    print(py_trees.display.unicode_tree(tree.root))

    visitor = py_trees.visitors.DebugVisitor()
    tree.visitors.append(visitor)

    print("\n--------- Assertions (before initialisation) ---------\n")
    print(py_trees.display.unicode_tree(tree.root, show_status=True))
    # an uninitialised tree/behaviour always has a tip of None
    assert tree.root.tip() is None
    assert seq.tip() is None
    assert a.tip() is None
    assert b.tip() is None

    print("\n--------- Assertions ---------\n")
    tree.tick()
    print(py_trees.display.unicode_tree(tree.root, show_status=True))
    assert a.status == py_trees.common.Status.RUNNING
    assert b.status == py_trees.common.Status.INVALID
    # the root of sequence and tree should be the currently running node
    assert tree.root.tip() == a
    assert seq.tip() == a
    # when a node is running/has run, its tip is itself
    assert a.tip() == a
    assert b.tip() is None

    print("\n--------- Assertions ---------\n")
    tree.tick()
    print(py_trees.display.unicode_tree(tree.root, show_status=True))
    assert a.status == py_trees.common.Status.SUCCESS
    assert b.status == py_trees.common.Status.RUNNING  # type: ignore[unreachable]
    # the root of sequence and tree should be the currently running node
    assert tree.root.tip() == b
    assert seq.tip() == b
    # when a node is running/has run, its tip is itself
    assert a.tip() == a
    assert b.tip() == b

    print("\n--------- Assertions ---------\n")
    tree.tick()
    print(py_trees.display.unicode_tree(tree.root, show_status=True))
    # the root of sequence and tree should be the currently running node
    assert tree.root.tip() == b
    assert seq.tip() == b
    # when a node has previously succeeded, it becomes INVALID and tip is None
    # (helps distinguish between w/o memory and w/memory)
    assert a.status == py_trees.common.Status.SUCCESS
    assert a.tip() == a
    # when a node is ticked, its tip is itself
    assert b.status == py_trees.common.Status.SUCCESS
    assert b.tip() == b


def test_tip_complex() -> None:
    console.banner("Tip Complex")

    # behaviours will be running the first time they are seen, then success for subsequent ticks
    sel = py_trees.composites.Selector(name="Selector", memory=False)
    seq1 = py_trees.composites.Sequence(name="Sequence1", memory=True)
    seq2 = py_trees.composites.Sequence(name="Sequence2", memory=True)

    # selector left branch fails the two times, so seq2 behaviours run. The
    # third time it is running, stopping seq2
    a = py_trees.behaviours.StatusQueue(
        name="A",
        queue=[py_trees.common.Status.FAILURE],
        eventually=py_trees.common.Status.SUCCESS,
    )
    b = py_trees.behaviours.StatusQueue(
        name="B",
        queue=[py_trees.common.Status.RUNNING],
        eventually=py_trees.common.Status.SUCCESS,
    )
    c = py_trees.behaviours.StatusQueue(
        name="C",
        queue=[py_trees.common.Status.RUNNING, py_trees.common.Status.RUNNING],
        eventually=py_trees.common.Status.SUCCESS,
    )
    d = py_trees.behaviours.StatusQueue(
        name="D",
        queue=[py_trees.common.Status.RUNNING],
        eventually=py_trees.common.Status.SUCCESS,
    )

    seq1.add_child(a)
    seq1.add_child(b)
    seq2.add_child(c)
    seq2.add_child(d)

    sel.add_child(seq1)
    sel.add_child(seq2)

    tree = py_trees.trees.BehaviourTree(sel)
    print(py_trees.display.unicode_tree(tree.root))

    visitor = py_trees.visitors.DebugVisitor()
    tree.visitors.append(visitor)
    tree.tick()

    print("\n--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.FAILURE")
    assert a.status == py_trees.common.Status.FAILURE
    print("b.status == py_trees.common.Status.INVALID")
    assert b.status == py_trees.common.Status.INVALID
    print("c.status == py_trees.common.Status.RUNNING")
    assert c.status == py_trees.common.Status.RUNNING
    print("d.status == py_trees.common.Status.INVALID")
    assert d.status == py_trees.common.Status.INVALID
    print("")

    # the root of sequence and tree should be the currently running node
    assert seq1.tip() == a
    assert seq2.tip() == c
    assert tree.root.tip() == c

    tree.tick()
    print("\n--------- Assertions ---------\n")
    print("a.status == py_trees.common.Status.SUCCESS")
    assert a.status == py_trees.common.Status.SUCCESS
    print("b.status == py_trees.common.Status.RUNNING")  # type: ignore[unreachable]
    assert b.status == py_trees.common.Status.RUNNING
    print("c.status == py_trees.common.Status.INVALID")
    assert c.status == py_trees.common.Status.INVALID
    print("d.status == py_trees.common.Status.INVALID")
    assert d.status == py_trees.common.Status.INVALID
    print("")

    assert seq1.tip() == b
    assert seq2.tip() is None
    assert tree.root.tip() == b


def test_failed_tree() -> None:
    console.banner("Failed Tree")

    root = py_trees.composites.Selector(name="Root", memory=False)
    f1 = py_trees.behaviours.Failure("Failure 1")
    f2 = py_trees.behaviours.Failure("Failure 2")
    f3 = py_trees.behaviours.Failure("Failure 3")
    root.add_child(f1)
    root.add_child(f2)
    root.add_child(f3)
    tree = py_trees.trees.BehaviourTree(root)
    print(py_trees.display.unicode_tree(tree.root))
    tree.tick()
    print("\n--------- Assertions ---------\n")
    print("root.tip().name == Failure 3")
    if root.tip() is not None:
        root_tip = root.tip()
        assert root_tip is not None  # help mypy
        assert root_tip.name == "Failure 3"

    # TODO failed sequence tree


def test_tree_errors() -> None:
    console.banner("Tree Errors")
    invalid_root = 5.0
    print("__init__ raises a 'TypeError' due to invalid root variable type being passed")

    with pytest.raises(TypeError) as context:  # if raised, context survives
        # intentional error -> silence mypy
        py_trees.trees.BehaviourTree(invalid_root)  # type: ignore
        py_trees.tests.print_assert_details("TypeError raised", "raised", "not raised")
    py_trees.tests.print_assert_details("TypeError raised", "yes", "yes")
    assert "TypeError" == context.typename
    py_trees.tests.print_assert_details("  substring match", "instance", f"{context.value}")
    assert "instance" in str(context.value)

    root = py_trees.behaviours.Success(name="Success")
    print("__init__ raises a 'RuntimeError' because we try to prune the root node")

    with pytest.raises(RuntimeError) as cant_prune_root_context:  # if raised, context survives
        tree = py_trees.trees.BehaviourTree(root)
        tree.prune_subtree(root.id)
        py_trees.tests.print_assert_details("RuntimeError raised", "raised", "not raised")
    py_trees.tests.print_assert_details("RuntimeError raised", "yes", "yes")
    assert "RuntimeError" == cant_prune_root_context.typename
    py_trees.tests.print_assert_details("  substring match", "prune", f"{cant_prune_root_context.value}")
    assert "prune" in str(cant_prune_root_context.value)

    root = py_trees.behaviours.Success(name="Success")
    new_subtree = py_trees.behaviours.Success(name="Success")
    print("__init__ raises a 'RuntimeError' because we try to replace the root node")

    with pytest.raises(RuntimeError) as cant_replace_root_context:  # if raised, context survives
        tree = py_trees.trees.BehaviourTree(root)
        tree.replace_subtree(root.id, new_subtree)
        py_trees.tests.print_assert_details("RuntimeError raised", "raised", "not raised")
    py_trees.tests.print_assert_details("RuntimeError raised", "yes", "yes")
    assert "RuntimeError" == cant_replace_root_context.typename
    py_trees.tests.print_assert_details("  substring match", "replace", f"{cant_replace_root_context.value}")
    assert "replace" in str(cant_replace_root_context.value)

    root = py_trees.behaviours.Success(name="Success")
    new_subtree = py_trees.behaviours.Success(name="Success")
    print("__init__ raises a 'TypeError' because we try to insert a subtree beneath a standalone behaviour")

    with pytest.raises(TypeError) as context:  # if raised, context survives
        tree = py_trees.trees.BehaviourTree(root)
        tree.insert_subtree(child=new_subtree, unique_id=root.id, index=0)
        py_trees.tests.print_assert_details("TypeError raised", "raised", "not raised")
    py_trees.tests.print_assert_details("TypeError raised", "yes", "yes")
    assert "TypeError" == context.typename
    py_trees.tests.print_assert_details("  substring match", "Composite", f"{context.value}")
    assert "Composite" in str(context.value)


def test_tree_setup() -> None:
    console.banner("Tree Setup")
    duration = 0.05
    first = SleepInSetup(name="First", duration=duration)
    second = SleepInSetup(name="Second", duration=duration)
    third = SleepInSetup(name="Third", duration=duration)
    root = py_trees.composites.Sequence(name="Root", memory=True)
    root.add_children([first, second, third])
    tree = py_trees.trees.BehaviourTree(root=root)
    print("\n--------- Assertions ---------\n")
    print(console.cyan + "Short Timeout: " + console.yellow + "No Visitor" + console.reset)

    with pytest.raises(RuntimeError) as context:  # if raised, context survives
        tree.setup(timeout=2 * duration)
        py_trees.tests.print_assert_details("RuntimeError raised", "raised", "not raised")
    py_trees.tests.print_assert_details("RuntimeError raised", "yes", "yes")
    assert "RuntimeError" == context.typename
    py_trees.tests.print_assert_details("  substring match", "timed out", f"{context.value}")
    assert "timed out" in str(context.value)

    time.sleep(duration)  # give the setup timer thread a chance to be cancelled
    assert threading.active_count() == 1

    print("\n--------- Assertions ---------\n")
    print(console.cyan + "Short timeout: " + console.yellow + "No Visitor" + console.reset)
    try:
        tree.setup(timeout=4 * duration)
    except RuntimeError:
        raise AssertionError("should not have timed out") from None
    time.sleep(duration)  # give the setup timer thread a chance to be cancelled
    assert threading.active_count() == 1

    print("\n--------- Assertions ---------\n")
    print(console.cyan + "Long Timeout: " + console.yellow + "With Visitor" + console.reset)
    visitor = SetupVisitor()

    with pytest.raises(RuntimeError) as context:  # if raised, context survives
        tree.setup(timeout=2 * duration, visitor=visitor)
        py_trees.tests.print_assert_details("RuntimeError raised", "raised", "not raised")
    py_trees.tests.print_assert_details("RuntimeError raised", "yes", "yes")
    assert "RuntimeError" == context.typename
    py_trees.tests.print_assert_details("  substring match", "timed out", f"{context.value}")
    assert "timed out" in str(context.value)

    time.sleep(duration)  # give the setup timer thread a chance to be cancelled
    assert threading.active_count() == 1

    print("\n--------- Assertions ---------\n")
    print(console.cyan + "Long timeout: " + console.yellow + "With Visitor" + console.reset)
    visitor = SetupVisitor()
    try:
        tree.setup(timeout=4 * duration, visitor=visitor)
    except RuntimeError:
        raise AssertionError("should not have timed out") from None
    time.sleep(duration)  # give the setup timer thread a chance to be cancelled
    assert threading.active_count() == 1

    print("\n--------- Assertions ---------\n")
    print(console.cyan + "No timeout: " + console.yellow + "No Visitor" + console.reset)
    visitor = SetupVisitor()
    try:
        tree.setup()
    except RuntimeError:
        raise AssertionError("should not have timed out") from None
    time.sleep(duration)  # give the setup timer thread a chance to be cancelled
    assert threading.active_count() == 1


def test_pre_post_tick_activity_sequence() -> None:
    """
    Ensure the sequence of visitor and pre/post tick handler callbacks fire in
    the correct order.
    """
    console.banner("Pre-Post Tick Activity")
    root = py_trees.composites.Selector(name="Selector", memory=False)
    root.add_child(py_trees.behaviours.Success(name="Success"))
    tree = py_trees.trees.BehaviourTree(root=root)
    breadcrumbs = list()

    class TestVisitor(py_trees.visitors.VisitorBase):
        def __init__(self) -> None:
            super().__init__()

        def initialise(self) -> None:
            breadcrumbs.append("visitor.initialise()")

        def finalise(self) -> None:
            breadcrumbs.append("visitor.finalise()")

    tree.add_visitor(TestVisitor())
    tree.add_pre_tick_handler(lambda tree: breadcrumbs.append("pre_tick_handler"))
    tree.add_post_tick_handler(lambda tree: breadcrumbs.append("post_tick_handler"))
    tree.setup()
    tree.tick(
        pre_tick_handler=lambda tree: breadcrumbs.append("one_shot_pre_tick_handler"),
        post_tick_handler=lambda tree: breadcrumbs.append("one_shot_post_tick_handler"),
    )
    expected_breadcrumbs = [
        "one_shot_pre_tick_handler",
        "pre_tick_handler",
        "visitor.initialise()",
        "visitor.finalise()",
        "post_tick_handler",
        "one_shot_post_tick_handler",
    ]
    print("")
    assert len(breadcrumbs) == len(expected_breadcrumbs)
    for expected, actual in zip(expected_breadcrumbs, breadcrumbs, strict=False):
        print(
            console.green
            + "Breadcrumb..................."
            + console.cyan
            + f"{expected} "
            + console.yellow
            + f"[{actual}]"
        )
        assert expected == actual


def test_unicode_tree_debug() -> None:
    """
    Just check the code path through to painting unicode art via
    tree visitors is executable
    """
    console.banner("Tree Ascii Art")
    root = py_trees.composites.Selector(name="Selector", memory=False)
    root.add_child(
        py_trees.behaviours.StatusQueue(
            name="High Priority",
            queue=[
                py_trees.common.Status.FAILURE,
                py_trees.common.Status.RUNNING,
                py_trees.common.Status.RUNNING,
            ],
            eventually=py_trees.common.Status.SUCCESS,
        )
    )
    root.add_child(py_trees.behaviours.Running(name="Low Priority"))
    tree = py_trees.trees.BehaviourTree(root=root)
    tree.add_visitor(py_trees.visitors.DisplaySnapshotVisitor())
    tree.setup()
    tree.tick()
    tree.tick()
    tree.tick()
    # If we got all the way here, that suffices. If we really wished,
    # we could catch stdout and check that.
    assert True
