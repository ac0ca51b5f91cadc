#!/usr/bin/env python3
"""Run `swath plan` on every bundled site under /usr/bin/time -v and print a Markdown report:
the paper's Table 2 planning columns next to ours, then per-site timings.

usage: bench/plan/plan_sites.py BUILD_DIR [OUT_DIR]
"""
import json
import pathlib
import re
import subprocess
import sys

PAPER = {  # Table 2: Field, Planned, Route, Obstacles
    "seq01": (168.0, 156.3, 180.0, 0.0),
    "seq02": (196.1, 190.6, 221.2, 0.0),
    "seq03": (372.7, 304.2, 356.3, 7.5),
    "seq04": (948.2, 711.9, 837.2, 65.2),
    "seq05": (1640.9, 1397.9, 1614.1, 98.5),
}
SITES = ["seq01", "seq02", "seq03", "seq04", "seq05", "pv15"]


def main():
    build = pathlib.Path(sys.argv[1])
    out_root = pathlib.Path(sys.argv[2] if len(sys.argv) > 2 else "/tmp/swath_plan_sites")
    repo = pathlib.Path(__file__).resolve().parents[2]
    swath = build / "bin" / "swath"
    rows = []
    for site in SITES:
        out = out_root / site
        proc = subprocess.run(["/usr/bin/time", "-v", str(swath), "plan", str(repo / "sites" / site), "-o", str(out)],
                              capture_output=True, text=True)
        if proc.returncode != 0:
            rows.append((site, None, proc.stderr.strip().splitlines()[-1:] or ["failed"]))
            continue
        wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", proc.stderr)
        secs = (int(wall.group(1) or 0) * 3600 + int(wall.group(2)) * 60 + float(wall.group(3))) if wall else float("nan")
        rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)
        plan = json.loads((out / "plan.json").read_text())
        rows.append((site, plan, (secs, int(rss.group(1)) / 1024 if rss else float("nan"))))

    print("| Site | Field m² (paper) | Planned m² (paper) | Route m (paper) | Obstacles m² (paper) "
          "| Admissible m² | Planned / A | Route / Planned (paper) |")
    print("|---|---|---|---|---|---|---|---|")
    for site, plan, _ in rows:
        if plan is None:
            print(f"| {site} | failed | | | | | | |")
            continue
        p = PAPER.get(site)
        def both(ours, i):
            return f"{ours:.1f} ({p[i]:.1f})" if p else f"{ours:.1f}"
        ratio = plan["length_per_planned_m2"]
        paper_ratio = f" ({p[2] / p[1]:.3f})" if p else ""
        print(f"| {site} | {both(plan['field_area_m2'], 0)} | {both(plan['planned_area_m2'], 1)} "
              f"| {both(plan['route_length_m'], 2)} | {both(plan['obstacle_area_m2'], 3)} "
              f"| {plan['admissible_area_m2']:.1f} | {plan['planned_area_m2'] / plan['admissible_area_m2']:.4f} "
              f"| {ratio:.3f}{paper_ratio} |")
    print()
    print("| Site | swaths | cells | headland passes | flagged links | waypoints | route.swr bytes | B/waypoint "
          "| prepare s | planning s | whole process s | peak RSS MiB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for site, plan, extra in rows:
        if plan is None:
            print(f"| {site} | failed: {extra[0]} |||||||||||")
            continue
        secs, rss = extra
        print(f"| {site} | {plan['swaths']} | {plan['cells']} | {plan['headland_passes']} | {plan['flagged_links']} "
              f"| {plan['waypoints']} | {plan['route_bytes']} | {plan['route_bytes'] / plan['waypoints']:.2f} "
              f"| {plan['prepare_time_s']:.2f} | {plan['planning_time_s']:.2f} | {secs:.2f} | {rss:.0f} |")


if __name__ == "__main__":
    main()
