# Written by `python -m pipeline.tools.dvc_stages` from the stage registry (pipeline/registry.py): do not
# edit.
# Every stage runs the Hydra app on the composed params.yaml (params_file=params.yaml), in one fixed run
# directory (run_dir=runs/dvc):
#   dvc repro                                   # runs what is out of date
#   dvc exp run -S idmp.max_increments=20       # DVC recomposes conf/ into params.yaml, then repro
# `dvc exp run -S` writes params.yaml only with Hydra composition enabled in .dvc/config:
#   dvc config hydra.enabled true               # config_dir conf, config_name config (the defaults)
# The schema (pipeline/config.py) reaches DVC's composition through hydra_plugins/idmp_pipeline.
vars:
- run: runs/dvc
- app: python -m pipeline params_file=params.yaml run_dir=runs/dvc progress=false
stages:
  demos:
    cmd: python -m pipeline.datagen.make_data --out data
    deps:
    - pipeline/__init__.py
    - pipeline/datagen/__init__.py
    - pipeline/datagen/make_data.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/obstacle.py
    - pipeline/geometry/paths.py
    - pipeline/logs/__init__.py
    - pipeline/logs/cdr.py
    - pipeline/logs/haptic_log.py
    - pipeline/logs/json_codec.py
    - pipeline/logs/modes.py
    - pipeline/logs/scan.py
    - pipeline/logs/stream.py
    - pipeline/logs/writer.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/cli.py
    - pipeline/runtime/errors.py
    outs:
    - data/lasa:
        cache: false
    - data/letters:
        cache: false
    - data/obstacle:
        cache: false
    - data/json_example:
        cache: false
  ingest:
    cmd: ${app} stage=ingest
    deps:
    - data/lasa
    - data/letters
    - data/obstacle
    - pipeline/__init__.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/demos.py
    - pipeline/contracts/stage.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/paths.py
    - pipeline/logs/__init__.py
    - pipeline/logs/bags.py
    - pipeline/logs/cdr.py
    - pipeline/logs/haptic_log.py
    - pipeline/logs/json_codec.py
    - pipeline/logs/modes.py
    - pipeline/logs/reader.py
    - pipeline/logs/scan.py
    - pipeline/logs/shapes.py
    - pipeline/logs/sources.py
    - pipeline/logs/stream.py
    - pipeline/logs/typestore.py
    - pipeline/processing/__init__.py
    - pipeline/processing/data_section.py
    - pipeline/processing/segment.py
    - pipeline/robots/__init__.py
    - pipeline/robots/haptic_devices.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/progress.py
    - pipeline/stages/__init__.py
    - pipeline/stages/ingest.py
    - pipeline/viz/__init__.py
    - pipeline/viz/recording.py
    params:
    - data
    outs:
    - ${run}/ingest
  align:
    cmd: ${app} stage=align
    deps:
    - ${run}/ingest
    - idmp/__init__.py
    - idmp/added_style.py
    - idmp/basis.py
    - idmp/dmp.py
    - idmp/dmp_plus.py
    - idmp/errors.py
    - idmp/greville.py
    - idmp/incremental.py
    - idmp/integrate.py
    - idmp/persistence.py
    - idmp/phase.py
    - idmp/primitive.py
    - idmp/scaling.py
    - idmp/transition.py
    - idmp/validation.py
    - pipeline/__init__.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/demos.py
    - pipeline/contracts/plan.py
    - pipeline/contracts/stage.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/paths.py
    - pipeline/logs/__init__.py
    - pipeline/logs/haptic_log.py
    - pipeline/processing/__init__.py
    - pipeline/processing/preprocess.py
    - pipeline/processing/segment.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/progress.py
    - pipeline/runtime/ranges.py
    - pipeline/stages/__init__.py
    - pipeline/stages/align.py
    - pipeline/viz/__init__.py
    - pipeline/viz/recording.py
    params:
    - align
    - exp
    - skills
    outs:
    - ${run}/align
  fit_dmp:
    cmd: ${app} stage=fit_dmp
    deps:
    - ${run}/align
    - idmp/__init__.py
    - idmp/added_style.py
    - idmp/basis.py
    - idmp/control/__init__.py
    - idmp/control/_jit.py
    - idmp/control/controllers.py
    - idmp/control/envelope.py
    - idmp/control/gains.py
    - idmp/control/kernels.py
    - idmp/control/plan_arrays.py
    - idmp/control/rbf.py
    - idmp/control/tracking_metrics.py
    - idmp/dmp.py
    - idmp/dmp_plus.py
    - idmp/errors.py
    - idmp/greville.py
    - idmp/incremental.py
    - idmp/integrate.py
    - idmp/persistence.py
    - idmp/phase.py
    - idmp/primitive.py
    - idmp/scaling.py
    - idmp/transition.py
    - idmp/validation.py
    - pipeline/__init__.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/models.py
    - pipeline/contracts/plan.py
    - pipeline/contracts/rollouts.py
    - pipeline/contracts/runs.py
    - pipeline/contracts/scores.py
    - pipeline/contracts/stage.py
    - pipeline/figures/__init__.py
    - pipeline/figures/common.py
    - pipeline/figures/skill_history.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/obstacle.py
    - pipeline/geometry/paths.py
    - pipeline/geometry/scene_kind.py
    - pipeline/logs/__init__.py
    - pipeline/logs/haptic_log.py
    - pipeline/processing/__init__.py
    - pipeline/processing/model_factory.py
    - pipeline/processing/preprocess.py
    - pipeline/processing/segment.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/progress.py
    - pipeline/runtime/ranges.py
    - pipeline/skills/__init__.py
    - pipeline/skills/history.py
    - pipeline/skills/layout.py
    - pipeline/skills/store.py
    - pipeline/stages/__init__.py
    - pipeline/stages/fit_dmp.py
    - pipeline/viz/__init__.py
    - pipeline/viz/recording.py
    params:
    - dmp
    - skills
    outs:
    - ${run}/fit_dmp
  grow_idmp:
    cmd: ${app} stage=grow_idmp
    deps:
    - ${run}/align
    - ${run}/fit_dmp
    - idmp/__init__.py
    - idmp/added_style.py
    - idmp/basis.py
    - idmp/dmp.py
    - idmp/dmp_plus.py
    - idmp/errors.py
    - idmp/greville.py
    - idmp/incremental.py
    - idmp/integrate.py
    - idmp/persistence.py
    - idmp/phase.py
    - idmp/primitive.py
    - idmp/scaling.py
    - idmp/transition.py
    - idmp/validation.py
    - pipeline/__init__.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/blends.py
    - pipeline/contracts/models.py
    - pipeline/contracts/plan.py
    - pipeline/contracts/rollouts.py
    - pipeline/contracts/stage.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/paths.py
    - pipeline/logs/__init__.py
    - pipeline/logs/haptic_log.py
    - pipeline/processing/__init__.py
    - pipeline/processing/model_factory.py
    - pipeline/processing/preprocess.py
    - pipeline/processing/segment.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/parallel.py
    - pipeline/runtime/progress.py
    - pipeline/runtime/ranges.py
    - pipeline/stages/__init__.py
    - pipeline/stages/grow_idmp.py
    - pipeline/viz/__init__.py
    - pipeline/viz/recording.py
    params:
    - dmp
    - exp
    - idmp
    outs:
    - ${run}/grow_idmp
  simulate:
    cmd: ${app} stage=simulate
    deps:
    - ${run}/align
    - ${run}/fit_dmp
    - ${run}/grow_idmp
    - idmp/__init__.py
    - idmp/added_style.py
    - idmp/basis.py
    - idmp/control/__init__.py
    - idmp/control/_jit.py
    - idmp/control/controllers.py
    - idmp/control/envelope.py
    - idmp/control/gains.py
    - idmp/control/kernels.py
    - idmp/control/plan_arrays.py
    - idmp/control/rbf.py
    - idmp/control/tracking_metrics.py
    - idmp/dmp.py
    - idmp/dmp_plus.py
    - idmp/errors.py
    - idmp/greville.py
    - idmp/incremental.py
    - idmp/integrate.py
    - idmp/persistence.py
    - idmp/phase.py
    - idmp/primitive.py
    - idmp/scaling.py
    - idmp/transition.py
    - idmp/validation.py
    - pipeline/__init__.py
    - pipeline/config/__init__.py
    - pipeline/config/schema.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/models.py
    - pipeline/contracts/plan.py
    - pipeline/contracts/rollouts.py
    - pipeline/contracts/runs.py
    - pipeline/contracts/stage.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/obstacle.py
    - pipeline/geometry/paths.py
    - pipeline/geometry/scene_kind.py
    - pipeline/logs/__init__.py
    - pipeline/logs/cdr.py
    - pipeline/logs/haptic_log.py
    - pipeline/logs/modes.py
    - pipeline/logs/scan.py
    - pipeline/logs/shapes.py
    - pipeline/logs/stream.py
    - pipeline/processing/__init__.py
    - pipeline/processing/model_factory.py
    - pipeline/processing/preprocess.py
    - pipeline/processing/segment.py
    - pipeline/robots/__init__.py
    - pipeline/robots/haptic_devices.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/code_digest.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/parallel.py
    - pipeline/runtime/progress.py
    - pipeline/runtime/ranges.py
    - pipeline/runtime/rundir.py
    - pipeline/sim/__init__.py
    - pipeline/sim/arm.py
    - pipeline/sim/execute.py
    - pipeline/sim/loop.py
    - pipeline/sim/loop_kernel.py
    - pipeline/sim/phantom.urdf
    - pipeline/sim/phantom_kinematics.py
    - pipeline/sim/placement.py
    - pipeline/sim/plan_cache.py
    - pipeline/sim/scenes.py
    - pipeline/sim/scoring.py
    - pipeline/sim/structure.py
    - pipeline/sim/world.py
    - pipeline/stages/__init__.py
    - pipeline/stages/simulate/__init__.py
    - pipeline/stages/simulate/rerun_tab.py
    - pipeline/viz/__init__.py
    - pipeline/viz/recording.py
    params:
    - controller
    - sim
    outs:
    - ${run}/simulate
  score:
    cmd: ${app} stage=score
    deps:
    - ${run}/align
    - ${run}/fit_dmp
    - ${run}/grow_idmp
    - ${run}/simulate
    - idmp/__init__.py
    - idmp/added_style.py
    - idmp/basis.py
    - idmp/control/__init__.py
    - idmp/control/_jit.py
    - idmp/control/controllers.py
    - idmp/control/envelope.py
    - idmp/control/gains.py
    - idmp/control/kernels.py
    - idmp/control/plan_arrays.py
    - idmp/control/rbf.py
    - idmp/control/tracking_metrics.py
    - idmp/dmp.py
    - idmp/dmp_plus.py
    - idmp/errors.py
    - idmp/greville.py
    - idmp/incremental.py
    - idmp/integrate.py
    - idmp/metrics.py
    - idmp/persistence.py
    - idmp/phase.py
    - idmp/primitive.py
    - idmp/scaling.py
    - idmp/transition.py
    - idmp/validation.py
    - pipeline/__init__.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/blends.py
    - pipeline/contracts/models.py
    - pipeline/contracts/obstacle.py
    - pipeline/contracts/plan.py
    - pipeline/contracts/rollouts.py
    - pipeline/contracts/runs.py
    - pipeline/contracts/scores.py
    - pipeline/contracts/stage.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/obstacle.py
    - pipeline/geometry/paths.py
    - pipeline/geometry/scene_kind.py
    - pipeline/logs/__init__.py
    - pipeline/logs/haptic_log.py
    - pipeline/processing/__init__.py
    - pipeline/processing/model_factory.py
    - pipeline/processing/preprocess.py
    - pipeline/processing/segment.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/parallel.py
    - pipeline/runtime/progress.py
    - pipeline/runtime/ranges.py
    - pipeline/sim/__init__.py
    - pipeline/sim/arm.py
    - pipeline/sim/execute.py
    - pipeline/sim/loop.py
    - pipeline/sim/loop_kernel.py
    - pipeline/sim/phantom.urdf
    - pipeline/sim/phantom_kinematics.py
    - pipeline/sim/placement.py
    - pipeline/sim/plan_cache.py
    - pipeline/sim/scenes.py
    - pipeline/sim/scoring.py
    - pipeline/sim/structure.py
    - pipeline/sim/world.py
    - pipeline/stages/__init__.py
    - pipeline/stages/score/__init__.py
    - pipeline/stages/score/claim_checks.py
    - pipeline/viz/__init__.py
    - pipeline/viz/recording.py
    params:
    - exp
    - sim
    outs:
    - ${run}/score
    - ${run}/scores.csv:
        cache: false
    metrics:
    - ${run}/metrics.json:
        cache: false
  report:
    cmd: ${app} stage=report
    deps:
    - ${run}/align
    - ${run}/fit_dmp
    - ${run}/grow_idmp
    - ${run}/simulate
    - ${run}/score
    - idmp/__init__.py
    - idmp/added_style.py
    - idmp/basis.py
    - idmp/control/__init__.py
    - idmp/control/_jit.py
    - idmp/control/controllers.py
    - idmp/control/envelope.py
    - idmp/control/gains.py
    - idmp/control/kernels.py
    - idmp/control/plan_arrays.py
    - idmp/control/rbf.py
    - idmp/control/tracking_metrics.py
    - idmp/dmp.py
    - idmp/dmp_plus.py
    - idmp/errors.py
    - idmp/greville.py
    - idmp/incremental.py
    - idmp/integrate.py
    - idmp/persistence.py
    - idmp/phase.py
    - idmp/primitive.py
    - idmp/scaling.py
    - idmp/transition.py
    - idmp/validation.py
    - pipeline/__init__.py
    - pipeline/contracts/__init__.py
    - pipeline/contracts/blends.py
    - pipeline/contracts/claims.py
    - pipeline/contracts/models.py
    - pipeline/contracts/obstacle.py
    - pipeline/contracts/plan.py
    - pipeline/contracts/report.py
    - pipeline/contracts/rollouts.py
    - pipeline/contracts/runs.py
    - pipeline/contracts/scores.py
    - pipeline/contracts/stage.py
    - pipeline/figures/__init__.py
    - pipeline/figures/accuracy.py
    - pipeline/figures/accuracy_summary.py
    - pipeline/figures/common.py
    - pipeline/figures/drawing.py
    - pipeline/figures/growth.py
    - pipeline/figures/interpolation.py
    - pipeline/figures/obstacle_growth.py
    - pipeline/figures/obstacle_targets.py
    - pipeline/figures/styles.py
    - pipeline/geometry/__init__.py
    - pipeline/geometry/obstacle.py
    - pipeline/geometry/scene_kind.py
    - pipeline/logs/__init__.py
    - pipeline/logs/haptic_log.py
    - pipeline/processing/__init__.py
    - pipeline/processing/model_factory.py
    - pipeline/processing/preprocess.py
    - pipeline/processing/segment.py
    - pipeline/report/__init__.py
    - pipeline/report/accuracy.py
    - pipeline/report/build.py
    - pipeline/report/markdown.py
    - pipeline/report/obstacle.py
    - pipeline/report/provenance.py
    - pipeline/report/simulation.py
    - pipeline/report/skill.py
    - pipeline/report/styles.py
    - pipeline/runtime/__init__.py
    - pipeline/runtime/artifacts.py
    - pipeline/runtime/errors.py
    - pipeline/runtime/ranges.py
    - pipeline/stages/__init__.py
    - pipeline/stages/report.py
    params:
    - exp
    - data
    - align
    - dmp
    - idmp
    - controller
    - sim
    - skills
    outs:
    - ${run}/report
    - ${run}/report.md:
        cache: false
plots:
- runs/dvc/grow_idmp/errors.csv:
    x: increment
