#!/usr/bin/python3
"""check_finger_figures.py fails on CSVs that break the paper's claims: copies of the produced CSVs with
MSDLS off the singular arc (q2 = 1e-6 rad from iteration 100 on), the switched solve cut short, and the
plant's MSDLS run bending joint 3 (1e-5 rad) and stopping 10 mm short of the goal.

Usage: check_finger_claims_fail.py CHECK_PY DIR
"""
import csv
import os
import shutil
import subprocess
import sys
import tempfile


def doctored(directory, figure, change):
    with open(os.path.join(directory, figure), newline="") as f:
        rows = list(csv.DictReader(f))
    rows = change(rows)
    with open(os.path.join(directory, figure), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def off_arc(rows):
    for row in rows[100:]:
        row["ffj_dh2_rad"] = "1e-6"
    return rows


def cut_short(rows):
    return rows[:-100]


def run_bent_and_short(rows):
    for row in rows[200:]:
        row["q_ffj_dh3_rad"] = "1e-5"
        row["error_mm"] = str(max(10.0, float(row["error_mm"])))
    return rows


def fail_as_expected(check, source, cases):
    """Runs CHECK (a list: the script and its arguments after the CSV folder) on copies of the CSVs in
    `source`, one (figure, change, expected failure lines) case at a time; True if each fails as expected."""
    ok = True
    for figure, change, expected in cases:
        with tempfile.TemporaryDirectory() as tmp:
            for name in os.listdir(source):
                if name.endswith(".csv"):
                    shutil.copy(os.path.join(source, name), tmp)
            doctored(tmp, figure, change)
            run = subprocess.run([sys.executable, check[0], tmp] + check[1:], capture_output=True, text=True)
            missing = [text for text in expected if text not in run.stdout]
            passed = run.returncode == 1 and not missing
            print(f"{'ok  ' if passed else 'FAIL'} {figure} {change.__name__}: exit {run.returncode}, "
                  f"missing failures {missing}")
            ok = ok and passed
    return ok


def main():
    check, source = sys.argv[1], sys.argv[2]
    cases = [("finger_fig3.csv", off_arc, ["FAIL MSDLS on the singular arc"]),
             ("finger_fig2.csv", cut_short,
              ["FAIL switched: reaches the goal", "FAIL similar iteration counts"]),
             ("finger_fig3_run.csv", run_bent_and_short,
              ["FAIL MSDLS through the plant: the measured tip within ε", "FAIL MSDLS through the plant: only q1 moves"])]
    return 0 if fail_as_expected([check], source, cases) else 1


if __name__ == "__main__":
    sys.exit(main())
