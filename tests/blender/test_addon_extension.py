"""The extension package: built with Blender's build command, installed from the zip,
enabled, disabled and enabled again without leftovers."""
import sys
import zipfile

import addon_utils
import bpy

from conftest import ADDON_MODULE


def test_zip_holds_the_addon_and_core_but_no_environments_or_tests(extension_zip):
    names = zipfile.ZipFile(extension_zip).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names
    assert "blender_addon/jobs.py" in names and "core/jobs/worker.py" in names
    assert "core/scene/export_format.py" in names and "requirements/core.lock" in names
    for prefix in (".venv", "tests/", "benchmarks/", "docs/", ".git/", "scripts/"):
        assert not any(n.startswith(prefix) for n in names), prefix
    assert not any("__pycache__" in n for n in names)


def test_installed_extension_registers_its_parts(addon):
    assert hasattr(bpy.types.Scene, "dimos")
    for op in ("click_goals", "step_add", "plan", "generate", "runtime_setup", "runtime_check", "job_cancel"):
        assert hasattr(bpy.ops.dimos, op), op
    assert addon.blender_addon.commands._cli_handle is not None
    assert addon.blender_addon.addon_paths.ADDON_ID == ADDON_MODULE


def _addon_classes():
    """Every Blender class the add-on's modules define (operators, panels, property groups...)."""
    found = []
    for name, module in list(sys.modules.items()):
        if name.startswith(ADDON_MODULE + ".blender_addon") and module is not None:
            for value in vars(module).values():
                if isinstance(value, type) and issubclass(value, bpy.types.bpy_struct) \
                        and value.__module__ == name:
                    found.append(value)
    return found


def _registered_state():
    classes = _addon_classes()
    assert len(classes) >= 20
    registered = [c.is_registered for c in classes]
    return {
        "scene_prop": hasattr(bpy.types.Scene, "dimos"),
        "classes": "all" if all(registered) else ("none" if not any(registered) else "some"),
        "status": any(getattr(f, "__module__", "").startswith(ADDON_MODULE)
                      for f in getattr(bpy.types.STATUSBAR_HT_header.draw, "_draw_funcs", [])),
        "core_alias": "core" in sys.modules,
    }


def test_disable_removes_everything_and_reenable_restores_it(addon, room):
    jobs = addon.blender_addon.jobs
    commands = addon.blender_addon.commands
    before_handlers = {name: len(getattr(bpy.app.handlers, name)) for name in ("depsgraph_update_post", "load_post")}
    assert _registered_state() == {"scene_prop": True, "classes": "all", "status": True, "core_alias": True}
    addon_utils.disable(ADDON_MODULE, default_set=True)
    try:
        assert _registered_state() == {"scene_prop": False, "classes": "none", "status": False,
                                       "core_alias": False}
        assert not any(c.is_registered for c in _addon_classes())
        assert bpy.context.preferences.addons.get(ADDON_MODULE) is None
        assert not bpy.app.timers.is_registered(jobs._timer)
        assert commands._cli_handle is None
        assert jobs.JOBS == []
        for name, count in before_handlers.items():
            assert len(getattr(bpy.app.handlers, name)) == count
    finally:
        addon_utils.enable(ADDON_MODULE, default_set=True)
    assert ADDON_MODULE in bpy.context.preferences.addons
    assert _registered_state() == {"scene_prop": True, "classes": "all", "status": True, "core_alias": True}
    # A second cycle must behave the same (nothing registered twice, nothing left behind).
    addon_utils.disable(ADDON_MODULE, default_set=True)
    addon_utils.enable(ADDON_MODULE, default_set=True)
    assert _registered_state()["scene_prop"]

