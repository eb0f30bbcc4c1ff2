"""Reports of simulation results: figures, animations and summaries (matplotlib lives here)."""
