#!/usr/bin/env python3
"""The held-out tables against the accuracy targets, from the outputs bench-heldout.sh collects.

    python3 scripts/heldout_summary.py REPORT_DIR

REPORT_DIR holds templates.txt (bench_template --corpus heldout --rom N), keying.txt
(bench_keying_accuracy --held-out ...) and tracking-<performer>.txt (measure-tracking-corpus.sh per
held-out performer: icp_accuracy with the scan's template and the one refined by the trial). Any of
them may be missing; its tables are then left out. Prints markdown: per target the figure measured
and whether it is met, then the tables per body and motion, per segment and per joint.
"""
import glob
import os
import re
import sys

TARGETS = {
    "template_joint_mean": 2.0,   # cm
    "template_joint_worst": 4.0,  # cm
    "template_bone_mean": 1.0,    # cm, limb bones
    "segment_rmse": 3.0,          # degrees, torso, upper arms, forearms, thighs, shins
    "tracking_joints": 2.0,       # cm, mean
    "frames_ok": 95.0,            # per cent
    "ms_per_frame": 60.0,         # ms, 2 cores
    "keying_mean": 0.99,
    "keying_camera": 0.98,
}
METHOD = "hierarchical ICP, scan + trial template"
SEGMENTS = ["torso", "upper arms", "forearms", "thighs", "shins"]


def read_lines(path):
    with open(path, errors="replace") as f:
        return f.readlines()


def met(ok):
    return "met" if ok else "**not met**"


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def ratio(text):
    """'81 / 9 / 0' -> (ok, total)."""
    parts = [int(x) for x in re.findall(r"\d+", text)]
    return (parts[0], sum(parts)) if parts else (0, 0)


def parse_templates(path):
    if not os.path.exists(path):
        return None
    out = {"joints": []}
    in_table = False
    for line in read_lines(path):
        m = re.match(r"summary: joint centres mean ([\d.]+) cm, worst ([\d.]+) cm; limb bone lengths mean ([\d.]+) cm, "
                     r"worst ([\d.]+) cm; (\d+) of (\d+) usable", line)
        if m:
            out.update(joint_mean=float(m[1]), joint_worst=float(m[2]), bone_mean=float(m[3]), bone_worst=float(m[4]),
                       usable=int(m[5]), performers=int(m[6]))
        if line.startswith("over the ") and "usable performers" in line:
            in_table = True
            continue
        if in_table:
            c = [x.strip() for x in line.split("|")]
            if len(c) == 3 and c[0] and c[0] != "joint":
                nums = c[1].split() + c[2].split()
                if len(nums) == 4:
                    out["joints"].append((c[0], *[float(x) for x in nums]))
            elif line.startswith("summary"):
                in_table = False
    return out if "joint_mean" in out else None


def parse_keying(path):
    if not os.path.exists(path):
        return []
    rows, in_summary = [], False
    for line in read_lines(path):
        if line.startswith("summary ("):
            in_summary = True
            continue
        if in_summary:
            m = re.match(r"(\w+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+) \((\w+)\)\s+([\d.]+)", line)
            if m:
                rows.append((m[1], float(m[2]), float(m[3]), float(m[4]), m[5], float(m[6])))
    return rows


def parse_tracking(path):
    """Per session: the summary row of METHOD and its per-joint figures."""
    sessions, current, columns = {}, None, []
    in_summary = False
    for line in read_lines(path):
        m = re.match(r"### (\S+) \((\d+) frames\)", line)
        if m:
            current, columns = m[1], []
            sessions.setdefault(current, {"frames": int(m[2]), "joints": {}, "segments": {}})
            in_summary = False
            continue
        if line.startswith("### summary over sessions"):
            in_summary, current = True, None
            continue
        if not line.startswith("|") or line.startswith("|---"):
            continue
        c = cells(line)
        if in_summary:
            if len(c) >= 15 and c[1] == METHOD and c[0] in sessions:
                s = sessions[c[0]]
                s["rmse"] = dict(zip(SEGMENTS, [float(x) for x in c[2:7]]))
                s["worst"], s["joints_all"] = float(c[7]), float(c[8])
                s["ok"], s["ms"], s["cut"] = ratio(c[9]), float(c[10]), int(c[11])
                s["inside_ok"], s["inside_worst"], s["inside_joints"] = ratio(c[12]), float(c[13]), float(c[14])
            continue
        if current is None:
            continue
        if not columns:
            columns = c[1:]
            continue
        if METHOD not in columns:
            continue
        value = c[1 + columns.index(METHOD)]
        jm = re.match(r"(\w+) \(joint centre, mean cm\)", c[0])
        sm = re.match(r"(.+) \(direction RMSE, deg\)", c[0])
        try:
            if jm:
                sessions[current]["joints"][jm[1]] = float(value)
            elif sm:
                sessions[current]["segments"][sm[1]] = float(value)
        except ValueError:
            pass
    return {k: v for k, v in sessions.items() if "ok" in v}


