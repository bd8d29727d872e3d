#include "io/urdf.hpp"

#include <map>
#include <vector>

#include <tinyxml2.h>

#include "core/error.hpp"
#include "core/names.hpp"
#include "core/text.hpp"
#include "io/model_limits.hpp"
#include "io/model_tree.hpp"
#include "io/number_text.hpp"

namespace soadyn {

namespace {

using tinyxml2::XMLElement;

// Everything the loader reads, with the line each came from.
struct UrdfJoint {
  TreeJoint tree;
  std::string type, parent, child;
};

class UrdfReader {
 public:
  explicit UrdfReader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw ModelError(source_ + ":" + std::to_string(line) + ": " + what);
  }

  std::string required_attribute(const XMLElement* e, const char* name) const {
    const char* v = e->Attribute(name);
    if (!v)
      fail(e->GetLineNum(), std::string("<") + e->Name() + "> lacks the attribute '" + name + "'");
    return v;
  }

  // A name attribute: valid UTF-8 without control characters (core/names.hpp).
  std::string name_attribute(const XMLElement* e, const char* attr, const char* what) const {
    std::string name = required_attribute(e, attr);
    try {
      check_name(name, what);
    } catch (const ModelError& err) {
      fail(e->GetLineNum(), err.what());
    }
    return name;
  }

  std::vector<double> numbers(const XMLElement* e, const char* attr, const std::string& text,
                              size_t count) const {
    std::vector<double> out;
    std::string why;
    const std::string element =
        std::string("<") + e->Name() + " " + attr + "=" + quote(text, 80, '"') + ">";
    if (!parse_numbers(text, out, why)) fail(e->GetLineNum(), element + ": " + why);
    if (out.size() != count)
      fail(e->GetLineNum(), element + ": expected " + std::to_string(count) + " number" +
                                (count > 1 ? "s" : "") + ", got " + std::to_string(out.size()));
    return out;
  }

  double number(const XMLElement* e, const char* attr, double fallback) const {
    const char* v = e->Attribute(attr);
    return v ? numbers(e, attr, v, 1)[0] : fallback;
  }

  Vec3<double> vec3(const XMLElement* e, const char* attr, const Vec3<double>& fallback) const {
    const char* v = e->Attribute(attr);
    if (!v) return fallback;
    const std::vector<double> x = numbers(e, attr, v, 3);
    return {x[0], x[1], x[2]};
  }

  // <origin xyz rpy>: the pose of the child frame in the parent frame.
  Transform<double> origin(const XMLElement* parent) const {
    Transform<double> X;
    if (const XMLElement* o = parent->FirstChildElement("origin")) {
      X.p = vec3(o, "xyz", Vec3<double>::Zero());
      const Vec3<double> rpy = vec3(o, "rpy", Vec3<double>::Zero());
      X.R = rotation_from_rpy(rpy[0], rpy[1], rpy[2]);
    }
    return X;
  }

  TreeBody link(const XMLElement* e) const {
    TreeBody l;
    l.name = name_attribute(e, "name", "<link>");
    l.line = e->GetLineNum();
    const XMLElement* in = e->FirstChildElement("inertial");
    if (!in) return l;  // a massless link (common for frames such as tool0)
    const Transform<double> X = origin(in);
    const XMLElement* m = in->FirstChildElement("mass");
    if (!m) fail(in->GetLineNum(), "link " + quote(l.name) + ": <inertial> lacks <mass>");
    const XMLElement* I = in->FirstChildElement("inertia");
    if (!I) fail(in->GetLineNum(), "link " + quote(l.name) + ": <inertial> lacks <inertia>");
    l.inertia.mass = numbers(m, "value", required_attribute(m, "value"), 1)[0];
    auto moment = [&](const char* name) {
      return numbers(I, name, required_attribute(I, name), 1)[0];
    };
    // Read before the comma initializer: a moment that throws inside one
    // unwinds through Eigen's "too few coefficients" assertion (an abort in a
    // build with assertions instead of the ModelError).
    const double ixx = moment("ixx"), ixy = moment("ixy"), ixz = moment("ixz");
    const double iyy = moment("iyy"), iyz = moment("iyz"), izz = moment("izz");
    Mat3<double> J;
    J << ixx, ixy, ixz,  //
        ixy, iyy, iyz,   //
        ixz, iyz, izz;
    // The inertial frame's rotation turns the inertia into the link frame.
    l.inertia.com = X.p;
    l.inertia.I_com = X.R * J * X.R.transpose();
    try {
      validate_inertia(l.inertia, "link " + quote(l.name));
    } catch (const ModelError& err) {
      fail(in->GetLineNum(), err.what());
    }
    return l;
  }

