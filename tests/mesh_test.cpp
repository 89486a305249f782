// Collision meshes: reading STL, OBJ and COLLADA, the fitted bodies covering every vertex, package://
// resolution, SRDF pairs, unprotected links, and the bad-input errors (each an InputError naming the file
// and the field). Also prints the UR5e's fitted capsules against the sidecar's (the table in docs/robots.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/mesh.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"
#include "riskspace/urdf.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(RISKSPACE_SOURCE_DIR) / "data" / "robots";
const fs::path kMeshes = kData / "meshes";

fs::path tempDir() {
  const fs::path d = fs::path(::testing::TempDir()) / "riskspace_mesh_test";
  fs::create_directories(d);
  return d;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const fs::path p = tempDir() / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// A binary STL: 80-byte header, count, then per triangle a normal, three vertices and 2 attribute bytes.
std::string binaryStl(const std::vector<std::array<Eigen::Vector3f, 3>>& tris, std::uint32_t claimed) {
  std::string s(80, ' ');
  s.append(reinterpret_cast<const char*>(&claimed), 4);
  for (const auto& t : tris) {
    float buf[12] = {0, 0, 0};
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) buf[3 + 3 * v + k] = t[static_cast<size_t>(v)][k];
    s.append(reinterpret_cast<const char*>(buf), sizeof buf);
    s.append(2, '\0');
  }
  return s;
}

// A one-link robot whose collision is the mesh `filename` (with `extra` inside <mesh>).
std::string oneLinkUrdf(const std::string& filename, const std::string& extra = "", const std::string& origin = "") {
  return R"(<robot name="m">
  <link name="base"/>
  <link name="arm">
    <collision>)" + origin + R"(<geometry><mesh filename=")" + filename + "\" " + extra + R"(/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>)";
}

void expectInside(const std::vector<Eigen::Vector3d>& pts, const std::vector<Capsule>& caps, const std::string& what) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const auto& p : pts) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& c : caps) best = std::min(best, capsuleOutside(c, p));
    worst = std::max(worst, best);
  }
  EXPECT_LE(worst, 1e-9) << what << ": a vertex lies " << worst << " m outside";
}

std::vector<fs::path> shippedMeshes() {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(kMeshes))
    if (e.is_regular_file() && e.path().extension() == ".stl") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(MeshFit, EveryShippedMeshInsideItsFittedBodies) {
  const auto files = shippedMeshes();
  ASSERT_EQ(files.size(), 16u);  // 7 UR5e + 9 Panda
  for (const auto& f : files) {
    const TriangleMesh mesh = loadMesh(f.string());
    ASSERT_GT(mesh.vertices.size(), 10u) << f;
    double hull_volume = 0;
    const auto hull = convexHullVertices(mesh.vertices, &hull_volume);
    EXPECT_GT(hull_volume, 0) << f;
    const Capsule c = fitCapsule(mesh.vertices);
    expectInside(mesh.vertices, {c}, f.filename().string() + " capsule");
    // A body that covers the mesh holds its hull: never less volume.
    EXPECT_GE(capsuleVolume(c), hull_volume) << f;
    const auto three = fitCapsules(mesh, 3);
    EXPECT_GE(three.size(), 2u) << f;
    expectInside(mesh.vertices, three, f.filename().string() + " 3 capsules");
    // k capsules cover the triangles too, not only the vertices: points on every triangle (the centroid,
    // the edge midpoints, points near each corner) lie inside.
    std::vector<Eigen::Vector3d> on_faces;
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(t[0])];
      const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(t[1])];
      const Eigen::Vector3d& c3 = mesh.vertices[static_cast<size_t>(t[2])];
      on_faces.insert(on_faces.end(), {(a + b + c3) / 3, (a + b) / 2, (b + c3) / 2, (a + c3) / 2, 0.8 * a + 0.1 * (b + c3),
                                       0.8 * b + 0.1 * (a + c3), 0.8 * c3 + 0.1 * (a + b)});
    }
    expectInside(on_faces, three, f.filename().string() + " 3 capsules, points on the triangles");
    // The hull's vertices are mesh vertices, and fewer.
    EXPECT_LE(hull.size(), mesh.vertices.size());
  }
}

