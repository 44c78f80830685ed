// Inside the plants: a URDF collision mesh (STL, DAE or OBJ) read with assimp into one triangle soup in
// its shape frame, for ODE's trimesh (plant_world.cpp) and the kinematic plant's fingertips.
//
// The triangles are taken as they are: neither closed nor 2-manifold is required. Of the 345 collision
// meshes of example-robot-data 6.0.0's robots, 148 are not closed 2-manifolds (121 have open edges, 64
// edges shared by more than two triangles), and ODE's trimesh colliders work on a triangle soup.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "handarm/model/model.hpp"

namespace handarm::sim::detail {

// Far above a real robot's collision mesh (the largest of example-robot-data's: 3.4 MB, 54,000
// triangles), far below what would take the plant seconds to build or assimp gigabytes to read.
constexpr std::size_t kMaxMeshFileBytes = 32u << 20;
constexpr std::size_t kMaxMeshTriangles = 1000000;

struct TriangleMesh {
  // x, y, z per vertex in the shape frame (the URDF's scale applied), single precision as ODE's
  // trimesh data takes it (OPCODE works in floats either way).
  std::vector<float> vertices;
  // Three vertex indices per triangle, counter-clockwise seen from outside as in the file (a mirroring
  // scale or node transform is undone by swapping two).
  std::vector<std::uint32_t> triangles;
};

// Every mesh of the file's scene, each placed by its node's transform (a DAE's unit too; its up axis
// is ignored, as ROS does: the URDF places the mesh as written), scaled by shape.mesh_scale, without its
// degenerate (zero-area) triangles. Throws PlantError (kInvalidGeometry) "SOURCE: link 'LINK' has the
// collision mesh 'URI': PATH: ..." for a file that cannot be read, is not STL, DAE or OBJ, is larger
// than kMaxMeshFileBytes (before assimp reads it) or holds more than kMaxMeshTriangles triangles, has no
// triangle, or a vertex that is not finite (in the file, or as a float once scaled).
TriangleMesh readCollisionMesh(const model::CollisionShape& shape, const std::string& source, const std::string& link);

}  // namespace handarm::sim::detail
