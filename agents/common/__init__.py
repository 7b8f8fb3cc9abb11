"""What the flow side and the policy side share: the DiT trunk, the image encoders, the one
training loop, run directories (checkpoints, snapshots, training-data records) and configs."""
