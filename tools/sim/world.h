#pragma once
// The simulated world in the local ENU frame of the anchor (x east, y north, z up, metres):
// axis-aligned box buildings standing on the ground, trees as vertical cylinders (crown only;
// the trunk is too thin to matter), and optional bridge deck / pylon boxes. A 2-D uniform grid
// accelerates ray casting (GNSS line of sight, camera occlusion, sky rendering).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace skygvins::sim {

enum class ObjectKind : uint8_t { kBuilding, kTree, kStructure };

struct Box {
  Eigen::Vector3d lo, hi;       // min / max corners
  ObjectKind kind = ObjectKind::kBuilding;
  float albedo = 0.5f;          // base grey level for rendering, 0..1
  uint32_t texture_seed = 0;    // window pattern
};

struct Tree {
  Eigen::Vector2d c;            // trunk position
  double radius = 3;            // crown radius
  double z_lo = 3, z_hi = 9;    // crown vertical extent
  uint32_t texture_seed = 0;
};

struct RayHit {
  double t = 0;                 // distance along the (unit) ray
  ObjectKind kind = ObjectKind::kBuilding;
  int index = -1;               // into boxes() or trees()
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // outward surface normal at the hit
};

// A vertical rectangular facade (one side of a building box) for specular reflections.
struct Facade {
  int box = -1;
  int axis = 0;        // 0: plane x = const, 1: plane y = const
  double coord = 0;    // plane position
  int normal_sign = 1; // outward normal = sign * e_axis
  double a_lo = 0, a_hi = 0;  // extent along the other horizontal axis
  double z_lo = 0, z_hi = 0;
};

class World {
 public:
  void AddBox(const Box& b) { boxes_.push_back(b); }
  void AddTree(const Tree& t) { trees_.push_back(t); }
  // Builds the acceleration grid; call after the last Add*.
  void Finalize(double cell_m = 16.0);

  const std::vector<Box>& boxes() const { return boxes_; }
  const std::vector<Tree>& trees() const { return trees_; }
  double max_height() const { return max_z_; }

  // First hit of origin + t*dir for t in (t_min, t_max]; dir must be unit length.
  bool Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max, RayHit* hit,
            double t_min = 1e-6) const;
  bool Occluded(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max) const {
    RayHit h;
    return Cast(origin, dir, t_max, &h);
  }
  // Building facades whose plane is within max_dist of p horizontally and that face p.
  void FacadesNear(const Eigen::Vector3d& p, double max_dist, std::vector<Facade>* out) const;

  // Distant skyline (far buildings and trees beyond the modelled area), as an elevation profile
  // over azimuth, the same from everywhere in the scene: base + amp * smooth noise(az), in degrees.
  void SetSkyline(uint64_t seed, double base_deg, double amp_deg);
  double SkylineElevation(double az_rad) const;  // rad; 0 if no skyline was set
  // Direction d (unit, ENU) below the distant skyline?
  bool BelowSkyline(const Eigen::Vector3d& d) const;

  // Ray-object primitives (public for tests).
  static bool RayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Box& b, double t_max, double* t,
                     Eigen::Vector3d* n, double t_min);
  static bool RayTree(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Tree& tr, double t_max, double* t,
                      Eigen::Vector3d* n, double t_min);

 private:
  int CellIndex(int ix, int iy) const { return iy * nx_ + ix; }
  std::vector<Box> boxes_;
  std::vector<Tree> trees_;
  // Grid: per cell the object ids (boxes as id, trees as -1-id).
  double cell_ = 16, x0_ = 0, y0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<int>> cells_;
  double max_z_ = 0;
  std::vector<double> skyline_;  // elevation (rad) at 1 deg azimuth steps
  mutable std::vector<uint32_t> stamp_;  // per object "already tested" marks (Cast is single-threaded)
  mutable uint32_t stamp_now_ = 0;
};

}  // namespace skygvins::sim
