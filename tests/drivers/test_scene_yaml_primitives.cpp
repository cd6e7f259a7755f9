// The scene YAML's primitives beyond boxes (cylinders, planes, prisms, meshes from PLY and OBJ
// files beside the YAML), its anomalies on any surface, scene.ply holding every primitive, and
// one clear error per bad field or mesh file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.hpp"
#include "core/ply.hpp"
#include "drivers/sim/recorder.hpp"
#include "drivers/sim/scenes.hpp"
#include "drivers/sim/simulator.hpp"
#include "drivers/sim_fixture.hpp"

using namespace thermomap;
using namespace thermomap::drivers::sim;
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

// A unit square in z = 0 as one quad face (split into a fan of two triangles), ascii PLY.
const char* kSquarePly = R"(ply
format ascii 1.0
comment a unit square
element vertex 4
property float x
property float y
property float z
element face 1
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
1 1 0
0 1 0
4 0 1 2 3
)";

// A pyramid: a square base and four slanted faces (OBJ counts vertices from 1).
const char* kPyramidObj = R"(# a pyramid
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0.5 0.5 1
f 1 4 3 2
f 1 2 5
f 2 3 5
f 3 4 5
f 4 1 5
)";

const char* kMaterials = R"(
materials:
  - {name: concrete, texture: concrete}
  - {name: steel, texture: metal, emissivity: 0.3}
)";

// Every primitive kind and every anomaly kind; the meshes are square.ply and pyramid.obj.
const std::string kYard = std::string("name: works\n") + kMaterials + R"(
boxes:
  - {min: [-15, -15, -0.2], max: [15, 15, 0], material: concrete, cell: 0.5}
  - {min: [-3, 6, 0], max: [3, 6.4, 3], material: concrete, yaw_deg: 30}
cylinders:
  - {a: [-4, 3, 1.5], b: [4, 3.5, 1.8], radius: 0.15, material: steel, cell: 0.1, caps: false,
     fluid_temperature: [80, 70], coupling: 0.9}
  - {a: [5, 8, 0], b: [5, 8, 4], radius: 1.2, material: steel}
planes:
  - {origin: [-3, 9, 2], u: [6, 0, 0], v: [0, 2, 1], material: concrete, cell: 0.25}
prisms:
  - {profile: [[-3, 12, 3], [3, 12, 3], [0, 12, 4.5]], extrusion: [0, 2, 0], material: concrete, cell: 0.25}
meshes:
  - {file: square.ply, material: concrete, translation: [-6, 0, 0.5], rotation_deg: [90, 0, 0], scale: 2}
  - {file: pyramid.obj, material: steel, translation: [6, 0, 0], rotation_deg: [0, 0, 45]}
anomalies:
  - {kind: hot_pipe, label: bare flange, a: [-1, 3.19, 1.59], b: [0, 3.25, 1.62], radius: 0.15, delta: 12}
  - {kind: hot_spot, label: bearing, centre: [5, 6.8, 2], normal: [0, -1, 0], radius: 0.3, depth: 0.2, delta: 15}
  - {kind: hot_spot, label: junction box, min: [1, 5.6, 1], max: [1.5, 5.8, 1.5], material: steel, delta: 20}
  - {kind: cold_damp, centre: [0, 10, 2.5], normal: [0, -0.4472136, 0.8944272], radius: 0.4, delta: -3}
  - {kind: crack, points: [[-1, 12, 3.2], [-0.5, 12, 3.8]], normal: [0, -1, 0], delta: -1}
walk: {centre: [0, 0], semi_axes: [4, 2], height: 1.4, speed: 1.0, look_at: [0, 6, 1.5]}
)";

class SceneFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("thermomap_scene_files_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    write("square.ply", kSquarePly);
    write("pyramid.obj", kPyramidObj);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // The error parsing `text` as dir/scene.yaml gives; "" if none.
  std::string error(const std::string& text) const {
    try {
      parseSceneYaml(text, (dir_ / "scene.yaml").string());
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string where() const { return (dir_ / "scene.yaml").string() + ": "; }
  // A scene of one mesh `file`.
  std::string meshScene(const std::string& file, const std::string& extra = "") const {
    return std::string(kMaterials) + "meshes:\n  - {file: " + file + ", material: concrete" + extra + "}\n";
  }

  fs::path dir_;
};

template <class T>
std::vector<const T*> all(const Scene& scene) {
  std::vector<const T*> out;
  for (const Primitive& p : scene.primitives())
    if (const T* t = std::get_if<T>(&p)) out.push_back(t);
  return out;
}

}  // namespace

TEST_F(SceneFiles, EveryPrimitiveAndAnomalyIsReadAsWritten) {
  const SceneSetup setup = parseSceneYaml(kYard, (dir_ / "scene.yaml").string());
  const Scene& scene = setup.scene;
  ASSERT_EQ(all<Box>(scene).size(), 3u);  // and the hot box
  EXPECT_EQ(all<Box>(scene)[1]->yawDeg, 30);
  const auto cylinders = all<Cylinder>(scene);
  ASSERT_EQ(cylinders.size(), 2u);
  EXPECT_EQ(cylinders[0]->a, Vector3d(-4, 3, 1.5));
  EXPECT_EQ(cylinders[0]->b, Vector3d(4, 3.5, 1.8));
  EXPECT_EQ(cylinders[0]->radius, 0.15);
  EXPECT_FALSE(cylinders[0]->caps);
  ASSERT_TRUE(cylinders[0]->fluidTemperature.has_value());
  EXPECT_EQ((*cylinders[0]->fluidTemperature)[0], 80);
  EXPECT_EQ((*cylinders[0]->fluidTemperature)[1], 70);
  EXPECT_EQ(cylinders[0]->coupling, 0.9);
  EXPECT_EQ(cylinders[0]->cell, 0.1);
  EXPECT_TRUE(cylinders[1]->caps);
  EXPECT_FALSE(cylinders[1]->fluidTemperature.has_value());
  EXPECT_EQ(scene.materials()[static_cast<std::size_t>(cylinders[1]->material)].name, "steel");
  ASSERT_EQ(all<Plane>(scene).size(), 1u);
  EXPECT_EQ(all<Plane>(scene)[0]->v, Vector3d(0, 2, 1));
  EXPECT_EQ(all<Plane>(scene)[0]->cell, 0.25);
  ASSERT_EQ(all<Prism>(scene).size(), 1u);
  EXPECT_EQ(all<Prism>(scene)[0]->profile[2], Vector3d(0, 12, 4.5));
  EXPECT_EQ(all<Prism>(scene)[0]->extrusion, Vector3d(0, 2, 0));

  const auto meshes = all<Mesh>(scene);
  ASSERT_EQ(meshes.size(), 2u);
  // The square: scaled by 2, rolled 90 deg about x (y -> z), moved by (-6, 0, 0.5).
  ASSERT_EQ(meshes[0]->vertices.size(), 4u);
  EXPECT_EQ(meshes[0]->triangles.size(), 2u);
  EXPECT_LT((meshes[0]->vertices[2] - Vector3d(-4, 0, 2.5)).norm(), 1e-12);
  EXPECT_EQ(meshes[0]->name, (dir_ / "square.ply").string());
  // The pyramid: yawed 45 deg, so its (1, 0, 0) corner lands at (6 + cos 45, sin 45, 0).
  ASSERT_EQ(meshes[1]->vertices.size(), 5u);
  EXPECT_EQ(meshes[1]->triangles.size(), 6u);  // the base quad as two triangles, four sides
  EXPECT_LT((meshes[1]->vertices[1] - Vector3d(6 + M_SQRT1_2, M_SQRT1_2, 0)).norm(), 1e-12);
  EXPECT_LT((meshes[1]->vertices[4] - Vector3d(6, M_SQRT2 / 2, 1)).norm(), 1e-12);

  ASSERT_EQ(setup.anomalies.size(), 5u);
  const Anomaly& pipe = setup.anomalies[0];
  EXPECT_EQ(pipe.kind, AnomalyKind::HotPipe);
  EXPECT_EQ(pipe.label, "bare flange");
  EXPECT_EQ(pipe.a, Vector3d(-1, 3.19, 1.59));
  EXPECT_EQ(pipe.radius, 0.15);
  EXPECT_EQ(pipe.delta, 12);
  const Anomaly& bearing = setup.anomalies[1];
  EXPECT_EQ(bearing.kind, AnomalyKind::HotSpot);
  EXPECT_EQ(bearing.box, -1);
  EXPECT_EQ(bearing.depth, 0.2);
  EXPECT_EQ(bearing.radius, 0.3);
  EXPECT_GE(setup.anomalies[2].box, 0);
  const Anomaly& damp = setup.anomalies[3];
  EXPECT_EQ(damp.kind, AnomalyKind::ColdDamp);
  EXPECT_NEAR(damp.normal.norm(), 1, 1e-15);  // normalised
  EXPECT_NEAR(damp.normal.y(), -1 / std::sqrt(5.0), 1e-7);
  EXPECT_EQ(setup.anomalies[4].kind, AnomalyKind::Crack);
  EXPECT_EQ(setup.anomalies[4].id, 5);
}

TEST_F(SceneFiles, MeshFilesAreFoundBesideTheSceneFile) {
  const fs::path yaml = write("scene.yaml", meshScene("pyramid.obj"));
  const SceneSetup setup = readSceneYaml(yaml.string());
  ASSERT_EQ(all<Mesh>(setup.scene).size(), 1u);
  EXPECT_EQ(all<Mesh>(setup.scene)[0]->name, (dir_ / "pyramid.obj").string());
  // An absolute path is taken as it is, whatever the scene's folder.
  const SceneSetup absolute = parseSceneYaml(meshScene((dir_ / "square.ply").string()), "/elsewhere/scene.yaml");
  EXPECT_EQ(all<Mesh>(absolute.scene)[0]->vertices.size(), 4u);
}

TEST_F(SceneFiles, ScenePlyHoldsEveryPrimitive) {
  const fs::path yaml = write("scene.yaml", kYard);
  const Simulator sim(test::noiseFreeOptions(yaml.string(), LidarModel::Avia, 1.0));
  const fs::path plyPath = dir_ / "scene.ply";
  writeScenePly(sim, plyPath.string());
  const ply::Table table = ply::read(plyPath);
  const ply::Column *x = table.find("vertex", "x"), *y = table.find("vertex", "y"), *z = table.find("vertex", "z");
  const ply::Column* temperature = table.find("vertex", "temperature");
  const ply::Column* faces = table.find("face", "vertex_indices");
  ASSERT_TRUE(x && y && z && temperature && faces);
  const Scene& scene = sim.setup().scene;
  const Eigen::Isometry3d T_S_W = sim.T_W_S().inverse();
  // Vertices come surface by surface; each one a face uses lies on its own primitive (float
  // coordinates). A triangular face's grid also holds unused vertices beyond its hypotenuse.
  std::vector<int> primitiveOf;
  for (const Surface& s : scene.surfaces()) primitiveOf.insert(primitiveOf.end(), s.vertices.size(), s.primitive);
  ASSERT_EQ(x->values.size(), primitiveOf.size());
  std::vector<char> used(primitiveOf.size(), 0);
  std::vector<int> vertices(scene.primitives().size(), 0), triangles(scene.primitives().size(), 0);
  for (std::size_t f = 0; f < table.header.elements[1].count; ++f) {
    const auto tri = faces->list(f);
    ASSERT_EQ(tri.size(), 3u);
    for (double v : tri) used[static_cast<std::size_t>(v)] = 1;
    const int primitive = primitiveOf[static_cast<std::size_t>(tri[0])];
    EXPECT_EQ(primitiveOf[static_cast<std::size_t>(tri[1])], primitive);
    EXPECT_EQ(primitiveOf[static_cast<std::size_t>(tri[2])], primitive);
    ++triangles[static_cast<std::size_t>(primitive)];
  }
  double worst = 0;
  for (std::size_t k = 0; k < primitiveOf.size(); ++k) {
    if (!used[k]) continue;
    const Vector3d p = T_S_W * Vector3d(x->values[k], y->values[k], z->values[k]);
    worst = std::max(worst, distanceTo(scene.primitives()[static_cast<std::size_t>(primitiveOf[k])], p));
    ++vertices[static_cast<std::size_t>(primitiveOf[k])];
    EXPECT_GT(temperature->values[k], -20);
    EXPECT_LT(temperature->values[k], 100);
  }
  EXPECT_LT(worst, 1e-5);
  for (std::size_t p = 0; p < scene.primitives().size(); ++p) {
    EXPECT_GE(vertices[p], 3) << "primitive " << p;
    EXPECT_GE(triangles[p], 1) << "primitive " << p << " has no visible triangle";
  }
  // The meshes keep every triangle of their files: the square's 2, the pyramid's 6.
  EXPECT_EQ(triangles[6], 2);
  EXPECT_EQ(triangles[7], 6);
  // The fluid-carrying bare pipe is near its fluid's temperature, warmer at its hot end a.
  const auto pipeTemperature = [&](const Vector3d& at) {
    double best = 1e9, value = 0;
    for (std::size_t k = 0; k < primitiveOf.size(); ++k) {
      const double d = (T_S_W * Vector3d(x->values[k], y->values[k], z->values[k]) - at).norm();
      if (used[k] && primitiveOf[k] == 2 && d < best) std::tie(best, value) = std::make_tuple(d, temperature->values[k]);
    }
    return value;
  };
  EXPECT_GT(pipeTemperature({-4, 3, 1.65}), pipeTemperature({4, 3.5, 1.95}) + 5);
}

TEST_F(SceneFiles, BadPrimitivesNameTheField) {
  const std::string m = kMaterials;
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], material: steel}\n"),
            where() + "cylinders[0].radius: is required");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], radius: 0, material: steel}\n"),
            where() + "cylinders[0].radius: must be positive");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [1,2,3], b: [1,2,3], radius: 0.1, material: steel}\n"),
            where() + "cylinders[0].b: must differ from a (a cylinder needs a length)");
  EXPECT_EQ(error(m + "cylinders:\n  - {b: [1,2,3], radius: 0.1, material: steel}\n"), where() + "cylinders[0].a: is required");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], radius: 0.1, material: steel, colour: red}\n"),
            where() + "cylinders[0].colour: unknown key");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], radius: 0.1, material: steel, coupling: 0.5}\n"),
            where() + "cylinders[0].coupling: needs fluid_temperature");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], radius: 0.1, material: steel, fluid_temperature: [60, 50],"
                      " coupling: 1.5}\n"),
            where() + "cylinders[0].coupling: must be in [0, 1]");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], radius: 0.1, material: steel, fluid_temperature: [60]}\n"),
            where() + "cylinders[0].fluid_temperature: needs 2 numbers in data");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,.nan], b: [0,0,1], radius: 0.1, material: steel}\n"),
            where() + "cylinders[0].a: must be finite");
  EXPECT_EQ(error(m + "cylinders:\n  - {a: [0,0,0], b: [0,0,1], radius: 0.1}\n"), where() + "cylinders[0].material: is required");
  EXPECT_EQ(error(m + "boxes:\n  - {min: [0,0,0], max: [1,1,1], material: steel, yaw_deg: .inf}\n"),
            where() + "boxes[0].yaw_deg: must be finite");
  EXPECT_EQ(error(m + "planes:\n  - {origin: [0,0,0], u: [1,0,0], v: [2,0,0], material: steel}\n"),
            where() + "planes[0].v: must not be parallel to u (a plane needs an area)");
  EXPECT_EQ(error(m + "planes:\n  - {origin: [0,0,0], u: [1,0,0], material: steel}\n"), where() + "planes[0].v: is required");
  EXPECT_EQ(error(m + "prisms:\n  - {profile: [[0,0,0], [1,0,0]], extrusion: [0,1,0], material: steel}\n"),
            where() + "prisms[0].profile: needs 3 points");
  EXPECT_EQ(error(m + "prisms:\n  - {profile: [[0,0,0], [1,0,0], [2,0,0]], extrusion: [0,1,0], material: steel}\n"),
            where() + "prisms[0].profile: has no area (its points are on one line)");
  EXPECT_EQ(error(m + "prisms:\n  - {profile: [[0,0,0], [1,0,0], [0,0,1]], extrusion: [1,0,1], material: steel}\n"),
            where() + "prisms[0].extrusion: lies in the profile's plane");
  EXPECT_EQ(error(m + "prisms:\n  - {profile: [[0,0,0], [1,0], [0,0,1]], extrusion: [0,1,0], material: steel}\n"),
            where() + "prisms[0].profile: each point needs 3 numbers");
}

