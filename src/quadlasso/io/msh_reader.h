#pragma once
//! \file msh_reader.h
//! Reads Gmsh `.msh` files, formats 4.1 and 2.2 (ASCII), into an MshFile.

#include <string>
#include <string_view>

#include "quadlasso/io/msh_model.h"

namespace quadlasso {

//! Reads and parses a file. Throws InputError: code input_missing when the file is missing or
//! unreadable, input_format (with the line number) when it is empty, truncated, malformed, binary
//! or of an unsupported version.
MshFile read_msh(const std::string& path);

//! Parses the text of a file; `name` is used in messages.
MshFile parse_msh(std::string_view text, const std::string& name);

}  // namespace quadlasso
