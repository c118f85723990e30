// SPDX-License-Identifier: MIT
#pragma once

// Printed-package textures for the object-type study (issue 11): the catalogue's plain albedo
// (one predominant colour, a glyph label) gives SIFT little to find, so Renderer::set_textured
// paints every object with a solid texture of irregular colour cells instead. Off by default:
// recordings and datasets/demo are rendered without it.

#include <Eigen/Core>

#include <cstdint>

#include "curio/session/world.h"

namespace curio::session::internal {

/// Albedo (0..1 per channel) at `local` (metres, the object's frame: origin at its base centre)
/// of object `model_id`: a 3D Voronoi texture of about 12 mm cells (Worley 1996), each cell the
/// object's predominant colour, a darker or lighter shade of it, or one of a few print colours,
/// chosen by a hash of (model, cell). Cut by a surface it gives irregular polygons whose
/// junctions SIFT detects, different on every face and every object.
Eigen::Vector3d PrintedAlbedo(const ObjectModel& m, std::uint32_t model_id, const Eigen::Vector3d& local);

}  // namespace curio::session::internal
