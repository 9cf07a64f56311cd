"""Shared fixtures for every test suite."""
import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
MOCAP_DIR = Path(os.environ.get("DIMOS_MOCAP", REPO_ROOT.parent / "shared" / "mocap"))


@pytest.fixture(scope="session")
def mocap_dir() -> Path:
    """The real mocap folder; tests that need it skip where it is absent (a user's machine)."""
    if not (MOCAP_DIR / "bandai").is_dir() or not (MOCAP_DIR / "cmu").is_dir():
        pytest.skip(f"mocap folder not found at {MOCAP_DIR} (set DIMOS_MOCAP to run these tests)")
    return MOCAP_DIR


@pytest.fixture(autouse=True, scope="session")
def _isolated_cache(tmp_path_factory):
    """Keep navmesh/SDF caches of a test run out of the user's cache folder."""
    if "DIMOS_CACHE" not in os.environ:
        os.environ["DIMOS_CACHE"] = str(tmp_path_factory.mktemp("dimos-cache"))
    yield
