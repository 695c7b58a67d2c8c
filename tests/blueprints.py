"""Test-side reading of a recording's blueprint with rerun's own reader: its views and panels as they open."""

from __future__ import annotations

from rerun.chunk import RrdReader


def blueprint_rows(path) -> dict[str, dict]:
    """The default blueprint's entities, each with the last value of its components."""
    reader = RrdReader(str(path))
    rows: dict[str, dict] = {}
    for chunk in reader.stream(store=reader.blueprints()[0]):
        last = chunk.to_record_batch().to_pylist()[-1]
        rows.setdefault(chunk.entity_path, {}).update(
            {k: v for k, v in last.items() if k not in ("rerun.controls.RowId", "blueprint", "log_time")})
    return rows


def views(path) -> dict[str, dict]:
    """The blueprint's views by name: class, origin, visible time ranges, map zoom, time axis, 3-D eye and grid."""
    rows = blueprint_rows(path)
    return {row["ViewBlueprint:display_name"][0]: {
                "class": row["ViewBlueprint:class_identifier"][0], "origin": row["ViewBlueprint:space_origin"][0],
                "ranges": rows.get(f"{entity}/VisibleTimeRanges", {}).get("VisibleTimeRanges:ranges"),
                "zoom": rows.get(f"{entity}/MapZoom", {}).get("MapZoom:zoom"),
                "axis": rows.get(f"{entity}/TimeAxis"), "eye": rows.get(f"{entity}/EyeControls3D"),
                "grid": rows.get(f"{entity}/LineGrid3D")}
            for entity, row in rows.items() if entity.count("/") == 2 and entity.startswith("/view/")}


def panels(path) -> dict[str, dict]:
    """The time panel's settings, and the state of the blueprint and selection panels."""
    rows = blueprint_rows(path)
    return {"time": rows["/time_panel"],
            **{name: rows[f"/{name}_panel"]["PanelBlueprint:state"] for name in ("blueprint", "selection")}}