TEST(MeshFit, RecoversAKnownCapsule) {
  // Points on the surface of a capsule along a tilted axis: the fit finds (nearly) that capsule.
  const Eigen::Vector3d a(0.1, -0.2, 0.3), u = Eigen::Vector3d(1, 2, 0.5).normalized();
  const double len = 0.4, r = 0.06;
  const Eigen::Vector3d e1 = u.unitOrthogonal(), e2 = u.cross(e1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= 40; ++i)
    for (int k = 0; k < 24; ++k) {
      const double th = 2 * M_PI * k / 24;
      pts.push_back(a + len * i / 40.0 * u + r * (std::cos(th) * e1 + std::sin(th) * e2));
    }
  for (int i = 0; i <= 12; ++i)
    for (int k = 0; k < 24; ++k) {
      const double ph = M_PI / 2 * i / 12, th = 2 * M_PI * k / 24;
      const Eigen::Vector3d rad = std::cos(ph) * (std::cos(th) * e1 + std::sin(th) * e2);
      pts.push_back(a + len * u + r * (rad + std::sin(ph) * u));
      pts.push_back(a + r * (rad - std::sin(ph) * u));
    }
  const Capsule c = fitCapsule(pts);
  expectInside(pts, {c}, "known capsule");
  const Capsule truth{a, a + len * u, r};
  EXPECT_LE(capsuleVolume(c), capsuleVolume(truth) * 1.01);
  EXPECT_NEAR(c.radius, r, 0.002);
  EXPECT_NEAR((c.b - c.a).norm(), len, 0.01);
  EXPECT_GT(std::abs((c.b - c.a).normalized().dot(u)), 0.999);
}

