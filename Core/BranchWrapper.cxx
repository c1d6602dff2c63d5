// SPDX-License-Identifier: BSD-3-Clause
#include "BranchWrapper.h"
#include "ParallelFor.h"

#include <OpenMesh/Core/Mesh/PolyConnectivity.hh>

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <thread>

namespace treeremodel
{

namespace
{

/// The halfedge structure only checks the surface (connectivity, no properties): the points
/// live in WrappedMesh (double precision: trees span 1e4 x their thinnest twig).
using WrapMesh = OpenMesh::PolyConnectivity;

/// Feeds the triangles, in order, to OpenMesh's add_face, on a second thread while the
/// wrapper produces them (or all at the end). Elements [0, published) of the triangle array
/// are complete and the array never reallocates while the thread runs. Not a pool: a
/// consumer that follows the producer as it goes, which a fork-join loop cannot express.
class ManifoldChecker
{
public:
  ~ManifoldChecker() { this->Stop(); }

  void Start(const LargeVector<std::array<std::int32_t, 3>>& triangles, bool threaded)
  {
    this->Triangles = &triangles;
    if (threaded)
    {
      this->Thread = std::thread([this] { this->Consume(); });
    }
  }

  /// Producer: triangles [0, n) are complete.
  void Publish(std::size_t n)
  {
    if (!this->Thread.joinable())
    {
      return;
    }
    {
      std::lock_guard<std::mutex> lock(this->Mutex);
      this->Published = n;
    }
    this->Wake.notify_one();
  }

  /// Producer: no more triangles (or the array is about to grow); checks whatever is left.
  void Stop()
  {
    if (this->Thread.joinable())
    {
      {
        std::lock_guard<std::mutex> lock(this->Mutex);
        this->Finished = true;
      }
      this->Wake.notify_one();
      this->Thread.join();
    }
  }

  /// Check the triangles [Done, n) on the calling thread (after Stop).
  void CheckUpTo(std::size_t n) { this->Check(n); }

  /// Index of the first triangle add_face refused, -1 if none so far.
  long Failure() const { return this->FirstFailure.load(std::memory_order_acquire); }

  /// Halfedges without a face (after Stop and CheckUpTo): the surface's boundary.
  std::size_t BoundaryHalfedges() const { return this->Mesh.n_halfedges() - this->Corners; }

  WrapMesh Mesh;

private:
  void Consume()
  {
    std::unique_lock<std::mutex> lock(this->Mutex);
    for (;;)
    {
      this->Wake.wait(lock, [this] { return this->Published > this->Done || this->Finished; });
      const std::size_t n = this->Published;
      const bool finished = this->Finished;
      lock.unlock();
      if (!this->Check(n))
      {
        return;
      }
      lock.lock();
      if (finished && this->Done >= this->Published)
      {
        return;
      }
    }
  }

  bool Check(std::size_t n)
  {
    if (this->Failure() >= 0)
    {
      return false;
    }
    const std::array<std::int32_t, 3>* t = this->Triangles->data();
    OpenMesh::VertexHandle vh[4];
    std::size_t f = this->Done;
    while (f < n)
    {
      // Two triangles (p, q, s) (p, s, u) in a row are the quad (p, q, s, u) split along p-s
      // (how rings are joined): one add_face, half the work. The diagonal is then not an edge
      // of the halfedge mesh; it joins two consecutive rings and no other triangle uses it.
      const bool quad = f + 1 < n && t[f + 1][0] == t[f][0] && t[f + 1][1] == t[f][2] &&
        t[f + 1][2] != t[f][1] && t[f + 1][2] != t[f][0] && t[f + 1][2] != t[f][2];
      const std::int32_t hi =
        std::max({ t[f][0], t[f][1], t[f][2], quad ? t[f + 1][2] : std::int32_t(0) });
      while (static_cast<std::int32_t>(this->Mesh.n_vertices()) <= hi)
      {
        this->Mesh.new_vertex();
      }
      vh[0] = OpenMesh::VertexHandle(t[f][0]);
      vh[1] = OpenMesh::VertexHandle(t[f][1]);
      vh[2] = OpenMesh::VertexHandle(t[f][2]);
      vh[3] = OpenMesh::VertexHandle(quad ? t[f + 1][2] : -1);
      const int valence = quad ? 4 : 3;
      if (!this->Mesh.add_face(vh, static_cast<std::size_t>(valence)).is_valid())
      {
        this->FirstFailure.store(static_cast<long>(f), std::memory_order_release);
        this->Done = f;
        return false;
      }
      this->Corners += static_cast<std::size_t>(valence);
      f += quad ? 2 : 1;
    }
    this->Done = std::max(this->Done, f);
    return true;
  }

