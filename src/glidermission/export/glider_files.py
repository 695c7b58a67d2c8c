"""Files the gliders in service and their pilots load: Slocum mafiles, Seaglider targets, and KML.

Positions are degrees and decimal minutes, signed (DDMM.MMMM for latitude, DDDMM.MMMM for longitude: 1e-4 of a
minute is under 0.19 m). A segment is a run of consecutive glide cycles of one dive depth (within DEPTH_BAND_M);
its dive target is the shallowest dive the plan commands on it, rounded down to the decimetre, so no target is
deeper than any planned dive there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime
from xml.sax.saxutils import escape

import numpy as np

from ..errors import OptionError
from ..plan.zone_files import Zone
from ..plan.zones import zone_polygons
from ..timing import iso
from ..travel.mission import Mission

SLOCUM_LIST = 8  # waypoints per goto_l file: the smallest goto_list limit reported for Slocum firmware
SLOCUM_FIRST, SLOCUM_LAST = 10, 99  # goto_l10.ma … goto_l99.ma: the two-digit numbers args_from_file takes
DEPTH_BAND_M = 10.0  # a segment's dives differ by at most this; its target is the shallowest of them


def ddmm(value: float) -> str:
    """Signed degrees and decimal minutes, 4 decimals of a minute: 24.5 → 2430.0000, −74.19 → −7411.4000."""
    sign = "-" if value < 0 else ""
    degrees = math.floor(abs(value))
    minutes = (abs(value) - degrees) * 60.0
    text = f"{minutes:.4f}"
    if text.startswith("60"):  # 59.99996 rounds up to the next degree
        degrees, text = degrees + 1, "0.0000"
    return f"{sign}{degrees * 100 + float(text):.4f}"


@dataclass(frozen=True)
class Segment:
    """One straight stretch of a glider mission file: its end, heading and dive."""
    first: int  # waypoint indices: the cycles first .. last - 1
    last: int
    target_m: float


def segments(mission: Mission) -> list[Segment]:
    """Runs of consecutive cycles whose dives lie within DEPTH_BAND_M of each other, each with its shallowest dive."""
    dives = mission.waypoints.dive_depth_m[:-1]
    out: list[Segment] = []
    start, low, high = 0, math.inf, -math.inf
    for k, dive in enumerate(dives):
        if max(high, dive) - min(low, dive) > DEPTH_BAND_M:
            out.append(Segment(start, k, _floor_dm(low)))
            start, low, high = k, math.inf, -math.inf
        low, high = min(low, dive), max(high, dive)
    if len(dives):
        out.append(Segment(start, len(dives), _floor_dm(low)))
    return out


def _floor_dm(depth: float) -> float:
    return math.floor(depth * 10.0 + 1e-9) / 10.0


def not_georeferenced(formats: tuple[str, ...] = ("slocum", "seaglider", "kml")) -> OptionError:
    """The error for glider files asked of a grid with no crs: they need latitudes and longitudes."""
    return OptionError(f"{', '.join(formats)} files need latitudes and longitudes, and this plan's grid has no crs: "
                       "plan on real currents and bathymetry (--currents, --bathymetry, --bbox), or give the grid-map "
                       "file a crs attribute (a PROJ string such as EPSG:32618, x/y in metres of that projection)")


def _geographic(mission: Mission) -> tuple[np.ndarray, np.ndarray]:
    w = mission.waypoints
    if w.lat is None or w.lon is None:
        raise not_georeferenced()
    return w.lat, w.lon


def _check_numbers(kind: str, count: int) -> None:
    if count > SLOCUM_LAST - SLOCUM_FIRST + 1:
        raise OptionError(f"the plan needs {count} {kind}*.ma files, more than the {SLOCUM_LAST - SLOCUM_FIRST + 1} "
                          f"numbers {SLOCUM_FIRST}-{SLOCUM_LAST} a Slocum mission can name; plan a shorter mission or "
                          "longer glide cycles (--max-depth)")


def slocum_files(mission: Mission, cell_m: float) -> list[tuple[str, str]]:
    """goto_l*.ma lists (the waypoints after the start, in route order: with a surfacing schedule the surfacings
    and the turns, the glider yoing on between them), one yo*.ma per segment, and with a schedule the surfac*.ma
    that brings it up every interval for the surface time."""
    lat, lon = _geographic(mission)
    w, glide = mission.waypoints, mission.glide
    keep = [k for k in range(1, len(w)) if w.kind[k] != "yo"]
    points = [(lon[k], lat[k]) for k in keep]
    radius = max(50.0, 0.5 * cell_m)
    segs = segments(mission)
    _check_numbers("goto_l", math.ceil(len(points) / SLOCUM_LIST))
    _check_numbers("yo", len(segs))
    files = []
    for n, i in enumerate(range(0, len(points), SLOCUM_LIST)):
        chunk = points[i:i + SLOCUM_LIST]
        body = "\n".join(f"{ddmm(x)} {ddmm(y)}  # waypoint {keep[i + k]} ({w.kind[keep[i + k]]})"
                         for k, (x, y) in enumerate(chunk))
        files.append((f"goto_l{SLOCUM_FIRST + n}.ma", f"""behavior_name=goto_list
