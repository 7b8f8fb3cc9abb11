"""Learned modules of faf-sim (the only package that imports torch): flow generation.

`faf_sim.agents.models.build_model(config)` gives Flow as Flow, the flow-matching baseline or
the Track2Act-style diffusion baseline; `faf_sim.agents.train` trains any of them.
"""