  const LargeVector<std::array<std::int32_t, 3>>* Triangles = nullptr;
  std::thread Thread;
  std::mutex Mutex;
  std::condition_variable Wake;
  std::size_t Published = 0; ///< guarded by Mutex
  bool Finished = false;     ///< guarded by Mutex
  std::size_t Done = 0;      ///< the checker's own (read by others only after Stop)
  std::size_t Corners = 0;   ///< face corners added (= halfedges with a face)
  std::atomic<long> FirstFailure{ -1 };
};

using glm::dvec2;
using glm::dvec3;

dvec3 AnyPerpendicular(const dvec3& t)
{
  const dvec3 a = std::abs(t.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  return glm::normalize(a - t * glm::dot(a, t));
}

/// Rotate x by the minimal rotation taking unit `from` onto unit `to` (Rodrigues with the
/// unnormalised axis from x to; exact, no trigonometry).
dvec3 Transport(const dvec3& x, const dvec3& from, const dvec3& to)
{
  const double c = glm::dot(from, to);
  if (c < -1.0 + 1e-12)
  {
    // Half turn about any axis perpendicular to `from`.
    const dvec3 a = AnyPerpendicular(from);
    return 2.0 * a * glm::dot(a, x) - x;
  }
  const dvec3 k = glm::cross(from, to);
  return x * c + glm::cross(k, x) + k * (glm::dot(k, x) / (1.0 + c));
}

dvec3 ProjectPerpendicular(const dvec3& x, const dvec3& t)
{
  return x - t * glm::dot(x, t);
}

struct Frame
{
  dvec3 T{ 0, 0, 1 }, U{ 1, 0, 0 }, V{ 0, 1, 0 };
};

/// Re-orthonormalise after transport (rounding drift over long branches).
Frame MakeFrame(const dvec3& t, const dvec3& uHint)
{
  Frame f;
  f.T = t;
  dvec3 u = ProjectPerpendicular(uHint, t);
  const double l = glm::length(u);
  // relative to the hint: hints are edge vectors, in the tree's own units
  f.U = l > 1e-12 * glm::length(uHint) && l > 0.0 ? u / l : AnyPerpendicular(t);
  f.V = glm::cross(t, f.U); // so that U x V = T and the ring order is CCW about T
  return f;
}

Frame TransportFrame(const Frame& f, const dvec3& to)
{
  return MakeFrame(to, Transport(f.U, f.T, to));
}

/// Outward normal of ring side i (between slots i and i+1) for the slot order
/// (+u+v), (-u+v), (-u-v), (+u-v).
dvec3 SideNormal(const Frame& f, int i)
{
  switch (i & 3)
  {
    case 0:
      return f.V;
    case 1:
      return -f.U;
    case 2:
      return -f.V;
    default:
      return f.U;
  }
}

const double SlotU[4] = { 1, -1, -1, 1 };
const double SlotV[4] = { 1, 1, -1, -1 };

using Ring = std::array<int, 4>;

/// What a parent hands to a child: the hole in its knuckle.
struct Opening
{
  bool Valid = false;
  Ring Ids{ { -1, -1, -1, -1 } }; ///< CCW about Normal (the hole's own boundary direction)
  dvec3 Centre{ 0.0 }, Normal{ 0.0 };
  dvec3 AxisPoint{ 0.0 }, AxisTangent{ 0.0 }; ///< the parent's knuckle axis
  double ParentHalfWidth = 0.0;
  double Width = 0.0; ///< the child's root width, already limited by the hole's edges
};

struct Knuckle
{
  double Start = 0.0, End = 0.0, Centre = 0.0; ///< arcs along the parent
  dvec3 C{ 0.0 };
  Frame F;
  std::array<int, 4> FaceChild{ { -1, -1, -1, -1 } };
  Ring Ring0{ { -1, -1, -1, -1 } }, Ring1{ { -1, -1, -1, -1 } };
  double W0 = 0.0, W1 = 0.0;
  double Nominal = 0.0; ///< widest nominal child width sharing it
};

enum class StationKind
{
  Joint,
  Knuckle0,
  Knuckle1
};

struct Station
{
  double Arc = 0.0;
  StationKind Kind = StationKind::Joint;
  int Index = 0; ///< joint or knuckle index
};

/// The arcs of the current branch that WrapBranch's steps hand on to each other.
struct BranchSpan
{
  bool Trunk = true;
  double OpenArc = 0.0;     ///< arc of the branch at its hole
  double ClearArc = 0.0;    ///< arc from which its rings clear the parent
  double Start = 0.0;       ///< arc of the start joint
  double KnuckleFrom = 0.0; ///< knuckles start past this arc
};

/// One child asking for a side of a knuckle, at one fit.
struct KnuckleRequest
{
  int Child = -1;
  double Attach = 0.0;            ///< its attach arc along the parent
  double ParentWidth = 0.0;       ///< the parent's width there
  double Nominal = 0.0;           ///< its nominal root width
  double Length = 0.0, Gap = 0.0; ///< its knuckle's length, and the gap before it
};

/// What one placement of the knuckles counted.
struct KnuckleTally
{
  int Extended = 0, Shifted = 0, Shared = 0;
  double Used = 0.0; ///< knuckle length plus gaps
};

/// Where a child attaches, read from the skeleton's bones before the wrap (so that a caller
/// may free them, see WrapSkeletonFreeingBones).
struct ChildAttach
{
  int OnBranch = -1; ///< the branch of the child's AttachBone (-1: none, a trunk)
  double Arc = 0.0;  ///< arc length of the attach point along that branch
};

std::vector<ChildAttach> ChildAttaches(const Skeleton& skeleton)
{
  std::vector<ChildAttach> attaches(skeleton.Branches.size());
  for (std::size_t c = 0; c < attaches.size(); ++c)
  {
    const SkeletonBranch& cb = skeleton.Branches[c];
    if (cb.AttachBone >= 0 && static_cast<std::size_t>(cb.AttachBone) < skeleton.Bones.size())
    {
      const Bone& ab = skeleton.Bones[static_cast<std::size_t>(cb.AttachBone)];
      attaches[c] = { ab.Branch, ab.ArcStart + cb.AttachParameter * ab.Length };
    }
  }
  return attaches;
}

using InfluenceHalves = LargeVector<std::array<std::uint8_t, MaxPointInfluences>>;

class Wrapper
{
public:
  Wrapper(const Skeleton& s,
    std::vector<ChildAttach> attaches,
    const BranchWrapperOptions& o,
    WrappedMesh& m)
    : Skel(s)
    , Attaches(std::move(attaches))
    , Options(o)
    , Out(m)
  {
  }

  bool Run(std::string& error);
  InfluenceHalves TakeInfluenceHalves() { return std::move(Halves); }

private:
  bool CheckSkeleton(std::size_t& joints, std::size_t& trunks, std::string& error);
  void ReserveOutput(std::size_t joints);
  void AddWarnings();
  bool WrapBranch(int b, std::string& error);
  // WrapBranch's steps, in order.
  void FindStartJoint(const Opening& op, BranchSpan& span);
  void TransportFrames(const Opening& op, bool trunk);
  void PlaceKnuckles(int b, BranchSpan& span);
  KnuckleTally PlaceKnucklesAt(int b, const BranchSpan& span, double fit);
  int ShareKnuckle(const KnuckleRequest& child);
  int AddKnuckle(const KnuckleRequest& child, double from, KnuckleTally& tally);
  void PlaceStations(bool trunk);
  dvec3 PlaceApex(const Opening& op, bool trunk);
  bool EmitRings(int b,
    const Opening& op,
    const BranchSpan& span,
    const dvec3& apex,
    std::string& error);
  bool AddCollar(int b,
    const Opening& op,
    double openArc,
    const dvec3& apex,
    Ring& prev,
    dvec3& prevCentre,
    std::string& error);
  void HandOutOpenings();
  // Their shared pieces.
  double AttachArc(int child, int b, double start) const;
  double NominalWidth(int child) const;
  dvec3 StationCentre(const Station& st, dvec3& t) const;
  dvec3 RingCentre(const Station& st, Frame& f, double& w) const;
  Ring AlignRing(const Ring& a,
    const dvec3& ca,
    const Ring& r,
    const dvec3& cr,
    const dvec3& t) const;
  bool JoinRings(const Ring& a,
    const Ring& r,
    const std::array<bool, 4>& open,
    int branch,
    std::string& error);

  // Per-branch geometry (valid during WrapBranch).
  void Prepare(int b);
  dvec3 PointAt(double s) const;
  dvec3 TangentAt(double s) const;
  int NearJoint(double s, double tol) const;
  int BoneAt(double s) const;
  double WidthAt(double s) const;
  Frame FrameAt(double s, const dvec3& t) const;
  dvec3 ChildDirection(int child, const dvec3& parentTangent, double parentWidth) const;
  bool Clear(const dvec3& c, const dvec3& t, double w) const;
  void JointInfluences(int joint, std::vector<BoneInfluence>& inf) const;
  void AddInfluence(int v, int bone, double weight);
  void KnuckleInfluences(const Knuckle& k, std::vector<BoneInfluence>& inf) const;
  void CoverBones();

  int AddVertex(const dvec3& p,
    int joint,
    double slotU,
    double arc,
    const std::vector<BoneInfluence>& inf);
  Ring AddRing(const dvec3& c,
    const Frame& f,
    double w,
    int joint,
    double arc,
    const std::vector<BoneInfluence>& inf);
  bool AddTriangle(int a, int b, int c, int branch, std::string& error);

  const Skeleton& Skel; ///< its branches (its bones may be gone: Attaches has what is needed)
  const std::vector<ChildAttach> Attaches;
  const BranchWrapperOptions& Options;
  WrappedMesh& Out;
  ManifoldChecker Checker;
  std::size_t PublishedTriangles = 0;
  std::vector<Opening> Openings;
  double Scale = 1.0;
  /// Child rings must clear the plane of their hole by this x root width (and so does the
  /// collar); see Clear.
  double ClearHeight = 0.15;
  /// ... and face away from it: tangent . hole normal at least this.
  double MinFacing = 0.2;
  /// A crowded branch's knuckles (and children) are narrowed by down to this factor.
  double MinKnuckleFit = 0.25;
  /// A child shares a knuckle only through a side whose normal . its direction exceeds this.
  double MinShareFacing = 0.5;

  // Scratch of the current branch, reused to avoid per-branch allocations.
  const SkeletonBranch* B = nullptr;
  int BranchId = -1;
  int NumJoints = 0;
  double Length = 0.0, RootWidth = 0.0, End = 0.0;
  int StartJoint = 0;
  dvec3 Fallback{ 0, 1, 0 };
  std::vector<double> Arc;
  std::vector<dvec3> JointT;
  std::vector<Frame> JointF;
  std::vector<Knuckle> Knuckles;
  /// Knuckle ends and the widest nominal child width from each knuckle on: a simplified
  /// branch ends at its last child, where Expression 1 reaches 0, so the branch is kept at
  /// least as wide as every child it still has to carry.
  std::vector<double> KnuckleEnd, KnuckleFloor;
  std::vector<Station> Stations;
  std::vector<std::pair<int, int>> ChildSlot; ///< (knuckle, face) per child
  std::vector<BoneInfluence> Inf;
  struct OwnRing
  {
    double Arc;
    int First, Count; ///< vertex ids First .. First + Count - 1 (equal influences)
    int Reserved;     ///< influence slots kept for children's bones (knuckle rings)
  };
  std::vector<OwnRing> OwnRings;
  std::vector<char> BoneUsed;
  std::vector<int> Overfull; ///< vertices offered a fifth influence (with repeats)
  /// Per vertex, the weights of its PointInfluenceBones slots in halves (every construction
  /// weight is 0.5 or 1.0): a quarter of the float weights' memory while the halfedge check
  /// is held, expanded into Out.PointInfluenceWeights once it is freed (issue 19).
  InfluenceHalves Halves;

  // Summary counters for warnings.
  int Extended = 0, Shifted = 0, Shared = 0, NarrowedChildren = 0, ApexPushed = 0, Collars = 0;
};

void Wrapper::Prepare(int b)
{
  B = &Skel.Branches[b];
  BranchId = b;
  NumJoints = static_cast<int>(B->Joints.size());
  Arc.assign(NumJoints, 0.0);
  for (int j = 1; j < NumJoints; ++j)
  {
    Arc[j] = Arc[j - 1] + glm::distance(B->Joints[j], B->Joints[j - 1]);
  }
  Length = Arc.back();
  End = Length;
  const Opening& op = Openings[b];
  if (op.Valid)
  {
    Fallback = op.Normal;
  }
  else
  {
    const double l = glm::length(B->Normal);
    Fallback = l > 0.0 ? B->Normal / l : dvec3(0, 1, 0);
  }
  // Joint tangent: normalised sum of the adjacent non-degenerate bone directions.
  JointT.assign(NumJoints, Fallback);
  dvec3 last = Fallback;
  std::vector<dvec3>& t = JointT;
  for (int j = 0; j < NumJoints; ++j)
  {
    dvec3 sum(0.0);
    if (j > 0 && Arc[j] > Arc[j - 1])
    {
      sum += (B->Joints[j] - B->Joints[j - 1]) / (Arc[j] - Arc[j - 1]);
    }
    if (j + 1 < NumJoints && Arc[j + 1] > Arc[j])
    {
      sum += (B->Joints[j + 1] - B->Joints[j]) / (Arc[j + 1] - Arc[j]);
    }
    const double l = glm::length(sum);
    if (l > 1e-9)
    {
      t[j] = sum / l;
    }
    else if (j + 1 < NumJoints && Arc[j + 1] > Arc[j])
    {
      t[j] = (B->Joints[j + 1] - B->Joints[j]) / (Arc[j + 1] - Arc[j]); // hairpin
    }
    else
    {
      t[j] = last;
    }
    last = t[j];
  }
}

dvec3 Wrapper::PointAt(double s) const
{
  if (s <= 0.0 || NumJoints == 1)
  {
    return B->Joints.front() + (NumJoints == 1 ? s : 0.0) * JointT.front();
  }
  if (s >= Length)
  {
    // Past the tip (a branch too short for its knuckles): continue straight on.
    return B->Joints.back() + (s - Length) * JointT.back();
  }
  const int j = static_cast<int>(std::upper_bound(Arc.begin(), Arc.end(), s) - Arc.begin()) - 1;
  const double d = Arc[j + 1] - Arc[j];
  const double t = d > 0.0 ? (s - Arc[j]) / d : 0.0;
  return B->Joints[j] + t * (B->Joints[j + 1] - B->Joints[j]);
}

int Wrapper::BoneAt(double s) const
{
  if (NumJoints == 1)
  {
    return 0;
  }
  const int j = static_cast<int>(std::upper_bound(Arc.begin(), Arc.end(), s) - Arc.begin()) - 1;
  return std::max(0, std::min(j, NumJoints - 2));
}

int Wrapper::NearJoint(double s, double tol) const
{
  const auto it = std::lower_bound(Arc.begin(), Arc.end(), s - tol);
  if (it != Arc.end() && *it <= s + tol)
  {
    // the closest of the joints within tol
    int best = static_cast<int>(it - Arc.begin());
    for (int j = best + 1; j < NumJoints && Arc[j] <= s + tol; ++j)
    {
      if (std::abs(Arc[j] - s) < std::abs(Arc[best] - s))
      {
        best = j;
      }
    }
    return best;
  }
  return -1;
}

dvec3 Wrapper::TangentAt(double s) const
{
  const double tol = 1e-9 * std::max(Length, Scale);
  const int j = NearJoint(s, tol);
  if (j >= 0)
  {
    return JointT[j];
  }
  if (s >= Length || NumJoints == 1)
  {
    return JointT.back();
  }
  const int k = BoneAt(s);
  return glm::normalize(B->Joints[k + 1] - B->Joints[k]);
}

double Wrapper::WidthAt(double s) const
{
  double w;
  if (Options.Widths == WidthModel::Expression1)
  {
    w = Expression1Width(Length > 0.0 ? s / Length : 0.0, RootWidth);
  }
  else
  {
    if (s <= 0.0 || NumJoints == 1)
    {
      w = B->Widths.front();
    }
    else if (s >= Length)
    {
      w = B->Widths.back();
    }
    else
    {
      const int j = BoneAt(s);
      const double d = Arc[j + 1] - Arc[j];
      const double t = d > 0.0 ? (s - Arc[j]) / d : 0.0;
      w = B->Widths[j] + t * (B->Widths[j + 1] - B->Widths[j]);
    }
    if (B->Parent >= 0)
    {
      w = std::min(w, RootWidth); // never wider than the opening
    }
  }
  w = std::max(w, Options.MinimumWidthFraction * RootWidth);
  // Never thinner than a child still to come (see KnuckleFloor).
  const auto it = std::lower_bound(KnuckleEnd.begin(), KnuckleEnd.end(), s);
  if (it != KnuckleEnd.end())
  {
    w = std::max(w, KnuckleFloor[it - KnuckleEnd.begin()]);
  }
  return w;
}

Frame Wrapper::FrameAt(double s, const dvec3& t) const
{
  // Frames live on the joints (transported joint to joint); anything in between
  // is the previous joint's frame turned minimally onto its own tangent.
  int j = StartJoint;
  if (s > Arc[StartJoint])
  {
    j =
      static_cast<int>(std::upper_bound(Arc.begin(), Arc.end(), s + 1e-12 * Scale) - Arc.begin()) -
      1;
    j = std::max(StartJoint, std::min(j, NumJoints - 1));
  }
  return TransportFrame(JointF[j], t);
}

void Wrapper::JointInfluences(int joint, std::vector<BoneInfluence>& inf) const
{
  inf.clear();
  const int first = B->FirstBone;
  if (NumJoints == 1 || joint <= 0)
  {
    inf.push_back({ first, 1.0 });
  }
  else if (joint >= NumJoints - 1)
  {
    inf.push_back({ first + B->NumBones - 1, 1.0 });
  }
  else
  {
    inf.push_back({ first + joint - 1, 0.5 });
    inf.push_back({ first + joint, 0.5 });
  }
}

void Wrapper::KnuckleInfluences(const Knuckle& k, std::vector<BoneInfluence>& inf) const
{
  const int j = NearJoint(k.Centre, 0.5 * (k.End - k.Start));
  if (j >= 0)
  {
    JointInfluences(j, inf);
  }
  else
  {
    inf.clear();
    inf.push_back({ B->FirstBone + BoneAt(k.Centre), 1.0 });
  }
}

bool Wrapper::Clear(const dvec3& c, const dvec3& t, double w) const
{
  // A ring of (at most) the root width about c, perpendicular to t, lies wholly in front of
  // the hole's plane: (w / sqrt 2) sin(angle to the normal) is the most a corner can drop
  // below the centre whatever the ring's turn. The parent's knuckle lies behind that plane,
  // so a segment between two such rings (or a ring and the collar) cannot cut it.
  const Opening& op = Openings[BranchId];
  const double tn = glm::dot(t, op.Normal);
  if (tn < MinFacing)
  {
    return false;
  }
  const double drop = w * std::sqrt(std::max(0.0, 0.5 * (1.0 - tn * tn)));
  return glm::dot(c - op.Centre, op.Normal) - drop >= ClearHeight * RootWidth;
}

void Wrapper::CoverBones()
{
  // A bone whose joints were skipped (inside the parent) or whose rings were dropped
  // (next to a knuckle, slivers) would drive nothing: it weights the closest ring by arc
  // that still has a free influence slot, as the ring that replaced its joint.
  BoneUsed.assign(B->NumBones, 0);
  for (const OwnRing& r : OwnRings)
  {
    for (const std::int32_t bone : Out.PointInfluenceBones[r.First])
    {
      const int k = bone - B->FirstBone;
      if (bone >= 0 && k >= 0 && k < B->NumBones)
      {
        BoneUsed[k] = 1;
      }
    }
  }
  for (int k = 0; k < B->NumBones; ++k)
  {
    if (BoneUsed[k])
    {
      continue;
    }
    const double mid = NumJoints > 1 ? 0.5 * (Arc[k] + Arc[k + 1]) : 0.0;
    int best = -1;
    for (int i = 0; i < static_cast<int>(OwnRings.size()); ++i)
    {
      const OwnRing& r = OwnRings[i];
      if (Out.InfluenceCount(r.First) + r.Reserved < 4 &&
        (best < 0 || std::abs(r.Arc - mid) < std::abs(OwnRings[best].Arc - mid)))
      {
        best = i;
      }
    }
    if (best >= 0)
    {
      const OwnRing& r = OwnRings[best];
      for (int v = r.First; v < r.First + r.Count; ++v)
      {
        AddInfluence(v, B->FirstBone + k, 0.5);
      }
    }
  }
}

dvec3 Wrapper::ChildDirection(int child, const dvec3& pt, double pw) const
{
  // Where the child emerges (about a parent width along it), seen from the attach point,
  // then its first bone; both without their component along the parent.
  const SkeletonBranch& c = Skel.Branches[child];
  dvec3 probe = c.Joints.back();
  double arc = 0.0;
  for (std::size_t j = 1; j < c.Joints.size(); ++j)
  {
    const double d = glm::distance(c.Joints[j], c.Joints[j - 1]);
    if (arc + d >= pw)
    {
      probe = c.Joints[j - 1] + (d > 0.0 ? (pw - arc) / d : 0.0) * (c.Joints[j] - c.Joints[j - 1]);
      break;
    }
    arc += d;
  }
  dvec3 d = ProjectPerpendicular(probe - c.AttachPoint, pt);
  if (glm::length(d) > 0.1 * glm::length(probe - c.AttachPoint) && glm::length(d) > 0.0)
  {
    return glm::normalize(d);
  }
  if (c.Joints.size() > 1)
  {
    d = ProjectPerpendicular(c.Joints[1] - c.Joints[0], pt);
    if (glm::length(d) > 1e-3 * glm::distance(c.Joints[1], c.Joints[0]) && glm::length(d) > 0.0)
    {
      return glm::normalize(d);
    }
  }
  return dvec3(0.0); // any free face
}

int Wrapper::AddVertex(const dvec3& p,
  int joint,
  double slotU,
  double arc,
  const std::vector<BoneInfluence>& inf)
{
  const int v = static_cast<int>(Out.Points.size());
  Out.Points.push_back(p);
  Out.TextureCoords.emplace_back(
    static_cast<float>(slotU), static_cast<float>(RootWidth > 0.0 ? arc / RootWidth : 0.0));
  Out.PointBranch.push_back(BranchId);
  Out.PointJoint.push_back(joint);
  std::array<std::int32_t, MaxPointInfluences> bones;
  bones.fill(-1);
  Out.PointInfluenceBones.push_back(bones);
  Halves.push_back({});
  for (const BoneInfluence& in : inf)
  {
    AddInfluence(v, in.Bone, in.Weight);
  }
  return v;
}

void Wrapper::AddInfluence(int v, int bone, double weight)
{
  auto& bones = Out.PointInfluenceBones[v];
  auto& halves = Halves[v];
  const auto offered = static_cast<std::uint8_t>(std::lround(2.0 * weight));
  const int n = Out.InfluenceCount(v);
  for (int k = 0; k < n; ++k)
  {
    if (bones[k] == bone)
    {
      halves[k] = static_cast<std::uint8_t>(std::min(255, halves[k] + offered));
      return;
    }
  }
  if (n < MaxPointInfluences)
  {
    bones[n] = bone;
    halves[n] = offered;
    return;
  }
  // Full (only where a knuckle vertex is shared by several openings): keep the strongest.
  Overfull.push_back(v);
  int weakest = 0;
  for (int k = 1; k < MaxPointInfluences; ++k)
  {
    if (halves[k] < halves[weakest])
    {
      weakest = k;
    }
  }
  if (offered > halves[weakest])
  {
    bones[weakest] = bone;
    halves[weakest] = offered;
  }
}

Ring Wrapper::AddRing(const dvec3& c,
  const Frame& f,
  double w,
  int joint,
  double arc,
  const std::vector<BoneInfluence>& inf)
{
  Ring r;
  for (int i = 0; i < 4; ++i)
  {
    r[i] = AddVertex(c + 0.5 * w * (SlotU[i] * f.U + SlotV[i] * f.V), joint, 0.25 * i, arc, inf);
  }
  return r;
}

bool Wrapper::AddTriangle(int a, int b, int c, int branch, std::string&)
{
  if (Out.Triangles.size() == Out.Triangles.capacity())
  {
    // (Not expected: Run reserves an upper bound.) The checker reads the array: let it
    // finish before the array moves, and check the rest at the end.
    Checker.Stop();
  }
  Out.Triangles.push_back({ { a, b, c } });
  Out.TriangleBranch.push_back(branch);
  return true;
}

bool Wrapper::WrapBranch(int b, std::string& error)
{
  Prepare(b);
  KnuckleEnd.clear();
  KnuckleFloor.clear();
  const Opening& op = Openings[b];
  BranchSpan span;
  span.Trunk = !op.Valid;
  if (!span.Trunk)
  {
    RootWidth = op.Width;
  }
  else
  {
    RootWidth = B->RootWidth > 0.0 ? B->RootWidth : B->Widths.front();
    RootWidth = std::max(RootWidth, 1e-4 * Scale);
  }

  Out.BranchRootWidth[b] = RootWidth;
  if (!span.Trunk)
  {
    Out.BranchOpening[b] = op.Ids;
  }
  FindStartJoint(op, span);
  TransportFrames(op, span.Trunk);
  PlaceKnuckles(b, span);
  PlaceStations(span.Trunk);
  const dvec3 apex = PlaceApex(op, span.Trunk);
  if (!EmitRings(b, op, span, apex, error))
  {
    return false;
  }
  CoverBones();
  HandOutOpenings();
  if (Out.Triangles.size() - PublishedTriangles >= 16384)
  {
    PublishedTriangles = Out.Triangles.size();
    Checker.Publish(PublishedTriangles);
  }
  return true;
}

double Wrapper::AttachArc(int child, int b, double start) const
{
  const ChildAttach& attach = Attaches[static_cast<std::size_t>(child)];
  return attach.OnBranch == b ? attach.Arc : start;
}

double Wrapper::NominalWidth(int child) const
{
  const SkeletonBranch& cb = Skel.Branches[child];
  const double nominal =
    Options.Widths == WidthModel::Expression1 ? cb.RootWidth : cb.Widths.front();
  return std::max(nominal, 1e-4 * Scale);
}

// 1. Where the branch starts: the trunk at its root joint; a child at its first joint
//    outside the parent (joints inside would fold the surface back through the parent).
void Wrapper::FindStartJoint(const Opening& op, BranchSpan& span)
{
  StartJoint = 0;
  span.OpenArc = 0.0;
  span.ClearArc = 0.0;
  if (!span.Trunk)
  {
    // Joints up to the point of the branch closest to its hole stay inside too (a knuckle
    // moved along the parent puts the hole ahead of the branch's own root).
    double openArc = 0.0;
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j + 1 < NumJoints; ++j)
    {
      const dvec3 d = B->Joints[j + 1] - B->Joints[j];
      const double l2 = glm::dot(d, d);
      const double t =
        l2 > 0.0 ? std::min(1.0, std::max(0.0, glm::dot(op.Centre - B->Joints[j], d) / l2)) : 0.0;
      const double dist = glm::distance(B->Joints[j] + t * d, op.Centre);
      if (dist < best)
      {
        best = dist;
        openArc = Arc[j] + t * (Arc[j + 1] - Arc[j]);
      }
    }
    StartJoint = NumJoints - 1;
    for (int j = 0; j < NumJoints; ++j)
    {
      if (Arc[j] > openArc && Clear(B->Joints[j], JointT[j], RootWidth))
      {
        StartJoint = j;
        break;
      }
    }
    // Where along the bone before the start joint the branch first clears the parent: its
    // own knuckles may start there (not at the start joint, or grandchildren pile up).
    double clearArc = Arc[StartJoint];
    if (StartJoint > 0 && Clear(B->Joints[StartJoint], JointT[StartJoint], RootWidth))
    {
      double a0 = std::max(openArc, Arc[StartJoint - 1]), a1 = Arc[StartJoint];
      const dvec3 t = B->Joints[StartJoint] - B->Joints[StartJoint - 1];
      const double tl = glm::length(t);
      if (tl > 0.0 && a1 > a0)
      {
        for (int it = 0; it < 12; ++it)
        {
          const double m = 0.5 * (a0 + a1);
          (Clear(PointAt(m), t / tl, WidthAt(m)) ? a1 : a0) = m;
        }
        clearArc = a1;
      }
    }
    span.OpenArc = openArc;
    span.ClearArc = clearArc;
  }
  span.Start = Arc[StartJoint];
}

// 2. Joint frames by parallel transport from the start.
void Wrapper::TransportFrames(const Opening& op, bool trunk)
{
  JointF.resize(NumJoints);
  if (trunk)
  {
    JointF[StartJoint] = MakeFrame(JointT[StartJoint], AnyPerpendicular(JointT[StartJoint]));
  }
  else
  {
    // u along an opening edge (slot 0 -> 1 runs along -u), so the rings line up untwisted.
    const dvec3 t = JointT[StartJoint];
    const dvec3 e0 = Out.Points[op.Ids[1]] - Out.Points[op.Ids[0]];
    const dvec3 e1 = Out.Points[op.Ids[2]] - Out.Points[op.Ids[1]];
    const dvec3 p0 = ProjectPerpendicular(e0, t);
    if (glm::length(p0) > 0.1 * glm::length(e0))
    {
      JointF[StartJoint] = MakeFrame(t, -p0);
    }
    else
    {
      // slot 1 -> 2 runs along -v, and u = v x t
      JointF[StartJoint] = MakeFrame(t, glm::cross(-ProjectPerpendicular(e1, t), t));
    }
  }
  for (int j = StartJoint + 1; j < NumJoints; ++j)
  {
    JointF[j] = TransportFrame(JointF[j - 1], JointT[j]);
  }
}

// 3. Knuckles for the children, in attach order. A child shares the previous knuckle
//    when its interval overlaps it and a free side faces it; otherwise it gets its own,
//    moved forward past the occupied interval, so knuckle intervals never overlap.
//    A crowded branch (tens of twigs on a short limb) cannot hold full-width knuckles:
//    they would be pushed parent widths away from their twigs, or past the tip, and the
//    twigs' joints would then all lie behind their holes. So the knuckles (and with them
//    the children) are narrowed until every child sits within about a parent width of
//    its attach point.
void Wrapper::PlaceKnuckles(int b, BranchSpan& span)
{
  const bool trunk = span.Trunk;
  // Knuckles start a little past the root ring, or for a child past its hole and where its
  // rings clear the parent (not at its first clear joint: siblings would pile up there).
  const double lo = trunk
    ? span.Start + 0.25 * WidthAt(span.Start)
    : std::max(span.OpenArc + 0.5 * RootWidth, std::min(span.ClearArc, Length));
  span.KnuckleFrom = lo;
  // Crowded when the knuckles need more than the branch has from `lo` to half a width
  // past its tip (a simplified branch ends at its last child); children piled up at `lo`
  // alone do not narrow anything.
  double fit = 1.0;
  KnuckleTally tally = PlaceKnucklesAt(b, span, fit);
  const double supply = std::max(Length - lo, 0.0) + 0.5 * WidthAt(Length);
  for (int pass = 0; pass < 4 && tally.Used > 1.05 * supply && fit > MinKnuckleFit; ++pass)
  {
    fit = std::max(MinKnuckleFit, fit * supply / tally.Used);
    tally = PlaceKnucklesAt(b, span, fit);
  }
  if (!trunk)
  {
    // Children attached where this branch still runs inside its parent (before `lo`): their
    // knuckles wait until it clears, away from their own roots (see "Known limit").
    for (int c : B->Children)
    {
      Out.BranchDisplaced[c] = AttachArc(c, b, span.Start) < lo ? 1 : 0;
    }
  }
  Extended += tally.Extended;
  Shifted += tally.Shifted;
  Shared += tally.Shared;
  End = std::max(End, Length);
  KnuckleEnd.resize(Knuckles.size());
  KnuckleFloor.resize(Knuckles.size());
  for (std::size_t k = Knuckles.size(); k-- > 0;)
  {
    KnuckleEnd[k] = Knuckles[k].End;
    KnuckleFloor[k] =
      std::max(Knuckles[k].Nominal, k + 1 < Knuckles.size() ? KnuckleFloor[k + 1] : 0.0);
    if (!trunk)
    {
      KnuckleFloor[k] = std::min(KnuckleFloor[k], RootWidth); // never wider than the hole
    }
  }
}

/// The knuckles of every child at one fit (1: full width), from scratch.
KnuckleTally Wrapper::PlaceKnucklesAt(int b, const BranchSpan& span, double fit)
{
  Knuckles.clear();
  ChildSlot.clear();
  End = Length;
  KnuckleTally tally;
  for (int c : B->Children)
  {
    KnuckleRequest child;
    child.Child = c;
    child.Attach = AttachArc(c, b, span.Start);
    child.ParentWidth = WidthAt(std::max(child.Attach, span.KnuckleFrom));
    child.Nominal = NominalWidth(c);
    child.Length = std::max(fit * child.Nominal, 0.1 * child.ParentWidth);
    child.Gap = 0.1 * fit * child.ParentWidth;
    int face = -1;
    if (!Knuckles.empty() && child.Attach - 0.5 * child.Length < Knuckles.back().End + child.Gap)
    {
      face = ShareKnuckle(child);
    }
    if (face >= 0)
    {
      ++tally.Shared;
    }
    else
    {
      face = AddKnuckle(child, span.KnuckleFrom, tally);
    }
    ChildSlot.emplace_back(static_cast<int>(Knuckles.size()) - 1, face);
  }
  return tally;
}

/// The free side of the last knuckle that best faces `child`, taken; -1 if none does.
int Wrapper::ShareKnuckle(const KnuckleRequest& child)
{
  Knuckle& k = Knuckles.back();
  const dvec3 d = ChildDirection(child.Child, k.F.T, child.ParentWidth);
  std::array<std::pair<double, int>, 4> order;
  for (int i = 0; i < 4; ++i)
  {
    order[i] = { -glm::dot(d, SideNormal(k.F, i)), i };
  }
  std::sort(order.begin(), order.end());
  const bool any = glm::length(d) == 0.0;
  for (const auto& o : order)
  {
    // a side well turned away would leave the child no joint that clears the hole
    if (k.FaceChild[o.second] < 0 && (any || -o.first > MinShareFacing))
    {
      k.FaceChild[o.second] = child.Child;
      k.Nominal = std::max(k.Nominal, child.Nominal);
      return o.second;
    }
  }
  return -1;
}

/// A new knuckle for `child`, past the previous one and not before `from`; its side facing
/// the child, taken.
int Wrapper::AddKnuckle(const KnuckleRequest& child, double from, KnuckleTally& tally)
{
  const double len = child.Length;
  const double pw = child.ParentWidth;
  double s0 = std::max(child.Attach - 0.5 * len, from);
  if (!Knuckles.empty() && s0 < Knuckles.back().End + child.Gap)
  {
    s0 = Knuckles.back().End + child.Gap;
    ++tally.Shifted;
  }
  double s1 = s0 + len;
  // A simplified branch ends at its last child: that knuckle, centred on the tip, may
  // reach half its length past it (by design, no warning); the tip then moves on to
  // leave room for the apex.
  const double hi = Length + 0.5 * len;
  if (s1 > hi)
  {
    if (hi - s0 >= 0.5 * len)
    {
      s1 = hi; // narrower knuckle: the child is narrowed to the hole below
    }
    else
    {
      // No room left (knuckles pushed forward by crowding): the branch continues
      // straight past its tip.
      ++tally.Extended;
    }
  }
  if (s1 > Length - 0.25 * pw)
  {
    End = std::max(End, s1 + 0.25 * pw); // room for the apex
  }
  tally.Used += len + child.Gap;
  Knuckle k;
  k.Start = s0;
  k.End = s1;
  k.Centre = 0.5 * (s0 + s1);
  k.C = PointAt(k.Centre);
  k.F = FrameAt(k.Centre, TangentAt(k.Centre));
  k.Nominal = child.Nominal;
  const dvec3 d = ChildDirection(child.Child, k.F.T, pw);
  int face = 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i)
  {
    const double dot = glm::dot(d, SideNormal(k.F, i));
    if (dot > best)
    {
      best = dot;
      face = i;
    }
  }
  k.FaceChild[face] = child.Child;
  Knuckles.push_back(k);
  return face;
}

// 4. Stations: the knuckle rings, and the joint rings not inside (or right next to) a
//    knuckle nor a sliver away from the previous ring.
void Wrapper::PlaceStations(bool trunk)
{
  Stations.clear();
  std::size_t kn = 0;
  double lastArc = -std::numeric_limits<double>::infinity();
  auto addKnuckleRings = [&]()
  {
    Stations.push_back({ Knuckles[kn].Start, StationKind::Knuckle0, static_cast<int>(kn) });
    Stations.push_back({ Knuckles[kn].End, StationKind::Knuckle1, static_cast<int>(kn) });
  };
  // The tip is the apex; a round (measured) branch keeps its tip ring, so it ends as flat as
  // its last cylinder, and the apex caps it just past (see PlaceApex).
  const int lastJoint = NumJoints == 1 ? (trunk ? 0 : -1)
    : Options.RoundSections            ? NumJoints - 1
                                       : NumJoints - 2;
  for (int j = StartJoint; j <= lastJoint; ++j)
  {
    const double s = Arc[j];
    const double eps = 0.05 * WidthAt(s);
    while (kn < Knuckles.size() && Knuckles[kn].End + eps < s)
    {
      addKnuckleRings();
      lastArc = Knuckles[kn].End;
      ++kn;
    }
    const bool base = trunk && j == 0;
    if (!base)
    {
      if (kn < Knuckles.size() && Knuckles[kn].Start - eps <= s)
      {
        continue; // the knuckle rings replace it
      }
      if (s - lastArc < 0.4 * eps)
      {
        continue;
      }
    }
    Stations.push_back({ s, StationKind::Joint, j });
    lastArc = s;
  }
  for (; kn < Knuckles.size(); ++kn)
  {
    addKnuckleRings();
  }
}

dvec3 Wrapper::StationCentre(const Station& st, dvec3& t) const
{
  if (st.Kind == StationKind::Joint)
  {
    t = JointT[st.Index];
    return B->Joints[st.Index];
  }
  const Knuckle& k = Knuckles[st.Index];
  t = k.F.T;
  return k.C + (st.Kind == StationKind::Knuckle0 ? -0.5 : 0.5) * (k.End - k.Start) * k.F.T;
}

// 5. The apex, and the last joint ring dropped when it sits on the apex. A round branch's
//    cap rises a quarter of its end width past the tip.
dvec3 Wrapper::PlaceApex(const Opening& op, bool trunk)
{
  dvec3 apex = PointAt(End);
  if (Options.RoundSections && NumJoints > 1)
  {
    apex += 0.25 * WidthAt(End) * TangentAt(End);
  }
  while (!Stations.empty() && Stations.back().Kind == StationKind::Joint &&
    !(trunk && Stations.back().Index == 0))
  {
    dvec3 t;
    const dvec3 c = StationCentre(Stations.back(), t);
    if (glm::dot(apex - c, t) >= 0.1 * WidthAt(Stations.back().Arc))
    {
      break;
    }
    Stations.pop_back();
  }
  dvec3 t = op.Normal;
  dvec3 c = op.Centre;
  double w = RootWidth;
  if (!Stations.empty())
  {
    c = StationCentre(Stations.back(), t);
    w = 0.5 * WidthAt(Stations.back().Arc);
  }
  // Over a bare hole the apex must also clear the collar below it.
  const double need = Stations.empty() ? 2.0 * ClearHeight * RootWidth : 0.1 * w;
  if (glm::dot(apex - c, t) < need)
  {
    apex = c + w * t;
    ++ApexPushed;
  }
  return apex;
}

/// Two quads per side between rings `a` and `r`, but for the sides left `open` (holes).
bool Wrapper::JoinRings(const Ring& a,
  const Ring& r,
  const std::array<bool, 4>& open,
  int branch,
  std::string& error)
{
  for (int i = 0; i < 4; ++i)
  {
    if (open[i])
    {
      continue;
    }
    const int i1 = (i + 1) & 3;
    if (!AddTriangle(a[i], a[i1], r[i1], branch, error) ||
      !AddTriangle(a[i], r[i1], r[i], branch, error))
    {
      return false;
    }
  }
  return true;
}

/// Ring `a` (about ca) turned so that its slot i meets slot i of r (about cr) with the least
/// twist, seen along t.
Ring Wrapper::AlignRing(const Ring& a,
  const dvec3& ca,
  const Ring& r,
  const dvec3& cr,
  const dvec3& t) const
{
  int bestShift = 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int shift = 0; shift < 4; ++shift)
  {
    double sum = 0.0;
    for (int i = 0; i < 4; ++i)
    {
      const dvec3 po = ProjectPerpendicular(Out.Points[a[(i + shift) & 3]] - ca, t);
      const double l = glm::length(po);
      sum += l > 0.0 ? glm::dot(po / l, glm::normalize(Out.Points[r[i]] - cr)) : 0.0;
    }
    if (sum > best)
    {
      best = sum;
      bestShift = shift;
    }
  }
  Ring out;
  for (int i = 0; i < 4; ++i)
  {
    out[i] = a[(i + bestShift) & 3];
  }
  return out;
}

