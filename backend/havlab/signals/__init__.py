"""havlab.signals."""
