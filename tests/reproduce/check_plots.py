#!/usr/bin/python3
"""tools/plot.py on produced CSVs: every figure of each spec becomes a valid PNG (signature, chunks with
good CRCs, IHDR first, IEND last, image data that inflates to the size IHDR declares), a spec naming
a column the CSV lacks is refused with exit 2 and the column named, and a panel of round-off (values at
most 1e-9 of the figure's largest of their dimension: the finger's z in Fig. 3) says "round-off" instead
of drawing noise, while exact zeros and small real values are drawn.

Usage: check_plots.py PLOT_PY DIR SPEC...
"""
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

from claims import claim, failures  # tests/reproduce/claims.py, beside this script


def png_problem(path):
    """None for a valid PNG, else what is wrong."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return "no PNG signature"
    chunks, at = [], 8
    while at < len(data):
        if at + 12 > len(data):
            return "truncated chunk"
        (length,) = struct.unpack(">I", data[at:at + 4])
        kind, body = data[at + 4:at + 8], data[at + 8:at + 8 + length]
        (crc,) = struct.unpack(">I", data[at + 8 + length:at + 12 + length])
        if zlib.crc32(kind + body) != crc:
            return f"bad CRC in {kind!r}"
        chunks.append((kind, body))
        at += 12 + length
    if not chunks or chunks[0][0] != b"IHDR" or chunks[-1][0] != b"IEND":
        return "IHDR not first or IEND not last"
    width, height, depth, colour = struct.unpack(">IIBB", chunks[0][1][:10])
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[colour]
    pixels = zlib.decompress(b"".join(body for kind, body in chunks if kind == b"IDAT"))
    if width == 0 or height == 0 or len(pixels) != height * (1 + width * channels * depth // 8):
        return f"image data do not match {width} x {height}"
    return None


def main():
    plot, directory, specs = sys.argv[1], sys.argv[2], sys.argv[3:]
    for spec in specs:
        with open(spec) as f:
            expected = [os.path.join(directory, fig["png"]) for fig in json.load(f)["figures"]]
        for png in expected:  # a PNG left by an earlier run must not pass for this one
            if os.path.exists(png):
                os.remove(png)
        run = subprocess.run([sys.executable, plot, spec, "--dir", directory], capture_output=True, text=True)
        claim(run.returncode == 0, f"{os.path.basename(spec)}: plot.py exits 0 {run.stderr.strip()}".strip())
        if os.path.basename(spec) == "finger_fig2_3.json":
            figure = next(i for i, fig in enumerate(json.load(open(spec))["figures"]) if fig["png"] == "finger_fig3.png")
            said = f"figures[{figure}].panels[2] (fingertip position in z-axis): round-off"
            claim(said in run.stdout, f"finger_fig3.png: the z panel is marked round-off ('{said}' in plot.py's output)")
        for png in expected:
            problem = png_problem(png) if os.path.exists(png) else "missing"
            claim(problem is None, f"{png}: a valid PNG{'' if problem is None else ' - ' + problem}")

    with tempfile.TemporaryDirectory() as tmp:
        with open(os.path.join(tmp, "a.csv"), "w") as f:
            f.write("time_s,x_m\n0,1\n1,2\n")
        bad = os.path.join(tmp, "bad.json")
        with open(bad, "w") as f:
            json.dump({"figures": [{"csv": "a.csv", "png": "a.png", "caption": "c"}],
                       "panels": [{"x": "time_s", "y": ["q1_rad"]}]}, f)
        run = subprocess.run([sys.executable, plot, bad, "--dir", tmp], capture_output=True, text=True)
        claim(run.returncode == 2 and "column 'q1_rad' is not in" in run.stderr,
              f"a spec naming a missing column is refused: exit {run.returncode}, {run.stderr.strip()}")

    with tempfile.TemporaryDirectory() as tmp:
        with open(os.path.join(tmp, "r.csv"), "w") as f:
            f.write("iteration,x_m,z_m,zero_m,small_m\n0,0.09,1e-17,0,1e-6\n1,0.08,-2e-17,0,-1e-6\n")
        spec = os.path.join(tmp, "r.json")
        with open(spec, "w") as f:
            json.dump({"figures": [{"csv": "r.csv", "png": "r.png", "caption": "c"}],
                       "panels": [{"x": "iteration", "y": [name], "unit": "mm"}
                                  for name in ("x_m", "z_m", "zero_m", "small_m")]}, f)
        run = subprocess.run([sys.executable, plot, spec, "--dir", tmp], capture_output=True, text=True)
        marked = [i for i in range(4) if f"panels[{i}] (): round-off" in run.stdout]
        claim(run.returncode == 0 and marked == [1] and "|values| ≤ 2.0e-14 mm" in run.stdout,
              f"round-off (z of 2e-17 m beside x of 0.09 m) is marked, zeros and 1e-6 m are drawn: panels {marked} "
              f"marked; {run.stdout.strip()}")

    if failures:
        print(f"{len(failures)} check(s) failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
