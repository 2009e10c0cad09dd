"""Sequences, selectors, parallels and plain leaves written out as one Python function per block of the tree.

The closures of ``ticks.py`` cost a call per node and per stop. For the common
nodes (stock ``Sequence`` and ``Selector`` without memory, ``Parallel`` with
SuccessOnAll or SuccessOnOne, leaves that keep ``Behaviour.tick``, and
py_trees' Check and Set leaves, a switch's guards and gotos, as statements)
this module writes their tick as straight-line Python: the
statements of the closures, inlined, in the same order, with each node held
in a global of the generated function. The stop cascade that resets last
tick's nodes is inlined the same way where stopping a node only sets its
status (``Behaviour``'s empty ``terminate``). Every other node is ticked or
stopped by its closure, so the generated code is an optimisation of
``Compiled`` and never a second semantics: the equivalence tests run both
against stock py_trees.

Blocks are bounded (``MAX_DEPTH`` nested statements): a deeper subtree gets a
function of its own, so neither Python's parser limits nor its frame stack
grow with the depth of the tree beyond one frame per block.
"""

from __future__ import annotations

import itertools
import linecache
import weakref
from typing import Any, Callable

from py_trees import behaviour, composites, decorators
from py_trees.common import ParallelPolicy, Status

from py_trees.blackboard import Blackboard

from rowpilot.engine.bound import constant_value, fast_update, inline_check, inline_set
from rowpilot.engine.ticks import (
    KNOWN_STOPS, KNOWN_TICKS, Compiled, checked_status, fast_decorator_update, fast_terminate, own_method,
)

__all__ = ["generate"]

#: Nested statement levels in one generated function before a subtree gets its own.
MAX_DEPTH = 24
#: Levels of a stop cascade written inline before the subtree's own reset function is called:
#: enough to cover a mission's resets with few calls, few enough that the code stays O(nodes).
INLINE_RESETS = 2
#: Later siblings reset by statements written out up to this many; beyond it, by a loop (code stays O(nodes)).
INLINE_SIBLINGS = 4


_FILES = itertools.count()  # a process-wide number per generated function: linecache keys never collide


