"""Per-node instruction counts under callgrind: each leaf's calls through a C function of its own.

``benchmarks/instructions.py --leaves`` uses this in its child process. The tree's
leaves are Python: under callgrind all of them are ``_PyEval_EvalFrameDefault``, so
its counts cannot tell one leaf from another. Here every function the tick engine
binds for a node (its ``update``, ``initialise``, ``stop``, or the closure ticking a
subtree it does not write out) and the runner's own hooks are wrapped, before the
engine is generated, in a ``Probe``: a callable whose vectorcall goes through the
k-th of many distinct C functions (``probe_<k>``, compiled here with ``-O0`` so none
is folded into another or reduced to a tail jump). Callgrind's inclusive count of
``probe_<k>`` is then what that node's calls cost, everything they call included.

The engine's generated code, the blackboard checks and sets it writes out inline and
the composites' bookkeeping stay outside every probe: they are the tree's tick minus
its probes. A probe adds a vectorcall and an indirect C call a call (a few dozen
instructions, counted outside the probe). Hand-written because no library counts
instructions per Python callable (cProfile and py-spy give time, which the shared
machine's load moves).
"""

from __future__ import annotations

import ctypes  # noqa: F401  (imported so a failed build says so before the run)
import importlib.util
import json
import os
import subprocess
import sysconfig
from typing import Any, Callable

#: Distinct C functions, one per probed callable (the field mission binds a few hundred).
SLOTS = 1024


def _source(slots: int) -> str:
    lines = ['#define PY_SSIZE_T_CLEAN', '#include <Python.h>', '#include <structmember.h>', '',
             'typedef PyObject *(*probe_fn)(PyObject *, PyObject *const *, size_t, PyObject *);']
    for k in range(slots):
        lines.append(f"__attribute__((noinline)) PyObject *probe_{k}(PyObject *f, PyObject *const *a, size_t n, PyObject *kw)"
                     f" {{ PyObject *r = PyObject_Vectorcall(f, a, n, kw); return r; }}")
    lines.append("static probe_fn PROBES[] = {" + ", ".join(f"probe_{k}" for k in range(slots)) + "};")
    lines.append(r'''
typedef struct { PyObject_HEAD vectorcallfunc vc; int k; PyObject *fn; } Probe;

static PyObject *probe_call(PyObject *self, PyObject *const *a, size_t n, PyObject *kw) {
    Probe *p = (Probe *)self;
    return PROBES[p->k](p->fn, a, n, kw);
}

static PyObject *probe_new(PyTypeObject *type, PyObject *args, PyObject *kwds) {
    int k; PyObject *fn;
    if (!PyArg_ParseTuple(args, "iO", &k, &fn)) return NULL;
    if (k < 0 || k >= (int)(sizeof(PROBES) / sizeof(PROBES[0]))) { PyErr_SetString(PyExc_IndexError, "probe slot"); return NULL; }
    Probe *p = (Probe *)type->tp_alloc(type, 0);
    if (p == NULL) return NULL;
    p->vc = probe_call; p->k = k; Py_INCREF(fn); p->fn = fn;
    return (PyObject *)p;
}

static void probe_dealloc(PyObject *self) { Py_XDECREF(((Probe *)self)->fn); Py_TYPE(self)->tp_free(self); }

static PyTypeObject ProbeType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "probe_ext.Probe", .tp_basicsize = sizeof(Probe), .tp_new = probe_new, .tp_dealloc = probe_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_VECTORCALL, .tp_call = PyVectorcall_Call,
    .tp_vectorcall_offset = offsetof(Probe, vc),
};

static struct PyModuleDef mod = { PyModuleDef_HEAD_INIT, "probe_ext", NULL, -1, NULL };

PyMODINIT_FUNC PyInit_probe_ext(void) {
    if (PyType_Ready(&ProbeType) < 0) return NULL;
    PyObject *m = PyModule_Create(&mod);
    if (m == NULL) return NULL;
    Py_INCREF(&ProbeType);
    PyModule_AddObject(m, "Probe", (PyObject *)&ProbeType);
    return m;
}
''')
    return "\n".join(lines)


def build(folder: str) -> Any:
    """Compile the probe extension into ``folder`` and import it."""
    src = os.path.join(folder, "probe_ext.c")
    so = os.path.join(folder, "probe_ext" + sysconfig.get_config_var("EXT_SUFFIX"))
    with open(src, "w") as f:
        f.write(_source(SLOTS))
    subprocess.run(["gcc", "-O0", "-shared", "-fPIC", f"-I{sysconfig.get_paths()['include']}", src, "-o", so],
                   check=True)
    spec = importlib.util.spec_from_file_location("probe_ext", so)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Labels:
    """Hands out probes: slot k wraps one callable, labelled (node, what, the node's id: nodes can share a name)."""

    def __init__(self, ext: Any) -> None:
        self.ext = ext
        self.labels: list[tuple[str, str, int]] = []
        self.by_id: dict[int, Any] = {}

    def wrap(self, fn: Callable[..., Any], node: str, what: str, which: int = 0) -> Any:
        known = self.by_id.get(id(fn))
        if known is not None:
            return known
        k = len(self.labels)
        self.labels.append((node, what, which))
        probe = self.by_id[id(fn)] = self.ext.Probe(k, fn)
        return probe

    def save(self, path: str) -> None:
        with open(path, "w") as f:
            json.dump(self.labels, f)


#: The engine's env prefixes (rowpilot.engine.codegen._Gen.ref) that bind a node's own code.
PROBED = {"u": "update", "i": "initialise", "st": "stop", "t": "tick (a subtree's closure)"}


def instrument_engine(labels: Labels) -> None:
    """Wrap, in engines generated from now on, each node's bound functions in a probe of their own."""
    from rowpilot.engine import codegen

    gen = codegen._Gen  # noqa: SLF001  (a benchmark's instrument, not a caller of the engine)
    tick, ref = gen.tick, gen.ref
    stack: list[Any] = []

    def tick_probed(self: Any, node: Any, out: list[str], ind: int) -> None:
        stack.append(node)
        try:
            tick(self, node, out, ind)
        finally:
            stack.pop()

    def ref_probed(self: Any, prefix: str, obj: Any) -> str:
        if prefix in PROBED and stack and callable(obj):
            node = stack[-1]
            obj = labels.wrap(obj, f"{node.name} ({type(node).__name__})", PROBED[prefix], id(node))
        return ref(self, prefix, obj)

    gen.tick, gen.ref = tick_probed, ref_probed


def instrument_runner(labels: Labels, runner: Any) -> None:
    """Wrap the runner's own per-tick work: its guard's and help keeper's hooks, the after-tick handlers."""
    for owner, name in ((runner.guard, "before_tick"), (runner.guard, "after_tick"),
                        (runner.help_keeper, "before_tick"), (runner.help_keeper, "after_tick")):
        setattr(owner, name, labels.wrap(getattr(owner, name), f"runner: {type(owner).__name__}.{name}", "hook"))
    runner.after_tick[:] = [labels.wrap(h, f"runner: after_tick {type(h).__name__}", "hook") for h in runner.after_tick]
    runner.engine.tick = labels.wrap(runner.engine.tick, "the tree (engine.tick)", "whole")
