#pragma once
//! \file svg.h
//! SVG pictures of quad meshes: one document, one or more panels side by side at the same scale
//! (before / after), each quad a filled `<polygon>`, boundary and surface-interface edges one
//! thick `<path>` per panel, a legend, optionally a scaled-Jacobian histogram under each panel.
//!
//! Planar surfaces in any orientation are drawn in their own plane: the nodes of a panel are
//! projected onto the plane of its first surface's normal (the live surface with the lowest tag),
//! in a frame that depends on that normal only (see `svg_view_frame`), with the in-plane "up"
//! axis drawn up. A 3-D mesh (a curved surface, or planar surfaces in different planes: a shell)
//! is drawn in an axonometric view instead (`svg_view_frame_3d`), its quads painted back to front
//! (by the depth of their centroids), so that the near side of a shell hides the far side.
//!
//! The output is deterministic (same meshes and options give the same bytes: coordinates in
//! pixels with two decimals at most, no time stamps) and compact (polygons grouped by fill
//! colour, no per-quad comments): a 20k-quad panel is about 1.5 MB.

#include <cstdint>
#include <string>
#include <vector>

#include "quadlasso/core/vec3.h"

namespace quadlasso {

class QuadMesh;

//! One mesh to draw.
struct SvgPanel {
  const QuadMesh* mesh = nullptr;  //!< must stay alive during render_svg; not owned
  std::string title;               //!< shown above the panel with the quad count and min SJ
  //! Optional, for SvgColor::region: per quad index (size quad_capacity()), 1 = in the region.
  //! Empty means no quad is in the region.
  std::vector<std::uint8_t> region;
};

//! What the quad fill shows.
enum class SvgColor {
  quality,  //!< signed scaled Jacobian on a colour bar; inverted quads (SJ <= 0) magenta
  surface,  //!< a pastel colour per surface entity, legend listing the surface tags
  region,   //!< region quads orange, the others light grey, the region's outline thick
};

struct SvgOptions {
  SvgColor color = SvgColor::quality;
  double width_px = 900;   //!< width of the whole picture; the height follows from the meshes
  bool histogram = false;  //!< a scaled-Jacobian bar chart under each panel (10 bins + inverted)
};

//! The 2-D drawing frame of a plane with unit normal `n`: `right` and `up` are orthonormal and
//! lie in the plane. When the normal is closest to the z axis the view is a plan view (up is the
//! projection of +y); otherwise an elevation (up is the projection of +z). The sign of `right`
//! is chosen so that its largest component is positive, so a plane is drawn the same way
//! whichever side its normal points to (a z = 0 plane with normal +z or -z: x right, y up).
struct SvgViewFrame {
  Vec3 right = Vec3::UnitX();
  Vec3 up = Vec3::UnitY();
};
SvgViewFrame svg_view_frame(const Vec3& n);
//! The frame of 3-D meshes: seen from the direction `toward` (unit, from the model to the eye;
//! +x, -y, +z by default, a view from the front right above), z drawn up. `toward` is the depth
//! axis: larger values are nearer the eye.
struct SvgViewFrame3d : SvgViewFrame {
  Vec3 toward = Vec3(0.5, -0.7, 0.5).normalized();
};
SvgViewFrame3d svg_view_frame_3d();

//! The fill colour ("#rrggbb") of a quad with signed scaled Jacobian `sj` in quality mode
//! (quantised to hundredths); the inverted colour for sj <= 0.
std::string svg_quality_color(double sj);
//! The colour of inverted quads (sj <= 0) in quality mode and in the histogram.
inline constexpr const char* svg_inverted_color = "#ff00ff";
//! Region mode: quads in the region, quads outside it, the region's outline.
inline constexpr const char* svg_region_in_color = "#ff9933";
inline constexpr const char* svg_region_out_color = "#dddddd";
inline constexpr const char* svg_region_outline_color = "#7f2704";

//! One SVG document with all panels side by side, drawn at one common scale so that equal
//! lengths look equal in every panel. Throws std::invalid_argument for an empty panel list, a
//! null mesh or a region whose size is neither 0 nor the mesh's quad capacity.
std::string render_svg(const std::vector<SvgPanel>& panels, const SvgOptions& opt);

}  // namespace quadlasso
