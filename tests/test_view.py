#!/usr/bin/python3
"""handarm-run view in a real headless browser (Debian's chromium): the page of a run at #t=2.0 draws every
frame where handarm-kin fk puts it at that row's measured q (<= 1e-6 m), its screenshot is not blank and has
the robot's pixels where the page's projection of the frames says, and the ground grid; a user URDF with an
STL mesh is drawn and its OBJ mesh in the colour of its visual;
bad input (not a run, no state.csv, a missing mesh) is exit 2 with a clear message, and the page of a run
cut off half-way shows the rows it logged. The Puma + finger framed on its task (#frame=task, the keys f and r)
shows the fingertip's paths large; a UR5 + Allegro run of 22 joints in a browser without WebGL says so and
still shows the frames, the status, the plots and every joint's name, and a name clicked (or #solo=) is
plotted alone.

Usage: test_view.py HANDARM_RUN HANDARM_KIN CONFIG_DIR [live]
With `live` (run in a private network namespace): handarm-run CONFIG --inproc --view serves the page and
its rows while the run goes, the latest row advances, and nothing listens on an address but loopback; at a
terminal a finished lockstep run keeps serving its page until Ctrl-C and then exits with the run's code.
"""
import base64
import csv
import html
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import urllib.request
import zlib

import yaml

RUN, KIN, CONFIGS = sys.argv[1:4]
LIVE = sys.argv[4:] == ["live"]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
failures = []


def expect(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAILED: {what}", file=sys.stderr)
    return condition


def handarm_run(*arguments, timeout=120):
    return subprocess.run([RUN, *arguments], capture_output=True, text=True, timeout=timeout)


def browse(url, *options):
    """Runs headless chromium on `url` (WebGL on SwiftShader, no GPU; later options win); its stdout, and on
    stderr its log with the page's console."""
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", "--no-first-run", "--hide-scrollbars", f"--user-data-dir={profile}",
             "--window-size=1200,800", "--virtual-time-budget=4000", "--enable-logging=stderr", "--v=0", *options,
             url], capture_output=True, text=True, timeout=180)


def chromium(url, *options):
    return browse(url, *options).stdout


def exposed(dom, element):
    found = re.search(f'<pre id="{element}"[^>]*>(.*?)</pre>', dom, re.S)
    return json.loads(html.unescape(found.group(1))) if found and found.group(1).strip() else None


def read_png(path):
    """(width, height, rows of RGB(A) bytes) of an 8-bit PNG."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    at, chunks, header = 8, [], None
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            chunks.append(body)
        at += 12 + length
    width, height, depth, colour = header[:4]
    assert depth == 8 and colour in (2, 6), header
    channels = 3 if colour == 2 else 4
    raw = zlib.decompress(b"".join(chunks))
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            left = line[i - channels] if i >= channels else 0
            up, corner = previous[i], previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + left) & 255
            elif kind == 2:
                line[i] = (line[i] + up) & 255
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                line[i] = (line[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else corner)) & 255
        rows.append(line)
        previous = line
    return width, height, channels, rows


def state_row(folder, time_s):
    """The last row of state.csv at or before time_s."""
    with open(os.path.join(folder, "state.csv")) as table:
        chosen = None
        for row in csv.DictReader(table):
            if float(row["t_s"]) <= time_s:
                chosen = row
    return chosen


def fk(robot, frame, q):
    done = subprocess.run([KIN, "fk", "--urdf", robot, "--frame", frame, "--q", ",".join(q)], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)["position"]


def check_page_against_kinematics(folder, robot, joints, time_s):
    dom = chromium(f"file://{folder}/view.html#t={time_s}&size=800x600", "--dump-dom")
    drawn = exposed(dom, "handarm-frames")
    if not expect(drawn is not None, f"{folder}: the page exposes no frames (chromium gave {len(dom)} bytes)"):
        return None
    check_frames(folder, robot, joints, time_s, drawn)
    return drawn


def check_frames(folder, robot, joints, time_s, drawn):
    """The page's frames at `time_s` are handarm-kin fk's at that row's measured q."""
    row = state_row(folder, time_s)
    expect(abs(drawn["t"] - float(row["t_s"])) < 1e-12, f"the page is at t {drawn['t']}, the state row at {row['t_s']}")
    q = [row[f"q_{joint}_rad"] if f"q_{joint}_rad" in row else row[f"q_{joint}_m"] for joint in joints]
    worst = 0.0
    for frame, position in drawn["frames"].items():
        expected = fk(robot, frame, q)
        worst = max(worst, max(abs(a - b) for a, b in zip(position, expected)))
    expect(worst <= 1e-6, f"{folder}: a frame drawn {worst} m from handarm-kin fk's")
    print(f"{os.path.basename(folder)}: {len(drawn['frames'])} frames at t {drawn['t']} s, worst {worst:.2e} m off fk")


