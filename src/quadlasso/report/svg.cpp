#include "quadlasso/report/svg.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <stdexcept>
#include <utility>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/core/quality.h"

namespace quadlasso {

namespace {

// ------------------------------------------------------------------ layout (pixels)
constexpr double margin = 16;
constexpr double title_height = 24;
constexpr double legend_width = 130;
constexpr double histogram_gap = 14;
constexpr double histogram_height = 120;
constexpr double tall_factor = 1.25;  // a panel's drawing is at most this times its width high
constexpr double boundary_width = 1.5;
constexpr double outline_width = 2.5;
constexpr const char* boundary_color = "#111111";
constexpr const char* quad_stroke_color = "#333333";
constexpr const char* region_in_color = svg_region_in_color;
constexpr const char* region_out_color = svg_region_out_color;
constexpr const char* region_outline_color = svg_region_outline_color;

// ------------------------------------------------------------------ numbers and text

// Fixed two decimals, trailing zeros dropped ("12.5", "3"), never "-0" or "nan".
void append_num(std::string& out, double v) {
  if (!std::isfinite(v)) v = 0;
  char buf[48];
  const auto r = fmt::format_to_n(buf, sizeof buf, "{:.2f}", v);
  std::size_t n = std::min(r.size, sizeof buf);
  if (std::find(buf, buf + n, '.') != buf + n) {
    while (n > 0 && buf[n - 1] == '0') --n;
    if (n > 0 && buf[n - 1] == '.') --n;
  }
  if (n == 2 && buf[0] == '-' && buf[1] == '0') {
    buf[0] = '0';
    n = 1;
  }
  out.append(buf, n);
}

std::string num(double v) {
  std::string s;
  append_num(s, v);
  return s;
}

std::string escape_xml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0 text.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n')
          out += ' ';
        else
          out += c;
    }
  }
  return out;
}

void text(std::string& out, double x, double y, const std::string& s, double size, const char* anchor = "start",
          const char* extra = "") {
  out += "<text x=\"";
  append_num(out, x);
  out += "\" y=\"";
  append_num(out, y);
  out += fmt::format("\" font-size=\"{}\"", num(size));
  if (std::string(anchor) != "start") out += fmt::format(" text-anchor=\"{}\"", anchor);
  out += extra;
  out += '>';
  out += escape_xml(s);
  out += "</text>\n";
}

void rect(std::string& out, double x, double y, double w, double h, const std::string& fill, const char* extra = "") {
  out += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"{}/>\n", num(x), num(y), num(w),
                     num(h), fill, extra);
}

// ------------------------------------------------------------------ colours

struct Rgb {
  double r, g, b;
};

std::string hex(const Rgb& c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(c.r), byte(c.g), byte(c.b));
}

Rgb from_hex(unsigned v) {
  return {static_cast<double>((v >> 16) & 0xff) / 255.0, static_cast<double>((v >> 8) & 0xff) / 255.0,
          static_cast<double>(v & 0xff) / 255.0};
}

// Diverging red - yellow - blue: bad quads warm, good quads blue (ColorBrewer RdYlBu stops).
constexpr std::array<std::pair<double, unsigned>, 5> quality_stops{
    {{0.0, 0xa50026}, {0.25, 0xf46d43}, {0.5, 0xfee090}, {0.75, 0xabd9e9}, {1.0, 0x4575b4}}};

Rgb quality_rgb(double t) {
  t = std::clamp(t, 0.0, 1.0);
  for (std::size_t i = 1; i < quality_stops.size(); ++i) {
    if (t <= quality_stops[i].first || i + 1 == quality_stops.size()) {
      const double t0 = quality_stops[i - 1].first, t1 = quality_stops[i].first;
      const double a = (t - t0) / (t1 - t0);
      const Rgb c0 = from_hex(quality_stops[i - 1].second), c1 = from_hex(quality_stops[i].second);
      return {c0.r + a * (c1.r - c0.r), c0.g + a * (c1.g - c0.g), c0.b + a * (c1.b - c0.b)};
    }
  }
  return from_hex(quality_stops.back().second);
}

