"""The Flow Generation module: Flow as Flow and its baselines, data, training, evaluation."""
