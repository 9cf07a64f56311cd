"""The contact sheet command renders a real clip and refuses unknown ones."""
from PIL import Image

from core.mocap.contact_sheet import main


def test_contact_sheet_png_of_a_sit_clip(mocap_dir, tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert main(["75_17", "--mocap", str(mocap_dir), "--out", str(out), "--frames", "3"]) == 0
    with Image.open(out) as image:
        assert image.format == "PNG" and image.width > image.height > 200


def test_unknown_clip_and_format_are_clear_errors(mocap_dir, tmp_path, capsys):
    assert main(["no_such_clip", "--mocap", str(mocap_dir), "--out", str(tmp_path / "x.png")]) == 2
    assert "no_such_clip" in capsys.readouterr().err
    assert main(["75_17", "--mocap", str(mocap_dir), "--out", str(tmp_path / "x.jpg")]) == 2
    assert ".png or .gif" in capsys.readouterr().err
