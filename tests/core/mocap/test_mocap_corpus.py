"""The corpus: deterministic builds, file round trip, mirrored copies, splits and labels."""
import numpy as np
import pytest

from core.body.forward_kinematics import forward_kinematics
from core.body.model import BodyModel
from core.body.skeleton import BODY_MIRROR_PERMUTATION
from core.errors import InputError
from core.mocap.corpus import (MOTION_LABELS, STYLES, ClipFile, Corpus, assign_splits, build_corpus,
                               load_or_build_corpus, mirrored_record, process_clip)
from core.mocap.labels import LABEL_INDEX, mirror_labels


@pytest.fixture(scope="module")
def body():
    return BodyModel.load()


@pytest.fixture(scope="module")
def small_corpus(mocap_dir):
    return build_corpus(mocap_dir, limit=2, progress=False)


def test_small_build_is_deterministic_and_round_trips(mocap_dir, small_corpus, tmp_path):
    again = build_corpus(mocap_dir, limit=2, progress=False)
    assert small_corpus.info["fingerprint"] == again.info["fingerprint"]
    assert [c.name for c in small_corpus.clips] == [c.name for c in again.clips]
    path = small_corpus.save(tmp_path / "corpus.npz")
    loaded = Corpus.load(path)
    assert [c.name for c in loaded.clips] == [c.name for c in small_corpus.clips]
    for a, b in zip(loaded.clips, small_corpus.clips):
        np.testing.assert_allclose(a.joints, b.joints, atol=1e-5)
        np.testing.assert_array_equal(a.labels, b.labels)
        assert (a.split, a.style, a.source, a.mirrored, a.fps) == (b.split, b.style, b.source, b.mirrored, b.fps)
        assert a.joints.shape == (a.n_frames, 22, 3) and a.pose_body.shape == (a.n_frames, 63)
        assert a.style in STYLES and a.labels.max() < len(MOTION_LABELS)
    # load_or_build_corpus takes the cached file as it is.
    assert load_or_build_corpus(mocap_dir, path).info["fingerprint"] == small_corpus.info["fingerprint"]


def test_mirrored_copies_follow_their_original(small_corpus):
    by_name = {c.name: c for c in small_corpus.clips}
    originals = [c for c in small_corpus.clips if not c.mirrored]
    assert len(originals) * 2 == len(small_corpus.clips)
    for clip in originals:
        twin = by_name[clip.name + "_mirror"]
        assert twin.mirrored and twin.split == clip.split and twin.n_frames == clip.n_frames
        # The mirrored pelvis path is the original's with x negated.
        np.testing.assert_allclose(twin.joints[:, 0] * [-1, 1, 1], clip.joints[:, 0], atol=1e-6)
    assert {c.split for c in small_corpus.clips} <= {"train", "val"}
    assert len(small_corpus.split("train")) + len(small_corpus.split("val")) == len(small_corpus.clips)


def test_mirroring_is_an_involution(mocap_dir, body):
    item = ClipFile(mocap_dir / "cmu" / "walk" / "07_02.bvh", "cmu", "cmu_walk", "walk", "none", False)
    record, reason = process_clip(item, body, np.zeros(10))
    assert reason is None
    twice = mirrored_record(mirrored_record(record, body), body)
    for key in ("root_orient", "pose_body", "trans", "joints"):
        np.testing.assert_allclose(twice[key], record[key], atol=1e-9)
    np.testing.assert_array_equal(twice["labels"], record["labels"])
    turns = np.array([LABEL_INDEX["turn_left"], LABEL_INDEX["walk"], LABEL_INDEX["turn_right"]])
    assert mirror_labels(turns).tolist() == [LABEL_INDEX["turn_right"], LABEL_INDEX["walk"], LABEL_INDEX["turn_left"]]
    # Mirrored parameters give the mirrored body, up to the left/right asymmetry of the SMPL-X
    # rest skeleton (the elbows differ by 3 cm in height), which moves limb ends by a few cm.
    once = mirrored_record(record, body)
    joints = forward_kinematics(body, once["root_orient"], once["pose_body"], once["trans"]).positions
    expected = record["joints"][:, BODY_MIRROR_PERMUTATION] * [-1, 1, 1]
    assert np.abs(joints - expected).max() < 0.05
    assert np.abs(joints - expected)[:, 0].max() < 1e-6


def test_sit_clip_labels_follow_the_pelvis(mocap_dir, body):
    item = ClipFile(mocap_dir / "cmu" / "interaction" / "75_17.bvh", "cmu", "cmu_interaction", None, "none", True)
    record, reason = process_clip(item, body, np.zeros(10))
    assert reason is None
    labels, pelvis_z = record["labels"], record["joints"][:, 0, 2]
    names = [MOTION_LABELS[i] for i in labels]
    order = [n for i, n in enumerate(names) if i == 0 or n != names[i - 1]]
    sit = order.index("sit_down")
    assert order[sit: sit + 3] == ["sit_down", "seated", "stand_up"], order
    seated = labels == LABEL_INDEX["seated"]
    standing = np.isin(labels, [LABEL_INDEX["idle"], LABEL_INDEX["walk"]])
    assert seated.sum() / 30 > 1.5                       # the clip sits for seconds
    assert pelvis_z[standing].mean() - pelvis_z[seated].mean() > 0.3
    assert 0.3 < pelvis_z[seated].mean() < 0.6           # pelvis at a chair's seat height


def test_split_is_fixed_by_seed_and_stratified():
    records = [{"name": f"b{i}", "group": "bandai"} for i in range(30)] + \
              [{"name": f"c{i}", "group": "cmu_interaction"} for i in range(7)]
    a, b = assign_splits(records), assign_splits(list(reversed(records)))
    assert a == b
    assert sum(v == "val" for k, v in a.items() if k.startswith("b")) == 3
    assert sum(v == "val" for k, v in a.items() if k.startswith("c")) == 1
    assert assign_splits(records, seed=1) != a


def test_broken_corpus_file_is_an_input_error(tmp_path):
    bad = tmp_path / "corpus.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(InputError, match="corpus.npz"):
        Corpus.load(bad)


def test_perch_on_a_high_stool_is_seated(mocap_dir, body):
    # 141_17: the pelvis barely drops (higher than standing on the stool); the feet leave the floor.
    item = ClipFile(mocap_dir / "cmu" / "interaction" / "141_17.bvh", "cmu", "cmu_interaction", None, "none", True)
    record, reason = process_clip(item, body, np.zeros(10))
    assert reason is None
    names = [MOTION_LABELS[i] for i in record["labels"]]
    order = [n for i, n in enumerate(names) if i == 0 or n != names[i - 1]]
    sit = order.index("sit_down")
    assert order[sit: sit + 3] == ["sit_down", "seated", "stand_up"], order
    assert names.count("seated") / 30 > 3.0
    assert "lying" not in names and "get_up" not in names