/// A station's ring: its centre (returned), frame and width.
dvec3 Wrapper::RingCentre(const Station& st, Frame& f, double& w) const
{
  dvec3 t;
  const dvec3 c = StationCentre(st, t);
  f = st.Kind == StationKind::Joint ? JointF[st.Index] : Knuckles[st.Index].F;
  w = WidthAt(st.Arc);
  return c;
}

// The collar: a ring just in front of the hole, inside the prism the hole sweeps along its
// normal, unless the first ring (or the bare apex) already lies in that prism. The first
// segment then cannot reach the parent's surface beside the hole, and the next ring clears
// the hole's plane (Clear), so neither can the second.
bool Wrapper::AddCollar(int b,
  const Opening& op,
  double openArc,
  const dvec3& apex,
  Ring& prev,
  dvec3& prevCentre,
  std::string& error)
{
  const double inset = 0.02 * RootWidth;
  auto inPrism = [&](const dvec3& p)
  {
    if (glm::dot(p - op.Centre, op.Normal) < 0.5 * ClearHeight * RootWidth)
    {
      return false;
    }
    for (int i = 0; i < 4; ++i)
    {
      const dvec3& a = Out.Points[op.Ids[i]];
      const dvec3 e = Out.Points[op.Ids[(i + 1) & 3]] - a;
      if (glm::dot(glm::cross(e, p - a), op.Normal) < inset * glm::length(e))
      {
        return false;
      }
    }
    return true;
  };
  bool contained = true;
  double wNext = RootWidth;
  if (Stations.empty())
  {
    contained = inPrism(apex);
  }
  else
  {
    Frame f;
    const dvec3 c = RingCentre(Stations.front(), f, wNext);
    for (int i = 0; i < 4 && contained; ++i)
    {
      contained = inPrism(c + 0.5 * wNext * (SlotU[i] * f.U + SlotV[i] * f.V));
    }
  }
  if (contained)
  {
    return true;
  }
  // Narrower than the hole and the next ring, so it sits inside the prism and the
  // segment after it does not flare over the parent.
  const double w = 0.9 * std::min(RootWidth, wNext);
  const dvec3 c = op.Centre + ClearHeight * RootWidth * op.Normal;
  const Frame f = MakeFrame(op.Normal, Out.Points[op.Ids[0]] - Out.Points[op.Ids[1]]);
  Inf.clear();
  Inf.push_back({ B->FirstBone, 1.0 });
  const Ring r = AddRing(c, f, w, -1, openArc, Inf);
  OwnRings.push_back({ openArc, r[0], 4, 0 });
  const std::array<bool, 4> closed{ { false, false, false, false } };
  if (!JoinRings(AlignRing(op.Ids, op.Centre, r, c, op.Normal), r, closed, b, error))
  {
    return false;
  }
  prev = r;
  prevCentre = c;
  ++Collars;
  return true;
}

