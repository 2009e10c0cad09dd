"""Per-class tick and stop functions for py_trees' composites, decorators and leaves.

Each function here is the stock method of a py_trees class written out as a
plain closure over one node: the same statements in the same order, on the
same ``Behaviour`` object (``status``, ``current_child``, ``feedback_message``;
``initialise``, ``update`` and ``terminate`` called exactly where py_trees
calls them), minus what only costs time:

- no generator: a tick is a call that returns the node's new status;
- no ``logger.debug(f"...")``: the engine ticks with stock py_trees whenever
  py_trees' logging level is DEBUG, so the messages appear exactly when they would;
- no ``self.iterator = self.tick()`` in ``stop()``: a fresh, unstarted
  generator nothing in py_trees reads;
- ``initialise`` / ``terminate`` not called where the class keeps
  ``Behaviour``'s empty ones (nothing to observe);
- ``new_status not in list(Status)`` checked without building a list.

Which function a node gets is chosen by the class's *own* ``tick`` and
``stop`` methods, not by ``isinstance``: a class that overrides ``tick`` (a
user's custom composite, say) is ticked by its own ``tick()`` generator, a
documented fallback that keeps its semantics exactly (it drives its children
through their stock generators, as py_trees would). A class that overrides
only ``stop`` gets the fast tick and its own ``stop``; one that overrides
``update``, ``initialise`` or ``terminate`` gets the fast tick calling them.
"""

from __future__ import annotations

from typing import Any, Callable

from py_trees import behaviour, composites, decorators
from py_trees.common import ParallelPolicy, Status

from rowpilot.engine.bound import fast_update

__all__ = ["Compiled", "compile_node", "KNOWN_TICKS"]

Tick = Callable[[], Status]
Stop = Callable[[Status], None]
Hook = Callable[[behaviour.Behaviour], None]

RUNNING, SUCCESS, FAILURE, INVALID = Status.RUNNING, Status.SUCCESS, Status.FAILURE, Status.INVALID
_VALID = tuple(Status)
_Behaviour = behaviour.Behaviour


def _noop(*_: Any) -> None:
    return None


def own_method(node: behaviour.Behaviour, name: str) -> Callable[..., Any] | None:
    """The node's bound method, or None where it is Behaviour's empty one."""
    if name not in vars(node) and getattr(type(node), name) is getattr(_Behaviour, name):
        return None
    return getattr(node, name)


def checked_status(node: behaviour.Behaviour, status: Any) -> Status:
    # Behaviour.tick(): a non-Status return is logged and becomes INVALID.
    if status.__class__ is Status or status in _VALID:
        return status
    node.logger.error(f"A behaviour returned an invalid status, setting to INVALID [{status}][{node.name}]")
    return INVALID


def _behaviour_tick(node: behaviour.Behaviour, initialise: Callable[[], None] | None,
                    update: Callable[[], Any], stop: Stop) -> Tick:
    """Behaviour.tick(): initialise unless RUNNING, update, check the status, stop unless RUNNING."""

    def tick() -> Status:
        if node.status is not RUNNING and initialise is not None:
            initialise()
        status = update()
        if status.__class__ is not Status:
            status = checked_status(node, status)
        if status is not RUNNING:
            stop(status)
        node.status = status
        return status

    return tick


