// bigrasp reach ...: build, inspect and draw reachability maps (paper Sec. II-A).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <algorithm>
#include <sstream>
#include <string>

#include "core/error.h"
#include "reach/reach_map.h"
#include "reach/robot_maps.h"
#include "render/colormap.h"
#include "render/draw2d.h"
#include "render/image.h"
#include "tools/commands.h"

namespace bigrasp::tools {
namespace {

std::string HumanCount(double v) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(v >= 1e9 ? 2 : 1);
  if (v >= 1e9) os << v / 1e9 << "G";
  else if (v >= 1e6) os << v / 1e6 << "M";
  else if (v >= 1e3) os << v / 1e3 << "k";
  else os << std::setprecision(0) << v;
  return os.str();
}

struct BuildArgs {
  std::string robot, chain = "arms", output;
  uint64_t samples = 0, seed = 1;
  int threads = 0, divisions = 0;
  double cell_size = 0.0;
  bool quiet = false;
};

int ReachBuild(const BuildArgs& a) {
  const ReachChainKind kind = ParseReachChain(a.chain);
  const RobotProfile profile = RobotProfile::Load(a.robot);
  PrintWarnings(profile.warnings());
  RobotReachOptions opt;
  opt.build.samples = a.samples > 0 ? a.samples : DefaultReachSettings(kind).samples;
  opt.build.seed = a.seed;
  opt.build.threads = a.threads;
  opt.cell_size = a.cell_size;
  opt.orientation_divisions = a.divisions;
  const auto start = std::chrono::steady_clock::now();
  if (!a.quiet) {
    opt.build.progress = [start, &a](uint64_t done, uint64_t total) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double rate = s > 0 ? done / s : 0.0;
      const double eta = rate > 0 ? (total - done) / rate : 0.0;
      std::fprintf(stderr, "\rreach build %s: %s / %s samples (%3.0f%%), %s samples/s, ETA %.0f s   ",
                   a.chain.c_str(), HumanCount(done).c_str(), HumanCount(total).c_str(),
                   total ? 100.0 * done / total : 100.0, HumanCount(rate).c_str(), eta);
      std::fflush(stderr);
    };
  }
  // Fail on an unwritable output before spending minutes on sampling.
  {
    const std::filesystem::path dir = std::filesystem::absolute(a.output).parent_path();
    if (!std::filesystem::is_directory(dir)) {
      Fail("reach build: output directory '", dir.string(), "' does not exist");
    }
  }
  const ReachMap map = BuildRobotReachMap(profile, kind, opt);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  map.Save(a.output);
  if (!a.quiet) std::fprintf(stderr, "\n");
  const ReachMapInfo& info = map.info();
  std::cout << "wrote " << a.output << ": " << info.chain << " map of " << info.robot << ", "
            << info.samples << " samples (" << info.accepted << " counted, " << info.rejected
            << " rejected, " << info.out_of_bounds << " outside the grid), " << map.num_cells()
            << " cells, " << std::filesystem::file_size(a.output) << " bytes, " << std::fixed
            << std::setprecision(1) << build_s << " s (" << HumanCount(info.samples / build_s)
            << " samples/s)\n";
  return 0;
}

int ReachInfo(const std::string& path) {
  const ReachMap map = ReachMap::Load(path);
  const ReachMapInfo& info = map.info();
  const ReachGrid& g = map.grid();
  const auto d = g.dims();
  std::ostream& os = std::cout;
  os << "file: " << path << " (" << std::filesystem::file_size(path) << " bytes)\n";
  os << "robot: " << info.robot << " (robot hash " << info.profile_sha256 << ")\n";
  os << "chain: " << info.chain << " (pose X_" << info.frame_a << info.frame_b << " of frame " << info.frame_b
     << " in frame " << info.frame_a << ")\n";
  os << std::setprecision(6);
  os << "position grid: [" << g.lower.x() << ", " << g.upper.x() << "] x [" << g.lower.y() << ", "
     << g.upper.y() << "] x [" << g.lower.z() << ", " << g.upper.z() << "] m, cell " << g.cell_size
     << " m, " << d[0] << " x " << d[1] << " x " << d[2] << " cells\n";
  os << "orientation grid: cubed hypersphere (arctan warped), n = " << g.orientation_divisions << ", "
     << map.so3().num_cells() << " cells, ~" << std::setprecision(3) << map.so3().bin_angle() * 180.0 / M_PI
     << " deg bins\n";
  os << "samples: " << info.samples << " (seed " << info.seed << "): " << info.accepted << " counted, "
     << info.rejected << " rejected, " << info.out_of_bounds << " outside the grid\n";
  os << "reached cells: " << map.num_cells() << " of " << map.total_cells() << " ("
     << std::setprecision(3) << 100.0 * map.num_cells() / static_cast<double>(map.total_cells())
     << "%), max count " << map.max_count() << ", mean count "
     << (map.num_cells() ? static_cast<double>(info.accepted) / map.num_cells() : 0.0) << "\n";
  os << "memory when loaded: " << map.memory_bytes() / (1024 * 1024) << " MiB\n";
  os << "built by: " << info.software << "\n";
  return 0;
}

