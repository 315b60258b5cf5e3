hydra:
  run:
    dir: /work/main/results/streets/runs/unseen_errors_v5_aughead_long_ddp2_vkitti_s1
  sweep:
    dir: multirun/evaluate/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${lc_eval_name:${ckpt_path},${planner_name},${noise},${eval_curtains}}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: lc_active.evaluate
    header: "${hydra.help.app_name}: evaluate a trained checkpoint with any planner,\
      \ noise and number of curtains.\n\nRuns the test-set curtain sweep (KITTI AP\
      \ after 0..eval_curtains curtains), the same sweep with 10 %\nnoise, the timing\
      \ study (time and AP per planner) and bird's-eye figures, and writes them with\
      \ the\nresolved config to outputs/evaluate/<checkpoint run>_<planner>_<noise>_k<eval_curtains>/<date>/.\n\
      The model, sensor and data groups must match the checkpoint's run (pass the\
      \ same +experiment=NAME).\nckpt_path may also name a model shipped with the\
      \ package (python -m lc_active.pretrained lists them);\nits recorded settings\
      \ are checked against the configuration before anything runs.\n\nUsage:\n  python\
      \ -m lc_active.evaluate ckpt_path=RUN/checkpoints/last.ckpt +experiment=NAME\
      \ [key=value ...]\n  python -m lc_active.evaluate ckpt_path=synthetic_3curtains\
      \ +experiment=synthetic_3curtains\n  python -m lc_active.evaluate ckpt_path=outputs/synthetic_3curtains/DATE/checkpoints/last.ckpt\
      \ \\\n      +experiment=synthetic_3curtains planner=frontoparallel_uncertainty\
      \ eval_curtains=10 noise=paper10\n"
    footer: 'Experiments are conf/experiment/NAME.yaml (listed above under "experiment").

      `--cfg job` prints the composed configuration; `--hydra-help` shows Hydra''s
      own options.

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
    - hydra.run.dir=/work/main/results/streets/runs/unseen_errors_v5_aughead_long_ddp2_vkitti_s1
    - hydra.mode=RUN
    task:
    - +experiment=synthetic_unseen_world
    - relief=vkitti
    - eval_curtains=3
    - callbacks=default
    - ckpt_path=/work/main/results/streets/runs/v5_aughead_long_ddp2_vkitti_s1/checkpoints/last.ckpt
    - planner=oracle_errors
    - model.class_head=heading
  job:
    name: evaluate
    chdir: false
    override_dirname: +experiment=synthetic_unseen_world,callbacks=default,ckpt_path=/work/main/results/streets/runs/v5_aughead_long_ddp2_vkitti_s1/checkpoints/last.ckpt,eval_curtains=3,model.class_head=heading,planner=oracle_errors,relief=vkitti
    id: ???
    num: ???
    config_name: evaluate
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
    output_dir: /work/main/results/streets/runs/unseen_errors_v5_aughead_long_ddp2_vkitti_s1
    choices:
      experiment: synthetic_unseen_world
      hydra: default
      paths: default
      callbacks: default
      logger: csv
      trainer: cpu
      planner: oracle_errors
      model: second_cpu
      curtain: default
      lidar: single_beam
      sensor: vkitti_half
      relief: vkitti
      augmentation: null
      data: synthetic
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: evaluate
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