// Quality colour key: -1 inverted, else hundredths 0..100.
int quality_key(double sj) {
  if (!(sj > 0.0)) return -1;
  return static_cast<int>(std::lround(std::min(sj, 1.0) * 100.0));
}

std::string quality_key_color(int key) {
  return key < 0 ? std::string(svg_inverted_color) : hex(quality_rgb(static_cast<double>(key) / 100.0));
}

// Pastel colours for surface entities: ColorBrewer Set3 without its grey, then golden-angle hues.
std::string surface_color(std::size_t i) {
  static constexpr std::array<unsigned, 11> set3{0x8dd3c7, 0xffffb3, 0xbebada, 0xfb8072, 0x80b1d3, 0xfdb462,
                                                 0xb3de69, 0xfccde5, 0xbc80bd, 0xccebc5, 0xffed6f};
  if (i < set3.size()) return hex(from_hex(set3[i]));
  const double h = std::fmod(static_cast<double>(i) * 137.508, 360.0) / 60.0;
  const double s = 0.55, l = 0.80;
  const double c = (1 - std::abs(2 * l - 1)) * s;
  const double x = c * (1 - std::abs(std::fmod(h, 2.0) - 1));
  const double m = l - c / 2;
  Rgb rgb{0, 0, 0};
  switch (static_cast<int>(h)) {
    case 0: rgb = {c, x, 0}; break;
    case 1: rgb = {x, c, 0}; break;
    case 2: rgb = {0, c, x}; break;
    case 3: rgb = {0, x, c}; break;
    case 4: rgb = {x, 0, c}; break;
    default: rgb = {c, 0, x}; break;
  }
  return hex({rgb.r + m, rgb.g + m, rgb.b + m});
}

// ------------------------------------------------------------------ per-panel geometry

struct PanelData {
  const SvgPanel* panel = nullptr;
  SvgViewFrame frame;
  bool three_d = false;              // drawn in the axonometric view, back to front
  std::vector<std::uint32_t> depth_order;  // 3-D: live quads, farthest first
  std::vector<double> u, v;          // projected node coordinates (model units), per node index
  std::vector<std::uint8_t> used;    // node is a corner of a live quad
  std::vector<double> sj;            // per quad index (live quads only meaningful)
  std::vector<std::uint32_t> quads;  // live quads, increasing index
  double umin = 0, umax = 0, vmin = 0, vmax = 0;
  double min_sj = 0;
  std::size_t inverted = 0;
  std::array<std::size_t, 11> bins{};  // [0] inverted, [1 + k] scaled Jacobian in [k/10, (k+1)/10)
  double width() const { return umax - umin; }
  double height() const { return vmax - vmin; }
};

Vec3 first_surface_normal(const QuadMesh& m, const std::vector<std::uint32_t>& quads) {
  int first = 0;
  bool any = false;
  for (std::uint32_t q : quads) {
    const int s = m.surface(Quad(q));
    if (!any || s < first) first = s;
    any = true;
  }
  return any ? m.surface_info(first).normal : Vec3(Vec3::UnitZ());
}