// 6. Vertices and triangles: the collar, a ring per station joined to the one before (the
//    hole for a child), and the apex closing the last.
bool Wrapper::EmitRings(int b,
  const Opening& op,
  const BranchSpan& span,
  const dvec3& apex,
  std::string& error)
{
  const bool trunk = span.Trunk;
  OwnRings.clear();
  Ring prev = op.Ids;
  dvec3 prevCentre = op.Centre;
  bool havePrev = !trunk;
  std::array<bool, 4> open{ { false, false, false, false } };
  if (!trunk && !AddCollar(b, op, span.OpenArc, apex, prev, prevCentre, error))
  {
    return false;
  }
  bool first = true;
  for (const Station& st : Stations)
  {
    Ring r;
    open.fill(false);
    Frame f;
    double w;
    const dvec3 c = RingCentre(st, f, w);
    if (st.Kind == StationKind::Joint)
    {
      JointInfluences(st.Index, Inf);
      r = AddRing(c, f, w, st.Index, st.Arc, Inf);
      OwnRings.push_back({ st.Arc, r[0], 4, 0 });
    }
    else
    {
      Knuckle& k = Knuckles[st.Index];
      KnuckleInfluences(k, Inf);
      r = AddRing(c, f, w, -1, st.Arc, Inf);
      OwnRings.push_back({ st.Arc, r[0], 4, 2 }); // room for two children's bones
      if (st.Kind == StationKind::Knuckle0)
      {
        k.Ring0 = r;
        k.W0 = w;
      }
      else
      {
        k.Ring1 = r;
        k.W1 = w;
        for (int i = 0; i < 4; ++i)
        {
          open[i] = k.FaceChild[i] >= 0;
        }
      }
    }
    if (first && !trunk)
    {
      prev = AlignRing(prev, prevCentre, r, c, f.T);
    }
    if (havePrev && !JoinRings(prev, r, open, b, error))
    {
      return false;
    }
    if (trunk && first)
    {
      Out.BaseRing.insert(Out.BaseRing.end(), r.begin(), r.end());
    }
    prev = r;
    havePrev = true;
    first = false;
  }
  Inf.clear();
  Inf.push_back({ B->FirstBone + B->NumBones - 1, 1.0 });
  const int tip = AddVertex(apex, -1, 0.5, End, Inf);
  OwnRings.push_back({ End, tip, 1, 0 });
  for (int i = 0; i < 4; ++i)
  {
    if (!AddTriangle(prev[i], prev[(i + 1) & 3], tip, b, error))
    {
      return false;
    }
  }
  return true;
}

