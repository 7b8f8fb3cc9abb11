"""Environments: the base env that every task builds on, and expert helpers."""