class _Gen:
    def __init__(self, compiled: Compiled) -> None:
        self.c = compiled
        self.env: dict[str, Any] = {
            "RUNNING": Status.RUNNING, "SUCCESS": Status.SUCCESS, "FAILURE": Status.FAILURE,
            "INVALID": Status.INVALID, "Status": Status, "_checked": checked_status,
            "_STORAGE": Blackboard.storage, "_BLACKBOARD": Blackboard, "_MISSING": object(),
        }
        self.names: dict[tuple[str, int], str] = {}
        self.count = 0
        self.sources: list[str] = []
        self.reset_functions: dict[int, str] = {}
        self.pairs: dict[int, str] = {}

    def ref(self, prefix: str, obj: Any) -> str:
        key = (prefix, id(obj))
        name = self.names.get(key)
        if name is None:
            name = f"{prefix}{len(self.names)}"
            self.names[key] = name
            self.env[name] = obj
        return name

    # -- what can be inlined -----------------------------------------------------------

    def kind(self, node: behaviour.Behaviour) -> str | None:
        if "tick" in vars(node) or self.c.hook is not None:
            return None
        kind = KNOWN_TICKS.get(type(node).tick)
        if kind == "leaf":
            return "leaf"
        if kind in ("sequence", "selector") and not node.memory:
            return kind
        if kind == "decorator":  # Decorator.tick itself (EternalGuard and OneShot keep their closures)
            return kind
        if kind == "parallel" and type(node.policy) in (ParallelPolicy.SuccessOnAll, ParallelPolicy.SuccessOnOne):
            return kind  # (SuccessOnSelected checks its configuration every tick: its closure does)
        return None

    def pure(self, node: behaviour.Behaviour) -> bool:
        """Stopping the node only resets statuses (and composites' current_child), calling nothing."""
        if id(node) in self.c.plain:
            return True
        return ("stop" not in vars(node) and KNOWN_STOPS.get(type(node).stop) == "composite_stop"
                and own_method(node, "terminate") is None)

    # -- functions ----------------------------------------------------------------------

    def function(self, body: Callable[[list[str], int], None], label: str, params: str = "") -> str:
        lines: list[str] = []
        body(lines, 1)
        name = f"_{label}{self.count}"
        self.count += 1
        src = f"def {name}({params}):\n" + "\n".join(lines) + "\n"
        self.sources.append(src)
        filename = f"<rowpilot.engine {next(_FILES)} {name}>"
        code = compile(src, filename, "exec")
        exec(code, self.env)  # noqa: S102 - our own generated source
        # The source in linecache, so a traceback through generated code shows its lines; dropped with
        # the function (an engine is built per run and per hot reload).
        linecache.cache[filename] = (len(src), None, src.splitlines(True), filename)
        weakref.finalize(self.env[name], linecache.cache.pop, filename, None)
        return name

    def tick_function(self, node: behaviour.Behaviour) -> str:
        def body(lines: list[str], ind: int) -> None:
            self.tick(node, lines, ind)
            lines.append("    " * ind + "return s")

        return self.function(body, "tick")

    def reset_function(self, node: behaviour.Behaviour) -> str:
        """The node's own stop(INVALID) cascade as a function, written once and shared by every caller."""
        name = self.reset_functions.get(id(node))
        if name is None:
            def body(lines: list[str], ind: int) -> None:
                self.reset_body(node, lines, ind, INLINE_RESETS)

            name = self.reset_functions[id(node)] = self.function(body, "reset")
        return name

    # -- ticks --------------------------------------------------------------------------------

    def tick(self, node: behaviour.Behaviour, out: list[str], ind: int) -> None:
        """Statements that tick ``node`` and leave its status in ``s``."""
        pad = "    " * ind
        kind = self.kind(node)
        if kind is None:
            out.append(f"{pad}s = {self.ref('t', self.c.ticks[id(node)])}()")
        elif ind > MAX_DEPTH and kind != "leaf":
            out.append(f"{pad}s = {self.tick_function(node)}()")
        elif kind == "leaf":
            self.leaf(node, out, pad)
        elif kind == "sequence":
            self.sequence(node, out, ind)
        elif kind == "decorator":
            self.decorator(node, out, ind)
        elif kind == "parallel":
            self.parallel(node, out, ind)
        else:
            self.selector(node, out, ind)

    def leaf(self, node: behaviour.Behaviour, out: list[str], pad: str) -> None:
        n = self.ref("n", node)
        if id(node) in self.c.plain and own_method(node, "initialise") is None and self.blackboard_leaf(node, out, pad):
            return
        initialise = own_method(node, "initialise")
        update = self.ref("u", fast_update(node) or node.update)
        if initialise is not None:
            out.append(f"{pad}if {n}.status is not RUNNING:")
            out.append(f"{pad}    {self.ref('i', initialise)}()")
        out.append(f"{pad}s = {update}()")
        out.append(f"{pad}if s.__class__ is not Status:")
        out.append(f"{pad}    s = _checked({n}, s)")
        if id(node) not in self.c.plain:
            out.append(f"{pad}if s is not RUNNING:")
            out.append(f"{pad}    {self.ref('st', self.c.stop_of(node))}(s)")
        out.append(f"{pad}{n}.status = s")

    def blackboard_leaf(self, node: behaviour.Behaviour, out: list[str], pad: str) -> bool:
        """py_trees' Check and Set leaves as statements (a switch's guards and gotos are most of a tick's leaves).

        The same status and ``feedback_message`` as their fast updates (bound.py), which the code
        calls instead whenever py_trees' activity stream is on, the key is missing, or a checked
        value is not a str (its message is made afresh then).
        """
        n = self.ref("n", node)
        update = self.ref("u", fast_update(node) or node.update)
        check = inline_check(node)
        if check is not None:
            c = self.ref("ck", check)
            key = self.ref("key", check.key)
            out.append(f"{pad}lhs = _STORAGE.get({key}, _MISSING)")
            out.append(f"{pad}if lhs.__class__ is not str or _BLACKBOARD.activity_stream is not None:")
            out.append(f"{pad}    s = {update}()")
            out.append(f"{pad}else:")
            value = constant_value(check.rhs)
            if value is None:
                out.append(f"{pad}    rhs = {self.ref('rhs', check.rhs)}()")
                out.append(f"{pad}    if {self.ref('op', check.op)}(lhs, rhs):")
                out.append(f"{pad}        s = SUCCESS")
                out.append(f"{pad}        {n}.feedback_message = {c}.message(lhs, rhs, True)")
                out.append(f"{pad}    else:")
                out.append(f"{pad}        s = FAILURE")
                out.append(f"{pad}        {n}.feedback_message = {c}.message(lhs, rhs, False)")
            else:
                # py_trees' constant (its ``lambda: value``), immutable: the value itself, and the message of
                # each value read looked up in a dict of this check's own (the same words as message()).
                rhs, op = self.ref("rhs", value[0]), self.ref("op", check.op)
                for ok, status in ((True, "SUCCESS"), (False, "FAILURE")):
                    said = self.ref("said", {})
                    out.append(f"{pad}    {'if' if ok else 'else'}{f' {op}(lhs, {rhs})' if ok else ''}:")
                    out.append(f"{pad}        s = {status}")
                    out.append(f"{pad}        m = {said}.get(lhs)")
                    out.append(f"{pad}        if m is None:")
                    out.append(f"{pad}            m = {said}[lhs] = {c}.message(lhs, {rhs}, {ok})")
                    out.append(f"{pad}        {n}.feedback_message = m")
            out.append(f"{pad}{n}.status = s")
            return True
        setter = inline_set(node)
        if setter is not None:
            key = self.ref("key", setter[0])
            out.append(f"{pad}if _BLACKBOARD.activity_stream is None:")
            out.append(f"{pad}    _STORAGE[{key}] = {self.ref('gen', setter[1])}()")
            out.append(f"{pad}    s = SUCCESS")
            out.append(f"{pad}else:")
            out.append(f"{pad}    s = {update}()")
            out.append(f"{pad}{n}.status = s")
            return True
        return False

    def end(self, node: composites.Composite, status: str, out: list[str], pad: str) -> None:
        """``self.stop(status)`` for SUCCESS/FAILURE, then ``s`` = the node's status."""
        n = self.ref("n", node)
        if self.pure(node):
            out.append(f"{pad}{n}.status = s = {status}")
        else:
            out.append(f"{pad}{self.ref('st', self.c.stop_of(node))}({status})")
            out.append(f"{pad}s = {n}.status")

    def initialise(self, node: behaviour.Behaviour, out: list[str], pad: str) -> None:
        initialise = own_method(node, "initialise")
        if initialise is not None:
            out.append(f"{pad}{self.ref('i', initialise)}()")

    def rest(self, emit: Callable[[list[str], int], None], out: list[str], pad: str, params: str = "") -> None:
        """``s = <function of its own>(params)`` for the rest of a composite too deep for this block."""
        def body(lines: list[str], at: int) -> None:
            emit(lines, at)
            lines.append("    " * at + "return s")

        out.append(f"{pad}s = {self.function(body, 'rest', params=params)}({params})")

    def decorator(self, node: decorators.Decorator, out: list[str], ind: int) -> None:
        """Decorator.tick(): initialise, tick the child, update, stop on a result, as ``ticks._decorated``."""
        pad = "    " * ind
        n = self.ref("n", node)
        initialise = own_method(node, "initialise")
        if initialise is not None:
            out.append(f"{pad}if {n}.status is not RUNNING:")
            out.append(f"{pad}    {self.ref('i', initialise)}()")
        self.tick(node.decorated, out, ind)
        if type(node).update is decorators.Inverter.update and "update" not in vars(node):
            # Inverter.update written out: its status and words, without the call and the enum lookups
            # of py_trees' comparisons (a field watch's conditions are behind three, every tick).
            c = self.ref("n", node.decorated)
            out.append(f"{pad}s = {c}.status")
            out.append(f"{pad}if s is SUCCESS:")
            out.append(f"{pad}    {n}.feedback_message = 'success -> failure'")
            out.append(f"{pad}    s = FAILURE")
            out.append(f"{pad}elif s is FAILURE:")
            out.append(f"{pad}    {n}.feedback_message = 'failure -> success'")
            out.append(f"{pad}    s = SUCCESS")
            out.append(f"{pad}else:")
            out.append(f"{pad}    {n}.feedback_message = {c}.feedback_message")
        else:
            out.append(f"{pad}s = {self.ref('u', fast_decorator_update(node) or node.update)}()")
        out.append(f"{pad}if s.__class__ is not Status:")
        out.append(f"{pad}    s = _checked({n}, s)")
        out.append(f"{pad}if s is not RUNNING:")
        if self.plain_decorator_stop(node):
            # Decorator.stop(s): RunningIsSuccess stops its running child this way every tick.
            self.decorator_stop(node, "s", out, ind + 1, INLINE_RESETS)
        else:
            out.append(f"{pad}    {self.ref('st', self.c.stop_of(node))}(s)")
        out.append(f"{pad}{n}.status = s")

    def parallel(self, node: composites.Parallel, out: list[str], ind: int) -> None:
        """Parallel.tick() (``ticks.Compiled.parallel``) for SuccessOnAll and SuccessOnOne, children inlined."""
        pad = "    " * ind
        n = self.ref("n", node)
        children = node.children
        out.append(f"{pad}if {n}.status is not RUNNING:")
        self.resets(children, out, ind + 1)
        out.append(f"{pad}    {n}.current_child = None")
        self.initialise(node, out, pad + "    ")
        if not children:
            out.append(f"{pad}{n}.current_child = None")
            out.append(f"{pad}{self.ref('st', self.c.stop_of(node))}(SUCCESS)")
            out.append(f"{pad}s = {n}.status")
            return
        synchronise = node.policy.synchronise
        for child in children:
            if synchronise:  # a child that succeeded waits for the others (the policy's synchronise)
                out.append(f"{pad}if {self.ref('n', child)}.status is not SUCCESS:")
                self.tick(child, out, ind + 1)
            else:
                self.tick(child, out, ind)
        names = [self.ref("n", c) for c in children]
        out.append(f"{pad}{n}.current_child = {names[-1]}")
        for i, c in enumerate(names):
            out.append(f"{pad}{'if' if i == 0 else 'elif'} {c}.status is FAILURE:")
            out.append(f"{pad}    {n}.current_child = {c}")
            out.append(f"{pad}    s = FAILURE")
        if type(node.policy) is ParallelPolicy.SuccessOnAll:
            out.append(f"{pad}elif {' and '.join(f'{c}.status is SUCCESS' for c in names)}:")
            out.append(f"{pad}    s = SUCCESS")
        else:  # SuccessOnOne: the last child that succeeded
            for c in reversed(names):
                out.append(f"{pad}elif {c}.status is SUCCESS:")
                out.append(f"{pad}    {n}.current_child = {c}")
                out.append(f"{pad}    s = SUCCESS")
        out.append(f"{pad}else:")
        out.append(f"{pad}    s = RUNNING")
        out.append(f"{pad}if s is not RUNNING:")
        out.append(f"{pad}    {self.ref('st', self.c.stop_of(node))}(s)")
        out.append(f"{pad}{n}.status = s")

    def plain_decorator_stop(self, node: behaviour.Behaviour) -> bool:
        return "stop" not in vars(node) and KNOWN_STOPS.get(type(node).stop) == "decorator_stop"

    def decorator_stop(self, node: decorators.Decorator, status: str, out: list[str], ind: int, budget: int) -> None:
        """``ticks.decorator_stop`` written out: terminate, the child's reset where py_trees resets it."""
        pad = "    " * ind
        n = self.ref("n", node)
        child = node.decorated
        c = self.ref("n", child)
        terminate = fast_terminate(node) or own_method(node, "terminate")
        if terminate is not None:
            out.append(f"{pad}{self.ref('te', terminate)}({status})")
        if status == "INVALID":
            self.reset(child, out, ind, budget)
        else:
            out.append(f"{pad}if {status} is INVALID:")
            self.reset(child, out, ind + 1, budget)
        out.append(f"{pad}if {c}.status is RUNNING:")
        self.reset(child, out, ind + 1, budget)
        out.append(f"{pad}{n}.status = {status}")

    def sequence(self, node: composites.Sequence, out: list[str], ind: int) -> None:
        pad = "    " * ind
        n = self.ref("n", node)
        children = node.children
        first = self.ref("n", children[0]) if children else "None"
        out.append(f"{pad}if {n}.status is not RUNNING:")
        out.append(f"{pad}    {n}.current_child = {first}")
        self.resets(children, out, ind + 1)
        self.initialise(node, out, pad + "    ")
        out.append(f"{pad}else:")
        out.append(f"{pad}    {n}.current_child = {first}")
        if not children:
            out.append(f"{pad}{n}.current_child = None")
            self.end(node, "SUCCESS", out, pad)
            return
        self.sequence_from(node, 0, out, ind)

    def sequence_from(self, node: composites.Sequence, i: int, out: list[str], ind: int) -> None:
        pad = "    " * ind
        if ind > MAX_DEPTH:  # the rest of a long sequence: a function of its own
            self.rest(lambda lines, at: self.sequence_from(node, i, lines, at), out, pad)
            return
        n = self.ref("n", node)
        children = node.children
        self.tick(children[i], out, ind)
        out.append(f"{pad}if s is SUCCESS:")
        if i + 1 < len(children):
            out.append(f"{pad}    {n}.current_child = {self.ref('n', children[i + 1])}")
            self.sequence_from(node, i + 1, out, ind + 1)
        else:
            self.end(node, "SUCCESS", out, pad + "    ")
        out.append(f"{pad}else:")
        self.later(node, i + 1, out, ind + 1)
        out.append(f"{pad}    if s is not RUNNING:")
        self.end(node, "s", out, pad + "        ")
        out.append(f"{pad}    else:")
        out.append(f"{pad}        {n}.status = s")

    def selector(self, node: composites.Selector, out: list[str], ind: int) -> None:
        pad = "    " * ind
        n = self.ref("n", node)
        children = node.children
        first = self.ref("n", children[0]) if children else "None"
        out.append(f"{pad}if {n}.status is not RUNNING:")
        out.append(f"{pad}    {n}.current_child = {first}")
        self.initialise(node, out, pad + "    ")
        if not children:
            out.append(f"{pad}{n}.current_child = None")
            self.end(node, "FAILURE", out, pad)
            return
        previous = f"p_{n}"
        out.append(f"{pad}{previous} = {n}.current_child")
        self.selector_from(node, 0, previous, out, ind)

    def selector_from(self, node: composites.Selector, i: int, previous: str, out: list[str], ind: int) -> None:
        pad = "    " * ind
        if ind > MAX_DEPTH:
            self.rest(lambda lines, at: self.selector_from(node, i, previous, lines, at), out, pad, previous)
            return
        n = self.ref("n", node)
        children = node.children
        child = self.ref("n", children[i])
        self.tick(children[i], out, ind)
        out.append(f"{pad}if s is RUNNING or s is SUCCESS:")
        out.append(f"{pad}    {n}.current_child = {child}")
        if i + 1 < len(children):
            out.append(f"{pad}    if {previous} is None or {previous} is not {child}:")
            self.later(node, i + 1, out, ind + 2)
        out.append(f"{pad}    if s is SUCCESS:")
        self.end(node, "SUCCESS", out, pad + "        ")
        out.append(f"{pad}    else:")
        out.append(f"{pad}        {n}.status = s")
        out.append(f"{pad}else:")
        if i + 1 < len(children):
            self.selector_from(node, i + 1, previous, out, ind + 1)
        else:
            self.end(node, "FAILURE", out, pad + "    ")
            out.append(f"{pad}    {n}.current_child = {self.ref('n', children[-1])}")

    # -- the stop cascade ---------------------------------------------------------------------

    def resets(self, children: list[behaviour.Behaviour], out: list[str], ind: int, budget: int = INLINE_RESETS) -> None:
        """``if child.status is not INVALID: child.stop(INVALID)`` for each child, inlined where pure."""
        pad = "    " * ind
        if not children:
            out.append(f"{pad}pass")
            return
        for child in children:
            c = self.ref("n", child)
            out.append(f"{pad}if {c}.status is not INVALID:")
            self.reset(child, out, ind + 1, budget)

    def later(self, node: composites.Composite, start: int, out: list[str], ind: int) -> None:
        """Reset the children from ``start`` on: written out when few, a loop over their stops when many."""
        children = node.children
        if len(children) - start <= INLINE_SIBLINGS:
            # Later siblings are usually INVALID already: a check each, their cascades in functions.
            self.resets(children[start:], out, ind, budget=0)
            return
        pad = "    " * ind
        pairs = self.pairs.get(id(node))
        if pairs is None:
            pairs = self.pairs[id(node)] = self.ref(
                "r", [(c, None if id(c) in self.c.plain else self.c.stop_of(c)) for c in children])
        out.append(f"{pad}for j in range({start}, {len(children)}):")
        out.append(f"{pad}    c, cs = {pairs}[j]")
        out.append(f"{pad}    if c.status is not INVALID:")
        out.append(f"{pad}        if cs is None:")
        out.append(f"{pad}            c.status = INVALID")
        out.append(f"{pad}        else:")
        out.append(f"{pad}            cs(INVALID)")

    def reset(self, node: behaviour.Behaviour, out: list[str], ind: int, budget: int) -> None:
        pad = "    " * ind
        n = self.ref("n", node)
        if id(node) in self.c.plain:
            out.append(f"{pad}{n}.status = INVALID")
        elif budget > 0 and ind <= MAX_DEPTH and self.plain_decorator_stop(node):
            self.decorator_stop(node, "INVALID", out, ind, budget - 1)
        elif not self.pure(node):
            out.append(f"{pad}{self.ref('st', self.c.stop_of(node))}(INVALID)")
        elif budget <= 0 or ind > MAX_DEPTH:
            out.append(f"{pad}{self.reset_function(node)}()")
        else:
            self.reset_body(node, out, ind, budget - 1)

    def reset_body(self, node: behaviour.Behaviour, out: list[str], ind: int, budget: int) -> None:
        # Composite.stop(INVALID) with nothing to call: children first, as py_trees does.
        pad = "    " * ind
        n = self.ref("n", node)
        out.append(f"{pad}{n}.current_child = None")
        for child in node.children:
            c = self.ref("n", child)
            out.append(f"{pad}if {c}.status is not INVALID:")
            self.reset(child, out, ind + 1, budget)
        out.append(f"{pad}{n}.status = INVALID")


def generate(compiled: Compiled, root: behaviour.Behaviour) -> tuple[Callable[[], Status], list[str]]:
    """A generated tick function for ``root`` (and its source, for reading), over ``compiled``'s closures."""
    gen = _Gen(compiled)
    if gen.kind(root) is None:
        return compiled.ticks[id(root)], []
    name = gen.tick_function(root)
    return gen.env[name], gen.sources
