// A URDF as MuJoCo 2.2.2 should load it to compare dynamics with tvsim: geometry removed
// (the dynamics come from the inertials, and MuJoCo looks for meshes elsewhere), every link
// its own body (fusestatic off, so each inertia stays checkable), and for a floating base a
// world link with a floating joint to the root. Used by the MuJoCo reference tests and the
// physics benchmark. Needs tinyxml2 (which MuJoCo's loader uses as well).
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <tinyxml2.h>

namespace tvsim::test {

// Writes the MuJoCo form of the URDF at `in` to `out`; false when `in` cannot be read.
inline bool write_mujoco_urdf(const std::string& in, const std::string& out, bool floating) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(in.c_str()) != tinyxml2::XML_SUCCESS || !doc.RootElement()) return false;
  tinyxml2::XMLElement* robot = doc.RootElement();
  std::string root;
  std::vector<std::string> children;
  for (auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint"))
    children.push_back(e->FirstChildElement("child")->Attribute("link"));
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    if (std::find(children.begin(), children.end(), l->Attribute("name")) == children.end()) root = l->Attribute("name");
    while (auto* v = l->FirstChildElement("visual")) l->DeleteChild(v);
    while (auto* v = l->FirstChildElement("collision")) l->DeleteChild(v);
  }
  auto* mj = doc.NewElement("mujoco");
  auto* comp = doc.NewElement("compiler");
  comp->SetAttribute("fusestatic", "false");
  mj->InsertEndChild(comp);
  robot->InsertFirstChild(mj);
  if (floating) {
    auto* w = doc.NewElement("link");
    w->SetAttribute("name", "world");
    robot->InsertFirstChild(w);
    auto* j = doc.NewElement("joint");
    j->SetAttribute("name", "mujoco_free");
    j->SetAttribute("type", "floating");
    auto* p = doc.NewElement("parent");
    p->SetAttribute("link", "world");
    auto* ch = doc.NewElement("child");
    ch->SetAttribute("link", root.c_str());
    j->InsertEndChild(p);
    j->InsertEndChild(ch);
    robot->InsertAfterChild(w, j);
  }
  return doc.SaveFile(out.c_str()) == tinyxml2::XML_SUCCESS;
}

}  // namespace tvsim::test
