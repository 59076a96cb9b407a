"""havlab.plots."""
