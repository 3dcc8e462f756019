# @package _global_
# Your own recordings (conf/data/bags.yaml): experiment 1's method -- a DMP, DMP+ and the IDMP grown on
# each demonstration -- on every case the recordings give (a case per bag), every one executed.
defaults:
  - override /data: bags
exp:
  name: own
  kind: self
  fit_demo: 0
  report: skill           # report.md is about your skill (pipeline/report/own_skill.py), not the paper's claims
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
  methods: [pd, incremental_nn]
sim:
  cases: null
  anchor: lowest  # your bags are in the device's frame: each skill is executed about its own goal, the plane under its lowest point
  contact:
    press_ramp: 2.0e-3  # the press faded in over 2 mm above the plane: no step where a stroke comes down
  time_scaling: true  # a plan too fast for the arm's torque is executed slower, not refused