PanelData analyse(const SvgPanel& p) {
  const QuadMesh& m = *p.mesh;
  PanelData d;
  d.panel = &p;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i)
    if (!m.is_deleted(Quad(static_cast<std::uint32_t>(i)))) d.quads.push_back(static_cast<std::uint32_t>(i));
  // 3-D when a surface is curved or two surfaces lie in different planes (opposite normals are
  // the same plane, as in a bracket whose two legs run opposite ways).
  const Vec3 n0 = first_surface_normal(m, d.quads);
  for (std::uint32_t q : d.quads) {
    const SurfaceInfo& info = m.surface_info(m.surface(Quad(q)));
    if (!info.planar || std::abs(info.normal.dot(n0)) < 1 - 1e-9) {
      d.three_d = true;
      break;
    }
  }
  const SvgViewFrame3d view = svg_view_frame_3d();
  d.frame = d.three_d ? static_cast<SvgViewFrame>(view) : svg_view_frame(n0);
  if (d.three_d) {
    std::vector<std::pair<double, std::uint32_t>> depth;
    depth.reserve(d.quads.size());
    for (std::uint32_t q : d.quads) {
      const double z = m.centroid(Quad(q)).dot(view.toward);
      depth.emplace_back(std::isfinite(z) ? z : 0.0, q);
    }
    std::sort(depth.begin(), depth.end());
    for (const auto& [z, q] : depth) d.depth_order.push_back(q);
  }
  d.used.assign(m.node_capacity(), 0);
  for (std::uint32_t q : d.quads)
    for (Node c : m.corners(Quad(q)))
      if (c.is_valid() && c.idx() < m.node_capacity()) d.used[c.idx()] = 1;
  d.u.assign(m.node_capacity(), 0.0);
  d.v.assign(m.node_capacity(), 0.0);
  bool first = true;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    if (!d.used[i]) continue;
    const Vec3& x = m.position(Node(static_cast<std::uint32_t>(i)));
    const double u = x.dot(d.frame.right), v = x.dot(d.frame.up);
    if (!std::isfinite(u) || !std::isfinite(v)) continue;
    d.u[i] = u;
    d.v[i] = v;
    if (first) {
      d.umin = d.umax = u;
      d.vmin = d.vmax = v;
      first = false;
    } else {
      d.umin = std::min(d.umin, u);
      d.umax = std::max(d.umax, u);
      d.vmin = std::min(d.vmin, v);
      d.vmax = std::max(d.vmax, v);
    }
  }
  d.sj.assign(m.quad_capacity(), 0.0);
  d.min_sj = d.quads.empty() ? 0.0 : 1.0;
  for (std::uint32_t q : d.quads) {
    const double s = scaled_jacobian(m, Quad(q));
    d.sj[q] = s;
    d.min_sj = std::min(d.min_sj, s);
    if (!(s > 0.0)) {
      ++d.inverted;
      ++d.bins[0];
    } else {
      ++d.bins[1 + static_cast<std::size_t>(std::clamp(static_cast<int>(std::floor(s * 10.0)), 0, 9))];
    }
  }
  return d;
}

bool in_region(const SvgPanel& p, std::uint32_t q) { return q < p.region.size() && p.region[q] != 0; }

// True when half-edge h of a live quad has no live neighbour across it.
bool open_edge(const QuadMesh& m, HalfEdge h) {
  const HalfEdge t = m.twin(h);
  if (!t.is_valid() || t.idx() / 4 >= m.quad_capacity()) return true;
  return m.is_deleted(quad_of(t));
}

// Joins segments (node index pairs) into as few polylines as a greedy walk finds, and writes
// them as SVG path data using the pre-formatted node coordinates.
std::string chain_path(const std::vector<std::array<std::uint32_t, 2>>& segs, const std::vector<std::string>& xy) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> incident;  // (node, segment), sorted
  incident.reserve(2 * segs.size());
  for (std::size_t s = 0; s < segs.size(); ++s) {
    incident.emplace_back(segs[s][0], static_cast<std::uint32_t>(s));
    incident.emplace_back(segs[s][1], static_cast<std::uint32_t>(s));
  }
  std::sort(incident.begin(), incident.end());
  std::vector<std::uint8_t> done(segs.size(), 0);
  auto take = [&](std::uint32_t node) -> std::uint32_t {  // next unused segment at node, its other end
    auto it = std::lower_bound(incident.begin(), incident.end(), std::make_pair(node, std::uint32_t{0}));
    for (; it != incident.end() && it->first == node; ++it) {
      if (done[it->second]) continue;
      done[it->second] = 1;
      const auto& sg = segs[it->second];
      return sg[0] == node ? sg[1] : sg[0];
    }
    return BaseHandle<Node>::invalid_index;
  };
  std::string d;
  std::deque<std::uint32_t> line;
  for (std::size_t s = 0; s < segs.size(); ++s) {
    if (done[s]) continue;
    done[s] = 1;
    line.assign({segs[s][0], segs[s][1]});
    for (std::uint32_t n = take(line.back()); n != BaseHandle<Node>::invalid_index; n = take(line.back()))
      line.push_back(n);
    for (std::uint32_t n = take(line.front()); n != BaseHandle<Node>::invalid_index; n = take(line.front()))
      line.push_front(n);
    const bool closed = line.size() > 3 && line.front() == line.back();
    if (closed) line.pop_back();
    d += 'M';
    d += xy[line[0]];
    for (std::size_t i = 1; i < line.size(); ++i) {
      d += 'L';
      d += xy[line[i]];
    }
    if (closed) d += 'Z';
  }
  return d;
}

