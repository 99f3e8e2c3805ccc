// Object libraries: listing (a folder or a JSON manifest), the expected cost of an object, and the
// deterministic split of a library into shards (plan --shard K/N) and into the MPI work queue.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bigrasp::pipeline {

struct LibraryEntry {
  std::string path;  ///< mesh file
  std::string name;  ///< the object's key in the database
  double scale = 1.0;
};

/// A folder (every mesh file in it, sorted by name) or a JSON manifest
/// [{"path": "a.obj", "name": "a", "scale": 1.0}, ...] with paths relative to the manifest.
/// Throws Error naming `where` for a bad manifest, an empty library or two entries with one name.
std::vector<LibraryEntry> ListLibrary(const std::string& where, double default_scale);

/// The planner's expected cost of an object before it is loaded, in "bytes": a fixed 1 MiB per
/// object plus its mesh file size (an unreadable file counts the fixed part only; its load then
/// fails and records the error). A proxy: every object has a setup (medial axis, candidates, hand
/// placements) that grows with its triangles: 1.07-2.24 s per object for the meshes of
/// docs/bench/distributed.md's library, 11.06 s for the bicycle; the file size alone split a
/// library of small generated meshes and large scans 2.8 : 1 between two shards.
uint64_t ExpectedCost(const LibraryEntry& entry);

/// Indices into `lib`, largest expected cost first (ties: library order). The MPI queue hands
/// objects out in this order, so that a long object does not start last.
std::vector<size_t> CostOrder(const std::vector<LibraryEntry>& lib);

/// "K/N" with 1 <= K <= N; throws Error otherwise.
struct Shard {
  int k = 1, n = 1;
  static Shard Parse(const std::string& text);
};

/// The objects of shard k of n, in library order: greedy longest-processing-time assignment over
/// CostOrder (each object goes to the shard with the least expected cost so far; ties: lowest
/// shard), so the shards' expected work is balanced and every object is in exactly one shard.
/// Depends only on the library's names, order and file sizes: every machine computes the same split.
std::vector<LibraryEntry> ShardOf(const std::vector<LibraryEntry>& lib, const Shard& shard);

}  // namespace bigrasp::pipeline
