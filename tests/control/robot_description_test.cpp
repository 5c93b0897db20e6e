// RobotDescription against the URDF text (read here with tinyxml2, apart from urdfdom): every
// joint's type, frame, axis, limits and drive, every link's inertia, visuals and collisions; the
// tree and its carriers; the mesh-path rule with package://; errors that name the element and the
// field; and the model built from a description against reference values of B and g.
#include "hrisim/control/robot_description.h"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "hrisim/control/robot_model.h"

namespace hrisim::control {
namespace {

namespace fs = std::filesystem;

const std::string kAssets = HRISIM_ASSETS_DIR;
const std::string kUrdf = kAssets + "/lwr4/lwr4.urdf";
const std::string kBlockToolUrdf =
    std::string(HRISIM_TESTS_DIR) + "/assets/package_robot/urdf/lwr4_block_tool.urdf";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The three numbers of an attribute such as xyz="0 0 0.102" (zero when absent).
Eigen::Vector3d Triple(const tinyxml2::XMLElement* element, const char* name,
                       const Eigen::Vector3d& absent = Eigen::Vector3d::Zero()) {
  const char* text = element ? element->Attribute(name) : nullptr;
  if (!text) return absent;
  Eigen::Vector3d v;
  std::istringstream(text) >> v.x() >> v.y() >> v.z();
  return v;
}

double Number(const tinyxml2::XMLElement* element, const char* name) {
  return element ? element->DoubleAttribute(name) : 0.0;
}

class Lwr4Description : public ::testing::Test {
 protected:
  Lwr4Description() : robot_(RobotDescription::FromUrdfFile(kUrdf)) {
    EXPECT_EQ(xml_.Parse(ReadText(kUrdf).c_str()), tinyxml2::XML_SUCCESS);
  }
  const tinyxml2::XMLElement* Robot() const { return xml_.FirstChildElement("robot"); }
  const LinkDescription& Link(const std::string& name) const {
    const int index = robot_.FindLink(name);
    EXPECT_GE(index, 0) << name;
    return robot_.links()[static_cast<std::size_t>(std::max(index, 0))];
  }