def check_screenshot(folder, drawn, time_s):
    png = os.path.join(folder, "shot.png")
    chromium(f"file://{folder}/view.html#t={time_s}&size=800x600", f"--screenshot={png}")
    if not expect(os.path.exists(png), "chromium wrote no screenshot"):
        return
    width, height, channels, rows = read_png(png)
    background = tuple(rows[2][0:3])  # the view's top-left corner: the clear colour
    left = int(round(drawn["canvas_left"]))

    def differs(x, y):
        return 0 <= x < width and 0 <= y < height and tuple(rows[y][channels * x:channels * x + 3]) != background

    canvas_w, canvas_h = drawn["canvas"]
    inked = sum(differs(x, y) for y in range(0, canvas_h, 8) for x in range(left, left + canvas_w, 8))
    expect(inked > 50, f"the screenshot's view is blank ({inked} of its sampled pixels differ from the background)")
    # Where the page projects the frames there is the robot: most frames have drawn pixels within 6 px.
    near = 0
    for name, (px, py) in drawn["pixels"].items():
        x, y = int(round(px)) + left, int(round(py))
        near += any(differs(x + dx, y + dy) for dx in range(-6, 7, 2) for dy in range(-6, 7, 2))
    expect(near >= 0.8 * len(drawn["pixels"]), f"only {near} of {len(drawn['pixels'])} frames have the robot's pixels")
    # The ground grid: its lines' colour (0xd4d4ce, unlit) over much of the floor around the robot.
    grid = sum(tuple(rows[y][channels * x:channels * x + 3]) == (0xd4, 0xd4, 0xce)
               for y in range(canvas_h) for x in range(left, left + canvas_w))
    expect(grid >= 2000, f"the view has no ground grid: {grid} pixels of its lines' colour")


def joints_of(folder):
    return [joint["name"] for joint in json.load(open(os.path.join(folder, "run.json")))["robot"]["joints"]]


def write_stl(path):
    """A binary STL of a small tetrahedron."""
    vertices = [(0, 0, 0), (0.05, 0, 0), (0, 0.05, 0), (0, 0, 0.05)]
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    with open(path, "wb") as stl:
        stl.write(b"\0" * 80 + struct.pack("<I", len(faces)))
        for face in faces:
            stl.write(struct.pack("<3f", 0, 0, 0))
            for index in face:
                stl.write(struct.pack("<3f", *vertices[index]))
            stl.write(b"\0\0")


def write_obj(path):
    """An OBJ of the box [0, 0.1] x [-0.015, 0.015]^2, around a planar4 link's cylinder, its faces as quads."""
    corners = [(x, y, z) for z in (-0.015, 0.015) for y in (-0.015, 0.015) for x in (0, 0.1)]
    faces = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]
    with open(path, "w") as obj:
        obj.writelines(f"v {x} {y} {z}\n" for x, y, z in corners)
        obj.writelines("f " + " ".join(map(str, face)) + "\n" for face in faces)


def page_data(folder):
    """The data view.html carries: {"run": ..., "series": ...}."""
    page = open(os.path.join(folder, "view.html")).read()
    found = re.search(r'<script id="handarm-data" type="application/json">(.*?)</script>', page, re.S)
    return json.loads(found.group(1))


