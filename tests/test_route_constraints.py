"""No-go zones, via points and lawn-mower surveys, checked against scipy's Dijkstra on the oracle's graph (tests/
oracle.py) over the cells the test itself finds the polygon meets (matplotlib's path intersection, not shapely), and
the files read back by other libraries (fastkml, mcap, rerun, pymavlink)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import netCDF4
import numpy as np
import pytest
from conftest import invoke
from matplotlib.path import Path as Polygon
from oracle import solve
from pyproj import Transformer

CRS = "+proj=aeqd +lat_0=22 +lon_0=123 +units=m +datum=WGS84"
NX, NY, CELL, VG = 40, 30, 1000.0, 0.5
TO_LONLAT = Transformer.from_crs(CRS, "EPSG:4326", always_xy=True)


def currents() -> tuple[np.ndarray, np.ndarray]:
    """An analytic sea: an eastward jet across the middle rows, a slight northward drift; in float32, as products
    ship currents and a map keeps them."""
    yy, _ = np.mgrid[0:NY, 0:NX]
    u = 0.3 * np.exp(-(((yy - NY / 2) / 6.0) ** 2))
    return u.astype(np.float32), np.full((NY, NX), 0.05, dtype=np.float32)


def write_sea(path: Path, u: np.ndarray, v: np.ndarray, depth: np.ndarray) -> Path:
    """A grid-map file with a crs and the cell centres' lat/lon, written with netCDF4 and pyproj."""
    x, y = np.arange(NX) * CELL, np.arange(NY) * CELL
    gx, gy = np.meshgrid(x, y)
    lon, lat = TO_LONLAT.transform(gx, gy)
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("y", NY)
        ds.createDimension("x", NX)
        ds.createVariable("x", "f8", ("x",))[:] = x
        ds.createVariable("y", "f8", ("y",))[:] = y
        for name, data in (("u", u), ("v", v), ("depth", depth), ("lat", lat), ("lon", lon)):
            ds.createVariable(name, "f8", ("y", "x"))[:] = data
        ds.cell_size_m = CELL
        ds.crs = CRS
    return path


def ring_lonlat(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    """A rectangle given in metres of the grid's frame, as a closed lon/lat ring."""
    xs, ys = [x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0]
    lon, lat = TO_LONLAT.transform(np.array(xs), np.array(ys))
    return [[float(a), float(b)] for a, b in zip(lon, lat)]


def write_zone(path: Path, name: str, ring: list[list[float]]) -> Path:
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": name}, "geometry": {"type": "Polygon", "coordinates": [ring]}}]}))
    return path


def squares() -> list[list[Polygon]]:
    """Each cell's square, its corners placed in lon/lat by pyproj, as matplotlib paths ([row][column])."""
    corners = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5]]) * CELL
    out = []
    for j in range(NY):
        row = []
        for i in range(NX):
            lon, lat = TO_LONLAT.transform(i * CELL + corners[:, 0], j * CELL + corners[:, 1])
            row.append(Polygon(np.stack([lon, lat], axis=1)))
        out.append(row)
    return out


SQUARES = squares()


def touched(ring: list[list[float]]) -> np.ndarray:
    """The cells whose square meets the ring's polygon, by matplotlib: their outlines cross or one holds the
    other."""
    zone = Polygon(ring)
    return np.array([[square.intersects_path(zone, filled=True) for square in row] for row in SQUARES])


def within(ring: list[list[float]]) -> np.ndarray:
    """The cells whose square lies inside a convex ring: its four corners do."""
    zone = Polygon(ring)
    return np.array([[zone.contains_points(square.vertices[:4]).all() for square in row] for row in SQUARES])


