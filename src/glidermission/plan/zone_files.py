"""No-go zones as pilots get them: GeoJSON (RFC 7946) or KML polygons in longitude/latitude, read with shapely and
fastkml and refused in one line when they are not areas a vehicle can be kept out of."""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputFileError
from ..files import MB, read_text

MAX_ZONE_FILE = 64 * MB  # a coastline-detailed EEZ is a few MB


@dataclass(frozen=True)
class Zone:
    """A no-go zone: its name (the feature's `name`), the file it came from, and its area (a shapely Polygon or
    MultiPolygon in longitude/latitude, holes kept)."""

    name: str
    source: str
    geometry: Any


def _polygonal(geometry: Any) -> Any | None:
    """The polygons of a geometry (a KML MultiGeometry may hold a label point beside them), or None."""
    from shapely.geometry import MultiPolygon, Polygon

    if isinstance(geometry, Polygon | MultiPolygon):
        return geometry
    parts = [g for g in getattr(geometry, "geoms", ()) if isinstance(g, Polygon | MultiPolygon)]
    if not parts:
        return None
    polygons = [p for g in parts for p in (g.geoms if isinstance(g, MultiPolygon) else [g])]
    return polygons[0] if len(polygons) == 1 else MultiPolygon(polygons)


def _checked(path: Path, name: str, geometry: Any) -> Zone:
    from shapely.validation import explain_validity

    where = f"{path}: zone '{name}'"
    if geometry.is_empty:
        raise InputFileError(f"{where} has no area; give its outline as a Polygon")
    if not geometry.is_valid:
        raise InputFileError(f"{where} is not a valid polygon ({explain_validity(geometry)}); fix its outline "
                             "(a ring must not cross itself)")
    west, south, east, north = geometry.bounds
    if max(abs(west), abs(east)) > 540 or max(abs(south), abs(north)) > 90:
        raise InputFileError(f"{where} has coordinates {west:g},{south:g} .. {east:g},{north:g}, not longitude and "
                             "latitude in degrees (projected coordinates such as EPSG:3857?); export it in WGS 84 "
                             "longitude/latitude (GeoJSON is always longitude, latitude)")
    return Zone(name=name, source=path.name, geometry=geometry)


def _named(properties: Any, default: str) -> str:
    if isinstance(properties, dict):
        for key, value in properties.items():
            if key.lower() == "name" and value not in (None, ""):
                return str(value)
    return default


def _geojson(path: Path, text: str) -> Iterator[Zone]:
    from shapely.geometry import shape

    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise InputFileError(f"{path}: not valid JSON ({exc}); a zone file is GeoJSON or KML") from None
    kind = doc.get("type") if isinstance(doc, dict) else None
    if kind == "FeatureCollection":
        features = doc.get("features")
    elif kind == "Feature":
        features = [doc]
    elif isinstance(kind, str):
        features = [{"type": "Feature", "geometry": doc, "properties": {}}]
    else:
        raise InputFileError(f"{path}: not GeoJSON (no 'type' at the top level); give a FeatureCollection of "
                             "Polygons")
    if not isinstance(features, list):
        raise InputFileError(f"{path}: 'features' must be a list")
    for i, feature in enumerate(features):
        name = _named(feature.get("properties") if isinstance(feature, dict) else None, f"{path.stem} #{i + 1}")
        geometry = feature.get("geometry") if isinstance(feature, dict) else None
        if geometry is None:
            continue
        try:
            area = _polygonal(shape(geometry))
        except Exception as exc:  # shapely raises GEOSException, ValueError, TypeError, KeyError on bad coordinates
            raise InputFileError(f"{path}: zone '{name}': not a readable geometry ({type(exc).__name__}: {exc})") \
                from None
        if area is not None:
            yield _checked(path, name, area)


def _features(node: Any) -> Iterator[Any]:
    for feature in getattr(node, "features", None) or ():
        yield feature
        yield from _features(feature)


def _kml(path: Path, text: str) -> Iterator[Zone]:
    from fastkml import kml
    from shapely.geometry import shape

    try:
        doc = kml.KML.from_string(text.encode("utf-8"))
    except Exception as exc:  # fastkml raises lxml's and its own errors on a malformed file
        raise InputFileError(f"{path}: not readable KML ({type(exc).__name__}: {exc})") from None
    for i, feature in enumerate(f for f in _features(doc) if getattr(f, "geometry", None) is not None):
        name = feature.name or f"{path.stem} #{i + 1}"
        area = _polygonal(shape(feature.geometry.__geo_interface__))
        if area is not None:
            yield _checked(path, name, area)


def read_zones(path: Path) -> tuple[Zone, ...]:
    """The polygons of a GeoJSON or KML file (features without an area, such as labels, are passed over)."""
    path = Path(path)
    if path.suffix.lower() == ".kmz":
        raise InputFileError(f"{path}: a KMZ is zipped; unzip it and give its doc.kml")
    try:
        text = read_text(path, MAX_ZONE_FILE, "zone file")
    except FileNotFoundError:
        raise InputFileError(f"{path}: no such zone file; give a GeoJSON or KML file of polygons") from None
    except UnicodeDecodeError:
        raise InputFileError(f"{path}: not UTF-8 text; a zone file is GeoJSON or KML") from None
    kml = path.suffix.lower() == ".kml" or text.lstrip().startswith("<")
    zones = tuple(_kml(path, text) if kml else _geojson(path, text))
    if not zones:
        raise InputFileError(f"{path}: no polygon in it; a no-go zone is a Polygon or MultiPolygon")
    return zones
