"""The tables of docs/model.md that hang on the contact geometry (wheel flats, and
the rail-fixed dips and joints with `contact.filter` raw and `wheel_curvature`),
from runs of the built binary: `python3 docs/generate/contact_geometry_tables.py
[path/to/railvti]` (long: about 130 runs, 4 minutes on 2 cores). Prints Markdown.
"""

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

BIN = sys.argv[1] if len(sys.argv) > 1 else "target/release/railvti"
DIP = 'irregularity=[{kind="v_dip", x_m=30.0, depth_mm=%s, length_m=1.0}]'
DISCRETE = 'track.support.kind="discrete"'
TIMOSHENKO = 'track.rail.beam="timoshenko"'
FILTER = 'contact.filter="wheel_curvature"'


def run(scenario, sets):
    args = [BIN, "simulate", "--json"] + ([scenario] if scenario else [])
    for s in sets:
        args += ["--set", s]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def runs(cases):
    with ThreadPoolExecutor(2) as ex:
        return list(ex.map(lambda c: run(*c), cases))


def supports():
    return [("continuous 62.3 MPa", []), ("discrete, Table 1", [DISCRETE])]


def dip_table():
    cols = [("Euler-Bernoulli, 0.1 m", []), ("Euler-Bernoulli, 0.05 m", ["track.element_length_m=0.05"]),
            ("Timoshenko, 0.1 m", [TIMOSHENKO]), ("Timoshenko, 0.05 m", [TIMOSHENKO, "track.element_length_m=0.05"])]
    rows = []
    for name, sup in supports():
        for depth in ["1.0", "2.0"]:
            cases = [(None, sup + [DIP % depth] + c + f) for _, c in cols for f in ([], [FILTER])]
            got = runs(cases)
            cells = []
            for k in range(len(cols)):
                raw, filt = got[2 * k], got[2 * k + 1]
                change = (filt["max_contact_force_kn"] / raw["max_contact_force_kn"] - 1) * 100
                cells.append("%.2f (%.3f); %.2f (%+.2f %%)" % (raw["max_contact_force_kn"], raw["max_rail_deflection_mm"],
                                                             filt["max_contact_force_kn"], change))
            rows.append("| %s | %s mm | %s |" % (name, depth[0], " | ".join(cells)))
    head = "| support | dip | " + " | ".join(c for c, _ in cols) + " |"
    return "\n".join([head, "|---|---|" + "---|" * len(cols)] + rows)


def flat_mesh_table():
    cols = [("Euler-Bernoulli, 0.1 m", []), ("Euler-Bernoulli, 0.05 m", ["track.element_length_m=0.05"]),
            ("Timoshenko, 0.1 m", [TIMOSHENKO]), ("Timoshenko, 0.05 m", [TIMOSHENKO, "track.element_length_m=0.05"])]
    rows = []
    for name, sup in supports():
        got = runs([("samples/wheel-flat.toml", sup + c) for _, c in cols])
        cells = ["%.2f%s" % (g["max_contact_force_kn"], " (%d separations)" % g["separations"] if g["separations"] else "")
                 for g in got]
        rows.append("| %s | %s |" % (name, " | ".join(cells)))
    head = "| support | " + " | ".join(c for c, _ in cols) + " |"
    return "\n".join([head, "|---|" + "---|" * len(cols)] + rows)


def impact(g):
    lost = ", contact lost" if g["separations"] else ""
    return "%.1f kN (%.2f)%s" % (g["max_impact_force_kn"], g["max_impact_force_kn"] / g["static_wheel_load_kn"], lost)


def literature_table():
    rows = []
    for name, sup in supports():
        for beam, b in [("Euler-Bernoulli", []), ("Timoshenko", [TIMOSHENKO])]:
            for flat in ["new", "worn"]:
                cases = [("samples/wheel-flat.toml", sup + b + ["vehicle.speed_kmh=%d" % v, "vehicle.end_m=33.5",
                                                                 'vehicle.wheel_flats.0.profile="%s"' % flat])
                         for v in (40, 80, 120)]
                got = runs(cases)
                rows.append("| %s | %s | %s | %s |" % (name, beam, flat, " | ".join(impact(g) for g in got)))
    head = "| support | beam | flat | 40 km/h | 80 km/h | 120 km/h |"
    return "\n".join([head, "|---|---|---|---|---|---|"] + rows)


def sample_table():
    rows = []
    for name, sup in supports():
        cases = [("samples/wheel-flat.toml", sup + ["vehicle.speed_kmh=%d" % v]) for v in (40, 80, 120)]
        cases.append(("samples/wheel-flat.toml", sup + ['vehicle.wheel_flats.0.profile="worn"']))
        got = runs(cases)
        rows.append("| %s | %s |" % (name, " | ".join(impact(g) for g in got)))
    head = "| support | 40 km/h | 80 km/h | 120 km/h | worn, 80 km/h |"
    return "\n".join([head, "|---|---|---|---|---|"] + rows)


def joint_table():
    cases = [[], ["track.joints.0.bending_stiffness_factor=1.0"], ["track.joints.0.dip_mm=0"], ["track.joints=[]"]]
    names = ["joint (soft, 1 mm dip)", "its dip alone", "its soft rail alone", "no joint"]
    got = runs([("samples/rail-joint.toml", c + f) for c in cases for f in ([], [FILTER])])
    rows = []
    for k, n in enumerate(names):
        raw, filt = got[2 * k], got[2 * k + 1]
        rows.append("| %s | %.2f kN (%.3f mm) | %.2f kN (%.3f mm) |" % (
            n, raw["max_contact_force_kn"], raw["max_rail_deflection_mm"],
            filt["max_contact_force_kn"], filt["max_rail_deflection_mm"]))
    return "\n".join(["| case | raw | wheel_curvature |", "|---|---|---|"] + rows)


if __name__ == "__main__":
    for title, table in [("dips (raw; wheel_curvature)", dip_table), ("flat by mesh", flat_mesh_table),
                         ("flat sample", sample_table), ("flat literature", literature_table), ("joint", joint_table)]:
        print("##", title)
        print(table())
        print()
