# Your own recordings of a Phantom/Geomagic Touch (or any haptic device): .mcap files, rosbag2 directories
# (MCAP or sqlite3 storage), .db3 files, ROS 1 .bag files, or folders of them.  Look first, then run:
#   python -m pipeline.tools.inspect_logs recordings/ data=bags data.topics.button=/phantom/button data.button_field=grey_button
#   python -m pipeline experiment=own data.files=[recordings/] data.topics.button=/phantom/button \
#          data.button_field=grey_button
defaults:
  - lasa
  - _self_
files: [recordings]
topics:
  wrench: null    # e.g. /phantom/wrench (geometry_msgs/msg/WrenchStamped)
  joints: null    # e.g. /phantom/joint_states (sensor_msgs/msg/JointState; with data.kinematics=geomagic_touch)