TEST_F(SceneFiles, BadMeshesNameTheFieldAndTheFile) {
  const std::string file = where() + "meshes[0].file: ";
  EXPECT_EQ(error(meshScene("missing.obj")), file + "'" + (dir_ / "missing.obj").string() + "': cannot open mesh file");
  EXPECT_EQ(error(meshScene("pyramid.obj", ", rotation_deg: [0, 90]")), where() + "meshes[0].rotation_deg: needs 3 numbers in data");
  EXPECT_EQ(error(meshScene("pyramid.obj", ", scale: -1")), where() + "meshes[0].scale: must be positive");
  EXPECT_EQ(error(meshScene("pyramid.obj", ", position: [0, 0, 0]")), where() + "meshes[0].position: unknown key");
  EXPECT_EQ(error(std::string(kMaterials) + "meshes:\n  - {material: concrete}\n"), where() + "meshes[0].file: is required");
  const std::string obj = (dir_ / "bad.obj").string(), ply = (dir_ / "bad.ply").string();
  write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  EXPECT_EQ(error(meshScene("bad.obj")),
            file + "OBJ '" + obj + "': shape '' face 1 has vertex index 4 out of range (3 vertices)");
  write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");  // OBJ counts from 1
  EXPECT_NE(error(meshScene("bad.obj")).find(file + "OBJ '" + obj + "': "), std::string::npos);
  write("bad.obj", "# nothing\n");
  EXPECT_EQ(error(meshScene("bad.obj")), file + "'" + obj + "': mesh has no triangles");
  write("bad.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  EXPECT_EQ(error(meshScene("bad.obj")), file + "'" + obj + "': no triangle has an area");
  std::string square = kSquarePly;
  write("bad.ply", square.replace(square.find("4 0 1 2 3"), 9, "3 0 1 7"));
  EXPECT_EQ(error(meshScene("bad.ply")), file + "PLY '" + ply + "': face 0 has vertex index 7 out of range (4 vertices)");
  square = kSquarePly;
  write("bad.ply", square.replace(square.find("4 0 1 2 3"), 9, "2 0 1"));
  EXPECT_EQ(error(meshScene("bad.ply")), file + "PLY '" + ply + "': face 0 has 2 vertices (at least 3 needed)");
  square = kSquarePly;
  write("bad.ply", square.substr(0, square.find("0 1 0\n")));  // a vertex and the face cut off
  EXPECT_NE(error(meshScene("bad.ply")).find(file + "PLY '" + ply + "': "), std::string::npos);
  write("bad.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n");
  EXPECT_EQ(error(meshScene("bad.ply")), file + "PLY '" + ply + "': needs a vertex and a face element");
  write("bad.ply", "plx\n");
  EXPECT_NE(error(meshScene("bad.ply")).find(file + "PLY '" + ply + "': "), std::string::npos);
  write("bad.stl", "solid\n");
  EXPECT_EQ(error(meshScene("bad.stl")),
            file + "'" + (dir_ / "bad.stl").string() + "': unknown mesh format '.stl' (expected .ply or .obj)");
}

TEST_F(SceneFiles, BadAnomaliesNameTheField) {
  const std::string m = std::string(kMaterials) + "boxes:\n  - {min: [0,0,0], max: [1,1,1], material: steel}\nanomalies:\n";
  EXPECT_EQ(error(m + "  - {kind: cold_damp, centre: [0,0,1], normal: [0,-2,0], radius: 0.5, delta: -3}\n"),
            where() + "anomalies[0].normal: must be a unit vector (its length is 2)");
  EXPECT_EQ(error(m + "  - {kind: crack, points: [[0,0,0], [0,0,1]], normal: [0.7071, 0, 0.7071], delta: -1}\n"),
            where() + "anomalies[0].normal: must be a unit vector (its length is 0.99999)");
  EXPECT_EQ(error(m + "  - {kind: cold_damp, centre: [0,0,1], radius: 0.5}\n"), where() + "anomalies[0].normal: is required");
  EXPECT_EQ(error(m + "  - {kind: hot_pipe, a: [0,0,0], b: [1,0,0], delta: 10}\n"), where() + "anomalies[0].radius: is required");
  EXPECT_EQ(error(m + "  - {kind: hot_pipe, a: [1,0,0], b: [1,0,0], radius: 0.1, delta: 10}\n"),
            where() + "anomalies[0].b: must differ from a (a stretch of pipe needs a length)");
  EXPECT_EQ(error(m + "  - {kind: hot_pipe, a: [0,0,0], b: [1,0,0], radius: 0.1, delta: 10, material: steel}\n"),
            where() + "anomalies[0].material: unknown key");
  EXPECT_EQ(error(m + "  - {kind: hot_spot, centre: [0,0,1], normal: [0,0,1], radius: 0.2, min: [0,0,0], delta: 5}\n"),
            where() + "anomalies[0].kind: a hot_spot is either a box (min, max, material) or a disc (centre, normal, radius, depth)");
  EXPECT_EQ(error(m + "  - {kind: hot_spot, centre: [0,0,1], normal: [0,0,1], delta: 5}\n"), where() + "anomalies[0].radius: is required");
  EXPECT_EQ(error(m + "  - {kind: hot_spot, centre: [0,0,1], normal: [0,0,1], radius: 0.2, depth: 0, delta: 5}\n"),
            where() + "anomalies[0].depth: must be positive");
  EXPECT_EQ(error(m + "  - {kind: hot_spot, centre: [0,0,1], normal: [0,0,1], radius: 0.2, delta: .nan}\n"),
            where() + "anomalies[0].delta: must be finite");
  // A normal within 1e-6 of unit length is taken, normalised.
  const SceneSetup near = parseSceneYaml(m + "  - {kind: cold_damp, centre: [0,0,1], normal: [0.6, 0.8000004, 0], delta: -3}\n");
  EXPECT_NEAR(near.anomalies[0].normal.norm(), 1, 1e-15);
}
