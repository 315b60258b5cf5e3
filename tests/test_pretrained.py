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
    assert record["bn_statistics"] == "frozen"  # the default since the statistics are frozen after the warm-up


def test_shipped_model_reproduces_its_recorded_few_frame_ap():
    """The record was computed on the machine that exported the model; this test runs anywhere, so values compare
    within ``pretrained.CROSS_MACHINE_ABS_TOL`` = 1e-3 AP points, not exactly. Measured
    (``benchmarks/cross_cpu_tolerance.py``): on an AMD EPYC with AVX-512, 12 of the 72 values (all AOS) differ
    from the record by up to 5.6e-8 points, the others not at all; float32-rounding noise of up to 64 ulps on every
    detection moves AOS by at most 1e-5 points; dropping one detection changes some value by at least 0.079 points."""
    record = pretrained.read_record(NAME)
    got = pretrained.few_frame_ap(NAME)
    assert len(got) == len(record["few_frame_ap"])
    for k, (values, recorded) in enumerate(zip(got, record["few_frame_ap"])):
        assert values.keys() == recorded.keys()
        assert values == pytest.approx(recorded, abs=pretrained.CROSS_MACHINE_ABS_TOL, rel=0), k


def test_the_few_frame_check_repeats_exactly_on_one_machine():
    """Two runs in one process: bit-identical (the detector is deterministic at any thread count)."""
    first, threads = pretrained.few_frame_ap(NAME, frames=2), torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        assert pretrained.few_frame_ap(NAME, frames=2) == first
    finally:
        torch.set_num_threads(threads)


def test_compatibility_check_names_what_differs(compose, tmp_path):
    record = pretrained.read_record(NAME)
    pretrained.check_compatible(record, compose(["+experiment=synthetic_3curtains"], tmp_path))
    with pytest.raises(ValueError, match=r"model\.rpn_filters: checkpoint 32, config 64"):
        pretrained.check_compatible(record, compose(["+experiment=synthetic_3curtains", "model.rpn_filters=64"], tmp_path))
    # a setting added after a model was recorded is read at the value it was trained with (SECOND's matching)
    older = copy.deepcopy(record)
    del older["config"]["model"]["matching"]
    pretrained.check_compatible(older, compose(["+experiment=synthetic_3curtains"], tmp_path))
    with pytest.raises(ValueError, match=r"model\.matching: checkpoint 'nearest_bev', config 'rotated'"):
        pretrained.check_compatible(older, compose(["+experiment=synthetic_3curtains", "model=second_cpu_headings"], tmp_path))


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
