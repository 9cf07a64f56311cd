"""Where the add-on lives and what it is called, whether it runs as an installed extension
(package bl_ext.<repo>.dimos_director) or from a checkout loaded by the headless script."""
from pathlib import Path

# The extension's root package (the folder with blender_manifest.toml): preferences and
# extension_path_user are keyed by it.
ADDON_ID = __package__.rpartition(".")[0] or __package__
EXTENSION_ROOT = Path(__file__).resolve().parent.parent
MARKER_COLLECTION = "DIMOS Goals"
PREVIEW_COLLECTION = "DIMOS Plan Preview"
# Objects the add-on creates carry this custom property, so export can leave them out.
ROLE_KEY = "dimos_role"
