"""HAVlab: hand-arm vibration lab (biodynamic models, recordings, ISO 5349 analysis, REST service)."""

__version__ = "0.1.0"