def oracle_time(mask: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> float:
    u, v = currents()
    depth = np.where(mask, -1.0, 4000.0)  # the zone's cells as obstacles, in the oracle's own terms
    return solve(u, v, depth, VG, CELL, a, b)


def plan(tmp: Path, *args: str) -> tuple[int, dict | None, str]:
    out = tmp / "out"
    ran = invoke("plan", *args, "--speed", str(VG), "--neighbours", "8", "--refine", "off", "--out", out)
    assert ran.escaped is None, ran.escaped
    doc = json.loads((out / "plan.json").read_text()) if ran.returncode == 0 else None
    return ran.returncode, doc, ran.stdout + ran.stderr


@pytest.fixture(scope="module")
def sea(tmp_path_factory) -> Path:
    u, v = currents()
    return write_sea(tmp_path_factory.mktemp("sea") / "sea.nc", u, v, np.full((NY, NX), 4000.0))


START, GOAL = (3, 15), (36, 15)
WALL = (18_000.0, 5_000.0, 22_000.0, 26_000.0)  # across the direct route, water left at both ends


def test_zone_across_the_route_matches_dijkstra_outside_it(sea, tmp_path):
    ring = ring_lonlat(*WALL)
    zone = write_zone(tmp_path / "lane.geojson", "Lane A", ring)
    code, doc, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid",
                           zone)
    assert code == 0, text
    mask = touched(ring)
    assert mask.sum() > 50 and mask[15, 20]
    expected = oracle_time(mask, START, GOAL)
    assert doc["travel_time_s"] == pytest.approx(expected, rel=1e-9)
    assert oracle_time(np.zeros_like(mask), START, GOAL) < expected * 0.99  # the zone really is in the way
    cells = np.array(doc["path_cells"])
    assert not mask[cells[:, 1], cells[:, 0]].any()
    t = doc["trajectory"]  # no flown V enters a zone's cell, checked along the flown track
    ix = np.rint(np.array(t["x_m"]) / CELL).astype(int).clip(0, NX - 1)
    iy = np.rint(np.array(t["y_m"]) / CELL).astype(int).clip(0, NY - 1)
    assert not mask[iy, ix].any()
    assert doc["grid"]["nogo_cells"] == int(mask.sum())
    assert [z["name"] for z in doc["zones"]] == ["Lane A"]
    assert "no-go zones 'Lane A'" in text


def test_a_zone_thinner_than_a_cell_between_their_centres_is_kept_out(sea, tmp_path):
    """A 150 m corridor across the route that holds no cell centre: the cells it crosses are kept out, and the
    route and the flown V stay out of the corridor itself."""
    ring = ring_lonlat(20_300.0, 4_000.0, 20_450.0, 27_000.0)
    zone = write_zone(tmp_path / "cable.geojson", "Cable corridor", ring)
    code, doc, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", zone,
                           "--formats", "json")
    assert code == 0, text
    mask = touched(ring)
    assert mask.sum() == 24 and mask[4:28, 20].all()  # column 20 (19.5-20.5 km) from row 4 to row 27
    assert doc["grid"]["nogo_cells"] == 24
    assert doc["travel_time_s"] == pytest.approx(oracle_time(mask, START, GOAL), rel=1e-9)
    t = doc["trajectory"]
    lon, lat = TO_LONLAT.transform(np.array(t["x_m"]), np.array(t["y_m"]))
    assert not Polygon(ring).contains_points(np.stack([lon, lat], axis=1)).any()


def test_a_slanted_zone_keeps_out_every_cell_it_meets(sea, tmp_path):
    """A diamond at 30° to the grid: the plan folder's nogo cells (grid.nc, read with netCDF4) are exactly the
    squares matplotlib finds it meets."""
    angle = np.radians(30.0)
    xs = 20_000.0 + 6_300.0 * np.array([np.cos(angle + k * np.pi / 2) for k in range(5)])
    ys = 15_000.0 + 6_300.0 * np.array([np.sin(angle + k * np.pi / 2) for k in range(5)])
    lon, lat = TO_LONLAT.transform(xs, ys)
    ring = [[float(a), float(b)] for a, b in zip(lon, lat)]
    zone = write_zone(tmp_path / "diamond.geojson", "Exercise area", ring)
    code, doc, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", zone,
                           "--formats", "json")
    assert code == 0, text
    with netCDF4.Dataset(tmp_path / "out" / "grid.nc") as ds:
        nogo = np.asarray(ds.variables["nogo"][:]) > 0
    assert (nogo == touched(ring)).all() and nogo.sum() > 80
    assert doc["travel_time_s"] == pytest.approx(oracle_time(nogo, START, GOAL), rel=1e-9)


