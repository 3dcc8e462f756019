# @package _global_
# Your own recordings (conf/data/bags.yaml): experiment 1's method -- a DMP, DMP+ and the IDMP grown on
# each demonstration -- on every case the recordings give (a case per bag), every one executed.
defaults:
  - override /data: bags
exp:
  name: own
  kind: self
  fit_demo: 0
idmp:
  max_increments: 15
controller:
  methods: [pd, incremental_nn]
sim:
  cases: null
  anchor: goal  # your bags are in the device's frame: each skill is executed about its own goal
