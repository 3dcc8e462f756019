# The pipeline's configuration.  Typed by pipeline/config.py (Config): unknown keys and wrong types
# are refused at composition.  Every number of the method lives in the groups below.
defaults:
  - pipeline_schema
  - data: lasa
  - align: default
  - dmp: default
  - idmp: default
  - controller: default
  - sim: default
  - experiment: quick
  - _self_

# A stage name, a list (stage=[fit_dmp,grow_idmp]) or "all" (the stages of pipeline/registry.py).
stage: all
run_root: runs

hydra:
  callbacks:
    sweep_progress:
      _target_: pipeline.runtime.progress.SweepProgress
  help:
    # `idmp-run --help`: how the run is typed, above Hydra's lists of the groups and of every key.
    header: |
      idmp-run (or python -m pipeline): run the pipeline's stages for one configuration, or a sweep (-m).
      usage: idmp-run [stage=all|NAME|[NAME,...]] [experiment=NAME] [GROUP=OPTION ...] [KEY=VALUE ...]
  job:
    name: pipeline
    config:
      override_dirname:
        # Keys that choose what runs or where, not what is computed, do not name the run dir.
        exclude_keys: ${non_result_keys:}  # pipeline.runtime.rundir.NON_RESULT_KEYS
  run:
    dir: ${run_dir:${run_dir},${run_root},${exp.name},${hydra:job.override_dirname}}
  sweep:
    dir: multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${exp.name}/${variant_name:${hydra:job.override_dirname}}
