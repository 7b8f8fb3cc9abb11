"""Subcommands of `faf-sim`; see faf_sim/cli.py for how they are found."""
