"""havlab.api.routes."""