# glidermission: waypoints {i + 1} to {i + len(chunk)} of {len(points)} (file {n + 1} of \
{math.ceil(len(points) / SLOCUM_LIST)}); LON LAT in signed DDMM.MMMM
<start:b_arg>
b_arg: start_when(enum) 0  # BAW_IMMEDIATELY
b_arg: num_legs_to_run(nodim) -2  # traverse the list once
b_arg: list_stop_when(enum) 7  # BAW_WHEN_WPT_DIST
b_arg: list_when_wpt_dist(m) {radius:.0f}
b_arg: initial_wpt(enum) 0
b_arg: num_waypoints(nodim) {len(chunk)}
<end:b_arg>
<start:waypoints>
{body}
<end:waypoints>
"""))
    pitch = math.atan(2.0 * glide.glide_ratio)  # down to h over half of h / γ
    climb = glide.climb_depth_m if glide.scheduled else 3.0
    for n, seg in enumerate(segs):
        halves = 2 * (seg.last - seg.first) if glide.scheduled else -1  # a dive and a climb per yo
        files.append((f"yo{SLOCUM_FIRST + n}.ma", f"""behavior_name=yo
# glidermission: segment {n + 1}, the cycles from waypoint {seg.first} to waypoint {seg.last}
<start:b_arg>
b_arg: start_when(enum) 2  # BAW_PITCH_IDLE
b_arg: num_half_cycles_to_do(nodim) {halves}
b_arg: d_target_depth(m) {seg.target_m:.1f}
b_arg: d_target_altitude(m) {mission.glide.bottom_clearance_m:.1f}
b_arg: d_use_pitch(enum) 3  # servo
b_arg: d_pitch_value(X) {-pitch:.4f}  # rad, {math.degrees(pitch):.1f} deg down
b_arg: c_target_depth(m) {climb:.1f}
b_arg: c_target_altitude(m) -1
b_arg: c_use_pitch(enum) 3
b_arg: c_pitch_value(X) {pitch:.4f}
b_arg: end_action(enum) 2  # resume
<end:b_arg>
"""))
    if glide.scheduled:
        files.append((f"surfac{SLOCUM_FIRST}.ma", _surfac(glide.surface_interval, glide.surface_time, pitch)))
    return files


def _surfac(interval_s: float, surface_s: float, pitch: float) -> str:
    """The surface behaviour of a schedule: up every interval (and at the end of the list), the surface time there."""
    return f"""behavior_name=surface
# glidermission: surface every {interval_s / 3600:.2f} h, {surface_s / 60:.1f} min at the surface
<start:b_arg>
b_arg: start_when(enum) 9  # BAW_EVERY_SECS: since the last surfacing
b_arg: when_secs(sec) {interval_s:.0f}
b_arg: end_action(enum) 2  # resume
b_arg: gps_wait_time(sec) {max(surface_s, 60.0):.0f}
b_arg: keystroke_wait_time(sec) {surface_s:.0f}
b_arg: c_use_pitch(enum) 3
b_arg: c_pitch_value(X) {pitch:.4f}
<end:b_arg>
"""


def seaglider_files(mission: Mission, cell_m: float) -> list[tuple[str, str]]:
    """targets (one per surfacing after the start, a goto chain to the goal) and the segments' $D_TGT lines."""
    lat, lon = _geographic(mission)
    names = [f"WP{k:03d}" for k in range(1, len(lat))]
    radius = max(100.0, 0.5 * cell_m)
    lines = ["/ glidermission targets: one per surfacing waypoint, lat lon in signed DDMM.MMMM"]
    for k, name in enumerate(names):
        after = names[min(k + 1, len(names) - 1)]
        lines.append(f"{name} lat={ddmm(lat[k + 1])} lon={ddmm(lon[k + 1])} radius={radius:.0f} goto={after}")
    cmd = ["/ glidermission: the dive depth of each segment of the route; send the line of a segment in the cmdfile "
           "when the glider starts it"]
    for n, seg in enumerate(segments(mission)):
        cmd.append(f"/ segment {n + 1}: toward {names[seg.first]} .. {names[seg.last - 1]}")
        cmd.append(f"$D_TGT,{seg.target_m:.1f}")
    return [("targets", "\n".join(lines) + "\n"), ("cmdfile.segments", "\n".join(cmd) + "\n")]