void path(std::string& out, const std::string& d, const char* color, double width) {
  if (d.empty()) return;
  out += fmt::format(
      "<path fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\" d=\"",
      color, num(width));
  out += d;
  out += "\"/>\n";
}

// ------------------------------------------------------------------ pieces of the picture

struct Placement {
  double x0, y0;  // pixel position of (umin, vmax)
  double scale;   // pixels per model unit
};

void draw_mesh(std::string& out, const PanelData& d, const Placement& at, SvgColor color,
               const std::map<int, std::size_t>& surface_index) {
  const QuadMesh& m = *d.panel->mesh;
  std::vector<std::string> xy(m.node_capacity());
  double edge_sum = 0;
  std::size_t edge_count = 0;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    if (!d.used[i]) continue;
    std::string& s = xy[i];
    append_num(s, at.x0 + (d.u[i] - d.umin) * at.scale);
    s += ',';
    append_num(s, at.y0 + (d.vmax - d.v[i]) * at.scale);
  }
  for (std::uint32_t q : d.quads) {
    const auto c = m.corners(Quad(q));
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t a = c[static_cast<std::size_t>(i)].idx(), b = c[static_cast<std::size_t>((i + 1) % 4)].idx();
      const double len = std::hypot(d.u[a] - d.u[b], d.v[a] - d.v[b]) * at.scale;
      if (std::isfinite(len)) {
        edge_sum += len;
        ++edge_count;
      }
    }
  }
  // Thin lines that stay visible on fine meshes and do not dominate coarse ones.
  const double mean_edge = edge_count ? edge_sum / static_cast<double>(edge_count) : 10.0;
  const double stroke = std::clamp(0.06 * mean_edge, 0.15, 0.7);

  // Each quad's fill colour key, the colour of a key, and a quad's polygon.
  auto key_of = [&](std::uint32_t q) {
    switch (color) {
      case SvgColor::quality: return quality_key(d.sj[q]);
      case SvgColor::surface: return static_cast<int>(surface_index.at(m.surface(Quad(q))));
      case SvgColor::region: return in_region(*d.panel, q) ? 1 : 0;
    }
    return 0;
  };
  auto open_fill = [&](int key) {
    std::string fill;
    switch (color) {
      case SvgColor::quality: fill = quality_key_color(key); break;
      case SvgColor::surface: fill = surface_color(static_cast<std::size_t>(key)); break;
      case SvgColor::region: fill = key ? region_in_color : region_out_color; break;
    }
    out += fmt::format("<g fill=\"{}\">\n", fill);
  };
  auto polygon = [&](std::uint32_t q) {
    const auto c = m.corners(Quad(q));
    out += "<polygon points=\"";
    for (std::size_t i = 0; i < 4; ++i) {
      if (i) out += ' ';
      out += xy[c[i].idx()];
    }
    out += "\"/>\n";
  };
  out +=
      fmt::format("<g stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\">\n", quad_stroke_color, num(stroke));
  if (d.three_d) {
    // Back to front, in runs of one fill colour.
    bool open = false;
    int last = 0;
    for (std::uint32_t q : d.depth_order) {
      const int key = key_of(q);
      if (!open || key != last) {
        if (open) out += "</g>\n";
        open_fill(key);
        open = true;
        last = key;
      }
      polygon(q);
    }
    if (open) out += "</g>\n";
  } else {
    // Buckets of quads by fill colour, drawn as one group each.
    std::map<int, std::vector<std::uint32_t>> buckets;
    for (std::uint32_t q : d.quads) buckets[key_of(q)].push_back(q);
    for (const auto& [key, qs] : buckets) {
      open_fill(key);
      for (std::uint32_t q : qs) polygon(q);
      out += "</g>\n";
    }
  }
  out += "</g>\n";

  // Boundary and surface-interface edges; the region's outline.
  std::vector<std::array<std::uint32_t, 2>> boundary, outline;
  for (std::uint32_t q : d.quads) {
    const bool inside = color == SvgColor::region && in_region(*d.panel, q);
    for (int i = 0; i < 4; ++i) {
      const HalfEdge h = half_edge(Quad(q), i);
      const std::array<std::uint32_t, 2> seg{m.from(h).idx(), m.to(h).idx()};
      const bool open = open_edge(m, h);
      if (open) {
        boundary.push_back(seg);
      } else {
        const HalfEdge t = m.twin(h);
        if (m.surface(quad_of(t)) != m.surface(Quad(q)) && h.idx() < t.idx()) boundary.push_back(seg);
      }
      if (inside && (open || !in_region(*d.panel, quad_of(m.twin(h)).idx()))) outline.push_back(seg);
    }
  }
  path(out, chain_path(boundary, xy), boundary_color, boundary_width);
  path(out, chain_path(outline, xy), region_outline_color, outline_width);
}

