"""The dataset check on start: checksums in the synthetic manifest, decoding (cached) for real data, the
messages that name the bad files and the fix, and the data module running it before the first batch."""

import json
import os

import pytest
from test_synthia import write_synthia
from test_vkitti import write_vkitti1

from lc_active.data.check import sha256_file
from lc_active.data.datamodule import SceneDataModule
from lc_active.data.synthetic import ensure_synthetic_dataset, main as synthetic_main, regenerate_from_manifest
from lc_active.data.synthia import SynthiaDataset
from lc_active.data.vkitti import VKittiDataset
from lc_active.errors import CorruptDataError, UserError

SPLITS = {"train": {"frames": 3, "seed": 0}, "test": {"frames": 2, "seed": 1}}


@pytest.fixture(autouse=True)
def _private_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("LC_ACTIVE_CACHE", str(tmp_path / "cache"))


def truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


@pytest.fixture
def synthetic(tmp_path):
    root = tmp_path / "synthetic"
    ensure_synthetic_dataset(root, SPLITS, {"scale": 0.25})
    return root


def test_manifest_records_the_checksum_of_every_file_the_reader_reads(synthetic):
    files = json.loads((synthetic / "manifest_train.json").read_text())["files"]
    expected = [f"vkitti_1.3.1_depthgt/train/clone/{i:05d}.png" for i in range(3)] + [
        "vkitti_1.3.1_motgt/train_clone.txt", "vkitti_1.3.1_extrinsicsgt/train_clone.txt"]
    assert sorted(files) == sorted(expected)
    assert all(files[rel] == sha256_file(synthetic / rel) for rel in expected)
    # a dataset that reads the poses checks their file too
    assert VKittiDataset(synthetic, ["train"], ["clone"], scale=0.25, ground_up_axis="z").check_files().hashed == 5


def test_truncated_synthetic_png_is_named_with_the_command_that_regenerates_it(synthetic):
    ds = VKittiDataset(synthetic, ["train"], ["clone"], scale=0.25)
    stats = ds.check_files()
    assert (stats.hashed, stats.decoded) == (4, 0)  # 3 depth PNGs + the label file, all by checksum
    png = synthetic / "vkitti_1.3.1_depthgt/train/clone/00001.png"
    truncate(png)
    with pytest.raises(CorruptDataError) as e:
        ds.check_files()
    manifest = synthetic / "manifest_train.json"
    assert str(e.value) == (
        f"Virtual KITTI data at {synthetic}: 1 of 4 files are missing, corrupt or changed: "
        "vkitti_1.3.1_depthgt/train/clone/00001.png (checksum differs from the manifest). "
        f"Regenerate them with `python -m lc_active.data.synthetic --from-manifest {manifest}`"
    )
    synthetic_main(["--from-manifest", str(manifest)])  # the command the message gives
    assert ds.check_files().hashed == 4  # the generator is deterministic: the same bytes again


def test_regenerate_from_manifest_rewrites_the_same_split(synthetic):
    manifest = synthetic / "manifest_test.json"
    before = json.loads(manifest.read_text())
    (synthetic / "vkitti_1.3.1_motgt/test_clone.txt").write_text("garbage\n")
    regenerate_from_manifest(manifest, progress=False)
    assert json.loads(manifest.read_text()) == before


def test_real_data_is_decoded_once_then_cached_by_size_and_mtime(tmp_path):
    root = tmp_path / "vkitti"
    write_vkitti1(root, frames=3)
    ds = VKittiDataset(root, worlds=["0001"], variations=["clone"])
    assert ds.check_files().decoded == 3
    stats = ds.check_files()
    assert (stats.decoded, stats.cached) == (0, 3)
    png = root / "vkitti_1.3.1_depthgt/0001/clone/00002.png"
    truncate(png)  # a new size (and mtime): decoded again, and found
    with pytest.raises(CorruptDataError) as e:
        ds.check_files()
    msg = str(e.value)
    assert msg.startswith(f"Virtual KITTI data at {root}: 1 of 3 files are missing, corrupt or changed: "
                          "vkitti_1.3.1_depthgt/0001/clone/00002.png (cannot decode image (truncated or corrupt file?)")  # fmt: skip
    assert msg.endswith(f"Re-extract them from vkitti_1.3.1_depthgt.tar (and vkitti_1.3.1_motgt.tar.gz) into {root}, "
                        "or download the archives again")  # fmt: skip
    os.utime(root / "vkitti_1.3.1_depthgt/0001/clone/00000.png", ns=(1, 1))  # changed mtime: decoded again
    with pytest.raises(CorruptDataError):
        ds.check_files()


def test_a_depth_map_of_the_wrong_size_is_reported(tmp_path):
    root = tmp_path / "vkitti"
    write_vkitti1(root, frames=1)
    with pytest.raises(CorruptDataError, match=r"00000.png \(.*1242"):
        VKittiDataset(root, worlds=["0001"], variations=["clone"], scale=0.5).check_files()


def test_synthia_check_reads_labels_too_and_lists_every_bad_file(tmp_path):
    write_synthia(tmp_path)
    ds = SynthiaDataset(tmp_path, "train")
    assert ds.check_files().decoded == 4  # 2 frames with a Car: depth + labels each
    label = next(tmp_path.glob("train/*/*/labels_kitti/000103.txt"))
    label.write_text("Car 0.1 1\n")
    truncate(next(tmp_path.glob("train/*/*/Depth/000101.png")))
    with pytest.raises(CorruptDataError) as e:
        ds.check_files()
    msg = str(e.value)
    assert "2 of 4 files are missing, corrupt or changed" in msg
    assert "Depth/000101.png (cannot decode image" in msg
    assert "labels_kitti/000103.txt (line 1: KITTI label row has 3 columns, expected 15 (or 16 with a score))" in msg
    assert msg.endswith(f"Re-extract them from the SYNTHIA-AL archives into {tmp_path}")


def test_datamodule_checks_before_the_first_batch_and_only_the_stage_splits(synthetic):
    def dm():
        return SceneDataModule(
            train_dataset=lambda: VKittiDataset(synthetic, ["train"], ["clone"], scale=0.25),
            test_dataset=lambda: VKittiDataset(synthetic, ["test"], ["clone"], scale=0.25),
        )

    truncate(synthetic / "vkitti_1.3.1_depthgt/train/clone/00000.png")
    module = dm()
    module.setup("test")  # evaluation reads only the test split
    assert list(module.check_stats) == ["test"]
    with pytest.raises(UserError, match="train/clone/00000.png"):
        dm().setup("fit")  # training checks every configured split, the test split too
    quiet = SceneDataModule(train_dataset=lambda: VKittiDataset(synthetic, ["train"], ["clone"], scale=0.25), check_files=False)
    quiet.setup("fit")
    assert quiet.check_stats == {}


def test_an_interrupted_generation_leaves_no_partial_split(tmp_path, monkeypatch):
    import lc_active.data.synthetic as synthetic

    calls = []

    def interrupt_on_second(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    real = synthetic.write_depth_png_cm
    monkeypatch.setattr(synthetic, "write_depth_png_cm", interrupt_on_second)
    with pytest.raises(KeyboardInterrupt):
        ensure_synthetic_dataset(tmp_path, {"train": {"frames": 3, "seed": 0}}, {"scale": 0.25})
    assert not (tmp_path / "vkitti_1.3.1_depthgt" / "train").exists() and not (tmp_path / "manifest_train.json").exists()