// 7. Hand each child its hole.
void Wrapper::HandOutOpenings()
{
  for (std::size_t ci = 0; ci < B->Children.size(); ++ci)
  {
    const int c = B->Children[ci];
    const Knuckle& k = Knuckles[ChildSlot[ci].first];
    const int f = ChildSlot[ci].second;
    const int f1 = (f + 1) & 3;
    Opening& o = Openings[c];
    o.Valid = true;
    o.Ids = { { k.Ring0[f], k.Ring0[f1], k.Ring1[f1], k.Ring1[f] } };
    o.Centre = 0.25 *
      (Out.Points[o.Ids[0]] + Out.Points[o.Ids[1]] + Out.Points[o.Ids[2]] + Out.Points[o.Ids[3]]);
    o.Normal = SideNormal(k.F, f);
    o.AxisPoint = k.C;
    o.AxisTangent = k.F.T;
    o.ParentHalfWidth = 0.5 * std::max(k.W0, k.W1);
    const double nominal = NominalWidth(c);
    o.Width = std::min({ nominal, k.End - k.Start, k.W0, k.W1 });
    if (o.Width < nominal * (1.0 - 1e-9))
    {
      ++NarrowedChildren;
    }
    const int firstBone = Skel.Branches[c].FirstBone;
    for (int id : o.Ids)
    {
      AddInfluence(id, firstBone, 1.0);
    }
  }
}