void draw_histogram(std::string& out, const PanelData& d, double x, double y, double w, std::size_t max_count) {
  const double label_h = 14, axis_h = 16;
  const double bars_top = y + label_h + 10, bars_h = histogram_height - label_h - 10 - axis_h;
  const double bars_bottom = bars_top + bars_h;
  text(out, x, y + label_h - 3, "scaled Jacobian distribution", 11, "start", " fill=\"#444444\"");
  const std::size_t n_bins = d.bins.size();
  const double slot = w / static_cast<double>(n_bins);
  const double bar_w = slot * 0.8;
  for (std::size_t b = 0; b < n_bins; ++b) {
    const double bx = x + static_cast<double>(b) * slot + (slot - bar_w) / 2;
    const double frac = max_count ? static_cast<double>(d.bins[b]) / static_cast<double>(max_count) : 0.0;
    const double bh = std::max(frac * bars_h, 1.5);  // a bin with a few quads stays visible
    const std::string fill =
        b == 0 ? std::string(svg_inverted_color) : hex(quality_rgb((static_cast<double>(b) - 0.5) / 10.0));
    if (d.bins[b] > 0) {
      rect(out, bx, bars_bottom - bh, bar_w, bh, fill, " stroke=\"#555555\" stroke-width=\"0.5\"");
      text(out, bx + bar_w / 2, bars_bottom - bh - 2, std::to_string(d.bins[b]), 9, "middle");
    }
  }
  out += fmt::format("<path stroke=\"#555555\" stroke-width=\"0.8\" d=\"M{},{}L{},{}\"/>\n", num(x), num(bars_bottom),
                     num(x + w), num(bars_bottom));
  const double ty = bars_bottom + 12;
  text(out, x + slot / 2, ty, "inv", 9, "middle");
  for (int k = 0; k <= 10; k += 5) {
    const double tx = x + slot + static_cast<double>(k) / 10.0 * (w - slot);
    text(out, tx, ty, k == 0 ? "0" : k == 5 ? "0.5" : "1", 9, "middle");
  }
}

double legend_height(SvgColor color, std::size_t n_surfaces) {
  switch (color) {
    case SvgColor::quality: return 20 + 160 + 40;
    case SvgColor::surface: return 20 + 18 * static_cast<double>(std::min<std::size_t>(n_surfaces, 31)) + 10;
    case SvgColor::region: return 20 + 3 * 18 + 10;
  }
  return 0;
}