struct SliceArgs {
  std::string file, png, axis = "z", mode = "max";
  double at = NAN;
  int scale = 0;
};

int ReachSliceCmd(const SliceArgs& a) {
  const ReachMap map = ReachMap::Load(a.file);
  const int axis = a.axis == "x" ? 0 : a.axis == "y" ? 1 : a.axis == "z" ? 2 : -1;
  if (axis < 0) Fail("reach slice: --axis '", a.axis, "'; expected x, y or z");
  if (a.mode != "max" && a.mode != "fraction") Fail("reach slice: --mode '", a.mode, "'; expected max or fraction");
  const bool fraction = a.mode == "fraction";
  const ReachGrid& g = map.grid();
  double at = a.at;
  if (std::isnan(at)) {
    // Default cut: the plane with the most reached cells.
    const std::vector<uint64_t> planes = map.CellsPerPlane(axis);
    const auto best = std::max_element(planes.begin(), planes.end()) - planes.begin();
    at = g.lower[axis] + (best + 0.5) * g.cell_size;
  }
  const ReachSlice s = map.Slice(axis, at, fraction);
  const int nu = static_cast<int>(s.values.rows()), nv = static_cast<int>(s.values.cols());
  const int scale = a.scale > 0 ? a.scale : std::max(2, 480 / std::max(nu, nv));
  std::vector<double> values(static_cast<size_t>(nu) * nv);
  double vmax = 0.0;
  for (int iv = 0; iv < nv; ++iv) {
    for (int iu = 0; iu < nu; ++iu) {
      const double v = s.values(iu, iv);
      values[iu + static_cast<size_t>(nu) * iv] = v > 0 ? v : NAN;
      vmax = std::max(vmax, v);
    }
  }
  if (vmax <= 0) vmax = 1.0;
  const render::ColorMap cmap = render::ColorMapHeat;
  const render::Image heat = render::HeatMap(values, nu, nv, cmap, 0.0, vmax, scale, Vec3(1, 1, 1));
  const char* names = "xyz";
  const int margin_left = 70, margin_top = 70, margin_right = 150, margin_bottom = 60;
  render::Image img(heat.width + margin_left + margin_right, heat.height + margin_top + margin_bottom);
  img.Paste(heat, margin_left, margin_top);
  const Vec3 black(0, 0, 0);
  render::DrawRect(&img, margin_left - 1, margin_top - 1, heat.width + 2, heat.height + 2, black);
  std::ostringstream title;
  title << map.info().robot << " " << map.info().chain << " map: X_" << map.info().frame_a << map.info().frame_b;
  std::ostringstream sub;
  sub << std::setprecision(3) << "cut " << names[axis] << " = " << at << " m, "
      << (fraction ? "fraction of orientations reached" : "max count over orientations");
  render::DrawText(&img, 10, 10, title.str(), black, 2);
  render::DrawText(&img, 10, 34, sub.str(), black, 2);
  // Axis ranges.
  std::ostringstream u_lo, u_hi, v_lo, v_hi;
  u_lo << std::setprecision(3) << s.u0;
  u_hi << std::setprecision(3) << s.u0 + nu * s.cell;
  v_lo << std::setprecision(3) << s.v0;
  v_hi << std::setprecision(3) << s.v0 + nv * s.cell;
  const int bottom = margin_top + heat.height;
  render::DrawText(&img, margin_left, bottom + 8, u_lo.str(), black, 2);
  render::DrawText(&img, margin_left + heat.width - render::TextWidth(u_hi.str()), bottom + 8, u_hi.str(), black, 2);
  const std::string u_label = std::string(1, names[s.axis_u]) + " (m)";
  render::DrawText(&img, margin_left + heat.width / 2 - render::TextWidth(u_label) / 2, bottom + 30, u_label, black, 2);
  render::DrawText(&img, margin_left - 8 - render::TextWidth(v_lo.str()), bottom - 16, v_lo.str(), black, 2);
  render::DrawText(&img, margin_left - 8 - render::TextWidth(v_hi.str()), margin_top, v_hi.str(), black, 2);
  const std::string v_label = std::string(1, names[s.axis_v]) + " (m)";
  render::DrawText(&img, 6, margin_top + heat.height / 2, v_label, black, 2);
  render::DrawColorBar(&img, margin_left + heat.width + 25, margin_top + 20, 24,
                       std::max(60, heat.height - 40), cmap, 0.0, vmax, fraction ? "fraction" : "count");
  render::WritePng(img, a.png);
  std::cout << "wrote " << a.png << " (" << img.width << " x " << img.height << " px): cut " << names[axis]
            << " = " << at << " m, " << nu << " x " << nv << " cells\n";
  return 0;
}

}  // namespace

