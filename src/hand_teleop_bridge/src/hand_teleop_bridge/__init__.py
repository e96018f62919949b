"""rosbridge v2 protocol WebSocket endpoint for Unity/ROS# and other rosbridge clients."""
