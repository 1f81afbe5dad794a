"""The package version, in one place: the package's __init__, the results' attributes and the build
(pyproject.toml reads it as a dynamic attribute) all take it from here."""

__version__ = "0.1.0"
