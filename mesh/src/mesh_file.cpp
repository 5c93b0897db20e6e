#include "hrisim/mesh/mesh_file.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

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

// Simple OBJ files (only `v x y z`, triangles `f a b c` of vertex indices, comments, blank lines
// and object or group names: what generate_meshes.py and most exporters of plain meshes write)
// read without assimp, whose OBJ importer fills a 16 MB line buffer for every file (tens of ms in
// a new process). The result is assimp's: a vertex per face corner in face order, those at the
// same position joined (JoinIdenticalVertices) in order of first use, float positions. nullopt:
// not such a file (assimp reads it).
std::optional<MeshFile> ReadSimpleObj(const std::string& path, const Eigen::Vector3d& scale) {
  if (std::filesystem::path(path).extension() != ".obj") return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::vector<Eigen::Vector3f> positions;
  std::vector<std::array<long, 3>> faces;
  std::string line;
  int objects = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line[start] == '#') continue;
    const char* text = line.c_str() + start;
    if ((text[0] == 'o' || text[0] == 'g') && (text[1] == ' ' || text[1] == '\t')) {
      if (++objects > 1) return std::nullopt;  // several meshes: assimp's node order
      continue;
    }
    if (text[0] == 'v' && (text[1] == ' ' || text[1] == '\t')) {
      char* end = nullptr;
      Eigen::Vector3f p;
      const char* at = text + 2;
      for (int k = 0; k < 3; ++k) {
        p[k] = std::strtof(at, &end);
        if (end == at) return std::nullopt;
        at = end;
      }
      if (at[std::strspn(at, " \t")] != '\0') return std::nullopt;  // a w or colours
      positions.push_back(p);
      continue;
    }
    if (text[0] == 'f' && (text[1] == ' ' || text[1] == '\t')) {
      std::array<long, 3> face{};
      char* end = nullptr;
      const char* at = text + 2;
      for (int k = 0; k < 3; ++k) {
        face[k] = std::strtol(at, &end, 10);
        if (end == at || (*end != ' ' && *end != '\t' && *end != '\0')) return std::nullopt;
        at = end;
      }
      if (at[std::strspn(at, " \t")] != '\0') return std::nullopt;  // a polygon: assimp's
      const long count = static_cast<long>(positions.size());
      for (long& index : face) {
        index = index < 0 ? count + index : index - 1;
        if (index < 0 || index >= count) return std::nullopt;
      }
      faces.push_back(face);
      continue;
    }
    return std::nullopt;  // anything else (normals, textures, materials): assimp's
  }
  if (faces.empty()) return std::nullopt;
  MeshFile out;
  std::vector<Eigen::Vector3f> unique;
  std::unordered_map<long, int> joined;             // a `v` index to its vertex
  std::map<std::array<float, 3>, int> by_position;  // a position to its vertex
  for (const auto& face : faces) {
    std::array<int, 3> triangle{};
    for (int k = 0; k < 3; ++k) {
      const auto known = joined.find(face[k]);
      if (known != joined.end()) {
        triangle[k] = known->second;
        continue;
      }
      const Eigen::Vector3f& p = positions[face[k]];
      const auto same = by_position.find({p.x(), p.y(), p.z()});
      int found;
      if (same != by_position.end()) {
        found = same->second;
      } else {
        found = static_cast<int>(unique.size());
        unique.push_back(p);
        by_position.emplace(std::array<float, 3>{p.x(), p.y(), p.z()}, found);
      }
      joined.emplace(face[k], found);
      triangle[k] = found;
    }
    out.triangles.push_back(triangle);
  }
  out.vertices.reserve(unique.size());
  for (const Eigen::Vector3f& p : unique) {
    out.vertices.push_back(scale.cwiseProduct(p.cast<double>()));
  }
  return out;
}

}  // namespace

bool LoadMeshWithAssimp(const std::string& path, const Eigen::Vector3d& scale, MeshFile& out,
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

bool LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale, MeshFile& out,
                  std::string* error) {
  out = MeshFile{};
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    *error = "mesh file '" + path + "' does not exist";
    return false;
  }
  if (std::optional<MeshFile> simple = ReadSimpleObj(path, scale)) {
    out = std::move(*simple);
    return true;
  }
  return LoadMeshWithAssimp(path, scale, out, error);
}

}  // namespace hrisim::mesh