/// The skeleton's branches have joints, widths and bones, are ordered after their parents,
/// and span some size (Scale); `joints` and `trunks` count them.
bool Wrapper::CheckSkeleton(std::size_t& joints, std::size_t& trunks, std::string& error)
{
  const std::size_t nb = Skel.Branches.size();
  dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  joints = 0;
  double widest = 0.0;
  for (const SkeletonBranch& br : Skel.Branches)
  {
    if (br.Joints.empty() || br.Joints.size() != br.Widths.size() || br.NumBones < 1)
    {
      error = "branch '" + br.Name + "' has no joints, no bones or a width count mismatch";
      return false;
    }
    for (const dvec3& p : br.Joints)
    {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    for (double w : br.Widths)
    {
      widest = std::max(widest, w);
    }
    joints += br.Joints.size();
  }
  // The tree's own size, never an absolute floor: a 1e-30 tree must not get 1e-13 rings. A
  // one-joint trunk still has its width; a tree of one point and no width has no surface.
  Scale = std::max(glm::distance(lo, hi), widest);
  if (!(Scale > 0.0))
  {
    error = "branch '" + Skel.Branches[0].Name +
      "': every joint of the tree is at one point and every width is zero: no surface to wrap";
    return false;
  }
  if (Skel.Branches[0].Parent != -1)
  {
    error = "the first branch must be a trunk";
    return false;
  }
  trunks = 1; // each starts a tree of its own, with its own open base
  for (std::size_t b = 1; b < nb; ++b)
  {
    trunks += Skel.Branches[b].Parent < 0 ? 1 : 0;
    if (Skel.Branches[b].Parent >= static_cast<int>(b))
    {
      error = "branch '" + Skel.Branches[b].Name + "' is not ordered after its parent";
      return false;
    }
  }
  return true;
}

/// Upper bounds (so the arrays never move while the checker reads them): per branch at most
/// one ring per joint, two per child (a knuckle) and a collar, four vertices each, eight
/// triangles joining each ring to the previous one, and an apex with its four triangles.
void Wrapper::ReserveOutput(std::size_t joints)
{
  const std::size_t nb = Skel.Branches.size();
  const std::size_t rings = joints + 3 * nb;
  const std::size_t nv = 4 * rings + nb;
  const std::size_t nf = 8 * rings + 4 * nb;
  Out.Points.reserve(nv);
  Out.TextureCoords.reserve(nv);
  Out.PointBranch.reserve(nv);
  Out.PointJoint.reserve(nv);
  Out.PointInfluenceBones.reserve(nv);
  Halves.reserve(nv);
  Out.Triangles.reserve(nf);
  Out.TriangleBranch.reserve(nf);
  Openings.assign(nb, Opening());
  Out.BranchOpening.assign(nb, { { -1, -1, -1, -1 } });
  Out.BranchRootWidth.assign(nb, 0.0);
  Out.BranchDisplaced.assign(nb, 0);
  // OpenMesh's arrays, sized like a closed 4-sided tube of this many rings (edges = 3 per face
  // / 2); reserve only allocates, untouched pages cost nothing.
  Checker.Mesh.reserve(nv, nv + nf, nf);
}

void Wrapper::AddWarnings()
{
  if (Extended > 0)
  {
    Out.Warnings.push_back(std::to_string(Extended) +
      " knuckle(s) did not fit inside their branch; those branches continue straight past "
      "their tip to hold them");
  }
  if (NarrowedChildren > 0)
  {
    Out.Warnings.push_back(std::to_string(NarrowedChildren) +
      " child branch(es) were narrowed to the hole in their parent's knuckle");
  }
  if (Out.DisplacedBranches > 0)
  {
    Out.Warnings.push_back(std::to_string(Out.DisplacedBranches) +
      " child branch(es) attach where their parent still runs inside its own parent; their "
      "knuckles sit where the parent emerges, away from their bones (BranchDisplaced)");
  }
}

bool Wrapper::Run(std::string& error)
{
  const std::size_t nb = Skel.Branches.size();
  if (nb == 0)
  {
    error = "empty skeleton";
    return false;
  }
  std::size_t joints = 0, trunks = 0;
  if (!CheckSkeleton(joints, trunks, error))
  {
    return false;
  }
  ReserveOutput(joints);
  const int threads = static_cast<int>(ResolveThreadCount(Options.NumberOfThreads));
  Checker.Start(Out.Triangles, threads > 1 && nb > 64);

  // Progress per branch (0.9 when all are wrapped), then the manifold check's end.
  const WorkRange work(Options.Control);
  const WorkRange branches = work.Part(0.0, 0.9);
  bool ok = ReportOrStop(work, 0.0, "wrapper", error);
  for (std::size_t b = 0; b < nb && ok; ++b)
  {
    ok = WrapBranch(static_cast<int>(b), error) && Checker.Failure() < 0;
    if (ok && !branches.Step(b + 1, nb, 16))
    {
      error = std::string("wrapper: ") + WorkAbortedMessage;
      ok = false;
    }
  }
  if (ok)
  {
    std::sort(Overfull.begin(), Overfull.end());
    Out.OverfullVertices =
      static_cast<std::size_t>(std::unique(Overfull.begin(), Overfull.end()) - Overfull.begin());
    Out.DisplacedBranches = static_cast<std::size_t>(
      std::count(Out.BranchDisplaced.begin(), Out.BranchDisplaced.end(), 1));
    AddWarnings();
  }
  Checker.Stop();
  if (ok)
  {
    Checker.CheckUpTo(Out.Triangles.size());
  }
  if (Checker.Failure() >= 0)
  {
    // add_face refused a face (a non-manifold addition): name the branch that made it.
    const int branch = Out.TriangleBranch[static_cast<std::size_t>(Checker.Failure())];
    error = "internal error: non-manifold triangle while wrapping branch '" +
      Skel.Branches[branch].Name + "' (index " + std::to_string(branch) + ")";
    return false;
  }
  if (!ok)
  {
    return false;
  }

  // The halfedge structure says whether the surface closed up: only each trunk's base ring
  // may stay open (halfedges without a face are boundary).
  const std::size_t boundary = Checker.BoundaryHalfedges();
  if (boundary != 4 * trunks)
  {
    error = "internal error: the wrapped mesh has " + std::to_string(boundary) +
      " boundary edges, expected the 4 of " +
      (trunks == 1 ? std::string("the base ring")
                   : "each of the " + std::to_string(trunks) + " base rings");
    return false;
  }
  return ReportOrStop(work, 1.0, "wrapper", error);
}

} // namespace