void draw_legend(std::string& out, SvgColor color, double x, double y,
                 const std::map<int, std::size_t>& surface_index) {
  out += "<g id=\"legend\">\n";
  switch (color) {
    case SvgColor::quality: {
      const double bar_w = 16, bar_h = 160, top = y + 20;
      text(out, x, y + 11, "scaled Jacobian", 12);
      out += "<defs><linearGradient id=\"ql-sj\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
      for (const auto& [t, c] : quality_stops)
        out += fmt::format("<stop offset=\"{}\" stop-color=\"{}\"/>", num(t), hex(from_hex(c)));
      out += "</linearGradient></defs>\n";
      rect(out, x, top, bar_w, bar_h, "url(#ql-sj)", " stroke=\"#333333\" stroke-width=\"0.5\"");
      std::string ticks;
      for (int k = 0; k <= 5; ++k) {
        const double ty = top + bar_h * (1.0 - static_cast<double>(k) / 5.0);
        ticks += fmt::format("M{},{}L{},{}", num(x + bar_w), num(ty), num(x + bar_w + 4), num(ty));
        text(out, x + bar_w + 7, ty + 4, k == 0 ? "0" : k == 5 ? "1" : fmt::format("0.{}", 2 * k), 11);
      }
      out += fmt::format("<path stroke=\"#333333\" stroke-width=\"0.8\" d=\"{}\"/>\n", ticks);
      const double iy = top + bar_h + 14;
      rect(out, x, iy, bar_w, 12, svg_inverted_color, " stroke=\"#333333\" stroke-width=\"0.5\"");
      text(out, x + bar_w + 7, iy + 10,
           "\xe2\x89\xa4"
           " 0: inverted",
           11);
      break;
    }
    case SvgColor::surface: {
      text(out, x, y + 11, "surfaces", 12);
      std::size_t row = 0;
      for (const auto& [tag, idx] : surface_index) {
        const double ry = y + 20 + 18 * static_cast<double>(row);
        if (row == 30) {
          text(out, x, ry + 10, fmt::format("+ {} more", surface_index.size() - 30), 11);
          break;
        }
        rect(out, x, ry, 16, 12, surface_color(idx), " stroke=\"#333333\" stroke-width=\"0.5\"");
        text(out, x + 23, ry + 10, fmt::format("surface {}", tag), 11);
        ++row;
      }
      break;
    }
    case SvgColor::region: {
      text(out, x, y + 11, "region", 12);
      rect(out, x, y + 20, 16, 12, region_in_color, " stroke=\"#333333\" stroke-width=\"0.5\"");
      text(out, x + 23, y + 30, "in the region", 11);
      rect(out, x, y + 38, 16, 12, region_out_color, " stroke=\"#333333\" stroke-width=\"0.5\"");
      text(out, x + 23, y + 48, "outside", 11);
      out += fmt::format("<path stroke=\"{}\" stroke-width=\"{}\" d=\"M{},{}L{},{}\"/>\n", region_outline_color,
                         num(outline_width), num(x), num(y + 62), num(x + 16), num(y + 62));
      text(out, x + 23, y + 66, "outline", 11);
      break;
    }
  }
  out += "</g>\n";
}

std::string panel_title(const PanelData& d, SvgColor color) {
  std::string t = d.panel->title;
  if (!t.empty()) t += ": ";
  t += fmt::format("{} quads", d.quads.size());
  if (!d.quads.empty()) t += fmt::format(", min SJ {:.3f}", d.min_sj);
  if (d.inverted) t += fmt::format(", {} inverted", d.inverted);
  if (color == SvgColor::region) {
    const std::size_t n = static_cast<std::size_t>(
        std::count_if(d.quads.begin(), d.quads.end(), [&](std::uint32_t q) { return in_region(*d.panel, q); }));
    t += fmt::format(", {} in the region", n);
  }
  return t;
}

}  // namespace

SvgViewFrame svg_view_frame(const Vec3& n_in) {
  Vec3 n = n_in;
  const double len = n.norm();
  if (!std::isfinite(len) || len < 1e-12)
    n = Vec3::UnitZ();
  else
    n /= len;
  const bool plan = std::abs(n.z()) >= std::abs(n.x()) && std::abs(n.z()) >= std::abs(n.y());
  const Vec3 a = plan ? Vec3::UnitY() : Vec3::UnitZ();
  SvgViewFrame f;
  f.up = (a - a.dot(n) * n).normalized();
  f.right = f.up.cross(n).normalized();
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(f.right[i]) > std::abs(f.right[k]) + 1e-12) k = i;
  if (f.right[k] < 0) f.right = -f.right;
  return f;
}