class Compiled:
    """The tick and stop functions of every node under a root, for one hook (or none)."""

    def __init__(self, root: behaviour.Behaviour, hook: Hook | None = None) -> None:
        self.hook = hook
        self.stops: dict[int, Stop] = {}
        self.ticks: dict[int, Tick] = {}
        self.fallbacks: list[behaviour.Behaviour] = []
        self.plain: set[int] = set()  # nodes whose stop() only sets the status
        self.tick = self.compile(root)

    # -- dispatch ------------------------------------------------------------------------

    def compile(self, node: behaviour.Behaviour) -> Tick:
        kind = KNOWN_TICKS.get(type(node).tick) if "tick" not in vars(node) else None
        if kind is None:
            tick = self.fallback(node)
        else:
            for child in node.children:
                self.compile(child)
            tick = getattr(self, kind)(node)
        self.ticks[id(node)] = tick
        return tick

    def stop_of(self, node: behaviour.Behaviour) -> Stop:
        """The node's stop: a fast function where its class keeps py_trees' own ``stop``."""
        try:
            return self.stops[id(node)]
        except KeyError:
            pass
        kind = KNOWN_STOPS.get(type(node).stop) if "stop" not in vars(node) else None
        stop = getattr(self, kind)(node) if kind is not None else node.stop
        self.stops[id(node)] = stop
        return stop

    def finish(self, node: behaviour.Behaviour, tick: Tick) -> Tick:
        """Wrap a tick so the hook (the tree's visitors) sees the node when py_trees would yield it."""
        hook = self.hook
        if hook is None:
            return tick

        def visited() -> Status:
            status = tick()
            hook(node)
            return status

        return visited

    # -- fallback --------------------------------------------------------------------------

    def fallback(self, node: behaviour.Behaviour) -> Tick:
        """Stock ``tick()`` for a class the engine does not know (every node it yields is visited)."""
        self.fallbacks.append(node)
        hook = self.hook
        if hook is None:

            def tick() -> Status:
                for _ in node.tick():
                    pass
                return node.status
        else:

            def tick() -> Status:
                for yielded in node.tick():
                    hook(yielded)
                return node.status

        return tick

    # -- stops -------------------------------------------------------------------------------

    def leaf_stop(self, node: behaviour.Behaviour) -> Stop:
        terminate = fast_terminate(node) or own_method(node, "terminate")
        if terminate is None:

            def stop(new_status: Status) -> None:
                node.status = new_status

            self.plain.add(id(node))
            return stop

        def stop(new_status: Status) -> None:
            terminate(new_status)
            node.status = new_status

        return stop

    def resets(self, node: behaviour.Behaviour) -> list[tuple[behaviour.Behaviour, Stop | None]]:
        """Each child with its stop, or None where stopping it only sets its status (inlined)."""
        out = []
        for child in node.children:
            stop = self.stop_of(child)
            out.append((child, None if id(child) in self.plain else stop))
        return out

    def composite_stop(self, node: composites.Composite) -> Stop:
        terminate = own_method(node, "terminate") or _noop
        resets = self.resets(node)

        def stop(new_status: Status = INVALID) -> None:
            if new_status is INVALID:
                node.current_child = None
                for child, child_stop in resets:
                    if child.status is not INVALID:
                        if child_stop is None:
                            child.status = INVALID
                        else:
                            child_stop(INVALID)
            terminate(new_status)
            node.status = new_status

        return stop

    def parallel_stop(self, node: composites.Parallel) -> Stop:
        pairs = [(child, self.stop_of(child)) for child in node.children]
        composite = self.composite_stop(node)

        def stop(new_status: Status = INVALID) -> None:
            for child, child_stop in pairs:
                if child.status is RUNNING:
                    child_stop(INVALID)
            composite(new_status)

        return stop

    def decorator_stop(self, node: decorators.Decorator) -> Stop:
        terminate = fast_terminate(node) or own_method(node, "terminate") or _noop
        child = node.decorated
        child_stop = self.stop_of(child)

        def stop(new_status: Status) -> None:
            terminate(new_status)
            if new_status is INVALID:
                child_stop(new_status)
            if child.status is RUNNING:
                child_stop(INVALID)
            node.status = new_status

        return stop

    # -- leaves ------------------------------------------------------------------------------

    def leaf(self, node: behaviour.Behaviour) -> Tick:
        initialise = own_method(node, "initialise")
        update = fast_update(node) or node.update
        stop = self.stop_of(node)
        if initialise is None and id(node) in self.plain:
            # Neither initialise() nor terminate() to call: stop() would only set the status.
            def tick() -> Status:
                status = update()
                if status.__class__ is not Status:
                    status = checked_status(node, status)
                node.status = status
                return status

            return self.finish(node, tick)

        return self.finish(node, _behaviour_tick(node, initialise, update, stop))

    # -- composites --------------------------------------------------------------------------

    def ending(self, node: composites.Composite) -> Stop | None:
        """The composite's stop for SUCCESS/FAILURE, or None where that only sets its status."""
        stop = self.stop_of(node)
        if KNOWN_STOPS.get(type(node).stop) == "composite_stop" and "stop" not in vars(node) \
                and own_method(node, "terminate") is None:
            return None
        return stop

    def sequence(self, node: composites.Sequence) -> Tick:
        initialise = own_method(node, "initialise")
        children = node.children
        end = self.ending(node)
        stop = self.stop_of(node)
        ticks = [self.ticks[id(c)] for c in children]
        resets = self.resets(node)
        n = len(children)
        memory = node.memory
        first = children[0] if children else None
        following = [children[i + 1] if i + 1 < n else None for i in range(n)]

        def tick() -> Status:
            index = 0
            if node.status is not RUNNING:
                node.current_child = first
                for child, child_stop in resets:
                    if child.status is not INVALID:
                        if child_stop is None:
                            child.status = INVALID
                        else:
                            child_stop(INVALID)
                if initialise is not None:
                    initialise()
            elif memory and node.current_child is not None:
                index = children.index(node.current_child)
            else:
                node.current_child = first
            if not n:
                node.current_child = None
                stop(SUCCESS)
                return node.status
            for i in range(index, n):
                status = ticks[i]()
                if status is not SUCCESS:
                    if not memory:
                        for j in range(i + 1, n):
                            child, child_stop = resets[j]
                            if child.status is not INVALID:
                                if child_stop is None:
                                    child.status = INVALID
                                else:
                                    child_stop(INVALID)
                    if status is not RUNNING and end is not None:
                        end(status)
                        return node.status
                    node.status = status
                    return status
                nxt = following[i]
                if nxt is not None:
                    node.current_child = nxt
            if end is not None:
                end(SUCCESS)
                return node.status
            node.status = SUCCESS
            return SUCCESS

        return self.finish(node, tick)

    def selector(self, node: composites.Selector) -> Tick:
        initialise = own_method(node, "initialise")
        children = node.children
        end = self.ending(node)
        stop = self.stop_of(node)
        ticks = [self.ticks[id(c)] for c in children]
        resets = self.resets(node)
        n = len(children)
        memory = node.memory
        first = children[0] if children else None
        last = children[-1] if children else None

        def tick() -> Status:
            if node.status is not RUNNING:
                node.current_child = first
                if initialise is not None:
                    initialise()
            if not n:
                node.current_child = None
                stop(FAILURE)
                return node.status
            if memory:
                index = children.index(node.current_child)
                for j in range(index):
                    child, child_stop = resets[j]
                    if child.status is not INVALID:
                        if child_stop is None:
                            child.status = INVALID
                        else:
                            child_stop(INVALID)
            else:
                index = 0
            previous = node.current_child
            for i in range(index, n):
                status = ticks[i]()
                if status is RUNNING or status is SUCCESS:
                    child = children[i]
                    node.current_child = child
                    if previous is None or previous is not child:
                        for j in range(i + 1, n):
                            later, later_stop = resets[j]
                            if later.status is not INVALID:
                                if later_stop is None:
                                    later.status = INVALID
                                else:
                                    later_stop(INVALID)
                    if status is SUCCESS and end is not None:
                        end(status)
                        return node.status
                    node.status = status
                    return status
            if end is not None:
                end(FAILURE)
            else:
                node.status = FAILURE
            node.current_child = last
            return node.status

        return self.finish(node, tick)

    def parallel(self, node: composites.Parallel) -> Tick:
        initialise = own_method(node, "initialise") or _noop
        children = node.children
        stop = self.stop_of(node)
        pairs = list(zip(children, [self.ticks[id(c)] for c in children], [self.stop_of(c) for c in children]))

        def tick() -> Status:
            policy = node.policy
            if isinstance(policy, ParallelPolicy.SuccessOnSelected):
                node.validate_policy_configuration()
            if node.status is not RUNNING:
                for child, _, child_stop in pairs:
                    if child.status is not INVALID:
                        child_stop(INVALID)
                node.current_child = None
                initialise()
            if not children:
                node.current_child = None
                stop(SUCCESS)
                return node.status
            synchronise = policy.synchronise
            for child, child_tick, _ in pairs:
                if synchronise and child.status is SUCCESS:
                    continue
                child_tick()
            new_status = RUNNING
            node.current_child = children[-1]
            failed = next((c for c in children if c.status is FAILURE), None)
            if failed is not None:
                node.current_child = failed
                new_status = FAILURE
            elif isinstance(policy, ParallelPolicy.SuccessOnAll):
                if all(c.status is SUCCESS for c in children):
                    new_status = SUCCESS
                    node.current_child = children[-1]
            elif isinstance(policy, ParallelPolicy.SuccessOnOne):
                for child in reversed(children):
                    if child.status is SUCCESS:
                        new_status = SUCCESS
                        node.current_child = child
                        break
            elif isinstance(policy, ParallelPolicy.SuccessOnSelected):
                if all(c.status is SUCCESS for c in policy.children):
                    new_status = SUCCESS
                    node.current_child = policy.children[-1]
            else:
                raise RuntimeError(f"this parallel has been configured with an unrecognised policy [{type(policy)}]")
            if new_status is not RUNNING:
                stop(new_status)
            node.status = new_status
            return new_status

        return self.finish(node, tick)

    # -- decorators --------------------------------------------------------------------------

    def _decorated(self, node: decorators.Decorator) -> Tick:
        """Decorator.tick() without the hook: initialise, tick the child, update, stop."""
        initialise = own_method(node, "initialise")
        update = fast_decorator_update(node) or node.update
        child_tick = self.ticks[id(node.decorated)]
        stop = self.stop_of(node)

        def tick() -> Status:
            if node.status is not RUNNING and initialise is not None:
                initialise()
            child_tick()
            status = update()
            if status.__class__ is not Status:
                status = checked_status(node, status)
            if status is not RUNNING:
                stop(status)
            node.status = status
            return status

        return tick

    def decorator(self, node: decorators.Decorator) -> Tick:
        return self.finish(node, self._decorated(node))

    def eternal_guard(self, node: decorators.EternalGuard) -> Tick:
        decorated = self._decorated(node)
        stop = self.stop_of(node)

        def tick() -> Status:
            result = node.condition()
            if isinstance(result, Status):
                result = False if result == FAILURE else True
            elif not isinstance(result, bool):
                error_message = f"conditional check must return 'bool' or 'common.Status' [{type(result)}]"
                node.logger.error(f"The {error_message}")
                raise RuntimeError(error_message)
            if not result:
                stop(FAILURE)
                return node.status
            return decorated()

        return self.finish(node, tick)

    def oneshot(self, node: decorators.OneShot) -> Tick:
        decorated = self._decorated(node)
        # Once final, Behaviour.tick() on the decorator itself: the child is not ticked.
        bounce = _behaviour_tick(node, own_method(node, "initialise"),
                                 fast_decorator_update(node) or node.update, self.stop_of(node))

        def tick() -> Status:
            return bounce() if node.final_status else decorated()

        return self.finish(node, tick)


