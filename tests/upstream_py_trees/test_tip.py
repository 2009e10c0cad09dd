#!/usr/bin/env python
#
# License: BSD
#   https://raw.githubusercontent.com/splintered-reality/py_trees/devel/LICENSE
#

##############################################################################
# Imports
##############################################################################

import py_trees
import py_trees.console as console

##############################################################################
# Logging Level
##############################################################################

py_trees.logging.level = py_trees.logging.Level.DEBUG
logger = py_trees.logging.Logger("Nosetest")


##############################################################################
# Tests
##############################################################################


def test_single_behaviour() -> None:
    console.banner("Single Behaviour")
    failure = py_trees.behaviours.Failure(name="Failure")
    running = py_trees.behaviours.Running(name="Running")
    success = py_trees.behaviours.Success(name="Success")
    print("\nAll status' except INVALID are permissable.")
    print("\n--------- Assertions ---------\n")
    print(f"failure.tip()[before tick]......None [{failure.tip()}]")
    assert failure.tip() is None
    print("")
    failure.tick_once()
    running.tick_once()
    success.tick_once()
    failure_tip = failure.tip()
    assert failure_tip is not None
    running_tip = running.tip()
    assert running_tip is not None
    success_tip = success.tip()
    assert success_tip is not None
    print("")
    print(f"failure.tip()...................Failure [{failure_tip.name}]")
    assert failure.tip() is failure
    print(f"running.tip()...................Running [{running_tip.name}]")
    assert running.tip() is running
    print(f"success.tip()...................Success [{success_tip.name}]")
    assert success.tip() is success


def test_sequence() -> None:
    console.banner("Sequence")
    print("\n--------- Assertions ---------\n")
    root = py_trees.composites.Sequence(name="Root", memory=True)
    running = py_trees.behaviours.Running(name="Running")
    success = py_trees.behaviours.Success(name="Success")
    root.add_children([success, running])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................running [{tip}]")
    assert tip is running

    root = py_trees.composites.Sequence(name="Root", memory=True)
    success_one = py_trees.behaviours.Success(name="Success 1")
    success_two = py_trees.behaviours.Success(name="Success 2")
    root.add_children([success_one, success_two])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Success 2 [{tip.name}]")
    assert tip is success_two

    root = py_trees.composites.Sequence(name="Root", memory=True)
    failure = py_trees.behaviours.Failure(name="Failure")
    root.add_children([failure])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Failure [{tip.name}]")
    assert tip is failure

    root = py_trees.composites.Sequence(name="Root", memory=True)
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Root [{tip.name}]")
    assert tip is root


