#include "handarm/sim/mesh_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <utility>

#include <assimp/MemoryIOWrapper.h>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <Eigen/Geometry>
#include <assimp/Importer.hpp>

#include "handarm/io/files.hpp"
#include "handarm/sim/plant_checks.hpp"

namespace handarm::sim::detail {
namespace {

using Code = PlantError::Code;

Eigen::Matrix4d matrix(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  return out;
}

// Every mesh instance of the scene with its node's transform from the scene's root.
std::vector<std::pair<const aiMesh*, Eigen::Matrix4d>> meshInstances(const aiScene& scene) {
  std::vector<std::pair<const aiMesh*, Eigen::Matrix4d>> instances;
  std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> nodes{
      {scene.mRootNode, matrix(scene.mRootNode->mTransformation)}};
  while (!nodes.empty()) {  // no recursion: a file's node tree may be deep
    const auto [node, transform] = nodes.back();
    nodes.pop_back();
    for (unsigned m = 0; m < node->mNumMeshes; ++m) instances.emplace_back(scene.mMeshes[node->mMeshes[m]], transform);
    for (unsigned c = 0; c < node->mNumChildren; ++c) {
      nodes.emplace_back(node->mChildren[c], transform * matrix(node->mChildren[c]->mTransformation));
    }
  }
  return instances;
}

}  // namespace

TriangleMesh readCollisionMesh(const model::CollisionShape& shape, const std::string& source, const std::string& link) {
  const std::string& path = shape.mesh_path;
  const std::string prefix = source + ": link '" + link + "' has the collision mesh '" + shape.mesh_filename + "': ";
  const auto refuse = [&](const auto&... problem) {
    return error(Code::kInvalidGeometry, prefix, path, ": ", problem...);
  };
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension != ".stl" && extension != ".dae" && extension != ".obj") {
    throw refuse("not an STL, DAE or OBJ file (by its extension), the formats the plant reads");
  }
  std::string bytes;
  try {  // the size is checked before a byte is read: a 10-million-triangle STL is refused at once
    bytes = io::readRegularFile(path, "the collision mesh", kMaxMeshFileBytes);
  } catch (const io::FileReadError& e) {
    const bool large = e.kind() == io::FileReadError::Kind::kTooLarge;
    throw error(Code::kInvalidGeometry, prefix, e.what(),
                large ? " (a collision mesh has at most " + std::to_string(kMaxMeshTriangles) + " triangles)" : "");
  }

  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = nullptr;
  try {
    // From memory, by the extension: assimp opens nothing itself (an OBJ's material library is not needed).
    scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), aiProcess_Triangulate, extension.c_str() + 1);
  } catch (const std::exception& e) {
    throw refuse("assimp cannot read it: ", e.what());
  }
  if (!scene) {
    // assimp names the file it read from memory by a made-up name.
    std::string reason = importer.GetErrorString();
    const std::string magic = std::string(AI_MEMORYIO_MAGIC_FILENAME) + extension;
    for (size_t at = reason.find(magic); at != std::string::npos; at = reason.find(magic)) {
      reason.replace(at, magic.size(), std::filesystem::path(path).filename().string());
    }
    throw refuse("assimp cannot read it: ", reason);
  }

  // An incomplete scene (a DAE without geometry) holds a placeholder mesh of assimp's, not the file's.
  std::vector<std::pair<const aiMesh*, Eigen::Matrix4d>> instances;
  if (!(scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) instances = meshInstances(*scene);
  // Counted before anything is copied.
  size_t faces = 0, vertices = 0;
  for (const auto& [mesh, transform] : instances) {
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    faces += mesh->mNumFaces;
    vertices += mesh->mNumVertices;
  }
  if (faces > kMaxMeshTriangles || vertices > 3 * kMaxMeshTriangles) {
    throw refuse(faces, " triangles and ", vertices, " vertices, more than a collision mesh may have (",
                 kMaxMeshTriangles, " triangles, ", 3 * kMaxMeshTriangles, " vertices)");
  }

  TriangleMesh out;
  out.vertices.reserve(3 * vertices);
  out.triangles.reserve(3 * faces);
  const Eigen::Vector3d scale = shape.mesh_scale;
  for (const auto& [mesh, transform] : instances) {
    if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    const Eigen::Matrix3d linear = scale.asDiagonal() * transform.topLeftCorner<3, 3>();
    const Eigen::Vector3d offset = scale.asDiagonal() * transform.topRightCorner<3, 1>();
    const bool mirrored = linear.determinant() < 0;
    const auto first = static_cast<std::uint32_t>(out.vertices.size() / 3);
    std::vector<Eigen::Vector3d> placed(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const Eigen::Vector3d read(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
      if (!read.allFinite()) throw refuse("vertex ", v, " is ", text(read), " in the file: not finite");
      placed[v] = linear * read + offset;
      const Eigen::Vector3f single = placed[v].cast<float>();  // what ODE gets
      if (!single.allFinite()) throw refuse("vertex ", v, " at ", text(placed[v]), " m is not finite as a float");
      out.vertices.insert(out.vertices.end(), single.data(), single.data() + 3);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // a point or a line
      const unsigned* i = face.mIndices;
      if (std::max({i[0], i[1], i[2]}) >= mesh->mNumVertices) {
        throw refuse("a triangle names vertex ", std::max({i[0], i[1], i[2]}), " of ", mesh->mNumVertices);
      }
      if ((placed[i[1]] - placed[i[0]]).cross(placed[i[2]] - placed[i[0]]).squaredNorm() == 0) continue;
      out.triangles.insert(out.triangles.end(),
                           {first + i[0], first + (mirrored ? i[2] : i[1]), first + (mirrored ? i[1] : i[2])});
    }
  }
  if (out.triangles.empty()) throw refuse("it has no triangles (an empty mesh)");
  return out;
}

}  // namespace handarm::sim::detail
