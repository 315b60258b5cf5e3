"""The shipped model: it loads, matches the code and the configuration, and reproduces its recorded AP."""

import copy

import pytest
import torch

from lc_active import pretrained

NAME = "synthetic_3curtains"


def test_the_main_model_is_shipped_with_its_provenance():
    assert NAME in pretrained.available()
    record = pretrained.read_record(NAME)
    assert record["command"].startswith(("python", "/")) and "synthetic_3curtains" in record["command"]
    assert record["global_step"] > 0 and record["test_ap"] and record["commit"] != "unknown"
    assert record["bn_statistics"] == "population"  # the default since population statistics are part of training


def test_shipped_model_reproduces_its_recorded_few_frame_ap_exactly():
    record = pretrained.read_record(NAME)
    assert pretrained.few_frame_ap(NAME) == record["few_frame_ap"]


def test_compatibility_check_names_what_differs(compose, tmp_path):
    record = pretrained.read_record(NAME)
    pretrained.check_compatible(record, compose(["+experiment=synthetic_3curtains"], tmp_path))
    with pytest.raises(ValueError, match=r"model\.rpn_filters: checkpoint 32, config 64"):
        pretrained.check_compatible(record, compose(["+experiment=synthetic_3curtains", "model.rpn_filters=64"], tmp_path))


def test_weights_that_do_not_fit_the_code_fail_with_the_fix(tmp_path):
    ckpt = torch.load(pretrained.resolve_checkpoint(NAME), weights_only=False)
    changed = copy.deepcopy(ckpt)
    changed["lc_active"]["config"]["model"]["rpn_filters"] = 64  # as if the code now built another detector
    path = tmp_path / "stale.ckpt"
    torch.save(changed, path)
    with pytest.raises(ValueError, match="do not fit the detector this code builds.*retrain"):
        pretrained.load_detector(path)


def test_unknown_name_says_what_is_shipped():
    with pytest.raises(FileNotFoundError, match=f"shipped: .*{NAME}"):
        pretrained.resolve_checkpoint("no_such_model")
