# The JSON-encoded example log (data/json_example/lasa_Angle.mcap, LASA Angle again): its samples carry
# the button state under buttons.grey.
#   python -m pipeline.tools.inspect_logs data/json_example/lasa_Angle.mcap data=json_example
#   python -m pipeline experiment=own data=json_example
defaults:
  - lasa
  - _self_
files: [data/json_example/lasa_Angle.mcap]
button_field: grey
