"""equigait: physics-based horses of any age, walked by spring-damper muscles, gaits evolved with GE."""

__version__ = "0.1.0"
