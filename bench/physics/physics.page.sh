#!/usr/bin/env bash
# title: Physics check: do the stored grasps hold in MuJoCo? (issue 28)
# Page generator for docs/bench/physics.md (protocol: scripts/bench.sh). Runs bench/physics/physics.sh
# into WORK_DIR and prints its tables; the plot goes to PAGE_DIR/physics_epsilon.png.
set -euo pipefail
. "$SOURCE_DIR/scripts/bench_lib.sh"
out=$WORK_DIR/physics
bench_run bench/physics/physics.sh --out "$out" --grasps "$(bench_quick 4 20)" >&2
# Filmstrips: ARMAR-III's first grasp of the bundled vase that holds at 0.1 kg, and its first one that
# does not hold at the default density (rows.tsv, in grasp id order).
held=$(awk -F'\t' '$1 == "armar3" && $2 == "mass0.1/dexgraspbench" && $3 == "vase (bundled)" && $8 == 1 { print $4; exit }' "$out/rows.tsv")
dropped=$(awk -F'\t' '$1 == "armar3" && $2 == "density200/dexgraspbench" && $3 == "vase (bundled)" && $8 == 0 { print $4; exit }' "$out/rows.tsv")
[ -n "$held" ] && bench_run "$BIGRASP" validate "$out/armar3.db" --robot data/robots/armar3/armar3.json --mass 0.1 \
  --grasp "$held" --filmstrip "$PAGE_DIR/physics_held.png" >&2
[ -n "$dropped" ] && bench_run "$BIGRASP" validate "$out/armar3.db" --robot data/robots/armar3/armar3.json \
  --grasp "$dropped" --filmstrip "$PAGE_DIR/physics_dropped.png" >&2
# Debian's python3 (matplotlib is a Debian package; a python3 earlier on PATH may lack it).
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" - "$out" "$PAGE_DIR" "${held:-}" "${dropped:-}" <<'PY'
import collections, math, re, sys
out, page_dir, held, dropped = sys.argv[1:5]
rows = []
with open(out + "/rows.tsv") as f:
    head = f.readline().rstrip("\n").split("\t")
    for line in f:
        rows.append(dict(zip(head, line.rstrip("\n").split("\t"))))
for r in rows:
    r["holds"] = r["holds"] == "1"
    r["strict"] = r["strict"] == "1"
    r["epsilon"] = float(r["epsilon"])
robots = ["armar3", "pr2", "yumi"]
names = {"armar3": "ARMAR-III (bundled)", "pr2": "PR2", "yumi": "YuMi"}
objects = []
for r in rows:
    if r["object"] not in objects:
        objects.append(r["object"])
def pct(a, n):
    return "-" if n == 0 else "%d of %d (%.0f %%)" % (a, n, 100.0 * a / n)
def share(sel):
    return sum(1 for r in sel if r["holds"]), len(sel)

print("## Convex pieces of the objects")
print()
print("`piece_error` (default options: decimation to diagonal/30, HACD concavity 20, at most 128 vertices")
print("per piece, pieces thinner than 1 mm dropped), after the default load-time repair; error from samples")
print("every 2 mm: *beyond* = piece surface outside the object (filled concavities), *missing* = object")
print("surface outside every piece.")
print()
print(open(out + "/pieces.md").read())

settings = [("mass0.1/dexgraspbench", "0.1 kg (DexGraspBench's mass)"),
            ("density200/dexgraspbench", "200 kg/m^3 (the default: mass from the mesh volume)"),
            ("mass0.1/hands-off-5cm", "hands backed off 5 cm, 0.1 kg (the control)")]
print("## Holding share per object")
print()
print("A grasp holds when, pushed by m x 10 m/s^2 along each of +-x, +-y, +-z of O for up to 2 s, the object")
print("moves < 5 cm and turns < 15 deg in every direction (strict: < 1 cm, < 5 deg).")
print()
print("| robot | object | " + " | ".join(label for _, label in settings) + " | strict at 0.1 kg |")
print("|---|---|" + "---|" * (len(settings) + 1))
for rb in robots:
    for ob in objects:
        cells = []
        for key, _ in settings:
            sel = [r for r in rows if r["robot"] == rb and r["object"] == ob and r["setting"] == key]
            cells.append(pct(*share(sel)))
        sel = [r for r in rows if r["robot"] == rb and r["object"] == ob and r["setting"] == settings[0][0]]
        cells.append(pct(sum(1 for r in sel if r["strict"]), len(sel)))
        print("| %s | %s | %s |" % (names[rb], ob, " | ".join(cells)))
    cells = []
    for key, _ in settings:
        cells.append("**" + pct(*share([r for r in rows if r["robot"] == rb and r["setting"] == key])) + "**")
    sel = [r for r in rows if r["robot"] == rb and r["setting"] == settings[0][0]]
    cells.append("**" + pct(sum(1 for r in sel if r["strict"]), len(sel)) + "**")
    print("| %s | all | %s |" % (names[rb], " | ".join(cells)))
print()