def check_mesh_colour(folder, obj_path, rgba):
    """The page carries the OBJ's bytes and its visual's colour, and draws it in that colour: the screenshot
    has pixels of its hue (cyan: red well below green and blue), which nothing else on the page has."""
    robot = page_data(folder)["run"]["robot"]
    meshes = [i for i, mesh in enumerate(robot["meshes"]) if mesh["format"] == "obj"]
    expect(len(meshes) == 1 and base64.b64decode(robot["meshes"][meshes[0]]["data"]) == open(obj_path, "rb").read(),
           f"the page does not carry the OBJ's bytes once: {[mesh['format'] for mesh in robot['meshes']]}")
    shapes = [shape for frame in robot["frames"] for shape in frame["shapes"]
              if shape["type"] == "mesh" and meshes and shape["mesh"] == meshes[0]]
    expect(len(shapes) == 1 and all(abs(a - b) < 1e-6 for a, b in zip(shapes[0].get("rgba", []), rgba)) and
           len(shapes[0].get("rgba", [])) == 4, f"the OBJ's shape and colour on the page: {shapes}")
    png = os.path.join(folder, "shot.png")
    chromium(f"file://{folder}/view.html#t=2.0&size=800x600", f"--screenshot={png}")
    if not expect(os.path.exists(png), "chromium wrote no screenshot of the OBJ"):
        return
    width, height, channels, rows = read_png(png)
    cyan = 0
    for row in rows:
        for x in range(width):
            r, g, b = row[channels * x:channels * x + 3]
            cyan += g > 60 and b > 60 and r < 0.5 * g and r < 0.5 * b and abs(g - b) < 0.2 * g
    expect(cyan >= 100, f"the OBJ is not drawn in its colour: {cyan} cyan pixels")
    print(f"{os.path.basename(folder)}: the OBJ drawn with {cyan} pixels of its colour")


# The test's steps on a page, once its script has run: a key pressed or a name of the legend clicked; before the
# first and after each, what the page exposes and its URL's fragment noted into #test-steps.
STEPS_SCRIPT = """(() => {
  const exposed = (id) => JSON.parse(document.getElementById(id).textContent);
  const noted = [];
  const note = () => noted.push({ hash: location.hash, frames: exposed('handarm-frames'),
                                  panel: exposed('handarm-panel') });
  note();
  for (const step of STEPS) {
    if (step.key) document.body.dispatchEvent(new KeyboardEvent('keydown', { key: step.key, bubbles: true }));
    else [...document.querySelectorAll('#legend span')].find((name) => name.textContent === step.click).click();
    note();
  }
  const element = document.body.appendChild(document.createElement('pre'));
  element.id = 'test-steps';
  element.hidden = true;
  element.textContent = JSON.stringify(noted);
})();"""


def with_steps(folder, steps):
    """A copy of the run's page that takes `steps` (STEPS_SCRIPT) after its own script; its path."""
    before, body, after = open(os.path.join(folder, "view.html")).read().rpartition("</body>")
    path = os.path.join(folder, "steps.html")
    script = STEPS_SCRIPT.replace("STEPS", json.dumps(steps))
    open(path, "w").write(f"{before}<script>{script}</script>\n{body}{after}")
    return path


def check_task_framing(work):
    """configs/default.yaml, 3 s of it: framed on the whole robot the fingertip's paths are a few pixels of the
    view; framed on the task (#frame=task; the key f, which writes it into the URL) they span much of it; the
    key r frames the robot again. The measure: the diagonal of the paths' pixel box over the view's height."""
    folder = os.path.join(work, "default")
    done = handarm_run(os.path.join(CONFIGS, "default.yaml"), "--inproc", "--output", folder, "--set", "run.duration=3")
    assert done.returncode == 0, done.stderr
    done = handarm_run("view", folder)
    assert done.returncode == 0, done.stderr

    def share(drawn):
        left, top, right, bottom = drawn["paths"]
        return math.hypot(right - left, bottom - top) / drawn["canvas"][1]

    linked = exposed(chromium(f"file://{folder}/view.html#t=2.0&size=800x600&frame=task", "--dump-dom"),
                     "handarm-frames")
    steps = exposed(chromium(f"file://{with_steps(folder, [{'key': 'f'}, {'key': 'r'}])}#t=2.0&size=800x600",
                             "--dump-dom"), "test-steps")
    if not expect(linked and linked["paths"] and steps and len(steps) == 3,
                  f"the Puma's pages expose no paths: {linked and linked['paths']}, {steps and len(steps)} steps"):
        return
    robot, task, back = (step["frames"] for step in steps)
    expect(share(robot) < 0.15, f"on the whole robot the task's paths span {share(robot):.2f} of the view")
    expect(share(linked) > 0.4, f"#frame=task: the task's paths span only {share(linked):.2f} of the view")
    expect(share(task) > 0.4 and "frame=task" in steps[1]["hash"],
           f"the key f: the paths span {share(task):.2f} of the view, the URL's fragment is {steps[1]['hash']!r}")
    expect(share(back) < 0.15 and "frame" not in steps[2]["hash"],
           f"the key r: the paths span {share(back):.2f} of the view, the URL's fragment is {steps[2]['hash']!r}")
    print(f"default: the task's paths span {share(robot):.2f} of the view on the robot, {share(linked):.2f} "
          f"with #frame=task, {share(task):.2f} after f, {share(back):.2f} after r")


