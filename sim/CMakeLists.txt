# sim/: world, vehicle, sensor and fault models, runners, scenarios; camera/ renders the dock
# marker for the real detector.
swath_add_stage_folders(scenario camera world vehicle sensors faults runner cli)
