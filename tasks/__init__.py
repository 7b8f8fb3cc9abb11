"""The tasks of faf-sim, one file each; every module here is imported by faf_sim.registry."""
