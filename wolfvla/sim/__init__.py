"""MuJoCo execution: physics world, servos, fall detection, cameras, video."""
