"""store: workspace grid, per-cell tries with pruning, real-time reconstruction and the offline build."""
