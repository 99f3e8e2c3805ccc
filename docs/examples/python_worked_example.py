"""The worked example of docs/python.md: open the main job's database, plot epsilon per object,
pick the grasps the robot reaches at an object pose, print the joint targets of the best one.

    scripts/run_main.sh          # makes out/armar3_vase.db and out/armar3_base.reach
    PYTHONPATH=build/python python3 docs/examples/python_worked_example.py

CI runs it on a small database (tests/python/test_example.py).
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import bigrasp  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--db", default="out/armar3_vase.db")
ap.add_argument("--robot", default="data/robots/armar3/armar3.json")
ap.add_argument("--base-map", default="out/armar3_base.reach")
ap.add_argument("--object", default="vase")
ap.add_argument("--object-pose", default="0 0.55 0.9 0 0 0", help="x y z roll pitch yaw in the base frame (m, rad)")
ap.add_argument("--png", default="out/epsilon_per_object.png")
args = ap.parse_args()

db = bigrasp.Database(args.db)
robot = bigrasp.Robot(args.robot)
print(db)
print(robot)

# 1. Epsilon per object: one array read of every grasp, grouped by object id.
g = db.grasps(contacts=False)
print(g)
ids = np.unique(g.object_id)
labels = [g.object_names[int(i)] for i in ids]
per_object = [g.epsilon[g.object_id == i] for i in ids]
for name, eps in zip(labels, per_object):
    print(f"  {name}: {len(eps)} grasps, epsilon median {np.median(eps):.4f}, max {eps.max():.4f}")
fig, ax = plt.subplots(figsize=(1.5 + 1.2 * len(labels), 3.5))
ax.boxplot(per_object, labels=labels)
ax.set_ylabel("epsilon (Ferrari-Canny, stored)")
ax.set_title(f"{len(g)} grasps of {len(labels)} object{'' if len(labels) == 1 else 's'}")
fig.tight_layout()
fig.savefig(args.png, dpi=100)
print(f"wrote {args.png}")

# 2. The grasps reachable at an object pose (the paper's online query): base map of the robot pose chain.
pose = [float(v) for v in args.object_pose.split()]
base_map = bigrasp.ReachMap(args.base_map, robot)
hits = bigrasp.query(db, robot, args.object, pose, base_map, top=5)
print(hits)
for rank, (gid, score, eps, probes) in enumerate(zip(hits.grasp_id, hits.score, hits.epsilon, hits.reachable_probes), 1):
    print(f"  {rank}. grasp {gid}: score {score:.3f}, epsilon {eps:.4f}, {probes}/{hits.probes} probes reachable")
if len(hits) == 0:
    raise SystemExit(f"no stored grasp of '{args.object}' is reachable at {args.object_pose}")

# 3. The joint targets of the best one: whole-body IK (base chain + both arms) with the collision check.
s = bigrasp.solve(db, robot, args.object, pose, grasp=int(hits.grasp_id[0]))
print(s)
if not s.solved:
    raise SystemExit(f"grasp {s.grasp_id}: {s.status.value}")
for title, chain in (("base chain (B -> C)", robot.base_chain), ("arms chain (L -> C -> R)", robot.arms_chain)):
    print(f"  {title}:")
    print("    " + ", ".join(f"{n} {s.joints[n]:+.4f}" for n in chain.joint_names))
hand_joints = [n for n in sorted(s.joints) if n not in robot.base_chain.joint_names + robot.arms_chain.joint_names]
print(f"  hands ({len(hand_joints)} finger joints, closed as stored): " +
      ", ".join(f"{n} {s.joints[n]:+.3f}" for n in hand_joints[:6]) + (", ..." if len(hand_joints) > 6 else ""))
X_BL = robot.grasp_frame(s.joints, "left")
print(f"  left grasp frame at {np.round(X_BL[:3, 3], 4).tolist()} m in B; hand errors "
      f"{1e3 * s.errors['left_position_m']:.3f} / {1e3 * s.errors['right_position_m']:.3f} mm")
