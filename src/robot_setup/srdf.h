// SRDF (MoveIt's Semantic Robot Description Format) reading and writing, as far as `robot init`
// needs it: planning groups (links, joints, chains, subgroups), end effectors and
// <disable_collisions>. TinyXML (the XML parser urdfdom itself uses) stays private to srdf.cc.
#pragma once

#include <string>
#include <vector>

namespace bigrasp {

struct SrdfChain {
  std::string base_link, tip_link;
};

struct SrdfGroup {
  std::string name;
  std::vector<std::string> links, joints, subgroups;
  std::vector<SrdfChain> chains;
};

struct SrdfEndEffector {
  std::string name, group, parent_link, parent_group;
};

/// One <disable_collisions link1= link2= reason=>; reason is MoveIt's word ("Adjacent",
/// "Default", "Always", "Never", "User", ...), empty if the file has none.
struct SrdfDisabledPair {
  std::string link1, link2, reason;
};

struct Srdf {
  std::string path;  ///< The file it was read from (for messages); empty for a new one.
  std::string robot_name;
  std::vector<SrdfGroup> groups;
  std::vector<SrdfEndEffector> end_effectors;
  std::vector<SrdfDisabledPair> disabled_pairs;

  const SrdfGroup* FindGroup(const std::string& name) const;
};

/// Reads an SRDF. Throws Error "read srdf 'F': ..." on a missing file, malformed XML (with the
/// parser's line) or a root element other than <robot>, and on <disable_collisions> / <chain> /
/// <end_effector> elements that lack a required attribute. Unknown elements are ignored.
Srdf ReadSrdf(const std::string& path);

/// Writes `pairs` as <disable_collisions> to `out_path`. With a non-empty `template_path` (an input
/// SRDF) the output is that document with the pairs appended (its groups, end effectors and pairs
/// are kept); otherwise a new <robot name=robot_name> document. Throws Error "write srdf 'F': ..."
/// when the file cannot be written.
void WriteSrdf(const std::string& out_path, const std::string& robot_name,
               const std::vector<SrdfDisabledPair>& pairs, const std::string& template_path = "");

}  // namespace bigrasp
