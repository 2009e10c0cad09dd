"""Blackboard access bound to storage keys once, after setup.

A py_trees :class:`~py_trees.blackboard.Client` resolves every access anew:
the namespace, the access sets, the remapping, the activity stream, about
1–2 µs a read or write. Once a tree is set up, a client's registrations no
longer change, so each registered key can be resolved to its storage key once.

:func:`bound_view` makes that view of a client: reading or writing a
registered key is one dictionary operation on ``Blackboard.storage``. The
access checks are kept: they were made when the view was built (a key
registered read-only is read-only in the view, an unregistered one is not
there), and everything else (a missing key, a denied write, a method such as
``register_key``, any key registered after the view was made) goes to the real
client, which raises its own errors. While py_trees' activity stream is on,
every access goes to the real client so the stream records it.

:func:`fast_update` gives the same treatment to py_trees' own blackboard
leaves (``CheckBlackboardVariableValue``, ``SetBlackboardVariable``,
``CompareBlackboardVariables``) and the function behaviours (``Success``,
``Failure``, ``Running``, ``Dummy``): the same status and
``feedback_message``, without the debug string py_trees formats whether or not
logging is on.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import py_trees
from py_trees.blackboard import Blackboard, Client
from py_trees.common import Status

__all__ = ["BoundClient", "bound_view", "constant_value", "fast_update", "inline_check", "inline_set", "InlineCheck"]

_SUCCESS, _FAILURE = Status.SUCCESS, Status.FAILURE
# py_trees' logging levels below this one print debug messages. A module constant: on Python 3.11 an
# enum member looked up on its class (Level.INFO) costs ~65 ns, and these updates run every tick.
_INFO = py_trees.logging.Level.INFO
# Values whose str() cannot change while the object stays the same: a
# feedback message formatted from them can be reused when they recur.
#
# Every access reads ``Blackboard.storage`` anew, never a reference taken once: py_trees' own tests
# (``tests.clear_blackboard()``), and any caller, may rebind the class attribute to a new dict, and a
# kept reference would read and write the old one silently (py_trees' upstream suite caught it).
_IMMUTABLE = frozenset({int, float, str, bool, type(None)})


class BoundClient:
    """A view of one py_trees Client with its registered keys bound to their storage keys.

    Subclassed once per client by :func:`bound_view`: the subclass has one
    property per registered key (by the name the behaviour uses and by its
    absolute name), ``_writers``, the storage key of each writable one, and
    ``read_or(name, default)``, a registered key's value or ``default`` if it was
    never written, without raising.
    """

    __slots__ = ("_client",)
    _writers: dict[str, str] = {}

    def __init__(self, client: Client) -> None:
        object.__setattr__(self, "_client", client)

    def __getattr__(self, name: str) -> Any:
        # Anything not bound (methods, later registrations, denied keys): the client itself.
        return getattr(object.__getattribute__(self, "_client"), name)

    def __setattr__(self, name: str, value: Any) -> None:
        key = self._writers.get(name)
        if key is not None and Blackboard.activity_stream is None:
            Blackboard.storage[key] = value
        else:
            setattr(object.__getattribute__(self, "_client"), name, value)

    @property
    def client(self) -> Client:
        """The py_trees client this view reads through."""
        return object.__getattribute__(self, "_client")

    def __repr__(self) -> str:
        return f"<bound {object.__getattribute__(self, '_client')!r}>"




def _registered(client: Client) -> dict[str, tuple[str, bool]]:
    """absolute registered name -> (storage key, writable)."""
    out = {}
    for name in client.read:
        out[name] = (client.remappings[name], False)
    for name in (*client.write, *client.exclusive):
        out[name] = (client.remappings[name], True)
    return out


def _reader(client: Client, attr: str, key: str) -> property:
    # py_trees' own words for a registered key not yet written (Client.__getattr__), raised here: a leaf
    # that reads an optional key every tick (a headland turn's ``back``) paid the client's whole
    # resolution again only to be told the same.
    missing = f"client '{client.name}' tried to access '{key}' but it does not yet exist on the blackboard"

    def get(self: BoundClient) -> Any:
        if Blackboard.activity_stream is None:
            try:
                return Blackboard.storage[key]
            except KeyError:
                raise KeyError(missing) from None
        return getattr(client, attr)  # the stream records the access (and a missing key) as py_trees does

    return property(get)


def _writer(client: Client, writers: dict[str, str]) -> Callable[[BoundClient, str, Any], None]:
    """``BoundClient.__setattr__`` with this view's client and writable keys at hand (a leaf writes
    several keys a tick; the lookups of ``_writers`` and ``_client`` were a third of each write)."""
    find = writers.get

    def __setattr__(self: BoundClient, name: str, value: Any) -> None:
        key = find(name)
        if key is not None and Blackboard.activity_stream is None:
            Blackboard.storage[key] = value
        else:
            setattr(client, name, value)

    return __setattr__


def _read_or(client: Client, readers: dict[str, str]) -> Callable[[BoundClient, str, Any], Any]:
    """``BoundClient.read_or`` with this view's readable keys at hand."""
    find = readers.get

    def read_or(self: BoundClient, name: str, default: Any = None) -> Any:
        """The key's value, or ``default`` if it was never written: ``getattr`` with ``except KeyError``,
        without raising (a raise and catch is several thousand instructions, and leaves read optional
        keys every tick: the answers of calls for help before the first call)."""
        key = find(name)
        if key is not None and Blackboard.activity_stream is None:
            return Blackboard.storage.get(key, default)
        try:
            return getattr(self, name)
        except KeyError:
            return default

    return read_or


