# executor/mission/: goal management, behaviour trees, docking, safety, checkpoints.
swath_add_stage_folders(goals bt safety docking checkpoint)
