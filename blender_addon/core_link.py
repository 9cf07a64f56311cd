"""Make the extension's own `core` package importable as `core`.

Some core modules (the scene export format) import `core.errors` absolutely, as they do in
the core runtime. Inside Blender the package is `bl_ext.<repo>.dimos_director.core`; aliasing
it (and core.errors, whose exception classes must be the same objects on both paths) lets
those modules load without putting the extension folder on sys.path."""
import importlib
import sys

_ROOT = __package__.rpartition(".")[0]
_ALIASES = ("core", "core.errors")


def _own(name: str):
    return importlib.import_module(f"{_ROOT}.{name}" if _ROOT else name)


def link_core() -> None:
    if not _ROOT:
        return  # running with `core` as a top-level package already
    package, errors = _own("core"), _own("core.errors")
    existing = sys.modules.get("core")
    if existing is not None and existing is not package:
        if getattr(existing, "__file__", None) != package.__file__:
            raise ImportError(f"another add-on already provides a top-level 'core' module "
                              f"({getattr(existing, '__file__', '?')}); DIMOS Director cannot share it")
    sys.modules["core"] = package
    sys.modules["core.errors"] = errors


def unlink_core() -> None:
    if not _ROOT:
        return
    package = sys.modules.get(f"{_ROOT}.core")
    if sys.modules.get("core") is not package:
        return
    for name in [n for n in sys.modules if n == "core" or n.startswith("core.")]:
        del sys.modules[name]
