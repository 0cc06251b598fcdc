"""Speed measurements: each bench_*.py module has a main() that prints what it measured and returns 0."""
