// A multibody's initial joint state by joint name, the one syntax of the scene's
// <multibody q0="..." qd0="..."> and of `tvsim run MODEL --q0 ... --qd0 ...`:
//
//   q0="shoulder:0.3 elbow:-1.2 wrist:1,0,0,0"      qd0="shoulder:0.5 wrist:0,0,1"
//
// Items are separated by white space; each is JOINT:VALUE (the joint's name, then a
// colon, then the value; a name may itself hold colons: the last one separates). A
// revolute or prismatic joint takes one number [rad or m; rad/s or m/s]; a spherical joint
// takes a quaternion w,x,y,z in q0 (its norm within 1e-3 of 1) and an angular velocity
// x,y,z [rad/s, link frame] in qd0, comma-separated. Numbers follow the scene's rule
// (finite decimals; no NaN, infinities, hexadecimal). A joint named twice, an unknown
// joint (the message lists the joints), a fixed joint, or a position outside the joint's
// stops is an error at `loc`.
#pragma once

#include <string>
#include <vector>

#include "engine/spec/spec.h"

namespace tvsim {

struct JointValue {
  std::string joint;
  std::vector<double> value;
};

// Throws InputError at loc naming element: "attribute 'attr': ..." (attr is e.g. "q0",
// or "--q0" for the command line, when the message then names the option).
std::vector<JointValue> parse_joint_values(const std::string& text, const SourceLoc& loc, const std::string& element,
                                           const std::string& attr);

// Sets the joints' initial positions (rates when `rates`) in the bodies given (the first
// body that has a joint of that name takes it). Errors as above.
void set_joint_values(std::vector<MultibodySpec*> bodies, const std::vector<JointValue>& values, bool rates,
                      const SourceLoc& loc, const std::string& element, const std::string& attr);

// A strict number list: `count` finite decimal numbers separated by white space or commas
// (count < 0: any number). Throws InputError as above.
std::vector<double> parse_numbers(const std::string& text, int count, const SourceLoc& loc, const std::string& element,
                                  const std::string& attr);

}  // namespace tvsim
