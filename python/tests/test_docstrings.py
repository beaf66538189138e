"""Every public function and class of the `armkit` package has a docstring that names each of its parameters
(issue 14 item 5): the test walks the package's modules, takes each public name (``__all__``, else the names
without a leading underscore defined in the module), and for functions, classes (their constructor) and the
public methods of classes checks that ``inspect.signature`` is readable and that every parameter appears as
a word in the docstring (``help()`` then shows what each one is)."""

import importlib
import inspect
import pkgutil
import re

import pytest

import armkit

# Modules that import optional dependencies at import time are walked when those import.
OPTIONAL = {"armkit.viewer": "viser", "armkit.viewer.geometry": "trimesh", "armkit.distributed": "ray"}
SKIP_MODULES = {"armkit.__main__"}
# Parameters that need no words: the instance, the class, and catch-alls forwarded elsewhere.
FREE = {"self", "cls", "args", "kwargs", "kw", "_"}


def _modules():
    names = ["armkit"]
    for info in pkgutil.walk_packages(armkit.__path__, "armkit."):
        if info.name in SKIP_MODULES or info.name.split(".")[-1].startswith("_"):
            continue
        names.append(info.name)
    out = []
    for name in names:
        dep = OPTIONAL.get(name)
        if dep is not None and importlib.util.find_spec(dep) is None:
            continue
        out.append(importlib.import_module(name))
    return out


def _public(module):
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n, v in vars(module).items() if not n.startswith("_")
                 and getattr(v, "__module__", None) == module.__name__]
    return [(n, getattr(module, n)) for n in names if hasattr(module, n)]


def _signature(obj):
    try:
        return inspect.signature(obj)
    except (TypeError, ValueError):
        return None


def _missing(doc, sig):
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", doc or ""))
    return [p for p in sig.parameters if p not in FREE and p not in words]


def _items():
    """``(qualified name, object, docstring, signature or None)`` of every public callable."""
    seen, out = set(), []
    for module in _modules():
        for name, obj in _public(module):
            if not callable(obj) or id(obj) in seen or inspect.ismodule(obj):
                continue
            seen.add(id(obj))
            qual = f"{getattr(obj, '__module__', module.__name__)}.{getattr(obj, '__qualname__', name)}"
            if inspect.isclass(obj):
                if issubclass(obj, BaseException):
                    out.append((qual, obj, obj.__doc__, None))
                    continue
                init = obj.__dict__.get("__init__") or obj.__dict__.get("__new__")
                doc = (obj.__doc__ or "") + "\n" + ((init.__doc__ or "") if init is not None else "")
                sig = _signature(obj) if init is not None else None
                out.append((qual, obj, doc if obj.__doc__ else None, sig))
                for mname, meth in vars(obj).items():
                    if mname.startswith("_") or not callable(meth) or isinstance(meth, type):
                        continue
                    fn = getattr(obj, mname)
                    out.append((f"{qual}.{mname}", fn, fn.__doc__, _signature(fn)))
            else:
                out.append((qual, obj, obj.__doc__, _signature(obj)))
    return out


ITEMS = _items()

# Public items that do not yet name every parameter (none: a new omission fails the test).
KNOWN: set = set()  # every public item names its parameters (the list of omissions is empty)


def test_the_walk_finds_the_package():
    names = {q for q, *_ in ITEMS}
    for expected in ("armkit.trajectory.arc", "armkit.trajectory.via_poses", "armkit.plot.plot_log",
                     "armkit.demo.cli.main", "armkit.demo.scene.choose_tip"):
        assert expected in names, expected
    assert len(ITEMS) > 150


def test_every_public_function_and_class_has_a_docstring_naming_its_parameters():
    bad = {}
    for qual, _, doc, sig in ITEMS:
        if not doc or not doc.strip():
            bad[qual] = "no docstring"
        elif sig is not None:
            missing = _missing(doc, sig)
            if missing:
                bad[qual] = "does not name " + ", ".join(missing)
    new = {q: why for q, why in bad.items() if q not in KNOWN}
    assert not new, "\n".join(f"{q}: {why}" for q, why in sorted(new.items()))


@pytest.mark.parametrize("obj", [lambda: armkit.trajectory.arc, lambda: armkit.trajectory.via_poses,
                                 lambda: armkit.trajectory.line], ids=["arc", "via_poses", "line"])
def test_help_shows_the_parameters(obj):
    """``help()`` renders the signature and the docstring: for arc and via_poses the docstring was an
    expression (``"..." + X + "..."``), not a docstring, and help showed nothing."""
    target = obj()
    text = inspect.getdoc(target) or ""
    assert len(text) > 200
    sig = _signature(target)
    assert sig is not None and len(sig.parameters) >= 3
    for p in sig.parameters:
        if p not in FREE:
            assert re.search(rf"\b{p}\b", text), p