def _names(absolute: str, namespace: str) -> list[str]:
    """The attribute names a behaviour may use for a registered key (relative and absolute)."""
    names = [absolute]
    prefix = namespace if namespace.endswith("/") else namespace + "/"
    if absolute.startswith(prefix) and len(absolute) > len(prefix):
        names.append(absolute[len(prefix):])
    return names


def bound_view(client: Client) -> BoundClient:
    """A :class:`BoundClient` for the keys ``client`` has registered now."""
    namespace = client.namespace
    props: dict[str, Any] = {}
    writers: dict[str, str] = {}
    readers: dict[str, str] = {}
    for absolute, (key, writable) in _registered(client).items():
        for attr in _names(absolute, namespace):
            if hasattr(Client, attr) or attr == "read_or":  # named like a Client attribute: left to the client
                continue
            props[attr] = _reader(client, attr, key)
            readers[attr] = key
            if writable:
                writers[attr] = key
    cls = type(f"Bound_{client.name}", (BoundClient,),
               {"__slots__": (), "_writers": writers, "__setattr__": _writer(client, writers),
                "read_or": _read_or(client, readers), **props})
    return cls(client)


# --- py_trees' blackboard leaves -------------------------------------------------------------


def _storage_key(client: Client, name: str, write: bool) -> str | None:
    """The storage key ``client.get(name)`` / ``client.set(name)`` would use, if the access is allowed."""
    if "." in name or hasattr(Client, name):
        return None  # nested attributes, or a name the client would shadow: leave to py_trees
    absolute = Blackboard.absolute_name(client.namespace, name)
    allowed = client.write | client.exclusive if write else client.read | client.write | client.exclusive
    return client.remappings[absolute] if absolute in allowed else None


class _Message:
    """The last feedback message formatted, reused while its immutable inputs are the same objects."""

    __slots__ = ("a", "b", "ok", "text")

    def __init__(self) -> None:
        self.a = self.b = self.ok = self.text = None

    def text_for(self, lhs: Any, rhs: Any, ok: Any, fmt: Callable[[Any, Any, bool], str]) -> str:
        """``fmt(lhs, rhs, ok)``, or the last one's text when all three are the same immutable objects."""
        if lhs is self.a and rhs is self.b and ok is self.ok:
            return self.text  # type: ignore[return-value]
        text = fmt(lhs, rhs, bool(ok))
        if lhs.__class__ in _IMMUTABLE and rhs.__class__ in _IMMUTABLE and ok.__class__ is bool:
            self.a, self.b, self.ok, self.text = lhs, rhs, ok, text
        else:
            self.a = self.b = self.ok = None
        return text


def _check_value(node: py_trees.behaviours.CheckBlackboardVariableValue) -> Callable[[], Status] | None:
    if node.key_attributes:
        return None
    key = _storage_key(node.blackboard, node.key, write=False)
    if key is None:
        return None
    stock = node.update
    check = node.check
    variable = check.variable
    last = _Message()

    def fmt(lhs: Any, rhs: Any, ok: bool) -> str:
        return f"'{variable}' comparison {'succeeded' if ok else 'failed'} [v: {lhs}][e: {rhs}]"

    def update() -> Status:
        if Blackboard.activity_stream is not None or py_trees.logging.level < _INFO:
            return stock()
        try:
            lhs = Blackboard.storage[key]
        except KeyError:
            node.feedback_message = f"key '{variable}' does not yet exist on the blackboard"
            return _FAILURE
        rhs = check.value_generator()
        ok = check.operator(lhs, rhs)
        node.feedback_message = last.text_for(lhs, rhs, ok, fmt)
        return _SUCCESS if ok else _FAILURE

    return update


@dataclass(frozen=True)
class InlineCheck:
    """What the code generator needs to write a ``CheckBlackboardVariableValue`` out as statements.

    ``key`` is the storage key read, ``rhs`` the comparison's value generator, ``op`` its operator;
    :meth:`message` gives the feedback text for a (lhs, rhs, ok), made once per such triple of
    immutable values (a switch's guards compare a state key's few values). The generated code takes
    the node's own update (its fast one) whenever the activity stream is on, the key is missing or
    the value read is not a str.
    """

    key: str
    rhs: Callable[[], Any]
    op: Callable[[Any, Any], Any]
    messages: dict[tuple[Any, Any, bool], str]
    variable: str

    def message(self, lhs: str, rhs: Any, ok: bool) -> str:
        """``'{variable}' comparison succeeded [v: {lhs}][e: {rhs}]`` (or failed), as py_trees words it."""
        try:
            return self.messages[(lhs, rhs, ok)]
        except (KeyError, TypeError):
            pass
        msg = f"'{self.variable}' comparison {'succeeded' if ok else 'failed'} [v: {lhs}][e: {rhs}]"
        if rhs.__class__ in _IMMUTABLE:
            self.messages[(lhs, rhs, ok)] = msg
        return msg


