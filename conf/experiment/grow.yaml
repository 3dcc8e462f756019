# @package _global_
# A session in a stored skill's life (pipeline/skills/session.py): grow the skill named by skill=NAME
# (its latest version; NAME@vK: that one) towards the demonstrations of data.files, execute it with the
# network stored with it, score it, and save the next version in skills.store.  A name not in the store
# is created from the logs: its DMP is v1.  Every method setting comes from the stored skill.
#   python -m pipeline experiment=grow skill=writing data.files=[recordings/monday] data.button_field=grey_button
defaults:
  - override /data: bags
exp:
  name: grow
  kind: transfer
  chain: true             # several cases in one session: each continues from the one before
  fit_demo: 0
  report: skill           # report.md is about your skill (pipeline/report/own_skill.py), not the paper's claims
  fit_all_base_demos: true
# Sized from each demonstration (idmp/sizing.py, docs/own-skills.md): the grid at 100 samples/s, 5 kernels/s
# with gains to match, and IDMP grown until its RMS deviation is below 0.25 mm (at most n more kernels).
align:
  n_samples: auto
dmp:
  n_kernels: auto
  K: auto
  D: auto
idmp:
  max_increments: auto
  criterion: rms
  tol: 2.5e-4
controller:
  pen_bound: 3.0e-3       # the envelope fitted to each plan: inside it the pen is within 3 mm of the plan
  methods: [incremental_nn, incremental_nn_scratch]   # warm-started against from-scratch
sim:
  cases: null
  anchor: lowest
  contact:
    press_ramp: 2.0e-3  # the press faded in over 2 mm above the plane: no step where a stroke comes down
  time_scaling: true  # a plan too fast for the arm's torque is executed slower, not refused
