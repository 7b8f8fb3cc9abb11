"""Learned modules of faf-sim (the only package that imports torch).

- `flow/`: the Flow Generation module: Flow as Flow, the flow-matching baseline and the
  Track2Act-style diffusion baseline (`flow.models.build_model`), their data, training
  (`flow.training.train_flow`), evaluation and diagnostics.
- `policy/`: the Action Generation module: DiT policies conditioned on a flow, a goal image
  or an instruction, their data, training and the closed-loop actor that `faf-sim eval` runs.
- `common/`: what both share: the DiT trunk, the ResNet-18 encoders, the one training loop
  (`common.train.train`), run directories (checkpoints, snapshots, data records) and the
  optimisation config.
"""
