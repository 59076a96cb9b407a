"""havlab.biodynamics."""
