"""Independent references (closed forms, exact membership) the tests and benchmarks check the tracer against; the tracer never imports them."""