print("## Where the grasps that do not hold fail")
print()
print("Grasps that do not hold, by the first reason and by the pair of hand types (medial = the paper's")
print("power grasp closing its fingers; palm = a palm pressed on a face, fingers as stored).")
print()
print("| robot | setting | checked | penetrating start | slip | worst direction of the slips | medial+medial hold | with a palm hold |")
print("|---|---|---:|---:|---:|---|---|---|")
for rb in robots:
    for key, label in settings[:2]:
        sel = [r for r in rows if r["robot"] == rb and r["setting"] == key]
        bad = [r for r in sel if not r["holds"]]
        pen = sum(1 for r in bad if r["reason"].startswith("penetrating start"))
        slip = sum(1 for r in bad if r["reason"].startswith("slips"))
        dirs = collections.Counter(r["direction"] for r in bad if r["reason"].startswith("slips"))
        mm = [r for r in sel if r["left_kind"] == "medial" and r["right_kind"] == "medial"]
        wp = [r for r in sel if not (r["left_kind"] == "medial" and r["right_kind"] == "medial")]
        print("| %s | %s | %d | %d | %d | %s | %s | %s |" % (
            names[rb], key.split("/")[0], len(sel), pen, slip,
            ", ".join("%s %d" % (d, n) for d, n in sorted(dirs.items())) or "-", pct(*share(mm)), pct(*share(wp))))
print()

print("## Early end at rest vs the whole 2 s push (ARMAR-III, 0.1 kg)")
print()
a = {r["grasp"]: r["holds"] for r in rows if r["robot"] == "armar3" and r["setting"] == "mass0.1/dexgraspbench"}
b = {r["grasp"]: r["holds"] for r in rows if r["robot"] == "armar3" and r["setting"] == "mass0.1/dexgraspbench-full"}
same = sum(1 for g in a if g in b and a[g] == b[g])
print("Same verdict for %d of %d grasps (a direction of `dexgraspbench` ends once the object rests: speed below" % (same, len(a)))
print("1 mm/s and 0.01 rad/s for 0.1 s after the first 0.2 s; `dexgraspbench-full` always pushes 2 s).")
print()

print("## Speed")
print()
print("`bigrasp validate --threads 2` (2 cores), wall time of the whole command (database open, convex")
print("pieces computed, MuJoCo models built, verdicts stored), the simulated time and the simulations'")
print("own rate (grasps per thread-second of `GraspPhysics::Check`) it reports:")
print()
print("| robot | setting | grasps | wall s | grasps / s | simulated s | simulation grasps / thread-s |")
print("|---|---|---:|---:|---:|---:|---:|")
for rb in robots:
    for key in ["mass0.1/dexgraspbench", "density200/dexgraspbench", "mass0.1/hands-off-5cm", "mass0.1/dexgraspbench-full"]:
        setting, protocol = key.split("/")
        try:
            text = open("%s/%s.%s.%s.txt" % (out, rb, setting, protocol)).read()
        except FileNotFoundError:
            continue
        m = re.search(r"(\d+) of (\d+) grasps hold under '[^']+' \((\d+) already validated, skipped\); (\d+) simulated s"
                      r".*the simulations alone ([0-9.]+) grasps per thread-second", text)
        w = re.search(r"wall ([0-9.]+) s", text)
        n, wall = int(m.group(2)), float(w.group(1))
        print("| %s | %s | %d | %.1f | %.1f | %s | %s |" % (names[rb], key, n, wall, n / wall, m.group(4), m.group(5)))
print()

def auc(sel):
    pos = [r["epsilon"] for r in sel if r["holds"]]
    neg = [r["epsilon"] for r in sel if not r["holds"]]
    if not pos or not neg:
        return float("nan")
    wins = 0.0
    for p in pos:
        for q in neg:
            wins += 1.0 if p > q else 0.5 if p == q else 0.0
    return wins / (len(pos) * len(neg))
print("## Filmstrips")
print()
print("ARMAR-III on the bundled vase, rendered by the project's ray tracer from the simulated poses: the open")
print("start, the closed hands (object held in place), then the push along the grasp's worst direction.")
print()
if held:
    print("Grasp %s at 0.1 kg (holds):" % held)
    print()
    print("![a grasp that holds](physics_held.png)")
    print()
if dropped:
    print("Grasp %s at 200 kg/m^3 (does not hold):" % dropped)
    print()
    print("![a grasp that does not hold](physics_dropped.png)")
    print()
print("## Does epsilon predict holding?")
print()
print("ROC AUC of epsilon (the stored Ferrari-Canny quality) as a predictor of `holds` (0.5 = no better")
print("than chance), over all robots and objects; the plot bins the grasps by epsilon quintile.")
print()
print("| setting | grasps | hold | AUC |")
print("|---|---:|---:|---:|")
for key, label in settings[:2]:
    sel = [r for r in rows if r["setting"] == key]
    print("| %s | %d | %d | %.3f |" % (label, len(sel), sum(1 for r in sel if r["holds"]), auc(sel)))
for rb in robots:
    sel = [r for r in rows if r["setting"] == settings[0][0] and r["robot"] == rb]
    print("| %s, %s | %d | %d | %.3f |" % (settings[0][1], names[rb], len(sel), sum(1 for r in sel if r["holds"]), auc(sel)))
print()
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=100)
    for key, label in settings[:2]:
        sel = sorted((r for r in rows if r["setting"] == key), key=lambda r: r["epsilon"])
        k = 5
        xs, ys = [], []
        for i in range(k):
            part = sel[len(sel) * i // k: len(sel) * (i + 1) // k]
            if not part:
                continue
            xs.append(sum(r["epsilon"] for r in part) / len(part))
            ys.append(100.0 * sum(1 for r in part if r["holds"]) / len(part))
        ax.plot(xs, ys, marker="o", label=label)
    ax.set_xlabel("epsilon (quintile mean)")
    ax.set_ylabel("grasps that hold (%)")
    ax.set_ylim(0, 100)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(page_dir + "/physics_epsilon.png")
    print("![holding share by epsilon quintile](physics_epsilon.png)")
except ImportError:
    print("(no plot: python3-matplotlib is not installed; scripts/setup.sh installs it)")
print()
PY
