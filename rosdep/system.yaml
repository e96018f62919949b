# rosdep keys for system (non-ROS) dependencies of this workspace, resolved to Debian 12 packages.
# Debian's python3-rosdep2 ships only ROS keys (debian.yaml); the upstream base/python lists need
# the network, so bootstrap builds a local rosdep cache from these two files.
gtest:
  debian: [libgtest-dev]
python3-numpy:
  debian: [python3-numpy]
python3-yaml:
  debian: [python3-yaml]
python3-pytest:
  debian: [python3-pytest]
python3-pil:
  debian: [python3-pil]
nodejs:
  debian: [nodejs]
chromium:
  debian: [chromium]
liburdfdom-tools:
  debian: [liburdfdom-tools]
