"""Interactive and static views of the robot and its trajectories (meshcat)."""
