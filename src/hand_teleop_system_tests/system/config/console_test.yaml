# Overrides of the browser console test (system/console_browser.test), loaded at the root namespace
# after the bringup so each key replaces the node's shipped value.
ur5_sim:
  camera_rate: 3.0        # Hz per camera (shipped 15): the camera renderer and headless Chromium share
                          #    this 2-core machine with the control loop; 3 Hz still shows every
                          #    camera image changing within a second