# -- debug-string-free versions of py_trees methods that format one unconditionally ------------


def _oneshot_update(node: decorators.OneShot) -> Callable[[], Status]:
    def update() -> Status:
        if node.final_status:
            return node.final_status
        return node.decorated.status

    return update


def _oneshot_terminate(node: decorators.OneShot) -> Stop:
    def terminate(new_status: Status) -> None:
        if not node.final_status and new_status in node.policy.value:
            node.feedback_message = "oneshot completed"
            node.final_status = new_status

    return terminate


def _count_update(node: decorators.Count) -> Callable[[], Status]:
    def update() -> Status:
        node.total_tick_count += 1
        if node.decorated.status is RUNNING:
            node.running_count += 1
        return node.decorated.status

    return update


def _count_terminate(node: decorators.Count) -> Stop:
    def terminate(new_status: Status) -> None:
        if new_status == INVALID:
            node.interrupt_count += 1
        elif new_status == SUCCESS:
            node.success_count += 1
        elif new_status == FAILURE:
            node.failure_count += 1
        sft = f"S: {node.success_count}, F: {node.failure_count}, T: {node.total_tick_count}"
        node.feedback_message = f"R: {node.running_count}, {sft}"

    return terminate


def _condition_update(node: decorators.Condition) -> Callable[[], Status]:
    def update() -> Status:
        node.feedback_message = (
            f"'{node.decorated.name}' has status {node.decorated.status}, waiting for {node.succeed_status}"
        )
        if node.decorated.status == node.succeed_status:
            return SUCCESS
        return RUNNING

    return update


