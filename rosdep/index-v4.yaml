%YAML 1.1
# Empty rosdistro index: keeps `rosdep update` offline (ROS packages come from Debian, see system.yaml).
---
distributions: {}
type: index
version: 4
