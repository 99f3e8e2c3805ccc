// ReachMap::Save / Load: the file format of schemas/reach_map.md.
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/hash.h"
#include "reach/reach_map.h"

namespace bigrasp {

namespace {

constexpr char kMagic[8] = {'B', 'G', 'R', 'R', 'E', 'A', 'C', 'H'};
constexpr uint32_t kFormatVersion = 1;
constexpr size_t kPrefixBytes = 16;    // magic + version + header length
constexpr size_t kChecksumBytes = 64;  // hex SHA-256 trailer
constexpr int kZstdLevel = 6;

void PutU32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
uint32_t GetU32(const std::string& in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}
void PutVarint(std::string* out, uint64_t v) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}
bool GetVarint(const std::string& in, size_t* at, uint64_t* v) {
  *v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (*at >= in.size()) return false;
    const auto byte = static_cast<unsigned char>(in[(*at)++]);
    *v |= static_cast<uint64_t>(byte & 0x7F) << shift;
    if (!(byte & 0x80)) return true;
  }
  return false;
}

nlohmann::json Vec3Json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

class ReachMapIo {
 public:
  static void Save(const ReachMap& map, const std::string& path);
  static ReachMap Load(const std::string& path, const std::string& expect_profile_sha256,
                       const std::string& expect_chain);
};

void ReachMapIo::Save(const ReachMap& map, const std::string& path) {
  const auto cells = map.SortedCells();
  std::string raw;
  raw.reserve(cells.size() * 5);
  uint64_t prev = 0;
  for (const auto& [key, count] : cells) {
    PutVarint(&raw, key - prev);
    PutVarint(&raw, count);
    prev = key;
  }
  std::string payload(ZSTD_compressBound(raw.size()), '\0');
  const size_t zsize = ZSTD_compress(payload.data(), payload.size(), raw.data(), raw.size(), kZstdLevel);
  if (ZSTD_isError(zsize)) Fail("save reach map '", path, "': zstd: ", ZSTD_getErrorName(zsize));
  payload.resize(zsize);

  const ReachGrid& g = map.grid();
  const ReachMapInfo& info = map.info();
  const auto dims = g.dims();
  nlohmann::json h;
  h["robot"] = info.robot;
  h["profile_sha256"] = info.profile_sha256;
  h["chain"] = info.chain;
  h["frame_a"] = info.frame_a;
  h["frame_b"] = info.frame_b;
  h["grid"] = {{"lower", Vec3Json(g.lower)},
               {"upper", Vec3Json(g.upper)},
               {"cell_size", g.cell_size},
               {"orientation_divisions", g.orientation_divisions},
               {"orientation_grid", "cubed-hypersphere-atan"},
               {"dims", {dims[0], dims[1], dims[2]}},
               {"orientation_cells", map.so3().num_cells()}};
  h["seed"] = info.seed;
  h["samples"] = info.samples;
  h["accepted"] = info.accepted;
  h["rejected"] = info.rejected;
  h["out_of_bounds"] = info.out_of_bounds;
  h["software"] = info.software;
  h["num_cells"] = cells.size();
  h["max_count"] = map.max_count();
  h["payload_codec"] = "zstd";
  h["payload_bytes"] = payload.size();
  h["payload_raw_bytes"] = raw.size();
  h["payload_sha256"] = Sha256Hex(payload);
  const std::string header = h.dump(1);

  std::string file(kMagic, sizeof(kMagic));
  PutU32(&file, kFormatVersion);
  PutU32(&file, static_cast<uint32_t>(header.size()));
  file += header;
  file += payload;
  file += Sha256Hex(file);

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) Fail("save reach map '", path, "': cannot open '", tmp, "' for writing: ", std::strerror(errno));
    out.write(file.data(), static_cast<std::streamsize>(file.size()));
    if (!out) Fail("save reach map '", path, "': write failed: ", std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    Fail("save reach map '", path, "': cannot rename '", tmp, "': ", std::strerror(errno));
  }
}

