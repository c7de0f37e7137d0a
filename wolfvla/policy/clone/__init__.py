"""The clone baseline: ``configuration_clone`` (CloneConfig), ``processor_clone`` (goal
and features), ``modeling_clone`` (the MLP, ClonePolicy, train_clone; imports torch)."""
