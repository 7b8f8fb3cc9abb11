"""Evaluation: rollouts and success statistics, tables, videos, flow metrics, benchmarks."""
