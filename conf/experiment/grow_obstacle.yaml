# @package _global_
# Experiment 3 as sessions of a stored skill: 1, then 2, then 3 blocks, each a run of its own.
#   python -m pipeline experiment=grow_obstacle skill=obstacle data.files=[data/obstacle/blocks_1.mcap]
#   python -m pipeline experiment=grow_obstacle skill=obstacle data.files=[data/obstacle/blocks_2.mcap]
#   python -m pipeline experiment=grow_obstacle skill=obstacle data.files=[data/obstacle/blocks_3.mcap]
# give the skill obstacle@v1 (the 1-block DMP), v2 and v3, v3 equal to experiment 3's in-run chain.
defaults:
  - obstacle
  - _self_
exp:
  name: grow_obstacle
controller:
  methods: [incremental_nn, incremental_nn_scratch]   # warm-started against from-scratch
