#!/usr/bin/env python3
"""Wall time of `phong inspect` and `phong snapshot` on every glTF file of the shared
corpus's real models, for one or more builds of phong, as a Markdown table.

    python3 tools/command_times.py --build before=/tmp/phong-before \
        --build after=target/release/phong --runs 5 [--shared ../shared]

The builds take turns run by run (so that a drift of the machine touches them alike), and
each cell is the median of the runs. The snapshot is the default 1280x720 render, written
to a temporary folder; NODEVICE_SELECT=1 keeps Mesa's device-selection layer quiet.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def gltf_files(root):
    found = []
    for folder, _, names in os.walk(root):
        for name in names:
            if name.endswith((".gltf", ".glb")):
                found.append(os.path.join(folder, name))
    return sorted(found)


def timed(command, env):
    start = time.perf_counter()
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    took = time.perf_counter() - start
    return took, done.returncode, done.stderr.decode(errors="replace")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", action="append", required=True, help="LABEL=PATH of a phong binary")
    ap.add_argument("--shared", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared"))
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    builds = [b.split("=", 1) for b in args.build]
    files = gltf_files(os.path.join(args.shared, "gltf", "real"))
    if not files:
        sys.exit("no glTF files under %s/gltf/real" % args.shared)
    env = dict(os.environ, NODEVICE_SELECT="1")
    out_dir = tempfile.mkdtemp(prefix="phong-times-")
    commands = {
        "inspect": lambda exe, f: [exe, "inspect", f],
        "snapshot": lambda exe, f: [exe, "snapshot", f, "-o", os.path.join(out_dir, "s.png"), "--force"],
    }
    # times[command][label][file] = [seconds, ...]
    times = {c: {label: {f: [] for f in files} for label, _ in builds} for c in commands}
    for f in files:
        for command, argv in commands.items():
            for _ in range(args.runs):
                for label, exe in builds:
                    took, rc, err = timed(argv(exe, f), env)
                    if rc != 0:
                        print("%s %s %s failed (%d): %s" % (label, command, f, rc, err.strip()[-300:]),
                              file=sys.stderr)
                    times[command][label][f].append(took)
    labels = [label for label, _ in builds]
    header = ["file"]
    for command in commands:
        header += ["%s %s (ms)" % (command, label) for label in labels]
        if len(labels) == 2:
            header.append("%s %s/%s" % (command, labels[1], labels[0]))
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" + "---:|" * (len(header) - 1))
    totals = {c: {label: 0.0 for label in labels} for c in commands}
    for f in files:
        row = [os.path.relpath(f, os.path.join(args.shared, "gltf", "real"))]
        for command in commands:
            medians = [statistics.median(times[command][label][f]) for label in labels]
            for label, m in zip(labels, medians):
                totals[command][label] += m
            row += ["%.1f" % (m * 1e3) for m in medians]
            if len(labels) == 2:
                row.append("%.2f" % (medians[1] / medians[0]))
        print("| " + " | ".join(row) + " |")
    row = ["**all files**"]
    for command in commands:
        row += ["**%.0f**" % (totals[command][label] * 1e3) for label in labels]
        if len(labels) == 2:
            row.append("**%.2f**" % (totals[command][labels[1]] / totals[command][labels[0]]))
    print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
