"""Benchmarks and independent baselines for the tracer (not part of the library)."""
