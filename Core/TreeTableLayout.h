// SPDX-License-Identifier: BSD-3-Clause
// The layout of vtkTreeTessellationMapper's buffer textures, written once: which float of
// each record holds what. The packing code (Rendering/TreeTablePacker.cxx) writes by these
// names, and the shaders read by the same names, which the mapper injects into the
// tessellation stages as #defines (TableLayoutGLSLDefines). To add a field: give it a slot
// here, write it in the packer, read it in the GLSL as TREE_<TABLE>_<FIELD>. Plain C++
// (no VTK, no GL), so the CPU refinement can share it.
//
// Every table is RGBA32F: a record of `Floats` floats is `Floats / 4` texels, and field
// `f` of record `i` is component `f % 4` of texel `Texels * i + f / 4`. Lengths are in
// model units times the mapper's ModelScale (a power of two that makes the tree about
// unit size).
#ifndef TreeRemodel_TreeTableLayout_h
#define TreeRemodel_TreeTableLayout_h

#include <string>

namespace treeremodel
{
namespace tables
{
constexpr int FloatsPerTexel = 4;

/// `treeFaces`: one record per base triangle, indexed by gl_PrimitiveID.
namespace face
{
constexpr int Centroid = 0; ///< xyz
constexpr int Area = 3;
constexpr int Level = 4;
constexpr int EntryOffsetLow = 5;      ///< first face-bone entry, mod 2^24 (exact in float)
constexpr int BoneCount = 6;           ///< face-bone entries of the face
constexpr int DisplacementCorners = 7; ///< bits, see TreeRefinement.h DisplacementCorners
constexpr int Neighbours = 8; ///< 3: across edges v1v2, v2v0, v0v1 (opposite vertex k); -1: none
constexpr int EntryOffsetHigh = 11; ///< first face-bone entry / 2^24
constexpr int Floats = 12;
}

/// `treeFaceBones`: one record per (face, bone) entry, rewritten in face order.
namespace faceBone
{
constexpr int Bone = 0;
constexpr int Weights = 1;         ///< 3: the bone's weight at v0, v1, v2
constexpr int CornerDistances = 4; ///< 3: rest distance of v0, v1, v2 from the bone
constexpr int Floats = 8;
}

/// `treeBones`: one record per bone.
namespace bone
{
constexpr int Start = 0; ///< xyz
constexpr int StartArcLength = 3;
constexpr int End = 4; ///< xyz
constexpr int EndArcLength = 7;
constexpr int BranchLength = 8;
constexpr int BranchRootWidth = 9;
constexpr int Level = 10;
constexpr int FaceArea = 11; ///< mean area of its faces, by its weights: the displacement's fade
constexpr int Floats = 12;
}

/// `treeLevels`: one record per branch level.
namespace level
{
constexpr int CullDistance = 0; ///< 0: never culled
constexpr int Weight = 1;       ///< LevelFalloff^level
constexpr int Floats = 4;
}

/// `treeBonePoses`: one record per bone, the rows of its rest-to-posed [R | t].
namespace pose
{
constexpr int Rows = 0; ///< 12: row i is floats 4i..4i+3, translation at 4i+3
constexpr int Floats = 12;
}

// Records are whole texels.
static_assert(face::Floats % FloatsPerTexel == 0, "face records are whole texels");
static_assert(faceBone::Floats % FloatsPerTexel == 0, "face-bone records are whole texels");
static_assert(bone::Floats % FloatsPerTexel == 0, "bone records are whole texels");
static_assert(level::Floats % FloatsPerTexel == 0, "level records are whole texels");
static_assert(pose::Floats % FloatsPerTexel == 0, "pose records are whole texels");
// What the shaders read as one vector: xyz of a texel, or its yzw.
static_assert(face::Centroid % 4 == 0 && face::Area / 4 == face::Centroid / 4,
  "the control stage reads the centroid as .xyz of the texel that holds the area");
static_assert(face::Neighbours % 4 == 0, "the control stage reads the neighbours as [0..2]");
static_assert(faceBone::Weights % 4 == 1 && faceBone::Bone / 4 == faceBone::Weights / 4,
  "the evaluation stage reads the weights as .yzw of the bone's texel");
static_assert(faceBone::CornerDistances % 4 == 0, "the evaluation stage reads .xyz");
static_assert(bone::Start % 4 == 0 && bone::End % 4 == 0, "the evaluation stage reads .xyz");
static_assert(
  bone::StartArcLength / 4 == bone::Start / 4 && bone::EndArcLength / 4 == bone::End / 4,
  "the arc lengths share their end point's texel");
static_assert(face::EntryOffsetLow / 4 == face::BoneCount / 4 &&
    face::EntryOffsetLow / 4 == face::DisplacementCorners / 4,
  "the evaluation stage reads the bone range and the corners from one texel");
static_assert(bone::BranchLength / 4 == bone::BranchRootWidth / 4 &&
    bone::BranchLength / 4 == bone::Level / 4 && bone::BranchLength / 4 == bone::FaceArea / 4,
  "the evaluation stage reads the branch length, root width, level and face area from one texel");
static_assert(level::CullDistance / 4 == level::Weight / 4,
  "the control stage reads a level's cull distance and weight from one texel");
static_assert(pose::Rows == 0 && pose::Floats == 12, "three texels, one per row of [R | t]");

/// The layout as GLSL #defines (TREE_FACE_TEXELS, TREE_FACE_AREA, ...) and the two
/// helpers TREE_TEXEL(field) and TREE_COMPONENT(field).
inline std::string TableLayoutGLSLDefines()
{
  struct Define
  {
    const char* Name;
    int Value;
  };
  const Define defines[] = {
    { "TREE_FACE_TEXELS", face::Floats / FloatsPerTexel },
    { "TREE_FACE_CENTROID", face::Centroid },
    { "TREE_FACE_AREA", face::Area },
    { "TREE_FACE_LEVEL", face::Level },
    { "TREE_FACE_ENTRY_OFFSET_LOW", face::EntryOffsetLow },
    { "TREE_FACE_BONE_COUNT", face::BoneCount },
    { "TREE_FACE_DISPLACEMENT_CORNERS", face::DisplacementCorners },
    { "TREE_FACE_NEIGHBOURS", face::Neighbours },
    { "TREE_FACE_ENTRY_OFFSET_HIGH", face::EntryOffsetHigh },
    { "TREE_FACE_BONE_TEXELS", faceBone::Floats / FloatsPerTexel },
    { "TREE_FACE_BONE_BONE", faceBone::Bone },
    { "TREE_FACE_BONE_WEIGHTS", faceBone::Weights },
    { "TREE_FACE_BONE_CORNER_DISTANCES", faceBone::CornerDistances },
    { "TREE_BONE_TEXELS", bone::Floats / FloatsPerTexel },
    { "TREE_BONE_START", bone::Start },
    { "TREE_BONE_START_ARC_LENGTH", bone::StartArcLength },
    { "TREE_BONE_END", bone::End },
    { "TREE_BONE_END_ARC_LENGTH", bone::EndArcLength },
    { "TREE_BONE_BRANCH_LENGTH", bone::BranchLength },
    { "TREE_BONE_BRANCH_ROOT_WIDTH", bone::BranchRootWidth },
    { "TREE_BONE_LEVEL", bone::Level },
    { "TREE_BONE_FACE_AREA", bone::FaceArea },
    { "TREE_LEVEL_TEXELS", level::Floats / FloatsPerTexel },
    { "TREE_LEVEL_CULL_DISTANCE", level::CullDistance },
    { "TREE_LEVEL_WEIGHT", level::Weight },
    { "TREE_POSE_TEXELS", pose::Floats / FloatsPerTexel },
    { "TREE_POSE_ROWS", pose::Rows },
  };
  std::string text = "#define TREE_TEXEL(field) ((field) / " + std::to_string(FloatsPerTexel) +
    ")\n#define TREE_COMPONENT(field) ((field) % " + std::to_string(FloatsPerTexel) + ")\n";
  for (const Define& d : defines)
  {
    text += std::string("#define ") + d.Name + " " + std::to_string(d.Value) + "\n";
  }
  return text;
}
} // namespace tables
} // namespace treeremodel
#endif
