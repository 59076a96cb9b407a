"""havlab.store."""
