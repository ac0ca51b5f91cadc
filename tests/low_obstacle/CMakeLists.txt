# The simulator's LiDAR (with its blind zone below -7 deg), the executor's local costmap and the
# safety monitor's stop zone, composed as the executor composes them, in front of a low box.
swath_test(low_obstacle_test SOURCES low_obstacle_test.cpp LINKS swath_sim_sensors swath_costmap swath_safety
  LABELS unit TIMEOUT 60)
