// The canonical contact's last stage, shared by both closings (hand_closing.h, docs/hand_closing.md
// "canonical contact"): from the weighted entry points of the patch a touching link would
// penetrate by contact_depth, the heaviest lobe's weighted centroid and normal.
#include <algorithm>
#include <vector>

#include "grasp/hand_closing_internal.h"

namespace bigrasp::hand_closing_internal {

namespace {

// Entry points of the patch a touching link would penetrate by contact_depth closer together than
// this (m; 1.5 x the default 4 mm link sample spacing) belong to one lobe: a flat jaw on two bumps
// of an object touches it in two lobes, and their joint centre lies on neither the object nor the
// link.
constexpr double kLobeLink = 0.006;

}  // namespace

bool HeaviestLobe(const std::vector<HandClosingWorkspace::PatchEntry>& entries, std::vector<int>* scratch, Vec3* p,
                  Vec3* n) {
  const int count = static_cast<int>(entries.size());
  if (count == 0) return false;
  std::vector<int>& parent = *scratch;
  parent.resize(count);
  for (int i = 0; i < count; ++i) parent[i] = i;
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  const double link2 = kLobeLink * kLobeLink;
  for (int i = 0; i < count; ++i) {
    for (int j = i + 1; j < count; ++j) {
      if ((entries[i].p - entries[j].p).squaredNorm() > link2) continue;
      const int a = root(i), b = root(j);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  // Weight of each lobe, kept at its root's slot (entries' weights are >= 0).
  int best = -1;
  double best_w = -1.0;
  for (int i = 0; i < count; ++i) {
    if (root(i) != i) continue;
    double w = 0.0;
    for (int j = i; j < count; ++j)
      if (root(j) == i) w += entries[j].w;
    if (w > best_w) {
      best_w = w;
      best = i;
    }
  }
  Vec3 sum_p = Vec3::Zero(), sum_n = Vec3::Zero();
  double sum_w = 0.0;
  for (int j = best; j < count; ++j) {
    if (root(j) != best) continue;
    sum_p += entries[j].w * entries[j].p;
    sum_n += entries[j].w * entries[j].n;
    sum_w += entries[j].w;
  }
  if (!(sum_w > 0.0) || sum_n.norm() < 1e-12) return false;
  *p = sum_p / sum_w;
  *n = sum_n.normalized();
  return true;
}

}  // namespace bigrasp::hand_closing_internal