def test_refined_route_and_every_planner_keep_out(sea, tmp_path):
    ring = ring_lonlat(*WALL)
    zone = write_zone(tmp_path / "lane.geojson", "Lane A", ring)
    mask = touched(ring)
    for algorithm in ("astar", "neural", "levelset"):
        out = tmp_path / algorithm
        ran = invoke("plan", "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", zone,
                     "--speed", str(VG), "--algorithm", algorithm, "--out", out, "--formats", "json")
        if algorithm == "levelset" and ran.returncode == 1:  # its front kept out too, but no route down it flies
            assert "level-set front" in ran.stderr and not (out / "plan.json").exists()
            continue
        assert ran.returncode == 0, ran.stdout + ran.stderr
        doc = json.loads((out / "plan.json").read_text())
        line = doc["route_line"]
        xs, ys = (np.array(line[k]) for k in ("x_m", "y_m")) if line else (None, None)
        if line:  # sampled every tenth of a cell along the line flown
            s = np.linspace(0, 1, 11)[:-1]
            xs = np.concatenate([a + s * (b - a) for a, b in zip(xs[:-1], xs[1:])])
            ys = np.concatenate([a + s * (b - a) for a, b in zip(ys[:-1], ys[1:])])
            assert not mask[np.rint(ys / CELL).astype(int), np.rint(xs / CELL).astype(int)].any(), algorithm
        cells = np.array(doc["path_cells"])
        assert not mask[cells[:, 1], cells[:, 0]].any(), algorithm


def test_kml_zone_keeps_out_the_same_cells(sea, tmp_path):
    ring = ring_lonlat(*WALL)
    coords = " ".join(f"{lon},{lat}" for lon, lat in ring)
    kml = tmp_path / "lane.kml"
    kml.write_text(f"""<?xml version="1.0" encoding="UTF-8"?>
<kml xmlns="http://www.opengis.net/kml/2.2"><Document><Folder><name>zones</name>
<Placemark><name>label</name><Point><coordinates>{ring[0][0]},{ring[0][1]}</coordinates></Point></Placemark>
<Placemark><name>Lane K</name><Polygon><outerBoundaryIs><LinearRing><coordinates>{coords}</coordinates>
</LinearRing></outerBoundaryIs></Polygon></Placemark></Folder></Document></kml>""")
    code, doc, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", kml)
    assert code == 0, text
    assert doc["travel_time_s"] == pytest.approx(oracle_time(touched(ring), START, GOAL), rel=1e-9)
    assert doc["zones"][0]["name"] == "Lane K"


def test_zone_with_a_hole_opens_the_hole(sea, tmp_path):
    outer = ring_lonlat(14_000.0, 5_000.0, 26_000.0, 26_000.0)
    hole = ring_lonlat(16_000.0, 13_000.0, 24_000.0, 17_000.0)
    path = tmp_path / "holed.geojson"
    path.write_text(json.dumps({"type": "Feature", "properties": {"NAME": "Holed"},
                                "geometry": {"type": "MultiPolygon", "coordinates": [[outer, hole]]}}))
    code, doc, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid",
                           path)
    assert code == 0, text
    mask = touched(outer) & ~within(hole)  # a square the hole's edge crosses is the zone's
    assert doc["grid"]["nogo_cells"] == int(mask.sum())
    assert doc["travel_time_s"] == pytest.approx(oracle_time(mask, START, GOAL), rel=1e-9)


def test_zone_that_separates_start_from_goal_is_named(sea, tmp_path):
    zone = write_zone(tmp_path / "wall.geojson", "Exercise area", ring_lonlat(18_000.0, -2_000.0, 22_000.0,
                                                                              31_000.0))
    code, _, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", zone)
    assert code == 1, text
    assert "'Exercise area'" in text and "separates" in text
    assert not (tmp_path / "out" / "plan.json").exists()


def test_start_inside_a_zone_names_it_and_the_nearest_point_outside(sea, tmp_path):
    ring = ring_lonlat(0.0, 10_000.0, 8_000.0, 20_000.0)
    zone = write_zone(tmp_path / "mpa.geojson", "Marine park", ring)
    code, _, text = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", zone)
    assert code == 2, text
    assert "'Marine park'" in text and "nearest point outside" in text
    lat, lon = (float(v) for v in text.split("nearest point outside it is ")[1].split(":")[0].split(","))
    assert not Polygon(ring).contains_point((lon, lat))
    x, y = Transformer.from_crs("EPSG:4326", CRS, always_xy=True).transform(lon, lat)
    assert abs(x) < 50.0 and abs(y - 15_000.0) < 50.0  # the nearest edge is the west one, 3 km away


