"""navbench's version, in one place: pyproject.toml reads it, rows and manifests carry it.

A release X.Y.Z is this string and a tag vX.Y.Z; between releases it reads X.Y.(Z+1).dev0, so
that no row written by unreleased code claims a release. docs/releasing.md gives the step.
"""

__version__ = "0.2.1.dev0"