TEST(MeshFormats, ObjAndColladaFromTheirDocumentedLayout) {
  // OBJ: a unit tetrahedron (v x y z, f i j k with 1-based indices).
  const std::string obj = writeFile("tet.obj", "# tetrahedron\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  const TriangleMesh t = loadMesh(obj);
  EXPECT_EQ(t.vertices.size(), 4u);
  EXPECT_EQ(t.triangles.size(), 4u);
  expectInside(t.vertices, {fitCapsule(t.vertices)}, "tetrahedron");
  // COLLADA 1.4: a box 0.2 x 0.4 x 0.6 as 12 triangles, placed by its node at (1, 2, 3).
  std::string pos, idx;
  for (int i = 0; i < 8; ++i)
    pos += formatNumber((i & 1) ? 0.1 : -0.1) + " " + formatNumber((i & 2) ? 0.2 : -0.2) + " " + formatNumber((i & 4) ? 0.3 : -0.3) + " ";
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) idx += std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + " ";
  const std::string dae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="box" name="box"><mesh>
      <source id="box-pos"><float_array id="box-pos-array" count="24">)" + pos + R"(</float_array>
        <technique_common><accessor source="#box-pos-array" count="8" stride="3">
          <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
        </accessor></technique_common></source>
      <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
      <triangles count="12"><input semantic="VERTEX" source="#box-vtx" offset="0"/><p>)" + idx + R"(</p></triangles>
    </mesh></geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene"><node id="n" name="n"><translate>1 2 3</translate><instance_geometry url="#box"/></node></visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
  const std::string daep = writeFile("box.dae", dae);
  const TriangleMesh b = loadMesh(daep);
  EXPECT_EQ(b.vertices.size(), 8u);
  EXPECT_EQ(b.triangles.size(), 12u);
  Eigen::Vector3d lo = b.vertices[0], hi = b.vertices[0];
  for (const auto& v : b.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_TRUE(lo.isApprox(Eigen::Vector3d(0.9, 1.8, 2.7), 1e-6)) << lo.transpose();  // the node's translation, Z up kept
  EXPECT_TRUE(hi.isApprox(Eigen::Vector3d(1.1, 2.2, 3.3), 1e-6)) << hi.transpose();
  // In a URDF with scale and origin: the fitted capsule covers the scaled, placed box.
  const std::string urdf = writeFile("dae_robot.urdf", oneLinkUrdf("box.dae", R"(scale="2 1 0.5")", R"(<origin xyz="0 0 1"/>)"));
  std::map<std::string, std::vector<TriangleMesh>> meshes;
  UrdfOptions o;
  o.meshes_out = &meshes;
  const Model m = loadUrdf(urdf, o);
  const Link& arm = m.link(m.linkIndex("arm"));
  ASSERT_EQ(arm.bodies.size(), 1u);
  ASSERT_EQ(meshes["arm"].size(), 1u);
  double zmax = -1;
  for (const auto& v : meshes["arm"][0].vertices) zmax = std::max(zmax, v.z());
  EXPECT_NEAR(zmax, 3.3 * 0.5 + 1, 1e-6);  // scaled, then placed by the origin
  expectInside(meshes["arm"][0].vertices, {std::get<Capsule>(arm.bodies[0].shape)}, "scaled box");
  EXPECT_EQ(arm.bodies[0].from, "fitted capsule from mesh box.dae");
  EXPECT_EQ(linkProtection(m, m.linkIndex("arm")), "fitted capsule from mesh box.dae");
  // The convex fit keeps the 8 corners.
  writeFile("dae_robot.riskspace.yaml", "mesh_fit: convex\n");
  const Model mc = loadUrdf(urdf);
  EXPECT_EQ(std::get<Convex>(mc.link(mc.linkIndex("arm")).bodies.at(0).shape).vertices.size(), 8u);
  fs::remove(tempDir() / "dae_robot.riskspace.yaml");
}

TEST(MeshPackages, PackagePathEnvironmentAndFileUri) {
  const std::string uri = "package://ur_description/meshes/ur5e/collision/wrist3.stl";
  // A folder holding the package, and the package folder itself.
  for (const fs::path& dir : {kMeshes, kMeshes / "ur_description"}) {
    const std::string p = resolveMeshUri(uri, ".", {dir.string()}, false, "x.urdf", 1, "f");
    EXPECT_TRUE(fs::equivalent(p, kMeshes / "ur_description/meshes/ur5e/collision/wrist3.stl")) << p;
  }
  // Through RISKSPACE_PACKAGE_PATH (colon-separated; an empty entry and a missing folder are skipped).
  ::setenv("RISKSPACE_PACKAGE_PATH", (":/nonexistent-folder:" + kMeshes.string()).c_str(), 1);
  EXPECT_NO_THROW(resolveMeshUri(uri, ".", {}, true, "x.urdf", 1, "f"));
  ::unsetenv("RISKSPACE_PACKAGE_PATH");
  EXPECT_THROW(resolveMeshUri(uri, ".", {}, true, "x.urdf", 1, "f"), InputError);
  // file:// and paths relative to the URDF.
  const std::string abs = (kMeshes / "ur_description/meshes/ur5e/collision/wrist3.stl").string();
  EXPECT_EQ(resolveMeshUri("file://" + abs, ".", {}, false, "x.urdf", 1, "f"), abs);
  EXPECT_TRUE(fs::equivalent(resolveMeshUri("collision/wrist3.stl", (kMeshes / "ur_description/meshes/ur5e").string(), {}, false, "x.urdf", 1, "f"), abs));
}

// ---- the UR5e fitted from its meshes against the sidecar's hand-made capsules ----

// Volume of a union of capsules, counted on a grid of `h` (the bounding box of the capsules).
double unionVolume(const std::vector<Capsule>& caps, double h) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& c : caps) {
    lo = lo.cwiseMin(c.a.cwiseMin(c.b) - Eigen::Vector3d::Constant(c.radius));
    hi = hi.cwiseMax(c.a.cwiseMax(c.b) + Eigen::Vector3d::Constant(c.radius));
  }
  long inside = 0;
  for (double x = lo.x() + h / 2; x < hi.x(); x += h)
    for (double y = lo.y() + h / 2; y < hi.y(); y += h)
      for (double z = lo.z() + h / 2; z < hi.z(); z += h) {
        const Eigen::Vector3d p(x, y, z);
        for (const auto& c : caps)
          if (capsuleOutside(c, p) <= 0) {
            ++inside;
            break;
          }
      }
  return static_cast<double>(inside) * h * h * h;
}

