// The direct reading of plain OBJ files against assimp's (a second reader): every OBJ file in
// assets/ gives the same vertices, bit for bit, in the same order, and the same triangles; the
// files the direct reader leaves to assimp (normals, polygons, several objects) read as assimp
// reads them; a missing file is named.
#include "hrisim/mesh/mesh_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace hrisim::mesh {
namespace {

namespace fs = std::filesystem;

void ExpectSame(const MeshFile& direct, const MeshFile& assimp, const std::string& what) {
  ASSERT_EQ(direct.vertices.size(), assimp.vertices.size()) << what;
  for (std::size_t i = 0; i < direct.vertices.size(); ++i) {
    ASSERT_EQ(direct.vertices[i], assimp.vertices[i]) << what << " vertex " << i;
  }
  ASSERT_EQ(direct.triangles, assimp.triangles) << what;
}

TEST(MeshFile, PlainObjFilesReadAsAssimpReadsThem) {
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(HRISIM_ASSETS_DIR)) {
    if (entry.path().extension() != ".obj") continue;
    for (const Eigen::Vector3d& scale :
         {Eigen::Vector3d(1.0, 1.0, 1.0), Eigen::Vector3d(0.5, 2.0, 1.5)}) {
      MeshFile direct, assimp;
      std::string error;
      ASSERT_TRUE(LoadMeshFile(entry.path().string(), scale, direct, &error)) << error;
      ASSERT_TRUE(LoadMeshWithAssimp(entry.path().string(), scale, assimp, &error)) << error;
      EXPECT_FALSE(direct.triangles.empty()) << entry.path();
      ExpectSame(direct, assimp, entry.path().string());
    }
    ++files;
  }
  EXPECT_GE(files, 10);  // the LWR4's nine meshes and the cone
}

TEST(MeshFile, OtherObjFilesAndEdgeCasesToo) {
  const fs::path dir = fs::path(::testing::TempDir()) / "hrisim_mesh_file_test";
  fs::create_directories(dir);
  const std::vector<std::pair<std::string, std::string>> files = {
      // a position twice: joined; one 1e-8 m from another: kept (assimp joins identical ones)
      {"duplicates.obj",
       "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 0\nv 1 0.00000001 0\nf 1 2 3\nf 4 5 3\n"},
      // negative indices, CRLF, comments and a group name
      {"relative.obj", "# c\r\ng part\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf -3 -2 -1\r\n"},
      // a quad and normals: left to assimp
      {"quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n"},
      // two objects: left to assimp
      {"two.obj",
       "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no b\nv 0 0 1\nv 1 0 1\nv 0 1 1\n"
       "f 4 5 6\n"},
  };
  for (const auto& [name, text] : files) {
    const fs::path path = dir / name;
    std::ofstream(path, std::ios::binary) << text;
    MeshFile direct, assimp;
    std::string error;
    ASSERT_TRUE(LoadMeshFile(path.string(), Eigen::Vector3d::Ones(), direct, &error)) << error;
    ASSERT_TRUE(LoadMeshWithAssimp(path.string(), Eigen::Vector3d::Ones(), assimp, &error))
        << error;
    ExpectSame(direct, assimp, name);
  }
  MeshFile none;
  std::string error;
  EXPECT_FALSE(LoadMeshFile((dir / "missing.obj").string(), Eigen::Vector3d::Ones(), none, &error));
  EXPECT_NE(error.find("missing.obj"), std::string::npos) << error;
}

}  // namespace
}  // namespace hrisim::mesh
