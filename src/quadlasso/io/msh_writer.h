#pragma once
//! \file msh_writer.h
//! Writes an MshFile as Gmsh ASCII `.msh`, format 4.1 or 2.2.

#include <functional>
#include <string>
#include <string_view>

#include "quadlasso/io/msh_model.h"

namespace quadlasso {

struct MshWriteOptions {
  int version_major = 4;  //!< 4 writes 4.1, 2 writes 2.2
};

//! The whole file as text. Coordinates are written in the shortest form that reads back to the
//! same double, so a read-write round trip is exact.
std::string format_msh(const MshFile& file, const MshWriteOptions& opt = {});

//! The same text handed to `sink` piece by piece, in order, without holding all of it (for a
//! digest of a large mesh).
void stream_msh(const MshFile& file, const std::function<void(std::string_view)>& sink, const MshWriteOptions& opt = {});

//! Writes atomically (temporary file + rename); throws OutputError.
void write_msh(const std::string& path, const MshFile& file, const MshWriteOptions& opt = {});

}  // namespace quadlasso