@pytest.mark.parametrize("text, says", [
    ('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": '
     '{"type": "LineString", "coordinates": [[123, 22], [123.1, 22.1]]}}]}', "no polygon"),
    ('{"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [1, 0], [0, 1], [0, 0]]]}', "not a valid polygon"),
    ('{"type": "Polygon", "coordinates": [[[13700000, 2500000], [13800000, 2500000], [13800000, 2600000], '
     '[13700000, 2500000]]]}', "not longitude and latitude"),
    ("{not json", "not valid JSON"),
    ('{"type": "Polygon", "coordinates": "nope"}', "not a readable geometry"),
])
def test_bad_zone_files_are_refused_in_one_line(sea, tmp_path, text, says):
    path = tmp_path / "zone.geojson"
    path.write_text(text)
    code, _, out = plan(tmp_path, "--grid", sea, "--start-cell", "3,15", "--goal-cell", "36,15", "--avoid", path)
    assert code == 2 and says in out, out
    assert len(out.strip().splitlines()) == 1


def mission_file(tmp: Path, sea: Path, vias: list[tuple[int, int]], order: str = "as-given") -> Path:
    listed = ", ".join(f"{{ cell = [{x}, {y}] }}" for x, y in vias)
    path = tmp / "survey.toml"
    path.write_text(f"""[environment]
grid = "{sea}"
[route]
start = {{ cell = [3, 15] }}
goal = {{ cell = [36, 15] }}
via = [{listed}]
via_order = "{order}"
""")
    return path


def test_via_point_is_passed_and_costs_the_two_optimal_legs(sea, tmp_path):
    via = (20, 25)
    code, doc, text = plan(tmp_path, mission_file(tmp_path, sea, [via]))
    assert code == 0, text
    none = np.zeros((NY, NX), dtype=bool)
    first, second = oracle_time(none, START, via), oracle_time(none, via, GOAL)
    assert doc["travel_time_s"] == pytest.approx(first + second, rel=1e-9)
    cells = [tuple(c) for c in doc["path_cells"]]
    assert via in cells and doc["path_vias"] == [cells.index(via)]
    s = doc["stretches"]
    assert [x["to"] for x in s] == ["via 1", "goal"]
    assert s[0]["travel_time_s"] == pytest.approx(first, rel=1e-9)
    assert s[1]["depart_s"] == pytest.approx(s[0]["arrive_s"]) and s[1]["travel_time_s"] == pytest.approx(second)
    kinds = [w["kind"] for w in doc["waypoints"]]
    assert kinds.count("via") == 1
    w = doc["waypoints"][kinds.index("via")]
    assert (w["x_m"], w["y_m"]) == pytest.approx((via[0] * CELL, via[1] * CELL)) and w["depth_m"] == 0.0


def test_best_order_is_the_fastest_of_every_order(sea, tmp_path):
    vias = [(30, 5), (10, 25), (20, 3)]
    code, doc, text = plan(tmp_path, mission_file(tmp_path, sea, vias, "best"))
    assert code == 0, text
    none = np.zeros((NY, NX), dtype=bool)
    legs = {(a, b): oracle_time(none, a, b) for a in [START, *vias] for b in [*vias, GOAL] if a != b}
    totals = {order: sum(legs[p] for p in zip((START, *order), (*order, GOAL)))
              for order in itertools.permutations(vias)}
    best = min(totals, key=totals.get)
    assert max(totals.values()) > 1.1 * totals[best]  # the order matters on this sea
    assert [tuple(v["cell"]) for v in doc["route"]["via"]] == list(best)
    assert doc["travel_time_s"] == pytest.approx(totals[best], rel=1e-9)
    assert doc["route"]["via_order"] == "best"


