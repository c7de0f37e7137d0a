"""Studies that train and examine several policies: the ablations and the robustness table."""
