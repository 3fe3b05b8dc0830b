"""Results beyond one folder: each run's rows as Parquet, a store that gathers many runs (of
many commits and machines) for DuckDB, the comparison of two versions held in it, and OMPL's
Planner Arena database."""