def write_switching_sea(path: Path, c: float, switch_h: float) -> Path:
    """Uniform eastward current c until switch_h, then westward c, one snapshot an hour over two days."""
    x, y = np.arange(NX) * CELL, np.arange(NY) * CELL
    hours = np.arange(49.0)
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("y", NY)
        ds.createDimension("x", NX)
        ds.createDimension("time", len(hours))
        ds.createVariable("x", "f8", ("x",))[:] = x
        ds.createVariable("y", "f8", ("y",))[:] = y
        t = ds.createVariable("time", "f8", ("time",))
        t[:] = hours * 3600.0
        t.units = "seconds since 2016-01-26 00:00:00"
        u = np.where(hours <= switch_h, c, -c)[:, None, None] * np.ones((1, NY, NX))
        ds.createVariable("u", "f8", ("time", "y", "x"))[:] = u
        ds.createVariable("v", "f8", ("time", "y", "x"))[:] = np.zeros_like(u)
        ds.createVariable("depth", "f8", ("y", "x"))[:] = np.full((NY, NX), 4000.0)
        ds.cell_size_m = CELL
    return path


def test_each_stretch_departs_when_the_one_before_arrives(tmp_path):
    """East 20 cells with the current (c = 0.3: 25 000 s, before the switch at 7 h), then west 10 cells: after
    the switch (at 8 h) the current helps the way back too; departing at 0 it would be against it."""
    sea = write_switching_sea(tmp_path / "switch.nc", 0.3, 7.0)
    path = tmp_path / "m.toml"
    path.write_text(f'[environment]\ngrid = "{sea}"\ntime_varying = true\n[route]\nstart = {{ cell = [5, 15] }}\n'
                    'goal = { cell = [15, 15] }\nvia = [{ cell = [25, 15] }]\n')
    code, doc, text = plan(tmp_path, path)
    assert code == 0, text
    s = doc["stretches"]
    assert s[0]["travel_time_s"] == pytest.approx(20 * CELL / (VG + 0.3), rel=1e-9)
    t = s[0]["arrive_s"]  # the way back, move by move, each flown in the currents of its departure
    for _ in range(10):
        h = t / 3600.0
        u = 0.3 if h <= 7.0 else -0.3 if h >= 8.0 else 0.3 - 0.6 * (h - 7.0)
        t += CELL / (VG - u)
    assert s[1]["depart_s"] == pytest.approx(s[0]["arrive_s"])
    assert s[1]["arrive_s"] == pytest.approx(t, rel=1e-9)
    assert s[1]["travel_time_s"] < 10 * CELL / (VG - 0.3) * 0.5


def test_lawn_mower_visits_every_line_end_in_order(tmp_path):
    """Four lines on the bundled demo (missions/survey.toml, the same lines given again on the command line), laid
    out by the test with pyproj in the plan's own frame."""
    out = tmp_path / "survey"
    a, b = (22.2, 122.9), (22.2, 123.4)
    survey = Path(__file__).parents[1] / "src" / "glidermission" / "missions" / "survey.toml"  # its lane too
    ran = invoke("plan", survey, "--transect", f"{a[0]},{a[1]}", f"{b[0]},{b[1]}", "--spacing", "15", "--lines", "4",
                 "--goal", "22.8,123.3", "--out", out, "--formats", "json,waypoints")
    assert ran.returncode == 0, ran.stdout + ran.stderr
    doc = json.loads((out / "plan.json").read_text())
    assert [z["name"] for z in doc["zones"]] == ["Chenggong shipping lane"]
    crs, x0, y0, cell = (doc["grid"][k] for k in ("crs", "x0_m", "y0_m", "cell_size_m"))
    fwd = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    (ax, bx), (ay, by) = fwd.transform([a[1], b[1]], [a[0], b[0]])
    d = np.array([bx - ax, by - ay]) / np.hypot(bx - ax, by - ay)
    right = np.array([d[1], -d[0]])
    ends = []
    for k in range(4):
        pair = [(ax, ay), (bx, by)] if k % 2 == 0 else [(bx, by), (ax, ay)]
        ends += [np.array(p) + k * 15_000.0 * right for p in pair]
    expected = [(int(round((x - x0) / cell)), int(round((y - y0) / cell))) for x, y in ends]
    assert [tuple(v["cell"]) for v in doc["route"]["via"]] == expected
    cells = [tuple(c) for c in doc["path_cells"]]
    at = [cells.index(c) for c in expected]
    assert at == sorted(at) and doc["path_vias"] == at
    kinds = [w for w in doc["waypoints"] if w["kind"] == "via"]
    assert [(round((w["x_m"] - x0) / cell), round((w["y_m"] - y0) / cell)) for w in kinds] == expected
    from pymavlink import mavwp

    loader = mavwp.MAVWPLoader()  # pymavlink reads the via surfacings' acceptance radius back
    loader.load(str(out / "mission.waypoints"))
    radii = [loader.wp(i).param2 for i in range(loader.count()) if loader.wp(i).command == 16 and
             loader.wp(i).param2 > 0]
    assert len(radii) == 8