def test_selector() -> None:
    console.banner("Selector")
    print("\n--------- Assertions ---------\n")
    root = py_trees.composites.Selector(name="Root", memory=False)
    failure = py_trees.behaviours.Failure(name="Failure")
    running = py_trees.behaviours.Running(name="Running")
    root.add_children([failure, running])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................running [{tip.name}]")
    assert tip is running

    root = py_trees.composites.Selector(name="Root", memory=False)
    failure = py_trees.behaviours.Failure(name="Failure")
    success = py_trees.behaviours.Success(name="Success")
    root.add_children([failure, success])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................success [{tip.name}]")
    assert tip is success

    root = py_trees.composites.Selector(name="Root", memory=False)
    running = py_trees.behaviours.Running(name="Running")
    failure = py_trees.behaviours.Failure(name="Failure")
    root.add_children([running, failure])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................running [{tip.name}]")
    assert tip is running

    root = py_trees.composites.Selector(name="Root", memory=False)
    success = py_trees.behaviours.Success(name="Success")
    failure = py_trees.behaviours.Failure(name="Failure")
    root.add_children([success, failure])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................success [{tip.name}]")
    assert tip is success

    root = py_trees.composites.Selector(name="Root", memory=False)
    failure = py_trees.behaviours.Failure(name="Failure 1")
    failure_two = py_trees.behaviours.Failure(name="Failure 2")
    root.add_children([failure, failure_two])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Failure 2 [{tip.name}]")
    assert tip is failure_two

    root = py_trees.composites.Selector(name="Root", memory=False)
    fail_then_run = py_trees.behaviours.StatusQueue(
        name="Fail Then Run",
        queue=[py_trees.common.Status.FAILURE],
        eventually=py_trees.common.Status.RUNNING,
    )
    running = py_trees.behaviours.Running(name="Running")
    root.add_children([fail_then_run, running])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Running [{tip.name}]")
    assert tip is running
    py_trees.tests.tick_tree(root, 2, 2, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Fail Then Run [{tip.name}]")
    assert tip is fail_then_run

    root = py_trees.composites.Selector(name="Root", memory=False)
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Root [{tip.name}]")
    assert tip is root


def test_decorator() -> None:
    console.banner("Decorators")
    print("\n--------- Assertions ---------\n")

    # Decorators are the exception, when they reach SUCCESS||FAILURE and
    # the child is RUNNING they invalidate their children, so look to the
    # decorator, not the child!
    child = py_trees.behaviours.Running(name="Child")
    root: py_trees.behaviour.Behaviour
    root = py_trees.decorators.RunningIsFailure(name="Decorator", child=child)
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Decorator [{tip.name}]")
    assert tip is root

    child = py_trees.behaviours.Success(name="Child")
    root = py_trees.decorators.RunningIsSuccess(name="Decorator", child=child)
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Child [{tip.name}]")
    assert tip is child
    child = py_trees.behaviours.Running(name="Child")

    child = py_trees.behaviours.Running(name="Child")
    root = py_trees.decorators.SuccessIsFailure(name="Decorator", child=child)
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print(f"root.tip()...................Child [{tip.name}]")
    assert tip is child


def test_parallel() -> None:
    console.banner("Parallel")
    root = py_trees.composites.Parallel(name="Root", policy=py_trees.common.ParallelPolicy.SuccessOnAll())
    failure = py_trees.behaviours.Failure(name="Failure")
    running = py_trees.behaviours.Running(name="Running")
    root.add_children([failure, running])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    # running node is invalidated because failure failed
    print("\n----- Assertions (OnAll) -----\n")
    print(f"root.tip()...................failure [{tip.name}]")
    assert tip is failure

    root = py_trees.composites.Parallel(name="Root", policy=py_trees.common.ParallelPolicy.SuccessOnAll())
    failure = py_trees.behaviours.Failure(name="Failure")
    success = py_trees.behaviours.Success(name="Success")
    root.add_children([failure, success])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    print("\n----- Assertions (OnAll) -----\n")
    print(f"root.tip()...................failure [{tip.name}]")
    assert tip is failure

    root = py_trees.composites.Parallel(name="Root", policy=py_trees.common.ParallelPolicy.SuccessOnOne())
    failure = py_trees.behaviours.Failure(name="Failure")
    success = py_trees.behaviours.Success(name="Success")
    root.add_children([failure, success])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None

    print("\n----- Assertions (OnOne) -----\n")
    print(f"root.tip()...................failure [{tip.name}]")
    assert tip is failure

    root = py_trees.composites.Parallel(name="Root", policy=py_trees.common.ParallelPolicy.SuccessOnAll())
    success = py_trees.behaviours.Success(name="Success")
    running = py_trees.behaviours.Running(name="Running")
    root.add_children([success, running])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    # running node is tip because it was updated last
    print("\n----- Assertions (OnAll) -----\n")
    print(f"root.tip()...................running [{tip.name}]")
    assert tip is running

    root = py_trees.composites.Parallel(name="Root", policy=py_trees.common.ParallelPolicy.SuccessOnOne())
    success = py_trees.behaviours.Success(name="Success")
    running = py_trees.behaviours.Running(name="Running")
    root.add_children([success, running])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    # success is tip because it flipped its parent to success
    print("\n----- Assertions (OnOne) -----\n")
    print(f"root.tip()...................success [{tip.name}]")
    assert tip is success

    root = py_trees.composites.Parallel(name="Root", policy=py_trees.common.ParallelPolicy.SuccessOnAll())
    running = py_trees.behaviours.Running(name="Running 1")
    running_two = py_trees.behaviours.Running(name="Running 2")
    root.add_children([running, running_two])
    py_trees.tests.tick_tree(root, 1, 1, print_snapshot=True)
    tip = root.tip()
    assert tip is not None
    # running two node is tip because it was updated last
    print("\n----- Assertions (OnAll) -----\n")
    print(f"root.tip()...................Running 2 [{tip.name}]")
    assert tip is running_two