  // A non-negative limit attribute (issue: negative effort and velocity limits are refused).
  double non_negative(const XMLElement* e, const char* attr, double fallback,
                      const std::string& joint) const {
    const double x = number(e, attr, fallback);
    if (x < 0)
      fail(e->GetLineNum(), "joint " + quote(joint) + ": negative " + attr + " limit " +
                                quote(e->Attribute(attr)) + " (limits are magnitudes, >= 0)");
    return x;
  }

  UrdfJoint joint(const XMLElement* e) const {
    UrdfJoint u;
    TreeJoint& j = u.tree;
    j.axis = Vec3<double>::UnitX();  // the URDF default
    j.name = name_attribute(e, "name", "<joint>");
    u.type = required_attribute(e, "type");
    j.line = e->GetLineNum();
    const XMLElement* p = e->FirstChildElement("parent");
    const XMLElement* c = e->FirstChildElement("child");
    if (!p) fail(j.line, "joint " + quote(j.name) + " lacks <parent>");
    if (!c) fail(j.line, "joint " + quote(j.name) + " lacks <child>");
    u.parent = required_attribute(p, "link");
    u.child = required_attribute(c, "link");
    j.origin = origin(e);
    if (const XMLElement* a = e->FirstChildElement("axis")) {
      j.axis = vec3(a, "xyz", j.axis);
      if (j.axis.cwiseAbs().maxCoeff() < 1e-12)
        fail(a->GetLineNum(), "joint " + quote(j.name) + ": axis is zero");
    }
    JointLimits& limits = j.limits[0];
    if (const XMLElement* lim = e->FirstChildElement("limit")) {
      if (u.type != "continuous") {
        limits.lower = number(lim, "lower", limits.lower);
        limits.upper = number(lim, "upper", limits.upper);
        if (limits.lower > limits.upper)
          fail(lim->GetLineNum(), "joint " + quote(j.name) + ": lower limit above upper limit");
      }
      limits.velocity = non_negative(lim, "velocity", limits.velocity, j.name);
      limits.effort = non_negative(lim, "effort", limits.effort, j.name);
    }
    if (const XMLElement* d = e->FirstChildElement("dynamics")) {
      limits.damping = number(d, "damping", 0.0);
      if (limits.damping < 0)
        fail(d->GetLineNum(), "joint " + quote(j.name) + ": negative damping");
    }
    if (const XMLElement* m = e->FirstChildElement("mimic")) {
      TreeJoint::Mimic mimic;
      mimic.leader = name_attribute(m, "joint", "<mimic>: the leader");
      mimic.multiplier = number(m, "multiplier", 1.0);
      mimic.offset = number(m, "offset", 0.0);
      mimic.line = m->GetLineNum();
      j.mimic = mimic;
    }
    if (u.type == "fixed") {
      j.fixed = true;
    } else {
      j.type = chain_joint_type(u);
    }
    return u;
  }

