// mjcf.hpp (private) — the G1 as MuJoCo MJCF text, written from the same loaded URDF model the
// Bullet backend builds from (detail::ModelDesc), so both engines simulate one robot: masses, COMs
// and full inertia tensors, joint frames, axes, limits and armature, the collision primitives, a
// free-floating pelvis; plus the terrain geoms every world switches between (plane, gravel
// heightfield with its apron plane). docs/integration.md walks through the choices.
#pragma once

#include <string>

#include "g1sim/g1sim.hpp"
#include "g1sim/physics.hpp"
#include "model.hpp"

namespace g1sim::detail {

/// Names the writer gives the terrain geoms and the heightfield asset.
inline constexpr const char* kMjPlaneGeom = "terrain_plane";
inline constexpr const char* kMjHfieldGeom = "terrain_gravel";
inline constexpr const char* kMjApronGeom = "terrain_apron";
inline constexpr const char* kMjHfieldAsset = "gravel";

/// MJCF of the G1 over the terrain geoms. Numbers are written with 17 significant digits, so the
/// model MuJoCo compiles reproduces ModelDesc's doubles. The gravel heightfield is allocated
/// (TerrainGeometry::kGridN², 16 m square, elevation 2·gravel_amplitude) and filled at run time.
[[nodiscard]] std::string make_g1_mjcf(const ModelDesc& model, const SimConfig& cfg);

}  // namespace g1sim::detail