TEST(MeshFit, Ur5eFittedAgainstSidecar) {
  std::map<std::string, std::vector<TriangleMesh>> meshes;
  UrdfOptions o;
  o.package_path = {kMeshes.string()};
  o.fit_meshes = true;
  o.meshes_out = &meshes;
  const Model fitted = loadUrdf((kData / "ur5e.urdf").string(), o);
  const Model sidecar = loadBuiltinRobot("ur5e");
  ASSERT_EQ(meshes.size(), 7u);
  std::printf("| link | mesh vertices | mesh hull volume [l] | sidecar capsules volume [l] | fitted capsule volume [l] | fitted / sidecar | 3 fitted capsules volume [l] | largest vertex outside the sidecar capsules [mm] | vertices outside the sidecar |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  double total_s = 0, total_f = 0, total_h = 0, total_3 = 0;
  for (const Link& l : fitted.links()) {
    if (!meshes.count(l.name)) continue;
    std::vector<Eigen::Vector3d> verts;
    for (const auto& m : meshes[l.name]) verts.insert(verts.end(), m.vertices.begin(), m.vertices.end());
    double hull = 0;
    convexHullVertices(verts, &hull);
    std::vector<Capsule> fc, sc;
    for (const auto& b : l.bodies) fc.push_back(std::get<Capsule>(b.shape));
    for (const auto& b : sidecar.link(sidecar.linkIndex(l.name)).bodies) sc.push_back(std::get<Capsule>(b.shape));
    ASSERT_EQ(fc.size(), 1u) << l.name;
    expectInside(verts, fc, l.name);
    double gap = 0;
    long outside = 0;
    for (const auto& p : verts) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& c : sc) best = std::min(best, capsuleOutside(c, p));
      gap = std::max(gap, best);
      outside += best > 0;
    }
    const double vs = unionVolume(sc, 0.002), vf = capsuleVolume(fc[0]);
    TriangleMesh whole;
    for (const auto& m : meshes[l.name]) {
      const int base = static_cast<int>(whole.vertices.size());
      whole.vertices.insert(whole.vertices.end(), m.vertices.begin(), m.vertices.end());
      for (auto t : m.triangles) whole.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    }
    const auto three = fitCapsules(whole, 3);
    expectInside(verts, three, l.name + " 3 capsules");
    const double v3 = unionVolume(three, 0.002);
    total_3 += v3;
    // The grid estimate is good to about 2 % on the fitted capsule, whose volume is known exactly.
    EXPECT_NEAR(unionVolume(fc, 0.002), vf, 0.02 * vf) << l.name;
    EXPECT_GE(vf, hull);
    total_s += vs;
    total_f += vf;
    total_h += hull;
    std::printf("| %s | %zu | %s | %s | %s | %s | %s | %s | %ld of %zu |\n", l.name.c_str(), verts.size(),
                formatFixed(hull * 1e3, 2).c_str(), formatFixed(vs * 1e3, 2).c_str(), formatFixed(vf * 1e3, 2).c_str(),
                formatFixed(vf / vs, 2).c_str(), formatFixed(v3 * 1e3, 2).c_str(), formatFixed(gap * 1e3, 1).c_str(), outside,
                verts.size());
  }
  std::printf("| all | | %s | %s | %s | %s | %s | | |\n", formatFixed(total_h * 1e3, 2).c_str(), formatFixed(total_s * 1e3, 2).c_str(),
              formatFixed(total_f * 1e3, 2).c_str(), formatFixed(total_f / total_s, 2).c_str(), formatFixed(total_3 * 1e3, 2).c_str());
}

TEST(MeshRobots, PandaFromMeshesRunsAScenarioWithEveryLinkProtected) {
  const std::string urdf = (kData / "panda_meshes.urdf").string();
  const Model m = loadRobot(urdf);
  ASSERT_EQ(m.dof(), 7);
  for (const Link& l : m.links())
    if (l.joint.type != JointType::Fixed) {
      ASSERT_FALSE(l.bodies.empty()) << l.name;
      EXPECT_NE(linkProtection(m, m.linkIndex(l.name)).find("fitted capsule from mesh package://franka_description"), std::string::npos);
    }
  const std::string yaml = "name: panda_meshes\nrobot: " + urdf + R"(
initial: {q: home}
duration: 0.5
rates: {control: 1000, command: 200, sensing: 30, log: 100}
plant: {type: kinematic}
risk: {cartesian_buffer: 0.25, joint_buffer_deg: 10}
controller: {type: vic, k_r: 100, b_r: 20, sigma_threshold: 0.01}
nominal: {type: joint_impedance}
environment:
  - name: ball
    shape: {type: sphere, radius: 0.05}
    pose: {xyz: [0.45, 0.0, 0.6]}
)";
  SimulationConfig cfg;
  try {
    cfg = loadScenarioString(yaml, "panda_meshes.yaml", tempDir().string());
  } catch (const InputError& e) {
    FAIL() << e.what();
  }
  const SimulationSummary s = simulate(cfg);
  EXPECT_NEAR(s.duration_s, 0.5, 1e-9);
  EXPECT_TRUE(std::isfinite(s.min_distance_m));
  EXPECT_LT(s.min_distance_m, 0.25);  // the ball is inside the buffer of some link: the fitted bodies are checked
}

