// libFuzzer target: the coarsening log (.qlog) reader, parse_log, and restoring with what it
// accepts.
//
// A log ends with the SHA-256 of its content, so almost every mutation is refused at the
// checksum. Each input is therefore tried twice: as it is (the integrity checks: empty, not a
// log, truncated, corrupt), and with its checksum line replaced by the right one (the parser
// proper: every field, count, order and reference). A log the parser accepts is then
//   - formatted and parsed again: format_log(parse_log(format_log(L))) must equal format_log(L);
//   - used to restore the fixed coarsened meshes of tests/fuzz/data (the seeds are their real
//     logs): restore_text must refuse with a LogError or give a mesh that reads back; so must
//     restore_region, with a mask (every other quad) and with a selector (every third footprint
//     quad), and the rest log it gives must format and parse.
// Any other exception, an internal error, a crash or a sanitizer report is a bug.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/history/region_restore.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"

#ifndef QUADLASSO_FUZZ_DATA_DIR
#error "QUADLASSO_FUZZ_DATA_DIR must name tests/fuzz/data"
#endif

using namespace quadlasso;

namespace {

// The coarsened meshes the seed logs undo (see tests/fuzz/README.md).
const std::vector<MshDocument>& meshes() {
  static const std::vector<MshDocument> m = [] {
    std::vector<MshDocument> v;
    for (const char* name : {"grid-lasso.msh", "grid-chord.msh", "grid-rest.msh", "grid-views.msh"})
      v.push_back(read_document(std::string(QUADLASSO_FUZZ_DATA_DIR) + "/" + name));
    return v;
  }();
  return m;
}

constexpr std::size_t kChecksumLine = 7 + 64 + 1;  // "sha256 " + 64 digits + "\n"

// The input without its checksum line, when it ends with something that looks like one.
std::string_view body_of(std::string_view text) {
  if (text.size() >= kChecksumLine && text.back() == '\n' && text.substr(text.size() - kChecksumLine, 7) == "sha256 ")
    return text.substr(0, text.size() - kChecksumLine);
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 17) return -1;
  const std::vector<MshDocument>& docs = meshes();
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // 1. As it is.
  fuzz::refused_or_done([&] { (void)parse_log(text, "fuzz.qlog"); });

  // 2. With the right checksum.
  const std::string_view body = body_of(text);
  const std::string sealed = std::string(body) + "sha256 " + sha256_hex(body) + "\n";
  QLog log;
  if (!fuzz::refused_or_done([&] { log = parse_log(sealed, "fuzz.qlog"); })) return 0;

  const std::string once = format_log(log);
  try {
    if (format_log(parse_log(once, "formatted.qlog")) != once) fuzz::bug("formatting a parsed log is not a fixed point");
  } catch (const Error& e) {
    fuzz::bug("a log quadlasso formatted does not parse:", e.what());
  }

  for (const MshDocument& doc : docs) {
    std::vector<std::uint8_t> mask(doc.mesh.quad_capacity(), 0);
    for (std::size_t i = 0; i < mask.size(); i += 2) mask[i] = 1;
    const QuadSelector every_third = [](const Footprints& f) {
      std::vector<std::uint8_t> in(f.mesh.quad_capacity(), 0);
      for (std::size_t i = f.first; i < in.size(); i += 3) in[i] = 1;
      return in;
    };
    for (int kind = 0; kind < 2; ++kind) {
      RegionRestoreResult r;
      if (!fuzz::refused_or_done([&] {
            r = kind == 0 ? restore_region(doc, log, mask) : restore_region(doc, log, every_third);
          }))
        continue;
      try {
        (void)to_document(parse_msh(r.text, "restored.msh"), "restored.msh");
        (void)parse_log(format_log(r.rest), "rest.qlog");
      } catch (const Error& e) {
        fuzz::bug("a region restore gave a mesh or a rest log that does not read back:", e.what());
      }
    }
    for (const std::optional<int> passes : {std::optional<int>(), std::optional<int>(1)}) {
      RestoreResult r;
      if (!fuzz::refused_or_done([&] { r = restore_text(doc, log, passes, 0, "fuzz.msh", "fuzz.qlog"); })) continue;
      try {
        (void)to_document(parse_msh(r.text, "restored.msh"), "restored.msh");
      } catch (const Error& e) {
        fuzz::bug("a restored mesh does not read back:", e.what());
      }
    }
  }
  return 0;
}
