"""The style contact sheet: shipped weights asked for several walking styles from one seed,
drawn next to real walks of those styles."""
import pytest
import torch

from core.motion.contact_sheet import write_style_sheet
from core.motion.generator import DEFAULT_WEIGHTS, MotionPrimitiveModel
from tests.core.motion.test_motion_primitive_api import synthetic_clip

pytestmark = pytest.mark.skipif(not DEFAULT_WEIGHTS.is_file(), reason=f"models/{DEFAULT_WEIGHTS.name} is absent")


def test_style_sheet_is_written(tmp_path):
    torch.set_num_threads(1)
    model = MotionPrimitiveModel.load()
    clip = synthetic_clip(frames=200, style="old")
    clip.labels[:] = model.labels.index("walk")
    name = write_style_sheet(model, [clip], tmp_path, "check", seconds=3.0, styles=("old", "happy"))
    assert name == "check_styles.png"
    data = (tmp_path / name).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