TEST(MeshRobots, Ur5eBuiltinKeepsTheSidecarCapsules) {
  const Model m = loadBuiltinRobot("ur5e");
  EXPECT_EQ(m.numBodies(), 8);
  for (const Link& l : m.links())
    for (const auto& b : l.bodies) EXPECT_EQ(b.from.rfind("sidecar", 0), 0u) << b.from;
}

// ---- unprotected links and SRDF ----

TEST(MeshRobots, MovingLinkWithoutBodiesIsAnErrorUnlessListed) {
  const std::string xml = R"(<robot name="bare">
  <link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="arm"/>
  <link name="tip"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="fix" type="fixed"><parent link="arm"/><child link="tip"/><axis xyz="0 0 0"/></joint>
</robot>)";
  const std::string urdf = writeFile("bare/bare.urdf", xml);
  fs::remove(tempDir() / "bare/bare.riskspace.yaml");  // from an earlier run
  try {
    loadUrdf(urdf);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), urdf);
    EXPECT_EQ(e.field(), "link 'arm'");
    EXPECT_EQ(e.value(), "arm");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(e.problem().find("unprotected"), std::string::npos);
  }
  writeFile("bare/bare.riskspace.yaml", "unprotected: [arm]\n");
  const Model m = loadUrdf(urdf);
  EXPECT_EQ(linkProtection(m, m.linkIndex("arm")), "unprotected (listed in the sidecar)");
  EXPECT_EQ(linkProtection(m, m.linkIndex("tip")), "no bodies (fixed to its parent)");
  EXPECT_EQ(linkProtection(m, m.linkIndex("base")), "urdf sphere");
  writeFile("bare/bare.riskspace.yaml", "unprotected: [elbow]\n");
  try {
    loadUrdf(urdf);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.source().find("bare.riskspace.yaml"), std::string::npos);
    EXPECT_EQ(e.value(), "elbow");
  }
}

TEST(MeshRobots, SrdfDisabledPairs) {
  const std::string urdf = writeFile("srdf/r.urdf", builtinRobotFile("ur5e.urdf"));
  writeFile("srdf/r.riskspace.yaml", builtinRobotFile("ur5e.riskspace.yaml") + "srdf: r.srdf\n");
  writeFile("srdf/r.srdf", R"(<?xml version="1.0"?>
<robot name="ur5e">
  <group name="arm"><chain base_link="base_link" tip_link="tool0"/></group>
  <disable_collisions link1="shoulder_link" link2="forearm_link" reason="Never"/>
</robot>
)");
  const Model m = loadUrdf(urdf);
  EXPECT_TRUE(m.collisionDisabled("shoulder_link", "forearm_link"));
  EXPECT_TRUE(m.collisionDisabled("forearm_link", "shoulder_link"));
  EXPECT_TRUE(m.collisionDisabled("wrist_1_link", "wrist_3_link"));  // the sidecar's own pairs stay
  EXPECT_FALSE(m.collisionDisabled("shoulder_link", "wrist_3_link"));
  // Through the load option as well.
  UrdfOptions o;
  o.srdf_path = (tempDir() / "srdf/r.srdf").string();
  const Model b = loadRobot("ur5e", o);
  EXPECT_TRUE(b.collisionDisabled("shoulder_link", "forearm_link"));
}

// ---- bad input: every error is an InputError naming the file and the field ----

InputError meshError(const std::string& urdf_name, const std::string& xml) {
  const std::string urdf = writeFile(urdf_name, xml);
  try {
    loadUrdf(urdf);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(urdf), std::string::npos) << "the URDF is not named: " << e.what();
    EXPECT_NE(e.field().find("link 'arm' <collision> <mesh> filename"), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "no error for " << urdf_name;
  return InputError("", 0, "", "", "");
}

TEST(MeshErrors, MissingFile) {
  const InputError e = meshError("bad/missing.urdf", oneLinkUrdf("nothing_here.stl"));
  EXPECT_EQ(e.value(), "nothing_here.stl");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.problem().find("no mesh file"), std::string::npos) << e.what();
}