def per_motion_table(sessions, key, label, title):
    """One row per name found under sessions' `key` (in the order met), one column per session."""
    names = []
    for _, _, s in sessions:
        names += [k for k in s[key] if k not in names]
    print(f"\n## {title}\n")
    print(f"| {label} | " + " | ".join(f"{b} {n}" for b, n, _ in sessions) + " |")
    print("|---|" + "---|" * len(sessions))
    for k in names:
        print(f"| {k} | " + " | ".join(f"{s[key].get(k, float('nan')):.2f}" for _, _, s in sessions) + " |")


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    report = sys.argv[1]
    templates = parse_templates(os.path.join(report, "templates.txt"))
    keying = parse_keying(os.path.join(report, "keying.txt"))
    bodies, untracked = {}, []
    for path in sorted(glob.glob(os.path.join(report, "tracking-*.txt"))):
        body = os.path.basename(path)[len("tracking-"):-len(".txt")]
        s = parse_tracking(path)
        if s:
            bodies[body] = s
        else:
            untracked.append(body)  # no template from its scan and trial, or the run did not finish

    print("# Held-out corpus against the targets\n")
    print("| target | measured | met |")
    print("|---|---|---|")
    verdicts = []
    if templates:
        for label, key, target in (("template joint centres, mean", "joint_mean", "template_joint_mean"),
                                   ("template joint centres, worst", "joint_worst", "template_joint_worst"),
                                   ("limb bone lengths, mean", "bone_mean", "template_bone_mean")):
            ok = templates[key] <= TARGETS[target]
            verdicts.append(ok)
            print(f"| {label} <= {TARGETS[target]:g} cm | {templates[key]:.2f} cm "
                  f"({templates['usable']} of {templates['performers']} performers usable) | {met(ok)} |")
    sessions = [(b, name, s) for b, ss in bodies.items() for name, s in ss.items()]
    if sessions:
        def judge(value, within, pick=max):
            """The session with the pick of value, whether every session is within, how many are."""
            n = sum(within(value(s)) for _, _, s in sessions)
            verdicts.append(n == len(sessions))
            return pick(sessions, key=lambda x: value(x[2])), n == len(sessions), n

        w, ok, n = judge(lambda s: s["inside_worst"], lambda v: v <= TARGETS["segment_rmse"])
        print(f"| segment direction RMSE <= {TARGETS['segment_rmse']:g} deg on every motion (frames ok, inside the volume) "
              f"| worst {w[2]['inside_worst']:.2f} deg ({w[0]} {w[1]}); {n} of {len(sessions)} sessions within | {met(ok)} |")
        w, ok, n = judge(lambda s: s["inside_joints"], lambda v: v <= TARGETS["tracking_joints"])
        print(f"| tracked joint centres <= {TARGETS['tracking_joints']:g} cm mean (frames ok, inside) | worst session "
              f"{w[2]['inside_joints']:.2f} cm ({w[0]} {w[1]}) | {met(ok)} |")
        pct = lambda s: 100.0 * s["inside_ok"][0] / max(1, s["inside_ok"][1])
        w, ok, n = judge(pct, lambda v: v >= TARGETS["frames_ok"], pick=min)
        print(f"| frames ok >= {TARGETS['frames_ok']:g} % on every motion (inside the volume) | lowest {pct(w[2]):.1f} % "
              f"({w[0]} {w[1]}); {n} of {len(sessions)} sessions | {met(ok)} |")
        w, ok, n = judge(lambda s: s["ms"], lambda v: v <= TARGETS["ms_per_frame"])
        print(f"| time per frame <= {TARGETS['ms_per_frame']:g} ms on 2 cores | slowest {w[2]['ms']:.1f} ms "
              f"({w[0]} {w[1]}; wall, frames in parallel, as loaded as the machine was) | {met(ok)} |")
    for body in untracked:
        verdicts.append(False)
        print(f"| tracking {body} | no figures with a template from its scan and trial (tracking-{body}.txt says why) "
              f"| {met(False)} |")
    for studio, pooled, mean_cam, worst_cam, cam, worst_frame in keying:
        if studio == "soft":
            continue
        ok = mean_cam >= TARGETS["keying_mean"] and worst_cam >= TARGETS["keying_camera"]
        verdicts.append(ok)
        print(f"| keying, {studio} shadows: IoU >= {TARGETS['keying_mean']} mean, >= {TARGETS['keying_camera']} every "
              f"camera | mean {mean_cam:.4f}, worst camera {worst_cam:.4f} ({cam}) | {met(ok)} |")
    if not verdicts:
        print("| (no outputs found in " + report + ") | | |")
    print(f"\n{sum(verdicts)} of {len(verdicts)} targets met.\n")

    if sessions:
        print(f"## Tracking per body and motion ({METHOD})\n")
        print("| body | motion | frames | cut off by the volume | ok (inside) | worst segment, ok frames inside (deg) | "
              "torso / upper arms / forearms / thighs / shins, all frames (deg) | joints, ok inside (cm) | ms per frame |")
        print("|---|---|---|---|---|---|---|---|---|")
        for b, name, s in sessions:
            r = s["rmse"]
            print(f"| {b} | {name} | {s['frames']} | {s['cut']} | {s['inside_ok'][0]} / {s['inside_ok'][1]} | "
                  f"{s['inside_worst']:.2f} | {' / '.join(f'{r[k]:.2f}' for k in SEGMENTS)} | {s['inside_joints']:.2f} | "
                  f"{s['ms']:.1f} |")
        per_motion_table(sessions, "segments", "segment", "Segment direction RMSE per motion (deg, all frames)")
        per_motion_table(sessions, "joints", "joint", "Tracked joint centres per motion (cm, mean over all frames)")
    if templates and templates["joints"]:
        print(f"\n## Template per joint over {templates['usable']} held-out performers (cm)\n")
        print("| joint | centre mean | centre max | bone mean | bone max |")
        print("|---|---|---|---|---|")
        for name, cm, cx, bm, bx in templates["joints"]:
            print(f"| {name} | {cm:.2f} | {cx:.2f} | {bm:.2f} | {bx:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