SvgViewFrame3d svg_view_frame_3d() {
  SvgViewFrame3d f;
  const Vec3& e = f.toward;
  f.up = (Vec3::UnitZ() - Vec3::UnitZ().dot(e) * e).normalized();
  f.right = f.up.cross(e).normalized();
  return f;
}

std::string svg_quality_color(double sj) { return quality_key_color(quality_key(sj)); }

std::string render_svg(const std::vector<SvgPanel>& panels, const SvgOptions& opt) {
  if (panels.empty()) throw std::invalid_argument("render_svg: no panels");
  for (const SvgPanel& p : panels) {
    if (!p.mesh) throw std::invalid_argument("render_svg: a panel has no mesh");
    if (!p.region.empty() && p.region.size() != p.mesh->quad_capacity())
      throw std::invalid_argument(
          fmt::format("render_svg: region has {} entries for {} quads", p.region.size(), p.mesh->quad_capacity()));
  }
  std::vector<PanelData> data;
  data.reserve(panels.size());
  for (const SvgPanel& p : panels) data.push_back(analyse(p));

  // Surface colours: one index per surface tag over all panels, in tag order.
  std::map<int, std::size_t> surface_index;
  for (const PanelData& d : data)
    for (std::uint32_t q : d.quads) surface_index.emplace(d.panel->mesh->surface(Quad(q)), 0);
  {
    std::size_t i = 0;
    for (auto& [tag, idx] : surface_index) idx = i++;
  }

  // Layout: panels side by side, then the legend, all at one scale.
  const double n = static_cast<double>(panels.size());
  const double min_width = n * 100 + legend_width + (n + 2) * margin;
  const double width = std::isfinite(opt.width_px) ? std::max(opt.width_px, min_width) : std::max(900.0, min_width);
  const double cell = (width - legend_width - (n + 2) * margin) / n;
  double wmax = 0, hmax = 0;
  for (const PanelData& d : data) {
    wmax = std::max(wmax, d.width());
    hmax = std::max(hmax, d.height());
  }
  double scale = 1.0;
  if (wmax > 0 && hmax > 0)
    scale = std::min(cell / wmax, tall_factor * cell / hmax);
  else if (wmax > 0)
    scale = cell / wmax;
  else if (hmax > 0)
    scale = tall_factor * cell / hmax;
  const double drawing_h = std::max(hmax * scale, 1.0);
  const double top = margin + title_height;
  double height = top + drawing_h + margin;
  if (opt.histogram) height += histogram_gap + histogram_height;
  height = std::max(height, top + legend_height(opt.color, surface_index.size()) + margin);
  height = std::ceil(height);

  std::size_t max_bin = 0;
  for (const PanelData& d : data) max_bin = std::max(max_bin, *std::max_element(d.bins.begin(), d.bins.end()));

  std::string out;
  std::size_t n_quads = 0;
  for (const PanelData& d : data) n_quads += d.quads.size();
  out.reserve(4096 + n_quads * 90);
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\">\n",
      num(width), num(height));
  rect(out, 0, 0, width, height, "#ffffff");
  for (std::size_t i = 0; i < data.size(); ++i) {
    const PanelData& d = data[i];
    const double cx = margin + static_cast<double>(i) * (cell + margin);
    out += fmt::format("<g id=\"panel{}\">\n", i);
    // The title fits its panel: a bold sans-serif glyph is about 0.62 em wide on average.
    const std::string title = panel_title(d, opt.color);
    const double title_size = std::min(13.0, cell / (0.62 * static_cast<double>(std::max<std::size_t>(title.size(), 1))));
    text(out, cx, margin + 14, title, std::round(title_size * 10) / 10, "start", " font-weight=\"bold\"");
    const Placement at{cx + (cell - d.width() * scale) / 2, top + (drawing_h - d.height() * scale) / 2, scale};
    draw_mesh(out, d, at, opt.color, surface_index);
    if (opt.histogram) draw_histogram(out, d, cx, top + drawing_h + histogram_gap, cell, max_bin);
    out += "</g>\n";
  }
  draw_legend(out, opt.color, width - margin - legend_width, top, surface_index);
  out += "</svg>\n";
  return out;
}

}  // namespace quadlasso
