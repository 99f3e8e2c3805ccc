#include "pipeline/library.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <numeric>
#include <set>

#include "core/error.h"
#include "core/hash.h"
#include "core/strings.h"

namespace bigrasp::pipeline {
namespace {

bool IsMeshFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (auto& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  for (const char* e : {".obj", ".stl", ".ply", ".off", ".dae", ".gltf", ".glb"})
    if (ext == e) return true;
  return false;
}

}  // namespace

std::vector<LibraryEntry> ListLibrary(const std::string& where, double default_scale) {
  namespace fs = std::filesystem;
  std::vector<LibraryEntry> out;
  if (fs::is_directory(where)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(where))
      if (e.is_regular_file() && IsMeshFile(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) out.push_back({f.string(), FileStem(f.string()), default_scale});
  } else {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(ReadFile(where));
    } catch (const nlohmann::json::exception& e) {
      Fail("plan: object manifest '", where, "': not valid JSON (", e.what(), ")");
    }
    if (!j.is_array()) Fail("plan: object manifest '", where, "': expected a JSON array of {path, name, scale}");
    const fs::path dir = fs::path(where).parent_path();
    for (const auto& e : j) {
      if (!e.is_object() || !e.contains("path") || !e["path"].is_string())
        Fail("plan: object manifest '", where, "': every entry needs a string 'path'");
      LibraryEntry le;
      le.path = (dir / e["path"].get<std::string>()).string();
      if (e.contains("name") && !e["name"].is_string())
        Fail("plan: object manifest '", where, "': 'name' of '", le.path, "' must be a string");
      le.name = e.value("name", FileStem(le.path));
      if (e.contains("scale") && !e["scale"].is_number())
        Fail("plan: object manifest '", where, "': 'scale' of '", le.name, "' must be a number");
      le.scale = e.value("scale", default_scale);
      if (!(le.scale > 0)) Fail("plan: object manifest '", where, "': scale of '", le.name, "' must be > 0");
      out.push_back(le);
    }
  }
  if (out.empty()) Fail("plan: '", where, "' lists no mesh files");
  std::set<std::string> names;
  for (const auto& e : out)
    if (!names.insert(e.name).second)
      Fail("plan: object library '", where, "': two objects are named '", e.name,
           "' (names are the database's keys; give them distinct names in a manifest)");
  return out;
}

uint64_t ExpectedCost(const LibraryEntry& entry) {
  constexpr uint64_t kPerObject = uint64_t{1} << 20;
  std::error_code ec;
  const auto size = std::filesystem::file_size(entry.path, ec);
  return kPerObject + (ec ? 0 : static_cast<uint64_t>(size));
}

std::vector<size_t> CostOrder(const std::vector<LibraryEntry>& lib) {
  std::vector<uint64_t> cost(lib.size());
  for (size_t i = 0; i < lib.size(); ++i) cost[i] = ExpectedCost(lib[i]);
  std::vector<size_t> order(lib.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return cost[a] > cost[b]; });
  return order;
}

Shard Shard::Parse(const std::string& text) {
  Shard s;
  const size_t slash = text.find('/');
  auto whole = [](const std::string& t) {
    return !t.empty() && t.size() <= 9 && t.find_first_not_of("0123456789") == std::string::npos;
  };
  if (slash == std::string::npos || !whole(text.substr(0, slash)) || !whole(text.substr(slash + 1)))
    Fail("plan: --shard '", text, "': expected K/N with whole numbers, e.g. 2/8");
  s.k = std::stoi(text.substr(0, slash));
  s.n = std::stoi(text.substr(slash + 1));
  if (s.n < 1 || s.k < 1 || s.k > s.n) Fail("plan: --shard '", text, "': need 1 <= K <= N");
  return s;
}

std::vector<LibraryEntry> ShardOf(const std::vector<LibraryEntry>& lib, const Shard& shard) {
  std::vector<uint64_t> load(static_cast<size_t>(shard.n), 0);
  std::vector<int> owner(lib.size(), 0);
  for (const size_t i : CostOrder(lib)) {
    const auto best = std::min_element(load.begin(), load.end()) - load.begin();
    owner[i] = static_cast<int>(best);
    load[static_cast<size_t>(best)] += ExpectedCost(lib[i]);
  }
  std::vector<LibraryEntry> out;
  for (size_t i = 0; i < lib.size(); ++i)
    if (owner[i] == shard.k - 1) out.push_back(lib[i]);
  return out;
}

}  // namespace bigrasp::pipeline
