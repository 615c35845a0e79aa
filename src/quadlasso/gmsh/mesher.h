#pragma once
//! \file mesher.h
//! `.geo` to an all-quad `.msh` with Gmsh, isolated in a child process: Gmsh has crashed on
//! valid input with some options, and a crash must become an error message, not take the tool
//! down.

#include <string>
#include <vector>

#include "quadlasso/io/msh_model.h"

namespace quadlasso {

enum class MeshAlgorithm {
  frontal_quad,  //!< Gmsh 8, Frontal-Delaunay for quads: the closest thing to paving (default)
  frontal,       //!< Gmsh 6, Frontal-Delaunay, then recombined
  pack,          //!< Gmsh 9, packing of parallelograms
};

//! Parses "frontal-quad", "frontal" or "pack"; throws InputError (usage) otherwise.
MeshAlgorithm parse_mesh_algorithm(const std::string& name);
const char* to_string(MeshAlgorithm a);

struct MeshOptions {
  MeshAlgorithm algorithm = MeshAlgorithm::frontal_quad;
  double size_factor = 1.0;  //!< Gmsh's Mesh.MeshSizeFactor
};

//! How one surface got its quads.
struct SurfacePath {
  int surface = 0;
  std::string path;    //!< e.g. "frontal-quad + blossom full-quad", "frontal + blossom + all-quad subdivision"
  std::string reason;  //!< why it left the first path (Gmsh's message), empty when it did not
};

struct MeshResult {
  double seconds = 0;
  //! How all quads were obtained: "blossom full-quad", or a fallback when triangles remained or
  //! when Gmsh refused full-quad recombination on some surfaces ("per surface").
  std::string recombination;
  //! Per surface, when the surfaces took different paths (the per-surface fallback); empty otherwise.
  std::vector<SurfacePath> surfaces;
  std::vector<std::string> warnings;
};

//! Meshes `geo_path` to all quads in a child process and returns the mesh as Gmsh saved it
//! (format 4.1, with Gmsh's element-saving policy: with physical groups and Mesh.SaveAll = 0,
//! only their elements). Transfinite surfaces stay structured. When full-quad recombination
//! leaves triangles, it retries with Gmsh's all-quad subdivision. When Gmsh refuses full-quad
//! recombination on some surfaces (periodic CAD faces: cylinders, spheres, tori) or fails to mesh
//! them, it falls back to what gives all quads there — the frontal algorithm (6), blossom
//! recombination (1) and Gmsh's all-quad subdivision — for every surface (subdivision is one
//! global option in Gmsh, and frontal-quad or packing before it do not give the same mesh twice
//! for every environment); `result`
//! says which surface took which path. Throws InputError when the .geo is missing, GmshError when
//! Gmsh reports an error or crashes (naming the surface it could not give quads).
MshFile mesh_geo(const std::string& geo_path, const MeshOptions& opt, MeshResult* result = nullptr);

//! Kills the gmsh program mesh_geo is running, if any, and waits for it. Async-signal-safe: the
//! SIGINT/SIGTERM handler calls it, so that a stopped `quadlasso mesh` leaves no Gmsh running
//! (a signal sent to quadlasso alone does not reach its child) and writing into the temporary
//! folder that the handler then removes.
void stop_gmsh() noexcept;

}  // namespace quadlasso
