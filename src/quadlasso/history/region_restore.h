#pragma once
//! \file region_restore.h
//! Restoring part of a coarsening: the groups of a log (history/qlog.h) whose footprint meets a
//! region, and every later group that depends on them; nothing else. The rest of the log comes
//! back as a log of its own that restores the rest of the way exactly.
//!
//! A group's footprint is every quad it changes (removes, gives other corners) or whose corners
//! it moves, as the quad was before the group: the finer mesh it coarsened. A later group *depends* on an
//! earlier one when they touch something in common: a node either changes or that is a corner of
//! a quad or an end of a line element either changes, a quad or a line element either changes.
//! Undoing a set of groups closed under that relation, last first, leaves every node with the fan
//! of quads it had in a mesh that existed (before the undone groups touched it, or after the kept
//! ones did). Two groups may still both move corners of one quad (a smoothing's moves are
//! separate groups, node by node): undoing one and keeping the other gives that quad a shape no
//! mesh had. Such a quad must keep a scaled Jacobian of at least `min_quality`; where it would
//! not, a kept group that moved its corners after the undone one depends on it too. The result is
//! checked to be a valid mesh all the same, and a log whose groups do not restore a valid mesh is
//! refused.
//!
//! Views travel as in a full restore (qlog.h): entities back as the original had them get the
//! log's original values where the log's record of the view still holds; the rest is carried
//! over from the input (fields/transfer.h); the rest log keeps the originals of what its groups
//! still change.
//!
//! Layering: history knows nothing of regions or size fields. The caller says which quads are in
//! the region through a selector (the command line evaluates a coarsen region specification or a
//! size field with it), or gives a mask over the document's quads.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "quadlasso/history/qlog.h"
#include "quadlasso/io/msh_convert.h"

namespace quadlasso {

//! What a region restore asks a selector about: a copy of the document's mesh (its quads come
//! first, at their own indices) followed by the footprint quads of every group of the log: each
//! as it was before the group, and, when that was not the original quad (an earlier group had
//! changed it or moved its corners), the original quad of the same tag as well. Each has nodes of
//! its own at that state's positions, its file tags and surface (the copy's surfaces give normals
//! and orientation).
struct Footprints {
  QuadMesh mesh;
  std::size_t first = 0;  //!< index of the first footprint quad in `mesh`
  //! Per footprint quad (index `first + k` has entry k): its group (0-based, in log order; a group
  //! has several footprint quads), whether the group removed it, whether it is the quad as it was
  //! just before the group, and whether it is the quad as the original mesh had it (both may hold).
  std::vector<std::uint32_t> group;
  std::vector<std::uint8_t> removed, before, original;
};

//! Which quads are in the region: one flag per quad index of `f.mesh` (1: in the region); a
//! shorter vector counts as zeros. Only footprint quads choose groups: a group meets the region
//! when one of its footprint quads is flagged.
using QuadSelector = std::function<std::vector<std::uint8_t>(const Footprints& f)>;

struct RegionRestoreOptions {
  int version = 0;  //!< msh major version of the result (4 or 2); 0: see restore_region
  //! The least scaled Jacobian a quad may have where undone and kept groups moved its corners.
  double min_quality = 0.3;
  std::string mesh_name = "the mesh", log_name = "the log";  //!< for messages
};

struct RegionRestoreResult {
  std::string text;       //!< the restored file's content
  int version = 4;        //!< msh major version of `text`
  MshDocument document;   //!< the restored mesh, as read_document would read `text`
  QLog rest;              //!< the log that restores `document` the rest of the way
  std::size_t groups = 0;     //!< groups of the log in the passes the input has had
  std::size_t in_region = 0;  //!< groups whose footprint meets the region
  std::size_t undone = 0;     //!< groups undone: those, and every later group that depends on them
  std::size_t for_quality = 0;  //!< of those, groups undone to keep a quad above `min_quality`
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t values_given = 0;        //!< view entries given back from the log
  std::vector<std::string> warnings;   //!< views of the input left out of the result
};

//! Undoes the groups of `log` whose footprint has a quad the selector flags, and every later
//! group that depends on them. `doc` is the coarsened file as read, or the mesh after any pass of
//! the log. The result is written in `options.version`; 0 means the original's format when every
//! group is undone, the coarsened file's otherwise. The rest log holds the remaining groups in
//! their passes (a pass left without groups is dropped; passes and groups are renumbered), with
//! the fingerprints of the states it passes through. Throws LogError when the log does not belong
//! to `doc`, is a version 1 log, or its content does not apply; whatever the selector throws.
RegionRestoreResult restore_region(const MshDocument& doc, const QLog& log, const QuadSelector& select,
                                   const RegionRestoreOptions& options = {});

//! The same for a mask over the document's quads (one flag per quad index of `doc.mesh`): undoes
//! the groups that made the flagged quads what they are (changed them or moved their corners),
//! and every later group that depends on them.
RegionRestoreResult restore_region(const MshDocument& doc, const QLog& log, const std::vector<std::uint8_t>& quads,
                                   const RegionRestoreOptions& options = {});

}  // namespace quadlasso