TEST(MeshErrors, EmptyFile) {
  const std::string mesh = writeFile("bad/empty.stl", "");
  const InputError e = meshError("bad/empty.urdf", oneLinkUrdf("empty.stl"));
  EXPECT_EQ(e.source(), mesh);
  EXPECT_NE(e.problem().find("empty"), std::string::npos) << e.what();
}

TEST(MeshErrors, NotAMesh) {
  writeFile("bad/junk.stl", std::string(40, 'x'));  // shorter than a binary STL's header, and not ASCII STL
  const InputError e = meshError("bad/junk.urdf", oneLinkUrdf("junk.stl"));
  EXPECT_NE(e.problem().find("not a mesh"), std::string::npos) << e.what();
  writeFile("bad/junk.dae", "<COLLADA><nothing/></COLLADA>");
  const InputError d = meshError("bad/junkdae.urdf", oneLinkUrdf("junk.dae"));
  EXPECT_NE(d.source().find("junk.dae"), std::string::npos) << d.what();
}

TEST(MeshErrors, NanVertex) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  writeFile("bad/nan.stl", binaryStl({{Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0, nan, 0)}}, 1));
  const InputError e = meshError("bad/nan.urdf", oneLinkUrdf("nan.stl"));
  EXPECT_NE(e.problem().find("not finite"), std::string::npos) << e.what();
}

TEST(MeshErrors, TooManyTriangles) {
  // The header claims 10^7 triangles: refused from the header, before anything else is read.
  writeFile("bad/huge.stl", binaryStl({}, 10'000'000));
  const InputError e = meshError("bad/huge.urdf", oneLinkUrdf("huge.stl"));
  EXPECT_NE(e.problem().find("10000000 triangles"), std::string::npos) << e.what();
  EXPECT_NE(e.problem().find(std::to_string(MeshLimits{}.max_triangles)), std::string::npos) << e.what();
}

TEST(MeshErrors, PackageNotFound) {
  const std::string uri = "package://no_such_pkg/meshes/a.stl";
  const std::string urdf = writeFile("bad/pkg.urdf", oneLinkUrdf(uri));
  UrdfOptions o;
  o.package_path = {kMeshes.string()};
  o.use_package_path_env = false;
  try {
    loadUrdf(urdf, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), urdf);
    EXPECT_EQ(e.field(), "link 'arm' <collision> <mesh> filename");
    EXPECT_EQ(e.value(), uri);
    EXPECT_NE(e.problem().find("looked in: " + (kMeshes / "no_such_pkg").string()), std::string::npos) << e.what();
  }
}

TEST(MeshErrors, SrdfUnknownLink) {
  const std::string urdf = writeFile("bad/srdf.urdf", builtinRobotFile("ur5e.urdf"));
  const std::string srdf = writeFile("bad/srdf.srdf", "<robot name=\"ur5e\">\n  <disable_collisions link1=\"shoulder_link\" link2=\"elbow_link\" reason=\"Never\"/>\n</robot>\n");
  writeFile("bad/srdf.riskspace.yaml", builtinRobotFile("ur5e.riskspace.yaml"));
  UrdfOptions o;
  o.srdf_path = srdf;
  try {
    loadUrdf(urdf, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), srdf);
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "<disable_collisions> link2");
    EXPECT_EQ(e.value(), "elbow_link");
  }
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

TEST(ConvexHullTriangles, ACubeIsTwelveOutwardTrianglesCoveringItsSurface) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0);
  v.emplace_back(0.1, 0.2, -0.3);  // an inner point: in no triangle
  const auto tris = convexHullTriangles(v);
  ASSERT_EQ(tris.size(), 12u);
  double area = 0;
  std::vector<int> used(v.size(), 0);
  for (const auto& t : tris) {
    const Eigen::Vector3d a = v[t[0]], b = v[t[1]], c = v[t[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    EXPECT_GT(n.dot((a + b + c) / 3.0), 0.0) << "a triangle facing inward";
    area += 0.5 * n.norm();
    for (int k : t) ++used[static_cast<size_t>(k)];
  }
  EXPECT_NEAR(area, 24.0, 1e-9);
  for (int i = 0; i < 8; ++i) EXPECT_GT(used[static_cast<size_t>(i)], 0) << "corner " << i;
  EXPECT_EQ(used[8], 0);
  EXPECT_TRUE(convexHullTriangles(std::vector<Eigen::Vector3d>(v.begin(), v.begin() + 3)).empty());
}

}  // namespace
}  // namespace riskspace
