"""Files shipped inside the package: JSON Schemas and the bundled missions."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def schema_text(name: str) -> str:
    """A JSON Schema shipped with the package (schemas/ in the repository)."""
    return resources.files("glidermission").joinpath("schemas", name).read_text(encoding="utf-8")


def bundled(relative: str) -> Path:
    """A file under the package's missions/ folder (the demo and the paper's maps)."""
    return Path(str(resources.files("glidermission").joinpath("missions", relative)))


def demo_mission() -> Path:
    """The bundled demo: a Kuroshio crossing east of Taiwan on data in the OSCAR v2 and GEBCO layouts."""
    return bundled("demo.toml")