  JointType chain_joint_type(const UrdfJoint& u) const {
    const TreeJoint& j = u.tree;
    if (u.type == "revolute" || u.type == "continuous") return JointType::kRevolute;
    if (u.type == "prismatic") return JointType::kPrismatic;
    if (u.type == "floating") return JointType::kFree;
    if (u.type == "planar") {
      const Vec3<double> n = j.axis / j.axis.cwiseAbs().maxCoeff();
      if ((n.normalized() - Vec3<double>::UnitZ()).norm() > 1e-9)
        fail(j.line,
             "joint " + quote(j.name) + ": planar joints must have axis 0 0 1 (the plane normal)");
      return JointType::kPlanar;
    }
    fail(j.line, "joint " + quote(j.name) + " has unknown type " + quote(u.type) +
                     " (expected revolute, continuous, prismatic, fixed, floating or planar)");
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

ModelTree urdf_tree(const std::string& xml, const std::string& source) {
  UrdfReader r(source);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    r.fail(doc.ErrorLineNum(), "malformed XML: " + quote(doc.ErrorStr(), 200));
  const XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) r.fail(1, "no <robot> element");

  ModelTree tree;
  tree.source = source;
  tree.name = robot->Attribute("name") ? robot->Attribute("name") : "robot";
  try {
    check_name(tree.name, "<robot>");
  } catch (const ModelError& err) {
    r.fail(robot->GetLineNum(), err.what());
  }
  std::vector<TreeBody> links;
  std::map<std::string, std::size_t> link_index;
  for (const XMLElement* e = robot->FirstChildElement("link"); e;
       e = e->NextSiblingElement("link")) {
    TreeBody l = r.link(e);
    if (link_index.count(l.name)) r.fail(l.line, "duplicate link name " + quote(l.name));
    if (links.size() == static_cast<size_t>(kMaxModelLinks))
      r.fail(l.line, "more than " + std::to_string(kMaxModelLinks) +
                         " <link> elements (the limit on model size)");
    link_index.emplace(l.name, links.size());
    links.push_back(l);
  }
  if (links.empty()) r.fail(robot->GetLineNum(), "<robot> has no <link>");

  std::vector<UrdfJoint> joints;
  std::map<std::string, size_t> parent_joint_of;  // child link → joint
  std::map<std::string, int> joint_names;
  for (const XMLElement* e = robot->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint")) {
    UrdfJoint j = r.joint(e);
    const std::string& name = j.tree.name;
    if (joint_names.count(name)) r.fail(j.tree.line, "duplicate joint name " + quote(name));
    joint_names[name] = j.tree.line;
    if (!link_index.count(j.parent))
      r.fail(j.tree.line,
             "joint " + quote(name) + " names a missing parent link " + quote(j.parent));
    if (!link_index.count(j.child))
      r.fail(j.tree.line, "joint " + quote(name) + " names a missing child link " + quote(j.child));
    if (parent_joint_of.count(j.child))
      r.fail(j.tree.line, "link " + quote(j.child) + " is the child of two joints (" +
                              quote(joints[parent_joint_of[j.child]].tree.name) + " and " +
                              quote(name) + ")");
    parent_joint_of[j.child] = joints.size();
    joints.push_back(j);
  }

  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < links.size(); ++i)
    if (!parent_joint_of.count(links[i].name)) roots.push_back(i);
  if (roots.empty()) r.fail(robot->GetLineNum(), "the joints form a cycle: no link is the root");
  if (roots.size() > 1)
    r.fail(links[roots[1]].line, "more than one root link (" + quote(links[roots[0]].name) +
                                     " and " + quote(links[roots[1]].name) +
                                     "): the links are not connected into one chain");

  // Bodies in the tree: the root first, then the others in file order.
  std::vector<int> body_of(links.size());
  tree.bodies.push_back(links[roots[0]]);
  body_of[roots[0]] = 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (i == roots[0]) continue;
    body_of[i] = static_cast<int>(tree.bodies.size());
    tree.bodies.push_back(links[i]);
  }
  for (UrdfJoint& j : joints) {
    j.tree.parent = body_of[link_index[j.parent]];
    j.tree.child = body_of[link_index[j.child]];
    tree.joints.push_back(j.tree);
  }
  // Every link must hang from the root: one left over sits on a cycle of joints.
  std::vector<std::vector<int>> children(tree.bodies.size());
  for (const TreeJoint& j : tree.joints)
    children[static_cast<std::size_t>(j.parent)].push_back(j.child);
  std::vector<bool> reached(tree.bodies.size(), false);
  std::vector<int> stack{0};
  reached[0] = true;
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    for (int c : children[static_cast<std::size_t>(b)]) {
      if (reached[static_cast<std::size_t>(c)]) continue;
      reached[static_cast<std::size_t>(c)] = true;
      stack.push_back(c);
    }
  }
  for (std::size_t b = 0; b < tree.bodies.size(); ++b)
    if (!reached[b])
      r.fail(tree.bodies[b].line, "link " + quote(tree.bodies[b].name) +
                                      " is not connected to the root link " +
                                      quote(tree.bodies[0].name) + " (its joints form a cycle)");
  return tree;
}

}  // namespace

LoadedModel parse_urdf(const std::string& xml, const std::string& source,
                       const LoadOptions& options) {
  return reduce_to_chain(urdf_tree(xml, source), options);
}

Chain<double> parse_urdf(const std::string& xml, const std::string& source) {
  return parse_urdf(xml, source, LoadOptions{}).chain;
}

Chain<double> load_urdf(const std::string& path) {
  return parse_urdf(read_model_file(path), path);
}

LoadedModel load_urdf(const std::string& path, const LoadOptions& options) {
  return parse_urdf(read_model_file(path), path, options);
}

}  // namespace soadyn
