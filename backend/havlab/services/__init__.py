"""havlab.services."""
