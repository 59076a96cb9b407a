"""havlab.api."""