def test_too_many_via_points_to_order_and_lat_lon_vias_on_a_grid_without_crs_are_refused(sea, tmp_path):
    vias = [(4 + k, 3 + (k % 2)) for k in range(21)]
    code, _, text = plan(tmp_path, mission_file(tmp_path, sea, vias, "best"))
    assert code == 2 and "at most 20 via points" in text, text
    bare = tmp_path / "bare.nc"
    u, v = currents()
    from conftest import write_grid_nc

    write_grid_nc(bare, u, v, np.full((NY, NX), 4000.0))
    code, _, text = plan(tmp_path, "--grid", bare, "--start-cell", "3,15", "--goal-cell", "36,15", "--via",
                         "22.1,123.1")
    assert code == 2 and "via = [{ cell = [x, y] }]" in text, text


def test_a_zone_across_the_antimeridian_in_either_longitude_convention():
    from shapely.geometry import box

    from glidermission.ocean.gridmap import GridMap
    from glidermission.ocean.synthetic import georeference
    from glidermission.plan.zone_files import Zone
    from glidermission.plan.zones import zone_mask

    grid = georeference(GridMap(x=np.arange(40) * 1000.0 - 20_000.0, y=np.arange(30) * 1000.0 - 15_000.0,
                                u=np.zeros((30, 40)), v=np.zeros((30, 40)), depth=np.full((30, 40), 3000.0),
                                cell_size_m=1000.0), 0.0, 180.0)
    east = np.abs((grid.lon - 180.0 + 180.0) % 360.0 - 180.0) <= 0.05  # within 0.05° of the antimeridian
    expected = east & (np.abs(grid.lat) <= 0.05)
    assert expected.sum() > 50 and grid.lon.min() < -179 and grid.lon.max() > 179
    for geometry in (box(179.95, -0.05, 180.05, 0.05), box(-180.05, -0.05, -179.95, 0.05)):
        assert (zone_mask(grid, Zone("dateline", "test", geometry)) == expected).all()


def test_a_grid_without_a_crs_places_the_squares_from_its_centres():
    """Without a crs the squares' corners are the means of the centres around them: the cells matplotlib finds
    each zone meets (squares placed by pyproj), as with the crs, for a corridor between two columns of centres, a
    slanted diamond, and one over the grid's corner, where the centres are continued past the edge."""
    from dataclasses import replace

    from shapely.geometry import Polygon as Shape

    from glidermission.ocean.gridmap import GridMap
    from glidermission.plan.zone_files import Zone
    from glidermission.plan.zones import zone_mask

    lon, lat = TO_LONLAT.transform(*np.meshgrid(np.arange(NX) * CELL, np.arange(NY) * CELL))
    grid = GridMap(x=np.arange(NX) * CELL, y=np.arange(NY) * CELL, u=np.zeros((NY, NX)), v=np.zeros((NY, NX)),
                   depth=np.full((NY, NX), 3000.0), cell_size_m=CELL, lat=lat, lon=lon, crs=CRS)
    turns = np.radians(30.0) + np.arange(5) * np.pi / 2

    def diamond(x: float, y: float, r: float) -> list[list[float]]:
        a, b = TO_LONLAT.transform(x + r * np.cos(turns), y + r * np.sin(turns))
        return [[float(p), float(q)] for p, q in zip(a, b)]

    for ring, cells in ((ring_lonlat(20_300.0, 4_000.0, 20_450.0, 27_000.0), 24),
                        (diamond(20_000.0, 15_000.0, 6_300.0), 90), (diamond(0.0, 0.0, 3_300.0), 9)):
        zone = Zone("zone", "test", Shape(ring))
        expected = touched(ring)
        assert expected.sum() >= cells
        assert (zone_mask(replace(grid, crs=None), zone) == expected).all()
        assert (zone_mask(grid, zone) == expected).all()