def inline_check(node: py_trees.behaviour.Behaviour) -> InlineCheck | None:
    """An :class:`InlineCheck` for a stock ``CheckBlackboardVariableValue`` the fast path serves, else None."""
    if type(node) is not py_trees.behaviours.CheckBlackboardVariableValue or "update" in vars(node):
        return None
    if node.key_attributes:
        return None
    key = _storage_key(node.blackboard, node.key, write=False)
    if key is None:
        return None
    return InlineCheck(key, node.check.value_generator, node.check.operator, {}, node.check.variable)


#: py_trees' ``ComparisonExpression`` makes a constant value its ``value_generator`` as this lambda.
_CONSTANT_QUALNAME = "ComparisonExpression.__init__.<locals>.<lambda>"


def constant_value(generator: Callable[[], Any]) -> tuple[Any] | None:
    """``(value,)`` when ``generator`` is py_trees' ``lambda: value`` over an immutable value, else None.

    The code generator writes such a check's value in instead of calling the lambda every tick."""
    if getattr(generator, "__qualname__", None) != _CONSTANT_QUALNAME or getattr(generator, "__module__", None) != "py_trees.common":
        return None
    cells = generator.__closure__
    if cells is None or len(cells) != 1:
        return None
    value = cells[0].cell_contents
    return (value,) if value.__class__ in _IMMUTABLE else None


def inline_set(node: py_trees.behaviour.Behaviour) -> tuple[str, Callable[[], Any]] | None:
    """(storage key, value generator) of a stock overwriting ``SetBlackboardVariable``, else None."""
    if type(node) is not py_trees.behaviours.SetBlackboardVariable or "update" in vars(node):
        return None
    if node.key_attributes or node.variable_name != node.key or not node.overwrite:
        return None
    key = _storage_key(node.blackboard, node.key, write=True)
    return None if key is None else (key, node.variable_value_generator)


def _compare(node: py_trees.behaviours.CompareBlackboardVariables) -> Callable[[], Status] | None:
    k1 = _storage_key(node.blackboard, node.var1_key, write=False)
    k2 = _storage_key(node.blackboard, node.var2_key, write=False)
    if k1 is None or k2 is None:
        return None
    stock = node.update
    names = f"'{node.var1_key}, {node.var2_key}' comparison"
    last = _Message()

    def fmt(lhs: Any, rhs: Any, ok: bool) -> str:
        return f"{names} {'succeeded' if ok else 'failed'} [v1: {lhs}][v2: {rhs}]"

    def update() -> Status:
        if Blackboard.activity_stream is not None or py_trees.logging.level < _INFO:
            return stock()
        try:
            storage = Blackboard.storage
            lhs, rhs = storage[k1], storage[k2]
        except KeyError:
            return stock()  # py_trees logs the client's error; reads have no side effects
        ok = node.operator(lhs, rhs)
        node.feedback_message = last.text_for(lhs, rhs, ok, fmt)
        return _SUCCESS if ok else _FAILURE

    return update


def _set_value(node: py_trees.behaviours.SetBlackboardVariable) -> Callable[[], Status] | None:
    if node.key_attributes or node.variable_name != node.key:
        return None
    key = _storage_key(node.blackboard, node.key, write=True)
    if key is None:
        return None
    stock = node.update
    generate = node.variable_value_generator

    def update() -> Status:
        if Blackboard.activity_stream is not None:
            return stock()
        value = generate()
        storage = Blackboard.storage
        if not node.overwrite and key in storage:
            return _FAILURE
        storage[key] = value
        return _SUCCESS

    return update


def _constant(message: str, status: Status) -> Callable[[py_trees.behaviour.Behaviour], Callable[[], Status] | None]:
    def make(node: py_trees.behaviour.Behaviour) -> Callable[[], Status]:
        def update() -> Status:
            node.feedback_message = message
            return status

        return update

    return make


_FAST_UPDATES: dict[Any, Callable[[Any], Callable[[], Status] | None]] = {
    py_trees.behaviours.CheckBlackboardVariableValue.update: _check_value,
    py_trees.behaviours.CompareBlackboardVariables.update: _compare,
    py_trees.behaviours.SetBlackboardVariable.update: _set_value,
    py_trees.behaviours.success: _constant("success", Status.SUCCESS),
    py_trees.behaviours.failure: _constant("failure", Status.FAILURE),
    py_trees.behaviours.running: _constant("running", Status.RUNNING),
    py_trees.behaviours.dummy: _constant("crash test dummy", Status.RUNNING),
}


def fast_update(node: py_trees.behaviour.Behaviour) -> Callable[[], Status] | None:
    """A debug-string-free ``update`` for py_trees' own leaf classes, or None (use ``node.update``)."""
    if "update" in vars(node):  # patched on the instance: respect it
        return None
    make = _FAST_UPDATES.get(type(node).update)
    return make(node) if make is not None else None
