#pragma once
//! \file transfer.h
//! Views (`$NodeData`, `$ElementData`, `$ElementNodeData`: solver fields stored with the mesh)
//! carried from a mesh to the mesh it became, coarsened or restored, so that a field travels
//! with its mesh.
//!
//! Each entry of a view is either kept, given or transferred:
//! - *kept*, bit for bit, where the entity is unchanged: a node with the same tag at the same
//!   coordinates (bit for bit); a quad or line element with the same tag, the same nodes and
//!   those nodes unchanged; any other element (points) with the same tag;
//! - *given*, where the caller knows the value (a restore gives back the values a log stored);
//! - otherwise *transferred* from the old mesh: a node's values are interpolated at its position,
//!   bilinearly in the old quad that contains it (of its surface, or of any surface for a node on
//!   a curve), so a field linear in x, y, z is reproduced to rounding; a quad's values are the mean
//!   of the old quads' values weighted by the area each shares with it (the exact intersection of
//!   the two convex quads), which keeps the field's integral; a line element's the mean of the old
//!   line elements of its curve weighted by the length each shares with it; element-node values
//!   are interpolated at each corner inside the old quad (or line element) the corner's side of
//!   the new element lies in.
//! Only old entities with an entry take part in a transfer (a view may cover part of a mesh); an
//! entity that nothing with values covers gets no entry.
//!
//! Order: a view whose old entries are in increasing tag order (as Gmsh writes them) lists the
//! new ones in increasing tag order; one whose entries follow the order the file lists the
//! entities in (its blocks, then tags) follows the new file's order; any other keeps the old
//! order for the entities still there, the new entries following in increasing tag order. So a
//! view in either order comes back in the original order when the mesh does.
//!
//! Layering: over core (QuadMesh) and io (the view model); the pass driver knows nothing of it.
//! The run layer carries the views of a coarsened document (run/coarsen_run.h), the history layer
//! those of a restored one.

#include <cstddef>
#include <unordered_map>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_model.h"

namespace quadlasso {

//! Values to give entities instead of transferring: tag -> the entry's values (its components;
//! for element-node data, its components for each node in turn).
using ViewValues = std::unordered_map<std::size_t, std::vector<double>>;

//! How the entries of the carried views came about (counted over every view).
struct TransferReport {
  std::size_t kept = 0, given = 0, transferred = 0;
  std::size_t extrapolated = 0;  //!< transferred nodes outside every old quad: taken at the nearest one
  std::size_t dropped = 0;       //!< entities that had an entry and got none (gone, or not covered)
};

//! The order a file lists a document's nodes and its elements in (as to_msh writes them).
struct FileOrder {
  std::vector<std::size_t> nodes, elements;
};
FileOrder file_order(const MshDocument& doc);

//! Carries `views`, given over mesh `from`, to mesh `to` (both planar per surface, as coarsening
//! needs). `given` (one map per view, or null) holds values that win over keeping and
//! transferring. `from_order` and `to_order`, when given, are the file orders of the two meshes
//! (for views that follow them). Entries whose size does not fit the view (a malformed
//! element-node entry) are dropped.
std::vector<MshView> transfer_views(const QuadMesh& from, const std::vector<MshView>& views, const QuadMesh& to,
                                    const std::vector<ViewValues>* given = nullptr, TransferReport* report = nullptr,
                                    const FileOrder* from_order = nullptr, const FileOrder* to_order = nullptr);

//! What a view lies over in a document: the coordinates of its nodes or the nodes of its
//! elements (msh_convert.h), so that writing the document checks it against the right mesh.
MshViewBasis view_basis_of(const MshDocument& doc, const MshView& view);

//! Carries the views of `doc`, which lay over `from` (listed in a file in `from_order`), onto
//! `doc.mesh` in place, with their bases; writing `doc` then writes every view.
TransferReport carry_views(const QuadMesh& from, const FileOrder& from_order, MshDocument& doc,
                           const std::vector<ViewValues>* given = nullptr);

}  // namespace quadlasso
