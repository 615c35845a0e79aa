// libFuzzer target: the size-field specification of `coarsen --size-field SPEC`, the part that
// does not need Gmsh: telling from the spec's form alone whether it is a .geo script, a view file
// (.pos, .msh) or a MathEval expression (size_field_kind). Everything after that (reading the
// file, parsing the expression, evaluating the field) is Gmsh's own code and is exercised by the
// integration tests, not here.
//
// The property checked: the kind is that of the extension of the spec's last path component
// (std::filesystem's rule: a leading dot does not start an extension), compared in any case.

#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "fuzz_support.h"
#include "quadlasso/gmsh/size_field.h"

using namespace quadlasso;

namespace {

// The expected kind, computed independently of std::filesystem.
SizeFieldKind reference_kind(const std::string& spec) {
  const std::size_t slash = spec.rfind('/');
  const std::string name = slash == std::string::npos ? spec : spec.substr(slash + 1);
  if (name == "." || name == "..") return SizeFieldKind::expression;
  const std::size_t dot = name.rfind('.');
  if (dot == std::string::npos || dot == 0) return SizeFieldKind::expression;
  std::string ext = name.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".geo") return SizeFieldKind::geo;
  if (ext == ".pos" || ext == ".msh") return SizeFieldKind::view;
  return SizeFieldKind::expression;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return -1;
  const std::string spec(reinterpret_cast<const char*>(data), size);
  SizeFieldKind k = SizeFieldKind::expression;
  if (!fuzz::refused_or_done([&] { k = size_field_kind(spec); })) fuzz::bug("size_field_kind threw");
  const char* name = to_string(k);
  if (std::strcmp(name, "?") == 0) fuzz::bug("size_field_kind gave a kind without a name");
  if (k != reference_kind(spec)) fuzz::bug("size_field_kind disagrees with the extension of", spec.c_str());
  return 0;
}