def inked_columns(rows, channels, box):
    """The share of the columns of a plot's box (px: left, top, right, bottom; its 1 px border left out) in a
    screenshot that have a pixel neither white nor its cursor's red: what the plot drew."""
    left, top, right, bottom = (int(round(v)) for v in box)
    inked = 0
    for x in range(left + 2, right - 2):
        inked += any(tuple(rows[y][channels * x:channels * x + 3]) not in ((255, 255, 255), (204, 0, 0))
                     for y in range(top + 2, bottom - 2))
    return inked / (right - left - 4)


def check_without_webgl(work):
    """A UR5 with an Allegro hand, all its 22 joints in the run (the hand group all 16 of the hand's), in
    chromium without WebGL (--disable-webgl): the page says so where the 3-D view would be, with no uncaught
    error, no Save PNG, the frames where handarm-kin fk puts them (no pixels), the status at the row's time and
    the plots drawn. Every joint's name is in the legend inside the panel; #solo=NAME plots that joint alone
    on its own range, the other names grey; a click on it plots all again, a click on another that one alone
    (and writes #solo=)."""
    folder = os.path.join(work, "ur5_allegro")
    os.makedirs(folder)
    real = os.path.abspath(os.path.join(CONFIGS, "real"))
    description = yaml.safe_load(open(os.path.join(real, "robots", "ur5_allegro.yaml")))
    description["package_paths"] = [os.path.normpath(os.path.join(real, "robots", path))
                                    for path in description["package_paths"]]
    description["groups"]["hand"] = [f"allegro_joint_{i}.0" for i in range(16)]
    robot = os.path.join(folder, "robot.yaml")
    yaml.safe_dump(description, open(robot, "w"))
    config = yaml.safe_load(open(os.path.join(real, "ur5_allegro_index_line.yaml")))
    config["robot"] = robot
    config["controller"]["hand_group"] = "hand"
    yaml.safe_dump(config, open(os.path.join(folder, "run.yaml"), "w"))
    out = os.path.join(folder, "out")
    done = handarm_run(os.path.join(folder, "run.yaml"), "--inproc", "--output", out, "--set", "run.duration=1")
    assert done.returncode == 0, done.stderr
    done = handarm_run("view", out)
    assert done.returncode == 0, done.stderr
    joints = joints_of(out)
    expect(len(joints) == 22, f"the UR5 + Allegro run has {len(joints)} joints, not 22")
    solo = "allegro_joint_1.0"
    png = os.path.join(out, "shot.png")
    done = browse(f"file://{with_steps(out, [{'click': solo}, {'click': joints[0]}])}#t=0.5&solo={solo}",
                  "--disable-webgl", "--window-size=1200,1000", "--dump-dom", f"--screenshot={png}")
    dom, console = done.stdout, [line for line in done.stderr.splitlines() if ":CONSOLE" in line]
    steps = exposed(dom, "test-steps")
    if not expect(steps and len(steps) == 3 and os.path.exists(png),
                  f"the page without WebGL took {steps and len(steps)} of 3 steps; console: {console}"):
        return

    # Without WebGL: said so, the rest drawn.
    expect(not any("Uncaught" in line for line in console), f"an uncaught error without WebGL: {console}")
    notice = re.search(r'<div id="no-webgl"( hidden="")?>(.*?)</div>', dom, re.S)
    expect(notice and not notice.group(1) and "No WebGL" in notice.group(2) and
           "hardware acceleration" in notice.group(2), f"the page without WebGL does not say so: {notice and notice.group(0)[:200]!r}")
    expect(re.search(r'<button id="png"[^>]* hidden', dom), "the page without WebGL offers Save PNG")
    drawn = steps[0]["frames"]
    expect(drawn["pixels"] is None, "the page without WebGL has pixels of the frames")
    check_frames(out, robot, joints, 0.5, drawn)
    status = re.search(r'<div id="status">(.*?)</div>', dom, re.S)
    time_s = float(state_row(out, 0.5)["t_s"])
    expect(status and status.group(1).startswith(f"t {time_s:.3f} s"),
           f"the status without WebGL: {status and status.group(1)!r}, not at t {time_s:.3f} s")
    width, height, channels, rows = read_png(png)
    panel = steps[0]["panel"]
    for name, plot in panel["plots"].items():
        share = inked_columns(rows, channels, plot["box"])
        expect(share > 0.9, f"the {name} plot without WebGL is blank: {share:.2f} of its columns drawn")

    # The legend: every name, inside the panel.
    left, top, right, bottom = panel["panel"]
    outside = [entry["name"] for entry in panel["legend"]
               if not (left <= entry["box"][0] and entry["box"][2] <= right and top <= entry["box"][1]
                       and entry["box"][3] <= bottom)]
    legend = re.search(r'<div id="legend"[^>]*>(.*?)</div>', dom, re.S)
    listed = re.findall(r"<span[^>]*>(.*?)</span>", legend.group(1)) if legend else []
    expect(listed == joints and [entry["name"] for entry in panel["legend"]] == joints,
           f"the legend's names {listed} are not the run's joints {joints}")
    expect(not outside, f"{len(outside)} of the legend's names are outside the panel {panel['panel']}: {outside}")

    # Soloed: by the link, then a click on it (all again), then on the first joint.
    def span(names):
        values = [float(row[f"q_{name}_rad"]) for row in csv.DictReader(open(os.path.join(out, "state.csv")))
                  for name in names]
        return [min(values), max(values)]

    def plotted(step, names, what):
        joints_plot = step["panel"]["plots"]["joints"]
        grey = [entry["name"] for entry in step["panel"]["legend"] if entry["colour"] == "rgb(204, 204, 204)"]
        expected = span(names)
        expect(joints_plot["curves"] == names and grey == [name for name in joints if name not in names] and
               all(abs(a - b) <= 1e-6 * max(1, abs(b)) for a, b in zip(joints_plot["span"], expected)),
               f"{what}: the joints plot drew {joints_plot['curves'][:3]}... ({len(joints_plot['curves'])}) on "
               f"{joints_plot['span']}, not {names[:3]}... on {expected}; grey {grey[:3]}...")

    plotted(steps[0], [solo], f"#solo={solo}")
    plotted(steps[1], joints, f"a click on {solo}")
    expect("solo" not in steps[1]["hash"], f"a click on the soloed joint leaves the fragment {steps[1]['hash']!r}")
    plotted(steps[2], [joints[0]], f"a click on {joints[0]}")
    expect(f"solo={joints[0]}" in steps[2]["hash"], f"a click on {joints[0]}: the fragment is {steps[2]['hash']!r}")
    print(f"ur5_allegro without WebGL: {len(joints)} joints in the legend within the panel, {solo} alone on "
          f"{steps[0]['panel']['plots']['joints']['span']}, all on {steps[1]['panel']['plots']['joints']['span']}")


