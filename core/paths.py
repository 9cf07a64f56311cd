"""Where the project's data lives. Every location can be moved with an environment variable,
so that tests, CI and users on other machines never depend on one layout."""
import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = REPO_ROOT / "models"


def cache_dir() -> Path:
    """Disk cache for navmeshes, SDF grids and the mocap corpus (DIMOS_CACHE to move it)."""
    path = Path(os.environ.get("DIMOS_CACHE", Path.home() / ".cache" / "dimos-director"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def mocap_dir() -> Path:
    """The mocap folder used for training (DIMOS_MOCAP; default ../shared/mocap beside the repo)."""
    return Path(os.environ.get("DIMOS_MOCAP", REPO_ROOT.parent / "shared" / "mocap"))
