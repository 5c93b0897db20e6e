// Mesh files (OBJ, STL, DAE, ... whatever assimp reads) as vertices and triangles: the one reader
// of the Bullet world's mesh colliders and the renderer's meshes. Positions in the file's frame
// with its node transforms applied, scaled per axis (m once scaled).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace hrisim::mesh {

/// The meshes of one file, merged.
struct MeshFile {
  /// Every vertex of every mesh, mesh by mesh in the order of the file's node tree.
  std::vector<Eigen::Vector3d> vertices;
  /// Corners of each triangle, as indices into `vertices`.
  std::vector<std::array<int, 3>> triangles;
};

/// Reads `path` (triangulated) and scales it by `scale` per axis; false with `*error` naming the
/// file when it does not exist, cannot be read or holds no mesh. A plain OBJ file (vertices and
/// triangles only) is read directly, as assimp would read it; every other file by assimp.
bool LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale, MeshFile& out,
                  std::string* error);

/// LoadMeshFile through assimp whatever the file (the reference the direct OBJ reading is
/// checked against).
bool LoadMeshWithAssimp(const std::string& path, const Eigen::Vector3d& scale, MeshFile& out,
                        std::string* error);

}  // namespace hrisim::mesh
