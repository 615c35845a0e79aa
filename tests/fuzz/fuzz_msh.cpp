// libFuzzer target: a small .msh file through the whole reading path the commands use
// (parse_msh + to_document + check_validity), then what the commands do with a valid mesh
// (quality, chords, writing it in both formats).
//
// Any input must give a document or one of the project's errors (not an internal one). Beyond
// crashes and sanitizer reports, the target checks one property: what quadlasso writes it reads
// back, and writing that again gives the same bytes (the log's fingerprints rely on it). In msh
// 2.2 the nodes' classification is not stored but derived from the elements when the file is
// read, so there the property starts from the second write: a document read from a 4.1 file may
// classify nodes in a way its elements do not show (see docs/RELIABILITY.md).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_support.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/dual/chords.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"

using namespace quadlasso;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Small meshes only: large inputs only make each execution slower, not the coverage better.
  if (size > 1 << 16) return -1;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MshDocument doc;
  if (!fuzz::refused_or_done([&] { doc = to_document(parse_msh(text, "fuzz.msh"), "fuzz.msh"); })) return 0;
  const ValidityReport r = check_validity(doc.mesh, doc.build_problems);
  (void)r.to_text();
  (void)r.first_line();
  if (!r.ok()) return 0;

  (void)summarize_quality(doc.mesh);
  (void)extract_chords(doc.mesh);

  for (int version : {4, 2}) {
    std::string once;
    // The writer may refuse a document it cannot write faithfully in a format (an OutputError).
    if (!fuzz::refused_or_done([&] { once = format_document(doc, version); })) continue;
    try {
      const MshDocument back = to_document(parse_msh(once, "written.msh"), "written.msh");
      std::string twice = format_document(back, version);
      if (version == 2 && twice != once) {
        once = std::move(twice);
        twice = format_document(to_document(parse_msh(once, "written.msh"), "written.msh"), version);
      }
      if (twice != once) fuzz::bug("writing what quadlasso wrote and read back changes it");
    } catch (const Error& e) {
      fuzz::bug("quadlasso cannot read back what it wrote:", e.what());
    }
  }
  return 0;
}
