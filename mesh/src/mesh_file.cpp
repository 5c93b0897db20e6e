#include "hrisim/mesh/mesh_file.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <filesystem>

namespace hrisim::mesh {
namespace {

// Appends the meshes of `node` and its children, with their accumulated transforms.
void Visit(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
           const Eigen::Vector3d& scale, MeshFile& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const int first = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = transform * mesh.mVertices[v];
      out.vertices.push_back(scale.cwiseProduct(Eigen::Vector3d(p.x, p.y, p.z)));
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.triangles.push_back({first + static_cast<int>(face.mIndices[0]),
                               first + static_cast<int>(face.mIndices[1]),
                               first + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    Visit(scene, *node.mChildren[c], transform, scale, out);
  }
}

}  // namespace

bool LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale, MeshFile& out,
                  std::string* error) {
  out = MeshFile{};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    *error = "mesh file '" + path + "' does not exist";
    return false;
  }
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr || scene->mNumMeshes == 0) {
    *error = "cannot read mesh file '" + path + "': " + importer.GetErrorString();
    return false;
  }
  Visit(*scene, *scene->mRootNode, aiMatrix4x4(), scale, out);
  return true;
}

}  // namespace hrisim::mesh
