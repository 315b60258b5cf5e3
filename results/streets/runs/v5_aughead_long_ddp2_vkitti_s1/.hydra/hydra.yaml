hydra:
  run:
    dir: /work/main/results/streets/runs/v5_aughead_long_ddp2_vkitti_s1
  sweep:
    dir: multirun/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: lc_active.train
    header: "${hydra.help.app_name}: train the active light-curtain detector (Ancha\
      \ et al., ECCV 2020).\n\nA single-beam LiDAR gives the first look; SECOND detects;\
      \ curtains are placed where the detector is\nuncertain (generated online with\
      \ the current weights, k ~ U{0..max_curtains} per sample); then the\ntest set\
      \ is evaluated after 0..eval_curtains curtains (KITTI AP). Outputs: outputs/<experiment>/<date>/\n\
      (config.yaml, checkpoints/, csv/metrics.csv, sweep_test.{md,csv,png}).\n\nUsage:\n\
      \  python -m lc_active.train +experiment=NAME [key=value ...]\n  python -m lc_active.train\
      \ +experiment=synthetic_3curtains        # the main job (CPU, synthetic data)\n\
      \  python -m lc_active.train +experiment=smoke                      # a first\
      \ look, seconds\n  python -m lc_active.train +experiment=vkitti_3curtains trainer=cpu\
      \   # the paper's setup without a GPU\n  python -m lc_active.train -m +experiment=synthetic_3curtains\
      \ seed=0,1,2   # a sweep\n"
    footer: 'Experiments are conf/experiment/NAME.yaml (listed above under "experiment");
      select one with

      +experiment=NAME and override anything after it (planner=greedy_minvel trainer.max_steps=500
      ...).

      `--cfg job` prints the composed configuration; `--hydra-help` shows Hydra''s
      own options.

      Evaluate a checkpoint with `python -m lc_active.evaluate --help`.

      '
    template: '${hydra.help.header}

      == Configuration groups (group=option) ==


      $APP_CONFIG_GROUPS


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: RUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.run.dir=/work/main/results/streets/runs/v5_aughead_long_ddp2_vkitti_s1
    - hydra.mode=RUN
    task:
    - +experiment=synthetic_3curtains
    - relief=vkitti
    - augmentation=second
    - model.class_head=heading
    - trainer=ddp_cpu
    - data.batch_size=1
    - trainer.max_steps=6000
    - seed=1
    - eval_curtains=3
  job:
    name: train
    chdir: false
    override_dirname: +experiment=synthetic_3curtains,augmentation=second,data.batch_size=1,eval_curtains=3,model.class_head=heading,relief=vkitti,seed=1,trainer.max_steps=6000,trainer=ddp_cpu
    id: ???
    num: ???
    config_name: train
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/main
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/main/conf
      schema: file
      provider: main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/main/results/streets/runs/v5_aughead_long_ddp2_vkitti_s1
    choices:
      experiment: synthetic_3curtains
      hydra: default
      paths: default
      callbacks: default
      logger: csv
      trainer: ddp_cpu
      planner: dp
      model: second_cpu
      curtain: default
      lidar: single_beam
      sensor: vkitti_half
      relief: vkitti
      augmentation: second
      data: synthetic
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: train
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
