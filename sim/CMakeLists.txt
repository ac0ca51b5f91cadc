# sim/: world, vehicle, sensor and fault models, runners, scenarios.
