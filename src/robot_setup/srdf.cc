#include "robot_setup/srdf.h"

#include <tinyxml.h>

#include <filesystem>

#include "core/error.h"

namespace bigrasp {

namespace fs = std::filesystem;

namespace {

std::string Attr(const TiXmlElement* e, const char* name) {
  const char* v = e->Attribute(name);
  return v ? std::string(v) : std::string();
}

// Attribute that the SRDF format requires on this element.
std::string Required(const TiXmlElement* e, const char* name, const std::string& path) {
  const std::string v = Attr(e, name);
  if (v.empty()) {
    Fail("read srdf '", path, "': line ", e->Row(), ": <", e->Value(), "> without attribute '", name, "'");
  }
  return v;
}

TiXmlDocument LoadXml(const std::string& path, const char* op) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) Fail(op, " '", path, "': file not found");
  TiXmlDocument doc;
  if (!doc.LoadFile(path)) {
    Fail(op, " '", path, "': malformed XML at line ", doc.ErrorRow(), " (", doc.ErrorDesc(), ")");
  }
  const TiXmlElement* root = doc.RootElement();
  if (!root || std::string(root->Value()) != "robot") {
    Fail(op, " '", path, "': root element must be <robot>");
  }
  return doc;
}

}  // namespace

const SrdfGroup* Srdf::FindGroup(const std::string& name) const {
  for (const SrdfGroup& g : groups) {
    if (g.name == name) return &g;
  }
  return nullptr;
}

Srdf ReadSrdf(const std::string& path) {
  TiXmlDocument doc = LoadXml(path, "read srdf");
  const TiXmlElement* root = doc.RootElement();
  Srdf srdf;
  srdf.path = path;
  srdf.robot_name = Attr(root, "name");
  for (const TiXmlElement* g = root->FirstChildElement("group"); g; g = g->NextSiblingElement("group")) {
    SrdfGroup group;
    group.name = Required(g, "name", path);
    for (const TiXmlElement* c = g->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Value();
      if (tag == "link") {
        group.links.push_back(Required(c, "name", path));
      } else if (tag == "joint") {
        group.joints.push_back(Required(c, "name", path));
      } else if (tag == "chain") {
        group.chains.push_back({Required(c, "base_link", path), Required(c, "tip_link", path)});
      } else if (tag == "group") {
        group.subgroups.push_back(Required(c, "name", path));
      }
    }
    srdf.groups.push_back(std::move(group));
  }
  for (const TiXmlElement* e = root->FirstChildElement("end_effector"); e;
       e = e->NextSiblingElement("end_effector")) {
    srdf.end_effectors.push_back({Required(e, "name", path), Required(e, "group", path),
                                  Required(e, "parent_link", path), Attr(e, "parent_group")});
  }
  for (const TiXmlElement* d = root->FirstChildElement("disable_collisions"); d;
       d = d->NextSiblingElement("disable_collisions")) {
    srdf.disabled_pairs.push_back({Required(d, "link1", path), Required(d, "link2", path), Attr(d, "reason")});
  }
  return srdf;
}

void WriteSrdf(const std::string& out_path, const std::string& robot_name,
               const std::vector<SrdfDisabledPair>& pairs, const std::string& template_path) {
  TiXmlDocument doc;
  if (!template_path.empty()) {
    doc = LoadXml(template_path, "read srdf");
  } else {
    doc.LinkEndChild(new TiXmlDeclaration("1.0", "", ""));
    auto* root = new TiXmlElement("robot");
    root->SetAttribute("name", robot_name);
    doc.LinkEndChild(root);
  }
  TiXmlElement* root = doc.RootElement();
  root->LinkEndChild(new TiXmlComment(
      " disable_collisions below written by 'bigrasp robot init' (docs/robot_setup.md) "));
  for (const SrdfDisabledPair& p : pairs) {
    auto* e = new TiXmlElement("disable_collisions");
    e->SetAttribute("link1", p.link1);
    e->SetAttribute("link2", p.link2);
    e->SetAttribute("reason", p.reason);
    root->LinkEndChild(e);
  }
  if (!doc.SaveFile(out_path)) Fail("write srdf '", out_path, "': cannot write the file");
}

}  // namespace bigrasp
