// Triangle soups for the renderer: the unit primitives and mesh files (read by hrisim_mesh).
// Positions in the mesh's own frame (m), unit normals.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace hrisim::render::detail {

/// One corner of a triangle list, as uploaded to the GPU.
struct Vertex {
  float position[3];  ///< m
  float normal[3];    ///< unit
};

/// Unit cube centred at the origin (edges 1 m), flat normals.
std::vector<Vertex> MakeBox();
/// Cylinder of radius 1 along z from z0 to z1 (m), smooth sides, flat caps.
std::vector<Vertex> MakeCylinder(int segments, double z0, double z1);
/// Cone of base radius 1 at z = 0, apex at z = 1, with its base disk.
std::vector<Vertex> MakeCone(int segments);
/// Sphere of radius 1, smooth normals.
std::vector<Vertex> MakeSphere(int rings, int segments);
/// Normals for a triangle soup: each corner averages the area-weighted normals of the faces that
/// meet at its position within 40 degrees of its own face (smooth sides, sharp edges).
void ComputeCreaseNormals(std::vector<Vertex>& v);
/// A mesh file (OBJ, STL, ...) as a triangle soup scaled per axis, with crease normals; false with
/// `*error` when it cannot be read or has no triangles.
bool LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale, std::vector<Vertex>& out,
                  std::string* error);

}  // namespace hrisim::render::detail
