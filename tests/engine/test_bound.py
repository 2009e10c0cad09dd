"""Bound blackboard views and the debug-free updates of py_trees' blackboard leaves (rowpilot.engine.bound)."""

from __future__ import annotations

import operator

import py_trees
import pytest
from py_trees.blackboard import Blackboard, Client
from py_trees.common import Access, ComparisonExpression, Status

from rowpilot.engine.bound import bound_view, constant_value, fast_update

STORAGE = Blackboard.storage


def client(namespace: str | None = None) -> Client:
    c = Client(name="leaf", namespace=namespace)
    c.register_key("readings", access=Access.READ, remap_to="/lidar/readings")
    c.register_key("goals", access=Access.WRITE)
    return c


def test_a_view_reads_and_writes_the_remapped_storage_keys() -> None:
    view = bound_view(client())
    STORAGE["/lidar/readings"] = (1, 2, 3)
    assert view.readings == (1, 2, 3)
    view.goals = "g"
    assert STORAGE["/goals"] == "g"
    assert getattr(view, "/readings") == (1, 2, 3)  # the absolute name too


def test_a_view_honours_a_namespace() -> None:
    c = Client(name="ns", namespace="/sub")
    c.register_key("x", access=Access.WRITE)
    view = bound_view(c)
    view.x = 5
    assert STORAGE["/sub/x"] == 5 and view.x == 5


def test_the_access_checks_stay_py_trees_own() -> None:
    real, view = client(), bound_view(client())
    STORAGE["/lidar/readings"] = (1,)
    for c in (real, view):
        with pytest.raises(AttributeError, match="does not have write access to '/readings'"):
            c.readings = (2,)
        with pytest.raises(AttributeError, match="does not have read/write access to '/nope'"):
            c.nope
        with pytest.raises(AttributeError, match="does not have write access to '/nope'"):
            c.nope = 1
    assert STORAGE["/lidar/readings"] == (1,)


def test_a_missing_key_raises_py_trees_key_error() -> None:
    view = bound_view(client())
    with pytest.raises(KeyError, match="tried to access '/lidar/readings' but it does not yet exist"):
        view.readings


def test_read_or_gives_the_default_for_a_key_never_written_and_the_value_once_it_is() -> None:
    view = bound_view(client())
    assert view.read_or("readings", "none") == "none" and view.read_or("readings") is None
    STORAGE["/lidar/readings"] = None
    assert view.read_or("readings", "none") is None  # written None: the value, as getattr gives it
    STORAGE["/lidar/readings"] = (4,)
    assert view.read_or("readings", "none") == (4,) and view.read_or("/readings") == (4,)
    view.register_key("late", access=Access.READ)  # registered after the view: through the client
    assert view.read_or("late", 7) == 7
    STORAGE["/late"] = 8
    assert view.read_or("late", 7) == 8


def test_read_or_goes_through_the_client_while_the_activity_stream_is_on() -> None:
    view = bound_view(client())
    Blackboard.enable_activity_stream()
    assert view.read_or("readings", "none") == "none"
    STORAGE["/lidar/readings"] = (1,)
    assert view.read_or("readings") == (1,)
    kinds = [(a.key, a.activity_type) for a in Blackboard.activity_stream.data]
    assert ("/lidar/readings", "READ") in kinds


def test_a_checks_constant_value_is_found_only_for_py_trees_own_constant_of_an_immutable() -> None:
    assert constant_value(ComparisonExpression("/x", "TURN", operator.eq).value_generator) == ("TURN",)
    assert constant_value(ComparisonExpression("/x", 2.5, operator.eq).value_generator) == (2.5,)
    assert constant_value(ComparisonExpression("/x", [1], operator.eq).value_generator) is None  # mutable
    assert constant_value(ComparisonExpression("/x", lambda: "TURN", operator.eq).value_generator) is None


def test_keys_registered_after_binding_and_methods_go_to_the_client() -> None:
    c = client()
    view = bound_view(c)
    view.register_key("late", access=Access.WRITE)
    view.late = 3
    assert STORAGE["/late"] == 3 and view.late == 3 and view.exists("late")
    assert view.remappings["/readings"] == "/lidar/readings" and view.client is c