def static_checks(work):
    # The memo's planar line, 2.5 s of it.
    planar = os.path.join(work, "planar")
    done = handarm_run(os.path.join(CONFIGS, "planar_line.yaml"), "--inproc", "--output", planar,
                       "--set", "run.duration=2.5")
    assert done.returncode == 0, done.stderr
    done = handarm_run("view", planar)
    expect(done.returncode == 0 and done.stdout.strip() == os.path.join(planar, "view.html"),
           f"handarm-run view: exit {done.returncode}, printed {done.stdout!r} {done.stderr!r}")
    page = open(os.path.join(planar, "view.html")).read()
    expect("http://" not in page.split('id="handarm-data"')[0] and "<script src" not in page,
           "the page loads something from elsewhere")
    robot = os.path.join(CONFIGS, "robots", "planar4.urdf")
    drawn = check_page_against_kinematics(planar, robot, joints_of(planar), 2.0)
    if drawn:
        check_screenshot(planar, drawn, 2.0)

    # A user's URDF with an STL mesh on its tip and a cyan OBJ around link3: drawn, the OBJ in its colour; the
    # mesh missing: exit 2 naming it.
    user = os.path.join(work, "user")
    os.makedirs(user)
    cyan = [0.05, 0.75, 0.75, 1.0]
    urdf = open(robot).read().replace(
        '<link name="tip">', '<link name="tip">\n    <visual><geometry><mesh filename="meshes/tip.stl"/></geometry></visual>', 1)
    urdf = urdf.replace(
        '<link name="link3">', '<link name="link3">\n    <visual><geometry><mesh filename="meshes/link3.obj"/></geometry>'
        f'<material name="cyan"><color rgba="{" ".join(map(str, cyan))}"/></material></visual>', 1)
    expect('meshes/tip.stl' in urdf and 'meshes/link3.obj' in urdf,
           "planar4.urdf has no <link name=\"tip\"> or <link name=\"link3\"> to put a mesh on")
    open(os.path.join(user, "robot.urdf"), "w").write(urdf)
    os.makedirs(os.path.join(user, "meshes"))
    write_stl(os.path.join(user, "meshes", "tip.stl"))
    write_obj(os.path.join(user, "meshes", "link3.obj"))
    open(os.path.join(user, "robot.yaml"), "w").write("urdf: robot.urdf\ngroups:\n  arm: [joint1, joint2]\n"
                                                       "  finger: [joint3, joint4]\n")
    config = open(os.path.join(CONFIGS, "planar_line.yaml")).read().replace("robot: robots/planar4.yaml",
                                                                            "robot: robot.yaml")
    open(os.path.join(user, "run.yaml"), "w").write(config)
    user_run = os.path.join(user, "out")
    done = handarm_run(os.path.join(user, "run.yaml"), "--inproc", "--output", user_run, "--set", "run.duration=2.5")
    if expect(done.returncode == 0, f"the user URDF's run: {done.stderr}"):
        done = handarm_run("view", user_run)
        expect(done.returncode == 0, f"view of the user URDF's run: exit {done.returncode} {done.stderr}")
        check_page_against_kinematics(user_run, os.path.join(user, "robot.urdf"), joints_of(user_run), 2.0)
        check_mesh_colour(user_run, os.path.join(user, "meshes", "link3.obj"), cyan)
        os.remove(os.path.join(user, "meshes", "tip.stl"))
        done = handarm_run("view", user_run)
        expect(done.returncode == 2 and "meshes/tip.stl" in done.stderr and "no such file" in done.stderr,
               f"a missing mesh: exit {done.returncode}, {done.stderr!r}")

    # Not a run folder; a run without state.csv.
    empty = os.path.join(work, "empty")
    os.makedirs(empty)
    done = handarm_run("view", empty)
    expect(done.returncode == 2 and done.stderr == f"handarm-run: '{empty}' is not a run folder: it has neither "
           "run.json nor run.yaml (give a run's output folder)\n", f"not a run: exit {done.returncode}, {done.stderr!r}")
    stateless = os.path.join(work, "stateless")
    shutil.copytree(planar, stateless)
    os.remove(os.path.join(stateless, "state.csv"))
    done = handarm_run("view", stateless)
    expect(done.returncode == 2 and done.stderr == f"handarm-run: '{stateless}' has no state.csv: the run logged no "
           "state to show\n", f"no state.csv: exit {done.returncode}, {done.stderr!r}")

    # A run cut off half-way (no run.json, its tables end early): the page shows what it logged.
    cut = os.path.join(work, "cut")
    shutil.copytree(planar, cut)
    os.remove(os.path.join(cut, "run.json"))
    for table in ("state.csv", "command.csv", "setpoint.csv"):
        lines = open(os.path.join(cut, table)).readlines()
        open(os.path.join(cut, table), "w").writelines(lines[:201] + [lines[201][:10]])  # a torn last line
    done = handarm_run("view", cut, "--config", os.path.join(CONFIGS, "planar_line.yaml"))
    expect(done.returncode == 0, f"view of a cut run: exit {done.returncode} {done.stderr}")
    dom = chromium(f"file://{cut}/view.html#t=5.0", "--dump-dom")
    drawn = exposed(dom, "handarm-frames")
    expect(drawn is not None and drawn["row"] == 199 and abs(drawn["t"] - 0.995) < 1e-9,
           f"the cut run's page is at {drawn and (drawn['row'], drawn['t'])}, not its last logged row 199 (0.995 s)")
    expect("the run logged 200 of" in dom, "the cut run's page does not say it shows 200 logged rows")

    check_task_framing(work)
    check_without_webgl(work)


