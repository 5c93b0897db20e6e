#include "mesh_geometry.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <map>
#include <numbers>

#include "hrisim/mesh/mesh_file.h"

namespace hrisim::render::detail {

namespace {

void Push(std::vector<Vertex>& out, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  out.push_back(
      {{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())},
       {static_cast<float>(n.x()), static_cast<float>(n.y()), static_cast<float>(n.z())}});
}

}  // namespace

std::vector<Vertex> MakeBox() {
  std::vector<Vertex> v;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = sign;
      const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3) * 0.5;
      const Eigen::Vector3d w = Eigen::Vector3d::Unit((axis + 2) % 3) * 0.5;
      const Eigen::Vector3d c = n * 0.5;
      const Eigen::Vector3d q[4] = {c - u - w, c + u - w, c + u + w, c - u + w};
      for (int i : {0, 1, 2, 0, 2, 3}) Push(v, q[i], n);
    }
  }
  return v;
}

std::vector<Vertex> MakeCylinder(int segments, double z0, double z1) {
  std::vector<Vertex> v;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments,
                 a1 = 2 * std::numbers::pi * (i + 1) / segments;
    const Eigen::Vector3d r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d b0 = r0 + Eigen::Vector3d(0, 0, z0), b1 = r1 + Eigen::Vector3d(0, 0, z0);
    const Eigen::Vector3d t0 = r0 + Eigen::Vector3d(0, 0, z1), t1 = r1 + Eigen::Vector3d(0, 0, z1);
    Push(v, b0, r0), Push(v, b1, r1), Push(v, t1, r1);
    Push(v, b0, r0), Push(v, t1, r1), Push(v, t0, r0);
    Push(v, Eigen::Vector3d(0, 0, z0), -Eigen::Vector3d::UnitZ()),
        Push(v, b1, -Eigen::Vector3d::UnitZ()), Push(v, b0, -Eigen::Vector3d::UnitZ());
    Push(v, Eigen::Vector3d(0, 0, z1), Eigen::Vector3d::UnitZ()),
        Push(v, t0, Eigen::Vector3d::UnitZ()), Push(v, t1, Eigen::Vector3d::UnitZ());
  }
  return v;
}

std::vector<Vertex> MakeCone(int segments) {
  std::vector<Vertex> v;
  const Eigen::Vector3d apex(0, 0, 1);
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments,
                 a1 = 2 * std::numbers::pi * (i + 1) / segments;
    const Eigen::Vector3d r0(std::cos(a0), std::sin(a0), 0), r1(std::cos(a1), std::sin(a1), 0);
    const Eigen::Vector3d n0 = (r0 + Eigen::Vector3d(0, 0, 1)).normalized();
    const Eigen::Vector3d n1 = (r1 + Eigen::Vector3d(0, 0, 1)).normalized();
    Push(v, r0, n0), Push(v, r1, n1), Push(v, apex, (n0 + n1).normalized());
    Push(v, Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ()),
        Push(v, r1, -Eigen::Vector3d::UnitZ()), Push(v, r0, -Eigen::Vector3d::UnitZ());
  }
  return v;
}

std::vector<Vertex> MakeSphere(int rings, int segments) {
  std::vector<Vertex> v;
  auto point = [&](int r, int s) {
    const double polar = std::numbers::pi * r / rings, a = 2 * std::numbers::pi * s / segments;
    return Eigen::Vector3d(std::sin(polar) * std::cos(a), std::sin(polar) * std::sin(a),
                           std::cos(polar));
  };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const Eigen::Vector3d p00 = point(r, s), p10 = point(r + 1, s), p11 = point(r + 1, s + 1),
                            p01 = point(r, s + 1);
      if (r > 0) Push(v, p00, p00), Push(v, p10, p10), Push(v, p01, p01);
      if (r < rings - 1) Push(v, p10, p10), Push(v, p11, p11), Push(v, p01, p01);
    }
  }
  return v;
}

void ComputeCreaseNormals(std::vector<Vertex>& v) {
  const size_t faces = v.size() / 3;
  std::vector<Eigen::Vector3d> face_normal(faces);
  auto pos = [&](size_t i) {
    return Eigen::Vector3d(v[i].position[0], v[i].position[1], v[i].position[2]);
  };
  for (size_t f = 0; f < faces; ++f) {
    face_normal[f] = (pos(3 * f + 1) - pos(3 * f)).cross(pos(3 * f + 2) - pos(3 * f));
  }
  auto key = [&](size_t i) {
    const Eigen::Vector3d p = pos(i) * 1e5;
    return std::array<long long, 3>{std::llround(p.x()), std::llround(p.y()), std::llround(p.z())};
  };
  std::map<std::array<long long, 3>, std::vector<size_t>> corners;
  for (size_t i = 0; i < v.size(); ++i) corners[key(i)].push_back(i / 3);
  const double cos_limit = std::cos(40.0 * std::numbers::pi / 180.0);
  for (size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector3d own = face_normal[i / 3].normalized();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (size_t f : corners[key(i)]) {
      const double area2 = face_normal[f].norm();
      if (area2 <= 0) continue;
      if (own.dot(face_normal[f] / area2) >= cos_limit) sum += face_normal[f];
    }
    const Eigen::Vector3d n = sum.norm() > 0 ? sum.normalized() : own;
    for (int k = 0; k < 3; ++k) v[i].normal[k] = std::isfinite(n[k]) ? static_cast<float>(n[k]) : 0;
  }
}

bool LoadMeshFile(const std::string& path, const Eigen::Vector3d& scale, std::vector<Vertex>& out,
                  std::string* error) {
  mesh::MeshFile file;
  out.clear();
  if (!mesh::LoadMeshFile(path, scale, file, error)) return false;
  out.reserve(3 * file.triangles.size());
  for (const std::array<int, 3>& triangle : file.triangles) {
    for (const int corner : triangle) {
      Push(out, file.vertices[static_cast<size_t>(corner)], Eigen::Vector3d::Zero());
    }
  }
  if (out.empty()) {
    *error = "mesh file '" + path + "' has no triangles";
    return false;
  }
  ComputeCreaseNormals(out);
  return true;
}

}  // namespace hrisim::render::detail
