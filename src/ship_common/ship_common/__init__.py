"""Cross-cutting code of the vector-field path-following suite."""

__version__ = '0.1.0'
