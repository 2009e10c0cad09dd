"""What the monitor process needs to know of a tree's shape: plain data, made once per tree, never per tick.

The snapshots a tick publishes give one status byte per node in pre-order
(:func:`rowpilot.app.monitor.publish.preorder`); a :class:`TreeViews` says
what those nodes are: the web page's tree (its node ids *are* the pre-order
indices) and Groot2's XML with, per ``_uid``, the pre-order index it shows.
They are made where the tree was built: in the control process at start,
in the reload process for a reloaded tree (its build has the same shape as
the control process's, node for node), so a hot reload costs the tick no
export.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the monitor process unpickles TreeViews without py_trees; the builders import it
    import py_trees


@dataclass
class TreeViews:
    """A tree's shape for the pages and for Groot2 (picklable)."""

    web_tree: dict[str, Any]  # nested {id, name, kind, children}: id = pre-order index
    node_count: int
    groot_xml: str = ""
    groot_uids: list[tuple[int, int]] = field(default_factory=list)  # (uid, pre-order index), in the export's order
    groot_main: str = ""
    groot_instances: dict[str, list[str]] = field(default_factory=dict)  # subtree instance -> keys
    #: The running mission's keys (trees/mission_keys.py): {"states": [...], "used": [...], "noisy": [...]},
    #: which the page's states line and values table and Groot2's main blackboard show.
    keys: dict[str, list[str]] = field(default_factory=lambda: {"states": [], "used": [], "noisy": []})


def tree_json(root: py_trees.behaviour.Behaviour) -> dict[str, Any]:
    """The tree as nested dicts, each node's ``id`` its pre-order index."""
    import py_trees

    counter = [0]

    def node(n: py_trees.behaviour.Behaviour) -> dict[str, Any]:
        ident = counter[0]
        counter[0] += 1
        origin = getattr(n, "rowpilot_leaf", None)
        kind = origin.type if origin is not None else type(n).__name__
        if isinstance(n, (py_trees.composites.Sequence, py_trees.composites.Selector)) and not n.memory:
            kind += " (reactive)"
        out: dict[str, Any] = {"id": ident, "name": n.name, "kind": kind}
        if getattr(n, "rowpilot_subtrees", None):
            out["subtree"] = n.rowpilot_subtrees[-1].id
        if n.children:
            out["children"] = [node(c) for c in n.children]
        return out

    return node(root)


def tree_views(loaded: Any, groot: bool = True) -> TreeViews:
    """The views of a loaded tree (``groot``: with its BehaviorTree.CPP export, a few ms for the field mission)."""
    from rowpilot.app.monitor.publish import preorder

    nodes = preorder(loaded.root)
    views = TreeViews(tree_json(loaded.root), len(nodes), keys=loaded.mission_keys().to_json())
    if groot:
        from rowpilot.trees.btcpp import export

        exported = export(loaded, metadata=True)
        index = {id(n): i for i, n in enumerate(nodes)}
        views.groot_xml = exported.xml
        views.groot_uids = [(uid, index[id(node)]) for uid, node in exported.nodes.items() if id(node) in index]
        views.groot_main = exported.main_tree
        views.groot_instances = {name: sorted(keys) for name, keys in exported.instances.items()}
    return views
