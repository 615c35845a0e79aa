#include "quadlasso/io/msh_model.h"

#include <fmt/format.h>

namespace quadlasso {

namespace {

enum Shape : int { point, line, triangle, quadrangle, tetrahedron, hexahedron, prism, pyramid };

struct TypeInfo {
  int type;
  int nodes;
  Shape shape;
};

// The element types of Gmsh's GmshDefines.h that have a fixed number of nodes (polygons,
// polyhedra and the sub-elements of XFEM have a variable count and cannot be read without
// extra information, so they stay unknown).
constexpr TypeInfo kTypes[] = {
    {1, 2, line},           {2, 3, triangle},       {3, 4, quadrangle},     {4, 4, tetrahedron},
    {5, 8, hexahedron},     {6, 6, prism},          {7, 5, pyramid},        {8, 3, line},
    {9, 6, triangle},       {10, 9, quadrangle},    {11, 10, tetrahedron},  {12, 27, hexahedron},
    {13, 18, prism},        {14, 14, pyramid},      {15, 1, point},         {16, 8, quadrangle},
    {17, 20, hexahedron},   {18, 15, prism},        {19, 13, pyramid},      {20, 9, triangle},
    {21, 10, triangle},     {22, 12, triangle},     {23, 15, triangle},     {24, 15, triangle},
    {25, 21, triangle},     {26, 4, line},          {27, 5, line},          {28, 6, line},
    {29, 20, tetrahedron},  {30, 35, tetrahedron},  {31, 56, tetrahedron},  {32, 22, tetrahedron},
    {33, 28, tetrahedron},  {36, 16, quadrangle},   {37, 25, quadrangle},   {38, 36, quadrangle},
    {39, 12, quadrangle},   {40, 16, quadrangle},   {41, 20, quadrangle},   {42, 28, triangle},
    {43, 36, triangle},     {44, 45, triangle},     {45, 55, triangle},     {46, 66, triangle},
    {47, 49, quadrangle},   {48, 64, quadrangle},   {49, 81, quadrangle},   {50, 100, quadrangle},
    {51, 121, quadrangle},  {52, 18, triangle},     {53, 21, triangle},     {54, 24, triangle},
    {55, 27, triangle},     {56, 30, triangle},     {57, 24, quadrangle},   {58, 28, quadrangle},
    {59, 32, quadrangle},   {60, 36, quadrangle},   {61, 40, quadrangle},   {62, 7, line},
    {63, 8, line},          {64, 9, line},          {65, 10, line},         {66, 11, line},
    {71, 84, tetrahedron},  {72, 120, tetrahedron}, {73, 165, tetrahedron}, {74, 220, tetrahedron},
    {75, 286, tetrahedron}, {79, 34, tetrahedron},  {80, 40, tetrahedron},  {81, 46, tetrahedron},
    {82, 52, tetrahedron},  {83, 58, tetrahedron},  {90, 40, prism},        {91, 75, prism},
    {92, 64, hexahedron},   {93, 125, hexahedron},  {94, 216, hexahedron},  {95, 343, hexahedron},
    {96, 512, hexahedron},  {97, 729, hexahedron},  {98, 1000, hexahedron}, {99, 32, hexahedron},
    {100, 44, hexahedron},  {101, 56, hexahedron},  {102, 68, hexahedron},  {103, 80, hexahedron},
    {104, 92, hexahedron},  {105, 104, hexahedron}, {106, 126, prism},      {107, 196, prism},
    {108, 288, prism},      {109, 405, prism},      {110, 550, prism},      {111, 24, prism},
    {112, 33, prism},       {113, 42, prism},       {114, 51, prism},       {115, 60, prism},
    {116, 69, prism},       {117, 78, prism},       {118, 30, pyramid},     {119, 55, pyramid},
    {120, 91, pyramid},     {121, 140, pyramid},    {122, 204, pyramid},    {123, 285, pyramid},
    {124, 385, pyramid},    {125, 21, pyramid},     {126, 29, pyramid},     {127, 37, pyramid},
    {128, 45, pyramid},     {129, 53, pyramid},     {130, 61, pyramid},     {131, 69, pyramid},
    {137, 16, tetrahedron},
};

const TypeInfo* find_type(int type) {
  // Sorted by type, so the common low-order types are found after a few comparisons.
  for (const TypeInfo& t : kTypes)
    if (t.type == type) return &t;
  return nullptr;
}

int shape_dim(Shape s) {
  switch (s) {
    case point:
      return 0;
    case line:
      return 1;
    case triangle:
    case quadrangle:
      return 2;
    default:
      return 3;
  }
}

const char* shape_name(Shape s) {
  switch (s) {
    case point:
      return "point";
    case line:
      return "line";
    case triangle:
      return "triangle";
    case quadrangle:
      return "quadrangle";
    case tetrahedron:
      return "tetrahedron";
    case hexahedron:
      return "hexahedron";
    case prism:
      return "prism";
    default:
      return "pyramid";
  }
}

}  // namespace

int msh_nodes_per_element(int type) {
  const TypeInfo* t = find_type(type);
  return t ? t->nodes : 0;
}

int msh_element_dim(int type) {
  const TypeInfo* t = find_type(type);
  return t ? shape_dim(t->shape) : -1;
}

std::string msh_element_name(int type) {
  const TypeInfo* t = find_type(type);
  if (!t) return fmt::format("element of unknown type {}", type);
  if (t->shape == point) return "point";
  return fmt::format("{}-node {}", t->nodes, shape_name(t->shape));
}

const char* MshView::section() const {
  switch (kind) {
    case Kind::node_data: return "$NodeData";
    case Kind::element_data: return "$ElementData";
    case Kind::element_node_data: return "$ElementNodeData";
  }
  return "$NodeData";
}

std::size_t MshFile::node_count() const {
  std::size_t n = 0;
  for (const MshNodeBlock& b : node_blocks) n += b.tags.size();
  return n;
}

std::size_t MshFile::element_count() const {
  std::size_t n = 0;
  for (const MshElementBlock& b : element_blocks) n += b.tags.size();
  return n;
}

const MshEntity* MshFile::find_entity(int dim, int tag) const {
  for (const MshEntity& e : entities)
    if (e.dim == dim && e.tag == tag) return &e;
  return nullptr;
}

}  // namespace quadlasso