ReachMap ReachMapIo::Load(const std::string& path, const std::string& expect_profile_sha256,
                          const std::string& expect_chain) {
  const std::string what = "load reach map '" + path + "'";
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(what, ": cannot open file: ", std::strerror(errno));
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < kPrefixBytes || std::memcmp(file.data(), kMagic, sizeof(kMagic)) != 0) {
    Fail(what, ": not a bigrasp reach map (bad magic; ", file.size(), " bytes)");
  }
  const uint32_t version = GetU32(file, 8);
  if (version != kFormatVersion) {
    Fail(what, ": format version ", version, "; this build reads version ", kFormatVersion);
  }
  const uint64_t header_bytes = GetU32(file, 12);
  if (kPrefixBytes + header_bytes + kChecksumBytes > file.size()) {
    Fail(what, ": truncated (", file.size(), " bytes; the header alone needs ",
         kPrefixBytes + header_bytes + kChecksumBytes, ")");
  }
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(file.substr(kPrefixBytes, header_bytes));
  } catch (const std::exception& e) {
    Fail(what, ": corrupted header (", e.what(), ")");
  }
  uint64_t payload_bytes = 0;
  ReachGrid grid;
  ReachMapInfo info;
  uint64_t num_cells = 0, raw_bytes = 0;
  try {
    payload_bytes = h.at("payload_bytes").get<uint64_t>();
    const auto& g = h.at("grid");
    for (int k = 0; k < 3; ++k) {
      grid.lower[k] = g.at("lower").at(k).get<double>();
      grid.upper[k] = g.at("upper").at(k).get<double>();
    }
    grid.cell_size = g.at("cell_size").get<double>();
    grid.orientation_divisions = g.at("orientation_divisions").get<int>();
    info.robot = h.at("robot").get<std::string>();
    info.profile_sha256 = h.at("profile_sha256").get<std::string>();
    info.chain = h.at("chain").get<std::string>();
    info.frame_a = h.at("frame_a").get<std::string>();
    info.frame_b = h.at("frame_b").get<std::string>();
    info.seed = h.at("seed").get<uint64_t>();
    info.samples = h.at("samples").get<uint64_t>();
    info.accepted = h.at("accepted").get<uint64_t>();
    info.rejected = h.at("rejected").get<uint64_t>();
    info.out_of_bounds = h.at("out_of_bounds").get<uint64_t>();
    info.software = h.at("software").get<std::string>();
    num_cells = h.at("num_cells").get<uint64_t>();
    raw_bytes = h.at("payload_raw_bytes").get<uint64_t>();
  } catch (const std::exception& e) {
    Fail(what, ": corrupted header (", e.what(), ")");
  }
  const uint64_t expected_size = kPrefixBytes + header_bytes + payload_bytes + kChecksumBytes;
  if (file.size() != expected_size) {
    Fail(what, ": ", file.size() < expected_size ? "truncated" : "trailing data", " (", file.size(),
         " bytes; the header says ", expected_size, ")");
  }
  const std::string body = file.substr(0, file.size() - kChecksumBytes);
  if (Sha256Hex(body) != file.substr(file.size() - kChecksumBytes)) {
    Fail(what, ": checksum mismatch (file corrupted)");
  }
  if (!expect_profile_sha256.empty() && info.profile_sha256 != expect_profile_sha256) {
    Fail(what, ": built for robot '", info.robot, "' (profile sha256 ", info.profile_sha256.substr(0, 12),
         "...), not for the given profile (sha256 ", expect_profile_sha256.substr(0, 12),
         "...); rebuild it with 'bigrasp reach build'");
  }
  if (!expect_chain.empty() && info.chain != expect_chain) {
    Fail(what, ": is a '", info.chain, "' map; expected a '", expect_chain, "' map");
  }
  ReachMap map = [&] {
    try {
      return ReachMap(grid, info);
    } catch (const Error& e) {
      Fail(what, ": bad grid in header (", e.what(), ")");
    }
  }();
  // Each cell is two varints (key delta <= 10 bytes, count <= 5 bytes): a header whose counts
  // disagree is corrupted, and is refused before anything is allocated from them.
  if (num_cells > map.total_cells() || raw_bytes < 2 * num_cells || raw_bytes > 15 * num_cells) {
    Fail(what, ": corrupted header (", num_cells, " cells in ", raw_bytes, " payload bytes; each cell takes 2 to 15 bytes",
         num_cells > map.total_cells() ? ", and the grid has fewer cells" : "", ")");
  }
  // The payload is streamed through zstd in fixed chunks, so memory is the cell table alone,
  // whatever the header claims (a forged payload_raw_bytes asked for 100 GB); the table grows with
  // the cells actually decoded (its reservation is capped: zstd can expand a byte ~32000 times).
  // Cells go straight into the compact table (6 bytes per slot) when the grid's keys fit it.
  const size_t reserve = static_cast<size_t>(std::min<uint64_t>(num_cells, 16 * payload_bytes + 1024));
  // Compact grids: the cells go in by batches in home-slot order (CompactCountTable::AddPacked;
  // one Add per cell in key order, each on a random slot, took 70 % of a 23 M-cell load).
  map.compact_ = map.total_cells() <= CompactCountTable::kMaxKey;
  constexpr size_t kBatch = size_t{1} << 20;
  std::vector<uint64_t> packed;
  if (map.compact_) {
    map.cells_.Init(reserve);
    packed.reserve(kBatch);
  } else {
    map.table_.Reserve(reserve);
  }
  std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!dctx) Fail(what, ": zstd: cannot create a decompression context");
  ZSTD_inBuffer zin{file.data() + kPrefixBytes + header_bytes, static_cast<size_t>(payload_bytes), 0};
  std::string chunk(size_t{1} << 16, '\0');
  std::string pending;  // decompressed bytes not decoded yet: at most one partial cell between chunks
  uint64_t decompressed = 0, i = 0, key = 0;
  for (;;) {
    ZSTD_outBuffer out{chunk.data(), chunk.size(), 0};
    const size_t ret = ZSTD_decompressStream(dctx.get(), &out, &zin);
    if (ZSTD_isError(ret)) Fail(what, ": corrupted payload (zstd: ", ZSTD_getErrorName(ret), ")");
    decompressed += out.pos;
    if (decompressed > raw_bytes) Fail(what, ": corrupted payload (zstd: size differs from header)");
    pending.append(chunk.data(), out.pos);
    size_t at = 0;
    while (i < num_cells) {
      const size_t cell_start = at;
      uint64_t delta = 0, count = 0;
      if (!GetVarint(pending, &at, &delta) || !GetVarint(pending, &at, &count)) {
        at = cell_start;
        if (pending.size() - at >= 20) Fail(what, ": corrupted payload (cell ", i, " of ", num_cells, " unreadable)");
        break;  // a cell cut by the chunk boundary
      }
      if ((i > 0 && delta == 0) || key + delta >= map.total_cells() || key + delta < key || count == 0 ||
          count > 0xFFFFFFFFull) {
        Fail(what, ": corrupted payload (cell ", i, ": key or count out of range)");
      }
      key += delta;
      if (map.compact_) {
        packed.push_back(key << 32 | count);
        if (packed.size() == kBatch) map.cells_.AddPacked(&packed);
      } else {
        map.table_.Add(key, static_cast<uint32_t>(count));
      }
      ++i;
    }
    if (i == num_cells && at < pending.size()) {
      Fail(what, ": corrupted payload (", raw_bytes - (decompressed - (pending.size() - at)), " unread bytes)");
    }
    pending.erase(0, at);
    if (zin.pos == zin.size && out.pos < out.size) {  // input consumed and everything flushed
      if (ret != 0) Fail(what, ": corrupted payload (zstd: truncated frame)");
      break;
    }
  }
  if (decompressed != raw_bytes) Fail(what, ": corrupted payload (zstd: size differs from header)");
  if (i != num_cells) Fail(what, ": corrupted payload (cell ", i, " of ", num_cells, " unreadable)");
  if (map.compact_) map.cells_.AddPacked(&packed);
  map.Finish();
  return map;
}

void ReachMap::Save(const std::string& path) const { ReachMapIo::Save(*this, path); }

ReachMap ReachMap::Load(const std::string& path, const std::string& expect_profile_sha256,
                        const std::string& expect_chain) {
  return ReachMapIo::Load(path, expect_profile_sha256, expect_chain);
}

}  // namespace bigrasp