def listening_addresses():
    """The local addresses of the TCP sockets listening in this network namespace (IPv4 and IPv6)."""
    addresses = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        if os.path.exists(table):
            for line in open(table).readlines()[1:]:
                fields = line.split()
                if fields[3] == "0A":
                    addresses.append(fields[1])
    return addresses


def live_checks(work):
    folder = os.path.join(work, "live")
    # 3 s in real time: long enough to see rows come in. What is checked is the view, not the deadlines: on a busy
    # machine a real-time run may miss more than run.max_missed_share's 5 % of them and fail for that alone.
    process = subprocess.Popen([RUN, os.path.join(CONFIGS, "planar_line.yaml"), "--inproc", "--view", "--output",
                                folder, "--set", "run.duration=3", "--set", "run.clock=realtime",
                                "--set", "run.max_missed_share=1"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = None
    deadline = time.time() + 60
    while url is None and time.time() < deadline:
        line = process.stdout.readline()
        found = re.search(r"view on (http://127\.0\.0\.1:\d+/)", line)
        url = found.group(1) if found else url
    if not expect(url is not None, "handarm-run --view printed no URL"):
        process.kill()
        return
    page = urllib.request.urlopen(url, timeout=10).read().decode()
    expect('id="handarm-data"' in page and '"live":true' in page, "the live page is not the view in live mode")
    rows = []
    for _ in range(40):
        chunk = json.loads(urllib.request.urlopen(url + "data?from=0", timeout=10).read())
        rows.append(chunk["rows"])
        if len(set(r for r in rows if r > 0)) >= 2:
            expect(len(chunk["q"]) == chunk["rows"] * 4 and chunk["t"][-1] is not None, "the data's rows are incomplete")
            break
        time.sleep(0.1)
    expect(len(set(r for r in rows if r > 0)) >= 2, f"the latest row did not advance: {rows}")
    listening = listening_addresses()
    loopback = ("0100007F:", "00000000000000000000000001000000:")
    expect(listening and all(address.startswith(loopback) for address in listening),
           f"something listens beside loopback: {listening}")
    out, err = process.communicate(timeout=60)
    expect(process.returncode == 0 and os.path.exists(os.path.join(folder, "view.html")),
           f"the live run: exit {process.returncode}, {err}")
    print(f"live: rows seen {sorted(set(rows))[:6]}..., listening {listening}")


def finished_run_checks(work):
    """At a terminal a lockstep run with --view, over before a browser could open, keeps serving its page until
    Ctrl-C (and says so); the exit code is still the run's."""
    import pty
    import signal
    folder = os.path.join(work, "lingering")
    leader, follower = pty.openpty()
    process = subprocess.Popen([RUN, os.path.join(CONFIGS, "planar_line.yaml"), "--inproc", "--view", "--output",
                                folder, "--set", "run.duration=0.5"], stdout=follower, stderr=follower)
    os.close(follower)
    said, deadline = b"", time.time() + 60
    while b"until Ctrl-C" not in said and time.time() < deadline:
        try:
            said += os.read(leader, 4096)
        except OSError:
            break
    found = re.search(rb"its view stays on (http://127\.0\.0\.1:\d+/) until Ctrl-C", said)
    if expect(found is not None, f"a finished lockstep run at a terminal does not say it keeps serving: {said!r}"):
        time.sleep(1.0)  # well after the run's end
        chunk = json.loads(urllib.request.urlopen(found.group(1).decode() + "data?from=0", timeout=10).read())
        expect(chunk["finished"] and chunk["rows"] == 101, f"the finished run's page: {chunk['rows']} rows, "
                                                           f"finished {chunk['finished']}")
    expect(process.poll() is None, "handarm-run did not wait for Ctrl-C")
    process.send_signal(signal.SIGINT)
    expect(process.wait(timeout=30) == 0, f"after Ctrl-C the exit code is the run's 0, not {process.returncode}")
    os.close(leader)


with tempfile.TemporaryDirectory() as work:
    if LIVE:
        live_checks(work)
        finished_run_checks(work)
    else:
        static_checks(work)
if failures:
    sys.exit(f"{len(failures)} check(s) failed")
print("ok")
