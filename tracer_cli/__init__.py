"""The command line: `tracer map ...`, on top of tracer and graphs."""
