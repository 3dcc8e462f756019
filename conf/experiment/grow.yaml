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
  fit_all_base_demos: true
controller:
  methods: [incremental_nn, incremental_nn_scratch]   # warm-started against from-scratch
sim:
  cases: null
  anchor: goal
