"""Every experiment composes and instantiates; config mistakes give clear errors."""

from pathlib import Path

import lightning as L
import pytest
from hydra.errors import MissingConfigException
from omegaconf import OmegaConf

from lc_active.active_datamodule import ActiveDataModule
from lc_active.lit_module import ActiveDetectorModule
from lc_active.train import CONFIG_DIR, build

EXPERIMENTS = sorted(p.stem for p in (Path(CONFIG_DIR) / "experiment").glob("*.yaml"))


def test_there_are_the_paper_experiments():
    for name in ("vkitti_3curtains", "synthia_3curtains", "synthetic_3curtains", "synthetic_random", "synthetic_fixed_15",
                 "synthetic_fixed_30", "synthetic_fixed_45", "synthetic_greedy_random", "synthetic_greedy_minvel",
                 "synthetic_frontoparallel_uncertainty", "synthetic_sb_only", "synthetic_offline", "synthetic_noise10"):
        assert name in EXPERIMENTS


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_experiment_composes_and_instantiates(name, compose, tmp_path):
    cfg = compose([f"+experiment={name}"], tmp_path)
    gpu = cfg.trainer.accelerator == "gpu"
    if gpu:  # no GPU here: instantiate everything else with the CPU trainer preset
        cfg.trainer = compose([f"+experiment={name}", "trainer=cpu"], tmp_path).trainer
    datamodule, module, trainer = build(cfg)
    assert isinstance(datamodule, ActiveDataModule) and isinstance(module, ActiveDetectorModule)
    assert isinstance(trainer, L.Trainer)
    device = datamodule.loop.device_model
    assert datamodule.loop.planner.device is device  # planner and simulator share one device object
    if name.endswith("3curtains"):
        assert cfg.max_curtains == 3
    if name in ("vkitti_3curtains", "synthia_3curtains"):
        assert gpu and cfg.model.rpn_filters == 128
    OmegaConf.to_yaml(cfg, resolve=True)


BASELINES = ["random", "fixed_15", "fixed_30", "fixed_45", "greedy_random", "greedy_minvel", "frontoparallel_uncertainty"]


@pytest.mark.parametrize("planner", BASELINES)
def test_baseline_experiments_train_and_evaluate_with_their_planner_and_one_curtain(planner, compose, tmp_path):
    cfg = compose([f"+experiment=synthetic_{planner}"], tmp_path)
    assert cfg.max_curtains == 1 and cfg.eval_curtains == 1
    assert cfg.planner == compose([f"planner={planner}"], tmp_path).planner


def test_unknown_experiment_lists_the_available_ones(compose, tmp_path):
    with pytest.raises(MissingConfigException) as err:
        compose(["+experiment=vkiti_3curtains"], tmp_path)
    assert "vkitti_3curtains" in str(err.value)


def test_evaluate_config_requires_a_checkpoint(compose, tmp_path):
    from lc_active.evaluate import evaluate

    cfg = compose(["+experiment=smoke", f"ckpt_path={tmp_path / 'missing.ckpt'}"], tmp_path, config_name="evaluate")
    with pytest.raises(FileNotFoundError, match="checkpoint"):
        evaluate(cfg)


def test_error_oracle_planner_composes_and_instantiates(compose, tmp_path):
    """planner=oracle_errors: the error oracle with the GT oracle's graph, hit rule and margin, and the model
    preset's post-processing score threshold (the detections that are evaluated)."""
    from lc_active.planning.oracle import ErrorOraclePlanner

    cfg = compose(["+experiment=synthetic_3curtains", "planner=oracle_errors", "model.score_threshold=0.25"], tmp_path)
    datamodule, module, trainer = build(cfg)
    planner = datamodule.loop.planner
    assert isinstance(planner, ErrorOraclePlanner) and planner.needs_detections
    assert planner.device is datamodule.loop.device_model
    assert planner.score_threshold == 0.25 and planner.match_iou == 0.7 and planner.match_metric == "3d"
    assert planner.neutral_classes == ("Van",) and planner.missed_weight == planner.fp_weight == 1.0
    oracle = compose(["+experiment=synthetic_3curtains", "planner=oracle"], tmp_path).planner
    for key in ("n_nodes", "r_min", "r_max", "hit_model", "intensity_threshold", "max_height_m", "margin_m", "classes"):
        assert cfg.planner[key] == oracle[key], key


def test_the_two_process_main_job_is_the_main_job_with_the_same_global_batch_and_twice_the_steps(compose, tmp_path):
    main = OmegaConf.to_container(compose(["+experiment=synthetic_3curtains"], tmp_path), resolve=True)
    two = OmegaConf.to_container(compose(["+experiment=synthetic_3curtains_2cpu"], tmp_path), resolve=True)
    assert (two["trainer"]["strategy"], two["trainer"]["devices"], two["trainer"]["accelerator"]) == ("ddp", 2, "cpu")
    assert two["data"]["batch_size"] * two["trainer"]["devices"] == main["data"]["batch_size"] * main["trainer"]["devices"]
    assert two["trainer"]["max_steps"] == 2 * main["trainer"]["max_steps"]
    rest = lambda cfg: {k: v for k, v in cfg.items() if k not in ("trainer", "data", "task_name", "paths", "hydra")}
    assert rest(two) == rest(main)
    assert {k: v for k, v in two["data"].items() if k != "batch_size"} == {k: v for k, v in main["data"].items() if k != "batch_size"}
