"""havlab.io."""
