# @package _global_
# Experiment 3: a DMP on the 1-block demonstrations, an IDMP grown to the 2-block skill and on from
# there to the 3-block skill (chain), as the paper's Figure 8b.
# Start and targets lie on one plane (g_z = x0_z): scaling the forcing term per dimension by (g - x0)
# would divide by ~0 in z, so it is rotated and scaled as a whole onto the new g - x0 (Ginesi 2021).
defaults:
  - override /data: obstacle
exp:
  name: obstacle
  kind: transfer
  base: [blocks_1]
  targets: [blocks_2, blocks_3]
  fit_demo: 0
  fit_all_base_demos: true
  chain: true
  blocks: {blocks_1: 1, blocks_2: 2, blocks_3: 3}   # cubes under each case's path
dmp:
  scaling: rotation
# Execution: the 1-block DMP and the 2- and 3-block skills at all nine targets, over the obstacle.
sim:
  scene: obstacle
  goals: obstacle_targets
  include_base: true
