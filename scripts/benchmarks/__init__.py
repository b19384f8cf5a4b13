"""Benchmarks: each module prints one JSON line, paired with a baseline measured in the same
run (scripts/bench NAME)."""