_DECORATOR_UPDATES: dict[Any, Callable[[Any], Callable[[], Status]]] = {
    decorators.OneShot.update: _oneshot_update,
    decorators.Count.update: _count_update,
    decorators.Condition.update: _condition_update,
}
_TERMINATES: dict[Any, Callable[[Any], Stop]] = {
    decorators.OneShot.terminate: _oneshot_terminate,
    decorators.Count.terminate: _count_terminate,
}


def fast_decorator_update(node: decorators.Decorator) -> Callable[[], Status] | None:
    if "update" in vars(node):
        return None
    make = _DECORATOR_UPDATES.get(type(node).update)
    return make(node) if make is not None else None


def fast_terminate(node: behaviour.Behaviour) -> Stop | None:
    if "terminate" in vars(node):
        return None
    make = _TERMINATES.get(type(node).terminate)
    return make(node) if make is not None else None


#: The stock ``tick`` methods the engine has functions for (class method -> Compiled method name).
KNOWN_TICKS: dict[Any, str] = {
    behaviour.Behaviour.tick: "leaf",
    composites.Sequence.tick: "sequence",
    composites.Selector.tick: "selector",
    composites.Parallel.tick: "parallel",
    decorators.Decorator.tick: "decorator",
    decorators.EternalGuard.tick: "eternal_guard",
    decorators.OneShot.tick: "oneshot",
}
KNOWN_STOPS: dict[Any, str] = {
    behaviour.Behaviour.stop: "leaf_stop",
    composites.Composite.stop: "composite_stop",
    composites.Sequence.stop: "composite_stop",
    composites.Selector.stop: "composite_stop",
    composites.Parallel.stop: "parallel_stop",
    decorators.Decorator.stop: "decorator_stop",
}


def compile_node(root: behaviour.Behaviour, hook: Hook | None = None) -> Compiled:
    """Compile the tick and stop functions of ``root`` and everything under it."""
    return Compiled(root, hook)