  RobotDescription robot_;
  tinyxml2::XMLDocument xml_;
};

TEST_F(Lwr4Description, EveryJointAsTheUrdfWritesIt) {
  EXPECT_EQ(robot_.name(), "lwr4");
  EXPECT_EQ(robot_.source(), kUrdf);
  std::map<std::string, const tinyxml2::XMLElement*> joints;
  for (const auto* j = Robot()->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    joints[j->Attribute("name")] = j;
  }
  ASSERT_EQ(joints.size(), 9u);  // seven revolute joints, the tool's and the tip's fixed ones
  ASSERT_EQ(robot_.joints().size(), joints.size());
  int revolute = 0, drives = 0;
  auto it = joints.begin();
  for (const JointDescription& joint : robot_.joints()) {  // in name order, as the map
    SCOPED_TRACE(joint.name);
    const auto& [name, xml] = *it++;
    EXPECT_EQ(joint.name, name);
    const std::string type = xml->Attribute("type");
    EXPECT_EQ(joint.type, type == "revolute" ? JointType::kRevolute : JointType::kFixed) << type;
    EXPECT_EQ(robot_.links()[joint.parent_link].name,
              xml->FirstChildElement("parent")->Attribute("link"));
    EXPECT_EQ(robot_.links()[joint.child_link].name,
              xml->FirstChildElement("child")->Attribute("link"));
    const tinyxml2::XMLElement* origin = xml->FirstChildElement("origin");
    EXPECT_LT((joint.origin.translation() - Triple(origin, "xyz")).norm(), 1e-15);
    EXPECT_LT((joint.origin.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);  // rpy 0
    if (type != "revolute") {
      EXPECT_FALSE(joint.limits.has_value());
      EXPECT_FALSE(joint.drive.has_value());
      continue;
    }
    ++revolute;
    EXPECT_EQ(joint.axis, Triple(xml->FirstChildElement("axis"), "xyz").normalized());
    const tinyxml2::XMLElement* limit = xml->FirstChildElement("limit");
    ASSERT_TRUE(joint.limits.has_value());
    EXPECT_EQ(joint.limits->lower, Number(limit, "lower"));
    EXPECT_EQ(joint.limits->upper, Number(limit, "upper"));
    EXPECT_EQ(joint.limits->velocity, Number(limit, "velocity"));
    EXPECT_EQ(joint.limits->effort, Number(limit, "effort"));
    const tinyxml2::XMLElement* drive = xml->FirstChildElement("drive");
    ASSERT_TRUE(joint.drive.has_value());
    ++drives;
    EXPECT_EQ(joint.drive->reflected_inertia, Number(drive, "reflected_inertia"));
    EXPECT_EQ(joint.drive->gear_ratio, Number(drive, "gear_ratio"));
    EXPECT_EQ(joint.drive->coulomb_friction, Number(drive, "coulomb_friction"));
    EXPECT_EQ(joint.drive->viscous_friction, Number(drive, "viscous_friction"));
  }
  EXPECT_EQ(revolute, 7);
  EXPECT_EQ(drives, 7);
  // Spot values, as docs/robot_model.md gives them.
  const JointDescription& a1 = robot_.joints()[0];
  EXPECT_EQ(a1.name, "joint_1");
  EXPECT_DOUBLE_EQ(a1.limits->upper, 2.9670597283903604);  // 170 degrees
  EXPECT_DOUBLE_EQ(a1.limits->effort, 176.0);
  EXPECT_DOUBLE_EQ(a1.drive->gear_ratio, 160.0);
}

TEST_F(Lwr4Description, EveryLinkInertiaVisualAndCollisionAsTheUrdfWritesIt) {
  int links = 0, inertials = 0, visuals = 0, collisions = 0;
  for (const auto* l = Robot()->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    ++links;
    const LinkDescription& link = Link(l->Attribute("name"));
    SCOPED_TRACE(link.name);
    const tinyxml2::XMLElement* inertial = l->FirstChildElement("inertial");
    EXPECT_EQ(link.inertial.has_value(), inertial != nullptr);
    if (inertial) {
      ++inertials;
      const tinyxml2::XMLElement* in = inertial->FirstChildElement("inertia");
      EXPECT_EQ(link.inertial->mass, Number(inertial->FirstChildElement("mass"), "value"));
      EXPECT_LT((link.inertial->origin.translation() -
                 Triple(inertial->FirstChildElement("origin"), "xyz"))
                    .norm(),
                1e-15);
      Eigen::Matrix3d expected;
      expected << Number(in, "ixx"), Number(in, "ixy"), Number(in, "ixz"), Number(in, "ixy"),
          Number(in, "iyy"), Number(in, "iyz"), Number(in, "ixz"), Number(in, "iyz"),
          Number(in, "izz");
      EXPECT_EQ(link.inertial->inertia, expected);
    }
    std::vector<const tinyxml2::XMLElement*> xml_visuals, xml_collisions;
    for (const auto* v = l->FirstChildElement("visual"); v; v = v->NextSiblingElement("visual")) {
      xml_visuals.push_back(v);
    }
    for (const auto* c = l->FirstChildElement("collision"); c;
         c = c->NextSiblingElement("collision")) {
      xml_collisions.push_back(c);
    }
    ASSERT_EQ(link.visuals.size(), xml_visuals.size());
    for (std::size_t k = 0; k < xml_visuals.size(); ++k) {
      ++visuals;
      const GeometryDescription& g = link.visuals[k].geometry;
      const tinyxml2::XMLElement* mesh =
          xml_visuals[k]->FirstChildElement("geometry")->FirstChildElement("mesh");
      ASSERT_NE(mesh, nullptr);  // the shipped visuals are meshes next to the URDF
      EXPECT_EQ(g.shape, GeometryShape::kMesh);
      EXPECT_EQ(g.mesh_uri, mesh->Attribute("filename"));
      EXPECT_EQ(g.mesh_file, (fs::path(kUrdf).parent_path() / g.mesh_uri).string());
      EXPECT_TRUE(fs::is_regular_file(g.mesh_file)) << g.mesh_file;
      EXPECT_EQ(g.size, Eigen::Vector3d::Ones());
      EXPECT_TRUE(link.visuals[k].rgba.has_value());  // every visual names a material
    }
    ASSERT_EQ(link.collisions.size(), xml_collisions.size());
    for (std::size_t k = 0; k < xml_collisions.size(); ++k) {
      ++collisions;
      const GeometryDescription& g = link.collisions[k];
      const tinyxml2::XMLElement* geometry = xml_collisions[k]->FirstChildElement("geometry");
      EXPECT_LT(
          (g.origin.translation() - Triple(xml_collisions[k]->FirstChildElement("origin"), "xyz"))
              .norm(),
          1e-15);
      if (const auto* c = geometry->FirstChildElement("cylinder")) {
        EXPECT_EQ(g.shape, GeometryShape::kCylinder);
        EXPECT_EQ(g.size,
                  Eigen::Vector3d(Number(c, "radius"), Number(c, "radius"), Number(c, "length")));
      } else if (const auto* s = geometry->FirstChildElement("sphere")) {
        EXPECT_EQ(g.shape, GeometryShape::kSphere);
        EXPECT_EQ(g.size, Eigen::Vector3d::Constant(Number(s, "radius")));
      } else {
        ADD_FAILURE() << "the shipped collisions are cylinders and spheres";
      }
    }
  }
  EXPECT_EQ(links, 10);  // base, seven links, the tool and its tip
  EXPECT_EQ(robot_.links().size(), 10u);
  EXPECT_EQ(inertials, 9);
  EXPECT_EQ(visuals, 9);
  EXPECT_EQ(collisions, 11);  // link_1 and link_3 have two
  // kuka_orange, the material of link_1's visual, as the <material> at the top defines it.
  EXPECT_EQ(*Link("link_1").visuals[0].rgba, Eigen::Vector4d(1.0, 0.45f, 0.0, 1.0));
}

TEST_F(Lwr4Description, TheTreeAndTheLinksCarriers) {
  EXPECT_EQ(robot_.links()[robot_.root()].name, "base_link");
  EXPECT_EQ(Link("base_link").parent_joint, -1);
  EXPECT_EQ(robot_.FindLink("no_such_link"), -1);
  for (int i = 1; i <= 7; ++i) {
    const LinkDescription& link = Link("link_" + std::to_string(i));
    ASSERT_GE(link.parent_joint, 0);
    EXPECT_EQ(robot_.joints()[link.parent_joint].name, "joint_" + std::to_string(i));
    EXPECT_EQ(robot_.MovingJointsAbove(robot_.FindLink(link.name)), i);
  }
  const LinkDescription& link_7 = Link("link_7");
  ASSERT_EQ(link_7.child_joints.size(), 1u);
  EXPECT_EQ(robot_.joints()[link_7.child_joints[0]].name, "tool_joint");
  // The tool and its tip ride on link_7 through fixed joints: at the flange and 0.12 m along z.
  Eigen::Isometry3d to_tip;
  EXPECT_EQ(robot_.Carrier(robot_.FindLink("tool_tip"), &to_tip), robot_.FindLink("link_7"));
  EXPECT_LT((to_tip.translation() - Eigen::Vector3d(0, 0, 0.12)).norm(), 1e-15);
  EXPECT_EQ(robot_.MovingJointsAbove(robot_.FindLink("tool_tip")), 7);
  Eigen::Isometry3d to_link;
  EXPECT_EQ(robot_.Carrier(robot_.FindLink("link_3"), &to_link), robot_.FindLink("link_3"));
  EXPECT_TRUE(to_link.isApprox(Eigen::Isometry3d::Identity(), 0.0));
  EXPECT_EQ(robot_.Carrier(robot_.root(), nullptr), robot_.root());
}

TEST(MeshPaths, OneRuleForRelativeAbsoluteFileAndPackagePaths) {
  const fs::path dir = fs::temp_directory_path() / "hrisim_mesh_paths" / "pkg" / "urdf";
  fs::create_directories(dir);
  fs::create_directories(dir.parent_path() / "meshes");
  std::ofstream(dir.parent_path() / "meshes" / "a.obj") << "v 0 0 0\n";
  EXPECT_EQ(ResolveMeshPath("meshes/a.obj", dir), (dir / "meshes/a.obj").string());
  EXPECT_EQ(ResolveMeshPath("/abs/a.obj", dir), "/abs/a.obj");
  EXPECT_EQ(ResolveMeshPath("file:///abs/a.obj", dir), "/abs/a.obj");
  EXPECT_EQ(ResolveMeshPath("file://rel/a.obj", dir), (dir / "rel/a.obj").string());
  // package://PKG/REST: REST in the URDF's folder or the first parent that holds it.
  EXPECT_EQ(ResolveMeshPath("package://pkg/meshes/a.obj", dir),
            (dir.parent_path() / "meshes/a.obj").string());
  std::ofstream(dir / "meshes.obj") << "v 0 0 0\n";
  EXPECT_EQ(ResolveMeshPath("package://pkg/meshes.obj", dir), (dir / "meshes.obj").string());
  // Nowhere: the URDF's folder, so that the reader names a path that says where it looked.
  EXPECT_EQ(ResolveMeshPath("package://pkg/meshes/missing.obj", dir),
            (dir / "meshes/missing.obj").string());
  EXPECT_EQ(ResolveMeshPath("package://only", dir), (dir / "only").string());
  fs::remove_all(dir.parent_path().parent_path());
}

TEST(MeshPaths, APackageMeshOfTheTestRobotIsFoundForItsVisualAndItsCollision) {
  const RobotDescription robot = RobotDescription::FromUrdfFile(kBlockToolUrdf);
  const LinkDescription& tool = robot.links()[robot.FindLink("tool")];
  ASSERT_EQ(tool.visuals.size(), 1u);
  ASSERT_EQ(tool.collisions.size(), 1u);
  const std::string expected =
      (fs::path(kBlockToolUrdf).parent_path().parent_path() / "meshes/tool_block.obj").string();
  for (const GeometryDescription* g : {&tool.visuals[0].geometry, &tool.collisions[0]}) {
    EXPECT_EQ(g->shape, GeometryShape::kMesh);
    EXPECT_EQ(g->mesh_uri, "package://hrisim_test_robot/meshes/tool_block.obj");
    EXPECT_EQ(g->mesh_file, expected);
    EXPECT_TRUE(fs::is_regular_file(g->mesh_file));
  }
  // Its links' meshes by a relative path: those of the shipped arm.
  const GeometryDescription& link_4 = robot.links()[robot.FindLink("link_4")].visuals[0].geometry;
  EXPECT_TRUE(fs::equivalent(link_4.mesh_file, kAssets + "/lwr4/meshes/link_4.obj"));
}

// The shipped URDF with the n-th match of `pattern` (0 first) replaced.
std::string Edited(const std::string& pattern, const std::string& replacement, int n = 0) {
  std::string urdf = ReadText(kUrdf);
  std::size_t at = 0;
  for (int i = 0; i <= n; ++i) {
    at = urdf.find(pattern, i == 0 ? 0 : at + 1);
    if (at == std::string::npos) return "";
  }
  return urdf.replace(at, pattern.size(), replacement);
}

std::string DescriptionError(const std::string& urdf) {
  try {
    RobotDescription::FromUrdfString(urdf);
  } catch (const ModelError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(DescriptionErrors, BadGeometryAndNumbersNameTheElementAndTheField) {
  EXPECT_EQ(DescriptionError(Edited(R"(<origin xyz="0 0 0.07" rpy="0 0 0"/>)",
                                    R"(<origin xyz="0 0 0.07" rpy="0 nan 0"/>)")),
            "link link_1: a <collision> that cannot be read (a value that is not a number, or no "
            "known geometry)");
  EXPECT_EQ(DescriptionError(Edited(R"(<cylinder radius="0.06" length="0.14"/>)",
                                    R"(<cylinder radius="0" length="0.14"/>)")),
            "link link_1 <collision> <cylinder radius>: 0 m must be finite and in (0, 100] m");
  EXPECT_EQ(DescriptionError(Edited(R"(<sphere radius="0.07"/>)", R"(<sphere radius="1e300"/>)")),
            "link link_1 <collision> <sphere radius>: 1e+300 m must be finite and in (0, 100] m");
  EXPECT_EQ(DescriptionError(Edited(R"(<mesh filename="meshes/link_2.obj"/>)",
                                    R"(<mesh filename="meshes/link_2.obj" scale="1 0 1"/>)")),
            "link link_2 <visual> <mesh scale>: (1, 0, 1) must be finite and non-zero, each "
            "within 1000");
  EXPECT_EQ(DescriptionError(
                Edited(R"(<visual><geometry>)", R"(<visual><origin xyz="200 0 0"/><geometry>)", 3)),
            "link link_3 <visual> <origin xyz>: (200, 0, 0) m; each component must lie within "
            "100 m");
  EXPECT_EQ(DescriptionError(Edited(R"(<mass value="2.3034"/>)", R"(<mass value="-1"/>)")),
            "link link_1: inertial mass -1 kg must be finite, in [0, 1e+06] kg, and its inertia "
            "finite");
  EXPECT_EQ(DescriptionError(Edited(R"(ixx="1.561e-2")", R"(ixx="-1.561e-2")")),
            "link link_1: inertia tensor must be positive definite");
  EXPECT_EQ(DescriptionError(Edited(R"(velocity="2.234021442552742")", R"(velocity="0")")),
            "joint joint_3: limits must be finite with lower < upper, velocity > 0 and effort > 0 "
            "(got lower -2.96706, upper 2.96706, velocity 0, effort 100)");
  EXPECT_EQ(DescriptionError(Edited(R"(<axis xyz="0 0 1"/>)", R"(<axis xyz="0 0 0"/>)")),
            "joint joint_1: axis must be a non-zero finite vector");
  EXPECT_EQ(DescriptionError(Edited(R"(gear_ratio="160")", R"(gear_ratio="0.5")")),
            "joint joint_1 <drive gear_ratio>: '0.5' is not a number in [1, 10000]");
  EXPECT_EQ(DescriptionError("<robot name='x'><link name='a'>").rfind("not a valid URDF", 0), 0u);
  // A file's errors name the file first.
  try {
    RobotDescription::FromUrdfFile("/nonexistent/robot.urdf");
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()), "URDF file /nonexistent/robot.urdf: cannot be opened");
  }
  // A drive on a fixed joint is the URDF's to say; the model refuses it, naming the joint.
  const std::string fixed_drive =
      Edited(R"(<joint name="tool_joint" type="fixed">)",
             R"(<joint name="tool_joint" type="fixed"><drive reflected_inertia="1"/>)");
  EXPECT_EQ(DescriptionError(fixed_drive), "(accepted)");
  try {
    RobotModel::FromUrdfString(fixed_drive);
    FAIL();
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()),
              "joint tool_joint: a <drive> on a joint that is not one of the chain's 7");
  }
}

// Reference values: B (geared and folded drives) and g of the shipped URDF at three
// configurations, the upper triangle of B row by row, printed to 17 digits.
struct Reference {
  std::array<double, 7> q;
  std::array<double, 28> geared, folded;
  std::array<double, 7> gravity;
};
// clang-format off
const Reference kReferences[] = {
    {{0.0, -0.9, 0.0, 1.3, 0.0, -0.95, 0.0},
     {3.7035401559578602, 0.0051159903725913579, 0.76350996858513809, 0.0070279980722900495,
      0.0078956806060511524, -4.5352790006423366e-05, -0.002586238595144182, 3.905907461144174,
      0.030519475772268122, -0.59870421468162682, 0.0069021538227537543, 0.0092477106826848437, 0,
      2.4447731455126163, -0.0031454991795681203, 0.015129831921044497, -2.8490433294382941e-05,
      -0.0016246642856565028, 2.3733229301706187, -0.004053957904982833, -0.016760204120854164, 0,
      0.78642697262227734, 2.6381883382831142e-05, 0.0015044244247731137, 0.3985338657109701, 0,
      0.39909258000000003},
     {5.1478722737708589, 0.0051159903725913579, 2.1336039015902948, 0.0070279980722900495,
      -0.67800124043536947, -4.5352790006423366e-05, -0.39907847545814668, 6.2168171877066749,
      0.030519475772268122, -2.8976889412441262, 0.0069021538227537543, 0.39780396068268475, 0,
      2.6577382279455199, -0.0031454991795681203, 0.075623457224425789, -2.8490433294382941e-05,
      -0.25069943178036452, 2.7643076567331182, -0.004053957904982833, -0.40531645412085404, 0,
      0.92142543044975056, 2.6381883382831142e-05, 0.23214540491651206, 0.39853386571096999, 0,
      0.39909257999999997},
     {0, 34.764049038294601, 0.37128738947287099, -10.441297884193492, 0.21112277402537874,
      -0.0024658533888827702, 0}},
    {{0.4, 0.7, -1.1, -1.6, 2.1, 1.2, -2.5},
     {3.1386682164222326, 0.23633530997445748, 0.50980450824497436, 0.25150276188842796,
      0.00092478295813552141, 0.020828282086758031, -0.00056933019477166098, 3.2590921620347966,
      0.4645514627636923, -0.20362178788444701, -0.016668022351380391, -0.005261171140883758,
      7.7319751216244331e-05, 2.4656896019038013, 0.00082392961048356446, -0.0031780439766380016,
      0.012275622073742855, 0.0011890781318332256, 2.3664862701756895, 0.012640419316020033,
      0.0071337431711119559, -0.0020808185312729119, 0.78729176697426451, 1.6434515967017307e-05,
      0.00093717673113564754, 0.39853386571096994, 2.2090493118947338e-17, 0.39909258000000003},
     {5.3906013424638033, -0.14159380532662352, 2.3222062499178255, 1.60362943249446,
      -0.27336796116329665, 0.38701151772849673, -0.08785246132679643, 4.2949838055120741,
      0.40538789428269845, -1.1283145269088566, -0.69930738315856755, -0.10296728675042699,
      0.011931091159229357, 2.8417726099270491, 0.023555935189946003, 0.040773866855517933,
      0.34753800070363938, 0.18348480644577325, 2.7243959843143135, -0.10367673265123822,
      0.20329485240154035, -0.32108788753079648, 0.83967967424121792, 1.6434515966974941e-05,
      0.14461429111710231, 0.39853386571096966, -6.7254054266458637e-17, 0.39909258000000009},
     {0, -24.323202162525345, -7.4274397424113827, 9.8182928417343973, 0.22787416699801133,
      0.073843613009871856, 0}},
    {{-2.5, 1.8, 2.6, 0.3, -1.9, -1.7, 2.9},
     {4.3699263510309931, -0.044746651610870415, 0.2160491068441516, -0.47620219921326057,
      -0.015248314300375524, 0.001777072794867061, 0.0019782758929351592, 4.6113467309170479,
      0.14601460562566493, 0.81053673276297578, 0.022866380593995646, 0.0081128635164307,
      -0.0016205972525264196, 2.0710431519331221, 0.0039628520626808069, 0.015949437340895024,
      0.0023688254814365857, -7.331619541590095e-05, 2.3542716682067648, 0.011737389899343699,
      0.0026973996364714225, -0.002427044393592839, 0.78777084378790407, -5.8436638171497859e-06,
      -0.00033323438093136475, 0.39853386571097005, 9.3981822720098521e-18, 0.39909258000000003},
     {5.467031082968723, -0.85350800054802811, -0.53234807180394816, -1.6536314408871609,
      -0.41212064735022591, 0.20715364372856837, 0.30526469169181175, 6.411603430292276,
      0.12141430269545153, 2.7740104639785166, -0.062399788117687517, 0.29683132517755439,
      -0.25007185419172262, 2.8101431151142511, 0.04992474445678205, 0.75411443339463147,
      0.11102889065862018, -0.011313308659107806, 2.7464887468108188, 0.059978309582323572,
      0.1283135814010786, -0.37451346456697043, 0.79439434562765376, -5.8436638172025459e-06,
      -0.051420881647196159, 0.39853386571096999, -5.6162167845472994e-17, 0.39909258000000003},
     {0, -41.42485588228331, -2.1067140818193195, -9.3320666666466341, -0.33942135390071182,
      -0.10798634188798299, -3.1225022567582528e-17}},
};
// clang-format on

TEST(ModelFromDescription, BAndGEqualTheReferenceValuesAndTheFileReadersModel) {
  const auto robot =
      std::make_shared<const RobotDescription>(RobotDescription::FromUrdfFile(kUrdf));
  const RobotModel geared = RobotModel::FromDescription(*robot);
  const RobotModel folded = geared.WithDriveModel(DriveModel::kFolded);
  const RobotModel from_file = RobotModel::FromUrdfFile(kUrdf);
  ModelData data, other;
  double worst = 0.0;
  for (const Reference& ref : kReferences) {
    const Vector7 q = Eigen::Map<const Vector7>(ref.q.data());
    for (const auto& [model, expected] :
         {std::pair{&geared, &ref.geared}, std::pair{&folded, &ref.folded}}) {
      const Matrix7& b = ComputeMassMatrix(*model, data, q);
      int k = 0;
      for (int i = 0; i < kDof; ++i) {
        for (int j = i; j < kDof; ++j, ++k) {
          EXPECT_NEAR(b(i, j), (*expected)[k], 1e-12) << i << "," << j;
          EXPECT_EQ(b(j, i), b(i, j));
          worst = std::max(worst, std::abs(b(i, j) - (*expected)[k]));
        }
      }
    }
    const Vector7& g = ComputeGravity(geared, data, q);
    for (int i = 0; i < kDof; ++i) {
      EXPECT_NEAR(g[i], ref.gravity[i], 1e-12) << i;
      worst = std::max(worst, std::abs(g[i] - ref.gravity[i]));
    }
    // The file reader's model is the description's, to the bit.
    EXPECT_EQ(ComputeMassMatrix(from_file, other, q), ComputeMassMatrix(geared, data, q));
    EXPECT_EQ(ComputeGravity(from_file, other, q), ComputeGravity(geared, data, q));
  }
  std::cout << "largest difference from the reference B and g: " << worst << "\n";
}

}  // namespace
}  // namespace hrisim::control
