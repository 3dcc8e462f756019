stage: all
run_root: runs
run_dir: null
params_file: null
adopt: true
record: true
progress: true
threads: 1
jobs: null
skill: null
skills:
  store: skills
  style: null
  name: null
  version: null
exp:
  name: quick
  kind: self
  report: paper
  base: []
  targets: []
  fit_demo: 0
  fit_all_base_demos: false
  n_kernels: []
  placements: []
  dmp_plus_solvers:
  - local
  chain: false
  blocks: {}
data:
  files:
  - data/lasa/Angle.mcap
  - data/lasa/Sshape.mcap
  - data/letters/A.mcap
  topics:
    pose: /phantom/pose
    button: /phantom/button
    wrench: null
    joints: null
  button_field: data
  stamp: header
  pose_field: null
  position_scale: 1.0
  frame: null
  kinematics: null
  msg_paths: []
  on_truncated: salvage
  min_samples: 20
  cases: null
  demos:
  - 0
  - 1
  - 2
align:
  drop_nonfinite: false
  drop_backwards: false
  max_gap: 0.05
  cutoff_hz: 20.0
  filter_order: 4
  idle_speed: 0.005
  trim: rest
  rest_tol: 7.5e-05
  n_samples: 1000
  derivative: savgol
  savgol_window: 15
  savgol_order: 3
dmp:
  n_kernels: 20
  auto_tol: 0.00035
  K: 156.25
  D: 25.0
  o: 4.6
  placement: time
  overlap: 0.5
  scaling: diagonal
  seed: 0
  truncation: 3.0
idmp:
  max_increments: 15
  tol: null
  criterion: sum
  zeta: logistic
  feature_scale: 1.0
  seed: 0
controller:
  methods:
  - pd
  - incremental_nn
  pen_bound: null
  envelope:
    v0: 0.02
    vinf: 0.005
    kappa: 2.0
    k1: 1.0
    k2: 1.0
  nn:
    Lambda: 30.0
    K_tau: 0.1
    k_b: 5.0e-05
    xi_max: 0.95
    gamma: 20.0
    k_s: 0.001
    robust_u: 0.02
    robust_varpi: 0.01
    widths:
    - 0.05
    - 0.05
    - 0.05
    - 0.25
    - 0.25
    - 0.25
    add_radius: 1.0
    normalise_gamma: true
    s_min: 1.0e-06
    n_lattice: 3
  pd:
    kp: 3.0
    kd: 0.1
    gravity_compensation: true
  computed_torque:
    kp: 2500.0
    kd: 100.0
sim:
  enabled: true
  scene: plane
  goals: demo
  include_base: false
  cases:
  - Angle
  dt: 0.001
  model_error: 0.2
  model_seed: 0
  q0_offset:
  - 0.0
  - 0.0
  - 0.0
  tau_max: 2.0
  torque_budget: 0.8
  time_scaling: false
  max_error: 0.5
  stop_on_violation: false
  check_every: 10
  solver_iterations: 10
  placement:
    translation:
    - 0.26
    - -0.06
    - 0.0
    yaw: 1.5707963267948966
    scale: 1.0
  anchor: origin
  contact:
    stiffness: 2000.0
    damping: 20.0
    friction: 0.2
    force_error: -0.2
    press_depth: null
    contact_tol: 0.0001
    contact_band: 0.005
    press_ramp: 0.0
  record_hz: 50.0
  first_window: 1.0
