// motion/clip_check.hpp — kinematic plausibility of a reference clip, frame by frame, from the
// model's own FK: penetration of the collision primitives, the support set near the floor, the
// signed distance of the whole-body CoM to the support hull, quasi-static frames and the height of
// named load-bearing bodies. Flat floor at z = 0 (the clips' convention), z up.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

#include "motion/clip.hpp"
#include "motion/kinematics.hpp"

namespace motion {

/// Thresholds of check_clip. Defaults are the values used for the shipped clips (docs/motions.md).
struct ClipCheckParams {
  /// A collision point belongs to the support set if its height is below this [m].
  double support_band = 0.02;
  /// A frame is quasi-static ("slow") if the horizontal CoM speed is below this [m/s]; there the
  /// CoM has to lie over the support (a static equilibrium needs it inside the support polygon).
  double slow_com_speed = 0.15;
  /// The CoM counts as "outside beyond tolerance" when its signed hull distance exceeds this [m].
  double hull_tolerance = 0.02;
};

/// Convex hull of 2-D points (Andrew's monotone chain), counter-clockwise, no repeated or collinear
/// vertices. Writes 0 vertices for empty input, 1 for coincident points, 2 for collinear ones.
/// Non-finite points are ignored. Allocates only if `hull` lacks capacity.
void convex_hull_2d(const std::vector<Eigen::Vector2d>& points, std::vector<Eigen::Vector2d>& hull);

/// Signed distance of p to the convex polygon `hull` (CCW, as from convex_hull_2d):
/// > 0 outside (the Euclidean distance to the polygon), < 0 inside (minus the distance to the
/// boundary), 0 on it. Degenerate hulls: 1 vertex → |p − v|, 2 vertices → distance to the segment
/// (never negative: a point or segment has no interior); empty → +inf; NaN p → NaN.
[[nodiscard]] double signed_hull_distance(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

/// The "collision points" of the model in world for the current FK: per primitive, the points that
/// can carry it on a flat floor — box: its 8 corners; sphere: its lowest point; capsule: the lowest
/// point of each end sphere; cylinder: the lowest rim point of each end disc. `collider` (optional)
/// receives the index into Kinematics::colliders() of each point.
void collision_points_W(const Kinematics& kin, const FkResult& fk, std::vector<Eigen::Vector3d>& p_W,
                        std::vector<int>* collider = nullptr);

/// Height of the lowest surface point of the colliders of `links` (link indices) above z = 0.
/// +inf if none of the links has a collider.
[[nodiscard]] double body_height(const Kinematics& kin, const FkResult& fk, const std::vector<int>& links);

/// Per-frame figures.
struct FrameCheck {
  double lowest_z = 0.0;       ///< the lowest point of all primitives [m] (0 = touching).
  double penetration = 0.0;    ///< max(0, −lowest_z): the deepest primitive below the floor [m].
  int support_size = 0;        ///< collision points within support_band of the floor.
  double com_distance = 0.0;   ///< signed horizontal distance CoM → support hull (> 0 outside) [m].
  double com_speed = 0.0;      ///< horizontal CoM speed (central difference) [m/s].
  bool slow = false;           ///< com_speed < slow_com_speed.
  double chest_down = 0.0;     ///< −(torso x axis)·e_z: +1 chest facing the floor, −1 facing up.
  double joint_excess = 0.0;   ///< max over joints of the violation of the URDF limits [rad] (0 inside).
};

/// Summary of a clip.
struct ClipCheck {
  std::vector<FrameCheck> frames;
  double frac_outside = 0.0;          ///< frames with com_distance > 0 / all frames.
  double frac_outside_slow = 0.0;     ///< slow frames with com_distance > 0 / slow frames.
  double frac_outside_slow_tol = 0.0; ///< slow frames with com_distance > hull_tolerance / slow frames.
  int slow_frames = 0;
  double worst_distance = 0.0;        ///< max com_distance over all frames.
  double worst_distance_slow = 0.0;   ///< max com_distance over slow frames (−inf if none).
  double max_penetration = 0.0;       ///< max penetration over frames.
  double max_float = 0.0;             ///< max lowest_z over frames (the body hovering).
  double max_chest_down = -1.0;       ///< max chest_down over frames.
  double max_joint_excess = 0.0;
};

/// Runs the checks on every frame of `clip` (positions only; velocities are not needed).
/// The torso link is "torso_link" if present, else the root. @throws std::invalid_argument if the
/// clip is empty or its fps ≤ 0.
[[nodiscard]] ClipCheck check_clip(const Kinematics& kin, const MotionClip& clip, const ClipCheckParams& params = {});

/// One load-bearing body group probed at a key pose: e.g. "hands" at the push-up frame.
struct KeyPoseProbe {
  std::string clip;            ///< csv file name.
  int frame = 0;               ///< source frame.
  std::string pose;            ///< e.g. "push_up".
  std::vector<std::string> bodies;  ///< body names, see body_group_links.
};

/// Link indices of a named load-bearing body: "left_hand"/"right_hand" (*_wrist_yaw_link, the palm
/// capsule), "left_knee"/"right_knee" (*_knee_link: the knee and shin capsule), "left_foot"/
/// "right_foot" (*_ankle_roll_link: sole box and contact spheres).
/// @throws std::runtime_error for an unknown name.
[[nodiscard]] std::vector<int> body_group_links(const Kinematics& kin, const std::string& group);

/// Reads key poses: one per line "<csv> <frame> <pose> <group>...", '#' comments.
/// @throws std::runtime_error "<file>:<line>: ..." on a malformed line or if the file is missing.
[[nodiscard]] std::vector<KeyPoseProbe> load_key_poses(const std::string& path);

}  // namespace motion
