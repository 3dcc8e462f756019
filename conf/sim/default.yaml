# The pybullet execution of the planned skills (stage `simulate`): torque control at 1 kHz on the
# PHANTOM-like arm (pipeline/sim/phantom.urdf) with a nominal model 20 % off.  Typed by
# pipeline/config.py (SimConfig).  Experiment presets choose scene/goals/include_base/cases.
enabled: true
scene: plane            # plane | obstacle (experiment 3: the plane plus `blocks[case]` cubes and the lip)
goals: demo             # demo | obstacle_targets (each skill generalised by g to the nine targets)
include_base: false     # also execute the base DMP (experiment 3: the 1-block skill)
cases: null             # which cases to execute; null: every task of the experiment
blocks: {blocks_1: 1, blocks_2: 2, blocks_3: 3}
dt: 0.001               # control and physics period (s): 1 kHz
model_error: 0.2        # relative error of the nominal masses, inertias, centres of mass
model_seed: 0
q0_offset: [0.0, 0.0, 0.0]   # initial joint error (rad)
tau_max: 2.0            # actuator saturation (N m)
max_error: 0.5          # a joint error beyond this (rad) or a non-finite state ends the run (diverged)
stop_on_violation: false
check_every: 10         # steps between divergence / collision / clearance checks
solver_iterations: 10
placement:              # task -> world: x_w = translation + scale Rz(yaw) x_task
  translation: [0.26, -0.06, 0.0]
  yaw: 1.5707963267948966
  scale: 1.0
contact:
  stiffness: 2000.0     # N/m
  damping: 20.0         # N s/m
  friction: 0.2         # Coulomb, pen on plane
  force_error: -0.2     # contact-force estimate F^_e = (1 + force_error) F_e (sensor reads 20 % low)
  press_depth: null     # null: 5e-4 m into the plane when writing, 0 for the obstacle task
  contact_tol: 1.0e-4
  contact_band: 5.0e-3
record_hz: 100.0        # recording rate of the runs (the artifacts keep every 1 kHz sample)
first_window: 1.0       # s, window of first_second_rmse_m (the learning transient)
