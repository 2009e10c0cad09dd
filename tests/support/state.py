"""An object's whole state as a dict, for tests that compare two objects attribute by attribute.

``vars()`` for a plain Python object; for a class compiled by mypyc (a native
class has no ``__dict__``) the attributes its classes declare
(``__mypyc_attrs__``), those set, so the same comparison holds in either build.
"""

from __future__ import annotations

from typing import Any


def state(obj: Any) -> dict[str, Any]:
    names: list[str] = []
    for cls in type(obj).__mro__:
        names += [n for n in getattr(cls, "__mypyc_attrs__", ()) if n not in names and n != "__dict__"]
    if not names:
        return dict(vars(obj))
    out = {n: getattr(obj, n) for n in names if hasattr(obj, n)}
    out.update(getattr(obj, "__dict__", {}))
    return out