double Expression1Width(double x, double rootWidth)
{
  x = std::min(1.0, std::max(0.0, x));
  return ((1.0 / (3.0 * x + 1.0)) - 0.25) / 0.75 * rootWidth;
}

namespace
{
/// Per triangle its branch's level and its area, once the manifold checker's halfedge mesh is
/// freed rather than beside it (the wrap's peak memory, issue 19). The points do not move once
/// placed, so the areas are those of the triangles as they were made.
void AddTriangleLevelsAndAreas(const Skeleton& skeleton, int threads, WrappedMesh& mesh)
{
  const std::size_t nf = mesh.Triangles.size();
  mesh.TriangleLevel.resize_uninitialized(nf);
  mesh.TriangleArea.resize_uninitialized(nf);
  ParallelChunks(nf,
    PartCount(nf, threads, 1 << 16),
    [&](std::size_t begin, std::size_t end, std::size_t)
    {
      for (std::size_t f = begin; f < end; ++f)
      {
        const auto& t = mesh.Triangles[f];
        mesh.TriangleLevel[f] =
          skeleton.Branches[static_cast<std::size_t>(mesh.TriangleBranch[f])].Level;
        const dvec3& p0 = mesh.Points[static_cast<std::size_t>(t[0])];
        mesh.TriangleArea[f] = 0.5 *
          glm::length(glm::cross(mesh.Points[static_cast<std::size_t>(t[1])] - p0,
            mesh.Points[static_cast<std::size_t>(t[2])] - p0));
      }
    });
}

/// The weights in halves as the float weights WrappedMesh holds; `halves` is freed.
void ExpandInfluenceWeights(InfluenceHalves halves, WrappedMesh& mesh)
{
  mesh.PointInfluenceWeights.resize_uninitialized(halves.size());
  for (std::size_t v = 0; v < halves.size(); ++v)
  {
    for (int k = 0; k < MaxPointInfluences; ++k)
    {
      mesh.PointInfluenceWeights[v][k] = 0.5f * static_cast<float>(halves[v][k]);
    }
  }
}

bool WrapAndFinish(const Skeleton& skeleton,
  std::vector<ChildAttach> attaches,
  const BranchWrapperOptions& options,
  WrappedMesh& mesh,
  std::string& error)
{
  bool ok = false;
  InfluenceHalves halves;
  {
    Wrapper w(skeleton, std::move(attaches), options, mesh);
    ok = w.Run(error);
    halves = w.TakeInfluenceHalves();
  }
  if (!ok)
  {
    mesh = WrappedMesh();
    return false;
  }
  ExpandInfluenceWeights(std::move(halves), mesh);
  AddTriangleLevelsAndAreas(skeleton, options.NumberOfThreads, mesh);
  return true;
}

/// The branches of a skeleton of round sections as square ones: the ring's corners go on the
/// measured circle, so its side is the diameter / sqrt 2. Only what the wrapper reads (the
/// branches) is copied.
Skeleton SquareSections(const Skeleton& skeleton)
{
  Skeleton squares;
  squares.Branches = skeleton.Branches;
  squares.NumLevels = skeleton.NumLevels;
  squares.NumTrees = skeleton.NumTrees;
  const double side = 1.0 / std::sqrt(2.0);
  for (SkeletonBranch& b : squares.Branches)
  {
    for (double& width : b.Widths)
    {
      width *= side;
    }
    b.RootWidth *= side;
    b.MinWidth *= side;
    b.MaxWidth *= side;
  }
  return squares;
}

bool Wrap(const Skeleton& skeleton,
  std::vector<ChildAttach> attaches,
  const BranchWrapperOptions& options,
  WrappedMesh& mesh,
  std::string& error)
{
  mesh = WrappedMesh();
  if (!options.RoundSections)
  {
    return WrapAndFinish(skeleton, std::move(attaches), options, mesh, error);
  }
  return WrapAndFinish(SquareSections(skeleton), std::move(attaches), options, mesh, error);
}
} // namespace

bool WrapSkeleton(const Skeleton& skeleton,
  const BranchWrapperOptions& options,
  WrappedMesh& mesh,
  std::string& error)
{
  return Wrap(skeleton, ChildAttaches(skeleton), options, mesh, error);
}

bool WrapSkeletonFreeingBones(Skeleton& skeleton,
  const BranchWrapperOptions& options,
  WrappedMesh& mesh,
  std::string& error)
{
  std::vector<ChildAttach> attaches = ChildAttaches(skeleton);
  std::vector<Bone>().swap(skeleton.Bones);
  return Wrap(skeleton, std::move(attaches), options, mesh, error);
}

} // namespace treeremodel