def test_the_activity_stream_sees_every_access_through_a_view() -> None:
    Blackboard.enable_activity_stream()
    view = bound_view(client())
    STORAGE["/lidar/readings"] = (1,)
    view.readings
    view.goals = 1
    kinds = [(a.key, a.activity_type) for a in Blackboard.activity_stream.data]
    assert ("/lidar/readings", "READ") in kinds and ("/goals", "INITIALISED") in kinds


def stock_and_fast(make):
    """Two copies of a py_trees leaf: one to update stock, one through fast_update."""
    stock, fast = make(), make()
    update = fast_update(fast)
    assert update is not None
    return stock, fast, update


@pytest.mark.parametrize("value", [None, 0, 1, 2.5, "STRAIGHT", (1, 2), [3]])
@pytest.mark.parametrize("op", [operator.eq, operator.gt, operator.ne])
def test_check_blackboard_variable_value_matches_py_trees(value, op) -> None:
    def make():
        return py_trees.behaviours.CheckBlackboardVariableValue("c", ComparisonExpression("/x", 1, op))

    stock, fast, update = stock_and_fast(make)
    for stored in (value, value, 1, value):  # repeated values take the cached message
        STORAGE["/x"] = stored
        try:
            want = stock.update()
        except TypeError:
            with pytest.raises(TypeError):
                update()
            continue
        assert update() == want and fast.feedback_message == stock.feedback_message
    if value is None:
        del STORAGE["/x"]
        assert update() == stock.update() == Status.FAILURE
        assert fast.feedback_message == stock.feedback_message == "key '/x' does not yet exist on the blackboard"


def test_a_mutated_list_gets_a_fresh_message() -> None:
    def make():
        return py_trees.behaviours.CheckBlackboardVariableValue("c", ComparisonExpression("/x", [1], operator.eq))

    stock, fast, update = stock_and_fast(make)
    value = [1]
    STORAGE["/x"] = value
    update(), stock.update()
    value.append(2)
    assert update() == stock.update() == Status.FAILURE
    assert fast.feedback_message == stock.feedback_message


def test_compare_and_set_match_py_trees() -> None:
    def compare():
        return py_trees.behaviours.CompareBlackboardVariables("c", "/a", "/b", operator.lt)

    stock, fast, update = stock_and_fast(compare)
    for a, b in ((1, 2), (2, 1), (2, 1), ("x", "y")):
        STORAGE["/a"], STORAGE["/b"] = a, b
        assert update() == stock.update() and fast.feedback_message == stock.feedback_message
    for overwrite in (True, False):
        def setter():
            return py_trees.behaviours.SetBlackboardVariable("s", "/v", 7, overwrite=overwrite)

        stock, fast, update = stock_and_fast(setter)
        STORAGE.pop("/v", None)
        assert update() == Status.SUCCESS and STORAGE["/v"] == 7
        STORAGE["/v"] = 1
        assert update() == stock.update() == (Status.SUCCESS if overwrite else Status.FAILURE)


def test_nested_names_and_patched_updates_stay_with_py_trees() -> None:
    nested = py_trees.behaviours.CheckBlackboardVariableValue("c", ComparisonExpression("/x.y", 1, operator.eq))
    assert fast_update(nested) is None
    patched = py_trees.behaviours.Success("s")
    patched.update = lambda: Status.FAILURE
    assert fast_update(patched) is None


def test_a_rebound_storage_is_the_one_read_and_written(monkeypatch: pytest.MonkeyPatch) -> None:
    """py_trees' own tests rebind ``Blackboard.storage`` (``py_trees.tests.clear_blackboard()``): the fast
    Set, Check and bound views must use the dict that is there now, never one kept from import."""
    monkeypatch.setattr(Blackboard, "storage", {})  # what clear_blackboard() does; restored after
    setter = py_trees.behaviours.SetBlackboardVariable("s", "/x", 1, overwrite=True)
    check = py_trees.behaviours.CheckBlackboardVariableValue("c", ComparisonExpression("/x", 1, operator.eq))
    writer = Client(name="w")
    writer.register_key("/y", access=Access.WRITE)
    view = bound_view(writer)
    assert fast_update(setter)() == Status.SUCCESS
    assert Blackboard.storage == {"/x": 1}
    assert fast_update(check)() == Status.SUCCESS
    view.y = 2
    assert Blackboard.storage["/y"] == 2 and view.y == 2
