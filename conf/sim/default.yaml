# The pybullet execution of the planned skills (stage `simulate`): torque control at 1 kHz on the
# PHANToM Premium 1.5 arm (pipeline/sim/phantom.urdf) with a nominal model off by model_error.
# Typed, with its defaults and their meaning, by pipeline/config.py (SimConfig); experiment presets
# choose scene (plane | obstacle), goals (demo | obstacle_targets), include_base and cases.