def _zone_marks(zones: tuple[Zone, ...]) -> list[str]:
    """Each no-go zone as a KML polygon (outline and holes), by its name."""
    def ring(coords) -> str:
        return "<LinearRing><coordinates>" + " ".join(f"{x:.8f},{y:.8f}" for x, y in coords) + \
            "</coordinates></LinearRing>"

    marks = []
    for zone in zones:
        polygons = "".join(f"<Polygon><outerBoundaryIs>{ring(rings[0])}</outerBoundaryIs>"
                           + "".join(f"<innerBoundaryIs>{ring(r)}</innerBoundaryIs>" for r in rings[1:])
                           + "</Polygon>" for rings in zone_polygons(zone))
        marks.append(f"""  <Placemark>
    <name>{escape(zone.name)}</name>
    <description>no-go zone (from {escape(zone.source)}): the route keeps out of it</description>
    <styleUrl>#nogo</styleUrl>
    <MultiGeometry>{polygons}</MultiGeometry>
  </Placemark>""")
    return marks


def kml_document(mission: Mission, start: datetime, zones: tuple[Zone, ...] = ()) -> str:
    """The route on the surface, each surfacing with its ETA and dive depth, the sawtooth below the surface and the
    no-go zones."""
    lat, lon = _geographic(mission)
    w, t = mission.waypoints, mission.trajectory

    def coords(los, las, alts) -> str:
        return " ".join(f"{x:.8f},{y:.8f},{z:.2f}" for x, y, z in zip(los, las, alts))

    marks = []
    for k in range(len(w)):
        eta = iso(start, w.eta_s[k])
        where = "at the surface" if w.surfaced[k] else f"underwater at {mission.glide.climb_depth_m:g} m (a yo's top)"
        text, data = f"{where}; ETA {eta}", [("eta_utc", eta), ("surfaced", str(bool(w.surfaced[k])).lower()),
                                             ("surface_time_s", f"{w.dwell_s[k]:.0f}")]
        if k < len(w) - 1:  # the goal starts no cycle
            text += f"; dive {w.dive_depth_m[k]:.1f} m, heading {w.heading_deg[k]:.1f} deg"
            data += [("dive_depth_m", f"{w.dive_depth_m[k]:.3f}"), ("heading_deg", f"{w.heading_deg[k]:.3f}")]
        fields = "\n".join(f'      <Data name="{name}"><value>{value}</value></Data>' for name, value in data)
        marks.append(f"""  <Placemark>
    <name>{k} {escape(w.kind[k])}</name>
    <description>{text}</description>
    <TimeStamp><when>{eta}</when></TimeStamp>
    <styleUrl>#{"surfacing" if w.surfaced[k] else "underwater"}</styleUrl>
    <ExtendedData>
{fields}
    </ExtendedData>
    <Point><altitudeMode>absolute</altitudeMode><coordinates>{lon[k]:.8f},{lat[k]:.8f},\
{0.0 if w.surfaced[k] else -mission.glide.climb_depth_m:g}</coordinates></Point>
  </Placemark>""")
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2">
<Document>
  <name>glidermission plan</name>
  <Style id="surfacing"><IconStyle><color>ff00ffff</color></IconStyle></Style>
  <Style id="underwater"><IconStyle><color>ffff8000</color><scale>0.6</scale></IconStyle></Style>
  <Style id="nogo"><LineStyle><color>ff3c1edc</color><width>2</width></LineStyle><PolyStyle><color>553c1edc</color>\
</PolyStyle></Style>
  <Placemark>
    <name>route</name>
    <LineString><tessellate>1</tessellate><coordinates>{coords(lon, lat, np.zeros(len(w)))}</coordinates></LineString>
  </Placemark>
  <Placemark>
    <name>sawtooth</name>
    <description>the glide cycles below the surface (altitude = minus the depth)</description>
    <LineString><altitudeMode>absolute</altitudeMode><coordinates>{coords(t.lon, t.lat, 0.0 - t.z_m)}</coordinates>\
</LineString>
  </Placemark>
{chr(10).join(marks + _zone_marks(zones))}
</Document>
</kml>
"""
