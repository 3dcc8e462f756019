# @package _global_
# Experiment 2 as sessions of a stored skill: the DMP of 'a' first, then one new style per session.
#   python -m pipeline experiment=grow_letters skill=letters data.files=[data/letters/a.mcap]   # letters@v1: the DMP
#   python -m pipeline experiment=grow_letters skill=letters data.files=[data/letters/w.mcap]   # v2: style w
#   python -m pipeline experiment=grow_letters skill=letters data.files=[data/letters/z.mcap]   # v3: and z
# (skills.style=NAME names a new style other than the log's stem.)
defaults:
  - letters
  - _self_
exp:
  name: grow_letters
data:
  cases: null
controller:
  methods: [incremental_nn, incremental_nn_scratch]   # warm-started against from-scratch
