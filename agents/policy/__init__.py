"""The Action Generation module: flow-, goal- and instruction-conditioned DiT policies."""