void RegisterReachCommands(CLI::App& app) {
  CLI::App* reach = app.add_subcommand("reach", "Reachability maps (paper Sec. II-A): build, info, slice");
  reach->require_subcommand(1);

  auto build_args = std::make_shared<BuildArgs>();
  CLI::App* build = reach->add_subcommand(
      "build", "Sample random joint values of a robot chain and count the tip poses in a 6D grid");
  build->add_option("--robot", build_args->robot, "Robot profile (JSON)")->required()->check(CLI::ExistingFile);
  build->add_option("--chain", build_args->chain,
                    "arms: left to right grasp frame (X_LR); base: robot base to Center of Arms (X_BC)")
      ->check(CLI::IsMember({"arms", "base"}));
  build->add_option("--samples", build_args->samples, "Number of samples (default: per chain, see docs/reach.md)");
  build->add_option("--threads", build_args->threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  build->add_option("--seed", build_args->seed, "Random seed");
  build->add_option("--cell-size", build_args->cell_size, "Position cell edge in m (default: per chain)");
  build->add_option("--orientation-divisions", build_args->divisions,
                    "SO(3) grid divisions n, 4 n^3 orientation cells (default: per chain)");
  build->add_option("-o,--output", build_args->output, "Output map file")->required();
  build->add_flag("--quiet", build_args->quiet, "No progress line");
  build->callback([build_args] { SetAction([build_args] { return ReachBuild(*build_args); }); });

  auto info_file = std::make_shared<std::string>();
  CLI::App* info = reach->add_subcommand("info", "Print a reachability map's header and statistics");
  info->add_option("FILE", *info_file, "Map file")->required();
  info->callback([info_file] { SetAction([info_file] { return ReachInfo(*info_file); }); });

  auto slice_args = std::make_shared<SliceArgs>();
  CLI::App* slice = reach->add_subcommand("slice", "Draw a planar cut through a map's position grid as a PNG");
  slice->add_option("FILE", slice_args->file, "Map file")->required();
  slice->add_option("--png", slice_args->png, "Output PNG")->required();
  slice->add_option("--axis", slice_args->axis, "Normal of the cut plane: x, y or z (default z: a horizontal cut)");
  slice->add_option("--at", slice_args->at, "Cut coordinate in m (default: the plane with the most reached cells)");
  slice->add_option("--mode", slice_args->mode,
                    "max: max count over orientations; fraction: share of orientation cells reached");
  slice->add_option("--scale", slice_args->scale, "Pixels per cell (default: fit ~480 px)");
  slice->callback([slice_args] { SetAction([slice_args] { return ReachSliceCmd(*slice_args); }); });
}

}  // namespace bigrasp::tools
