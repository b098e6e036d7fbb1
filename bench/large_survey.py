#!/usr/bin/python3
"""Writes a large survey built from examples/van_two_stations.yaml's first station, for the size
limits' timings (docs/performance.md, "Size limits"):

    bench/large_survey.py SHAPE N > survey.yaml

SHAPE is one of
  shared     N stations, each sighting the 12 markers and one shared target (its rows copied);
  own        N stations, each sighting the markers and a target of its own, and one more
             station sighting the shared target;
  markers    two stations as `shared`, and N more markers that nobody sights;
  uncertain  the same with N uncertain markers (sigma_mm: 1) that nobody sights.
"""
import pathlib
import sys

EXAMPLE = pathlib.Path(__file__).resolve().parent.parent / "examples" / "van_two_stations.yaml"


def main() -> int:
    if len(sys.argv) != 3 or sys.argv[1] not in ("shared", "own", "markers", "uncertain"):
        print(__doc__, file=sys.stderr)
        return 2
    shape, n = sys.argv[1], int(sys.argv[2])
    text = EXAMPLE.read_text()
    head = text.split("markers:\n")[0]
    markers = text.split("markers:\n")[1].split("targets:")[0]
    first = text.split("  - name: TS1\n")[1].split("  - name: TS2")[0]
    rows = [line for line in first.splitlines() if line.strip().startswith("- [M")]
    target_row = next(line for line in first.splitlines() if line.strip().startswith("- [S1"))
    out = [head, "tilt: {roll: 0.323, pitch: -0.5659, sigma: 0.0111}\n", "markers:\n", markers]
    if shape in ("markers", "uncertain"):
        for i in range(n):
            xyz = f"[{i * 0.001:.3f}, 5, 5]"
            out.append(f"  X{i}: {{xyz: {xyz}, sigma_mm: 1}}\n" if shape == "uncertain" else f"  X{i}: {xyz}\n")
    out.append("targets:\n  S1: ~\n")
    if shape == "own":
        out.extend(f"  P{i}: ~\n" for i in range(n))
    out.append("stations:\n")
    stations = n if shape in ("shared", "own") else 2
    for i in range(stations):
        own = [target_row.replace("S1", f"P{i}")] if shape == "own" else [target_row]
        out.append(f"  - name: T{i}\n    observations:\n" + "\n".join(rows + own) + "\n")
    if shape == "own":
        out.append("  - name: TX\n    observations:\n" + "\n".join(rows + [target_row]) + "\n")
    out.append("sensors:\n  GNSS1: {point: S1, offset: [0, 0, 0]}\n")
    sys.stdout.write("".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
