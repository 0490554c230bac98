"""Design studies: sweeps of geometries over a task, one CSV row per design, on Dask or here."""
